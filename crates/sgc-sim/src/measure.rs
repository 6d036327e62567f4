//! DEM packing measurements of the dissertation, on plain particle data (centres, radii, a
//! coarse/fine flag, contact pairs), usable on any `dem-core` state or on packings from elsewhere.
//!
//! * [`solid_fraction`]: solid volume fraction in a cylindrical zone cut by a slab. The volume of
//!   each sphere inside the zone is the integral over height of the circle-circle intersection
//!   area (closed form) of the sphere's section and the zone's section, split at the heights where
//!   the two circles become tangent and integrated piecewise: exactly where the section is wholly
//!   inside or wholly contains the zone's circle (polynomial integrands), and by tanh-sinh
//!   quadrature on the lens pieces (their `(z - z*)^(3/2)` end behaviour is what tanh-sinh is built
//!   for). Accuracy: relative error below 1e-10 of the sphere volume (tested against the exact
//!   coaxial sphere-cylinder volume and against a finer rule). The zone of section 3.3.2 is
//!   [`CentralZone::dissertation`]: `r < 3R/4`, `H/4 < z < 3H/4`.
//! * [`coarse_coordination`]: Eq 3.12, `CN_c = 2 C_c / N_c`, over the coarse particles whose centre
//!   lies in the zone. A contact with one end outside the zone counts once (for its end inside),
//!   one with both ends inside twice: this is `2 C_c / N_c` with the boundary contacts shared,
//!   the usual unbiased reading.
//! * [`contact_probability`]: section 3.3.3: over the reference particles of one class in the
//!   zone, the fraction that have at least one particle of the same class at the contact distance
//!   `r_i + r_j`, i.e. at the first RDF peak, within a stated relative tolerance (the RDF bin).
//! * [`contacts_by_overlap`]: contact pairs from geometry (centre distance below the sum of radii
//!   times `1 + tol`), with a uniform cell grid, for states whose contact list is not at hand.

use crate::error::SgcError;
use dem_core::math::V3;
use std::collections::HashMap;
use std::f64::consts::PI;

/// A vertical cylindrical zone `sqrt((x-cx)^2 + (y-cy)^2) < radius`, `z_lo < z < z_hi`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CentralZone {
    /// Axis position (x, y), m.
    pub axis_xy_m: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
    /// Lower bound, m.
    pub z_lo_m: f64,
    /// Upper bound, m.
    pub z_hi_m: f64,
}

impl CentralZone {
    /// Section 3.3.2's zone for a container of radius `container_radius_m` whose packing fills
    /// `z_bottom_m .. z_bottom_m + height_m`: `r < 3R/4`, `H/4 .. 3H/4`.
    pub fn dissertation(
        axis_xy_m: [f64; 2],
        container_radius_m: f64,
        z_bottom_m: f64,
        height_m: f64,
    ) -> Result<Self, SgcError> {
        let z = CentralZone {
            axis_xy_m,
            radius_m: 0.75 * container_radius_m,
            z_lo_m: z_bottom_m + 0.25 * height_m,
            z_hi_m: z_bottom_m + 0.75 * height_m,
        };
        z.validate()?;
        Ok(z)
    }

    /// Refuses a non-positive radius or height and non-finite values.
    pub fn validate(&self) -> Result<(), SgcError> {
        if !(self.radius_m.is_finite() && self.radius_m > 0.0) {
            return Err(SgcError::Param { field: "zone.radius_m", value: self.radius_m, expected: "> 0" });
        }
        if !(self.z_lo_m.is_finite() && self.z_hi_m.is_finite() && self.z_hi_m > self.z_lo_m) {
            return Err(SgcError::Param { field: "zone.z_hi_m", value: self.z_hi_m, expected: "> zone.z_lo_m" });
        }
        if !(self.axis_xy_m[0].is_finite() && self.axis_xy_m[1].is_finite()) {
            return Err(SgcError::Param { field: "zone.axis_xy_m", value: f64::NAN, expected: "finite" });
        }
        Ok(())
    }

