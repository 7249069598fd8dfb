//! Point-to-point joint polynomials and their synchronised multi-joint form.
//!
//! With `d = q_f - q_0` and duration `T`:
//!
//! - [`Cubic`]: `q(t) = c0 + c1 t + c2 t^2 + c3 t^3` with `q(0) = q_0`,
//!   `q(T) = q_f` and zero velocity at both ends. The four conditions give
//!   `c0 = q_0`, `c1 = 0`, `c2 = 3 d / T^2`, `c3 = -2 d / T^3` (Craig,
//!   *Introduction to Robotics*, section 7.3). The acceleration jumps from 0
//!   to `6 d / T^2` at the start and from `-6 d / T^2` to 0 at the end.
//! - [`Quintic`]: also zero acceleration at both ends:
//!   `q(t) = q_0 + d (10 s^3 - 15 s^4 + 6 s^5)`, `s = t / T`, i.e.
//!   `c3 = 10 d / T^3`, `c4 = -15 d / T^4`, `c5 = 6 d / T^5`.
//!
//! Outside `[0, T]` a profile holds its end point (zero velocity and
//! acceleration), so a controller can keep sampling after the motion.
//! [`Multi`] runs one profile per joint on a common clock.

use crate::real::Real;

/// Position, velocity and acceleration of one coordinate at one instant
/// (units of the coordinate, per second, per second squared).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T> {
    /// Position.
    pub pos: T,
    /// Velocity.
    pub vel: T,
    /// Acceleration.
    pub acc: T,
}

impl<T: Real> Sample<T> {
    /// At rest at `pos`.
    pub fn rest(pos: T) -> Self {
        Sample {
            pos,
            vel: T::ZERO,
            acc: T::ZERO,
        }
    }
}

/// A one-coordinate reference trajectory.
pub trait Profile<T: Real> {
    /// Position, velocity and acceleration at time `t` (s, from the start).
    fn sample(&self, t: T) -> Sample<T>;
    /// The time (s) after which the profile is at rest at its end point.
    fn duration(&self) -> T;
}

/// Whether `tf` can be a duration: positive and finite.
fn valid_duration<T: Real>(tf: T) -> bool {
    tf.is_finite() && tf > T::ZERO
}

/// A cubic from rest at `q0` to rest at `qf` in `tf` seconds (see the
/// module docs for the coefficients).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic<T> {
    q0: T,
    qf: T,
    tf: T,
    c2: T,
    c3: T,
}

impl<T: Real> Cubic<T> {
    /// The cubic, or `None` unless `tf` is positive and finite and the end
    /// points are finite.
    pub fn new(q0: T, qf: T, tf: T) -> Option<Self> {
        if !(valid_duration(tf) && q0.is_finite() && qf.is_finite()) {
            return None;
        }
        let d = qf - q0;
        let three = T::from_f32(3.0);
        let two = T::from_f32(2.0);
        Some(Cubic {
            q0,
            qf,
            tf,
            c2: three * d / (tf * tf),
            c3: -two * d / (tf * tf * tf),
        })
    }

    /// `[c0, c1, c2, c3]` of `q(t) = c0 + c1 t + c2 t^2 + c3 t^3`.
    pub fn coefficients(&self) -> [T; 4] {
        [self.q0, T::ZERO, self.c2, self.c3]
    }
}

impl<T: Real> Profile<T> for Cubic<T> {
    fn sample(&self, t: T) -> Sample<T> {
        if !t.is_positive() {
            return Sample::rest(self.q0);
        }
        if t >= self.tf {
            return Sample::rest(self.qf);
        }
        let (two, three, six) = (T::from_f32(2.0), T::from_f32(3.0), T::from_f32(6.0));
        Sample {
            pos: self.q0 + t * t * (self.c2 + self.c3 * t),
            vel: t * (two * self.c2 + three * self.c3 * t),
            acc: two * self.c2 + six * self.c3 * t,
        }
    }
    fn duration(&self) -> T {
        self.tf
    }
}

/// A quintic from rest at `q0` to rest at `qf` in `tf` seconds, with zero
/// acceleration at both ends (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic<T> {
    q0: T,
    qf: T,
    tf: T,
    c3: T,
    c4: T,
    c5: T,
}

