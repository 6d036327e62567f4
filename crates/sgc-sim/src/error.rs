//! The error type of `sgc-sim`.

/// Everything `sgc-sim` refuses, with the failing field and value.
#[derive(Debug, thiserror::Error)]
pub enum SgcError {
    /// A numeric parameter out of its range.
    #[error("{field} = {value} is out of range (expected {expected})")]
    Param {
        /// The parameter, as named in SPEC.toml.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// Input data that are inconsistent (lengths, indices, empty sets).
    #[error("{what}: {detail}")]
    Data {
        /// Which input.
        what: &'static str,
        /// What is wrong with it.
        detail: String,
    },
    /// A SPEC.toml or manifest that does not parse.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (names the key and line).
        message: String,
    },
    /// A file that cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The sweep's shard specification is invalid.
    #[error("shard {spec:?}: {detail}")]
    Shard {
        /// The shard text or variables found.
        spec: String,
        /// What is wrong.
        detail: String,
    },
    /// The simulation stopped (non-finite state, a particle escaped, no progress).
    #[error("simulation stopped at t = {time_s} s: {reason}")]
    Simulation {
        /// Simulated time at the stop, s.
        time_s: f64,
        /// Why.
        reason: String,
    },
    /// The run's observer could not take a snapshot (its own error, such as a file it could not write).
    #[error("snapshot at gyration {gyration}: {source}")]
    Snapshot {
        /// The gyration of the snapshot.
        gyration: u32,
        /// The observer's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}
