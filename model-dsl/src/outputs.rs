//! `[outputs]`: which functions to generate.

use crate::catalogue::{Dynamics, FrameOutput, Need};
use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{FrameId, Outputs};
use crate::names::did_you_mean;
use crate::raw::{AllOrList, Name, RawOutputs};
use std::collections::HashMap;

/// The names of the basic dynamics outputs (what `"all"` means).
fn basic_names() -> Vec<&'static str> {
    Dynamics::all().map(Dynamics::name).collect()
}

/// The names of the outputs asked for by name only.
fn by_name_only() -> Vec<&'static str> {
    Dynamics::EVERY
        .iter()
        .filter(|d| !d.in_all())
        .map(|d| d.name())
        .collect()
}

fn all_names() -> impl Iterator<Item = &'static str> {
    Dynamics::EVERY.iter().map(|d| d.name())
}

fn frames(cx: &mut Ctx, kind: FrameOutput, r: &RawOutputs, ids: &HashMap<String, Option<FrameId>>) -> Vec<FrameId> {
    let key = kind.name();
    let list = r.frame_list(kind);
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
            Some(Some(id)) => {
                out.push(*id);
                cx.output_spans.push((kind, *id, n.span()));
            }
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
    // every per-frame key of the catalogue, in its order
    for kind in FrameOutput::EVERY {
        *o.frames_mut(kind) = frames(cx, kind, r, ids);
    }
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
    if dofs == Some(0) {
        for kind in FrameOutput::EVERY {
            if !kind.row().needs.contains(&Need::Coordinate) {
                continue;
            }
            if let Some(first) = r.frame_list(kind).as_ref().and_then(|l| l.first()) {
                cx.push(no_dofs(kind.name(), first.span()));
            }
        }
        if let Some(dy) = &r.dynamics {
            cx.push(no_dofs("dynamics", dy.span()));
        }
        return o;
    }
    let Some(dy) = &r.dynamics else { return o };
    let chosen: Vec<Dynamics> = match dy.get_ref() {
        AllOrList::All(s) if s == "all" => Dynamics::all().collect(),
        AllOrList::All(s) => {
            cx.push(
                Diag::new(format!("`dynamics` must be \"all\" or a list, found `{s}`"))
                    .at(dy.span(), "expected \"all\" or [..]")
                    .help_opt(did_you_mean(s, Dynamics::all().map(Dynamics::name).chain(["all"])))
                    .note(format!("dynamics outputs: {}", basic_names().join(", "))),
            );
            return o;
        }
        AllOrList::List(items) => {
            let mut v: Vec<Dynamics> = Vec::new();
            for it in items {
                let name = it.get_ref().as_str();
                if name == "all" {
                    // the basic outputs, beside derivatives named in the list
                    for d in Dynamics::all() {
                        if !v.contains(&d) {
                            v.push(d);
                        }
                    }
                } else if let Some(d) = Dynamics::from_name(name) {
                    if v.contains(&d) {
                        cx.push(
                            Diag::new(format!("`{name}` is listed twice in `dynamics`")).at(it.span(), "listed again"),
                        );
                    } else {
                        v.push(d);
                    }
                } else {
                    cx.push(
                        Diag::new(format!("unknown dynamics output `{name}`"))
                            .at(it.span(), "not a dynamics output")
                            .help_opt(did_you_mean(name, all_names()))
                            .note(format!(
                                "dynamics outputs: {}; by name only, not in \"all\": {}",
                                basic_names().join(", "),
                                by_name_only().join(", ")
                            )),
                    );
                }
            }
            v
        }
    };
    o.dynamics = chosen.iter().copied().collect();
    // what each asks of the model, by the catalogue's rows
    let mut needs_inertia = Vec::new();
    for d in &chosen {
        for need in d.row().needs {
            match need {
                // checked above, for the whole `dynamics` key
                Need::Coordinate => {}
                Need::Inertia => needs_inertia.push(d.name()),
                Need::InertiaOrElastic => {}
                Need::RigidOnly => {
                    if not_rigid {
                        cx.push(
                            Diag::new(format!(
                                "`{}` covers rigid bodies and joint drives, but this model has soft segments or energy terms",
                                d.name()
                            ))
                            .at(dy.span(), "requested here")
                            .note("a soft segment's lumped masses move within it, and elastic forces and `[lagrangian]` energies are not inertial parameters, so `tau = Y pi` would not hold")
                            .help(format!("remove `{}` from `dynamics`", d.name())),
                        );
                    }
                }
                // per-frame needs, checked by their own passes
                Need::Tendons | Need::ClosedForm | Need::MovedFrame => {}
                // checked where the mass matrix is derived
                Need::InvertibleMass => {}
            }
        }
    }
    if !mass_written && elastic_written && !needs_inertia.is_empty() {
        cx.push(
            Diag::new(format!(
                "{} need inertial data; without mass only `gravity` and `energy` (the elastic forces and energy) \
                 have a meaning",
                needs_inertia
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
