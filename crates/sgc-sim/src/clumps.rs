//! Clump specimens: the coarse particles as rigid clumps of overlapping spheres (chapter 5's shape study,
//! ODEC clumps of star-shaped particles; dem-core's `Clumps`).
//!
//! The compactor takes templates, not shapes: a template is a list of member spheres in a particle frame
//! ([`crate::spec::ClumpTemplate`]), made by whoever knows the shape (`cargo xtask sgc-force-pdf` builds them
//! with shape-gen's generator and ODEC for the classes of Table 5.7), so `sgc-sim` does not depend on
//! `shape-gen`.
//!
//! * **Normalisation** ([`prepare`]): the union volume `V` and centre of mass of each template come from
//!   `dem_core::clump::mass_properties` (exact sphere sums minus a midpoint quadrature of the overlap lenses,
//!   `quadrature_points_per_min_radius` points per smallest member radius); the members are moved to the centre
//!   of mass and scaled by `(pi/6 / V)^(1/3)`, so the template has a volume-equivalent diameter of 1. A particle
//!   of diameter `d` (the gradation's, or the binary mixture's coarse size) is the template scaled by `d`: its
//!   union volume is the sphere's, so the solid volume, the particle counts of Eq 3.14 and %Gmm are unchanged.
//!   The engine recomputes the mass properties of each placed clump with the same rule; on a rotated clump the
//!   grid-aligned quadrature gives a volume that differs by about 1e-3 (10 points per radius), the accuracy of the
//!   specimen's solid volume.
//! * **Placement** ([`placements`]): template `k` drawn uniformly, orientation uniform on SO(3) (Shoemake's
//!   quaternion from three uniforms), both from one `Pcg64` stream of the spec's seed; the cloud ([`cloud`])
//!   places the particles by random sequential addition with member-against-member overlap checks, so the bin
//!   height follows from the particles' real volume and `preparation.cloud_solid_fraction`.
//! * **Measures** on the final state ([`ParticleView`]): particles are the free spheres and the clumps (centre of
//!   mass, volume-equivalent radius); two particles touch when any of their members overlap. The zone solid
//!   fraction counts each clump as its volume-equivalent sphere at its centre of mass (exact for clumps wholly
//!   inside or outside the zone; the zone's boundary cuts about a tenth of them at these sizes, so it is an
//!   approximation of the order of the boundary clumps' shape effect); the contact probability of section
//!   3.3.3 (defined on sphere radii) is not reported.
//!
//! Refused: no template, a template without members, non-finite or non-positive member data, more than
//! [`MAX_MEMBERS`] members, a quadrature below 4 points per radius.

use crate::error::SgcError;
use crate::spec::ClumpTemplates;
use dem_core::math::V3;
use dem_core::math::{quat_normalize, quat_rotate, Quat};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

/// Most members per template.
pub const MAX_MEMBERS: usize = 200;

/// Checks the templates of a spec.
pub fn validate(t: &ClumpTemplates) -> Result<(), SgcError> {
    if t.templates.is_empty() {
        return Err(SgcError::Param { field: "clumps.templates", value: 0.0, expected: "at least one template" });
    }
    if t.quadrature_points_per_min_radius < 4 {
        return Err(SgcError::Param {
            field: "clumps.quadrature_points_per_min_radius",
            value: t.quadrature_points_per_min_radius as f64,
            expected: ">= 4",
        });
    }
    if !(t.dt_factor.is_finite() && t.dt_factor > 0.0 && t.dt_factor <= 1.0) {
        return Err(SgcError::Param { field: "clumps.dt_factor", value: t.dt_factor, expected: "0 < f <= 1" });
    }
    if let Some(a) = &t.assignment {
        if let Some((i, k)) = a.iter().enumerate().find(|(_, k)| **k >= t.templates.len()) {
            return Err(SgcError::Data {
                what: "clumps.assignment",
                detail: format!(
                    "particle {} names template {k}, but there are {} templates (0-based)",
                    i + 1,
                    t.templates.len()
                ),
            });
        }
    }
    for (k, tpl) in t.templates.iter().enumerate() {
        if tpl.members.is_empty() || tpl.members.len() > MAX_MEMBERS {
            return Err(SgcError::Data {
                what: "clumps.templates",
                detail: format!("template {k} ({}) has {} members (1..={MAX_MEMBERS})", tpl.name, tpl.members.len()),
            });
        }
        for (i, m) in tpl.members.iter().enumerate() {
            if m.iter().any(|v| !v.is_finite()) || m[3] <= 0.0 {
                return Err(SgcError::Data {
                    what: "clumps.templates",
                    detail: format!("template {k} ({}) member {i} = {m:?}: finite centre and radius > 0", tpl.name),
                });
            }
        }
    }
    Ok(())
}

