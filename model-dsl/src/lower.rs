//! The validation pass: raw file -> [`Model`], collecting every error.

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{AngleUnit, Expr, LengthUnit, Model, Precision, Units};
use crate::names::{
    control_character, describe_char, did_you_mean, ident, module_name, module_name_problem, rate_ident, rename_hint,
};
use crate::numeric::Field;
use crate::raw::{Checked, RawFile, RawModel, Spanned};
use crate::units::FieldKind;
use crate::Trig;
use std::collections::HashMap;

fn units(cx_diags: &mut Vec<Diag>, m: &RawModel) -> Units {
    let mut u = Units {
        length: LengthUnit::M,
        angle: AngleUnit::Rad,
    };
    let Some(raw) = &m.units else { return u };
    if let Some(l) = &raw.length {
        match l.get_ref().as_str() {
            "m" => u.length = LengthUnit::M,
            "mm" => u.length = LengthUnit::Mm,
            other => cx_diags.push(
                Diag::new(format!("unknown default length unit `{other}`"))
                    .at(l.span(), "expected \"m\" or \"mm\"")
                    .help_opt(did_you_mean(other, ["m", "mm"])),
            ),
        }
    }
    if let Some(a) = &raw.angle {
        match a.get_ref().as_str() {
            "rad" => u.angle = AngleUnit::Rad,
            "deg" => u.angle = AngleUnit::Deg,
            other => cx_diags.push(
                Diag::new(format!("unknown default angle unit `{other}`"))
                    .at(a.span(), "expected \"deg\" or \"rad\"")
                    .help_opt(did_you_mean(other, ["deg", "rad"])),
            ),
        }
    }
    u
}

fn trig(cx: &mut Ctx, m: &RawModel) -> Trig {
    let Some(t) = &m.trig else { return Trig::default() };
    match crate::trig::parse_trig(t.get_ref()) {
        Ok(v) => v,
        Err(why) => {
            cx.push(
                Diag::new(crate::trig::trig_message(t.get_ref(), &why))
                    .at(t.span(), "expected \"fast\", \"libm\" or a module path")
                    .help(crate::trig::TRIG_HELP),
            );
            Trig::default()
        }
    }
}

fn precisions(cx: &mut Ctx, m: &RawModel) -> Vec<Precision> {
    let Some(p) = &m.precisions else {
        return vec![Precision::F32, Precision::F64];
    };
    if p.get_ref().is_empty() {
        cx.push(
            Diag::new("`precisions` is empty")
                .at(p.span(), "no precision")
                .help("list at least one of \"f32\", \"f64\" (or leave the key out for both)"),
        );
    }
    let mut out = Vec::new();
    for s in p.get_ref() {
        let v = match s.get_ref().as_str() {
            "f32" => Precision::F32,
            "f64" => Precision::F64,
            other => {
                cx.push(
                    Diag::new(format!("unknown precision `{other}`"))
                        .at(s.span(), "expected \"f32\" or \"f64\"")
                        .help_opt(did_you_mean(other, ["f32", "f64"])),
                );
                continue;
            }
        };
        if out.contains(&v) {
            cx.push(Diag::new(format!("precision `{}` is listed twice", s.get_ref())).at(s.span(), "listed again"));
        } else {
            out.push(v);
        }
    }
    out
}

/// The module name of the model, or an error at `name` (then `""`).
fn module(cx: &mut Ctx, name: &Spanned<String>) -> String {
    let written = name.get_ref();
    if let Some((at, c)) = control_character(written) {
        cx.push(
            Diag::new(format!(
                "model name `{written}` contains the control character {}",
                describe_char(c)
            ))
            .at(
                name.span(),
                format!("character {} of the name", written[..at].chars().count() + 1),
            )
            .help("a model name is one line of text, e.g. `name = \"my_robot\"`; put longer text in `description`"),
        );
        return String::new();
    }
    let m = module_name(written);
    let Some(problem) = module_name_problem(&m) else {
        return m;
    };
    let (why, hint) = if m.is_empty() {
        (
            "gives an empty module name".to_string(),
            "use letters, e.g. `name = \"my_robot\"`".to_string(),
        )
    } else if m.starts_with(|c: char| c.is_ascii_digit()) {
        (
            format!("gives the module name `{m}`, which starts with a digit"),
            format!("e.g. `name = \"robot_{m}\"`"),
        )
    } else {
        (
            format!("gives the module name `{m}`: {problem}"),
            format!("e.g. `name = \"{m}_robot\"`"),
        )
    };
    cx.push(
        Diag::new(format!("model name `{written}` {why}"))
            .at(name.span(), "the generated module is named after this")
            .note("the module name is the model name in snake_case (see the naming rules in model-dsl/README.md)")
            .help(hint),
    );
    String::new()
}

