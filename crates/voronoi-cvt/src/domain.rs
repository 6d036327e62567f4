//! The bounded domain: a cuboid, or a cylinder approximated by a prism of N sides.

use crate::VoronoiError;

/// Tag of the bounding-box planes of a prism, which the side walls always cut away.
pub(crate) const BOUNDING_TAG: i64 = i64::MIN;

/// A flat wall `normal . x <= offset` (absolute coordinates, unit normal pointing out).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPlane {
    /// Outward unit normal.
    pub normal: [f64; 3],
    /// Offset: the wall is `normal . x = offset`.
    pub offset: f64,
}

/// The shape of a [`Domain`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DomainShape {
    /// An axis-aligned box. Walls 0..6 are x-min, x-max, y-min, y-max, z-min, z-max (voro++'s
    /// walls -1..-6).
    Cuboid,
    /// A prism of `sides` sides inscribed in a circle (its vertices on the circle), axis along z.
    /// Walls 0 and 1 are the bottom (z-min) and top (z-max); wall `2 + k` is side `k`, whose
    /// outward normal points at the angle `(2k + 1) pi / sides` from +x.
    Prism {
        /// Centre of the circle in x and y.
        center_xy: [f64; 2],
        /// Circumradius (length units).
        radius: f64,
        /// Number of sides (>= 3).
        sides: usize,
    },
}

/// A convex bounded domain: a bounding box and the walls that cut it.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    pub(crate) lo: [f64; 3],
    pub(crate) hi: [f64; 3],
    pub(crate) box_tags: [i64; 6],
    /// Walls beyond the bounding box (the prism sides), with their tags.
    pub(crate) extra_walls: Vec<(WallPlane, i64)>,
    /// All walls, by wall id.
    walls: Vec<WallPlane>,
    volume: f64,
    shape: DomainShape,
}

fn check(what: &'static str, value: f64) -> Result<f64, VoronoiError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(VoronoiError::DegenerateDomain { what, value })
    }
}

impl Domain {
    /// The box `lo..hi`. Refuses non-finite corners and any extent that is not positive
    /// (a flat box).
    pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Result<Self, VoronoiError> {
        const NAMES: [&str; 3] = ["x extent", "y extent", "z extent"];
        for a in 0..3 {
            check("box corner", lo[a])?;
            check("box corner", hi[a])?;
            let e = hi[a] - lo[a];
            // The extent must be positive and not negligible against the coordinates.
            if e.is_nan() || e <= 1e-12 * lo[a].abs().max(hi[a].abs()) {
                return Err(VoronoiError::DegenerateDomain { what: NAMES[a], value: e });
            }
        }
        let mut walls = Vec::with_capacity(6);
        for a in 0..3 {
            let mut n = [0.0; 3];
            n[a] = -1.0;
            walls.push(WallPlane { normal: n, offset: -lo[a] });
            n[a] = 1.0;
            walls.push(WallPlane { normal: n, offset: hi[a] });
        }
        let volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
        Ok(Self {
            lo,
            hi,
            box_tags: [-1, -2, -3, -4, -5, -6],
            extra_walls: Vec::new(),
            walls,
            volume,
            shape: DomainShape::Cuboid,
        })
    }

    /// The unit cube `[0, 1]^3`.
    pub fn unit_cube() -> Self {
        Self::cuboid([0.0; 3], [1.0; 3]).expect("the unit cube is valid")
    }

    /// A cylinder of `radius` from `z0` to `z1`, approximated by the prism of `sides` sides
    /// inscribed in it. Its volume is `sides / 2 * radius^2 * sin(2 pi / sides) * (z1 - z0)`,
    /// which tends to the cylinder's `pi r^2 h` as `sides` grows (0.64 % short at 32 sides).
    pub fn prism(center_xy: [f64; 2], radius: f64, z0: f64, z1: f64, sides: usize) -> Result<Self, VoronoiError> {
        check("prism centre", center_xy[0])?;
        check("prism centre", center_xy[1])?;
        check("z0", z0)?;
        check("z1", z1)?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(VoronoiError::DegenerateDomain { what: "radius", value: radius });
        }
        let height = z1 - z0;
        if height.is_nan() || height <= 1e-12 * z0.abs().max(z1.abs()) {
            return Err(VoronoiError::DegenerateDomain { what: "height z1 - z0", value: z1 - z0 });
        }
        if sides < 3 {
            return Err(VoronoiError::DegenerateDomain { what: "number of prism sides", value: sides as f64 });
        }
        // The bounding box gets a margin so that the side walls cut its x/y faces away entirely.
        let margin = 0.05 * radius;
        let lo = [center_xy[0] - radius - margin, center_xy[1] - radius - margin, z0];
        let hi = [center_xy[0] + radius + margin, center_xy[1] + radius + margin, z1];
        let apothem = radius * (std::f64::consts::PI / sides as f64).cos();
        let mut walls = vec![
            WallPlane { normal: [0.0, 0.0, -1.0], offset: -z0 },
            WallPlane { normal: [0.0, 0.0, 1.0], offset: z1 },
        ];
        let mut extra_walls = Vec::with_capacity(sides);
        for k in 0..sides {
            let angle = (2 * k + 1) as f64 * std::f64::consts::PI / sides as f64;
            let n = [angle.cos(), angle.sin(), 0.0];
            let w = WallPlane { normal: n, offset: apothem + n[0] * center_xy[0] + n[1] * center_xy[1] };
            walls.push(w);
            extra_walls.push((w, -(2 + k as i64) - 1));
        }
        let volume =
            0.5 * sides as f64 * radius * radius * (2.0 * std::f64::consts::PI / sides as f64).sin() * (z1 - z0);
        Ok(Self {
            lo,
            hi,
            box_tags: [BOUNDING_TAG, BOUNDING_TAG, BOUNDING_TAG, BOUNDING_TAG, -1, -2],
            extra_walls,
            walls,
            volume,
            shape: DomainShape::Prism { center_xy, radius, sides },
        })
    }

    /// The exact volume of the domain.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// The walls, indexed by wall id.
    pub fn walls(&self) -> &[WallPlane] {
        &self.walls
    }

    /// The shape.
    pub fn shape(&self) -> DomainShape {
        self.shape
    }

    /// The bounding box `(lo, hi)` of the domain (with a margin in x and y for a prism).
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        (self.lo, self.hi)
    }

    /// The largest extent of the bounding box: the length scale of the tolerances.
    pub fn length_scale(&self) -> f64 {
        (0..3).map(|a| self.hi[a] - self.lo[a]).fold(0.0, f64::max)
    }

    /// How far `p` lies outside the domain (0 or negative inside: the largest wall distance).
    pub fn outside_distance(&self, p: [f64; 3]) -> f64 {
        self.walls
            .iter()
            .map(|w| w.normal[0] * p[0] + w.normal[1] * p[1] + w.normal[2] * p[2] - w.offset)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Draws `n` seeds uniformly in the domain (rejection from the bounding box).
    pub fn random_seeds(&self, n: usize, rng: &mut impl rand::Rng) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let p = [
                self.lo[0] + (self.hi[0] - self.lo[0]) * rng.random::<f64>(),
                self.lo[1] + (self.hi[1] - self.lo[1]) * rng.random::<f64>(),
                self.lo[2] + (self.hi[2] - self.lo[2]) * rng.random::<f64>(),
            ];
            if self.outside_distance(p) < 0.0 {
                out.push(p);
            }
        }
        out
    }
}
