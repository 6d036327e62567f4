//! The bounded tessellation: Voronoi or power (Laguerre) cells of seeds in a [`Domain`].
//!
//! Each cell starts as the domain's bounding box (relative to its seed) and is clipped by the
//! walls and by the bisector planes of the other seeds, nearest first through a uniform grid.
//! The search stops by voro++'s security-radius criterion (Rycroft 2009, Chaos 19, 041111): a
//! seed at distance `r` from seed `i` can cut the cell only if its plane lies closer than the
//! farthest vertex `R`, i.e. `r / 2 < R` for a Voronoi cell and `(r^2 - (w_max - w_i)) / (2 r) < R`
//! for a power cell; once a whole grid shell lies beyond that bound the cell is final.

use crate::clip::{Clip, ClipCell};
use crate::domain::BOUNDING_TAG;
use crate::{Domain, VoronoiError};
use numerics::vec3::{add, cross, dot, sub};
use rayon::prelude::*;

/// What lies on the other side of a face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Neighbour {
    /// The cell of this seed (0-based seed index).
    Seed(usize),
    /// A wall of the domain (its index in [`Domain::walls`]).
    Wall(usize),
}

impl Neighbour {
    fn from_tag(tag: i64) -> Self {
        if tag >= 0 {
            Neighbour::Seed(tag as usize)
        } else if tag == BOUNDING_TAG {
            Neighbour::Wall(usize::MAX)
        } else {
            Neighbour::Wall((-tag - 1) as usize)
        }
    }
}

/// The bisector rule: which diagram the cells belong to.
///
/// Implemented by [`Voronoi`] (ordinary cells) and [`Power`] (Laguerre cells with weights).
pub trait Diagram: Sync {
    /// The plane between seed `i` (at the origin) and seed `j` at `r` (with `r2 = |r|^2`), as
    /// `(normal, offset)` with the cell on the side `normal . x <= offset`.
    fn plane(&self, i: usize, j: usize, r: [f64; 3], r2: f64) -> ([f64; 3], f64);
    /// True when no seed at a distance of at least `r_min` from seed `i` can cut a cell whose
    /// vertices lie within `max_r` of the seed (the security radius).
    fn beyond_reach(&self, i: usize, r_min: f64, max_r: f64) -> bool;
}

/// Ordinary Voronoi cells: the bisector `x . r <= |r|^2 / 2`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Voronoi;

impl Diagram for Voronoi {
    #[inline]
    fn plane(&self, _i: usize, _j: usize, r: [f64; 3], r2: f64) -> ([f64; 3], f64) {
        (r, 0.5 * r2)
    }
    #[inline]
    fn beyond_reach(&self, _i: usize, r_min: f64, max_r: f64) -> bool {
        r_min > 2.0 * max_r
    }
}

/// Power (Laguerre) cells: seed `i` owns the points where `|x - p_i|^2 - w_i` is least, so the
/// plane is `x . r <= (|r|^2 + w_i - w_j) / 2` (Aurenhammer 1987, SIAM J. Comput. 16:78).
/// Weights are squared lengths. Equal weights give the Voronoi diagram.
#[derive(Clone, Copy, Debug)]
pub struct Power<'a> {
    weights: &'a [f64],
    max_weight: f64,
}

impl<'a> Power<'a> {
    /// Checks that the weights are finite; one weight per seed is checked by the tessellation.
    pub fn new(weights: &'a [f64]) -> Result<Self, VoronoiError> {
        for (index, &value) in weights.iter().enumerate() {
            if !value.is_finite() {
                return Err(VoronoiError::NonFiniteWeight { index, value });
            }
        }
        let max_weight = weights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Self { weights, max_weight })
    }
}

impl Diagram for Power<'_> {
    #[inline]
    fn plane(&self, i: usize, j: usize, r: [f64; 3], r2: f64) -> ([f64; 3], f64) {
        (r, 0.5 * (r2 + self.weights[i] - self.weights[j]))
    }
    #[inline]
    fn beyond_reach(&self, i: usize, r_min: f64, max_r: f64) -> bool {
        let c = self.max_weight - self.weights[i];
        r_min > 0.0 && (r_min * r_min - c) > 2.0 * r_min * max_r
    }
}

