//! The constrained Voronoi tessellation: cells whose volumes follow a target distribution.
//!
//! The dissertation (section 6.3.2, after Mollon & Zhao 2012) starts from a bounded tessellation
//! of random seeds, moves one random seed to a random position, recomputes the tessellation and
//! keeps the move when the distribution error falls, until the error reaches its target
//! ([`random_moves`]). Only the moved seed's cell and its old and new neighbours change, so each
//! trial recomputes about 30 cells, not all of them.
//!
//! The fast method ([`power_newton`]) gives every cell its target volume exactly: a power diagram
//! whose weights solve the semi-discrete optimal-transport problem (Aurenhammer, Hoffmann &
//! Aronov 1998, Algorithmica 20:61), by damped Newton steps (Kitagawa, Mérigot & Thibert 2019,
//! JEMS 21:2603) on `V_i(w) = t_i`, where the Jacobian is the weighted graph Laplacian
//! `dV_i/dw_j = -A_ij / (2 d_ij)` (A_ij the shared face area, d_ij the seed distance), solved
//! by preconditioned conjugate gradients; optional Lloyd steps (seeds to cell centroids) between
//! solves make the cells rounder (de Goes et al. 2012, "Blue noise through optimal transport").
//!
//! The published error measure is not given (notes-shape section 2); the default here is the
//! normalised Wasserstein-1 distance between the sorted cell volumes and the sorted targets,
//! `E = sum_i |v_(i) - t_(i)| / sum_i t_i`, which is 0 only for the exact distribution. The
//! two-sample Kolmogorov-Smirnov distance is offered as the alternative ([`DistributionError`]).

use crate::tessellate::{tessellate_with, validate_seeds, CellSummary, Neighbour, Power, Setup, Voronoi, Workspace};
use crate::{Domain, TessellationParams, VoronoiError};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use statrs::distribution::{ContinuousCDF, Normal};
use std::time::Instant;

/// The target cell volumes, sorted ascending, summing to the domain volume.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetVolumes {
    sorted: Vec<f64>,
}

impl TargetVolumes {
    /// Targets from given volumes (for example those implied by a gradation above the PCS),
    /// rescaled so that they sum to `domain_volume`. Refuses non-finite or non-positive entries.
    pub fn from_volumes(volumes: &[f64], domain_volume: f64) -> Result<Self, VoronoiError> {
        if volumes.is_empty() {
            return Err(VoronoiError::NoSeeds);
        }
        for (index, &value) in volumes.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(VoronoiError::InvalidTarget { index, value, reason: "must be finite and positive" });
            }
        }
        if !(domain_volume.is_finite() && domain_volume > 0.0) {
            return Err(VoronoiError::InvalidParameter {
                name: "domain_volume",
                value: domain_volume,
                reason: "must be finite and positive",
            });
        }
        let total: f64 = volumes.iter().sum();
        let mut sorted: Vec<f64> = volumes.iter().map(|v| v * domain_volume / total).collect();
        sorted.sort_unstable_by(f64::total_cmp);
        Ok(Self { sorted })
    }

    /// `n` volumes from a normal distribution with coefficient of variation `cv` (the
    /// dissertation's "normal volume distribution with COV 0.8"), as the quantiles
    /// `mean (1 + cv z_i)` at the mid-probabilities `(i + 1/2) / n`. A normal with a large `cv`
    /// puts mass at negative volumes (10.6 % for cv = 0.8), which no cell can have, and no
    /// distribution of positive volumes truncated from a normal reaches cv = 0.8 (the half-normal
    /// limit is 0.756). So the quantiles below `lower_fraction` of the mean are censored to
    /// `lower_fraction` of the mean (the reading of Packing2D's `LowerThreshold = 0.1`: cells that
    /// small carry no particle of interest), keeping the upper part of the normal exactly. The
    /// volumes are then rescaled to sum to `domain_volume`; the realised coefficient of variation
    /// is [`TargetVolumes::cv`] (0.676 for 2000 cells, cv = 0.8 and lower_fraction = 0.1).
    pub fn normal(n: usize, cv: f64, lower_fraction: f64, domain_volume: f64) -> Result<Self, VoronoiError> {
        if n == 0 {
            return Err(VoronoiError::NoSeeds);
        }
        if !(cv.is_finite() && cv >= 0.0) {
            return Err(VoronoiError::InvalidParameter { name: "cv", value: cv, reason: "must be finite and >= 0" });
        }
        if !(lower_fraction.is_finite() && lower_fraction > 0.0 && lower_fraction < 1.0) {
            return Err(VoronoiError::InvalidParameter {
                name: "lower_fraction",
                value: lower_fraction,
                reason: "must lie in (0, 1)",
            });
        }
        let std = Normal::new(0.0, 1.0).expect("the standard normal is valid");
        let v: Vec<f64> = (0..n)
            .map(|i| {
                let p = (i as f64 + 0.5) / n as f64;
                (1.0 + cv * std.inverse_cdf(p)).max(lower_fraction)
            })
            .collect();
        Self::from_volumes(&v, domain_volume)
    }

    /// The sorted volumes.
    pub fn as_slice(&self) -> &[f64] {
        &self.sorted
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// Always false (construction refuses an empty list).
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// The coefficient of variation of the targets (population standard deviation / mean).
    pub fn cv(&self) -> f64 {
        coefficient_of_variation(&self.sorted)
    }
}