fn gravity(cx: &mut Ctx, m: &RawModel) -> [Expr; 3] {
    let default = [Expr::Num(0.0), Expr::Num(0.0), Expr::Num(-9.81)];
    let Some(g) = &m.gravity else { return default };
    match cx.const_vec3(g, Field::new("gravity", FieldKind::Acceleration)) {
        Some((e, _)) => e,
        None => default,
    }
}

/// Whether any inertia or soft-segment mass is written in the file.
/// Whether any chain row or frame is a soft segment.
fn soft_written(raw: &RawFile) -> bool {
    let rows = raw.chain.iter().flatten().any(|c| match c.get_ref() {
        Checked::Ok(c) => c
            .rows
            .iter()
            .any(|r| matches!(r.get_ref(), Checked::Ok(r) if r.soft.is_some())),
        Checked::Err(_) => false,
    });
    rows || raw
        .frame
        .iter()
        .flatten()
        .any(|f| matches!(f.get_ref(), Checked::Ok(f) if f.soft.is_some()))
}

fn mass_written(raw: &RawFile) -> bool {
    let rows = raw.chain.iter().flatten().flat_map(|c| match c.get_ref() {
        Checked::Ok(c) => c.rows.iter().collect::<Vec<_>>(),
        Checked::Err(_) => Vec::new(),
    });
    let row_mass = rows.into_iter().any(|r| match r.get_ref() {
        Checked::Ok(r) => r.inertia.is_some() || r.soft.as_ref().is_some_and(|s| s.get_ref().mass.is_some()),
        Checked::Err(_) => false,
    });
    let frame_mass = raw.frame.iter().flatten().any(|f| match f.get_ref() {
        Checked::Ok(f) => f.inertia.is_some() || f.soft.as_ref().is_some_and(|s| s.get_ref().mass.is_some()),
        Checked::Err(_) => false,
    });
    row_mass || frame_mass || raw.inertia.as_ref().is_some_and(|e| !e.0.is_empty())
}

/// Whether any soft segment has an elastic energy (bending or elongation
/// stiffness, Young's modulus, or concentric tubes), which gives `gravity`
/// and `energy` a meaning without mass.
fn elastic_written(raw: &RawFile) -> bool {
    let elastic = |s: &crate::raw::RawSoft| {
        s.bending_stiffness.is_some()
            || s.elongation_stiffness.is_some()
            || s.youngs_modulus.is_some()
            || s.tubes.is_some()
    };
    let rows = raw.chain.iter().flatten().flat_map(|c| match c.get_ref() {
        Checked::Ok(c) => c.rows.iter().collect::<Vec<_>>(),
        Checked::Err(_) => Vec::new(),
    });
    let row = rows.into_iter().any(|r| match r.get_ref() {
        Checked::Ok(r) => r.soft.as_ref().is_some_and(|s| elastic(s.get_ref())),
        Checked::Err(_) => false,
    });
    let frame = raw.frame.iter().flatten().any(|f| match f.get_ref() {
        Checked::Ok(f) => f.soft.as_ref().is_some_and(|s| elastic(s.get_ref())),
        Checked::Err(_) => false,
    });
    row || frame
}

/// Joints and parameters share one namespace in generated code, where
/// each is [`ident`] of its name: two names with one identifier, or a name
/// that is the velocity (`<joint>_d`) or acceleration (`<joint>_dd`) of a
/// joint, are errors at the later name (in file order).
fn symbol_clashes(cx: &mut Ctx) {
    let mut names = cx.declared.clone();
    names.sort_by_key(|n| n.1.start);
    let mut by_ident: HashMap<String, usize> = HashMap::new();
    let mut diags = Vec::new();
    for (i, (name, span, what)) in names.iter().enumerate() {
        let id = ident(name);
        match by_ident.get(&id) {
            Some(&j) => {
                let (other, other_span, other_what) = &names[j];
                diags.push(
                    Diag::new(format!(
                        "{other_what} `{other}` and {what} `{name}` are both `{id}` in generated code"
                    ))
                    .at(span.clone(), format!("`{id}` in generated code"))
                    .also(other_span.clone(), format!("also `{id}`"))
                    .note("generated code lower-cases joint and parameter names and drops `_` at their ends and in runs (`a__b` is `a_b`), and they share one namespace there")
                    .help("rename one of them"),
                );
            }
            None => {
                by_ident.insert(id, i);
            }
        }
    }
    // the identifiers of every joint's velocity and acceleration
    let rates: HashMap<String, (usize, &str)> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.2 == "joint")
        .flat_map(|(i, n)| {
            let id = ident(&n.0);
            [("dd", "acceleration"), ("d", "velocity")].map(|(suffix, rate)| (rate_ident(&id, suffix), (i, rate)))
        })
        .collect();
    for (name, span, what) in &names {
        let id = ident(name);
        if let Some(&(j, rate)) = rates.get(&id) {
            let (joint, joint_span, _) = &names[j];
            diags.push(
                Diag::new(format!(
                    "{what} name `{name}` is the name of the {rate} of joint `{joint}`"
                ))
                .at(
                    span.clone(),
                    format!("`{id}` is the {rate} of `{joint}` in generated code"),
                )
                .also(joint_span.clone(), "the joint")
                .note("generated code names the velocity of joint `x` `x_d` and its acceleration `x_dd`")
                .help(format!("rename it, e.g. `{}`", rename_hint(name))),
            );
        }
    }
    for d in diags {
        cx.push(d);
    }
}

