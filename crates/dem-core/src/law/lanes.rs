//! Contact laws evaluated on [`LANES`] contacts at once (structure of arrays in fixed-size lanes).
//!
//! **Why.** A single contact is a chain of square roots and divisions (|d|, 1/|d|, sqrt(R* d) of the Hertz
//! stiffness, sqrt(k m*) of the damping, |shear| of the Coulomb cap); on one contact the core waits on that
//! chain. On contacts in lanes the same instructions work on independent chains (packed `sqrtpd` / `divpd`),
//! which is where the pair kernel's time went (profile in docs/PERFORMANCE.md). Two lanes (one SSE2 register
//! per value) measured best on the settle scene: 97 / 103 / 129 CPU-ns per particle-step for 2 / 4 / 8 lanes
//! at N = 5000 (4 and 8 lanes spill registers).
//!
//! **Bitwise the same as one contact at a time.** Every lane function below performs, per lane, exactly the
//! operations of the scalar part in the same order (IEEE square root and division are correctly rounded, and
//! Rust never contracts `a * b + c` into a fused multiply-add), and branches become per-lane selects of the
//! same values. So a scene gives the same bits whichever path evaluated a contact, on every CPU: the tests
//! check the lane laws against the scalar laws bit for bit. Parts that have no lane form (Burgers, rolling
//! resistance) fall back to a per-lane loop over the scalar form (the trait defaults), so every law works.
//!
//! Written with plain `[f64; LANES]` arrays rather than a SIMD crate: the compiler vectorises these
//! straight-line lane loops (SSE2 on the x86-64 baseline, AVX2 where the pair kernel is compiled for it at run
//! time), and plain arrays keep the scalar and lane forms visibly the same arithmetic.

use super::{ContactGeom, LawOutput, NormalResponse};

/// Contacts per lane group (see the module docs for the measured choice).
pub const LANES: usize = 2;

/// One value per lane.
pub type L = [f64; LANES];

/// A 3-vector per lane, stored by component.
pub type L3 = [L; 3];

/// [`ContactGeom`] of [`LANES`] contacts.
#[derive(Debug, Clone, Copy)]
pub struct GeomLanes {
    /// Unit normal (from j to i), by component.
    pub en: L3,
    /// Overlap (m).
    pub overlap_m: L,
    /// Effective radius (m).
    pub r_eff_m: L,
    /// Mean radius (m).
    pub r_ave_m: L,
    /// Effective mass (kg).
    pub m_eff_kg: L,
    /// Normal relative velocity (m/s).
    pub vn: L,
    /// Tangential relative surface velocity (m/s).
    pub vtr: L3,
    /// Relative angular velocity (rad/s).
    pub w_rel: L3,
    /// Material pair index.
    pub pair: [usize; LANES],
}

impl GeomLanes {
    /// The geometry of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> ContactGeom {
        ContactGeom {
            en: [self.en[0][l], self.en[1][l], self.en[2][l]],
            overlap_m: self.overlap_m[l],
            r_eff_m: self.r_eff_m[l],
            r_ave_m: self.r_ave_m[l],
            m_eff_kg: self.m_eff_kg[l],
            vn: self.vn[l],
            vtr: [self.vtr[0][l], self.vtr[1][l], self.vtr[2][l]],
            w_rel: [self.w_rel[0][l], self.w_rel[1][l], self.w_rel[2][l]],
            pair: self.pair[l],
        }
    }
}

/// [`NormalResponse`] of [`LANES`] contacts.
#[derive(Debug, Clone, Copy)]
pub struct NormalLanes {
    /// Elastic (or visco-elastic) normal force (N).
    pub force_n: L,
    /// Normal stiffness (N/m).
    pub kn: L,
    /// The law's scale factor (sqrt(R* d) for Hertz).
    pub scale: L,
}

impl NormalLanes {
    /// The response of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> NormalResponse {
        NormalResponse { force_n: self.force_n[l], kn: self.kn[l], scale: self.scale[l] }
    }

    /// Lanes from per-lane responses.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> NormalResponse) -> Self {
        let r: [NormalResponse; LANES] = std::array::from_fn(f);
        NormalLanes {
            force_n: std::array::from_fn(|l| r[l].force_n),
            kn: std::array::from_fn(|l| r[l].kn),
            scale: std::array::from_fn(|l| r[l].scale),
        }
    }
}

