//! Contact laws evaluated on [`LANES`] contacts at once (structure of arrays in fixed-size lanes).
//!
//! **Why.** A single contact is a chain of square roots and divisions (|d|, 1/|d|, sqrt(R* d) of the Hertz stiffness,
//! sqrt(k m*) of the damping, |shear| of the Coulomb cap); on one contact the core waits on that chain. On contacts in
//! lanes the same instructions work on independent chains (packed `sqrtpd` / `divpd`), which is where the pair kernel's
//! time went (profile in docs/PERFORMANCE.md). The width follows the vector registers the build may use: four lanes
//! where it targets AVX2 or AVX-512 (`.cargo/config.toml` builds for the host CPU; a four-lane value is one 256-bit
//! register), two otherwise (on SSE2 a four-lane value takes two of the 16 registers, and four and eight lanes spill).
//! Four lanes are 5-16 % faster than two where the floating-point units are 256 bits wide; on a CPU whose units are 128
//! bits wide (AMD Zen and Zen+) every 256-bit instruction is two, and two lanes are the faster (figures by CPU:
//! docs/PERFORMANCE.md, "Contact lanes"). The build script (`build.rs`) picks the width and sets `cfg(dem_lanes4)` for
//! four, and `AGGPACK_DEM_LANES=2` or `=4` at build time overrides it.
//!
//! **Bitwise the same as one contact at a time.** Every lane function below performs, per lane, exactly the
//! operations of the scalar part in the same order (IEEE square root and division are correctly rounded, and
//! Rust never contracts `a * b + c` into a fused multiply-add), and branches become per-lane selects of the
//! same values. So a scene gives the same bits whichever path evaluated a contact, on every CPU: the tests
//! check the lane laws against the scalar laws bit for bit. Parts that have no lane form (Burgers, rolling
//! resistance) fall back to a per-lane loop over the scalar form (the trait defaults), so every law works.
//!
//! Lanes are `wide::f64x4` or `wide::f64x2` (one AVX or SSE2 register per value on x86-64, NEON on aarch64,
//! plain arrays elsewhere):
//! with plain `[f64; N]` arrays the compiler left the lane code scalar or half-vectorised with spills. Every
//! operation used is exact IEEE per lane (`+ - * /`, `sqrt`, `abs` as a sign mask, selects as bit blends);
//! negation is a sign flip ([`neg`]), not wide's `0 - x`, so that -0.0 stays -0.0 as in the scalar form.

use super::{ContactGeom, LawOutput, NormalResponse};
use wide::{CmpGt, CmpNe};

/// Contacts per lane group: 4 where the build targets AVX2 or AVX-512 on a CPU with 256-bit floating-point
/// units (one register per value; `.cargo/config.toml` builds for the host CPU), else 2 (SSE2: a 4-lane value
/// takes two registers and spills; Zen 1: every 256-bit instruction is split in two). Chosen by `build.rs`.
#[cfg(dem_lanes4)]
pub const LANES: usize = 4;
/// Contacts per lane group: 4 where the build targets AVX2 or AVX-512 on a CPU with 256-bit floating-point
/// units (one register per value; `.cargo/config.toml` builds for the host CPU), else 2 (SSE2: a 4-lane value
/// takes two registers and spills; Zen 1: every 256-bit instruction is split in two). Chosen by `build.rs`.
#[cfg(not(dem_lanes4))]
pub const LANES: usize = 2;

/// One value per lane.
#[cfg(dem_lanes4)]
pub type L = wide::f64x4;
/// One value per lane.
#[cfg(not(dem_lanes4))]
pub type L = wide::f64x2;

/// A 3-vector per lane, stored by component.
pub type L3 = [L; 3];

/// A lane value from a per-lane function.
#[inline(always)]
pub fn lanes(f: impl FnMut(usize) -> f64) -> L {
    L::new(std::array::from_fn(f))
}

/// The same value in every lane.
#[inline(always)]
pub fn splat(v: f64) -> L {
    L::splat(v)
}

/// Lane `l` of `x`.
#[inline(always)]
pub fn get(x: L, l: usize) -> f64 {
    x.as_array_ref()[l]
}

/// IEEE negation (sign flip) per lane, as the scalar `-x`.
#[inline(always)]
pub fn neg(x: L) -> L {
    x ^ L::splat(-0.0)
}

