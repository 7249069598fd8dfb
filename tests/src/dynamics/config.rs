//! Everything the dynamics needs that depends on the configuration only:
//! joint values, frame poses, joint motions and body inertias, all in the
//! base frame.

use model_dsl::{FrameId, Model};
use nalgebra::{DVector, Matrix3, Matrix4, Matrix6, Vector3};

use crate::error::RefError;
use crate::eval::{coupling_map, full_joint_values, local_inertia, CouplingMap, LocalInertia};
use crate::kinematics::fk_all_full;
use crate::motion::{frame_motions, Motion};
use crate::spatial::spatial_inertia;
use crate::transforms::{rotation_of, translation_of};

/// A rigid body (a frame with inertial data) at the current configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub frame: FrameId,
    /// The data as given in the frame.
    pub local: LocalInertia,
    /// Centre of mass, base frame.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass in base axes, `R I R^T`.
    pub inertia: Matrix3<f64>,
}

impl Body {
    fn new(frame: FrameId, local: LocalInertia, pose: &Matrix4<f64>) -> Body {
        let r = rotation_of(pose);
        Body {
            frame,
            com: translation_of(pose) + r * local.com,
            inertia: r * local.inertia * r.transpose(),
            local,
        }
    }

    /// Spatial inertia at the base origin (see [`crate::spatial`]).
    pub fn spatial_inertia(&self) -> Matrix6<f64> {
        spatial_inertia(self.local.mass, &self.com, &self.inertia)
    }
}

/// The configuration-dependent data of a model at `q`.
#[derive(Clone, Debug)]
pub struct Configuration {
    pub coupling: CouplingMap,
    pub q_full: DVector<f64>,
    /// Pose of each frame (base frame), indexed by [`FrameId`].
    pub poses: Vec<Matrix4<f64>>,
    /// Joint motions introduced by each frame, indexed by [`FrameId`].
    pub motions: Vec<Vec<Motion>>,
    /// The body attached to each frame, if any, indexed by [`FrameId`].
    pub bodies: Vec<Option<Body>>,
}

impl Configuration {
    pub fn new(model: &Model, q: &DVector<f64>) -> Result<Configuration, RefError> {
        let coupling = coupling_map(model)?;
        let q_full = full_joint_values(model, q)?;
        let poses = fk_all_full(model, &q_full)?;
        let mut motions = Vec::with_capacity(model.frames.len());
        let mut bodies = Vec::with_capacity(model.frames.len());
        for (i, frame) in model.frames.iter().enumerate() {
            let id = FrameId(i);
            let parent_pose = frame.parent.map_or(Matrix4::identity(), |p| poses[p.0]);
            motions.push(frame_motions(model, id, &parent_pose, &q_full)?);
            bodies.push(
                frame
                    .inertia
                    .as_ref()
                    .map(|inertia| Body::new(id, local_inertia(model, inertia), &poses[i])),
            );
        }
        Ok(Configuration {
            coupling,
            q_full,
            poses,
            motions,
            bodies,
        })
    }

    /// Number of independent coordinates.
    pub fn n(&self) -> usize {
        self.coupling.n()
    }
}
