//! The tessellation: tiling, symmetry, voro++ fixtures, power cells and degenerate input.

use approx::assert_relative_eq;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use std::collections::HashMap;
use std::path::PathBuf;
use voronoi_cvt::{
    tessellate, tessellate_power, Cell, CellSummary, Domain, Neighbour, TessellationParams, VoronoiError,
};

fn params() -> TessellationParams {
    TessellationParams::default()
}

/// Checks the tiling invariants: volumes sum to the domain volume, volume-weighted centroids
/// give the domain centroid, and every interior face is shared by two cells with equal areas.
fn check_tiling(domain: &Domain, seeds: &[[f64; 3]], centroid: Option<[f64; 3]>) -> Vec<Cell> {
    let cells: Vec<Cell> = tessellate(domain, seeds, &params()).unwrap();
    let total: f64 = cells.iter().map(|c| c.volume).sum();
    // Rounding of ~100 flops per vertex on ~30 vertices per cell, summed over the cells.
    assert_relative_eq!(total, domain.volume(), max_relative = 1e-12);
    if let Some(c0) = centroid {
        for (a, expected) in c0.iter().enumerate() {
            let m: f64 = cells.iter().map(|c| c.volume * c.centroid[a]).sum::<f64>() / total;
            assert!((m - expected).abs() < 1e-12 * domain.length_scale(), "centroid axis {a}: {m} vs {expected}");
        }
    }
    let mut area: HashMap<(usize, usize), f64> = HashMap::new();
    for c in &cells {
        for f in &c.faces {
            if let Neighbour::Seed(j) = f.neighbour {
                area.insert((c.seed, j), f.area);
            }
            assert_ne!(f.neighbour, Neighbour::Wall(usize::MAX), "a bounding-box face survived");
        }
    }
    let l2 = domain.length_scale().powi(2);
    for (&(i, j), &a) in &area {
        let b = area.get(&(j, i)).copied().unwrap_or(0.0);
        assert!((a - b).abs() <= 1e-12 * l2, "face {i}-{j}: area {a} vs {b}");
    }
    cells
}

#[test]
fn single_seed_is_the_box_and_two_seeds_split_at_the_bisector() {
    let d = Domain::cuboid([0.0, 0.0, 0.0], [2.0, 1.0, 3.0]).unwrap();
    let cells: Vec<Cell> = tessellate(&d, &[[0.3, 0.2, 0.9]], &params()).unwrap();
    assert_relative_eq!(cells[0].volume, 6.0, max_relative = 1e-15);
    assert_eq!(cells[0].faces.len(), 6);
    assert!(cells[0].neighbours().is_empty());
    // Seeds at x = 0.2 and 1.0: the bisector is x = 0.6, so the volumes are 0.6*3 and 1.4*3.
    let cells: Vec<Cell> = tessellate(&d, &[[0.2, 0.5, 1.0], [1.0, 0.1, 2.0]], &params()).unwrap();
    let x_mid = {
        // The bisector of (0.2,0.5,1) and (1,0.1,2) is not axis-aligned; integrate exactly by
        // checking the total and the symmetry instead, and the axis-aligned case below.
        cells[0].volume + cells[1].volume
    };
    assert_relative_eq!(x_mid, 6.0, max_relative = 1e-14);
    let cells: Vec<Cell> = tessellate(&d, &[[0.2, 0.5, 1.0], [1.0, 0.5, 1.0]], &params()).unwrap();
    assert_relative_eq!(cells[0].volume, 1.8, max_relative = 1e-14);
    assert_relative_eq!(cells[1].volume, 4.2, max_relative = 1e-14);
    assert_relative_eq!(cells[0].centroid[0], 0.3, max_relative = 1e-14);
    assert_eq!(cells[0].neighbours(), vec![1]);
}

#[test]
fn random_seeds_tile_the_cube() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(11);
    let seeds = d.random_seeds(2000, &mut rng);
    check_tiling(&d, &seeds, Some([0.5; 3]));
}

#[test]
fn perfect_grid_is_degenerate_but_tiles() {
    // Every vertex of a cubic grid is shared by 8 cells: the most degenerate input.
    let d = Domain::unit_cube();
    let mut seeds = Vec::new();
    for k in 0..6 {
        for j in 0..6 {
            for i in 0..6 {
                seeds.push([(i as f64 + 0.5) / 6.0, (j as f64 + 0.5) / 6.0, (k as f64 + 0.5) / 6.0]);
            }
        }
    }
    let cells = check_tiling(&d, &seeds, Some([0.5; 3]));
    for c in &cells {
        assert_relative_eq!(c.volume, 1.0 / 216.0, max_relative = 1e-12);
        // Only the 6 face neighbours share a face of positive area.
        assert!(c.faces.iter().all(|f| f.area > 1e-3), "cell {} has a zero-area face", c.seed);
        assert!(c.neighbours().len() <= 6);
    }
}

