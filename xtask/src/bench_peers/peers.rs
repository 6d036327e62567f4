//! Running the peer codes (LIGGGHTS, LAMMPS, YADE) on the settle scene.
//!
//! Inputs are the project's own templates in `xtask/peers/` with `{{field}}` placeholders
//! filled here from the scene. Each run gets a fresh directory holding the cloud, the input,
//! the log and the final positions. The timed figure is each code's own loop time of the
//! dense segment: LIGGGHTS/LAMMPS "Loop time of T on P procs for S steps" (the second `run`),
//! YADE the `time.time()` difference around `O.run(S2, True)`, printed by our script. Start-up
//! (reading the input, importing Python) is excluded for every code.

use super::scene::{self, SettleScene};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::process::Command;

/// A peer code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    /// LIGGGHTS-PUBLIC (`liggghts`), `pair_style gran model hertz tangential history`.
    Liggghts,
    /// LAMMPS (`lmp`), `pair_style granular` hertz/material + Tsuji damping + Mindlin.
    Lammps,
    /// YADE (`yade`), Hertz-Mindlin.
    Yade,
}

impl Peer {
    /// Name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lammps",
            Peer::Yade => "yade",
        }
    }
    /// Executable looked up on PATH.
    pub fn binary(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lmp",
            Peer::Yade => "yade",
        }
    }
    /// The input template for a scene of free spheres, or of clumps (YADE only: LIGGGHTS-PUBLIC inserts
    /// multisphere bodies only at random positions, and LAMMPS's rigid bodies are not in this benchmark).
    fn template(self, clumps: bool) -> Result<&'static str> {
        Ok(match (self, clumps) {
            (Peer::Liggghts, false) => include_str!("../../peers/settle.liggghts.in"),
            (Peer::Lammps, false) => include_str!("../../peers/settle.lammps.in"),
            (Peer::Yade, false) => include_str!("../../peers/settle_yade.py"),
            (Peer::Yade, true) => include_str!("../../peers/settle_clumps_yade.py"),
            (p, true) => bail!("{}: the clump scene runs on YADE and dem-core only", p.name()),
        })
    }
    /// Whether the executable is on PATH (and, for two workers, `mpirun` too).
    pub fn available(self, threads: usize) -> bool {
        on_path(self.binary()) && (threads == 1 || self == Peer::Yade || on_path("mpirun"))
    }
}

/// Whether `bin` is an executable on PATH.
pub fn on_path(bin: &str) -> bool {
    std::env::var_os("PATH").map(|p| std::env::split_paths(&p).any(|d| d.join(bin).is_file())).unwrap_or(false)
}

/// CPU seconds (user + system) of process `pid` from `/proc/<pid>/stat` (ticks of 1/100 s); NaN if unreadable.
pub fn proc_cpu_s(pid: u32) -> f64 {
    stat_cpu_s(&format!("/proc/{pid}/stat"), false)
}

/// CPU seconds from a `/proc/.../stat` file: utime + stime, plus cutime + cstime when `children`.
pub fn stat_cpu_s(path: &str, children: bool) -> f64 {
    let Ok(stat) = std::fs::read_to_string(path) else { return f64::NAN };
    // The command name may hold spaces: fields are counted after the closing parenthesis.
    let Some(rest) = stat.rsplit(')').next() else { return f64::NAN };
    let f: Vec<f64> = rest.split_whitespace().map(|v| v.parse().unwrap_or(f64::NAN)).collect();
    // rest[0] is field 3 (state); utime, stime, cutime, cstime are fields 14..17.
    if f.len() < 15 {
        return f64::NAN;
    }
    (f[11] + f[12] + if children { f[13] + f[14] } else { 0.0 }) / 100.0
}

/// Timings and output of one peer run.
#[derive(Debug, Clone)]
pub struct PeerRun {
    /// Loop wall time of segment 1 (s).
    pub settle_s: f64,
    /// Loop wall time of segment 2 (s).
    pub dense_s: f64,
    /// CPU seconds of the dense segment (single-process runs only; includes the final dump).
    pub dense_cpu_s: Option<f64>,
    /// Final spheres `[x, y, z, r]`.
    pub final_spheres: Vec<[f64; 4]>,
}

