//! The linear-mixture model on a continuous RRSB size distribution (Eqs 2.14-2.16), and the
//! controlling particle size by both definitions of the dissertation.
//!
//! With `f` the RRSB volume-fraction density (Eq 2.16) truncated to `[d_min, d_max]`
//! (renormalised by default), the controlling size `d`, `N = limit d` (clipped to `d_min`) and
//! `M = min(d / limit, d_max)`, the corrected reading of Eq 2.15 (ERRATA) is
//!
//! ```text
//! W      = int_N^M f dx
//! V0     = int_N^M f V_x dx / W           (V0Reading::LiteralEq215: no /W)
//! V_mix  = V0 + [int_N^M int_N^{0.741 x} C(y/x, 1/V0) f(x) f(y) dy dx] / W^2
//! V_SUMR = int_{d_min}^N V_mix [1 - B(x/d)] f dx          (printed: A, limits d_max..N)
//! V_LUMR = int_M^{d_max} [V_mix - (V_mix - 1) A(d/x)] f dx  (printed: limits d_max..N)
//! V^T(d) = V_mix W + V_SUMR + V_LUMR      (Eq 2.14b; no D term in the continuous form)
//! ```
//!
//! `W` and `V0` are exact (from the RRSB CDF, with the step of V_x at the coarse/fine split);
//! the double integral and the un-mixed integrals use Gauss-Legendre in `ln x` on panels split
//! at every kink (`N`, `M`, `N/0.741`, the coarse/fine split), so the error falls exponentially
//! with the points per panel ([`ContinuousOptions::points_per_panel`]; see
//! `cargo xtask convergence packing`).

use crate::classes::SizeClass;
use crate::discrete::{UnmixedVolume, V0Reading, MIXTURE_FIT_RANGE_RHO0};
use crate::error::{in_range, positive, PackingError};
use crate::interaction::{
    filling_b, mixing_c, occupation_a, CCoefficients, MIXING_CUTOFF_RATIO, YU_STANDISH_LIMIT_RATIO,
};
use crate::quadrature::GaussLegendre;
use numerics::golden_section::golden_section_max;
use serde::{Deserialize, Serialize};

/// An RRSB (Rosin-Rammler-Sperling-Bennett) distribution, Eq 2.16:
/// `F(d) = 1 - exp(-(d/d_m)^n)` (cumulative volume fraction passing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rrsb {
    /// Size parameter d_m in mm (63.2 % passing; Table 2.3's "Dm").
    pub size_mm: f64,
    /// Spread n (dimensionless).
    pub n: f64,
}

/// Range of the spread n accepted (wider spreads are refused: the truncated density is then
/// concentrated at a bound and the model has no meaning).
pub const RRSB_N_RANGE: (f64, f64) = (0.05, 50.0);

impl Rrsb {
    /// Validated RRSB parameters.
    pub fn new(size_mm: f64, n: f64) -> Result<Self, PackingError> {
        positive("rrsb.size_mm", || "RRSB distribution".into(), size_mm)?;
        in_range("rrsb.n", || "RRSB distribution".into(), n, RRSB_N_RANGE.0, RRSB_N_RANGE.1, false, "[0.05, 50]")?;
        Ok(Rrsb { size_mm, n })
    }

    /// Cumulative fraction passing F(d).
    #[inline]
    pub fn passing(&self, d: f64) -> f64 {
        -(-(d / self.size_mm).powf(self.n)).exp_m1()
    }

    /// `x f(x)`: the density with respect to `ln x`, `n (x/d_m)^n exp(-(x/d_m)^n)`.
    #[inline]
    pub fn log_density(&self, x: f64) -> f64 {
        let t = (x / self.size_mm).powf(self.n);
        self.n * t * (-t).exp()
    }
}

