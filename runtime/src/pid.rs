//! A discrete PID position controller for one joint or motor.
//!
//! Per call, with error `e = r - y` (setpoint `r`, measurement `y`) and
//! period `dt`:
//!
//! ```text
//! v = kp e + I - kd y_f' + u_ff        (unsaturated output)
//! u = clamp(v, u_min, u_max)           (returned)
//! ```
//!
//! - **Derivative on the measurement, filtered.** The derivative term acts
//!   on `-y`, not on `e`, so a setpoint step gives no derivative kick. It is
//!   low-passed by a first-order filter `tau_f y_f'' + y_f' = y'` (time
//!   constant `tau_f`), discretised by backward Euler:
//!   `y_f'[k] = (tau_f y_f'[k-1] + y[k] - y[k-1]) / (tau_f + dt)`, stable
//!   for every `tau_f >= 0` and `dt > 0`; `tau_f = 0` is the raw backward
//!   difference. After a measurement step `Delta` the filtered derivative is
//!   `Delta / (tau_f + dt) * (tau_f / (tau_f + dt))^(k-1)` at the `k`-th call.
//!   The first call (and the first after [`Pid::reset`]) has no previous
//!   measurement and uses zero.
//! - **Integral** `I` (the integral term itself, in output units), updated
//!   after the output by forward Euler `I += ki e dt`, so the output of a
//!   call uses the integral of the errors before it.
//! - **Anti-windup** ([`AntiWindup`]): while the actuator saturates, an
//!   unchecked integral keeps growing and the loop overshoots by however
//!   long it was saturated. Two standard remedies (Åström & Hägglund,
//!   *Advanced PID Control*, section 3.5):
//!   - `Clamping` (conditional integration): the step `ki e dt` is skipped
//!     when the output is saturated and the error pushes further into the
//!     same limit (`v > u_max` and `e > 0`, or `v < u_min` and `e < 0`);
//!   - `BackCalculation { tt }`: `I += ki e dt + (u - v) dt / tt`, which
//!     bleeds the integral towards the value that just keeps the output at
//!     the limit with time constant `tt` (Åström & Hägglund suggest `tt`
//!     between the derivative and integral times).
//!   - `None`: plain integration, for comparison.
//!
//! A call with a non-positive or non-finite `dt` changes no state and
//! returns the saturated `kp e + I + u_ff`.

use crate::real::Real;

/// How the integral is kept from winding up (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AntiWindup<T> {
    /// Plain integration (no protection).
    None,
    /// Conditional integration: no integration into a saturated limit.
    Clamping,
    /// Back-calculation with tracking time constant `tt` (s, positive).
    BackCalculation {
        /// The tracking time constant (s).
        tt: T,
    },
}

/// Gains and limits of a [`Pid`]. Units: `kp` output per unit error, `ki`
/// output per unit error-second, `kd` output per unit of error rate, `tau_f`
/// seconds, limits in output units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains<T> {
    /// Proportional gain.
    pub kp: T,
    /// Integral gain.
    pub ki: T,
    /// Derivative gain.
    pub kd: T,
    /// Time constant of the derivative's first-order filter (s, `>= 0`).
    pub tau_f: T,
    /// Lower output limit.
    pub u_min: T,
    /// Upper output limit.
    pub u_max: T,
    /// The anti-windup scheme.
    pub anti_windup: AntiWindup<T>,
}

/// The controller state (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid<T> {
    gains: PidGains<T>,
    integral: T,
    deriv: T,
    prev: Option<T>,
}

impl<T: Real> Pid<T> {
    /// A controller at rest, or `None` unless the gains are finite,
    /// `tau_f >= 0`, `u_min <= u_max` and a back-calculation `tt > 0`.
    pub fn new(gains: PidGains<T>) -> Option<Self> {
        let g = &gains;
        let finite = [g.kp, g.ki, g.kd, g.tau_f].iter().all(|x| x.is_finite());
        // false when either limit is NaN
        let limits_ok = g.u_min <= g.u_max;
        let aw_ok = match g.anti_windup {
            AntiWindup::BackCalculation { tt } => tt.is_finite() && tt > T::ZERO,
            _ => true,
        };
        if !(finite && g.tau_f >= T::ZERO && limits_ok && aw_ok) {
            return None;
        }
        Some(Pid {
            gains,
            integral: T::ZERO,
            deriv: T::ZERO,
            prev: None,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains<T> {
        &self.gains
    }

    /// The integral term (output units).
    pub fn integral(&self) -> T {
        self.integral
    }

    /// The filtered measurement rate `y_f'` (units of `y` per second).
    pub fn filtered_rate(&self) -> T {
        self.deriv
    }

    /// Forget the integral and the previous measurement.
    pub fn reset(&mut self) {
        self.integral = T::ZERO;
        self.deriv = T::ZERO;
        self.prev = None;
    }

    /// One control period: the saturated output for setpoint `r`,
    /// measurement `y`, period `dt` (s) and feedforward `u_ff` (output
    /// units, e.g. the gravity torque; it is inside the saturation).
    pub fn update(&mut self, r: T, y: T, dt: T, u_ff: T) -> T {
        let g = self.gains;
        let e = r - y;
        if !(dt.is_finite() && dt > T::ZERO) {
            return (g.kp * e + self.integral + u_ff).clamp_to(g.u_min, g.u_max);
        }
        self.deriv = match self.prev {
            Some(p) => (g.tau_f * self.deriv + (y - p)) / (g.tau_f + dt),
            None => T::ZERO,
        };
        self.prev = Some(y);
        let v = g.kp * e + self.integral - g.kd * self.deriv + u_ff;
        let u = v.clamp_to(g.u_min, g.u_max);
        match g.anti_windup {
            AntiWindup::None => self.integral += g.ki * e * dt,
            AntiWindup::Clamping => {
                let into_limit = (v > g.u_max && e > T::ZERO) || (v < g.u_min && e < T::ZERO);
                if !into_limit {
                    self.integral += g.ki * e * dt;
                }
            }
            AntiWindup::BackCalculation { tt } => {
                self.integral += g.ki * e * dt + (u - v) * dt / tt;
            }
        }
        u
    }
}
