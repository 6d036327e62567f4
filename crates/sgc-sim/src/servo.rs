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
