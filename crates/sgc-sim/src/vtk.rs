//! VTK snapshots (legacy ASCII polydata: points with `radius` and `coarse` point data), readable by
//! ParaView's glyph filter. Written by hand: it is thirty lines, and a VTK crate would add a
//! dependency tree for one file format version.

use crate::error::SgcError;
use crate::vec3::V3;
use std::io::Write;

/// Writes the spheres to `path` (creating its folder).
pub fn write_spheres(
    path: &std::path::Path,
    centres: &[V3],
    radii: &[f64],
    is_coarse: &[bool],
) -> Result<(), SgcError> {
    let io = |source| SgcError::Io { path: path.display().to_string(), source };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let n = centres.len();
    let mut s =
        format!("# vtk DataFile Version 3.0\naggpack sgc-sim spheres\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n");
    for c in centres {
        s.push_str(&format!("{:e} {:e} {:e}\n", c[0], c[1], c[2]));
    }
    s.push_str(&format!("POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n"));
    for r in radii {
        s.push_str(&format!("{r:e}\n"));
    }
    s.push_str("SCALARS coarse int 1\nLOOKUP_TABLE default\n");
    for c in is_coarse {
        s.push_str(if *c { "1\n" } else { "0\n" });
    }
    f.write_all(s.as_bytes()).map_err(io)?;
    f.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    #[test]
    fn writes_a_readable_file() {
        let p = std::env::temp_dir().join(format!("sgc-vtk-{}/a.vtk", std::process::id()));
        super::write_spheres(&p, &[[0.0, 1.0, 2.0]], &[0.5], &[true]).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        assert!(t.contains("POINTS 1 double") && t.contains("5e-1") && t.ends_with("1\n"));
        let _ = std::fs::remove_dir_all(p.parent().unwrap());
    }
}
