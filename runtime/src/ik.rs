//! Numeric inverse kinematics of a point ([`solve_position`]) or a full
//! pose ([`solve_pose`]): damped least squares on the generated forward
//! kinematics and Jacobian of any tool frame.
//!
//! **Position.** Each iteration moves the frame origin's position `p(q)` towards the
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
//! **Pose.** [`solve_pose`] does the same on the 6-D error of a target
//! pose `(R*, p*)`: the position error `e_p = p* - p(q)` and the
//! orientation error `e_o = log(R* R(q)^T)`, the rotation vector of the
//! rotation that takes the frame's orientation to the target's, in the base
//! frame ([`crate::rotation::rotation_vector`]; for small errors its rate
//! is `-omega`, so the angular rows `J_w` of the geometric Jacobian map
//! joint steps to it). With weights `w_p` (dimensionless) and `w_o` (m/rad)
//! the weighted error `e = (w_p e_p, w_o e_o)` (m) and Jacobian
//! `J = (w_p J_v; w_o J_w)` give
//!
//! ```text
//! mu = lambda^2 + |e|^2 / 2,   dq = J^T (J J^T + mu I_6)^-1 e,   q <- clamp(q + dq, lower, upper)
//! ```
//!
//! (Siciliano et al., *Robotics*, section 3.7; Buss 2004, *Introduction to
//! inverse kinematics with Jacobian transpose, pseudoinverse and damped
//! least squares methods*), the 6 x 6 system solved by Cholesky. The
//! damping grows with the error, as in the Levenberg-Marquardt method of
//! Sugihara (2011, *Solvability-unconcerned inverse kinematics by the
//! Levenberg-Marquardt method*, IEEE T-RO 27(5)): far from the target the
//! step is short (`|dq| <= |e| / (2 sqrt(mu)) <= 1/sqrt(2)` in the weighted
//! units) and needs no scale from the caller; near it `mu -> lambda^2`, a
//! small bias, and the steps become Gauss-Newton steps, which converge
//! fast whatever the size of the robot. A zero
//! weight drops that part of the pose (a soft segment without torsion, or
//! a finger with fewer than six joints, cannot reach every orientation:
//! `w_o = 0` solves the position alone and still reports the orientation
//! residual). The iteration stops when every weighted part is within its
//! tolerance or after `max_iterations` steps; an attempt that stalls
//! against the joint limits is restarted elsewhere in them, up to
//! `restarts` times (see [`solve_pose`]).
//!
//! The solvers are generic: the model enters only through the two kernels
//! they are given (`fk_<frame>` and `jacobian_<frame>` of the generated
//! module), so one copy serves rigid, coupled and soft chains alike. The
//! generated `ik_<frame>` of `[outputs] ik_numeric` call [`solve_pose`]
//! with a model's own kernels and joint limits.

use crate::real::Real;
use crate::rotation::rotation_vector;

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

/// The start of an iteration: `q0` clamped to the limits, a NaN entry (an
/// uninitialised or failed measurement) replaced by the middle of its
/// limits, or `0` clamped to them where a limit is not finite. So the
/// iterates, and the result, are always within the limits.
fn start<T: Real, const N: usize>(q0: &[T; N], lower: &[T; N], upper: &[T; N]) -> [T; N] {
    let mut q = *q0;
    for (v, (&lo, &hi)) in q.iter_mut().zip(lower.iter().zip(upper)) {
        #[allow(clippy::eq_op)]
        let nan = *v != *v;
        if nan {
            let mid = (lo + hi) * T::from_f32(0.5);
            *v = if mid.is_finite() { mid } else { T::ZERO };
        }
        *v = v.clamp_to(lo, hi);
    }
    q
}

/// Damped-least-squares inverse kinematics of a frame origin (see the
/// module docs). `fk` and `jacobian` are the generated kernels of one
/// frame; `q0` the start (clamped to the limits; a NaN entry starts from
/// the middle of its limits). A non-positive or NaN damping is refused by
/// returning `q0` unconverged with its residual.
pub fn solve_position<T: Real, const N: usize>(
    fk: impl Fn(&[T; N]) -> [[T; 4]; 4],
    jacobian: impl Fn(&[T; N]) -> [[T; N]; 6],
    target: &[T; 3],
    q0: &[T; N],
    opts: &DlsOptions<T, N>,
) -> DlsResult<T, N> {
    let mut q = start(q0, &opts.lower, &opts.upper);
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

/// Settings of [`solve_pose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseOptions<T, const N: usize> {
    /// Stop when the position error is at most this (m).
    pub tolerance: T,
    /// Stop when the orientation error (the angle of `R* R(q)^T`) is at
    /// most this (rad).
    pub angle_tolerance: T,
    /// `w_p` (dimensionless, >= 0); 0 leaves the position free.
    pub position_weight: T,
    /// `w_o` (m/rad, >= 0): how many metres of position error one radian of
    /// orientation error is worth; 0 leaves the orientation free.
    pub orientation_weight: T,
    /// The damping bias `lambda` (m; > 0), added to the error-dependent
    /// damping (see the module docs).
    pub damping: T,
    /// The iteration cap of one attempt.
    pub max_iterations: u32,
    /// Further attempts after the one from `q0` fails to converge (runs
    /// into the cap or stalls; see [`solve_pose`]), each from another start
    /// spread over the limits; 0 for none.
    pub restarts: u32,
    /// Lower joint limits (use `-inf` for none).
    pub lower: [T; N],
    /// Upper joint limits (use `+inf` for none).
    pub upper: [T; N],
}

