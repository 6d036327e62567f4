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
    /// Radius each sphere brings to a contact's mean radius R_ave (Eqs 5.11-5.12): its clump's
    /// volume-equivalent radius for members under [`ClumpRAve::Clump`](crate::ClumpRAve::Clump), its own radius
    /// for free spheres; empty when every sphere brings its own radius (then R_ave = (r_i + r_j) / 2).
    pub r_ave_radius: Vec<f64>,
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

    /// Appends `count` spacers: entries that hold no particle (no mass, no velocity, no neighbours; the
    /// scene's spacer block, see `scene::SPACER_MIN_SPHERES`), with radius `radius` and position `pos` so that
    /// folds over radii and positions see nothing new.
    pub(crate) fn push_spacers(&mut self, count: usize, pos: V3, radius: f64) {
        for _ in 0..count {
            self.push(pos, [0.0; 3], radius, 1.0, 0);
            let k = self.len() - 1;
            self.mass_kg[k] = 0.0;
            self.inv_mass[k] = 0.0;
            self.inv_inertia[k] = 0.0;
            if !self.body.is_empty() {
                self.body.push(FREE);
            }
            if !self.r_ave_radius.is_empty() {
                self.r_ave_radius.push(radius);
            }
        }
    }

    /// Keeps the first `n` entries of every array.
    pub(crate) fn truncate(&mut self, n: usize) {
        self.pos.truncate(n);
        self.vel.truncate(n);
        self.omega.truncate(n);
        self.force.truncate(n);
        self.torque.truncate(n);
        self.radius.truncate(n);
        self.mass_kg.truncate(n);
        self.inv_mass.truncate(n);
        self.inv_inertia.truncate(n);
        self.material.truncate(n);
        self.body.truncate(n);
        self.r_ave_radius.truncate(n);
    }

    /// Re-orders the storage: the sphere at `order[k]` moves to `k`.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        fn perm<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            if v.len() == order.len() {
                *v = order.iter().map(|&o| v[o as usize]).collect();
            }
        }
        perm(&mut self.pos, order);
        perm(&mut self.vel, order);
        perm(&mut self.omega, order);
        perm(&mut self.force, order);
        perm(&mut self.torque, order);
        perm(&mut self.radius, order);
        perm(&mut self.mass_kg, order);
        perm(&mut self.inv_mass, order);
        perm(&mut self.inv_inertia, order);
        perm(&mut self.material, order);
        perm(&mut self.body, order);
        perm(&mut self.r_ave_radius, order);
    }

    /// A copy in another order: the sphere stored at `k` goes to `dest[k]` (a permutation).
    pub(crate) fn scattered(&self, dest: &[u32]) -> Spheres {
        fn scat<T: Copy>(v: &[T], dest: &[u32]) -> Vec<T> {
            let mut out = v.to_vec();
            if v.len() == dest.len() {
                for (k, &d) in dest.iter().enumerate() {
                    out[d as usize] = v[k];
                }
            }
            out
        }
        Spheres {
            pos: scat(&self.pos, dest),
            vel: scat(&self.vel, dest),
            omega: scat(&self.omega, dest),
            force: scat(&self.force, dest),
            torque: scat(&self.torque, dest),
            radius: scat(&self.radius, dest),
            mass_kg: scat(&self.mass_kg, dest),
            inv_mass: scat(&self.inv_mass, dest),
            inv_inertia: scat(&self.inv_inertia, dest),
            material: scat(&self.material, dest),
            body: scat(&self.body, dest),
            r_ave_radius: scat(&self.r_ave_radius, dest),
        }
    }

    /// The radius sphere `k` brings to R_ave (m): [`Self::r_ave_radius`] where set, else its radius.
    #[inline(always)]
    pub fn r_ave_radius_of(&self, k: usize) -> f64 {
        if self.r_ave_radius.is_empty() {
            self.radius[k]
        } else {
            self.r_ave_radius[k]
        }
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
