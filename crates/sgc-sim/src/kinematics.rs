//! Gyration kinematics of the Superpave gyratory compactor, in the **physical frame**.
//!
//! # What the machine does (notes-sgc section 1.3, SHRP-A-379 sections 5.2 and 5.4)
//! The ram stays vertical and both end plates stay horizontal (perpendicular to the ram axis
//! `e_z`). The mould axis `a(t)` makes the internal angle `theta` (1.16 deg, T 312) with the plate
//! normal, and the *direction* of the tilt precesses about `e_z` at 30 gyrations per minute:
//!
//! `a(t) = (sin(theta) cos(phi), sin(theta) sin(phi), cos(theta))`, `phi = omega t`.
//!
//! Nothing drives the mould about its own axis. The angular velocity of the mould is therefore the
//! smallest one that moves the axis as prescribed, the parallel-transport ("no-spin") velocity
//!
//! `Omega = a x a_dot`, so `Omega . a = 0` exactly and `|Omega| = |a_dot| = omega sin(theta)`,
//!
//! and a point `x` of the mould wall moves at `v = Omega x (x - p)` about the pivot `p`.
//!
//! # Why the physical frame and not the mould frame
//! The alternative (notes-sgc 1.3 (b)) keeps the mould vertical and wobbles both plates. It is
//! cheaper for a fixed analytic cylinder, but it is a rotating frame: the fictitious Euler force
//! `Omega_dot x r` grows with the square of the speed-up `S` (at `S = 10` it is about 2 m/s^2 at
//! r = 75 mm, a fifth of gravity), and gravity turns with the plates. The physical frame is
//! inertial, gravity is exact at every speed-up, the servo acts along the fixed `e_z`, the plates
//! are parallel by construction, and the height is the plain difference of the two plate
//! positions. Its cost is a cylinder wall with a moving axis, which `dem-core` provides.
//!
//! # Two wrong forms, tested against
//! * "Rotate at omega about the vertical while tilted", attitude `Rz(omega t) Ry(theta)`: its
//!   angular velocity is `omega e_z`, whose component along the axis is `omega cos(theta)`: the
//!   mould spins at about pi rad/s and its wall slides past the specimen at `omega r`, 0.24 m/s.
//! * The conjugated attitude `Rz(phi) Ry(theta) Rz(-phi)` of notes-sgc 1.3 (a) tilts correctly but
//!   its angular velocity `omega (e_z - a)` keeps an axial component `omega (cos(theta) - 1)`,
//!   -6.4e-4 rad/s at 1.16 deg (a 0.05 mm/s slip at the wall). The two differ by exactly that
//!   spin: `a x a_dot = omega (e_z - a) + omega (1 - cos(theta)) a`. This module uses `a x a_dot`.
//!
//! # Tilting
//! Before the first gyration the mould is tilted from 0 to `theta` at fixed `phi = 0` over
//! `tilt_ramp_s`, with the C1 smoothstep `theta(t) = theta s(t / t_ramp)`, `s(u) = 3u^2 - 2u^3`.
//! Time `t = 0` is the start of the tilt; gyration `N` ends at `t = t_ramp + N T`.

use crate::error::SgcError;
use dem_core::math::{cross, dot, scale, sub, V3};
use std::f64::consts::PI;

/// Parameters of the gyration (T 312 values by default).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GyrationParams {
    /// Internal angle between the mould axis and the plate normal, degrees (T 312: 1.16 +- 0.02).
    pub internal_angle_deg: f64,
    /// Gyration rate of the machine, gyrations per minute (T 312: 30 +- 0.5).
    pub gyrations_per_minute: f64,
    /// Time-scaling speed-up `S`: the simulated gyration runs `S` times faster than the machine. Left out of a
    /// SPEC.toml it is [`crate::spec::DEFAULT_SPEEDUP`] (as when the whole `[gyration]` table is left out);
    /// `GyrationParams::default()` is the machine, `S = 1`.
    #[serde(default = "crate::spec::default_speedup")]
    pub speedup: f64,
    /// Duration of the initial tilt from 0 to the internal angle, in (scaled) gyration periods.
    pub tilt_ramp_gyrations: f64,
}

impl Default for GyrationParams {
    fn default() -> Self {
        GyrationParams { internal_angle_deg: 1.16, gyrations_per_minute: 30.0, speedup: 1.0, tilt_ramp_gyrations: 0.25 }
    }
}

