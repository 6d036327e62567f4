//! A loaded gyratory specimen of `sgc-sim` as a LIGGGHTS run, and the peer's compaction read back.
//!
//! # What is exported
//! The specimen as [`sgc_sim::compactor::Gyrator::prepare`] leaves it (deposited, the ram seated at the target
//! force): positions, radii, velocities and spins of the spheres; the law and materials of the spec in the
//! peer's definitions (as for scene files, [`crate::model`]). Then the gyration phase, as the compactor runs it:
//! - the bottom plate: a primitive plane `z = 0`;
//! - the ram: a square mesh at the loaded height driven by LIGGGHTS's servo
//!   (`mesh/surface/stress/servo`, force along `-e_z` to `F_t = p A`), a proportional controller
//!   `v = v_max k_p (F_t - F) / F_t` capped at `v_max`. `v_max` is the compactor's speed cap and
//!   `k_p = alpha F_t / (K_c dt v_max)` gives the compactor's gain `alpha / (K_c dt)` (`sgc_sim::servo`) at the
//!   plate stiffness `K_c` dem-core measured on the seated specimen; the compactor's stiffness tracking and
//!   creep feed-forward have no counterpart;
//! - the mould: the cylinder as a mesh of flat facets (area-equivalent polygon, facet count from the smallest
//!   sphere), upright at the start, moved by three `move/mesh rotate/variable` about the fixed axes `e_x`,
//!   `e_y`, `e_z` through the pivot, whose angular velocities are the components of the compactor's no-spin
//!   `Omega(t)` (`sgc_sim::kinematics`): the tilt ramp `Omega = (0, theta_dot, 0)`, then
//!   `Omega = omega sin(theta) (-cos(theta) cos(phi), -cos(theta) sin(phi), sin(theta))`, `phi = omega (t - t_r)`.
//!   LIGGGHTS rotates each mover about its own fixed axis and adds the node velocities, so the wall velocity is
//!   `Omega x (x - p)` as in dem-core; the three rotations compose to the one of `Omega dt` to `O(|Omega dt|^2)`.
//!
//! The ram log ([`RAM_LOG`]: time, ram height, ram force every [`CompactorRun::ram_every`] steps) and the atoms
//! and pair dumps come back through [`import`], which gives the compactor's own report: height and %Gmm per
//! gyration (`%Gmm = 100 (V_s + V_m) cos(theta) / (A h)`, notes-sgc 1.3) and the final measures of
//! [`sgc_sim::compactor::sphere_measures`] with the force PDF.
//!
//! # Refused, naming the field
//! LAMMPS (no servo wall, and a region wall turns about one fixed axis only), clump specimens (LIGGGHTS-PUBLIC
//! places multisphere bodies only through its random insertion), the Burgers law, Cundall damping.

use crate::export::{num, Deck, ExportOptions, ATOMS_DUMP, PAIRS_DUMP};
use crate::model::{unsupported, Law, Parts, PeerModel};
use crate::{Peer, PeerError};
use dem_core::math::V3;
use serde::{Deserialize, Serialize};
use sgc_sim::compactor::{sphere_measures, CompactorLaw, FinalMeasures, Gyrator};
use sgc_sim::force_pdf::{of_total_forces, ForcePdf, ForcePdfOptions};
use sgc_sim::spec::ContactModel;
use sgc_sim::SgcSpec;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// The ram log the deck writes: `t_s z_ram_m f_ram_n` per line after a `#` title.
pub const RAM_LOG: &str = "ram.txt";
/// The run description written beside the deck, read back by [`import`].
pub const RUN_FILE: &str = "compactor.toml";
/// The mould mesh.
pub const MOULD_STL: &str = "mould.stl";
/// The ram mesh.
pub const RAM_STL: &str = "ram.stl";
/// Ram-log samples per gyration.
const RAM_SAMPLES_PER_GYRATION: f64 = 200.0;
/// Largest gap between the mould's facets and the circle, as a fraction of the smallest sphere radius.
const FACET_GAP_OF_MIN_RADIUS: f64 = 0.01;

