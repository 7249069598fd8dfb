//! The frame tree: `[[chain]]` rows and `[[frame]]`s, parents resolved,
//! cycles found, frames put in topological order and their transforms
//! lowered.
//!
//! Over 600 lines because the passes over the tree (gathering, names,
//! parents, order, transforms) share the private `Decl` type.

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{DhConvention, Expr, Frame, FrameId, Joint, Rotation, Transform};
use crate::names::{did_you_mean, frame_ident};
use crate::numeric::{Field, Value};
use crate::raw::{Checked, Entries, RawChain, RawFrame, RawInertia, RawRow, RawSoft, Spanned};
use crate::units::FieldKind;
use std::collections::HashMap;
use std::ops::Range;

/// The world frame's name, valid as a parent only.
pub(crate) const BASE: &str = "base";

enum Body<'r> {
    Dh(&'r RawRow, Option<DhConvention>, Range<usize>),
    Pose(&'r RawFrame),
    /// One of the frames a rolling contact joint lowers to ([`crate::rolling`]).
    Rolling(&'r RawFrame, crate::rolling::Part),
}

struct Decl<'r> {
    name: String,
    name_span: Range<usize>,
    /// `None`: base.
    parent: Option<(String, Range<usize>)>,
    body: Body<'r>,
    soft: Option<&'r Spanned<RawSoft>>,
    inertia: Option<(&'r RawInertia, Range<usize>)>,
    tool: bool,
    /// Position in the file, for a stable order.
    order: usize,
}

fn convention(cx: &mut Ctx, c: &RawChain, span: &Range<usize>) -> Option<DhConvention> {
    let has_dh = c.rows.iter().any(|r| match r.get_ref() {
        Checked::Ok(row) => row.soft.is_none(),
        Checked::Err(_) => false,
    });
    match &c.convention {
        Some(v) => match v.get_ref().as_str() {
            "standard" => Some(DhConvention::Standard),
            "modified" => Some(DhConvention::Modified),
            other => {
                cx.push(
                    Diag::new(format!("unknown DH convention `{other}`"))
                        .at(v.span(), "not a convention")
                        .help_opt(did_you_mean(other, ["standard", "modified"]))
                        .note("conventions: \"standard\" (distal: Rz(theta) Tz(d) Tx(a) Rx(alpha)) or \"modified\" (proximal, Craig: Rx(alpha) Tx(a) Rz(theta) Tz(d))"),
                );
                None
            }
        },
        None if has_dh => {
            let at = crate::schema::find_key(cx.src, span, "rows").unwrap_or(span.start..span.start + 1);
            let which = c
                .name
                .as_ref()
                .map(|n| format!(" `{}`", n.get_ref()))
                .unwrap_or_default();
            cx.push(
                Diag::new(format!("missing `convention` in chain{which}"))
                    .at(at, "these rows need a convention")
                    .help("say `convention = \"standard\"` (distal DH) or `convention = \"modified\"` (proximal/Craig DH); there is no default because the two give different robots"),
            );
            None
        }
        None => None,
    }
}

/// Gather the frames of the file, in file order.
fn gather<'r>(
    cx: &mut Ctx,
    chains: &'r [Spanned<Checked<RawChain>>],
    frames: &'r [Spanned<Checked<RawFrame>>],
) -> Vec<Decl<'r>> {
    let mut out = Vec::new();
    for c in chains {
        let Checked::Ok(chain) = c.get_ref() else { continue };
        if let Some(n) = &chain.name {
            cx.name_is_clean(n.get_ref(), n.span(), "chain");
        }
        let conv = convention(cx, chain, &c.span());
        if chain.rows.is_empty() {
            let which = chain
                .name
                .as_ref()
                .map(|n| format!(" `{}`", n.get_ref()))
                .unwrap_or_default();
            cx.push(
                Diag::new(format!("chain{which} has no rows"))
                    .at(c.span().start..c.span().start + 1, "no rows")
                    .help("add `rows = [ { frame = \"...\", a = ..., alpha = ..., d = ..., theta = ... } ]` or remove the chain"),
            );
        }
        let mut parent = if chain.parent.get_ref() == BASE {
            None
        } else {
            Some((chain.parent.get_ref().clone(), chain.parent.span()))
        };
        for r in &chain.rows {
            let Checked::Ok(row) = r.get_ref() else { continue };
            out.push(Decl {
                name: row.frame.get_ref().clone(),
                name_span: row.frame.span(),
                parent: parent.clone(),
                body: Body::Dh(row, conv, r.span()),
                soft: row.soft.as_ref(),
                inertia: row.inertia.as_ref().map(|i| (i.get_ref(), i.span())),
                tool: row.tool.unwrap_or(false),
                order: r.span().start,
            });
            parent = Some((row.frame.get_ref().clone(), row.frame.span()));
        }
    }
    for f in frames {
        let Checked::Ok(fr) = f.get_ref() else { continue };
        for (part, name, parent) in fr.rolling.iter().flat_map(|r| crate::rolling::pieces(fr, r.get_ref())) {
            let last = part == crate::rolling::Part::Last;
            let parent = parent.map(|p| (p, fr.name.span()));
            out.push(Decl {
                name,
                name_span: fr.name.span(),
                parent: parent
                    .or_else(|| (fr.parent.get_ref() != BASE).then(|| (fr.parent.get_ref().clone(), fr.parent.span()))),
                body: Body::Rolling(fr, part),
                soft: None,
                inertia: fr.inertia.as_ref().filter(|_| last).map(|i| (i.get_ref(), i.span())),
                tool: last && fr.tool.unwrap_or(false),
                order: f.span().start,
            });
        }
        if fr.rolling.is_some() {
            continue;
        }
        out.push(Decl {
            name: fr.name.get_ref().clone(),
            name_span: fr.name.span(),
            parent: (fr.parent.get_ref() != BASE).then(|| (fr.parent.get_ref().clone(), fr.parent.span())),
            body: Body::Pose(fr),
            soft: fr.soft.as_ref(),
            inertia: fr.inertia.as_ref().map(|i| (i.get_ref(), i.span())),
            tool: fr.tool.unwrap_or(false),
            order: f.span().start,
        });
    }
    out.sort_by_key(|d| d.order);
    out
}

