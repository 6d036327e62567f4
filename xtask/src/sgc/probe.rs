//! `cargo xtask sgc-cn-probe`: what moves CN_c at the CDT.

use super::*;

/// Options of `cargo xtask sgc-cn-probe`: what moves CN_c at the CDT (one binary case, several seeds, one
/// variable changed against the study's defaults; the state is measured after loading and after chosen
/// gyrations, under several contact criteria and zone heights).
#[derive(clap::Args, Debug)]
pub struct ProbeArgs {
    /// Label of this variant (rows are grouped by it).
    #[arg(long)]
    label: String,
    /// Size ratio.
    #[arg(long, default_value_t = 0.66)]
    ratio: f64,
    /// Fine mass fraction, % (default: the ratio's published CDT fraction, Table 3.2).
    #[arg(long)]
    mff: Option<f64>,
    /// Seeds (one run each).
    #[arg(long, value_delimiter = ',', default_value = "31,32,33")]
    seeds: Vec<u64>,
    /// Mould width in coarse diameters (the study: 7).
    #[arg(long, default_value_t = 7.0)]
    width_diameters: f64,
    /// Specimen height in coarse diameters at 62 % solids (the study: 5).
    #[arg(long, default_value_t = 5.0)]
    height_diameters: f64,
    /// Gyrations after which the state is measured (the loaded state, gyration 0, always is).
    #[arg(long, value_delimiter = ',', default_value = "1,5")]
    at_gyrations: Vec<u32>,
    /// Particle friction angle, degrees (Table 3.1: 35, mu = tan 35 = 0.70).
    #[arg(long, default_value_t = 35.0)]
    friction_deg: f64,
    /// Wall (mould and plates) friction angle, degrees (default: the particles').
    #[arg(long)]
    wall_friction_deg: Option<f64>,
    /// Tangential to normal stiffness ratio k_t / k_n (YADE's FrictMat Poisson ratio; Table 3.1: 0.30).
    #[arg(long, default_value_t = 0.3)]
    kt_ratio: f64,
    /// Young's modulus, Pa (Table 3.1: 5e7).
    #[arg(long, default_value_t = 5e7)]
    youngs_modulus_pa: f64,
    /// Ram pressure, kPa (600; a small value gives the deposited state, seated at that pressure).
    #[arg(long, default_value_t = 600.0)]
    pressure_kpa: f64,
    /// Restitution of the contact dashpot (spec default 0.5).
    #[arg(long)]
    restitution: Option<f64>,
    /// Coarse inertial number of the gyration (sets S, as in the study).
    #[arg(long, default_value_t = 3e-3)]
    inertial_number: f64,
    /// Speed-up of the gyration, overriding the one from `--inertial-number` (which is capped at 400).
    #[arg(long)]
    speedup: Option<f64>,
    /// Cundall non-viscous damping (YADE's NewtonIntegrator `damping`, 0.2 in its examples; the spec's 0).
    #[arg(long)]
    cundall_damping: Option<f64>,
    /// Overlap limit (fraction of the smaller radius).
    #[arg(long, default_value_t = 0.9)]
    overlap_limit: f64,
    /// Longest loading allowed, s (spec default 2; stiff particles seat slowly, their servo speed being capped
    /// by the force step of one new contact).
    #[arg(long)]
    max_load_s: Option<f64>,
    /// Results file (default fixtures/studies/sgc-cn-probe.json; rows are appended).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the grouped summary of the results file and exit.
    #[arg(long)]
    summary: bool,
    /// After the last state, also measure the unloaded specimen: the ram lifted at 20 mm/s until it leaves the
    /// specimen, the mould stopped, then `UNLOAD_RELAX_S` of rest under gravity (rows labelled `<label>/unloaded`).
    #[arg(long)]
    unload: bool,
}

/// Rest under gravity after the ram is lifted (`--unload`), s.
pub const UNLOAD_RELAX_S: f64 = 0.05;