/// What [`import`] needs to turn the peer's ram log and dumps into the compactor's report ([`RUN_FILE`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompactorRun {
    /// The spec's name.
    pub name: String,
    /// The peer.
    pub peer: String,
    /// Spheres exported.
    pub spheres: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps of the run.
    pub steps: u64,
    /// Gyrations the run covers.
    pub gyrations: u32,
    /// Internal angle, rad.
    pub internal_angle_rad: f64,
    /// Precession rate (machine rate times the speed-up), rad/s.
    pub angular_frequency_rad_s: f64,
    /// Duration of the tilt ramp, s.
    pub tilt_ramp_s: f64,
    /// Period of one gyration, s.
    pub period_s: f64,
    /// Mould radius, m.
    pub mould_radius_m: f64,
    /// Mould cross-section `A`, m2.
    pub area_m2: f64,
    /// Facets around the mould mesh.
    pub mould_facets: usize,
    /// Vertex radius of the mould mesh (its polygon has the circle's area), m.
    pub mould_vertex_radius_m: f64,
    /// Volume of the spheres, m3.
    pub solid_volume_m3: f64,
    /// `output.mastic_volume_mm3` of the spec, m3.
    pub mastic_volume_m3: f64,
    /// Plate gap after loading, m.
    pub loaded_height_m: f64,
    /// Servo target force `F_t = p A`, N.
    pub target_force_n: f64,
    /// Servo speed cap, m/s.
    pub servo_max_speed_m_s: f64,
    /// Servo proportional constant `k_p` (LIGGGHTS's, dimensionless).
    pub servo_kp: f64,
    /// Plate stiffness dem-core measured on the seated specimen, N/m.
    pub seated_plate_stiffness_n_m: f64,
    /// Spheres of at least this radius are coarse; `None`: no coarse sphere.
    pub coarse_min_radius_m: Option<f64>,
    /// Steps between ram-log lines.
    pub ram_every: u64,
    /// Steps between dumps.
    pub dump_every: u64,
}

/// The cylinder `x^2 + y^2 = r_v^2`, `z0 <= z <= z1`, as ASCII STL: `facets` flat facets around, each two
/// triangles the cylinder's length (LIGGGHTS's cost per step grows with the triangle count, not their length),
/// normals towards the axis.
fn cylinder_stl(name: &str, r_v: f64, z0: f64, z1: f64, facets: usize) -> String {
    let mut s = format!("solid {name}\n");
    let p = |k: usize, z: f64| -> V3 {
        let a = 2.0 * PI * (k % facets) as f64 / facets as f64;
        [r_v * a.cos(), r_v * a.sin(), z]
    };
    for k in 0..facets {
        let mid = 2.0 * PI * (k as f64 + 0.5) / facets as f64;
        let n = [-mid.cos(), -mid.sin(), 0.0];
        let (a, b, c, d) = (p(k, z0), p(k + 1, z0), p(k + 1, z1), p(k, z1));
        for tri in [[a, c, b], [a, d, c]] {
            let _ = writeln!(s, "  facet normal {} {} {}\n    outer loop", num(n[0]), num(n[1]), num(n[2]));
            for x in tri {
                let _ = writeln!(s, "      vertex {} {} {}", num(x[0]), num(x[1]), num(x[2]));
            }
            s.push_str("    endloop\n  endfacet\n");
        }
    }
    let _ = writeln!(s, "endsolid {name}");
    s
}

/// The law of `spec` in the peer's terms, or the refusal of what the peer cannot run (checked before the
/// preparation, which takes most of an export's time).
pub fn check_compactor(spec: &SgcSpec, peer: Peer) -> Result<Law, PeerError> {
    if peer == Peer::Lammps {
        return Err(unsupported(
            peer,
            "a compactor specimen",
            "LAMMPS has no servo-controlled wall for the ram, and its region walls turn about one fixed axis, not \
             the precessing mould axis; export to liggghts",
        ));
    }
    let m = &spec.material;
    let law = match m.contact {
        ContactModel::LinearCoulomb => Law::Linear { friction: true, kt_over_kn: m.poisson_ratio },
        ContactModel::HertzMindlin => Law::Hertz { friction: true, rolling: false },
        ContactModel::Burgers => {
            return Err(unsupported(
                peer,
                "material.contact = \"burgers\"",
                "neither LIGGGHTS nor LAMMPS has a Burgers visco-elastic contact model",
            ))
        }
    };
    if spec.clumps.is_some() {
        return Err(unsupported(
            peer,
            "[clumps]",
            "LIGGGHTS-PUBLIC places multisphere bodies only through its random insertion (`fix insert/*`), not at \
             the prepared specimen's positions and orientations",
        ));
    }
    if m.cundall_damping != 0.0 {
        return Err(unsupported(
            peer,
            format!("material.cundall_damping = {}", m.cundall_damping),
            "the peers have no Cundall (YADE local) damping",
        ));
    }
    Ok(law)
}

