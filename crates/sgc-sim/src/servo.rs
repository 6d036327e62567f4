//! The constant-pressure ram: a proportional velocity servo, stable by construction.
//!
//! # Design (notes-sgc section 5; the form of PFC's `wall servo`)
//! The plate is velocity-controlled (massless). Each step it moves along the loading direction at
//!
//! `v = G (F_target - F_measured)`, `G = alpha / (K_c dt)`, `|v| <= v_max`,
//!
//! where `K_c` is the summed tangent stiffness of the contacts on the plate (N/m) and
//! `0 < alpha <= 1` the gain factor. Moving by `v dt` changes the plate force by `K_c v dt`, so the
//! force error obeys `e_{n+1} = (1 - alpha) e_n`: it shrinks geometrically and never changes sign,
//! which is why the servo cannot overshoot while `K_c` is right. If the true stiffness is `k`
//! times the estimate the factor is `1 - alpha k`: monotone for `k <= 1 / alpha`, stable for
//! `k < 2 / alpha`. The default `alpha = 0.5` therefore tolerates a stiffness estimate that is
//! low by a factor 2 without overshoot (contacts appear during compaction faster than they are
//! counted) and by a factor 4 without instability. The velocity cap keeps the ram from setting
//! the strain rate itself (notes-sgc 5: `v_max <= 0.1 h theta omega S` during gyration) and bounds
//! the force jump of the first contact to `k v_max dt`. With no contact (`K_c = 0`) the plate
//! approaches at `v_max`.
//!
//! During gyration the compactor adds a feed-forward of the specimen's own velocity ([`CreepFollower`],
//! [`RamServo::plate_speed_following`]) and divides by the stiffness dem-core measured (`WallLoad::stiffness_n_m`).
//! Why: a loose specimen collapses as the tilt comes in faster than the cap lets a proportional plate follow
//! (1000 spheres at S = 800: mean force -3.5 % in gyration 1), and raising the cap does not help, because with
//! the particles under the plate ringing, `alpha = 0.5` settles into a limit cycle that only the cap bounds
//! (+-1.9 % at cap 0.1, 19 % at cap 1.0); the gyration therefore runs at `alpha = 0.3` (+-1.5 %), with the
//! feed-forward carrying the collapse (docs/sgc.md "Ram servo" has the measurements).
//!
//! The servo is a plain function of measured quantities: it knows nothing of the DEM engine and is
//! tested on a spring model (below) as well as in the compactor.

use crate::error::SgcError;

/// A proportional, stiffness-scaled, velocity-capped force servo (notes-sgc section 5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RamServo {
    target_force_n: f64,
    gain_factor: f64,
    max_speed_m_s: f64,
}

impl RamServo {
    /// A servo holding `target_force_n` (> 0) with gain factor `alpha` in (0, 1] and speed cap
    /// `max_speed_m_s` (> 0).
    pub fn new(target_force_n: f64, gain_factor: f64, max_speed_m_s: f64) -> Result<Self, SgcError> {
        if !(target_force_n.is_finite() && target_force_n > 0.0) {
            return Err(SgcError::Param { field: "servo.target_force_n", value: target_force_n, expected: "> 0" });
        }
        if !(gain_factor.is_finite() && gain_factor > 0.0 && gain_factor <= 1.0) {
            return Err(SgcError::Param { field: "servo.gain_factor", value: gain_factor, expected: "0 < alpha <= 1" });
        }
        if !(max_speed_m_s.is_finite() && max_speed_m_s > 0.0) {
            return Err(SgcError::Param { field: "servo.max_speed_m_s", value: max_speed_m_s, expected: "> 0" });
        }
        Ok(RamServo { target_force_n, gain_factor, max_speed_m_s })
    }

    /// The servo for a pressure `pressure_pa` on a plate of area `plate_area_m2` (600 kPa on a
    /// 150 mm mould is 10.6 kN, SHRP-A-379 Note 1).
    pub fn for_pressure(
        pressure_pa: f64,
        plate_area_m2: f64,
        gain_factor: f64,
        max_speed_m_s: f64,
    ) -> Result<Self, SgcError> {
        if !(plate_area_m2.is_finite() && plate_area_m2 > 0.0) {
            return Err(SgcError::Param { field: "mould.area_m2", value: plate_area_m2, expected: "> 0" });
        }
        if !(pressure_pa.is_finite() && pressure_pa > 0.0) {
            return Err(SgcError::Param { field: "servo.pressure_pa", value: pressure_pa, expected: "> 0" });
        }
        Self::new(pressure_pa * plate_area_m2, gain_factor, max_speed_m_s)
    }

