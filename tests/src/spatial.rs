//! Spatial (6D) vector algebra, Featherstone style.
//!
//! All spatial quantities here are in the base frame, in Plücker
//! coordinates at the base origin, angular part first:
//! * motion (velocity, acceleration, twist): `[w; v_O]`, where `v_O` is the
//!   velocity of the body point currently at the base origin;
//! * force: `[n_O; f]`, the moment about the base origin and the force.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// `skew(a) b = a x b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

fn angular(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

fn linear(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Motion cross product `v x m = [w x m_w; w x m_v + v_O x m_w]`.
pub fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (angular(v), linear(v));
    let (mw, mv) = (angular(m), linear(m));
    join(&w.cross(&mw), &(w.cross(&mv) + vo.cross(&mw)))
}

/// Force cross product `v x* f = [w x n + v_O x f; w x f]`.
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (angular(v), linear(v));
    let (n, fl) = (angular(f), linear(f));
    join(&(w.cross(&n) + vo.cross(&fl)), &w.cross(&fl))
}

/// Spatial inertia at the base origin of a body of mass `m` whose centre of
/// mass is at `c` and whose inertia about the centre of mass is `i_c` (both
/// in base coordinates):
/// `[i_c + m skew(c) skew(c)^T, m skew(c); m skew(c)^T, m 1]`.
pub fn spatial_inertia(m: f64, c: &Vector3<f64>, i_c: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = skew(c);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(i_c + cx * cx.transpose() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * m));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx.transpose() * m));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * m));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn spatial_inertia_gives_momentum_and_energy() {
        let m = 2.5;
        let c = Vector3::new(0.3, -0.2, 0.7);
        let i_c = Matrix3::new(0.2, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25);
        let w = Vector3::new(0.4, -1.2, 0.9);
        let vo = Vector3::new(-0.5, 0.1, 0.8);
        let v = join(&w, &vo);
        let h = spatial_inertia(m, &c, &i_c) * v;
        let v_c = vo + w.cross(&c);
        assert_relative_eq!(linear(&h), v_c * m, epsilon = 1e-14);
        assert_relative_eq!(angular(&h), i_c * w + c.cross(&(v_c * m)), epsilon = 1e-14);
        let t = 0.5 * v.dot(&h);
        let t_classic = 0.5 * m * v_c.norm_squared() + 0.5 * w.dot(&(i_c * w));
        assert_relative_eq!(t, t_classic, epsilon = 1e-14);
    }

    #[test]
    fn cross_products_are_dual() {
        // (v x m) . f = -m . (v x* f)
        let v = Vector6::new(0.1, 0.2, -0.3, 0.4, -0.5, 0.6);
        let m = Vector6::new(-0.7, 0.8, 0.9, -1.0, 1.1, 1.2);
        let f = Vector6::new(1.3, -1.4, 1.5, 1.6, 1.7, -1.8);
        assert_relative_eq!(
            cross_motion(&v, &m).dot(&f),
            -m.dot(&cross_force(&v, &f)),
            epsilon = 1e-14
        );
    }
}