/// Lane-wise dot product, in the scalar [`crate::math::dot`]'s order.
#[inline(always)]
pub fn dot3(a: &L3, b: &L3) -> L {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Lane-wise cross product, as [`crate::math::cross`].
#[inline(always)]
pub fn cross3(a: &L3, b: &L3) -> L3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Lane `l` of a lane 3-vector.
#[inline(always)]
pub fn get3(x: &L3, l: usize) -> [f64; 3] {
    [get(x[0], l), get(x[1], l), get(x[2], l)]
}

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
            en: get3(&self.en, l),
            overlap_m: get(self.overlap_m, l),
            r_eff_m: get(self.r_eff_m, l),
            r_ave_m: get(self.r_ave_m, l),
            m_eff_kg: get(self.m_eff_kg, l),
            vn: get(self.vn, l),
            vtr: get3(&self.vtr, l),
            w_rel: get3(&self.w_rel, l),
            pair: self.pair[l],
        }
    }

    /// Lanes from per-lane geometries.
    pub fn from_lanes(g: &[ContactGeom; LANES]) -> Self {
        GeomLanes {
            en: std::array::from_fn(|c| lanes(|l| g[l].en[c])),
            overlap_m: lanes(|l| g[l].overlap_m),
            r_eff_m: lanes(|l| g[l].r_eff_m),
            r_ave_m: lanes(|l| g[l].r_ave_m),
            m_eff_kg: lanes(|l| g[l].m_eff_kg),
            vn: lanes(|l| g[l].vn),
            vtr: std::array::from_fn(|c| lanes(|l| g[l].vtr[c])),
            w_rel: std::array::from_fn(|c| lanes(|l| g[l].w_rel[c])),
            pair: std::array::from_fn(|l| g[l].pair),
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
        NormalResponse { force_n: get(self.force_n, l), kn: get(self.kn, l), scale: get(self.scale, l) }
    }

    /// Lanes from per-lane responses.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> NormalResponse) -> Self {
        let r: [NormalResponse; LANES] = std::array::from_fn(f);
        NormalLanes { force_n: lanes(|l| r[l].force_n), kn: lanes(|l| r[l].kn), scale: lanes(|l| r[l].scale) }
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
        self.normal_n.as_array_mut()[l] = o.normal_n;
        for c in 0..3 {
            self.tangential_n[c].as_array_mut()[l] = o.tangential_n[c];
            self.rolling_nm[c].as_array_mut()[l] = o.rolling_nm[c];
        }
        self.damping_w.as_array_mut()[l] = o.damping_w;
        self.friction_w.as_array_mut()[l] = o.friction_w;
        self.stiffness_n_m.as_array_mut()[l] = o.stiffness_n_m;
    }

    /// Lane `l` as a scalar output.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> LawOutput {
        LawOutput {
            normal_n: get(self.normal_n, l),
            tangential_n: get3(&self.tangential_n, l),
            rolling_nm: get3(&self.rolling_nm, l),
            damping_w: get(self.damping_w, l),
            friction_w: get(self.friction_w, l),
            stiffness_n_m: get(self.stiffness_n_m, l),
        }
    }
}

/// The incremental tangential spring of [`super::parts::history_spring`] on lanes (the same arithmetic per
/// lane; the stick/slip branch becomes a select).
#[inline(always)]
pub fn history_spring_lanes(
    g: &GeomLanes,
    kt: L,
    gamma_t: L,
    mu: L,
    fn_total: L,
    shear: &mut [[f64; 3]; LANES],
    dt_s: f64,
) -> (L3, L, L) {
    let dt = splat(dt_s);
    let s0: L3 = std::array::from_fn(|c| lanes(|l| shear[l][c]) + dt * g.vtr[c]);
    let nr = neg(dot3(&s0, &g.en));
    let s: L3 = std::array::from_fn(|c| s0[c] + nr * g.en[c]);
    let shrmag = dot3(&s, &s).sqrt();
    let nkt = neg(kt);
    let ft_shear = kt * shrmag;
    let ft_friction = mu * fn_total.abs();
    let ratio = ft_friction / ft_shear;
    let inv_kt = splat(-1.0) / kt;
    let sliding = ft_shear.cmp_gt(ft_friction);
    let moving = shrmag.cmp_ne(splat(0.0));
    let zero = splat(0.0);
    let ngt = neg(gamma_t);
    let mut out_ft: L3 = [zero; 3];
    for c in 0..3 {
        let ft = s[c] * nkt;
        let slide_f = moving.blend(ft * ratio, zero);
        let slide_s = moving.blend(slide_f * inv_kt, s[c]);
        let stick_f = ft + ngt * g.vtr[c];
        out_ft[c] = sliding.blend(slide_f, stick_f);
        let new_s = sliding.blend(slide_s, s[c]);
        for (l, sh) in shear.iter_mut().enumerate() {
            sh[c] = get(new_s, l);
        }
    }
    let dw = sliding.blend(zero, gamma_t * dot3(&g.vtr, &g.vtr));
    let fw = sliding.blend(neg(dot3(&out_ft, &g.vtr)), zero);
    (out_ft, dw, fw)
}
