//! Particle state as structure-of-arrays.

use crate::math::V3;

/// Index value meaning "this sphere belongs to no clump".
pub const FREE: u32 = u32::MAX;

/// All spheres of a scene, one array per field (structure-of-arrays). Clump members are ordinary spheres whose
/// `body` entry names their clump; their `inv_mass`/`inv_inertia` are 0 (the clump integrates them) and their
/// `mass_kg` is the clump's mass (what a contact sees).
#[derive(Debug, Clone, Default)]
pub struct Spheres {
    /// Centre positions (m).
    pub pos: Vec<V3>,
    /// Velocities (m/s).
    pub vel: Vec<V3>,
    /// Angular velocities (rad/s).
    pub omega: Vec<V3>,
    /// Total force of the last step (N).
    pub force: Vec<V3>,
    /// Total torque of the last step (N m).
    pub torque: Vec<V3>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Mass seen by contacts (kg): own mass, or the clump's mass for members.
    pub mass_kg: Vec<f64>,
    /// 1 / mass for free spheres, 0 for clump members (kg^-1).
    pub inv_mass: Vec<f64>,
    /// 1 / moment of inertia (2/5 m r^2) for free spheres, 0 for clump members.
    pub inv_inertia: Vec<f64>,
    /// Material index.
    pub material: Vec<u16>,
    /// Clump index or [`FREE`]; empty in a sphere-only scene (no clump bookkeeping).
    pub body: Vec<u32>,
}

impl Spheres {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no spheres.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub(crate) fn push(&mut self, pos: V3, vel: V3, radius: f64, mass: f64, material: u16) {
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push([0.0; 3]);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        self.radius.push(radius);
        self.mass_kg.push(mass);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / (0.4 * mass * radius * radius));
        self.material.push(material);
    }

    /// Smallest and largest radius (m).
    pub fn radius_range(&self) -> (f64, f64) {
        self.radius.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)))
    }

    /// Total solid volume of the spheres (m3), overlaps counted twice.
    pub fn volume_m3(&self) -> f64 {
        self.radius.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r).sum()
    }
}