/// Knobs of the tessellation (the defaults suit random seeds).
#[derive(Clone, Copy, Debug)]
pub struct TessellationParams {
    /// Mean number of seeds per grid block.
    pub seeds_per_block: f64,
    /// Seeds closer than this times the domain's length scale are refused as coincident.
    pub coincident_tolerance_rel: f64,
    /// Seeds outside the domain by more than this times the length scale are refused.
    pub outside_tolerance_rel: f64,
    /// Run the cells in parallel with rayon (in the current thread pool).
    pub parallel: bool,
}

impl Default for TessellationParams {
    fn default() -> Self {
        Self { seeds_per_block: 2.0, coincident_tolerance_rel: 1e-10, outside_tolerance_rel: 1e-12, parallel: true }
    }
}

/// A face of a cell: its neighbour, area, outward unit normal and plane offset
/// (`normal . x <= offset` for every point of the cell, in absolute coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    /// The neighbouring seed or wall.
    pub neighbour: Neighbour,
    /// Area (length units squared).
    pub area: f64,
    /// Outward unit normal.
    pub normal: [f64; 3],
    /// Plane offset in absolute coordinates.
    pub offset: f64,
    first_vertex: u32,
    vertex_count: u32,
}

/// A cell as a convex polyhedron: volume, centroid, vertices and faces.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The seed index.
    pub seed: usize,
    /// Volume (length units cubed); 0 for an empty power cell.
    pub volume: f64,
    /// Centroid (absolute coordinates).
    pub centroid: [f64; 3],
    /// Vertices (absolute coordinates). Where four or more planes meet (a degenerate vertex)
    /// the vertex appears more than once, at the same position.
    pub vertices: Vec<[f64; 3]>,
    /// Faces, each with its vertex loop (see [`Cell::face_vertices`]).
    pub faces: Vec<Face>,
    face_vertex_indices: Vec<u32>,
}

impl Cell {
    /// Indices into [`Cell::vertices`] of a face's vertex loop.
    pub fn face_vertices(&self, face: &Face) -> &[u32] {
        let s = face.first_vertex as usize;
        &self.face_vertex_indices[s..s + face.vertex_count as usize]
    }

    /// The neighbouring seeds (walls left out), sorted.
    pub fn neighbours(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .faces
            .iter()
            .filter_map(|f| match f.neighbour {
                Neighbour::Seed(j) => Some(j),
                Neighbour::Wall(_) => None,
            })
            .collect();
        v.sort_unstable();
        v
    }

    /// True for an empty power cell.
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }
}

/// A cell without its geometry: volume, centroid and the area of each face by neighbour.
/// This is what the constrained tessellation needs, at a fraction of the memory of a [`Cell`].
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    /// The seed index.
    pub seed: usize,
    /// Volume (length units cubed).
    pub volume: f64,
    /// Centroid (absolute coordinates).
    pub centroid: [f64; 3],
    /// `(neighbour, face area)` for each face.
    pub faces: Vec<(Neighbour, f64)>,
}

impl CellSummary {
    /// The neighbouring seeds (walls left out), sorted.
    pub fn neighbours(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .faces
            .iter()
            .filter_map(|f| match f.0 {
                Neighbour::Seed(j) => Some(j),
                Neighbour::Wall(_) => None,
            })
            .collect();
        v.sort_unstable();
        v
    }
}

/// How a finished clipped cell turns into the output type: [`Cell`] or [`CellSummary`].
pub trait CellOutput: Send + Sized {
    /// Builds the output from the clipped cell of `seed` at `position`.
    fn build(seed: usize, position: [f64; 3], clip: &mut ClippedCell<'_>) -> Self;
}

/// Read access to a finished cell for [`CellOutput`] implementations.
pub struct ClippedCell<'a> {
    cell: &'a ClipCell,
    scratch: &'a mut FaceScratch,
    area_floor: f64,
}