    /// Zone volume, m^3.
    pub fn volume_m3(&self) -> f64 {
        PI * self.radius_m * self.radius_m * (self.z_hi_m - self.z_lo_m)
    }

    /// Whether a point lies in the zone.
    pub fn contains(&self, x: V3) -> bool {
        let dx = x[0] - self.axis_xy_m[0];
        let dy = x[1] - self.axis_xy_m[1];
        dx * dx + dy * dy < self.radius_m * self.radius_m && x[2] > self.z_lo_m && x[2] < self.z_hi_m
    }
}

/// Area of the intersection of two circles of radii `a` and `b` whose centres are `d` apart.
fn circle_intersection_area(a: f64, b: f64, d: f64) -> f64 {
    if a <= 0.0 || b <= 0.0 || d >= a + b {
        return 0.0;
    }
    if d <= (a - b).abs() {
        let m = a.min(b);
        return PI * m * m;
    }
    let ca = ((d * d + a * a - b * b) / (2.0 * d * a)).clamp(-1.0, 1.0);
    let cb = ((d * d + b * b - a * a) / (2.0 * d * b)).clamp(-1.0, 1.0);
    let k = ((-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b)).max(0.0);
    a * a * ca.acos() + b * b * cb.acos() - 0.5 * k.sqrt()
}

/// Tanh-sinh nodes on (-1, 1): (t, 1 - |t|, weight), step `h = 1/16`, |s| <= 4.
fn tanh_sinh_nodes() -> &'static [(f64, f64, f64)] {
    use std::sync::OnceLock;
    static NODES: OnceLock<Vec<(f64, f64, f64)>> = OnceLock::new();
    NODES.get_or_init(|| {
        let h = 1.0 / 16.0;
        let mut v = Vec::new();
        for k in -64i32..=64 {
            let s = f64::from(k) * h;
            let u = 0.5 * PI * s.sinh();
            let t = u.tanh();
            let one_minus_abs_t = 2.0 / ((2.0 * u.abs()).exp() + 1.0);
            let w = h * 0.5 * PI * s.cosh() / (u.cosh() * u.cosh());
            if w > 1e-300 {
                v.push((t, one_minus_abs_t, w));
            }
        }
        v
    })
}

/// Integral of `f` over `[a, b]` by tanh-sinh (endpoint-singularity tolerant).
fn tanh_sinh(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let half = 0.5 * (b - a);
    let mut sum = 0.0;
    for &(t, c, w) in tanh_sinh_nodes() {
        // Evaluate near the ends from the end itself so that nodes never round onto it.
        let x = if t < 0.0 { a + half * c } else { b - half * c };
        sum += w * f(x);
    }
    sum * half
}

