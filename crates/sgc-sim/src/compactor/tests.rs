use super::*;

/// The CI compaction: 120 spheres in a 9 mm mould (about 3 coarse diameters high), 2 gyrations
/// at S = 100, about two seconds per run.
pub(crate) fn tiny_spec() -> SgcSpec {
    SgcSpec::parse(
        r#"
name = "tiny"
seed = 7
[mould]
diameter_mm = 9.0
[specimen]
kind = "binary"
particles = 120
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 30.0
[gyration]
speedup = 100.0
gyrations = 2
"#,
        "tiny",
    )
    .unwrap()
}

/// A speed-up that leaves a gyration fewer than 200 steps is refused before the settle (which is most of a
/// short run), and a linear law with k_t/k_n <= 0 (its Poisson ratio) at validation.
#[test]
fn a_gyration_shorter_than_its_steps_and_a_negative_stiffness_ratio_are_refused() {
    let mut s = tiny_spec();
    s.gyration.kinematics.speedup = 1e6;
    let t = Instant::now();
    let e = run(&s, &mut Silent).unwrap_err().to_string();
    assert!(e.contains("gyration.speedup") && e.contains("200"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 5.0, "refused only after {:?}", t.elapsed());
    for nu in [-0.5, 0.0] {
        let mut s = tiny_spec();
        s.material.poisson_ratio = nu;
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("material.poisson_ratio"), "{e}");
    }
}

/// Every field of a report except the wall times, with floats as bits.
fn bits(r: &SgcReport) -> Vec<(String, u64)> {
    fn walk(prefix: String, v: &serde_json::Value, out: &mut Vec<(String, u64)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    if !matches!(k.as_str(), "wall_time_s" | "phase_times" | "particle_steps_per_s") {
                        walk(format!("{prefix}.{k}"), x, out);
                    }
                }
            }
            serde_json::Value::Array(a) => {
                for (k, x) in a.iter().enumerate() {
                    walk(format!("{prefix}[{k}]"), x, out);
                }
            }
            serde_json::Value::Number(n) => {
                out.push((prefix, n.as_u64().unwrap_or_else(|| n.as_f64().unwrap_or(f64::NAN).to_bits())))
            }
            serde_json::Value::Bool(b) => out.push((prefix, u64::from(*b))),
            serde_json::Value::Null => out.push((prefix, u64::MAX)),
            serde_json::Value::String(s) => out.push((format!("{prefix}={s}"), 0)),
        }
    }
    let mut out = Vec::new();
    walk(String::new(), &serde_json::to_value(r).unwrap(), &mut out);
    out
}

/// Keeps a copy of the checkpoint written after gyration 1 (the observer hears of a gyration after its
/// checkpoint is on disk), as if the run had been killed then.
struct KeepFirst {
    from: std::path::PathBuf,
    to: std::path::PathBuf,
    /// Gyration, time, spheres, coarse spheres and particle ids of each snapshot handed over.
    snapshots: Vec<(u32, f64, usize, usize, Vec<usize>)>,
}
impl Observer for KeepFirst {
    fn gyration(&mut self, r: &GyrationRecord) {
        eprintln!("{r:?}");
        if r.gyration == 1 {
            std::fs::copy(&self.from, &self.to).unwrap();
        }
    }
    fn snapshot(&mut self, f: &crate::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        assert!(f.radii.len() == f.centres.len() && f.coarse.len() == f.centres.len() && f.name.starts_with("tiny"));
        let coarse = f.coarse.iter().filter(|&&c| c).count();
        self.snapshots.push((f.gyration, f.time_s, f.centres.len(), coarse, f.particle_ids()));
        Ok(())
    }
}

/// An observer whose snapshots fail (a disk that is full).
struct Refuses;
impl Observer for Refuses {
    fn snapshot(&mut self, _: &crate::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        Err("no space left".into())
    }
}

