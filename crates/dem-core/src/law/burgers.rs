//! Burgers visco-elastic contacts: a Maxwell element (spring K_m, dashpot C_m) in series with a Kelvin element
//! (spring K_k parallel to dashpot C_k), in the normal and in the shear direction (dissertation Eqs 5.11 and
//! 5.12, Table 5.4; PFC's "Burger's model").
//!
//! **Update: exact exponential integration.** With the element force f, the Kelvin displacement u_k and the
//! total displacement u (overlap, or the accumulated tangential displacement), the element obeys
//! `d/dt [f, u_k] = A [f, u_k] + [K_m, 0] du/dt` with
//! `A = [[-(K_m/C_m + K_m/C_k), K_m K_k / C_k], [1/C_k, -K_k/C_k]]`.
//! Over one step the displacement is taken to vary linearly (du/dt = Delta u / dt, which is what the explicit
//! particle integrator provides), and the system is integrated exactly:
//! `y(t + dt) = e^{A dt} y(t) + A^{-1}(e^{A dt} - I) [K_m, 0] Delta u / dt`.
//! A has two distinct negative real eigenvalues for any positive parameters (its discriminant is
//! (a - c)^2 + 2b(a + c) + b^2 > 0 with a = K_m/C_m, b = K_m/C_k, c = K_k/C_k), so the propagator's eigenvalues
//! e^{lambda dt} lie in (0, 1): the internal update is stable for every dt, including eta_k/E_k = 1e-6 s at
//! dt = 1e-5 s, and it is L-stable (a Kelvin element much faster than dt relaxes fully within the step instead of
//! ringing, unlike the trapezoidal rule). The matrix exponential is evaluated by its spectral decomposition with
//! `exp_m1` for `(e^{lambda dt} - 1)/lambda`, so small `lambda dt` loses no digits.
//!
//! Because all four constants of Eqs 5.11/5.12 are proportional to R_ave, the propagator is computed once per
//! direction for the scene's dt on the per-unit-R_ave constants, and the state is stored as f / R_ave.
//!
//! The particle integration stays explicit: its instantaneous stiffness is K_m, so the critical time step is
//! sqrt(m / K_m) (stiffest Maxwell spring, largest R_ave, lightest sphere).
//!
//! Choices stated: the normal force carries no tension (the applied force is max(f, 0); PFC `M_t = 1`), the
//! element state is reset when a contact opens, and when the shear force exceeds mu F_n the shear state (f_s and
//! u_k,s) is scaled back so the force equals mu F_n (the slip goes to the slider). Viscous dissipation of the
//! dashpots is not tallied per contact; it appears in the energy ledger's residual "dissipated".

use super::{ContactGeom, CriticalDt, DampingPart, NormalPart, NormalResponse, TangentialPart};
use crate::error::{positive, DemError};
use crate::material::{pair_mean, Material, PairOverride, PairProperty, PairTable};
use crate::math::{axpy, dot, norm, scale, V3};
use crate::particles::Spheres;

/// The Burgers parameters of the mastic and the aggregate (Table 5.4 and Eqs 5.11-5.12).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct BurgersParams {
    /// Aggregate Young's modulus E_Agg (Pa); Table 5.4: 55 GPa.
    pub e_agg_pa: f64,
    /// Aggregate Poisson's ratio nu (-); Table 5.4: 0.3.
    pub nu_agg: f64,
    /// Mastic Poisson's ratio nu_m (-); Table 5.4: 0.5.
    pub nu_mastic: f64,
    /// Maxwell spring E_m (Pa); Table 5.4: 22.973 MPa.
    pub e_m_pa: f64,
    /// Maxwell dashpot eta_m (Pa s); Table 5.4: 1389.33 MPa s.
    pub eta_m_pa_s: f64,
    /// Kelvin spring E_k (Pa); Table 5.4: 21.84 MPa.
    pub e_k_pa: f64,
    /// Kelvin dashpot eta_k (Pa s); Table 5.4: 9.69 MPa s.
    pub eta_k_pa_s: f64,
}

