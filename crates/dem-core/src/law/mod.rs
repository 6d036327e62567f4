//! Contact laws composed of parts (MercuryDPM's `Species<Normal, Friction, ...>` idea; YADE's `Law2_*` names).
//!
//! A law is [`Composite<N, D, T, R>`]: a normal part ([`NormalPart`]), a damping part ([`DampingPart`]), a
//! tangential part ([`TangentialPart`]) and a rolling part ([`RollingPart`]). Absent parts are zero-sized
//! ([`NoDamping`], [`NoFriction`], [`NoRolling`]) and vanish at compile time; the per-contact history is the
//! associated type [`ContactLaw::History`], which is `((), ())` (zero bytes) for a frictionless elastic law.
//! The interaction loop is monomorphised over the law, so there is no dispatch in the inner loop.
//!
//! The shipped combinations (the only ones the CLI instantiates) are the type aliases below:
//! [`LinearCoulomb`], [`FrictionlessLinear`], [`HertzMindlin`], [`FrictionlessHertz`], [`BurgersLaw`].

pub mod burgers;
pub mod lanes;
pub mod parts;

pub use burgers::{BurgersNormal, BurgersParams, BurgersPropagator, BurgersShear};
pub use parts::{
    ConstantTorqueRolling, HertzNormal, HertzRestitutionDamping, LinearCoulombFriction, LinearRestitutionDamping,
    LinearSpring, MindlinFriction, NoDamping, NoFriction, NoRolling,
};

use crate::material::{validate_pairs, Material, PairOverride, PairProperty};
use crate::math::V3;
use crate::particles::Spheres;
use crate::DemError;
use lanes::{lanes, GeomLanes, NormalLanes, OutLanes, L, L3, LANES};

/// Per-contact state that can be stored, carried over neighbour-list rebuilds and checkpointed bit for bit.
pub trait HistoryData: Copy + Default + Send + Sync + PartialEq + std::fmt::Debug + 'static {
    /// Number of `f64` values it holds.
    const LEN: usize;
    /// Appends the values to `out`.
    fn write(&self, out: &mut Vec<f64>);
    /// Reads the values back from `src[..LEN]`.
    fn read(src: &[f64]) -> Self;
}

impl HistoryData for () {
    const LEN: usize = 0;
    fn write(&self, _: &mut Vec<f64>) {}
    fn read(_: &[f64]) -> Self {}
}

impl<const K: usize> HistoryData for [f64; K]
where
    [f64; K]: Default,
{
    const LEN: usize = K;
    fn write(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self);
    }
    fn read(src: &[f64]) -> Self {
        let mut a = [0.0; K];
        a.copy_from_slice(&src[..K]);
        a
    }
}

impl<A: HistoryData, B: HistoryData> HistoryData for (A, B) {
    const LEN: usize = A::LEN + B::LEN;
    fn write(&self, out: &mut Vec<f64>) {
        self.0.write(out);
        self.1.write(out);
    }
    fn read(src: &[f64]) -> Self {
        (A::read(src), B::read(&src[A::LEN..]))
    }
}

/// Geometry and kinematics of one contact (sphere-sphere or sphere-wall), built by the `ig2` functions.
#[derive(Debug, Clone, Copy)]
pub struct ContactGeom {
    /// Unit normal pointing from the partner (sphere j or the wall) into sphere i.
    pub en: V3,
    /// Overlap delta_n > 0 (m).
    pub overlap_m: f64,
    /// Effective radius R* = r_i r_j / (r_i + r_j), or at a wall r_i (r_i / 2 with
    /// [`WallRadius::EqualSphere`](crate::WallRadius::EqualSphere)) (m).
    pub r_eff_m: f64,
    /// Mean radius (r_i + r_j)/2, or r_i for a wall (m): the R_ave of Eqs 5.11-5.12 (clump members bring their
    /// clump's equivalent radius under [`ClumpRAve::Clump`](crate::ClumpRAve::Clump)).
    pub r_ave_m: f64,
    /// Effective mass m* = m_i m_j / (m_i + m_j), or m_i for a wall (kg).
    pub m_eff_kg: f64,
    /// Normal relative velocity (v_i - v_j) . en (m/s); negative while approaching.
    pub vn: f64,
    /// Tangential relative velocity at the contact point, including rotation (m/s).
    pub vtr: V3,
    /// Relative angular velocity omega_i - omega_j (rad/s), for rolling resistance.
    pub w_rel: V3,
    /// Material-pair index `m_i * n_materials + m_j`.
    pub pair: usize,
}

