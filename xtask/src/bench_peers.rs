//! `cargo xtask bench-peers [--quick] [--json]`: the settle scene in LIGGGHTS, LAMMPS, YADE and
//! dem-core, on 1 and 2 workers, in one run.
//!
//! The scene (see [`scene`]) is generated here from its specification (RSA cloud, Pcg64 seed
//! 12345) or read from a directory of `cloud_N.txt` files (`--cloud-dir`); every code starts
//! from the same positions. The peers run from the project's own inputs in `xtask/peers/`
//! (install them with `scripts/install-peers.sh`; a missing peer is reported and skipped).
//! The figure compared is particle-steps per second, N x steps / loop wall time, in segment 2
//! ("dense": the resting bed), start-up excluded. The physics check is code-independent
//! ([`analysis`]): mean coordination number and the solid fraction of a central box, computed
//! from each code's final positions by the same Rust code.
//!
//! The machine is shared: the 1-minute load average is recorded before every run; compare
//! ratios measured in one invocation only. A speed-up on two workers is read against the host's ceiling measured
//! in the same invocation (`dem-core-independent`: two one-thread runs at once that share nothing): on this
//! project's virtual machines the ceiling itself has been seen anywhere from 1.2x to 1.95x, from minute to minute.

pub mod analysis;
pub mod peers;
pub mod scene;

use anyhow::{bail, Context, Result};
use clap::Args;
use peers::Peer;
use scene::SettleScene;
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `cargo xtask bench-peers`.
#[derive(Args, Debug)]
pub struct BenchPeersArgs {
    /// Only the 1,000 and 5,000 sphere scenes (a check of a few minutes).
    #[arg(long)]
    pub quick: bool,
    /// Print the runs as JSON (a list of runs) instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Scene sizes (overrides the default 1000,5000,20000 and --quick).
    #[arg(long, value_delimiter = ',')]
    pub sizes: Vec<usize>,
    /// Codes to run: liggghts, lammps, yade, dem-core, dem-core-independent (default: all). With dem-core on more
    /// than one worker, dem-core-independent is added: as many independent one-thread runs at once as workers, the
    /// host's ceiling for the speed-up, measured beside it.
    #[arg(long, value_delimiter = ',')]
    pub codes: Vec<String>,
    /// Worker counts (default 1,2).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 2])]
    pub threads: Vec<usize>,
    /// Repeats of every run.
    #[arg(long, default_value_t = 1)]
    pub repeats: usize,
    /// Read `cloud_N.txt` (x y z r) from this directory instead of generating the cloud.
    #[arg(long)]
    pub cloud_dir: Option<PathBuf>,
    /// Seed of the generated RSA cloud.
    #[arg(long, default_value_t = 12345)]
    pub seed: u64,
    /// A polydisperse variant of the scene: radii uniform in [q, 1] mm (q in [0.1, 1]; 1 is the benchmark).
    #[arg(long, default_value_t = 1.0)]
    pub radius_ratio: f64,
    /// The clump variant: every two spheres one rigid dimer (two r = 1 mm spheres 1 mm apart), on YADE and
    /// dem-core (the codes default to those two).
    #[arg(long)]
    pub clumps: bool,
    /// Override the settle segment's step count (default 10,000; 20,000 with --clumps).
    #[arg(long)]
    pub settle_steps: Option<u64>,
    /// Override the dense segment's step count (default 40,000 / 5,000 / 2,000 by N).
    #[arg(long)]
    pub dense_steps: Option<u64>,
    /// Directory for the run folders (default target/bench-peers).
    #[arg(long)]
    pub work_dir: Option<PathBuf>,
    /// Run nothing: print the tables of runs saved earlier with `--json` (one or more files).
    #[arg(long, num_args = 1..)]
    pub from_json: Vec<PathBuf>,
}

fn spheres() -> String {
    "spheres".into()
}

