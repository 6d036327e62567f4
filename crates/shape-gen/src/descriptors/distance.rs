//! The exact distance from a point to the surface (point-triangle, Ericson 2005) over clusters of
//! faces pruned by bounding spheres, its local form for many nearby points, the linear face models
//! of the inscribed-sphere steps, and the point-in-mesh test by ray-crossing parity.

use super::inscribed::FaceModel;
use crate::mesh::{cross, dot, norm, sub, TriMesh};

/// Point-in-mesh test by the parity of ray crossings (Moeller-Trumbore) along a fixed direction
/// with irrational components, so that hits on edges have measure zero.
pub fn inside(mesh: &TriMesh, x: [f64; 3]) -> bool {
    let crossings = mesh.faces.iter().filter(|f| ray_crosses(x, &f.map(|i| mesh.vertices[i as usize]))).count();
    crossings % 2 == 1
}

/// The fixed ray direction of [`inside`] (irrational components, unit length to 1e-10).
const RAY: [f64; 3] = [0.573_462_981_3, 0.613_281_742_9, 0.543_218_919_7];

/// Whether the ray x + t RAY, t > 0, crosses the triangle (Moeller-Trumbore).
fn ray_crosses(x: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let (a, b, c) = (t[0], t[1], t[2]);
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let pv = cross(RAY, e2);
    let det = dot(e1, pv);
    if det.abs() < 1e-300 {
        return false;
    }
    let inv = 1.0 / det;
    let tv = sub(x, a);
    let u = dot(tv, pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = cross(tv, e1);
    let v = dot(RAY, qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    dot(e2, qv) * inv > 0.0
}

/// Largest radius (relative to the start distance) of the ball over which [`LocalDistance`] keeps
/// its candidate faces.
pub(super) const LOCAL_BALL: f64 = 0.3;

/// The exact distance restricted to the faces that can be nearest anywhere in a ball B(x0, rho): for x in the ball,
/// d(x) <= d(x0) + rho, and a face whose bounding-sphere lower bound at x0 exceeds d(x0) + 2 rho is farther than that
/// from every x in the ball, so leaving it out changes no distance (the result is the same number as
/// [`SurfaceDistance::distance`]). A query outside the ball rebuilds the set around the query point with twice the miss
/// distance as radius; when the last queries all fell in the inner quarter of the ball (a converging simplex), the ball
/// shrinks to twice their spread, so the late evaluations of a minimiser scan a few dozen faces instead of thousands.
pub(super) struct LocalDistance {
    centre: [f64; 3],
    rho: f64,
    rho_max: f64,
    candidates: Vec<u32>,
    /// Queries in the current window, its first query and the largest distance from it.
    hits: usize,
    anchor: [f64; 3],
    spread: f64,
}

impl LocalDistance {
    pub(super) fn new(dist: &SurfaceDistance, centre: [f64; 3], rho: f64, rho_max: f64) -> Self {
        let mut l =
            LocalDistance { centre, rho, rho_max, candidates: Vec::new(), hits: 0, anchor: centre, spread: 0.0 };
        l.rebuild(dist, centre, rho);
        l
    }

    fn rebuild(&mut self, dist: &SurfaceDistance, centre: [f64; 3], rho: f64) {
        let d0 = dist.distance(centre);
        let reach = d0 + 2.0 * rho;
        self.candidates.clear();
        for (k, (c, r)) in dist.clusters.iter().enumerate() {
            if norm(sub(centre, *c)) - r > reach {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(dist.tris.len());
            for f in lo..hi {
                let (c, r) = dist.spheres[f];
                if norm(sub(centre, c)) - r <= reach {
                    self.candidates.push(f as u32);
                }
            }
        }
        self.centre = centre;
        self.rho = rho;
        self.hits = 0;
        self.spread = 0.0;
    }

    pub(super) fn distance(&mut self, dist: &SurfaceDistance, p: [f64; 3]) -> f64 {
        let m = norm(sub(p, self.centre));
        if m > self.rho {
            self.rebuild(dist, p, (2.0 * m).min(self.rho_max));
        } else {
            // a window of queries around its first one: shrink the ball once 16 of them stayed close
            if self.hits == 0 {
                self.anchor = p;
            }
            self.hits += 1;
            self.spread = self.spread.max(norm(sub(p, self.anchor)));
            if self.hits >= 16 {
                if self.spread < 0.25 * self.rho {
                    let (c, rho) = (self.anchor, (2.0 * self.spread).max(1e-9 * self.rho_max));
                    self.rebuild(dist, c, rho);
                } else {
                    self.hits = 0;
                    self.spread = 0.0;
                }
            }
        }
        let mut best2 = f64::INFINITY;
        for &f in &self.candidates {
            let (c, r) = dist.spheres[f as usize];
            let dc = norm(sub(p, c)) - r;
            if dc > 0.0 && dc * dc >= best2 {
                continue;
            }
            let q = closest_point_on_triangle(p, &dist.tris[f as usize]);
            let d = sub(p, q);
            best2 = best2.min(dot(d, d));
        }
        best2.sqrt()
    }
}

/// Exact unsigned distance from a point to a triangle mesh, with bounding-sphere pruning.
pub(super) struct SurfaceDistance {
    tris: Vec<[[f64; 3]; 3]>,
    spheres: Vec<([f64; 3], f64)>,
    clusters: Vec<([f64; 3], f64)>,
}

const CLUSTER: usize = 16;

impl SurfaceDistance {
    pub(super) fn new(mesh: &TriMesh) -> Self {
        let tris: Vec<[[f64; 3]; 3]> = mesh.faces.iter().map(|f| f.map(|i| mesh.vertices[i as usize])).collect();
        // bounding sphere about the mean of the points
        let bound = |pts: &[[f64; 3]]| {
            let n = pts.len() as f64;
            let c = pts.iter().fold([0.0; 3], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]);
            let r2 = pts.iter().map(|p| dot(sub(*p, c), sub(*p, c))).fold(0.0, f64::max);
            (c, r2.sqrt())
        };
        let spheres = tris.iter().map(|t| bound(t)).collect();
        let clusters = tris.chunks(CLUSTER).map(|ch| bound(ch.as_flattened())).collect();
        SurfaceDistance { tris, spheres, clusters }
    }

    /// The linear models (see [`FaceModel`]) of every face whose exact distance from `p` is at
    /// most `reach`.
    pub(super) fn face_models(&self, p: [f64; 3], reach: f64, out: &mut Vec<FaceModel>) {
        out.clear();
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            if norm(sub(p, *c)) - r > reach {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            for f in lo..hi {
                let (c, r) = self.spheres[f];
                if norm(sub(p, c)) - r > reach {
                    continue;
                }
                let q = closest_point_on_triangle(p, &self.tris[f]);
                let v = sub(p, q);
                let d = norm(v);
                if d <= reach && d > 0.0 {
                    out.push(FaceModel { d, g: [v[0] / d, v[1] / d, v[2] / d] });
                }
            }
        }
    }

    /// [`inside`] with the clusters' bounding spheres pruning the faces the ray cannot cross.
    pub(super) fn inside(&self, x: [f64; 3]) -> bool {
        let mut crossings = 0usize;
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let w = sub(*c, x);
            let t = dot(w, RAY);
            let d2 = if t >= 0.0 { dot(w, w) - t * t } else { dot(w, w) };
            if d2 > r * r {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            crossings += self.tris[lo..hi].iter().filter(|t| ray_crosses(x, t)).count();
        }
        crossings % 2 == 1
    }

    pub(super) fn distance(&self, p: [f64; 3]) -> f64 {
        // upper bound: every point of a cluster is within r of its centre
        let mut best2 = f64::INFINITY;
        let mut lbs = [0.0f64; 1024];
        let use_buf = self.clusters.len() <= lbs.len();
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let dc = norm(sub(p, *c));
            best2 = best2.min((dc + r) * (dc + r));
            if use_buf {
                lbs[k] = (dc - r).max(0.0);
            }
        }
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let lb = if use_buf { lbs[k] } else { (norm(sub(p, *c)) - r).max(0.0) };
            if lb * lb >= best2 {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            for f in lo..hi {
                let (c, r) = self.spheres[f];
                let dc = norm(sub(p, c)) - r;
                if dc > 0.0 && dc * dc >= best2 {
                    continue;
                }
                let q = closest_point_on_triangle(p, &self.tris[f]);
                let d = sub(p, q);
                best2 = best2.min(dot(d, d));
            }
        }
        best2.sqrt()
    }
}

/// Closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_point_on_triangle(p: [f64; 3], t: &[[f64; 3]; 3]) -> [f64; 3] {
    let (a, b, c) = (t[0], t[1], t[2]);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]];
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])];
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w]
}
