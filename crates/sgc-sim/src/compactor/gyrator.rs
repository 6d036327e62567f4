//! The gyration phase: the loaded specimen in the gyrating mould, stepped, checkpointed and measured.

use super::*;

/// The mould and plates of a loaded specimen ([`Gyrator::mould`]): the bottom plate is the plane `z = 0`, the top
/// plate a plane with normal `-e_z` at the loaded height, the mould a cylinder of `radius_m` and `length_m` centred
/// on the pivot, which lies on the axis at half the loaded height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MouldGeometry {
    /// Inner radius of the mould, m.
    pub radius_m: f64,
    /// Length of the mould cylinder, m (the loaded height and a margin at each end).
    pub length_m: f64,
    /// Fixed point of the gyration, m.
    pub pivot_m: V3,
    /// Plate gap after loading, before the tilt, m.
    pub loaded_height_m: f64,
    /// Cross-section of the mould, m2.
    pub area_m2: f64,
    /// Volume of the simulated particles, m3.
    pub solid_volume_m3: f64,
    /// Scene index of the bottom plate.
    pub bottom_wall: usize,
    /// Scene index of the top plate (the ram).
    pub top_wall: usize,
    /// Scene index of the mould cylinder.
    pub mould_wall: usize,
}

/// A loaded specimen in the mould, gyrating: the compactor's state between steps.
///
/// [`Gyrator::prepare`] builds, deposits and loads it; [`Gyrator::step`] advances one DEM step of the gyration
/// (kinematics of the mould, ram servo, one `dem-core` step); [`Gyrator::checkpoint_bytes`] /
/// [`Gyrator::from_checkpoint_bytes`] save and restore it at any step, bit for bit; [`Gyrator::finish`] measures
/// the final state. [`run`] and [`resume`] drive it.
pub struct Gyrator<L: CompactorLaw> {
    pub(super) scene: Scene<L>,
    pub(super) spec: SgcSpec,
    pub(super) set: ParticleSet,
    pub(super) sphere_coarse: Vec<bool>,
    pub(super) layout: Option<ClumpLayout>,
    pub(super) ids: WallIds,
    pub(super) gyr: Gyration,
    pub(super) servo: RamServo,
    pub(super) dt: f64,
    pub(super) h0: f64,
    pub(super) radius: f64,
    pub(super) area: f64,
    pub(super) v_solid: f64,
    pub(super) mould_len: f64,
    pub(super) pivot: V3,
    /// Steps done in the gyration phase.
    pub(super) k: u64,
    /// Number of the gyration being done (1-based).
    pub(super) next: u32,
    /// Scene step count when the gyration phase started.
    pub(super) step0: u64,
    pub(super) records: Vec<GyrationRecord>,
    pub(super) err_sum: f64,
    pub(super) err_max: f64,
    pub(super) err_over: f64,
    pub(super) speed_sum: f64,
    pub(super) follower: CreepFollower,
    /// Set by [`Gyrator::hold_servo_gain`]: the plate stiffness at which the servo's gain is held.
    pub(super) held_gain_stiffness_n_m: Option<f64>,
    pub(super) count: u64,
    pub(super) times: PhaseTimes,
    /// Gyration and total wall time of the run before it was resumed from a checkpoint, s.
    pub(super) gyrate_before_s: f64,
    pub(super) wall_before_s: f64,
    pub(super) started: Instant,
    pub(super) gyrate_started: Instant,
}

/// Format 3: the servo's overshoot accumulator and creep follower follow the nine floats, and a length and
/// checksum trailer (`dem_core::checkpoint::seal`) closes the file.
pub(super) const CKPT_MAGIC: &[u8; 8] = b"AGPKSGC3";

/// Reads a checkpoint's little-endian words.
pub(super) struct Reader<'a> {
    pub(super) b: &'a [u8],
    pub(super) at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let s =
            self.b.get(self.at..self.at.saturating_add(n)).ok_or_else(|| format!("truncated at byte {}", self.at))?;
        self.at += n;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "truncated".to_string())?))
    }
}