/// Initial packing density as a function of size (Eq 2.11: CPD above the primary control sieve,
/// FPD below it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum InitialPacking {
    /// One packing density for every size.
    Uniform {
        /// Packing density (0, 1].
        packing_density: f64,
    },
    /// Coarse density for `d >= split_mm`, fine below (the dissertation's CPD/FPD at the PCS).
    CoarseFine {
        /// The split size (mm), e.g. the 2.36 mm PCS.
        split_mm: f64,
        /// Packing density of the coarse sizes.
        coarse: f64,
        /// Packing density of the fine sizes.
        fine: f64,
    },
}

impl InitialPacking {
    /// Packing density at size `d` (mm).
    #[inline]
    pub fn at(&self, d: f64) -> f64 {
        match *self {
            InitialPacking::Uniform { packing_density } => packing_density,
            InitialPacking::CoarseFine { split_mm, coarse, fine } => {
                if d >= split_mm {
                    coarse
                } else {
                    fine
                }
            }
        }
    }

    fn split(&self) -> Option<f64> {
        match *self {
            InitialPacking::Uniform { .. } => None,
            InitialPacking::CoarseFine { split_mm, .. } => Some(split_mm),
        }
    }

    fn validate(&self) -> Result<(), PackingError> {
        let ctx = || "initial packing".to_string();
        match *self {
            InitialPacking::Uniform { packing_density } => {
                in_range("packing_density", ctx, packing_density, 0.0, 1.0, true, "(0, 1]")?;
            }
            InitialPacking::CoarseFine { split_mm, coarse, fine } => {
                positive("split_mm", ctx, split_mm)?;
                in_range("coarse_packing_density", ctx, coarse, 0.0, 1.0, true, "(0, 1]")?;
                in_range("fine_packing_density", ctx, fine, 0.0, 1.0, true, "(0, 1]")?;
            }
        }
        Ok(())
    }
}

/// Options of the continuous model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContinuousOptions {
    /// Mixing-zone ratio (Eq 2.7: 0.154, reproduces Table 2.6; Eq 2.13: 0.22).
    pub limit_ratio: f64,
    /// V0 reading of Eq 2.15.
    pub v0: V0Reading,
    /// Specific volume used in the SUMR/LUMR terms.
    pub unmixed: UnmixedVolume,
    /// Digits of C (Eq 2.6a full precision by default; the truncated Eq 2.15 print on request).
    pub c_digits: CCoefficients,
    /// Smallest size of the distribution (mm).
    pub d_min_mm: f64,
    /// Largest size (mm), e.g. the 12.5 mm sieve with 100 % passing.
    pub d_max_mm: f64,
    /// Renormalise the truncated RRSB density to unit mass on `[d_min, d_max]`.
    pub renormalise: bool,
    /// Gauss-Legendre points per panel (the accuracy knob; 12, the default, gives a VMA within
    /// 1e-13 points of the converged value, 6 within 1e-5, 4 within 2e-3: `cargo xtask convergence packing`).
    pub points_per_panel: usize,
    /// Points of the coarse scan of V^T(d) before refinement (CPS search).
    pub scan_points: usize,
}

impl Default for ContinuousOptions {
    fn default() -> Self {
        ContinuousOptions {
            limit_ratio: YU_STANDISH_LIMIT_RATIO,
            v0: V0Reading::Normalised,
            unmixed: UnmixedVolume::ZoneMixture,
            c_digits: CCoefficients::FullPrecision,
            d_min_mm: 0.01,
            d_max_mm: 12.5,
            renormalise: true,
            points_per_panel: 12,
            scan_points: 96,
        }
    }
}