/// A template normalised to a volume-equivalent diameter of 1, centred on its centre of mass.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitTemplate {
    /// Label.
    pub name: String,
    /// Members (centre, radius) for a volume-equivalent diameter of 1.
    pub members: Vec<(V3, f64)>,
    /// Bounding radius about the centre of mass (largest `|c| + r`), for diameter 1.
    pub bounding_radius: f64,
    /// Union volume before normalisation divided by the normalised one (diagnostic: the scale cubed).
    pub scale: f64,
}

/// Normalises the templates (module docs).
pub fn prepare(t: &ClumpTemplates) -> Result<Vec<UnitTemplate>, SgcError> {
    validate(t)?;
    let q = dem_core::ClumpQuadrature { points_per_min_radius: t.quadrature_points_per_min_radius };
    let mut out = Vec::with_capacity(t.templates.len());
    for (k, tpl) in t.templates.iter().enumerate() {
        let members: Vec<(V3, f64)> = tpl.members.iter().map(|m| ([m[0], m[1], m[2]], m[3])).collect();
        let mp = dem_core::clump::mass_properties(k, &members, 1.0, q)
            .map_err(|e| SgcError::Data { what: "clumps.templates", detail: e.to_string() })?;
        let s = (PI / 6.0 / mp.volume_m3).cbrt();
        let unit: Vec<(V3, f64)> = members
            .iter()
            .map(|(c, r)| {
                ([s * (c[0] - mp.centre_m[0]), s * (c[1] - mp.centre_m[1]), s * (c[2] - mp.centre_m[2])], s * r)
            })
            .collect();
        let b = unit.iter().map(|(c, r)| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() + r).fold(0.0, f64::max);
        out.push(UnitTemplate { name: tpl.name.clone(), members: unit, bounding_radius: b, scale: s });
    }
    Ok(out)
}

/// A clump placed in the specimen: which template, turned how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Template index.
    pub template: usize,
    /// Orientation (body to world).
    pub orientation: Quat,
}

/// Template and orientation of `n` clumps, from the spec's seed (module docs). With an `assignment` (one
/// template index per clump, [`crate::spec::ClumpTemplates::assignment`]) the templates are taken from it and only
/// the orientations are drawn (from the same stream, so they do not depend on the assignment).
pub fn placements(
    n: usize,
    templates: usize,
    seed: u64,
    assignment: Option<&[usize]>,
) -> Result<Vec<Placement>, SgcError> {
    if let Some(a) = assignment {
        if a.len() != n {
            return Err(SgcError::Data {
                what: "clumps.assignment",
                detail: format!("{} entries for {n} coarse particles", a.len()),
            });
        }
    }
    // A stream of its own, so the cloud's stream is the sphere specimen's.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed ^ 0x636c_756d_7073_0001);
    Ok((0..n)
        .map(|i| {
            let drawn = rng.random_range(0..templates.max(1));
            let template = assignment.map_or(drawn, |a| a[i]);
            // Shoemake (1992): uniform unit quaternion.
            let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
            let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
            let q = [
                a * (2.0 * PI * u2).sin(),
                a * (2.0 * PI * u2).cos(),
                b * (2.0 * PI * u3).sin(),
                b * (2.0 * PI * u3).cos(),
            ];
            Placement { template, orientation: quat_normalize(q) }
        })
        .collect())
}