/// Population coefficient of variation of a list of volumes.
pub fn coefficient_of_variation(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    var.sqrt() / mean
}

/// A distance between the distribution of cell volumes and the target distribution.
pub trait DistributionError: Sync {
    /// The error of `sorted_volumes` (ascending) against `target` (same length).
    fn error(&self, sorted_volumes: &[f64], target: &TargetVolumes) -> f64;
}

/// The normalised Wasserstein-1 distance `sum |v_(i) - t_(i)| / sum t_i` (the default).
#[derive(Clone, Copy, Debug, Default)]
pub struct Wasserstein;

impl DistributionError for Wasserstein {
    fn error(&self, sorted_volumes: &[f64], target: &TargetVolumes) -> f64 {
        let t = target.as_slice();
        let num: f64 = sorted_volumes.iter().zip(t).map(|(v, t)| (v - t).abs()).sum();
        num / t.iter().sum::<f64>()
    }
}

/// The two-sample Kolmogorov-Smirnov distance: the largest gap between the two empirical CDFs.
#[derive(Clone, Copy, Debug, Default)]
pub struct KolmogorovSmirnov;

impl DistributionError for KolmogorovSmirnov {
    fn error(&self, sorted_volumes: &[f64], target: &TargetVolumes) -> f64 {
        let (a, b) = (sorted_volumes, target.as_slice());
        let (na, nb) = (a.len() as f64, b.len() as f64);
        let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
        while i < a.len() && j < b.len() {
            let x = a[i].min(b[j]);
            while i < a.len() && a[i] <= x {
                i += 1;
            }
            while j < b.len() && b[j] <= x {
                j += 1;
            }
            d = d.max((i as f64 / na - j as f64 / nb).abs());
        }
        d
    }
}

/// One point of a convergence history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryPoint {
    /// Iteration (trial moves for [`random_moves`], Newton steps for [`power_newton`]).
    pub iteration: usize,
    /// The distribution error after it.
    pub error: f64,
    /// Seconds since the start.
    pub elapsed_s: f64,
}

/// The result of a constrained tessellation.
#[derive(Clone, Debug)]
pub struct CvtReport {
    /// The final seeds.
    pub seeds: Vec<[f64; 3]>,
    /// The power weights (all 0 for [`random_moves`]).
    pub weights: Vec<f64>,
    /// The final cells, in seed order.
    pub cells: Vec<CellSummary>,
    /// The final distribution error.
    pub error: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Accepted moves ([`random_moves`]) or accepted Newton steps.
    pub accepted: usize,
    /// Whether the target error was reached.
    pub converged: bool,
    /// Error against iteration and time (the first point is the start).
    pub history: Vec<HistoryPoint>,
    /// Total run time (seconds).
    pub elapsed_s: f64,
}

