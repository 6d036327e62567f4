//! The random radius field r(u) on the unit sphere, by two routes that give the same Gaussian field.
//!
//! The field is isotropic and Gaussian with mean 1 and covariance
//! C(alpha) = sum_{l=2}^{L} w_l P_l(cos alpha), w_l = 2 D_l^2 (Eq 5.6 corrected per ERRATA and
//! carried to the sphere: the 2D kernel cos(k alpha) is not positive semi-definite on S^2, its
//! projection onto degree k is the Legendre kernel P_k; notes-shape section 1, Step 3).
//!
//! * [`KlField`]: the dissertation's route, Eq 5.5. The covariance matrix C_ij = C(alpha_ij) on the
//!   mesh vertices is eigen-decomposed once per spectrum with faer (the object *is* the cache:
//!   keep it and draw from it), and `[R] = [mu] + sum_i xi_i sqrt(lambda_i) [psi_i]`.
//! * [`ShField`]: the fast route. With real orthonormal spherical harmonics,
//!   sum_m Y_lm(x) Y_lm(y) = (2l+1)/(4 pi) P_l(x . y), so drawing a_lm ~ N(0, w_l 4 pi / (2l+1)) and
//!   r = 1 + sum a_lm Y_lm gives exactly the covariance C on any point set, without the n x n
//!   eigen-solve. The basis matrix is evaluated once per mesh and degree.
//!
//! Both draw standard normals in a fixed order (all harmonics of degree 2..=L, or all K-L modes),
//! so a seed gives the same realisation whatever the D_k values (common random numbers: the
//! descriptors then vary smoothly with the spectrum, which the inverse problem uses).

use crate::error::{Result, ShapeError};
use crate::mesh::TriMesh;
use crate::spectrum::Spectrum;
use rand::Rng;
use rand_distr::StandardNormal;
use std::f64::consts::PI;
use std::sync::Arc;

/// A source of radius vectors (one radius per mesh vertex, mean radius 1).
pub trait RadiusField: Sync {
    /// Number of vertices of the mesh the field lives on.
    fn len(&self) -> usize;
    /// Whether the field has no vertices.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// One realisation: r_i for every vertex i.
    fn sample(&self, rng: &mut dyn rand::RngCore) -> Vec<f64>;
    /// One realisation per generator, consuming each generator exactly as [`RadiusField::sample`]
    /// does (the default calls it in turn; [`ShField`] does one matrix product for the batch).
    fn sample_many(&self, rngs: &mut [rand_pcg::Pcg64]) -> Vec<Vec<f64>> {
        rngs.iter_mut().map(|r| self.sample(r)).collect()
    }
}

/// Legendre polynomials P_0..=P_lmax at x (Bonnet's recurrence).
pub fn legendre(lmax: usize, x: f64) -> Vec<f64> {
    let mut p = vec![0.0; lmax + 1];
    p[0] = 1.0;
    if lmax >= 1 {
        p[1] = x;
    }
    for l in 2..=lmax {
        let lf = l as f64;
        p[l] = ((2.0 * lf - 1.0) * x * p[l - 1] - (lf - 1.0) * p[l - 2]) / lf;
    }
    p
}

/// Index of the real harmonic (l, m), -l <= m <= l, in a vector ordered by degree: l^2 + l + m.
pub fn sh_index(l: usize, m: i64) -> usize {
    ((l * l + l) as i64 + m) as usize
}

/// Real orthonormal spherical harmonics Y_lm(u) for l = 0..=lmax at the unit vector `u`, indexed by
/// [`sh_index`]. Uses the fully normalised associated Legendre recurrences (stable to degree ~1000).
pub fn real_sh(lmax: usize, u: [f64; 3]) -> Vec<f64> {
    let n = (lmax + 1) * (lmax + 1);
    let mut y = vec![0.0; n];
    let z = u[2].clamp(-1.0, 1.0);
    let s = (1.0 - z * z).max(0.0).sqrt();
    let phi = u[1].atan2(u[0]);
    // pbar[l][m] normalised so that Y_l0 = pbar, Y_l+-m = sqrt2 pbar cos/sin(m phi)
    let mut pmm = (1.0 / (4.0 * PI)).sqrt();
    for m in 0..=lmax {
        if m > 0 {
            let mf = m as f64;
            pmm *= -((2.0 * mf + 1.0) / (2.0 * mf)).sqrt() * s;
        }
        let mf = m as f64;
        let (sinm, cosm) = (mf * phi).sin_cos();
        let put = |l: usize, p: f64, y: &mut [f64]| {
            if m == 0 {
                y[sh_index(l, 0)] = p;
            } else {
                y[sh_index(l, m as i64)] = std::f64::consts::SQRT_2 * p * cosm;
                y[sh_index(l, -(m as i64))] = std::f64::consts::SQRT_2 * p * sinm;
            }
        };
        put(m, pmm, &mut y);
        if m < lmax {
            let mut p_lm2 = pmm;
            let mut p_lm1 = (2.0 * mf + 3.0).sqrt() * z * pmm;
            put(m + 1, p_lm1, &mut y);
            for l in (m + 2)..=lmax {
                let lf = l as f64;
                let a = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
                let b = (((lf - 1.0) * (lf - 1.0) - mf * mf) / (4.0 * (lf - 1.0) * (lf - 1.0) - 1.0)).sqrt();
                let p = a * (z * p_lm1 - b * p_lm2);
                put(l, p, &mut y);
                p_lm2 = p_lm1;
                p_lm1 = p;
            }
        }
    }
    y
}

