//! What a build script selects instead of a model's `[outputs]` table.

/// A dynamics output (the names of the model format's `dynamics = [...]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dynamics {
    /// `mass_matrix(q)`: `D(q)`.
    MassMatrix,
    /// `coriolis_vector(q, qd)` and `coriolis_matrix(q, qd)`.
    Coriolis,
    /// `christoffel(q)`: Christoffel symbols of the first kind.
    Christoffel,
    /// `gravity(q)`: `G(q)`.
    Gravity,
    /// `inverse_dynamics(q, qd, qdd)`.
    InverseDynamics,
    /// `forward_dynamics(q, qd, tau)`.
    ForwardDynamics,
    /// `kinetic_energy(q, qd)` and `potential_energy(q)`.
    Energy,
    /// `inverse_dynamics_dq(q, qd, qdd)` and `inverse_dynamics_dqd(q, qd)`.
    InverseDynamicsDerivatives,
    /// `forward_dynamics_dq(q, qd, tau)` and `forward_dynamics_dqd(q, qd, tau)`.
    ForwardDynamicsDerivatives,
    /// `mass_matrix_inverse(q)`: `D^-1`.
    MassMatrixInverse,
    /// `mass_matrix_dot(q, qd)`: `dD/dt` along `qd`.
    MassMatrixDerivative,
    /// `regressor(q, qd, qdd)`, `standard_parameters()`, `base_regressor(q, qd, qdd)`, `base_parameters(pi)`,
    /// `energy_regressor(q, qd)`, `energy_base_regressor(q, qd)`.
    Regressor,
    /// `mass_coriolis_gravity(q, qd)`: `(D, C qd, G)` from one shared body.
    MassCoriolisGravity,
    /// `mass_coriolis_matrix_gravity(q, qd)`: `(D, C, G)`, the full Coriolis matrix, from one shared body.
    MassCoriolisMatrixGravity,
    /// `inverse_dynamics_dq_dqd(q, qd, qdd)`: `(d tau / dq, d tau / dqd)` from one shared body.
    InverseDynamicsDqDqd,
    /// `forward_dynamics_dq_dqd(q, qd, tau)`: `(d qdd / dq, d qdd / dqd)` from one shared body.
    ForwardDynamicsDqDqd,
}

impl Dynamics {
    /// The basic dynamics outputs (what `dynamics = "all"` means; the
    /// derivative outputs are asked for by name).
    pub const ALL: [Dynamics; 7] = [
        Dynamics::MassMatrix,
        Dynamics::Coriolis,
        Dynamics::Christoffel,
        Dynamics::Gravity,
        Dynamics::InverseDynamics,
        Dynamics::ForwardDynamics,
        Dynamics::Energy,
    ];
}

/// Which kernels to generate, replacing a model's `[outputs]` table
/// (see [`Config::outputs`](crate::Config::outputs)). Frames are named as in the model file and
/// checked against it when the model is compiled.
///
/// ```
/// use codegen::{Dynamics, OutputSet};
/// let only = OutputSet::new().fk(&["link6"]).dynamics(&[Dynamics::Gravity]);
/// assert!(!only.is_empty());
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OutputSet {
    pub(super) fk: Vec<String>,
    pub(super) jacobian: Vec<String>,
    pub(super) static_force: Vec<String>,
    pub(super) jacobian_derivative: Vec<String>,
    pub(super) dynamics: Vec<Dynamics>,
}

impl OutputSet {
    /// Nothing selected yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add forward-kinematics outputs `fk_<frame>` (4x4 pose in the base frame).
    pub fn fk(mut self, frames: &[&str]) -> Self {
        self.fk.extend(frames.iter().map(|s| s.to_string()));
        self
    }

    /// Add geometric Jacobians `jacobian_<frame>`.
    pub fn jacobian(mut self, frames: &[&str]) -> Self {
        self.jacobian.extend(frames.iter().map(|s| s.to_string()));
        self
    }

    /// Add static force maps `static_force_<frame>` (`tau = J^T F`).
    pub fn static_force(mut self, frames: &[&str]) -> Self {
        self.static_force.extend(frames.iter().map(|s| s.to_string()));
        self
    }

    /// Add Jacobian time derivatives `jdot_<frame>` and `jdot_qd_<frame>`.
    pub fn jacobian_derivative(mut self, frames: &[&str]) -> Self {
        self.jacobian_derivative.extend(frames.iter().map(|s| s.to_string()));
        self
    }

    /// Add dynamics outputs.
    pub fn dynamics(mut self, which: &[Dynamics]) -> Self {
        self.dynamics.extend_from_slice(which);
        self.dynamics.sort();
        self.dynamics.dedup();
        self
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.fk.is_empty()
            && self.jacobian.is_empty()
            && self.static_force.is_empty()
            && self.jacobian_derivative.is_empty()
            && self.dynamics.is_empty()
    }
}
