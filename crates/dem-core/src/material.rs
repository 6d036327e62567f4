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

/// Values for one pair of materials that replace the mixing rule ([`pair_mean`]) for that pair, as LIGGGHTS's
/// `peratomtypepair` matrices give any value to any pair (a wall of its own material with less friction than
/// the grains, for instance). `None` keeps the mean. Applied to a law by
/// [`Composite::with_pairs`](crate::law::Composite::with_pairs), or by `[[pairs]]` in a scene file.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PairOverride {
    /// The two material indices, in either order (the pair is symmetric; both may be the same material).
    pub materials: [u16; 2],
    /// Normal restitution coefficient of the pair, in (0, 1].
    #[serde(default)]
    pub restitution: Option<f64>,
    /// Coulomb friction coefficient of the pair, >= 0.
    #[serde(default)]
    pub friction_coefficient: Option<f64>,
    /// Rolling friction coefficient of the pair, >= 0.
    #[serde(default)]
    pub rolling_friction: Option<f64>,
}

/// A property that [`PairOverride`] can set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairProperty {
    /// [`Material::restitution`].
    Restitution,
    /// [`Material::friction_coefficient`].
    Friction,
    /// [`Material::rolling_friction`].
    RollingFriction,
}

impl PairProperty {
    /// The field name, as in [`PairOverride`] and the scene file.
    pub fn field(self) -> &'static str {
        match self {
            PairProperty::Restitution => "restitution",
            PairProperty::Friction => "friction_coefficient",
            PairProperty::RollingFriction => "rolling_friction",
        }
    }

    fn of_material(self, m: &Material) -> f64 {
        match self {
            PairProperty::Restitution => m.restitution,
            PairProperty::Friction => m.friction_coefficient,
            PairProperty::RollingFriction => m.rolling_friction,
        }
    }

    fn of_override(self, p: &PairOverride) -> Option<f64> {
        match self {
            PairProperty::Restitution => p.restitution,
            PairProperty::Friction => p.friction_coefficient,
            PairProperty::RollingFriction => p.rolling_friction,
        }
    }
}

impl PairOverride {
    /// Checks the indices against `n_materials` and every value set; `index` names the entry in the error
    /// (`pairs[index].field`).
    pub fn validate(&self, index: usize, n_materials: usize) -> Result<(), DemError> {
        let f = |n: &str| format!("pairs[{index}].{n}");
        for (k, &m) in self.materials.iter().enumerate() {
            if m as usize >= n_materials {
                return Err(DemError::param(f(&format!("materials[{k}]")), m as f64, "names no material of the scene"));
            }
        }
        if let Some(e) = self.restitution {
            if !(e.is_finite() && e > 0.0 && e <= 1.0) {
                return Err(DemError::param(f("restitution"), e, "must lie in (0, 1]"));
            }
        }
        if let Some(mu) = self.friction_coefficient {
            in_range(&f("friction_coefficient"), mu, 0.0, 1e6, "must be finite and >= 0")?;
        }
        if let Some(mu) = self.rolling_friction {
            in_range(&f("rolling_friction"), mu, 0.0, 1e6, "must be finite and >= 0")?;
        }
        Ok(())
    }

    /// Whether this entry is for the pair (i, j), in either order.
    fn is_pair(&self, i: usize, j: usize) -> bool {
        let [a, b] = self.materials.map(usize::from);
        (a, b) == (i, j) || (a, b) == (j, i)
    }
}

/// Checks a list of pair values against `n_materials`: each entry ([`PairOverride::validate`]), and that no
/// property is set twice for the same pair.
pub fn validate_pairs(pairs: &[PairOverride], n_materials: usize) -> Result<(), DemError> {
    for (k, p) in pairs.iter().enumerate() {
        p.validate(k, n_materials)?;
        let [i, j] = p.materials.map(usize::from);
        for prop in [PairProperty::Restitution, PairProperty::Friction, PairProperty::RollingFriction] {
            if prop.of_override(p).is_some()
                && pairs[..k].iter().any(|q| q.is_pair(i, j) && prop.of_override(q).is_some())
            {
                return Err(DemError::param(
                    format!("pairs[{k}].{}", prop.field()),
                    prop.of_override(p).unwrap_or(f64::NAN),
                    "sets a value an earlier entry already set for the same pair",
                ));
            }
        }
    }
    Ok(())
}