/// The real harmonics of degree 2..=max_degree evaluated on the vertices of a unit-sphere mesh
/// (row-major, one row per vertex). Build once per mesh and degree; share it with [`Arc`].
#[derive(Debug, Clone)]
pub struct ShBasis {
    n_vertices: usize,
    max_degree: usize,
    /// Harmonics per row: (max_degree + 1)^2 - 4.
    n_harmonics: usize,
    rows: Vec<f64>,
}

impl ShBasis {
    /// Evaluates the basis on the vertex directions of `sphere` (a unit-sphere mesh).
    pub fn new(sphere: &TriMesh, max_degree: usize) -> ShBasis {
        let n_harmonics = (max_degree + 1) * (max_degree + 1) - 4;
        let mut rows = Vec::with_capacity(sphere.vertices.len() * n_harmonics);
        for &v in &sphere.vertices {
            let n = crate::mesh::norm(v);
            let y = real_sh(max_degree, [v[0] / n, v[1] / n, v[2] / n]);
            rows.extend_from_slice(&y[4..]);
        }
        ShBasis { n_vertices: sphere.vertices.len(), max_degree, n_harmonics, rows }
    }

    /// Highest degree of the basis.
    pub fn max_degree(&self) -> usize {
        self.max_degree
    }
}

/// The fast spherical-harmonic route to the radius field.
#[derive(Debug, Clone)]
pub struct ShField {
    basis: Arc<ShBasis>,
    /// Standard deviation of a_lm per harmonic (sqrt(w_l 4 pi/(2l+1))), length n_harmonics.
    sigma: Vec<f64>,
    /// Harmonics actually summed (up to the last degree with power).
    active: usize,
}

impl ShField {
    /// A field for `spectrum` on the basis `basis` (whose degree must be >= the spectrum's).
    pub fn new(basis: Arc<ShBasis>, spectrum: &Spectrum) -> Result<ShField> {
        spectrum.validate()?;
        if spectrum.max_degree > basis.max_degree {
            return Err(ShapeError::InvalidSpectrum {
                field: "max_degree",
                value: spectrum.max_degree as f64,
                reason: "exceeds the degree of the spherical-harmonic basis",
            });
        }
        let w = spectrum.angular_power();
        let mut sigma = vec![0.0; basis.n_harmonics];
        for (l, &wl) in w.iter().enumerate().skip(2) {
            let s = (wl * 4.0 * PI / (2.0 * l as f64 + 1.0)).sqrt();
            for m in -(l as i64)..=(l as i64) {
                sigma[sh_index(l, m) - 4] = s;
            }
        }
        let eff = spectrum.effective_degree();
        let active = if eff < 2 { 0 } else { (eff + 1) * (eff + 1) - 4 };
        Ok(ShField { basis, sigma, active })
    }
}

impl RadiusField for ShField {
    fn len(&self) -> usize {
        self.basis.n_vertices
    }

    fn sample(&self, rng: &mut dyn rand::RngCore) -> Vec<f64> {
        // Draw every coefficient of the basis in a fixed order (common random numbers).
        let a: Vec<f64> = self.sigma.iter().map(|&s| s * rng.sample::<f64, _>(StandardNormal)).collect();
        let a = &a[..self.active];
        let nh = self.basis.n_harmonics;
        self.basis
            .rows
            .chunks_exact(nh)
            .map(|row| 1.0 + row[..self.active].iter().zip(a).map(|(y, c)| y * c).sum::<f64>())
            .collect()
    }