/// V^T(d) and its parts at one controlling size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlPoint {
    /// Controlling size d (mm).
    pub size_mm: f64,
    /// MPSR lower limit N (mm).
    pub lower_mm: f64,
    /// MPSR upper limit M (mm).
    pub upper_mm: f64,
    /// MPSR solid fraction W.
    pub zone_fraction: f64,
    /// V0 of the MPSR.
    pub v0: f64,
    /// rho0 = 1/V0.
    pub rho0: f64,
    /// The C double integral over W^2.
    pub c_term: f64,
    /// V_mix = V0 + C term (V^MPSR of Eq 2.15).
    pub v_mix: f64,
    /// V^SUMR.
    pub v_sumr: f64,
    /// V^LUMR.
    pub v_lumr: f64,
    /// V^T(d) (Eq 2.14b).
    pub specific_volume: f64,
    /// Porosity (V^T - 1)/V^T (Eq 2.10).
    pub porosity: f64,
}

/// The continuous linear-mixture model for one RRSB blend.
#[derive(Debug, Clone)]
pub struct ContinuousModel {
    dist: Rrsb,
    packing: InitialPacking,
    opts: ContinuousOptions,
    mass: f64,
    rule: GaussLegendre,
}

impl ContinuousModel {
    /// Validates the inputs and prepares the quadrature rule.
    pub fn new(dist: Rrsb, packing: InitialPacking, opts: ContinuousOptions) -> Result<Self, PackingError> {
        let dist = Rrsb::new(dist.size_mm, dist.n)?;
        packing.validate()?;
        let ctx = || "continuous options".to_string();
        in_range("limit_ratio", ctx, opts.limit_ratio, 0.0, 0.999, true, "(0, 0.999]")?;
        positive("d_min_mm", ctx, opts.d_min_mm)?;
        positive("d_max_mm", ctx, opts.d_max_mm)?;
        if opts.d_max_mm <= opts.d_min_mm {
            return Err(PackingError::OutOfRange {
                field: "d_max_mm",
                context: format!("continuous options (d_min_mm = {})", opts.d_min_mm),
                value: opts.d_max_mm,
                range: "(d_min_mm, inf)",
            });
        }
        if opts.points_per_panel == 0 || opts.points_per_panel > 256 {
            return Err(PackingError::OutOfRange {
                field: "points_per_panel",
                context: "continuous options".into(),
                value: opts.points_per_panel as f64,
                range: "[1, 256]",
            });
        }
        if opts.scan_points < 3 {
            return Err(PackingError::OutOfRange {
                field: "scan_points",
                context: "continuous options".into(),
                value: opts.scan_points as f64,
                range: ">= 3",
            });
        }
        let f_lo = dist.passing(opts.d_min_mm);
        let f_hi = dist.passing(opts.d_max_mm);
        let mass = if opts.renormalise { f_hi - f_lo } else { 1.0 };
        // Without renormalisation the window must still hold mass.
        if mass.is_nan() || mass <= 1e-12 {
            return Err(PackingError::EmptyMixture { classes: 0, total: f_hi - f_lo });
        }
        Ok(ContinuousModel { dist, packing, opts, mass, rule: GaussLegendre::new(opts.points_per_panel) })
    }

    /// The distribution.
    pub fn distribution(&self) -> Rrsb {
        self.dist
    }

    /// The initial packing.
    pub fn initial_packing(&self) -> InitialPacking {
        self.packing
    }

    /// The options.
    pub fn options(&self) -> &ContinuousOptions {
        &self.opts
    }

    /// Mass fraction (of the truncated, possibly renormalised distribution) in `[a, b]`.
    pub fn fraction_between(&self, a: f64, b: f64) -> f64 {
        let a = a.max(self.opts.d_min_mm);
        let b = b.min(self.opts.d_max_mm);
        if b <= a {
            return 0.0;
        }
        // F(b) - F(a) = exp(-ta) - exp(-tb), computed without cancellation for small sizes.
        let fa = self.dist.passing(a);
        let fb = self.dist.passing(b);
        ((fb - fa) / self.mass).max(0.0)
    }

