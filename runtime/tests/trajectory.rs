//! Cubic and quintic joint polynomials against their defining conditions.
//!
//! References: the coefficients re-derived here from the boundary
//! conditions (a 4 x 4 / 6 x 6 linear solve by Gaussian elimination, which
//! shares nothing with the closed forms in the crate), and velocity and
//! acceleration against central differences of the sampled position.

// Test code indexes matrices and joints by number.
#![allow(clippy::needless_range_loop)]

use modelc_runtime::{Cubic, Multi, Profile, Quintic};

/// Solve `a x = b` by Gaussian elimination with partial pivoting.
fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> [f64; N] {
    for k in 0..N {
        let p = (k..N).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs())).unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..N {
            let f = a[i][k] / a[k][k];
            for j in k..N {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = [0.0; N];
    for k in (0..N).rev() {
        let s: f64 = (k + 1..N).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

/// Rows `d^r/dt^r t^k` at time `t`, for `r` = 0, 1, 2.
fn row<const N: usize>(t: f64, r: usize) -> [f64; N] {
    let mut out = [0.0; N];
    for (k, o) in out.iter_mut().enumerate() {
        if k >= r {
            let falling: f64 = (0..r).map(|i| (k - i) as f64).product();
            *o = falling * t.powi((k - r) as i32);
        }
    }
    out
}

/// The thesis's worked example (joint from 10 deg to 40 deg in 4 s): the
/// boundary conditions q(0) = 10, q'(0) = 0, q(4) = 40, q'(4) = 0 solved
/// here give c2 = 3 * 30 / 16 = 5.625 and c3 = -2 * 30 / 64 = -0.9375 (both
/// exact in binary, so the comparison is to rounding of the solve).
#[test]
fn thesis_example_cubic_coefficients() {
    let c = Cubic::new(10.0_f64, 40.0, 4.0).unwrap().coefficients();
    let a = [row::<4>(0.0, 0), row(0.0, 1), row(4.0, 0), row(4.0, 1)];
    let x = solve(a, [10.0, 0.0, 40.0, 0.0]);
    for k in 0..4 {
        assert!((c[k] - x[k]).abs() < 1e-12, "c{k}: {} vs solved {}", c[k], x[k]);
    }
    // and the solved values are the ones quoted for the example
    assert!((x[2] - 5.625).abs() < 1e-12 && (x[3] + 0.9375).abs() < 1e-12, "{x:?}");
}

/// Quintic coefficients from the six boundary conditions, on several moves.
#[test]
fn quintic_coefficients_solve_boundary_conditions() {
    for &(q0, qf, tf) in &[(10.0, 40.0, 4.0), (-1.3, 2.1, 0.7), (3.0, -5.0, 12.5), (0.0, 0.0, 1.0)] {
        let c = Quintic::new(q0, qf, tf).unwrap().coefficients();
        let a = [
            row::<6>(0.0, 0),
            row(0.0, 1),
            row(0.0, 2),
            row(tf, 0),
            row(tf, 1),
            row(tf, 2),
        ];
        let x = solve(a, [q0, 0.0, 0.0, qf, 0.0, 0.0]);
        let scale = 1.0 + (qf - q0).abs();
        for k in 0..6 {
            // the solve's rounding grows with tf^5 (conditioning of the
            // monomial basis); relative to the coefficient's own size
            let tol = 1e-9 * scale * (1.0 + x[k].abs());
            assert!((c[k] - x[k]).abs() < tol, "{q0} {qf} {tf} c{k}: {} vs {}", c[k], x[k]);
        }
    }
}

/// Position, velocity and acceleration against each other and the ends.
fn check_profile<P: Profile<f64>>(p: &P, q0: f64, qf: f64, zero_end_acc: bool) {
    let tf = p.duration();
    let s0 = p.sample(0.0);
    let s1 = p.sample(tf);
    assert_eq!((s0.pos, s0.vel, s0.acc), (q0, 0.0, 0.0));
    assert_eq!((s1.pos, s1.vel, s1.acc), (qf, 0.0, 0.0));
    // just inside the ends: velocity -> 0 (and acceleration for the quintic)
    let eps = 1e-7 * tf;
    let d = (qf - q0).abs().max(1.0);
    for s in [p.sample(eps), p.sample(tf - eps)] {
        assert!(s.vel.abs() < 1e-5 * d / tf, "end velocity {}", s.vel);
        if zero_end_acc {
            assert!(s.acc.abs() < 1e-5 * d / (tf * tf), "end acceleration {}", s.acc);
        }
    }
    // central differences in the interior: O(h^2) truncation, h = 1e-4 tf;
    // the third derivative is at most 12 d / tf^3 (cubic) or 60 d / tf^3
    // (quintic), so the truncation error is <= 60 d h^2 / (6 tf^3) and the
    // rounding error ~ 1e-16 * |q| / h.
    let h = 1e-4 * tf;
    for i in 1..100 {
        let t = tf * f64::from(i) / 100.0;
        let (m, c, pl) = (p.sample(t - h), p.sample(t), p.sample(t + h));
        let fd_v = (pl.pos - m.pos) / (2.0 * h);
        let fd_a = (pl.vel - m.vel) / (2.0 * h);
        let bound_v = 10.0 * d * h * h / tf.powi(3) + 1e-15 * (q0.abs() + qf.abs() + 1.0) / h;
        let bound_a = 1e3 * d * h * h / tf.powi(4) + 1e-15 * 100.0 * d / (tf * h);
        assert!((c.vel - fd_v).abs() < bound_v, "t {t}: vel {} fd {fd_v}", c.vel);
        assert!((c.acc - fd_a).abs() < bound_a, "t {t}: acc {} fd {fd_a}", c.acc);
    }
    // held outside [0, tf]
    assert_eq!(p.sample(-1.0).pos, q0);
    assert_eq!(p.sample(tf + 1.0).pos, qf);
    assert_eq!(p.sample(tf + 1.0).vel, 0.0);
}

#[test]
fn cubic_boundary_conditions_and_derivatives() {
    for &(q0, qf, tf) in &[(10.0, 40.0, 4.0), (-1.3, 2.1, 0.7), (3.0, -5.0, 12.5)] {
        check_profile(&Cubic::new(q0, qf, tf).unwrap(), q0, qf, false);
    }
}

#[test]
fn quintic_boundary_conditions_and_derivatives() {
    for &(q0, qf, tf) in &[(10.0, 40.0, 4.0), (-1.3, 2.1, 0.7), (3.0, -5.0, 12.5)] {
        check_profile(&Quintic::new(q0, qf, tf).unwrap(), q0, qf, true);
    }
}

#[test]
fn invalid_durations_are_refused() {
    for tf in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(Cubic::new(0.0, 1.0, tf).is_none(), "{tf}");
        assert!(Quintic::new(0.0, 1.0, tf).is_none(), "{tf}");
    }
    assert!(Cubic::new(f64::NAN, 1.0, 1.0).is_none());
    assert!(Multi::<Cubic<f64>, 2>::cubic(&[0.0, 1.0], &[1.0, f64::NAN], 1.0).is_none());
}

/// The multi-joint forms sample each joint as its single-joint profile,
/// in f32 as well.
#[test]
fn multi_joint_matches_single() {
    let q0 = [0.1_f32, -0.5, 1.0];
    let qf = [1.2_f32, 0.5, 1.0];
    let mc = Multi::cubic(&q0, &qf, 2.0).unwrap();
    let mq = Multi::quintic(&q0, &qf, 2.0).unwrap();
    assert_eq!(mc.duration::<f32>(), 2.0);
    for i in 0..=40 {
        let t = 0.05 * i as f32;
        let (q, qd, qdd) = mc.sample_arrays(t);
        let sq = mq.sample(t);
        for j in 0..3 {
            let c = Cubic::new(q0[j], qf[j], 2.0).unwrap().sample(t);
            assert_eq!((q[j], qd[j], qdd[j]), (c.pos, c.vel, c.acc));
            assert_eq!(sq[j], Quintic::new(q0[j], qf[j], 2.0).unwrap().sample(t));
        }
    }
}
