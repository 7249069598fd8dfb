//! Gravity compensation and computed torque on the committed generated
//! kernels of the planar two-link arm.
//!
//! Reference for computed torque: with an exact model the closed loop's
//! error obeys `e'' + kd e' + kp e = 0`; for `kp = wn^2`, `kd = 2 wn`
//! (critical damping) its solution is `e(t) = (e0 + (e0' + wn e0) t)
//! exp(-wn t)`, derived by hand, compared with an RK4 integration of the
//! generated forward dynamics under the control law.

// Test code indexes matrices and joints by number.
#![allow(clippy::needless_range_loop)]

use generated::planar_2link::f64 as k;
use modelc_runtime::control::{computed_torque, pd_gravity, saturate};
use modelc_runtime::{Multi, Profile, Quintic};

/// `[q, qd]` derivative of the closed loop at time `t`.
fn closed_loop(t: f64, x: &[f64; 4], refs: &Multi<Quintic<f64>, 2>, wn: f64) -> [f64; 4] {
    let q = [x[0], x[1]];
    let qd = [x[2], x[3]];
    let (r, rd, rdd) = refs.sample_arrays(t);
    let tau = computed_torque(
        &k::mass_matrix(&q),
        &k::coriolis_vector(&q, &qd),
        &k::gravity(&q),
        &q,
        &qd,
        (&r, &rd, &rdd),
        &[wn * wn; 2],
        &[2.0 * wn; 2],
    );
    let qdd = k::forward_dynamics(&q, &qd, &tau);
    [qd[0], qd[1], qdd[0], qdd[1]]
}

#[test]
fn computed_torque_error_follows_the_designed_dynamics() {
    let wn = 8.0;
    let refs = Multi::quintic(&[0.2, -0.4], &[1.1, 0.7], 1.5).unwrap();
    // start off the reference: e0 = q_ref(0) - q(0), e0' = 0
    let e0 = [0.05, -0.03];
    let mut x = [0.2 - e0[0], -0.4 - e0[1], 0.0, 0.0];
    let dt = 1e-3;
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let add = |a: &[f64; 4], b: &[f64; 4], h: f64| core::array::from_fn::<f64, 4, _>(|i| a[i] + h * b[i]);
        let k1 = closed_loop(t, &x, &refs, wn);
        let k2 = closed_loop(t + dt / 2.0, &add(&x, &k1, dt / 2.0), &refs, wn);
        let k3 = closed_loop(t + dt / 2.0, &add(&x, &k2, dt / 2.0), &refs, wn);
        let k4 = closed_loop(t + dt, &add(&x, &k3, dt), &refs, wn);
        x = core::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t += dt;
        for j in 0..2 {
            let e = refs.profiles[j].sample(t).pos - x[j];
            let exact = (e0[j] + wn * e0[j] * t) * (-wn * t).exp();
            worst = worst.max((e - exact).abs());
        }
    }
    // RK4 at dt = 1e-3 s against time scales >= 1/wn = 0.125 s; the
    // quintic's acceleration has kinks only at its ends (continuous
    // acceleration), so the global error is far below 1e-8 rad.
    assert!(worst < 1e-8, "worst deviation from the designed error dynamics {worst}");
}

/// Gravity compensation with zero error holds the arm at rest anywhere;
/// with an error the PD part pushes towards the reference.
#[test]
fn gravity_compensation_holds_the_arm() {
    for i in 0..20 {
        let q = [-3.0 + 0.3 * f64::from(i), 1.7 - 0.2 * f64::from(i)];
        let tau = pd_gravity(&k::gravity(&q), &q, &[0.0; 2], &q, &[0.0; 2], &[50.0; 2], &[5.0; 2]);
        let qdd = k::forward_dynamics(&q, &[0.0; 2], &tau);
        assert!(qdd[0].abs() < 1e-9 && qdd[1].abs() < 1e-9, "{q:?}: {qdd:?}");
    }
    let tau = pd_gravity(
        &[1.0, 2.0],
        &[0.0; 2],
        &[0.5, 0.0],
        &[0.1, -0.2],
        &[0.0; 2],
        &[10.0; 2],
        &[2.0; 2],
    );
    assert_eq!(tau, [1.0 + 1.0 - 1.0, 2.0 - 2.0]);
    assert_eq!(saturate(&[3.0, -3.0], &[1.0, 5.0]), [1.0, -3.0]);
}
