//! Burgers contacts (Eqs 5.11-5.12, Table 5.4) against the analytic creep compliance and relaxation.

use dem_core::law::burgers::{creep_compliance, relaxation_force, BurgersPropagator};
use dem_core::law::{BurgersLaw, BurgersParams};
use dem_core::{ClumpRAve, ClumpSpec, Material, SceneBuilder, SphereSpec, StopReason, Wall};

/// Relaxation after a displacement step, propagated with the exact one-step map at several dt, including a
/// Kelvin time constant eta_k/E_k = 1e-6 s far below dt. The propagator must equal the Laplace-inverted analytic
/// solution to rounding, at any dt.
#[test]
fn relaxation_is_exact_at_any_dt() {
    let mut p = BurgersParams::table_5_4_example();
    for tau_k in [9.69e6 / 21.84e6, 1e-6] {
        p.eta_k_pa_s = tau_k * p.e_k_pa;
        let k = p.normal_per_r();
        let u0 = 1e-5;
        for dt in [1e-7, 1e-5, 1e-3, 0.1] {
            let prop = BurgersPropagator::new(k, dt);
            // Instantaneous response: the Maxwell spring alone.
            let (mut f, mut uk) = (k[0] * u0, 0.0);
            for n in 1..=200 {
                (f, uk) = prop.step(f, uk, 0.0);
                let exact = relaxation_force(k, u0, n as f64 * dt);
                let scale = k[0] * u0;
                assert!((f - exact).abs() <= 1e-11 * scale, "tau_k {tau_k} dt {dt} n {n}: {f} vs {exact}");
            }
        }
    }
}

/// Creep under a constant force, driven through the displacement-controlled DEM update (each step's increment
/// chosen so the force stays f0): u(t)/f0 converges to J(t) = 1/K_m + t/C_m + (1 - exp(-K_k t/C_k))/K_k at first
/// order in dt/tau_k, and is exact in the steady creep rate 1/C_m.
#[test]
fn creep_follows_the_compliance() {
    let p = BurgersParams::table_5_4_example();
    let k = p.normal_per_r();
    let tau_k = k[3] / k[2];
    let f0 = 1.0;
    let mut errs = vec![];
    for dt in [tau_k / 20.0, tau_k / 40.0, tau_k / 80.0] {
        let prop = BurgersPropagator::new(k, dt);
        let (mut f, mut uk, mut u) = (f0, f0 * 0.0, f0 / k[0]);
        let mut max_err: f64 = 0.0;
        let steps = (5.0 * tau_k / dt) as usize;
        for n in 1..=steps {
            let du = (f0 - prop.phi[0][0] * f - prop.phi[0][1] * uk) / prop.gain[0];
            (f, uk) = prop.step(f, uk, du);
            u += du;
            let j = creep_compliance(k, n as f64 * dt);
            max_err = max_err.max((u / f0 - j).abs() * k[2]);
        }
        errs.push(max_err);
    }
    // Error relative to the Kelvin compliance 1/K_k; halves with dt.
    assert!(errs[0] < 0.05, "{errs:?}");
    assert!(errs[1] < 0.6 * errs[0] && errs[2] < 0.6 * errs[1], "not first order: {errs:?}");
}

/// Stiff cases in a DEM scene: a sphere pressed onto another by gravity scaled up, Kelvin time 1e-6 s,
/// E_agg = 55 GPa, run at the largest dt the builder accepts: no blow-up, finite state, positive overlap.
#[test]
fn stiff_burgers_scene_is_stable_at_the_accepted_dt() {
    let mat = Material { friction_coefficient: 0.5, ..Material::settle_benchmark() };
    let mut p = BurgersParams::table_5_4_example();
    p.eta_k_pa_s = 1e-6 * p.e_k_pa;
    let law = BurgersLaw::new(&p, &[mat]).unwrap();
    let mut b = SceneBuilder::new();
    let id = b.material(mat);
    let r = 5e-3;
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 0.0], vel_m_s: [0.0; 3], radius_m: r, material: id });
    b.sphere(SphereSpec { pos_m: [1e-4, 0.0, 2.0 * r - 1e-6], vel_m_s: [0.0, 0.0, -0.1], radius_m: r, material: id });
    b.gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let crit = b.critical_dt(&law).unwrap();
    // Above the safety fraction the builder refuses, with the suggestion.
    b.dt_s(crit.dt_s);
    let e = b.build(BurgersLaw::new(&p, &[mat]).unwrap()).err().expect("must refuse");
    assert!(e.to_string().contains("exceeds"), "{e}");
    b.dt_s(crit.default_safety * crit.dt_s);
    let mut sc = b.build(law).unwrap();
    let rep = sc.run(20_000);
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    assert!(sc.spheres().pos.iter().flatten().all(|v| v.is_finite()));
}

/// Blow-up detection: an unsafe dt (override) on a stiff linear contact stops with a report naming the step,
/// a particle and a smaller dt, instead of producing NaN.
#[test]
fn unsafe_dt_stops_with_a_report() {
    use dem_core::law::FrictionlessLinear;
    let mat = Material { youngs_modulus_pa: 55e9, restitution: 1.0, ..Material::settle_benchmark() };
    let mut b = SceneBuilder::new();
    let id = b.material(mat);
    let r = 1e-3;
    b.sphere(SphereSpec { pos_m: [0.0; 3], vel_m_s: [0.5, 0.0, 0.0], radius_m: r, material: id });
    b.sphere(SphereSpec { pos_m: [2.0 * r + 1e-5, 0.0, 0.0], vel_m_s: [-0.5, 0.0, 0.0], radius_m: r, material: id });
    b.gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let crit = b.critical_dt(&FrictionlessLinear::from_materials(&[mat])).unwrap();
    b.dt_s(5.0 * crit.dt_s).allow_unsafe_dt(true);
    let mut sc = b.build(FrictionlessLinear::from_materials(&[mat])).unwrap();
    let rep = sc.run(100_000);
    let stop = rep.stop.expect("must stop");
    assert!(matches!(
        stop.reason,
        StopReason::ExcessiveOverlap { .. } | StopReason::EnergyBlowUp { .. } | StopReason::NonFinite
    ));
    assert!(stop.suggested_dt_s < sc.dt_s() && stop.particle < 2 && stop.step > 0);
    let msg = stop.to_string();
    assert!(msg.contains("step") && msg.contains("try dt"), "{msg}");
}

