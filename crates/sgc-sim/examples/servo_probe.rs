//! Prints the per-gyration servo error of a compactor run: `cargo run --release -p sgc-sim --example servo_probe
//! -- SPEC.toml`. Used for the first-gyration servo figures of docs/PERFORMANCE.md (`## sgc-sim`).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: servo_probe SPEC.toml")?;
    let spec = sgc_sim::SgcSpec::load(std::path::Path::new(&path))?;
    let r = sgc_sim::run(&spec, &mut sgc_sim::Silent)?;
    println!("{}: loaded {:.4} mm, dt {:.3e} s, wall {:.1} s", r.name, r.loaded_height_mm, r.dt_s, r.wall_time_s);
    println!("{:>4} {:>10} {:>11} {:>10} {:>10} {:>9}", "N", "h mm", "mean err %", "max err %", "over %", "I_plate");
    for g in &r.gyrations {
        println!(
            "{:>4} {:>10.4} {:>11.3} {:>10.3} {:>10.3} {:>9.2e}",
            g.gyration,
            g.height_mm,
            100.0 * g.servo_mean_error,
            100.0 * g.servo_max_abs_error,
            100.0 * g.servo_max_overshoot,
            g.inertial_number_plate
        );
    }
    Ok(())
}