/// The prescribed motion of the mould, analytic in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gyration {
    theta_rad: f64,
    omega_rad_s: f64,
    tilt_ramp_s: f64,
    pivot_m: V3,
}

/// The mould's kinematic state at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouldState {
    /// Unit vector of the mould axis.
    pub axis: V3,
    /// Time derivative of the axis, 1/s.
    pub axis_rate: V3,
    /// Angular velocity of the mould, rad/s (`axis x axis_rate`, no component along the axis).
    pub angular_velocity_rad_s: V3,
    /// Fixed point of the motion (on the axis), m.
    pub pivot_m: V3,
    /// Current tilt angle, rad.
    pub tilt_rad: f64,
    /// Current precession phase `phi`, rad (0 during the tilt ramp).
    pub phase_rad: f64,
}

impl MouldState {
    /// Velocity of the mould wall's material point at `x_m`, m/s: `Omega x (x - p)`.
    pub fn wall_velocity(&self, x_m: V3) -> V3 {
        cross(self.angular_velocity_rad_s, sub(x_m, self.pivot_m))
    }
}

impl Gyration {
    /// Builds the motion about `pivot_m` (a point on the mould axis, normally the specimen's
    /// mid-height centre when gyration starts).
    ///
    /// Refuses an internal angle outside [0, 10] deg, a non-positive or non-finite rate or
    /// speed-up, and a negative ramp.
    pub fn new(params: &GyrationParams, pivot_m: V3) -> Result<Self, SgcError> {
        let p = params;
        if !(p.internal_angle_deg.is_finite() && (0.0..=10.0).contains(&p.internal_angle_deg)) {
            return Err(SgcError::Param {
                field: "gyration.internal_angle_deg",
                value: p.internal_angle_deg,
                expected: "0..=10 deg",
            });
        }
        if !(p.gyrations_per_minute.is_finite() && p.gyrations_per_minute > 0.0) {
            return Err(SgcError::Param {
                field: "gyration.gyrations_per_minute",
                value: p.gyrations_per_minute,
                expected: "> 0",
            });
        }
        if !(p.speedup.is_finite() && p.speedup > 0.0) {
            return Err(SgcError::Param { field: "gyration.speedup", value: p.speedup, expected: "> 0" });
        }
        if !(p.tilt_ramp_gyrations.is_finite() && p.tilt_ramp_gyrations >= 0.0) {
            return Err(SgcError::Param {
                field: "gyration.tilt_ramp_gyrations",
                value: p.tilt_ramp_gyrations,
                expected: ">= 0",
            });
        }
        if pivot_m.iter().any(|c| !c.is_finite()) {
            return Err(SgcError::Param { field: "gyration.pivot_m", value: f64::NAN, expected: "finite" });
        }
        let omega = 2.0 * PI * p.gyrations_per_minute / 60.0 * p.speedup;
        let period = 2.0 * PI / omega;
        Ok(Gyration {
            theta_rad: p.internal_angle_deg.to_radians(),
            omega_rad_s: omega,
            tilt_ramp_s: p.tilt_ramp_gyrations * period,
            pivot_m,
        })
    }

    /// The internal angle, rad.
    pub fn internal_angle_rad(&self) -> f64 {
        self.theta_rad
    }
    /// Precession rate `omega`, rad/s (machine rate times the speed-up).
    pub fn angular_frequency_rad_s(&self) -> f64 {
        self.omega_rad_s
    }
    /// The (scaled) period of one gyration, s.
    pub fn period_s(&self) -> f64 {
        2.0 * PI / self.omega_rad_s
    }
    /// Duration of the initial tilt, s.
    pub fn tilt_ramp_s(&self) -> f64 {
        self.tilt_ramp_s
    }
    /// The instant at which gyration `n` is complete (the same phase `phi = 2 pi n` each time), s.
    pub fn end_of_gyration_s(&self, n: u32) -> f64 {
        self.tilt_ramp_s + f64::from(n) * self.period_s()
    }
    /// Gyrations completed at time `t_s` (fractional; 0 during the tilt).
    pub fn gyrations_at(&self, t_s: f64) -> f64 {
        ((t_s - self.tilt_ramp_s) / self.period_s()).max(0.0)
    }
    /// Moves the pivot (for example when the specimen height is known after loading).
    pub fn with_pivot(mut self, pivot_m: V3) -> Self {
        self.pivot_m = pivot_m;
        self
    }

