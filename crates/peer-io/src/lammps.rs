//! The LAMMPS deck (GRANULAR package, `pair_style granular`): explicit coefficients for every pair of atom
//! types, walls as `fix wall/gran/region` on plane and cylinder regions that move with `move`/`rotate`, one
//! wall fix per wall and sphere type (the wall coefficients differ per type).
//!
//! Clumps are rigid bodies of `fix rigid/small molecule` (the RIGID package): the members carry their clump as
//! the molecule id (`atom_style hybrid sphere molecular`), contacts within a clump are excluded from the
//! neighbour list, and the bodies' mass, centre, inertia tensor, velocity and angular momentum are dem-core's,
//! read from an `infile` (LAMMPS would otherwise sum the members' masses, counting their overlaps twice).

use crate::export::{atoms_format, num, ATOMS_DUMP, BODIES_FILE, DATA_FILE, PAIRS_DUMP};
use crate::liggghts::axis_of;
use crate::model::{Law, PeerModel};
use crate::{Peer, PeerError};
use dem_core::{PairProperty, WallShape};
use std::fmt::Write as _;

fn unsupported(what: String, why: &str) -> PeerError {
    PeerError::Unsupported { peer: Peer::Lammps.name(), what, why: why.into() }
}

/// The `pair granular` coefficients of a type pair.
fn coeffs(m: &PeerModel, a: usize, b: usize) -> String {
    let mu = m.friction(a, b);
    match m.law {
        Law::Hertz { .. } => {
            // F_n = k_n sqrt(R* d) d with k_n = 4/3 Y*; Mindlin k_t a with k_t = 8 G*; Tsuji damping from e.
            let (y, g) = m.hertz_moduli(a, b);
            let e = m.pair(PairProperty::Restitution, a, b);
            format!(
                "hertz {} {} tangential mindlin {} 1.0 {} damping tsuji",
                num(4.0 / 3.0 * y),
                num(e),
                num(8.0 * g),
                num(mu)
            )
        }
        Law::Linear { .. } => {
            let l = m.linear_pair(a, b).or_else(|| m.linear_pair(0, 0)).expect("sphere type 0");
            // mass_velocity: eta_n = damp m*; the tangential dashpot is xgammat eta_n = gamma_t.
            let (damp, xg) = (
                l.gamma_n_n_s_m / l.m_eff_kg,
                if l.gamma_n_n_s_m > 0.0 { l.gamma_t_n_s_m / l.gamma_n_n_s_m } else { 0.0 },
            );
            format!(
                "hooke {} {} tangential linear_history {} {} {} damping mass_velocity",
                num(l.kn_n_m),
                num(damp),
                num(l.kt_n_m),
                num(xg),
                num(mu)
            )
        }
    }
}

