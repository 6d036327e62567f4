//! The "settle" benchmark scene, generated from its specification.
//!
//! N monodisperse spheres (d = 2 mm, density 2600 kg/m3, E = 5e7 Pa, Poisson 0.3, mu = 0.7,
//! normal restitution 0.5) in a rigid box of six planes x, y in [0, L], z in [0, H_box], with
//! L = sqrt(N v / (0.6 * 0.020)) so that the settled bed is about 20 mm high. The initial cloud
//! is built by random sequential addition (RSA) at solid fraction 0.30 of the volume accessible
//! to the centres, at rest, with a `Pcg64` seeded explicitly (12345 by default). The time step
//! is 0.3 times the Rayleigh time step (LIGGGHTS `fix check/timestep/gran`):
//! dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).

use anyhow::{bail, Context, Result};
use rand::Rng;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use std::fmt::Write as _;
use std::path::Path;

/// Particle diameter of the scene (m).
pub const DIAMETER_M: f64 = 2e-3;
/// Particle density (kg/m3).
pub const DENSITY_KG_M3: f64 = 2600.0;
/// Young's modulus (Pa).
pub const YOUNGS_MODULUS_PA: f64 = 5e7;
/// Poisson's ratio.
pub const POISSON_RATIO: f64 = 0.3;
/// Coulomb friction coefficient, sphere-sphere and sphere-wall (tan 35 deg).
pub const FRICTION: f64 = 0.7;
/// Normal coefficient of restitution.
pub const RESTITUTION: f64 = 0.5;
/// Gravity along -z (m/s2).
pub const GRAVITY_M_S2: f64 = 9.81;
/// Target settled bed height (m).
const BED_HEIGHT_M: f64 = 20e-3;
/// Solid fraction assumed for the settled bed when sizing the box.
const BED_SOLID_FRACTION: f64 = 0.6;
/// Solid fraction of the initial cloud (of the volume accessible to the centres).
const CLOUD_SOLID_FRACTION: f64 = 0.30;
/// dt as a fraction of the Rayleigh time step.
pub const DT_FRACTION_OF_RAYLEIGH: f64 = 0.3;
/// Steps of segment 1 ("settle").
pub const SETTLE_STEPS: u64 = 10_000;

/// Rayleigh time step (s) of a sphere of radius `radius_m` (LIGGGHTS `fix check/timestep/gran`).
pub fn rayleigh_dt_s(radius_m: f64, density_kg_m3: f64, youngs_modulus_pa: f64, poisson: f64) -> f64 {
    let shear_modulus_pa = youngs_modulus_pa / (2.0 * (1.0 + poisson));
    std::f64::consts::PI * radius_m * (density_kg_m3 / shear_modulus_pa).sqrt() / (0.1631 * poisson + 0.8766)
}

/// Steps of segment 2 ("dense") for a scene of `n` spheres, per the scene specification.
pub fn dense_steps(n: usize) -> u64 {
    match n {
        0..=1000 => 40_000,
        1001..=5000 => 5_000,
        _ => 2_000,
    }
}

/// One settle scene: box, time step and the initial sphere centres.
#[derive(Debug, Clone)]
pub struct SettleScene {
    /// Number of spheres.
    pub n: usize,
    /// Box side in x and y (m).
    pub box_side_m: f64,
    /// Height of the top wall (m).
    pub box_height_m: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Sphere radii (m): all 1 mm in the benchmark scene, uniform in [q, 1] mm with `--radius-ratio q`.
    pub radii_m: Vec<f64>,
    /// Initial centres (m).
    pub centres_m: Vec<[f64; 3]>,
    /// The clump of each sphere (the dimer scene, [`SettleScene::generate_dimers`]); empty for free spheres.
    pub body: Vec<u32>,
    /// Where the cloud came from (seed or file), for the report.
    pub origin: String,
}

impl SettleScene {
    fn dimensions(n: usize) -> (f64, f64, f64) {
        let sphere_volume_m3 = std::f64::consts::PI / 6.0 * DIAMETER_M.powi(3);
        Self::dimensions_for_volume(n as f64 * sphere_volume_m3)
    }

