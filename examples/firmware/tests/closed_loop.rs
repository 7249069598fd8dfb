//! The firmware's control loop on a simulated PUMA 560.
//!
//! Plant: the committed `generated` crate's f64 `forward_dynamics` (rigid
//! body dynamics with the reflected rotor inertias and the viscous joint
//! friction of the model file), integrated with classical RK4 at 10 kHz.
//! Controller: `firmware::Controller::step` in f32 at 1 kHz, reading the
//! plant state rounded to f32, its torques held for the whole period (zero-
//! order hold), as on a real drive.
//!
//! Expected behaviour, derived rather than observed: with exact gravity
//! compensation the closed loop is `D qdd + C qd + (Kd + B) qd + Kp e = 0`,
//! which converges to the setpoint (Lyapunov argument in the crate docs).
//! How fast follows from its linearisation at the setpoint,
//! `x' = A x` with `x = (e, qd)`; `A` is computed here by central finite
//! differences of the plant under an f64 copy of the control law (no
//! firmware code), and its eigenvalues by nalgebra. If `sigma` is the
//! smallest decay rate `-Re(lambda)`, the slowest mode decays like
//! `e^(-sigma t)`, or `(1 + sigma t) e^(-sigma t)` if it is a double
//! (critically damped) pole, which is below 2 % once `sigma t >= 5.83`. The
//! test asserts the simulated step settles (every joint within 2 % of its
//! step, for good) before `1.5 * 5.83 / sigma`: the 50 % margin covers the
//! mixing of the 12 modes in joint coordinates, the nonlinearity of a
//! 0.3 rad step (the linearisation holds at the setpoint only), the f32
//! controller and the 1 kHz hold. It also asserts settling is not faster than
//! `0.5 * 5.83 / sigma`, which would mean the linear prediction is wrong.

// joint-indexed loops over several arrays at once read better than zips here
#![allow(clippy::needless_range_loop)]

use firmware::{Controller, Gains, Step, N};
use generated::puma560::f64 as plant;
use nalgebra::DMatrix;

/// Control period, s (1 kHz).
const DT: f64 = 1e-3;
/// RK4 sub-steps per control period (10 kHz plant).
const SUB: usize = 10;
/// Closed-loop bandwidth and damping of each joint taken alone.
const WN: f32 = 10.0;
const ZETA: f32 = 1.0;

/// Start (at rest, held there by the controller) and step target, rad.
/// Inside the joint limits of models/puma560.toml, away from the wrist
/// singularity q5 = 0.
const Q0: [f64; N] = [0.0, 0.5, -0.8, 0.0, 0.6, 0.0];
const STEP: [f64; N] = [0.3, -0.3, 0.3, 0.3, -0.3, 0.3];
/// Generous torque limits (N m): the test stays inside them (asserted), so the
/// linear analysis applies; saturation is tested separately below.
const TAU_MAX: [f32; N] = [400.0, 600.0, 400.0, 100.0, 100.0, 100.0];

fn f32s(v: &[f64; N]) -> [f32; N] {
    v.map(|x| x as f32)
}

fn setpoint() -> [f64; N] {
    core::array::from_fn(|i| Q0[i] + STEP[i])
}

fn controller() -> Controller {
    let r = f32s(&setpoint());
    Controller::new(Gains::from_mass_matrix(&r, WN, ZETA), r, TAU_MAX)
}

type State = ([f64; N], [f64; N]);

fn deriv(s: &State, tau: &[f64; N]) -> State {
    (s.1, plant::forward_dynamics(&s.0, &s.1, tau))
}

fn axpy(s: &State, h: f64, d: &State) -> State {
    (
        core::array::from_fn(|i| s.0[i] + h * d.0[i]),
        core::array::from_fn(|i| s.1[i] + h * d.1[i]),
    )
}

/// One classical RK4 step of the plant with constant torque.
fn rk4(s: &State, tau: &[f64; N], h: f64) -> State {
    let k1 = deriv(s, tau);
    let k2 = deriv(&axpy(s, h / 2.0, &k1), tau);
    let k3 = deriv(&axpy(s, h / 2.0, &k2), tau);
    let k4 = deriv(&axpy(s, h, &k3), tau);
    let mut out = *s;
    for i in 0..N {
        out.0[i] += h / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
        out.1[i] += h / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
    }
    out
}

struct Run {
    /// Joint angles at every control tick.
    q: Vec<[f64; N]>,
    peak_tau: [f32; N],
    statuses: Vec<Step>,
}

