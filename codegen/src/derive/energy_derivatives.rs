//! Derivative kernels of a model given by its energies:
//! `inverse_dynamics_dq`, `inverse_dynamics_dqd`, `forward_dynamics_dq`,
//! `forward_dynamics_dqd`, `mass_matrix_inverse` and `mass_matrix_dot`,
//! the same outputs as a rigid model's ([`super::derivatives`]) but formed
//! from the symbolic `M(q)`, `C(q, qd) qd`, `G(q)`, `dR/dqd` and
//! `Q = B(q) u` of [`EnergyTerms`].
//!
//! With `Q(q, qd, qdd) = M qdd + C qd + G + dR/dqd` (inverse dynamics) the
//! partials are symbolic derivatives of `Q`. Forward dynamics solves
//! `M qdd = F - h` with `h = C qd + G + dR/dqd` and the generalized force
//! `F` (`B(q) u` with inputs, else `tau`); differentiating
//! `Q(q, qd, qdd(q, qd, F)) = F` gives
//! `d qdd / dx = M^-1 (dF/dx - dQ/dx)` at the forward dynamics' `qdd`
//! (Carpentier and Mansard 2018, "Analytical derivatives of rigid body
//! dynamics algorithms", eq. 8, for the same identity on rigid bodies),
//! where `dF/dq = d(B(q) u)/dq` is not zero when the input map depends on
//! the configuration. Every solve reuses one unrolled `L D L^T` of `M`.

use super::ArgSet;
use crate::kernel::choice::Report;
use crate::kernel::{bind_named, Arg, Kernel, Shape, Stage};
use crate::mechanics::energies::EnergyTerms;
use crate::mechanics::ldlt;
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, Id, SymId};
use model_dsl::Dynamics;
use std::collections::HashMap;

/// The generalized force of the forward dynamics: its argument and `F`.
pub(super) struct Force<'a> {
    pub arg: &'a Arg,
    pub value: &'a [Id],
    pub doc: &'a str,
}

const NOTE: &str = "Derived from the energies of the model file.";

fn symbols(cx: &mut Ctx, syms: &[SymId]) -> Vec<Id> {
    syms.iter().map(|&s| cx.sym_expr(s)).collect()
}

/// `[d f_i / d x_k]`, row-major.
fn jacobian(cx: &mut Ctx, f: &[Id], xs: &[SymId]) -> Vec<Id> {
    let mut out = Vec::with_capacity(f.len() * xs.len());
    for &fi in f {
        for &x in xs {
            out.push(cx.diff(fi, x));
        }
    }
    out
}