    /// Box side, cloud height and box height for spheres of total volume `volume_m3` (at most 2 mm across).
    fn dimensions_for_volume(volume_m3: f64) -> (f64, f64, f64) {
        let side = (volume_m3 / (BED_SOLID_FRACTION * BED_HEIGHT_M)).sqrt();
        let cloud_height = volume_m3 / (CLOUD_SOLID_FRACTION * (side - DIAMETER_M).powi(2)) + DIAMETER_M;
        (side, cloud_height, cloud_height + 2.0 * DIAMETER_M)
    }

    /// 0.3 Rayleigh steps of the smallest sphere.
    fn dt_for(r_min_m: f64) -> f64 {
        DT_FRACTION_OF_RAYLEIGH * rayleigh_dt_s(r_min_m, DENSITY_KG_M3, YOUNGS_MODULUS_PA, POISSON_RATIO)
    }

    fn dt() -> f64 {
        Self::dt_for(DIAMETER_M / 2.0)
    }

    /// The largest radius (m).
    #[cfg(test)]
    pub fn max_radius_m(&self) -> f64 {
        self.radii_m.iter().copied().fold(0.0, f64::max)
    }

    /// Builds the scene by random sequential addition with `Pcg64::seed_from_u64(seed)`.
    ///
    /// A trial centre is uniform in the accessible box and accepted when no accepted centre is
    /// closer than `1.0001 d`; a cell grid of side >= d keeps each trial O(1). Fails after
    /// `200 n` trials (cannot happen at solid fraction 0.30).
    pub fn generate(n: usize, seed: u64) -> Result<Self> {
        Self::generate_polydisperse(n, seed, 1.0)
    }

