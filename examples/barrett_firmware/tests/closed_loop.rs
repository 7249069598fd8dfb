//! The Barrett finger firmware on a simulated finger.
//!
//! Plant (f64, written here): the motor coordinate's dynamics reduced from
//! the committed generated 7-joint model, `I_m m'' = tau - S^T (C q' + G) -
//! b m'` with `I_m = J_m + S^T D S`, `S` the regime's joint rates, RK4 at
//! 10 kHz. The inner link meets an obstacle at a fixed angle: the plant
//! then switches to the broken-away regime (inner frozen at the obstacle,
//! motor velocity continuous; the inner link's momentum goes into the
//! obstacle). Controller: `barrett_firmware::Finger::step` in f32 at 1 kHz,
//! torques held over the period.
//!
//! References: the motor-side gravity and inertia against the generated
//! energies (central differences of the potential, the kinetic energy at
//! `q' = S m'`); the settling time against the analytic step response of
//! the designed loop.

use barrett_firmware::{
    joints, motor_gravity, motor_inertia, rates, Finger, Regime, GEAR, MOTOR_INERTIA, MOTOR_VISCOUS,
};
use generated::barrett_bh282::f64 as h;
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

fn q7(m: f64, regime: Regime) -> [f64; 7] {
    let g = f64::from(GEAR);
    let (j11, j12) = match regime {
        Regime::Coupled => (m / g, m / (3.0 * g)),
        Regime::BrokenAway { motor } => (f64::from(motor) / g, m / (3.0 * g)),
    };
    [0.0, j11, j12, 0.0, 0.0, 0.0, 0.0]
}

fn s_of(regime: Regime) -> [f64; 7] {
    let g = f64::from(GEAR);
    let inner = if regime == Regime::Coupled { 1.0 / g } else { 0.0 };
    [0.0, inner, 1.0 / (3.0 * g), 0.0, 0.0, 0.0, 0.0]
}

/// `m''` of the plant.
fn accel(m: f64, md: f64, tau: f64, regime: Regime) -> f64 {
    let q = q7(m, regime);
    let s = s_of(regime);
    let qd = s.map(|x| x * md);
    let d = h::mass_matrix(&q);
    let c = h::coriolis_vector(&q, &qd);
    let g = h::gravity(&q);
    let mut sds = 0.0;
    for i in 0..7 {
        for j in 0..7 {
            sds += s[i] * d[i][j] * s[j];
        }
    }
    let h_m: f64 = (0..7).map(|i| s[i] * (c[i] + g[i])).sum();
    (tau - h_m - f64::from(MOTOR_VISCOUS) * md) / (f64::from(MOTOR_INERTIA) + sds)
}

/// The two regimes agree at the breakaway instant (joint angles, the outer
/// joint's rate); gravity and inertia at the motor match the generated
/// energies in both regimes.
#[test]
fn regimes_agree_at_breakaway_and_match_the_energies() {
    for deg in [5.0_f32, 30.0, 80.0, 130.0] {
        let mb = GEAR * deg * (PI as f32) / 180.0;
        let broken = Regime::BrokenAway { motor: mb };
        assert_eq!(joints(mb, Regime::Coupled), joints(mb, broken));
        assert_eq!(rates(Regime::Coupled).1, rates(broken).1);
        assert_eq!(rates(broken).0, 0.0);
        for regime in [Regime::Coupled, broken] {
            for dm in [-20.0_f64, 0.0, 15.0] {
                let m = f64::from(mb) + dm;
                // gravity = dV/dm by central differences (h = 1e-3 rad of
                // motor; V is smooth, truncation ~ h^2 V''' ~ 1e-12 N m)
                let hstep = 1e-3;
                let v = |m: f64| h::potential_energy(&q7(m, regime));
                let fd = (v(m + hstep) - v(m - hstep)) / (2.0 * hstep);
                let g = f64::from(motor_gravity(m as f32, regime, 0.0));
                // f32 kernel: relative 1e-5 of the link gravity torque scale
                assert!(
                    (g - fd).abs() < 1e-5 * 0.05 / f64::from(GEAR) + 1e-4 * fd.abs(),
                    "{regime:?} m {m}: {g} vs {fd}"
                );
                // kinetic energy at q' = S m' is (I_m - J_m) m'^2 / 2
                let md = 3.0;
                let ke = h::kinetic_energy(&q7(m, regime), &s_of(regime).map(|x| x * md));
                let im = f64::from(motor_inertia(m as f32, regime, 0.0)) - f64::from(MOTOR_INERTIA);
                assert!(
                    (0.5 * im * md * md - ke).abs() < 1e-4 * ke + 1e-14,
                    "{regime:?}: {im} vs {}",
                    2.0 * ke / (md * md)
                );
            }
        }
    }
}

struct Run {
    t: Vec<f64>,
    m: Vec<f64>,
    breakaway: Option<f64>,
    regime: Regime,
    max_torque: f64,
}

