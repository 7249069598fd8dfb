//! Joint motions: where the joints of each frame move it, as screw axes in
//! the base frame.
//!
//! Each frame's local transform is factored into elementary steps, in the
//! order they are applied:
//! * standard DH: `Rz(theta) Tz(d) Tx(a) Rx(alpha)`;
//! * modified DH: `Rx(alpha) Tx(a) Rz(theta) Tz(d)`;
//! * pose: `Tx(x) Ty(y) Tz(z)` then `Rz(yaw) Ry(pitch) Rx(roll)`, `Rot(axis, angle)`
//!   or a fixed matrix.
//!
//! A step whose amount depends on the joints becomes a [`Motion`]: a
//! rotation about, or translation along, the step's axis expressed in the
//! base frame, through the origin of the intermediate frame the step is
//! applied in. So, for standard DH, `theta` turns about the parent's z axis
//! through the parent origin; for modified DH it turns about the frame's own
//! z axis (after `Rx(alpha) Tx(a)`); a pose angle turns about
//! `R_parent axis` through `p_parent + R_parent translation`; a pose
//! translation moves along the parent's axes.
//!
//! Every amount must be affine in the joints (the IR guarantees this for
//! joint coordinates), so the rate of a step is `coeffs . qd_full` exactly.

use model_dsl::{DhConvention, FrameId, Model, Rotation, Transform};
use nalgebra::{DVector, Matrix3, Matrix4, Vector3, Vector6};

use crate::error::RefError;
use crate::eval::{affine_or_err, Affine};
use crate::transforms::{axis_angle, homogeneous, rotation_of, translation_of};

/// Whether a step turns or slides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionKind {
    Revolute,
    Prismatic,
}

/// One elementary step of a local transform.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Rotate about (or translate along) a unit `axis` given in the
    /// coordinates of the intermediate frame before the step, by `amount`.
    Move {
        kind: MotionKind,
        axis: Vector3<f64>,
        amount: Affine,
    },
    /// A constant transform.
    Fixed(Matrix4<f64>),
}

impl Step {
    /// The step's homogeneous transform at the full joint vector.
    pub fn matrix(&self, q_full: &DVector<f64>) -> Matrix4<f64> {
        match self {
            Step::Move { kind, axis, amount } => {
                let s = amount.value(q_full);
                match kind {
                    MotionKind::Revolute => homogeneous(&axis_angle(axis, s), &Vector3::zeros()),
                    MotionKind::Prismatic => homogeneous(&Matrix3::identity(), &(axis * s)),
                }
            }
            Step::Fixed(t) => *t,
        }
    }
}

/// The elementary steps of a frame's local transform, in application order.
pub fn steps(model: &Model, frame: FrameId) -> Result<Vec<Step>, RefError> {
    let f = &model.frames[frame.0];
    let amount = |what: &str, e| affine_or_err(model, e, &format!("{what} of frame `{}`", f.name));
    let rot = |axis: Vector3<f64>, a: Affine| Step::Move {
        kind: MotionKind::Revolute,
        axis,
        amount: a,
    };
    let slide = |axis: Vector3<f64>, a: Affine| Step::Move {
        kind: MotionKind::Prismatic,
        axis,
        amount: a,
    };
    let x = Vector3::x();
    let y = Vector3::y();
    let z = Vector3::z();
    Ok(match &f.transform {
        Transform::Dh {
            convention,
            a,
            alpha,
            d,
            theta,
        } => {
            let a = amount("a", a)?;
            let alpha = amount("alpha", alpha)?;
            let d = amount("d", d)?;
            let theta = amount("theta", theta)?;
            match convention {
                DhConvention::Standard => {
                    vec![rot(z, theta), slide(z, d), slide(x, a), rot(x, alpha)]
                }
                DhConvention::Modified => {
                    vec![rot(x, alpha), slide(x, a), rot(z, theta), slide(z, d)]
                }
            }
        }
        Transform::Pose { translation, rotation } => {
            let mut out = vec![
                slide(x, amount("translation x", &translation[0])?),
                slide(y, amount("translation y", &translation[1])?),
                slide(z, amount("translation z", &translation[2])?),
            ];
            match rotation {
                Rotation::Identity => {}
                Rotation::Rpy { roll, pitch, yaw } => {
                    out.push(rot(z, amount("yaw", yaw)?));
                    out.push(rot(y, amount("pitch", pitch)?));
                    out.push(rot(x, amount("roll", roll)?));
                }
                Rotation::AxisAngle { axis, angle } => {
                    out.push(rot(Vector3::from(*axis).normalize(), amount("angle", angle)?));
                }
                Rotation::Matrix(m) => {
                    let r = Matrix3::from_fn(|r, c| m[r][c]);
                    out.push(Step::Fixed(homogeneous(&r, &Vector3::zeros())));
                }
            }
            out
        }
        Transform::Soft(_) => return Err(RefError::Soft { frame: f.name.clone() }),
    })
}