/// The world members of a clump of template `t`, diameter `d_m`, at `centre`, turned by `orientation`.
pub fn world_members(t: &UnitTemplate, d_m: f64, centre: V3, orientation: Quat) -> Vec<(V3, f64)> {
    t.members
        .iter()
        .map(|(c, r)| {
            let x = quat_rotate(orientation, [d_m * c[0], d_m * c[1], d_m * c[2]]);
            ([centre[0] + x[0], centre[1] + x[1], centre[2] + x[2]], d_m * r)
        })
        .collect()
}

/// A non-overlapping cloud of spheres and clumps in a vertical cylinder of radius `radius_m` from `z = 0` to
/// `height_m` (random sequential addition in the order given, as [`crate::specimen::cloud`] does for spheres):
/// `bodies[i]` is the body-frame member list of particle `i` (world orientation applied, centre of mass at the
/// origin; a sphere is one member at the origin). Overlaps are checked member against member, so the cloud's
/// solid fraction is that of the particles' real volume, not of their bounding spheres (12 times larger for
/// Table 5.7's flattest class). Refused when a particle cannot be placed in 10^4 tries.
pub fn cloud(bodies: &[Vec<(V3, f64)>], radius_m: f64, height_m: f64, seed: u64) -> Result<Vec<V3>, SgcError> {
    use std::collections::HashMap;
    let r_member = bodies.iter().flatten().map(|m| m.1).fold(0.0, f64::max);
    let reach = |b: &Vec<(V3, f64)>| {
        b.iter().map(|(c, r)| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() + r).fold(0.0, f64::max)
    };
    let b_max = bodies.iter().map(reach).fold(0.0, f64::max);
    if !(r_member > 0.0 && radius_m > b_max && height_m > 2.0 * b_max) {
        return Err(SgcError::Data {
            what: "cloud",
            detail: format!("bin radius {radius_m} m / height {height_m} m too small for particles of reach {b_max} m"),
        });
    }
    let cell = 2.0 * r_member;
    let key = |x: &V3| [(x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64, (x[2] / cell).floor() as i64];
    let mut grid: HashMap<[i64; 3], Vec<(V3, f64)>> = HashMap::new();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut out = Vec::with_capacity(bodies.len());
    for (i, body) in bodies.iter().enumerate() {
        let b = reach(body);
        let mut placed = None;
        'tries: for _ in 0..10_000 {
            let rho = radius_m * rng.random::<f64>().sqrt();
            let phi = 2.0 * PI * rng.random::<f64>();
            let z = b + (height_m - 2.0 * b) * rng.random::<f64>();
            let x = [rho * phi.cos(), rho * phi.sin(), z];
            for (c, r) in body {
                let m = [x[0] + c[0], x[1] + c[1], x[2] + c[2]];
                if (m[0] * m[0] + m[1] * m[1]).sqrt() + r > radius_m {
                    continue 'tries;
                }
                let k = key(&m);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                                for (q, rq) in list {
                                    let d2: f64 = (0..3).map(|a| (q[a] - m[a]).powi(2)).sum();
                                    if d2 < (r + rq) * (r + rq) {
                                        continue 'tries;
                                    }
                                }
                            }
                        }
                    }
                }
            }
            placed = Some(x);
            break;
        }
        let x = placed.ok_or_else(|| SgcError::Data {
            what: "cloud",
            detail: format!(
                "particle {i} (reach {b} m) could not be placed in 10^4 tries: lower preparation.cloud_solid_fraction"
            ),
        })?;
        for (c, r) in body {
            let m = [x[0] + c[0], x[1] + c[1], x[2] + c[2]];
            grid.entry(key(&m)).or_default().push((m, *r));
        }
        out.push(x);
    }
    Ok(out)
}

/// Particles (free spheres and clumps) of a scene with clumps, for the packing measures.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleView {
    /// Centre of each particle (sphere centre, clump centre of mass), m.
    pub centres: Vec<V3>,
    /// Volume-equivalent radius, m.
    pub radii_m: Vec<f64>,
    /// Particle index of each sphere of the scene (user order).
    pub particle_of_sphere: Vec<usize>,
}