    /// A copy with another target force (a ramped load), N.
    pub fn with_target(mut self, target_force_n: f64) -> Result<Self, SgcError> {
        if !(target_force_n.is_finite() && target_force_n > 0.0) {
            return Err(SgcError::Param { field: "servo.target_force_n", value: target_force_n, expected: "> 0" });
        }
        self.target_force_n = target_force_n;
        Ok(self)
    }

    /// The target force, N.
    pub fn target_force_n(&self) -> f64 {
        self.target_force_n
    }
    /// The speed cap, m/s.
    pub fn max_speed_m_s(&self) -> f64 {
        self.max_speed_m_s
    }
    /// A copy with another speed cap (loading and gyration use different caps).
    pub fn with_max_speed(mut self, max_speed_m_s: f64) -> Result<Self, SgcError> {
        if !(max_speed_m_s.is_finite() && max_speed_m_s > 0.0) {
            return Err(SgcError::Param { field: "servo.max_speed_m_s", value: max_speed_m_s, expected: "> 0" });
        }
        self.max_speed_m_s = max_speed_m_s;
        Ok(self)
    }

    /// Plate speed for this step, m/s, positive towards the specimen (compressing).
    ///
    /// `measured_force_n` is the force the specimen exerts on the plate along the loading axis
    /// (positive in compression), `contact_stiffness_n_m` the summed tangent stiffness of the plate's
    /// contacts, `dt_s` the time step. A non-finite measurement holds the plate still (speed 0),
    /// so a corrupted state never moves the ram; the compactor reports it.
    pub fn plate_speed(&self, measured_force_n: f64, contact_stiffness_n_m: f64, dt_s: f64) -> f64 {
        if !(measured_force_n.is_finite() && contact_stiffness_n_m.is_finite() && dt_s.is_finite() && dt_s > 0.0) {
            return 0.0;
        }
        let error = self.target_force_n - measured_force_n;
        let v = if contact_stiffness_n_m > 0.0 {
            self.gain_factor * error / (contact_stiffness_n_m * dt_s)
        } else if error > 0.0 {
            self.max_speed_m_s
        } else {
            0.0
        };
        v.clamp(-self.max_speed_m_s, self.max_speed_m_s)
    }

    /// The largest approach speed for which the first contact of stiffness `contact_stiffness_n_m`
    /// cannot raise the force by more than `max_jump_fraction` of the target in one step:
    /// `v = f F_target / (k dt)`. The compactor caps the seating speed with it (one particle touches
    /// first; the rough top of a deposited specimen never meets the plate all at once).
    pub fn safe_approach_speed(
        target_force_n: f64,
        contact_stiffness_n_m: f64,
        dt_s: f64,
        max_jump_fraction: f64,
    ) -> f64 {
        max_jump_fraction * target_force_n / (contact_stiffness_n_m * dt_s)
    }

    /// Relative force error `(F - F_target) / F_target`.
    pub fn relative_error(&self, measured_force_n: f64) -> f64 {
        (measured_force_n - self.target_force_n) / self.target_force_n
    }
}

/// The specimen top's own velocity, estimated from the plate's force history: the feed-forward of the ram
/// during gyration.
///
/// A plate moving at `v` onto contacts of summed stiffness `K` changes its force by `K (v - u) dt`, where `u` is
/// the velocity of the specimen's top (positive downwards, compaction). So each step gives
/// `u = v_prev - (F - F_prev) / (K dt)`, exact for springs; [`CreepFollower::observe`] low-passes it with a
/// first-order filter of `filter_steps` steps (the particles under the plate ring at the contact period, a few
/// tens of steps). The estimate does not feed back on itself when `K` is right: it is the specimen's motion,
/// whatever the plate does. When the true stiffness is `c K`, the estimate is `(1 - c) v + c u`; the specimen's
/// series stiffness is below the plate contacts' sum (`c <= 1`), so the loop through the filter is stable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepFollower {
    filter_steps: f64,
    rate_m_s: f64,
    prev_force_n: f64,
    prev_speed_m_s: f64,
    primed: bool,
}

impl CreepFollower {
    /// A follower whose filter averages over `filter_steps` (>= 1) steps.
    pub fn new(filter_steps: f64) -> Result<Self, SgcError> {
        if !(filter_steps.is_finite() && filter_steps >= 1.0) {
            return Err(SgcError::Param { field: "loading.creep_filter_steps", value: filter_steps, expected: ">= 1" });
        }
        Ok(CreepFollower { filter_steps, rate_m_s: 0.0, prev_force_n: 0.0, prev_speed_m_s: 0.0, primed: false })
    }