/// Overlap thresholds (fraction of the smaller radius) of the alternative contact criteria.
pub const PROBE_OVERLAP_FRACTIONS: [f64; 5] = [0.005, 0.01, 0.02, 0.03, 0.05];
/// Normal-force thresholds (fraction of the mean particle-particle normal force).
pub const PROBE_FORCE_FRACTIONS: [f64; 4] = [0.1, 0.25, 0.5, 1.0];

/// One measured state of one probe run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProbeRow {
    /// Variant label.
    pub label: String,
    /// Command line.
    pub command: String,
    /// Size ratio.
    pub size_ratio: f64,
    /// Realised fine mass fraction, %.
    pub mff_pct: f64,
    /// Seed.
    pub seed: u64,
    /// Particles, coarse particles.
    pub particles: usize,
    /// Coarse particles.
    pub coarse_particles: usize,
    /// Mould width and specimen height asked for, coarse diameters.
    pub width_diameters: f64,
    /// Specimen height asked for, coarse diameters.
    pub height_diameters: f64,
    /// Friction angle, degrees.
    pub friction_deg: f64,
    /// k_t / k_n.
    pub kt_ratio: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Pressure, kPa.
    pub pressure_kpa: f64,
    /// Speed-up.
    pub speedup: f64,
    /// Gyrations done at this state (0: loaded).
    pub gyration: u32,
    /// Plate height, mm.
    pub height_mm: f64,
    /// Zone solid fraction (zone height from the plate height).
    pub zone_solid_fraction: f64,
    /// Coarse particles in the zone.
    pub coarse_in_zone: usize,
    /// CN_c, overlap > 0, zone from the current plate height (the study's definition).
    pub cn_c: f64,
    /// `(fraction, CN_c)` counting a contact only when overlap > fraction * smaller radius.
    pub cn_c_overlap: Vec<(f64, f64)>,
    /// `(fraction, CN_c)` counting a contact only when its normal force > fraction * mean normal force.
    pub cn_c_force: Vec<(f64, f64)>,
    /// CN_c with the zone height taken from the loaded height (gyration 0 plate height).
    pub cn_c_zone_loaded: f64,
    /// CN_c with the zone height taken from the top of the highest particle.
    pub cn_c_zone_top: f64,
    /// CN_c over every coarse particle of the specimen (no zone).
    pub cn_c_all: f64,
    /// `2 C / N` with only contacts whose both ends are in the zone.
    pub cn_c_both_in_zone: f64,
    /// Mean number of contacts of any kind of the zone's coarse particles (sphere-sphere).
    pub z_coarse_all: f64,
    /// Mean coarse-coarse overlap / smaller radius.
    pub mean_coarse_overlap_rel: f64,
    /// Share of the zone's coarse particles with fewer than 2 coarse contacts.
    pub coarse_below_2: f64,
    /// Fine solid-volume share (by centres) in the zone, the lower half and the upper half of the specimen.
    pub fine_share_zone_lower_upper: [f64; 3],
    /// Wall time of the run up to this state, s.
    pub wall_time_s: f64,
}

/// The results file of `sgc-cn-probe`.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct ProbeFile {
    /// Notes.
    pub notes: String,
    /// Rows, in run order.
    pub rows: Vec<ProbeRow>,
}