/// Simulate `secs` seconds from rest at `m0` with an obstacle at inner
/// angle `obstacle` (rad).
fn simulate(finger: &mut Finger, m0: f64, secs: f64, obstacle: f64) -> Run {
    let (dt_c, sub) = (1e-3, 10);
    let dt = dt_c / sub as f64;
    let (mut m, mut md) = (m0, 0.0);
    let mut regime = Regime::Coupled;
    let mut run = Run {
        t: vec![],
        m: vec![],
        breakaway: None,
        regime,
        max_torque: 0.0,
    };
    let g = f64::from(GEAR);
    for k in 0..(secs / dt_c) as usize {
        let t = k as f64 * dt_c;
        let tau = f64::from(finger.step(t as f32, dt_c as f32, m as f32, regime));
        run.max_torque = run.max_torque.max(tau.abs());
        for _ in 0..sub {
            let f = |m: f64, md: f64| (md, accel(m, md, tau, regime));
            let (k1, l1) = f(m, md);
            let (k2, l2) = f(m + 0.5 * dt * k1, md + 0.5 * dt * l1);
            let (k3, l3) = f(m + 0.5 * dt * k2, md + 0.5 * dt * l2);
            let (k4, l4) = f(m + dt * k3, md + dt * l3);
            m += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            md += dt / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
            if regime == Regime::Coupled && m / g >= obstacle {
                regime = Regime::BrokenAway {
                    motor: (obstacle * g) as f32,
                };
                run.breakaway = Some(t);
            }
        }
        run.t.push(t + dt_c);
        run.m.push(m);
    }
    run.regime = regime;
    run
}

/// The designed loop (triple pole at `-w`, the zero of the PID's
/// proportional and integral parts at `-w/3`, derivative on the
/// measurement) has the step response `y = 1 - e^-x (1 + x - x^2)`, `x =
/// w t` (partial fractions of `w^2 (3 s + w) / (s (s + w)^3)`). It stays
/// within 2 % of the step once `e^-x |1 + x - x^2| <= 0.02` for good.
fn predicted_settling(w: f64) -> f64 {
    let err = |x: f64| (-x).exp() * (1.0 + x - x * x).abs();
    // scan down from far out for the last time the error is 2 %
    let mut x = 30.0;
    while err(x) < 0.02 {
        x -= 1e-4;
    }
    x / w
}

#[test]
fn step_settles_as_predicted() {
    let w = 40.0_f32;
    let m0 = f64::from(GEAR) * 20.0 * DEG;
    let step = 2.0;
    // a 1 ms cubic is a step for the loop (1/w = 25 ms)
    let mut finger = Finger::new(m0 as f32, (m0 + step) as f32, 1e-3, w, 0.0).unwrap();
    let run = simulate(&mut finger, m0, 0.6, 10.0);
    assert!(run.breakaway.is_none());
    let last_out = run
        .m
        .iter()
        .rposition(|&m| (m - m0 - step).abs() > 0.02 * step)
        .unwrap();
    let measured = run.t[last_out];
    let predicted = predicted_settling(f64::from(w));
    println!("step of {step} rad at the motor: settling (2 %) predicted {predicted:.4} s, measured {measured:.4} s");
    // 10 %: the 1 kHz hold and derivative filter (tau_f = 0.1 / w) add
    // about a period's lag; the reflected inertia varies by < 1 % over
    // the step
    assert!(
        (measured - predicted).abs() < 0.1 * predicted,
        "{measured} vs {predicted}"
    );
}

/// Closing on an obstacle: the cubic takes the motor towards an inner
/// angle of 60 deg in 1 s; the inner link meets an obstacle at 35 deg, the
/// TorqueSwitch breaks away, and the motor goes on to its target, now
/// closing only the outer joint (to 60/3 = 20 deg).
#[test]
fn grasp_breaks_away_at_the_obstacle() {
    let g = f64::from(GEAR);
    let (m0, m1) = (g * 10.0 * DEG, g * 60.0 * DEG);
    let mut finger = Finger::new(m0 as f32, m1 as f32, 1.0, 40.0, 0.0).unwrap();
    let obstacle = 35.0 * DEG;
    let run = simulate(&mut finger, m0, 2.0, obstacle);
    let tb = run.breakaway.expect("the inner link reaches the obstacle");
    // when the reference reaches the obstacle: 10 + 50 (3 s^2 - 2 s^3) = 35 deg at s = 1/2
    println!("breakaway at {tb:.3} s (reference at the obstacle at 0.500 s)");
    assert!((tb - 0.5).abs() < 0.03, "{tb}");
    let m_end = *run.m.last().unwrap();
    let Regime::BrokenAway { motor } = run.regime else {
        panic!("no breakaway")
    };
    let (inner, outer) = joints(m_end as f32, run.regime);
    println!(
        "after 2 s: motor error {:.2e} rad, inner {:.3} deg, outer {:.3} deg, peak torque {:.2e} N m",
        m_end - m1,
        f64::from(inner) / DEG,
        f64::from(outer) / DEG,
        run.max_torque
    );
    assert!((f64::from(motor) / g - obstacle).abs() < 1e-6);
    assert!((m_end - m1).abs() < 1e-3 * (m1 - m0), "motor {m_end} vs {m1}");
    assert!((f64::from(outer) / DEG - 20.0).abs() < 0.05);
    assert!((f64::from(inner) / DEG - 35.0).abs() < 1e-3);
    assert!(run.max_torque <= 0.05 + 1e-9);
}
