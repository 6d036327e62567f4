//! The spring, damping, friction and rolling parts of the shipped laws.

use super::lanes::{history_spring_lanes, lanes, splat, GeomLanes, NormalLanes, L, L3, LANES};
use super::{ContactGeom, CriticalDt, DampingPart, NormalPart, NormalResponse, RollingPart, TangentialPart};
use crate::material::{
    beta_from_restitution, effective_shear_modulus, effective_youngs_modulus, pair_mean, Material, PairOverride,
    PairProperty, PairTable,
};
use crate::math::{axpy, dot, norm, scale, V3};
use crate::particles::Spheres;

/// sqrt(5/6), the constant of LIGGGHTS's Hertz damping.
const SQRT_FIVE_OVER_SIX: f64 = 0.912_870_929_175_276_9;

// ---------------------------------------------------------------- normal parts

/// Linear normal spring k_n = 2 E R* (YADE `Ip2_FrictMat_FrictMat_FrictPhys` for equal moduli,
/// k_n = 2 E1 r1 E2 r2 / (E1 r1 + E2 r2); with unequal moduli E is their harmonic mean).
#[derive(Debug, Clone)]
pub struct LinearSpring {
    e_pair: PairTable<f64>,
}

impl LinearSpring {
    /// From materials.
    pub fn from_materials(m: &[Material]) -> Self {
        LinearSpring {
            e_pair: PairTable::build(m, |a, b| {
                2.0 * a.youngs_modulus_pa * b.youngs_modulus_pa / (a.youngs_modulus_pa + b.youngs_modulus_pa)
            }),
        }
    }

    /// k_n for a contact (N/m).
    #[inline(always)]
    pub fn kn(&self, g: &ContactGeom) -> f64 {
        2.0 * self.e_pair.get(g.pair) * g.r_eff_m
    }
}

impl NormalPart for LinearSpring {
    type State = ();
    #[inline(always)]
    fn respond(&self, g: &ContactGeom, _: &mut (), _: f64) -> NormalResponse {
        let kn = self.kn(g);
        NormalResponse { force_n: kn * g.overlap_m, kn, scale: 1.0 }
    }
    #[inline(always)]
    fn respond_lanes(&self, g: &GeomLanes, _: &mut [(); LANES], _: f64) -> NormalLanes {
        let kn = splat(2.0) * lanes(|l| self.e_pair.get(g.pair[l])) * g.r_eff_m;
        NormalLanes { force_n: kn * g.overlap_m, kn, scale: splat(1.0) }
    }
    fn energy(&self, g: &ContactGeom, _: &()) -> f64 {
        0.5 * self.kn(g) * g.overlap_m * g.overlap_m
    }
    /// Spring-mass estimate sqrt(m_i / k_max,i), k_max,i = 2 E r_i (the stiffest contact a sphere can have, a wall).
    /// It also covers the tangential-rotational mode of a Cundall-Strack spring with k_t <= k_n, which
    /// [`LinearCoulombFriction`] enforces (omega dt <= 1.87 at this step; see its `prepare`).
    fn critical_dt(&self, sp: &Spheres, _m: &[Material]) -> CriticalDt {
        let e_max = self.e_pair.values().iter().cloned().fold(0.0, f64::max);
        let dt =
            (0..sp.len()).map(|i| (sp.mass_kg[i] / (2.0 * e_max * sp.radius[i])).sqrt()).fold(f64::INFINITY, f64::min);
        CriticalDt { dt_s: dt, default_safety: 0.3, criterion: "spring-mass sqrt(m/k_n), k_n = 2 E r" }
    }
    fn n_materials(&self) -> usize {
        self.e_pair.n_materials()
    }
}

/// Hertz normal force F = k_n delta with k_n = 4/3 Y* sqrt(R* delta) (LIGGGHTS `model hertz`, `normal_model_hertz.h`).
#[derive(Debug, Clone)]
pub struct HertzNormal {
    y_eff: PairTable<f64>,
}

impl HertzNormal {
    /// From materials (Y* of [`effective_youngs_modulus`]).
    pub fn from_materials(m: &[Material]) -> Self {
        HertzNormal { y_eff: PairTable::build(m, effective_youngs_modulus) }
    }
}

