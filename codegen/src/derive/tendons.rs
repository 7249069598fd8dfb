//! Kernels of tendon-driven joints: tendon lengths, motor positions, their
//! Jacobians, joint torques from tensions, the tension map of a fingertip
//! force and the motor-to-joint inversion of antagonistic pulley pairs.

use super::ArgSet;
use crate::kernel::{Arg, Kernel, Part, Shape, Stage};
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::lower::{frame_ident, Lowering};
use crate::mechanics::{tendons, tension};
use crate::sym::{Ctx, Id, SymId};

fn kernel(
    set: &ArgSet,
    name: &str,
    summary: String,
    doc: String,
    args: Vec<Arg>,
    shape: Shape,
    exprs: Vec<Id>,
) -> Kernel {
    Kernel {
        name: name.into(),
        summary,
        doc: vec![doc, set.q_doc()],
        args: set.with_params(args),
        shape,
        label: name.into(),
        stages: vec![],
        exprs,
        forms: vec![],
    }
}

/// Append the tendon kernels of a model with `[[tendon]]`s.
pub(crate) fn kernels(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, set: &ArgSet, out: &mut Vec<Kernel>) {
    let model = low.model;
    let (m, n) = (model.tendons.len(), low.n());
    if m == 0 || n == 0 {
        return;
    }
    let names: Vec<String> = model.tendons.iter().map(|t| super::code_span(&t.name)).collect();
    let order = format!("Tendons in file order: {}.", names.join(", "));
    let lens: Vec<Id> = model.tendons.iter().map(|t| tendons::length(cx, low, t)).collect();
    let pos: Vec<Id> = model
        .tendons
        .iter()
        .zip(&lens)
        .map(|(t, &l)| tendons::motor_position(cx, low, t, l))
        .collect();
    let grad = |cx: &mut Ctx, e: &[Id]| -> Vec<Id> {
        e.iter()
            .flat_map(|&x| low.q.iter().map(move |&s| (x, s)))
            .map(|(x, s)| cx.diff(x, s))
            .collect()
    };
    let rates = grad(cx, &lens);
    let prates = grad(cx, &pos);
    let q = set.q.clone();
    out.push(kernel(
        set,
        "tendon_lengths",
        format!("Lengths `l(q)` of the {m} tendons, m: the sum of each tendon's routing elements."),
        format!(
            "{order} Pulley `l = sign r q`; pin joint `l = sqrt(a^2 + b^2 - 2 a b cos(beta0 + sign q))` (law of \
             cosines); rolling contact joint `l = |-u + Rx(theta/2) Ry(alpha) [0, 0, 2R] + Rx(theta/2) Ry(2 alpha) \
             Rx(theta/2) v|` between the holes `u` (proximal frame) and `v` (distal frame)."
        ),
        vec![q.clone()],
        Shape::Vector(m),
        lens,
    ));
    out.push(kernel(
        set,
        "motor_positions",
        format!("Motor angles `p(q)` of the {m} tendons' spools, rad (winding in is positive)."),
        format!("{order} `p = offset + (l(0) - l(q)) / r_spool`: `p = offset` at `q = 0`."),
        vec![q.clone()],
        Shape::Vector(m),
        pos,
    ));
    out.push(kernel(
        set,
        "tendon_jacobian",
        format!("Tendon Jacobian `L = dl/dq` ({m} x {n}, row-major), m/rad: `l_dot = L q_dot`."),
        format!("{order} Row `i` is the gradient of tendon `i`'s length; `-L[i][k]` is its moment arm about `q_k`."),
        vec![q.clone()],
        Shape::Matrix(m, n),
        rates.clone(),
    ));
    out.push(kernel(
        set,
        "motor_jacobian",
        format!("Motor Jacobian `J_m = dp/dq` ({m} x {n}, row-major), rad/rad: `p_dot = J_m q_dot`."),
        format!(
            "{order} `J_m = -L / r_spool` row by row. With motor torques `T_m` (N m, winding in positive) the \
             joint torques are `tau = J_m^T T_m`, and power balances: `tau^T q_dot = T_m^T p_dot`."
        ),
        vec![q.clone()],
        Shape::Matrix(m, n),
        prates,
    ));
    let t_syms: Vec<SymId> = (0..m).map(|i| cx.internal_symbol(&format!("tension_{i}"))).collect();
    let t: Vec<Id> = t_syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let tau: Vec<Id> = (0..n)
        .map(|k| {
            let terms: Vec<Id> = (0..m).map(|i| cx.mul(rates[i * n + k], t[i])).collect();
            let s = cx.sum(&terms);
            cx.neg(s)
        })
        .collect();
    out.push(kernel(
        set,
        "tendon_torques",
        "Joint torques `tau = -L^T T` from tendon tensions `T` (N), N m.".to_string(),
        format!(
            "{order} `tensions`: each tendon's tension, N (a tendon pulls: `T >= 0`). Equal to `J_m^T T_m` with \
             the motor torques `T_m = r_spool T`."
        ),
        vec![
            q.clone(),
            Arg::Array {
                name: "tensions".into(),
                doc: "tendon tensions".into(),
                syms: t_syms,
            },
        ],
        Shape::Vector(n),
        tau,
    ));
    if let Some(k) = inversion_kernel(cx, low, set, &order) {
        out.push(k);
    }
    let pre: Vec<Id> = model.tendons.iter().map(|t| low.expr(cx, &t.pretension)).collect();
    for &f in &model.outputs.tensions {
        let (_, body) = super::kinematics::jacobian(cx, low, kin, f);
        let mut stages: Vec<Stage> = body.stages;
        let jv: Vec<Id> = body.values[..3 * n].to_vec();
        let res = tension::tensions(cx, &mut stages, &rates, &jv, &pre, n, m);
        let fname = &model.frames[f.0].name;
        let fname_doc = super::code_span(fname);
        let id = frame_ident(fname);
        let layout = if m == n {
            format!(
                "Returns `(T, slack, regular)`: the tensions `T = A^-1 J_v^T F` (N, m = {m}, by the adjugate), \
                 `slack = min_i (T_i - P_i)` (>= 0: every tendon holds at least its pretension `P_i`), and \
                 `regular`, whether `A` is invertible (false at a singular configuration, where `T = 0`, and \
                 exactly at the threshold)."
            )
        } else {
            format!(
                "Returns `(T, T_0, n, margin, regular)`, each vector of m = {m} entries in tendon order: \
                 `T_0 = A^T (A A^T)^-1 J_v^T F`, the minimum-norm tensions (N); `n`, the unit null vector of `A` \
                 (`A n = 0`, entries summing to >= 0); `margin = min_i n_i`; `T = T_0 + lambda n` with \
                 `lambda = max_i (P_i - T0_i) / n_i`, the least tensions with every `T_i >= P_i` (the \
                 pretensions) when `margin > 1e-6` (the routing is force-closed: any force can be held with \
                 positive tensions), else `T = T_0`; `regular`, whether `A` has full rank (false at a singular \
                 configuration, where `T = T_0 = n = 0`, and exactly at the threshold). Use `T` only when \
                 `regular` and `margin > 1e-6`."
            )
        };
        let vector = |label: &str| Part {
            label: label.into(),
            shape: Shape::Vector(m),
        };
        let scalar = |label: &str, shape: Shape| Part {
            label: label.into(),
            shape,
        };
        let parts = if m == n {
            vec![
                vector("T"),
                scalar("slack", Shape::Scalar),
                scalar("regular", Shape::Flag),
            ]
        } else {
            vec![
                vector("T"),
                vector("T0"),
                vector("n"),
                scalar("margin", Shape::Scalar),
                scalar("regular", Shape::Flag),
            ]
        };
        out.push(Kernel {
            name: format!("tensions_{id}"),
            summary: format!(
                "Tendon tensions that hold the force `F` at frame {fname_doc}: `A T = J_v^T F` with `A = -L^T`."
            ),
            doc: vec![
                format!(
                    "{order} `force` = `[fx, fy, fz]`, N, in base-frame coordinates, applied by the finger at the \
                     origin of {fname_doc}; `J_v` is its position Jacobian. {layout} Never NaN for finite input: the \
                     solve is regular when `det(A A^T) > {:e} (sum A_ij^2)^n`.",
                    tension::SINGULAR_REL
                ),
                set.q_doc(),
            ],
            args: set.with_params(vec![
                q.clone(),
                Arg::Array {
                    name: "force".into(),
                    doc: "fingertip force".into(),
                    syms: res.force,
                },
            ]),
            shape: Shape::Tuple(parts),
            label: format!("tensions_{id}"),
            stages,
            exprs: res.out,
            forms: vec![],
        });
    }
}

