//! Kinematics kernels of the frames listed in `[outputs]`: forward
//! kinematics `fk_<frame>`, geometric Jacobians `jacobian_<frame>` and
//! static force maps `static_force_<frame>`, each in the cheaper of the
//! expanded and the link-by-link form; and the Jacobians' time derivatives
//! `jdot_<frame>`, `jdot_qd_<frame>`.

use super::ArgSet;
use crate::kernel::choice::{Report, WHOLE};
use crate::kernel::{Arg, Choice, Kernel, Shape, Staged};
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::{frame_ident, Lowering};
use crate::mechanics::staged_kin;
use crate::sym::{Ctx, Id, SymId};
use model_dsl::FrameId;

/// The three kinds of frame kernels.
#[derive(Clone, Copy)]
enum Kind {
    Fk,
    Jacobian,
    StaticForce,
}

/// Append the kinematics kernels the model asks for: every `fk` frame,
/// then every `jacobian` frame, then every `static_force` frame.
/// Each kernel is reported to `progress` as it starts and checked against
/// the limits when it is done.
pub(crate) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), LimitHit> {
    let outs = &low.model.outputs;
    for (kind, frames) in [
        (Kind::Fk, &outs.fk),
        (Kind::Jacobian, &outs.jacobian),
        (Kind::StaticForce, &outs.static_force),
    ] {
        for &f in frames {
            let name = format!("{}_{}", kind.prefix(), frame_ident(&low.model.frames[f.0].name));
            progress(&name);
            out.push(frame_kernel(cx, low, kin, set, kind, f));
            budget.check(cx, &name)?;
        }
    }
    for &f in &outs.jacobian_derivative {
        let name = format!("jdot_{}", frame_ident(&low.model.frames[f.0].name));
        progress(&name);
        jacobian_rate_kernels(cx, low, kin, set, f, out);
        budget.check(cx, &name)?;
    }
    Ok(())
}

impl Kind {
    /// The start of the kernel's name.
    fn prefix(self) -> &'static str {
        match self {
            Kind::Fk => "fk",
            Kind::Jacobian => "jacobian",
            Kind::StaticForce => "static_force",
        }
    }
}

/// `jdot_<frame>(q, qd)` (`dJ/dt = sum_k dJ/dq_k qd_k`, 6 x n) and
/// `jdot_qd_<frame>(q, qd)` (`dJ/dt qd`, the velocity-product part of the
/// frame's acceleration: `[a; dw] = J qdd + Jdot qd`), each the cheaper of
/// forward-mode tangents of the link-by-link Jacobian along `qd` and the
/// derivatives of the expanded one.
fn jacobian_rate_kernels(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    set: &ArgSet,
    f: FrameId,
    out: &mut Vec<Kernel>,
) {
    let n = low.n();
    let fname = &low.model.frames[f.0].name;
    let fname_doc = super::code_span(fname);
    let id = frame_ident(fname);
    let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
    let staged = staged_kin::geometric_jacobian(cx, low, kin, n, f.0);
    let seeds: Vec<(SymId, Id)> = (0..n).map(|i| (low.q[i], qd[i])).collect();
    let t = crate::kernel::jvp(cx, &staged, &seeds, "dt_");
    let mut stages = staged.stages.clone();
    stages.extend(t.stages);
    let jdot_staged = Staged {
        stages,
        values: t.values,
    };
    let j = kin.geometric_jacobian(cx, n, f);
    let jdot_plain: Vec<Id> = j
        .iter()
        .flatten()
        .map(|&e| {
            let terms: Vec<Id> = (0..n)
                .map(|k| {
                    let d = cx.diff(e, low.q[k]);
                    cx.mul(d, qd[k])
                })
                .collect();
            cx.sum(&terms)
        })
        .collect();
    let times_qd = |cx: &mut Ctx, m: &[Id]| -> Vec<Id> {
        (0..6)
            .map(|r| {
                let terms: Vec<Id> = (0..n).map(|c| cx.mul(m[r * n + c], qd[c])).collect();
                cx.sum(&terms)
            })
            .collect()
    };
    let jdqd_staged = Staged {
        stages: jdot_staged.stages.clone(),
        values: times_qd(cx, &jdot_staged.values),
    };
    let jdqd_plain = times_qd(cx, &jdot_plain);
    let names = (
        "forward-mode tangents of the link-by-link Jacobian",
        "the derivatives of the expanded Jacobian",
    );
    let rows = "rows 0..3 linear (m/s^2 per unit joint rate), rows 3..6 angular, base-frame coordinates";
    for (name, summary, what, shape, label, staged, plain) in [
        (
            format!("jdot_{id}"),
            format!("Time derivative `dJ/dt = sum_k dJ/dq_k qd_k` of frame {fname_doc}'s geometric Jacobian."),
            format!("Returns `Jdot` (6 x {n}, row-major; {rows}); column `k` belongs to `q[k]`."),
            Shape::Matrix(6, n),
            format!("Jdot_{id}"),
            jdot_staged,
            jdot_plain,
        ),
        (
            format!("jdot_qd_{id}"),
            format!("`Jdot qd` of frame {fname_doc}: the part of its acceleration `[a; dw] = J qdd + Jdot qd` that joint accelerations do not give."),
            "Returns `Jdot qd` (6: linear acceleration of the frame origin in m/s^2, then angular acceleration in rad/s^2, base-frame coordinates).".to_string(),
            Shape::Vector(6),
            format!("Jdqd_{id}"),
            jdqd_staged,
            jdqd_plain,
        ),
    ] {
        let c = Choice::cheaper(cx, staged, Staged::plain(plain)).named(names.0, names.1);
        let report = c.report(WHOLE);
        let Staged { stages, values } = c.value;
        out.push(Kernel {
            name,
            summary,
            doc: vec![what, report.to_string(), set.q_doc()],
            args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
            shape,
            label,
            stages,
            exprs: values,
            forms: vec![report],
        });
    }
}