/// [`LawOutput`] of [`LANES`] contacts.
#[derive(Debug, Clone, Copy, Default)]
pub struct OutLanes {
    /// Normal force magnitude (N, positive = repulsive).
    pub normal_n: L,
    /// Tangential force on i (N).
    pub tangential_n: L3,
    /// Rolling torque on i (N m).
    pub rolling_nm: L3,
    /// Damping power (W).
    pub damping_w: L,
    /// Friction power (W).
    pub friction_w: L,
    /// Normal stiffness (N/m).
    pub stiffness_n_m: L,
}

impl OutLanes {
    /// Sets lane `l` from a scalar output.
    #[inline(always)]
    pub fn set(&mut self, l: usize, o: &LawOutput) {
        self.normal_n[l] = o.normal_n;
        for c in 0..3 {
            self.tangential_n[c][l] = o.tangential_n[c];
            self.rolling_nm[c][l] = o.rolling_nm[c];
        }
        self.damping_w[l] = o.damping_w;
        self.friction_w[l] = o.friction_w;
        self.stiffness_n_m[l] = o.stiffness_n_m;
    }
}

/// A lane array from a per-lane function.
#[inline(always)]
pub fn lanes(f: impl FnMut(usize) -> f64) -> L {
    std::array::from_fn(f)
}

/// Lane-wise dot product, in the scalar [`crate::math::dot`]'s order.
#[inline(always)]
pub fn dot3(a: &L3, b: &L3) -> L {
    lanes(|l| a[0][l] * b[0][l] + a[1][l] * b[1][l] + a[2][l] * b[2][l])
}

/// Lane-wise cross product, as [`crate::math::cross`].
#[inline(always)]
pub fn cross3(a: &L3, b: &L3) -> L3 {
    [
        lanes(|l| a[1][l] * b[2][l] - a[2][l] * b[1][l]),
        lanes(|l| a[2][l] * b[0][l] - a[0][l] * b[2][l]),
        lanes(|l| a[0][l] * b[1][l] - a[1][l] * b[0][l]),
    ]
}

/// The incremental tangential spring of [`super::parts::history_spring`] on lanes (the same arithmetic per
/// lane; the stick/slip branch becomes a select).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // The scalar form's arguments, per lane.
pub fn history_spring_lanes(
    g: &GeomLanes,
    kt: &L,
    gamma_t: &L,
    mu: &L,
    fn_total: &L,
    shear: &mut [[f64; 3]; LANES],
    dt_s: f64,
) -> (L3, L, L) {
    let s0: L3 = std::array::from_fn(|c| lanes(|l| shear[l][c] + dt_s * g.vtr[c][l]));
    let rsht = dot3(&s0, &g.en);
    let s: L3 = std::array::from_fn(|c| lanes(|l| s0[c][l] + -rsht[l] * g.en[c][l]));
    let shrmag = lanes(|l| (s[0][l] * s[0][l] + s[1][l] * s[1][l] + s[2][l] * s[2][l]).sqrt());
    let ft: L3 = std::array::from_fn(|c| lanes(|l| s[c][l] * -kt[l]));
    let ft_shear = lanes(|l| kt[l] * shrmag[l]);
    let ft_friction = lanes(|l| mu[l] * fn_total[l].abs());
    let ratio = lanes(|l| ft_friction[l] / ft_shear[l]);
    let inv_kt = lanes(|l| -1.0 / kt[l]);
    let mut out_ft: L3 = [[0.0; LANES]; 3];
    let mut dw = [0.0; LANES];
    let mut fw = [0.0; LANES];
    let vt2 = dot3(&g.vtr, &g.vtr);
    for l in 0..LANES {
        let sliding = ft_shear[l] > ft_friction[l];
        let moving = shrmag[l] != 0.0;
        for c in 0..3 {
            let slide_f = if moving { ft[c][l] * ratio[l] } else { 0.0 };
            let slide_s = if moving { slide_f * inv_kt[l] } else { s[c][l] };
            let stick_f = ft[c][l] + -gamma_t[l] * g.vtr[c][l];
            out_ft[c][l] = if sliding { slide_f } else { stick_f };
            shear[l][c] = if sliding { slide_s } else { s[c][l] };
        }
        dw[l] = if sliding { 0.0 } else { gamma_t[l] * vt2[l] };
    }
    let p = dot3(&out_ft, &g.vtr);
    for l in 0..LANES {
        fw[l] = if ft_shear[l] > ft_friction[l] { -p[l] } else { 0.0 };
    }
    (out_ft, dw, fw)
}
