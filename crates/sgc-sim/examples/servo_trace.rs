//! Traces the ram servo step by step through the tilt ramp and the first gyrations (diagnostics):
//! `cargo run --release -p sgc-sim --example servo_trace -- SPEC.toml [every_steps]`.
use sgc_sim::compactor::Gyrator;
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: servo_trace SPEC.toml [every]")?;
    let every: u64 = std::env::args().nth(2).map_or(Ok(50), |s| s.parse())?;
    let spec = sgc_sim::SgcSpec::load(std::path::Path::new(&path))?;
    let mut g = Gyrator::<dem_core::law::LinearCoulomb>::prepare(&spec, &mut sgc_sim::Silent)?;
    let area = std::f64::consts::PI * (0.5e-3 * spec.mould.diameter_mm).powi(2);
    let f_t = spec.loading.pressure_kpa * 1e3 * area;
    let (mut sum, mut n, mut mn, mut mx) = (0.0, 0u64, f64::MAX, f64::MIN);
    let mut k = 0u64;
    println!("step t_gyr err_mean% err_min% err_max% contacts K_reported K_est h_mm");
    while g.gyrations_done() < spec.gyration.gyrations {
        g.step()?;
        k += 1;
        let l = g.scene().wall_load(1).unwrap_or_default();
        let e = l.force_n[2] / f_t - 1.0;
        sum += e;
        n += 1;
        mn = mn.min(e);
        mx = mx.max(e);
        if k.is_multiple_of(every) {
            let kest = l.contacts as f64 * 2.0 * spec.material.youngs_modulus_pa * 1e-3;
            println!(
                "{k} {:.3} {:.2} {:.2} {:.2} {} {:.3e} {:.3e} {:.4}",
                k as f64 * g.dt_s() / (2.0 / spec.gyration.kinematics.speedup),
                100.0 * sum / n as f64,
                100.0 * mn,
                100.0 * mx,
                l.contacts,
                l.stiffness_n_m,
                kest,
                g.height_m() * 1e3
            );
            (sum, n, mn, mx) = (0.0, 0, f64::MAX, f64::MIN);
        }
    }
    Ok(())
}
