//! The PID controller: derivative filter, no derivative kick, saturation,
//! anti-windup, integral action. References: the filter's discrete and
//! continuous step responses derived by hand, and simulated plants
//! (forward Euler at a step 100 times shorter than the loop's time scales).

// Test code indexes matrices and joints by number.
#![allow(clippy::needless_range_loop)]

use modelc_runtime::{AntiWindup, Pid, PidGains};

fn gains(kp: f64, ki: f64, kd: f64, tau_f: f64, lim: f64, aw: AntiWindup<f64>) -> PidGains<f64> {
    PidGains {
        kp,
        ki,
        kd,
        tau_f,
        u_min: -lim,
        u_max: lim,
        anti_windup: aw,
    }
}

/// A unit measurement step through the derivative filter: the recurrence
/// `x_k (tau + dt) = tau x_(k-1) + Delta y_k` has, after one step of
/// `Delta` and none after, `x_k = Delta / (tau + dt) * (tau / (tau + dt))^(k-1)`.
#[test]
fn derivative_filter_step_response() {
    let (tau, dt, kd) = (0.05, 0.01, 2.0);
    let mut pid = Pid::new(gains(0.0, 0.0, kd, tau, 1e9, AntiWindup::None)).unwrap();
    // first call: no previous measurement, no derivative
    assert_eq!(pid.update(0.0, 0.0, dt, 0.0), 0.0);
    for k in 1..50 {
        let u = pid.update(0.0, 1.0, dt, 0.0);
        let x = 1.0 / (tau + dt) * (tau / (tau + dt)).powi(k - 1);
        assert!(
            (u + kd * x).abs() < 1e-12 * kd * x.max(1.0),
            "k {k}: {u} vs {}",
            -kd * x
        );
    }
}

/// For `dt -> 0` the filter tends to the continuous first-order response
/// to a ramp `y = t` (rate 1) started at 0: `y_f' = 1 - exp(-t / tau)`.
/// Backward Euler's global error is O(dt / tau): 1e-3 here.
#[test]
fn derivative_filter_tends_to_continuous() {
    let (tau, dt) = (0.02, 2e-5);
    let mut pid = Pid::new(gains(0.0, 0.0, 1.0, tau, 1e9, AntiWindup::None)).unwrap();
    let mut t = 0.0;
    pid.update(0.0, 0.0, dt, 0.0);
    for _ in 0..1000 {
        t += dt;
        pid.update(0.0, t, dt, 0.0);
        let exact = 1.0 - (-t / tau).exp();
        assert!((pid.filtered_rate() - exact).abs() < 2.0 * dt / tau, "t {t}");
    }
}

/// The derivative acts on the measurement: a setpoint step moves only the
/// proportional part.
#[test]
fn no_derivative_kick_on_setpoint_step() {
    let mut pid = Pid::new(gains(3.0, 0.0, 10.0, 0.0, 1e9, AntiWindup::None)).unwrap();
    pid.update(0.0, 0.0, 0.001, 0.0);
    let u = pid.update(1.0, 0.0, 0.001, 0.0);
    assert_eq!(u, 3.0);
}

/// Closed loop on `y'' = u + w` (a unit mass with a constant disturbance
/// `w`) with the output limited to `+-lim`: returns the overshoot past the
/// setpoint 1, the final error, and whether the output stayed in bounds.
fn run(aw: AntiWindup<f64>, w: f64, lim: f64) -> (f64, f64, bool) {
    let dt = 1e-3;
    let mut pid = Pid::new(gains(4.0, 4.0, 3.0, 0.01, lim, aw)).unwrap();
    let (mut y, mut v) = (0.0, 0.0);
    let mut peak: f64 = 0.0;
    let mut in_bounds = true;
    for _ in 0..(40.0 / dt) as usize {
        let u = pid.update(1.0, y, dt, 0.0);
        in_bounds &= (-lim..=lim).contains(&u);
        v += (u + w) * dt;
        y += v * dt;
        peak = peak.max(y);
    }
    (peak - 1.0, (1.0 - y).abs(), in_bounds)
}

