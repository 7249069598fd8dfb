//! What a build script selects instead of a model's `[outputs]` table.

use model_dsl::catalogue::DynamicsSet;
pub use model_dsl::catalogue::{Dynamics, FrameOutput};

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
    /// The frames of each per-frame output, in [`FrameOutput::EVERY`]'s order.
    frames: [Vec<String>; FrameOutput::EVERY.len()],
    pub(super) dynamics: DynamicsSet,
}

impl OutputSet {
    /// Nothing selected yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add forward-kinematics outputs `fk_<frame>` (4x4 pose in the base frame).
    pub fn fk(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::Fk, frames)
    }

    /// Add geometric Jacobians `jacobian_<frame>`.
    pub fn jacobian(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::Jacobian, frames)
    }

    /// Add static force maps `static_force_<frame>` (`tau = J^T F`).
    pub fn static_force(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::StaticForce, frames)
    }

    /// Add Jacobian time derivatives `jdot_<frame>` and `jdot_qd_<frame>`.
    pub fn jacobian_derivative(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::JacobianDerivative, frames)
    }

    /// Add closed-form inverse kinematics `ik_<frame>` (`ik_closed_form`:
    /// a frame the front end finds a closed form for).
    pub fn ik_closed_form(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::IkClosedForm, frames)
    }

    /// Add numeric full-pose inverse kinematics `ik_<frame>` (`ik_numeric`;
    /// brings the frame's `fk_` and `jacobian_`, and needs `modelc-runtime`).
    pub fn ik_numeric(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::IkNumeric, frames)
    }

    /// Add tendon tension maps `tensions_<frame>` (`tensions`: a model with
    /// tendons).
    pub fn tensions(self, frames: &[&str]) -> Self {
        self.frames(FrameOutput::Tensions, frames)
    }

    /// Add dynamics outputs.
    pub fn dynamics(mut self, which: &[Dynamics]) -> Self {
        for &d in which {
            self.dynamics.insert(d);
        }
        self
    }

    /// Add the outputs `kind` of `frames` (what the methods above do, by
    /// the catalogue's kind).
    pub fn frames(mut self, kind: FrameOutput, frames: &[&str]) -> Self {
        add(&mut self.frames[kind as usize], frames);
        self
    }

    /// Each per-frame output's `[outputs]` key and frames, in the
    /// catalogue's order.
    pub(super) fn frame_lists(&self) -> impl Iterator<Item = (&'static str, &Vec<String>)> {
        FrameOutput::EVERY.iter().map(|k| (k.name(), &self.frames[*k as usize]))
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.frame_lists().all(|(_, l)| l.is_empty()) && self.dynamics.is_empty()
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
                array(self.dynamics.iter().map(Dynamics::name).collect())
            ));
        }
        out
    }
}
