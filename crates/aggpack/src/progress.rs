//! Progress of long runs on stderr: a bar when stderr is a terminal, else one line every few seconds
//! (`phase, done/total unit, rate, estimated time left`), so a run logged to a file or piped shows it
//! too. The time left is the run's once its last phase has started (or when it has one phase only),
//! else the current phase's. `--quiet` turns both off; the environment variable `AGGPACK_PROGRESS_S`
//! sets the seconds between two lines (default 5).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal as _;
use std::time::{Duration, Instant};

/// Seconds between two progress lines when stderr is not a terminal (`AGGPACK_PROGRESS_S` overrides it).
pub const LINE_EVERY_S: f64 = 5.0;

/// The seconds between two lines: `AGGPACK_PROGRESS_S` when it is a number >= 0, else [`LINE_EVERY_S`].
fn line_every_s() -> f64 {
    std::env::var("AGGPACK_PROGRESS_S")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .unwrap_or(LINE_EVERY_S)
}

/// A progress reporter for one command.
pub struct Progress {
    /// The bar, when stderr is a terminal.
    bar: Option<ProgressBar>,
    /// Whether lines are printed (stderr not a terminal, not quiet).
    lines: bool,
    /// The command's name at the start of each line (`sgc run`).
    command: &'static str,
    /// What is counted (`steps`, `evaluations`).
    unit: &'static str,
    phase: String,
    total: u64,
    pos: u64,
    message: String,
    phase_start: Instant,
    last_line: Instant,
    /// Counted units and seconds of the phases before this one (the rate of the run so far).
    earlier: (u64, f64),
    /// Seconds between two lines.
    every: Duration,
    /// The run's last phase (`None`: the run has one phase); once it runs, the time left is the run's.
    last_phase: Option<&'static str>,
}

impl Progress {
    /// A reporter; `quiet` prints nothing.
    pub fn new(command: &'static str, unit: &'static str, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let b = ProgressBar::new(1);
            b.set_style(
                ProgressStyle::with_template("{prefix:10} [{bar:40}] {pos}/{len} {msg} {per_sec} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        let now = Instant::now();
        Progress {
            bar,
            lines: !quiet && !terminal,
            command,
            unit,
            phase: String::new(),
            total: 0,
            pos: 0,
            message: String::new(),
            phase_start: now,
            last_line: now,
            earlier: (0, 0.0),
            every: Duration::from_secs_f64(line_every_s()),
            last_phase: None,
        }
    }

    /// Names the run's last phase (for a run of several): the estimate of a line in it is the time left
    /// in the run.
    pub fn with_last_phase(mut self, name: &'static str) -> Self {
        self.last_phase = Some(name);
        self
    }

    /// Whether the current phase is the run's last (so its time left is the run's).
    fn in_last_phase(&self) -> bool {
        self.last_phase.is_none_or(|l| l == self.phase)
    }

    /// Prints a line on stderr above the bar, or as it is without one (nothing when quiet).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(b) => b.println(line),
            None if self.lines => eprintln!("{line}"),
            None => {}
        }
    }

    /// Starts a phase of `total` units (0: not known in advance).
    pub fn phase(&mut self, name: &str, total: u64) {
        if !self.phase.is_empty() {
            self.earlier.0 += self.pos;
            self.earlier.1 += self.phase_start.elapsed().as_secs_f64();
        }
        self.phase = name.to_string();
        self.total = total;
        self.pos = 0;
        self.phase_start = Instant::now();
        if let Some(b) = &self.bar {
            b.set_prefix(name.to_string());
            b.set_length(total.max(1));
            b.set_position(0);
        }
        let rate = self.rate_so_far();
        let what = if self.in_last_phase() { "the rest of the run" } else { "this phase" };
        let estimate = match (total, rate) {
            (0, _) => String::new(),
            (t, Some(r)) => format!(
                ": {t} {}, about {} for {what} at the {r:.3e} {}/s so far",
                self.unit,
                duration(t as f64 / r),
                self.unit
            ),
            (t, None) => format!(": {t} {}", self.unit),
        };
        // On a terminal too: the estimate is worth keeping above the bar.
        self.println(&format!("{}: phase {name}{estimate}", self.command));
    }

    /// The rate of the earlier phases (units per second), when there were any.
    fn rate_so_far(&self) -> Option<f64> {
        (self.earlier.1 > 0.0 && self.earlier.0 > 0).then(|| self.earlier.0 as f64 / self.earlier.1)
    }

    /// Sets the count of the phase and a short message (`gyration 12 h = 118.2 mm`).
    pub fn set(&mut self, pos: u64, message: Option<String>) {
        self.pos = pos;
        if let Some(m) = message {
            self.message = m;
        }
        if let Some(b) = &self.bar {
            b.set_position(pos);
            b.set_message(self.message.clone());
        }
        if self.lines && self.last_line.elapsed() >= self.every {
            self.last_line = Instant::now();
            eprintln!("{}", self.line());
        }
    }

    /// Sets the message only (shown with the next line or bar update).
    pub fn set_message(&mut self, message: String) {
        if let Some(b) = &self.bar {
            b.set_message(message.clone());
        }
        self.message = message;
    }

    /// The progress line: phase, count, rate, time left (in the run during its last phase, else in the phase).
    fn line(&self) -> String {
        let t = self.phase_start.elapsed().as_secs_f64();
        let rate = if t > 0.0 { self.pos as f64 / t } else { 0.0 };
        let mut s = format!("{}: {} {}", self.command, self.phase, self.pos);
        if self.total > 0 {
            let pct = 100.0 * self.pos as f64 / self.total as f64;
            s.push_str(&format!("/{} {} ({pct:.1} %)", self.total, self.unit));
        } else {
            s.push_str(&format!(" {}", self.unit));
        }
        s.push_str(&format!(", {rate:.3e} {}/s", self.unit));
        if self.total > self.pos && rate > 0.0 {
            let what = if self.in_last_phase() { "in the run" } else { "in this phase" };
            s.push_str(&format!(", about {} left {what}", duration((self.total - self.pos) as f64 / rate)));
        }
        if !self.message.is_empty() {
            s.push_str(&format!(", {}", self.message));
        }
        s
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// A duration for people: `42 s`, `3.5 min`, `2.1 h`.
pub fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::duration;

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(duration(42.0), "42 s");
        assert_eq!(duration(210.0), "3.5 min");
        assert_eq!(duration(7560.0), "2.1 h");
    }
}