/// Integral action removes the steady-state error of a constant
/// disturbance, under every anti-windup scheme; the output respects its
/// limits.
#[test]
fn integral_action_and_saturation() {
    for aw in [
        AntiWindup::None,
        AntiWindup::Clamping,
        AntiWindup::BackCalculation { tt: 0.5 },
    ] {
        let (_, err, ok) = run(aw, -0.5, 1.0);
        assert!(ok, "{aw:?}: output left its limits");
        assert!(err < 1e-3, "{aw:?}: final error {err}");
    }
}

/// Windup: with a tight output limit the loop saturates for a while; plain
/// integration accumulates the error meanwhile and overshoots far more than
/// either anti-windup scheme.
#[test]
fn anti_windup_reduces_overshoot() {
    let (none, _, _) = run(AntiWindup::None, 0.0, 0.3);
    let (clamp, _, _) = run(AntiWindup::Clamping, 0.0, 0.3);
    let (back, _, _) = run(AntiWindup::BackCalculation { tt: 0.5 }, 0.0, 0.3);
    println!("overshoot: none {none:.3}, clamping {clamp:.3}, back-calculation {back:.3}");
    assert!(none > 0.3, "no windup to remove? {none}");
    assert!(clamp < 0.5 * none && back < 0.5 * none, "{none} {clamp} {back}");
}

/// Clamping: while the output is saturated by a positive error the
/// integral does not move at all.
#[test]
fn clamping_freezes_the_integral_in_saturation() {
    let mut pid = Pid::new(gains(10.0, 5.0, 0.0, 0.0, 1.0, AntiWindup::Clamping)).unwrap();
    for _ in 0..100 {
        assert_eq!(pid.update(1.0, 0.0, 0.01, 0.0), 1.0);
        assert_eq!(pid.integral(), 0.0);
    }
    // unsaturated: it integrates again
    pid.update(1.0, 0.99, 0.01, 0.0);
    assert!(pid.integral() > 0.0);
}

/// Back-calculation: in steady saturation the integral settles where
/// `ki e = (v - u) / tt`, i.e. `I = u_max + ki e tt - kp e`.
#[test]
fn back_calculation_bounds_the_integral() {
    let (kp, ki, tt, e) = (10.0, 5.0, 0.2, 1.0);
    let mut pid = Pid::new(gains(kp, ki, 0.0, 0.0, 1.0, AntiWindup::BackCalculation { tt })).unwrap();
    for _ in 0..5000 {
        pid.update(e, 0.0, 0.001, 0.0);
    }
    let expected = 1.0 + ki * e * tt - kp * e;
    assert!(
        (pid.integral() - expected).abs() < 1e-9,
        "{} vs {expected}",
        pid.integral()
    );
}

#[test]
fn bad_gains_and_periods() {
    let ok = gains(1.0, 1.0, 1.0, 0.0, 1.0, AntiWindup::Clamping);
    assert!(Pid::new(PidGains { tau_f: -1.0, ..ok }).is_none());
    assert!(Pid::new(PidGains { u_min: 2.0, ..ok }).is_none());
    assert!(Pid::new(PidGains { kp: f64::NAN, ..ok }).is_none());
    assert!(Pid::new(PidGains {
        anti_windup: AntiWindup::BackCalculation { tt: 0.0 },
        ..ok
    })
    .is_none());
    let mut pid = Pid::new(ok).unwrap();
    // dt = 0: no state change, a saturated P + I output
    assert_eq!(pid.update(0.5, 0.0, 0.0, 0.0), 0.5);
    assert_eq!(pid.update(5.0, 0.0, f64::NAN, 0.0), 1.0);
    assert_eq!(pid.integral(), 0.0);
    // f32 works the same
    let mut p32 = Pid::new(PidGains {
        kp: 2.0_f32,
        ki: 0.0,
        kd: 0.0,
        tau_f: 0.0,
        u_min: -1.0,
        u_max: 1.0,
        anti_windup: AntiWindup::None,
    })
    .unwrap();
    assert_eq!(p32.update(0.25, 0.0, 0.01, 0.1), 0.6);
}
