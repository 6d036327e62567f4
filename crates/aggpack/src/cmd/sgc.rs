//! `aggpack sgc run SPEC.toml [--json] [--threads N] [--quiet] [--checkpoint-every K] [--checkpoint-file F]
//! [--resume FILE]`: one virtual gyratory compaction, checkpointed and resumable (`-` reads the spec from
//! stdin). With `output.vtk_every` it writes the compactor's snapshots for ParaView
//! ([`crate::paraview::SgcSnapshots`]).

use anyhow::Context;
use sgc_sim::compactor::{GyrationRecord, Observer, SgcReport};
use sgc_sim::SgcSpec;

/// The default of `--max-particles`.
pub const DEFAULT_MAX_PARTICLES: usize = 1_000_000;

/// Refuses a spec asking for more particles than `max` before anything is allocated.
pub fn check_size(spec: &SgcSpec, max: usize) -> anyhow::Result<()> {
    use sgc_sim::spec::SpecimenSpec;
    let (n, field) = match &spec.specimen {
        SpecimenSpec::Binary { particles, .. } | SpecimenSpec::Gradation { particles, .. } => {
            (*particles, format!("specimen.particles = {particles}"))
        }
        SpecimenSpec::Sizes { diameters_mm, .. } => {
            (diameters_mm.len(), format!("specimen.diameters_mm holds {}", diameters_mm.len()))
        }
    };
    if n > max {
        anyhow::bail!(
            "{field}: more than the limit of {max} particles (memory and run time grow with them); \
             --max-particles raises it"
        );
    }
    Ok(())
}

/// Options of `aggpack sgc`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Run the compactor described by SPEC.toml (see fixtures/examples/sgc/).
    Run(RunArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    /// The SPEC.toml (`-`: stdin).
    spec: std::path::PathBuf,
    /// Print a JSON summary (gyrations, height_mm, pct_gmm, wall_time_s, speedup, ...).
    #[arg(long)]
    json: bool,
    /// Worker threads (overrides the spec; results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress on stderr (a bar on a terminal, else a line every few seconds).
    #[arg(long)]
    quiet: bool,
    /// The most particles a spec may ask for (memory and time grow with them); raise it for larger runs.
    #[arg(long, default_value_t = DEFAULT_MAX_PARTICLES)]
    max_particles: usize,
    /// Write a checkpoint every K gyrations (overrides `output.checkpoint_every`; 0: none).
    #[arg(long, value_name = "K")]
    checkpoint_every: Option<u32>,
    /// The checkpoint file (overrides `output.checkpoint_file`; default `<name>.sgc-checkpoint`). It is the
    /// run's own file: replaced at each checkpoint without `--force`.
    #[arg(long, value_name = "FILE")]
    checkpoint_file: Option<std::path::PathBuf>,
    /// Continue from this checkpoint (written with the same SPEC; `gyration.gyrations` may be larger).
    #[arg(long, value_name = "FILE")]
    resume: Option<std::path::PathBuf>,
}

