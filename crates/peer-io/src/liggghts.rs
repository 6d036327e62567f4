//! The LIGGGHTS-PUBLIC 3.8 deck: `pair_style gran` with per-type property tables, primitive walls where the
//! wall is static and axis-aligned (or a cylinder sliding along its axis, `shear`), STL mesh walls moved by
//! `move/mesh` otherwise.

use crate::export::{atoms_format, num, ATOMS_DUMP, DATA_FILE, PAIRS_DUMP};
use crate::model::{Law, PeerModel};
use crate::{Peer, PeerError};
use dem_core::math::V3;
use dem_core::{PairProperty, WallShape};
use std::fmt::Write as _;

fn unsupported(what: String, why: &str) -> PeerError {
    PeerError::Unsupported { peer: Peer::Liggghts.name(), what, why: why.into() }
}

/// The unit axis index (0, 1, 2) `v` lies along, if any.
pub(crate) fn axis_of(v: V3) -> Option<usize> {
    (0..3).find(|&c| (v[c].abs() - 1.0).abs() < 1e-12 && (0..3).all(|d| d == c || v[d].abs() < 1e-12))
}

fn is_zero(v: V3) -> bool {
    v.iter().all(|&x| x == 0.0)
}

/// A `peratomtypepair` table of `n` types, row after row.
fn pair_table(name: &str, prop: &str, n: usize, f: impl Fn(usize, usize) -> f64) -> String {
    let mut s = format!("fix {name} all property/global {prop} peratomtypepair {n}");
    for a in 0..n {
        for b in 0..n {
            s.push(' ');
            s.push_str(&num(f(a, b)));
        }
    }
    s.push('\n');
    s
}

/// The model words of `pair_style gran` and `fix wall/gran`, and the model keywords, which `pair_style gran`
/// takes after the models and `fix wall/gran` only after the wall's geometry (before it, LIGGGHTS 3.8 refuses
/// `primitive` and `mesh` as unknown arguments).
pub(crate) fn model_words(law: Law) -> (&'static str, &'static str) {
    match law {
        Law::Hertz { rolling: false, .. } => ("model hertz tangential history", ""),
        Law::Hertz { rolling: true, .. } => ("model hertz tangential history rolling_friction cdt", ""),
        Law::Linear { .. } => ("model hooke/stiffness tangential history", " absolute_damping on"),
    }
}