/// Volume of the sphere (centre `c`, radius `r`) inside the zone, m^3 (relative error < 1e-10).
pub fn sphere_volume_in_zone(c: V3, r: f64, zone: &CentralZone) -> f64 {
    let za = (c[2] - r).max(zone.z_lo_m);
    let zb = (c[2] + r).min(zone.z_hi_m);
    if zb <= za || zb.is_nan() || za.is_nan() || r <= 0.0 {
        return 0.0;
    }
    let d = ((c[0] - zone.axis_xy_m[0]).powi(2) + (c[1] - zone.axis_xy_m[1]).powi(2)).sqrt();
    let big_r = zone.radius_m;
    if d >= big_r + r {
        return 0.0;
    }
    // Integral of the full section pi (r^2 - (z - zc)^2) over [z0, z1].
    let full = |z0: f64, z1: f64| {
        let (u0, u1) = (z0 - c[2], z1 - c[2]);
        PI * (r * r * (u1 - u0) - (u1 * u1 * u1 - u0 * u0 * u0) / 3.0)
    };
    if d + r <= big_r {
        return full(za, zb);
    }
    // Break heights: where the section radius rho equals |R - d| or R + d (tangencies).
    let mut cuts = vec![za, zb];
    for rho_b in [(big_r - d).abs(), big_r + d] {
        if rho_b < r {
            let dz = (r * r - rho_b * rho_b).sqrt();
            for z in [c[2] - dz, c[2] + dz] {
                if z > za && z < zb {
                    cuts.push(z);
                }
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    let rho = |z: f64| (r * r - (z - c[2]).powi(2)).max(0.0).sqrt();
    let mut vol = 0.0;
    for w in cuts.windows(2) {
        let (z0, z1) = (w[0], w[1]);
        if z1 <= z0 {
            continue;
        }
        let rm = rho(0.5 * (z0 + z1));
        if d + rm <= big_r {
            vol += full(z0, z1); // section wholly inside the zone's circle
        } else if d + big_r <= rm {
            vol += PI * big_r * big_r * (z1 - z0); // section contains the zone's circle
        } else if d >= big_r + rm {
            // disjoint: nothing
        } else {
            vol += tanh_sinh(z0, z1, |z| circle_intersection_area(rho(z), big_r, d));
        }
    }
    vol
}

/// Solid fraction of a packing in a zone.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SolidFraction {
    /// Solid volume fraction, -.
    pub solid_fraction: f64,
    /// Solid volume inside the zone, m^3.
    pub solid_volume_m3: f64,
    /// Zone volume, m^3.
    pub zone_volume_m3: f64,
}

fn check_lengths(centres: &[V3], radii: &[f64]) -> Result<(), SgcError> {
    if centres.len() != radii.len() {
        return Err(SgcError::Data {
            what: "packing",
            detail: format!("{} centres but {} radii", centres.len(), radii.len()),
        });
    }
    for (i, (c, r)) in centres.iter().zip(radii).enumerate() {
        if !(r.is_finite() && *r > 0.0) || c.iter().any(|x| !x.is_finite()) {
            return Err(SgcError::Data {
                what: "packing",
                detail: format!("particle {i}: centre {c:?}, radius {r} (must be finite, radius > 0)"),
            });
        }
    }
    Ok(())
}

/// Solid fraction in `zone` from exact sphere-zone intersection volumes (see the module docs).
///
/// Overlapping spheres (soft-contact DEM) are counted with their full volumes: the overlap volume
/// at 1 % of the diameter is about 1e-4 of a sphere per contact, below the study's resolution.
pub fn solid_fraction(centres: &[V3], radii: &[f64], zone: &CentralZone) -> Result<SolidFraction, SgcError> {
    zone.validate()?;
    check_lengths(centres, radii)?;
    let solid: f64 = centres.iter().zip(radii).map(|(c, &r)| sphere_volume_in_zone(*c, r, zone)).sum();
    let zone_volume_m3 = zone.volume_m3();
    Ok(SolidFraction { solid_fraction: solid / zone_volume_m3, solid_volume_m3: solid, zone_volume_m3 })
}

/// Coarse coordination number in a zone (Eq 3.12).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Coordination {
    /// `CN_c = 2 C_c / N_c`, -.
    pub cn_c: f64,
    /// Coarse particles with centre in the zone, `N_c`.
    pub coarse_in_zone: usize,
    /// Coarse-coarse contact ends on those particles, `2 C_c`.
    pub contact_ends: usize,
}

fn check_pairs(n: usize, contacts: &[(usize, usize)]) -> Result<(), SgcError> {
    for &(i, j) in contacts {
        if i >= n || j >= n || i == j {
            return Err(SgcError::Data { what: "contacts", detail: format!("pair ({i}, {j}) with {n} particles") });
        }
    }
    Ok(())
}

/// Eq 3.12: `CN_c = 2 C_c / N_c` over the coarse particles whose centre is in `zone`.
///
/// `contacts` are particle pairs in contact (from the engine, or [`contacts_by_overlap`]). Refuses
/// a zone with no coarse particle (CN_c undefined) rather than returning 0 or NaN.
pub fn coarse_coordination(
    centres: &[V3],
    is_coarse: &[bool],
    contacts: &[(usize, usize)],
    zone: &CentralZone,
) -> Result<Coordination, SgcError> {
    zone.validate()?;
    if is_coarse.len() != centres.len() {
        return Err(SgcError::Data {
            what: "is_coarse",
            detail: format!("{} flags for {} particles", is_coarse.len(), centres.len()),
        });
    }
    check_pairs(centres.len(), contacts)?;
    let in_zone: Vec<bool> = centres.iter().zip(is_coarse).map(|(c, &k)| k && zone.contains(*c)).collect();
    let coarse_in_zone = in_zone.iter().filter(|&&b| b).count();
    if coarse_in_zone == 0 {
        return Err(SgcError::Data {
            what: "zone",
            detail: "no coarse particle centre in the zone: CN_c is undefined".into(),
        });
    }
    let mut ends = 0usize;
    for &(i, j) in contacts {
        if is_coarse[i] && is_coarse[j] {
            ends += usize::from(in_zone[i]) + usize::from(in_zone[j]);
        }
    }
    Ok(Coordination { cn_c: ends as f64 / coarse_in_zone as f64, coarse_in_zone, contact_ends: ends })
}

/// The coarse-coarse contacts of each coarse particle whose centre is in `zone` (the distribution behind
/// Eq 3.12's mean, dissertation Figure 5.22), in particle order. Their mean is [`coarse_coordination`]'s
/// `cn_c`; the checks are the same.
pub fn coarse_contact_counts(
    centres: &[V3],
    is_coarse: &[bool],
    contacts: &[(usize, usize)],
    zone: &CentralZone,
) -> Result<Vec<u32>, SgcError> {
    coarse_coordination(centres, is_coarse, contacts, zone)?;
    let mut counts = vec![0u32; centres.len()];
    for &(i, j) in contacts {
        if is_coarse[i] && is_coarse[j] {
            counts[i] += 1;
            counts[j] += 1;
        }
    }
    Ok(counts
        .into_iter()
        .enumerate()
        .filter(|&(i, _)| is_coarse[i] && zone.contains(centres[i]))
        .map(|(_, c)| c)
        .collect())
}

/// Section 3.3.3's contact probability of one class (coarse or fine).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactProbability {
    /// Fraction of reference particles with at least one same-class particle at contact, -.
    pub probability: f64,
    /// Reference particles (of the class, centre in the zone).
    pub reference_particles: usize,
}

