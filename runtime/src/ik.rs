//! Numeric inverse kinematics of a point: damped least squares on the
//! generated forward kinematics and Jacobian of any tool frame.
//!
//! Each iteration moves the frame origin's position `p(q)` towards the
//! target `p*` by the damped-least-squares step (Wampler 1986; Nakamura &
//! Hanafusa 1986)
//!
//! ```text
//! e = p* - p(q),   dq = J_v^T (J_v J_v^T + lambda^2 I)^-1 e,   q <- clamp(q + dq, lower, upper)
//! ```
//!
//! with `J_v` the first three rows of the generated geometric Jacobian
//! (`3 x N`). It minimises `|J_v dq - e|^2 + lambda^2 |dq|^2`, so the step
//! stays bounded (`|dq| <= |e| / (2 lambda)`) where `J_v` loses rank. The
//! 3 x 3 system is symmetric positive definite for `lambda > 0` and is
//! solved by Cholesky factorisation. The iteration stops when `|e| <=
//! tolerance` or after `max_iterations` steps; nothing allocates.
//!
//! The solver is generic, not generated per model: the model enters only
//! through the two kernels it is given (`fk_<frame>` and
//! `jacobian_<frame>` of the generated module), so one copy serves rigid,
//! coupled and soft chains alike.

use crate::real::Real;

/// Settings of [`solve_position`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsOptions<T, const N: usize> {
    /// Stop when the position error is at most this (m).
    pub tolerance: T,
    /// The damping `lambda` (m; > 0).
    pub damping: T,
    /// The iteration cap.
    pub max_iterations: u32,
    /// Lower joint limits (use `-inf` for none).
    pub lower: [T; N],
    /// Upper joint limits (use `+inf` for none).
    pub upper: [T; N],
}

/// The outcome of [`solve_position`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsResult<T, const N: usize> {
    /// The last iterate (within the limits).
    pub q: [T; N],
    /// `|p* - p(q)|` at `q` (m).
    pub residual: T,
    /// Steps taken.
    pub iterations: u32,
    /// Whether `residual <= tolerance`.
    pub converged: bool,
}

/// Damped-least-squares inverse kinematics of a frame origin (see the
/// module docs). `fk` and `jacobian` are the generated kernels of one
/// frame; `q0` the start. A non-positive or NaN damping is refused by
/// returning `q0` unconverged with its residual.
pub fn solve_position<T: Real, const N: usize>(
    fk: impl Fn(&[T; N]) -> [[T; 4]; 4],
    jacobian: impl Fn(&[T; N]) -> [[T; N]; 6],
    target: &[T; 3],
    q0: &[T; N],
    opts: &DlsOptions<T, N>,
) -> DlsResult<T, N> {
    let mut q = *q0;
    for (v, (&lo, &hi)) in q.iter_mut().zip(opts.lower.iter().zip(&opts.upper)) {
        *v = v.clamp_to(lo, hi);
    }
    let lam2 = opts.damping * opts.damping;
    let mut iterations = 0;
    loop {
        let e = error(&fk(&q), target);
        let residual = norm(&e);
        let converged = residual <= opts.tolerance;
        if converged || iterations >= opts.max_iterations || !opts.damping.is_positive() {
            return DlsResult {
                q,
                residual,
                iterations,
                converged,
            };
        }
        let j = jacobian(&q);
        let [jx, jy, jz, ..] = j;
        let rows = [jx, jy, jz];
        // A = J_v J_v^T + lambda^2 I
        let mut a = [[T::ZERO; 3]; 3];
        for (ar, ri) in a.iter_mut().zip(&rows) {
            for (aij, rj) in ar.iter_mut().zip(&rows) {
                *aij = dot(ri, rj);
            }
        }
        let [[a00, a01, a02], [_, a11, a12], [_, _, a22]] = a;
        let y = cholesky_solve3([a00 + lam2, a01, a02, a11 + lam2, a12, a22 + lam2], e);
        // dq = J_v^T y, then the limits
        for (k, v) in q.iter_mut().enumerate() {
            let col = |r: &[T; N]| r.get(k).copied().unwrap_or(T::ZERO);
            let dq = col(&jx) * y[0] + col(&jy) * y[1] + col(&jz) * y[2];
            let lo = opts.lower.get(k).copied().unwrap_or(T::ZERO);
            let hi = opts.upper.get(k).copied().unwrap_or(T::ZERO);
            *v = (*v + dq).clamp_to(lo, hi);
        }
        iterations += 1;
    }
}

fn error<T: Real>(t: &[[T; 4]; 4], target: &[T; 3]) -> [T; 3] {
    let [r0, r1, r2, _] = t;
    let [x, y, z] = *target;
    [x - r0[3], y - r1[3], z - r2[3]]
}

fn norm<T: Real>(e: &[T; 3]) -> T {
    (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
}

fn dot<T: Real, const N: usize>(a: &[T; N], b: &[T; N]) -> T {
    a.iter().zip(b).fold(T::ZERO, |s, (&x, &y)| s + x * y)
}

/// Solve `A y = b` for the symmetric positive definite
/// `A = [[a00, a01, a02], [a01, a11, a12], [a02, a12, a22]]` (upper
/// triangle given row by row) by `A = L L^T`.
fn cholesky_solve3<T: Real>(a: [T; 6], b: [T; 3]) -> [T; 3] {
    let [a00, a01, a02, a11, a12, a22] = a;
    let l00 = a00.sqrt();
    let l10 = a01 / l00;
    let l20 = a02 / l00;
    let l11 = (a11 - l10 * l10).sqrt();
    let l21 = (a12 - l20 * l10) / l11;
    let l22 = (a22 - l20 * l20 - l21 * l21).sqrt();
    // L z = b
    let z0 = b[0] / l00;
    let z1 = (b[1] - l10 * z0) / l11;
    let z2 = (b[2] - l20 * z0 - l21 * z1) / l22;
    // L^T y = z
    let y2 = z2 / l22;
    let y1 = (z1 - l21 * y2) / l11;
    let y0 = (z0 - l10 * y1 - l20 * y2) / l00;
    [y0, y1, y2]
}