/// Build the frames (topologically ordered) and a name -> id map covering
/// every declared frame name (ids only for frames that made it).
pub(crate) fn lower(
    cx: &mut Ctx,
    chains: &[Spanned<Checked<RawChain>>],
    frames: &[Spanned<Checked<RawFrame>>],
    inertias: Option<&Entries<Spanned<Checked<RawInertia>>>>,
    joints: &[Joint],
) -> (Vec<Frame>, HashMap<String, Option<FrameId>>) {
    let mut decls = gather(cx, chains, frames);
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut idents: HashMap<String, usize> = HashMap::new();
    let mut dup = vec![false; decls.len()];
    for (i, d) in decls.iter().enumerate() {
        // (a frame with a bad name stays in the tree: no follow-up errors)
        cx.name_is_clean(&d.name, d.name_span.clone(), "frame");
        if d.name == BASE {
            cx.push(
                Diag::new("`base` cannot be a frame name")
                    .at(d.name_span.clone(), "reserved for the world frame")
                    .help("`base` is the fixed world frame every tree starts from; pick another name"),
            );
            dup[i] = true;
        } else if d.name.is_empty() {
            cx.push(Diag::new("empty frame name").at(d.name_span.clone(), "name it"));
            dup[i] = true;
        } else if let Some(&p) = index.get(&d.name) {
            cx.push(
                Diag::new(format!("duplicate frame name `{}`", d.name))
                    .at(d.name_span.clone(), "declared again here")
                    .also(decls[p].name_span.clone(), "first declared here")
                    .help("frame names must be unique across all [[chain]] rows and [[frame]]s"),
            );
            dup[i] = true;
        } else {
            index.insert(d.name.clone(), i);
            cx.frame_spans.insert(d.name.clone(), d.name_span.clone());
            let id = frame_ident(&d.name);
            if let Some(&p) = idents.get(&id) {
                cx.push(
                    Diag::new(format!(
                        "frames `{}` and `{}` are both `{id}` in generated code",
                        decls[p].name, d.name
                    ))
                    .at(d.name_span.clone(), format!("`{id}` in function names"))
                    .also(decls[p].name_span.clone(), format!("also `{id}`"))
                    .note(format!(
                        "generated functions are named after frames with ASCII letters lower-cased, other letters and \
                         digits as `u<hex>` and every run of other characters as one `_` (`fk_{id}`, `jacobian_{id}`, ...)"
                    ))
                    .help("rename one of the frames"),
                );
            } else {
                idents.insert(id, i);
            }
        }
    }
    attach_inertias(cx, &mut decls, &index, inertias);
    // Parents.
    let mut parent: Vec<Option<usize>> = vec![None; decls.len()];
    let mut orphan = dup.clone();
    let names: Vec<&str> = decls.iter().map(|d| d.name.as_str()).chain([BASE]).collect();
    for (i, d) in decls.iter().enumerate() {
        let Some((p, span)) = &d.parent else { continue };
        match index.get(p) {
            Some(&k) => parent[i] = Some(k),
            None => {
                cx.push(
                    Diag::new(format!("unknown parent frame `{p}` of `{}`", d.name))
                        .at(span.clone(), "no frame has this name")
                        .help(did_you_mean(p, names.iter().copied()).unwrap_or_else(|| {
                            "use `base` for the world frame, or the name of a [[frame]] or of a chain row's `frame`"
                                .into()
                        })),
                );
                orphan[i] = true;
            }
        }
    }
    // Stable topological order; frames below an orphan are dropped silently.
    let n = decls.len();
    let mut placed: Vec<Option<usize>> = vec![None; n];
    let mut order: Vec<usize> = Vec::new();
    loop {
        let mut progress = false;
        for i in 0..n {
            if placed[i].is_some() || orphan[i] {
                continue;
            }
            let ready = match parent[i] {
                None => true,
                Some(p) => placed[p].is_some(),
            };
            if ready {
                placed[i] = Some(order.len());
                order.push(i);
                progress = true;
            } else if parent[i].is_some_and(|p| orphan[p]) {
                orphan[i] = true;
                progress = true;
            }
        }
        if !progress {
            break;
        }
    }
    // Whatever is left and not below an orphan sits on a cycle or below one.
    let mut reported = vec![false; n];
    for start in 0..n {
        if placed[start].is_some() || orphan[start] || reported[start] {
            continue;
        }
        let mut path = vec![start];
        let mut cur = start;
        let cycle = loop {
            let Some(p) = parent[cur] else { break None };
            if let Some(pos) = path.iter().position(|x| *x == p) {
                break Some(path[pos..].to_vec());
            }
            path.push(p);
            cur = p;
        };
        let seen = cycle.as_ref().is_some_and(|c| c.iter().any(|x| reported[*x]));
        for x in &path {
            reported[*x] = true;
        }
        let Some(mut cycle) = cycle.filter(|_| !seen) else {
            continue;
        };
        cycle.reverse(); // parent before child reads naturally
        let chain: Vec<String> = cycle
            .iter()
            .chain(std::iter::once(&cycle[0]))
            .map(|c| format!("`{}`", decls[*c].name))
            .collect();
        let mut d = Diag::new(format!("cycle in the frame tree: {}", chain.join(" -> ")));
        for (k, c) in cycle.iter().enumerate() {
            let dc = &decls[*c];
            let span = dc.parent.as_ref().map(|p| p.1.clone()).unwrap_or(dc.name_span.clone());
            let label = format!(
                "`{}` has parent `{}`",
                dc.name,
                dc.parent.as_ref().map(|p| p.0.as_str()).unwrap_or(BASE)
            );
            d = if k == 0 { d.at(span, label) } else { d.also(span, label) };
        }
        cx.push(d.help("every frame must reach `base` by following parents"));
    }
    // Lower the bodies, parents first.
    let mut out = Vec::with_capacity(order.len());
    for &i in &order {
        let d = &decls[i];
        let transform = transform(cx, d, joints).unwrap_or(Transform::Pose {
            translation: [Expr::Num(0.0), Expr::Num(0.0), Expr::Num(0.0)],
            rotation: Rotation::Identity,
        });
        let inertia = d.inertia.clone().and_then(|(r, s)| crate::inertia::lower(cx, r, s));
        out.push(Frame {
            name: d.name.clone(),
            parent: parent[i].and_then(|p| placed[p]).map(FrameId),
            transform,
            inertia,
            tool: d.tool,
        });
    }
    cable_kernel_clashes(cx, &decls, &order, &out);
    let mut ids: HashMap<String, Option<FrameId>> = HashMap::new();
    for (i, d) in decls.iter().enumerate() {
        if !dup[i] {
            ids.insert(d.name.clone(), placed[i].map(FrameId));
        }
    }
    (out, ids)
}

