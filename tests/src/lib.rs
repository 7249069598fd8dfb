//! Independent numeric references for the integration tests.
//!
//! Plain `f64` / nalgebra implementations, from first principles, of the
//! quantities the compiler generates: forward kinematics, geometric
//! Jacobians and rigid-body dynamics. Nothing here shares code with the
//! symbolic path; only the model IR ([`model_dsl::Model`]) is common.
//!
//! # Conventions
//! * `q`, `qd`, `qdd`, `tau`: independent coordinates, ordered as
//!   [`model_dsl::Model::independent_joints`]. `q_full` holds every joint,
//!   indexed by [`model_dsl::JointId`]; `q_full = E q + c` ([`CouplingMap`]).
//! * Poses are 4x4 homogeneous transforms of a frame in the base frame.
//!   Standard DH is `Rz(theta) Tz(d) Tx(a) Rx(alpha)`, modified (Craig) DH is
//!   `Rx(alpha) Tx(a) Rz(theta) Tz(d)`, a pose is `Trans(t) Rot(r)` with
//!   `Rpy = Rz(yaw) Ry(pitch) Rx(roll)`.
//! * Jacobians are 6 x n: rows 0..3 linear velocity of the point, rows 3..6
//!   angular velocity, both in the base frame.
//! * Dynamics: `tau = D qdd + C qd + G`, `G = dV/dq`,
//!   `V = -sum m g . p_c` with `g` the model's gravity vector.
//! * The rigid-body functions here do not model soft (PCC) segments: every
//!   one touching a soft frame returns [`RefError::Soft`]. Soft segments have
//!   their own independent reference in [`soft`] (closed-form arc transform,
//!   series near zero curvature, cable paths, point-mass dynamics).

pub mod dynamics;
pub mod error;
pub mod eval;
pub mod finite_diff;
pub mod jacobian;
pub mod kinematics;
pub mod motion;
pub mod sampling;
pub mod shipped;
pub mod soft;
pub mod soft_actuation;
pub mod spatial;
pub mod transforms;

#[cfg(test)]
mod test_models;

pub use dynamics::{
    christoffel, coriolis_vector, crba, forward_dynamics, gravity, kinetic_energy, mass_matrix_by_jacobians,
    mass_matrix_by_rnea, potential_energy, rnea, Drive,
};
pub use error::RefError;
pub use eval::{coupling_map, full_joint_values, CouplingMap};
pub use finite_diff::{fd_angular_jacobian, fd_position_jacobian};
pub use jacobian::{geometric_jacobian, point_jacobian};
pub use kinematics::{fk, fk_all};