/// Append the derivative kernels the model asks for. `tau` is the
/// inverse dynamics `Q(q, qd, qdd)`.
#[allow(clippy::too_many_arguments)]
pub(super) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    et: &EnergyTerms,
    tau: &[Id],
    force: &Force,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), LimitHit> {
    let o = &low.model.outputs;
    let n = low.n();
    let m = et.lagrangian.full_d();
    let layout = format!("Returns an {n} x {n} matrix, row-major: entry `[i][k]` is the derivative of component `i` by coordinate or rate `k`.");
    let mut push = |name: &str,
                    summary: String,
                    doc: Vec<String>,
                    args: Vec<Arg>,
                    label: &str,
                    stages: Vec<Stage>,
                    exprs: Vec<Id>| {
        let mut d = doc;
        d.push(NOTE.into());
        d.push(set.q_doc());
        out.push(Kernel {
            name: name.into(),
            summary,
            doc: d,
            args: set.with_params(args),
            shape: Shape::Matrix(n, n),
            label: label.into(),
            stages,
            exprs,
            forms: Vec::<Report>::new(),
        });
    };
    if o.inverse_dynamics_partials() {
        progress("inverse_dynamics_dq");
        let dq = jacobian(cx, tau, &low.q);
        push(
            "inverse_dynamics_dq",
            "`d Q / dq` of inverse dynamics `Q(q, qd, qdd) = M qdd + C qd + G + dR/dqd`.".into(),
            vec![layout.clone(), "Units: N m (or N) per unit of the coordinate.".into()],
            vec![set.q.clone(), set.qd.clone(), set.qdd.clone()],
            "dtau",
            Vec::new(),
            dq,
        );
        budget.check(cx, "inverse_dynamics_dq")?;
        progress("inverse_dynamics_dqd");
        let dqd = jacobian(cx, tau, &low.qd);
        push(
            "inverse_dynamics_dqd",
            "`d Q / dqd` of inverse dynamics (it does not depend on `qdd`; `d Q / dqdd` is `mass_matrix`).".into(),
            vec![layout.clone(), "Units: N m (or N) per unit of the rate.".into()],
            vec![set.q.clone(), set.qd.clone()],
            "dtau",
            Vec::new(),
            dqd,
        );
        budget.check(cx, "inverse_dynamics_dqd")?;
    }
    // M, bound and factored once per kernel
    let flat: Vec<Id> = m.iter().flatten().copied().collect();
    let factored = |cx: &mut Ctx| {
        let mut stages = Vec::new();
        let factor = ldlt::bind_and_factor(cx, &mut stages, &flat, n);
        (stages, factor)
    };
    if o.forward_dynamics_partials() {
        for (name, xs, tag, what, units) in [
            (
                "forward_dynamics_dq",
                &low.q,
                "q",
                "`d qdd / dq` of forward dynamics, as `M^-1 (dF/dq - dQ/dq)` at the forward dynamics' `qdd`",
                "Units: 1/s^2 per rad (or per m).",
            ),
            (
                "forward_dynamics_dqd",
                &low.qd,
                "v",
                "`d qdd / dqd` of forward dynamics, as `-M^-1 dQ/dqd` (`d qdd / dF` is `mass_matrix_inverse`)",
                "Units: 1/s per rad/s (or per m/s).",
            ),
        ] {
            progress(name);
            let (mut stages, factor) = factored(cx);
            // qdd = M^-1 (F - h), h = Q at qdd = 0
            let zero: HashMap<SymId, Id> = low.qdd.iter().map(|&s| (s, cx.zero())).collect();
            let h = cx.subst_many(tau, &zero, &mut HashMap::new());
            let rhs: Vec<Id> = (0..n).map(|i| cx.sub(force.value[i], h[i])).collect();
            let qdd = factor.solve(cx, &mut stages, &rhs, "");
            let mut bindings = Vec::new();
            let mut at = HashMap::new();
            for (i, &v) in qdd.iter().enumerate() {
                at.insert(low.qdd[i], bind_named(cx, &mut bindings, &format!("fd_qdd{i}"), v));
            }
            stages.push(Stage { bindings });
            let dtau = jacobian(cx, tau, xs);
            let dtau = cx.subst_many(&dtau, &at, &mut HashMap::new());
            let dforce = jacobian(cx, force.value, xs);
            let values = factor.solve_columns(cx, &mut stages, tag, |cx, i, k| {
                cx.sub(dforce[i * n + k], dtau[i * n + k])
            });
            push(
                name,
                format!("{what}, with {}.", force.doc),
                vec![
                    layout.clone(),
                    units.into(),
                    "Defined where `M(q)` is positive definite, as `forward_dynamics` is (not finite where a pivot is zero; no panic).".into(),
                ],
                vec![set.q.clone(), set.qd.clone(), force.arg.clone()],
                "dqdd",
                stages,
                values,
            );
            budget.check(cx, name)?;
        }
    }
    if o.asks(Dynamics::MassMatrixInverse) {
        progress("mass_matrix_inverse");
        let (mut stages, factor) = factored(cx);
        let values = factor.inverse(cx, &mut stages);
        push(
            "mass_matrix_inverse",
            "Inverse mass matrix `M(q)^-1` (`d qdd / dF` of forward dynamics).".into(),
            vec![format!("Returns `M^-1` ({n} x {n}) by an unrolled `L D L^T` factorisation and one solve per column of the identity. Defined where `M` is positive definite (not finite where a pivot is zero; no panic).")],
            vec![set.q.clone()],
            "Minv",
            stages,
            values,
        );
        budget.check(cx, "mass_matrix_inverse")?;
    }
    if o.asks(Dynamics::MassMatrixDerivative) {
        progress("mass_matrix_dot");
        let qd = symbols(cx, &low.qd);
        let mut values = vec![cx.zero(); n * n];
        for i in 0..n {
            for j in i..n {
                let terms: Vec<Id> = (0..n)
                    .map(|k| {
                        let d = cx.diff(m[i][j], low.q[k]);
                        cx.mul(d, qd[k])
                    })
                    .collect();
                values[i * n + j] = cx.sum(&terms);
                values[j * n + i] = values[i * n + j];
            }
        }
        push(
            "mass_matrix_dot",
            "Time derivative of the mass matrix `dM/dt = sum_k dM/dq_k qd_k` (`dM/dt - 2 C` is skew-symmetric).".into(),
            vec![format!("Returns `dM/dt` ({n} x {n}, symmetric).")],
            vec![set.q.clone(), set.qd.clone()],
            "Mdot",
            Vec::new(),
            values,
        );
        budget.check(cx, "mass_matrix_dot")?;
    }
    Ok(())
}