/// A segment with cables has `cable_inverse_<frame>` and
/// `cable_inverse_jacobian_<frame>` kernels, so two such frames `x` and
/// `jacobian_x` would both give `cable_inverse_jacobian_x`. (`order[k]` is
/// the declaration of `out[k]`.)
fn cable_kernel_clashes(cx: &mut Ctx, decls: &[Decl], order: &[usize], out: &[Frame]) {
    let cabled: Vec<(String, usize)> = out
        .iter()
        .zip(order)
        .filter(|(f, _)| matches!(&f.transform, Transform::Soft(seg) if !seg.cables.is_empty()))
        .map(|(f, &i)| (frame_ident(&f.name), i))
        .collect();
    for (id, i) in &cabled {
        let Some((_, k)) = cabled.iter().find(|(other, _)| *other == format!("jacobian_{id}")) else {
            continue;
        };
        cx.push(
            Diag::new(format!(
                "frames `{}` and `{}` would both give a kernel `cable_inverse_jacobian_{id}`",
                decls[*i].name, decls[*k].name
            ))
            .at(
                decls[*k].name_span.clone(),
                "its `cable_inverse_` kernel is the other's `cable_inverse_jacobian_`",
            )
            .also(decls[*i].name_span.clone(), "a segment with cables")
            .help(format!("rename frame `{}`", decls[*k].name)),
        );
    }
}