/// What a law returns for one contact.
#[derive(Debug, Clone, Copy, Default)]
pub struct LawOutput {
    /// Normal force on i along `en` (N); may be negative (attractive) where the law allows it.
    pub normal_n: f64,
    /// Tangential force on i (N).
    pub tangential_n: V3,
    /// Extra torque on i (rolling resistance; j gets the opposite) (N m).
    pub rolling_nm: V3,
    /// Power dissipated by viscous damping in this contact (W).
    pub damping_w: f64,
    /// Power dissipated by Coulomb sliding in this contact (W).
    pub friction_w: f64,
    /// Normal tangent stiffness the normal part used (N/m), [`NormalResponse::kn`].
    pub stiffness_n_m: f64,
}

/// A critical time-step estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalDt {
    /// The estimate (s).
    pub dt_s: f64,
    /// Default admissible fraction of it.
    pub default_safety: f64,
    /// Which formula.
    pub criterion: &'static str,
}

/// A contact law: what the interaction loop is monomorphised over.
pub trait ContactLaw: Send + Sync + 'static {
    /// Per-contact history (zero-sized where the law needs none).
    type History: HistoryData;
    /// Whether the law produces tangential forces (and so torques).
    const TANGENTIAL: bool;
    /// Whether the law produces rolling torques.
    const ROLLING: bool;
    /// Short name used in checkpoints and reports.
    const NAME: &'static str;
    /// The force of one contact; updates the history.
    fn interact(&self, g: &ContactGeom, h: &mut Self::History, dt_s: f64) -> LawOutput;
    /// [`Self::interact`] on [`LANES`] contacts (bitwise the same per lane; see [`mod@lanes`]).
    #[inline(always)]
    fn interact_lanes(&self, g: &GeomLanes, h: &mut [Self::History; LANES], dt_s: f64) -> OutLanes {
        let mut out = OutLanes::default();
        for (l, hl) in h.iter_mut().enumerate() {
            out.set(l, &self.interact(&g.lane(l), hl, dt_s));
        }
        out
    }
    /// Elastic energy stored in the contact (J).
    fn elastic_energy(&self, g: &ContactGeom, h: &Self::History) -> f64;
    /// Critical time step for these particles.
    fn critical_dt(&self, spheres: &Spheres, materials: &[Material]) -> CriticalDt;
    /// Number of materials the law's tables were built for.
    fn n_materials(&self) -> usize;
    /// Binds the law to the scene's time step (the Burgers propagator is exact for one fixed `dt_s`).
    fn prepare(&mut self, dt_s: f64) -> Result<(), crate::DemError>;
}

/// Normal part: elastic (or visco-elastic) normal force.
pub trait NormalPart: Send + Sync + 'static {
    /// Normal state per contact.
    type State: HistoryData;
    /// Elastic normal force and stiffness.
    fn respond(&self, g: &ContactGeom, s: &mut Self::State, dt_s: f64) -> NormalResponse;
    /// [`Self::respond`] on [`LANES`] contacts (default: lane by lane).
    #[inline(always)]
    fn respond_lanes(&self, g: &GeomLanes, s: &mut [Self::State; LANES], dt_s: f64) -> NormalLanes {
        NormalLanes::from_fn(|l| self.respond(&g.lane(l), &mut s[l], dt_s))
    }
    /// Stored elastic energy (J).
    fn energy(&self, g: &ContactGeom, s: &Self::State) -> f64;
    /// Critical time step.
    fn critical_dt(&self, spheres: &Spheres, materials: &[Material]) -> CriticalDt;
    /// Number of materials.
    fn n_materials(&self) -> usize;
    /// Binds the part to the time step.
    fn prepare(&mut self, _dt_s: f64) -> Result<(), crate::DemError> {
        Ok(())
    }
}

