//! ParaView output of the CLI, every file through the binary VTK XML writer (`vtk-xml`): dem-core spheres and
//! walls (`dem run`), the compactor's snapshots (`sgc run`, `sweep run`, `study`) with their `.pvd` series,
//! shape-gen meshes (`shapes generate --vtk`, `pack -o`) and Voronoi cells (`pack --cells-vtk`).

use anyhow::{bail, Context, Result};
use dem_core::math::{add, cross, norm, scale, V3};
use dem_core::{Spheres, Wall, WallShape};
use std::path::{Path, PathBuf};
use vtk_xml::{write_vtp, write_vtu, Cells, Field, Pvd, Topology, Values};

/// Spheres as an unstructured grid of vertices with radius, velocity, angular velocity, force, material and body
/// ([`body_ids`]).
pub fn write_spheres(path: &Path, sp: &Spheres) -> Result<u64> {
    let material: Vec<i32> = sp.material.iter().map(|&m| m as i32).collect();
    let body = body_ids(sp);
    let fields = [
        Field::scalar("radius_m", &sp.radius),
        Field::vector("velocity_m_s", &sp.vel),
        Field::vector("angular_velocity_rad_s", &sp.omega),
        Field::vector("force_n", &sp.force),
        Field { name: "material", components: 1, values: Values::I32(&material) },
        Field { name: "body", components: 1, values: Values::I64(&body) },
    ];
    write_vtu(path, &sp.pos, Topology::Vertices, &fields, &[]).with_context(|| format!("writing {}", path.display()))
}

/// The body of each sphere: a clump member its clump's index, a free sphere its own number after the clumps
/// (the free spheres counted in order), so that spheres of one body share one id and every body has one.
pub fn body_ids(sp: &Spheres) -> Vec<i64> {
    if sp.body.is_empty() {
        return (0..sp.len() as i64).collect();
    }
    let clumps = sp.body.iter().filter(|&&b| b != dem_core::particles::FREE).map(|&b| b as i64 + 1).max().unwrap_or(0);
    let mut next = clumps;
    sp.body
        .iter()
        .map(|&b| {
            if b == dem_core::particles::FREE {
                next += 1;
                next - 1
            } else {
                b as i64
            }
        })
        .collect()
}

/// Polygons of the walls: a plane as a square of half-side `extent_m` about its point, a cylinder as a tube of
/// 32 facets. Returns points, connectivity, offsets and the wall index of each polygon.
pub fn wall_polygons(walls: &[Wall], extent_m: f64) -> (Vec<V3>, Vec<i64>, Vec<i64>, Vec<i32>) {
    let (mut pts, mut conn, mut off, mut which) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let frame = |n: V3| {
        let a = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let u = cross(n, a);
        let u = scale(u, 1.0 / norm(u));
        (u, cross(n, u))
    };
    for (k, w) in walls.iter().enumerate() {
        let b = pts.len() as i64;
        match w.shape {
            WallShape::Plane { point_m, normal } => {
                let (u, v) = frame(normal);
                for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    pts.push(add(point_m, add(scale(u, su * extent_m), scale(v, sv * extent_m))));
                }
                conn.extend([b, b + 1, b + 2, b + 3]);
                off.push(conn.len() as i64);
                which.push(k as i32);
            }
            WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
                let (u, v) = frame(axis);
                let m = 32;
                for j in 0..m {
                    let t = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
                    let rad = add(scale(u, radius_m * t.cos()), scale(v, radius_m * t.sin()));
                    pts.push(add(base_m, rad));
                    pts.push(add(add(base_m, rad), scale(axis, length_m)));
                }
                for j in 0..m as i64 {
                    let j1 = (j + 1) % m as i64;
                    conn.extend([b + 2 * j, b + 2 * j1, b + 2 * j1 + 1, b + 2 * j + 1]);
                    off.push(conn.len() as i64);
                    which.push(k as i32);
                }
            }
        }
    }
    (pts, conn, off, which)
}

/// The walls as polydata with a `wall` index per polygon.
pub fn write_walls(path: &Path, walls: &[Wall], extent_m: f64) -> Result<u64> {
    let (pts, conn, off, which) = wall_polygons(walls, extent_m);
    let cells = Cells { connectivity: &conn, offsets: &off };
    let cd = [Field { name: "wall", components: 1, values: Values::I32(&which) }];
    write_vtp(path, &pts, Topology::Polygons(cells), &[], &cd).with_context(|| format!("writing {}", path.display()))
}

/// A `.pvd` series rewritten after every snapshot, so that a running job can be watched.
pub struct Series {
    path: PathBuf,
    pvd: Pvd,
}

