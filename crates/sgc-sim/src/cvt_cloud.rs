//! The cloud of section 5.3.2: a constrained tessellation of the bin, one particle per cell.
//!
//! The dissertation packs its particles by a constrained Voronoi tessellation of the container whose cell volumes
//! follow a target distribution (random-move CVT, Figure 5.8), one particle per cell, filling it without crossing
//! it; the cloud then falls into the mould. Here the bin above the mould (the prism of 64 sides inscribed in the
//! mould's cylinder, from the bottom plate to the bin height) is tessellated by `voronoi_cvt::cvt::power_newton`
//! (a power diagram whose cells reach their target volumes to 1e-3), the target of each particle proportional to
//! its bounding sphere's volume; the particles are matched to the cells by rank (the largest particle to the
//! largest cell) and each is placed, in the orientation it was given, where it fits its cell with the widest
//! margin: `voronoi_cvt::fill::best_centre`, the exact linear program of the largest scale of a vertex set in a
//! convex cell, on the icosahedra circumscribing its member spheres. The particles keep the sizes of the
//! gradation (the dissertation scales them to fill their cells and then to the size distribution), so a particle
//! may not fit its cell: the cloud is checked for any member sphere that crosses the bin or another particle's,
//! and refused naming how many do, with the remedy (a lower `preparation.cloud_solid_fraction`, which here is the
//! bounding spheres' fraction of the bin).

use crate::error::SgcError;
use dem_core::math::V3;
use rand::SeedableRng;
use std::collections::HashMap;
use voronoi_cvt::cvt::{power_newton, PowerNewtonParams, TargetVolumes, Wasserstein};
use voronoi_cvt::{tessellate_power, Cell, Domain, TessellationParams};

/// Sides of the prism that stands for the bin's cylinder.
const BIN_SIDES: usize = 64;
/// Lloyd steps of the constrained tessellation.
const LLOYD_STEPS: usize = 8;

fn cvt_error(e: voronoi_cvt::VoronoiError) -> SgcError {
    SgcError::Data { what: "preparation.cloud", detail: format!("the tessellation of the bin failed: {e}") }
}

/// Reach of a particle from its centre: the radius of its bounding sphere about the centre, m.
pub fn reach(body: &[(V3, f64)]) -> f64 {
    body.iter().map(|(c, r)| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() + r).fold(0.0, f64::max)
}

/// Centres of `bodies` (member spheres relative to each particle's centre, as placed) in the bin of radius
/// `radius_m` and height `height_m` above `z = 0`, one per cell of a power tessellation of the bin whose cell
/// volumes are proportional to the particles' bounding-sphere volumes. Refuses a cloud in which a member sphere
/// crosses the bin's wall, floor or top, or another particle's member.
pub fn cvt_cloud(bodies: &[Vec<(V3, f64)>], radius_m: f64, height_m: f64, seed: u64) -> Result<Vec<V3>, SgcError> {
    let n = bodies.len();
    if n == 0 {
        return Err(SgcError::Data { what: "preparation.cloud", detail: "no particle".into() });
    }
    let reaches: Vec<f64> = bodies.iter().map(|b| reach(b)).collect();
    let domain = Domain::prism([0.0, 0.0], radius_m, 0.0, height_m, BIN_SIDES).map_err(cvt_error)?;
    let volumes: Vec<f64> = reaches.iter().map(|b| b * b * b).collect();
    let target = TargetVolumes::from_volumes(&volumes, domain.volume()).map_err(cvt_error)?;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed ^ 0x5EED_C7C7);
    let seeds = domain.random_seeds(n, &mut rng);
    let tess = TessellationParams { parallel: false, ..TessellationParams::default() };
    // Lloyd steps round the cells (a particle fits a round cell best); the volumes stay on target.
    let params =
        PowerNewtonParams { lloyd_steps: LLOYD_STEPS, volume_tolerance_rel: 1e-3, ..PowerNewtonParams::default() };
    let report = power_newton(&domain, &seeds, &target, &Wasserstein, &params, &tess).map_err(cvt_error)?;
    // Rank matching: the k-th smallest particle to the k-th smallest cell.
    let mut by_size: Vec<usize> = (0..n).collect();
    by_size.sort_by(|&a, &b| volumes[a].total_cmp(&volumes[b]).then(a.cmp(&b)));
    let mut by_cell: Vec<usize> = (0..n).collect();
    by_cell.sort_by(|&a, &b| report.cells[a].volume.total_cmp(&report.cells[b].volume).then(a.cmp(&b)));
    let cells: Vec<Cell> = tessellate_power(&domain, &report.seeds, &report.weights, &tess).map_err(cvt_error)?;
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut centres = vec![[0.0; 3]; n];
    for (&p, &c) in by_size.iter().zip(&by_cell) {
        let hull = circumscribing_vertices(&bodies[p]);
        centres[p] =
            voronoi_cvt::fill::best_centre(&cells[c], &identity, &hull).map_or(cells[c].centroid, |(centre, _)| centre);
    }
    let bad = crossings(bodies, &centres, radius_m, height_m);
    if bad > 0 {
        return Err(SgcError::Data {
            what: "preparation.cloud",
            detail: format!(
                "{bad} of {n} particles of the CVT cloud cross the bin or a neighbour (their sizes are the \
                 gradation's, not their cells'): lower preparation.cloud_solid_fraction or take cloud = \"rsa\""
            ),
        });
    }
    Ok(centres)
}

