//! ParaView output of the CLI: dem-core spheres and walls handed to the binary VTK XML writer (`vtk-xml`), and
//! `.pvd` series that make numbered snapshots one time series.

use anyhow::{Context, Result};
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
