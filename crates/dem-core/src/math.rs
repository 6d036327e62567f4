//! The vector and quaternion helpers of the kernels: `numerics`' `vec3` and `quat`, re-exported so
//! that users of dem-core's types (`V3`, `Quat`) find them beside the engine.
//!
//! nalgebra is used where a real linear-algebra routine is needed (the symmetric eigen-decomposition of a
//! clump's inertia tensor).

pub use numerics::quat::{quat_from_rotation_vector, quat_mul, quat_normalize, quat_rotate, quat_rotate_inv};
pub use numerics::quat::{rotate_about, Quat, QUAT_IDENTITY};
pub use numerics::vec3::{add, angle_between, axpy, cross, dot, norm, scale, sub, V3};
