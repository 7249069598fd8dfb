//! `[[tendon]]`: tendons routed over joints (pulleys, pin joints, rolling
//! contact joints) and wound on motor spools.

use crate::ctx::{Ctx, Sym};
use crate::diag::Diag;
use crate::ir::{Expr, FrameId, Joint, JointId, JointKind};
use crate::names::did_you_mean;
use crate::numeric::Field;
use crate::raw::{Checked, Name, Num, Spanned, Vec3};
use crate::tendon_ir::{Routing, Tendon};
use crate::units::FieldKind;
use serde::Deserialize;
use std::f64::consts::PI;

/// One `[[tendon]]`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table (`[[tendon]]` with `name`, `spool` and `route`)"
)]
pub(crate) struct RawTendon {
    pub name: Name,
    pub spool: Spanned<RawSpool>,
    pub route: Spanned<Vec<Spanned<RawRoute>>>,
}

/// `spool = { radius = "6 mm", offset = 0, pretension = "1 N" }`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `spool = { radius = \"6 mm\", offset = 0, pretension = \"1 N\" }`"
)]
pub(crate) struct RawSpool {
    pub radius: Num,
    pub offset: Option<Num>,
    pub pretension: Option<Num>,
}

/// One routing element: exactly one of `pulley`, `pin`, `rolling` names the joint.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ pulley = \"th1\", radius = \"6 mm\", sign = -1 }`"
)]
pub(crate) struct RawRoute {
    pub pulley: Option<Name>,
    pub pin: Option<Name>,
    pub rolling: Option<Name>,
    pub radius: Option<Num>,
    pub sign: Option<Spanned<i64>>,
    pub a: Option<Num>,
    pub b: Option<Num>,
    pub beta0: Option<Num>,
    pub from: Option<Vec3>,
    pub to: Option<Vec3>,
    pub length: Option<Spanned<String>>,
}

const ELEMENTS: &str = "`pulley`, `pin`, `rolling` or `length`";

/// The joint called `name`, or an error at it.
pub(crate) fn joint_named(cx: &mut Ctx, name: &Name) -> Option<JointId> {
    match cx.syms.get(name.get_ref()) {
        Some((Sym::Joint(j), _)) => Some(*j),
        Some((Sym::Poisoned, _)) => None,
        _ => {
            let joints = cx.joint_names.clone();
            cx.push(
                Diag::new(format!("unknown joint `{}`", name.get_ref()))
                    .at(name.span(), "no joint has this name")
                    .help(
                        did_you_mean(name.get_ref(), joints.iter().map(String::as_str))
                            .unwrap_or_else(|| "declare it in [joints]".into()),
                    ),
            );
            None
        }
    }
}

/// Lower every tendon; check the tension-map request against the count.
pub(crate) fn lower(
    cx: &mut Ctx,
    raw: Option<&[Spanned<Checked<RawTendon>>]>,
    joints: &[Joint],
    tensions: (&[FrameId], Option<&Name>),
    dofs: Option<usize>,
) -> Vec<Tendon> {
    let mut out = Vec::new();
    let mut names: Vec<(String, std::ops::Range<usize>)> = Vec::new();
    for t in raw.unwrap_or(&[]) {
        let Checked::Ok(t) = t.get_ref() else { continue };
        let name = t.name.get_ref();
        cx.name_is_clean(name, t.name.span(), "tendon");
        if name.trim().is_empty() {
            cx.push(
                Diag::new("a tendon's name is empty")
                    .at(t.name.span(), "no name")
                    .help("name the tendon, e.g. `name = \"flexor\"`: the tension maps' docs list tendons by name"),
            );
        }
        if let Some((_, prev)) = names.iter().find(|n| n.0 == *name) {
            cx.push(
                Diag::new(format!("duplicate tendon name `{name}`"))
                    .at(t.name.span(), "declared again here")
                    .also(prev.clone(), "first declared here"),
            );
        }
        names.push((name.clone(), t.name.span()));
        if let Some(tendon) = tendon(cx, t, joints) {
            out.push(tendon);
        }
    }
    if let (Some(at), Some(n)) = (tensions.1, dofs) {
        let m = raw.map(|r| r.len()).unwrap_or(0);
        if m != n && m != n + 1 {
            cx.push(
                Diag::new(format!(
                    "`tensions` needs {n} or {} tendons for {n} coordinates, the model has {m}",
                    n + 1
                ))
                .at(at.span(), "tension map asked for here")
                .note("the map solves J_m^T T = J^T F: square (n tendons) or with one null-space direction (n + 1)")
                .help("add `[[tendon]]` tables, or remove `tensions`"),
            );
        }
    }
    out
}