impl NormalPart for HertzNormal {
    type State = ();
    #[inline(always)]
    fn respond(&self, g: &ContactGeom, _: &mut (), _: f64) -> NormalResponse {
        let s = (g.r_eff_m * g.overlap_m).sqrt();
        let kn = 4.0 / 3.0 * self.y_eff.get(g.pair) * s;
        NormalResponse { force_n: kn * g.overlap_m, kn, scale: s }
    }
    #[inline(always)]
    fn respond_lanes(&self, g: &GeomLanes, _: &mut [(); LANES], _: f64) -> NormalLanes {
        let y = lanes(|l| self.y_eff.get(g.pair[l]));
        let s = (g.r_eff_m * g.overlap_m).sqrt();
        let kn = splat(4.0 / 3.0) * y * s;
        NormalLanes { force_n: kn * g.overlap_m, kn, scale: s }
    }
    /// Elastic energy 8/15 Y* sqrt(R*) delta^(5/2).
    fn energy(&self, g: &ContactGeom, _: &()) -> f64 {
        8.0 / 15.0 * self.y_eff.get(g.pair) * g.r_eff_m.sqrt() * g.overlap_m.powf(2.5)
    }
    /// Rayleigh time step pi r sqrt(rho / G) / (0.1631 nu + 0.8766) of the smallest sphere (LIGGGHTS
    /// `fix check/timestep/gran`).
    fn critical_dt(&self, sp: &Spheres, m: &[Material]) -> CriticalDt {
        let dt = (0..sp.len())
            .map(|i| {
                let mat = &m[sp.material[i] as usize];
                std::f64::consts::PI * sp.radius[i] * (mat.density_kg_m3 / mat.shear_modulus_pa()).sqrt()
                    / (0.1631 * mat.poisson_ratio + 0.8766)
            })
            .fold(f64::INFINITY, f64::min);
        CriticalDt { dt_s: dt, default_safety: 0.35, criterion: "Rayleigh time step" }
    }
    fn n_materials(&self) -> usize {
        self.y_eff.n_materials()
    }
}

// ---------------------------------------------------------------- damping parts

/// No viscous damping (zero-sized).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoDamping;