/// The spec with what a resumed run may change cleared (threads, gyration count, name, output files).
pub(super) fn spec_key(spec: &SgcSpec) -> String {
    let mut s = spec.clone();
    s.name.clear();
    s.threads = 1;
    s.gyration.gyrations = 0;
    s.output = OutputSpec { mastic_volume_mm3: spec.output.mastic_volume_mm3, ..OutputSpec::default() };
    serde_json::to_string(&s).unwrap_or_default()
}

impl<L: CompactorLaw> Gyrator<L> {
    /// Builds the scene, deposits the cloud, seats the ram: ready for the first gyration step.
    pub fn prepare(spec: &SgcSpec, obs: &mut dyn Observer) -> Result<Self, SgcError> {
        spec.validate()?;
        let t0 = Instant::now();
        let (mut scene, su) = build::<L>(spec)?;
        // Refused before the settle and the load, which take most of a short run: a gyration must span enough
        // steps for the tilt to be resolved (a speed-up of 1e6 made it 1.3 steps).
        let period = Gyration::new(&spec.gyration.kinematics, [0.0; 3])?.period_s();
        if period / su.dt < MIN_STEPS_PER_GYRATION {
            return Err(SgcError::Param {
                field: "gyration.speedup",
                value: spec.gyration.kinematics.speedup,
                expected: "a speed-up that leaves at least 200 time steps per gyration",
            });
        }
        let gyrate_steps =
            (Gyration::new(&spec.gyration.kinematics, [0.0; 3])?.end_of_gyration_s(spec.gyration.gyrations) / su.dt)
                .ceil() as u64;
        obs.plan(su.dt, &[("settle", expected_settle_steps(&su)), ("load", 0), ("gyrate", gyrate_steps)]);
        let mut times = PhaseTimes { build_s: t0.elapsed().as_secs_f64(), ..PhaseTimes::default() };
        let t1 = Instant::now();
        settle(&mut scene, &su, spec, obs)?;
        times.settle_s = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let h0 = load(&mut scene, &su, spec, obs)?;
        times.load_s = t2.elapsed().as_secs_f64();
        let step0 = scene.step_count();
        Self::assemble(spec, scene, su, h0, step0, times, t0)
    }

    fn assemble(
        spec: &SgcSpec,
        scene: Scene<L>,
        su: Setup,
        h0: f64,
        step0: u64,
        times: PhaseTimes,
        started: Instant,
    ) -> Result<Self, SgcError> {
        let pivot: V3 = [0.0, 0.0, 0.5 * h0];
        let gyr = Gyration::new(&spec.gyration.kinematics, pivot)?;
        let theta = gyr.internal_angle_rad();
        let omega = gyr.angular_frequency_rad_s();
        let servo =
            RamServo::for_pressure(spec.loading.pressure_kpa * 1e3, su.area, spec.loading.gyration_gain_factor, 1.0)?
                .with_max_speed(spec.loading.gyration_speed_cap_factor * h0 * theta.max(1e-6) * omega)?;
        Ok(Gyrator {
            scene,
            spec: spec.clone(),
            ids: su.ids,
            gyr,
            servo,
            dt: su.dt,
            h0,
            radius: su.radius,
            area: su.area,
            v_solid: su.v_solid,
            mould_len: h0 + 2.0 * su.margin,
            pivot,
            k: 0,
            next: 1,
            step0,
            records: Vec::with_capacity(spec.gyration.gyrations as usize),
            err_sum: 0.0,
            err_max: 0.0,
            err_over: 0.0,
            speed_sum: 0.0,
            follower: CreepFollower::new(spec.loading.creep_filter_steps)?,
            held_gain_stiffness_n_m: None,
            count: 0,
            times,
            gyrate_before_s: 0.0,
            wall_before_s: 0.0,
            started,
            gyrate_started: Instant::now(),
            set: su.set,
            sphere_coarse: su.sphere_coarse,
            layout: su.layout,
        })
    }