/// One run of one code.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Run {
    /// `liggghts`, `lammps`, `yade`, `dem-core`, or `dem-core-independent` (`threads` independent one-thread
    /// dem-core runs at once: the host's ceiling for `threads` workers).
    pub code: String,
    /// Workers (MPI ranks for LIGGGHTS/LAMMPS, threads for YADE and dem-core).
    pub threads: usize,
    /// Number of spheres.
    pub n: usize,
    /// `spheres`, or `dimers` (`--clumps`: n / 2 rigid two-sphere clumps).
    #[serde(default = "spheres")]
    pub scene: String,
    /// Repeat index.
    pub rep: usize,
    /// Steps of the settle segment.
    pub settle_steps: u64,
    /// Steps of the dense segment.
    pub dense_steps: u64,
    /// Loop wall time of the settle segment (s).
    pub settle_s: f64,
    /// Loop wall time of the dense segment (s).
    pub dense_s: f64,
    /// Particle-steps per second in the dense segment (the compared figure); for `dem-core-independent`, the
    /// sum over its independent one-thread runs.
    pub particle_steps_per_s: f64,
    /// Particle-steps per second in the settle segment.
    pub settle_particle_steps_per_s: f64,
    /// Solid fraction of the central box.
    pub packing_fraction: f64,
    /// Mean sphere-sphere coordination number.
    pub coordination_number: f64,
    /// Bed height (m).
    pub bed_height_m: f64,
    /// Largest overlap over the diameter.
    pub max_overlap_over_d: f64,
    /// 1-minute load average just before the run.
    pub load1_before: f64,
    /// Round trip of one cache line between two threads just before and just after the run (ns, median of
    /// five bursts; None on one core): on a virtual machine it tells where the host placed the two vCPUs (here
    /// ~80 ns when they share a last-level cache, 250-500 ns when they do not), which decides how much two
    /// workers that exchange data every step gain.
    #[serde(default)]
    pub core_round_trip_ns: Option<[f64; 2]>,
    /// CPU seconds the whole run used (all workers, start-up included).
    pub cpu_s: f64,
    /// CPU seconds of the dense segment (1-worker runs; None where not measurable).
    pub dense_cpu_s: Option<f64>,
    /// Particle-steps per CPU second in the dense segment (1-worker runs): less sensitive to the
    /// machine's load than the wall-clock figure, since time spent descheduled is not counted.
    pub particle_steps_per_cpu_s: Option<f64>,
    /// dem-core on several threads: per thread (the leader first), the share of the dense segment it spent
    /// waiting for the others (`Scene::crew_times`). Uneven shares on a host that slows one vCPU down show up
    /// here. None for the peers and on one thread.
    #[serde(default)]
    pub waiting_fraction: Option<Vec<f64>>,
}

/// The round trip of one cache line between two spinning threads (ns), the median of five bursts of 20,000;
/// None where there are fewer than two cores or a burst takes over half a second (the threads then share a
/// core).
pub fn core_round_trip_ns() -> Option<f64> {
    use std::sync::atomic::{AtomicU64, Ordering};
    #[repr(align(128))]
    struct Line(AtomicU64);
    const TRIPS: u64 = 20_000;
    if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
        return None;
    }
    let (ping, pong, quit) = (Line(AtomicU64::new(0)), Line(AtomicU64::new(0)), Line(AtomicU64::new(0)));
    let mut bursts = Vec::new();
    std::thread::scope(|s| {
        s.spawn(|| {
            let mut seen = 0;
            while quit.0.load(Ordering::Acquire) == 0 {
                let v = ping.0.load(Ordering::Acquire);
                if v != seen {
                    seen = v;
                    pong.0.store(v, Ordering::Release);
                } else {
                    std::hint::spin_loop();
                }
            }
        });
        let mut k = 0u64;
        'bursts: for _ in 0..5 {
            let t0 = std::time::Instant::now();
            for _ in 0..TRIPS {
                k += 1;
                ping.0.store(k, Ordering::Release);
                while pong.0.load(Ordering::Acquire) != k {
                    std::hint::spin_loop();
                    if t0.elapsed().as_secs_f64() > 0.5 {
                        break 'bursts;
                    }
                }
            }
            bursts.push(t0.elapsed().as_secs_f64() * 1e9 / TRIPS as f64);
        }
        quit.0.store(1, Ordering::Release);
    });
    (bursts.len() == 5).then(|| median(bursts))
}