/// Expanded products let trigonometric pairs cancel (axis-aligned twists);
/// for general twists and soft segments they swell with every link, the
/// link-by-link staged forms do not: each kernel takes the cheaper.
fn cheaper(cx: &mut Ctx, exprs: Vec<Id>, staged: Staged) -> (Report, Staged) {
    let c = Choice::cheaper(cx, staged, Staged::plain(exprs))
        .named("link-by-link products of the frame transforms", "the expanded products");
    (c.report(WHOLE), c.value)
}

/// The geometric Jacobian of frame `f` (6 x n, row-major), in the cheaper form.
pub(super) fn jacobian(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, f: FrameId) -> (Report, Staged) {
    let n = low.n();
    let j = kin.geometric_jacobian(cx, n, f);
    let staged = staged_kin::geometric_jacobian(cx, low, kin, n, f.0);
    cheaper(cx, j.iter().flatten().copied().collect(), staged)
}

fn frame_kernel(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, set: &ArgSet, kind: Kind, f: FrameId) -> Kernel {
    let model = low.model;
    let n = low.n();
    let fname = &model.frames[f.0].name;
    let fname_doc = super::code_span(fname);
    let id = frame_ident(fname);
    let (report, body) = match kind {
        Kind::Fk => {
            let t = kin.transform(cx, f);
            let staged = staged_kin::transform(cx, low, kin, f.0);
            cheaper(cx, t.iter().flatten().copied().collect(), staged)
        }
        Kind::Jacobian => jacobian(cx, low, kin, f),
        // the choice is the Jacobian's, a part of `tau = J^T F`: the
        // report names it and gives its own count
        Kind::StaticForce => {
            let (mut report, body) = jacobian(cx, low, kin, f);
            report.part = "Its Jacobian `J` is computed".into();
            (report, body)
        }
    };
    let Staged { stages, values } = body;
    let (name, summary, what, mut args, shape, label, exprs) = match kind {
        Kind::Fk => (
            format!("fk_{id}"),
            format!("Forward kinematics of frame {fname_doc}: its pose in the base frame."),
            "Returns the 4x4 homogeneous transform `T` (row-major, `T[row][col]`): rotation in `T[0..3][0..3]`, \
             position (m) in `T[0..3][3]`, last row `[0, 0, 0, 1]`."
                .to_string(),
            vec![set.q.clone()],
            Shape::Matrix(4, 4),
            format!("T_{id}"),
            values,
        ),
        Kind::Jacobian => (
            format!("jacobian_{id}"),
            format!("Geometric Jacobian of frame {fname_doc}'s origin, in the base frame."),
            format!(
                "Returns `J` (6 x {n}, row-major): rows 0..3 map joint rates to the linear velocity of the \
                 frame origin (m/s), rows 3..6 to the angular velocity of the frame (rad/s), both in base-frame \
                 coordinates; column `k` belongs to `q[k]`."
            ),
            vec![set.q.clone()],
            Shape::Matrix(6, n),
            format!("J_{id}"),
            values,
        ),
        Kind::StaticForce => {
            let j: Vec<&[Id]> = values.chunks(n.max(1)).collect();
            let w: Vec<SymId> = ["fx", "fy", "fz", "mx", "my", "mz"]
                .iter()
                .map(|s| cx.internal_symbol(&format!("w_{s}")))
                .collect();
            let wid: Vec<Id> = w.iter().map(|&s| cx.sym_expr(s)).collect();
            let tau: Vec<Id> = (0..n)
                .map(|c| {
                    let terms: Vec<Id> = (0..6).map(|r| cx.mul(j[r][c], wid[r])).collect();
                    cx.sum(&terms)
                })
                .collect();
            (
                format!("static_force_{id}"),
                format!("Joint torques that balance a wrench applied at frame {fname_doc}: `tau = J^T F`."),
                "`wrench` = `[fx, fy, fz, mx, my, mz]`: force (N) at the frame origin and moment (N m), both in \
                 base-frame coordinates. Returns `tau` (N m for revolute, N for prismatic coordinates)."
                    .to_string(),
                vec![
                    set.q.clone(),
                    Arg::Array {
                        name: "wrench".into(),
                        doc: "wrench".into(),
                        syms: w,
                    },
                ],
                Shape::Vector(n),
                format!("tau_{id}"),
                tau,
            )
        }
    };
    args = set.with_params(args);
    Kernel {
        name,
        summary,
        doc: vec![what, report.to_string(), set.q_doc()],
        args,
        shape,
        label,
        stages,
        exprs,
        forms: vec![report],
    }
}