/// Attach the `[inertia]` table's entries to their frames.
fn attach_inertias<'r>(
    cx: &mut Ctx,
    decls: &mut [Decl<'r>],
    index: &HashMap<String, usize>,
    inertias: Option<&'r Entries<Spanned<Checked<RawInertia>>>>,
) {
    let names: Vec<String> = index.keys().cloned().collect();
    for (name, v) in inertias.iter().flat_map(|e| &e.0) {
        let Checked::Ok(t) = v.get_ref() else { continue };
        let Some(&i) = index.get(name.get_ref()) else {
            cx.push(
                Diag::new(format!("inertia for unknown frame `{}`", name.get_ref()))
                    .at(name.span(), "no frame has this name")
                    .help_opt(did_you_mean(name.get_ref(), names.iter().map(String::as_str))),
            );
            continue;
        };
        if let Some((_, prev)) = &decls[i].inertia {
            cx.push(
                Diag::new(format!("inertia of `{}` is given twice", name.get_ref()))
                    .at(name.span(), "given again here")
                    .also(prev.clone(), "first given here")
                    .help("keep one: inline `inertia = {...}` or the `[inertia]` table"),
            );
            continue;
        }
        decls[i].inertia = Some((t, v.span()));
    }
}

fn transform(cx: &mut Ctx, d: &Decl, joints: &[Joint]) -> Option<Transform> {
    match &d.body {
        Body::Rolling(f, part) => crate::rolling::transform(cx, f, f.rolling.as_ref()?, *part, joints),
        Body::Dh(row, conv, span) => {
            if let Some(soft) = d.soft {
                let extra: Vec<&str> = [
                    ("a", &row.a),
                    ("alpha", &row.alpha),
                    ("d", &row.d),
                    ("theta", &row.theta),
                ]
                .iter()
                .filter(|(_, v)| v.is_some())
                .map(|(k, _)| *k)
                .collect();
                if !extra.is_empty() {
                    cx.push(
                        Diag::new(format!("row `{}` is a soft segment and a DH row at once", d.name))
                            .at(soft.span(), "soft segment")
                            .help(format!("remove {} (a soft row has no DH parameters)", extra.join(", "))),
                    );
                    return None;
                }
                return crate::soft::lower(cx, soft, joints).map(Transform::Soft);
            }
            let missing: Vec<&str> = [
                ("a", &row.a),
                ("alpha", &row.alpha),
                ("d", &row.d),
                ("theta", &row.theta),
            ]
            .iter()
            .filter(|(_, v)| v.is_none())
            .map(|(k, _)| *k)
            .collect();
            if !missing.is_empty() {
                let list = missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ");
                cx.push(
                    Diag::new(format!("DH row `{}` is missing {list}", d.name))
                        .at(span.clone(), format!("no {list}"))
                        .help("a DH row needs all of `a`, `alpha`, `d`, `theta` (write 0 where there is none)"),
                );
                return None;
            }
            let (Some(a), Some(alpha), Some(dd), Some(theta)) = (&row.a, &row.alpha, &row.d, &row.theta) else {
                return None;
            };
            let a = cx.num(a, Field::new("a", FieldKind::Length));
            let alpha = cx.num(alpha, Field::new("alpha", FieldKind::Angle));
            let dd = cx.num(dd, Field::new("d", FieldKind::Length).with_joints());
            let theta = cx.num(theta, Field::new("theta", FieldKind::Angle).with_joints());
            let (Some(a), Some(alpha), Some(dd), Some(theta), Some(convention)) = (a, alpha, dd, theta, *conv) else {
                return None;
            };
            Some(Transform::Dh {
                convention,
                a: a.expr,
                alpha: alpha.expr,
                d: dd.expr,
                theta: theta.expr,
            })
        }
        Body::Pose(f) => {
            if let Some(soft) = d.soft {
                let extra: Vec<&str> = [
                    ("translation", f.translation.is_some()),
                    ("rpy", f.rpy.is_some()),
                    ("axis_angle", f.axis_angle.is_some()),
                    ("matrix", f.matrix.is_some()),
                ]
                .iter()
                .filter(|x| x.1)
                .map(|x| x.0)
                .collect();
                if !extra.is_empty() {
                    cx.push(
                        Diag::new(format!("frame `{}` is a soft segment and a pose at once", d.name))
                            .at(soft.span(), "soft segment")
                            .help(format!(
                                "remove {} (put a fixed offset in a separate [[frame]])",
                                extra.join(", ")
                            )),
                    );
                    return None;
                }
                return crate::soft::lower(cx, soft, joints).map(Transform::Soft);
            }
            pose(cx, f)
        }
    }
}