    /// `int_a^b g(x) f(x) dx`, split at the coarse/fine boundary, in ln x.
    fn integrate(&self, a: f64, b: f64, g: impl Fn(f64) -> f64) -> f64 {
        let mut cuts = vec![a];
        if let Some(s) = self.packing.split() {
            if s > a && s < b {
                cuts.push(s);
            }
        }
        cuts.push(b);
        let mut s = 0.0;
        for w in cuts.windows(2) {
            s += self.rule.integrate(w[0].ln(), w[1].ln(), |u| {
                let x = u.exp();
                g(x) * self.dist.log_density(x)
            });
        }
        s / self.mass
    }

    /// Mass-weighted integral of the initial specific volume over `[a, b]`, exact.
    fn volume_between(&self, a: f64, b: f64) -> f64 {
        match self.packing.split() {
            None => self.fraction_between(a, b) / self.packing.at(a),
            Some(s) => {
                let coarse = self.fraction_between(a.max(s), b);
                let fine = self.fraction_between(a, b.min(s));
                coarse / self.packing.at(s) + fine / self.packing.at(s * 0.5)
            }
        }
    }

    /// MPSR limits (N, M) of a controlling size, clipped to the distribution's bounds.
    pub fn limits(&self, d: f64) -> (f64, f64) {
        let n = (self.opts.limit_ratio * d).max(self.opts.d_min_mm);
        let m = (d / self.opts.limit_ratio).min(self.opts.d_max_mm);
        (n, m)
    }

    /// V^T(d) and its parts (Eqs 2.14b, 2.15). `d` must lie in `[d_min, d_max]`.
    pub fn evaluate(&self, d: f64) -> Result<ControlPoint, PackingError> {
        let o = &self.opts;
        finite_size(d)?;
        // Sizes within rounding of the bounds (exp(ln d_max)) are the bounds.
        let d = if d > o.d_max_mm && d <= o.d_max_mm * (1.0 + 1e-9) {
            o.d_max_mm
        } else if d < o.d_min_mm && d >= o.d_min_mm * (1.0 - 1e-9) {
            o.d_min_mm
        } else {
            d
        };
        in_range(
            "controlling size",
            || "continuous model".into(),
            d,
            o.d_min_mm,
            o.d_max_mm,
            false,
            "[d_min_mm, d_max_mm]",
        )?;
        let (lo, hi) = self.limits(d);
        let w = self.fraction_between(lo, hi);
        let vol = self.volume_between(lo, hi);
        let (v0, c_term) = if w > 0.0 {
            let v0 = match self.opts.v0 {
                V0Reading::Normalised => vol / w,
                V0Reading::LiteralEq215 => vol,
            };
            let rho0 = 1.0 / v0;
            (v0, self.c_double_integral(lo, hi, rho0) / (w * w))
        } else {
            (1.0 / self.packing.at(d), 0.0)
        };
        let v_mix = v0 + c_term;
        let rho0 = 1.0 / v0;
        let (v_sumr, v_lumr) = match self.opts.unmixed {
            UnmixedVolume::ZoneMixture => (
                v_mix * self.integrate(self.opts.d_min_mm, lo, |x| 1.0 - filling_b(x / d)),
                self.integrate(hi, self.opts.d_max_mm, |x| v_mix - (v_mix - 1.0) * occupation_a(d / x)),
            ),
            UnmixedVolume::OwnComponent => (
                self.integrate(self.opts.d_min_mm, lo, |x| (1.0 - filling_b(x / d)) / self.packing.at(x)),
                self.integrate(hi, self.opts.d_max_mm, |x| {
                    let v = 1.0 / self.packing.at(x);
                    v - (v - 1.0) * occupation_a(d / x)
                }),
            ),
        };
        let vt = v_mix * w + v_sumr + v_lumr;
        if !vt.is_finite() {
            return Err(PackingError::NotFinite {
                field: "specific_volume",
                context: format!("V^T({d} mm)"),
                value: vt,
            });
        }
        Ok(ControlPoint {
            size_mm: d,
            lower_mm: lo,
            upper_mm: hi,
            zone_fraction: w,
            v0,
            rho0,
            c_term,
            v_mix,
            v_sumr,
            v_lumr,
            specific_volume: vt,
            porosity: (vt - 1.0) / vt,
        })
    }

