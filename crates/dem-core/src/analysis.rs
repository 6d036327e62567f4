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

/// Lattice points per diameter for a sphere cut by the box's faces.
const POINTS_PER_DIAMETER: usize = 40;

/// Analyses the box `[lo, hi]`. The solid fraction is the sum over spheres of the volume of sphere and box
/// together, over the box volume: `4/3 pi r^3` for a sphere inside the box, and for a sphere cut by a face the
/// midpoint rule on its own lattice (40 points per diameter, deterministic). So the cost grows with the number
/// of spheres, whatever their size ratio. Overlaps between spheres are counted twice: an error of the order of
/// their lens volumes, `(pi/2) r delta^2` per contact (about 1e-5 of the solid volume at the settle scene's
/// overlaps of 0.2 % of d). `packing_fraction_error` estimates the lattice part: the cells cut by a surface,
/// each carrying at most h^3 of either sign and treated as independent (an estimate, not a bound; the one-sphere
/// tests check it against exact volumes). Coordination numbers come from `contacts` (per-sphere contact counts).
/// An empty box (a side not > 0, or NaN) gives zeros; scene files refuse one ([`crate::scene_file`]).
pub fn analyse_box(sp: &Spheres, contacts: &[u32], lo: V3, hi: V3) -> BoxAnalysis {
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let vol = ext[0] * ext[1] * ext[2];
    let in_box = |p: &V3| (0..3).all(|c| p[c] >= lo[c] && p[c] <= hi[c]);
    let (mut zsum, mut nin) = (0u64, 0usize);
    for (i, p) in sp.pos.iter().enumerate() {
        if in_box(p) {
            zsum += contacts.get(i).copied().unwrap_or(0) as u64;
            nin += 1;
        }
    }
    let z_all = contacts.iter().map(|&c| c as f64).sum::<f64>() / sp.len().max(1) as f64;
    if !(ext.iter().all(|&e| e > 0.0) && vol.is_finite()) || sp.is_empty() {
        return BoxAnalysis {
            packing_fraction: 0.0,
            packing_fraction_error: 0.0,
            coordination_number: 0.0,
            coordination_number_all: z_all,
            spheres_in_box: nin,
        };
    }
    let (mut solid, mut err2) = (0.0f64, 0.0f64);
    for (p, &r) in sp.pos.iter().zip(&sp.radius) {
        let (a, b): (Vec<f64>, Vec<f64>) = (0..3).map(|c| ((p[c] - r).max(lo[c]), (p[c] + r).min(hi[c]))).unzip();
        if (0..3).any(|c| a[c] >= b[c]) {
            continue; // no part of it in the box
        }
        if (0..3).all(|c| p[c] - r >= lo[c] && p[c] + r <= hi[c]) {
            solid += 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            continue;
        }
        // Cut by a face: the midpoint rule over its bounding box clipped to the box.
        let h = 2.0 * r / POINTS_PER_DIAMETER as f64;
        let n: Vec<usize> = (0..3).map(|c| (((b[c] - a[c]) / h).ceil() as usize).max(1)).collect();
        let hs: Vec<f64> = (0..3).map(|c| (b[c] - a[c]) / n[c] as f64).collect();
        let mut count = 0u64;
        for iz in 0..n[2] {
            let dz = a[2] + (iz as f64 + 0.5) * hs[2] - p[2];
            for iy in 0..n[1] {
                let dy = a[1] + (iy as f64 + 0.5) * hs[1] - p[1];
                let rest = r * r - dz * dz - dy * dy;
                if rest <= 0.0 {
                    continue;
                }
                for ix in 0..n[0] {
                    let dx = a[0] + (ix as f64 + 0.5) * hs[0] - p[0];
                    if dx * dx < rest {
                        count += 1;
                    }
                }
            }
        }
        let cell = hs[0] * hs[1] * hs[2];
        solid += count as f64 * cell;
        // Cut cells: about the sphere's surface over h^2 (an upper estimate of its part in the box).
        let cut_cells = 4.0 * std::f64::consts::PI * r * r / cell.powf(2.0 / 3.0);
        err2 += cut_cells * cell * cell;
    }
    BoxAnalysis {
        packing_fraction: solid / vol,
        packing_fraction_error: err2.sqrt() / vol,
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
        // Inside the box: the closed form, no lattice.
        assert!((a.packing_fraction - exact).abs() < 1e-15, "{a:?} vs {exact}");
        assert_eq!(a.packing_fraction_error, 0.0);
    }

    /// A sphere cut by a face (half of it in the box) and one at a corner (an eighth): exact volumes.
    #[test]
    fn spheres_cut_by_the_faces() {
        let mut sp = Spheres::default();
        sp.push([0.0, 0.5, 0.5], [0.0; 3], 0.2, 1.0, 0); // half inside
        sp.push([1.0, 1.0, 1.0], [0.0; 3], 0.1, 1.0, 0); // an eighth inside
        sp.push([0.5, 0.5, 0.5], [0.0; 3], 0.1, 1.0, 0); // whole
        let a = analyse_box(&sp, &[0, 0, 0], [0.0; 3], [1.0; 3]);
        let v = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let exact = v(0.2) / 2.0 + v(0.1) / 8.0 + v(0.1);
        assert!((a.packing_fraction - exact).abs() < 3.0 * a.packing_fraction_error, "{a:?} vs {exact}");
        assert!((a.packing_fraction - exact).abs() < 2e-3 * exact, "{} vs {exact}", a.packing_fraction);
        // Centres on a face or a corner count as in the box.
        assert_eq!(a.spheres_in_box, 3);
    }

    /// A size ratio of 0.01 costs no more than equal sizes (the lattice is per sphere): 2,000 spheres from 3 mm
    /// to 30 um in a 20 mm box are analysed, and exactly, since each lies inside the box.
    #[test]
    fn a_size_ratio_of_a_hundredth_is_cheap_and_exact_inside() {
        let mut sp = Spheres::default();
        sp.push([0.01, 0.01, 0.01], [0.0; 3], 3e-3, 1.0, 0);
        let mut exact = 4.0 / 3.0 * std::f64::consts::PI * 27e-9;
        for k in 0..1999 {
            let (x, y) = ((k % 40) as f64 * 4e-4 + 1e-4, (k / 40) as f64 * 3e-4 + 1e-4);
            sp.push([x, y, 1e-4], [0.0; 3], 3e-5, 1.0, 0);
            exact += 4.0 / 3.0 * std::f64::consts::PI * 27e-15;
        }
        let a = analyse_box(&sp, &vec![0; 2000], [0.0; 3], [0.02; 3]);
        assert!((a.packing_fraction * 8e-6 / exact - 1.0).abs() < 1e-12, "{a:?}");
        assert_eq!(a.packing_fraction_error, 0.0);
    }

    #[test]
    fn an_empty_or_inverted_box_gives_zeros_not_nan() {
        let mut sp = Spheres::default();
        sp.push([0.5, 0.5, 0.5], [0.0; 3], 0.3, 1.0, 0);
        for (lo, hi) in [([1.0; 3], [0.0; 3]), ([0.0; 3], [f64::NAN; 3]), ([0.0; 3], [1.0, 1.0, 0.0])] {
            let a = analyse_box(&sp, &[0], lo, hi);
            assert_eq!((a.packing_fraction, a.packing_fraction_error, a.coordination_number), (0.0, 0.0, 0.0));
        }
    }
}
