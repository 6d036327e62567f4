//! `cargo xtask convergence dem`: the DEM time step against accuracy and wall time.
//!
//! Two problems, both with the settle benchmark's material (d = 2 mm, E = 5e7 Pa, nu 0.3, mu 0.7,
//! e = 0.5) and the Hertz-Mindlin law of the benchmark ([`dem_core::law::HertzMindlin`]):
//!
//! * **impact**: two equal spheres meet head-on at a relative speed of 1 m/s (no gravity, no walls).
//!   Outputs: the rebound relative speed (and the restitution it implies, set to 0.5), the peak
//!   contact force and the contact duration.
//! * **settle**: the 1,000-sphere settle scene of `cargo xtask bench-peers` (RSA cloud, seed 12345,
//!   six walls, gravity) for a fixed simulated time of 10,000 benchmark steps (0.118 s). Outputs: the
//!   solid fraction of the central box and the mean coordination number (the code-independent
//!   analysis of bench-peers), and the total vertical load on the floor.
//!
//! For each, dt runs over multiples of the benchmark step dt_b = 0.3 dt_Rayleigh (1/8 ... up to
//! the first dt at which the run stops on non-finite state, excessive overlap or energy growth:
//! the stability limit, reported as such). The error of each output is taken against a reference
//! run at dt_b / 64, and printed next to the wall time of the run. The settle outputs are those of
//! a chaotic many-body trajectory: their "error" is dominated by trajectory divergence and falls
//! to a statistical floor (the spread between codes in bench-peers) rather than to zero.

use crate::bench_peers::{analysis, ours, scene};
use anyhow::{Context, Result};
use clap::Args;
use dem_core::law::HertzMindlin;
use dem_core::{Material, SceneBuilder};
use serde::Serialize;
use std::time::Instant;