/// Fills `{{key}}` placeholders; fails on any placeholder left unfilled.
pub fn fill(template: &str, fields: &[(&str, String)]) -> Result<String> {
    let mut s = template.to_string();
    for (k, v) in fields {
        s = s.replace(&format!("{{{{{k}}}}}"), v);
    }
    if let Some(i) = s.find("{{") {
        let end = s[i..].find("}}").map_or(s.len(), |e| i + e + 2);
        bail!("template field {} has no value", &s[i..end]);
    }
    Ok(s)
}

/// The fields every template uses.
pub fn fields(sc: &SettleScene, threads: usize, settle_steps: u64, dense_steps: u64) -> Vec<(&'static str, String)> {
    vec![
        ("ranks", threads.to_string()),
        ("youngs_pa", format!("{:e}", scene::YOUNGS_MODULUS_PA)),
        ("poisson", format!("{}", scene::POISSON_RATIO)),
        ("density", format!("{}", scene::DENSITY_KG_M3)),
        ("restitution", format!("{}", scene::RESTITUTION)),
        ("friction", format!("{}", scene::FRICTION)),
        ("gravity", format!("{}", scene::GRAVITY_M_S2)),
        ("dt_s", format!("{:e}", sc.dt_s)),
        ("side_m", format!("{:e}", sc.box_side_m)),
        ("height_m", format!("{:e}", sc.box_height_m)),
        ("settle_steps", settle_steps.to_string()),
        ("dense_steps", dense_steps.to_string()),
        ("clump_discretization", CLUMP_DISCRETIZATION.to_string()),
    ]
}

/// Grid cells per diameter of YADE's union integration of a clump's mass and inertia (`appendClumped`'s
/// `discretization`; 0 would sum the members and count every overlap twice).
pub const CLUMP_DISCRETIZATION: u32 = 20;

/// Parses the "Loop time of T on P procs for S steps" lines of a LAMMPS/LIGGGHTS log.
pub fn loop_times(log: &str) -> Vec<(f64, u64)> {
    log.lines()
        .filter_map(|l| {
            let rest = l.trim().strip_prefix("Loop time of ")?;
            let mut w = rest.split_whitespace();
            let t: f64 = w.next()?.parse().ok()?;
            let steps: u64 = w.nth(4)?.parse().ok()?; // "on P procs for S steps"
            Some((t, steps))
        })
        .collect()
}

