//! Particle files: `x y z r` clouds (the shared settle clouds) and CSV state. ParaView output is the CLI's, through
//! `vtk-xml`: this crate hands it spheres and walls and knows no file format for it.

use std::io::Write;
use std::path::Path;

use crate::error::DemError;
use crate::Spheres;

/// Parses an `x y z r` cloud (metres; whitespace or comma separated; `#` starts a comment; blank lines skipped).
pub fn parse_cloud(text: &str, path: &Path) -> Result<Vec<[f64; 4]>, DemError> {
    let mut out = Vec::new();
    // A UTF-8 byte order mark (some editors write one) is not part of the first number.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (ln, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let err = |message: String| DemError::CloudFile { path: path.to_path_buf(), line: ln + 1, message };
        let fields: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()).collect();
        // Exactly four: a file with more columns (`id x y z r`, or velocities after r) would otherwise be read
        // with its columns shifted, silently.
        if fields.len() != 4 {
            return Err(err(format!("expected 4 numbers `x y z r`, found {}: {line:?}", fields.len())));
        }
        let mut v = [0.0; 4];
        for (k, name) in ["x", "y", "z", "r"].iter().enumerate() {
            v[k] = fields[k].parse::<f64>().map_err(|_| err(format!("{name} = {:?} is not a number", fields[k])))?;
            if !v[k].is_finite() {
                return Err(err(format!("{name} = {} is not finite", fields[k])));
            }
        }
        if v[3] <= 0.0 {
            return Err(err(format!("r = {} must be > 0", v[3])));
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(DemError::CloudFile { path: path.to_path_buf(), line: 0, message: "no particles".into() });
    }
    Ok(out)
}

/// Reads an `x y z r` cloud file.
pub fn read_cloud(path: &Path) -> Result<Vec<[f64; 4]>, DemError> {
    let text = std::fs::read_to_string(path).map_err(|e| DemError::io(path, e))?;
    parse_cloud(&text, path)
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DemError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default()
    ));
    {
        let mut f = std::fs::File::create(&tmp).map_err(|e| DemError::io(&tmp, e))?;
        f.write_all(bytes).map_err(|e| DemError::io(&tmp, e))?;
        f.sync_all().map_err(|e| DemError::io(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| DemError::io(path, e))
}

/// The spheres as an `x y z r` text (full precision, round-trips exactly).
pub fn cloud_text(sp: &Spheres) -> String {
    let mut s = String::with_capacity(sp.len() * 80);
    s.push_str("# x_m y_m z_m r_m\n");
    for i in 0..sp.len() {
        let p = sp.pos[i];
        s.push_str(&format!("{:e} {:e} {:e} {:e}\n", p[0], p[1], p[2], sp.radius[i]));
    }
    s
}

/// Writes the spheres as an `x y z r` file (atomically).
pub fn write_cloud(path: &Path, sp: &Spheres) -> Result<(), DemError> {
    write_atomic(path, cloud_text(sp).as_bytes())
}

/// Writes the particle state as CSV: id, position, radius, velocity, angular velocity, force.
pub fn write_csv(path: &Path, sp: &Spheres) -> Result<(), DemError> {
    let mut s = String::with_capacity(sp.len() * 200);
    s.push_str("id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_n,fy_n,fz_n\n");
    for i in 0..sp.len() {
        let (p, v, w, f) = (sp.pos[i], sp.vel[i], sp.omega[i], sp.force[i]);
        s.push_str(&format!(
            "{i},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p[0], p[1], p[2], sp.radius[i], v[0], v[1], v[2], w[0], w[1], w[2], f[0], f[1], f[2]
        ));
    }
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cloud_errors_name_line_and_field() {
        let p = Path::new("c.txt");
        assert_eq!(parse_cloud("# h\n1 2 3 0.5\n\n4,5,6,0.25\n", p).unwrap().len(), 2);
        let e = parse_cloud("1 2 3 0.5\n1 2 x 0.5\n", p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("z = \"x\""), "{e}");
        let e = parse_cloud("1 2 3 -1\n", p).unwrap_err().to_string();
        assert!(e.contains("r = -1"), "{e}");
        let e = parse_cloud("1 2 3\n", p).unwrap_err().to_string();
        assert!(e.contains("expected 4"), "{e}");
        assert!(parse_cloud("1 2 NaN 1\n", p).is_err());
        assert!(parse_cloud("# only comments\n", p).is_err());
        // Extra columns are refused (they would be read shifted), a byte order mark is skipped.
        let e = parse_cloud("1 2 3 0.5\n7 1 2 3 0.5\n", p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("found 5"), "{e}");
        assert_eq!(parse_cloud("\u{feff}1 2 3 0.5\n", p).unwrap(), vec![[1.0, 2.0, 3.0, 0.5]]);
    }
}