/// Motor-to-joint inversion where the routing admits it: a coordinate with
/// tendons that each run over one pulley on it alone, in both directions
/// (an antagonistic pair or more). Each gives `p_i = offset_i - a_i q`
/// with `a_i = sign_i r_i / r_spool_i`; the least-squares joint angle is
/// `q = -sum a_i (p_i - offset_i) / sum a_i^2`.
fn inversion_kernel(cx: &mut Ctx, low: &Lowering, set: &ArgSet, order: &str) -> Option<Kernel> {
    let model = low.model;
    let ind = model.independent_joints();
    let p_syms: Vec<SymId> = (0..model.tendons.len())
        .map(|i| cx.internal_symbol(&format!("motor_{i}")))
        .collect();
    let mut exprs = Vec::new();
    let mut names = Vec::new();
    for j in &ind {
        let mut terms = Vec::new();
        let mut signs = (false, false);
        for (i, t) in model.tendons.iter().enumerate() {
            let [model_dsl::Routing::Pulley { joint, radius, sign }] = t.route.as_slice() else {
                continue;
            };
            if joint != j {
                continue;
            }
            if *sign > 0.0 {
                signs.0 = true;
            } else {
                signs.1 = true;
            }
            let r = low.expr(cx, radius);
            let rs = low.expr(cx, &t.spool_radius);
            let inv = cx.powi(rs, -1);
            let a = cx.mul(r, inv);
            let a = if *sign < 0.0 { cx.neg(a) } else { a };
            let off = low.expr(cx, &t.offset);
            let p = cx.sym_expr(p_syms[i]);
            let y = cx.sub(p, off);
            terms.push((a, y));
        }
        if !(signs.0 && signs.1) {
            continue;
        }
        let num: Vec<Id> = terms.iter().map(|&(a, y)| cx.mul(a, y)).collect();
        let den: Vec<Id> = terms.iter().map(|&(a, _)| cx.powi(a, 2)).collect();
        let (num, den) = (cx.sum(&num), cx.sum(&den));
        let inv = cx.powi(den, -1);
        let q = cx.mul(num, inv);
        exprs.push(cx.neg(q));
        names.push(super::code_span(&model.joints[j.0].name));
    }
    if exprs.is_empty() {
        return None;
    }
    let k = exprs.len();
    Some(Kernel {
        name: "joints_from_motors".into(),
        summary: format!("Joint angles of the {k} antagonistically driven coordinates from the motor angles, rad."),
        doc: vec![format!(
            "{order} `p`: every tendon's motor angle (rad), as `motor_positions` returns them. Returns, in order, \
             {}: each is driven by tendons that run over one pulley on it alone, in both directions, so \
             `p_i = offset_i - a_i q` with `a_i = sign_i r_i / r_spool_i`; the result is the least-squares \
             `q = -sum a_i (p_i - offset_i) / sum a_i^2` (exact when the tendons are taut and inextensible).",
            names.join(", ")
        )],
        args: set.with_params(vec![Arg::Array {
            name: "p".into(),
            doc: "motor angles".into(),
            syms: p_syms,
        }]),
        shape: Shape::Vector(k),
        label: "q_from_motors".into(),
        stages: vec![],
        exprs,
        forms: vec![],
    })
}
