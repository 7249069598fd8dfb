//! Applying a [`Config`]'s overrides (precisions, outputs, runtime
//! parameters, module name) to a loaded model.

use super::error::{ConfigProblem, Problem};
use super::outputs::{Dynamics, OutputSet};
use super::Config;
use model_dsl::names::did_you_mean;
use model_dsl::{FrameId, Model, Precision};
use std::path::Path;

/// Apply the overrides of `cfg` to a loaded model; returns the header lines that
/// record them.
pub(super) fn apply(cfg: &Config, model: &mut Model, path: &Path) -> Result<Vec<String>, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut notes = Vec::new();
    let shown = path.display().to_string();
    if let Some(p) = &cfg.precisions {
        let mut v = p.value.clone();
        v.sort();
        v.dedup();
        model.precisions = v;
        let names: Vec<&str> = model
            .precisions
            .iter()
            .map(|p| match p {
                Precision::F32 => "f32",
                Precision::F64 => "f64",
            })
            .collect();
        notes.push(format!("build.rs override: precisions = [{}]", names.join(", ")));
    }
    if !cfg.runtime.is_empty() {
        let mut made = Vec::new();
        for r in &cfg.runtime {
            match model.params.iter_mut().find(|p| p.name == r.value) {
                Some(p) => {
                    p.runtime = true;
                    if !made.contains(&r.value) {
                        made.push(r.value.clone());
                    }
                }
                None => {
                    let names: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
                    let mut notes = Vec::new();
                    if let Some(s) = did_you_mean(&r.value, names.iter().copied()) {
                        notes.push(format!("help: {s}"));
                    }
                    notes.push(if names.is_empty() {
                        format!("note: `{shown}` has no [params]")
                    } else {
                        format!("note: parameters of `{shown}`: {}", names.join(", "))
                    });
                    problems.push(Problem::from(ConfigProblem {
                        message: format!("unknown parameter `{}` in `Config::runtime_params`", r.value),
                        at: Some(r.at),
                        notes,
                    }));
                }
            }
        }
        notes.push(format!("build.rs override: runtime parameters {}", made.join(", ")));
    }
    if let Some(o) = &cfg.outputs {
        let mut outputs = model_dsl::Outputs::default();
        let frames: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
        let mut lookup = |list: &[String], key: &str, into: &mut Vec<FrameId>| {
            for name in list {
                match model.frame_by_name(name) {
                    Some(id) if !into.contains(&id) => into.push(id),
                    Some(_) => {}
                    None => {
                        let mut notes = Vec::new();
                        if let Some(s) = did_you_mean(name, frames.iter().copied()) {
                            notes.push(format!("help: {s}"));
                        }
                        notes.push(format!("note: frames of `{shown}`: {}", frames.join(", ")));
                        problems.push(Problem::from(ConfigProblem {
                            message: format!("unknown frame `{name}` in `OutputSet::{key}`"),
                            at: Some(o.at),
                            notes,
                        }));
                    }
                }
            }
        };
        lookup(&o.value.fk, "fk", &mut outputs.fk);
        lookup(&o.value.jacobian, "jacobian", &mut outputs.jacobian);
        lookup(&o.value.static_force, "static_force", &mut outputs.static_force);
        lookup(
            &o.value.jacobian_derivative,
            "jacobian_derivative",
            &mut outputs.jacobian_derivative,
        );
        for d in &o.value.dynamics {
            match d {
                Dynamics::MassMatrix => outputs.mass_matrix = true,
                Dynamics::Coriolis => outputs.coriolis = true,
                Dynamics::Christoffel => outputs.christoffel = true,
                Dynamics::Gravity => outputs.gravity = true,
                Dynamics::InverseDynamics => outputs.inverse_dynamics = true,
                Dynamics::ForwardDynamics => outputs.forward_dynamics = true,
                Dynamics::Energy => outputs.energy = true,
                Dynamics::InverseDynamicsDerivatives => outputs.inverse_dynamics_derivatives = true,
                Dynamics::ForwardDynamicsDerivatives => outputs.forward_dynamics_derivatives = true,
                Dynamics::MassMatrixInverse => outputs.mass_matrix_inverse = true,
                Dynamics::MassMatrixDerivative => outputs.mass_matrix_derivative = true,
                Dynamics::Regressor => outputs.regressor = true,
                Dynamics::MassCoriolisGravity => outputs.mass_coriolis_gravity = true,
                Dynamics::MassCoriolisMatrixGravity => outputs.mass_coriolis_matrix_gravity = true,
                Dynamics::InverseDynamicsDqDqd => outputs.inverse_dynamics_dq_dqd = true,
                Dynamics::ForwardDynamicsDqDqd => outputs.forward_dynamics_dq_dqd = true,
            }
        }
        if !o.value.dynamics.is_empty() && !has_mass(model) {
            problems.push(Problem::from(ConfigProblem {
                message: format!("dynamics outputs need inertial data, but no frame of `{shown}` has any"),
                at: Some(o.at),
                notes: vec!["help: select kinematics outputs only, or add `inertia` to the model".into()],
            }));
        }
        model.outputs = outputs;
        notes.push(format!("build.rs override: outputs = {}", describe(&o.value)));
    }
    if let Some(m) = &cfg.module_name {
        model.module = m.value.clone();
        notes.push(format!("build.rs override: module name `{}`", m.value));
    }
    if problems.is_empty() {
        Ok(notes)
    } else {
        Err(problems)
    }
}

fn has_mass(model: &Model) -> bool {
    model
        .frames
        .iter()
        .any(|f| f.inertia.is_some() || matches!(&f.transform, model_dsl::Transform::Soft(s) if s.mass.is_some()))
}

fn describe(o: &OutputSet) -> String {
    let mut parts = Vec::new();
    for (key, list) in [
        ("fk", &o.fk),
        ("jacobian", &o.jacobian),
        ("static_force", &o.static_force),
        ("jacobian_derivative", &o.jacobian_derivative),
    ] {
        if !list.is_empty() {
            parts.push(format!("{key} [{}]", list.join(", ")));
        }
    }
    if !o.dynamics.is_empty() {
        let d: Vec<String> = o.dynamics.iter().map(|d| format!("{d:?}")).collect();
        parts.push(format!("dynamics [{}]", d.join(", ")));
    }
    parts.join("; ")
}