fn tendon(cx: &mut Ctx, t: &RawTendon, joints: &[Joint]) -> Option<Tendon> {
    let spool = t.spool.get_ref();
    let radius = positive(cx, &spool.radius, "radius", "the spool radius");
    let offset = match &spool.offset {
        Some(o) => cx.constant(o, Field::new("offset", FieldKind::Angle)).map(|v| v.0.expr),
        None => Some(Expr::Num(0.0)),
    };
    let pretension = match &spool.pretension {
        Some(p) => match cx.constant(p, Field::new("pretension", FieldKind::Force)) {
            Some((v, x)) if x < 0.0 => {
                cx.push(
                    Diag::new("`pretension` must not be negative")
                        .at(v.span, format!("evaluates to {x} N"))
                        .help("a tendon can only pull: its least tension is >= 0"),
                );
                None
            }
            other => other.map(|v| v.0.expr),
        },
        None => Some(Expr::Num(0.0)),
    };
    if t.route.get_ref().is_empty() {
        cx.push(
            Diag::new(format!("tendon `{}` runs over no joint", t.name.get_ref()))
                .at(t.route.span(), "empty route")
                .help("list its routing elements, e.g. `route = [{ pulley = \"th1\", radius = \"6 mm\", sign = -1 }]`"),
        );
        return None;
    }
    let mut route = Vec::new();
    let mut ok = true;
    for e in t.route.get_ref() {
        match element(cx, e, joints) {
            Some(r) => route.push(r),
            None => ok = false,
        }
    }
    Some(Tendon {
        name: t.name.get_ref().clone(),
        route,
        spool_radius: radius?,
        offset: offset?,
        pretension: pretension?,
    })
    .filter(|_| ok)
}

fn positive(cx: &mut Ctx, raw: &Num, key: &str, what: &str) -> Option<Expr> {
    let (v, x) = cx.constant(raw, Field::new(key, FieldKind::Length))?;
    if x <= 0.0 {
        cx.push(
            Diag::new(format!("{what} must be positive"))
                .at(v.span, format!("evaluates to {x} m"))
                .help(format!("`{key}` is a length > 0, e.g. `{key} = \"6 mm\"`")),
        );
        return None;
    }
    Some(v.expr)
}

fn sign(cx: &mut Ctx, e: &Spanned<RawRoute>) -> Option<f64> {
    let Some(s) = &e.get_ref().sign else {
        cx.push(
            Diag::new("missing `sign` in a routing element")
                .at(e.span(), "no `sign`")
                .help("`sign = 1` if the tendon lengthens as the joint angle grows, `sign = -1` if it shortens"),
        );
        return None;
    };
    match *s.get_ref() {
        1 => Some(1.0),
        -1 => Some(-1.0),
        v => {
            cx.push(
                Diag::new(format!("`sign` must be 1 or -1, found {v}"))
                    .at(s.span(), "expected 1 or -1")
                    .help("`sign = 1` if the tendon lengthens as the joint angle grows, `sign = -1` if it shortens"),
            );
            None
        }
    }
}

/// Keys of `e` outside `allowed`, reported.
fn extra_keys(cx: &mut Ctx, e: &Spanned<RawRoute>, kind: &str, allowed: &[&str]) -> bool {
    let r = e.get_ref();
    let given = [
        ("radius", r.radius.is_some()),
        ("sign", r.sign.is_some()),
        ("a", r.a.is_some()),
        ("b", r.b.is_some()),
        ("beta0", r.beta0.is_some()),
        ("from", r.from.is_some()),
        ("to", r.to.is_some()),
    ];
    let extra: Vec<String> = given
        .iter()
        .filter(|g| g.1 && !allowed.contains(&g.0))
        .map(|g| format!("`{}`", g.0))
        .collect();
    if !extra.is_empty() {
        cx.push(
            Diag::new(format!("a `{kind}` element has no {}", extra.join(", ")))
                .at(e.span(), format!("a `{kind}` element"))
                .note(format!(
                    "`{kind}` takes {}",
                    allowed.iter().map(|a| format!("`{a}`")).collect::<Vec<_>>().join(", ")
                )),
        );
        return false;
    }
    true
}