impl ParticleView {
    /// Particle pairs with at least one overlapping member pair (`sphere_pairs` from
    /// [`crate::measure::contacts_by_overlap`] on the member spheres), each pair once, members of one clump
    /// left out.
    pub fn particle_pairs(&self, sphere_pairs: &[(usize, usize)]) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = sphere_pairs
            .iter()
            .map(|&(i, j)| {
                let (a, b) = (self.particle_of_sphere[i], self.particle_of_sphere[j]);
                (a.min(b), a.max(b))
            })
            .filter(|(a, b)| a != b)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::ClumpTemplate;

    fn two_ball() -> ClumpTemplates {
        ClumpTemplates {
            templates: vec![ClumpTemplate {
                name: "pair".into(),
                members: vec![[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]],
            }],
            quadrature_points_per_min_radius: 20,
            dt_factor: 0.5,
            assignment: None,
        }
    }

    #[test]
    fn templates_are_scaled_to_unit_equivalent_diameter_about_their_centre() {
        let u = prepare(&two_ball()).unwrap();
        let t = &u[0];
        // Union of two unit spheres at distance 1: V = 2 (4/3 pi) - lens, lens = pi (4 r + d)(2 r - d)^2 / 12.
        let v = 2.0 * 4.0 / 3.0 * PI - PI * (4.0 + 1.0) * 1.0 / 12.0;
        let s = (PI / 6.0 / v).cbrt();
        assert!((t.scale / s - 1.0).abs() < 2e-3, "{} vs {s}", t.scale);
        // Centred: the two members sit at -s/2 and +s/2.
        assert!((t.members[0].0[0] + 0.5 * t.scale).abs() < 1e-9 && (t.members[1].0[0] - 0.5 * t.scale).abs() < 1e-9);
        assert!((t.bounding_radius - 1.5 * t.scale).abs() < 1e-12);
        // A placed clump keeps its shape: member distance d s, radii d s.
        let p = placements(3, 1, 9, None).unwrap();
        let w = world_members(t, 2e-3, [0.01, 0.0, 0.02], p[0].orientation);
        let dist: f64 = (0..3).map(|a| (w[0].0[a] - w[1].0[a]).powi(2)).sum::<f64>().sqrt();
        assert!((dist - 2e-3 * t.scale).abs() < 1e-15 && (w[0].1 - 2e-3 * t.scale).abs() < 1e-18);
        assert_eq!(placements(3, 1, 9, None).unwrap(), p);
        // An assignment sets the templates and leaves the orientations as drawn.
        let a = placements(3, 2, 9, Some(&[1, 0, 1])).unwrap();
        assert_eq!(a.iter().map(|q| q.template).collect::<Vec<_>>(), vec![1, 0, 1]);
        let drawn = placements(3, 2, 9, None).unwrap();
        assert!(a.iter().zip(&drawn).all(|(x, y)| x.orientation == y.orientation));
        assert!(placements(3, 2, 9, Some(&[1, 0])).is_err());
        assert_ne!(placements(3, 1, 10, None).unwrap(), p);
    }

    #[test]
    fn bad_templates_are_refused_with_the_field() {
        let mut t = two_ball();
        t.templates[0].members[1][3] = 0.0;
        assert!(validate(&t).unwrap_err().to_string().contains("member 1"));
        t.templates[0].members[1][3] = f64::NAN;
        assert!(validate(&t).is_err());
        t.templates[0].members.clear();
        assert!(validate(&t).is_err());
        t.templates.clear();
        assert!(validate(&t).is_err());
        let mut q = two_ball();
        q.quadrature_points_per_min_radius = 2;
        assert!(validate(&q).unwrap_err().to_string().contains("quadrature"));
    }

    #[test]
    fn particle_pairs_merge_member_contacts() {
        let v =
            ParticleView { centres: vec![[0.0; 3]; 3], radii_m: vec![1.0; 3], particle_of_sphere: vec![0, 1, 1, 2, 2] };
        // Sphere 1-2 are one clump (ignored), 0-1 and 0-2 are one particle pair, 2-3 and 1-4 another.
        assert_eq!(v.particle_pairs(&[(1, 2), (0, 1), (0, 2), (2, 3), (1, 4)]), vec![(0, 1), (1, 2)]);
    }
}