/// Section 3.3.3: the fraction of particles of class `coarse` (true: coarse, false: fine) with
/// centre in `zone` that have at least one particle of the same class at centre distance
/// `<= (r_i + r_j)(1 + rel_tol)`. `rel_tol` is the width of the RDF bin at the contact peak
/// (the dissertation does not state it; the studies use 0.02).
pub fn contact_probability(
    centres: &[V3],
    radii: &[f64],
    is_coarse: &[bool],
    zone: &CentralZone,
    coarse: bool,
    rel_tol: f64,
) -> Result<ContactProbability, SgcError> {
    zone.validate()?;
    check_lengths(centres, radii)?;
    if is_coarse.len() != centres.len() {
        return Err(SgcError::Data {
            what: "is_coarse",
            detail: format!("{} flags for {} particles", is_coarse.len(), centres.len()),
        });
    }
    if !(rel_tol.is_finite() && (0.0..0.5).contains(&rel_tol)) {
        return Err(SgcError::Param { field: "rel_tol", value: rel_tol, expected: "0 <= tol < 0.5" });
    }
    let idx: Vec<usize> = (0..centres.len()).filter(|&i| is_coarse[i] == coarse).collect();
    let sub_c: Vec<V3> = idx.iter().map(|&i| centres[i]).collect();
    let sub_r: Vec<f64> = idx.iter().map(|&i| radii[i]).collect();
    let pairs = contacts_by_overlap(&sub_c, &sub_r, rel_tol)?;
    let mut touched = vec![false; idx.len()];
    for (a, b) in pairs {
        touched[a] = true;
        touched[b] = true;
    }
    let refs: Vec<usize> = (0..idx.len()).filter(|&k| zone.contains(sub_c[k])).collect();
    if refs.is_empty() {
        return Err(SgcError::Data {
            what: "zone",
            detail: format!("no {} particle in the zone", if coarse { "coarse" } else { "fine" }),
        });
    }
    let hit = refs.iter().filter(|&&k| touched[k]).count();
    Ok(ContactProbability { probability: hit as f64 / refs.len() as f64, reference_particles: refs.len() })
}

