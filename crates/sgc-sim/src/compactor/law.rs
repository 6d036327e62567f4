//! The contact laws the compactor runs, and the materials of a spec.

use super::*;

/// A contact law the compactor can run: how the spec builds it and how the ram servo estimates the stiffness of
/// one sphere-plate contact (its gain is `alpha / (K_c dt)`, [`crate::servo`]).
pub trait CompactorLaw: ContactLaw + Sized {
    /// The spec's name of the law.
    const MODEL: ContactModel;
    /// The law for `spec` (Burgers: the dashpots scaled with the speed-up, see [`MaterialSpec::burgers_params_at`]).
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError>;
    /// Tangent normal stiffness of a plate contact of a sphere of radius `r_m` carrying `f_n`, N/m.
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, f_n: f64) -> f64;
}

impl CompactorLaw for LinearCoulomb {
    const MODEL: ContactModel = ContactModel::LinearCoulomb;
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        Ok(LinearCoulomb::from_materials(mats, spec.material.poisson_ratio))
    }
    /// `k_n = 2 E r` (R* = r against a wall).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, _f_n: f64) -> f64 {
        2.0 * m.youngs_modulus_pa * r_m
    }
}

impl CompactorLaw for HertzMindlin {
    const MODEL: ContactModel = ContactModel::HertzMindlin;
    fn from_spec(_spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        Ok(HertzMindlin::from_materials(mats))
    }
    /// `2 Y* sqrt(r delta)` with `delta = (3 f / (4 Y* sqrt r))^(2/3)` (Hertz, wall of the same material).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, f_n: f64) -> f64 {
        let ystar = m.youngs_modulus_pa / (1.0 - m.poisson_ratio * m.poisson_ratio) / 2.0;
        let delta = (3.0 * f_n.max(1e-9) / (4.0 * ystar * r_m.sqrt())).powf(2.0 / 3.0);
        2.0 * ystar * (r_m * delta).sqrt()
    }
}

impl CompactorLaw for BurgersLaw {
    const MODEL: ContactModel = ContactModel::Burgers;
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        let p = spec.material.burgers_params_at(spec.gyration.kinematics.speedup);
        BurgersLaw::new(&p, mats).map_err(|e| SgcError::Data { what: "material.burgers", detail: e.to_string() })
    }
    /// The instantaneous tangent of a Burgers contact is at most the Maxwell spring `K_mn = k_mn R_ave`
    /// (notes-sgc 4.1, 5; R_ave = r for a wall contact).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, _f_n: f64) -> f64 {
        m.burgers_params().normal_per_r()[0] * r_m
    }
}