/// Result of a normal part.
#[derive(Debug, Clone, Copy)]
pub struct NormalResponse {
    /// Elastic normal force (N), >= 0 for the shipped parts.
    pub force_n: f64,
    /// Tangent normal stiffness (N/m), used by damping.
    pub kn: f64,
    /// Hertz scale sqrt(R* delta) (m), or 1 for a linear spring; tangential stiffnesses scale with it.
    pub scale: f64,
}

/// Damping part: viscous coefficients.
pub trait DampingPart: Send + Sync + 'static {
    /// The pair property this part reads per pair of materials, if any ([`Composite::with_pairs`]).
    const PAIR_PROPERTY: Option<PairProperty> = None;
    /// Rebuilds the part's per-pair values of [`Self::PAIR_PROPERTY`] from `materials` and `pairs`
    /// ([`crate::material::pair_value`]); `materials` are those the part was built from.
    fn set_pairs(&mut self, _materials: &[Material], _pairs: &[PairOverride]) {}
    /// Normal damping coefficient gamma_n >= 0 (N s/m); the damping force is -gamma_n vn.
    fn gamma_n(&self, g: &ContactGeom, n: &NormalResponse) -> f64;
    /// Tangential damping coefficient for tangential stiffness `kt` (N s/m).
    fn gamma_t(&self, g: &ContactGeom, kt: f64) -> f64;
    /// [`Self::gamma_n`] on lanes (default: lane by lane).
    #[inline(always)]
    fn gamma_n_lanes(&self, g: &GeomLanes, n: &NormalLanes) -> L {
        lanes(|l| self.gamma_n(&g.lane(l), &n.lane(l)))
    }
    /// [`Self::gamma_t`] on lanes (default: lane by lane).
    #[inline(always)]
    fn gamma_t_lanes(&self, g: &GeomLanes, kt: &L) -> L {
        lanes(|l| self.gamma_t(&g.lane(l), lanes::get(*kt, l)))
    }
    /// [`Self::gamma_t_given_ratio`] on lanes (default: lane by lane).
    #[inline(always)]
    fn gamma_t_given_ratio_lanes(&self, g: &GeomLanes, n: &NormalLanes, kt: &L, sqrt_kt_over_sn: &L) -> L {
        lanes(|l| self.gamma_t_given_ratio(&g.lane(l), &n.lane(l), lanes::get(*kt, l), lanes::get(*sqrt_kt_over_sn, l)))
    }
    /// The same coefficient when the caller also knows `sqrt_kt_over_sn` = sqrt(k_t / S_n), S_n = 2 Y* sqrt(R* d)
    /// the stiffness of Hertz damping (Mindlin: sqrt(4 G* / Y*), a per-pair constant). A part whose damping
    /// scales as sqrt(stiffness) then gets gamma_t = gamma_n sqrt(k_t / S_n) without a second square root.
    #[inline(always)]
    fn gamma_t_given_ratio(&self, g: &ContactGeom, _n: &NormalResponse, kt: f64, _sqrt_kt_over_sn: f64) -> f64 {
        self.gamma_t(g, kt)
    }
}

