//! Example firmware: joint-space PD control with model-based gravity
//! compensation for a PUMA 560, as it would run on a microcontroller.
//!
//! The kernels are not in this repository's source: `build.rs` calls
//! [`codegen::Config`](../codegen/struct.Config.html) on
//! `models/puma560.toml` (f32 only; outputs `fk_link6`, `gravity`,
//! `mass_matrix`) and the result is `include!`d from `$OUT_DIR` below.
//!
//! The control law, run once per control period (1 kHz in the host test):
//!
//! ```text
//! tau = G(q) + Kp (q_ref - q) - Kd qd,    then clamped to +-tau_max
//! ```
//!
//! With exact gravity compensation and no saturation the closed loop is
//! `D(q) qdd + C(q, qd) qd + B qd + Kd qd + Kp (q - q_ref) = 0` (B: the
//! joints' viscous friction), and `V = 1/2 qd^T D qd + 1/2 e^T Kp e` has
//! `dV/dt = -qd^T (Kd + B) qd <= 0` (`D - 2C` is skew-symmetric), so the arm
//! converges to `q_ref` from rest (LaSalle). [`Gains::from_mass_matrix`]
//! picks `Kp = wn^2 diag D(q_ref)`, `Kd = 2 zeta wn diag D(q_ref)`: each
//! joint alone would be a second-order system with natural frequency `wn`
//! and damping `zeta`.
//!
//! `#![no_std]`, no heap, no `unsafe`, no indexing and no `unwrap`: nothing
//! here can panic. Only `libm` is linked.

#![no_std]
#![forbid(unsafe_code)]

/// The generated kernels of the PUMA 560 (`puma560::f32::gravity`, ...).
#[rustfmt::skip]
pub mod puma560 {
    include!(concat!(env!("OUT_DIR"), "/puma560.rs"));
}

use puma560::f32 as kernels;

/// Number of joints.
pub const N: usize = kernels::N;

/// Per-joint PD gains (N m/rad and N m s/rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub kp: [f32; N],
    pub kd: [f32; N],
}

impl Gains {
    /// Gains that give each joint, taken alone with the diagonal of the
    /// mass matrix at `q` as its inertia, natural frequency `wn` (rad/s) and
    /// damping ratio `zeta`: `kp_i = wn^2 D_ii(q)`, `kd_i = 2 zeta wn D_ii(q)`.
    pub fn from_mass_matrix(q: &[f32; N], wn: f32, zeta: f32) -> Gains {
        let d = kernels::mass_matrix(q);
        let mut g = Gains {
            kp: [0.0; N],
            kd: [0.0; N],
        };
        // the diagonal of the row-major N x N matrix: every (N + 1)-th entry
        let diagonal = d.iter().flatten().step_by(N + 1);
        for ((kp, kd), dii) in g.kp.iter_mut().zip(g.kd.iter_mut()).zip(diagonal) {
            *kp = wn * wn * dii;
            *kd = 2.0 * zeta * wn * dii;
        }
        g
    }
}

/// What one control step did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Torques written, none limited.
    Ok,
    /// Torques written, at least one clamped to its limit.
    Saturated,
    /// A joint reading was NaN or infinite: zero torques written (the
    /// caller's fault handling, e.g. brakes, takes over).
    BadInput,
}

/// Gravity-compensated PD joint controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    pub gains: Gains,
    /// Joint setpoint, rad.
    pub setpoint: [f32; N],
    /// Torque limits, N m (each >= 0).
    pub tau_max: [f32; N],
}

impl Controller {
    pub const fn new(gains: Gains, setpoint: [f32; N], tau_max: [f32; N]) -> Controller {
        Controller {
            gains,
            setpoint,
            tau_max,
        }
    }

    /// One control period: read joint angles `q` (rad) and velocities `qd`
    /// (rad/s), write joint torques into `tau` (N m).
    pub fn step(&self, q: &[f32; N], qd: &[f32; N], tau: &mut [f32; N]) -> Step {
        if !q.iter().chain(qd.iter()).all(|v| v.is_finite()) {
            *tau = [0.0; N];
            return Step::BadInput;
        }
        let g = kernels::gravity(q);
        let mut status = Step::Ok;
        let per_joint = q
            .iter()
            .zip(qd)
            .zip(&self.setpoint)
            .zip(self.gains.kp.iter().zip(&self.gains.kd))
            .zip(g.iter().zip(&self.tau_max));
        for (t, ((((q, qd), r), (kp, kd)), (g, lim))) in tau.iter_mut().zip(per_joint) {
            let u = g + kp * (r - q) - kd * qd;
            // `max`/`min`, not `clamp`: `clamp` panics when the bounds cross
            let c = u.max(-lim).min(*lim);
            if c != u {
                status = Step::Saturated;
            }
            *t = c;
        }
        status
    }

    /// Position of the tool flange (m, base frame), for telemetry.
    pub fn tool_position(q: &[f32; N]) -> [f32; 3] {
        let [[_, _, _, x], [_, _, _, y], [_, _, _, z], _] = kernels::fk_link6(q);
        [x, y, z]
    }
}