fn load1() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

/// CPU seconds (user + system) of this process and of its waited-for children: the difference
/// around a run is the CPU time the run consumed, start-up included. A run whose wall time is far
/// above its CPU time per worker lost time to other processes.
fn cpu_s() -> f64 {
    peers::stat_cpu_s("/proc/self/stat", true)
}

/// A code of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Code {
    Peer(Peer),
    DemCore,
    /// `w` independent one-thread dem-core runs at once, one per worker (none for one worker): what the host
    /// gives `w` vCPUs that share nothing, the ceiling against which dem-core's `w`-thread speed-up is read.
    DemCoreIndependent,
}

impl Code {
    fn name(self) -> &'static str {
        match self {
            Code::Peer(p) => p.name(),
            Code::DemCore => "dem-core",
            Code::DemCoreIndependent => "dem-core-independent",
        }
    }
    fn parse(s: &str) -> Result<Self> {
        Ok(match s {
            "liggghts" => Code::Peer(Peer::Liggghts),
            "lammps" => Code::Peer(Peer::Lammps),
            "yade" => Code::Peer(Peer::Yade),
            "dem-core" | "dem_core" | "aggpack" => Code::DemCore,
            "dem-core-independent" => Code::DemCoreIndependent,
            _ => bail!("unknown code {s:?}: expected liggghts, lammps, yade, dem-core or dem-core-independent"),
        })
    }
}