fn simulate(ctrl: &Controller, start: [f64; N], seconds: f64) -> Run {
    let mut s: State = (start, [0.0; N]);
    let ticks = (seconds / DT).round() as usize;
    let mut run = Run {
        q: Vec::with_capacity(ticks + 1),
        peak_tau: [0.0; N],
        statuses: Vec::new(),
    };
    run.q.push(s.0);
    let mut tau = [0.0f32; N];
    for _ in 0..ticks {
        let st = ctrl.step(&f32s(&s.0), &f32s(&s.1), &mut tau);
        run.statuses.push(st);
        for i in 0..N {
            run.peak_tau[i] = run.peak_tau[i].max(tau[i].abs());
        }
        let t64 = tau.map(f64::from);
        for _ in 0..SUB {
            s = rk4(&s, &t64, DT / SUB as f64);
        }
        run.q.push(s.0);
    }
    run
}

/// The slowest decay rate of the closed loop linearised at the setpoint,
/// with the firmware's gains but an f64 control law written here.
fn slowest_decay_rate(gains: &Gains) -> f64 {
    let r = setpoint();
    let kp = gains.kp.map(f64::from);
    let kd = gains.kd.map(f64::from);
    let f = |x: &[f64; 2 * N]| -> [f64; 2 * N] {
        let q: [f64; N] = core::array::from_fn(|i| r[i] + x[i]);
        let qd: [f64; N] = core::array::from_fn(|i| x[N + i]);
        let g = plant::gravity(&q);
        let tau: [f64; N] = core::array::from_fn(|i| g[i] - kp[i] * x[i] - kd[i] * qd[i]);
        let qdd = plant::forward_dynamics(&q, &qd, &tau);
        core::array::from_fn(|i| if i < N { qd[i] } else { qdd[i - N] })
    };
    let h = 1e-6;
    let mut a = DMatrix::<f64>::zeros(2 * N, 2 * N);
    for j in 0..2 * N {
        let mut xp = [0.0; 2 * N];
        let mut xm = [0.0; 2 * N];
        xp[j] = h;
        xm[j] = -h;
        let (fp, fm) = (f(&xp), f(&xm));
        for i in 0..2 * N {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let eig = a.complex_eigenvalues();
    println!(
        "closed-loop eigenvalues: {:?}",
        eig.iter().map(|l| (l.re, l.im)).collect::<Vec<_>>()
    );
    for l in eig.iter() {
        assert!(l.re < 0.0, "linearised closed loop unstable: {eig}");
        let zeta = -l.re / l.norm();
        assert!(zeta >= 0.95, "closed-loop pole {l} has damping ratio {zeta}");
    }
    eig.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min)
}

/// Time after which every joint stays within `frac` of its step.
fn settling_time(run: &Run, frac: f64) -> f64 {
    let r = setpoint();
    let last_out = run
        .q
        .iter()
        .rposition(|q| (0..N).any(|i| (q[i] - r[i]).abs() > frac * STEP[i].abs()))
        .map_or(0, |k| k + 1);
    last_out as f64 * DT
}

#[test]
fn holds_still_at_rest_with_gravity_compensation() {
    // setpoint = start: the arm must not sag. The only error sources are the
    // f32 gravity kernel and f32 rounding of q (~6e-8 rad at 1 rad): a torque
    // error dG gives a static error dG / kp; |dG| < 1e-4 N m (f32 relative
    // rounding ~1e-7 of |G| < 100 N m, times a few for the sums) and kp > 10,
    // so the arm stays within 1e-5 rad.
    let mut ctrl = controller();
    ctrl.setpoint = f32s(&Q0);
    let run = simulate(&ctrl, Q0, 0.5);
    for q in &run.q {
        for i in 0..N {
            assert!((q[i] - Q0[i]).abs() < 1e-5, "joint {} drifted to {}", i + 1, q[i]);
        }
    }
    // the premise: firmware (f32, built in build.rs) and plant (f64) gravity agree
    let g32 = firmware::puma560::f32::gravity(&f32s(&Q0));
    let g64 = plant::gravity(&Q0);
    for i in 0..N {
        assert!(
            (f64::from(g32[i]) - g64[i]).abs() < 1e-4,
            "G{}: {} vs {}",
            i + 1,
            g32[i],
            g64[i]
        );
    }
    assert!(
        g64[1].abs() > 10.0,
        "gravity must matter for this test to mean anything: {g64:?}"
    );
}

#[test]
fn tracks_a_step_within_the_predicted_settling_time() {
    let ctrl = controller();
    let sigma = slowest_decay_rate(&ctrl.gains);
    // Sanity of the prediction itself: each joint alone has poles
    // wn (z -+ sqrt(z^2 - 1)) with z = zeta + b / (2 wn D_ii) >= 1: the
    // viscous friction b = B G^2 of the model file overdamps it. At this
    // setpoint z runs from 1.06 (joint 6) to 1.21 (joint 3: b = 3.98 N m s,
    // D_33 = 0.94 kg m^2), so the slowest decoupled pole is
    // 10 (1.21 - sqrt(1.21^2 - 1)) = 5.3 /s. Coupling through D(q) moves the
    // poles, but not by a factor of 2.
    assert!(sigma > 5.3 / 2.0 && sigma < 5.3 * 2.0, "slowest decay rate {sigma} /s");
    let t_lin = 5.83 / sigma;
    let seconds = 3.0;
    let run = simulate(&ctrl, Q0, seconds);
    let ts = settling_time(&run, 0.02);
    println!("slowest linear decay rate {sigma:.3} /s, linear 2% settling {t_lin:.3} s, simulated {ts:.3} s");
    println!("peak torques {:?} N m", run.peak_tau);
    assert!(run.statuses.iter().all(|s| *s == Step::Ok), "saturated or bad input");
    assert!(ts <= 1.5 * t_lin, "settled after {ts} s, predicted {t_lin} s");
    assert!(
        ts >= 0.5 * t_lin,
        "settled after {ts} s, faster than the linear prediction {t_lin} s"
    );
    // Final error after 3 s: the slowest mode has decayed to at most
    // 0.3 (1 + sigma t) e^(-sigma t) (< 2e-6 rad for sigma >= 5 /s), on top of
    // the static floor of the hold test (< 1e-5 rad). Assert 1e-5 rad.
    let r = setpoint();
    let last = run.q.last().copied().unwrap_or([f64::NAN; N]);
    for i in 0..N {
        let e = (last[i] - r[i]).abs();
        println!("joint {}: final error {e:.3e} rad", i + 1);
        assert!(e < 1e-5, "joint {}: final error {e} rad", i + 1);
    }
    // No overshoot beyond 1 % of the step: every closed-loop pole has a
    // damping ratio >= 0.95 (asserted in `slowest_decay_rate`), so a single
    // mode overshoots by at most exp(-pi 0.95 / sqrt(1 - 0.95^2)) < 1e-4;
    // the 1 % allows for the mixing of the (real, distinct) modes.
    for q in &run.q {
        for i in 0..N {
            let over = (q[i] - r[i]) * STEP[i].signum();
            assert!(over < 0.01 * STEP[i].abs(), "joint {} overshoots by {over} rad", i + 1);
        }
    }
}

#[test]
fn saturates_and_rejects_bad_readings_without_panicking() {
    let mut ctrl = controller();
    ctrl.tau_max = [5.0; N];
    let mut tau = [0.0f32; N];
    let q = f32s(&Q0);
    assert_eq!(ctrl.step(&q, &[0.0; N], &mut tau), Step::Saturated);
    assert!(tau.iter().all(|t| t.abs() <= 5.0), "{tau:?}");
    let mut bad = q;
    bad[3] = f32::NAN;
    tau = [1.0; N];
    assert_eq!(ctrl.step(&bad, &[0.0; N], &mut tau), Step::BadInput);
    assert_eq!(tau, [0.0; N]);
    assert_eq!(ctrl.step(&q, &[f32::INFINITY; N], &mut tau), Step::BadInput);
    // inverted limits do not panic (no `clamp`): the result is just limited
    ctrl.tau_max = [-1.0; N];
    let _ = ctrl.step(&q, &[0.0; N], &mut tau);
    assert!(tau.iter().all(|t| t.is_finite()));
}

#[test]
fn gains_follow_the_mass_matrix_diagonal() {
    let r = f32s(&setpoint());
    let g = Gains::from_mass_matrix(&r, WN, ZETA);
    let d = plant::mass_matrix(&setpoint());
    for i in 0..N {
        let dii = d[i][i];
        // f32 mass matrix vs the f64 one: relative 1e-5
        assert!(
            (f64::from(g.kp[i]) - 100.0 * dii).abs() <= 1e-5 * 100.0 * dii,
            "kp{}",
            i + 1
        );
        assert!(
            (f64::from(g.kd[i]) - 20.0 * dii).abs() <= 1e-5 * 20.0 * dii,
            "kd{}",
            i + 1
        );
    }
    // the rotor inertias (Jm G^2 >= 0.17 kg m^2) keep every joint's inertia well away from 0
    assert!(d.iter().enumerate().all(|(i, row)| row[i] > 0.15));
    // telemetry kernel agrees with the plant's kinematics
    let p = Controller::tool_position(&r);
    let t = generated::puma560::f64::fk_link6(&setpoint());
    for k in 0..3 {
        assert!((f64::from(p[k]) - t[k][3]).abs() < 1e-5);
    }
}