/// The outcome of [`solve_pose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseResult<T, const N: usize> {
    /// The last iterate (within the limits).
    pub q: [T; N],
    /// `|p* - p(q)|` at `q` (m), whatever its weight.
    pub position_residual: T,
    /// The angle of `R* R(q)^T` at `q` (rad, in `[0, pi]`), whatever its weight.
    pub orientation_residual: T,
    /// Steps taken, over all attempts.
    pub iterations: u32,
    /// Whether every part with a positive weight is within its tolerance.
    pub converged: bool,
    /// The attempt that gave `q`: 0 from `q0`, `k` from the `k`-th restart.
    pub attempt: u32,
}

/// Damped-least-squares inverse kinematics of a frame's pose (see the
/// module docs). `fk` and `jacobian` are the generated kernels of one
/// frame; `target` a homogeneous transform (4 x 4, row-major, base frame;
/// only its rotation block and translation column are read); `q0` the
/// start (clamped to the limits; a NaN entry starts from the middle of its
/// limits). A non-positive or NaN damping, a negative or NaN weight, or both
/// weights zero is refused by returning `q0` (clamped) unconverged with its
/// residuals.
///
/// **Restarts.** A start near a branch of the solution that the joint
/// limits cut off runs into a limit and stalls there. An attempt ends when
/// it converges, after `max_iterations` steps, or, when another attempt
/// follows, when it stalls: its weighted squared error has not halved over
/// the last [`STALL_STEPS`] steps. Then, up to `restarts` times, the iteration starts again from a
/// point spread over the limits (a fixed low-discrepancy sequence, so the
/// result is deterministic; an unlimited coordinate within pi of `q0`).
/// The result is the first converged attempt, else the attempt with the
/// smallest weighted error.
pub fn solve_pose<T: Real, const N: usize>(
    fk: impl Fn(&[T; N]) -> [[T; 4]; 4],
    jacobian: impl Fn(&[T; N]) -> [[T; N]; 6],
    target: &[[T; 4]; 4],
    q0: &[T; N],
    opts: &PoseOptions<T, N>,
) -> PoseResult<T, N> {
    let first = start(q0, &opts.lower, &opts.upper);
    let (wp, wo) = (opts.position_weight, opts.orientation_weight);
    let valid = opts.damping.is_positive() && wp >= T::ZERO && wo >= T::ZERO && (wp.is_positive() || wo.is_positive());
    let mut best = attempt(&fk, &jacobian, target, first, opts, valid, opts.restarts > 0);
    let mut iterations = best.0.iterations;
    if !valid {
        return best.0;
    }
    for k in 1..=opts.restarts {
        if best.0.converged {
            break;
        }
        let q = spread(k, &first, &opts.lower, &opts.upper);
        let (mut r, e2) = attempt(&fk, &jacobian, target, q, opts, valid, k < opts.restarts);
        iterations = iterations.saturating_add(r.iterations);
        r.attempt = k;
        // a NaN error never wins, and is replaced by any other
        #[allow(clippy::eq_op)]
        let best_nan = best.1 != best.1;
        if r.converged || e2 < best.1 || best_nan {
            best = (r, e2);
        }
    }
    best.0.iterations = iterations;
    best.0
}

/// An attempt stalls when its weighted squared error has not halved over
/// this many steps.
pub const STALL_STEPS: u32 = 20;

