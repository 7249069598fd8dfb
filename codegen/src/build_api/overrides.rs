//! A [`Config`]'s overrides: the outputs and precisions, which the front
//! end reads in place of the file's own keys ([`front_end`]), and the
//! runtime parameters, trigonometry provider and module name, applied to
//! the model it loaded ([`apply`]).

use super::error::{ConfigProblem, Problem};
use super::outputs::{Dynamics, OutputSet};
use super::Config;
use model_dsl::names::did_you_mean;
use model_dsl::Model;
use std::path::Path;

/// The overrides of `cfg` that the front end validates, as the file's own
/// keys: the outputs (written as an `[outputs]` table, see
/// [`model_dsl::Overrides`]) and the precisions (which decide, for one,
/// whether constants must fit in f32).
pub(super) fn front_end(cfg: &Config) -> model_dsl::Overrides {
    let mut ov = model_dsl::Overrides::new();
    if let Some(o) = &cfg.outputs {
        let origin = format!("Config::outputs at {}:{}:{}", o.at.file(), o.at.line(), o.at.column());
        ov = ov.outputs(&o.value.table(), &origin);
    }
    if let Some(p) = &cfg.precisions {
        ov = ov.precisions(&p.value);
    }
    ov
}

/// Apply the other overrides of `cfg` to a model loaded with
/// [`front_end`]'s; returns the header lines that record them all.
pub(super) fn apply(cfg: &Config, model: &mut Model, path: &Path) -> Result<Vec<String>, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut notes = Vec::new();
    let shown = path.display().to_string();
    if cfg.precisions.is_some() {
        // set by the front end (see `front_end`); recorded here
        let names: Vec<&str> = model.precisions.iter().map(|p| p.name()).collect();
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
        notes.push(format!("build.rs override: outputs = {}", describe(&o.value)));
    }
    if let Some(t) = &cfg.trig {
        match model_dsl::trig::parse_trig(&t.value) {
            Ok(v) => {
                notes.push(format!("build.rs override: trig = \"{}\"", v.name()));
                model.trig = v;
            }
            Err(why) => problems.push(Problem::from(ConfigProblem {
                message: model_dsl::trig::trig_message(&t.value, &why),
                at: Some(t.at),
                notes: vec![format!("help: {}", model_dsl::trig::TRIG_HELP)],
            })),
        }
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

fn describe(o: &OutputSet) -> String {
    let mut parts = Vec::new();
    for (key, list) in o.frame_lists() {
        if !list.is_empty() {
            parts.push(format!("{key} [{}]", list.join(", ")));
        }
    }
    if !o.dynamics.is_empty() {
        let d: Vec<&str> = o.dynamics.iter().map(Dynamics::name).collect();
        parts.push(format!("dynamics [{}]", d.join(", ")));
    }
    parts.join("; ")
}