/// Parameters of [`random_moves`].
#[derive(Clone, Copy, Debug)]
pub struct RandomMoveParams {
    /// Stop when the error is at or below this.
    pub target_error: f64,
    /// Stop after this many trial moves, accepted or not (Packing2D's `NiterMax`).
    pub max_iterations: usize,
    /// Seed of the move generator.
    pub seed: u64,
    /// Record the history every this many trials (and at every accepted move below it).
    pub record_every: usize,
}

impl Default for RandomMoveParams {
    fn default() -> Self {
        Self { target_error: 0.1, max_iterations: 10_000, seed: 0, record_every: 100 }
    }
}

fn sorted_error<E: DistributionError>(volumes: &[f64], buf: &mut Vec<f64>, target: &TargetVolumes, metric: &E) -> f64 {
    buf.clear();
    buf.extend_from_slice(volumes);
    buf.sort_unstable_by(f64::total_cmp);
    metric.error(buf, target)
}

fn check_counts(seeds: &[[f64; 3]], target: &TargetVolumes) -> Result<(), VoronoiError> {
    if target.len() != seeds.len() {
        return Err(VoronoiError::LengthMismatch { what: "target volumes", got: target.len(), expected: seeds.len() });
    }
    Ok(())
}

/// The dissertation's constrained tessellation (section 6.3.2): repeatedly move one random seed
/// to a uniformly random position in the domain and keep the move if the distribution error
/// falls, until the error reaches `target_error` or `max_iterations` trials were made. The error
/// history is monotone non-increasing.
pub fn random_moves<E: DistributionError>(
    domain: &Domain,
    initial_seeds: &[[f64; 3]],
    target: &TargetVolumes,
    metric: &E,
    params: &RandomMoveParams,
    tess: &TessellationParams,
) -> Result<CvtReport, VoronoiError> {
    let start = Instant::now();
    check_counts(initial_seeds, target)?;
    if !(params.target_error.is_finite() && params.target_error >= 0.0) {
        // NaN would end the loop before the first move and report it as not converged, silently.
        return Err(VoronoiError::InvalidParameter {
            name: "target_error",
            value: params.target_error,
            reason: "must be finite and >= 0",
        });
    }
    validate_seeds(domain, initial_seeds, tess)?;
    let serial = TessellationParams { parallel: false, ..*tess };
    let mut seeds = initial_seeds.to_vec();
    let mut cells: Vec<CellSummary> = tessellate_with(domain, &seeds, &Voronoi, tess)?;
    let mut volumes: Vec<f64> = cells.iter().map(|c| c.volume).collect();
    let mut buf = Vec::with_capacity(seeds.len());
    let mut error = sorted_error(&volumes, &mut buf, target, metric);
    let mut history = vec![HistoryPoint { iteration: 0, error, elapsed_s: start.elapsed().as_secs_f64() }];
    let mut rng = Pcg64::seed_from_u64(params.seed);
    let mut ws = Workspace::default();
    let (mut accepted, mut iterations) = (0, 0);
    let mut trial_vol = volumes.clone();
    let mut affected: Vec<usize> = Vec::new();
    let mut new_cells: Vec<CellSummary> = Vec::new();
    let record_every = params.record_every.max(1);
    while error > params.target_error && iterations < params.max_iterations {
        iterations += 1;
        let k = rng.random_range(0..seeds.len());
        let old = seeds[k];
        seeds[k] = domain.random_seeds(1, &mut rng)[0];
        let setup = Setup::new(domain, &seeds, &serial)?;
        // The moved cell first: its new neighbours join the old ones.
        let moved: Result<CellSummary, _> = setup.cell(k, &Voronoi, &mut ws);
        let Ok(moved) = moved else {
            // A coincident or degenerate trial position: reject it.
            seeds[k] = old;
            continue;
        };
        affected.clear();
        affected.extend(cells[k].neighbours());
        affected.extend(moved.neighbours());
        affected.sort_unstable();
        affected.dedup();
        affected.retain(|&j| j != k);
        new_cells.clear();
        let mut failed = false;
        for &j in &affected {
            match setup.cell::<Voronoi, CellSummary>(j, &Voronoi, &mut ws) {
                Ok(c) => new_cells.push(c),
                Err(_) => {
                    failed = true;
                    break;
                }
            }
        }
        if failed {
            seeds[k] = old;
            continue;
        }
        trial_vol[k] = moved.volume;
        for c in &new_cells {
            trial_vol[c.seed] = c.volume;
        }
        let e = sorted_error(&trial_vol, &mut buf, target, metric);
        if e < error {
            error = e;
            accepted += 1;
            cells[k] = moved;
            for c in new_cells.drain(..) {
                let j = c.seed;
                cells[j] = c;
            }
            volumes.copy_from_slice(&trial_vol);
            history.push(HistoryPoint { iteration: iterations, error, elapsed_s: start.elapsed().as_secs_f64() });
        } else {
            seeds[k] = old;
            trial_vol.copy_from_slice(&volumes);
            if iterations % record_every == 0 {
                history.push(HistoryPoint { iteration: iterations, error, elapsed_s: start.elapsed().as_secs_f64() });
            }
        }
    }
    let n = seeds.len();
    Ok(CvtReport {
        seeds,
        weights: vec![0.0; n],
        cells,
        error,
        iterations,
        accepted,
        converged: error <= params.target_error,
        history,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

/// Parameters of [`power_newton`].
#[derive(Clone, Copy, Debug)]
pub struct PowerNewtonParams {
    /// Stop a weight solve when every cell is within this relative volume error of its target.
    pub volume_tolerance_rel: f64,
    /// Newton steps per weight solve, at most.
    pub max_newton_steps: usize,
    /// Lloyd steps (seeds moved to their cell centroids, weights re-solved); 0 for none.
    pub lloyd_steps: usize,
}

impl Default for PowerNewtonParams {
    fn default() -> Self {
        Self { volume_tolerance_rel: 1e-6, max_newton_steps: 50, lloyd_steps: 2 }
    }
}

/// Matrix-free preconditioned conjugate gradients on the graph Laplacian `L x = b`
/// (`b` with its mean removed, since constants are the null space). Returns `x` with mean 0.
fn solve_laplacian(rows: &[Vec<(usize, f64)>], diag: &[f64], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mean = b.iter().sum::<f64>() / n as f64;
    let b: Vec<f64> = b.iter().map(|v| v - mean).collect();
    let apply = |x: &[f64], out: &mut [f64]| {
        for i in 0..n {
            let mut s = diag[i] * x[i];
            for &(j, c) in &rows[i] {
                s -= c * x[j];
            }
            out[i] = s;
        }
    };
    let mut x = vec![0.0; n];
    let mut r = b.clone();
    let mut z: Vec<f64> = r.iter().zip(diag).map(|(r, d)| if *d > 0.0 { r / d } else { 0.0 }).collect();
    let mut p = z.clone();
    let mut ap = vec![0.0; n];
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    for _ in 0..(4 * n).max(100) {
        if r.iter().map(|v| v * v).sum::<f64>().sqrt() <= 1e-10 * b_norm {
            break;
        }
        apply(&p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = if diag[i] > 0.0 { r[i] / diag[i] } else { 0.0 };
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    let m = x.iter().sum::<f64>() / n as f64;
    x.iter().map(|v| v - m).collect()
}

fn max_rel_error(cells: &[CellSummary], t: &[f64]) -> f64 {
    cells.iter().zip(t).map(|(c, t)| (c.volume - t).abs() / t).fold(0.0, f64::max)
}

fn l1_gap(cells: &[CellSummary], t: &[f64]) -> f64 {
    cells.iter().zip(t).map(|(c, t)| (c.volume - t).abs()).sum()
}

/// The fast constrained tessellation: targets are assigned to the seeds by rank (the smallest
/// target to the smallest Voronoi cell), then power weights are solved by damped Newton steps
/// so that each cell gets its target volume, with `lloyd_steps` Lloyd steps in between. The
/// result is a power diagram (convex cells, like a Voronoi diagram, whose bisectors are shifted).
/// The history counts Newton steps (one full tessellation each).
pub fn power_newton<E: DistributionError>(
    domain: &Domain,
    initial_seeds: &[[f64; 3]],
    target: &TargetVolumes,
    metric: &E,
    params: &PowerNewtonParams,
    tess: &TessellationParams,
) -> Result<CvtReport, VoronoiError> {
    let start = Instant::now();
    check_counts(initial_seeds, target)?;
    if !(params.volume_tolerance_rel.is_finite() && params.volume_tolerance_rel > 0.0) {
        return Err(VoronoiError::InvalidParameter {
            name: "volume_tolerance_rel",
            value: params.volume_tolerance_rel,
            reason: "must be finite and positive",
        });
    }
    let n = initial_seeds.len();
    let mut seeds = initial_seeds.to_vec();
    let mut weights = vec![0.0; n];
    let mut cells: Vec<CellSummary> = tessellate_with(domain, &seeds, &Voronoi, tess)?;
    let mut buf = Vec::with_capacity(n);
    let vols = |c: &[CellSummary]| c.iter().map(|c| c.volume).collect::<Vec<f64>>();
    let mut error = sorted_error(&vols(&cells), &mut buf, target, metric);
    let mut history = vec![HistoryPoint { iteration: 0, error, elapsed_s: start.elapsed().as_secs_f64() }];
    // Rank assignment.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| cells[a].volume.total_cmp(&cells[b].volume));
    let mut t = vec![0.0; n];
    for (rank, &i) in order.iter().enumerate() {
        t[i] = target.as_slice()[rank];
    }
    let t_min = target.as_slice()[0];
    let (mut iterations, mut accepted) = (0, 0);
    for round in 0..=params.lloyd_steps {
        if round > 0 {
            for (s, c) in seeds.iter_mut().zip(&cells) {
                if c.volume > 0.0 {
                    *s = c.centroid;
                }
            }
            // Restart the weights from 0 (Voronoi cells of the centroids): the old weights with
            // the moved seeds can leave a cell empty, where the Jacobian row vanishes.
            weights.iter_mut().for_each(|w| *w = 0.0);
            cells = tessellate_with(domain, &seeds, &Voronoi, tess)?;
        }
        for _ in 0..params.max_newton_steps {
            if max_rel_error(&cells, &t) <= params.volume_tolerance_rel {
                break;
            }
            // The Jacobian: dV_i/dw_j = -A_ij / (2 d_ij).
            let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
            let mut diag = vec![0.0; n];
            for (i, c) in cells.iter().enumerate() {
                for &(nb, area) in &c.faces {
                    if let Neighbour::Seed(j) = nb {
                        let d = crate::clip::sub(seeds[j], seeds[i]);
                        let dist = crate::clip::dot(d, d).sqrt();
                        let coef = area / (2.0 * dist);
                        rows[i].push((j, coef));
                        diag[i] += coef;
                    }
                }
            }
            let g: Vec<f64> = cells.iter().zip(&t).map(|(c, t)| t - c.volume).collect();
            let dw = solve_laplacian(&rows, &diag, &g);
            let gap0 = l1_gap(&cells, &t);
            let min_allowed = 0.5 * t_min.min(cells.iter().map(|c| c.volume).fold(f64::INFINITY, f64::min));
            let mut alpha = 1.0;
            let mut stepped = false;
            while alpha > 1e-4 {
                let w: Vec<f64> = weights.iter().zip(&dw).map(|(w, d)| w + alpha * d).collect();
                let trial: Vec<CellSummary> = tessellate_with(domain, &seeds, &Power::new(&w)?, tess)?;
                iterations += 1;
                let ok =
                    trial.iter().all(|c| c.volume >= min_allowed) && l1_gap(&trial, &t) <= (1.0 - 0.5 * alpha) * gap0;
                if ok {
                    weights = w;
                    cells = trial;
                    stepped = true;
                    accepted += 1;
                    break;
                }
                alpha *= 0.5;
            }
            error = sorted_error(&vols(&cells), &mut buf, target, metric);
            history.push(HistoryPoint { iteration: iterations, error, elapsed_s: start.elapsed().as_secs_f64() });
            if !stepped {
                break;
            }
        }
    }
    let converged = max_rel_error(&cells, &t) <= params.volume_tolerance_rel;
    Ok(CvtReport {
        seeds,
        weights,
        cells,
        error,
        iterations,
        accepted,
        converged,
        history,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