    /// [`Self::generate`] with radii drawn uniform in [q, 1] mm (by number) from the same generator, before
    /// the centres, for `radius_ratio` q in [0.1, 1]; q = 1 draws no radius and gives exactly the benchmark's
    /// cloud. The box is sized from the spheres' total volume as for the benchmark, two spheres may not come
    /// closer than `1.0001 (r_i + r_j)`, and dt is 0.3 Rayleigh steps of the smallest sphere.
    pub fn generate_polydisperse(n: usize, seed: u64, radius_ratio: f64) -> Result<Self> {
        if n == 0 {
            bail!("settle scene: n must be positive, got 0");
        }
        if !(radius_ratio.is_finite() && (0.1..=1.0).contains(&radius_ratio)) {
            bail!("settle scene: --radius-ratio must lie in [0.1, 1], got {radius_ratio}");
        }
        let r_max = DIAMETER_M / 2.0;
        let mut rng = Pcg64::seed_from_u64(seed);
        let radii: Vec<f64> = if radius_ratio == 1.0 {
            vec![r_max; n]
        } else {
            (0..n).map(|_| r_max * (radius_ratio + (1.0 - radius_ratio) * rng.random::<f64>())).collect()
        };
        let volume: f64 = radii.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r).sum();
        let (side, cloud_height, box_height) = Self::dimensions_for_volume(volume);
        let ext = [side, side, cloud_height];
        let mut grid = RsaGrid::new(ext, DIAMETER_M);
        let mut pts: Vec<[f64; 3]> = Vec::with_capacity(n);
        let mut tries = 0usize;
        while pts.len() < n {
            tries += 1;
            if tries > 200 * n {
                bail!("settle scene: RSA failed after {tries} trials for n = {n}");
            }
            let r = radii[pts.len()];
            let p: [f64; 3] = std::array::from_fn(|k| r + rng.random::<f64>() * (ext[k] - 2.0 * r));
            let c = grid.cell_of(p);
            if grid.clear(&pts, p, c, |q| ((r + radii[q]) * 1.0001).powi(2)) {
                grid.insert(c, pts.len());
                pts.push(p);
            }
        }
        let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let ratio =
            if radius_ratio == 1.0 { String::new() } else { format!(", radii uniform in [{radius_ratio}, 1] mm") };
        Ok(SettleScene {
            n,
            box_side_m: side,
            box_height_m: box_height,
            dt_s: Self::dt_for(r_min),
            radii_m: radii,
            centres_m: pts,
            body: Vec::new(),
            origin: format!("RSA, Pcg64 seed {seed}{ratio}, {tries} trials"),
        })
    }

    /// The clump variant of the scene: `n` spheres (even) as `n / 2` rigid dimers, two r = 1 mm spheres with
    /// centres 1 mm apart (bounding radius 1.5 mm), in the box of the `n`-sphere scene. Dimer centres by RSA
    /// (`Pcg64::seed_from_u64(seed)`, bounding spheres no closer than `1.0001 x 3 mm`) in a cloud 1.5 times as
    /// tall as the sphere scene's (the bounding spheres hold 1.7 times the members' volume), each dimer's axis
    /// uniform on the sphere from the same generator; the box is raised to hold that cloud. dt as the sphere
    /// scene's (0.3 Rayleigh steps of a member).
    pub fn generate_dimers(n: usize, seed: u64) -> Result<Self> {
        if n < 2 || !n.is_multiple_of(2) {
            bail!("dimer scene: n must be an even number of spheres >= 2, got {n}");
        }
        let (side, cloud_height, _) = Self::dimensions(n);
        let (rb, dmin, h) = (1.5e-3, 3.0001e-3, 0.5e-3);
        let ext = [side, side, 1.5 * cloud_height];
        let mut grid = RsaGrid::new(ext, dmin);
        let mut rng = Pcg64::seed_from_u64(seed);
        let (mut pts, mut axes): (Vec<[f64; 3]>, Vec<[f64; 3]>) = (Vec::new(), Vec::new());
        let mut tries = 0usize;
        while pts.len() < n / 2 {
            tries += 1;
            if tries > 200 * n {
                bail!("dimer scene: RSA failed after {tries} trials for n = {n}");
            }
            let p: [f64; 3] = std::array::from_fn(|k| rb + rng.random::<f64>() * (ext[k] - 2.0 * rb));
            let c = grid.cell_of(p);
            if !grid.clear(&pts, p, c, |_| dmin * dmin) {
                continue;
            }
            let u = loop {
                let u: [f64; 3] = std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0);
                let l2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                if l2 > 1e-4 && l2 <= 1.0 {
                    let l = l2.sqrt();
                    break [u[0] / l, u[1] / l, u[2] / l];
                }
            };
            grid.insert(c, pts.len());
            pts.push(p);
            axes.push(u);
        }
        let mut centres = Vec::with_capacity(n);
        for (p, u) in pts.iter().zip(&axes) {
            centres.push(std::array::from_fn(|k| p[k] + h * u[k]));
            centres.push(std::array::from_fn(|k| p[k] - h * u[k]));
        }
        Ok(SettleScene {
            n,
            box_side_m: side,
            box_height_m: ext[2] + 2.0 * DIAMETER_M,
            dt_s: Self::dt(),
            radii_m: vec![DIAMETER_M / 2.0; n],
            centres_m: centres,
            body: (0..n as u32).map(|k| k / 2).collect(),
            origin: format!("{} dimers by RSA, Pcg64 seed {seed}, {tries} trials", n / 2),
        })
    }

    /// Reads a cloud of `x y z r` lines (metres; `#` lines are comments), such as the shared
    /// `scenes/cloud_N.txt`. The box follows from N as in [`SettleScene::generate`]; every
    /// radius must be the scene's 1 mm and every centre inside the box.
    pub fn read_cloud(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading cloud {}", path.display()))?;
        let spheres = parse_xyzr(&text).with_context(|| format!("parsing cloud {}", path.display()))?;
        let n = spheres.len();
        if n == 0 {
            bail!("cloud {}: no spheres", path.display());
        }
        let (side, _, box_height) = Self::dimensions(n);
        let r = DIAMETER_M / 2.0;
        for (i, s) in spheres.iter().enumerate() {
            if (s[3] - r).abs() > 1e-9 {
                bail!("cloud {}: sphere {i} has radius {} m, the scene needs {r} m", path.display(), s[3]);
            }
            if s[0] < 0.0 || s[0] > side || s[1] < 0.0 || s[1] > side || s[2] < 0.0 || s[2] > box_height {
                bail!("cloud {}: sphere {i} at {:?} lies outside the box", path.display(), &s[..3]);
            }
        }
        Ok(SettleScene {
            n,
            box_side_m: side,
            box_height_m: box_height,
            dt_s: Self::dt(),
            radii_m: vec![r; n],
            centres_m: spheres.iter().map(|s| [s[0], s[1], s[2]]).collect(),
            body: Vec::new(),
            origin: format!("read from {}", path.display()),
        })
    }

    /// The cloud as `x y z r` lines (the format of the shared clouds and of `aggpack dem run`), with a fifth
    /// column, the clump, in the dimer scene.
    pub fn to_xyzr(&self) -> String {
        let mut s =
            format!("# L={:.9e} H_BOX={:.9e} N={} {}\n", self.box_side_m, self.box_height_m, self.n, self.origin);
        for (k, (p, r)) in self.centres_m.iter().zip(&self.radii_m).enumerate() {
            let _ = write!(s, "{:.9e} {:.9e} {:.9e} {:.9e}", p[0], p[1], p[2], r);
            let _ = match self.body.get(k) {
                Some(b) => writeln!(s, " {b}"),
                None => writeln!(s),
            };
        }
        s
    }

    /// The cloud as a LAMMPS/LIGGGHTS data file (`atom_style granular`/`sphere`: id type diameter density x y z).
    pub fn to_lammps_data(&self) -> String {
        let mut s = format!(
            "aggpack settle scene N={}\n\n{} atoms\n1 atom types\n\n0.0 {:.9e} xlo xhi\n0.0 {:.9e} ylo yhi\n0.0 \
                {:.9e} zlo zhi\n\nAtoms\n\n",
            self.n, self.n, self.box_side_m, self.box_side_m, self.box_height_m
        );
        for (i, p) in self.centres_m.iter().enumerate() {
            let _ = writeln!(
                s,
                "{} 1 {:.9e} {:.6} {:.9e} {:.9e} {:.9e}",
                i + 1,
                2.0 * self.radii_m[i],
                DENSITY_KG_M3,
                p[0],
                p[1],
                p[2]
            );
        }
        s
    }
}