#[test]
fn seeds_on_walls_corners_and_one_plane() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(12);
    let mut seeds = d.random_seeds(100, &mut rng);
    seeds.extend([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.5, 0.5], [1.0, 0.3, 0.0], [0.5, 1.0, 0.5]]);
    check_tiling(&d, &seeds, Some([0.5; 3]));
    // All seeds in one plane: every cell is a prism through the whole box.
    let flat: Vec<[f64; 3]> = d.random_seeds(50, &mut rng).into_iter().map(|p| [p[0], p[1], 0.5]).collect();
    let cells = check_tiling(&d, &flat, Some([0.5; 3]));
    for c in &cells {
        assert!(c.faces.iter().any(|f| f.neighbour == Neighbour::Wall(4)));
        assert!(c.faces.iter().any(|f| f.neighbour == Neighbour::Wall(5)));
    }
}

#[test]
fn flat_box_and_prism_tile() {
    let slab = Domain::cuboid([-1.0, 2.0, 0.0], [1.0, 3.0, 0.01]).unwrap();
    let mut rng = Pcg64::seed_from_u64(13);
    let seeds = slab.random_seeds(300, &mut rng);
    check_tiling(&slab, &seeds, Some([0.0, 2.5, 0.005]));
    let prism = Domain::prism([0.5, -0.5], 0.8, 0.0, 2.0, 24).unwrap();
    let seeds = prism.random_seeds(400, &mut rng);
    check_tiling(&prism, &seeds, Some([0.5, -0.5, 1.0]));
    // A single seed fills the prism.
    let cells: Vec<Cell> = tessellate(&prism, &[[0.5, -0.5, 1.0]], &params()).unwrap();
    assert_relative_eq!(cells[0].volume, prism.volume(), max_relative = 1e-13);
    assert_eq!(cells[0].faces.len(), 26);
}

#[test]
fn serial_and_parallel_are_bit_identical() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(14);
    let seeds = d.random_seeds(500, &mut rng);
    let a: Vec<CellSummary> = tessellate(&d, &seeds, &params()).unwrap();
    let b: Vec<CellSummary> = tessellate(&d, &seeds, &TessellationParams { parallel: false, ..params() }).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.volume.to_bits(), y.volume.to_bits());
        assert_eq!(x.faces, y.faces);
    }
}

#[test]
fn faces_bound_the_cell() {
    // Every vertex of a cell satisfies all its face planes; every face loop lies on its plane.
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(15);
    let seeds = d.random_seeds(200, &mut rng);
    let cells: Vec<Cell> = tessellate(&d, &seeds, &params()).unwrap();
    for c in &cells {
        for f in &c.faces {
            for v in &c.vertices {
                let s = f.normal[0] * v[0] + f.normal[1] * v[1] + f.normal[2] * v[2] - f.offset;
                assert!(s < 1e-13, "cell {} vertex outside a face by {s}", c.seed);
            }
            for &k in c.face_vertices(f) {
                let v = c.vertices[k as usize];
                let s = f.normal[0] * v[0] + f.normal[1] * v[1] + f.normal[2] * v[2] - f.offset;
                assert!(s.abs() < 1e-13);
            }
        }
    }
}

// ---------------------------------------------------------------- voro++ fixtures

fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/voronoi")
}

fn meta_value<'a>(meta: &'a str, key: &str) -> &'a str {
    meta.lines()
        .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim_start().strip_prefix('=')))
        .unwrap_or_else(|| panic!("meta key {key} missing"))
        .trim()
}

fn meta_array(meta: &str, key: &str) -> Vec<f64> {
    let v = meta_value(meta, key).trim_start_matches('[').trim_end_matches(']');
    v.split(',').map(|t| t.trim().parse().unwrap()).collect()
}

/// voro++'s volume and sorted seed neighbours of each cell.
type VoroCells = Vec<(f64, Vec<usize>)>;

