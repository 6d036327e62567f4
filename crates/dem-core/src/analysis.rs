//! Packing analysis: solid fraction and coordination number in a box.

use crate::math::V3;
use crate::Spheres;

/// Solid fraction and coordination in an axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BoxAnalysis {
    /// Solid volume fraction in the box.
    pub packing_fraction: f64,
    /// Estimated standard error of the lattice quadrature (+-), see [`analyse_box`].
    pub packing_fraction_error: f64,
    /// Mean number of sphere-sphere contacts (overlap > 0) of spheres whose centre is in the box.
    pub coordination_number: f64,
    /// Mean number of contacts over all spheres.
    pub coordination_number_all: f64,
    /// Spheres with their centre in the box.
    pub spheres_in_box: usize,
}

/// Analyses the box `[lo, hi]`: the solid fraction by the midpoint rule on a regular lattice of spacing
/// `h = min(r_min / 4, (V / 2e6)^(1/3))` (deterministic). Only the lattice cells cut by sphere surfaces carry
/// error, each at most h^3 and of either sign; treating them as independent gives the estimate reported as
/// `packing_fraction_error`, sqrt(S / h^2) h^3 / V with S = 3 phi V / r_mean the sphere surface in the box (an
/// estimate, not a bound; the one-sphere test checks it against the exact volume). Coordination numbers come
/// from `contacts` (per-sphere contact counts).
pub fn analyse_box(sp: &Spheres, contacts: &[u32], lo: V3, hi: V3) -> BoxAnalysis {
    let (r_min, r_max) = sp.radius_range();
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let vol = ext[0] * ext[1] * ext[2];
    let in_box = |p: &V3| (0..3).all(|c| p[c] >= lo[c] && p[c] <= hi[c]);
    let (mut zsum, mut nin) = (0u64, 0usize);
    for (i, p) in sp.pos.iter().enumerate() {
        if in_box(p) {
            zsum += contacts[i] as u64;
            nin += 1;
        }
    }
    let z_all = contacts.iter().map(|&c| c as f64).sum::<f64>() / sp.len().max(1) as f64;
    if vol.is_nan() || vol <= 0.0 || sp.is_empty() {
        return BoxAnalysis {
            packing_fraction: 0.0,
            packing_fraction_error: 0.0,
            coordination_number: 0.0,
            coordination_number_all: z_all,
            spheres_in_box: nin,
        };
    }
    let h = (0.25 * r_min).min((vol / 2e6).cbrt());
    let n: Vec<usize> = ext.iter().map(|e| ((e / h).ceil() as usize).max(1)).collect();
    let hs: Vec<f64> = (0..3).map(|c| ext[c] / n[c] as f64).collect();
    // Cell grid of the spheres that can reach the box.
    let edge = 2.0 * r_max;
    let dims: Vec<usize> = ext.iter().map(|e| ((e + 2.0 * edge) / edge) as usize + 1).collect();
    let org = [lo[0] - edge, lo[1] - edge, lo[2] - edge];
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let cell = |p: &V3| -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let f = (p[a] - org[a]) / edge;
            if f < 0.0 || f >= dims[a] as f64 {
                return None;
            }
            c[a] = f as usize;
        }
        Some(c)
    };
    for (i, p) in sp.pos.iter().enumerate() {
        if let Some(c) = cell(p) {
            cells[(c[2] * dims[1] + c[1]) * dims[0] + c[0]].push(i as u32);
        }
    }
    let mut inside = 0u64;
    for iz in 0..n[2] {
        let z = lo[2] + (iz as f64 + 0.5) * hs[2];
        for iy in 0..n[1] {
            let y = lo[1] + (iy as f64 + 0.5) * hs[1];
            for ix in 0..n[0] {
                let x = lo[0] + (ix as f64 + 0.5) * hs[0];
                let p = [x, y, z];
                let Some(c) = cell(&p) else { continue };
                let mut hit = false;
                'outer: for dz in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
                    for dy in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                        for dx in c[0].saturating_sub(1)..=(c[0] + 1).min(dims[0] - 1) {
                            for &j in &cells[(dz * dims[1] + dy) * dims[0] + dx] {
                                let q = sp.pos[j as usize];
                                let r = sp.radius[j as usize];
                                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                                if d2 < r * r {
                                    hit = true;
                                    break 'outer;
                                }
                            }
                        }
                    }
                }
                if hit {
                    inside += 1;
                }
            }
        }
    }
    let total = (n[0] * n[1] * n[2]) as f64;
    let phi = inside as f64 / total;
    BoxAnalysis {
        packing_fraction: phi,
        packing_fraction_error: {
            let r_mean = sp.radius.iter().sum::<f64>() / sp.len() as f64;
            let surface = 3.0 * phi * vol / r_mean;
            let cell = hs[0] * hs[1] * hs[2];
            (surface / cell.powf(2.0 / 3.0)).sqrt() * cell / vol
        },
        coordination_number: if nin > 0 { zsum as f64 / nin as f64 } else { 0.0 },
        coordination_number_all: z_all,
        spheres_in_box: nin,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sphere_in_a_box() {
        let mut sp = Spheres::default();
        sp.push([0.5, 0.5, 0.5], [0.0; 3], 0.3, 1.0, 0);
        let a = analyse_box(&sp, &[0], [0.0; 3], [1.0; 3]);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.027;
        assert!((a.packing_fraction - exact).abs() < 3.0 * a.packing_fraction_error, "{a:?} vs {exact}");
        assert!((a.packing_fraction - exact).abs() < 2e-3 * exact, "{} vs {exact}", a.packing_fraction);
    }
}
