//! `[outputs]`: which functions to generate.

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{FrameId, Outputs};
use crate::names::did_you_mean;
use crate::raw::{AllOrList, Name, RawOutputs};
use std::collections::HashMap;

pub(crate) const DYNAMICS: &[&str] = &[
    "mass_matrix",
    "coriolis",
    "christoffel",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "energy",
];

/// Outputs asked for by name in `dynamics`, not part of `"all"`: the
/// derivatives (each about `n` times the size of the kernel it
/// differentiates) and the kernels returning both partials at once, the
/// identification regressor, and the combined `M`, `C qd`, `G` kernel
/// (which repeats three kernels of `"all"`).
pub(crate) const DERIVATIVES: &[&str] = &[
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "mass_matrix_inverse",
    "mass_matrix_derivative",
    "regressor",
    "mass_coriolis_gravity",
    "mass_coriolis_matrix_gravity",
    "inverse_dynamics_dq_dqd",
    "forward_dynamics_dq_dqd",
];

fn known(name: &str) -> bool {
    DYNAMICS.contains(&name) || DERIVATIVES.contains(&name)
}

fn all_names() -> impl Iterator<Item = &'static str> {
    DYNAMICS.iter().chain(DERIVATIVES).copied()
}

fn frames(cx: &mut Ctx, key: &str, list: &Option<Vec<Name>>, ids: &HashMap<String, Option<FrameId>>) -> Vec<FrameId> {
    let mut out = Vec::new();
    let mut seen: HashMap<&str, std::ops::Range<usize>> = HashMap::new();
    for n in list.iter().flatten() {
        let name = n.get_ref().as_str();
        if let Some(prev) = seen.get(name) {
            cx.push(
                Diag::new(format!("frame `{name}` is listed twice in `{key}`"))
                    .at(n.span(), "listed again")
                    .also(prev.clone(), "first listed here"),
            );
            continue;
        }
        seen.insert(name, n.span());
        match ids.get(name) {
            Some(Some(id)) => out.push(*id),
            Some(None) => {} // the frame has errors, already reported
            None => {
                let hint = did_you_mean(name, ids.keys().map(String::as_str));
                cx.push(
                    Diag::new(format!("unknown frame `{name}` in `{key}`"))
                        .at(n.span(), "no frame has this name")
                        .help(hint.unwrap_or_else(|| "list names of [[frame]]s or of chain rows' `frame`".into())),
                );
            }
        }
    }
    out
}

/// An output that needs a degree of freedom, asked of a model without one.
fn no_dofs(key: &str, at: std::ops::Range<usize>) -> Diag {
    Diag::new(format!("`{key}` needs a degree of freedom, but the model has none"))
        .at(at, "requested here")
        .note("the model has no joints, or every joint is coupled (its coupling resolves to a constant)")
        .help(format!(
            "remove `{key}` (forward kinematics `fk` of a fixed model is fine), or add an independent joint"
        ))
}