/// Measures of one dem-core state for the probe. Coarse: radius above 0.75 of the largest (binary specimens).
#[allow(clippy::too_many_arguments)]
pub(super) fn probe_measure(
    contacts: &[dem_core::ContactForce],
    pos: &[[f64; 3]],
    radii: &[f64],
    mould_radius_m: f64,
    plate_h_m: f64,
    loaded_h_m: f64,
) -> Result<ProbeMeasures> {
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let is_coarse: Vec<bool> = radii.iter().map(|&r| r > 0.75 * r_max).collect();
    let zone = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, plate_h_m)?;
    let top = pos.iter().zip(radii).map(|(p, r)| p[2] + r).fold(0.0, f64::max);
    let zone_loaded = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, loaded_h_m)?;
    let zone_top = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, top)?;
    let cc: Vec<&dem_core::ContactForce> = contacts.iter().filter(|c| is_coarse[c.i] && is_coarse[c.j]).collect();
    let mean_f = contacts.iter().map(|c| c.normal_magnitude_n.max(0.0)).sum::<f64>() / contacts.len().max(1) as f64;
    // Mean coarse-coarse contacts per coarse particle of `zone`, counting the contacts that pass `keep`.
    let cn = |zone: &CentralZone, keep: &dyn Fn(&dem_core::ContactForce) -> bool| -> f64 {
        let mut k = vec![0usize; pos.len()];
        for c in cc.iter().filter(|c| keep(c)) {
            k[c.i] += 1;
            k[c.j] += 1;
        }
        let inz: Vec<usize> = (0..pos.len()).filter(|&i| is_coarse[i] && zone.contains(pos[i])).collect();
        inz.iter().map(|&i| k[i]).sum::<usize>() as f64 / inz.len().max(1) as f64
    };
    let rmin = |c: &dem_core::ContactForce| radii[c.i].min(radii[c.j]);
    let in_zone: Vec<usize> = (0..pos.len()).filter(|&i| is_coarse[i] && zone.contains(pos[i])).collect();
    let mut kc = vec![0usize; pos.len()];
    let mut kall = vec![0usize; pos.len()];
    for c in contacts {
        kall[c.i] += 1;
        kall[c.j] += 1;
        if is_coarse[c.i] && is_coarse[c.j] {
            kc[c.i] += 1;
            kc[c.j] += 1;
        }
    }
    let nz = in_zone.len().max(1) as f64;
    let both = cc.iter().filter(|c| zone.contains(pos[c.i]) && zone.contains(pos[c.j])).count();
    let all_coarse = is_coarse.iter().filter(|&&b| b).count().max(1) as f64;
    let vol = |i: usize| radii[i].powi(3);
    let share = |f: &dyn Fn(usize) -> bool| -> f64 {
        let (mut vf, mut vt) = (0.0, 0.0);
        for i in (0..pos.len()).filter(|&i| f(i)) {
            vt += vol(i);
            if !is_coarse[i] {
                vf += vol(i);
            }
        }
        vf / vt.max(f64::MIN_POSITIVE)
    };
    let half = 0.5 * plate_h_m;
    Ok(ProbeMeasures {
        zone_solid_fraction: solid_fraction(pos, radii, &zone)?.solid_fraction,
        coarse_in_zone: in_zone.len(),
        cn_c: cn(&zone, &|_| true),
        cn_c_overlap: PROBE_OVERLAP_FRACTIONS.iter().map(|&x| (x, cn(&zone, &|c| c.overlap_m > x * rmin(c)))).collect(),
        cn_c_force: PROBE_FORCE_FRACTIONS
            .iter()
            .map(|&x| (x, cn(&zone, &|c| c.normal_magnitude_n > x * mean_f)))
            .collect(),
        cn_c_zone_loaded: cn(&zone_loaded, &|_| true),
        cn_c_zone_top: cn(&zone_top, &|_| true),
        cn_c_all: 2.0 * cc.len() as f64 / all_coarse,
        cn_c_both_in_zone: 2.0 * both as f64 / nz,
        z_coarse_all: in_zone.iter().map(|&i| kall[i]).sum::<usize>() as f64 / nz,
        mean_coarse_overlap_rel: cc.iter().map(|c| c.overlap_m / rmin(c)).sum::<f64>() / cc.len().max(1) as f64,
        coarse_below_2: in_zone.iter().filter(|&&i| kc[i] < 2).count() as f64 / nz,
        fine_share_zone_lower_upper: [
            share(&|i| zone.contains(pos[i])),
            share(&|i| pos[i][2] < half),
            share(&|i| pos[i][2] >= half),
        ],
    })
}