fn pose(cx: &mut Ctx, f: &RawFrame) -> Option<Transform> {
    let given: Vec<(&str, Range<usize>)> = [
        ("rpy", f.rpy.as_ref().map(|x| x.span())),
        ("axis_angle", f.axis_angle.as_ref().map(|x| x.span())),
        ("matrix", f.matrix.as_ref().map(|x| x.span())),
    ]
    .into_iter()
    .filter_map(|(k, s)| s.map(|s| (k, s)))
    .collect();
    if given.len() > 1 {
        cx.push(
            Diag::new(format!(
                "frame `{}` has more than one rotation: {}",
                f.name.get_ref(),
                given
                    .iter()
                    .map(|g| format!("`{}`", g.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .at(given[1].1.clone(), "second rotation")
            .also(given[0].1.clone(), "first rotation")
            .help("give at most one of `rpy`, `axis_angle`, `matrix`"),
        );
        return None;
    }
    let tf = Field::new("translation", FieldKind::Length).with_joints();
    let translation: Option<[Value; 3]> = match &f.translation {
        Some(t) => cx.vec3(t, tf),
        None => Some(std::array::from_fn(|_| Value {
            expr: Expr::Num(0.0),
            joints: Vec::new(),
            span: 0..0,
            dim: None,
        })),
    };
    let mut angle_joints: Vec<(crate::ir::JointId, Range<usize>)> = Vec::new();
    let rotation = if let Some(r) = &f.rpy {
        let [roll, pitch, yaw] = cx.vec3(r, Field::new("rpy", FieldKind::Angle))?;
        Some(Rotation::Rpy {
            roll: roll.expr,
            pitch: pitch.expr,
            yaw: yaw.expr,
        })
    } else if let Some(aa) = &f.axis_angle {
        let aa_ref = aa.get_ref();
        // a direction, normalised below: its size need not fit f32
        let f32_range = std::mem::replace(&mut cx.f32_range, false);
        let axis = cx.const_vec3(&aa_ref.axis, Field::new("axis", FieldKind::Dimensionless));
        cx.f32_range = f32_range;
        let angle = cx.num(&aa_ref.angle, Field::new("angle", FieldKind::Angle).with_joints());
        let ((_, axis), angle) = (axis?, angle?);
        // Scaled by the largest component first, so that neither huge nor
        // tiny components over- or underflow (an axis with a largest
        // component of magnitude 1 is divided by its plain norm).
        let big = axis.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let axis = if big > 0.0 { axis.map(|x| x / big) } else { axis };
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if big == 0.0 || !norm.is_finite() {
            cx.push(
                Diag::new("rotation axis is zero")
                    .at(aa_ref.axis.span(), "cannot be normalised")
                    .help("give a direction, e.g. `axis = [0, 0, 1]`"),
            );
            return None;
        }
        let angle_js = angle.distinct_joints();
        if angle_js.len() > 1 {
            cx.push(
                Diag::new("a revolute pose joint turns with one joint coordinate")
                    .at(angle.span.clone(), "mentions several joints")
                    .help("use one joint per [[frame]], chaining frames for several joints"),
            );
            return None;
        }
        angle_joints = angle.joints.clone();
        Some(Rotation::AxisAngle {
            axis: [axis[0] / norm, axis[1] / norm, axis[2] / norm],
            angle: angle.expr,
        })
    } else if let Some(m) = &f.matrix {
        matrix(cx, m).map(Rotation::Matrix)
    } else {
        Some(Rotation::Identity)
    };
    let translation = translation?;
    let rotation = rotation?;
    let mut tj: Vec<crate::ir::JointId> = translation.iter().flat_map(|v| v.distinct_joints()).collect();
    tj.sort();
    tj.dedup();
    if tj.len() > 1 {
        cx.push(
            Diag::new(format!("translation of `{}` mentions several joints", f.name.get_ref()))
                .at(
                    f.translation.as_ref().map(|t| t.span()).unwrap_or(0..0),
                    "one prismatic joint per frame",
                )
                .help("chain one [[frame]] per joint"),
        );
        return None;
    }
    if !tj.is_empty() && !angle_joints.is_empty() {
        cx.push(
            Diag::new(format!("frame `{}` has a joint in both its rotation and its translation", f.name.get_ref()))
                .at(angle_joints[0].1.clone(), "revolute part")
                .also(f.translation.as_ref().map(|t| t.span()).unwrap_or(0..0), "prismatic part")
                .help("a pose frame is one joint: revolute (in `axis_angle.angle`) or prismatic (in `translation`); chain two frames for both"),
        );
        return None;
    }
    let [x, y, z] = translation;
    Some(Transform::Pose {
        translation: [x.expr, y.expr, z.expr],
        rotation,
    })
}

/// A rotation matrix: constant, orthonormal, det +1 (tolerance 1e-9).
fn matrix(cx: &mut Ctx, m: &crate::raw::Mat3) -> Option<[[f64; 3]; 3]> {
    let rows = m.get_ref();
    if rows.len() != 3 || rows.iter().any(|r| r.get_ref().len() != 3) {
        cx.push(Diag::new("`matrix` must be 3x3").at(
            m.span(),
            "expected `[[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]]`",
        ));
        return None;
    }
    let mut r = [[0.0; 3]; 3];
    let mut ok = true;
    for (out, row) in r.iter_mut().zip(rows) {
        for (o, raw) in out.iter_mut().zip(row.get_ref()) {
            match cx.constant(raw, Field::new("matrix", FieldKind::Dimensionless)) {
                Some((_, v)) => *o = v,
                None => ok = false,
            }
        }
    }
    if !ok {
        return None;
    }
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            worst = worst.max((dot - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    if worst > 1e-9 {
        cx.push(
            Diag::new("`matrix` is not a rotation: rows are not orthonormal")
                .at(m.span(), format!("R R^T differs from the identity by {worst:.3e}"))
                .help("rows (and columns) must be unit vectors at right angles; write at least 10 significant digits"),
        );
        return None;
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if det < 0.0 {
        cx.push(
            Diag::new("`matrix` is a reflection, not a rotation (determinant -1)")
                .at(m.span(), "det = -1")
                .help("flip the sign of one row to get a right-handed frame"),
        );
        return None;
    }
    Some(r)
}
