//! # modelc-runtime: generic run-time pieces for firmware
//!
//! What a control loop needs besides the per-model kernels that `modelc`
//! generates: reference trajectories, a joint (or motor) controller and the
//! model-based torque laws that combine them with the kernels' outputs.
//! None of it depends on a model, so it is written once here rather than
//! generated into every model module. A generated module uses it for its
//! `f32` trigonometry ([`trig`], unless the model chooses another
//! provider), for numeric inverse kinematics (`[outputs] ik_numeric`,
//! whose `ik_<frame>` call [`solve_pose`]) and for the result types of
//! closed-form inverse kinematics ([`IkSolution`]); a firmware crate
//! depends on both.
//!
//! | module | contents |
//! |---|---|
//! | [`real`] | the [`Real`] trait (implemented for `f32` and `f64`) |
//! | [`trajectory`] | cubic and quintic point-to-point polynomials, their synchronised multi-joint form |
//! | [`trapezoid`] | trapezoidal-velocity profiles under velocity and acceleration limits (triangular when the limit is not reached) |
//! | [`pid`] | a PID position controller: derivative of the filtered measurement, output saturation, anti-windup |
//! | [`ik`] | numeric inverse kinematics of any frame's origin or full pose: damped least squares on the generated `fk_<frame>` and `jacobian_<frame>` |
//! | [`ik_closed_form`] | the result types of the generated closed-form inverse kinematics |
//! | [`rotation`] | the rotation vector (matrix logarithm) of a rotation matrix, for orientation errors |
//! | [`control`] | gravity compensation and computed torque from the generated `gravity`, `mass_matrix` and `coriolis_vector` |
//! | [`trig`] | `sinf`, `cosf`, `sincosf` and `atan2f` computed in single precision only (for FPUs without double precision), the functions generated kernels call |
//!
//! Every profile gives position, velocity and acceleration at a time `t`
//! ([`Sample`]). Constructors that could receive meaningless arguments (a
//! non-positive duration, a negative limit, a NaN) return `None` instead of
//! building something that would later divide by zero.
//!
//! `#![no_std]`, no allocation, no `unsafe`, no indexing, no `unwrap`: the
//! code has no panicking path. Maths through `libm`, except the
//! single-precision sine and cosine of [`trig`], which `libm` computes in
//! double precision.

#![no_std]
#![forbid(unsafe_code)]

pub mod control;
pub mod ik;
pub mod ik_closed_form;
pub mod pid;
pub mod real;
pub mod rotation;
pub mod trajectory;
pub mod trapezoid;
pub mod trig;

pub use ik::{solve_pose, solve_position, DlsOptions, DlsResult, PoseOptions, PoseResult};
pub use ik_closed_form::{IkPlanar, IkSolution, IkStatus};
pub use pid::{AntiWindup, Pid, PidGains};
pub use real::Real;
pub use trajectory::{Cubic, Multi, Profile, Quintic, Sample};
pub use trapezoid::Trapezoid;