/// Per-face geometry of a finished cell (relative to the seed).
struct FaceGeometry {
    tag: i64,
    area: f64,
    unit_normal: [f64; 3],
    /// Signed distance of the plane from the seed.
    height: f64,
}

#[derive(Default)]
struct FaceScratch {
    buf: Vec<u32>,
    seen: Vec<u32>,
    faces: Vec<(FaceGeometry, u32, u32)>,
    loops: Vec<u32>,
}

impl ClippedCell<'_> {
    /// Walks the faces once, returning volume and centroid (relative to the seed) and filling
    /// the face list of the scratch.
    fn faces(&mut self) -> (f64, [f64; 3]) {
        let cell = self.cell;
        let s = &mut *self.scratch;
        s.faces.clear();
        s.loops.clear();
        let (mut vol, mut m) = (0.0, [0.0; 3]);
        let floor = self.area_floor;
        let FaceScratch { buf, seen, faces, loops } = s;
        cell.for_each_face(buf, seen, |p, idx| {
            let plane = cell.planes[p];
            let p0 = cell.pos[idx[0] as usize];
            let (mut area, mut c) = (0.0, [0.0; 3]);
            for w in idx[1..].windows(2) {
                let (p1, p2) = (cell.pos[w[0] as usize], cell.pos[w[1] as usize]);
                let a = cross(sub(p1, p0), sub(p2, p0));
                let ta = 0.5 * dot(a, a).sqrt();
                area += ta;
                for k in 0..3 {
                    c[k] += ta * (p0[k] + p1[k] + p2[k]) / 3.0;
                }
            }
            if area <= floor {
                return;
            }
            let nn = dot(plane.normal, plane.normal).sqrt();
            let unit = [plane.normal[0] / nn, plane.normal[1] / nn, plane.normal[2] / nn];
            let height = plane.offset / nn;
            // Pyramid from the seed: volume area * h / 3, centroid at 3/4 of the face centroid.
            vol += area * height / 3.0;
            for k in 0..3 {
                m[k] += height / 3.0 * 0.75 * c[k];
            }
            let first = loops.len() as u32;
            loops.extend_from_slice(idx);
            faces.push((FaceGeometry { tag: plane.tag, area, unit_normal: unit, height }, first, idx.len() as u32));
        });
        let centroid = if vol > 0.0 { [m[0] / vol, m[1] / vol, m[2] / vol] } else { [0.0; 3] };
        (vol, centroid)
    }
}

impl CellOutput for Cell {
    fn build(seed: usize, position: [f64; 3], c: &mut ClippedCell<'_>) -> Self {
        let (volume, centroid) = c.faces();
        let vertices: Vec<[f64; 3]> = c.cell.pos.iter().map(|p| add(*p, position)).collect();
        let faces = c
            .scratch
            .faces
            .iter()
            .map(|(g, first, n)| Face {
                neighbour: Neighbour::from_tag(g.tag),
                area: g.area,
                normal: g.unit_normal,
                offset: g.height + dot(g.unit_normal, position),
                first_vertex: *first,
                vertex_count: *n,
            })
            .collect();
        Cell {
            seed,
            volume,
            centroid: add(centroid, position),
            vertices,
            faces,
            face_vertex_indices: std::mem::take(&mut c.scratch.loops),
        }
    }
}

impl CellOutput for CellSummary {
    fn build(seed: usize, position: [f64; 3], c: &mut ClippedCell<'_>) -> Self {
        let (volume, centroid) = c.faces();
        let faces = c.scratch.faces.iter().map(|(g, _, _)| (Neighbour::from_tag(g.tag), g.area)).collect();
        CellSummary { seed, volume, centroid: add(centroid, position), faces }
    }
}

/// The seeds sorted into a uniform grid of blocks over the domain's bounding box.
#[derive(Clone, Debug)]
pub(crate) struct SeedGrid {
    lo: [f64; 3],
    block: [f64; 3],
    n: [usize; 3],
    start: Vec<u32>,
    /// Seed indices in block order.
    index: Vec<u32>,
    /// Seed positions in block order.
    pos: Vec<[f64; 3]>,
}

