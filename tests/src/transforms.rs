//! Closed-form homogeneous transforms, written out as in the textbooks.
//!
//! These are the matrices [`crate::fk`] multiplies; the Jacobian and the
//! dynamics use the elementary factorisation of [`crate::motion`] instead,
//! and the unit tests check that both agree.

use model_dsl::{DhConvention, FrameId, Model, Rotation, Transform};
use nalgebra::{DVector, Matrix3, Matrix4, Vector3};

use crate::error::RefError;
use crate::eval::eval_at;

/// Rotation about x by `a` (rad).
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about y by `a` (rad).
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation about z by `a` (rad).
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`, written out.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rodrigues' formula: rotation by `angle` about `axis` (normalised here).
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let u = axis.normalize();
    let (s, c) = angle.sin_cos();
    let v = 1.0 - c;
    Matrix3::new(
        c + u.x * u.x * v,
        u.x * u.y * v - u.z * s,
        u.x * u.z * v + u.y * s,
        u.y * u.x * v + u.z * s,
        c + u.y * u.y * v,
        u.y * u.z * v - u.x * s,
        u.z * u.x * v - u.y * s,
        u.z * u.y * v + u.x * s,
        c + u.z * u.z * v,
    )
}

/// Standard (distal) DH: `Rz(theta) Tz(d) Tx(a) Rx(alpha)`, written out.
pub fn dh_standard(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    #[rustfmt::skip]
    let t = Matrix4::new(
        ct, -st * ca,  st * sa, a * ct,
        st,  ct * ca, -ct * sa, a * st,
        0.0,      sa,       ca,      d,
        0.0,     0.0,      0.0,    1.0,
    );
    t
}

/// Modified (proximal, Craig) DH: `Rx(alpha) Tx(a) Rz(theta) Tz(d)`, written out.
pub fn dh_modified(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    #[rustfmt::skip]
    let t = Matrix4::new(
        ct,      -st,       0.0,        a,
        st * ca,  ct * ca,  -sa,  -sa * d,
        st * sa,  ct * sa,   ca,   ca * d,
        0.0,      0.0,      0.0,      1.0,
    );
    t
}

/// The homogeneous transform `[R p; 0 1]`.
pub fn homogeneous(r: &Matrix3<f64>, p: &Vector3<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(p);
    t
}

/// The rotation part of a homogeneous transform.
pub fn rotation_of(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

/// The translation part of a homogeneous transform.
pub fn translation_of(t: &Matrix4<f64>) -> Vector3<f64> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

/// The rotation matrix of a `Pose` rotation at the full joint vector.
pub fn rotation_matrix(model: &Model, rotation: &Rotation, q_full: &DVector<f64>) -> Matrix3<f64> {
    match rotation {
        Rotation::Identity => Matrix3::identity(),
        Rotation::Rpy { roll, pitch, yaw } => rpy(
            eval_at(model, roll, q_full),
            eval_at(model, pitch, q_full),
            eval_at(model, yaw, q_full),
        ),
        Rotation::AxisAngle { axis, angle } => axis_angle(&Vector3::from(*axis), eval_at(model, angle, q_full)),
        Rotation::Matrix(m) => Matrix3::from_fn(|r, c| m[r][c]),
    }
}

/// The transform from the frame's parent to the frame at the full joint vector.
pub fn local_transform(model: &Model, frame: FrameId, q_full: &DVector<f64>) -> Result<Matrix4<f64>, RefError> {
    let f = &model.frames[frame.0];
    let ev = |e| eval_at(model, e, q_full);
    match &f.transform {
        Transform::Dh {
            convention,
            a,
            alpha,
            d,
            theta,
        } => {
            let (a, alpha, d, theta) = (ev(a), ev(alpha), ev(d), ev(theta));
            Ok(match convention {
                DhConvention::Standard => dh_standard(a, alpha, d, theta),
                DhConvention::Modified => dh_modified(a, alpha, d, theta),
            })
        }
        Transform::Pose { translation, rotation } => {
            let p = Vector3::from_fn(|i, _| ev(&translation[i]));
            Ok(homogeneous(&rotation_matrix(model, rotation, q_full), &p))
        }
        Transform::Soft(_) => Err(RefError::Soft { frame: f.name.clone() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::FRAC_PI_2;

    fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
        homogeneous(&Matrix3::identity(), &Vector3::new(x, y, z))
    }

    fn rot(r: Matrix3<f64>) -> Matrix4<f64> {
        homogeneous(&r, &Vector3::zeros())
    }

    #[test]
    fn elementary_rotations_turn_the_right_way() {
        let x = Vector3::x();
        let y = Vector3::y();
        let z = Vector3::z();
        assert_relative_eq!(rot_z(FRAC_PI_2) * x, y, epsilon = 1e-15);
        assert_relative_eq!(rot_x(FRAC_PI_2) * y, z, epsilon = 1e-15);
        assert_relative_eq!(rot_y(FRAC_PI_2) * z, x, epsilon = 1e-15);
    }

    #[test]
    fn written_out_matrices_match_their_products() {
        let (a, alpha, d, theta) = (0.31, -0.7, 0.12, 1.3);
        let std = rot(rot_z(theta)) * trans(0.0, 0.0, d) * trans(a, 0.0, 0.0) * rot(rot_x(alpha));
        assert_relative_eq!(dh_standard(a, alpha, d, theta), std, epsilon = 1e-15);
        let md = rot(rot_x(alpha)) * trans(a, 0.0, 0.0) * rot(rot_z(theta)) * trans(0.0, 0.0, d);
        assert_relative_eq!(dh_modified(a, alpha, d, theta), md, epsilon = 1e-15);
        let (r, p, y) = (0.4, -1.1, 2.5);
        assert_relative_eq!(rpy(r, p, y), rot_z(y) * rot_y(p) * rot_x(r), epsilon = 1e-15);
    }

    #[test]
    fn rodrigues_matches_elementary_rotations_and_is_orthonormal() {
        assert_relative_eq!(axis_angle(&Vector3::x(), 0.8), rot_x(0.8), epsilon = 1e-15);
        assert_relative_eq!(axis_angle(&Vector3::y(), 0.8), rot_y(0.8), epsilon = 1e-15);
        assert_relative_eq!(axis_angle(&(Vector3::z() * 3.0), 0.8), rot_z(0.8), epsilon = 1e-15);
        let axis = Vector3::new(0.3, -0.5, 0.8);
        let r = axis_angle(&axis, 2.1);
        assert_relative_eq!(r * r.transpose(), Matrix3::identity(), epsilon = 1e-14);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-14);
        assert_relative_eq!(r * axis, axis, epsilon = 1e-14);
    }
}
