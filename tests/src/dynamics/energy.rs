//! Kinetic and potential energy, from the bodies' velocities and positions
//! (not from the mass matrix).
//!
//! `T = sum 1/2 m v_c . v_c + 1/2 w . (R I R^T) w`, with `v_c` and `w` from
//! the centre-of-mass Jacobians, and `V = -sum m g . p_c`. Rotor inertia is
//! not included in `T` (it is a drive term).

use model_dsl::Model;
use nalgebra::{DVector, Vector3};

use super::config::Configuration;
use crate::error::{check_len, RefError};
use crate::eval::gravity_vector;
use crate::jacobian::point_jacobian;

/// Kinetic energy of the rigid bodies at `(q, qd)`, J.
pub fn kinetic_energy(model: &Model, q: &DVector<f64>, qd: &DVector<f64>) -> Result<f64, RefError> {
    let cfg = Configuration::new(model, q)?;
    check_len("qd", cfg.n(), qd.len())?;
    let mut t = 0.0;
    for body in cfg.bodies.iter().flatten() {
        let twist = point_jacobian(model, q, body.frame, &body.local.com)? * qd;
        let v_c = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        t += 0.5 * body.local.mass * v_c.norm_squared() + 0.5 * w.dot(&(body.inertia * w));
    }
    Ok(t)
}

/// Potential energy `V = -sum m g . p_c` (zero at the base origin), J.
pub fn potential_energy(model: &Model, q: &DVector<f64>) -> Result<f64, RefError> {
    let cfg = Configuration::new(model, q)?;
    let g = gravity_vector(model);
    Ok(cfg.bodies.iter().flatten().map(|b| -b.local.mass * g.dot(&b.com)).sum())
}