/// Tangential part: friction.
pub trait TangentialPart: Send + Sync + 'static {
    /// The pair property this part reads per pair of materials, if any ([`Composite::with_pairs`]).
    const PAIR_PROPERTY: Option<PairProperty> = None;
    /// Rebuilds the part's per-pair values of [`Self::PAIR_PROPERTY`] from `materials` and `pairs`
    /// ([`crate::material::pair_value`]); `materials` are those the part was built from.
    fn set_pairs(&mut self, _materials: &[Material], _pairs: &[PairOverride]) {}
    /// Tangential state per contact.
    type State: HistoryData;
    /// Whether this part is present.
    const ACTIVE: bool;
    /// Tangential force on i; `fn_total` is the total normal force (elastic + damping).
    /// Returns (force, damping power, friction power).
    fn force<D: DampingPart>(
        &self,
        g: &ContactGeom,
        n: &NormalResponse,
        fn_total: f64,
        damping: &D,
        s: &mut Self::State,
        dt_s: f64,
    ) -> (V3, f64, f64);
    /// [`Self::force`] on lanes: (force by component, damping power, friction power); default lane by lane.
    #[inline(always)]
    fn force_lanes<D: DampingPart>(
        &self,
        g: &GeomLanes,
        n: &NormalLanes,
        fn_total: &L,
        damping: &D,
        s: &mut [Self::State; LANES],
        dt_s: f64,
    ) -> (L3, L, L) {
        let mut f: L3 = [L::ZERO; 3];
        let (mut dw, mut fw) = (L::ZERO, L::ZERO);
        for (l, sl) in s.iter_mut().enumerate() {
            let (fl, d, w) = self.force(&g.lane(l), &n.lane(l), lanes::get(*fn_total, l), damping, sl, dt_s);
            for c in 0..3 {
                f[c].as_array_mut()[l] = fl[c];
            }
            dw.as_array_mut()[l] = d;
            fw.as_array_mut()[l] = w;
        }
        (f, dw, fw)
    }
    /// Stored elastic energy (J).
    fn energy(&self, g: &ContactGeom, n: &NormalResponse, s: &Self::State) -> f64;
    /// Binds the part to the time step.
    fn prepare(&mut self, _dt_s: f64) -> Result<(), crate::DemError> {
        Ok(())
    }
}

/// Rolling part: rolling-resistance torque.
pub trait RollingPart: Send + Sync + 'static {
    /// The pair property this part reads per pair of materials, if any ([`Composite::with_pairs`]).
    const PAIR_PROPERTY: Option<PairProperty> = None;
    /// Rebuilds the part's per-pair values of [`Self::PAIR_PROPERTY`] from `materials` and `pairs`
    /// ([`crate::material::pair_value`]); `materials` are those the part was built from.
    fn set_pairs(&mut self, _materials: &[Material], _pairs: &[PairOverride]) {}
    /// Whether this part is present.
    const ACTIVE: bool;
    /// Torque on i (N m) and dissipated power (W); `fn_elastic` is the normal part's elastic force (without
    /// damping), as LIGGGHTS's rolling models take it.
    fn torque(&self, g: &ContactGeom, fn_elastic: f64) -> (V3, f64);
    /// [`Self::torque`] on lanes (default: lane by lane).
    #[inline(always)]
    fn torque_lanes(&self, g: &GeomLanes, fn_elastic: &L) -> (L3, L) {
        let mut m: L3 = [L::ZERO; 3];
        let mut w = L::ZERO;
        for l in 0..LANES {
            let (ml, wl) = self.torque(&g.lane(l), lanes::get(*fn_elastic, l));
            for c in 0..3 {
                m[c].as_array_mut()[l] = ml[c];
            }
            w.as_array_mut()[l] = wl;
        }
        (m, w)
    }
}

/// A contact law built from a normal, damping, tangential and rolling part.
#[derive(Debug, Clone)]
pub struct Composite<N, D, T, R> {
    /// Normal part.
    pub normal: N,
    /// Damping part.
    pub damping: D,
    /// Tangential part.
    pub tangential: T,
    /// Rolling part.
    pub rolling: R,
}

impl<N: NormalPart, D: DampingPart, T: TangentialPart, R: RollingPart> Composite<N, D, T, R> {
    /// The law with the pair values of `pairs` in place of the mixing rule for those pairs (LIGGGHTS's
    /// `peratomtypepair` matrices): restitution for the damping part, friction for the tangential part, rolling
    /// friction for the rolling part. `materials` must be the materials the law was built from. Refused with an
    /// error naming the entry and field: an index that names no material, a value out of range, a value set twice
    /// for one pair, or a property this law does not use (friction for a frictionless law, restitution for
    /// Burgers, whose damping is its dashpots).
    pub fn with_pairs(mut self, materials: &[Material], pairs: &[PairOverride]) -> Result<Self, DemError> {
        if materials.len() != self.normal.n_materials() {
            return Err(DemError::param(
                "with_pairs: materials (their count)",
                materials.len() as f64,
                "must be the materials the law was built from (another count)",
            ));
        }
        validate_pairs(pairs, materials.len())?;
        let used = [D::PAIR_PROPERTY, T::PAIR_PROPERTY, R::PAIR_PROPERTY];
        for (k, p) in pairs.iter().enumerate() {
            let set = [
                (PairProperty::Restitution, p.restitution),
                (PairProperty::Friction, p.friction_coefficient),
                (PairProperty::RollingFriction, p.rolling_friction),
            ];
            for (prop, v) in set {
                if let Some(v) = v {
                    if !used.contains(&Some(prop)) {
                        return Err(DemError::param(
                            format!("pairs[{k}].{}", prop.field()),
                            v,
                            "is not used by this contact law",
                        ));
                    }
                }
            }
        }
        self.damping.set_pairs(materials, pairs);
        self.tangential.set_pairs(materials, pairs);
        self.rolling.set_pairs(materials, pairs);
        Ok(self)
    }
}