/// The observer of a run: progress on stderr ([`crate::progress`]), and the run's estimated time from its plan
/// and the rate of its first steps.
struct Bar {
    progress: crate::progress::Progress,
    /// The time step and the phases' expected steps, until the estimate is printed.
    plan: Option<(f64, Vec<(&'static str, u64)>)>,
    /// When the first phase started stepping.
    started: Option<std::time::Instant>,
}

impl Bar {
    /// At the first progress of the run: the expected steps of the phases at the rate of the steps so far.
    fn estimate(&mut self, steps: u64) {
        let (Some((dt, phases)), Some(t0)) = (self.plan.take(), self.started) else { return };
        let s = t0.elapsed().as_secs_f64();
        if steps == 0 || s <= 0.0 {
            return;
        }
        let rate = steps as f64 / s;
        let total: u64 = phases.iter().map(|(_, n)| n).sum();
        let parts: Vec<String> = phases
            .iter()
            .map(|(name, n)| if *n > 0 { format!("{name} {n}") } else { format!("{name} until the ram seats") })
            .collect();
        self.progress.println(&format!(
            "sgc run: dt = {dt:.3e} s; steps: {}; at the rate of the first {steps} ({rate:.0} steps/s) the settle \
             and the gyrations take about {}, plus the load (a loaded specimen steps more slowly: the gyrations' \
             own estimate follows when they start)",
            parts.join(", "),
            crate::progress::duration(total as f64 / rate)
        ));
    }
}

impl Observer for Bar {
    fn plan(&mut self, dt_s: f64, phases: &[(&'static str, u64)]) {
        self.plan = Some((dt_s, phases.to_vec()));
    }
    fn phase(&mut self, name: &str, expected: u64) {
        if self.started.is_none() {
            self.started = Some(std::time::Instant::now());
        }
        self.progress.phase(name, expected);
    }
    fn progress(&mut self, steps: u64) {
        self.estimate(steps);
        self.progress.set(steps, None);
    }
    fn gyration(&mut self, r: &GyrationRecord) {
        self.progress.set_message(format!("gyration {} h = {:.3} mm", r.gyration, r.height_mm));
    }
}

/// The JSON summary of a run (docs/json/sgc-run.md). Check the report with
/// [`crate::out::check_finite`] first: `json!` writes a non-finite number as `null`.
pub fn summary(r: &SgcReport) -> serde_json::Value {
    serde_json::json!({
        "name": r.name,
        "seed": r.seed.to_string(),
        "gyrations": r.gyrations.iter().map(|g| g.gyration).collect::<Vec<_>>(),
        "height_mm": r.heights_mm(),
        "pct_gmm": r.pct_gmm(),
        "wall_time_s": r.wall_time_s,
        "speedup": r.speedup,
        "particles": r.particles,
        "fine_mass_pct": r.fine_mass_percent,
        "servo_mean_error": r.gyrations.iter().map(|g| g.servo_mean_error).collect::<Vec<_>>(),
        "ram_force_n": r.ram_force_n(),
        "target_ram_force_n": r.target_ram_force_n,
        "inertial_number": r.gyrations.iter().map(|g| g.inertial_number_gyration).collect::<Vec<_>>(),
        "measures": r.measures,
        "dt_s": r.dt_s,
        "steps": r.steps,
        "particle_steps_per_s": r.particle_steps_per_s,
        "phase_times": r.phase_times,
        "force_pdf": r.force_pdf,
    })
}

/// Runs `aggpack sgc`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Action::Run(a) = args.action;
    let mut spec = if crate::files::is_std(&a.spec) {
        SgcSpec::parse(&crate::files::read_text(&a.spec)?, "stdin")?
    } else {
        SgcSpec::load(&a.spec).with_context(|| format!("reading {}", a.spec.display()))?
    };
    if let Some(t) = a.threads {
        spec.threads = t;
    }
    if let Some(k) = a.checkpoint_every {
        spec.output.checkpoint_every = k;
    }
    if let Some(f) = &a.checkpoint_file {
        spec.output.checkpoint_file = Some(f.display().to_string());
    }
    spec.validate()?;
    check_size(&spec, a.max_particles)?;
    let progress = crate::progress::Progress::new("sgc run", "steps", a.quiet).with_last_phase("gyrate");
    // The time step comes from the scene build and the rate from the first steps: the estimate of the run's
    // time follows its first progress.
    progress.println(&format!(
        "sgc run: {}: settle, load, then {} gyrations (the time is estimated after the first steps)",
        spec.name, spec.gyration.gyrations
    ));
    let mut bar = Bar { progress, plan: None, started: None };
    let snapshots = crate::paraview::SgcSnapshots::new(a.resume.is_some());
    let mut obs = crate::paraview::WithSnapshots { inner: &mut bar, out: snapshots };
    let report = match &a.resume {
        Some(f) => {
            sgc_sim::compactor::resume(&spec, f, &mut obs).with_context(|| format!("resuming from {}", f.display()))?
        }
        None => sgc_sim::run(&spec, &mut obs)?,
    };
    let snapshots = obs.out;
    bar.progress.finish();
    // The checkpoint and the snapshots are the run's own files, replaced as the run passes them; they are
    // written at the gyrations that are multiples of their interval.
    let n = spec.gyration.gyrations;
    let every = spec.output.checkpoint_every;
    if every > 0 && n >= every {
        let last = n / every * every;
        eprintln!(
            "sgc run: wrote {} (the checkpoint at gyration {last})",
            spec.output.checkpoint_path(&spec.name).display()
        );
    }
    if let Some(dir) = snapshots.dir() {
        eprintln!(
            "sgc run: wrote {} snapshots (every {} gyrations, .vtu) and the series {} to {}",
            snapshots.written,
            spec.output.vtk_every,
            format_args!("{}.pvd", spec.name),
            dir.display()
        );
    }
    crate::out::check_finite(&report).with_context(|| crate::files::name(&a.spec))?;
    if a.json {
        crate::out::json(&summary(&report))?;
        return Ok(());
    }
    outln!(
        "{}: {} particles ({:.1} % fines by mass), mould {} mm, S = {}, dt = {:.3e} s",
        report.name,
        report.particles,
        report.fine_mass_percent,
        report.mould_diameter_mm,
        report.speedup,
        report.dt_s
    );
    outln!("loaded height {:.3} mm", report.loaded_height_mm);
    outln!("{:>4} {:>10} {:>8} {:>10} {:>10}", "N", "h (mm)", "%Gmm", "servo err", "I");
    outln!(
        "     (N gyration, h specimen height, servo err mean relative ram-force error (F - F_t)/F_t over the \
         gyration, I inertial number theta omega d_c sqrt(rho/P) the gyration imposes)"
    );
    for g in &report.gyrations {
        outln!(
            "{:>4} {:>10.4} {:>8.3} {:>10.2e} {:>10.2e}",
            g.gyration,
            g.height_mm,
            g.pct_gmm,
            g.servo_mean_error,
            g.inertial_number_gyration
        );
    }
    let m = &report.measures;
    // A measure the scene cannot give (no coarse or no fine particles in the zone) prints as "n/a".
    let opt = |v: Option<f64>, digits: usize| v.map_or("n/a".to_string(), |v| format!("{v:.digits$}"));
    outln!(
        "zone solid fraction {:.4}, CN_c {}, P(coarse contact) {}, P(fine contact) {}",
        m.zone_solid_fraction,
        opt(m.cn_c, 3),
        opt(m.coarse_contact_probability, 4),
        opt(m.fine_contact_probability, 4)
    );
    if let Some(p) = &report.force_pdf {
        outln!(
            "contact forces: {} contacts, mean {:.4e} N, Eq 5.15 fit P1 {:.4} P2 {:.4} P3 {:.4} P4 {:.4} (R^2 {:.3})",
            p.contacts,
            p.mean_force_n,
            p.fit.p1,
            p.fit.p2,
            p.fit.p3,
            p.fit.p4,
            p.fit.r_squared
        );
        // R^2 < 0 means the fit is worse than the histogram's mean: its parameters mean nothing.
        if p.fit.r_squared.is_nan() || p.fit.r_squared < 0.5 {
            outln!(
                "  warning: the Eq 5.15 fit explains little of the force histogram (R^2 {:.3} from {} contacts); \
                 its parameters are not a measurement",
                p.fit.r_squared,
                p.contacts
            );
        }
    }
    outln!(
        "wall time {:.2} s ({:.2e} particle-steps/s while gyrating)",
        report.wall_time_s,
        report.particle_steps_per_s
    );
    Ok(())
}

/// Particles of the main job's small compaction (the demo blend above 2.36 mm, as spheres).
const DEMO_PARTICLES: usize = 150;
/// Gyrations of the main job's small compaction (N_ini 6 and a few more for the slope).
const DEMO_GYRATIONS: u32 = 12;

/// The main job's last section: a small virtual compaction of the demo blend's coarse skeleton (its particles
/// above the 2.36 mm PCS as Hertz spheres, `DEMO_PARTICLES` of them, `DEMO_GYRATIONS` gyrations at 600 kPa and
/// 1.16 degrees, speed-up 100), so a newcomer sees the chain from gradation to compaction curve in seconds.
/// Its JSON is the run's summary ([`summary`], docs/json/sgc-run.md).
/// The mould is as wide as the specimen is high at a solid fraction of 0.55, and at least 3.2 largest
/// particles.
pub fn demo_section() -> anyhow::Result<(String, serde_json::Value)> {
    let blend = super::demo::demo_blend()?;
    let g = &blend.gradation;
    let specimen = sgc_sim::spec::SpecimenSpec::Gradation {
        particles: DEMO_PARTICLES,
        sieves_mm: g.sieves_mm().to_vec(),
        percent_passing: g.percent_passing().to_vec(),
        cutoff_mm: 2.36,
        coarse_threshold_mm: 2.36,
    };
    let set = sgc_sim::specimen::particles(&specimen)?;
    let d_max_mm = 2e3 * set.radii_m.iter().copied().fold(0.0, f64::max);
    let d_volume_mm = 1e3 * (4.0 * set.solid_volume_m3() / (0.55 * std::f64::consts::PI)).cbrt();
    let mut table = toml::Table::new();
    table.insert("name".into(), "demo".into());
    table.insert("seed".into(), toml::Value::Integer(7));
    let mut mould = toml::Table::new();
    mould.insert("diameter_mm".into(), d_volume_mm.max(3.2 * d_max_mm).into());
    table.insert("mould".into(), mould.into());
    let mut gyration = toml::Table::new();
    gyration.insert("speedup".into(), 100.0.into());
    gyration.insert("gyrations".into(), i64::from(DEMO_GYRATIONS).into());
    table.insert("gyration".into(), gyration.into());
    table.insert("specimen".into(), toml::Value::try_from(&specimen)?);
    let spec = SgcSpec::from_value(toml::Value::Table(table), "demo compaction")?;
    let r = sgc_sim::run(&spec, &mut sgc_sim::Silent)?;
    let curve = r.curve()?;
    let (id, _) = curve.pct_gmm_at(6, "N_ini")?;
    let (slope, _, r2, _) = curve.compaction_slope(6, DEMO_GYRATIONS)?;
    let mut s = format!(
        "Virtual gyratory compaction (sgc-sim): the blend's {} particles above 2.36 mm as spheres in a {:.1} mm \
         mould, 600 kPa, 1.16 deg, speed-up {}:\n  gyration  height (mm)  %Gmm (coarse skeleton)\n",
        r.particles, spec.mould.diameter_mm, r.speedup
    );
    for g in &r.gyrations {
        s.push_str(&format!("  {:>8}  {:>11.3}  {:>8.2}\n", g.gyration, g.height_mm, g.pct_gmm));
    }
    s.push_str(&format!(
        "  initial density at N = 6: {id:.2} %; slope d%Gmm/dlog10 N from 6 to {DEMO_GYRATIONS}: {slope:.3} \
         (R^2 {r2:.3}); {} steps in {:.1} s",
        r.steps, r.wall_time_s
    ));
    crate::out::check_finite(&r).context("the demo compaction")?;
    Ok((s, summary(&r)))
}