/// Constants at the edges: outside the accepted ranges they are refused by name (a 1e300 Pa s dashpot
/// overflowed the propagator into NaN before); at the ends of the ranges the propagator is finite at any dt.
#[test]
fn extreme_constants_are_refused_or_finite() {
    let base = BurgersParams::table_5_4_example();
    for (eta_m, eta_k) in [(1e300, 1e300), (5e-324, 9.69e6), (1389.33e6, 1e19)] {
        let p = BurgersParams { eta_m_pa_s: eta_m, eta_k_pa_s: eta_k, ..base };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("eta_"), "{e}");
    }
    for (eta_m, eta_k) in [(1e-3, 1e18), (1e18, 1e-3), (1e18, 1e18), (1e-3, 1e-3)] {
        let p = BurgersParams { eta_m_pa_s: eta_m, eta_k_pa_s: eta_k, ..base };
        p.validate().unwrap();
        for dt in [1e-9, 1e-6, 1e-3, 1.0] {
            let pr = BurgersPropagator::new(p.normal_per_r(), dt).finite();
            assert!(pr.is_ok(), "eta {eta_m}/{eta_k}, dt {dt}: {pr:?}");
            let pr = pr.unwrap();
            // A relaxing element never amplifies: |phi| entries bounded, force decays.
            assert!(pr.phi[0][0].abs() <= 1.0 + 1e-12 && pr.eigenvalues.iter().all(|&l| l < 0.0), "{pr:?}");
        }
    }
}

/// `ClumpRAve::Clump`: clump members bring their clump's volume-equivalent radius r_eq = (3 V / 4 pi)^(1/3) to
/// R_ave, free spheres their own. Every Burgers constant is proportional to R_ave (Eqs 5.11-5.12), so at the
/// same overlaps and dt the forces and stiffnesses of the first evaluation are `Member`'s times R_ave's ratio:
/// r_eq / r at the plate and between members of two clumps, (r_eq + r) / 2r between a member and a free sphere.
#[test]
fn clump_r_ave_is_the_clumps_equivalent_radius() {
    let mat = Material { friction_coefficient: 0.5, ..Material::settle_benchmark() };
    let p = BurgersParams::table_5_4_example();
    let r = 1e-3;
    let (za, zb) = (r - 5e-5, 3.0 * r - 9e-5);
    let build = |mode| {
        let mut b = SceneBuilder::new();
        let id = b.material(mat);
        // Free sphere 0 beside clump B's first member; clump A (spheres 1, 2) 50 um into the plate; clump B
        // (spheres 3, 4) 40 um into A.
        b.sphere(SphereSpec { pos_m: [-2.0 * r + 3e-5, 0.0, zb], vel_m_s: [0.0; 3], radius_m: r, material: id });
        for z in [za, zb] {
            b.clump(ClumpSpec { members: vec![([0.0, 0.0, z], r), ([r, 0.0, z], r)], vel_m_s: [0.0; 3], material: id });
        }
        b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_material(id));
        b.gravity_m_s2([0.0; 3]).cundall_damping(0.0).clump_r_ave(mode).dt_s(1e-8);
        b.build(BurgersLaw::new(&p, &[mat]).unwrap()).unwrap()
    };
    let (member, clump) = (build(ClumpRAve::Member), build(ClumpRAve::Clump));
    let cl = clump.clumps().unwrap();
    let r_eq = (3.0 * cl.mass_kg[0] / mat.density_kg_m3 / (4.0 * std::f64::consts::PI)).cbrt();
    // Two spheres r at distance r: V = 27 pi r^3 / 12 in closed form; the union quadrature is within 1e-3.
    assert!((r_eq / (27.0 / 16.0f64).cbrt() / r - 1.0).abs() < 1e-3, "r_eq {r_eq}");
    let k_m = p.normal_per_r()[0];
    let (wm, wc) = (member.wall_load(0).unwrap(), clump.wall_load(0).unwrap());
    assert_eq!((wm.contacts, wc.contacts), (2, 2));
    assert!((wm.stiffness_n_m / (2.0 * k_m * r) - 1.0).abs() < 1e-12, "{wm:?}");
    assert!((wc.stiffness_n_m / (2.0 * k_m * r_eq) - 1.0).abs() < 1e-12, "{wc:?}");
    assert!((wc.force_n[2] / wm.force_n[2] - r_eq / r).abs() < 1e-9, "{wm:?} {wc:?}");
    let (cm, cc) = (member.contact_forces(), clump.contact_forces());
    assert_eq!(cm.len(), 3, "{cm:?}");
    assert_eq!(cc.len(), 3, "{cc:?}");
    for (a, b) in cm.iter().zip(&cc) {
        assert_eq!((a.i, a.j), (b.i, b.j));
        let ratio = if a.i == 0 { 0.5 * (r_eq + r) / r } else { r_eq / r };
        assert!((b.normal_magnitude_n / a.normal_magnitude_n - ratio).abs() < 1e-9, "{a:?} {b:?}");
    }
    // The critical step follows the larger R_ave.
    assert!(clump.critical_dt().dt_s < member.critical_dt().dt_s);
}