impl SeedGrid {
    pub(crate) fn new(domain: &Domain, seeds: &[[f64; 3]], per_block: f64) -> Self {
        let (lo, hi) = domain.bounding_box();
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let vol = ext[0] * ext[1] * ext[2];
        let h = (vol * per_block / seeds.len().max(1) as f64).cbrt();
        let n = [
            ((ext[0] / h).floor() as usize).clamp(1, 1 << 10),
            ((ext[1] / h).floor() as usize).clamp(1, 1 << 10),
            ((ext[2] / h).floor() as usize).clamp(1, 1 << 10),
        ];
        let block = [ext[0] / n[0] as f64, ext[1] / n[1] as f64, ext[2] / n[2] as f64];
        let mut g =
            SeedGrid { lo, block, n, start: vec![0; n[0] * n[1] * n[2] + 1], index: Vec::new(), pos: Vec::new() };
        let ids: Vec<usize> = seeds.iter().map(|p| g.block_id(g.block_of(*p))).collect();
        for &b in &ids {
            g.start[b + 1] += 1;
        }
        for b in 0..g.start.len() - 1 {
            g.start[b + 1] += g.start[b];
        }
        let mut fill = g.start.clone();
        g.index = vec![0; seeds.len()];
        g.pos = vec![[0.0; 3]; seeds.len()];
        for (i, &b) in ids.iter().enumerate() {
            let k = fill[b] as usize;
            fill[b] += 1;
            g.index[k] = i as u32;
            g.pos[k] = seeds[i];
        }
        g
    }

    fn block_of(&self, p: [f64; 3]) -> [usize; 3] {
        let mut b = [0; 3];
        for a in 0..3 {
            let f = ((p[a] - self.lo[a]) / self.block[a]).floor();
            b[a] = if f <= 0.0 { 0 } else { (f as usize).min(self.n[a] - 1) };
        }
        b
    }

    fn block_id(&self, b: [usize; 3]) -> usize {
        b[0] + self.n[0] * (b[1] + self.n[1] * b[2])
    }

    /// Pushes `(|r|^2, grid slot)` for the seeds of the blocks at Chebyshev distance `s` from `b`.
    fn gather_shell(&self, b: [usize; 3], s: usize, origin: [f64; 3], out: &mut Vec<(f64, u32)>) {
        let s = s as isize;
        let range = |a: usize| -> (isize, isize) {
            let c = b[a] as isize;
            ((c - s).max(0), (c + s).min(self.n[a] as isize - 1))
        };
        let (x0, x1) = range(0);
        let (y0, y1) = range(1);
        let (z0, z1) = range(2);
        let bx = b[0] as isize;
        for z in z0..=z1 {
            let dz = (z - b[2] as isize).abs();
            for y in y0..=y1 {
                let dy = (y - b[1] as isize).abs();
                let full = dz == s || dy == s;
                let mut x = x0;
                while x <= x1 {
                    let dx = (x - bx).abs();
                    if full || dx == s {
                        let id = self.block_id([x as usize, y as usize, z as usize]);
                        for k in self.start[id]..self.start[id + 1] {
                            let p = self.pos[k as usize];
                            let r = sub(p, origin);
                            out.push((dot(r, r), k));
                        }
                        x += 1;
                    } else {
                        // Jump across the interior of the shell.
                        x = bx + s;
                    }
                }
            }
        }
    }
}

/// Per-thread working memory.
#[derive(Default)]
pub(crate) struct Workspace {
    clip: ClipCell,
    candidates: Vec<(f64, u32)>,
    scratch: FaceScratch,
}

/// The inputs every cell needs, checked once.
pub(crate) struct Setup<'a> {
    pub domain: &'a Domain,
    pub seeds: &'a [[f64; 3]],
    pub grid: SeedGrid,
    pub coincident: f64,
    pub clip_tolerance: f64,
    pub area_floor: f64,
}

