//! Unit quaternions `[w, x, y, z]` and rotations of 3-vectors (Hamilton's convention).

use crate::vec3::{add, cross, dot, norm, scale, V3};

/// A unit quaternion `[w, x, y, z]` describing a rotation from the body frame to the world frame.
pub type Quat = [f64; 4];

/// The identity rotation.
pub const QUAT_IDENTITY: Quat = [1.0, 0.0, 0.0, 0.0];

/// Hamilton product `a * b`.
#[inline]
pub fn quat_mul(a: Quat, b: Quat) -> Quat {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Normalises a quaternion.
#[inline]
pub fn quat_normalize(q: Quat) -> Quat {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// The quaternion of a rotation by the vector `theta` (axis times angle in radians), exact for any angle.
#[inline]
pub fn quat_from_rotation_vector(theta: V3) -> Quat {
    let a = norm(theta);
    if a < 1e-300 {
        return QUAT_IDENTITY;
    }
    let h = 0.5 * a;
    let s = h.sin() / a;
    [h.cos(), theta[0] * s, theta[1] * s, theta[2] * s]
}

/// Rotates `v` by the unit quaternion `q`: `v + 2 w (u x v) + 2 u x (u x v)` with `u = (x, y, z)`.
#[inline]
pub fn quat_rotate(q: Quat, v: V3) -> V3 {
    let u = [q[1], q[2], q[3]];
    let t = scale(cross(u, v), 2.0);
    add(add(v, scale(t, q[0])), cross(u, t))
}

/// Rotates `v` by the inverse of the unit quaternion `q`.
#[inline]
pub fn quat_rotate_inv(q: Quat, v: V3) -> V3 {
    quat_rotate([q[0], -q[1], -q[2], -q[3]], v)
}

/// Rotates `v` about the unit axis `k` by `angle` (Rodrigues' formula).
#[inline]
pub fn rotate_about(v: V3, k: V3, angle: f64) -> V3 {
    let (s, c) = angle.sin_cos();
    add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1.0 - c)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_rotation_matches_rodrigues() {
        let k = [0.0, 0.6, 0.8];
        let v = [1.0, 2.0, -0.5];
        let q = quat_from_rotation_vector(scale(k, 0.7));
        let a = quat_rotate(q, v);
        let b = rotate_about(v, k, 0.7);
        let tol = 8.0 * f64::EPSILON * norm(v);
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() <= tol, "component {c}: {} vs {}", a[c], b[c]);
        }
        let back = quat_rotate_inv(q, a);
        for c in 0..3 {
            assert!((back[c] - v[c]).abs() <= tol, "component {c}: {} vs {}", back[c], v[c]);
        }
        let half = quat_from_rotation_vector(scale(k, 0.35));
        let twice = quat_rotate(quat_mul(half, half), v);
        for c in 0..3 {
            assert!((twice[c] - a[c]).abs() <= tol, "component {c}: {} vs {}", twice[c], a[c]);
        }
    }
}