/// The pair value of `prop` for materials i and j: the value a [`PairOverride`] of `pairs` sets for that pair,
/// otherwise the mean of the two materials' values ([`pair_mean`]).
pub fn pair_value(materials: &[Material], pairs: &[PairOverride], prop: PairProperty, i: usize, j: usize) -> f64 {
    pairs
        .iter()
        .rev()
        .filter(|p| p.is_pair(i, j))
        .find_map(|p| prop.of_override(p))
        .unwrap_or_else(|| pair_mean(prop.of_material(&materials[i]), prop.of_material(&materials[j])))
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

    /// Builds the table from `f(i, j)` over material indices.
    pub fn build_indexed(n: usize, f: impl Fn(usize, usize) -> T) -> Self {
        let values = (0..n * n).map(|k| f(k / n, k % n)).collect();
        PairTable { n, values }
    }

    /// The table of `f(pair_value(prop))` for every pair ([`pair_value`]: overrides, else the mean).
    pub fn of_property(
        materials: &[Material],
        pairs: &[PairOverride],
        prop: PairProperty,
        f: impl Fn(f64) -> T,
    ) -> Self {
        Self::build_indexed(materials.len(), |i, j| f(pair_value(materials, pairs, prop, i, j)))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_value_replaces_the_mean_for_its_pair_only_in_either_order() {
        let a = Material::settle_benchmark();
        let b = Material { restitution: 0.9, friction_coefficient: 0.1, ..a };
        let m = [a, b];
        let pairs = [PairOverride { materials: [1, 0], restitution: Some(0.3), ..Default::default() }];
        validate_pairs(&pairs, 2).unwrap();
        for (i, j) in [(0, 1), (1, 0)] {
            assert_eq!(pair_value(&m, &pairs, PairProperty::Restitution, i, j), 0.3);
            // Friction of the pair is not set: the mean.
            assert_eq!(pair_value(&m, &pairs, PairProperty::Friction, i, j), pair_mean(0.7, 0.1));
        }
        assert_eq!(pair_value(&m, &pairs, PairProperty::Restitution, 0, 0), 0.5);
        assert_eq!(pair_value(&m, &pairs, PairProperty::Restitution, 1, 1), 0.9);
        let t = PairTable::of_property(&m, &pairs, PairProperty::Restitution, |e| e);
        assert_eq!(t.values(), &[0.5, 0.3, 0.3, 0.9]);
    }

    #[test]
    fn pair_values_are_checked_by_field() {
        let e = |p: PairOverride, n| validate_pairs(&[p], n).unwrap_err().to_string();
        assert!(e(PairOverride { materials: [0, 2], ..Default::default() }, 2).contains("pairs[0].materials[1] = 2"));
        let bad_e = PairOverride { restitution: Some(1.5), ..Default::default() };
        assert!(e(bad_e, 1).contains("pairs[0].restitution = 1.5"));
        let bad_mu = PairOverride { friction_coefficient: Some(f64::INFINITY), ..Default::default() };
        assert!(e(bad_mu, 1).contains("pairs[0].friction_coefficient"));
        let bad_r = PairOverride { rolling_friction: Some(-1.0), ..Default::default() };
        assert!(e(bad_r, 1).contains("pairs[0].rolling_friction = -1"));
        let twice = [
            PairOverride { materials: [0, 1], restitution: Some(0.4), ..Default::default() },
            PairOverride { materials: [1, 0], restitution: Some(0.5), ..Default::default() },
        ];
        assert!(validate_pairs(&twice, 2).unwrap_err().to_string().contains("pairs[1].restitution = 0.5"));
        // A law gets the materials it was built from, or an error.
        let law = crate::law::HertzMindlin::from_materials(&[Material::settle_benchmark()]);
        let two = [Material::settle_benchmark(); 2];
        assert!(law.with_pairs(&two, &[]).unwrap_err().to_string().contains("materials"));
        // Different properties of one pair in two entries are fine.
        let split =
            [twice[0], PairOverride { materials: [1, 0], friction_coefficient: Some(0.2), ..Default::default() }];
        validate_pairs(&split, 2).unwrap();
    }
}
