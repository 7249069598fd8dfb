//! Geometric Jacobians by the axis / cross-product construction.
//!
//! A `6 x n` Jacobian maps the independent joint rates `qd` to
//! `[v; w]`: rows 0..3 the linear velocity of a point, rows 3..6 the angular
//! velocity, both in the base frame. Each joint motion on the path from the
//! base contributes `[u x (p - point); u]` (revolute) or `[u; 0]`
//! (prismatic) times its rate `d s / d q_full`; the result is chained
//! through the coupling matrix: `J = J_full E`.

use model_dsl::{FrameId, Model};
use nalgebra::{DMatrix, DVector, Matrix4, Vector3};

use crate::error::RefError;
use crate::eval::{coupling_map, full_joint_values};
use crate::kinematics::path_from_base;
use crate::motion::frame_motions;
use crate::transforms::local_transform;

/// Geometric Jacobian of the origin of `frame` (6 x n, base frame).
pub fn geometric_jacobian(model: &Model, q: &DVector<f64>, frame: FrameId) -> Result<DMatrix<f64>, RefError> {
    point_jacobian(model, q, frame, &Vector3::zeros())
}

/// Geometric Jacobian (6 x n, base frame) of the point of `frame` whose
/// coordinates in that frame are `point` (e.g. a centre of mass).
pub fn point_jacobian(
    model: &Model,
    q: &DVector<f64>,
    frame: FrameId,
    point: &Vector3<f64>,
) -> Result<DMatrix<f64>, RefError> {
    let coupling = coupling_map(model)?;
    let q_full = full_joint_values(model, q)?;
    let path = path_from_base(model, frame);

    // Poses along the path, then the target point in the base frame.
    let mut parent_poses = Vec::with_capacity(path.len());
    let mut pose = Matrix4::identity();
    for &f in &path {
        parent_poses.push(pose);
        pose *= local_transform(model, f, &q_full)?;
    }
    let target = pose.transform_point(&(*point).into()).coords;

    let mut j_full = DMatrix::zeros(6, model.joints.len());
    for (&f, parent_pose) in path.iter().zip(&parent_poses) {
        for motion in frame_motions(model, f, parent_pose, &q_full)? {
            j_full += motion.velocity_at(&target) * motion.rate.transpose();
        }
    }
    Ok(j_full * coupling.e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::finite_diff::{fd_angular_jacobian, fd_jacobian, fd_position_jacobian, FD_STEP};
    use crate::kinematics::{fk, fk_all};
    use crate::test_models::*;
    use approx::assert_relative_eq;
    use model_dsl::DhConvention;

    fn test_models(rng: &mut Rng) -> Vec<Model> {
        vec![
            random_chain(rng, DhConvention::Standard, 6),
            random_chain(rng, DhConvention::Modified, 6),
            branching_tree(rng),
            puma560(),
            planar_two_link(&TWO_LINK),
        ]
    }

    #[test]
    fn two_link_kinematics_closed_form() {
        let p = TWO_LINK;
        let model = planar_two_link(&p);
        let tip = model.frame_by_name("link2").unwrap();
        let mut rng = Rng::new(3);
        for _ in 0..5 {
            let q = rng.vector(2, -3.0, 3.0);
            let (s1, c1) = q[0].sin_cos();
            let (s12, c12) = (q[0] + q[1]).sin_cos();
            let t = fk(&model, &q, tip).unwrap();
            assert_relative_eq!(t[(0, 3)], p.l1 * c1 + p.l2 * c12, epsilon = 1e-14);
            assert_relative_eq!(t[(1, 3)], p.l1 * s1 + p.l2 * s12, epsilon = 1e-14);
            assert_relative_eq!(t[(2, 3)], 0.0, epsilon = 1e-14);
            assert_relative_eq!(t[(0, 0)], c12, epsilon = 1e-14);
            assert_relative_eq!(t[(1, 0)], s12, epsilon = 1e-14);

            let j = geometric_jacobian(&model, &q, tip).unwrap();
            #[rustfmt::skip]
            let expected = DMatrix::from_row_slice(6, 2, &[
                -p.l1 * s1 - p.l2 * s12, -p.l2 * s12,
                 p.l1 * c1 + p.l2 * c12,  p.l2 * c12,
                 0.0, 0.0,
                 0.0, 0.0,
                 0.0, 0.0,
                 1.0, 1.0,
            ]);
            assert_relative_eq!(j, expected, epsilon = 1e-14);
        }
    }

    #[test]
    fn fk_of_one_frame_matches_fk_all() {
        let mut rng = Rng::new(4);
        for model in test_models(&mut rng) {
            let q = rng.vector(model.independent_joints().len(), -2.0, 2.0);
            let all = fk_all(&model, &q).unwrap();
            for (i, pose) in all.iter().enumerate() {
                assert_eq!(*pose, fk(&model, &q, FrameId(i)).unwrap());
            }
        }
    }

    #[test]
    fn jacobian_rows_match_finite_differences() {
        let mut rng = Rng::new(5);
        for model in test_models(&mut rng) {
            let n = model.independent_joints().len();
            for _ in 0..3 {
                let q = rng.vector(n, -2.0, 2.0);
                for i in 0..model.frames.len() {
                    let frame = FrameId(i);
                    let j = geometric_jacobian(&model, &q, frame).unwrap();
                    let jv = fd_position_jacobian(&model, &q, frame).unwrap();
                    let jw = fd_angular_jacobian(&model, &q, frame).unwrap();
                    assert_relative_eq!(j.rows(0, 3).into_owned(), jv, epsilon = 1e-7);
                    assert_relative_eq!(j.rows(3, 3).into_owned(), jw, epsilon = 1e-7);
                }
            }
        }
    }

    #[test]
    fn point_jacobian_matches_finite_differences() {
        let mut rng = Rng::new(6);
        let model = branching_tree(&mut rng);
        let point = Vector3::new(0.2, -0.1, 0.3);
        let n = model.independent_joints().len();
        let q = rng.vector(n, -2.0, 2.0);
        for i in 0..model.frames.len() {
            let frame = FrameId(i);
            let j = point_jacobian(&model, &q, frame, &point).unwrap();
            let fd = fd_jacobian(&q, FD_STEP, |q| {
                let p = fk(&model, q, frame)?.transform_point(&point.into());
                Ok(DVector::from_column_slice(p.coords.as_slice()))
            })
            .unwrap();
            assert_relative_eq!(j.rows(0, 3).into_owned(), fd, epsilon = 1e-7);
        }
    }
}
