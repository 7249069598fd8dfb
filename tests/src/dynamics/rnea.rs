//! Inverse dynamics by the recursive Newton-Euler algorithm, with spatial
//! vectors in the base frame (Featherstone, "Rigid Body Dynamics
//! Algorithms", 2008, sec. 5.3 in base coordinates).
//!
//! Forward pass over the frames (parents first), each joint motion of a frame
//! applied in order with its unit twist `xi` (base frame) and rate `sd`:
//! `a += xi sdd + (v x xi) sd`, `v += xi sd`, where `v` is the velocity of
//! the body the axis is fixed in (`xi` moves with it: `d xi/dt = v x xi`).
//! The base starts at `v = 0`, `a = [0; -g]` when gravity is on (the base
//! acceleration trick). A body's force is `f = I a + v x* I v`.
//!
//! Backward pass: every frame's subtree force is passed to its parent, and a
//! motion in a frame transmits `tau_s = xi . f_subtree`. With
//! `sd = rate . qd_full` the full joint torques are `tau_full = sum rate tau_s`
//! and the independent ones `tau = E^T tau_full`.

use model_dsl::Model;
use nalgebra::{DVector, Vector6};

use super::config::Configuration;
use super::drive::{drive_torque, Drive};
use crate::error::{check_len, RefError};
use crate::eval::gravity_vector;
use crate::spatial::{cross_force, cross_motion};

/// Inverse dynamics `tau = D(q) qdd + C(q, qd) qd + G(q)` (plus the drive
/// terms when `drive` is [`Drive::Included`]; `G` only when `gravity_on`),
/// in the independent coordinates.
pub fn rnea(
    model: &Model,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    gravity_on: bool,
    drive: Drive,
) -> Result<DVector<f64>, RefError> {
    let cfg = Configuration::new(model, q)?;
    check_len("qd", cfg.n(), qd.len())?;
    check_len("qdd", cfg.n(), qdd.len())?;
    let qd_full = &cfg.coupling.e * qd;
    let qdd_full = &cfg.coupling.e * qdd;

    let g = gravity_vector(model);
    let base_acc = if gravity_on {
        Vector6::new(0.0, 0.0, 0.0, -g.x, -g.y, -g.z)
    } else {
        Vector6::zeros()
    };

    // Forward pass: velocities, accelerations and body forces.
    let n_frames = model.frames.len();
    let mut vel: Vec<Vector6<f64>> = Vec::with_capacity(n_frames);
    let mut acc: Vec<Vector6<f64>> = Vec::with_capacity(n_frames);
    let mut force: Vec<Vector6<f64>> = Vec::with_capacity(n_frames);
    for (i, frame) in model.frames.iter().enumerate() {
        let (mut v, mut a) = match frame.parent {
            Some(p) => (vel[p.0], acc[p.0]),
            None => (Vector6::zeros(), base_acc),
        };
        for motion in &cfg.motions[i] {
            let xi = motion.twist();
            let sd = motion.rate.dot(&qd_full);
            let sdd = motion.rate.dot(&qdd_full);
            a += xi * sdd + cross_motion(&v, &xi) * sd;
            v += xi * sd;
        }
        let f = match &cfg.bodies[i] {
            Some(body) => {
                let inertia = body.spatial_inertia();
                inertia * a + cross_force(&v, &(inertia * v))
            }
            None => Vector6::zeros(),
        };
        vel.push(v);
        acc.push(a);
        force.push(f);
    }

    // Backward pass: subtree forces and joint torques.
    let mut tau_full = DVector::zeros(model.joints.len());
    for i in (0..n_frames).rev() {
        let f = force[i];
        for motion in &cfg.motions[i] {
            tau_full += &motion.rate * motion.twist().dot(&f);
        }
        if let Some(p) = model.frames[i].parent {
            force[p.0] += f;
        }
    }

    let mut tau = cfg.coupling.e.transpose() * tau_full;
    if drive == Drive::Included {
        tau += drive_torque(model, &cfg.coupling, qd, qdd);
    }
    Ok(tau)
}