/// What [`probe_measure`] returns.
pub(super) struct ProbeMeasures {
    pub(super) zone_solid_fraction: f64,
    pub(super) coarse_in_zone: usize,
    pub(super) cn_c: f64,
    pub(super) cn_c_overlap: Vec<(f64, f64)>,
    pub(super) cn_c_force: Vec<(f64, f64)>,
    pub(super) cn_c_zone_loaded: f64,
    pub(super) cn_c_zone_top: f64,
    pub(super) cn_c_all: f64,
    pub(super) cn_c_both_in_zone: f64,
    pub(super) z_coarse_all: f64,
    pub(super) mean_coarse_overlap_rel: f64,
    pub(super) coarse_below_2: f64,
    pub(super) fine_share_zone_lower_upper: [f64; 3],
}

/// The default results file of the probe.
pub fn probe_path() -> PathBuf {
    study_path("sgc-cn-probe")
}

/// `cargo xtask sgc-cn-probe`.
pub fn cn_probe(a: ProbeArgs) -> Result<()> {
    let path = a.out.clone().unwrap_or_else(probe_path);
    let mut file: ProbeFile = if path.exists() {
        serde_json::from_str(&std::fs::read_to_string(&path)?).with_context(|| format!("parsing {}", path.display()))?
    } else {
        ProbeFile::default()
    };
    if a.summary {
        print_probe_summary(&file);
        return Ok(());
    }
    file.notes = "sgc-cn-probe: one binary case per row and state (gyration 0 = seated under the ram), Table 3.1 \
                  material unless the row says otherwise; fine diameter 1 mm; CN_c variants per ProbeRow field docs \
                  (xtask/src/sgc.rs); one thread, release build, shared 2-core machine."
        .into();
    let command = format!("cargo xtask sgc-cn-probe {}", std::env::args().skip(2).collect::<Vec<_>>().join(" "));
    let sr = a.ratio;
    let mff = match a.mff {
        Some(m) => m,
        None => published_thresholds(sr)?.with_context(|| format!("Table 3.2 has no size ratio {sr}"))?[0],
    };
    let (nc, nf) = specimen_counts_wide(a.width_diameters, a.height_diameters, 30, sr, mff);
    let n = (nc + nf).round() as usize;
    let dc = a.fine_diameter_mm() / sr;
    let s = a.speedup.unwrap_or_else(|| speedup_for(a.inertial_number, dc));
    let last = a.at_gyrations.iter().copied().max().unwrap_or(0);
    println!("sgc-cn-probe {}: sr {sr}, MFF {mff} %, N {n}, S {s}, seeds {:?}", a.label, a.seeds);
    for &seed in &a.seeds {
        let key = format!("probe-{}-{seed}", a.label);
        let specimen =
            SpecimenSpec::Binary { particles: n, coarse_diameter_mm: dc, size_ratio: sr, fine_mass_percent: mff };
        let mut spec = base(&key, n, s, last.max(1), 1, specimen, a.width_diameters)?;
        spec.seed = seed;
        spec.material.overlap_limit = a.overlap_limit;
        spec.material.friction_angle_deg = a.friction_deg;
        spec.material.wall_friction_angle_deg = a.wall_friction_deg;
        spec.material.poisson_ratio = a.kt_ratio;
        spec.material.youngs_modulus_pa = a.youngs_modulus_pa;
        if let Some(e) = a.restitution {
            spec.material.restitution = e;
        }
        if let Some(d) = a.cundall_damping {
            spec.material.cundall_damping = d;
        }
        spec.loading.pressure_kpa = a.pressure_kpa;
        if let Some(t) = a.max_load_s {
            spec.loading.max_load_s = t;
        }
        if a.pressure_kpa < 100.0 {
            // A light ram seats slowly (its servo speed is capped by the force step per contact).
            spec.loading.max_load_s = spec.loading.max_load_s.max(20.0);
        }
        spec.validate()?;
        let t0 = Instant::now();
        let mut g = sgc_sim::compactor::Gyrator::<dem_core::law::LinearCoulomb>::prepare(&spec, &mut Silent)?;
        let loaded_h = g.height_m();
        let mould_r = 0.5e-3 * spec.mould.diameter_mm;
        let radii = g.scene().spheres().radius.clone();
        let (vf, vt) = radii.iter().fold((0.0, 0.0), |(f, t), &r| {
            let v = r.powi(3);
            (if r < 0.75 * dc * 0.5e-3 { f + v } else { f }, t + v)
        });
        let mut stages: Vec<(u32, bool)> = a.at_gyrations.iter().map(|&n| (n, false)).collect();
        stages.push((0, false));
        stages.sort_unstable();
        stages.dedup();
        if a.unload {
            stages.push((last, true));
        }
        for (st, unloaded) in stages {
            while g.gyrations_done() < st {
                g.step()?;
            }
            if unloaded {
                unload(g.scene_mut())?;
            }
            let m = probe_measure(
                &g.scene().contact_forces(),
                &g.scene().spheres().pos,
                &radii,
                mould_r,
                g.height_m(),
                loaded_h,
            )?;
            let row = ProbeRow {
                label: if unloaded { format!("{}/unloaded", a.label) } else { a.label.clone() },
                command: command.clone(),
                size_ratio: sr,
                mff_pct: 100.0 * vf / vt,
                seed,
                particles: n,
                coarse_particles: radii.iter().filter(|&&r| r >= 0.75 * dc * 0.5e-3).count(),
                width_diameters: a.width_diameters,
                height_diameters: a.height_diameters,
                friction_deg: a.friction_deg,
                kt_ratio: a.kt_ratio,
                youngs_modulus_pa: a.youngs_modulus_pa,
                pressure_kpa: a.pressure_kpa,
                speedup: s,
                gyration: st,
                height_mm: g.height_m() * 1e3,
                zone_solid_fraction: m.zone_solid_fraction,
                coarse_in_zone: m.coarse_in_zone,
                cn_c: m.cn_c,
                cn_c_overlap: m.cn_c_overlap,
                cn_c_force: m.cn_c_force,
                cn_c_zone_loaded: m.cn_c_zone_loaded,
                cn_c_zone_top: m.cn_c_zone_top,
                cn_c_all: m.cn_c_all,
                cn_c_both_in_zone: m.cn_c_both_in_zone,
                z_coarse_all: m.z_coarse_all,
                mean_coarse_overlap_rel: m.mean_coarse_overlap_rel,
                coarse_below_2: m.coarse_below_2,
                fine_share_zone_lower_upper: m.fine_share_zone_lower_upper,
                wall_time_s: t0.elapsed().as_secs_f64(),
            };
            println!(
                "  seed {seed} N {n} gyr {st:>2}: h {:.2} mm phi {:.3} CN_c {:.2} (ov>1% {:.2}, >2% {:.2}, F>0.5 mean \
                    {:.2}, all coarse {:.2}) Z {:.2} Nc_z {} fine share zone/low/up {:.3}/{:.3}/{:.3} {:.1} s",
                row.height_mm,
                row.zone_solid_fraction,
                row.cn_c,
                row.cn_c_overlap[1].1,
                row.cn_c_overlap[2].1,
                row.cn_c_force[2].1,
                row.cn_c_all,
                row.z_coarse_all,
                row.coarse_in_zone,
                row.fine_share_zone_lower_upper[0],
                row.fine_share_zone_lower_upper[1],
                row.fine_share_zone_lower_upper[2],
                row.wall_time_s
            );
            file.rows.push(row);
        }
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d)?;
        }
        std::fs::write(&path, serde_json::to_string_pretty(&file)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    print_probe_summary(&file);
    Ok(())
}

