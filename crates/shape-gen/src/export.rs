//! Mesh export: Wavefront OBJ and ASCII STL. For ParaView the CLI hands the meshes (`TriMesh::vertices` and
//! `faces`) to `vtk-xml`; this crate writes no VTK format.

use crate::error::{Result, ShapeError};
use crate::mesh::{cross, norm, sub, TriMesh};
use std::io::Write;

fn io(what: &'static str) -> impl Fn(std::io::Error) -> ShapeError {
    move |e| ShapeError::Io { what, message: e.to_string() }
}

/// Places meshes on a square grid in the x-y plane, `spacing` apart (for viewing a population).
pub fn layout_grid(meshes: &[TriMesh], spacing: f64) -> Vec<TriMesh> {
    let side = (meshes.len() as f64).sqrt().ceil().max(1.0) as usize;
    meshes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let (dx, dy) = ((i % side) as f64 * spacing, (i / side) as f64 * spacing);
            m.mapped(|v| [v[0] + dx, v[1] + dy, v[2]])
        })
        .collect()
}

/// Writes the meshes as one OBJ file with an object `particle_<i>` per mesh.
pub fn write_obj(meshes: &[TriMesh], mut w: impl Write) -> Result<()> {
    let e = io("OBJ");
    writeln!(w, "# aggpack shape-gen: {} particles", meshes.len()).map_err(&e)?;
    let mut base = 1usize;
    for (i, m) in meshes.iter().enumerate() {
        writeln!(w, "o particle_{i}").map_err(&e)?;
        for v in &m.vertices {
            writeln!(w, "v {:.9} {:.9} {:.9}", v[0], v[1], v[2]).map_err(&e)?;
        }
        for f in &m.faces {
            writeln!(w, "f {} {} {}", f[0] as usize + base, f[1] as usize + base, f[2] as usize + base).map_err(&e)?;
        }
        base += m.vertices.len();
    }
    Ok(())
}

/// Writes the meshes as one ASCII STL solid.
pub fn write_stl(meshes: &[TriMesh], mut w: impl Write) -> Result<()> {
    let e = io("STL");
    writeln!(w, "solid aggpack").map_err(&e)?;
    for m in meshes {
        for f in &m.faces {
            let (a, b, c) = (m.vertices[f[0] as usize], m.vertices[f[1] as usize], m.vertices[f[2] as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let l = norm(n).max(f64::MIN_POSITIVE);
            writeln!(w, "facet normal {:.6e} {:.6e} {:.6e}\n outer loop", n[0] / l, n[1] / l, n[2] / l).map_err(&e)?;
            for v in [a, b, c] {
                writeln!(w, "  vertex {:.9e} {:.9e} {:.9e}", v[0], v[1], v[2]).map_err(&e)?;
            }
            writeln!(w, " endloop\nendfacet").map_err(&e)?;
        }
    }
    writeln!(w, "endsolid aggpack").map_err(&e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::geodesic_sphere;

    #[test]
    fn exports_have_the_right_counts() {
        let ms = layout_grid(&[geodesic_sphere(1), geodesic_sphere(1)], 3.0);
        let mut obj = Vec::new();
        write_obj(&ms, &mut obj).unwrap();
        let s = String::from_utf8(obj).unwrap();
        assert_eq!(s.lines().filter(|l| l.starts_with("v ")).count(), 84);
        assert_eq!(s.lines().filter(|l| l.starts_with("f ")).count(), 160);
        assert!(s.contains("f 43 "), "second object indices are offset");
        let mut stl = Vec::new();
        write_stl(&ms, &mut stl).unwrap();
        assert_eq!(String::from_utf8(stl).unwrap().matches("facet normal").count(), 160);
        assert_eq!(ms[1].vertices[0][0] - ms[0].vertices[0][0], 3.0);
    }
}