/// Exports the specimen `g` (prepared and loaded from `spec`, before its first gyration step) to `opts.peer`,
/// for `spec.gyration.gyrations` gyrations. The deck, the data file, the two meshes and [`RUN_FILE`].
pub fn export_compactor<L: CompactorLaw>(
    spec: &SgcSpec,
    g: &Gyrator<L>,
    opts: &ExportOptions,
) -> Result<(Deck, CompactorRun), PeerError> {
    let peer = opts.peer;
    if opts.dump_every == 0 {
        return Err(PeerError::Input { what: "dump_every".into(), message: "must be at least 1".into() });
    }
    let law = check_compactor(spec, peer)?;
    let m = &spec.material;
    let scene = g.scene();
    let mould = g.mould();
    let gyr = g.kinematics();
    let dt = g.dt_s();
    let gyrations = spec.gyration.gyrations;
    let every = opts.dump_every;
    let needed = (gyr.end_of_gyration_s(gyrations) / dt).ceil() as u64 + 1;
    let steps = needed.div_ceil(every) * every;
    let ram_every = ((gyr.period_s() / dt / RAM_SAMPLES_PER_GYRATION).floor() as u64).max(1);
    let model = PeerModel::from_parts(
        peer,
        Parts {
            law,
            materials: scene.materials().to_vec(),
            pairs: Vec::new(),
            spheres: scene.spheres(),
            walls: &[],
            dt_s: dt,
            steps,
            gravity_m_s2: [0.0, 0.0, -9.81],
            skin_m: None,
            wall_radius_factor: m.wall_radius.factor(),
            source: if spec.name.is_empty() { "compactor spec".into() } else { spec.name.clone() },
        },
    )?;
    let wall_material = scene.walls()[mould.top_wall].material;
    let sp = scene.spheres();
    // The wall type: after the sphere types, of the plates' material (the mould's is the same).
    let mut model = model;
    model.types.push(crate::model::AtomType { material: wall_material, radius_m: None, wall: true });
    let wall_type = model.types.len();
    let load = scene.wall_load(mould.top_wall).unwrap_or_default();
    let k_c = load.stiffness_n_m;
    if !(k_c.is_finite() && k_c > 0.0) {
        return Err(PeerError::Input {
            what: "specimen".into(),
            message: format!("the ram carries no contact after loading (plate stiffness {k_c} N/m)"),
        });
    }
    let servo = g.servo();
    let (f_t, v_max) = (servo.target_force_n(), servo.max_speed_m_s());
    let kp = spec.loading.gyration_gain_factor * f_t / (k_c * dt * v_max);
    let r_min = sp.radius.iter().cloned().fold(f64::INFINITY, f64::min);
    let r_mould = mould.radius_m;
    let facets = ((PI * (r_mould / (2.0 * FACET_GAP_OF_MIN_RADIUS * r_min)).sqrt()).ceil() as usize).clamp(64, 4096);
    let r_v = r_mould * ((2.0 * PI / facets as f64) / (2.0 * PI / facets as f64).sin()).sqrt();
    let coarse = g.sphere_coarse();
    let coarse_min = (0..sp.len())
        .filter(|&i| coarse[i])
        .map(|i| sp.radius[i])
        .fold(None, |a: Option<f64>, r| Some(a.map_or(r, |a| a.min(r))));
    if let Some(r0) = coarse_min {
        if let Some(i) = (0..sp.len()).find(|&i| !coarse[i] && sp.radius[i] >= r0) {
            return Err(PeerError::Input {
                what: "specimen".into(),
                message: format!(
                    "fine sphere {i} (radius {} m) is not smaller than the smallest coarse sphere ({r0} m): the \
                     import could not tell coarse from fine by radius",
                    sp.radius[i]
                ),
            });
        }
    }
    let mut notes = vec![
        format!(
            "the ram servo is LIGGGHTS's proportional controller with k_p = {} (the compactor's gain at the seated \
             plate stiffness {} N/m) and v_max = {} m/s; the compactor's stiffness tracking and creep feed-forward \
             are not exported",
            num(kp),
            num(k_c),
            num(v_max)
        ),
        format!(
            "the mould is a mesh of {facets} flat facets (vertex radius {} m: the polygon has the circle's area); its \
             walls lie within {} m of the circle",
            num(r_v),
            num((r_v - r_mould).max(r_mould - r_v * (PI / facets as f64).cos()))
        ),
        "contact history (tangential springs) starts at zero: the peer's specimen relaxes in the first steps, \
         and the servo restores the ram force (dem-core's run from the same state: \
         `Scene::clear_contact_history`)"
            .to_string(),
        format!("the ram is a square mesh of half-side {} m (an infinite plane in dem-core)", num(1.5 * r_mould)),
    ];
    let mut s = crate::liggghts::preamble(&model, &mut notes)?;
    let (words, keys) = crate::liggghts::model_words(law);
    let h0 = mould.loaded_height_m;
    let p = mould.pivot_m;
    let theta = gyr.internal_angle_rad();
    let omega = gyr.angular_frequency_rad_s();
    let t_r = gyr.tilt_ramp_s();
    let (st, ct) = theta.sin_cos();
    let _ = writeln!(s, "# Bottom plate, ram (servo to F_t = p A along -z), mould (mesh, no-spin gyration).");
    let _ = writeln!(s, "fix bottom all wall/gran {words} primitive type {wall_type} zplane 0{keys}");
    let _ = writeln!(
        s,
        "fix ram all mesh/surface/stress/servo file {RAM_STL} type {wall_type} com 0 0 {} ctrlPV force axis 0 0 -1 \
         target_val {} vel_max {} kp {}",
        num(h0),
        num(f_t),
        num(v_max),
        num(kp)
    );
    let _ = writeln!(s, "fix mould all mesh/surface file {MOULD_STL} type {wall_type}");
    let _ = writeln!(s, "fix walls all wall/gran {words} mesh n_meshes 2 meshes mould ram{keys}");
    // Time of the step being made, from 0 at the first step (the compactor's t = k dt).
    let _ = writeln!(s, "variable t equal (step-1)*{}", num(dt));
    let ramp = format!(
        "(v_t>0)*(v_t<{tr})*({a})*(v_t/{tr})*(1-v_t/{tr})",
        tr = num(t_r),
        a = num(6.0 * theta / t_r.max(f64::MIN_POSITIVE))
    );
    let gyrating =
        |f: &str| format!("(v_t>={})*({})*{f}({}*(v_t-{}))", num(t_r), num(-omega * st * ct), num(omega), num(t_r));
    let _ = writeln!(s, "variable wx equal \"{}\"", gyrating("cos"));
    let _ = writeln!(s, "variable wy equal \"{ramp}+{}\"", gyrating("sin"));
    let _ = writeln!(s, "variable wz equal \"(v_t>={})*({})\"", num(t_r), num(omega * st * st));
    for (c, axis) in ["1 0 0", "0 1 0", "0 0 1"].iter().enumerate() {
        let _ = writeln!(
            s,
            "fix gyr{c} all move/mesh mesh mould rotate/variable origin {} {} {} axis {axis} omega v_w{}",
            num(p[0]),
            num(p[1]),
            num(p[2]),
            ["x", "y", "z"][c]
        );
    }
    s.push_str(&crate::liggghts::gravity_and_integration(&model));
    s.push_str(&crate::liggghts::outputs(every));
    // The servo's vector: the stress module's force and torque (1-6), then the servo's centre (7-9).
    let _ = writeln!(s, "variable zram equal f_ram[9]\nvariable fram equal f_ram[3]");
    let _ = writeln!(
        s,
        "fix ramlog all print {ram_every} \"${{t}} ${{zram}} ${{fram}}\" file {RAM_LOG} screen no title \"# t_s \
         z_ram_m f_ram_z_n\""
    );
    let _ = writeln!(s, "run             {steps}");
    let margin = mould.length_m * 0.5 - 0.5 * h0;
    let mut extra = vec![
        (
            MOULD_STL.to_string(),
            cylinder_stl("mould", r_v, p[2] - 0.5 * mould.length_m, p[2] + 0.5 * mould.length_m, facets),
        ),
        (RAM_STL.to_string(), crate::liggghts::plane_stl("ram", [0.0, 0.0, h0], [0.0, 0.0, -1.0], 1.5 * r_mould)),
    ];
    // The box: the ram's square, the mould's ends with their swing, and the drop below the bottom plate.
    let side = 1.5 * r_mould + mould.length_m * st + 4.0 * r_min;
    model.box_lo_m = [-side, -side, -margin - r_mould * st - 4.0 * r_min];
    model.box_hi_m = [side, side, h0 + margin + r_mould * st + 4.0 * r_min];
    let run = CompactorRun {
        name: spec.name.clone(),
        peer: peer.name().into(),
        spheres: sp.len(),
        dt_s: dt,
        steps,
        gyrations,
        internal_angle_rad: theta,
        angular_frequency_rad_s: omega,
        tilt_ramp_s: t_r,
        period_s: gyr.period_s(),
        mould_radius_m: r_mould,
        area_m2: mould.area_m2,
        mould_facets: facets,
        mould_vertex_radius_m: r_v,
        solid_volume_m3: mould.solid_volume_m3,
        mastic_volume_m3: spec.output.mastic_volume_mm3 * 1e-9,
        loaded_height_m: h0,
        target_force_n: f_t,
        servo_max_speed_m_s: v_max,
        servo_kp: kp,
        seated_plate_stiffness_n_m: k_c,
        coarse_min_radius_m: coarse_min,
        ram_every,
        dump_every: every,
    };
    let run_text =
        toml::to_string(&run).map_err(|e| PeerError::Input { what: RUN_FILE.into(), message: e.to_string() })?;
    extra.push((
        RUN_FILE.to_string(),
        format!("# aggpack compactor export: what `aggpack import` reads back.\n{run_text}"),
    ));
    let data = crate::export::data_file(&model);
    let mut head = String::new();
    let _ = writeln!(
        head,
        "# aggpack export of the compactor specimen {} to {}: {} spheres in {} atom types, {gyrations} gyrations in \
         {steps} steps of {:e} s.",
        model.source,
        peer.name(),
        model.atoms.len(),
        model.types.len(),
        dt
    );
    let _ =
        writeln!(head, "# Run in this folder: mpirun -np 2 liggghts -in {} -log log.txt", crate::export::INPUT_FILE);
    let _ = writeln!(
        head,
        "# Writes {RAM_LOG} every {ram_every} steps, {ATOMS_DUMP} and {PAIRS_DUMP} every {every} steps; read back with \
         `aggpack import .`"
    );
    for n in &notes {
        let _ = writeln!(head, "# Note: {n}");
    }
    Ok((Deck { peer, input: head + &s, data, extra, notes }, run))
}