    /// One step of the gyration phase; returns the record of a gyration that this step completed.
    pub fn step(&mut self) -> Result<Option<GyrationRecord>, SgcError> {
        let dt = self.dt;
        let t = self.k as f64 * dt;
        let st = self.gyr.state(t);
        let load = self.scene.wall_load(self.ids.top).unwrap_or_default();
        let (f, kc) = (load.force_n[2], load.stiffness_n_m);
        let ls = &self.spec.loading;
        let v = match self.held_gain_stiffness_n_m {
            Some(k) => self.servo.plate_speed(f, k, dt),
            None => {
                let u = if ls.follow_creep { self.follower.observe(f, kc, dt) } else { 0.0 };
                self.servo.plate_speed_following(f, kc, dt, u, ls.follow_overshoot_bound)
            }
        };
        self.follower.applied(v);
        let (pivot, radius, mould_len) = (self.pivot, self.radius, self.mould_len);
        if let Some(w) = self.scene.wall_mut(self.ids.mould) {
            w.shape = WallShape::Cylinder {
                base_m: sub(pivot, scale(st.axis, 0.5 * mould_len)),
                axis: st.axis,
                radius_m: radius,
                length_m: mould_len,
            };
            w.motion = WallMotion {
                velocity_m_s: [0.0; 3],
                angular_velocity_rad_s: st.angular_velocity_rad_s,
                pivot_m: pivot,
            };
        }
        if let Some(w) = self.scene.wall_mut(self.ids.top) {
            w.motion.velocity_m_s = [0.0, 0.0, -v];
        }
        let rep = self.scene.step();
        stopped(&self.scene)?;
        self.k += 1;
        if t >= self.gyr.tilt_ramp_s() {
            let e = self.servo.relative_error(f);
            self.err_sum += e;
            self.err_max = self.err_max.max(e.abs());
            self.err_over = self.err_over.max(e);
            self.speed_sum += v.abs();
            self.count += 1;
        }
        if (self.k as f64 * dt) < self.gyr.end_of_gyration_s(self.next) {
            return Ok(None);
        }
        let h = plate_height(&self.scene, self.ids.top);
        let en = self.scene.energy();
        let cnt = self.count.max(1) as f64;
        let theta = self.gyr.internal_angle_rad();
        let omega = self.gyr.angular_frequency_rad_s();
        let sqrt_rho_p = (self.spec.material.density_kg_m3 / (self.spec.loading.pressure_kpa * 1e3)).sqrt();
        let d_c = self.set.coarse_diameter_m;
        let v_extra = self.spec.output.mastic_volume_mm3 * 1e-9;
        let rec = GyrationRecord {
            gyration: self.next,
            height_mm: h * 1e3,
            pct_gmm: 100.0 * (self.v_solid + v_extra) * theta.cos() / (self.area * h),
            servo_mean_error: self.err_sum / cnt,
            servo_max_abs_error: self.err_max,
            kinetic_j: en.kinetic_j,
            elastic_j: en.elastic_j,
            wall_work_j: en.wall_work_j,
            dissipated_j: en.dissipated_j,
            inertial_number_gyration: theta * omega * d_c * sqrt_rho_p,
            inertial_number_plate: self.speed_sum / cnt / h * d_c * sqrt_rho_p,
            contacts: rep.contacts,
            servo_max_overshoot: self.err_over,
        };
        self.records.push(rec);
        (self.err_sum, self.err_max, self.err_over, self.speed_sum, self.count) = (0.0, 0.0, 0.0, 0.0, 0);
        self.next += 1;
        Ok(Some(rec))
    }