/// One damped-least-squares run from `q` (within the limits): its result
/// and its final weighted squared error. It ends at a stall only when
/// `may_stall` (another attempt follows); else it runs to the cap.
fn attempt<T: Real, const N: usize>(
    fk: &impl Fn(&[T; N]) -> [[T; 4]; 4],
    jacobian: &impl Fn(&[T; N]) -> [[T; N]; 6],
    target: &[[T; 4]; 4],
    mut q: [T; N],
    opts: &PoseOptions<T, N>,
    valid: bool,
    may_stall: bool,
) -> (PoseResult<T, N>, T) {
    let (wp, wo) = (opts.position_weight, opts.orientation_weight);
    let lam2 = opts.damping * opts.damping;
    let mut iterations = 0;
    // the weighted squared error STALL_STEPS steps ago
    let mut checkpoint: Option<T> = None;
    loop {
        let (ep, eo) = pose_error(&fk(&q), target);
        let (position_residual, orientation_residual) = (norm(&ep), norm(&eo));
        let converged = valid
            && (!wp.is_positive() || position_residual <= opts.tolerance)
            && (!wo.is_positive() || orientation_residual <= opts.angle_tolerance);
        let [e0, e1, e2] = ep.map(|x| x * wp);
        let [e3, e4, e5] = eo.map(|x| x * wo);
        let err2 = e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4 + e5 * e5;
        let stalled = may_stall
            && iterations > 0
            && iterations % STALL_STEPS == 0
            && matches!(checkpoint, Some(c) if err2 > c * T::from_f32(0.5));
        if iterations % STALL_STEPS == 0 {
            checkpoint = Some(err2);
        }
        if converged || iterations >= opts.max_iterations || !valid || stalled {
            let r = PoseResult {
                q,
                position_residual,
                orientation_residual,
                iterations,
                converged,
                attempt: 0,
            };
            return (r, err2);
        }
        // weighted rows
        let rows = jacobian(&q);
        let mut k = 0;
        let rows = rows.map(|r| {
            let w = if k < 3 { wp } else { wo };
            k += 1;
            r.map(|x| x * w)
        });
        let mu = lam2 + err2 * T::from_f32(0.5);
        // A = J J^T + mu I
        let mut a = [[T::ZERO; 6]; 6];
        for (i, (ar, ri)) in a.iter_mut().zip(&rows).enumerate() {
            for (j, (aij, rj)) in ar.iter_mut().zip(&rows).enumerate() {
                *aij = dot(ri, rj) + if i == j { mu } else { T::ZERO };
            }
        }
        let y = cholesky_solve(&a, &[e0, e1, e2, e3, e4, e5]);
        // dq = J^T y, then the limits
        for (k, v) in q.iter_mut().enumerate() {
            let dq = rows
                .iter()
                .zip(&y)
                .fold(T::ZERO, |s, (r, &yi)| s + r.get(k).copied().unwrap_or(T::ZERO) * yi);
            let lo = opts.lower.get(k).copied().unwrap_or(T::ZERO);
            let hi = opts.upper.get(k).copied().unwrap_or(T::ZERO);
            *v = (*v + dq).clamp_to(lo, hi);
        }
        iterations += 1;
    }
}

/// The start of restart `k` (from 1): coordinate `i` at the fraction
/// `frac(k a_i)` of its range, an additive recurrence (Kronecker) sequence
/// whose steps `a_i` are the fractional parts of the square roots of the
/// first eight primes in 32-bit fixed point (offset by the golden ratio's
/// beyond eight coordinates), so successive restarts fill the box evenly;
/// an unlimited side: within pi of `q0`. Integer arithmetic and `f32`
/// constants only (no `f64` in `f32` code).
fn spread<T: Real, const N: usize>(k: u32, q0: &[T; N], lower: &[T; N], upper: &[T; N]) -> [T; N] {
    // the fractional parts of sqrt of the first primes, in units of 2^-32
    const STEPS: [u32; 8] = [
        0x6a09_e667,
        0xbb67_ae85,
        0x3c6e_f372,
        0xa54f_f53a,
        0x510e_527f,
        0x9b05_688c,
        0x1f83_d9ab,
        0x5be0_cd19,
    ];
    let pi = T::from_f32(core::f32::consts::PI);
    let mut q = *q0;
    for (i, v) in q.iter_mut().enumerate() {
        let base = STEPS.get(i % STEPS.len()).copied().unwrap_or(0x9e37_79b9);
        let step = base.wrapping_add(((i / STEPS.len()) as u32).wrapping_mul(0x9e37_79b9));
        let frac = k.wrapping_mul(step);
        // 24 bits: exact in f32
        let u = T::from_f32((frac >> 8) as f32 / 16_777_216.0);
        let (lo, hi) = (
            lower.get(i).copied().unwrap_or(T::ZERO),
            upper.get(i).copied().unwrap_or(T::ZERO),
        );
        let (lo, hi) = (
            if lo.is_finite() { lo } else { *v - pi },
            if hi.is_finite() { hi } else { *v + pi },
        );
        *v = (lo + (hi - lo) * u).clamp_to(lower.get(i).copied().unwrap_or(lo), upper.get(i).copied().unwrap_or(hi));
    }
    q
}

