//! The lane form of every shipped contact law gives the scalar form's bits, lane by lane: forces, powers,
//! stiffness and the updated history, for sticking, sliding, zero-shear and separated-velocity contacts
//! across two materials. The pair kernel evaluates contacts in lanes and everything else (wall contacts,
//! contact listings, energies) in the scalar form, so this is what keeps them the same.

use dem_core::law::lanes::{GeomLanes, LANES};
use dem_core::law::{
    BurgersLaw, BurgersParams, ContactGeom, ContactLaw, FrictionlessHertz, FrictionlessLinear, HertzMindlin,
    HertzMindlinRolling, LinearCoulomb,
};
use dem_core::Material;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn materials() -> [Material; 2] {
    let a = Material { rolling_friction: 0.05, ..Material::settle_benchmark() };
    let b = Material {
        youngs_modulus_pa: 5.5e10,
        poisson_ratio: 0.2,
        friction_coefficient: 0.4,
        restitution: 0.8,
        rolling_friction: 0.1,
        ..Material::settle_benchmark()
    };
    [a, b]
}

fn v3(rng: &mut Pcg64, s: f64) -> [f64; 3] {
    [rng.random_range(-s..s), rng.random_range(-s..s), rng.random_range(-s..s)]
}

fn geom(rng: &mut Pcg64, case: usize) -> ContactGeom {
    let mut en = v3(rng, 1.0);
    let n = (en[0] * en[0] + en[1] * en[1] + en[2] * en[2]).sqrt().max(1e-3);
    en = [en[0] / n, en[1] / n, en[2] / n];
    let (ri, rj) = (rng.random_range(1e-4..5e-3), rng.random_range(1e-4..5e-3));
    let radsum = ri + rj;
    let m = |r: f64| 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let (mi, mj) = (m(ri), m(rj));
    ContactGeom {
        en,
        overlap_m: rng.random_range(1e-9..0.05) * ri.min(rj),
        r_eff_m: ri * rj / radsum,
        r_ave_m: 0.5 * radsum,
        m_eff_kg: mi * mj / (mi + mj),
        vn: rng.random_range(-1.0..1.0),
        // Case 3: no tangential motion at all (zero shear on a fresh history).
        vtr: if case % 4 == 3 { [0.0; 3] } else { v3(rng, 1.0) },
        w_rel: v3(rng, 50.0),
        pair: rng.random_range(0..4usize),
    }
}

/// Runs `steps` evaluations of each lane group in both forms from the same histories and compares bits.
fn check<L: ContactLaw>(law: &L, dt: f64, seed: u64) -> usize {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut sliding_seen = 0;
    for group in 0..200 {
        let g: [ContactGeom; LANES] = std::array::from_fn(|l| geom(&mut rng, group * LANES + l));
        let gl = GeomLanes::from_lanes(&g);
        let mut h_scalar: [L::History; LANES] = [L::History::default(); LANES];
        let mut h_lanes = h_scalar;
        // Several steps on the same geometry build up shear until some lanes slide.
        for step in 0..6 {
            let dt_step = dt * (1.0 + step as f64) * 1e3;
            let out = law.interact_lanes(&gl, &mut h_lanes, dt_step);
            for l in 0..LANES {
                let o = law.interact(&g[l], &mut h_scalar[l], dt_step);
                let ol = out.lane(l);
                assert_eq!(o.normal_n.to_bits(), ol.normal_n.to_bits(), "normal, lane {l}");
                for c in 0..3 {
                    assert_eq!(o.tangential_n[c].to_bits(), ol.tangential_n[c].to_bits(), "tangential {c}");
                    assert_eq!(o.rolling_nm[c].to_bits(), ol.rolling_nm[c].to_bits(), "rolling {c}");
                }
                assert_eq!(o.damping_w.to_bits(), ol.damping_w.to_bits(), "damping power");
                assert_eq!(o.friction_w.to_bits(), ol.friction_w.to_bits(), "friction power");
                assert_eq!(o.stiffness_n_m.to_bits(), ol.stiffness_n_m.to_bits(), "stiffness");
                assert_eq!(h_scalar[l], h_lanes[l], "history, lane {l}");
                if o.friction_w != 0.0 {
                    sliding_seen += 1;
                }
                assert!(o.normal_n.is_finite() && o.tangential_n.iter().all(|v| v.is_finite()));
            }
        }
    }
    sliding_seen
}

#[test]
fn frictional_lane_laws_equal_the_scalar_laws_bitwise() {
    let m = materials();
    let dt = 1e-7;
    let slid = check(&HertzMindlin::from_materials(&m), dt, 1);
    assert!(slid > 100, "the sample must contain sliding contacts: {slid}");
    let slid = check(&LinearCoulomb::from_materials(&m, 2.0 / 7.0), dt, 2);
    assert!(slid > 100, "the sample must contain sliding contacts: {slid}");
}

#[test]
fn frictionless_lane_laws_equal_the_scalar_laws_bitwise() {
    let m = materials();
    assert_eq!(check(&FrictionlessHertz::from_materials(&m), 1e-7, 3), 0);
    assert_eq!(check(&FrictionlessLinear::from_materials(&m), 1e-7, 4), 0);
}

#[test]
fn laws_without_a_lane_form_fall_back_lane_by_lane() {
    let m = materials();
    check(&HertzMindlinRolling::from_materials(&m), 1e-7, 5);
    let mut law = BurgersLaw::new(&BurgersParams::table_5_4_example(), &m).unwrap();
    law.prepare(1e-7).unwrap();
    check(&law, 1e-7, 6);
}