/// One gyration of an imported run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImportedGyration {
    /// Gyration number (from 1).
    pub gyration: u32,
    /// Time of the ram-log line taken (the first at or after the end of the gyration), s.
    pub time_s: f64,
    /// Plate gap, mm.
    pub height_mm: f64,
    /// `100 (V_s + V_m) cos(theta) / (A h)`.
    pub pct_gmm: f64,
    /// Force on the ram, N.
    pub ram_force_n: f64,
}

/// A peer's compaction, measured as the compactor measures its own.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompactorImport {
    /// The run description.
    pub run: CompactorRun,
    /// Height at the first ram-log line, mm.
    pub loaded_height_mm: f64,
    /// Ram force at the first ram-log line, N (below the target where the lost contact history let the specimen
    /// relax).
    pub loaded_ram_force_n: f64,
    /// Per gyration, as far as the ram log reaches.
    pub gyrations: Vec<ImportedGyration>,
    /// Timestep of the atoms frame measured.
    pub frame_timestep: u64,
    /// Final measures of that frame (between the plates at the ram height of the last log line).
    pub measures: FinalMeasures,
    /// Coarse-coarse contacts of each coarse particle in the zone.
    pub coordination_counts: Vec<u32>,
    /// Force PDF of the pair dump's last frame and its Eq 5.15 fit.
    pub force_pdf: Option<ForcePdf>,
    /// Why the force PDF is absent, if it is.
    pub force_pdf_note: Option<String>,
}