    /// Takes this step's measurement (force `f_n`, summed contact stiffness `k_n_m`, step `dt_s`) and returns the
    /// filtered specimen-top velocity, m/s (positive downwards). Without contacts, or after a non-finite
    /// measurement, the history restarts and the estimate decays towards 0.
    pub fn observe(&mut self, f_n: f64, k_n_m: f64, dt_s: f64) -> f64 {
        let beta = 1.0 / self.filter_steps;
        if f_n.is_finite() && k_n_m.is_finite() && k_n_m > 0.0 && dt_s > 0.0 {
            if self.primed {
                let u = self.prev_speed_m_s - (f_n - self.prev_force_n) / (k_n_m * dt_s);
                self.rate_m_s += beta * (u - self.rate_m_s);
            }
            self.prev_force_n = f_n;
            self.primed = true;
        } else {
            self.primed = false;
            self.rate_m_s -= beta * self.rate_m_s;
        }
        self.rate_m_s
    }

    /// Records the plate speed applied this step (the next [`CreepFollower::observe`] needs it).
    pub fn applied(&mut self, speed_m_s: f64) {
        self.prev_speed_m_s = speed_m_s;
    }

    /// The filtered estimate, m/s.
    pub fn rate_m_s(&self) -> f64 {
        self.rate_m_s
    }

    /// The state as raw words (checkpoints): rate, previous force, previous speed (f64 bits), primed.
    pub fn to_words(&self) -> [u64; 4] {
        [self.rate_m_s.to_bits(), self.prev_force_n.to_bits(), self.prev_speed_m_s.to_bits(), u64::from(self.primed)]
    }

    /// Restores [`CreepFollower::to_words`] into a follower of the same filter.
    pub fn restore_words(&mut self, w: [u64; 4]) {
        self.rate_m_s = f64::from_bits(w[0]);
        self.prev_force_n = f64::from_bits(w[1]);
        self.prev_speed_m_s = f64::from_bits(w[2]);
        self.primed = w[3] != 0;
    }
}