/// Entry point of `cargo xtask bench-peers`.
pub fn bench_peers(a: BenchPeersArgs) -> Result<()> {
    if !a.from_json.is_empty() {
        let mut runs: Vec<Run> = Vec::new();
        for f in &a.from_json {
            let text = std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?;
            let mut v: Vec<Run> = serde_json::from_str(&text).with_context(|| format!("parsing {}", f.display()))?;
            runs.append(&mut v);
        }
        print!("{}", report(&runs));
        return Ok(());
    }
    let sizes = if !a.sizes.is_empty() {
        a.sizes.clone()
    } else if a.quick {
        vec![1000, 5000]
    } else {
        vec![1000, 5000, 20000]
    };
    let codes: Vec<Code> = if a.codes.is_empty() && a.clumps {
        vec![Code::Peer(Peer::Yade), Code::DemCore, Code::DemCoreIndependent]
    } else if a.codes.is_empty() {
        vec![
            Code::Peer(Peer::Liggghts),
            Code::Peer(Peer::Lammps),
            Code::Peer(Peer::Yade),
            Code::DemCore,
            Code::DemCoreIndependent,
        ]
    } else {
        let mut c: Vec<Code> = a.codes.iter().map(|s| Code::parse(s)).collect::<Result<_>>()?;
        // dem-core on several workers is read against the host's ceiling measured in the same invocation.
        if c.contains(&Code::DemCore) && !c.contains(&Code::DemCoreIndependent) && a.threads.iter().any(|&t| t > 1) {
            c.push(Code::DemCoreIndependent);
        }
        c
    };
    if a.threads.contains(&0) {
        bail!("--threads: worker counts must be positive");
    }
    let work = a.work_dir.clone().unwrap_or_else(|| crate::fixtures::workspace_root().join("target/bench-peers"));
    let mut runs: Vec<Run> = Vec::new();
    let mut skipped: Vec<String> = Vec::new();
    for &n in &sizes {
        let sc = match &a.cloud_dir {
            Some(_) if a.radius_ratio != 1.0 => bail!("--radius-ratio applies to generated clouds, not --cloud-dir"),
            _ if a.clumps && (a.cloud_dir.is_some() || a.radius_ratio != 1.0) => {
                bail!("--clumps generates its dimer cloud: it takes neither --cloud-dir nor --radius-ratio")
            }
            None if a.clumps => SettleScene::generate_dimers(n, a.seed)?,
            Some(d) => SettleScene::read_cloud(&d.join(format!("cloud_{n}.txt")))?,
            None => SettleScene::generate_polydisperse(n, a.seed, a.radius_ratio)?,
        };
        // The dimer cloud is 1.5 times as tall: twice the settle segment brings it to rest.
        let s1 = a.settle_steps.unwrap_or(if a.clumps { 2 * scene::SETTLE_STEPS } else { scene::SETTLE_STEPS });
        let s2 = a.dense_steps.unwrap_or_else(|| scene::dense_steps(n));
        if s1 == 0 || s2 == 0 {
            bail!("segment step counts must be positive (settle {s1}, dense {s2})");
        }
        {
            eprintln!(
                "scene N={n}: L={:.3} mm, H_box={:.2} mm, dt={:.4e} s, {s1}+{s2} steps, cloud {}",
                sc.box_side_m * 1e3,
                sc.box_height_m * 1e3,
                sc.dt_s,
                sc.origin
            );
        }
        for rep in 0..a.repeats {
            for &code in &codes {
                for &t in &a.threads {
                    if code == Code::DemCoreIndependent && t < 2 {
                        continue;
                    }
                    let tag = format!("{}-N{n}-t{t}-r{rep}", code.name());
                    let load = load1();
                    let rtt0 = core_round_trip_ns();
                    let cpu0 = cpu_s();
                    let result = match code {
                        Code::Peer(p) => {
                            if !p.available(t) {
                                let why = format!("{tag}: `{}` not on PATH (run scripts/install-peers.sh)", p.binary());
                                if !skipped.contains(&why) {
                                    skipped.push(why);
                                }
                                continue;
                            }
                            peers::run(p, &sc, t, s1, s2, &work.join(&tag))
                                .map(|r| (r.settle_s, r.dense_s, r.dense_cpu_s, r.final_spheres, None))
                        }
                        Code::DemCore => ours::run(&sc, t, s1, s2),
                        Code::DemCoreIndependent => ours::run_independent(&sc, t, s1, s2),
                    };
                    let (settle_s, dense_s, dense_cpu_s, fin, waiting_fraction) = match result {
                        Ok(r) => r,
                        Err(e) => {
                            eprintln!("{tag}: FAILED: {e:#}");
                            skipped.push(format!("{tag}: failed"));
                            continue;
                        }
                    };
                    let cpu = cpu_s() - cpu0;
                    let rtt = rtt0.zip(core_round_trip_ns()).map(|(a, b)| [a, b]);
                    let rep_ =
                        analysis::analyse(&fin, &sc.body, sc.box_side_m).with_context(|| format!("analysing {tag}"))?;
                    let run = Run {
                        code: code.name().to_string(),
                        threads: t,
                        n,
                        scene: if sc.body.is_empty() { "spheres" } else { "dimers" }.to_string(),
                        rep,
                        settle_steps: s1,
                        dense_steps: s2,
                        settle_s,
                        dense_s,
                        particle_steps_per_s: n as f64 * s2 as f64 / dense_s,
                        settle_particle_steps_per_s: n as f64 * s1 as f64 / settle_s,
                        packing_fraction: rep_.packing_fraction,
                        coordination_number: rep_.coordination_number,
                        bed_height_m: rep_.bed_height_m,
                        max_overlap_over_d: rep_.max_overlap_over_d,
                        load1_before: load,
                        core_round_trip_ns: rtt,
                        cpu_s: cpu,
                        dense_cpu_s,
                        particle_steps_per_cpu_s: dense_cpu_s.map(|c| n as f64 * s2 as f64 / c),
                        waiting_fraction,
                    };
                    {
                        eprintln!(
                            "  {tag:<22} dense {:>8.3} s  {:.3e} psps  settle {:>7.2} s  cpu {:>7.2} s  phi {:.4}  Z \
                                {:.3}  load {:.2}  rtt {}",
                            dense_s,
                            run.particle_steps_per_s,
                            settle_s,
                            cpu,
                            run.packing_fraction,
                            run.coordination_number,
                            load,
                            rtt_text(rtt)
                        );
                    }
                    runs.push(run);
                }
            }
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&runs)?);
    } else {
        print!("{}", report(&runs));
        for s in &skipped {
            println!("skipped: {s}");
        }
    }
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len();
    if m == 0 {
        f64::NAN
    } else if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    }
}

