//! `[joints]`: kinds, limits, friction and couplings (resolved down to
//! independent joints, with self-reference and loop detection).

use crate::ctx::{Ctx, Sym};
use crate::diag::Diag;
use crate::ir::{Expr, Joint, JointId, JointKind};
use crate::names::did_you_mean;
use crate::numeric::{Field, Value};
use crate::raw::{Checked, Entries, Num, RawJoint, RawNum, Short, Spanned};
use crate::units::FieldKind;
use std::ops::Range;

type RawJoints = Entries<Spanned<Checked<Short<RawJoint>>>>;

const KINDS: &[(&str, JointKind)] = &[
    ("revolute", JointKind::Revolute),
    ("prismatic", JointKind::Prismatic),
    ("curvature", JointKind::Curvature),
    ("generic", JointKind::Generic),
];

/// Longest chain of couplings (in expression depth) accepted.
const MAX_COUPLING_DEPTH: usize = 2000;

/// The field kind of a joint's position (limits, coupling).
pub(crate) fn position_kind(k: JointKind) -> FieldKind {
    match k {
        JointKind::Revolute => FieldKind::Angle,
        JointKind::Prismatic => FieldKind::Length,
        JointKind::Curvature => FieldKind::Curvature,
        JointKind::Generic => FieldKind::Any,
    }
}

pub(crate) fn kind_name(k: JointKind) -> &'static str {
    KINDS.iter().find(|x| x.1 == k).map(|x| x.0).unwrap_or("?")
}

/// Lower every joint. Returned joints are indexed by [`JointId`].
pub(crate) fn lower(cx: &mut Ctx, raw: Option<&RawJoints>) -> Vec<Joint> {
    let Some(raw) = raw else {
        return Vec::new();
    };
    // Pass 1: names and kinds, so couplings may refer to any joint.
    let mut decls: Vec<(JointId, &Spanned<String>, JointKind, Option<&RawJoint>)> = Vec::new();
    for (name, def) in &raw.0 {
        let Checked::Ok(short) = def.get_ref() else {
            continue;
        };
        let (kind_str, kind_span, table) = match short {
            Short::Value(RawNum::Str(s)) => (s.as_str(), def.span(), None),
            Short::Value(_) => {
                cx.push(
                    Diag::new(format!("joint `{}` must be a kind or a table", name.get_ref()))
                        .at(def.span(), "expected a string or a table")
                        .help("write `J1 = \"revolute\"` or `J1 = { kind = \"revolute\", limits = [...] }`"),
                );
                cx.declare(name.get_ref(), name.span(), "joint", Sym::Poisoned);
                continue;
            }
            Short::Table(t) => (t.kind.get_ref().as_str(), t.kind.span(), Some(t)),
        };
        let Some(kind) = KINDS.iter().find(|k| k.0 == kind_str).map(|k| k.1) else {
            cx.push(
                Diag::new(format!("unknown joint kind `{kind_str}`"))
                    .at(kind_span, "not a joint kind")
                    .help_opt(did_you_mean(kind_str, KINDS.iter().map(|k| k.0)))
                    .note("joint kinds: revolute, prismatic, curvature, generic"),
            );
            cx.declare(name.get_ref(), name.span(), "joint", Sym::Poisoned);
            continue;
        };
        let id = JointId(cx.joint_names.len());
        if cx.declare(name.get_ref(), name.span(), "joint", Sym::Joint(id)) {
            cx.joint_names.push(name.get_ref().clone());
            cx.joint_dims.push(position_kind(kind).dim());
            decls.push((id, name, kind, table));
        }
    }
    // Pass 2: the fields of each joint.
    let mut joints = Vec::new();
    let mut couplings: Vec<Option<Value>> = Vec::new();
    for (_, name, kind, table) in &decls {
        let mut j = Joint {
            name: name.get_ref().clone(),
            kind: *kind,
            limits: None,
            coupling: None,
            viscous: None,
            coulomb: None,
            rotor_inertia: None,
            urdf_name: None,
        };
        let mut coupling = None;
        if let Some(t) = table {
            j.limits = limits(cx, t, *kind);
            if let Some(c) = &t.coupling {
                let f = Field::new("coupling", position_kind(*kind)).with_joints();
                coupling = cx.num(c, f);
                if coupling.is_none() {
                    // Keep it dependent so it is not mistaken for independent.
                    j.coupling = Some(Expr::Num(f64::NAN));
                }
            }
            let (visc, coul, rot) = match kind {
                JointKind::Revolute => (FieldKind::RotDamping, FieldKind::Torque, FieldKind::Inertia),
                JointKind::Prismatic => (FieldKind::LinDamping, FieldKind::Force, FieldKind::Mass),
                _ => (FieldKind::Any, FieldKind::Any, FieldKind::Any),
            };
            let coupled = t.coupling.as_ref().map(|c| c.span());
            j.viscous = nonneg(cx, &t.viscous, "viscous", visc, &coupled);
            j.coulomb = nonneg(cx, &t.coulomb, "coulomb", coul, &coupled);
            j.rotor_inertia = nonneg(cx, &t.rotor_inertia, "rotor_inertia", rot, &coupled);
            if let Some(u) = &t.urdf_name {
                if u.get_ref().is_empty() {
                    cx.push(
                        Diag::new("empty `urdf_name`")
                            .at(u.span(), "no name")
                            .help("remove it, or give the joint's URDF name"),
                    );
                } else if cx.name_is_clean(u.get_ref(), u.span(), "URDF joint") {
                    j.urdf_name = Some(u.get_ref().clone());
                }
            }
        }
        joints.push(j);
        couplings.push(coupling);
    }
    resolve(cx, &mut joints, couplings);
    joints
}

