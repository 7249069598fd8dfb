//! Joint-side (drive) terms: reflected rotor inertia, viscous and Coulomb
//! friction, `tau_j = rotor_j qdd_j + viscous_j qd_j + coulomb_j sign(qd_j)`.
//!
//! The IR defines them on independent joints; they are applied in the full
//! joint space and mapped with `E^T` (identical for independent joints, and
//! the physically consistent choice should a coupled joint ever carry one).

use model_dsl::Model;
use nalgebra::{DMatrix, DVector};

use crate::eval::{optional_const, CouplingMap};

/// Whether to include the drive terms (rotor inertia and friction) on top of
/// the rigid-body dynamics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// Rigid-body dynamics only.
    Excluded,
    /// Add rotor inertia (mass matrix, `qdd` terms) and friction (`qd` terms).
    Included,
}

/// `sign(x)` with `sign(0) = 0` (unlike `f64::signum`).
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `E^T diag(rotor) E`: the rotor inertia added to the mass matrix.
pub(crate) fn rotor_matrix(model: &Model, coupling: &CouplingMap) -> DMatrix<f64> {
    let rotor = DVector::from_iterator(
        model.joints.len(),
        model.joints.iter().map(|j| optional_const(model, &j.rotor_inertia)),
    );
    coupling.e.transpose() * DMatrix::from_diagonal(&rotor) * &coupling.e
}

/// The drive torques in the independent coordinates.
pub(crate) fn drive_torque(
    model: &Model,
    coupling: &CouplingMap,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> DVector<f64> {
    let qd_full = &coupling.e * qd;
    let qdd_full = &coupling.e * qdd;
    let tau_full = DVector::from_fn(model.joints.len(), |j, _| {
        let joint = &model.joints[j];
        optional_const(model, &joint.rotor_inertia) * qdd_full[j]
            + optional_const(model, &joint.viscous) * qd_full[j]
            + optional_const(model, &joint.coulomb) * sign(qd_full[j])
    });
    coupling.e.transpose() * tau_full
}
