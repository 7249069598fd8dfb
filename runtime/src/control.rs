//! Model-based torque laws on the outputs of the generated kernels.
//!
//! The generated modules give, per model, `gravity(q)` (`G`, the generalised
//! forces of gravity), `mass_matrix(q)` (`M`, row-major `N x N`) and
//! `coriolis_vector(q, qd)` (`C(q, qd) qd`). The equations of motion are
//! `M qdd + C qd + G = tau`. With these:
//!
//! - [`pd_gravity`]: `tau = G + Kp (q_ref - q) + Kd (qd_ref - qd)`. At rest
//!   it holds any configuration; with `qd_ref = 0` it converges to a
//!   constant `q_ref` for positive gains (a Lyapunov argument on
//!   `1/2 qd^T M qd + 1/2 e^T Kp e`; Spong, Hutchinson & Vidyasagar, *Robot
//!   Modeling and Control*, section 8.4).
//! - [`computed_torque`]: `tau = M (qdd_ref + Kp e + Kd e') + C qd + G` with
//!   `e = q_ref - q`. With an exact model the error obeys
//!   `e'' + Kd e' + Kp e = 0` per coordinate (ibid., section 8.5).
//! - [`saturate`]: symmetric torque limits.
//!
//! Every function takes the kernels' arrays by reference and returns a new
//! array; nothing allocates or indexes.

use crate::real::Real;

/// `tau = g + kp (q_ref - q) + kd (qd_ref - qd)`, coordinate by coordinate.
pub fn pd_gravity<T: Real, const N: usize>(
    g: &[T; N],
    q: &[T; N],
    qd: &[T; N],
    q_ref: &[T; N],
    qd_ref: &[T; N],
    kp: &[T; N],
    kd: &[T; N],
) -> [T; N] {
    let mut tau = *g;
    for (((((t, &q), &qd), &r), &rd), (&kp, &kd)) in tau
        .iter_mut()
        .zip(q)
        .zip(qd)
        .zip(q_ref)
        .zip(qd_ref)
        .zip(kp.iter().zip(kd))
    {
        *t += kp * (r - q) + kd * (rd - qd);
    }
    tau
}

/// `tau = m (qdd_ref + kp (q_ref - q) + kd (qd_ref - qd)) + c + g`, with
/// `m` the mass matrix (row-major), `c` the Coriolis vector `C(q, qd) qd`
/// and `g` the gravity vector, all evaluated at the measured `(q, qd)`.
#[allow(clippy::too_many_arguments)]
pub fn computed_torque<T: Real, const N: usize>(
    m: &[[T; N]; N],
    c: &[T; N],
    g: &[T; N],
    q: &[T; N],
    qd: &[T; N],
    reference: (&[T; N], &[T; N], &[T; N]),
    kp: &[T; N],
    kd: &[T; N],
) -> [T; N] {
    let (q_ref, qd_ref, qdd_ref) = reference;
    // the commanded acceleration
    let mut a = *qdd_ref;
    for (((((a, &q), &qd), &r), &rd), (&kp, &kd)) in a
        .iter_mut()
        .zip(q)
        .zip(qd)
        .zip(q_ref)
        .zip(qd_ref)
        .zip(kp.iter().zip(kd))
    {
        *a += kp * (r - q) + kd * (rd - qd);
    }
    let mut tau = [T::ZERO; N];
    for (((t, row), &c), &g) in tau.iter_mut().zip(m).zip(c).zip(g) {
        *t = row.iter().zip(&a).fold(c + g, |s, (&mij, &aj)| s + mij * aj);
    }
    tau
}

/// Each entry of `tau` limited to `[-limit_i, limit_i]`.
pub fn saturate<T: Real, const N: usize>(tau: &[T; N], limit: &[T; N]) -> [T; N] {
    let mut out = *tau;
    for (o, &l) in out.iter_mut().zip(limit) {
        *o = o.clamp_to(-l, l);
    }
    out
}