/// The product of a frame's steps (equals [`crate::transforms::local_transform`]).
pub fn steps_product(model: &Model, frame: FrameId, q_full: &DVector<f64>) -> Result<Matrix4<f64>, RefError> {
    Ok(steps(model, frame)?
        .iter()
        .fold(Matrix4::identity(), |t, s| t * s.matrix(q_full)))
}

/// A joint motion in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The frame whose local transform contains the step.
    pub frame: FrameId,
    pub kind: MotionKind,
    /// Unit axis, base frame.
    pub axis: Vector3<f64>,
    /// A point on the axis, base frame (meaningful for revolute motions).
    pub point: Vector3<f64>,
    /// `d s / d q_full`: the step's amount `s` changes at `rate . qd_full`.
    pub rate: DVector<f64>,
}

impl Motion {
    /// The unit twist in Plücker coordinates at the base origin,
    /// `[angular; linear]`: `[u; p x u]` (revolute) or `[0; u]` (prismatic).
    pub fn twist(&self) -> Vector6<f64> {
        let (w, v) = match self.kind {
            MotionKind::Revolute => (self.axis, self.point.cross(&self.axis)),
            MotionKind::Prismatic => (Vector3::zeros(), self.axis),
        };
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }

    /// Velocity of the base-frame point `p` and angular velocity, per unit
    /// rate of the step: `[u x (p - point); u]` or `[u; 0]`.
    pub fn velocity_at(&self, p: &Vector3<f64>) -> Vector6<f64> {
        let (v, w) = match self.kind {
            MotionKind::Revolute => (self.axis.cross(&(p - self.point)), self.axis),
            MotionKind::Prismatic => (self.axis, Vector3::zeros()),
        };
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }
}

/// The joint motions of `frame`, whose parent has pose `parent_pose` (base
/// frame), at the full joint vector. Steps that do not depend on any joint
/// are skipped.
pub fn frame_motions(
    model: &Model,
    frame: FrameId,
    parent_pose: &Matrix4<f64>,
    q_full: &DVector<f64>,
) -> Result<Vec<Motion>, RefError> {
    let mut pose = *parent_pose;
    let mut out = Vec::new();
    for step in steps(model, frame)? {
        if let Step::Move { kind, axis, amount } = &step {
            if amount.mentions_joint() {
                out.push(Motion {
                    frame,
                    kind: *kind,
                    axis: rotation_of(&pose) * axis,
                    point: translation_of(&pose),
                    rate: amount.coeffs.clone(),
                });
            }
        }
        pose *= step.matrix(q_full);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::*;
    use crate::transforms::local_transform;
    use approx::assert_relative_eq;

    #[test]
    fn steps_multiply_to_the_closed_form_transforms() {
        let mut rng = Rng::new(7);
        let models = [
            random_chain(&mut rng, DhConvention::Standard, 6),
            random_chain(&mut rng, DhConvention::Modified, 6),
            branching_tree(&mut rng),
            puma560(),
        ];
        for model in &models {
            for _ in 0..3 {
                let q_full = rng.vector(model.joints.len(), -2.0, 2.0);
                for i in 0..model.frames.len() {
                    let closed = local_transform(model, FrameId(i), &q_full).unwrap();
                    let product = steps_product(model, FrameId(i), &q_full).unwrap();
                    assert_relative_eq!(closed, product, epsilon = 1e-14);
                }
            }
        }
    }
}