/// Lifts the top plate (the plane facing down) at 20 mm/s until no particle touches it, stops every wall, and lets
/// the specimen rest [`UNLOAD_RELAX_S`] under gravity.
pub(super) fn unload<L: dem_core::ContactLaw>(scene: &mut dem_core::Scene<L>) -> Result<()> {
    use dem_core::{WallMotion, WallShape};
    let top = scene
        .walls()
        .iter()
        .position(|w| matches!(w.shape, WallShape::Plane { normal, .. } if normal[2] < -0.5))
        .context("no top plate")?;
    for i in 0..scene.walls().len() {
        if let Some(w) = scene.wall_mut(i) {
            w.motion = WallMotion::default();
            if i == top {
                w.motion.velocity_m_s = [0.0, 0.0, 0.02];
            }
        }
    }
    let dt = scene.dt_s();
    let mut guard = 0u64;
    while scene.wall_load(top).is_some_and(|l| l.contacts > 0) {
        scene.step();
        guard += 1;
        if guard as f64 * dt > 1.0 {
            bail!("the top plate did not leave the specimen within 1 s of lifting");
        }
    }
    if let Some(w) = scene.wall_mut(top) {
        w.motion = WallMotion::default();
    }
    scene.run((UNLOAD_RELAX_S / dt).ceil() as u64);
    if let Some(s) = scene.stopped() {
        bail!("unloading stopped: {s:?}");
    }
    Ok(())
}