    /// The batch as one matrix product r = 1 + Y A (faer, sequential, so deterministic): the
    /// basis Y (vertices x harmonics) is read once for the batch instead of once per particle,
    /// which is what bounds the single draw (memory traffic of the 2562 x 621 basis at degree 24).
    /// The radii equal [`RadiusField::sample`]'s up to the summation order (1e-15 relative, tested).
    fn sample_many(&self, rngs: &mut [rand_pcg::Pcg64]) -> Vec<Vec<f64>> {
        let (n, k, nh) = (self.basis.n_vertices, rngs.len(), self.basis.n_harmonics);
        if self.active == 0 || k == 0 {
            return rngs.iter_mut().map(|r| self.sample(r)).collect();
        }
        let mut coef = faer::Mat::<f64>::zeros(self.active, k);
        for (j, rng) in rngs.iter_mut().enumerate() {
            for (h, &s) in self.sigma.iter().enumerate() {
                let z: f64 = rng.sample(StandardNormal);
                if h < self.active {
                    coef[(h, j)] = s * z;
                }
            }
        }
        let y = faer::MatRef::from_row_major_slice_with_stride(&self.basis.rows, n, self.active, nh);
        let mut r = faer::Mat::<f64>::zeros(n, k);
        faer::linalg::matmul::matmul(r.as_mut(), faer::Accum::Replace, y, coef.as_ref(), 1.0, faer::Par::Seq);
        (0..k).map(|j| (0..n).map(|i| 1.0 + r[(i, j)]).collect()).collect()
    }
}

/// The dissertation's route (Eq 5.5): the covariance on the mesh, eigen-decomposed once per spectrum.
#[derive(Debug, Clone)]
pub struct KlField {
    n_vertices: usize,
    /// sqrt(lambda_i) psi_i as columns, column-major (n_vertices x rank).
    modes: Vec<f64>,
    rank: usize,
    /// Eigenvalues kept, largest first.
    eigenvalues: Vec<f64>,
    /// Smallest eigenvalue of C (a PSD check: >= -1e-12 max).
    min_eigenvalue: f64,
}

impl KlField {
    /// Builds C_ij = sum_l 2 D_l^2 P_l(v_i . v_j) on the vertex directions of `sphere` and
    /// eigen-decomposes it with faer. Eigenvalues below 1e-12 of the largest are dropped (C has
    /// rank (L+1)^2 - 4 in the continuum). Cost: one dense symmetric eigen-solve of size n.
    pub fn new(sphere: &TriMesh, spectrum: &Spectrum) -> Result<KlField> {
        spectrum.validate()?;
        let n = sphere.vertices.len();
        let w = spectrum.angular_power();
        let lmax = spectrum.max_degree;
        let dirs: Vec<[f64; 3]> = sphere
            .vertices
            .iter()
            .map(|&v| {
                let l = crate::mesh::norm(v);
                [v[0] / l, v[1] / l, v[2] / l]
            })
            .collect();
        let mut c = faer::Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..=i {
                let x = crate::mesh::dot(dirs[i], dirs[j]).clamp(-1.0, 1.0);
                let p = legendre(lmax, x);
                let v: f64 = w.iter().zip(&p).map(|(a, b)| a * b).sum();
                c[(i, j)] = v;
                c[(j, i)] = v;
            }
        }
        let evd = c.self_adjoint_eigen(faer::Side::Lower).map_err(|_| ShapeError::Eigen { n })?;
        let s = evd.S();
        let u = evd.U();
        let lam: Vec<f64> = (0..n).map(|i| s.column_vector()[i]).collect();
        let max = lam.iter().cloned().fold(0.0f64, f64::max);
        let min_eigenvalue = lam.iter().cloned().fold(f64::INFINITY, f64::min);
        let mut order: Vec<usize> = (0..n).filter(|&i| max > 0.0 && lam[i] > 1e-12 * max).collect();
        order.sort_by(|&a, &b| lam[b].total_cmp(&lam[a]));
        let rank = order.len();
        let mut modes = Vec::with_capacity(n * rank);
        let mut eigenvalues = Vec::with_capacity(rank);
        for &k in &order {
            let sq = lam[k].sqrt();
            eigenvalues.push(lam[k]);
            for i in 0..n {
                modes.push(sq * u[(i, k)]);
            }
        }
        Ok(KlField { n_vertices: n, modes, rank, eigenvalues, min_eigenvalue })
    }

    /// Number of K-L modes kept.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Kept eigenvalues, largest first.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// Smallest eigenvalue of the full covariance matrix.
    pub fn min_eigenvalue(&self) -> f64 {
        self.min_eigenvalue
    }
}

impl RadiusField for KlField {
    fn len(&self) -> usize {
        self.n_vertices
    }

