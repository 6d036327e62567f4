//! Materials and the per-material-pair effective properties used by the contact laws.

use crate::error::{in_range, positive, DemError};

/// A granular material. All fields are SI; nothing has a default, so that no physics hides in a default.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Solid density (kg/m3).
    pub density_kg_m3: f64,
    /// Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio (-), in (-1, 0.5].
    pub poisson_ratio: f64,
    /// Coulomb friction coefficient (-), >= 0.
    pub friction_coefficient: f64,
    /// Normal coefficient of restitution (-), in (0, 1].
    pub restitution: f64,
    /// Rolling-friction coefficient (-), >= 0 (used only by laws with a rolling part).
    #[serde(default)]
    pub rolling_friction: f64,
}

impl Material {
    /// The settle benchmark's glass-like material: d = 2 mm scene of `../shared/peers/README.md`
    /// (2600 kg/m3, E = 5e7 Pa, nu = 0.3, mu = tan 35 deg = 0.7, e = 0.5).
    pub fn settle_benchmark() -> Self {
        Material {
            density_kg_m3: 2600.0,
            youngs_modulus_pa: 5.0e7,
            poisson_ratio: 0.3,
            friction_coefficient: 0.7,
            restitution: 0.5,
            rolling_friction: 0.0,
        }
    }

    /// Checks every field; `index` names the material in the error.
    pub fn validate(&self, index: usize) -> Result<(), DemError> {
        let f = |n: &str| format!("materials[{index}].{n}");
        positive(&f("density_kg_m3"), self.density_kg_m3)?;
        positive(&f("youngs_modulus_pa"), self.youngs_modulus_pa)?;
        if !(self.poisson_ratio.is_finite() && self.poisson_ratio > -1.0 && self.poisson_ratio <= 0.5) {
            return Err(DemError::param(f("poisson_ratio"), self.poisson_ratio, "must lie in (-1, 0.5]"));
        }
        in_range(&f("friction_coefficient"), self.friction_coefficient, 0.0, 1e6, "must be finite and >= 0")?;
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(DemError::param(f("restitution"), self.restitution, "must lie in (0, 1]"));
        }
        in_range(&f("rolling_friction"), self.rolling_friction, 0.0, 1e6, "must be finite and >= 0")?;
        Ok(())
    }

    /// Shear modulus G = E / (2 (1 + nu)) (Pa).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Effective Young's modulus of a pair, Y* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (Hertz; LIGGGHTS `Yeff`).
pub fn effective_youngs_modulus(a: &Material, b: &Material) -> f64 {
    1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_pa
        + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_pa)
}

/// Effective shear modulus of a pair, G* = 1 / (2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2)
/// (Mindlin; LIGGGHTS `Geff`).
pub fn effective_shear_modulus(a: &Material, b: &Material) -> f64 {
    1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_pa
        + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_pa)
}

/// Damping ratio from a restitution coefficient, beta = ln e / sqrt(ln^2 e + pi^2) (negative for e < 1;
/// LIGGGHTS `betaeff`). For a linear spring-dashpot the restitution is then exactly e.
pub fn beta_from_restitution(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

/// Mixing rule for the pair value of friction, restitution and rolling friction: the arithmetic mean
/// (a single-material scene is unaffected).
pub fn pair_mean(a: f64, b: f64) -> f64 {
    0.5 * (a + b)
}

/// A symmetric table of per-material-pair values, indexed by `i * n + j`.
#[derive(Debug, Clone)]
pub struct PairTable<T> {
    n: usize,
    values: Vec<T>,
}

impl<T: Copy> PairTable<T> {
    /// Builds the table from `f(material_i, material_j)`.
    pub fn build(materials: &[Material], f: impl Fn(&Material, &Material) -> T) -> Self {
        let n = materials.len();
        let mut values = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                values.push(f(a, b));
            }
        }
        PairTable { n, values }
    }

    /// The value of pair index `k = i * n + j`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> T {
        self.values[k]
    }

    /// Number of materials.
    pub fn n_materials(&self) -> usize {
        self.n
    }

    /// All values.
    pub fn values(&self) -> &[T] {
        &self.values
    }
}