impl DampingPart for NoDamping {
    #[inline(always)]
    fn gamma_n(&self, _: &ContactGeom, _: &NormalResponse) -> f64 {
        0.0
    }
    #[inline(always)]
    fn gamma_t(&self, _: &ContactGeom, _: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn gamma_n_lanes(&self, _: &GeomLanes, _: &NormalLanes) -> L {
        splat(0.0)
    }
    #[inline(always)]
    fn gamma_t_lanes(&self, _: &GeomLanes, _: &L) -> L {
        splat(0.0)
    }
    #[inline(always)]
    fn gamma_t_given_ratio_lanes(&self, _: &GeomLanes, _: &NormalLanes, _: &L, _: &L) -> L {
        splat(0.0)
    }
}

/// Linear dashpot gamma = -2 beta sqrt(k m*), beta = ln e / sqrt(ln^2 e + pi^2): the exact restitution e for a
/// linear spring-dashpot (the contact ends when the overlap returns to zero; the force may turn attractive).
#[derive(Debug, Clone)]
pub struct LinearRestitutionDamping {
    beta: PairTable<f64>,
}

impl LinearRestitutionDamping {
    /// From the materials' restitution (pair mean).
    pub fn from_materials(m: &[Material]) -> Self {
        LinearRestitutionDamping {
            beta: PairTable::build(m, |a, b| beta_from_restitution(pair_mean(a.restitution, b.restitution))),
        }
    }
}

impl DampingPart for LinearRestitutionDamping {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::Restitution);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.beta = PairTable::of_property(materials, pairs, PairProperty::Restitution, beta_from_restitution);
    }
    #[inline(always)]
    fn gamma_n(&self, g: &ContactGeom, n: &NormalResponse) -> f64 {
        -2.0 * self.beta.get(g.pair) * (n.kn * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t(&self, g: &ContactGeom, kt: f64) -> f64 {
        -2.0 * self.beta.get(g.pair) * (kt * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_n_lanes(&self, g: &GeomLanes, n: &NormalLanes) -> L {
        let b = lanes(|l| self.beta.get(g.pair[l]));
        splat(-2.0) * b * (n.kn * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t_lanes(&self, g: &GeomLanes, kt: &L) -> L {
        let b = lanes(|l| self.beta.get(g.pair[l]));
        splat(-2.0) * b * (*kt * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t_given_ratio_lanes(&self, g: &GeomLanes, _: &NormalLanes, kt: &L, _: &L) -> L {
        self.gamma_t_lanes(g, kt)
    }
}

/// LIGGGHTS Hertz damping: gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_n = 2 Y* sqrt(R* delta) = 3/2 k_n;
/// gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*), S_t = k_t. The restitution is e independent of impact speed.
#[derive(Debug, Clone)]
pub struct HertzRestitutionDamping {
    beta: PairTable<f64>,
}

impl HertzRestitutionDamping {
    /// From the materials' restitution (pair mean).
    pub fn from_materials(m: &[Material]) -> Self {
        HertzRestitutionDamping {
            beta: PairTable::build(m, |a, b| beta_from_restitution(pair_mean(a.restitution, b.restitution))),
        }
    }
}

impl DampingPart for HertzRestitutionDamping {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::Restitution);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.beta = PairTable::of_property(materials, pairs, PairProperty::Restitution, beta_from_restitution);
    }
    #[inline(always)]
    fn gamma_n(&self, g: &ContactGeom, n: &NormalResponse) -> f64 {
        -2.0 * SQRT_FIVE_OVER_SIX * self.beta.get(g.pair) * (1.5 * n.kn * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t(&self, g: &ContactGeom, kt: f64) -> f64 {
        -2.0 * SQRT_FIVE_OVER_SIX * self.beta.get(g.pair) * (kt * g.m_eff_kg).sqrt()
    }
    /// gamma_t = gamma_n sqrt(k_t / S_n): the same expression (sqrt(S_t m*) = sqrt(S_n m*) sqrt(S_t / S_n)),
    /// and after inlining the square root of gamma_n is shared with the normal damping.
    #[inline(always)]
    fn gamma_t_given_ratio(&self, g: &ContactGeom, n: &NormalResponse, _kt: f64, sqrt_kt_over_sn: f64) -> f64 {
        self.gamma_n(g, n) * sqrt_kt_over_sn
    }
    #[inline(always)]
    fn gamma_n_lanes(&self, g: &GeomLanes, n: &NormalLanes) -> L {
        let b = lanes(|l| self.beta.get(g.pair[l]));
        splat(-2.0 * SQRT_FIVE_OVER_SIX) * b * (splat(1.5) * n.kn * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t_lanes(&self, g: &GeomLanes, kt: &L) -> L {
        let b = lanes(|l| self.beta.get(g.pair[l]));
        splat(-2.0 * SQRT_FIVE_OVER_SIX) * b * (*kt * g.m_eff_kg).sqrt()
    }
    #[inline(always)]
    fn gamma_t_given_ratio_lanes(&self, g: &GeomLanes, n: &NormalLanes, _: &L, sqrt_kt_over_sn: &L) -> L {
        self.gamma_n_lanes(g, n) * *sqrt_kt_over_sn
    }
}

// ---------------------------------------------------------------- tangential parts

/// No friction (zero-sized; no tangential history).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFriction;

impl TangentialPart for NoFriction {
    type State = ();
    const ACTIVE: bool = false;
    #[inline(always)]
    fn force<D: DampingPart>(
        &self,
        _: &ContactGeom,
        _: &NormalResponse,
        _: f64,
        _: &D,
        _: &mut (),
        _: f64,
    ) -> (V3, f64, f64) {
        ([0.0; 3], 0.0, 0.0)
    }
    #[inline(always)]
    fn force_lanes<D: DampingPart>(
        &self,
        _: &GeomLanes,
        _: &NormalLanes,
        _: &L,
        _: &D,
        _: &mut [(); LANES],
        _: f64,
    ) -> (L3, L, L) {
        ([splat(0.0); 3], splat(0.0), splat(0.0))
    }
    fn energy(&self, _: &ContactGeom, _: &NormalResponse, _: &()) -> f64 {
        0.0
    }
}

/// The incremental tangential spring with Coulomb cap, exactly as LIGGGHTS `tangential_model_history.h`:
/// shear += vtr dt; the normal component of shear is projected out; F_t = -k_t shear - gamma_t vtr; if
/// k_t |shear| > mu |F_n| the force is scaled to mu |F_n| (no damping term while sliding) and shear = -F_t / k_t.
/// Returns (force, damping power, friction power).
#[inline(always)]
pub fn history_spring(
    g: &ContactGeom,
    kt: f64,
    gamma_t: f64,
    mu: f64,
    fn_total: f64,
    shear: &mut V3,
    dt_s: f64,
) -> (V3, f64, f64) {
    let mut s = axpy(*shear, dt_s, g.vtr);
    let rsht = dot(s, g.en);
    s = axpy(s, -rsht, g.en);
    let shrmag = norm(s);
    let mut ft = scale(s, -kt);
    let ft_shear = kt * shrmag;
    let ft_friction = mu * fn_total.abs();
    if ft_shear > ft_friction {
        if shrmag != 0.0 {
            let ratio = ft_friction / ft_shear;
            ft = scale(ft, ratio);
            s = scale(ft, -1.0 / kt);
        } else {
            ft = [0.0; 3];
        }
        *shear = s;
        (ft, 0.0, -dot(ft, g.vtr))
    } else {
        ft = axpy(ft, -gamma_t, g.vtr);
        *shear = s;
        (ft, gamma_t * dot(g.vtr, g.vtr), 0.0)
    }
}

/// Cundall-Strack friction: incremental linear tangential spring k_t = ratio k_n with Coulomb cap
/// (same update as [`history_spring`]).
#[derive(Debug, Clone)]
pub struct LinearCoulombFriction {
    mu: PairTable<f64>,
    kt_over_kn: f64,
}

impl LinearCoulombFriction {
    /// From materials (friction pair mean) and the stiffness ratio k_t / k_n.
    pub fn from_materials(m: &[Material], kt_over_kn: f64) -> Self {
        LinearCoulombFriction {
            mu: PairTable::build(m, |a, b| pair_mean(a.friction_coefficient, b.friction_coefficient)),
            kt_over_kn,
        }
    }
}

impl TangentialPart for LinearCoulombFriction {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::Friction);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.mu = PairTable::of_property(materials, pairs, PairProperty::Friction, |mu| mu);
    }
    type State = [f64; 3];
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force<D: DampingPart>(
        &self,
        g: &ContactGeom,
        n: &NormalResponse,
        fn_total: f64,
        d: &D,
        s: &mut [f64; 3],
        dt_s: f64,
    ) -> (V3, f64, f64) {
        let kt = self.kt_over_kn * n.kn;
        history_spring(g, kt, d.gamma_t(g, kt), self.mu.get(g.pair), fn_total, s, dt_s)
    }
    #[inline(always)]
    fn force_lanes<D: DampingPart>(
        &self,
        g: &GeomLanes,
        n: &NormalLanes,
        fn_total: &L,
        d: &D,
        s: &mut [[f64; 3]; LANES],
        dt_s: f64,
    ) -> (L3, L, L) {
        let kt = splat(self.kt_over_kn) * n.kn;
        let gamma_t = d.gamma_t_lanes(g, &kt);
        let mu = lanes(|l| self.mu.get(g.pair[l]));
        history_spring_lanes(g, kt, gamma_t, mu, *fn_total, s, dt_s)
    }
    fn energy(&self, _: &ContactGeom, n: &NormalResponse, s: &[f64; 3]) -> f64 {
        0.5 * self.kt_over_kn * n.kn * dot(*s, *s)
    }
    /// Refuses a k_t / k_n outside (0, 1]: the critical step ([`LinearSpring`]'s sqrt(m / (2 E r))) covers the
    /// sticking contact's tangential-rotational mode only up to k_t = k_n. That mode has omega^2 = 3.5 k_t / m at a
    /// wall (1/m + r^2/I = 3.5/m) and 7 k_t / m between two equal spheres (whose k_n is half a wall's), so with
    /// k_t <= k_n a step of sqrt(m / (2 E r)) gives omega dt <= sqrt(3.5) = 1.87, inside velocity Verlet's limit of 2.
    fn prepare(&mut self, _dt_s: f64) -> Result<(), crate::DemError> {
        crate::error::positive("kt_over_kn", self.kt_over_kn)?;
        crate::error::in_range(
            "kt_over_kn",
            self.kt_over_kn,
            0.0,
            1.0,
            "must be in (0, 1]: the critical step covers the tangential spring only up to k_t = k_n",
        )?;
        Ok(())
    }
}

/// Mindlin tangential spring k_t = 8 G* sqrt(R* delta) with history and Coulomb cap (LIGGGHTS
/// `model hertz tangential history`).
#[derive(Debug, Clone)]
pub struct MindlinFriction {
    g_eff: PairTable<f64>,
    mu: PairTable<f64>,
    /// sqrt(k_t / S_n) = sqrt(8 G* / (2 Y*)) with the Hertz normal part (S_n = 2 Y* sqrt(R* d)).
    sqrt_kt_over_sn: PairTable<f64>,
}

impl MindlinFriction {
    /// From materials (G* of [`effective_shear_modulus`], friction pair mean).
    pub fn from_materials(m: &[Material]) -> Self {
        MindlinFriction {
            g_eff: PairTable::build(m, effective_shear_modulus),
            mu: PairTable::build(m, |a, b| pair_mean(a.friction_coefficient, b.friction_coefficient)),
            sqrt_kt_over_sn: PairTable::build(m, |a, b| {
                (4.0 * effective_shear_modulus(a, b) / effective_youngs_modulus(a, b)).sqrt()
            }),
        }
    }
}

impl TangentialPart for MindlinFriction {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::Friction);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.mu = PairTable::of_property(materials, pairs, PairProperty::Friction, |mu| mu);
    }
    type State = [f64; 3];
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force<D: DampingPart>(
        &self,
        g: &ContactGeom,
        n: &NormalResponse,
        fn_total: f64,
        d: &D,
        s: &mut [f64; 3],
        dt_s: f64,
    ) -> (V3, f64, f64) {
        let kt = 8.0 * self.g_eff.get(g.pair) * n.scale;
        let ratio = self.sqrt_kt_over_sn.get(g.pair);
        // The ratio assumes the Hertz normal part (k_n = 4/3 Y* sqrt(R* d)), as in every shipped law. An overlap
        // so large that the stiffnesses overflow (a wall 1e307 m away) gives a non-finite force instead, which the
        // step reports as a non-finite state.
        debug_assert!({
            let q = (ratio * ratio * 1.5 * n.kn) / kt;
            n.kn == 0.0 || !q.is_finite() || (q - 1.0).abs() < 1e-9
        });
        history_spring(g, kt, d.gamma_t_given_ratio(g, n, kt, ratio), self.mu.get(g.pair), fn_total, s, dt_s)
    }
    #[inline(always)]
    fn force_lanes<D: DampingPart>(
        &self,
        g: &GeomLanes,
        n: &NormalLanes,
        fn_total: &L,
        d: &D,
        s: &mut [[f64; 3]; LANES],
        dt_s: f64,
    ) -> (L3, L, L) {
        let kt = splat(8.0) * lanes(|l| self.g_eff.get(g.pair[l])) * n.scale;
        let ratio = lanes(|l| self.sqrt_kt_over_sn.get(g.pair[l]));
        let gamma_t = d.gamma_t_given_ratio_lanes(g, n, &kt, &ratio);
        let mu = lanes(|l| self.mu.get(g.pair[l]));
        history_spring_lanes(g, kt, gamma_t, mu, *fn_total, s, dt_s)
    }
    fn energy(&self, g: &ContactGeom, n: &NormalResponse, s: &[f64; 3]) -> f64 {
        0.5 * 8.0 * self.g_eff.get(g.pair) * n.scale * dot(*s, *s)
    }
}

// ---------------------------------------------------------------- rolling parts

/// No rolling resistance (zero-sized).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRolling;

impl RollingPart for NoRolling {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn torque(&self, _: &ContactGeom, _: f64) -> (V3, f64) {
        ([0.0; 3], 0.0)
    }
}

/// Constant directional torque rolling resistance as LIGGGHTS-PUBLIC 3.8's `rolling_friction cdt`
/// (`rolling_model_cdt.h`): on i, M_r = -mu_r R* F_e (w_rel - (w_rel . n) n) / |w_rel|, with F_e = k_n delta the
/// elastic normal force (damping left out), w_rel = w_i - w_j (w_i at a wall) and R* the particle's radius at a
/// wall. The normal (twisting) part of the torque is removed after scaling by the whole |w_rel|, so a contact
/// that also twists gets less rolling torque, as in LIGGGHTS. Checked against LIGGGHTS step for step
/// (`tests/engine/liggghts_trajectories.rs`).
#[derive(Debug, Clone)]
pub struct ConstantTorqueRolling {
    mu_r: PairTable<f64>,
}

impl ConstantTorqueRolling {
    /// From the materials' `rolling_friction` (pair mean).
    pub fn from_materials(m: &[Material]) -> Self {
        ConstantTorqueRolling { mu_r: PairTable::build(m, |a, b| pair_mean(a.rolling_friction, b.rolling_friction)) }
    }
}

impl RollingPart for ConstantTorqueRolling {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::RollingFriction);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.mu_r = PairTable::of_property(materials, pairs, PairProperty::RollingFriction, |mu| mu);
    }
    const ACTIVE: bool = true;
    #[inline(always)]
    fn torque(&self, g: &ContactGeom, fn_elastic: f64) -> (V3, f64) {
        let wm = norm(g.w_rel);
        if wm < 1e-300 {
            return ([0.0; 3], 0.0);
        }
        // Only the rolling (tangential-plane) part of the torque acts.
        let w = axpy(g.w_rel, -dot(g.w_rel, g.en), g.en);
        let m = self.mu_r.get(g.pair) * g.r_eff_m * fn_elastic.abs();
        let t = scale(w, -m / wm);
        (t, -dot(t, g.w_rel))
    }
}