pub(crate) fn validate_seeds(
    domain: &Domain,
    seeds: &[[f64; 3]],
    params: &TessellationParams,
) -> Result<(), VoronoiError> {
    if seeds.is_empty() {
        return Err(VoronoiError::NoSeeds);
    }
    for (p, name) in [
        (params.seeds_per_block, "seeds_per_block"),
        (params.coincident_tolerance_rel, "coincident_tolerance_rel"),
        (params.outside_tolerance_rel, "outside_tolerance_rel"),
    ] {
        if !(p.is_finite() && p > 0.0) {
            return Err(VoronoiError::InvalidParameter { name, value: p, reason: "must be finite and positive" });
        }
    }
    let tol = params.outside_tolerance_rel * domain.length_scale();
    for (index, &position) in seeds.iter().enumerate() {
        if position.iter().any(|c| !c.is_finite()) {
            return Err(VoronoiError::NonFiniteSeed { index, position });
        }
        let distance = domain.outside_distance(position);
        if distance > tol {
            return Err(VoronoiError::SeedOutsideDomain { index, position, distance });
        }
    }
    Ok(())
}

impl<'a> Setup<'a> {
    pub(crate) fn new(
        domain: &'a Domain,
        seeds: &'a [[f64; 3]],
        params: &TessellationParams,
    ) -> Result<Self, VoronoiError> {
        validate_seeds(domain, seeds, params)?;
        let l = domain.length_scale();
        Ok(Setup {
            domain,
            seeds,
            grid: SeedGrid::new(domain, seeds, params.seeds_per_block),
            coincident: params.coincident_tolerance_rel * l,
            clip_tolerance: 1e-14 * l,
            area_floor: 1e-28 * l * l,
        })
    }

    /// Clips the cell of seed `i` in `ws.clip`. Returns `Ok(false)` for an empty cell.
    pub(crate) fn compute<D: Diagram>(&self, i: usize, diagram: &D, ws: &mut Workspace) -> Result<bool, VoronoiError> {
        let s = self.seeds[i];
        let d = self.domain;
        let clip = &mut ws.clip;
        clip.reset_box(sub(d.lo, s), sub(d.hi, s), d.box_tags, self.clip_tolerance);
        for (w, tag) in &d.extra_walls {
            let h = w.offset - dot(w.normal, s);
            if h * h < clip.max_r2 || h < 0.0 {
                match clip.clip(w.normal, h, *tag) {
                    Clip::Empty => return Ok(false),
                    Clip::Topology => return Err(VoronoiError::DegenerateCell { index: i }),
                    _ => {}
                }
            }
        }
        let g = &self.grid;
        let b = g.block_of(s);
        // Distance from the seed to the faces of its own block: a lower bound on the distance
        // to any seed two or more blocks away, once (shell - 1) block widths are added.
        let mut delta = f64::INFINITY;
        let mut hmin = f64::INFINITY;
        for a in 0..3 {
            let b0 = g.lo[a] + b[a] as f64 * g.block[a];
            delta = delta.min((s[a] - b0).max(0.0)).min((b0 + g.block[a] - s[a]).max(0.0));
            hmin = hmin.min(g.block[a]);
        }
        let max_shell = g.n[0].max(g.n[1]).max(g.n[2]);
        let mut shell = 0;
        while shell <= max_shell {
            if shell >= 2 {
                let r_min = (shell - 1) as f64 * hmin + delta;
                if diagram.beyond_reach(i, r_min, clip.max_radius()) {
                    break;
                }
            }
            let cand = &mut ws.candidates;
            cand.clear();
            g.gather_shell(b, shell, s, cand);
            if shell == 0 {
                shell += 1;
                g.gather_shell(b, shell, s, cand);
            }
            cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            for &(r2, k) in cand.iter() {
                let j = g.index[k as usize] as usize;
                if j == i {
                    continue;
                }
                if r2 < self.coincident * self.coincident {
                    return Err(VoronoiError::CoincidentSeeds {
                        first: i.min(j),
                        second: i.max(j),
                        distance: r2.sqrt(),
                        tolerance: self.coincident,
                    });
                }
                let r = sub(g.pos[k as usize], s);
                let (n, off) = diagram.plane(i, j, r, r2);
                // Skip planes beyond the farthest vertex: off / |n| >= R.
                if off > 0.0 && off * off >= r2 * clip.max_r2 {
                    continue;
                }
                match clip.clip(n, off, j as i64) {
                    Clip::Empty => return Ok(false),
                    Clip::Topology => return Err(VoronoiError::DegenerateCell { index: i }),
                    _ => {}
                }
            }
            shell += 1;
        }
        Ok(true)
    }

