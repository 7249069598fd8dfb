//! Bodies beyond the model frames' rigid inertia (the lumped masses of
//! soft segments), and the other contributions soft segments make to the
//! dynamics: elastic potential energy and damping.

use super::linalg::{Mat3, Vec3};
use super::lower::Lowering;
use crate::sym::{Ctx, Id};

/// A body that is not the rigid inertia of a model frame: lumped masses of
/// soft segments. Its centre of mass may move in its frame (depend on `q`).
#[derive(Clone, Debug)]
pub(crate) struct ExtraBody {
    /// The frame the body is expressed in (index into `Model::frames`;
    /// `None`: the base frame).
    pub frame: Option<usize>,
    pub mass: Id,
    /// Centre of mass in the frame's coordinates; may depend on `q`.
    pub com: Vec3,
    /// Inertia about the centre of mass, in the frame's axes.
    pub inertia: Mat3,
}

/// Contributions to the dynamics beyond the model frames' rigid inertia.
#[derive(Clone, Debug, Default)]
pub(crate) struct ExtraDynamics {
    pub bodies: Vec<ExtraBody>,
    /// Additional potential energy terms (elastic energy, J); `G` includes them.
    pub potential: Vec<Id>,
    /// Additional viscous damping `(coordinate, coefficient)`, added to the joint's viscous term.
    pub damping: Vec<(usize, Id)>,
    /// Dissipative force `dR/dqd` of a Rayleigh function written in the
    /// model file, one entry per coordinate (empty: none).
    pub dissipation: Vec<Id>,
}

/// The rigid bodies of the model frames, then `extra.bodies`.
pub(crate) fn all_bodies(cx: &mut Ctx, low: &Lowering, extra: &ExtraDynamics) -> Vec<ExtraBody> {
    let z = cx.zero();
    let mut out = Vec::new();
    for (b, frame) in low.model.frames.iter().enumerate() {
        let Some(inertia) = &frame.inertia else { continue };
        let mass = low.expr(cx, &inertia.mass);
        let com = low.vec3(cx, &inertia.com);
        let mut ii = [[z; 3]; 3];
        for r in 0..3 {
            for s in 0..3 {
                ii[r][s] = low.expr(cx, &inertia.inertia[r][s]);
            }
        }
        out.push(ExtraBody {
            frame: Some(b),
            mass,
            com,
            inertia: ii,
        });
    }
    out.extend(extra.bodies.iter().cloned());
    out
}