impl<T: Real> Quintic<T> {
    /// The quintic, or `None` unless `tf` is positive and finite and the
    /// end points are finite.
    pub fn new(q0: T, qf: T, tf: T) -> Option<Self> {
        if !(valid_duration(tf) && q0.is_finite() && qf.is_finite()) {
            return None;
        }
        let d = qf - q0;
        let t3 = tf * tf * tf;
        Some(Quintic {
            q0,
            qf,
            tf,
            c3: T::from_f32(10.0) * d / t3,
            c4: T::from_f32(-15.0) * d / (t3 * tf),
            c5: T::from_f32(6.0) * d / (t3 * tf * tf),
        })
    }

    /// `[c0, c1, c2, c3, c4, c5]` of `q(t) = sum c_k t^k`.
    pub fn coefficients(&self) -> [T; 6] {
        [self.q0, T::ZERO, T::ZERO, self.c3, self.c4, self.c5]
    }
}

impl<T: Real> Profile<T> for Quintic<T> {
    fn sample(&self, t: T) -> Sample<T> {
        if !t.is_positive() {
            return Sample::rest(self.q0);
        }
        if t >= self.tf {
            return Sample::rest(self.qf);
        }
        let f = T::from_f32;
        let t2 = t * t;
        Sample {
            pos: self.q0 + t2 * t * (self.c3 + t * (self.c4 + t * self.c5)),
            vel: t2 * (f(3.0) * self.c3 + t * (f(4.0) * self.c4 + t * f(5.0) * self.c5)),
            acc: t * (f(6.0) * self.c3 + t * (f(12.0) * self.c4 + t * f(20.0) * self.c5)),
        }
    }
    fn duration(&self) -> T {
        self.tf
    }
}

/// One profile per joint on a common clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Multi<P, const N: usize> {
    /// The joints' profiles.
    pub profiles: [P; N],
}

impl<T: Real, const N: usize> Multi<Cubic<T>, N> {
    /// Cubics from `q0` to `qf`, all of duration `tf` (they start and stop
    /// together), or `None` as [`Cubic::new`].
    pub fn cubic(q0: &[T; N], qf: &[T; N], tf: T) -> Option<Self> {
        let mut profiles = [Cubic::new(T::ZERO, T::ZERO, tf)?; N];
        for ((p, &a), &b) in profiles.iter_mut().zip(q0).zip(qf) {
            *p = Cubic::new(a, b, tf)?;
        }
        Some(Multi { profiles })
    }
}

impl<T: Real, const N: usize> Multi<Quintic<T>, N> {
    /// Quintics from `q0` to `qf`, all of duration `tf`, or `None` as
    /// [`Quintic::new`].
    pub fn quintic(q0: &[T; N], qf: &[T; N], tf: T) -> Option<Self> {
        let mut profiles = [Quintic::new(T::ZERO, T::ZERO, tf)?; N];
        for ((p, &a), &b) in profiles.iter_mut().zip(q0).zip(qf) {
            *p = Quintic::new(a, b, tf)?;
        }
        Some(Multi { profiles })
    }
}

impl<P, const N: usize> Multi<P, N> {
    /// Every joint's sample at `t`.
    pub fn sample<T: Real>(&self, t: T) -> [Sample<T>; N]
    where
        P: Profile<T>,
    {
        let mut out = [Sample::rest(T::ZERO); N];
        for (o, p) in out.iter_mut().zip(&self.profiles) {
            *o = p.sample(t);
        }
        out
    }

    /// Positions, velocities and accelerations at `t` as three arrays (the
    /// shapes the generated kernels take).
    pub fn sample_arrays<T: Real>(&self, t: T) -> ([T; N], [T; N], [T; N])
    where
        P: Profile<T>,
    {
        let (mut q, mut qd, mut qdd) = ([T::ZERO; N], [T::ZERO; N], [T::ZERO; N]);
        for (((a, b), c), s) in q.iter_mut().zip(&mut qd).zip(&mut qdd).zip(self.sample(t)) {
            *a = s.pos;
            *b = s.vel;
            *c = s.acc;
        }
        (q, qd, qdd)
    }

    /// The longest joint duration.
    pub fn duration<T: Real>(&self) -> T
    where
        P: Profile<T>,
    {
        self.profiles
            .iter()
            .map(|p| p.duration())
            .fold(T::ZERO, |a, b| if b > a { b } else { a })
    }
}