/// The deck body (after the header); LAMMPS needs no further files.
pub(crate) fn deck(
    m: &PeerModel,
    every: u64,
    notes: &mut Vec<String>,
) -> Result<(String, Vec<(String, String)>), PeerError> {
    if matches!(m.law, Law::Hertz { .. }) {
        if m.wall_radius_factor != 1.0 {
            return Err(unsupported(
                "simulation.wall_radius = \"equal_sphere\" with a Hertz law".into(),
                "LAMMPS's Hertz walls take R* = r (dem-core's `half_space`)",
            ));
        }
        notes.push(
            "LAMMPS's Hertz damping is Tsuji's (restitution close to e, not LIGGGHTS's form that dem-core uses)".into(),
        );
    }
    if matches!(m.law, Law::Linear { friction: true, .. }) {
        notes.push("LAMMPS's linear_history caps the tangential spring at mu |F_n| as LIGGGHTS does".into());
    }
    let ns = m.sphere_types();
    let clumps = !m.bodies.is_empty();
    let mut s = String::new();
    let style = if clumps { "hybrid sphere molecular" } else { "sphere" };
    let _ = writeln!(
        s,
        "units           si\natom_style      {style}\natom_modify     map array\nboundary        f f f\n\
         newton          off\ncomm_modify     vel yes"
    );
    let _ = writeln!(s, "read_data       {DATA_FILE}");
    let exclude = if clumps { " exclude molecule/intra all" } else { "" };
    let _ = writeln!(s, "neighbor        {} bin\nneigh_modify    delay 0{exclude}\n", num(m.skin_m));
    s.push_str("pair_style      granular\n");
    // Every pair of types needs coefficients; pairs of wall types (no atoms) repeat the first sphere pair's.
    let n = m.types.len();
    for a in 0..n {
        for b in a..n {
            let (x, y) = if a >= ns && b >= ns { (0, 0) } else { (a, b) };
            let _ = writeln!(s, "pair_coeff      {} {} {}", a + 1, b + 1, coeffs(m, x, y));
        }
    }
    let _ = writeln!(s, "timestep        {}\n", num(m.dt_s));
    for a in 0..ns {
        let _ = writeln!(s, "group           t{} type {}", a + 1, a + 1);
    }
    for (k, (w, t)) in m.walls.iter().enumerate() {
        let mo = w.motion;
        let v = mo.velocity_m_s;
        let om = mo.angular_velocity_rad_s;
        let mut motion = String::new();
        if v.iter().any(|&x| x != 0.0) {
            for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                let _ = writeln!(s, "variable        w{k}d{axis} equal {}*time", num(v[c]));
            }
            let _ = write!(motion, " move v_w{k}dx v_w{k}dy v_w{k}dz");
        }
        let wn = dem_core::math::norm(om);
        if wn > 0.0 {
            let p = mo.pivot_m;
            let _ = writeln!(s, "variable        w{k}th equal {}*time", num(wn));
            let _ = write!(
                motion,
                " rotate v_w{k}th {} {} {} {} {} {}",
                num(p[0]),
                num(p[1]),
                num(p[2]),
                num(om[0] / wn),
                num(om[1] / wn),
                num(om[2] / wn)
            );
        }
        match w.shape {
            WallShape::Plane { point_m: p, normal: n } => {
                let _ = writeln!(
                    s,
                    "region          w{k} plane {} {} {} {} {} {} side in{motion} units box",
                    num(p[0]),
                    num(p[1]),
                    num(p[2]),
                    num(n[0]),
                    num(n[1]),
                    num(n[2])
                );
            }
            WallShape::Cylinder { base_m, axis, radius_m, .. } => {
                let Some(c) = axis_of(axis) else {
                    return Err(unsupported(
                        format!("walls[{k}] (a cylinder with axis {axis:?})"),
                        "LAMMPS's cylinder regions lie along x, y or z",
                    ));
                };
                let (a, b) = match c {
                    0 => (base_m[1], base_m[2]),
                    1 => (base_m[0], base_m[2]),
                    _ => (base_m[0], base_m[1]),
                };
                let _ = writeln!(
                    s,
                    "region          w{k} cylinder {} {} {} {} INF INF side in{motion} units box",
                    ["x", "y", "z"][c],
                    num(a),
                    num(b),
                    num(radius_m)
                );
                notes.push(format!("walls[{k}] is an infinite cylinder region (dem-core's has length_m)"));
            }
        }
        for a in 0..ns {
            let _ = writeln!(
                s,
                "fix             w{k}t{} t{} wall/gran/region granular {} region w{k}",
                a + 1,
                a + 1,
                coeffs(m, a, *t)
            );
        }
    }
    let g = m.gravity_m_s2;
    let gn = dem_core::math::norm(g);
    if gn > 0.0 {
        let _ = writeln!(
            s,
            "fix             grav all gravity {} vector {} {} {}",
            num(gn),
            num(g[0] / gn),
            num(g[1] / gn),
            num(g[2] / gn)
        );
    }
    let mut extra = Vec::new();
    if clumps {
        s.push_str("group           clumps molecule > 0\ngroup           free subtract all clumps\n");
        let _ = writeln!(s, "fix             integr free nve/sphere");
        let _ = writeln!(s, "fix             bodies clumps rigid/small molecule infile {BODIES_FILE}\n");
        let mut b = format!(
            "# aggpack clumps: ID masstotal xcm ycm zcm ixx iyy izz ixy ixz iyz vxcm vycm vzcm lx ly lz \
                             ixcm iycm izcm\n{}\n",
            m.bodies.len()
        );
        for (k, r) in m.bodies.iter().enumerate() {
            let i = r.inertia_kg_m2;
            let _ = writeln!(
                b,
                "{} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} 0 0 0",
                k + 1,
                num(r.mass_kg),
                num(r.xcm_m[0]),
                num(r.xcm_m[1]),
                num(r.xcm_m[2]),
                num(i[0]),
                num(i[1]),
                num(i[2]),
                num(i[3]),
                num(i[4]),
                num(i[5]),
                num(r.vcm_m_s[0]),
                num(r.vcm_m_s[1]),
                num(r.vcm_m_s[2]),
                num(r.ang_mom[0]),
                num(r.ang_mom[1]),
                num(r.ang_mom[2])
            );
        }
        extra.push((BODIES_FILE.to_string(), b));
        notes.push(format!(
            "{} clumps are rigid bodies of fix rigid/small (dem-core's mass properties; the members' densities \
             scaled to the clump's mass so that gravity sums to it); contacts inside a clump are excluded",
            m.bodies.len()
        ));
    } else {
        s.push_str("fix             integr all nve/sphere\n\n");
    }
    // Pair rows: ids, then distance, the central force on the first atom and pair granular's extra values
    // (p1-p3 the tangential force on the first atom).
    s.push_str("compute         pid all property/local patom1 patom2\n");
    s.push_str("compute         pf all pair/local dist fx fy fz p1 p2 p3\n");
    if clumps {
        let _ = writeln!(
            s,
            "dump            atoms all custom {every} {ATOMS_DUMP} id type x y z radius vx vy vz fx fy fz omegax \
             omegay omegaz mol"
        );
        let _ = writeln!(s, "dump_modify     atoms sort id format line \"{} %d\"", atoms_format());
    } else {
        let _ = writeln!(
            s,
            "dump            atoms all custom {every} {ATOMS_DUMP} id type x y z radius vx vy vz fx fy fz omegax \
             omegay omegaz"
        );
        let _ = writeln!(s, "dump_modify     atoms sort id format line \"{}\"", atoms_format());
    }
    let _ = writeln!(s, "dump            pairs all local {every} {PAIRS_DUMP} c_pid[1] c_pid[2] c_pf[*]");
    let _ = writeln!(s, "dump_modify     pairs format line \"%.0f %.0f {}\"", ["%.17g"; 7].join(" "));
    // `ke` asks the temperature compute, whose degrees of freedom rigid bodies leave undefined.
    let ke = if clumps { "" } else { " ke" };
    let _ =
        writeln!(s, "\nthermo_style    custom step atoms{ke} cpu\nthermo          {every}\nthermo_modify   norm no");
    let _ = writeln!(s, "run             {}", m.steps);
    Ok((s, extra))
}