/// Parses `x y z r` rows (first four numbers of each line; `#` lines and blank lines skipped).
/// Also accepts a LAMMPS/LIGGGHTS text dump whose atom columns are `x y z radius`.
pub fn parse_xyzr(text: &str) -> Result<Vec<[f64; 4]>> {
    let mut lines: Vec<&str> = text.lines().collect();
    if lines.first().is_some_and(|l| l.starts_with("ITEM:")) {
        // Keep only the last snapshot of a dump.
        let start = lines.iter().rposition(|l| l.starts_with("ITEM: ATOMS")).context("dump without ITEM: ATOMS")?;
        lines = lines.split_off(start + 1);
    }
    let mut out = Vec::new();
    for (k, l) in lines.iter().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') || l.starts_with("ITEM") {
            continue;
        }
        let v: Vec<f64> = l
            .split_whitespace()
            .take(4)
            .map(|t| t.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .with_context(|| format!("line {}: {l:?} is not 'x y z r'", k + 1))?;
        if v.len() < 4 || v.iter().any(|x| !x.is_finite()) {
            bail!("line {}: {l:?} is not four finite numbers 'x y z r'", k + 1);
        }
        out.push([v[0], v[1], v[2], v[3]]);
    }
    Ok(out)
}

/// The points placed so far by random sequential addition, in a uniform grid over the cloud's box.
struct RsaGrid {
    nc: [usize; 3],
    cs: [f64; 3],
    cells: Vec<Vec<u32>>,
}

