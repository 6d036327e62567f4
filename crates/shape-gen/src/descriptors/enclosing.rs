//! The minimum enclosing sphere of the vertices (Welzl 1991), R_circ of the sphericity.

use crate::error::{Result, ShapeError};
use crate::mesh::{cross, dot, norm, sub};
use rand::seq::SliceRandom;
use rand::SeedableRng;

/// Minimum enclosing sphere (centre, radius) of a point set, Welzl's algorithm in its iterative
/// move-to-front-free form with a fixed-seed shuffle (deterministic). Containment uses a relative
/// tolerance of 1e-12 so that co-spherical inputs (the geodesic sphere) terminate.
pub fn minimum_enclosing_sphere(points: &[[f64; 3]]) -> Result<([f64; 3], f64)> {
    if points.is_empty() {
        return Err(ShapeError::DegenerateMesh { reason: "no points", value: 0.0 });
    }
    let mut p: Vec<[f64; 3]> = points.to_vec();
    p.shuffle(&mut rand_pcg::Pcg64::seed_from_u64(0x5eed));
    let scale = p.iter().map(|q| norm(sub(*q, p[0]))).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let tol = 1e-12 * scale;
    let inside = |b: &([f64; 3], f64), q: [f64; 3]| norm(sub(q, b.0)) <= b.1 + tol;
    let mut b = (p[0], 0.0);
    for i in 1..p.len() {
        if inside(&b, p[i]) {
            continue;
        }
        b = (p[i], 0.0);
        for j in 0..i {
            if inside(&b, p[j]) {
                continue;
            }
            b = ball2(p[i], p[j]);
            for k in 0..j {
                if inside(&b, p[k]) {
                    continue;
                }
                b = ball3(p[i], p[j], p[k]);
                for l in 0..k {
                    if inside(&b, p[l]) {
                        continue;
                    }
                    b = ball4(p[i], p[j], p[k], p[l]);
                }
            }
        }
    }
    Ok(b)
}

fn ball2(a: [f64; 3], b: [f64; 3]) -> ([f64; 3], f64) {
    let c = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0];
    (c, norm(sub(a, c)))
}

fn ball3(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3]) -> ([f64; 3], f64) {
    let a = sub(p1, p0);
    let b = sub(p2, p0);
    let axb = cross(a, b);
    let d = 2.0 * dot(axb, axb);
    if d <= 1e-30 * dot(a, a).max(dot(b, b)).powi(2) {
        // collinear: the diametral ball of the farthest pair
        let cands = [ball2(p0, p1), ball2(p0, p2), ball2(p1, p2)];
        return cands.into_iter().max_by(|x, y| x.1.total_cmp(&y.1)).unwrap_or(ball2(p0, p1));
    }
    let t = sub(
        [dot(a, a) * b[0], dot(a, a) * b[1], dot(a, a) * b[2]],
        [dot(b, b) * a[0], dot(b, b) * a[1], dot(b, b) * a[2]],
    );
    let o = cross(t, axb);
    let c = [p0[0] + o[0] / d, p0[1] + o[1] / d, p0[2] + o[2] / d];
    (c, norm(sub(p0, c)))
}

fn ball4(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3], p3: [f64; 3]) -> ([f64; 3], f64) {
    let (a, b, c) = (sub(p1, p0), sub(p2, p0), sub(p3, p0));
    let det = dot(a, cross(b, c));
    let scale = norm(a).max(norm(b)).max(norm(c));
    if det.abs() <= 1e-14 * scale.powi(3) {
        // coplanar support: the largest of the three-point balls containing p3
        let cands = [ball3(p0, p1, p3), ball3(p0, p2, p3), ball3(p1, p2, p3), ball3(p0, p1, p2)];
        return cands.into_iter().max_by(|x, y| x.1.total_cmp(&y.1)).unwrap_or(ball2(p0, p3));
    }
    // solve 2 [a;b;c] x = [|a|^2, |b|^2, |c|^2] by Cramer's rule
    let (aa, bb, cc) = (dot(a, a), dot(b, b), dot(c, c));
    let bxc = cross(b, c);
    let cxa = cross(c, a);
    let axb = cross(a, b);
    let x = [
        (aa * bxc[0] + bb * cxa[0] + cc * axb[0]) / (2.0 * det),
        (aa * bxc[1] + bb * cxa[1] + cc * axb[1]) / (2.0 * det),
        (aa * bxc[2] + bb * cxa[2] + cc * axb[2]) / (2.0 * det),
    ];
    let centre = [p0[0] + x[0], p0[1] + x[1], p0[2] + x[2]];
    (centre, norm(x))
}