    fn sample(&self, rng: &mut dyn rand::RngCore) -> Vec<f64> {
        let mut r = vec![1.0; self.n_vertices];
        for k in 0..self.rank {
            let xi: f64 = rng.sample(StandardNormal);
            let col = &self.modes[k * self.n_vertices..(k + 1) * self.n_vertices];
            for (ri, m) in r.iter_mut().zip(col) {
                *ri += xi * m;
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::geodesic_sphere;
    use approx::assert_relative_eq;
    use rand::SeedableRng;

    #[test]
    fn addition_theorem_holds_for_real_harmonics() {
        let x = [0.3, -0.5, 0.812403840463596];
        let n = crate::mesh::norm(x);
        let x = [x[0] / n, x[1] / n, x[2] / n];
        let y = [-0.6, 0.64, 0.48];
        let (yx, yy) = (real_sh(12, x), real_sh(12, y));
        let p = legendre(12, crate::mesh::dot(x, y));
        for l in 0..=12usize {
            let s: f64 = (-(l as i64)..=(l as i64)).map(|m| yx[sh_index(l, m)] * yy[sh_index(l, m)]).sum();
            assert_relative_eq!(s, (2 * l + 1) as f64 / (4.0 * PI) * p[l], epsilon = 1e-13);
        }
    }

    #[test]
    fn harmonics_are_orthonormal_on_a_fine_mesh() {
        // Quadrature with vertex areas on the level-4 mesh: orthonormality to the mesh's accuracy.
        let m = geodesic_sphere(4);
        let a = m.vertex_areas();
        let ys: Vec<Vec<f64>> = m.vertices.iter().map(|&v| real_sh(4, v)).collect();
        for (i, j) in [(4, 4), (8, 8), (4, 5), (9, 12), (20, 24)] {
            let s: f64 = ys.iter().zip(&a).map(|(y, w)| y[i] * y[j] * w).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((s - want).abs() < 5e-3, "<Y{i},Y{j}> = {s}");
        }
    }

    #[test]
    fn kl_covariance_is_psd_with_the_continuum_rank() {
        let m = geodesic_sphere(2); // 162 vertices
        let s = Spectrum { max_degree: 8, ..Spectrum::new(0.1, 0.05, 0.02) };
        let kl = KlField::new(&m, &s).unwrap();
        let max = kl.eigenvalues()[0];
        assert!(kl.min_eigenvalue() >= -1e-12 * max * 162.0);
        assert_eq!(kl.rank(), 9 * 9 - 4);
    }

    #[test]
    fn both_routes_have_the_prescribed_point_variance_and_correlation() {
        // notes-shape T9: sample variance = sum 2 D_k^2 within Monte Carlo error.
        let m = geodesic_sphere(2);
        let s = Spectrum { max_degree: 8, ..Spectrum::new(0.1, 0.05, 0.02) };
        let var: f64 = s.angular_power().iter().sum();
        let sh = ShField::new(Arc::new(ShBasis::new(&m, 8)), &s).unwrap();
        let kl = KlField::new(&m, &s).unwrap();
        let draws = 2000;
        for field in [&sh as &dyn RadiusField, &kl as &dyn RadiusField] {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
            let (mut s2, mut c01) = (0.0, 0.0);
            for _ in 0..draws {
                let r = field.sample(&mut rng);
                s2 += (r[0] - 1.0).powi(2);
                c01 += (r[0] - 1.0) * (r[1] - 1.0);
            }
            let est = s2 / draws as f64;
            // chi-square: sd of the variance estimate is var sqrt(2/draws)
            assert!((est - var).abs() < 4.0 * var * (2.0 / draws as f64).sqrt(), "var {est} vs {var}");
            let x = crate::mesh::dot(m.vertices[0], m.vertices[1]);
            let c = s.angular_power().iter().zip(legendre(8, x)).map(|(w, p)| w * p).sum::<f64>();
            assert!((c01 / draws as f64 - c).abs() < 4.0 * var * (2.0 / draws as f64).sqrt());
        }
    }

    #[test]
    fn zero_spectrum_gives_the_unit_sphere() {
        let m = geodesic_sphere(2);
        let s = Spectrum { max_degree: 8, ..Spectrum::default() };
        let sh = ShField::new(Arc::new(ShBasis::new(&m, 8)), &s).unwrap();
        let kl = KlField::new(&m, &s).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        assert!(sh.sample(&mut rng).iter().all(|&r| r == 1.0));
        assert_eq!(kl.rank(), 0);
        assert!(kl.sample(&mut rng).iter().all(|&r| r == 1.0));
    }
}
