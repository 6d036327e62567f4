//! A small self-organising map (Kohonen 1990) for the classification of Table 4.11.
//!
//! Written by hand: the map is 40 lines, and no maintained Rust crate offers a seeded, dependency-light
//! SOM. Units sit on a `rows x cols` grid; training visits the samples in a seeded random order
//! (`rand_pcg::Pcg64`) for `epochs` passes with a learning rate and Gaussian neighbourhood radius that
//! decrease linearly to `lr_end` and `sigma_end`. Same data, parameters and seed give the same map.
//! The inputs should be normalised (the dissertation's four compaction parameters differ in scale by
//! 100x): use [`crate::stats::min_max_normalise`] per feature.

use crate::error::{finite, MixDesignError};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// Training parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SomParams {
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Passes over the data.
    pub epochs: usize,
    /// Initial learning rate.
    pub lr_start: f64,
    /// Final learning rate.
    pub lr_end: f64,
    /// Initial neighbourhood radius (grid units).
    pub sigma_start: f64,
    /// Final neighbourhood radius.
    pub sigma_end: f64,
    /// Seed of the Pcg64 generator.
    pub seed: u64,
}

impl Default for SomParams {
    fn default() -> Self {
        SomParams {
            rows: 1,
            cols: 4,
            epochs: 500,
            lr_start: 0.5,
            lr_end: 0.01,
            sigma_start: 1.5,
            sigma_end: 0.1,
            seed: 7,
        }
    }
}

/// A trained map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Som {
    /// Parameters used.
    pub params: SomParams,
    /// Weight vector of each unit, row-major.
    pub weights: Vec<Vec<f64>>,
}

impl Som {
    /// Trains a map on `data` (one row per sample, all of the same dimension).
    pub fn train(data: &[Vec<f64>], params: &SomParams) -> Result<Som, MixDesignError> {
        let units = params.rows * params.cols;
        if units == 0 || params.epochs == 0 {
            return Err(MixDesignError::InvalidParams("a SOM needs rows, cols and epochs >= 1".into()));
        }
        if data.len() < units {
            return Err(MixDesignError::TooFewPoints {
                what: format!("a SOM of {units} units"),
                needed: units,
                found: data.len(),
            });
        }
        let dim = data[0].len();
        for (i, row) in data.iter().enumerate() {
            if row.len() != dim {
                return Err(MixDesignError::LengthMismatch {
                    what: "SOM data",
                    left_name: "first sample",
                    left: dim,
                    right_name: "another sample",
                    right: row.len(),
                });
            }
            for &v in row {
                finite("feature", v, &format!("SOM sample {i}"))?;
            }
        }
        let mut rng = Pcg64::seed_from_u64(params.seed);
        // Initialise each unit at a distinct random sample.
        let mut idx: Vec<usize> = (0..data.len()).collect();
        idx.shuffle(&mut rng);
        let mut weights: Vec<Vec<f64>> = idx[..units].iter().map(|&i| data[i].clone()).collect();
        let total = params.epochs * data.len();
        let mut step = 0usize;
        for _ in 0..params.epochs {
            idx.shuffle(&mut rng);
            for &i in &idx {
                let t = step as f64 / total as f64;
                let lr = params.lr_start + (params.lr_end - params.lr_start) * t;
                let sigma = params.sigma_start + (params.sigma_end - params.sigma_start) * t;
                let b = best_unit(&weights, &data[i]);
                let (br, bc) = (b / params.cols, b % params.cols);
                for (u, w) in weights.iter_mut().enumerate() {
                    let (r, c) = (u / params.cols, u % params.cols);
                    let d2 = ((r as f64 - br as f64).powi(2) + (c as f64 - bc as f64).powi(2)) / (sigma * sigma);
                    let h = (-0.5 * d2).exp();
                    for (wk, xk) in w.iter_mut().zip(&data[i]) {
                        *wk += lr * h * (xk - *wk);
                    }
                }
                step += 1;
            }
            // A tiny jitter-free run; the generator is only used for order (keeps `rng` used deterministically).
            let _: u8 = rng.random();
        }
        Ok(Som { params: params.clone(), weights })
    }

    /// The best-matching unit (row-major index) of a sample.
    pub fn classify(&self, x: &[f64]) -> usize {
        best_unit(&self.weights, x)
    }
}

fn best_unit(weights: &[Vec<f64>], x: &[f64]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (u, w) in weights.iter().enumerate() {
        let d: f64 = w.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
        if d < best.1 {
            best = (u, d);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separates_clusters_deterministically() {
        let mut data = Vec::new();
        for k in 0..4 {
            for j in 0..5 {
                data.push(vec![k as f64 + 0.01 * j as f64, 2.0 * k as f64 - 0.01 * j as f64]);
            }
        }
        let p = SomParams::default();
        let a = Som::train(&data, &p).unwrap();
        let b = Som::train(&data, &p).unwrap();
        assert_eq!(a, b);
        for k in 0..4 {
            let u = a.classify(&data[5 * k]);
            for j in 1..5 {
                assert_eq!(a.classify(&data[5 * k + j]), u);
            }
        }
        let units: std::collections::BTreeSet<usize> = (0..4).map(|k| a.classify(&data[5 * k])).collect();
        assert_eq!(units.len(), 4);
        assert!(Som::train(&data[..2], &p).is_err());
        assert!(Som::train(&[vec![1.0], vec![f64::NAN], vec![0.0], vec![2.0]], &p).is_err());
    }
}