fn rtt_text(r: Option<[f64; 2]>) -> String {
    r.map_or("-".to_string(), |[a, b]| format!("{a:.0} / {b:.0}"))
}

/// The Markdown tables: every run, then dem-core's ratio to each peer (medians over repeats).
pub fn report(runs: &[Run]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n| N | scene | code | workers | rep | dense psps | per worker | dense psps per CPU-s | settle psps | \
            wall s / cpu s | phi_central | Z | load1 | core round trip ns (before / after) | waiting % per thread |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in runs {
        let _ = writeln!(
            s,
            concat!(
                "| {} | {} | {} | {} | {} | {:.3e} | {:.3e} | {} | {:.3e} | {:.1} / {:.1} | {:.4} | {:.3} | {:.2} | ",
                "{} | {} |"
            ),
            r.n,
            r.scene,
            r.code,
            r.threads,
            r.rep,
            r.particle_steps_per_s,
            r.particle_steps_per_s / r.threads as f64,
            r.particle_steps_per_cpu_s.map_or("-".to_string(), |v| format!("{v:.3e}")),
            r.settle_particle_steps_per_s,
            r.settle_s + r.dense_s,
            r.cpu_s,
            r.packing_fraction,
            r.coordination_number,
            r.load1_before,
            rtt_text(r.core_round_trip_ns),
            r.waiting_fraction.as_ref().map_or("-".to_string(), |w| {
                w.iter().map(|f| format!("{:.1}", 100.0 * f)).collect::<Vec<_>>().join(" / ")
            })
        );
    }
    let med = |code: &str, n: usize, t: usize| {
        median(
            runs.iter()
                .filter(|r| r.code == code && r.n == n && r.threads == t)
                .map(|r| r.particle_steps_per_s)
                .collect(),
        )
    };
    let mut keys: Vec<(usize, usize)> = runs.iter().map(|r| (r.n, r.threads)).collect();
    keys.sort();
    keys.dedup();
    let med_cpu = |code: &str, n: usize| {
        median(
            runs.iter()
                .filter(|r| r.code == code && r.n == n && r.threads == 1)
                .filter_map(|r| r.particle_steps_per_cpu_s)
                .collect(),
        )
    };
    if runs.iter().any(|r| r.code == "dem-core") {
        let _ = writeln!(
            s,
            "\nRatio of dem-core's dense particle-steps/s to each peer's (medians over repeats); for 1 worker the \
             ratio on the CPU-time basis follows in brackets."
        );
        let _ = writeln!(
            s,
            "\n| N | workers | dem-core psps | / liggghts | / lammps | / yade | dem-core speed-up vs 1 | host \
                ceiling: independent 1-thread runs vs 1 | dem-core's share of the ceiling |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for &(n, t) in &keys {
            let ours = med("dem-core", n, t);
            let ratio = |p: &str| {
                let v = ours / med(p, n, t);
                let c = med_cpu("dem-core", n) / med_cpu(p, n);
                match (v.is_finite(), t == 1 && c.is_finite()) {
                    (true, true) => format!("{v:.2} [{c:.2}]"),
                    (true, false) => format!("{v:.2}"),
                    _ => "-".into(),
                }
            };
            let su = ours / med("dem-core", n, 1);
            let indep = med("dem-core-independent", n, t);
            let ceiling = indep / med("dem-core", n, 1);
            let share = ours / indep;
            let fig = |v: f64| if t > 1 && v.is_finite() { format!("{v:.2}") } else { "-".into() };
            let _ = writeln!(
                s,
                "| {n} | {t} | {ours:.3e} | {} | {} | {} | {} | {} | {} |",
                ratio("liggghts"),
                ratio("lammps"),
                ratio("yade"),
                fig(su),
                fig(ceiling),
                fig(share)
            );
        }
    }
    s
}

