//! Code-independent analysis of a final configuration: mean coordination number and the solid
//! fraction of a central box, computed the same way for every code from its `x y z r` output.
//!
//! * Z: mean number of sphere-sphere contacts per sphere, a contact being a pair with
//!   |x_i - x_j| < r_i + r_j (overlap > 0); walls are not counted, nor two members of one clump (in the
//!   dimer scene Z counts each member's contacts with other clumps).
//! * h_bed: the 99th percentile of the centre heights (linear interpolation between order
//!   statistics) plus the largest radius.
//! * Central box: x, y in [3d, L - 3d], z in [3d, h_bed - 3d], d the largest diameter, so that
//!   the wall layers and the loose top are excluded.
//! * Solid fraction in that box: the fraction of a regular grid of sample points (cell
//!   midpoints, `SAMPLES_PER_AXIS`^3 = 1.7e6 points) that lies inside a sphere. Deterministic;
//!   tested against the exact union volume of an overlapping simple cubic lattice to within
//!   8e-4 (the 1-sigma of a 4e5-point Monte Carlo estimate).

use anyhow::{bail, Result};

/// Sample points per axis of the central box.
pub const SAMPLES_PER_AXIS: usize = 120;

/// Outcome of the analysis.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct PackingReport {
    /// Number of spheres.
    pub n: usize,
    /// Mean sphere-sphere coordination number.
    pub coordination_number: f64,
    /// Solid fraction of the central box.
    pub packing_fraction: f64,
    /// Bed height (m): 99th percentile of z plus the largest radius.
    pub bed_height_m: f64,
    /// Largest overlap over the diameter.
    pub max_overlap_over_d: f64,
}

/// Uniform cell grid over a set of spheres, for neighbour queries within one cell size.
struct Grid {
    lo: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(spheres: &[[f64; 4]], cell: f64) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for s in spheres {
            for k in 0..3 {
                lo[k] = lo[k].min(s[k]);
                hi[k] = hi[k].max(s[k]);
            }
        }
        let dims: [usize; 3] = std::array::from_fn(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(1 << 10));
        let mut g = Grid { lo, cell, dims, start: vec![0; dims[0] * dims[1] * dims[2] + 1], items: Vec::new() };
        let idx: Vec<usize> = spheres.iter().map(|s| g.index(g.coords(s))).collect();
        for &i in &idx {
            g.start[i + 1] += 1;
        }
        for i in 0..g.start.len() - 1 {
            g.start[i + 1] += g.start[i];
        }
        let mut fill = g.start.clone();
        g.items = vec![0; spheres.len()];
        for (p, &i) in idx.iter().enumerate() {
            g.items[fill[i] as usize] = p as u32;
            fill[i] += 1;
        }
        g
    }
    fn coords(&self, p: &[f64]) -> [usize; 3] {
        std::array::from_fn(|k| (((p[k] - self.lo[k]) / self.cell).max(0.0) as usize).min(self.dims[k] - 1))
    }
    fn index(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }
    /// Calls `f(j)` for every sphere in the 27 cells around `p`.
    fn for_near(&self, p: &[f64], mut f: impl FnMut(usize)) {
        let c = self.coords(p);
        for i in c[0].saturating_sub(1)..=(c[0] + 1).min(self.dims[0] - 1) {
            for j in c[1].saturating_sub(1)..=(c[1] + 1).min(self.dims[1] - 1) {
                for k in c[2].saturating_sub(1)..=(c[2] + 1).min(self.dims[2] - 1) {
                    let cell = self.index([i, j, k]);
                    for &q in &self.items[self.start[cell] as usize..self.start[cell + 1] as usize] {
                        f(q as usize);
                    }
                }
            }
        }
    }
}

