//! dem-core on the settle scene: the same cloud, material, walls, dt and skin as the peers.
//!
//! Hertz-Mindlin with tangential history as LIGGGHTS formulates it ([`dem_core::law::HertzMindlin`]),
//! restitution 0.5, mu 0.7 sphere-sphere and sphere-wall, six plane walls with inward normals,
//! gravity -z, no Cundall damping, a 0.5 mm Verlet skin (the peers' `neighbor 0.0005 bin`).
//! In the dimer scene every pair of spheres of one body is a rigid clump (dem-core's union-volume mass
//! properties; YADE's `appendClumped` with its own union integration).
//! The two segments are timed with [`std::time::Instant`] around `Scene::run`, scene building
//! excluded (as the peers' start-up is).

use super::scene::{self, SettleScene};
use anyhow::{bail, Result};
use dem_core::law::HertzMindlin;
use dem_core::{ClumpSpec, ContactLaw, Material, Scene, SceneBuilder, Wall};
use std::time::Instant;

/// Verlet skin of every code in the benchmark (m): a quarter diameter.
pub const SKIN_M: f64 = 0.5e-3;

/// The scene's material as a dem-core [`Material`].
pub fn material() -> Material {
    Material {
        density_kg_m3: scene::DENSITY_KG_M3,
        youngs_modulus_pa: scene::YOUNGS_MODULUS_PA,
        poisson_ratio: scene::POISSON_RATIO,
        friction_coefficient: scene::FRICTION,
        restitution: scene::RESTITUTION,
        rolling_friction: 0.0,
    }
}

/// A builder holding the settle scene (cloud, six walls, gravity, dt, skin) on `threads` threads.
pub fn builder(sc: &SettleScene, threads: usize) -> SceneBuilder {
    let mut b = SceneBuilder::new();
    let m = b.material(material());
    b.dt_s(sc.dt_s).gravity_m_s2([0.0, 0.0, -scene::GRAVITY_M_S2]).cundall_damping(0.0).skin_m(SKIN_M).threads(threads);
    if sc.body.is_empty() {
        let cloud: Vec<[f64; 4]> = sc.centres_m.iter().zip(&sc.radii_m).map(|(p, &r)| [p[0], p[1], p[2], r]).collect();
        b.cloud(&cloud, m);
    } else {
        // The dimer scene: consecutive spheres of one body form a rigid clump (mass and inertia of the union).
        let mut k = 0;
        while k < sc.n {
            let end = (k..sc.n).find(|&j| sc.body[j] != sc.body[k]).unwrap_or(sc.n);
            let members = (k..end).map(|j| (sc.centres_m[j], sc.radii_m[j])).collect();
            b.clump(ClumpSpec { members, vel_m_s: [0.0; 3], material: m });
            k = end;
        }
    }
    let (l, h) = (sc.box_side_m, sc.box_height_m);
    for (point, normal) in [
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, h], [0.0, 0.0, -1.0]),
    ] {
        b.wall(Wall::plane(point, normal).with_material(m));
    }
    b
}

/// (settle s, dense s, dense CPU s, final spheres, per thread the share of the dense segment spent waiting for
/// the other threads: None on one thread).
pub type Segments = (f64, f64, Option<f64>, Vec<[f64; 4]>, Option<Vec<f64>>);