/// Arguments of `cargo xtask convergence dem`.
#[derive(Args, Debug)]
pub struct DemArgs {
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Impact only (seconds instead of minutes).
    #[arg(long)]
    pub impact_only: bool,
    /// Threads of the settle runs (results do not depend on it, only the wall time).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

/// Multiples of the benchmark step tried, in order; the sweep ends at the first unstable one.
const DT_FACTORS: [f64; 13] = [0.125, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 12.0];
/// The reference step is dt_b / REFERENCE_DIVISOR.
const REFERENCE_DIVISOR: f64 = 64.0;
/// Relative approach speed of the impact (m/s).
const IMPACT_SPEED_M_S: f64 = 1.0;

/// Outcome of one impact run.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactRun {
    /// Time step (s).
    pub dt_s: f64,
    /// dt over the benchmark step.
    pub dt_over_benchmark: f64,
    /// Rebound relative speed (m/s).
    pub rebound_speed_m_s: f64,
    /// Peak contact force (N).
    pub peak_force_n: f64,
    /// Contact duration (s).
    pub contact_time_s: f64,
    /// Steps run.
    pub steps: u64,
    /// Wall time (s).
    pub wall_s: f64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

/// Outcome of one settle run.
#[derive(Debug, Clone, Serialize)]
pub struct SettleRun {
    /// Time step (s).
    pub dt_s: f64,
    /// dt over the benchmark step.
    pub dt_over_benchmark: f64,
    /// Solid fraction of the central box.
    pub packing_fraction: f64,
    /// Mean coordination number.
    pub coordination_number: f64,
    /// Vertical load on the floor (N, upward positive).
    pub floor_load_n: f64,
    /// Steps run.
    pub steps: u64,
    /// Wall time (s).
    pub wall_s: f64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

fn material() -> Material {
    ours::material()
}

/// Two spheres meeting head-on; runs until they separate.
pub fn impact(dt_s: f64, dt_b: f64) -> Result<ImpactRun> {
    let r = scene::DIAMETER_M / 2.0;
    let mut b = SceneBuilder::new();
    let m = b.material(material());
    b.dt_s(dt_s).gravity_m_s2([0.0; 3]).cundall_damping(0.0).allow_unsafe_dt(true);
    let v = 0.5 * IMPACT_SPEED_M_S;
    b.sphere(dem_core::SphereSpec { pos_m: [-r, 0.0, 0.0], vel_m_s: [v, 0.0, 0.0], radius_m: r, material: m });
    b.sphere(dem_core::SphereSpec { pos_m: [r, 0.0, 0.0], vel_m_s: [-v, 0.0, 0.0], radius_m: r, material: m });
    let mut s = b.build(HertzMindlin::from_materials(&[material()]))?;
    // Contact ends well within 20 elastic Hertz durations (1.1e-4 s at 1 m/s).
    let max_steps = ((20.0 * 1.1e-4 / dt_s).ceil() as u64).max(50);
    let t0 = Instant::now();
    let (mut peak, mut in_contact, mut touched, mut steps, mut stopped) = (0.0f64, 0u64, false, 0u64, None);
    while steps < max_steps {
        let rep = s.step();
        steps += 1;
        if let Some(st) = rep.stop {
            stopped = Some(format!("{:?} at step {}", st.reason, st.step));
            break;
        }
        let f = s.spheres().force[0];
        peak = peak.max((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt());
        if rep.contacts > 0 {
            touched = true;
            in_contact += 1;
        } else if touched {
            break;
        }
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let vel = &s.spheres().vel;
    Ok(ImpactRun {
        dt_s,
        dt_over_benchmark: dt_s / dt_b,
        rebound_speed_m_s: vel[1][0] - vel[0][0],
        peak_force_n: peak,
        contact_time_s: in_contact as f64 * dt_s,
        steps,
        wall_s,
        stopped,
    })
}

/// The 1,000-sphere settle scene for `sim_time_s` of simulated time.
pub fn settle(sc: &scene::SettleScene, dt_s: f64, dt_b: f64, sim_time_s: f64, threads: usize) -> Result<SettleRun> {
    let mut b = ours::builder(sc, threads);
    b.dt_s(dt_s).allow_unsafe_dt(true);
    let mut s = b.build(HertzMindlin::from_materials(&[material()]))?;
    let steps = (sim_time_s / dt_s).round() as u64;
    let t0 = Instant::now();
    let rep = s.run(steps);
    let wall_s = t0.elapsed().as_secs_f64();
    let stopped = rep.stop.map(|st| format!("{:?} at step {}", st.reason, st.step));
    let sp = s.spheres();
    let fin: Vec<[f64; 4]> = sp.pos.iter().zip(&sp.radius).map(|(p, r)| [p[0], p[1], p[2], *r]).collect();
    let (phi, z) = match analysis::analyse(&fin, &sc.body, sc.box_side_m) {
        Ok(a) if stopped.is_none() => (a.packing_fraction, a.coordination_number),
        _ => (f64::NAN, f64::NAN),
    };
    // Wall 4 is the floor (see `ours::builder`); its load is the force the spheres exert on it.
    let floor_load_n = s.wall_load(4).map_or(f64::NAN, |l| -l.force_n[2]);
    Ok(SettleRun {
        dt_s,
        dt_over_benchmark: dt_s / dt_b,
        packing_fraction: phi,
        coordination_number: z,
        floor_load_n,
        steps: rep.step,
        wall_s,
        stopped,
    })
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Spread of the settle outputs over initial clouds (the noise floor of the settle "errors").
#[derive(Debug, Clone, Serialize)]
pub struct SeedSpread {
    /// Seeds used.
    pub seeds: Vec<u64>,
    /// Sample standard deviation of the packing fraction.
    pub packing_fraction_std: f64,
    /// Sample standard deviation of the coordination number.
    pub coordination_number_std: f64,
    /// Sample standard deviation of the floor load over its mean.
    pub floor_load_rel_std: f64,
}

fn std_dev(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt()
}

/// Everything the study prints.
#[derive(Debug, Serialize)]
pub struct Study {
    /// Benchmark step 0.3 dt_Rayleigh (s).
    pub benchmark_dt_s: f64,
    /// Rayleigh step (s).
    pub rayleigh_dt_s: f64,
    /// Impact reference at dt_b / 64.
    pub impact_reference: ImpactRun,
    /// Impact sweep.
    pub impact: Vec<ImpactRun>,
    /// Settle reference at dt_b / 64.
    pub settle_reference: Option<SettleRun>,
    /// Settle sweep.
    pub settle: Vec<SettleRun>,
    /// The statistical floor: the same settle at dt_b from RSA clouds of other seeds
    /// (standard deviation of phi and Z over them, and the seeds' runs).
    pub seed_spread: Option<SeedSpread>,
    /// 1-minute load average at the start.
    pub load1: f64,
}

/// Entry point.
pub fn run(a: DemArgs) -> Result<()> {
    let load1 = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN);
    let dt_r = scene::rayleigh_dt_s(
        scene::DIAMETER_M / 2.0,
        scene::DENSITY_KG_M3,
        scene::YOUNGS_MODULUS_PA,
        scene::POISSON_RATIO,
    );
    let dt_b = scene::DT_FRACTION_OF_RAYLEIGH * dt_r;
    let impact_reference = impact(dt_b / REFERENCE_DIVISOR, dt_b).context("impact reference")?;
    let mut imp = Vec::new();
    for f in DT_FACTORS {
        let r = impact(f * dt_b, dt_b)?;
        let unstable = r.stopped.is_some() || !r.rebound_speed_m_s.is_finite();
        imp.push(r);
        if unstable {
            break;
        }
    }
    let (mut settle_reference, mut set, mut seed_spread) = (None, Vec::new(), None);
    if !a.impact_only {
        let sc = scene::SettleScene::generate(1000, 12345)?;
        let sim_time = scene::SETTLE_STEPS as f64 * dt_b;
        let reference = settle(&sc, dt_b / REFERENCE_DIVISOR, dt_b, sim_time, a.threads).context("settle reference")?;
        if !a.json {
            eprintln!("settle reference: {:.1} s wall, phi {:.4}", reference.wall_s, reference.packing_fraction);
        }
        settle_reference = Some(reference);
        for f in DT_FACTORS {
            let r = settle(&sc, f * dt_b, dt_b, sim_time, a.threads)?;
            if !a.json {
                eprintln!("settle dt = {f} dt_b: {:.1} s wall, phi {:.4}", r.wall_s, r.packing_fraction);
            }
            let unstable = r.stopped.is_some() || !r.packing_fraction.is_finite();
            set.push(r);
            if unstable {
                break;
            }
        }
        let seeds: Vec<u64> = (1..=5).collect();
        let mut runs = Vec::new();
        for &seed in &seeds {
            let sc = scene::SettleScene::generate(1000, seed)?;
            runs.push(settle(&sc, dt_b, dt_b, sim_time, a.threads)?);
        }
        let col = |f: fn(&SettleRun) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
        let loads = col(|r| r.floor_load_n);
        let mean_load = loads.iter().sum::<f64>() / loads.len() as f64;
        seed_spread = Some(SeedSpread {
            seeds,
            packing_fraction_std: std_dev(&col(|r| r.packing_fraction)),
            coordination_number_std: std_dev(&col(|r| r.coordination_number)),
            floor_load_rel_std: std_dev(&loads) / mean_load,
        });
    }
    let study = Study {
        benchmark_dt_s: dt_b,
        rayleigh_dt_s: dt_r,
        impact_reference,
        impact: imp,
        settle_reference,
        settle: set,
        seed_spread,
        load1,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&study)?);
    } else {
        print!("{}", report(&study));
    }
    Ok(())
}

/// The Markdown tables of the study.
pub fn report(s: &Study) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let ir = &s.impact_reference;
    let _ = writeln!(
        o,
        "\nImpact (two spheres, 1 m/s head-on). Reference dt_b/64 = {:.3e} s: rebound {:.6} m/s (e = {:.5}), \
         peak force {:.6e} N, contact {:.4e} s. dt_b = {:.4e} s = 0.3 dt_Rayleigh. load1 {:.2}",
        ir.dt_s,
        ir.rebound_speed_m_s,
        ir.rebound_speed_m_s / IMPACT_SPEED_M_S,
        ir.peak_force_n,
        ir.contact_time_s,
        s.benchmark_dt_s,
        s.load1
    );
    let _ = writeln!(
        o,
        "\n| dt / dt_b | dt (s) | steps | wall (s) | rebound err | e err vs 0.5 | peak force err | \
        contact time err | stop |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|");
    for r in &s.impact {
        let _ = writeln!(
            o,
            "| {:.3} | {:.3e} | {} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {} |",
            r.dt_over_benchmark,
            r.dt_s,
            r.steps,
            r.wall_s,
            rel(r.rebound_speed_m_s, ir.rebound_speed_m_s),
            rel(r.rebound_speed_m_s / IMPACT_SPEED_M_S, scene::RESTITUTION),
            rel(r.peak_force_n, ir.peak_force_n),
            rel(r.contact_time_s, ir.contact_time_s),
            r.stopped.as_deref().unwrap_or("-")
        );
    }
    if let Some(sr) = &s.settle_reference {
        let _ = writeln!(
            o,
            "\nSettle (1,000 spheres, {:.4} s simulated). Reference dt_b/64: phi {:.4}, Z {:.3}, floor load {:.4e} N, \
             wall {:.1} s.",
            sr.steps as f64 * sr.dt_s,
            sr.packing_fraction,
            sr.coordination_number,
            sr.floor_load_n,
            sr.wall_s
        );
        let _ = writeln!(
            o,
            "\n| dt / dt_b | dt (s) | steps | wall (s) | phi | phi err (abs) | Z err (abs) | floor load err | stop |"
        );
        let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|");
        for r in &s.settle {
            let _ = writeln!(
                o,
                "| {:.3} | {:.3e} | {} | {:.2} | {:.4} | {:.4} | {:.3} | {:.2e} | {} |",
                r.dt_over_benchmark,
                r.dt_s,
                r.steps,
                r.wall_s,
                r.packing_fraction,
                (r.packing_fraction - sr.packing_fraction).abs(),
                (r.coordination_number - sr.coordination_number).abs(),
                rel(r.floor_load_n, sr.floor_load_n),
                r.stopped.as_deref().unwrap_or("-")
            );
        }
    }
    if let Some(sp) = &s.seed_spread {
        let _ = writeln!(
            o,
            "\nNoise floor of the settle outputs: over RSA seeds {:?} at dt_b, std(phi) = {:.4}, std(Z) = {:.3}, \
             std(floor load)/mean = {:.2e}. Settle errors at or below these are trajectory divergence, not dt error.",
            sp.seeds, sp.packing_fraction_std, sp.coordination_number_std, sp.floor_load_rel_std
        );
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dt_b() -> f64 {
        scene::DT_FRACTION_OF_RAYLEIGH
            * scene::rayleigh_dt_s(
                scene::DIAMETER_M / 2.0,
                scene::DENSITY_KG_M3,
                scene::YOUNGS_MODULUS_PA,
                scene::POISSON_RATIO,
            )
    }

    #[test]
    fn impact_converges_to_the_set_restitution() {
        let b = dt_b();
        let fine = impact(b / 8.0, b).unwrap();
        assert!(fine.stopped.is_none());
        // LIGGGHTS's Hertz damping gives e = 0.5 up to the O(dt) integration error: 1 % at dt_b / 8.
        assert!((fine.rebound_speed_m_s / IMPACT_SPEED_M_S - scene::RESTITUTION).abs() < 0.01 * scene::RESTITUTION);
        let coarse = impact(b, b).unwrap();
        assert!(
            (coarse.rebound_speed_m_s - fine.rebound_speed_m_s).abs()
                > (fine.rebound_speed_m_s - scene::RESTITUTION * IMPACT_SPEED_M_S).abs()
        );
    }

    #[test]
    fn impact_far_above_the_stability_limit_is_reported_not_silent() {
        let b = dt_b();
        // At 4 dt_b (1.2 dt_Rayleigh) the contact spans 2 steps and the engine stops on energy growth.
        let r = impact(4.0 * b, b).unwrap();
        assert!(r.stopped.as_deref().is_some_and(|s| s.contains("EnergyBlowUp")), "{r:?}");
    }

    #[test]
    fn spread_of_a_sample() {
        assert!((std_dev(&[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-15);
    }
}
