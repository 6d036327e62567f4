//! 3-vector arithmetic on plain `[f64; 3]`.
//!
//! Plain arrays rather than nalgebra's `Vector3`: the DEM stores particles as structure-of-arrays
//! `Vec<[f64; 3]>`, the tessellation and mesh code pass vertex slices, and these few operations
//! are `#[inline(always)]` in their hot loops. Every operation is written out component by
//! component in a fixed order (no fused multiply-add), so the same input gives the same bits.

/// A 3-vector (metres, metres per second or radians per second, by context).
pub type V3 = [f64; 3];

/// `a + b`.
#[inline(always)]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
#[inline(always)]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s * a`.
#[inline(always)]
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a . b`.
#[inline(always)]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
#[inline(always)]
pub fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `|a|`.
#[inline(always)]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// `a + s * b`.
#[inline(always)]
pub fn axpy(a: V3, s: f64, b: V3) -> V3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// The angle between two vectors, `atan2(|a x b|, a . b)` (accurate near 0 and pi, unlike `acos`).
#[inline]
pub fn angle_between(a: V3, b: V3) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_is_orthogonal_and_angle_is_exact_at_small_angles() {
        let (a, b) = ([1.0, 2.0, -0.5], [0.3, -1.0, 2.0]);
        let c = cross(a, b);
        assert!(dot(c, a).abs() < 1e-15 && dot(c, b).abs() < 1e-15);
        assert_eq!(axpy(a, 2.0, b), add(a, scale(b, 2.0)));
        assert_eq!(sub(add(a, b), b), a);
        let t = 1e-9_f64;
        let tilted = [t.cos(), t.sin(), 0.0];
        assert!((angle_between([1.0, 0.0, 0.0], tilted) - t).abs() < 1e-24);
        assert!((angle_between([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]) - std::f64::consts::PI).abs() < 1e-15);
    }
}