/// A square of half-side `h` in the plane through `p` with unit normal `n`, as ASCII STL (two triangles
/// facing `n`).
pub(crate) fn plane_stl(name: &str, p: V3, n: V3, h: f64) -> String {
    let a = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = dem_core::math::cross(n, a);
    let u = dem_core::math::scale(u, 1.0 / dem_core::math::norm(u));
    let v = dem_core::math::cross(n, u);
    let corner = |su: f64, sv: f64| -> V3 { std::array::from_fn(|c| p[c] + h * (su * u[c] + sv * v[c])) };
    let q = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
    let mut s = format!("solid {name}\n");
    for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
        let _ = writeln!(s, "  facet normal {} {} {}\n    outer loop", num(n[0]), num(n[1]), num(n[2]));
        for x in tri {
            let _ = writeln!(s, "      vertex {} {} {}", num(x[0]), num(x[1]), num(x[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    let _ = writeln!(s, "endsolid {name}");
    s
}

/// The deck's settings, data file, property tables, pair style and time step: everything before the walls.
pub(crate) fn preamble(m: &PeerModel, notes: &mut Vec<String>) -> Result<String, PeerError> {
    let n = m.types.len();
    let mut s = String::new();
    s.push_str(
        "units           si\natom_style      granular\natom_modify     map array\nboundary        f f f\n\
         newton          off\ncommunicate     single vel yes\n",
    );
    let _ = writeln!(s, "read_data       {DATA_FILE}");
    let _ = writeln!(s, "neighbor        {} bin\nneigh_modify    delay 0\n", num(m.skin_m));
    // Material tables.
    match m.law {
        Law::Hertz { rolling, .. } => {
            let per_type = |prop: &str, f: &dyn Fn(usize) -> f64| {
                let mut l = format!("fix {prop} all property/global {prop} peratomtype");
                for t in 0..n {
                    l.push(' ');
                    l.push_str(&num(f(t)));
                }
                l + "\n"
            };
            let mat = |t: usize| m.materials[m.types[t].material as usize];
            s.push_str(&per_type("youngsModulus", &|t| mat(t).youngs_modulus_pa));
            s.push_str(&per_type("poissonsRatio", &|t| mat(t).poisson_ratio));
            s.push_str(&pair_table("restit", "coefficientRestitution", n, |a, b| {
                m.pair(PairProperty::Restitution, a, b)
            }));
            s.push_str(&pair_table("fric", "coefficientFriction", n, |a, b| m.friction(a, b)));
            if rolling {
                s.push_str(&pair_table("rfric", "coefficientRollingFriction", n, |a, b| {
                    m.pair(PairProperty::RollingFriction, a, b)
                }));
            }
        }
        Law::Linear { .. } => {
            // Wall-wall pairs never touch; their entries repeat the first sphere pair's so every value is valid.
            let lp = |a: usize, b: usize| m.linear_pair(a, b).or_else(|| m.linear_pair(0, 0)).expect("sphere type 0");
            s.push_str(&pair_table("kn", "kn", n, |a, b| lp(a, b).kn_n_m));
            s.push_str(&pair_table("kt", "kt", n, |a, b| lp(a, b).kt_n_m));
            s.push_str(&pair_table("gamman", "gamman_abs", n, |a, b| lp(a, b).gamma_n_n_s_m));
            s.push_str(&pair_table("gammat", "gammat_abs", n, |a, b| lp(a, b).gamma_t_n_s_m));
            s.push_str(&pair_table("fric", "coefficientFriction", n, |a, b| m.friction(a, b)));
            if m.wall_radius_factor != 1.0 {
                notes.push(format!(
                    "the sphere-wall k_n = 2 E ({} r) of simulation.wall_radius is set per type pair",
                    m.wall_radius_factor
                ));
            }
        }
    }
    if matches!(m.law, Law::Hertz { .. }) && m.wall_radius_factor != 1.0 {
        return Err(unsupported(
            "simulation.wall_radius = \"equal_sphere\" with a Hertz law".into(),
            "LIGGGHTS's Hertz walls take R* = r (dem-core's `half_space`); the Hertz stiffness is computed inside \
             the peer and cannot be halved per type pair",
        ));
    }
    let (words, keys) = model_words(m.law);
    let _ = writeln!(s, "\npair_style      gran {words}{keys}\npair_coeff      * *\ntimestep        {}\n", num(m.dt_s));
    Ok(s)
}

/// The deck body (after the header) and the mesh files.
pub(crate) fn deck(
    m: &PeerModel,
    every: u64,
    notes: &mut Vec<String>,
) -> Result<(String, Vec<(String, String)>), PeerError> {
    let mut s = preamble(m, notes)?;
    let (words, keys) = model_words(m.law);
    // Walls.
    let mut extra = Vec::new();
    let half = (0..3).map(|c| m.box_hi_m[c] - m.box_lo_m[c]).fold(0.0, f64::max);
    for (k, (w, t)) in m.walls.iter().enumerate() {
        let t = t + 1;
        let mo = w.motion;
        let still = is_zero(mo.velocity_m_s) && is_zero(mo.angular_velocity_rad_s);
        match w.shape {
            WallShape::Plane { point_m, normal } => match axis_of(normal) {
                Some(c) if still => {
                    let _ = writeln!(
                        s,
                        "fix wall{k} all wall/gran {words} primitive type {t} {}plane {}{keys}",
                        ["x", "y", "z"][c],
                        num(point_m[c])
                    );
                }
                _ => {
                    let moving_both = !is_zero(mo.velocity_m_s) && !is_zero(mo.angular_velocity_rad_s);
                    if moving_both {
                        return Err(unsupported(
                            format!("walls[{k}] (a plane) with both velocity_m_s and angular_velocity_rad_s"),
                            "one mesh is moved by one move/mesh here; a rotation about a translating pivot is not \
                             exported",
                        ));
                    }
                    let name = format!("wall{k}.stl");
                    extra.push((name.clone(), plane_stl(&format!("wall{k}"), point_m, normal, half)));
                    let _ = writeln!(s, "fix mesh{k} all mesh/surface file {name} type {t}");
                    let _ = writeln!(s, "fix wall{k} all wall/gran {words} mesh n_meshes 1 meshes mesh{k}{keys}");
                    let v = mo.velocity_m_s;
                    if !is_zero(v) {
                        let _ = writeln!(
                            s,
                            "fix move{k} all move/mesh mesh mesh{k} linear {} {} {}",
                            num(v[0]),
                            num(v[1]),
                            num(v[2])
                        );
                    }
                    let om = mo.angular_velocity_rad_s;
                    if !is_zero(om) {
                        let wn = dem_core::math::norm(om);
                        let (p, a) = (mo.pivot_m, dem_core::math::scale(om, 1.0 / wn));
                        let _ = writeln!(
                            s,
                            "fix move{k} all move/mesh mesh mesh{k} rotate origin {} {} {} axis {} {} {} period {}",
                            num(p[0]),
                            num(p[1]),
                            num(p[2]),
                            num(a[0]),
                            num(a[1]),
                            num(a[2]),
                            num(2.0 * std::f64::consts::PI / wn)
                        );
                    }
                    notes.push(format!(
                        "walls[{k}] is a square mesh of half-side {} m (the plane is infinite in dem-core)",
                        num(half)
                    ));
                }
            },
            WallShape::Cylinder { base_m, axis, radius_m, .. } => {
                let Some(c) = axis_of(axis) else {
                    return Err(unsupported(
                        format!("walls[{k}] (a cylinder with axis {axis:?})"),
                        "LIGGGHTS's primitive cylinders lie along x, y or z",
                    ));
                };
                let v = mo.velocity_m_s;
                let radial = (0..3).any(|d| d != c && v[d] != 0.0);
                if radial || !is_zero(mo.angular_velocity_rad_s) {
                    return Err(unsupported(
                        format!("walls[{k}] (a cylinder moving other than along its axis)"),
                        "a primitive cylinder only slides along its axis (`shear`); a faceted mesh would change \
                         the contact geometry",
                    ));
                }
                let (a, b) = match c {
                    0 => (base_m[1], base_m[2]),
                    1 => (base_m[0], base_m[2]),
                    _ => (base_m[0], base_m[1]),
                };
                let dim = ["x", "y", "z"][c];
                let _ = write!(
                    s,
                    "fix wall{k} all wall/gran {words} primitive type {t} {dim}cylinder {} {} {}",
                    num(radius_m),
                    num(a),
                    num(b)
                );
                if v[c] != 0.0 {
                    let _ = write!(s, " shear {dim} {}", num(v[c]));
                }
                s.push_str(keys);
                s.push('\n');
                notes.push(format!("walls[{k}] is an infinite primitive cylinder (dem-core's has length_m)"));
            }
        }
    }
    s.push_str(&gravity_and_integration(m));
    s.push_str(&outputs(every));
    let _ = writeln!(s, "run             {}", m.steps);
    Ok((s, extra))
}

/// The dumps of atoms and pair contacts every `every` steps, and the thermo output.
pub(crate) fn outputs(every: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "compute pairs all pair/gran/local pos id force");
    let _ = writeln!(
        s,
        "dump atoms all custom {every} {ATOMS_DUMP} id type x y z radius vx vy vz fx fy fz omegax omegay omegaz"
    );
    let _ = writeln!(s, "dump_modify atoms sort id format \"{}\"", atoms_format());
    let cols: Vec<String> = (1..=12).map(|i| format!("c_pairs[{i}]")).collect();
    let _ = writeln!(s, "dump pairs all local {every} {PAIRS_DUMP} {}", cols.join(" "));
    let _ = writeln!(s, "dump_modify pairs format \"{}\"", ["%.17g"; 12].join(" "));
    let _ = writeln!(s, "\nthermo_style    custom step atoms ke cpu\nthermo          {every}\nthermo_modify   norm no");
    s
}

/// Gravity (where the model has it) and the velocity-Verlet integration of the spheres.
pub(crate) fn gravity_and_integration(m: &PeerModel) -> String {
    let mut s = String::new();
    let g = m.gravity_m_s2;
    let gn = dem_core::math::norm(g);
    if gn > 0.0 {
        let _ = writeln!(
            s,
            "fix grav all gravity {} vector {} {} {}",
            num(gn),
            num(g[0] / gn),
            num(g[1] / gn),
            num(g[2] / gn)
        );
    }
    s.push_str("fix integr all nve/sphere\n\n");
    s
}