impl BurgersParams {
    /// Checks every field: moduli in (0, 1e13] Pa, viscosities in [1e-3, 1e18] Pa s (water to a glass; beyond
    /// them the propagator's products over- or underflow: a dashpot of 1e300 Pa s is a rigid link, one of
    /// 5e-324 Pa s no dashpot), Poisson ratios in (-1, 0.5].
    pub fn validate(&self) -> Result<(), DemError> {
        for (f, v) in
            [("burgers.e_agg_pa", self.e_agg_pa), ("burgers.e_m_pa", self.e_m_pa), ("burgers.e_k_pa", self.e_k_pa)]
        {
            positive(f, v)?;
            if v > 1e13 {
                return Err(DemError::param(f, v, "must be at most 1e13 Pa"));
            }
        }
        for (f, v) in [("burgers.eta_m_pa_s", self.eta_m_pa_s), ("burgers.eta_k_pa_s", self.eta_k_pa_s)] {
            positive(f, v)?;
            if !(1e-3..=1e18).contains(&v) {
                return Err(DemError::param(f, v, "must lie in [1e-3, 1e18] Pa s"));
            }
        }
        for (f, v) in [("burgers.nu_agg", self.nu_agg), ("burgers.nu_mastic", self.nu_mastic)] {
            if !(v.is_finite() && v > -1.0 && v <= 0.5) {
                return Err(DemError::param(f, v, "must lie in (-1, 0.5]"));
            }
        }
        Ok(())
    }

    /// Normal-direction constants per metre of R_ave, Eq 5.11: (K_mn, C_mn, K_kn, C_kn) =
    /// (4 E_m E_Agg / (E_m + E_Agg), 4 eta_m, 4 E_k, 4 eta_k), in N/m and N s/m per m.
    pub fn normal_per_r(&self) -> [f64; 4] {
        [
            4.0 * self.e_m_pa * self.e_agg_pa / (self.e_m_pa + self.e_agg_pa),
            4.0 * self.eta_m_pa_s,
            4.0 * self.e_k_pa,
            4.0 * self.eta_k_pa_s,
        ]
    }

    /// Shear-direction constants per metre of R_ave, Eq 5.12 read with shear subscripts (ERRATA: the printed
    /// eta_mn, E_kn, eta_kn of Eq 5.12 are the shear values eta_ms, E_ks, eta_ks):
    /// K_ms = 4 E_m E_Agg / (E_m (1 + nu) + E_Agg (1 + nu_m)), C_ms = 2 eta_m / (1 + nu_m),
    /// K_ks = 2 E_k / (1 + nu_m), C_ks = 2 eta_k / (1 + nu_m).
    pub fn shear_per_r(&self) -> [f64; 4] {
        let p = 1.0 + self.nu_mastic;
        [
            4.0 * self.e_m_pa * self.e_agg_pa / (self.e_m_pa * (1.0 + self.nu_agg) + self.e_agg_pa * p),
            2.0 * self.eta_m_pa_s / p,
            2.0 * self.e_k_pa / p,
            2.0 * self.eta_k_pa_s / p,
        ]
    }

    /// The dissertation's Table 5.4 values (for examples and tests; the published table itself lives in
    /// `fixtures/`).
    pub fn table_5_4_example() -> Self {
        BurgersParams {
            e_agg_pa: 55e9,
            nu_agg: 0.3,
            nu_mastic: 0.5,
            e_m_pa: 22.973e6,
            eta_m_pa_s: 1389.33e6,
            e_k_pa: 21.84e6,
            eta_k_pa_s: 9.69e6,
        }
    }
}

/// The exact one-step propagator of a Burgers element with constant displacement rate over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BurgersPropagator {
    /// e^{A dt}.
    pub phi: [[f64; 2]; 2],
    /// A^{-1}(e^{A dt} - I) [K_m, 0] / dt: the response to a unit displacement increment.
    pub gain: [f64; 2],
    /// The two eigenvalues of A (1/s), most negative first.
    pub eigenvalues: [f64; 2],
}

impl BurgersPropagator {
    /// Builds the propagator for constants (K_m, C_m, K_k, C_k) and step `dt_s`.
    pub fn new(k: [f64; 4], dt_s: f64) -> Self {
        let [km, cm, kk, ck] = k;
        let a = [[-(km / cm + km / ck), km * kk / ck], [1.0 / ck, -kk / ck]];
        let tr = a[0][0] + a[1][1];
        let det = km * kk / (cm * ck);
        // tr^2 - 4 det written without the cancellation: with (p, q, s) = (K_m/C_m, K_m/C_k, K_k/C_k),
        // (p + q + s)^2 - 4 p s = (p - s)^2 + 2 q (p + s) + q^2 > 0, so the eigenvalues are real and distinct.
        let (p, q, sk) = (km / cm, km / ck, kk / ck);
        let disc = ((p - sk) * (p - sk) + 2.0 * q * (p + sk) + q * q).sqrt();
        let l1 = 0.5 * (tr - disc);
        let l2 = det / l1;
        let d = l1 - l2;
        // Spectral projectors P1 = (A - l2 I)/(l1 - l2), P2 = (A - l1 I)/(l2 - l1).
        let p1 = [[(a[0][0] - l2) / d, a[0][1] / d], [a[1][0] / d, (a[1][1] - l2) / d]];
        let p2 = [[-(a[0][0] - l1) / d, -a[0][1] / d], [-a[1][0] / d, -(a[1][1] - l1) / d]];
        let (e1, e2) = ((l1 * dt_s).exp(), (l2 * dt_s).exp());
        let (f1, f2) = ((l1 * dt_s).exp_m1() / l1, (l2 * dt_s).exp_m1() / l2);
        let mut phi = [[0.0; 2]; 2];
        let mut psi = [[0.0; 2]; 2];
        for r in 0..2 {
            for c in 0..2 {
                phi[r][c] = p1[r][c] * e1 + p2[r][c] * e2;
                psi[r][c] = p1[r][c] * f1 + p2[r][c] * f2;
            }
        }
        let gain = [psi[0][0] * km / dt_s, psi[1][0] * km / dt_s];
        BurgersPropagator { phi, gain, eigenvalues: [l1, l2] }
    }