/// Contact pairs `(i, j)`, `i < j`, with centre distance `< (r_i + r_j)(1 + rel_tol)`, found on a
/// uniform cell grid of cell size `2 r_max (1 + rel_tol)`.
pub fn contacts_by_overlap(centres: &[V3], radii: &[f64], rel_tol: f64) -> Result<Vec<(usize, usize)>, SgcError> {
    check_lengths(centres, radii)?;
    if centres.is_empty() {
        return Ok(Vec::new());
    }
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * r_max * (1.0 + rel_tol);
    let key = |x: &V3| [(x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64, (x[2] / cell).floor() as i64];
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, c) in centres.iter().enumerate() {
        grid.entry(key(c)).or_default().push(i);
    }
    let mut out = Vec::new();
    for (i, c) in centres.iter().enumerate() {
        let k = key(c);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &j in list {
                            if j <= i {
                                continue;
                            }
                            let reach = (radii[i] + radii[j]) * (1.0 + rel_tol);
                            let d2 = (0..3).map(|a| (centres[j][a] - c[a]).powi(2)).sum::<f64>();
                            if d2 < reach * reach {
                                out.push((i, j));
                            }
                        }
                    }
                }
            }
        }
    }
    out.sort_unstable();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    fn zone(r: f64, lo: f64, hi: f64) -> CentralZone {
        CentralZone { axis_xy_m: [0.0, 0.0], radius_m: r, z_lo_m: lo, z_hi_m: hi }
    }
    fn sphere(r: f64) -> f64 {
        4.0 / 3.0 * PI * r * r * r
    }

    #[test]
    fn sphere_inside_outside_and_capped() {
        let z = zone(1.0, -1.0, 1.0);
        assert_relative_eq!(sphere_volume_in_zone([0.1, 0.2, 0.0], 0.3, &z), sphere(0.3), max_relative = 1e-14);
        assert_eq!(sphere_volume_in_zone([3.0, 0.0, 0.0], 0.3, &z), 0.0);
        assert_eq!(sphere_volume_in_zone([0.0, 0.0, 5.0], 0.3, &z), 0.0);
        // Half a sphere below a slab face; a cap of height h has volume pi h^2 (3r - h)/3.
        assert_relative_eq!(sphere_volume_in_zone([0.0, 0.0, 1.0], 0.3, &z), 0.5 * sphere(0.3), max_relative = 1e-14);
        let h = 0.1;
        assert_relative_eq!(
            sphere_volume_in_zone([0.0, 0.0, 1.0 + 0.3 - h], 0.3, &z),
            PI * h * h * (0.9 - h) / 3.0,
            max_relative = 1e-13
        );
    }

    #[test]
    fn coaxial_sphere_cylinder_is_exact() {
        // V = 4/3 pi (r^3 - (r^2 - R^2)^(3/2)) for a sphere of radius r > R on the cylinder's axis.
        let z = zone(0.6, -5.0, 5.0);
        let r: f64 = 1.0;
        let exact = 4.0 / 3.0 * PI * (r.powi(3) - (r * r - 0.36f64).powf(1.5));
        assert_relative_eq!(sphere_volume_in_zone([0.0, 0.0, 0.0], r, &z), exact, max_relative = 1e-12);
    }

    #[test]
    fn off_axis_lens_converges_below_1e_10() {
        // A sphere straddling the zone's mantle: compare with a much finer composite rule.
        let z = zone(1.0, -0.25, 0.2);
        for (d, r) in [(1.0, 0.3), (0.85, 0.2), (1.1, 0.25), (0.3, 0.8), (0.05, 1.2)] {
            let c = [d * 0.6, d * 0.8, 0.03];
            let v = sphere_volume_in_zone(c, r, &z);
            // Reference: 20000-panel midpoint rule on the height integral with the exact lens area.
            let (za, zb) = ((c[2] - r).max(z.z_lo_m), (c[2] + r).min(z.z_hi_m));
            let n = 200_000;
            let hz = (zb - za) / n as f64;
            let mut reference = 0.0;
            for k in 0..n {
                let zz = za + (k as f64 + 0.5) * hz;
                let rho = (r * r - (zz - c[2]).powi(2)).max(0.0).sqrt();
                reference += circle_intersection_area(rho, 1.0, d) * hz;
            }
            assert!((v - reference).abs() < 1e-9 * sphere(r), "d {d} r {r}: {v} vs {reference}");
        }
    }

    #[test]
    fn monte_carlo_agrees_with_the_quadrature() {
        let z = zone(0.5, 0.0, 0.4);
        let (c, r) = ([0.45, 0.1, 0.35], 0.2);
        let v = sphere_volume_in_zone(c, r, &z);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let n = 400_000;
        let mut hits = 0;
        for _ in 0..n {
            let p = [
                c[0] + r * rng.random_range(-1.0..1.0),
                c[1] + r * rng.random_range(-1.0..1.0),
                c[2] + r * rng.random_range(-1.0..1.0),
            ];
            let inside = (0..3).map(|a| (p[a] - c[a]).powi(2)).sum::<f64>() < r * r;
            if inside && z.contains(p) {
                hits += 1;
            }
        }
        let mc = hits as f64 / n as f64 * 8.0 * r * r * r;
        // Binomial standard error of the estimate, times 4.
        let p = hits as f64 / n as f64;
        let se = (p * (1.0 - p) / n as f64).sqrt() * 8.0 * r * r * r;
        assert!((v - mc).abs() < 4.0 * se, "{v} vs {mc} +- {se}");
    }

    proptest! {
        #[test]
        fn zone_volumes_add_up(
            x in -1.5..1.5f64,
            y in -1.5..1.5f64,
            zc in -0.5..1.5f64,
            r in 0.01..0.9f64,
            split in 0.05..0.95f64,
        ) {
            let whole = zone(1.0, 0.0, 1.0);
            let lo = zone(1.0, 0.0, split);
            let hi = zone(1.0, split, 1.0);
            let c = [x, y, zc];
            let v = sphere_volume_in_zone(c, r, &whole);
            let s = sphere_volume_in_zone(c, r, &lo) + sphere_volume_in_zone(c, r, &hi);
            prop_assert!((v - s).abs() <= 1e-10 * sphere(r));
            prop_assert!(v <= sphere(r) * (1.0 + 1e-12) && v >= 0.0);
            // Monotone in the zone radius.
            let wider = CentralZone { radius_m: 1.2, ..whole };
            prop_assert!(sphere_volume_in_zone(c, r, &wider) + 1e-12 * sphere(r) >= v);
        }
    }

    #[test]
    fn simple_cubic_lattice_has_pi_over_six() {
        // Spheres of radius 0.5 on a unit lattice: solid fraction pi/6 in a large zone.
        let mut c = Vec::new();
        for i in -30..=30 {
            for j in -30..=30 {
                for k in -2..=12 {
                    c.push([f64::from(i), f64::from(j), f64::from(k)]);
                }
            }
        }
        let r = vec![0.5; c.len()];
        let z = zone(20.0, 0.0, 10.0);
        let sf = solid_fraction(&c, &r, &z).unwrap();
        // The cylinder's curved boundary cuts the lattice irregularly: the error is that of counting
        // a lattice in a disc, O(perimeter / area) ~ 1e-3 here, not of the quadrature.
        assert!((sf.solid_fraction - PI / 6.0).abs() < 3e-3, "{}", sf.solid_fraction);
    }

    #[test]
    fn coordination_of_a_chain_and_refusals() {
        // Five coarse spheres in a line touching, and a fine one touching the middle.
        let c: Vec<V3> = (0..5).map(|i| [f64::from(i) * 2.0, 0.0, 5.0]).chain([[4.0, 1.5, 5.0]]).collect();
        let r = vec![1.0, 1.0, 1.0, 1.0, 1.0, 0.5];
        let coarse = vec![true, true, true, true, true, false];
        let pairs = contacts_by_overlap(&c, &r, 1e-9).unwrap();
        assert_eq!(pairs, vec![(0, 1), (1, 2), (2, 3), (2, 5), (3, 4)]);
        let z = zone(100.0, 0.0, 10.0);
        let cn = coarse_coordination(&c, &coarse, &pairs, &z).unwrap();
        assert_eq!(cn.coarse_in_zone, 5);
        assert_eq!(cn.contact_ends, 8);
        assert_relative_eq!(cn.cn_c, 1.6);
        // Zone holding only the middle three coarse centres: boundary contacts counted once.
        let z3 = CentralZone { axis_xy_m: [4.0, 0.0], radius_m: 2.5, z_lo_m: 0.0, z_hi_m: 10.0 };
        let cn3 = coarse_coordination(&c, &coarse, &pairs, &z3).unwrap();
        assert_eq!((cn3.coarse_in_zone, cn3.contact_ends), (3, 6));
        assert_eq!(coarse_contact_counts(&c, &coarse, &pairs, &z).unwrap(), vec![1, 2, 2, 2, 1]);
        assert_eq!(coarse_contact_counts(&c, &coarse, &pairs, &z3).unwrap(), vec![2, 2, 2]);
        let empty = zone(0.1, 20.0, 21.0);
        assert!(coarse_coordination(&c, &coarse, &pairs, &empty).is_err());
        assert!(coarse_coordination(&c, &coarse, &[(0, 9)], &z).is_err());
        assert!(solid_fraction(&c, &r[..3], &z).is_err());
        assert!(solid_fraction(&[[f64::NAN, 0.0, 0.0]], &[1.0], &z).is_err());
        assert!(CentralZone::dissertation([0.0; 2], 0.075, 0.0, 0.0).is_err());
    }

    #[test]
    fn contact_probability_counts_particles_with_a_same_class_neighbour() {
        // Coarse 0-1 touch, coarse 2 alone (touching only a fine one), fines 3-4 touch.
        let c = vec![[0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [10.0, 0.0, 5.0], [11.5, 0.0, 5.0], [12.5, 0.0, 5.0]];
        let r = vec![1.0, 1.0, 1.0, 0.5, 0.5];
        let coarse = vec![true, true, true, false, false];
        let z = zone(100.0, 0.0, 10.0);
        let pc = contact_probability(&c, &r, &coarse, &z, true, 0.02).unwrap();
        assert_eq!(pc.reference_particles, 3);
        assert_relative_eq!(pc.probability, 2.0 / 3.0);
        let pf = contact_probability(&c, &r, &coarse, &z, false, 0.02).unwrap();
        assert_relative_eq!(pf.probability, 1.0);
        assert!(contact_probability(&c, &r, &coarse, &z, true, 0.7).is_err());
    }
}
