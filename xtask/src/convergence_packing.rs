//! `cargo xtask convergence packing`: error of the continuous linear-mixture model against run
//! time as the quadrature grows, over the 25 Vavrik mixtures (Table 2.3 inputs).
//!
//! Two discretisations of Eq 2.15 are compared with one converged reference (Gauss-Legendre, 96
//! points per panel): the crate's panelled Gauss-Legendre rule at q points per panel, and the
//! log-bin discretisation notes-ch2 used (n bins through the discrete model without D term).
//! Reported: the largest and mean absolute error of the predictive VMA (points) over the 25
//! mixtures, and the wall time for all 25.

use crate::tables::packing::{model, vavrik};
use anyhow::Result;
use packing_analytic::{
    linear_mixture_model, ContinuousModel, ContinuousOptions, LinearMixtureOptions, Mixture, MixtureOptions, V0Reading,
};
use std::time::Instant;

/// Options of the packing convergence study.
#[derive(clap::Args, Debug, Default)]
pub struct PackingArgs {
    /// Use the literal Eq 2.15 V0 (not divided by W) instead of the Yu-Standish normalisation.
    #[arg(long)]
    pub literal_v0: bool,
}

fn with_points(m: &ContinuousModel, q: usize) -> Result<ContinuousModel> {
    Ok(ContinuousModel::new(
        m.distribution(),
        m.initial_packing(),
        ContinuousOptions { points_per_panel: q, ..*m.options() },
    )?)
}

/// Runs the study and prints the table.
pub fn run(a: PackingArgs) -> Result<()> {
    let v0 = if a.literal_v0 { V0Reading::LiteralEq215 } else { V0Reading::Normalised };
    let mixes = vavrik()?;
    let base: Vec<ContinuousModel> = mixes.iter().map(|m| model(m, v0)).collect::<Result<_>>()?;
    let reference: Vec<f64> =
        base.iter().map(|m| Ok(100.0 * with_points(m, 96)?.predictive()?.porosity)).collect::<Result<_>>()?;
    println!("continuous linear-mixture model, 25 Vavrik mixtures, V0 {v0:?}; reference: Gauss-Legendre q = 96");
    println!("predictive VMA error (points) against the reference, and wall time for all 25 mixtures\n");
    println!("| method | knob | max abs err (VMA points) | mean abs err | time for 25 (s) |");
    println!("|---|---|---|---|---|");
    for q in [1usize, 2, 3, 4, 6, 8, 12, 16, 24, 32] {
        let t0 = Instant::now();
        let got: Vec<f64> =
            base.iter().map(|m| Ok(100.0 * with_points(m, q)?.predictive()?.porosity)).collect::<Result<_>>()?;
        let secs = t0.elapsed().as_secs_f64();
        let (mx, mn) = errs(&got, &reference);
        println!("| Gauss-Legendre per panel | q = {q} | {mx:.3e} | {mn:.3e} | {secs:.4} |");
    }
    let opts = LinearMixtureOptions {
        mixture: MixtureOptions { include_d_term: false, ..MixtureOptions::default() },
        v0,
        ..LinearMixtureOptions::default()
    };
    for n in [15usize, 30, 60, 120, 240, 480] {
        let t0 = Instant::now();
        let got: Vec<f64> = base
            .iter()
            .map(|m| {
                let mix = Mixture::new(&m.to_bins(n))?;
                Ok(100.0 * linear_mixture_model(&mix, &opts)?.porosity)
            })
            .collect::<Result<_>>()?;
        let secs = t0.elapsed().as_secs_f64();
        let (mx, mn) = errs(&got, &reference);
        println!("| log bins, discrete model | n = {n} | {mx:.3e} | {mn:.3e} | {secs:.4} |");
    }
    Ok(())
}

fn errs(a: &[f64], b: &[f64]) -> (f64, f64) {
    let e: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect();
    (e.iter().cloned().fold(0.0, f64::max), e.iter().sum::<f64>() / e.len() as f64)
}