    pub(crate) fn output<C: CellOutput>(&self, i: usize, nonempty: bool, ws: &mut Workspace) -> C {
        if !nonempty {
            ws.clip.tri.clear();
            ws.clip.pos.clear();
        }
        let mut clipped = ClippedCell { cell: &ws.clip, scratch: &mut ws.scratch, area_floor: self.area_floor };
        C::build(i, self.seeds[i], &mut clipped)
    }

    pub(crate) fn cell<D: Diagram, C: CellOutput>(
        &self,
        i: usize,
        diagram: &D,
        ws: &mut Workspace,
    ) -> Result<C, VoronoiError> {
        let ok = self.compute(i, diagram, ws)?;
        Ok(self.output(i, ok, ws))
    }
}

/// Tessellates the domain with the cells of `diagram` (see [`tessellate`] and
/// [`tessellate_power`]), returning one cell per seed in seed order.
pub fn tessellate_with<D: Diagram, C: CellOutput>(
    domain: &Domain,
    seeds: &[[f64; 3]],
    diagram: &D,
    params: &TessellationParams,
) -> Result<Vec<C>, VoronoiError> {
    let setup = Setup::new(domain, seeds, params)?;
    if params.parallel {
        (0..seeds.len()).into_par_iter().map_init(Workspace::default, |ws, i| setup.cell(i, diagram, ws)).collect()
    } else {
        let mut ws = Workspace::default();
        (0..seeds.len()).map(|i| setup.cell(i, diagram, &mut ws)).collect()
    }
}

/// The bounded Voronoi tessellation of `seeds` in `domain`: one cell per seed, in seed order.
///
/// Refuses an empty seed list, non-finite seeds, seeds outside the domain (beyond
/// `outside_tolerance_rel` times the domain size; a seed on a wall is fine) and coincident seeds
/// (closer than `coincident_tolerance_rel` times the domain size).
///
/// # Example
/// ```
/// use voronoi_cvt::{tessellate, Cell, Domain, TessellationParams};
/// let domain = Domain::unit_cube();
/// let seeds = [[0.25, 0.5, 0.5], [0.75, 0.5, 0.5]];
/// let cells: Vec<Cell> = tessellate(&domain, &seeds, &TessellationParams::default()).unwrap();
/// assert!((cells[0].volume - 0.5).abs() < 1e-15);
/// assert_eq!(cells[0].neighbours(), vec![1]);
/// ```
pub fn tessellate<C: CellOutput>(
    domain: &Domain,
    seeds: &[[f64; 3]],
    params: &TessellationParams,
) -> Result<Vec<C>, VoronoiError> {
    tessellate_with(domain, seeds, &Voronoi, params)
}

/// The bounded power (Laguerre) tessellation with one weight (a squared length) per seed.
/// A cell can be empty (volume 0, no faces) when its weight is dominated by its neighbours'.
pub fn tessellate_power<C: CellOutput>(
    domain: &Domain,
    seeds: &[[f64; 3]],
    weights: &[f64],
    params: &TessellationParams,
) -> Result<Vec<C>, VoronoiError> {
    if weights.len() != seeds.len() {
        return Err(VoronoiError::LengthMismatch { what: "weights", got: weights.len(), expected: seeds.len() });
    }
    tessellate_with(domain, seeds, &Power::new(weights)?, params)
}