#[test]
fn tiny_compaction_is_deterministic_physical_and_resumes_bitwise() {
    let dir = std::env::temp_dir().join(format!("sgc-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ckpt, ckpt1) = (dir.join("tiny.sgc-checkpoint"), dir.join("tiny-g1.sgc-checkpoint"));
    let mut spec = tiny_spec();
    spec.output.checkpoint_every = 1;
    spec.output.checkpoint_file = Some(ckpt.display().to_string());
    spec.output.vtk_every = 1;
    let mut keep = KeepFirst { from: ckpt.clone(), to: ckpt1.clone(), snapshots: Vec::new() };
    let a = run(&spec, &mut keep).unwrap();
    // A snapshot per gyration, of every sphere, the coarse ones flagged, each sphere its own particle.
    let snaps = &keep.snapshots;
    assert_eq!(snaps.iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 2]);
    assert!(snaps[0].1 > 0.0 && snaps[1].1 > snaps[0].1, "{:?}", (snaps[0].1, snaps[1].1));
    for s in snaps {
        assert!(s.2 == a.particles && s.3 > 0 && s.3 < s.2, "{} spheres, {} coarse", s.2, s.3);
        assert_eq!(s.4, (0..a.particles).collect::<Vec<_>>());
    }
    // An observer's failed snapshot stops the run, naming the gyration and the observer's reason.
    let e = resume(&spec, &ckpt1, &mut Refuses).unwrap_err().to_string();
    assert!(e.contains("snapshot at gyration 2") && e.contains("no space left"), "{e}");
    eprintln!("{:?} {:?} steps {} dt {}", a.phase_times, a.measures, a.steps, a.dt_s);
    // The run resumed from the checkpoint of gyration 1, on another thread count, is the same run.
    let mut rest = spec.clone();
    rest.threads = 2;
    let b = resume(&rest, &ckpt1, &mut Silent).unwrap();
    assert_eq!(b.gyrations.len(), 2);
    for (x, y) in a.gyrations.iter().zip(&b.gyrations) {
        assert_eq!(x.to_words(), y.to_words(), "{x:?} vs {y:?}");
    }
    let (ba, bb) = (bits(&a), bits(&b));
    assert!(ba.len() > 40 && a.force_pdf.is_some(), "{:?}", a.force_pdf);
    assert_eq!(ba, bb);
    // A checkpoint of another spec, a damaged one, or one asked to shrink the run is refused.
    let mut other = spec.clone();
    other.seed += 1;
    let e = resume(&other, &ckpt1, &mut Silent).unwrap_err().to_string();
    assert!(e.contains("another spec"), "{e}");
    let bytes = std::fs::read(&ckpt1).unwrap();
    let cut = dir.join("cut.sgc-checkpoint");
    std::fs::write(&cut, &bytes[..bytes.len() - 9]).unwrap();
    assert!(resume(&spec, &cut, &mut Silent).is_err());
    let mut shrink = spec.clone();
    shrink.gyration.gyrations = 0;
    assert!(resume(&shrink, &ckpt1, &mut Silent).is_err());
    let mut hertz = spec.clone();
    hertz.material.contact = ContactModel::HertzMindlin;
    assert!(Gyrator::<LinearCoulomb>::resume(&hertz, &ckpt1).is_err());
    // The last checkpoint is that of gyration 2: resuming it gyrates no further and measures the same state.
    assert_eq!(bits(&resume(&spec, &ckpt, &mut Silent).unwrap()), bits(&a));
    std::fs::remove_dir_all(&dir).ok();

    assert_eq!(a.gyrations.len(), 2);
    assert!(a.measures.cn_c.is_some() && a.measures.zone_solid_fraction > 0.3);
    let curve = a.curve().unwrap();
    assert_eq!(curve.gyrations(), &[1, 2]);
    // Heights are finite, positive, non-increasing within 1 % (the specimen can breathe a little).
    let h = a.heights_mm();
    assert!(h.iter().all(|x| x.is_finite() && *x > 0.0 && *x < a.loaded_height_mm * 1.01), "{h:?}");
    // A specimen three particles high in a mould 4.5 coarse diameters wide is dominated by wall
    // effects: its packing lies between 40 % and the FCC limit 74 %.
    for g in &a.gyrations {
        assert!(g.pct_gmm > 40.0 && g.pct_gmm < 74.05, "{g:?}");
        // The ram holds 600 kPa within 1 % on average over each gyration, never 5 % off.
        assert!(g.servo_mean_error.abs() < 0.01 && g.servo_max_abs_error < 0.05, "{g:?}");
        assert!(g.servo_max_overshoot < 0.05, "{g:?}");
        assert!(g.inertial_number_gyration < 2e-3 && g.kinetic_j.is_finite());
    }
    // The target is 600 kPa on the mould's cross-section, and the mean ram force stays within 1 % of it.
    let area_m2 = std::f64::consts::PI * (0.5e-3 * a.mould_diameter_mm).powi(2);
    assert!((a.target_ram_force_n - 600e3 * area_m2).abs() <= 1e-9 * a.target_ram_force_n, "{}", a.target_ram_force_n);
    for f in a.ram_force_n() {
        assert!((f / a.target_ram_force_n - 1.0).abs() < 0.01, "{f}");
    }
}

/// The servo in the first gyration: 200 monodisperse 2 mm spheres in a 14 mm mould at the default S = 800 collapse
/// as the tilt comes in faster than the plate's cap `0.1 h theta omega` (with a proportional servo alone, alpha
/// 0.5: mean error -2.1 % in gyration 1, max 8 %). With the creep feed-forward the mean force of every gyration,
/// the first included, is within 1 % and never 5 % above the target.
#[test]
fn servo_holds_the_first_gyration_of_a_collapsing_specimen() {
    let spec = SgcSpec::parse(
        r#"
name = "collapse"
seed = 31
[mould]
diameter_mm = 14.0
[specimen]
kind = "binary"
particles = 200
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 0.0
[gyration]
gyrations = 2
[output]
force_pdf = false
"#,
        "collapse",
    )
    .unwrap();
    assert_eq!(spec.gyration.kinematics.speedup, crate::spec::DEFAULT_SPEEDUP);
    let r = run(&spec, &mut Silent).unwrap();
    eprintln!("{:#?}", r.gyrations);
    // The specimen does collapse in gyration 1 (by about 0.3 of the mean overlap per 10 steps at the peak).
    assert!(r.loaded_height_mm - r.gyrations[0].height_mm > 0.05, "{} {:?}", r.loaded_height_mm, r.gyrations);
    for g in &r.gyrations {
        assert!(g.servo_mean_error.abs() < 0.01, "{g:?}");
        assert!(g.servo_max_overshoot < 0.05 && g.servo_max_overshoot <= g.servo_max_abs_error, "{g:?}");
    }
}

/// A tiny clump specimen (crate::clumps): 40 coarse particles as clumps of two templates (a 3-sphere rod and a
/// 4-sphere flat plate) with 20 % spherical fines, one gyration: it deposits, seats and gyrates like a sphere
/// specimen, the same seed gives the same run bit for bit (also resumed from a checkpoint), and the solid
/// volume is the gradation's.
#[test]
fn a_cvt_cloud_prepares_a_specimen_of_its_own_and_leaves_rsa_specs_unchanged() {
    let mut spec = tiny_spec();
    spec.gyration.gyrations = 1;
    let rsa = run(&spec, &mut Silent).unwrap();
    // The default is not written, so specs and checkpoint keys of RSA runs keep their form.
    assert!(!serde_json::to_string(&spec).unwrap().contains("cloud\""));
    spec.preparation.cloud = CloudMethod::Cvt;
    assert!(serde_json::to_string(&spec).unwrap().contains("\"cloud\":\"cvt\""));
    let a = run(&spec, &mut Silent).unwrap();
    let b = run(&spec, &mut Silent).unwrap();
    assert_eq!(a.pct_gmm()[0].to_bits(), b.pct_gmm()[0].to_bits());
    assert_ne!(a.pct_gmm()[0].to_bits(), rsa.pct_gmm()[0].to_bits());
    let g = a.pct_gmm()[0];
    assert!(g.is_finite() && (40.0..70.0).contains(&g), "{g}");
    assert_eq!(a.particles, rsa.particles);
}

#[test]
fn tiny_clump_specimen_compacts_deterministically() {
    let mut spec = SgcSpec::parse(
        r#"
name = "tiny-clumps"
seed = 5
[mould]
diameter_mm = 12.0
[specimen]
kind = "binary"
particles = 120
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 20.0
[preparation]
rest_kinetic_ratio = 1e-2
[loading]
load_ramp_s = 0.01
[gyration]
speedup = 200.0
gyrations = 1
[[clumps.templates]]
name = "rod"
members = [[-0.6, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 0.5], [0.6, 0.0, 0.0, 0.5]]
[[clumps.templates]]
name = "plate"
members = [[-0.4, -0.4, 0.0, 0.45], [0.4, -0.4, 0.0, 0.45], [-0.4, 0.4, 0.0, 0.45], [0.4, 0.4, 0.0, 0.45]]
"#,
        "tiny-clumps",
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("sgc-clump-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ckpt = dir.join("c.sgc-checkpoint");
    spec.output.checkpoint_every = 1;
    spec.output.checkpoint_file = Some(ckpt.display().to_string());
    spec.output.vtk_every = 1;
    let g = Gyrator::<LinearCoulomb>::prepare(&spec, &mut Silent).unwrap();
    let clumps = g.scene().clumps().map_or(0, |c| c.len());
    let n_coarse = g.set.coarse_count();
    assert!(clumps == n_coarse && clumps > 20, "{clumps} clumps for {n_coarse} coarse");
    // Union volume of the engine's clumps against the gradation's coarse volume (quadrature, 10 points/radius).
    let rho = spec.material.density_kg_m3;
    let v_clumps: f64 = g.scene().clumps().unwrap().mass_kg.iter().sum::<f64>() / rho;
    let v_coarse: f64 =
        g.set.radii_m.iter().zip(&g.set.is_coarse).filter(|x| *x.1).map(|(r, _)| 4.0 / 3.0 * PI * r.powi(3)).sum();
    assert!((v_clumps / v_coarse - 1.0).abs() < 5e-3, "{v_clumps} vs {v_coarse}");
    let mut keep = KeepFirst { from: ckpt.clone(), to: dir.join("c1.sgc-checkpoint"), snapshots: Vec::new() };
    let a = drive(g, &spec, &mut keep).unwrap();
    eprintln!("{:?} {:?} {:?}", a.gyrations, a.measures, a.phase_times);
    // The snapshot's spheres carry their particle: the free spheres first, one each, then the members of each
    // clump in a row (3 or 4 of them), every clump coarse.
    assert_eq!(keep.snapshots.len(), 1);
    let (_, _, spheres, coarse, ids) = &keep.snapshots[0];
    let free = a.particles - n_coarse;
    assert_eq!(ids[..free], (0..a.particles).filter(|i| !ids[free..].contains(i)).collect::<Vec<_>>()[..]);
    let runs: Vec<usize> = ids[free..].chunk_by(|x, y| x == y).map(<[usize]>::len).collect();
    assert!(runs.len() == n_coarse && runs.iter().all(|&m| m == 3 || m == 4), "{runs:?}");
    assert_eq!(*coarse, spheres - free);
    let b = run(&spec, &mut Silent).unwrap();
    assert_eq!(bits(&a), bits(&b));
    // Resuming the checkpoint after the last gyration measures the same state.
    assert_eq!(bits(&resume(&spec, &ckpt, &mut Silent).unwrap()), bits(&a));
    std::fs::remove_dir_all(&dir).ok();
    let r = &a.gyrations[0];
    assert!(r.height_mm > 0.0 && r.height_mm < a.loaded_height_mm * 1.01 && r.pct_gmm > 35.0 && r.pct_gmm < 74.05);
    assert!(r.servo_mean_error.abs() < 0.01 && r.servo_max_overshoot < 0.05, "{r:?}");
    assert!(a.measures.cn_c.is_some() && a.measures.coarse_contact_probability.is_none());
    assert!(a.force_pdf.as_ref().is_some_and(|p| p.contacts > 100));
}

/// Table 5.4's Burgers mastic at S = 200 with the Deborah-keeping dashpots, at the builder's dt (0.3 of
/// sqrt(m / K_mn)): the run stays finite, the ram holds its pressure, and the law in the scene carries the
/// scaled dashpots.
#[test]
fn burgers_compaction_is_finite_at_the_builders_dt() {
    let mut spec = tiny_spec();
    spec.material.contact = ContactModel::Burgers;
    spec.gyration.gyrations = 1;
    spec.gyration.kinematics.speedup = 200.0;
    spec.output.force_pdf = false;
    // The Burgers specimen creeps (Kelvin element, tau_k / S = 4 ms against T_gyr = 20 ms): with the
    // proportional servo alone the plate, capped at 0.1 h theta omega, could not follow in the first gyration
    // (mean -1.24 %, max 3.8 %); the creep feed-forward holds it at the default cap.
    let g = Gyrator::<BurgersLaw>::prepare(&spec, &mut Silent).unwrap();
    let scaled = spec.material.burgers_params_at(200.0);
    assert_eq!(g.scene().law().normal.constants_per_r(), scaled.normal_per_r());
    assert_eq!(scaled.eta_k_pa_s, dem_core::law::BurgersParams::table_5_4_example().eta_k_pa_s / 200.0);
    let r = drive(g, &spec, &mut Silent).unwrap();
    eprintln!("burgers {:?} dt {} steps {}", r.gyrations, r.dt_s, r.steps);
    let rec = &r.gyrations[0];
    assert!(rec.height_mm.is_finite() && rec.height_mm > 0.0 && rec.height_mm < r.loaded_height_mm * 1.01);
    assert!(rec.kinetic_j.is_finite() && rec.elastic_j.is_finite() && rec.pct_gmm > 40.0 && rec.pct_gmm < 74.05);
    assert!(rec.servo_mean_error.abs() < 0.01 && rec.servo_max_abs_error < 0.05, "{rec:?}");
}

/// `Gyrator::hold_servo_gain` (LIGGGHTS's proportional servo) refuses a stiffness that is not positive and
/// finite; held at the seated plate stiffness it gyrates the same specimen to a different curve from the
/// compactor's own stiffness-tracking servo, and holds the load within 3 % on average.
#[test]
fn a_held_servo_gain_is_another_controller_that_still_holds_the_load() {
    let mut spec = tiny_spec();
    spec.gyration.gyrations = 1;
    let g = Gyrator::<LinearCoulomb>::prepare(&spec, &mut Silent).unwrap();
    let bytes = g.checkpoint_bytes();
    let k_c = g.scene().wall_load(g.mould().top_wall).unwrap_or_default().stiffness_n_m;
    assert!(k_c > 0.0, "{k_c}");
    let gyrate = |hold: Option<f64>| {
        let mut g = Gyrator::<LinearCoulomb>::from_checkpoint_bytes(&spec, &bytes, Path::new("x")).unwrap();
        if let Some(k) = hold {
            g.hold_servo_gain(k).unwrap();
        }
        while g.gyrations_done() < spec.gyration.gyrations {
            g.step().unwrap();
        }
        g.finish(false).unwrap()
    };
    let (own, held) = (gyrate(None), gyrate(Some(k_c)));
    let (a, b) = (&own.gyrations[0], &held.gyrations[0]);
    assert!(a.height_mm.to_bits() != b.height_mm.to_bits(), "{a:?}\n{b:?}");
    assert!(b.height_mm.is_finite() && b.servo_mean_error.abs() < 0.03, "{b:?}");
    let mut g = Gyrator::<LinearCoulomb>::from_checkpoint_bytes(&spec, &bytes, Path::new("x")).unwrap();
    for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = g.hold_servo_gain(k).unwrap_err().to_string();
        assert!(e.contains("servo stiffness"), "{e}");
    }
}