fn required<'r, T>(cx: &mut Ctx, v: &'r Option<T>, key: &str, e: &Spanned<RawRoute>, kind: &str) -> Option<&'r T> {
    if v.is_none() {
        cx.push(Diag::new(format!("missing `{key}` in a `{kind}` element")).at(e.span(), format!("no `{key}`")));
    }
    v.as_ref()
}

/// The revolute joint of a pulley or pin element.
fn angle_joint(cx: &mut Ctx, name: &Name, joints: &[Joint], kind: &str) -> Option<JointId> {
    let j = joint_named(cx, name)?;
    let k = joints.get(j.0)?.kind;
    if k != JointKind::Revolute {
        cx.push(
            Diag::new(format!(
                "a `{kind}` element needs a revolute joint, `{}` is {}",
                name.get_ref(),
                crate::joints::kind_name(k)
            ))
            .at(name.span(), "not an angle"),
        );
        return None;
    }
    Some(j)
}

/// The range a joint's coordinate covers for the zero-length checks.
fn range(joints: &[Joint], j: JointId) -> (f64, f64) {
    joints[j.0].limits.unwrap_or((-PI, PI))
}

/// Whether a coordinate occurs in `f`.
fn mentions_coord(f: &crate::formula::Formula) -> bool {
    f.any(&|n| matches!(n, crate::formula::FormulaNode::Coord(_)))
}

/// `{ length = "..." }`: a routing element given by its length `l(q)`.
fn length_element(cx: &mut Ctx, e: &Spanned<RawRoute>, joints: &[Joint], text: &Spanned<String>) -> Option<Routing> {
    let r = e.get_ref();
    let others = [r.pulley.is_some(), r.pin.is_some(), r.rolling.is_some()];
    let extra = r.radius.is_some()
        || r.sign.is_some()
        || r.a.is_some()
        || r.b.is_some()
        || r.beta0.is_some()
        || r.from.is_some()
        || r.to.is_some();
    if others.iter().any(|&o| o) || extra {
        cx.push(
            Diag::new("a `length` element is its expression alone")
                .at(e.span(), "this element")
                .help("write the whole element's length in `length`, e.g. `{ length = \"0.006*th1 + 0.004*sin(th2)\" }`, or use a `pulley`, `pin` or `rolling` element"),
        );
        return None;
    }
    let key = crate::energies::Key {
        name: "length",
        want: Some(crate::units::Dim::LENGTH),
        rates: false,
    };
    let formula = crate::energies::expression(cx, joints, text, key)?;
    if !mentions_coord(&formula) {
        cx.push(
            Diag::new("this `length` element names no joint")
                .at(text.span(), "a constant length")
                .help("a routing element's length changes with at least one coordinate; a constant part of a tendon adds nothing to its Jacobian and can be left out"),
        );
        return None;
    }
    Some(Routing::Length { formula })
}

