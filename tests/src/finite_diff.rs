//! Finite-difference checks, built only on forward kinematics and plain
//! function evaluation (central differences).

use model_dsl::{FrameId, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::RefError;
use crate::kinematics::fk;
use crate::transforms::{rotation_of, translation_of};

/// The step used by the finite-difference helpers.
pub const FD_STEP: f64 = 1e-6;

/// The vector of the skew-symmetric part of `m`: `vee(skew(w)) = w`.
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5
}

/// Central-difference derivative of a vector function of `q`, one column per coordinate.
pub fn fd_jacobian<F>(q: &DVector<f64>, h: f64, f: F) -> Result<DMatrix<f64>, RefError>
where
    F: Fn(&DVector<f64>) -> Result<DVector<f64>, RefError>,
{
    let mut columns = Vec::with_capacity(q.len());
    for k in 0..q.len() {
        let mut plus = q.clone();
        let mut minus = q.clone();
        plus[k] += h;
        minus[k] -= h;
        columns.push((f(&plus)? - f(&minus)?) / (2.0 * h));
    }
    let rows = columns.first().map_or(0, |c| c.len());
    Ok(DMatrix::from_fn(rows, q.len(), |r, c| columns[c][r]))
}

/// Central-difference gradient of a scalar function of `q`.
pub fn fd_gradient<F>(q: &DVector<f64>, h: f64, f: F) -> Result<DVector<f64>, RefError>
where
    F: Fn(&DVector<f64>) -> Result<f64, RefError>,
{
    let j = fd_jacobian(q, h, |q| Ok(DVector::from_element(1, f(q)?)))?;
    Ok(j.row(0).transpose())
}

/// `d p / d q` of the origin of `frame` (3 x n) by central differences of [`fk`].
pub fn fd_position_jacobian(model: &Model, q: &DVector<f64>, frame: FrameId) -> Result<DMatrix<f64>, RefError> {
    fd_jacobian(q, FD_STEP, |q| {
        let p = translation_of(&fk(model, q, frame)?);
        Ok(DVector::from_column_slice(p.as_slice()))
    })
}

/// Angular rows (3 x n): column k is `vee(dR/dq_k R^T)`, with `dR/dq_k` by
/// central differences of [`fk`].
pub fn fd_angular_jacobian(model: &Model, q: &DVector<f64>, frame: FrameId) -> Result<DMatrix<f64>, RefError> {
    let r = rotation_of(&fk(model, q, frame)?);
    let h = FD_STEP;
    let mut out = DMatrix::zeros(3, q.len());
    for k in 0..q.len() {
        let mut plus = q.clone();
        let mut minus = q.clone();
        plus[k] += h;
        minus[k] -= h;
        let dr = (rotation_of(&fk(model, &plus, frame)?) - rotation_of(&fk(model, &minus, frame)?)) / (2.0 * h);
        out.set_column(k, &vee(&(dr * r.transpose())));
    }
    Ok(out)
}