fn load_fixture(name: &str) -> (Domain, Vec<[f64; 3]>, VoroCells) {
    let dir = fixture_dir();
    let meta = std::fs::read_to_string(dir.join(format!("{name}.meta.toml"))).unwrap();
    let domain = match meta_value(&meta, "domain") {
        "\"cuboid\"" => {
            let (lo, hi) = (meta_array(&meta, "lo"), meta_array(&meta, "hi"));
            Domain::cuboid([lo[0], lo[1], lo[2]], [hi[0], hi[1], hi[2]]).unwrap()
        }
        "\"prism\"" => {
            let c = meta_array(&meta, "center_xy");
            let num = |k: &str| meta_value(&meta, k).parse::<f64>().unwrap();
            Domain::prism([c[0], c[1]], num("radius"), num("z0"), num("z1"), num("sides") as usize).unwrap()
        }
        other => panic!("unknown domain {other}"),
    };
    let seeds: Vec<[f64; 3]> = std::fs::read_to_string(dir.join(format!("{name}.seeds.csv")))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let voro: VoroCells = std::fs::read_to_string(dir.join(format!("{name}.voro.txt")))
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut it = l.split_whitespace();
            assert_eq!(it.next().unwrap().parse::<usize>().unwrap(), i, "voro++ output is in input order (-o)");
            let v: f64 = it.next().unwrap().parse().unwrap();
            let mut nb: Vec<usize> =
                it.map(|t| t.parse::<i64>().unwrap()).filter(|&j| j >= 0).map(|j| j as usize).collect();
            nb.sort_unstable();
            (v, nb)
        })
        .collect();
    assert_eq!(voro.len(), seeds.len());
    (domain, seeds, voro)
}

#[test]
fn neighbour_sets_and_volumes_equal_voro_plus_plus() {
    for name in
        ["random_50_cube", "random_500_cube", "random_200_slab", "perturbed_grid_125_cube", "random_300_prism12"]
    {
        let (domain, seeds, voro) = load_fixture(name);
        let cells: Vec<CellSummary> = tessellate(&domain, &seeds, &params()).unwrap();
        for (c, (v, nb)) in cells.iter().zip(&voro) {
            assert_eq!(&c.neighbours(), nb, "{name}: cell {} neighbours differ from voro++", c.seed);
            // voro++ prints volumes with %g (6 significant digits): 5e-6 relative at worst.
            assert_relative_eq!(c.volume, *v, max_relative = 1e-5);
        }
        let total: f64 = cells.iter().map(|c| c.volume).sum();
        assert_relative_eq!(total, domain.volume(), max_relative = 1e-12);
    }
}

// ---------------------------------------------------------------- power cells

#[test]
fn power_cells_with_equal_weights_are_voronoi_cells() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(16);
    let seeds = d.random_seeds(300, &mut rng);
    let v: Vec<CellSummary> = tessellate(&d, &seeds, &params()).unwrap();
    let p: Vec<CellSummary> = tessellate_power(&d, &seeds, &vec![0.37; 300], &params()).unwrap();
    for (a, b) in v.iter().zip(&p) {
        assert_relative_eq!(a.volume, b.volume, max_relative = 1e-12);
        assert_eq!(a.neighbours(), b.neighbours());
    }
}

#[test]
fn power_cells_tile_and_can_be_empty() {
    let d = Domain::unit_cube();
    // Two seeds at x = 0.25 and 0.75 with weights w0 - w1 = 0.2: the plane moves to
    // x = 0.5 + (w0 - w1) / (2 * 0.5) = 0.7.
    let s = [[0.25, 0.5, 0.5], [0.75, 0.5, 0.5]];
    let cells: Vec<CellSummary> = tessellate_power(&d, &s, &[0.2, 0.0], &params()).unwrap();
    assert_relative_eq!(cells[0].volume, 0.7, max_relative = 1e-14);
    // A seed whose weight is far below its neighbours' has an empty cell.
    let s = [[0.25, 0.5, 0.5], [0.75, 0.5, 0.5], [0.5, 0.5, 0.5]];
    let cells: Vec<CellSummary> = tessellate_power(&d, &s, &[1.0, 1.0, 0.0], &params()).unwrap();
    assert_eq!(cells[2].volume, 0.0);
    assert!(cells[2].faces.is_empty());
    assert_relative_eq!(cells[0].volume + cells[1].volume, 1.0, max_relative = 1e-14);
    let mut rng = Pcg64::seed_from_u64(17);
    let seeds = d.random_seeds(400, &mut rng);
    let w: Vec<f64> = (0..400).map(|i| 1e-3 * ((i * 37) % 11) as f64).collect();
    let cells: Vec<CellSummary> = tessellate_power(&d, &seeds, &w, &params()).unwrap();
    assert_relative_eq!(cells.iter().map(|c| c.volume).sum::<f64>(), 1.0, max_relative = 1e-12);
}