    /// The propagator, or an error when a coefficient is not finite (constants at the edge of their range).
    pub fn finite(self) -> Result<Self, DemError> {
        let all = self.phi.iter().flatten().chain(&self.gain).chain(&self.eigenvalues).all(|v| v.is_finite());
        if all {
            Ok(self)
        } else {
            Err(DemError::param(
                "burgers",
                self.phi.iter().flatten().chain(&self.gain).copied().find(|v| !v.is_finite()).unwrap_or(0.0),
                "the constants give a non-finite step propagator: bring the viscosities and moduli closer",
            ))
        }
    }

    /// Advances (f, u_k) by one step with displacement increment `du`.
    #[inline(always)]
    pub fn step(&self, f: f64, uk: f64, du: f64) -> (f64, f64) {
        (
            self.phi[0][0] * f + self.phi[0][1] * uk + self.gain[0] * du,
            self.phi[1][0] * f + self.phi[1][1] * uk + self.gain[1] * du,
        )
    }
}

/// Analytic relaxation force of a Burgers element after a displacement step u0 at t = 0, from the constitutive
/// ODE f + a1 f' + a2 f'' = b1 u' + b2 u'' (Itasca; `notes-sgc.md` section 4.1) with
/// a1 = C_k/K_k + C_m (1/K_k + 1/K_m), a2 = C_k C_m / (K_k K_m), b1 = C_m, b2 = C_k C_m / K_k, inverted by
/// Laplace transform: F(s) = u0 (b1 + b2 s) / (1 + a1 s + a2 s^2).
pub fn relaxation_force(k: [f64; 4], u0: f64, t_s: f64) -> f64 {
    let [km, cm, kk, ck] = k;
    let a1 = ck / kk + cm * (1.0 / kk + 1.0 / km);
    let a2 = ck * cm / (kk * km);
    let b1 = cm;
    let b2 = ck * cm / kk;
    let disc = (a1 * a1 - 4.0 * a2).sqrt();
    let r1 = (-a1 - disc) / (2.0 * a2);
    let r2 = 1.0 / (a2 * r1);
    u0 * ((b1 + b2 * r1) * (r1 * t_s).exp() - (b1 + b2 * r2) * (r2 * t_s).exp()) / (a2 * (r1 - r2))
}

/// Analytic creep compliance J(t) = 1/K_m + t/C_m + (1 - exp(-K_k t / C_k)) / K_k (m/N).
pub fn creep_compliance(k: [f64; 4], t_s: f64) -> f64 {
    let [km, cm, kk, ck] = k;
    1.0 / km + t_s / cm - (-kk * t_s / ck).exp_m1() / kk
}

/// Burgers normal part: state (f / R_ave, u_k, previous overlap). Until the scene binds it to its dt
/// (`ContactLaw::prepare`) the propagator is that of dt = 1 us.
#[derive(Debug, Clone)]
pub struct BurgersNormal {
    k_per_r: [f64; 4],
    prop: BurgersPropagator,
    n_materials: usize,
}

impl BurgersNormal {
    /// From the parameters; bound to the time step by the scene builder.
    pub fn new(p: &BurgersParams, n_materials: usize) -> Result<Self, DemError> {
        p.validate()?;
        let k = p.normal_per_r();
        Ok(BurgersNormal { k_per_r: k, prop: BurgersPropagator::new(k, 1e-6), n_materials })
    }

    /// The per-unit-R_ave constants (K_m, C_m, K_k, C_k).
    pub fn constants_per_r(&self) -> [f64; 4] {
        self.k_per_r
    }
}

