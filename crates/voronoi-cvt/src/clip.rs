//! The convex cell being clipped: a polyhedron stored in its dual form.
//!
//! Each vertex of the polyhedron is the meeting point of three face planes and is stored as a
//! triangle of plane indices, oriented counter-clockwise seen from outside (the representation of
//! Ray et al. 2018, "Meshless Voronoi on the GPU", ACM TOG 37(6)). Each triangle knows the three
//! triangles across its edges, so clipping by a half-space removes the vertices above the plane
//! and closes the hole with one new triangle per boundary edge, each new vertex placed on the old
//! edge by linear interpolation of the signed distances (as voro++ does), which keeps the cell
//! convex and consistent even when a plane grazes a vertex.
//!
//! All coordinates are relative to the seed, so the planes of a Voronoi cell have offsets of the
//! size of the cell and rounding does not grow with the distance from the origin.

/// A face plane `normal . x <= offset`, in coordinates relative to the seed, with its tag
/// (`>= 0`: a seed index; `< 0`: `-(wall + 1)`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    pub normal: [f64; 3],
    pub offset: f64,
    pub tag: i64,
}

/// What a clip did to the cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Clip {
    /// The plane does not cut the cell.
    Unchanged,
    /// The plane cut the cell; a new face was added.
    Cut,
    /// The plane removed the whole cell (possible in a power diagram, or for a seed outside).
    Empty,
    /// The removed region was not a disc (a numerically degenerate configuration).
    Topology,
}

const NONE: u32 = u32::MAX;

/// The cell being built, with scratch buffers that are reused from cell to cell.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClipCell {
    pub planes: Vec<Plane>,
    /// Plane indices of each vertex, counter-clockwise seen from outside.
    pub tri: Vec<[u32; 3]>,
    /// `adj[t][k]`: the triangle across the edge `(tri[t][k], tri[t][(k + 1) % 3])`.
    pub adj: Vec<[u32; 3]>,
    /// Vertex positions relative to the seed.
    pub pos: Vec<[f64; 3]>,
    /// Largest squared distance of a vertex from the seed.
    pub max_r2: f64,
    /// Distances below this count as "on the plane" (absolute, in length units).
    pub tolerance: f64,
    dist: Vec<f64>,
    removed: Vec<bool>,
    first_of: Vec<u32>,
    second_of: Vec<u32>,
    new_tris: Vec<u32>,
}

pub(crate) use numerics::vec3::{cross, dot, sub};

impl ClipCell {
    /// Resets the cell to the box `lo..hi` (relative to the seed) with the six given tags
    /// (order: x-min, x-max, y-min, y-max, z-min, z-max).
    pub fn reset_box(&mut self, lo: [f64; 3], hi: [f64; 3], tags: [i64; 6], tolerance: f64) {
        self.planes.clear();
        self.tri.clear();
        self.adj.clear();
        self.pos.clear();
        self.tolerance = tolerance;
        for axis in 0..3 {
            let mut n = [0.0; 3];
            n[axis] = -1.0;
            self.planes.push(Plane { normal: n, offset: -lo[axis], tag: tags[2 * axis] });
            n[axis] = 1.0;
            self.planes.push(Plane { normal: n, offset: hi[axis], tag: tags[2 * axis + 1] });
        }
        for corner in 0..8u32 {
            let side = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let f = [side[0], 2 + side[1], 4 + side[2]];
            let p = [
                if side[0] == 1 { hi[0] } else { lo[0] },
                if side[1] == 1 { hi[1] } else { lo[1] },
                if side[2] == 1 { hi[2] } else { lo[2] },
            ];
            // Counter-clockwise seen from outside when det(n_a, n_b, n_c) > 0.
            let swap = (side[0] + side[1] + side[2]) % 2 == 0;
            let t = if swap { [f[0], f[2], f[1]] } else { f };
            self.tri.push(t);
            self.pos.push(p);
        }
        // The box's topology never changes: its adjacency is computed once per thread.
        thread_local! {
            static BOX_ADJ: std::cell::OnceCell<Vec<[u32; 3]>> = const { std::cell::OnceCell::new() };
        }
        let tri = &self.tri;
        BOX_ADJ.with(|cell| {
            let adj = cell.get_or_init(|| {
                // Match reversed edges (8 vertices: quadratic is fine).
                let n = tri.len();
                (0..n)
                    .map(|t| {
                        let mut a = [NONE; 3];
                        for (k, slot) in a.iter_mut().enumerate() {
                            let (p, q) = (tri[t][k], tri[t][(k + 1) % 3]);
                            for (u, tu) in tri.iter().enumerate() {
                                if u != t && (0..3).any(|m| tu[m] == q && tu[(m + 1) % 3] == p) {
                                    *slot = u as u32;
                                }
                            }
                        }
                        a
                    })
                    .collect()
            });
            self.adj.extend_from_slice(adj);
        });
        self.update_max_r2();
    }