/// Runs both segments of a built scene. The dense segment's CPU time (user + system of this
/// process) is returned for 1-thread scenes.
pub fn run_segments<L: ContactLaw>(s: &mut Scene<L>, s1: u64, s2: u64) -> Result<Segments> {
    let t0 = Instant::now();
    let r1 = s.run(s1);
    let t1 = Instant::now();
    let c1 = super::peers::stat_cpu_s("/proc/self/stat", false);
    let w1 = s.crew_times().clone();
    let r2 = s.run(s2);
    let w2 = s.crew_times();
    let c2 = super::peers::stat_cpu_s("/proc/self/stat", false);
    let t2 = Instant::now();
    if let Some(stop) = r1.stop.or(r2.stop) {
        bail!("dem-core stopped: {stop:?}");
    }
    let sp = s.spheres();
    let fin = sp.pos.iter().zip(&sp.radius).map(|(p, r)| [p[0], p[1], p[2], *r]).collect();
    let cpu = (s.threads() == 1 && (c2 - c1).is_finite()).then_some(c2 - c1);
    let held = w2.held_s - w1.held_s;
    let waiting = (held > 0.0 && !w2.waited_s.is_empty()).then(|| {
        w2.waited_s.iter().enumerate().map(|(t, w)| (w - w1.waited_s.get(t).copied().unwrap_or(0.0)) / held).collect()
    });
    Ok(((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64(), cpu, fin, waiting))
}

/// Runs dem-core (Hertz-Mindlin) on the settle scene.
pub fn run(sc: &SettleScene, threads: usize, s1: u64, s2: u64) -> Result<Segments> {
    let law = HertzMindlin::from_materials(&[material()]);
    let mut s = builder(sc, threads).build(law)?;
    run_segments(&mut s, s1, s2)
}

/// `copies` independent one-thread dem-core runs of the settle scene at once, each on its own OS thread, their
/// settle and dense segments started together (a barrier before each). They share nothing but the host, so the
/// sum of their rates over one lone run's rate is what the host's vCPUs give work that never waits for another
/// thread: the ceiling for dem-core's speed-up on `copies` threads, measured in the same invocation. Returns the
/// segments as one run: the times are `1 / sum(1 / t_i)` (so that particle-steps per second is the sum of the
/// copies' rates), the final spheres those of the first copy (all copies compute the same bits).
pub fn run_independent(sc: &SettleScene, copies: usize, s1: u64, s2: u64) -> Result<Segments> {
    if copies < 2 {
        bail!("independent runs need at least two copies, got {copies}");
    }
    let mut scenes = (0..copies)
        .map(|_| builder(sc, 1).build(HertzMindlin::from_materials(&[material()])))
        .collect::<Result<Vec<_>, _>>()?;
    let gate = std::sync::Barrier::new(copies);
    let results: Vec<Result<(f64, f64)>> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter_mut()
            .map(|scene| {
                let gate = &gate;
                s.spawn(move || {
                    gate.wait();
                    let t0 = Instant::now();
                    let r1 = scene.run(s1);
                    let t1 = Instant::now();
                    gate.wait();
                    let t2 = Instant::now();
                    let r2 = scene.run(s2);
                    let t3 = Instant::now();
                    match r1.stop.or(r2.stop) {
                        Some(stop) => bail!("dem-core stopped: {stop:?}"),
                        None => Ok(((t1 - t0).as_secs_f64(), (t3 - t2).as_secs_f64())),
                    }
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or_else(|_| bail!("an independent run panicked"))).collect()
    });
    let times = results.into_iter().collect::<Result<Vec<_>>>()?;
    let harmonic = |f: fn(&(f64, f64)) -> f64| 1.0 / times.iter().map(|t| 1.0 / f(t)).sum::<f64>();
    let sp = scenes[0].spheres();
    let fin = sp.pos.iter().zip(&sp.radius).map(|(p, r)| [p[0], p[1], p[2], *r]).collect();
    Ok((harmonic(|t| t.0), harmonic(|t| t.1), None, fin, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn independent_runs_compute_what_one_run_computes() {
        let sc = SettleScene::generate(60, 7).unwrap();
        let (_, _, _, lone, _) = run(&sc, 1, 30, 20).unwrap();
        let (settle_s, dense_s, cpu, two, waiting) = run_independent(&sc, 2, 30, 20).unwrap();
        let bits = |v: &[[f64; 4]]| v.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&lone), bits(&two));
        assert!(settle_s > 0.0 && dense_s > 0.0 && settle_s.is_finite() && dense_s.is_finite());
        assert_eq!((cpu, waiting), (None, None));
        assert!(run_independent(&sc, 1, 30, 20).is_err());
    }
}
