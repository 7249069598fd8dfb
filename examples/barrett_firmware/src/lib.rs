//! Example firmware for one finger of the Barrett BH8-282 hand: the flexion
//! motor of finger 1 under motor-space PID with gravity compensation,
//! following a cubic trajectory, across the TorqueSwitch breakaway.
//!
//! Kernels: the committed motor-coordinate modules
//! `generated::barrett_bh282_motors::f32` (every TorqueSwitch engaged) and
//! `generated::barrett_bh282_motors_broken::f32` (broken away, the inner
//! angle at breakaway a runtime parameter), whose coordinates are the motor
//! angles `m1, m2, m3, m4` (flexion of fingers 1, 2, 3, spread; see
//! `models/barrett_bh282_motors.toml`); trajectories and the PID from
//! `modelc-runtime`. `#![no_std]`, no heap, no `unsafe`, no indexing
//! (arrays are destructured), nothing that panics.
//!
//! # Motor coordinates and the two regimes
//!
//! The motor angle `m` (rad, at the motor shaft) drives the inner joint
//! through a reduction `G` and the outer joint at a third of the inner's
//! rate. Until the inner link is stopped by contact (coupled regime):
//!
//! ```text
//! J11 = m / G,    J12 = m / (3 G),          S = dq/dm = [1/G, 1/(3G)]
//! ```
//!
//! When the inner link is stopped, at motor angle `m_b`, the TorqueSwitch
//! breaks away: the inner joint stays at `m_b / G` and the motor keeps
//! driving the outer joint at the same rate (broken-away regime):
//!
//! ```text
//! J11 = m_b / G,  J12 = m / (3 G),          S = [0, 1/(3G)]
//! ```
//!
//! The joint angles agree at `m = m_b` (continuity of the map); the inner
//! joint's rate drops to zero there. On the motor side the dynamics are
//! `I_m(q) m'' + S^T (C(q, q') q' + G(q)) + b m' = tau_m` with the
//! reflected inertia `I_m = J_m + S^T D(q) S` (`D` the 7 x 7 mass matrix of
//! the joint-space model): the link inertias reach the motor divided by
//! `G^2`. The generated motor-coordinate kernels are exactly these
//! reflections (the coupling is in the model file), so [`motor_inertia`]
//! and [`motor_gravity`] read them off those kernels.
//!
//! What the loop calls in each regime: the same [`Finger::step`], told the
//! regime (the breakaway state is an input, as the hand's controller knows
//! it from the TorqueSwitch); it evaluates [`joints`] and
//! [`motor_gravity`] for that regime, so gravity compensation covers the
//! links that still move with the motor.
//!
//! The drive constants ([`GEAR`], [`MOTOR_INERTIA`], [`MOTOR_VISCOUS`]) are
//! ASSUMED round values of the order of a small geared DC motor, not Barrett
//! data: replace them with the drive's datasheet values (in the model files
//! too: the generated kernels hold the files' values; this crate's tests
//! compare the kernels' motor-side inertia and gravity with the 7-joint
//! model reflected through these constants).

#![no_std]
#![forbid(unsafe_code)]

use generated::barrett_bh282_motors::f32 as coupled;
use generated::barrett_bh282_motors_broken::f32 as broken;
use modelc_runtime::{AntiWindup, Cubic, Pid, PidGains, Profile};

/// Motor-to-inner-joint reduction `G` (assumed; `G` in the model files).
pub const GEAR: f32 = 125.0;
/// Spread motor reduction (assumed; `Gs` in the model files).
pub const SPREAD_GEAR: f32 = 125.0;
/// Motor rotor inertia `J_m` (kg m^2, assumed).
pub const MOTOR_INERTIA: f32 = 2.0e-6;
/// Motor viscous friction `b` (N m s/rad, assumed).
pub const MOTOR_VISCOUS: f32 = 1.0e-5;
/// Outer joint turns per inner joint turn while coupled (the nominal 1/3).
pub const OUTER_RATIO: f32 = 1.0 / 3.0;
/// Largest motor torque (N m, assumed).
pub const TORQUE_LIMIT: f32 = 0.05;

/// The TorqueSwitch state of the finger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regime {
    /// Inner and outer joints follow the motor.
    Coupled,
    /// The inner link was stopped at motor angle `motor` (rad); only the
    /// outer joint follows the motor.
    BrokenAway {
        /// The motor angle at breakaway (rad).
        motor: f32,
    },
}

/// `(J11, J12)` for motor angle `m` in `regime`.
pub fn joints(m: f32, regime: Regime) -> (f32, f32) {
    let outer = m * OUTER_RATIO / GEAR;
    match regime {
        Regime::Coupled => (m / GEAR, outer),
        Regime::BrokenAway { motor } => (motor / GEAR, outer),
    }
}