/// Percentile `q` (0..=100) with linear interpolation between order statistics (numpy's default).
pub fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q / 100.0 * (v.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    if i + 1 < v.len() {
        v[i] + frac * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// Analyses spheres `[x, y, z, r]` (m) in a box of side `box_side_m`; `body` is each sphere's clump (empty
/// when every sphere is free).
pub fn analyse(spheres: &[[f64; 4]], body: &[u32], box_side_m: f64) -> Result<PackingReport> {
    let n = spheres.len();
    if n < 2 {
        bail!("analysis needs at least 2 spheres, got {n}");
    }
    if !body.is_empty() && body.len() != n {
        bail!("analysis: {} clump indices for {n} spheres", body.len());
    }
    if let Some((i, s)) = spheres.iter().enumerate().find(|(_, s)| s.iter().any(|v| !v.is_finite()) || s[3] <= 0.0) {
        bail!("sphere {i} is not finite or has a non-positive radius: {s:?}");
    }
    let r_max = spheres.iter().map(|s| s[3]).fold(0.0, f64::max);
    let d = 2.0 * r_max;
    let grid = Grid::new(spheres, d);
    let mut contacts = 0usize;
    let mut max_overlap = 0.0f64;
    for (i, s) in spheres.iter().enumerate() {
        grid.for_near(s, |j| {
            if j > i && (body.is_empty() || body[i] != body[j]) {
                let o = &spheres[j];
                let dist = ((s[0] - o[0]).powi(2) + (s[1] - o[1]).powi(2) + (s[2] - o[2]).powi(2)).sqrt();
                let overlap = s[3] + o[3] - dist;
                if overlap > 0.0 {
                    contacts += 1;
                    max_overlap = max_overlap.max(overlap);
                }
            }
        });
    }
    let z: Vec<f64> = spheres.iter().map(|s| s[2]).collect();
    let bed_height_m = percentile(&z, 99.0) + r_max;
    let lo = [3.0 * d, 3.0 * d, 3.0 * d];
    let hi = [box_side_m - 3.0 * d, box_side_m - 3.0 * d, bed_height_m - 3.0 * d];
    if (0..3).any(|k| hi[k] <= lo[k]) {
        bail!("central box is empty: x, y in [{}, {}], z in [{}, {}] m", lo[0], hi[0], lo[2], hi[2]);
    }
    let m = SAMPLES_PER_AXIS;
    let mut inside = 0usize;
    for a in 0..m {
        let x = lo[0] + (a as f64 + 0.5) / m as f64 * (hi[0] - lo[0]);
        for b in 0..m {
            let y = lo[1] + (b as f64 + 0.5) / m as f64 * (hi[1] - lo[1]);
            for c in 0..m {
                let zz = lo[2] + (c as f64 + 0.5) / m as f64 * (hi[2] - lo[2]);
                let p = [x, y, zz];
                let mut hit = false;
                grid.for_near(&p, |j| {
                    let s = &spheres[j];
                    if !hit && (p[0] - s[0]).powi(2) + (p[1] - s[1]).powi(2) + (p[2] - s[2]).powi(2) < s[3] * s[3] {
                        hit = true;
                    }
                });
                inside += hit as usize;
            }
        }
    }
    Ok(PackingReport {
        n,
        coordination_number: 2.0 * contacts as f64 / n as f64,
        packing_fraction: inside as f64 / (m * m * m) as f64,
        bed_height_m,
        max_overlap_over_d: max_overlap / d,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simple cubic lattice of touching-with-overlap spheres: Z = 6 in the bulk, phi = pi/6 * (d/a)^3.
    #[test]
    fn simple_cubic_lattice() {
        let a = 1.0; // lattice spacing
        let r = 0.5005; // slight overlap so the neighbours count as contacts
        let k = 30;
        let mut s = Vec::new();
        for i in 0..k {
            for j in 0..k {
                for l in 0..k {
                    s.push([i as f64 * a, j as f64 * a, l as f64 * a, r]);
                }
            }
        }
        let rep = analyse(&s, &[], (k - 1) as f64 * a).unwrap();
        // Exact mean Z of a finite k^3 simple cubic block: 6 - 6/k (surface loses one bond per face).
        assert!((rep.coordination_number - (6.0 - 6.0 / k as f64)).abs() < 1e-12);
        // Union volume per lattice cell: the sphere minus half of its 6 lens overlaps, a lens being
        // two caps of height h = r - a/2.
        let h = r - a / 2.0;
        let cap = std::f64::consts::PI * h * h * (3.0 * r - h) / 3.0;
        let phi_exact = (4.0 / 3.0 * std::f64::consts::PI * r.powi(3) - 6.0 * cap) / a.powi(3);
        // Target accuracy of the sampling: that of the reference Monte Carlo estimate (8e-4).
        assert!((rep.packing_fraction - phi_exact).abs() < 8e-4, "phi {} vs exact {phi_exact}", rep.packing_fraction);
    }

    /// The lattice again with every pair of neighbours along x one clump: their bond is not counted, the
    /// solid fraction is unchanged.
    #[test]
    fn members_of_one_clump_are_not_contacts() {
        let (a, r, k) = (1.0, 0.5005, 10usize);
        let mut s = Vec::new();
        let mut body = Vec::new();
        for i in 0..k {
            for j in 0..k {
                for l in 0..k {
                    s.push([i as f64 * a, j as f64 * a, l as f64 * a, r]);
                    body.push(((i / 2) * k * k + j * k + l) as u32);
                }
            }
        }
        let free = analyse(&s, &[], (k - 1) as f64 * a).unwrap();
        let clumped = analyse(&s, &body, (k - 1) as f64 * a).unwrap();
        // k^3 / 2 intra-clump bonds removed from the sum over pairs: Z drops by 2 (k^3 / 2) / k^3 = 1.
        assert!((free.coordination_number - clumped.coordination_number - 1.0).abs() < 1e-12);
        assert_eq!(free.packing_fraction, clumped.packing_fraction);
    }

    #[test]
    fn percentile_matches_linear_interpolation() {
        let v: Vec<f64> = (0..101).map(f64::from).collect();
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert!((percentile(&[0.0, 1.0], 99.0) - 0.99).abs() < 1e-15);
    }

    #[test]
    fn refuses_bad_input() {
        assert!(analyse(&[[0.0, 0.0, 0.0, 1.0]], &[], 1.0).is_err());
        assert!(analyse(&[[0.0, 0.0, f64::NAN, 1.0], [0.0, 0.0, 0.0, 1.0]], &[], 1.0).is_err());
        assert!(analyse(&[[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]], &[0], 1.0).is_err());
        // Box too small for a central region.
        assert!(analyse(&[[0.0, 0.0, 0.0, 1.0], [5.0, 0.0, 0.0, 1.0]], &[], 4.0).is_err());
    }
}
