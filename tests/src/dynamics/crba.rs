//! The joint-space mass matrix, two independent ways.
//!
//! * [`crba`]: composite-rigid-body algorithm with spatial vectors in the
//!   base frame. The composite inertia `Ic_i` of frame `i` is its body's
//!   spatial inertia plus its children's composites; for motions `k` (in
//!   frame `a`) and `l` (in frame `b`, `a` an ancestor of or equal to `b`),
//!   `H_kl = xi_k^T Ic_b xi_l`, and zero when neither frame supports the
//!   other. Then `D = S^T H S` with `S = rates E` (row `k`: the rate of
//!   motion `k` in the independent coordinates).
//! * [`mass_matrix_by_jacobians`]: `sum m J_v^T J_v + J_w^T (R I R^T) J_w`
//!   with the centre-of-mass Jacobians of [`crate::jacobian`].

use model_dsl::Model;
use nalgebra::{DMatrix, DVector, Matrix6};

use super::config::Configuration;
use super::drive::{rotor_matrix, Drive};
use crate::error::RefError;
use crate::eval::coupling_map;
use crate::jacobian::point_jacobian;
use crate::motion::Motion;

/// The mass matrix `D(q)` (n x n) by the composite-rigid-body algorithm;
/// with [`Drive::Included`] the rotor inertia is added.
pub fn crba(model: &Model, q: &DVector<f64>, drive: Drive) -> Result<DMatrix<f64>, RefError> {
    let cfg = Configuration::new(model, q)?;
    let n_frames = model.frames.len();

    // Composite inertias, leaves first (children come after parents).
    let mut composite: Vec<Matrix6<f64>> = cfg
        .bodies
        .iter()
        .map(|b| b.as_ref().map_or(Matrix6::zeros(), |b| b.spatial_inertia()))
        .collect();
    for i in (0..n_frames).rev() {
        if let Some(p) = model.frames[i].parent {
            let c = composite[i];
            composite[p.0] += c;
        }
    }

    // Number the motions frame by frame; `first_index[i]` is the number of
    // the first motion of frame `i`.
    let all: Vec<&Motion> = cfg.motions.iter().flatten().collect();
    let mut first_index = Vec::with_capacity(n_frames);
    let mut next = 0;
    for motions in &cfg.motions {
        first_index.push(next);
        next += motions.len();
    }

    // H over motions: for each motion l in frame b, walk from b to the base.
    let n_m = all.len();
    let mut h = DMatrix::zeros(n_m, n_m);
    for b in 0..n_frames {
        for (offset_l, motion_l) in cfg.motions[b].iter().enumerate() {
            let l = first_index[b] + offset_l;
            let f = composite[b] * motion_l.twist();
            let mut frame = Some(b);
            while let Some(a) = frame {
                for (offset_k, motion_k) in cfg.motions[a].iter().enumerate() {
                    let k = first_index[a] + offset_k;
                    let value = motion_k.twist().dot(&f);
                    h[(k, l)] = value;
                    h[(l, k)] = value;
                }
                frame = model.frames[a].parent.map(|p| p.0);
            }
        }
    }

    // Motion rates in the independent coordinates: rows rate_k^T E.
    let rates = DMatrix::from_fn(n_m, model.joints.len(), |k, j| all[k].rate[j]);
    let s = rates * &cfg.coupling.e;
    let mut d = s.transpose() * h * s;
    if drive == Drive::Included {
        d += rotor_matrix(model, &cfg.coupling);
    }
    Ok(d)
}

/// The mass matrix from centre-of-mass Jacobians:
/// `D = sum_i m_i J_v,i^T J_v,i + J_w,i^T R_i I_i R_i^T J_w,i`
/// (plus the rotor inertia with [`Drive::Included`]).
pub fn mass_matrix_by_jacobians(model: &Model, q: &DVector<f64>, drive: Drive) -> Result<DMatrix<f64>, RefError> {
    let cfg = Configuration::new(model, q)?;
    let n = cfg.n();
    let mut d = DMatrix::zeros(n, n);
    for body in cfg.bodies.iter().flatten() {
        let j = point_jacobian(model, q, body.frame, &body.local.com)?;
        let jv = j.rows(0, 3);
        let jw = j.rows(3, 3);
        let inertia = DMatrix::from_fn(3, 3, |r, c| body.inertia[(r, c)]);
        d += jv.transpose() * jv * body.local.mass + jw.transpose() * inertia * jw;
    }
    if drive == Drive::Included {
        d += rotor_matrix(model, &coupling_map(model)?);
    }
    Ok(d)
}
