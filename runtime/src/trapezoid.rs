//! Trapezoidal-velocity profiles: constant acceleration `a` for `t_a`,
//! cruise at `v_p` for `t_c`, constant deceleration `a` for `t_a`.
//!
//! For a distance `D = |q_f - q_0|` under limits `v_max`, `a_max`, the
//! fastest such profile is (Biagiotti & Melchiorri, *Trajectory Planning
//! for Automatic Machines and Robots*, section 3.2.2):
//!
//! - trapezoidal when `D >= v_max^2 / a_max`: `v_p = v_max`,
//!   `t_a = v_max / a_max`, `t_c = D / v_max - v_max / a_max`;
//! - triangular otherwise (the velocity limit is never reached):
//!   `v_p = sqrt(D a_max)`, `t_a = v_p / a_max`, `t_c = 0`.
//!
//! The duration is `T = 2 t_a + t_c`. [`Trapezoid::with_duration`] stretches
//! a profile to a given `T` at acceleration `a`: `D = a t_a (T - t_a)` gives
//! `t_a = (T - sqrt(T^2 - 4 D / a)) / 2`, possible when `T^2 >= 4 D / a`.
//! [`Multi::trapezoid`](crate::Multi::trapezoid) uses it to make all joints
//! arrive together at the time of the slowest.

use crate::real::Real;
use crate::trajectory::{Multi, Profile, Sample};

/// A trapezoidal (or triangular) velocity profile from rest at `q0` to
/// rest at `qf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trapezoid<T> {
    q0: T,
    /// `+1` or `-1`: the direction of motion.
    dir: T,
    /// `|qf - q0|`.
    dist: T,
    acc: T,
    ta: T,
    tc: T,
    vp: T,
}

impl<T: Real> Trapezoid<T> {
    /// The fastest profile under `|v| <= vmax` and `|a| <= amax`, or `None`
    /// unless both limits are positive and finite and the end points finite.
    pub fn new(q0: T, qf: T, vmax: T, amax: T) -> Option<Self> {
        if !(q0.is_finite() && qf.is_finite() && vmax.is_finite() && amax.is_finite()) {
            return None;
        }
        if !(vmax > T::ZERO && amax > T::ZERO) {
            return None;
        }
        let (dir, dist) = direction(q0, qf);
        let (ta, tc, vp) = if dist >= vmax * vmax / amax {
            (vmax / amax, dist / vmax - vmax / amax, vmax)
        } else {
            let vp = (dist * amax).sqrt();
            (vp / amax, T::ZERO, vp)
        };
        Some(Trapezoid {
            q0,
            dir,
            dist,
            acc: amax,
            ta,
            tc,
            vp,
        })
    }

    /// The profile of duration `tf` accelerating at `acc` (see the module
    /// docs), or `None` if it is impossible (`tf^2 < 4 |qf - q0| / acc`) or
    /// an argument is not positive and finite.
    pub fn with_duration(q0: T, qf: T, tf: T, acc: T) -> Option<Self> {
        if !(q0.is_finite() && qf.is_finite() && tf.is_finite() && acc.is_finite()) {
            return None;
        }
        if !(tf > T::ZERO && acc > T::ZERO) {
            return None;
        }
        let (dir, dist) = direction(q0, qf);
        let four = T::from_f32(4.0);
        let disc = tf * tf - four * dist / acc;
        if disc < T::ZERO {
            return None;
        }
        let two = T::from_f32(2.0);
        let ta = (tf - disc.sqrt()) / two;
        let tc = tf - two * ta;
        Some(Trapezoid {
            q0,
            dir,
            dist,
            acc,
            ta,
            tc: if tc > T::ZERO { tc } else { T::ZERO },
            vp: acc * ta,
        })
    }

    /// Whether the cruise phase is empty (the velocity limit not reached).
    pub fn is_triangular(&self) -> bool {
        !self.tc.is_positive()
    }

    /// The largest speed reached, `v_p`.
    pub fn peak_velocity(&self) -> T {
        self.vp
    }

    /// The acceleration time `t_a` (equal to the deceleration time).
    pub fn accel_time(&self) -> T {
        self.ta
    }
}

/// `(sign(qf - q0), |qf - q0|)`, sign `+1` at zero.
fn direction<T: Real>(q0: T, qf: T) -> (T, T) {
    let d = qf - q0;
    if d < T::ZERO {
        (-T::ONE, -d)
    } else {
        (T::ONE, d)
    }
}

impl<T: Real> Profile<T> for Trapezoid<T> {
    fn sample(&self, t: T) -> Sample<T> {
        let half = T::from_f32(0.5);
        let tf = self.duration();
        // distance, speed and acceleration along the direction of motion
        let (s, v, a) = if !t.is_positive() {
            (T::ZERO, T::ZERO, T::ZERO)
        } else if t < self.ta {
            (half * self.acc * t * t, self.acc * t, self.acc)
        } else if t < self.ta + self.tc {
            (
                half * self.acc * self.ta * self.ta + self.vp * (t - self.ta),
                self.vp,
                T::ZERO,
            )
        } else if t < tf {
            let r = tf - t;
            (self.dist - half * self.acc * r * r, self.acc * r, -self.acc)
        } else {
            (self.dist, T::ZERO, T::ZERO)
        };
        Sample {
            pos: self.q0 + self.dir * s,
            vel: self.dir * v,
            acc: self.dir * a,
        }
    }
    fn duration(&self) -> T {
        T::from_f32(2.0) * self.ta + self.tc
    }
}

impl<T: Real, const N: usize> Multi<Trapezoid<T>, N> {
    /// Trapezoids for every joint, each under its own limits, stretched to
    /// the duration of the slowest so that all arrive together (each keeps
    /// its acceleration limit; its cruise speed drops below its velocity
    /// limit). `None` as [`Trapezoid::new`].
    pub fn trapezoid(q0: &[T; N], qf: &[T; N], vmax: &[T; N], amax: &[T; N]) -> Option<Self> {
        let rest = Trapezoid::new(T::ZERO, T::ZERO, T::ONE, T::ONE)?;
        let mut profiles = [rest; N];
        let mut tf = T::ZERO;
        for ((((p, &a), &b), &v), &acc) in profiles.iter_mut().zip(q0).zip(qf).zip(vmax).zip(amax) {
            *p = Trapezoid::new(a, b, v, acc)?;
            let d = p.duration();
            if d > tf {
                tf = d;
            }
        }
        if !tf.is_positive() {
            return Some(Multi { profiles });
        }
        for p in profiles.iter_mut() {
            let qf = p.q0 + p.dir * p.dist;
            // The slowest joint's own T satisfies T^2 >= 4 D / a (equality
            // in the triangular case); rounding may push it just below, in
            // which case the joint keeps its fastest profile.
            if let Some(s) = Trapezoid::with_duration(p.q0, qf, tf, p.acc) {
                *p = s;
            }
        }
        Some(Multi { profiles })
    }
}