fn input(what: &Path, message: impl Into<String>) -> PeerError {
    PeerError::Input { what: what.display().to_string(), message: message.into() }
}

/// Parses a ram log: `#` lines skipped, then `t z f` per line (three finite numbers, time increasing).
pub fn parse_ram_log(text: &str, path: &str) -> Result<Vec<[f64; 3]>, PeerError> {
    let mut rows: Vec<[f64; 3]> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let err = |message: String| PeerError::Dump { path: path.into(), line: k + 1, message };
        let v: Vec<f64> = l
            .split_whitespace()
            .map(|w| w.parse::<f64>().map_err(|_| err(format!("{w:?} is not a number"))))
            .collect::<Result<_, _>>()?;
        let [t, z, f] = v[..] else {
            return Err(err(format!("{} values, expected 3 (t_s z_ram_m f_ram_z_n)", v.len())));
        };
        if !(t.is_finite() && z.is_finite() && f.is_finite()) {
            return Err(err("a value is not finite".into()));
        }
        if rows.last().is_some_and(|r| t <= r[0]) {
            return Err(err(format!("time {t} does not increase")));
        }
        rows.push([t, z, f]);
    }
    Ok(rows)
}

/// Reads an exported compactor run back from its folder: [`RUN_FILE`], [`RAM_LOG`], the last frame of
/// [`ATOMS_DUMP`] and, where it exists, of [`PAIRS_DUMP`].
pub fn import(dir: &Path) -> Result<CompactorImport, PeerError> {
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p).map_err(|source| PeerError::Io { path: p.display().to_string(), source })
    };
    let run_path = dir.join(RUN_FILE);
    let run: CompactorRun = toml::from_str(&read(RUN_FILE)?).map_err(|e| input(&run_path, e.to_string()))?;
    let ram_path = dir.join(RAM_LOG);
    let log = parse_ram_log(&read(RAM_LOG)?, &ram_path.display().to_string())?;
    let first = *log.first().ok_or_else(|| input(&ram_path, "no line: the run did not start"))?;
    let last = *log.last().unwrap_or(&first);
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(run.area_m2) && ok(run.mould_radius_m) && ok(run.period_s) && run.tilt_ramp_s >= 0.0) {
        return Err(input(&run_path, "area_m2, mould_radius_m and period_s must be > 0, tilt_ramp_s >= 0"));
    }
    let gmm = |h: f64| {
        100.0 * (run.solid_volume_m3 + run.mastic_volume_m3) * run.internal_angle_rad.cos() / (run.area_m2 * h)
    };
    let mut gyrations = Vec::new();
    let mut at = 0;
    for n in 1..=run.gyrations {
        let t_end = run.tilt_ramp_s + f64::from(n) * run.period_s - 0.5 * run.dt_s;
        while at < log.len() && log[at][0] < t_end {
            at += 1;
        }
        let Some(&[t, z, f]) = log.get(at) else { break };
        if z <= 0.0 {
            return Err(input(&ram_path, format!("ram height {z} m at t = {t} s is not above the bottom plate")));
        }
        gyrations.push(ImportedGyration {
            gyration: n,
            time_s: t,
            height_mm: z * 1e3,
            pct_gmm: gmm(z),
            ram_force_n: f,
        });
    }
    let atoms_path = dir.join(ATOMS_DUMP);
    let frames = crate::dump::read_dump(&atoms_path)?;
    let frame = frames.last().ok_or_else(|| input(&atoms_path, "no frame"))?;
    let atoms = crate::dump::Atoms::from_frame(frame, &atoms_path.display().to_string())?;
    let is_coarse: Vec<bool> =
        atoms.radius_m.iter().map(|&r| run.coarse_min_radius_m.is_some_and(|r0| r >= r0)).collect();
    let (measures, coordination_counts) = sphere_measures(
        &atoms.pos_m,
        &atoms.radius_m,
        &is_coarse,
        run.mould_radius_m,
        last[1],
        run.internal_angle_rad,
    )?;
    let pairs_path = dir.join(PAIRS_DUMP);
    let (force_pdf, force_pdf_note) = if pairs_path.exists() {
        let frames = crate::dump::read_dump(&pairs_path)?;
        match frames.iter().rev().find(|f| f.timestep == atoms.timestep) {
            None => (None, Some(format!("{PAIRS_DUMP} has no frame at step {}", atoms.timestep))),
            Some(f) => {
                let pairs = crate::dump::pair_contacts(f, &pairs_path.display().to_string())?;
                let total: Vec<f64> = pairs.iter().map(|c| dem_core::math::norm(c.force_on_i_n)).collect();
                match of_total_forces(&total, &ForcePdfOptions::default()) {
                    Ok(p) => (Some(p), None),
                    Err(e) => (None, Some(e.to_string())),
                }
            }
        }
    } else {
        (None, Some(format!("no {PAIRS_DUMP}: contact forces unknown")))
    };
    Ok(CompactorImport {
        run,
        loaded_height_mm: first[1] * 1e3,
        loaded_ram_force_n: first[2],
        gyrations,
        frame_timestep: atoms.timestep,
        measures,
        coordination_counts,
        force_pdf,
        force_pdf_note,
    })
}