/// `S = d(J11, J12)/dm` in `regime`.
pub fn rates(regime: Regime) -> (f32, f32) {
    match regime {
        Regime::Coupled => (1.0 / GEAR, OUTER_RATIO / GEAR),
        Regime::BrokenAway { .. } => (0.0, OUTER_RATIO / GEAR),
    }
}

/// The 7 joint angles with finger 1 at motor angle `m`, the spread at
/// `spread` and the other fingers open.
pub fn q7(m: f32, regime: Regime, spread: f32) -> [f32; 7] {
    let (j11, j12) = joints(m, regime);
    [spread, j11, j12, 0.0, 0.0, 0.0, 0.0]
}

/// The motor angles `(m1, m2, m3, m4)` with finger 1's motor at `m`, the
/// spread joint at `spread` (rad) and the other fingers open.
pub fn motors(m: f32, spread: f32) -> [f32; 4] {
    [m, 0.0, 0.0, spread * SPREAD_GEAR]
}

/// The broken-away model's parameters: finger 1's inner angle at breakaway
/// `motor / G`, the other (open) fingers' inner angles 0, so that their
/// joints are where the coupled model puts them.
pub fn broken_params(motor: f32) -> broken::Params {
    broken::Params {
        j11_break: motor / GEAR,
        j21_break: 0.0,
        j31_break: 0.0,
    }
}

/// Gravity at the motor, `S^T G(q)` (N m): finger 1's entry of the
/// generated motor-coordinate gravity of `regime`.
pub fn motor_gravity(m: f32, regime: Regime, spread: f32) -> f32 {
    let [g1, ..] = match regime {
        Regime::Coupled => coupled::gravity(&motors(m, spread)),
        Regime::BrokenAway { motor } => broken::gravity(&motors(m, spread), &broken_params(motor)),
    };
    g1
}

/// The reflected inertia `J_m + S^T D(q) S` (kg m^2): finger 1's diagonal
/// entry of the generated motor-coordinate mass matrix of `regime` (the
/// model files put `J_m` on the motor coordinates).
pub fn motor_inertia(m: f32, regime: Regime, spread: f32) -> f32 {
    let [[i11, ..], ..] = match regime {
        Regime::Coupled => coupled::mass_matrix(&motors(m, spread)),
        Regime::BrokenAway { motor } => broken::mass_matrix(&motors(m, spread), &broken_params(motor)),
    };
    i11
}

/// PID gains placing the three closed-loop poles of
/// `I s^3 + (kd + b) s^2 + kp s + ki` at `-w` (a triple pole): `kd = 3 I w
/// - b`, `kp = 3 I w^2`, `ki = I w^3`, with `I` the reflected inertia.
pub fn pole_placement(inertia: f32, w: f32) -> PidGains<f32> {
    PidGains {
        kp: 3.0 * inertia * w * w,
        ki: inertia * w * w * w,
        kd: 3.0 * inertia * w - MOTOR_VISCOUS,
        tau_f: 0.1 / w,
        u_min: -TORQUE_LIMIT,
        u_max: TORQUE_LIMIT,
        anti_windup: AntiWindup::Clamping,
    }
}

/// The finger controller: a cubic motor trajectory, a PID on the motor
/// angle and gravity compensation as feedforward.
#[derive(Clone, Copy, Debug)]
pub struct Finger {
    /// The motor reference.
    pub reference: Cubic<f32>,
    /// The motor PID.
    pub pid: Pid<f32>,
    /// The (held) spread angle (rad).
    pub spread: f32,
}

impl Finger {
    /// A move of the motor from `m0` to `m1` in `duration` s with gains
    /// placing the poles at `-w` for the inertia at `m0`; `None` for a
    /// meaningless duration or gains.
    pub fn new(m0: f32, m1: f32, duration: f32, w: f32, spread: f32) -> Option<Finger> {
        let inertia = motor_inertia(m0, Regime::Coupled, spread);
        Some(Finger {
            reference: Cubic::new(m0, m1, duration)?,
            pid: Pid::new(pole_placement(inertia, w))?,
            spread,
        })
    }

    /// One control period at time `t` (s): the motor torque (N m) for the
    /// measured motor angle `m` in `regime`.
    pub fn step(&mut self, t: f32, dt: f32, m: f32, regime: Regime) -> f32 {
        let r = self.reference.sample(t).pos;
        let g = motor_gravity(m, regime, self.spread);
        self.pid.update(r, m, dt, g)
    }
}