    /// `int_N^M int_N^{0.741 x} C(y/x, rho0) f(x) f(y) dy dx` (pairs counted once, y < x).
    fn c_double_integral(&self, lo: f64, hi: f64, rho0: f64) -> f64 {
        let x_start = lo / MIXING_CUTOFF_RATIO;
        if x_start >= hi {
            return 0.0;
        }
        let digits = self.opts.c_digits;
        let outer = |x: f64| {
            let top = MIXING_CUTOFF_RATIO * x;
            self.integrate(lo, top, |y| mixing_c(y / x, rho0, digits))
        };
        // The split point of InitialPacking is irrelevant to C, but `integrate` adds it anyway:
        // one extra panel, harmless.
        self.integrate(x_start, hi, outer)
    }

    /// Log-spaced controlling sizes of the scan, `[d_min, d_max]`.
    pub fn scan_sizes(&self) -> Vec<f64> {
        let (a, b) = (self.opts.d_min_mm.ln(), self.opts.d_max_mm.ln());
        let k = self.opts.scan_points;
        let mut v: Vec<f64> = (0..k).map(|i| (a + (b - a) * i as f64 / (k - 1) as f64).exp()).collect();
        v[0] = self.opts.d_min_mm;
        v[k - 1] = self.opts.d_max_mm;
        v
    }

    /// V^T(d) on the scan grid.
    pub fn scan(&self) -> Result<Vec<ControlPoint>, PackingError> {
        self.scan_sizes().into_iter().map(|d| self.evaluate(d)).collect()
    }

    /// Predictive controlling particle size: the size maximising V^T(d) (Eq 2.14a), found on the
    /// scan grid and refined by golden-section search to 1e-9 relative in d.
    pub fn predictive(&self) -> Result<ControlPoint, PackingError> {
        let pts = self.scan()?;
        let k = (0..pts.len()).max_by(|&a, &b| pts[a].specific_volume.total_cmp(&pts[b].specific_volume)).unwrap_or(0);
        let a = pts[k.saturating_sub(1)].size_mm.ln();
        let b = pts[(k + 1).min(pts.len() - 1)].size_mm.ln();
        let best = golden_section_max(a, b, 1e-9, |u| {
            self.evaluate(u.exp()).map(|p| p.specific_volume).unwrap_or(f64::NEG_INFINITY)
        });
        let refined = self.evaluate(best.exp())?;
        let p = if refined.specific_volume >= pts[k].specific_volume { refined } else { pts[k] };
        check_physical(&p)?;
        Ok(p)
    }