/// The vertices of an icosahedron around each member sphere (circumradius `r / 0.7947`, its inradius `r`): a
/// vertex set whose hull holds the particle.
fn circumscribing_vertices(body: &[(V3, f64)]) -> Vec<V3> {
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    let unit: Vec<V3> = [[0.0, 1.0, phi], [0.0, -1.0, phi], [0.0, 1.0, -phi], [0.0, -1.0, -phi]]
        .iter()
        .flat_map(|&[a, b, c]| [[a, b, c], [b, c, a], [c, a, b]])
        .map(|v: V3| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / l, v[1] / l, v[2] / l]
        })
        .collect();
    // Inradius over circumradius of the icosahedron: sqrt(3) (3 + sqrt 5) / 12 / sin(2 pi / 5).
    let ratio = 3f64.sqrt() * (3.0 + 5f64.sqrt()) / 12.0 / (2.0 * std::f64::consts::PI / 5.0).sin();
    body.iter()
        .flat_map(|(m, r)| {
            unit.iter().map(move |u| [m[0] + r / ratio * u[0], m[1] + r / ratio * u[1], m[2] + r / ratio * u[2]])
        })
        .collect()
}

/// Particles with a member sphere outside the bin or overlapping a member of another particle.
fn crossings(bodies: &[Vec<(V3, f64)>], centres: &[V3], radius_m: f64, height_m: f64) -> usize {
    let r_max = bodies.iter().flatten().map(|m| m.1).fold(0.0, f64::max);
    let cell = 2.0 * r_max;
    let key = |x: &V3| [(x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64, (x[2] / cell).floor() as i64];
    let mut grid: HashMap<[i64; 3], Vec<(usize, V3, f64)>> = HashMap::new();
    let mut bad = vec![false; bodies.len()];
    for (i, (body, x)) in bodies.iter().zip(centres).enumerate() {
        for (c, r) in body {
            let m = [x[0] + c[0], x[1] + c[1], x[2] + c[2]];
            if (m[0] * m[0] + m[1] * m[1]).sqrt() + r > radius_m || m[2] - r < 0.0 || m[2] + r > height_m {
                bad[i] = true;
            }
            grid.entry(key(&m)).or_default().push((i, m, *r));
        }
    }
    for (k, list) in &grid {
        for &(i, m, r) in list {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(other) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else { continue };
                        for &(j, q, rq) in other {
                            let d2: f64 = (0..3).map(|a| (q[a] - m[a]).powi(2)).sum();
                            if j != i && d2 < (r + rq) * (r + rq) {
                                bad[i] = true;
                            }
                        }
                    }
                }
            }
        }
    }
    bad.iter().filter(|&&b| b).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dimer(r: f64) -> Vec<(V3, f64)> {
        vec![([0.6 * r, 0.0, 0.0], r), ([-0.6 * r, 0.0, 0.0], r)]
    }

    #[test]
    fn the_cvt_cloud_places_every_particle_in_the_bin_apart_and_is_a_function_of_the_seed() {
        let bodies: Vec<Vec<(V3, f64)>> = (0..120).map(|i| dimer(1e-3 * (1.0 + 0.5 * (i % 3) as f64))).collect();
        let v: f64 = bodies.iter().map(|b| 4.0 / 3.0 * std::f64::consts::PI * reach(b).powi(3)).sum();
        let radius = 0.02;
        let height = v / (std::f64::consts::PI * radius * radius * 0.2);
        let a = cvt_cloud(&bodies, radius, height, 3).unwrap();
        assert_eq!(crossings(&bodies, &a, radius, height), 0);
        assert_eq!(a, cvt_cloud(&bodies, radius, height, 3).unwrap());
        assert_ne!(a, cvt_cloud(&bodies, radius, height, 4).unwrap());
        // Larger particles sit in larger cells: their mean distance to the nearest other centre is larger.
        let nearest = |i: usize| {
            (0..a.len())
                .filter(|&j| j != i)
                .map(|j| (0..3).map(|k| (a[i][k] - a[j][k]).powi(2)).sum::<f64>().sqrt())
                .fold(f64::INFINITY, f64::min)
        };
        let mean = |m: usize| {
            let v: Vec<f64> = (0..a.len()).filter(|i| i % 3 == m).map(nearest).collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        assert!(mean(2) > mean(0), "{} {}", mean(2), mean(0));
    }

    #[test]
    fn a_cloud_too_dense_for_its_particles_is_refused_naming_the_field() {
        let bodies: Vec<Vec<(V3, f64)>> = (0..60).map(|_| dimer(1e-3)).collect();
        let v: f64 = bodies.iter().map(|b| 4.0 / 3.0 * std::f64::consts::PI * reach(b).powi(3)).sum();
        let radius = 0.012;
        let height = v / (std::f64::consts::PI * radius * radius * 0.9);
        match cvt_cloud(&bodies, radius, height, 1) {
            Err(SgcError::Data { what, detail }) => {
                assert_eq!(what, "preparation.cloud");
                assert!(detail.contains("cloud_solid_fraction"), "{detail}");
            }
            other => panic!("{other:?}"),
        }
    }
}