    fn update_max_r2(&mut self) {
        self.max_r2 = self.pos.iter().map(|p| dot(*p, *p)).fold(0.0, f64::max);
    }

    /// The largest distance of a vertex from the seed.
    pub fn max_radius(&self) -> f64 {
        self.max_r2.sqrt()
    }

    /// Clips the cell by `normal . x <= offset`.
    pub fn clip(&mut self, normal: [f64; 3], offset: f64, tag: i64) -> Clip {
        let nt = self.tri.len();
        self.dist.clear();
        self.removed.clear();
        let tol = self.tolerance * (dot(normal, normal)).sqrt();
        let mut n_removed = 0usize;
        for p in &self.pos {
            let d = dot(normal, *p) - offset;
            self.dist.push(d);
            let r = d > tol;
            n_removed += r as usize;
            self.removed.push(r);
        }
        if n_removed == 0 {
            return Clip::Unchanged;
        }
        if n_removed == nt {
            return Clip::Empty;
        }
        let plane_index = self.planes.len() as u32;
        self.planes.push(Plane { normal, offset, tag });
        let np = self.planes.len();
        self.first_of.clear();
        self.first_of.resize(np, NONE);
        self.second_of.clear();
        self.second_of.resize(np, NONE);
        self.new_tris.clear();
        for t in 0..nt {
            if !self.removed[t] {
                continue;
            }
            for k in 0..3 {
                let u = self.adj[t][k] as usize;
                if self.removed[u] {
                    continue;
                }
                let a = self.tri[t][k];
                let b = self.tri[t][(k + 1) % 3];
                if self.first_of[a as usize] != NONE || self.second_of[b as usize] != NONE {
                    self.planes.pop();
                    self.tri.truncate(nt);
                    self.adj.truncate(nt);
                    self.pos.truncate(nt);
                    return Clip::Topology;
                }
                let du = self.dist[u].min(0.0);
                let dt = self.dist[t];
                let lam = (du / (du - dt)).clamp(0.0, 1.0);
                let (pu, pt) = (self.pos[u], self.pos[t]);
                let x = [pu[0] + lam * (pt[0] - pu[0]), pu[1] + lam * (pt[1] - pu[1]), pu[2] + lam * (pt[2] - pu[2])];
                let new = self.tri.len() as u32;
                self.tri.push([a, b, plane_index]);
                self.adj.push([u as u32, NONE, NONE]);
                self.pos.push(x);
                self.removed.push(false);
                for m in 0..3 {
                    if self.adj[u][m] == t as u32 {
                        self.adj[u][m] = new;
                    }
                }
                self.first_of[a as usize] = new;
                self.second_of[b as usize] = new;
                self.new_tris.push(new);
            }
        }
        for &n in &self.new_tris {
            let [a, b, _] = self.tri[n as usize];
            let across_b = self.first_of[b as usize];
            let across_a = self.second_of[a as usize];
            if across_b == NONE || across_a == NONE {
                // The boundary was not one closed cycle.
                self.planes.pop();
                self.tri.truncate(nt);
                self.adj.truncate(nt);
                self.pos.truncate(nt);
                return Clip::Topology;
            }
            self.adj[n as usize][1] = across_b;
            self.adj[n as usize][2] = across_a;
        }
        self.compact();
        self.update_max_r2();
        Clip::Cut
    }

    /// Removes the triangles flagged in `removed`, moving the last triangle into each hole.
    fn compact(&mut self) {
        let mut i = 0;
        while i < self.tri.len() {
            if !self.removed[i] {
                i += 1;
                continue;
            }
            let last = self.tri.len() - 1;
            if last != i {
                self.tri[i] = self.tri[last];
                self.adj[i] = self.adj[last];
                self.pos[i] = self.pos[last];
                self.removed[i] = self.removed[last];
                if !self.removed[i] {
                    for k in 0..3 {
                        let u = self.adj[i][k] as usize;
                        for m in 0..3 {
                            if self.adj[u][m] == last as u32 {
                                self.adj[u][m] = i as u32;
                            }
                        }
                    }
                }
            }
            self.tri.pop();
            self.adj.pop();
            self.pos.pop();
            self.removed.pop();
        }
    }