pub mod ours;

#[cfg(test)]
mod tests {
    use super::*;

    fn run(code: &str, threads: usize, psps: f64, cpu: Option<f64>) -> Run {
        Run {
            code: code.into(),
            threads,
            n: 1000,
            scene: spheres(),
            rep: 0,
            settle_steps: 10,
            dense_steps: 10,
            settle_s: 1.0,
            dense_s: 1.0,
            particle_steps_per_s: psps,
            settle_particle_steps_per_s: psps,
            packing_fraction: 0.58,
            coordination_number: 4.1,
            bed_height_m: 0.02,
            max_overlap_over_d: 1e-3,
            load1_before: 1.0,
            core_round_trip_ns: Some([80.0, 300.0]),
            cpu_s: 1.0,
            dense_cpu_s: cpu.map(|c| 1e4 / c),
            particle_steps_per_cpu_s: cpu,
            waiting_fraction: (code == "dem-core" && threads == 2).then(|| vec![0.051, 0.183]),
        }
    }

    #[test]
    fn ratios_and_speed_up_in_the_report() {
        let runs = vec![
            run("liggghts", 1, 2e6, Some(4e6)),
            run("dem-core", 1, 3e6, Some(6e6)),
            run("liggghts", 2, 4e6, None),
            run("dem-core", 2, 5.4e6, None),
        ];
        let r = report(&runs);
        assert!(r.contains("| 1000 | 1 | 3.000e6 | 1.50 [1.50] | - | - | - | - | - |"), "{r}");
        // No independent runs: no ceiling.
        assert!(r.contains("| 1000 | 2 | 5.400e6 | 1.35 | - | - | 1.80 | - | - |"), "{r}");
        // With them: the ceiling (5.7e6 / 3e6) and dem-core's share of it (5.4e6 / 5.7e6).
        let mut with = runs.clone();
        with.push(run("dem-core-independent", 2, 5.7e6, None));
        let r2 = report(&with);
        assert!(r2.contains("| 1000 | 2 | 5.400e6 | 1.35 | - | - | 1.80 | 1.90 | 0.95 |"), "{r2}");
        assert!(r.contains("| 1.00 | 80 / 300 | - |"), "the round trips in the run table: {r}");
        assert!(r.contains("| 80 / 300 | 5.1 / 18.3 |"), "the waiting shares of dem-core on two threads: {r}");
        // The JSON form round-trips (what --from-json reads).
        let back: Vec<Run> = serde_json::from_str(&serde_json::to_string(&runs).unwrap()).unwrap();
        assert_eq!(back.len(), 4);
        assert_eq!(back[1].particle_steps_per_cpu_s, Some(6e6));
        assert_eq!(back[3].waiting_fraction, Some(vec![0.051, 0.183]));
        // Runs saved before the field existed still read.
        let old = serde_json::to_string(&runs[..1]).unwrap().replace(",\"waiting_fraction\":null", "");
        assert!(!old.contains("waiting_fraction"));
        assert_eq!(serde_json::from_str::<Vec<Run>>(&old).unwrap()[0].waiting_fraction, None);
    }

    #[test]
    fn median_of_even_and_odd_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        // The probe on the host that runs the test: a finite positive time where two cores can spin, none on one core.
        match (std::thread::available_parallelism().map_or(1, |n| n.get()), core_round_trip_ns()) {
            (1, r) => assert_eq!(r, None),
            (_, Some(ns)) => assert!(ns.is_finite() && ns > 0.0 && ns < 5e5, "{ns} ns"),
            (_, None) => {} // the threads shared a core for half a second (a loaded machine): no figure, by design
        }
        assert_eq!(median(vec![4.0, 1.0]), 2.5);
        assert!(median(vec![]).is_nan());
    }
}