impl NormalPart for BurgersNormal {
    type State = [f64; 3];
    #[inline(always)]
    fn respond(&self, g: &ContactGeom, s: &mut [f64; 3], _: f64) -> NormalResponse {
        let p = &self.prop;
        let du = g.overlap_m - s[2];
        let (f, uk) = p.step(s[0], s[1], du);
        *s = [f, uk, g.overlap_m];
        NormalResponse { force_n: (f * g.r_ave_m).max(0.0), kn: self.k_per_r[0] * g.r_ave_m, scale: 1.0 }
    }
    /// Energy in the two springs: f^2 / (2 K_m) + K_k u_k^2 / 2.
    fn energy(&self, g: &ContactGeom, s: &[f64; 3]) -> f64 {
        let f = s[0] * g.r_ave_m;
        f * f / (2.0 * self.k_per_r[0] * g.r_ave_m) + 0.5 * self.k_per_r[2] * g.r_ave_m * s[1] * s[1]
    }
    fn critical_dt(&self, sp: &Spheres, _m: &[Material]) -> CriticalDt {
        let r_max = (0..sp.len()).map(|i| sp.r_ave_radius_of(i)).fold(0.0f64, f64::max);
        let dt = (0..sp.len())
            .map(|i| (sp.mass_kg[i] / (self.k_per_r[0] * 0.5 * (sp.r_ave_radius_of(i) + r_max))).sqrt())
            .fold(f64::INFINITY, f64::min);
        CriticalDt { dt_s: dt, default_safety: 0.3, criterion: "Burgers Maxwell spring sqrt(m/K_mn)" }
    }
    fn n_materials(&self) -> usize {
        self.n_materials
    }
    fn prepare(&mut self, dt_s: f64) -> Result<(), DemError> {
        positive("dt_s", dt_s)?;
        self.prop = BurgersPropagator::new(self.k_per_r, dt_s).finite()?;
        Ok(())
    }
}

/// Burgers shear part with a Coulomb slider: state (f_s / R_ave vector, u_k,s vector).
#[derive(Debug, Clone)]
pub struct BurgersShear {
    k_per_r: [f64; 4],
    prop: BurgersPropagator,
    mu: PairTable<f64>,
}

impl BurgersShear {
    /// From the parameters and the materials' friction.
    pub fn new(p: &BurgersParams, materials: &[Material]) -> Result<Self, DemError> {
        p.validate()?;
        Ok(BurgersShear {
            k_per_r: p.shear_per_r(),
            prop: BurgersPropagator::new(p.shear_per_r(), 1e-6),
            mu: PairTable::build(materials, |a, b| pair_mean(a.friction_coefficient, b.friction_coefficient)),
        })
    }
}

impl TangentialPart for BurgersShear {
    const PAIR_PROPERTY: Option<PairProperty> = Some(PairProperty::Friction);
    fn set_pairs(&mut self, materials: &[Material], pairs: &[PairOverride]) {
        self.mu = PairTable::of_property(materials, pairs, PairProperty::Friction, |mu| mu);
    }
    type State = [f64; 6];
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force<D: DampingPart>(
        &self,
        g: &ContactGeom,
        _: &NormalResponse,
        fn_total: f64,
        _: &D,
        s: &mut [f64; 6],
        dt_s: f64,
    ) -> (V3, f64, f64) {
        let p = &self.prop;
        // Keep the shear state in the current tangent plane (projection, as LIGGGHTS does for its history).
        let mut f = [s[0], s[1], s[2]];
        let mut uk = [s[3], s[4], s[5]];
        f = axpy(f, -dot(f, g.en), g.en);
        uk = axpy(uk, -dot(uk, g.en), g.en);
        for c in 0..3 {
            let (a, b) = p.step(f[c], uk[c], g.vtr[c] * dt_s);
            f[c] = a;
            uk[c] = b;
        }
        let mut ft = scale(f, -g.r_ave_m);
        let cap = self.mu.get(g.pair) * fn_total.abs();
        let mag = norm(ft);
        let mut friction_w = 0.0;
        if mag > cap {
            let ratio = if mag > 0.0 { cap / mag } else { 0.0 };
            ft = scale(ft, ratio);
            f = scale(f, ratio);
            uk = scale(uk, ratio);
            friction_w = -dot(ft, g.vtr);
        }
        *s = [f[0], f[1], f[2], uk[0], uk[1], uk[2]];
        (ft, 0.0, friction_w)
    }
    fn energy(&self, g: &ContactGeom, _: &NormalResponse, s: &[f64; 6]) -> f64 {
        let f2 = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) * g.r_ave_m * g.r_ave_m;
        let u2 = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
        f2 / (2.0 * self.k_per_r[0] * g.r_ave_m) + 0.5 * self.k_per_r[2] * g.r_ave_m * u2
    }
    fn prepare(&mut self, dt_s: f64) -> Result<(), DemError> {
        positive("dt_s", dt_s)?;
        self.prop = BurgersPropagator::new(self.k_per_r, dt_s).finite()?;
        Ok(())
    }
}
