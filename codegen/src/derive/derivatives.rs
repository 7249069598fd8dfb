//! Derivative kernels of the dynamics: `inverse_dynamics_dq`,
//! `inverse_dynamics_dqd`, `forward_dynamics_dq`, `forward_dynamics_dqd`,
//! `mass_matrix_inverse` and `mass_matrix_dot`, with their docs.

use super::ArgSet;
use crate::kernel::choice::WHOLE;
use crate::kernel::{Arg, Kernel, Shape, Staged};
use crate::mechanics::dynamics::{DynamicsTerms, Wrt};
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, SymId};
use model_dsl::Dynamics;

const FRICTION: &str = "Coulomb friction `coulomb sign(qd)` contributes nothing (its derivative is zero away from `qd = 0`, where it is not differentiable).";

fn tau_syms(cx: &mut Ctx, low: &Lowering) -> Vec<SymId> {
    low.q_names
        .iter()
        .map(|q| cx.internal_symbol(&model_dsl::names::join(&[q, "tau"])))
        .collect()
}

/// Append the derivative kernels the model asks for.
#[allow(clippy::too_many_arguments)]
pub(crate) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    dy: &DynamicsTerms,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), LimitHit> {
    let o = &low.model.outputs;
    let n = dy.n;
    let q_doc = set.q_doc();
    let layout = format!("Returns an {n} x {n} matrix, row-major: entry `[i][k]` is the derivative of component `i` by coordinate or rate `k`.");
    if o.inverse_dynamics_partials() {
        for (wrt, name, what, args) in [
            (
                Wrt::Q,
                "inverse_dynamics_dq",
                "`d tau / dq` of inverse dynamics `tau(q, qd, qdd)`",
                vec![set.q.clone(), set.qd.clone(), set.qdd.clone()],
            ),
            (
                Wrt::Qd,
                "inverse_dynamics_dqd",
                "`d tau / dqd` of inverse dynamics (it does not depend on `qdd`; `d tau / dqdd` is `mass_matrix`)",
                vec![set.q.clone(), set.qd.clone()],
            ),
        ] {
            progress(name);
            let chosen = dy.inverse_dynamics_partials(cx, low, wrt);
            let report = chosen.report(WHOLE);
            let Staged { stages, values } = chosen.value;
            out.push(Kernel {
                name: name.into(),
                summary: format!("{what}."),
                doc: vec![
                    layout.clone(),
                    format!("Units: N m (or N) per unit of the coordinate or rate. {FRICTION}"),
                    report.to_string(),
                    q_doc.clone(),
                ],
                args: set.with_params(args),
                shape: Shape::Matrix(n, n),
                label: "dtau".into(),
                stages,
                exprs: values,
                forms: vec![report],
            });
            budget.check(cx, name)?;
        }
    }
    if o.forward_dynamics_partials() {
        for (wrt, name, what) in [
            (
                Wrt::Q,
                "forward_dynamics_dq",
                "`d qdd / dq` of forward dynamics `qdd(q, qd, tau)`, as `-D^-1 d tau / dq` at the forward dynamics' `qdd`",
            ),
            (
                Wrt::Qd,
                "forward_dynamics_dqd",
                "`d qdd / dqd` of forward dynamics, as `-D^-1 d tau / dqd` (`d qdd / dtau` is `mass_matrix_inverse`)",
            ),
        ] {
            progress(name);
            let syms = tau_syms(cx, low);
            let tau = Arg::Array {
                name: "tau".into(),
                doc: "joint torques".into(),
                syms: syms.clone(),
            };
            let (stages, values, reports) = dy.forward_dynamics_partials(cx, low, &syms, wrt);
            let how: Vec<String> = reports.iter().map(|r| r.to_string()).collect();
            out.push(Kernel {
                name: name.into(),
                summary: format!("{what}."),
                doc: vec![
                    layout.clone(),
                    format!("Units: 1/s^2 per rad (or per m), and 1/s per rad/s (or m/s). {FRICTION}"),
                    "Defined where `D(q)` is positive definite, as `forward_dynamics` is (not finite where a pivot is zero; no panic).".into(),
                    how.join(" "),
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone(), set.qd.clone(), tau]),
                shape: Shape::Matrix(n, n),
                label: "dqdd".into(),
                stages,
                exprs: values,
                forms: reports,
            });
            budget.check(cx, name)?;
        }
    }
    if o.asks(Dynamics::MassMatrixInverse) {
        progress("mass_matrix_inverse");
        let (stages, values, report) = dy.mass_matrix_inverse(cx);
        out.push(Kernel {
            name: "mass_matrix_inverse".into(),
            summary: "Inverse mass matrix `D(q)^-1` (`d qdd / dtau` of forward dynamics).".into(),
            doc: vec![
                format!("Returns `D^-1` ({n} x {n}) by an unrolled `L D L^T` factorisation and one solve per column of the identity. Defined where `D` is positive definite (not finite where a pivot is zero; no panic)."),
                report.to_string(),
                q_doc.clone(),
            ],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Matrix(n, n),
            label: "Dinv".into(),
            stages,
            exprs: values,
            forms: vec![report],
        });
        budget.check(cx, "mass_matrix_inverse")?;
    }
    if o.asks(Dynamics::MassMatrixDerivative) {
        progress("mass_matrix_dot");
        let chosen = dy.mass_matrix_dot(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values } = chosen.value;
        out.push(Kernel {
            name: "mass_matrix_dot".into(),
            summary:
                "Time derivative of the mass matrix `dD/dt = sum_i dD/dq_i qd_i` (`dD/dt - 2 C` is skew-symmetric)."
                    .into(),
            doc: vec![
                format!("Returns `dD/dt` ({n} x {n}, symmetric). Units kg m^2/s (or kg m/s, kg/s)."),
                report.to_string(),
                q_doc,
            ],
            args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
            shape: Shape::Matrix(n, n),
            label: "Ddot".into(),
            stages,
            exprs: values,
            forms: vec![report],
        });
        budget.check(cx, "mass_matrix_dot")?;
    }
    Ok(())
}
