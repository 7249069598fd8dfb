//! The folded joint tree of a [`NumericRobot`], in plain `f64` numbers, for
//! exporting a model to other rigid-body libraries (the optional baselines
//! of `bench/baselines/`).
//!
//! Each [`TreeJoint`] is one moving node: a revolute joint about the `z`
//! axis of its own frame, placed at a constant pose in its parent's frame
//! (the angle offset folded in), carrying one merged rigid body given the
//! way Pinocchio and URDF take it: mass, centre of mass and the inertia
//! tensor about the centre of mass, in the joint frame's axes. A joint
//! whose angle is `-q` gets the axis `-z` (`axis_sign = -1`).
//!
//! Only revolute nodes with `theta = +-q + offset` (to within 1e-12 in the
//! scale, which is computed as a difference of two evaluations) are exported; prismatic
//! nodes and other scales are refused with an [`Unsupported`] error.

use super::{shift, Kind, NumericRobot, Pose64, Unsupported};
use nalgebra::{Matrix3, Vector3};

/// One revolute joint of the exported tree (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct TreeJoint {
    /// Parent joint (`None`: the base frame).
    pub parent: Option<usize>,
    /// Index of the generalized coordinate that drives the joint.
    pub q_index: usize,
    /// `+1` or `-1`: the joint turns about `axis_sign * z` of its frame.
    pub axis_sign: f64,
    /// Rotation of the joint frame (at zero angle) in the parent's frame, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Origin of the joint frame in the parent's frame, m.
    pub translation: [f64; 3],
    /// Mass of the body rigidly attached to the joint frame, kg.
    pub mass: f64,
    /// Its centre of mass in the joint frame, m (zero for a massless body).
    pub com: [f64; 3],
    /// Its inertia tensor about the centre of mass, joint-frame axes, kg m^2.
    pub inertia: [[f64; 3]; 3],
}

/// Where a named frame sits: rigidly attached to a joint (or the base) at a constant pose.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeFrame {
    /// The joint it is attached to (`None`: the base frame).
    pub joint: Option<usize>,
    /// Rotation of the frame in the joint frame, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Origin of the frame in the joint frame, m.
    pub translation: [f64; 3],
}

/// Per-coordinate drive terms and gravity of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeDrive {
    /// Reflected rotor inertia per coordinate, kg m^2.
    pub rotor_inertia: Vec<f64>,
    /// Viscous friction per coordinate, N m s/rad.
    pub viscous: Vec<f64>,
    /// Coulomb friction magnitude per coordinate, N m.
    pub coulomb: Vec<f64>,
    /// Gravity in the base frame, m/s^2.
    pub gravity: [f64; 3],
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

impl<const N: usize, const B: usize> NumericRobot<f64, N, B> {
    /// The joints of the folded tree, parents first.
    pub fn tree_joints(&self) -> Result<Vec<TreeJoint>, Unsupported> {
        let mut out = Vec::with_capacity(B);
        for (i, n) in self.nodes.iter().enumerate() {
            if n.kind != Kind::Revolute {
                return Err(Unsupported(format!("node {i} is prismatic")));
            }
            // `scale` is `theta(q = 1) - theta(q = 0)` in floating point, so
            // `q + offset` may give 1 - 2^-53; anything further from +-1 is
            // not a rigid revolute joint in `q`.
            if (n.scale.abs() - 1.0).abs() > 1e-12 {
                return Err(Unsupported(format!("node {i} turns by {} q, not +-q", n.scale)));
            }
            let pre = Pose64 { r: n.pre_r, p: n.pre_p }.then(&Pose64::rot_z(n.offset));
            let com = if n.m > 0.0 { n.h / n.m } else { Vector3::zeros() };
            let ic = n.io - shift(n.m, &com);
            out.push(TreeJoint {
                parent: n.parent,
                q_index: n.k,
                axis_sign: n.scale.signum(),
                rotation: rows(&pre.r),
                translation: arr(&pre.p),
                mass: n.m,
                com: arr(&com),
                inertia: rows(&ic),
            });
        }
        Ok(out)
    }

    /// Where frame `name` sits in the folded tree.
    pub fn tree_frame(&self, name: &str) -> Result<TreeFrame, Unsupported> {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Unsupported(format!("no frame `{name}`")))?;
        let a = &self.anchors[i];
        Ok(TreeFrame {
            joint: a.node,
            rotation: rows(&a.off.r),
            translation: arr(&a.off.p),
        })
    }

    /// Rotor inertia, friction and gravity.
    pub fn tree_drive(&self) -> TreeDrive {
        TreeDrive {
            rotor_inertia: self.rotor.to_vec(),
            viscous: self.viscous.to_vec(),
            coulomb: self.coulomb.to_vec(),
            gravity: arr(&(-self.neg_g)),
        }
    }
}
