//! Forward kinematics: every frame's pose in the base frame.

use model_dsl::{FrameId, Model};
use nalgebra::{DVector, Matrix4};

use crate::error::RefError;
use crate::eval::full_joint_values;
use crate::transforms::local_transform;

/// The frames from the first one attached to the base down to `frame`
/// (inclusive), base side first.
pub fn path_from_base(model: &Model, frame: FrameId) -> Vec<FrameId> {
    let mut path = vec![frame];
    while let Some(parent) = model.frames[path[path.len() - 1].0].parent {
        path.push(parent);
    }
    path.reverse();
    path
}

/// Poses (4x4, in the base frame) of all frames at the full joint vector,
/// indexed by [`FrameId`].
pub fn fk_all_full(model: &Model, q_full: &DVector<f64>) -> Result<Vec<Matrix4<f64>>, RefError> {
    let mut poses: Vec<Matrix4<f64>> = Vec::with_capacity(model.frames.len());
    for (i, frame) in model.frames.iter().enumerate() {
        let parent = frame.parent.map_or(Matrix4::identity(), |p| poses[p.0]);
        poses.push(parent * local_transform(model, FrameId(i), q_full)?);
    }
    Ok(poses)
}

/// Poses (4x4, in the base frame) of all frames, indexed by [`FrameId`], at
/// the independent coordinates `q`.
///
/// Fails with [`RefError::Soft`] if any frame is a soft segment.
pub fn fk_all(model: &Model, q: &DVector<f64>) -> Result<Vec<Matrix4<f64>>, RefError> {
    fk_all_full(model, &full_joint_values(model, q)?)
}

/// Pose of `frame` in the base frame at the full joint vector; only the
/// frames on its path are evaluated.
pub fn fk_full(model: &Model, q_full: &DVector<f64>, frame: FrameId) -> Result<Matrix4<f64>, RefError> {
    let mut pose = Matrix4::identity();
    for f in path_from_base(model, frame) {
        pose *= local_transform(model, f, q_full)?;
    }
    Ok(pose)
}

/// Pose of `frame` in the base frame at the independent coordinates `q`.
pub fn fk(model: &Model, q: &DVector<f64>, frame: FrameId) -> Result<Matrix4<f64>, RefError> {
    fk_full(model, &full_joint_values(model, q)?, frame)
}
