//! The dissertation's Karhunen-Loeve route (Eq 5.5) and the fast spherical-harmonic route draw the
//! same random field, so their descriptor statistics agree within Monte Carlo error; and the
//! seed's qualitative trends (Section 5.3.1) hold.

use shape_gen::inverse::summarize;
use shape_gen::{Generator, Spectrum};

#[test]
fn karhunen_loeve_and_spherical_harmonic_descriptor_statistics_agree() {
    // Level 3 (642 vertices) and degree 12 keep the eigen-solve and 2 x 150 particles near a second.
    let s = Spectrum { max_degree: 12, ..Spectrum::new(0.15, 0.06, 0.02) };
    let n = 150;
    let kl = Generator::karhunen_loeve(&s, 3).unwrap();
    let sh = Generator::spherical_harmonic(&s, 3).unwrap();
    let a: Vec<_> = kl.population_with_descriptors(1, n).unwrap().into_iter().map(|(_, d)| d).collect();
    let b: Vec<_> = sh.population_with_descriptors(2, n).unwrap().into_iter().map(|(_, d)| d).collect();
    let (sa, sb) = (summarize(&a), summarize(&b));
    for k in 0..5 {
        // difference of two independent means: sd sqrt(2/n); 4 sigma
        let tol = 4.0 * (0.5 * (sa.sd[k].powi(2) + sb.sd[k].powi(2))).sqrt() * (2.0 / n as f64).sqrt();
        assert!(
            (sa.mean[k] - sb.mean[k]).abs() <= tol.max(1e-12),
            "descriptor {k}: KL {} vs SH {} (tol {tol})",
            sa.mean[k],
            sb.mean[k]
        );
        // spreads agree within 40 % (the sd of an sd estimate is ~ sd / sqrt(2n) = 6 %)
        assert!(
            (sa.sd[k] - sb.sd[k]).abs() <= 0.4 * sa.sd[k].max(sb.sd[k]) + 1e-12,
            "sd {k}: {} vs {}",
            sa.sd[k],
            sb.sd[k]
        );
    }
}

#[test]
fn seed_trends_d2_flattens_d8_roughens() {
    let mean = |s: Spectrum| {
        let g = Generator::spherical_harmonic(&Spectrum { max_degree: 16, ..s }, 3).unwrap();
        let d: Vec<_> = g.population_with_descriptors(3, 60).unwrap().into_iter().map(|(_, d)| d).collect();
        summarize(&d).mean
    };
    let base = mean(Spectrum::new(0.05, 0.02, 0.005));
    let d2 = mean(Spectrum::new(0.2, 0.02, 0.005));
    let d8 = mean(Spectrum::new(0.05, 0.02, 0.03));
    // D2 up: flatness and elongation down
    assert!(d2[0] < base[0] && d2[1] < base[1], "{base:?} {d2:?}");
    // D8 up: roundness and regularity down
    assert!(d8[2] < base[2] && d8[4] < base[4], "{base:?} {d8:?}");
}
