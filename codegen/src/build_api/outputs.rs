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
    /// Every dynamics output, in the model format's order.
    pub const EVERY: [Dynamics; 16] = [
        Dynamics::MassMatrix,
        Dynamics::Coriolis,
        Dynamics::Christoffel,
        Dynamics::Gravity,
        Dynamics::InverseDynamics,
        Dynamics::ForwardDynamics,
        Dynamics::Energy,
        Dynamics::InverseDynamicsDerivatives,
        Dynamics::ForwardDynamicsDerivatives,
        Dynamics::MassMatrixInverse,
        Dynamics::MassMatrixDerivative,
        Dynamics::Regressor,
        Dynamics::MassCoriolisGravity,
        Dynamics::MassCoriolisMatrixGravity,
        Dynamics::InverseDynamicsDqDqd,
        Dynamics::ForwardDynamicsDqDqd,
    ];

    /// Its name in the model format's `dynamics = [...]`.
    pub fn name(self) -> &'static str {
        match self {
            Dynamics::MassMatrix => "mass_matrix",
            Dynamics::Coriolis => "coriolis",
            Dynamics::Christoffel => "christoffel",
            Dynamics::Gravity => "gravity",
            Dynamics::InverseDynamics => "inverse_dynamics",
            Dynamics::ForwardDynamics => "forward_dynamics",
            Dynamics::Energy => "energy",
            Dynamics::InverseDynamicsDerivatives => "inverse_dynamics_derivatives",
            Dynamics::ForwardDynamicsDerivatives => "forward_dynamics_derivatives",
            Dynamics::MassMatrixInverse => "mass_matrix_inverse",
            Dynamics::MassMatrixDerivative => "mass_matrix_derivative",
            Dynamics::Regressor => "regressor",
            Dynamics::MassCoriolisGravity => "mass_coriolis_gravity",
            Dynamics::MassCoriolisMatrixGravity => "mass_coriolis_matrix_gravity",
            Dynamics::InverseDynamicsDqDqd => "inverse_dynamics_dq_dqd",
            Dynamics::ForwardDynamicsDqDqd => "forward_dynamics_dq_dqd",
        }
    }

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

/// Append the frames not yet listed (a set: adding a frame twice is adding it once).
fn add(list: &mut Vec<String>, frames: &[&str]) {
    for f in frames {
        if !list.iter().any(|x| x == f) {
            list.push(f.to_string());
        }
    }
}

/// Which kernels to generate, replacing a model's `[outputs]` table
/// (see [`Config::outputs`](crate::Config::outputs)): every key of that
/// table has a method here. The set is written as an `[outputs]` table
/// ([`OutputSet::table`]) and read by the same front end as a model
/// file's own, so it is accepted or refused exactly as the model file
/// would accept or refuse that table, with the same messages. Frames are
/// named as in the model file.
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
    pub(super) ik_closed_form: Vec<String>,
    pub(super) ik_numeric: Vec<String>,
    pub(super) tensions: Vec<String>,
    pub(super) dynamics: Vec<Dynamics>,
}

impl OutputSet {
    /// Nothing selected yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add forward-kinematics outputs `fk_<frame>` (4x4 pose in the base frame).
    pub fn fk(mut self, frames: &[&str]) -> Self {
        add(&mut self.fk, frames);
        self
    }

    /// Add geometric Jacobians `jacobian_<frame>`.
    pub fn jacobian(mut self, frames: &[&str]) -> Self {
        add(&mut self.jacobian, frames);
        self
    }

    /// Add static force maps `static_force_<frame>` (`tau = J^T F`).
    pub fn static_force(mut self, frames: &[&str]) -> Self {
        add(&mut self.static_force, frames);
        self
    }

    /// Add Jacobian time derivatives `jdot_<frame>` and `jdot_qd_<frame>`.
    pub fn jacobian_derivative(mut self, frames: &[&str]) -> Self {
        add(&mut self.jacobian_derivative, frames);
        self
    }

    /// Add closed-form inverse kinematics `ik_<frame>` (`ik_closed_form`:
    /// a frame the front end finds a closed form for).
    pub fn ik_closed_form(mut self, frames: &[&str]) -> Self {
        add(&mut self.ik_closed_form, frames);
        self
    }

    /// Add numeric full-pose inverse kinematics `ik_<frame>` (`ik_numeric`;
    /// brings the frame's `fk_` and `jacobian_`, and needs `modelc-runtime`).
    pub fn ik_numeric(mut self, frames: &[&str]) -> Self {
        add(&mut self.ik_numeric, frames);
        self
    }

    /// Add tendon tension maps `tensions_<frame>` (`tensions`: a model with
    /// tendons).
    pub fn tensions(mut self, frames: &[&str]) -> Self {
        add(&mut self.tensions, frames);
        self
    }

    /// Add dynamics outputs.
    pub fn dynamics(mut self, which: &[Dynamics]) -> Self {
        self.dynamics.extend_from_slice(which);
        self.dynamics.sort();
        self.dynamics.dedup();
        self
    }

    pub(super) fn frame_lists(&self) -> [(&'static str, &Vec<String>); 7] {
        [
            ("fk", &self.fk),
            ("jacobian", &self.jacobian),
            ("static_force", &self.static_force),
            ("jacobian_derivative", &self.jacobian_derivative),
            ("ik_closed_form", &self.ik_closed_form),
            ("ik_numeric", &self.ik_numeric),
            ("tensions", &self.tensions),
        ]
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.frame_lists().iter().all(|(_, l)| l.is_empty()) && self.dynamics.is_empty()
    }

    /// The set as the body of a model file's `[outputs]` table (one
    /// `key = [...]` line per key used, names quoted and escaped as TOML
    /// strings).
    ///
    /// ```
    /// use codegen::{Dynamics, OutputSet};
    /// let t = OutputSet::new().fk(&["tip"]).dynamics(&[Dynamics::Gravity]).table();
    /// assert_eq!(t, "fk = [\"tip\"]\ndynamics = [\"gravity\"]\n");
    /// ```
    pub fn table(&self) -> String {
        let array = |names: Vec<&str>| {
            toml::Value::Array(names.into_iter().map(|n| toml::Value::String(n.to_string())).collect()).to_string()
        };
        let mut out = String::new();
        for (key, list) in self.frame_lists() {
            if !list.is_empty() {
                out.push_str(&format!(
                    "{key} = {}\n",
                    array(list.iter().map(String::as_str).collect())
                ));
            }
        }
        if !self.dynamics.is_empty() {
            out.push_str(&format!(
                "dynamics = {}\n",
                array(self.dynamics.iter().map(|d| d.name()).collect())
            ));
        }
        out
    }
}