// ---------------------------------------------------------------- refusals

#[test]
fn degenerate_input_is_refused_with_the_culprit() {
    let d = Domain::unit_cube();
    let p = params();
    let r = tessellate::<CellSummary>(&d, &[[0.1, 0.2, 0.3], [0.5, 0.5, 0.5], [0.1, 0.2, 0.3]], &p);
    assert!(matches!(r, Err(VoronoiError::CoincidentSeeds { first: 0, second: 2, .. })), "{r:?}");
    let r = tessellate::<CellSummary>(&d, &[[0.1, 0.2, 0.3], [0.1, 0.2, 0.3 + 1e-12]], &p);
    assert!(matches!(r, Err(VoronoiError::CoincidentSeeds { .. })), "{r:?}");
    // Just above the tolerance the two thin cells still tile.
    let cells: Vec<CellSummary> = tessellate(&d, &[[0.1, 0.2, 0.3], [0.1, 0.2, 0.3 + 1e-9]], &p).unwrap();
    assert_relative_eq!(cells[0].volume + cells[1].volume, 1.0, max_relative = 1e-12);
    let r = tessellate::<CellSummary>(&d, &[[0.1, f64::NAN, 0.3]], &p);
    assert!(matches!(r, Err(VoronoiError::NonFiniteSeed { index: 0, .. })), "{r:?}");
    let r = tessellate::<CellSummary>(&d, &[[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]], &p);
    assert!(matches!(r, Err(VoronoiError::SeedOutsideDomain { index: 1, .. })), "{r:?}");
    assert!(matches!(tessellate::<CellSummary>(&d, &[], &p), Err(VoronoiError::NoSeeds)));
    assert!(matches!(Domain::cuboid([0.0; 3], [1.0, 1.0, 0.0]), Err(VoronoiError::DegenerateDomain { .. })));
    assert!(matches!(Domain::cuboid([0.0; 3], [1.0, f64::NAN, 1.0]), Err(VoronoiError::DegenerateDomain { .. })));
    assert!(matches!(Domain::prism([0.0; 2], 1.0, 0.0, 1.0, 2), Err(VoronoiError::DegenerateDomain { .. })));
    assert!(matches!(Domain::prism([0.0; 2], -1.0, 0.0, 1.0, 8), Err(VoronoiError::DegenerateDomain { .. })));
    let prism = Domain::prism([0.0; 2], 1.0, 0.0, 1.0, 8).unwrap();
    let r = tessellate::<CellSummary>(&prism, &[[0.99, 0.99, 0.5]], &p);
    assert!(matches!(r, Err(VoronoiError::SeedOutsideDomain { index: 0, .. })), "{r:?}");
    let r = tessellate_power::<CellSummary>(&d, &[[0.5; 3]], &[f64::INFINITY], &p);
    assert!(matches!(r, Err(VoronoiError::NonFiniteWeight { index: 0, .. })), "{r:?}");
    let r = tessellate_power::<CellSummary>(&d, &[[0.5; 3]], &[0.0, 1.0], &p);
    assert!(matches!(r, Err(VoronoiError::LengthMismatch { .. })), "{r:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn any_seed_set_tiles_the_box(
        pts in prop::collection::vec((0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0), 1..80),
        snap in 0u32..3,
    ) {
        // Optionally snap coordinates to a coarse lattice to provoke degenerate (cospherical) sets.
        let q = |x: f64| if snap == 0 { x } else { (x * 4.0 * snap as f64).round() / (4.0 * snap as f64) };
        let mut seeds: Vec<[f64; 3]> = pts.iter().map(|&(x, y, z)| [q(x), q(y), q(z)]).collect();
        seeds.sort_by(|a, b| a.partial_cmp(b).unwrap());
        seeds.dedup();
        let d = Domain::cuboid([0.0; 3], [1.0; 3]).unwrap();
        let cells: Vec<CellSummary> = tessellate(&d, &seeds, &params()).unwrap();
        let total: f64 = cells.iter().map(|c| c.volume).sum();
        prop_assert!((total - 1.0).abs() < 1e-12, "total {}", total);
        for c in &cells {
            prop_assert!(c.volume > 0.0 && c.volume.is_finite());
        }
    }
}
