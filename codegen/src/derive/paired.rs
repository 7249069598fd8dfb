//! Kernels that return both partial derivatives of a dynamics function at
//! once, `inverse_dynamics_dq_dqd` and `forward_dynamics_dq_dqd`, as a
//! model-predictive-control or DDP step needs them: the two derivative
//! kernels, merged into one body ([`Staged::merged`]) so that what they
//! share is computed once — the trigonometry, link rotations and the
//! Newton-Euler pass; for forward dynamics also `qdd` itself and the
//! `L D L^T` factorisation of `D`. Built from the separate kernels of
//! either derivation ([`super::derivatives`], [`super::energy_derivatives`]),
//! which are then kept only if they were asked for too.

use crate::kernel::{Kernel, Part, Shape, Staged};
use crate::sym::Ctx;
use model_dsl::Dynamics;
use model_dsl::Outputs;

/// One pair: the merged kernel's name, the two separate kernels and the
/// labels of the parts.
struct Pair {
    name: &'static str,
    what: &'static str,
    parts: [(&'static str, &'static str); 2],
}

const PAIRS: [Pair; 2] = [
    Pair {
        name: "inverse_dynamics_dq_dqd",
        what: "inverse dynamics",
        parts: [("inverse_dynamics_dq", "dtau_dq"), ("inverse_dynamics_dqd", "dtau_dqd")],
    },
    Pair {
        name: "forward_dynamics_dq_dqd",
        what: "forward dynamics",
        parts: [("forward_dynamics_dq", "dqdd_dq"), ("forward_dynamics_dqd", "dqdd_dqd")],
    },
];

/// Replace, in `kernels`, the separate derivative kernels by the merged
/// ones `o` asks for (keeping the separate ones it asks for too).
pub(super) fn pair_derivatives(cx: &mut Ctx, o: &Outputs, kernels: &mut Vec<Kernel>) {
    let wanted = [
        (
            o.asks(Dynamics::InverseDynamicsDqDqd),
            o.asks(Dynamics::InverseDynamicsDerivatives),
        ),
        (
            o.asks(Dynamics::ForwardDynamicsDqDqd),
            o.asks(Dynamics::ForwardDynamicsDerivatives),
        ),
    ];
    for (pair, (merged, separate)) in PAIRS.iter().zip(wanted) {
        if !merged {
            continue;
        }
        let find = |ks: &[Kernel], name: &str| ks.iter().position(|k| k.name == name);
        let (Some(a), Some(b)) = (find(kernels, pair.parts[0].0), find(kernels, pair.parts[1].0)) else {
            continue;
        };
        let Some(k) = merge(cx, pair, &kernels[a], &kernels[b]) else {
            debug_assert!(false, "derivative kernels are n x n matrices");
            continue;
        };
        if separate {
            kernels.insert(b + 1, k);
        } else {
            kernels[a] = k;
            kernels.remove(b);
        }
    }
}

/// The paragraphs of a separate kernel's docs that describe its maths (all
/// but the layout sentence first and the coordinates last).
fn body_doc(k: &Kernel) -> String {
    let n = k.doc.len();
    k.doc.get(1..n.saturating_sub(1)).unwrap_or_default().join(" ")
}

fn merge(cx: &mut Ctx, pair: &Pair, a: &Kernel, b: &Kernel) -> Option<Kernel> {
    let Shape::Matrix(n, _) = a.shape else { return None };
    let separate = [a, b].map(|k| {
        Staged {
            stages: k.stages.clone(),
            values: k.exprs.clone(),
        }
        .shared_op_count(cx)
        .total()
    });
    let parts = [a, b].map(|k| Staged {
        stages: k.stages.clone(),
        values: k.exprs.clone(),
    });
    let Staged { stages, values } = Staged::merged(cx, &parts);
    let [(na, la), (nb, lb)] = pair.parts;
    let mut doc = vec![
        format!(
            "Returns the tuple `({la}, {lb})`, each {n} x {n}, row-major, entry `[i][k]` the derivative of component `i` by coordinate `k` (`{la}`) or by rate `k` (`{lb}`): what `{na}` and `{nb}` return."
        ),
        format!("`{la}`, as `{na}`: {}", body_doc(a)),
        format!("`{lb}`, as `{nb}`: {}", body_doc(b)),
        format!(
            "Here the two share one body, whose intermediates common to them are computed once; the separate kernels take {} + {} = {} ops.",
            separate[0],
            separate[1],
            separate[0] + separate[1]
        ),
    ];
    doc.extend(a.doc.last().cloned());
    let part = |label: &str| Part {
        label: label.into(),
        shape: Shape::Matrix(n, n),
    };
    Some(Kernel {
        name: pair.name.into(),
        summary: format!(
            "Both partial derivatives of {} by `q` and by `qd` together, for loops that need both (model-predictive control, DDP): one body computes what they share once.",
            pair.what
        ),
        doc,
        args: if a.args.len() >= b.args.len() {
            a.args.clone()
        } else {
            b.args.clone()
        },
        shape: Shape::Tuple(vec![part(la), part(lb)]),
        label: format!("{la}_{lb}"),
        stages,
        exprs: values,
        forms: a.forms.iter().chain(&b.forms).cloned().collect(),
    })
}