impl<N: NormalPart, D: DampingPart, T: TangentialPart, R: RollingPart> ContactLaw for Composite<N, D, T, R> {
    type History = (N::State, T::State);
    const TANGENTIAL: bool = T::ACTIVE;
    const ROLLING: bool = R::ACTIVE;
    const NAME: &'static str = "composite";

    #[inline(always)]
    fn interact(&self, g: &ContactGeom, h: &mut Self::History, dt_s: f64) -> LawOutput {
        let n = self.normal.respond(g, &mut h.0, dt_s);
        let gamma_n = self.damping.gamma_n(g, &n);
        let normal_n = n.force_n - gamma_n * g.vn;
        let mut out =
            LawOutput { normal_n, damping_w: gamma_n * g.vn * g.vn, stiffness_n_m: n.kn, ..LawOutput::default() };
        if T::ACTIVE {
            let (ft, dw, fw) = self.tangential.force(g, &n, normal_n, &self.damping, &mut h.1, dt_s);
            out.tangential_n = ft;
            out.damping_w += dw;
            out.friction_w = fw;
        }
        if R::ACTIVE {
            let (m, w) = self.rolling.torque(g, n.force_n);
            out.rolling_nm = m;
            out.friction_w += w;
        }
        out
    }

    #[inline(always)]
    fn interact_lanes(&self, g: &GeomLanes, h: &mut [Self::History; LANES], dt_s: f64) -> OutLanes {
        let mut ns: [N::State; LANES] = std::array::from_fn(|l| h[l].0);
        let mut ts: [T::State; LANES] = std::array::from_fn(|l| h[l].1);
        let n = self.normal.respond_lanes(g, &mut ns, dt_s);
        let gamma_n = self.damping.gamma_n_lanes(g, &n);
        let normal_n = n.force_n - gamma_n * g.vn;
        let mut out =
            OutLanes { normal_n, damping_w: gamma_n * g.vn * g.vn, stiffness_n_m: n.kn, ..OutLanes::default() };
        if T::ACTIVE {
            let (ft, dw, fw) = self.tangential.force_lanes(g, &n, &normal_n, &self.damping, &mut ts, dt_s);
            out.tangential_n = ft;
            out.damping_w += dw;
            out.friction_w = fw;
        }
        if R::ACTIVE {
            let (m, w) = self.rolling.torque_lanes(g, &n.force_n);
            out.rolling_nm = m;
            out.friction_w += w;
        }
        for l in 0..LANES {
            h[l] = (ns[l], ts[l]);
        }
        out
    }

    fn elastic_energy(&self, g: &ContactGeom, h: &Self::History) -> f64 {
        let mut s = h.0;
        let n = self.normal.respond(g, &mut s, 0.0);
        self.normal.energy(g, &h.0) + if T::ACTIVE { self.tangential.energy(g, &n, &h.1) } else { 0.0 }
    }

    fn critical_dt(&self, spheres: &Spheres, materials: &[Material]) -> CriticalDt {
        self.normal.critical_dt(spheres, materials)
    }

    fn n_materials(&self) -> usize {
        self.normal.n_materials()
    }

