//! Scenes that cannot run are refused at build time with the spheres named, and a run that stops suggests a
//! time step that can help (or says that none will).

use dem_core::law::{FrictionlessLinear, HertzMindlin, LinearCoulomb};
use dem_core::{DemError, Material, SceneBuilder, SphereSpec, StopReason, Wall};

fn sphere(x: [f64; 3], v: [f64; 3], r: f64) -> SphereSpec {
    SphereSpec { pos_m: x, vel_m_s: v, radius_m: r, material: 0 }
}

#[test]
fn coincident_centres_are_refused_by_name_not_turned_into_nan() {
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    b.material(m);
    b.sphere(sphere([0.0, 0.0, 5e-3], [0.0; 3], 1e-3));
    b.sphere(sphere([5e-3, 0.0, 5e-3], [0.0; 3], 1e-3));
    b.sphere(sphere([5e-3, 0.0, 5e-3], [0.0; 3], 1e-3));
    b.dt_s(1e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).overlap_limit(2.0);
    let e = b.build(HertzMindlin::from_materials(&[m])).err().expect("refused");
    assert!(matches!(e, DemError::InitialOverlap { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("sphere 1") && msg.contains("sphere 2") && msg.contains("coincident"), "{msg}");
    assert!(!msg.contains("NaN"), "{msg}");
}

#[test]
fn a_thread_count_beyond_the_limit_is_refused() {
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    b.material(m);
    b.sphere(sphere([0.0, 0.0, 5e-3], [0.0; 3], 1e-3));
    b.dt_s(1e-6).gravity_m_s2([0.0; 3]).cundall_damping(0.0).threads(100_000);
    let e = b.build(HertzMindlin::from_materials(&[m])).err().expect("refused").to_string();
    assert!(e.contains("threads") && e.contains("100000"), "{e}");
}

/// A stiffness ratio k_t / k_n the critical step does not cover (above 1), or none at all, is refused by name at
/// build time, also when the law is made through the API rather than a scene file.
#[test]
fn a_tangential_stiffness_ratio_out_of_range_is_refused() {
    let m = Material::settle_benchmark();
    let build = |ratio: f64| {
        let mut b = SceneBuilder::new();
        b.material(m);
        b.sphere(sphere([0.0, 0.0, 5e-3], [0.0; 3], 1e-3));
        b.dt_s(1e-6).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
        b.build(LinearCoulomb::from_materials(&[m], ratio)).map(|_| ())
    };
    assert!(build(1.0).is_ok() && build(0.25).is_ok());
    for bad in [2.0, 0.0, -0.3, f64::NAN, f64::INFINITY] {
        let e = build(bad).err().unwrap_or_else(|| panic!("k_t / k_n = {bad} was accepted")).to_string();
        assert!(e.contains("kt_over_kn"), "{bad}: {e}");
    }
}

/// Run far above the stability limit (allowed on request), the stop suggests the admissible step, not half of
/// a step that is ten times too large.
#[test]
fn the_suggested_step_is_at_most_the_admissible_one() {
    let m = Material::settle_benchmark();
    let r = 1e-3;
    let mut b = SceneBuilder::new();
    b.material(m);
    b.sphere(sphere([0.0; 3], [0.5, 0.0, 0.0], r));
    b.sphere(sphere([2.0 * r + 1e-5, 0.0, 0.0], [-0.5, 0.0, 0.0], r));
    b.gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let law = FrictionlessLinear::from_materials(&[m]);
    let crit = b.critical_dt(&law).unwrap();
    b.dt_s(10.0 * crit.dt_s).allow_unsafe_dt(true);
    let mut sc = b.build(law).unwrap();
    let stop = sc.run(100_000).stop.expect("must stop");
    assert!(stop.suggested_dt_s <= crit.default_safety * crit.dt_s * (1.0 + 1e-12), "{stop:?} {crit:?}");
    assert!(stop.to_string().contains("try dt"), "{stop}");
}

/// A static overload at a stable step: the report says that a smaller step will not help.
#[test]
fn an_overload_at_a_stable_step_is_named_as_such() {
    let soft = Material { youngs_modulus_pa: 1e4, ..Material::settle_benchmark() };
    let mut b = SceneBuilder::new();
    b.material(soft);
    b.sphere(sphere([0.0, 0.0, 1e-3], [0.0; 3], 1e-3));
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    let law = HertzMindlin::from_materials(&[soft]);
    b.gravity_m_s2([0.0, 0.0, -9.81e3]).cundall_damping(0.0).overlap_limit(0.05);
    let crit = b.critical_dt(&law).unwrap();
    b.dt_s(0.5 * crit.default_safety * crit.dt_s);
    let mut sc = b.build(law).unwrap();
    let stop = sc.run(200_000).stop.expect("a 1e4 Pa sphere under 1000 g sinks past 5 % of its radius");
    assert!(matches!(stop.reason, StopReason::ExcessiveOverlap { .. }), "{stop}");
    let msg = stop.to_string();
    assert!(msg.contains("overloaded") && !msg.contains("try dt"), "{msg}");
}