impl Joint {
    /// The name other software knows the joint by (a URDF's joint name, as
    /// generated modules list it in `JOINT_NAMES`): `urdf_name` if given,
    /// else `name`.
    pub fn external_name(&self) -> &str {
        self.urdf_name.as_deref().unwrap_or(&self.name)
    }
}

fn limits(cx: &mut Ctx, t: &RawJoint, kind: JointKind) -> Option<(f64, f64)> {
    let l = t.limits.as_ref()?;
    let items = l.get_ref();
    if items.len() != 2 {
        cx.push(
            Diag::new(format!("`limits` needs 2 values, found {}", items.len())).at(l.span(), "expected `[min, max]`"),
        );
        return None;
    }
    let f = Field::new("limits", position_kind(kind));
    let lo = cx.constant(&items[0], f);
    let hi = cx.constant(&items[1], f);
    let ((_, lo), (_, hi)) = (lo?, hi?);
    if lo > hi {
        cx.push(
            Diag::new("joint limits are reversed: min > max")
                .at(items[0].span(), "the minimum")
                .also(items[1].span(), "is larger than the maximum")
                .help("write `limits = [min, max]` with min <= max"),
        );
        return None;
    }
    Some((lo, hi))
}

/// A friction or rotor-inertia field: constant, >= 0, independent joints only.
fn nonneg(
    cx: &mut Ctx,
    raw: &Option<Num>,
    name: &str,
    kind: FieldKind,
    coupled: &Option<Range<usize>>,
) -> Option<Expr> {
    let raw = raw.as_ref()?;
    if let Some(c) = coupled {
        cx.push(
            Diag::new(format!("`{name}` is not allowed on a coupled joint"))
                .at(raw.span(), "on a joint with a coupling")
                .also(c.clone(), "the joint is coupled here")
                .help("friction and rotor inertia belong to the independent (motor-side) joints"),
        );
        return None;
    }
    let (v, x) = cx.constant(raw, Field::new(name, kind))?;
    if x < 0.0 {
        cx.push(
            Diag::new(format!("`{name}` must not be negative"))
                .at(v.span, format!("evaluates to {x}"))
                .help("friction coefficients and rotor inertias are >= 0"),
        );
        return None;
    }
    Some(v.expr)
}

/// Replace dependent joints in `e` by their resolved expressions.
fn subst(e: &Expr, resolved: &[Option<Expr>]) -> Expr {
    let b = |x: &Expr| Box::new(subst(x, resolved));
    match e {
        Expr::Joint(j) => match resolved.get(j.0) {
            Some(Some(r)) => r.clone(),
            _ => e.clone(),
        },
        Expr::Num(_) | Expr::Pi | Expr::Param(_) => e.clone(),
        Expr::Neg(a) => Expr::Neg(b(a)),
        Expr::Add(x, y) => Expr::Add(b(x), b(y)),
        Expr::Sub(x, y) => Expr::Sub(b(x), b(y)),
        Expr::Mul(x, y) => Expr::Mul(b(x), b(y)),
        Expr::Div(x, y) => Expr::Div(b(x), b(y)),
    }
}

fn depth(e: &Expr) -> usize {
    match e {
        Expr::Num(_) | Expr::Pi | Expr::Param(_) | Expr::Joint(_) => 1,
        Expr::Neg(a) => 1 + depth(a),
        Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => 1 + depth(a).max(depth(b)),
    }
}

