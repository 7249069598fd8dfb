//! The closed-form inverse kinematics of a frame, as the constants of a
//! fixed template: what `mechanics` (`finger_ik`, `planar_ik`) reduces a
//! finger-like chain to and what the back ends print (the Rust template,
//! the listing). The symbols are those of the derivations' module docs.
//!
//! May depend on: nothing but `model-dsl`'s ids.

use model_dsl::{FrameId, JointId};

/// The constants of a frame's closed-form inverse kinematics (the symbols
/// of the spread-finger derivation, `mechanics::finger_ik`). Lengths in
/// m, angles in rad.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerIk {
    /// The frame whose origin is solved for.
    pub frame: FrameId,
    /// The spread, inner and outer joints, in chain order.
    pub joints: [JointId; 3],
    /// `k` in `theta = k q + offset` of each joint (`±1`).
    pub signs: [f64; 3],
    /// `M0` (base to the spread joint's frame before its rotation):
    /// rotation, row-major.
    pub r0: [[f64; 3]; 3],
    /// `M0`: translation.
    pub t0: [f64; 3],
    /// `phi_n`, the angle of the second axis in the spread frame.
    pub phi_n: f64,
    /// `c`, the offset of the finger plane from the spread axis.
    pub c: f64,
    /// `rho0`.
    pub rho0: f64,
    /// `zeta0`.
    pub zeta0: f64,
    /// `phi_a`.
    pub phi_a: f64,
    /// `sigma` (`±1`).
    pub sigma: f64,
    /// `t2_xy`, the third joint's origin in the second joint's frame.
    pub t2: [f64; 2],
    /// `(m3_x, s m3_y)`.
    pub m3: [f64; 2],
    /// `beta`.
    pub beta: f64,
    /// `s` (`±1`).
    pub s: f64,
    /// The joints' limits (rad), if any.
    pub limits: [Option<(f64, f64)>; 3],
}

/// The closed form of one frame of `[outputs] ik_closed_form`.
#[derive(Clone, Debug, PartialEq)]
pub enum ClosedFormIk {
    /// A spread joint, then two parallel joints (three joints).
    Spread(FingerIk),
    /// Two parallel joints (a planar two-link finger).
    Planar(PlanarIk),
}

impl ClosedFormIk {
    /// The frame whose origin is solved for.
    pub fn frame(&self) -> FrameId {
        match self {
            ClosedFormIk::Spread(ik) => ik.frame,
            ClosedFormIk::Planar(ik) => ik.frame,
        }
    }
}

/// The constants of a two-joint frame's closed-form inverse kinematics
/// (the symbols of the planar derivation, `mechanics::planar_ik`).
/// Lengths in m, angles in rad.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarIk {
    /// The frame whose origin is solved for.
    pub frame: FrameId,
    /// The first and second joints, in chain order.
    pub joints: [JointId; 2],
    /// `k` in `theta = k q + offset` of each joint (`±1`).
    pub signs: [f64; 2],
    /// `M0` (base to the first joint's frame before its rotation):
    /// rotation, row-major.
    pub r0: [[f64; 3]; 3],
    /// `M0`: translation.
    pub t0: [f64; 3],
    /// `c`, the height of the plane of motion along the first axis.
    pub c: f64,
    /// `t1_xy`, the second joint's origin in the first joint's frame.
    pub t1: [f64; 2],
    /// `m = (m2_x, s m2_y)`.
    pub m2: [f64; 2],
    /// `beta`.
    pub beta: f64,
    /// `s` (`±1`).
    pub s: f64,
    /// The joints' limits (rad), if any.
    pub limits: [Option<(f64, f64)>; 2],
}

impl PlanarIk {
    /// `L1 = |t1_xy|` and `L2 = |m|` (m).
    pub fn lengths(&self) -> (f64, f64) {
        (self.t1[0].hypot(self.t1[1]), self.m2[0].hypot(self.m2[1]))
    }
}