fn element(cx: &mut Ctx, e: &Spanned<RawRoute>, joints: &[Joint]) -> Option<Routing> {
    let r = e.get_ref();
    if let Some(text) = &r.length {
        return length_element(cx, e, joints, text);
    }
    let named: Vec<(&str, &Name)> = [("pulley", &r.pulley), ("pin", &r.pin), ("rolling", &r.rolling)]
        .into_iter()
        .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
        .collect();
    if named.len() != 1 {
        cx.push(
            Diag::new(format!(
                "a routing element names its joint with exactly one of {ELEMENTS}, found {}",
                named.len()
            ))
            .at(e.span(), "this element")
            .help("e.g. `{ pulley = \"th1\", radius = \"6 mm\", sign = -1 }`"),
        );
        return None;
    }
    let (kind, name) = named[0];
    match kind {
        "pulley" => {
            let ok = extra_keys(cx, e, kind, &["radius", "sign"]);
            let j = angle_joint(cx, name, joints, kind);
            let radius =
                required(cx, &r.radius, "radius", e, kind).and_then(|x| positive(cx, x, "radius", "a pulley radius"));
            let s = sign(cx, e);
            ok.then_some(())?;
            Some(Routing::Pulley {
                joint: j?,
                radius: radius?,
                sign: s?,
            })
        }
        "pin" => {
            let ok = extra_keys(cx, e, kind, &["a", "b", "beta0", "sign"]);
            let j = angle_joint(cx, name, joints, kind);
            let a =
                required(cx, &r.a, "a", e, kind).and_then(|x| positive(cx, x, "a", "a hole's distance from the axis"));
            let b =
                required(cx, &r.b, "b", e, kind).and_then(|x| positive(cx, x, "b", "a hole's distance from the axis"));
            let beta0 = required(cx, &r.beta0, "beta0", e, kind)
                .and_then(|x| cx.constant(x, Field::new("beta0", FieldKind::Angle)));
            let s = sign(cx, e);
            ok.then_some(())?;
            let (j, a, b, (beta0, b0), s) = (j?, a?, b?, beta0?, s?);
            let (ax, bx) = (cx.eval(&a), cx.eval(&b));
            // l = 0 exactly when a = b and beta0 + s q is a multiple of 2 pi:
            // there dl/dq is undefined (the tendon folds onto itself).
            let (lo, hi) = range(joints, j);
            let (p, q) = (b0 + s * lo, b0 + s * hi);
            let (p, q) = (p.min(q), p.max(q));
            let hits = (q / (2.0 * PI)).floor() >= (p / (2.0 * PI)).ceil();
            if (ax - bx).abs() <= 1e-9 * ax.max(bx) && hits {
                cx.push(
                    Diag::new("this pin-joint tendon path shrinks to zero length within the joint's range")
                        .at(beta0.span, "with a = b the holes meet where beta0 + sign q = 0")
                        .help("give the holes different distances `a`, `b`, or limits that keep beta0 + sign q away from 0"),
                );
                return None;
            }
            Some(Routing::Pin {
                joint: j,
                a,
                b,
                beta0: beta0.expr,
                sign: s,
            })
        }
        _ => {
            let ok = extra_keys(cx, e, kind, &["from", "to"]);
            let j = crate::rolling::rolling_joint(cx, name, joints);
            let from = required(cx, &r.from, "from", e, kind)
                .and_then(|v| cx.const_vec3(v, Field::new("from", FieldKind::Length)));
            let to =
                required(cx, &r.to, "to", e, kind).and_then(|v| cx.const_vec3(v, Field::new("to", FieldKind::Length)));
            ok.then_some(())?;
            let (j, (from, fx), (to, tx)) = (j?, from?, to?);
            let Some(g) = cx.rolling.iter().find(|g| g.joint == j).cloned() else {
                cx.push(
                    Diag::new(format!("joint `{}` is not a rolling contact joint", name.get_ref()))
                        .at(name.span(), "no [[frame]] rolls with this joint")
                        .help(format!(
                            "add `rolling = {{ joint = \"{}\", radius = ... }}` to the frame it drives, or route the tendon with `pulley` or `pin`",
                            name.get_ref()
                        )),
                );
                return None;
            };
            let (rad, alpha) = (cx.eval(&g.radius), cx.eval(&g.cone_half_angle));
            let (lo, hi) = range(joints, j);
            let min = (0..=3600)
                .map(|k| lo + (hi - lo) * k as f64 / 3600.0)
                .map(|th| norm(&rolling_vector(rad, alpha, th, fx, tx)))
                .fold(f64::INFINITY, f64::min);
            if min < 1e-3 * rad {
                cx.push(
                    Diag::new(
                        "this rolling-joint tendon path shrinks to (nearly) zero length within the joint's range",
                    )
                    .at(e.span(), format!("shortest length {min:.3e} m"))
                    .note("the length's derivative is undefined where the two holes meet")
                    .help("move the holes away from the contact line (e.g. off the joint's centre plane)"),
                );
                return None;
            }
            Some(Routing::Rolling {
                joint: j,
                radius: g.radius,
                cone_half_angle: g.cone_half_angle,
                from,
                to,
            })
        }
    }
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `-from + Rx(th/2) Ry(alpha) [0, 0, 2R] + Rx(th/2) Ry(2 alpha) Rx(th/2) to` (f64, for the checks).
fn rolling_vector(r: f64, alpha: f64, th: f64, from: [f64; 3], to: [f64; 3]) -> [f64; 3] {
    let rx = |a: f64, v: [f64; 3]| [v[0], a.cos() * v[1] - a.sin() * v[2], a.sin() * v[1] + a.cos() * v[2]];
    let ry = |a: f64, v: [f64; 3]| [a.cos() * v[0] + a.sin() * v[2], v[1], -a.sin() * v[0] + a.cos() * v[2]];
    let c = rx(th / 2.0, ry(alpha, [0.0, 0.0, 2.0 * r]));
    let d = rx(th / 2.0, ry(2.0 * alpha, rx(th / 2.0, to)));
    [c[0] + d[0] - from[0], c[1] + d[1] - from[1], c[2] + d[2] - from[2]]
}