/// Resolve couplings to independent joints; report self-references and loops.
fn resolve(cx: &mut Ctx, joints: &mut [Joint], couplings: Vec<Option<Value>>) {
    let n = joints.len();
    let dependent: Vec<bool> = (0..n)
        .map(|i| couplings[i].is_some() || joints[i].coupling.is_some())
        .collect();
    let mut failed = vec![false; n];
    // Self-references first: they are the clearest message.
    for (i, c) in couplings.iter().enumerate() {
        let Some(c) = c else { continue };
        if let Some((_, at)) = c.joints.iter().find(|(j, _)| j.0 == i) {
            cx.push(
                Diag::new(format!("coupling of `{}` refers to itself", joints[i].name))
                    .at(
                        at.clone(),
                        format!("`{}` is defined here in terms of itself", joints[i].name),
                    )
                    .help("a coupling expresses a dependent joint in other joints, e.g. `coupling = \"J11/3\"`"),
            );
            failed[i] = true;
        }
    }
    // Kahn-style: resolve a coupling once all the dependent joints it
    // mentions are resolved.
    let mut resolved: Vec<Option<Expr>> = vec![None; n];
    let mut depths = vec![0usize; n];
    let mut done = vec![false; n];
    for i in 0..n {
        if !dependent[i] {
            done[i] = true;
        }
    }
    loop {
        let mut progress = false;
        for i in 0..n {
            if done[i] || failed[i] {
                continue;
            }
            let Some(c) = &couplings[i] else {
                // Its expression failed to lower (already reported).
                failed[i] = true;
                continue;
            };
            let deps = c.distinct_joints();
            if deps.iter().any(|d| failed[d.0]) {
                failed[i] = true;
                progress = true;
                continue;
            }
            if deps.iter().all(|d| done[d.0]) {
                let d = depth(&c.expr) + deps.iter().map(|d| depths[d.0]).max().unwrap_or(0);
                if d > MAX_COUPLING_DEPTH {
                    cx.push(
                        Diag::new(format!("coupling chain of `{}` is too deep", joints[i].name))
                            .at(c.span.clone(), "too many couplings in a row"),
                    );
                    failed[i] = true;
                } else {
                    resolved[i] = Some(subst(&c.expr, &resolved));
                    depths[i] = d;
                    done[i] = true;
                }
                progress = true;
            }
        }
        if !progress {
            break;
        }
    }
    // What is left waits on itself through others: loops.
    let mut reported = vec![false; n];
    for start in 0..n {
        if done[start] || failed[start] || reported[start] {
            continue;
        }
        // Walk along not-yet-resolved dependencies until a joint repeats.
        let mut path = vec![start];
        let mut cur = start;
        let cycle = loop {
            let next = couplings[cur]
                .as_ref()
                .and_then(|c| c.distinct_joints().into_iter().find(|d| !done[d.0] && !failed[d.0]));
            let Some(next) = next else { break None };
            if let Some(pos) = path.iter().position(|p| *p == next.0) {
                break Some(path[pos..].to_vec());
            }
            path.push(next.0);
            cur = next.0;
        };
        let Some(cycle) = cycle else { continue };
        if cycle.iter().any(|c| reported[*c]) {
            continue;
        }
        let names: Vec<String> = cycle
            .iter()
            .chain(std::iter::once(&cycle[0]))
            .map(|c| format!("`{}`", joints[*c].name))
            .collect();
        let mut d = Diag::new(format!("coupling loop: {}", names.join(" -> ")));
        for (k, c) in cycle.iter().enumerate() {
            reported[*c] = true;
            let next = cycle[(k + 1) % cycle.len()];
            let cpl = couplings[*c].as_ref();
            let at = cpl
                .and_then(|v| v.joints.iter().find(|(j, _)| j.0 == next))
                .map(|x| x.1.clone())
                .or_else(|| cpl.map(|v| v.span.clone()))
                .unwrap_or(0..0);
            let label = format!("`{}` depends on `{}`", joints[*c].name, joints[next].name);
            d = if k == 0 { d.at(at, label) } else { d.also(at, label) };
        }
        cx.push(d.help("couplings must end in independent joints (joints without `coupling`)"));
    }
    for (i, j) in joints.iter_mut().enumerate() {
        if dependent[i] {
            j.coupling = Some(resolved[i].take().unwrap_or(Expr::Num(f64::NAN)));
        }
    }
}