    /// Calibrated controlling particle size (section 2.2.3): every size whose porosity equals
    /// `target_porosity` (the lab VMA as a fraction), coarse to fine as found on the scan and
    /// refined by bisection; the fine CPS (FCPS) is the smallest, the coarse CPS (CCPS) the largest.
    pub fn calibrated(&self, target_porosity: f64, grading: Grading) -> Result<CalibratedCps, PackingError> {
        in_range("target_porosity", || "calibrated CPS".into(), target_porosity, 0.0, 1.0, true, "(0, 1)")?;
        let pts = self.scan()?;
        let g = |d: f64| self.evaluate(d).map(|p| p.porosity - target_porosity);
        let mut crossings = Vec::new();
        for w in pts.windows(2) {
            let (ga, gb) = (w[0].porosity - target_porosity, w[1].porosity - target_porosity);
            if ga == 0.0 {
                crossings.push(w[0].size_mm);
            } else if ga * gb < 0.0 {
                let (mut a, mut b) = (w[0].size_mm.ln(), w[1].size_mm.ln());
                let mut fa = ga;
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    let fm = g(m.exp())?;
                    if (fm < 0.0) == (fa < 0.0) {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                    }
                    if b - a < 1e-12 {
                        break;
                    }
                }
                crossings.push((0.5 * (a + b)).exp());
            }
        }
        if let Some(last) = pts.last() {
            if last.porosity == target_porosity {
                crossings.push(last.size_mm);
            }
        }
        if crossings.is_empty() {
            let closest = pts
                .iter()
                .min_by(|a, b| (a.porosity - target_porosity).abs().total_cmp(&(b.porosity - target_porosity).abs()))
                .copied();
            let (d, p) = closest.map(|c| (c.size_mm, c.porosity)).unwrap_or((f64::NAN, f64::NAN));
            return Err(PackingError::Calibration {
                why: format!(
                    "no controlling size gives porosity {:.4}: the closest is {:.4} at {:.3} mm (model porosity \
                     range over the scan {:.4}..{:.4})",
                    target_porosity,
                    p,
                    d,
                    pts.iter().map(|c| c.porosity).fold(f64::INFINITY, f64::min),
                    pts.iter().map(|c| c.porosity).fold(f64::NEG_INFINITY, f64::max)
                ),
            });
        }
        let fine = crossings[0];
        let coarse = crossings[crossings.len() - 1];
        let chosen = match grading {
            Grading::Coarse => coarse,
            Grading::Fine => fine,
        };
        Ok(CalibratedCps {
            crossings_mm: crossings,
            fine_cps_mm: fine,
            coarse_cps_mm: coarse,
            grading,
            cps_mm: chosen,
            point: self.evaluate(chosen)?,
        })
    }

    /// The distribution as `n` log-spaced bins on `[d_min, d_max]` (exact masses, geometric-mean
    /// diameters): the discrete form that notes-ch2 used with 240 bins, for comparison.
    pub fn to_bins(&self, n: usize) -> Vec<SizeClass> {
        let n = n.max(1);
        let (a, b) = (self.opts.d_min_mm.ln(), self.opts.d_max_mm.ln());
        (0..n)
            .map(|i| {
                let lo = (a + (b - a) * i as f64 / n as f64).exp();
                let hi = (a + (b - a) * (i + 1) as f64 / n as f64).exp();
                let d = (lo * hi).sqrt();
                SizeClass {
                    diameter_mm: d,
                    volume_fraction: self.fraction_between(lo, hi),
                    initial_packing_density: self.packing.at(d),
                }
            })
            .collect()
    }

    /// Quadrature nodes over `[a, b]` as (size mm, mass weight) pairs, for size-weighted sums
    /// such as the coordination number.
    pub fn nodes_between(&self, a: f64, b: f64) -> Vec<(f64, f64)> {
        let a = a.max(self.opts.d_min_mm);
        let b = b.min(self.opts.d_max_mm);
        let mut out = Vec::new();
        let mut cuts = vec![a];
        if let Some(s) = self.packing.split() {
            if s > a && s < b {
                cuts.push(s);
            }
        }
        cuts.push(b);
        for w in cuts.windows(2) {
            self.rule.for_each(w[0].ln(), w[1].ln(), |u, wt| {
                let x = u.exp();
                out.push((x, wt * self.dist.log_density(x) / self.mass));
            });
        }
        out
    }
}

/// Mixture type by the Bailey rule of section 2.2.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Grading {
    /// Coarse-graded (CUW >= 90 % of the coarse LUW): the coarse CPS is the main CPS.
    Coarse,
    /// Fine-graded (CUW < 90 % of LUW): the fine CPS is the main CPS.
    Fine,
}

impl Grading {
    /// The Bailey rule: coarse-graded when the chosen unit weight is at least 90 % of the LUW.
    pub fn from_cuw_pct_of_luw(cuw_pct: f64) -> Self {
        if cuw_pct >= 90.0 {
            Grading::Coarse
        } else {
            Grading::Fine
        }
    }
}