/// `(p* - p, log(R* R^T))` of a frame `t` and a target.
fn pose_error<T: Real>(t: &[[T; 4]; 4], target: &[[T; 4]; 4]) -> ([T; 3], [T; 3]) {
    let p = |m: &[[T; 4]; 4]| [m[0][3], m[1][3], m[2][3]];
    let (pt, pq) = (p(target), p(t));
    let ep = [pt[0] - pq[0], pt[1] - pq[1], pt[2] - pq[2]];
    // E = R* R^T: E_ij = sum_k R*_ik R_jk
    let mut e = [[T::ZERO; 3]; 3];
    for (er, tr) in e.iter_mut().zip(target) {
        for (eij, qr) in er.iter_mut().zip(t) {
            *eij = tr[0] * qr[0] + tr[1] * qr[1] + tr[2] * qr[2];
        }
    }
    (ep, rotation_vector(&e))
}

/// Solve `A y = b` for a symmetric positive definite `A` (M x M) by
/// `A = L L^T`. No indexing: entries are read through `get` (every index is
/// in range; an out-of-range read would give zero, not a panic).
fn cholesky_solve<T: Real, const M: usize>(a: &[[T; M]; M], b: &[T; M]) -> [T; M] {
    let at = |m: &[[T; M]; M], i: usize, j: usize| m.get(i).and_then(|r| r.get(j)).copied().unwrap_or(T::ZERO);
    let mut l = [[T::ZERO; M]; M];
    for i in 0..M {
        for j in 0..=i {
            let mut s = at(a, i, j);
            for k in 0..j {
                s -= at(&l, i, k) * at(&l, j, k);
            }
            let v = if i == j { s.sqrt() } else { s / at(&l, j, j) };
            if let Some(x) = l.get_mut(i).and_then(|r| r.get_mut(j)) {
                *x = v;
            }
        }
    }
    // L z = b, then L^T y = z
    let mut z = [T::ZERO; M];
    for i in 0..M {
        let mut s = b.get(i).copied().unwrap_or(T::ZERO);
        for k in 0..i {
            s -= at(&l, i, k) * z.get(k).copied().unwrap_or(T::ZERO);
        }
        if let Some(x) = z.get_mut(i) {
            *x = s / at(&l, i, i);
        }
    }
    let mut y = [T::ZERO; M];
    for i in (0..M).rev() {
        let mut s = z.get(i).copied().unwrap_or(T::ZERO);
        for k in i + 1..M {
            s -= at(&l, k, i) * y.get(k).copied().unwrap_or(T::ZERO);
        }
        if let Some(x) = y.get_mut(i) {
            *x = s / at(&l, i, i);
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::{solve_pose, spread, PoseOptions};

    /// Restart starts lie within the limits for any number of coordinates
    /// (the steps beyond eight wrap, never overflow), and unlimited sides
    /// stay within pi of the start.
    #[test]
    fn restart_starts_are_within_the_limits() {
        let lower = [-1.0f64; 40];
        let mut upper = [2.0f64; 40];
        upper[39] = f64::INFINITY;
        let q0 = [0.5f64; 40];
        for k in 1..50 {
            let q = spread(k, &q0, &lower, &upper);
            for (i, v) in q.iter().enumerate() {
                assert!(*v >= lower[i] && *v <= upper[i], "restart {k}, coordinate {i}: {v}");
            }
            assert!(q[39] <= 0.5 + core::f64::consts::PI);
        }
        // distinct starts for distinct restarts
        assert_ne!(spread(1, &q0, &lower, &upper), spread(2, &q0, &lower, &upper));
    }

    /// A frame nothing moves (constant FK, zero Jacobian) with 20
    /// coordinates: every restart runs, the result stays finite.
    #[test]
    fn restarts_of_a_long_chain_stay_finite() {
        let fk = |_: &[f64; 20]| {
            [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ]
        };
        let jacobian = |_: &[f64; 20]| [[0.0; 20]; 6];
        let mut target = fk(&[0.0; 20]);
        target[0][3] = 1.0;
        let opts = PoseOptions {
            tolerance: 1e-9,
            angle_tolerance: 1e-9,
            position_weight: 1.0,
            orientation_weight: 0.1,
            damping: 1e-4,
            max_iterations: 50,
            restarts: 3,
            lower: [-1.0; 20],
            upper: [1.0; 20],
        };
        let r = solve_pose(fk, jacobian, &target, &[0.0; 20], &opts);
        assert!(
            !r.converged && r.iterations >= 50 + 3 * 20 && r.q.iter().all(|v| v.is_finite()),
            "{r:?}"
        );
    }
}