impl ProbeArgs {
    fn fine_diameter_mm(&self) -> f64 {
        1.0
    }
}

/// Mean and standard error of the mean.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n.max(1.0);
    if v.len() < 2 {
        return (m, f64::NAN);
    }
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Probe rows grouped by (label, size ratio, gyration), in first-appearance order.
pub fn probe_groups(file: &ProbeFile) -> Vec<(String, f64, u32, Vec<&ProbeRow>)> {
    let mut out: Vec<(String, f64, u32, Vec<&ProbeRow>)> = Vec::new();
    for r in &file.rows {
        match out.iter_mut().find(|g| g.0 == r.label && (g.1 - r.size_ratio).abs() < 1e-9 && g.2 == r.gyration) {
            Some(g) => g.3.push(r),
            None => out.push((r.label.clone(), r.size_ratio, r.gyration, vec![r])),
        }
    }
    out
}

pub(super) fn print_probe_summary(file: &ProbeFile) {
    println!(
        "\n{:<22} {:>5} {:>3} {:>2} {:>6} {:>12} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>6}",
        "label",
        "sr",
        "gyr",
        "n",
        "phi",
        "CN_c (s.e.)",
        "ov.5%",
        "ov1%",
        "ov2%",
        "ov5%",
        "F>.5m",
        "F>1m",
        "Hload",
        "both",
        "Z",
        "wall"
    );
    for (label, sr, gyr, rows) in probe_groups(file) {
        let col = |f: &dyn Fn(&ProbeRow) -> f64| mean_se(&rows.iter().map(|r| f(r)).collect::<Vec<_>>()).0;
        let (m, se) = mean_se(&rows.iter().map(|r| r.cn_c).collect::<Vec<_>>());
        println!(
            "{:<22} {:>5} {:>3} {:>2} {:>6.3} {:>5.2} ({:.2}) {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} \
                {:>6.2} {:>5.2} {:>6.1}",
            label,
            sr,
            gyr,
            rows.len(),
            col(&|r| r.zone_solid_fraction),
            m,
            se,
            col(&|r| r.cn_c_overlap[0].1),
            col(&|r| r.cn_c_overlap[1].1),
            col(&|r| r.cn_c_overlap[2].1),
            col(&|r| r.cn_c_overlap[4].1),
            col(&|r| r.cn_c_force[2].1),
            col(&|r| r.cn_c_force[3].1),
            col(&|r| r.cn_c_zone_loaded),
            col(&|r| r.cn_c_both_in_zone),
            col(&|r| r.z_coarse_all),
            col(&|r| r.wall_time_s),
        );
    }
}