    fn prepare(&mut self, dt_s: f64) -> Result<(), crate::DemError> {
        self.normal.prepare(dt_s)?;
        self.tangential.prepare(dt_s)
    }
}

/// Linear spring, restitution damping, Coulomb friction with an incremental tangential spring
/// (Cundall-Strack; the dissertation's chapter-3 law, YADE `Law2_ScGeom_FrictPhys_CundallStrack`).
pub type LinearCoulomb = Composite<LinearSpring, LinearRestitutionDamping, LinearCoulombFriction, NoRolling>;
/// Linear spring with restitution damping and no friction: no tangential history is stored.
pub type FrictionlessLinear = Composite<LinearSpring, LinearRestitutionDamping, NoFriction, NoRolling>;
/// Hertz-Mindlin with tangential history, as LIGGGHTS `model hertz tangential history`.
pub type HertzMindlin = Composite<HertzNormal, HertzRestitutionDamping, MindlinFriction, NoRolling>;
/// Hertz-Mindlin with constant-torque rolling resistance (LIGGGHTS `rolling_friction cdt`).
pub type HertzMindlinRolling = Composite<HertzNormal, HertzRestitutionDamping, MindlinFriction, ConstantTorqueRolling>;
/// Hertz normal force with LIGGGHTS damping and no friction.
pub type FrictionlessHertz = Composite<HertzNormal, HertzRestitutionDamping, NoFriction, NoRolling>;
/// Burgers visco-elastic normal and shear contacts (Eqs 5.11-5.12, corrected), with a Coulomb slider.
pub type BurgersLaw = Composite<BurgersNormal, NoDamping, BurgersShear, NoRolling>;

impl LinearCoulomb {
    /// From materials; `kt_over_kn` is the shear-to-normal stiffness ratio (YADE's FrictMat "poisson").
    pub fn from_materials(materials: &[Material], kt_over_kn: f64) -> Self {
        Composite {
            normal: LinearSpring::from_materials(materials),
            damping: LinearRestitutionDamping::from_materials(materials),
            tangential: LinearCoulombFriction::from_materials(materials, kt_over_kn),
            rolling: NoRolling,
        }
    }
}

impl FrictionlessLinear {
    /// From materials (friction coefficients ignored).
    pub fn from_materials(materials: &[Material]) -> Self {
        Composite {
            normal: LinearSpring::from_materials(materials),
            damping: LinearRestitutionDamping::from_materials(materials),
            tangential: NoFriction,
            rolling: NoRolling,
        }
    }
}

impl HertzMindlin {
    /// From materials, exactly as LIGGGHTS derives Yeff, Geff, betaeff and coeffFrict.
    pub fn from_materials(materials: &[Material]) -> Self {
        Composite {
            normal: HertzNormal::from_materials(materials),
            damping: HertzRestitutionDamping::from_materials(materials),
            tangential: MindlinFriction::from_materials(materials),
            rolling: NoRolling,
        }
    }
}

impl HertzMindlinRolling {
    /// From materials, with `rolling_friction` as the rolling coefficient.
    pub fn from_materials(materials: &[Material]) -> Self {
        Composite {
            normal: HertzNormal::from_materials(materials),
            damping: HertzRestitutionDamping::from_materials(materials),
            tangential: MindlinFriction::from_materials(materials),
            rolling: ConstantTorqueRolling::from_materials(materials),
        }
    }
}

impl FrictionlessHertz {
    /// From materials (friction ignored).
    pub fn from_materials(materials: &[Material]) -> Self {
        Composite {
            normal: HertzNormal::from_materials(materials),
            damping: HertzRestitutionDamping::from_materials(materials),
            tangential: NoFriction,
            rolling: NoRolling,
        }
    }
}

impl BurgersLaw {
    /// From the Burgers parameters (Table 5.4 style); friction from the materials. The scene builder binds it to
    /// its time step.
    pub fn new(params: &BurgersParams, materials: &[Material]) -> Result<Self, crate::DemError> {
        Ok(Composite {
            normal: BurgersNormal::new(params, materials.len())?,
            damping: NoDamping,
            tangential: BurgersShear::new(params, materials)?,
            rolling: NoRolling,
        })
    }
}