/// Result of the calibrated CPS search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibratedCps {
    /// Every size whose porosity equals the target, fine to coarse.
    pub crossings_mm: Vec<f64>,
    /// Fine controlling particle size (smallest crossing).
    pub fine_cps_mm: f64,
    /// Coarse controlling particle size (largest crossing).
    pub coarse_cps_mm: f64,
    /// The grading used to choose.
    pub grading: Grading,
    /// The chosen CPS.
    pub cps_mm: f64,
    /// The model at the chosen CPS.
    pub point: ControlPoint,
}

fn finite_size(d: f64) -> Result<f64, PackingError> {
    if d.is_finite() {
        Ok(d)
    } else {
        Err(PackingError::NotFinite { field: "controlling size", context: "continuous model".into(), value: d })
    }
}

fn check_physical(p: &ControlPoint) -> Result<(), PackingError> {
    if p.specific_volume < 1.0 {
        return Err(PackingError::SpecificVolumeBelowOne {
            specific_volume: p.specific_volume,
            rho0: p.rho0,
            controlling_size_mm: p.size_mm,
        });
    }
    Ok(())
}

/// Whether a control point's rho0 is outside the fit range of Eq 2.6.
pub fn extrapolated(p: &ControlPoint) -> bool {
    p.zone_fraction > 0.0 && (p.rho0 < MIXTURE_FIT_RANGE_RHO0.0 || p.rho0 > MIXTURE_FIT_RANGE_RHO0.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classes::Mixture;
    use crate::discrete::{linear_mixture_model, LinearMixtureOptions, MixtureOptions};

    fn block1_luw() -> ContinuousModel {
        ContinuousModel::new(
            Rrsb { size_mm: 4.4641, n: 0.9926 },
            InitialPacking::CoarseFine { split_mm: 2.36, coarse: 0.528, fine: 0.703 },
            ContinuousOptions::default(),
        )
        .unwrap()
    }

    #[test]
    fn fractions_are_exact_and_sum_to_one() {
        let m = block1_luw();
        let o = m.options();
        let total = m.fraction_between(o.d_min_mm, o.d_max_mm);
        assert!((total - 1.0).abs() < 1e-14);
        let via_quad = m.integrate(o.d_min_mm, o.d_max_mm, |_| 1.0);
        assert!((via_quad - 1.0).abs() < 1e-12, "{via_quad}");
        let bins: f64 = m.to_bins(50).iter().map(|c| c.volume_fraction).sum();
        assert!((bins - 1.0).abs() < 1e-13);
    }

    /// The quadrature converges: the default 12 points per panel agree with 64 to 1e-9 in V.
    #[test]
    fn quadrature_converges() {
        let coarse = block1_luw();
        let fine = ContinuousModel::new(
            coarse.distribution(),
            coarse.initial_packing(),
            ContinuousOptions { points_per_panel: 64, ..ContinuousOptions::default() },
        )
        .unwrap();
        for d in [0.5, 1.8, 4.0, 9.0] {
            let a = coarse.evaluate(d).unwrap().specific_volume;
            let b = fine.evaluate(d).unwrap().specific_volume;
            assert!((a - b).abs() < 1e-9, "d = {d}: {a} vs {b}");
        }
    }

    /// Fine log bins through the discrete model (no D term) approach the quadrature.
    #[test]
    fn bins_approach_quadrature() {
        let m = block1_luw();
        let d = 3.0;
        let q = m.evaluate(d).unwrap().specific_volume;
        // The discrete model takes the max over bins; compare V^T at the bin nearest d instead.
        let bins = Mixture::new(&m.to_bins(400)).unwrap();
        let opts = LinearMixtureOptions {
            mixture: MixtureOptions { include_d_term: false, ..Default::default() },
            ..Default::default()
        };
        let rep = linear_mixture_model(&bins, &opts).unwrap();
        let z = rep
            .zones
            .iter()
            .min_by(|a, b| (a.controlling_size_mm - d).abs().total_cmp(&(b.controlling_size_mm - d).abs()))
            .unwrap();
        let qz = m.evaluate(z.controlling_size_mm).unwrap().specific_volume;
        assert!((z.specific_volume - qz).abs() < 5e-3, "{} vs {qz} (q at 3 mm {q})", z.specific_volume);
    }

    #[test]
    fn predictive_and_calibrated() {
        let m = block1_luw();
        let p = m.predictive().unwrap();
        assert!(p.specific_volume >= 1.0 && p.porosity.is_finite());
        for q in m.scan().unwrap() {
            assert!(q.specific_volume <= p.specific_volume + 1e-12);
        }
        // A target just below the maximum has two crossings around the predictive CPS.
        let c = m.calibrated(p.porosity - 0.01, Grading::Coarse).unwrap();
        assert!(c.crossings_mm.len() >= 2);
        assert!(c.fine_cps_mm < p.size_mm && c.coarse_cps_mm > p.size_mm);
        assert!((c.point.porosity - (p.porosity - 0.01)).abs() < 1e-9);
        let f = m.calibrated(p.porosity - 0.01, Grading::Fine).unwrap();
        assert_eq!(f.cps_mm, c.fine_cps_mm);
        // A target above the maximum has no crossing: a clear error.
        let e = m.calibrated(p.porosity + 0.05, Grading::Coarse).unwrap_err();
        assert!(e.to_string().contains("closest"), "{e}");
    }

    /// RRSB spreads from 0.2 to 5 give a finite V >= 1.
    #[test]
    fn extreme_spreads() {
        for n in [0.2, 0.5, 1.0, 2.0, 5.0] {
            for dm in [0.3, 4.0, 30.0] {
                let m = ContinuousModel::new(
                    Rrsb { size_mm: dm, n },
                    InitialPacking::CoarseFine { split_mm: 2.36, coarse: 0.55, fine: 0.70 },
                    ContinuousOptions::default(),
                )
                .unwrap();
                // V^T(d) away from the maximum is not the blend's volume and may dip below 1;
                // it must be finite, and the maximum (the model's V) at least 1.
                for p in m.scan().unwrap() {
                    assert!(p.specific_volume.is_finite() && p.specific_volume > 0.0, "n {n} dm {dm}: {p:?}");
                }
                let p = m.predictive().unwrap();
                assert!(p.porosity > 0.0 && p.porosity < 1.0, "n {n} dm {dm}: {p:?}");
            }
        }
    }

    #[test]
    fn refuses_bad_options() {
        let d = Rrsb { size_mm: 4.0, n: 1.0 };
        let pk = InitialPacking::Uniform { packing_density: 0.6 };
        assert!(ContinuousModel::new(Rrsb { size_mm: -1.0, n: 1.0 }, pk, ContinuousOptions::default()).is_err());
        assert!(ContinuousModel::new(Rrsb { size_mm: 1.0, n: f64::NAN }, pk, ContinuousOptions::default()).is_err());
        let o = ContinuousOptions { d_min_mm: 5.0, d_max_mm: 1.0, ..Default::default() };
        assert!(ContinuousModel::new(d, pk, o).is_err());
        let o = ContinuousOptions { points_per_panel: 0, ..Default::default() };
        assert!(ContinuousModel::new(d, pk, o).is_err());
        // A distribution with no mass in the window.
        let o = ContinuousOptions { d_min_mm: 1e3, d_max_mm: 2e3, ..Default::default() };
        assert!(matches!(
            ContinuousModel::new(Rrsb { size_mm: 0.01, n: 5.0 }, pk, o),
            Err(PackingError::EmptyMixture { .. })
        ));
        let m = ContinuousModel::new(d, pk, ContinuousOptions::default()).unwrap();
        assert!(m.evaluate(100.0).is_err());
        assert!(m.calibrated(1.5, Grading::Coarse).is_err());
    }
}