impl Series {
    /// A series written to `path`.
    pub fn new(path: PathBuf) -> Self {
        Series { path, pvd: Pvd::new() }
    }
    /// Adds `file` (in the series' folder) at `time_s` as `part`, and rewrites the series.
    pub fn push(&mut self, time_s: f64, part: u32, file: &Path) -> Result<()> {
        let name = file.file_name().map(PathBuf::from).unwrap_or_else(|| file.to_path_buf());
        self.pvd.push(time_s, part, name);
        self.pvd.write(&self.path).with_context(|| format!("writing {}", self.path.display()))
    }
}

/// Refuses an output path that does not end in `.ext` (ParaView picks its reader by the extension), naming `flag`
/// and the name to give instead; `-` (stdout) passes.
pub fn check_extension(path: &Path, ext: &str, flag: &str) -> Result<()> {
    if crate::files::is_std(path) || path.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
        return Ok(());
    }
    let legacy = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("vtk")) {
        " (the legacy ASCII .vtk format is no longer written)"
    } else {
        ""
    };
    bail!(
        "{flag} {}: writes binary VTK XML (.{ext}){legacy}; give a file name ending in .{ext}, such as {}",
        path.display(),
        path.with_extension(ext).display()
    )
}

/// Polygons being assembled for [`write_vtp_to`](vtk_xml::write_vtp_to): the points of every mesh, the point
/// indices of each polygon (offset by its mesh's first point), the polygons' ends and their owners.
#[derive(Default)]
struct Polygons {
    points: Vec<V3>,
    connectivity: Vec<i64>,
    offsets: Vec<i64>,
    /// Owner (particle or cell id) of each polygon.
    owner: Vec<i64>,
}

impl Polygons {
    fn with_capacity(points: usize, indices: usize, polygons: usize) -> Self {
        Polygons {
            points: Vec::with_capacity(points),
            connectivity: Vec::with_capacity(indices),
            offsets: Vec::with_capacity(polygons),
            owner: Vec::with_capacity(polygons),
        }
    }
    fn write(&self, w: &mut dyn std::io::Write, owner: &str) -> Result<()> {
        let cells = Cells { connectivity: &self.connectivity, offsets: &self.offsets };
        let cd = [Field { name: owner, components: 1, values: Values::I64(&self.owner) }];
        vtk_xml::write_vtp_to(w, &self.points, Topology::Polygons(cells), &[], &cd)?;
        Ok(())
    }
}

/// Triangle meshes (shape-gen particles) as polydata triangles with a `particle_id` per triangle (the mesh's
/// index), written to `w`.
pub fn write_meshes_to(w: &mut dyn std::io::Write, meshes: &[shape_gen::mesh::TriMesh]) -> Result<()> {
    let nv: usize = meshes.iter().map(|m| m.vertices.len()).sum();
    let nf: usize = meshes.iter().map(|m| m.faces.len()).sum();
    let mut p = Polygons::with_capacity(nv, 3 * nf, nf);
    for (k, m) in meshes.iter().enumerate() {
        let base = p.points.len() as i64;
        p.points.extend_from_slice(&m.vertices);
        for f in &m.faces {
            p.connectivity.extend(f.iter().map(|&i| base + i64::from(i)));
            p.offsets.push(p.connectivity.len() as i64);
            p.owner.push(k as i64);
        }
    }
    p.write(w, "particle_id")
}

/// Voronoi (power) cells as polydata polygons, one per face, with the `cell_id` (the cell's seed) of each face,
/// written to `w`.
pub fn write_cells_to(w: &mut dyn std::io::Write, cells: &[voronoi_cvt::Cell]) -> Result<()> {
    let nv: usize = cells.iter().map(|c| c.vertices.len()).sum();
    let nf: usize = cells.iter().map(|c| c.faces.len()).sum();
    let ni: usize = cells.iter().flat_map(|c| c.faces.iter().map(|f| c.face_vertices(f).len())).sum();
    let mut p = Polygons::with_capacity(nv, ni, nf);
    for c in cells {
        let base = p.points.len() as i64;
        p.points.extend_from_slice(&c.vertices);
        for f in &c.faces {
            p.connectivity.extend(c.face_vertices(f).iter().map(|&i| base + i64::from(i)));
            p.offsets.push(p.connectivity.len() as i64);
            p.owner.push(c.seed as i64);
        }
    }
    p.write(w, "cell_id")
}

/// The compactor's snapshots as ParaView files in the folder the spec names (`output.vtk_dir`):
/// `<dir>/<name>_<gyration>.vtu` (vertices with `radius_m`, `coarse` and `particle_id`) and the series
/// `<dir>/<name>.pvd`, whose time is the gyration number, rewritten after each snapshot.
#[derive(Default)]
pub struct SgcSnapshots {
    /// The folder, from the first snapshot on.
    dir: Option<PathBuf>,
    /// The series, from the first snapshot on.
    series: Option<Series>,
    /// A resumed run: its series starts with the snapshots of the run before the checkpoint found in `dir`.
    resumed: bool,
    /// Files written.
    pub written: usize,
}