impl RamServo {
    /// Plate speed with a feed-forward of the specimen's own velocity `follow_m_s` (a [`CreepFollower`] estimate):
    /// `v = u_ff + alpha (F_t - F) / (K dt)`, the proportional part as in [`RamServo::plate_speed`] and the sum
    /// kept within the cap of the specimen's own motion, `min(u_ff, 0) - v_max <= v <= max(u_ff, 0) + v_max`
    /// (the ram never moves more than `v_max` faster than the specimen, so it does not set the strain rate).
    ///
    /// The feed-forward is bounded by `|u_ff| <= b alpha F_t / (K dt)`: should the specimen stop dead while the
    /// plate follows at `u_ff`, the proportional part settles the force error at `u_ff K dt / alpha`, which this
    /// bound keeps below `b F_t` (`overshoot_bound` = b). With `u_ff = 0` this is [`RamServo::plate_speed`].
    pub fn plate_speed_following(
        &self,
        measured_force_n: f64,
        contact_stiffness_n_m: f64,
        dt_s: f64,
        follow_m_s: f64,
        overshoot_bound: f64,
    ) -> f64 {
        if !(measured_force_n.is_finite()
            && contact_stiffness_n_m.is_finite()
            && dt_s.is_finite()
            && dt_s > 0.0
            && follow_m_s.is_finite())
        {
            return 0.0;
        }
        let error = self.target_force_n - measured_force_n;
        let (u, p) = if contact_stiffness_n_m > 0.0 {
            let bound =
                overshoot_bound.max(0.0) * self.gain_factor * self.target_force_n / (contact_stiffness_n_m * dt_s);
            (follow_m_s.clamp(-bound, bound), self.gain_factor * error / (contact_stiffness_n_m * dt_s))
        } else if error > 0.0 {
            (0.0, self.max_speed_m_s)
        } else {
            (0.0, 0.0)
        };
        (u + p).clamp(u.min(0.0) - self.max_speed_m_s, u.max(0.0) + self.max_speed_m_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A specimen modelled as a spring whose stiffness pulses with the gyration phase (the contact
    /// network changes as the tilt direction turns) and whose rest position creeps down
    /// logarithmically (compaction). Returns (time, force) per step after the plate first seated,
    /// and the maximum force over the whole run.
    struct SpringRun {
        forces: Vec<f64>,
        period_steps: usize,
        max_force: f64,
        seated_at: Option<usize>,
    }

    fn spring_run(servo: RamServo, k0: f64, stiffness_misestimate: f64, gyrations: usize) -> SpringRun {
        let dt = 1e-5;
        let f = servo.target_force_n();
        let cap = servo.max_speed_m_s().min(RamServo::safe_approach_speed(f, 1.3 * k0, dt, 0.02));
        let servo = servo.with_max_speed(cap).unwrap();
        // Over the run the specimen creeps by ~ 0.5 F / k0, half the seated overlap.
        let creep_m = 0.1 * f / k0;
        let period = 0.2; // a sped-up gyration (S = 10)
        let period_steps = (period / dt) as usize;
        let mut plate = -(1e-3f64).min(10.0 * f / k0); // a gap above the specimen's top
        let mut forces = Vec::new();
        let mut max_force: f64 = 0.0;
        let mut seated_at = None;
        for n in 0..period_steps * gyrations {
            let t = n as f64 * dt;
            let k = k0 * (1.0 + 0.3 * (2.0 * PI * t / period).sin());
            let rest = creep_m * (1.0 + t / 0.05).ln(); // creeping specimen top, m
            let overlap = plate - rest;
            let force = if overlap > 0.0 { k * overlap } else { 0.0 };
            let k_seen = if overlap > 0.0 { k / stiffness_misestimate } else { 0.0 };
            max_force = max_force.max(force);
            if seated_at.is_none() && servo.relative_error(force).abs() < 0.01 {
                seated_at = Some(n);
            }
            if seated_at.is_some() {
                forces.push(force);
            }
            plate += servo.plate_speed(force, k_seen, dt) * dt;
        }
        SpringRun { forces, period_steps, max_force, seated_at }
    }

    fn check(run: &SpringRun, target: f64) {
        assert!(run.seated_at.is_some(), "never seated");
        assert!(run.max_force <= 1.05 * target, "overshoot {}", run.max_force / target - 1.0);
        for (i, w) in run.forces.chunks(run.period_steps).enumerate() {
            if w.len() < run.period_steps {
                break;
            }
            let mean = w.iter().sum::<f64>() / w.len() as f64;
            assert!(((mean - target) / target).abs() < 0.01, "gyration {i}: mean error {}", mean / target - 1.0);
        }
    }

    #[test]
    fn holds_600_kpa_within_one_percent_without_overshoot() {
        let servo = RamServo::for_pressure(600e3, PI * 0.075 * 0.075, 0.5, 0.5).unwrap();
        assert!((servo.target_force_n() - 10_603.0).abs() < 1.0);
        // From a soft plate contact (1e6 N/m) to the DEM range (4400 contacts of 5e4 N/m ~ 2e8).
        for k0 in [1e6, 5e7, 2e8, 2e9] {
            let run = spring_run(servo, k0, 1.0, 6);
            check(&run, servo.target_force_n());
        }
    }

    #[test]
    fn stiffness_estimate_low_by_two_still_does_not_overshoot() {
        let servo = RamServo::new(10_603.0, 0.5, 0.05).unwrap();
        check(&spring_run(servo, 5e7, 1.9, 4), servo.target_force_n());
    }

    #[test]
    fn stiff_contacts_of_55_gpa_aggregate_are_stable() {
        // Two 10 mm spheres of 55 GPa aggregate in Hertz contact at 10 kN have a tangent stiffness of
        // order 1e8-1e9 N/m; many of them on the plate give 1e11 N/m.
        let servo = RamServo::new(10_603.0, 0.5, 0.05).unwrap();
        check(&spring_run(servo, 1e11, 1.0, 3), servo.target_force_n());
    }

    /// The first gyration of a loose specimen: the top collapses at up to `burst` times the plate's speed cap
    /// for a third of the "gyration", then stops dead (a spring of 4e6 N/m seated at 190 N, 47 um, dt 3 us: the
    /// 1000-sphere specimen's plate). Returns per-window (mean, max overshoot) relative errors.
    fn collapse_run(follow: bool, burst: f64, alpha: f64) -> Vec<(f64, f64)> {
        let (k, dt, f_t, cap) = (4e6, 3e-6, 190.0, 0.12);
        let servo = RamServo::new(f_t, alpha, cap).unwrap();
        let mut follower = CreepFollower::new(40.0).unwrap();
        let steps = 800;
        let mut plate = f_t / k; // seated
        let mut rest = 0.0;
        let mut out = Vec::new();
        let (mut sum, mut over) = (0.0, 0.0f64);
        for n in 0..3 * steps {
            // The collapse builds up over 100 steps (as the tilt comes in), then runs at full rate and stops dead.
            let (n0, n1) = (steps / 10, steps / 10 + steps / 3);
            let speed = if (n0..n1).contains(&n) { burst * cap * ((n - n0) as f64 / 100.0).min(1.0) } else { 0.0 };
            rest += speed * dt;
            let f = (k * (plate - rest)).max(0.0);
            let kc = if f > 0.0 { k } else { 0.0 };
            let e = servo.relative_error(f);
            sum += e;
            over = over.max(e);
            let v = if follow {
                let u = follower.observe(f, kc, dt);
                servo.plate_speed_following(f, kc, dt, u, 0.04)
            } else {
                servo.plate_speed(f, kc, dt)
            };
            follower.applied(v);
            plate += v * dt;
            if (n + 1) % steps == 0 {
                out.push((sum / steps as f64, over));
                (sum, over) = (0.0, 0.0);
            }
        }
        out
    }

    #[test]
    fn following_the_creep_holds_a_collapse_faster_than_the_cap() {
        // Proportional only: the plate is held at its cap while the top runs away at 2.5 times the cap; the mean
        // force of the first window falls far below 1 % (the first gyration of the 1000-sphere specimen).
        let p_only = collapse_run(false, 2.5, 0.3);
        assert!(p_only[0].0 < -0.05, "{p_only:?}");
        // With the creep feed-forward every window is within 1 % on average and never 5 % above, even though
        // the collapse stops dead (the bound on the feed-forward, 4 %, holds the excess).
        let follow = collapse_run(true, 2.5, 0.3);
        eprintln!("proportional only {p_only:?}\nfollowing {follow:?}");
        for (mean, over) in &follow {
            assert!(mean.abs() < 0.01 && *over < 0.05, "{follow:?}");
        }
        // The estimate is exact on a spring: after the collapse it has decayed to zero speed.
        let mut f = CreepFollower::new(10.0).unwrap();
        let (k, dt) = (1e5, 1e-5);
        let (mut plate, mut top) = (1e-4, 0.0);
        let mut u = 0.0;
        for _ in 0..200 {
            top += 0.02 * dt; // the top creeps at 2 cm/s
            let force = k * (plate - top);
            u = f.observe(force, k, dt);
            f.applied(0.01);
            plate += 0.01 * dt;
        }
        assert!((u - 0.02).abs() < 1e-9, "{u}");
        let w = f.to_words();
        let mut g = CreepFollower::new(10.0).unwrap();
        g.restore_words(w);
        assert_eq!(g, f);
        assert!(CreepFollower::new(0.5).is_err() && CreepFollower::new(f64::NAN).is_err());
        assert_eq!(RamServo::new(1.0, 0.5, 0.1).unwrap().plate_speed_following(f64::NAN, 1.0, 1e-5, 0.0, 0.04), 0.0);
    }

    #[test]
    fn error_shrinks_by_one_minus_alpha_per_step() {
        let servo = RamServo::new(100.0, 0.8, 1e9).unwrap();
        let (k, dt) = (1e5, 1e-6);
        let mut x = 0.0;
        let mut e_prev = 100.0;
        for _ in 0..10 {
            x += servo.plate_speed(k * x, k, dt) * dt;
            let e = 100.0 - k * x;
            assert!((e / e_prev - 0.2).abs() < 1e-9);
            e_prev = e;
        }
    }

    #[test]
    fn no_contact_approaches_at_the_cap_and_bad_measurements_hold() {
        let servo = RamServo::new(1.0, 0.5, 0.01).unwrap();
        assert_eq!(servo.plate_speed(0.0, 0.0, 1e-5), 0.01);
        assert_eq!(servo.plate_speed(5.0, 0.0, 1e-5), 0.0);
        assert_eq!(servo.plate_speed(f64::NAN, 1.0, 1e-5), 0.0);
        assert_eq!(servo.plate_speed(0.5, f64::INFINITY, 1e-5), 0.0);
        assert_eq!(servo.plate_speed(0.5, 1.0, 0.0), 0.0);
        assert!(RamServo::new(1.0, 1.5, 1.0).is_err());
        assert!(RamServo::new(-1.0, 0.5, 1.0).is_err());
        assert!(RamServo::new(1.0, 0.5, f64::NAN).is_err());
    }
}