/// Runs `peer` on the scene with `threads` workers in `dir` (created fresh).
pub fn run(
    peer: Peer,
    sc: &SettleScene,
    threads: usize,
    settle_steps: u64,
    dense_steps: u64,
    dir: &Path,
) -> Result<PeerRun> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let input = fill(peer.template(!sc.body.is_empty())?, &fields(sc, threads, settle_steps, dense_steps))?;
    let mpi = |cmd: &mut Command| {
        // Open MPI refuses root without these; harmless otherwise.
        cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1").env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    };
    let mut cmd = match peer {
        Peer::Liggghts | Peer::Lammps => {
            std::fs::write(dir.join("cloud.data"), sc.to_lammps_data())?;
            std::fs::write(dir.join("in.settle"), input)?;
            let mut c = if threads > 1 {
                let mut c = Command::new("mpirun");
                c.args(["-np", &threads.to_string(), "--bind-to", "core", peer.binary()]);
                mpi(&mut c);
                c
            } else {
                Command::new(peer.binary())
            };
            c.args(["-in", "in.settle", "-log", "log.txt", "-screen", "none"]);
            c
        }
        Peer::Yade => {
            std::fs::write(dir.join("cloud.txt"), sc.to_xyzr())?;
            std::fs::write(dir.join("settle_yade.py"), input)?;
            let mut c = Command::new("yade");
            c.args(["-n", "-x"]);
            if threads > 1 {
                c.arg(format!("-j{threads}"));
            }
            c.arg("settle_yade.py");
            c
        }
    };
    cmd.current_dir(dir)
        .stdout(std::fs::File::create(dir.join("stdout.txt"))?)
        .stderr(std::fs::File::create(dir.join("stderr.txt"))?);
    let mut child = cmd.spawn().with_context(|| format!("starting {}", peer.binary()))?;
    // CPU time of the dense segment, for single-process runs of LIGGGHTS/LAMMPS: the child's CPU when
    // the first "Loop time" line (end of the settle segment) appears in its log, subtracted from its
    // CPU at exit (read from /proc/<pid>/stat just before it is reaped). Polled every 5 ms.
    let single = threads == 1 && peer != Peer::Yade;
    let (mut cpu_at_settle_end, mut cpu_last) = (None, f64::NAN);
    let status = loop {
        if let Some(st) = child.try_wait()? {
            break st;
        }
        if single {
            let c = proc_cpu_s(child.id());
            if c.is_finite() {
                cpu_last = c;
            }
            if cpu_at_settle_end.is_none()
                && std::fs::read_to_string(dir.join("log.txt")).is_ok_and(|l| l.contains("Loop time of"))
            {
                cpu_at_settle_end = Some(cpu_last);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let stdout = std::fs::read_to_string(dir.join("stdout.txt")).unwrap_or_default();
    let stderr = std::fs::read_to_string(dir.join("stderr.txt")).unwrap_or_default();
    struct Out {
        status: std::process::ExitStatus,
    }
    let out = Out { status };
    let mut dense_cpu_s = None;
    let tail = |s: &str| s.chars().rev().take(1500).collect::<String>().chars().rev().collect::<String>();
    let (settle_s, dense_s) = match peer {
        Peer::Liggghts | Peer::Lammps => {
            let log = std::fs::read_to_string(dir.join("log.txt")).unwrap_or_default();
            let lt = loop_times(&log);
            let seg: Vec<_> = lt.iter().filter(|(_, s)| *s > 0).collect();
            if seg.len() < 2 {
                bail!(
                    "{} did not finish both segments (status {}); see {}\n{}{}",
                    peer.name(),
                    out.status,
                    dir.display(),
                    tail(&log),
                    tail(&stderr)
                );
            }
            if seg[0].1 != settle_steps || seg[1].1 != dense_steps {
                bail!("{}: log has segments of {} and {} steps", peer.name(), seg[0].1, seg[1].1);
            }
            (seg[0].0, seg[1].0)
        }
        Peer::Yade => {
            let line = stdout
                .lines()
                .find_map(|l| l.strip_prefix("AGGPACK_TIMING "))
                .with_context(|| format!("yade printed no timing (status {}); {}", out.status, tail(&stderr)))?;
            let v: serde_json::Value = serde_json::from_str(line)?;
            let get = |k: &str| v[k].as_f64().with_context(|| format!("yade timing lacks {k}"));
            if threads == 1 {
                dense_cpu_s = v["dense_cpu_s"].as_f64();
            }
            (get("settle_s")?, get("dense_s")?)
        }
    };
    if let Some(c0) = cpu_at_settle_end {
        dense_cpu_s = Some(cpu_last - c0);
    }
    let text = std::fs::read_to_string(dir.join("final.txt"))
        .with_context(|| format!("{}: no final positions in {}", peer.name(), dir.display()))?;
    let final_spheres = scene::parse_xyzr(&text)?;
    if final_spheres.len() != sc.n {
        bail!("{}: final file has {} spheres, the scene {} (particles lost?)", peer.name(), final_spheres.len(), sc.n);
    }
    Ok(PeerRun { settle_s, dense_s, dense_cpu_s, final_spheres })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_fill_completely() {
        let sc = SettleScene::generate(50, 1).unwrap();
        for p in [Peer::Liggghts, Peer::Lammps, Peer::Yade] {
            let s = fill(p.template(false).unwrap(), &fields(&sc, 2, 10, 20)).unwrap();
            assert!(!s.contains("{{"), "{}", p.name());
            assert!(s.contains(&format!("{:e}", sc.dt_s)));
        }
        let s = fill(Peer::Yade.template(true).unwrap(), &fields(&sc, 1, 10, 20)).unwrap();
        assert!(s.contains("appendClumped") && s.contains(&format!("discretization={CLUMP_DISCRETIZATION}")));
        assert!(Peer::Liggghts.template(true).is_err() && Peer::Lammps.template(true).is_err());
        assert!(fill("a {{missing}} b", &[]).unwrap_err().to_string().contains("{{missing}}"));
    }

    #[test]
    fn parses_loop_times() {
        let log = "run 10\nLoop time of 6.55 on 1 procs for 10000 steps with 1000 atoms\n\
                   Loop time of 1.5e-3 on 2 procs for 0 steps with 1000 atoms\n";
        assert_eq!(loop_times(log), vec![(6.55, 10000), (1.5e-3, 0)]);
    }
}