    /// The state at time `t_s` (from the start of the tilt; negative times give the upright mould).
    pub fn state(&self, t_s: f64) -> MouldState {
        let (theta, theta_dot, phi, phi_dot) = if t_s <= 0.0 {
            (0.0, 0.0, 0.0, 0.0)
        } else if t_s < self.tilt_ramp_s {
            let u = t_s / self.tilt_ramp_s;
            let s = u * u * (3.0 - 2.0 * u);
            let ds = 6.0 * u * (1.0 - u) / self.tilt_ramp_s;
            (self.theta_rad * s, self.theta_rad * ds, 0.0, 0.0)
        } else {
            (self.theta_rad, 0.0, self.omega_rad_s * (t_s - self.tilt_ramp_s), self.omega_rad_s)
        };
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        let axis = [st * cp, st * sp, ct];
        let axis_rate =
            [theta_dot * ct * cp - phi_dot * st * sp, theta_dot * ct * sp + phi_dot * st * cp, -theta_dot * st];
        // Parallel transport: the unique angular velocity normal to the axis that moves it.
        let mut omega = cross(axis, axis_rate);
        // `axis` is unit to rounding; remove the rounding residue along it so `Omega . a` is 0.
        let along = dot(omega, axis);
        omega = sub(omega, scale(axis, along));
        MouldState {
            axis,
            axis_rate,
            angular_velocity_rad_s: omega,
            pivot_m: self.pivot_m,
            tilt_rad: theta,
            phase_rad: phi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use dem_core::math::{add, angle_between, norm};

    const EZ: V3 = [0.0, 0.0, 1.0];

    fn machine() -> Gyration {
        Gyration::new(&GyrationParams::default(), [0.0, 0.0, 0.0575]).unwrap()
    }

    /// Angular velocity of the naive "rotate while tilted" attitude `Rz(omega t) Ry(theta)`.
    fn naive_rotate_while_tilted(omega: f64) -> V3 {
        [0.0, 0.0, omega]
    }
    /// Angular velocity of the conjugated attitude `Rz(phi) Ry(theta) Rz(-phi)` (notes-sgc 1.3 a).
    fn conjugated(omega: f64, axis: V3) -> V3 {
        scale(sub(EZ, axis), omega)
    }

    #[test]
    fn internal_angle_holds_at_every_step() {
        let g = machine();
        let dt = g.period_s() * 1e-4;
        let n_steps = (3.0 * g.period_s() / dt) as usize;
        for k in 0..n_steps {
            let t = g.tilt_ramp_s() + k as f64 * dt;
            let s = g.state(t);
            assert!((angle_between(s.axis, EZ) - g.internal_angle_rad()).abs() < 1e-9, "step {k}");
            assert!((norm(s.axis) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn no_axial_angular_velocity_at_every_step() {
        let g = machine();
        let dt = g.period_s() * 1e-4;
        for k in 0..30_000 {
            let s = g.state(k as f64 * dt);
            let omega_axial = dot(s.angular_velocity_rad_s, s.axis);
            assert!(omega_axial.abs() < 1e-12, "step {k}: axial {omega_axial}");
        }
    }

    #[test]
    fn wall_velocity_is_what_the_kinematics_say() {
        let g = machine();
        let theta = g.internal_angle_rad();
        let omega = g.angular_frequency_rad_s();
        for k in 1..200 {
            let t = g.tilt_ramp_s() + k as f64 * 0.0137;
            let s = g.state(t);
            // The axis moves as the angular velocity says: a_dot = Omega x a.
            let a_dot = cross(s.angular_velocity_rad_s, s.axis);
            for i in 0..3 {
                assert_abs_diff_eq!(a_dot[i], s.axis_rate[i], epsilon = 1e-15);
            }
            // ... and as the finite difference of the analytic axis says (central, O(h^2)).
            let h = 1e-5;
            let (ap, am) = (g.state(t + h).axis, g.state(t - h).axis);
            for i in 0..3 {
                let fd = (ap[i] - am[i]) / (2.0 * h);
                assert_abs_diff_eq!(fd, s.axis_rate[i], epsilon = 1e-9);
            }
            // Minimal rotation: |Omega| = omega sin(theta).
            assert_abs_diff_eq!(norm(s.angular_velocity_rad_s), omega * theta.sin(), epsilon = 1e-15);
            // A point on the wall 75 mm from the axis at the pivot's height moves at most 4.8 mm/s.
            let radial = cross(s.axis, [0.0, 1.0, 0.0]);
            let x = add(s.pivot_m, scale(radial, 0.075 / norm(radial)));
            let v = s.wall_velocity(x);
            assert!(norm(v) <= omega * theta.sin() * 0.075 * (1.0 + 1e-12));
            assert!(dot(v, s.axis).abs() <= omega * theta.sin() * 0.075 + 1e-15);
        }
        // The expected 4.8 mm/s magnitude at r = 75 mm (notes-sgc 1.3).
        assert_abs_diff_eq!(omega * theta.sin() * 0.075, 4.77e-3, epsilon = 2e-5);
    }

    #[test]
    fn naive_rotate_while_tilted_spins_and_fails() {
        let g = machine();
        let s = g.state(g.tilt_ramp_s() + 0.3);
        let naive = naive_rotate_while_tilted(g.angular_frequency_rad_s());
        let axial = dot(naive, s.axis);
        // It fails the no-spin requirement by 12 orders of magnitude: it spins at ~pi rad/s ...
        assert!(axial.abs() > 1e-12);
        assert_abs_diff_eq!(axial, PI * g.internal_angle_rad().cos(), epsilon = 1e-12);
        // ... dragging the wall past the specimen at omega r = 0.24 m/s, 50 times the true wall speed.
        let wall_slip = axial * 0.075;
        assert!(wall_slip > 0.23 && wall_slip > 45.0 * norm(s.angular_velocity_rad_s) * 0.075);
    }

    #[test]
    fn conjugated_attitude_keeps_a_small_spin() {
        let g = machine();
        let theta = g.internal_angle_rad();
        let omega = g.angular_frequency_rad_s();
        let s = g.state(g.tilt_ramp_s() + 0.77);
        let conj = conjugated(omega, s.axis);
        // It moves the axis correctly (same a_dot) ...
        let a_dot = cross(conj, s.axis);
        for i in 0..3 {
            assert_abs_diff_eq!(a_dot[i], s.axis_rate[i], epsilon = 1e-15);
        }
        // ... but spins about the axis at omega (cos(theta) - 1), -6.4e-4 rad/s, failing 1e-12.
        let axial = dot(conj, s.axis);
        assert_abs_diff_eq!(axial, omega * (theta.cos() - 1.0), epsilon = 1e-15);
        assert!(axial.abs() > 6e-4);
        // The two forms differ by exactly that spin.
        let diff = sub(s.angular_velocity_rad_s, conj);
        for i in 0..3 {
            assert_abs_diff_eq!(diff[i], omega * (1.0 - theta.cos()) * s.axis[i], epsilon = 1e-15);
        }
    }

    #[test]
    fn tilt_ramp_is_smooth_and_reaches_the_angle() {
        let g = machine();
        let r = g.tilt_ramp_s();
        assert_eq!(g.state(0.0).tilt_rad, 0.0);
        assert_abs_diff_eq!(g.state(r * 0.5).tilt_rad, 0.5 * g.internal_angle_rad(), epsilon = 1e-15);
        assert_abs_diff_eq!(g.state(r).tilt_rad, g.internal_angle_rad(), epsilon = 1e-15);
        // During the ramp the axis tilts in the x-z plane; the angular velocity is still axial-free.
        let s = g.state(0.3 * r);
        assert!(dot(s.angular_velocity_rad_s, s.axis).abs() < 1e-15);
        assert_eq!(g.gyrations_at(r), 0.0);
        assert_abs_diff_eq!(g.gyrations_at(g.end_of_gyration_s(25)), 25.0, epsilon = 1e-12);
        assert_abs_diff_eq!(g.period_s(), 2.0, epsilon = 1e-15);
    }

    #[test]
    fn speedup_shortens_the_period() {
        let p = GyrationParams { speedup: 10.0, ..Default::default() };
        let g = Gyration::new(&p, [0.0; 3]).unwrap();
        assert_abs_diff_eq!(g.period_s(), 0.2, epsilon = 1e-15);
    }

    #[test]
    fn bad_parameters_are_refused() {
        for (angle, rate, s) in
            [(f64::NAN, 30.0, 1.0), (-1.0, 30.0, 1.0), (1.16, 0.0, 1.0), (1.16, 30.0, 0.0), (1.16, 30.0, f64::INFINITY)]
        {
            let p = GyrationParams {
                internal_angle_deg: angle,
                gyrations_per_minute: rate,
                speedup: s,
                ..Default::default()
            };
            assert!(Gyration::new(&p, [0.0; 3]).is_err());
        }
    }
}