impl RsaGrid {
    /// Cells of at least `min_cell` over the box `[0, ext]`.
    fn new(ext: [f64; 3], min_cell: f64) -> Self {
        let nc: [usize; 3] = std::array::from_fn(|k| ((ext[k] / min_cell).floor() as usize).max(1));
        let cs: [f64; 3] = std::array::from_fn(|k| ext[k] / nc[k] as f64);
        RsaGrid { nc, cs, cells: vec![Vec::new(); nc[0] * nc[1] * nc[2]] }
    }

    fn cell_of(&self, p: [f64; 3]) -> [usize; 3] {
        std::array::from_fn(|k| ((p[k] / self.cs[k]) as usize).min(self.nc[k] - 1))
    }

    /// Whether every placed point `q` in the cells around `c` lies at least `sqrt(limit2(q))` from `p`.
    fn clear(&self, pts: &[[f64; 3]], p: [f64; 3], c: [usize; 3], limit2: impl Fn(usize) -> f64) -> bool {
        let nc = self.nc;
        for i in c[0].saturating_sub(1)..=(c[0] + 1).min(nc[0] - 1) {
            for j in c[1].saturating_sub(1)..=(c[1] + 1).min(nc[1] - 1) {
                for k in c[2].saturating_sub(1)..=(c[2] + 1).min(nc[2] - 1) {
                    for &q in &self.cells[(i * nc[1] + j) * nc[2] + k] {
                        let o = pts[q as usize];
                        let d2 = (p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2);
                        if d2 < limit2(q as usize) {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }

    fn insert(&mut self, c: [usize; 3], index: usize) {
        self.cells[(c[0] * self.nc[1] + c[1]) * self.nc[2] + c[2]].push(index as u32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_step_of_the_scene() {
        // pi * 1e-3 * sqrt(2600 / (5e7 / 2.6)) / (0.1631 * 0.3 + 0.8766), computed by hand: 3.9468e-5 s.
        let dt = rayleigh_dt_s(1e-3, DENSITY_KG_M3, YOUNGS_MODULUS_PA, POISSON_RATIO);
        let g: f64 = 5e7 / 2.6;
        let expect = std::f64::consts::PI * 1e-3 * (2600.0f64 / g).sqrt() / (0.1631 * 0.3 + 0.8766);
        assert!((dt - expect).abs() <= 4.0 * f64::EPSILON * expect);
        assert!((dt - 3.9468e-5).abs() < 1e-9);
    }

    #[test]
    fn rsa_cloud_is_deterministic_and_non_overlapping() {
        let a = SettleScene::generate(300, 12345).unwrap();
        let b = SettleScene::generate(300, 12345).unwrap();
        assert_eq!(a.centres_m.len(), 300);
        for (p, q) in a.centres_m.iter().zip(&b.centres_m) {
            assert_eq!(p.map(f64::to_bits), q.map(f64::to_bits));
        }
        let d2min = (DIAMETER_M * 1.0001).powi(2);
        for i in 0..a.n {
            for j in 0..i {
                let (p, q) = (a.centres_m[i], a.centres_m[j]);
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                assert!(d2 >= d2min, "spheres {i} and {j} overlap");
            }
            let (p, r) = (a.centres_m[i], a.radii_m[i]);
            assert!(p[0] >= r && p[0] <= a.box_side_m - r);
            assert!(p[2] >= r && p[2] <= a.box_height_m - 2.0 * DIAMETER_M - r + 1e-12);
        }
        let c = SettleScene::generate(300, 1).unwrap();
        assert_ne!(a.centres_m[0], c.centres_m[0]);
    }

    #[test]
    fn a_polydisperse_cloud_keeps_its_radii_apart_and_ratio_one_is_the_benchmark() {
        let a = SettleScene::generate_polydisperse(400, 5, 0.5).unwrap();
        let (lo, hi) = (a.radii_m.iter().copied().fold(1.0, f64::min), a.max_radius_m());
        assert!(lo >= 0.5e-3 && hi <= 1e-3 && hi - lo > 0.4e-3, "{lo} {hi}");
        for i in 0..a.n {
            for j in 0..i {
                let d: f64 = (0..3).map(|k| (a.centres_m[i][k] - a.centres_m[j][k]).powi(2)).sum::<f64>().sqrt();
                assert!(d >= a.radii_m[i] + a.radii_m[j], "{i} {j}");
            }
        }
        // dt from the smallest sphere: below the benchmark's.
        assert!(a.dt_s < SettleScene::generate(10, 5).unwrap().dt_s);
        let (b, c) =
            (SettleScene::generate(300, 12345).unwrap(), SettleScene::generate_polydisperse(300, 12345, 1.0).unwrap());
        assert_eq!(b.centres_m, c.centres_m);
        assert!(SettleScene::generate_polydisperse(10, 1, 0.05).is_err());
        assert!(SettleScene::generate_polydisperse(10, 1, f64::NAN).is_err());
    }

    #[test]
    fn the_dimer_scene_pairs_its_members_and_keeps_the_dimers_apart() {
        let a = SettleScene::generate_dimers(400, 3).unwrap();
        assert_eq!((a.centres_m.len(), a.body.len()), (400, 400));
        let dist = |p: &[f64; 3], q: &[f64; 3]| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
        for k in 0..200 {
            assert_eq!((a.body[2 * k], a.body[2 * k + 1]), (k as u32, k as u32));
            assert!((dist(&a.centres_m[2 * k], &a.centres_m[2 * k + 1]) - 1e-3).abs() < 1e-15);
        }
        // Members of different dimers do not overlap (their bounding spheres are 3 mm apart).
        for i in 0..400 {
            for j in 0..i {
                if a.body[i] != a.body[j] {
                    assert!(dist(&a.centres_m[i], &a.centres_m[j]) >= 2e-3 - 1e-12, "{i} {j}");
                }
            }
            let p = a.centres_m[i];
            assert!(p.iter().all(|&v| v >= 1e-3 - 1e-12) && p[2] <= a.box_height_m - 1e-3);
        }
        let rows = parse_xyzr(&a.to_xyzr()).unwrap();
        assert_eq!(rows.len(), 400);
        assert!(a.to_xyzr().lines().nth(2).unwrap().ends_with(" 0"));
        assert!(SettleScene::generate_dimers(401, 3).is_err());
    }

    #[test]
    fn box_of_the_1000_sphere_scene() {
        // L = sqrt(1000 * (pi/6) 8e-9 / (0.6 * 0.02)) = 18.683 mm.
        let (side, _, _) = SettleScene::dimensions(1000);
        let expect = (1000.0 * std::f64::consts::PI / 6.0 * 8e-9 / 0.012f64).sqrt();
        assert!((side - expect).abs() < 1e-15);
        assert!((side - 18.683e-3).abs() < 1e-6);
    }

    #[test]
    fn xyzr_round_trip_and_bad_rows() {
        let s = SettleScene::generate(20, 7).unwrap();
        let rows = parse_xyzr(&s.to_xyzr()).unwrap();
        assert_eq!(rows.len(), 20);
        assert!((rows[3][0] - s.centres_m[3][0]).abs() < 1e-11);
        let err = parse_xyzr("1 2 3\n").unwrap_err();
        assert!(format!("{err:#}").contains("line 1"));
        assert!(parse_xyzr("1 2 x 4\n").is_err());
        assert!(parse_xyzr("1 2 NaN 4\n").is_err());
        let dump = "ITEM: TIMESTEP\n0\nITEM: ATOMS x y z radius\n1 1 1 1\nITEM: TIMESTEP\n5\nITEM: ATOMS x y z \
            radius\n2 2 2 1\n";
        assert_eq!(parse_xyzr(dump).unwrap(), vec![[2.0, 2.0, 2.0, 1.0]]);
    }
}