    /// Gyrations completed.
    pub fn gyrations_done(&self) -> u32 {
        self.next - 1
    }
    /// Records of the gyrations completed.
    pub fn records(&self) -> &[GyrationRecord] {
        &self.records
    }
    /// The DEM scene (read it with any `dem-core` or [`crate::measure`] / [`crate::force_pdf`] function).
    pub fn scene(&self) -> &Scene<L> {
        &self.scene
    }
    /// The DEM scene, mutable: stepping it directly bypasses the mould kinematics and the servo (benchmarks).
    pub fn scene_mut(&mut self) -> &mut Scene<L> {
        &mut self.scene
    }
    /// Height of the top plate above the bottom plate, m.
    pub fn height_m(&self) -> f64 {
        plate_height(&self.scene, self.ids.top)
    }
    /// The time step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt
    }
    /// The mould, the plates and the specimen as the gyration phase uses them (an export to a peer rebuilds the
    /// same scene from these).
    pub fn mould(&self) -> MouldGeometry {
        MouldGeometry {
            radius_m: self.radius,
            length_m: self.mould_len,
            pivot_m: self.pivot,
            loaded_height_m: self.h0,
            area_m2: self.area,
            solid_volume_m3: self.v_solid,
            bottom_wall: 0,
            top_wall: self.ids.top,
            mould_wall: self.ids.mould,
        }
    }
    /// The prescribed motion of the mould (time 0: the start of the tilt, the first step of the gyration phase).
    pub fn kinematics(&self) -> &Gyration {
        &self.gyr
    }
    /// The ram servo of the gyration phase (its target force and speed cap).
    pub fn servo(&self) -> &RamServo {
        &self.servo
    }
    /// From the next step on, the ram servo holds its gain at `alpha / (K dt)` for the plate stiffness
    /// `stiffness_n_m` and feeds nothing forward: `v = alpha (F_t - F) / (K dt)`, capped at the speed cap. This is
    /// LIGGGHTS's proportional servo as `peer_io::compactor` exports it (`k_p = alpha F_t / (K_c dt v_max)`, with
    /// `K_c` the seated plate stiffness), for comparing the two codes with one controller; the compactor's own
    /// servo tracks the plate contacts' stiffness each step and follows the specimen's creep. A run-time choice:
    /// a checkpoint does not keep it. Refuses a stiffness that is not finite and positive.
    pub fn hold_servo_gain(&mut self, stiffness_n_m: f64) -> Result<(), SgcError> {
        if !(stiffness_n_m.is_finite() && stiffness_n_m > 0.0) {
            return Err(SgcError::Param { field: "servo stiffness", value: stiffness_n_m, expected: "> 0 N/m" });
        }
        self.held_gain_stiffness_n_m = Some(stiffness_n_m);
        Ok(())
    }
    /// Whether each sphere of the scene belongs to a coarse particle (scene order).
    pub fn sphere_coarse(&self) -> &[bool] {
        &self.sphere_coarse
    }

    /// The checkpoint: format `AGPKSGC3`, the spec key (the spec without threads, gyration count, name and
    /// output files, as JSON), the compactor state as raw `f64` bits (loaded height, step counters, servo
    /// accumulators, per-gyration records, wall times), then the `dem-core` checkpoint
    /// (`Scene::checkpoint_bytes`), then the length and checksum of all that (`dem_core::checkpoint::seal`: a
    /// truncated or altered file is refused). Little-endian; tied to this version.
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(1 << 16);
        let u = |w: &mut Vec<u8>, v: u64| w.extend_from_slice(&v.to_le_bytes());
        w.extend_from_slice(CKPT_MAGIC);
        let key = spec_key(&self.spec);
        u(&mut w, key.len() as u64);
        w.extend_from_slice(key.as_bytes());
        let t = self.times;
        let gyrate_s = self.gyrate_before_s + self.gyrate_started.elapsed().as_secs_f64();
        let wall_s = self.wall_before_s + self.started.elapsed().as_secs_f64();
        for v in
            [self.h0, self.err_sum, self.err_max, self.speed_sum, t.build_s, t.settle_s, t.load_s, gyrate_s, wall_s]
        {
            u(&mut w, v.to_bits());
        }
        u(&mut w, self.err_over.to_bits());
        for v in self.follower.to_words() {
            u(&mut w, v);
        }
        for v in [self.k, u64::from(self.next), self.step0, self.count, self.records.len() as u64] {
            u(&mut w, v);
        }
        for r in &self.records {
            for v in r.to_words() {
                u(&mut w, v);
            }
        }
        let dem = self.scene.checkpoint_bytes();
        u(&mut w, dem.len() as u64);
        w.extend_from_slice(&dem);
        dem_core::checkpoint::seal(w)
    }

    /// Writes [`Gyrator::checkpoint_bytes`] atomically (temporary file, fsync, rename).
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), SgcError> {
        dem_core::io::write_atomic(path, &self.checkpoint_bytes())
            .map_err(|e| SgcError::Data { what: "checkpoint", detail: e.to_string() })
    }

    /// Reads a checkpoint file (see [`Gyrator::from_checkpoint_bytes`]).
    pub fn resume(spec: &SgcSpec, path: &Path) -> Result<Self, SgcError> {
        let bytes = std::fs::read(path).map_err(|source| SgcError::Io { path: path.display().to_string(), source })?;
        Self::from_checkpoint_bytes(spec, &bytes, path)
    }

    /// Rebuilds the scene from `spec` (a function of the spec alone) and restores the state of `bytes`; refuses
    /// a checkpoint of another spec (other than threads, gyration count, name and output files), of another
    /// contact law, or a damaged one. `path` names the source in errors.
    pub fn from_checkpoint_bytes(spec: &SgcSpec, bytes: &[u8], path: &Path) -> Result<Self, SgcError> {
        spec.validate()?;
        let t0 = Instant::now();
        let bad = |m: String| SgcError::Data { what: "checkpoint", detail: format!("{}: {m}", path.display()) };
        let magic = bytes.get(..8).unwrap_or(bytes);
        if magic == b"AGPKSGC1".as_slice() || magic == b"AGPKSGC2".as_slice() {
            return Err(bad(
                "an sgc-sim checkpoint of an earlier format (made by another sgc-sim release): rerun".into()
            ));
        }
        if magic != CKPT_MAGIC.as_slice() {
            return Err(bad("not an sgc-sim checkpoint".into()));
        }
        let bytes = dem_core::checkpoint::unseal(bytes).map_err(bad)?;
        let mut r = Reader { b: bytes, at: 8 };
        let key_len = r.u64().map_err(&bad)? as usize;
        let key = r.take(key_len).map_err(&bad)?;
        if key != spec_key(spec).as_bytes() {
            return Err(bad(
                "written for another spec (only threads, gyration.gyrations, name and output files may change)".into(),
            ));
        }
        let mut f = [0.0; 9];
        for x in f.iter_mut() {
            *x = f64::from_bits(r.u64().map_err(&bad)?);
        }
        let err_over = f64::from_bits(r.u64().map_err(&bad)?);
        let mut follower = [0u64; 4];
        for x in follower.iter_mut() {
            *x = r.u64().map_err(&bad)?;
        }
        let mut n = [0u64; 5];
        for x in n.iter_mut() {
            *x = r.u64().map_err(&bad)?;
        }
        if n[4] > (bytes.len() / (8 * GyrationRecord::WORDS)) as u64 {
            return Err(bad("damaged record count".into()));
        }
        let mut records = Vec::with_capacity(n[4] as usize);
        for _ in 0..n[4] {
            let mut words = [0u64; GyrationRecord::WORDS];
            for x in words.iter_mut() {
                *x = r.u64().map_err(&bad)?;
            }
            records.push(GyrationRecord::from_words(&words));
        }
        let dem_len = r.u64().map_err(&bad)? as usize;
        let dem = r.take(dem_len).map_err(&bad)?;
        if r.at != bytes.len() {
            return Err(bad("trailing bytes".into()));
        }
        if n[1] == 0 || n[1] > u64::from(u32::MAX) || records.len() as u64 != n[1] - 1 {
            return Err(bad("inconsistent gyration counters".into()));
        }
        let (mut scene, su) = build::<L>(spec)?;
        scene
            .restore_checkpoint_bytes(dem, path)
            .map_err(|e| SgcError::Data { what: "checkpoint", detail: e.to_string() })?;
        let times = PhaseTimes { build_s: f[4], settle_s: f[5], load_s: f[6], gyrate_s: 0.0 };
        let mut g = Self::assemble(spec, scene, su, f[0], n[2], times, t0)?;
        (g.err_sum, g.err_max, g.speed_sum, g.err_over) = (f[1], f[2], f[3], err_over);
        g.follower.restore_words(follower);
        (g.k, g.next, g.count) = (n[0], n[1] as u32, n[3]);
        g.records = records;
        g.gyrate_before_s = f[7];
        g.wall_before_s = f[8];
        Ok(g)
    }

    /// Measures the final state (module docs) and returns the report.
    pub fn finish(self, with_force_pdf: bool) -> Result<SgcReport, SgcError> {
        let gyrate_s = self.gyrate_before_s + self.gyrate_started.elapsed().as_secs_f64();
        let mut times = self.times;
        times.gyrate_s = gyrate_s;
        let theta = self.gyr.internal_angle_rad();
        let h = plate_height(&self.scene, self.ids.top);
        let pos = self.scene.spheres().pos.clone();
        let radii = self.scene.spheres().radius.clone();
        let set = &self.set;
        let zone = CentralZone::dissertation([0.0, 0.0], self.radius, 0.0, h)?;
        let sphere_pairs = contacts_by_overlap(&pos, &radii, 0.0)?;
        let (zone_sf, coord, coordination_counts, pc, pf) = match &self.layout {
            None => zone_measures(&pos, &radii, &set.is_coarse, &sphere_pairs, &zone)?,
            Some(lay) => {
                // Particles: free spheres and clumps (crate::clumps, "Measures").
                let mut centres = vec![[0.0; 3]; set.radii_m.len()];
                for (k, &i) in lay.free_particles.iter().enumerate() {
                    centres[i] = pos[k];
                }
                if let Some(c) = self.scene.clumps() {
                    for (k, &i) in lay.clump_particles.iter().enumerate() {
                        centres[i] = c.pos[k];
                    }
                }
                let view = crate::clumps::ParticleView {
                    centres,
                    radii_m: set.radii_m.clone(),
                    particle_of_sphere: lay.particle_of_sphere.clone(),
                };
                let pairs = view.particle_pairs(&sphere_pairs);
                let zone_sf = solid_fraction(&view.centres, &view.radii_m, &zone)?.solid_fraction;
                let coord = coarse_coordination(&view.centres, &set.is_coarse, &pairs, &zone).ok();
                let counts = coarse_contact_counts(&view.centres, &set.is_coarse, &pairs, &zone).unwrap_or_default();
                (zone_sf, coord, counts, None, None)
            }
        };
        let measures = FinalMeasures {
            zone_solid_fraction: zone_sf,
            specimen_solid_fraction: self.v_solid * theta.cos() / (self.area * h),
            cn_c: coord.map(|c| c.cn_c),
            coarse_contact_probability: pc,
            fine_contact_probability: pf,
            coarse_in_zone: coord.map_or(0, |c| c.coarse_in_zone),
        };
        let force_pdf = if with_force_pdf { crate::force_pdf::of_scene(&self.scene).ok() } else { None };
        let n = set.radii_m.len();
        let gyration_steps = self.scene.step_count() - self.step0;
        let spec = &self.spec;
        Ok(SgcReport {
            name: spec.name.clone(),
            seed: spec.seed,
            speedup: spec.gyration.kinematics.speedup,
            particles: n,
            coarse_particles: set.coarse_count(),
            spheres: self.sphere_coarse.len(),
            fine_mass_percent: set.fine_mass_percent,
            mould_diameter_mm: spec.mould.diameter_mm,
            dt_s: self.dt,
            steps: self.scene.step_count(),
            gyration_steps,
            gyration_period_s: self.gyr.period_s(),
            loaded_height_mm: self.h0 * 1e3,
            target_ram_force_n: self.servo.target_force_n(),
            gyrations: self.records,
            measures,
            coordination_counts,
            force_pdf,
            wall_time_s: self.wall_before_s + self.started.elapsed().as_secs_f64(),
            phase_times: times,
            particle_steps_per_s: n as f64 * gyration_steps as f64 / gyrate_s.max(1e-9),
        })
    }
}