/// Validate a schema-clean file into a model, or return all errors.
pub(crate) fn lower(file_name: &str, src: &str, raw: &RawFile) -> Result<Model, Vec<Diag>> {
    let Some(model) = &raw.model else {
        return Err(vec![Diag::new("missing [model] table")
            .at(0..src.len().min(1), "the file has no [model]")
            .help("start the file with\n[model]\nname = \"my_robot\"")]);
    };
    let Checked::Ok(m) = model.get_ref() else {
        // Schema errors are reported (and stop loading) before this pass.
        return Err(vec![Diag::new("invalid [model] table").at(model.span(), "here")]);
    };
    let mut early = Vec::new();
    let units = units(&mut early, m);
    let mut cx = Ctx::new(src, units);
    cx.diags = early;
    let module = module(&mut cx, &m.name);
    let precisions = precisions(&mut cx, m);
    cx.f32_range = precisions.contains(&Precision::F32);
    let trig = trig(&mut cx, m);
    let description = m
        .description
        .as_ref()
        .map(|d| cx.free_text(d, "description"))
        .unwrap_or_default();
    crate::params::lower(&mut cx, raw.params.as_ref());
    let gravity = gravity(&mut cx, m);
    let before_joints = cx.diags.len();
    let joints = crate::joints::lower(&mut cx, raw.joints.as_ref());
    // With errors in the joints, whether the model can move is unknown.
    let dofs = (cx.diags.len() == before_joints).then(|| joints.iter().filter(|j| j.coupling.is_none()).count());
    symbol_clashes(&mut cx);
    let chains = raw.chain.as_deref().unwrap_or(&[]);
    let frames_raw = raw.frame.as_deref().unwrap_or(&[]);
    let has_frames = !chains.is_empty() || !frames_raw.is_empty();
    let energies = crate::energies::lower(&mut cx, raw.lagrangian.as_ref(), &joints, has_frames);
    if !has_frames && raw.lagrangian.is_none() {
        cx.push(
            Diag::new("the model has no frames")
                .at(m.name.span(), "this model")
                .help("describe the robot with [[chain]] (DH rows) and/or [[frame]] tables, or by its energies in [lagrangian]"),
        );
    }
    let (frames, ids) = crate::frames::lower(&mut cx, chains, frames_raw, raw.inertia.as_ref(), &joints);
    let outs = raw.outputs.as_ref().and_then(|o| match o.get_ref() {
        Checked::Ok(r) => Some(r),
        Checked::Err(_) => None,
    });
    let (kinetic, potential) = raw.lagrangian.as_ref().map_or((false, false), |l| match l.get_ref() {
        Checked::Ok(l) => (l.kinetic.is_some(), l.potential.is_some()),
        Checked::Err(_) => (false, false),
    });
    let outputs = crate::outputs::lower(
        &mut cx,
        outs,
        &ids,
        mass_written(raw) || kinetic,
        elastic_written(raw) || potential,
        soft_written(raw) || raw.lagrangian.is_some(),
        dofs,
    );
    if dofs != Some(0) {
        // (a model without coordinates has its own error for `ik_numeric`)
        crate::outputs::unmoved_ik_frames(&mut cx, outs, &ids, &frames);
    }
    let asked = outs.and_then(|o| o.tensions.as_ref()).and_then(|t| t.first());
    let tendons = crate::tendons::lower(
        &mut cx,
        raw.tendon.as_deref(),
        &joints,
        (&outputs.tensions, asked),
        dofs,
    );
    if !cx.diags.is_empty() {
        return Err(cx.diags);
    }
    let declared = |name: &String| cx.syms.get(name).map(|s| s.1.clone());
    let spans = crate::ir::Spans {
        params: cx.params.iter().map(|p| declared(&p.name)).collect(),
        joints: joints.iter().map(|j| declared(&j.name)).collect(),
        frames: frames.iter().map(|f| cx.frame_spans.get(&f.name).cloned()).collect(),
        outputs: std::mem::take(&mut cx.output_spans),
    };
    Ok(Model {
        name: m.name.get_ref().clone(),
        module,
        description,
        path: file_name.to_string(),
        units,
        params: cx.params,
        joints,
        frames,
        gravity,
        outputs,
        precisions,
        trig,
        energies,
        tendons,
        spans,
    })
}