pub(crate) fn lower(
    cx: &mut Ctx,
    raw: Option<&RawOutputs>,
    ids: &HashMap<String, Option<FrameId>>,
    mass_written: bool,
    elastic_written: bool,
    not_rigid: bool,
    dofs: Option<usize>,
) -> Outputs {
    let mut o = Outputs::default();
    let Some(r) = raw else { return o };
    o.fk = frames(cx, "fk", &r.fk, ids);
    o.jacobian = frames(cx, "jacobian", &r.jacobian, ids);
    o.static_force = frames(cx, "static_force", &r.static_force, ids);
    o.jacobian_derivative = frames(cx, "jacobian_derivative", &r.jacobian_derivative, ids);
    // `jdot_<qd_x>` would be `jdot_qd_<x>`
    let listed: Vec<&Name> = r.jacobian_derivative.iter().flatten().collect();
    for n in &listed {
        let name = n.get_ref().as_str();
        if let Some(other) = listed.iter().find(|m| m.get_ref().as_str() == format!("qd_{name}")) {
            cx.push(
                Diag::new(format!(
                    "frames `{name}` and `qd_{name}` in `jacobian_derivative` would both give a kernel `jdot_qd_{name}`"
                ))
                .at(other.span(), "its `jdot_` kernel is the other's `jdot_qd_`")
                .also(n.span(), "listed here")
                .help(format!("rename frame `qd_{name}`")),
            );
        }
    }
    o.ik_closed_form = frames(cx, "ik_closed_form", &r.ik_closed_form, ids);
    o.ik_numeric = frames(cx, "ik_numeric", &r.ik_numeric, ids);
    // both would be `ik_<frame>`
    for n in r.ik_numeric.iter().flatten() {
        let name = n.get_ref().as_str();
        if let Some(other) = r.ik_closed_form.iter().flatten().find(|m| m.get_ref().as_str() == name) {
            cx.push(
                Diag::new(format!(
                    "frame `{name}` is listed in both `ik_closed_form` and `ik_numeric`, which would both give a function `ik_{name}`"
                ))
                .at(n.span(), "listed in `ik_numeric`")
                .also(other.span(), "listed in `ik_closed_form`")
                .help("list the frame in one of them"),
            );
        }
    }
    // the numeric IK calls the frame's FK and Jacobian
    for &f in &o.ik_numeric {
        if !o.fk.contains(&f) {
            o.fk.push(f);
        }
        if !o.jacobian.contains(&f) {
            o.jacobian.push(f);
        }
    }
    o.tensions = frames(cx, "tensions", &r.tensions, ids);
    if dofs == Some(0) {
        for (key, list) in [
            ("jacobian", &r.jacobian),
            ("static_force", &r.static_force),
            ("jacobian_derivative", &r.jacobian_derivative),
            ("ik_numeric", &r.ik_numeric),
            ("tensions", &r.tensions),
        ] {
            if let Some(first) = list.as_ref().and_then(|l| l.first()) {
                cx.push(no_dofs(key, first.span()));
            }
        }
        if let Some(dy) = &r.dynamics {
            cx.push(no_dofs("dynamics", dy.span()));
        }
        return o;
    }
    let Some(dy) = &r.dynamics else { return o };
    let chosen: Vec<&str> = match dy.get_ref() {
        AllOrList::All(s) if s == "all" => DYNAMICS.to_vec(),
        AllOrList::All(s) => {
            cx.push(
                Diag::new(format!("`dynamics` must be \"all\" or a list, found `{s}`"))
                    .at(dy.span(), "expected \"all\" or [..]")
                    .help_opt(did_you_mean(s, DYNAMICS.iter().copied().chain(["all"])))
                    .note(format!("dynamics outputs: {}", DYNAMICS.join(", "))),
            );
            return o;
        }
        AllOrList::List(items) => {
            let mut v = Vec::new();
            for it in items {
                let name = it.get_ref().as_str();
                if v.contains(&name) {
                    cx.push(Diag::new(format!("`{name}` is listed twice in `dynamics`")).at(it.span(), "listed again"));
                } else if name == "all" {
                    // the basic outputs, beside derivatives named in the list
                    for d in DYNAMICS {
                        if !v.contains(d) {
                            v.push(d);
                        }
                    }
                } else if known(name) {
                    v.push(name);
                } else {
                    cx.push(
                        Diag::new(format!("unknown dynamics output `{name}`"))
                            .at(it.span(), "not a dynamics output")
                            .help_opt(did_you_mean(name, all_names()))
                            .note(format!(
                                "dynamics outputs: {}; by name only, not in \"all\": {}",
                                DYNAMICS.join(", "),
                                DERIVATIVES.join(", ")
                            )),
                    );
                }
            }
            v
        }
    };
    for c in &chosen {
        match *c {
            "mass_matrix" => o.mass_matrix = true,
            "coriolis" => o.coriolis = true,
            "christoffel" => o.christoffel = true,
            "gravity" => o.gravity = true,
            "inverse_dynamics" => o.inverse_dynamics = true,
            "forward_dynamics" => o.forward_dynamics = true,
            "inverse_dynamics_derivatives" => o.inverse_dynamics_derivatives = true,
            "forward_dynamics_derivatives" => o.forward_dynamics_derivatives = true,
            "mass_matrix_inverse" => o.mass_matrix_inverse = true,
            "mass_matrix_derivative" => o.mass_matrix_derivative = true,
            "regressor" => o.regressor = true,
            "mass_coriolis_gravity" => o.mass_coriolis_gravity = true,
            "mass_coriolis_matrix_gravity" => o.mass_coriolis_matrix_gravity = true,
            "inverse_dynamics_dq_dqd" => o.inverse_dynamics_dq_dqd = true,
            "forward_dynamics_dq_dqd" => o.forward_dynamics_dq_dqd = true,
            _ => o.energy = true,
        }
    }
    if o.regressor && not_rigid {
        cx.push(
            Diag::new("`regressor` covers rigid bodies and joint drives, but this model has soft segments or energy terms")
                .at(dy.span(), "requested here")
                .note("a soft segment's lumped masses move within it, and elastic forces and `[lagrangian]` energies are not inertial parameters, so `tau = Y pi` would not hold")
                .help("remove `regressor` from `dynamics`"),
        );
    }
    let needs_mass: Vec<&str> = chosen
        .iter()
        .copied()
        .filter(|c| !matches!(*c, "gravity" | "energy"))
        .collect();
    if !mass_written && elastic_written && !needs_mass.is_empty() {
        cx.push(
            Diag::new(format!(
                "{} need inertial data; without mass only `gravity` and `energy` (the elastic forces and energy) \
                 have a meaning",
                needs_mass
                    .iter()
                    .map(|c| format!("`{c}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .at(dy.span(), "requested here")
            .help("add `mass` to the soft segments (or `inertia` to frames), or ask for `dynamics = [\"gravity\"]`"),
        );
    } else if !chosen.is_empty() && !mass_written && !elastic_written {
        cx.push(
            Diag::new("dynamics outputs need inertial data, but no frame has any")
                .at(dy.span(), "requested here")
                .help("add `inertia = { mass = ..., com = [...], ixx = ..., iyy = ..., izz = ... }` to the moving frames, or remove `dynamics`"),
        );
    }
    o
}

/// Refuse `ik_numeric` of a frame that no coordinate moves: its Jacobian
/// is zero, so the iteration could only run to its cap.
pub(crate) fn unmoved_ik_frames(
    cx: &mut Ctx,
    raw: Option<&RawOutputs>,
    ids: &HashMap<String, Option<FrameId>>,
    frames: &[crate::ir::Frame],
) {
    let Some(r) = raw else { return };
    for n in r.ik_numeric.iter().flatten() {
        let Some(Some(f)) = ids.get(n.get_ref().as_str()) else {
            continue;
        };
        let mut at = Some(*f);
        let mut moved = false;
        while let Some(k) = at {
            let Some(frame) = frames.get(k.0) else { break };
            moved |= frame.transform.mentions_joint();
            at = frame.parent;
        }
        if !moved {
            cx.push(
                Diag::new(format!("no coordinate moves frame `{}`, so it has no numeric IK", n.get_ref()))
                    .at(n.span(), "fixed to `base`")
                    .help("list a frame that some joint moves, or remove it from `ik_numeric` (its pose is constant: `fk` gives it)"),
            );
        }
    }
}