    /// Walks the faces: calls `f(plane, vertex_triangles)` once per face that has at least
    /// three vertices, with the vertex (triangle) indices counter-clockwise seen from outside.
    pub fn for_each_face(&self, buf: &mut Vec<u32>, seen: &mut Vec<u32>, mut f: impl FnMut(usize, &[u32])) {
        seen.clear();
        seen.resize(self.planes.len(), NONE);
        for t in 0..self.tri.len() {
            for k in 0..3 {
                let p = self.tri[t][k];
                if seen[p as usize] != NONE {
                    continue;
                }
                seen[p as usize] = t as u32;
                buf.clear();
                let mut cur = t;
                let mut pos_in = k;
                loop {
                    buf.push(cur as u32);
                    let next = self.adj[cur][pos_in] as usize;
                    if next == t || buf.len() > self.tri.len() {
                        break;
                    }
                    cur = next;
                    pos_in = match (0..3).find(|&m| self.tri[cur][m] == p) {
                        Some(m) => m,
                        None => break,
                    };
                }
                if buf.len() >= 3 {
                    // The walk runs clockwise seen from outside; hand out counter-clockwise loops.
                    buf.reverse();
                    f(p as usize, buf);
                }
            }
        }
    }

    /// Checks the dual structure: every edge is matched by its reverse in the adjacent triangle.
    #[cfg(test)]
    pub fn is_consistent(&self) -> bool {
        (0..self.tri.len()).all(|t| {
            (0..3).all(|k| {
                let u = self.adj[t][k] as usize;
                if u >= self.tri.len() {
                    return false;
                }
                let (p, q) = (self.tri[t][k], self.tri[t][(k + 1) % 3]);
                (0..3).any(|m| self.tri[u][m] == q && self.tri[u][(m + 1) % 3] == p && self.adj[u][m] == t as u32)
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn volume(c: &ClipCell) -> f64 {
        let mut buf = Vec::new();
        let mut seen = Vec::new();
        let mut v = 0.0;
        c.for_each_face(&mut buf, &mut seen, |_, idx| {
            let p0 = c.pos[idx[0] as usize];
            for w in idx[1..].windows(2) {
                v += dot(p0, cross(c.pos[w[0] as usize], c.pos[w[1] as usize])) / 6.0;
            }
        });
        v
    }

    #[test]
    fn box_is_consistent_and_oriented() {
        let mut c = ClipCell::default();
        c.reset_box([-1.0, -2.0, -3.0], [1.0, 2.0, 3.0], [-1, -2, -3, -4, -5, -6], 1e-14);
        assert!(c.is_consistent());
        // Counter-clockwise seen from outside gives a positive signed volume.
        assert!((volume(&c) - 48.0).abs() < 1e-12, "{}", volume(&c));
    }

    #[test]
    fn clip_corner_off_cube() {
        let mut c = ClipCell::default();
        c.reset_box([-1.0; 3], [1.0; 3], [-1, -2, -3, -4, -5, -6], 1e-14);
        // Cut off the corner (1,1,1) with x+y+z <= 2: removes a tetrahedron of volume 1/6.
        assert_eq!(c.clip([1.0, 1.0, 1.0], 2.0, 7), Clip::Cut);
        assert!(c.is_consistent());
        assert!((volume(&c) - (8.0 - 1.0 / 6.0)).abs() < 1e-12);
        // Halve it with x <= 0: a plane through the middle.
        assert_eq!(c.clip([1.0, 0.0, 0.0], 0.0, 8), Clip::Cut);
        assert!(c.is_consistent());
        assert!((volume(&c) - 4.0).abs() < 1e-12);
        assert_eq!(c.clip([1.0, 0.0, 0.0], 0.5, 9), Clip::Unchanged);
        assert_eq!(c.clip([-1.0, 0.0, 0.0], -2.0, 9), Clip::Empty);
    }

    #[test]
    fn plane_through_vertices_and_edges() {
        let mut c = ClipCell::default();
        c.reset_box([-1.0; 3], [1.0; 3], [-1, -2, -3, -4, -5, -6], 1e-14);
        // x + y <= 0 passes exactly through the edge vertices (1,-1,z) and (-1,1,z).
        assert_eq!(c.clip([1.0, 1.0, 0.0], 0.0, 7), Clip::Cut);
        assert!(c.is_consistent());
        assert!((volume(&c) - 4.0).abs() < 1e-12);
        // A plane that only touches a vertex changes nothing.
        assert_eq!(c.clip([-1.0, -1.0, -1.0], 3.0, 8), Clip::Unchanged);
    }
}
