//! Trapezoidal-velocity profiles: limits respected, end points reached,
//! minimal time, the triangular case, synchronised joints.
//!
//! References: the limits themselves; the displacement as the numerical
//! integral of the sampled velocity (trapezoidal rule); the minimum time
//! of a bang-coast-bang move derived here separately for both cases.

// Test code indexes matrices and joints by number.
#![allow(clippy::needless_range_loop)]

use modelc_runtime::{Multi, Profile, Trapezoid};

/// splitmix64 in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Minimum time to move `d` from rest to rest under `vmax`, `amax`: if the
/// speed limit is reached, accelerating to it and back takes `vmax / amax`
/// each and covers `vmax^2 / amax`, the rest is cruised; otherwise half the
/// distance at full acceleration, `d / 2 = amax t^2 / 2`.
fn min_time(d: f64, vmax: f64, amax: f64) -> f64 {
    if d * amax >= vmax * vmax {
        d / vmax + vmax / amax
    } else {
        2.0 * (d / amax).sqrt()
    }
}

fn check(p: &Trapezoid<f64>, q0: f64, qf: f64, vmax: f64, amax: f64) {
    let tf = p.duration();
    let d = (qf - q0).abs();
    assert!((tf - min_time(d, vmax, amax)).abs() < 1e-12 * (1.0 + tf), "T {tf}");
    assert_eq!(p.is_triangular(), d * amax < vmax * vmax);
    let n = 20_000;
    let dt = tf / n as f64;
    let mut integral = 0.0;
    let mut prev = p.sample(0.0);
    for i in 1..=n {
        let s = p.sample(dt * i as f64);
        // limits, to rounding (1e-12 relative)
        assert!(s.vel.abs() <= vmax * (1.0 + 1e-12), "v {} > {vmax}", s.vel);
        assert!(s.acc.abs() <= amax * (1.0 + 1e-12), "a {} > {amax}", s.acc);
        // moving towards qf
        assert!(s.vel * (qf - q0) >= 0.0);
        integral += 0.5 * (s.vel + prev.vel) * dt;
        prev = s;
    }
    // velocity piecewise linear: the trapezoidal rule is exact on each piece
    // and errs only on the <= 4 grid cells containing a corner, each by at
    // most amax dt^2 / 4
    assert!(
        (q0 + integral - qf).abs() <= amax * dt * dt + 1e-12 * (1.0 + d),
        "integral"
    );
    let end = p.sample(tf);
    assert!((end.pos - qf).abs() <= 1e-12 * (1.0 + qf.abs()) && end.vel == 0.0);
    // position continuous at the phase boundaries (velocity integrated)
    let ta = p.accel_time();
    for tb in [ta, tf - ta] {
        let (a, b) = (p.sample(tb - 1e-9), p.sample(tb + 1e-9));
        assert!((a.pos - b.pos).abs() < 1e-9 * (vmax + 1.0) * 4.0, "jump at {tb}");
    }
}

#[test]
fn random_moves_respect_limits_and_arrive() {
    let mut rng = Rng(7);
    let (mut tri, mut trap) = (0, 0);
    for _ in 0..200 {
        let q0 = rng.range(-3.0, 3.0);
        let qf = rng.range(-3.0, 3.0);
        let vmax = rng.range(0.1, 4.0);
        let amax = rng.range(0.1, 20.0);
        let p = Trapezoid::new(q0, qf, vmax, amax).unwrap();
        if p.is_triangular() {
            tri += 1;
            // the speed limit is not reached
            assert!(p.peak_velocity() < vmax);
        } else {
            trap += 1;
            assert_eq!(p.peak_velocity(), vmax);
        }
        check(&p, q0, qf, vmax, amax);
    }
    // both cases were exercised
    assert!(tri > 20 && trap > 20, "triangular {tri}, trapezoidal {trap}");
}

/// A short move: 0 -> 1 rad with vmax 2 rad/s, amax 1 rad/s^2 reaches only
/// sqrt(1 * 1) = 1 rad/s at t = 1 s and stops at 2 s.
#[test]
fn triangular_case_by_hand() {
    let p = Trapezoid::new(0.0_f64, 1.0, 2.0, 1.0).unwrap();
    assert!(p.is_triangular());
    assert!((p.duration() - 2.0).abs() < 1e-15);
    let mid = p.sample(1.0);
    assert!((mid.pos - 0.5).abs() < 1e-15 && (mid.vel - 1.0).abs() < 1e-15);
}

#[test]
fn invalid_limits_are_refused() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(Trapezoid::new(0.0, 1.0, bad, 1.0).is_none());
        assert!(Trapezoid::new(0.0, 1.0, 1.0, bad).is_none());
    }
    // a duration shorter than the acceleration allows
    assert!(Trapezoid::with_duration(0.0_f64, 1.0, 1.0, 1.0).is_none());
    // zero distance: at rest throughout
    let p = Trapezoid::new(0.5_f64, 0.5, 1.0, 1.0).unwrap();
    assert_eq!(p.duration(), 0.0);
    assert_eq!(p.sample(0.3).pos, 0.5);
}

/// Synchronised joints: one common duration (the slowest joint's minimum
/// time), every joint within its own limits and arriving at its target.
#[test]
fn multi_joint_trapezoids_arrive_together() {
    let mut rng = Rng(99);
    for _ in 0..50 {
        let q0: [f64; 3] = core::array::from_fn(|_| rng.range(-2.0, 2.0));
        let qf: [f64; 3] = core::array::from_fn(|_| rng.range(-2.0, 2.0));
        let vmax: [f64; 3] = core::array::from_fn(|_| rng.range(0.2, 3.0));
        let amax: [f64; 3] = core::array::from_fn(|_| rng.range(0.5, 10.0));
        let m = Multi::trapezoid(&q0, &qf, &vmax, &amax).unwrap();
        let slowest = (0..3)
            .map(|j| min_time((qf[j] - q0[j]).abs(), vmax[j], amax[j]))
            .fold(0.0, f64::max);
        for (j, p) in m.profiles.iter().enumerate() {
            assert!((p.duration() - slowest).abs() < 1e-9 * (1.0 + slowest), "joint {j}");
            assert!(p.peak_velocity() <= vmax[j] * (1.0 + 1e-9));
            for i in 0..=200 {
                let s = p.sample(slowest * f64::from(i) / 200.0);
                assert!(s.vel.abs() <= vmax[j] * (1.0 + 1e-9) && s.acc.abs() <= amax[j] * (1.0 + 1e-12));
            }
            assert!((p.sample(slowest).pos - qf[j]).abs() < 1e-9);
        }
    }
}