impl SgcSnapshots {
    /// Snapshots of a run; `resumed` for a run continued from a checkpoint.
    pub fn new(resumed: bool) -> Self {
        SgcSnapshots { resumed, ..Self::default() }
    }
    /// The folder of the files (once one is written).
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }
    /// Writes one snapshot and rewrites the series.
    pub fn write(&mut self, f: &sgc_sim::Snapshot) -> Result<()> {
        let coarse: Vec<u8> = f.coarse.iter().map(|&c| u8::from(c)).collect();
        let ids: Vec<i64> = f.particle_ids().into_iter().map(|i| i as i64).collect();
        let fields = [
            Field::scalar("radius_m", f.radii),
            Field { name: "coarse", components: 1, values: Values::U8(&coarse) },
            Field { name: "particle_id", components: 1, values: Values::I64(&ids) },
        ];
        let path = f.dir.join(format!("{}_{:04}.vtu", f.name, f.gyration));
        write_vtu(&path, f.centres, Topology::Vertices, &fields, &[])
            .with_context(|| format!("writing {}", path.display()))?;
        self.written += 1;
        if self.series.is_none() {
            let mut s = Series::new(f.dir.join(format!("{}.pvd", f.name)));
            if self.resumed {
                for (n, p) in earlier(f.dir, f.name, f.gyration) {
                    s.push(f64::from(n), 0, &p)?;
                }
            }
            self.series = Some(s);
            self.dir = Some(f.dir.to_path_buf());
        }
        self.series.as_mut().map_or(Ok(()), |s| s.push(f64::from(f.gyration), 0, &path))
    }
}

/// The snapshots `<name>_<n>.vtu` in `dir` with `n < before`, by gyration (those of a run before its checkpoint).
fn earlier(dir: &Path, name: &str, before: u32) -> Vec<(u32, PathBuf)> {
    let prefix = format!("{name}_");
    let mut found: Vec<(u32, PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let n: u32 = p.file_name()?.to_str()?.strip_prefix(&prefix)?.strip_suffix(".vtu")?.parse().ok()?;
            (n < before).then_some((n, p))
        })
        .collect();
    found.sort();
    found
}

/// An observer that writes the compactor's snapshots ([`SgcSnapshots`]) and passes everything else on.
pub struct WithSnapshots<'a, O: sgc_sim::Observer> {
    /// The observer of the run (progress).
    pub inner: &'a mut O,
    /// The snapshot files.
    pub out: SgcSnapshots,
}

impl<O: sgc_sim::Observer> sgc_sim::Observer for WithSnapshots<'_, O> {
    fn plan(&mut self, dt_s: f64, phases: &[(&'static str, u64)]) {
        self.inner.plan(dt_s, phases);
    }
    fn phase(&mut self, name: &str, expected_steps: u64) {
        self.inner.phase(name, expected_steps);
    }
    fn progress(&mut self, steps: u64) {
        self.inner.progress(steps);
    }
    fn gyration(&mut self, record: &sgc_sim::GyrationRecord) {
        self.inner.gyration(record);
    }
    fn snapshot(&mut self, frame: &sgc_sim::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        self.inner.snapshot(frame)?;
        self.out.write(frame).map_err(|e| format!("{e:#}").into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clump_members_share_their_clump_id_and_free_spheres_follow() {
        use dem_core::particles::FREE;
        let sp = Spheres { pos: vec![[0.0; 3]; 5], body: vec![0, 0, FREE, 1, FREE], ..Spheres::default() };
        assert_eq!(body_ids(&sp), vec![0, 0, 2, 1, 3]);
        let free = Spheres { pos: vec![[0.0; 3]; 3], ..Spheres::default() };
        assert_eq!(body_ids(&free), vec![0, 1, 2]);
    }

    #[test]
    fn walls_come_back_as_their_polygons() {
        let walls = [
            Wall::plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Wall::cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.01, 0.02),
        ];
        let p = std::env::temp_dir().join(format!("aggpack-walls-{}.vtp", std::process::id()));
        write_walls(&p, &walls, 0.05).unwrap();
        let back = vtk_xml::read(&p).unwrap();
        // A square and 32 facets, each facet from z = 0 to z = 0.02 at r = 0.01.
        assert_eq!(back.points.len(), 4 + 64);
        assert_eq!(back.array("Polys", "offsets").unwrap().i64s().unwrap().len(), 33);
        let wall = back.array("CellData", "wall").unwrap().i64s().unwrap();
        assert_eq!(wall.iter().filter(|&&w| w == 1).count(), 32);
        for q in &back.points[4..] {
            assert!(((q[0] * q[0] + q[1] * q[1]).sqrt() - 0.01).abs() < 1e-15 && (q[2] == 0.0 || q[2] == 0.02));
        }
        assert!(back.points[..4].iter().all(|q| q[2] == 0.0 && q[0].abs() == 0.05));
        let _ = std::fs::remove_file(&p);
    }
}
