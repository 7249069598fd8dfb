//! Derivatives of the dynamics, for model-predictive control, DDP and
//! trajectory optimisation (and `D^-1` and `dD/dt` on their own):
//!
//! - `d tau / dq`, `d tau / dqd` of inverse dynamics (`d tau / dqdd = D`),
//!   the cheaper of forward-mode tangents of the staged Newton-Euler pass
//!   (one tangent pass per coordinate) and the derivatives of the
//!   Lagrangian terms;
//! - `d qdd / dq = -D^-1 d tau / dq` and `d qdd / dqd = -D^-1 d tau / dqd`
//!   of forward dynamics, with `d tau / d(q, qd)` taken at the forward
//!   dynamics' own `qdd` (differentiate `D qdd + b(q, qd) = tau` at fixed
//!   `tau`), solved with the factorisation forward dynamics already made;
//!   `d qdd / dtau = D^-1`;
//! - `D^-1` by solving `D X = I` with the unrolled `L D L^T`;
//! - `dD/dt = sum_i dD/dq_i qd_i`, tangents of the staged `D` along `qd` or
//!   the derivatives of the symbolic `D`.
//!
//! Coulomb friction `coulomb sign(qd)` has derivative zero away from
//! `qd = 0` and is taken so everywhere (`sign` is not differentiable at 0).

use super::DynamicsTerms;
use crate::kernel::choice::{Report, DYNAMICS_FORMS};
use crate::kernel::{bind_named, jvp, Choice, Stage, Staged};
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, Id, SymId};
use std::collections::HashMap;

/// What a partial derivative is taken with respect to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Wrt {
    /// The coordinates `q`.
    Q,
    /// The rates `qd`.
    Qd,
}

impl Wrt {
    fn symbols<'a>(self, low: &'a Lowering<'_>) -> &'a [SymId] {
        match self {
            Wrt::Q => &low.q,
            Wrt::Qd => &low.qd,
        }
    }

    fn tag(self) -> &'static str {
        match self {
            Wrt::Q => "q",
            Wrt::Qd => "v",
        }
    }

    fn tangent_prefix(self) -> &'static str {
        match self {
            Wrt::Q => "tq",
            Wrt::Qd => "tv",
        }
    }
}

const ID_TANGENTS: &str = "forward-mode tangents of the staged Newton-Euler pass";
const LAGRANGIAN_PARTIALS: &str = "the derivatives of the Lagrangian terms";

/// `values` with every symbol of `map` replaced, in the stages too.
fn substituted(cx: &mut Ctx, st: &Staged, map: &HashMap<SymId, Id>) -> Staged {
    let mut memo = HashMap::new();
    let stages = st
        .stages
        .iter()
        .map(|stage| Stage {
            bindings: stage
                .bindings
                .iter()
                .map(|&(s, e)| (s, cx.subst_many(&[e], map, &mut memo)[0]))
                .collect(),
        })
        .collect();
    let values = cx.subst_many(&st.values, map, &mut memo);
    Staged { stages, values }
}

impl DynamicsTerms {
    /// `dD/dt = sum_i dD/dq_i qd_i` by forward-mode tangents (`dt_`) of the
    /// chosen staged `D` along `qd`: the stages of `D`, then its tangents.
    pub(crate) fn mass_matrix_dot_staged(&self, cx: &mut Ctx, low: &Lowering) -> Staged {
        let dm = self.mass_matrix_chosen(cx).value;
        let seeds: Vec<(SymId, Id)> = (0..self.n).map(|i| (low.q[i], cx.sym_expr(low.qd[i]))).collect();
        let t = jvp(cx, &dm, &seeds, "dt_");
        let mut stages = dm.stages;
        stages.extend(t.stages);
        Staged {
            stages,
            values: t.values,
        }
    }

    /// `d tau / dx` (row-major `n x n`, entry `(i, k) = d tau_i / dx_k`).
    pub(crate) fn inverse_dynamics_partials(&self, cx: &mut Ctx, low: &Lowering, wrt: Wrt) -> Choice {
        let n = self.n;
        let xs = wrt.symbols(low).to_vec();
        // d tau / dqd = d (C qd + F(qd)) / dqd: the pass without qdd and gravity
        let base = match wrt {
            Wrt::Q => self.inverse_dynamics_staged(cx, low),
            Wrt::Qd => {
                let values = (0..n)
                    .map(|i| {
                        let fr = self.friction(cx, low, i);
                        cx.add(self.rnea.cqd.values[i], fr)
                    })
                    .collect();
                Staged {
                    stages: self.rnea.cqd.stages.clone(),
                    values,
                }
            }
        };
        let one = cx.one();
        let mut stages = base.stages.clone();
        let mut values = vec![cx.zero(); n * n];
        for (k, &x) in xs.iter().enumerate() {
            let t = jvp(cx, &base, &[(x, one)], &format!("{}{k}_", wrt.tangent_prefix()));
            stages.extend(t.stages);
            for i in 0..n {
                values[i * n + k] = t.values[i];
            }
        }
        let staged = Staged { stages, values };
        let chosen = if self.lagrangian.differentiable {
            let cqd = self.lagrangian.coriolis_vector(cx, low);
            let tau = self.inverse_dynamics_lagrangian(cx, low, &cqd);
            let mut m = vec![cx.zero(); n * n];
            for i in 0..n {
                for (k, &x) in xs.iter().enumerate() {
                    m[i * n + k] = cx.diff(tau[i], x);
                }
            }
            Choice::cheaper(cx, staged, Staged::plain(m))
        } else {
            Choice::staged_only_because(cx, staged, self.why_not())
        };
        chosen.named(ID_TANGENTS, LAGRANGIAN_PARTIALS)
    }

    /// `d qdd / dx = -D^-1 d tau / dx` at the forward dynamics' `qdd`
    /// (row-major `n x n`), with the reports of the parts.
    pub(crate) fn forward_dynamics_partials(
        &self,
        cx: &mut Ctx,
        low: &Lowering,
        tau: &[SymId],
        wrt: Wrt,
    ) -> (Vec<Stage>, Vec<Id>, Vec<Report>) {
        let n = self.n;
        let (mut stages, x, mut how, factor) = self.forward_dynamics_factored(cx, low, tau);
        // qdd, bound, stands in for the symbol qdd in d tau / dx
        let mut bindings = Vec::new();
        let mut map = HashMap::new();
        for i in 0..n {
            let v = bind_named(cx, &mut bindings, &format!("fd_qdd{i}"), x[i]);
            map.insert(low.qdd[i], v);
        }
        stages.push(Stage { bindings });
        let partial = self.inverse_dynamics_partials(cx, low, wrt);
        how.push(partial.report(match wrt {
            Wrt::Q => "`d tau / dq` is computed",
            Wrt::Qd => "`d tau / dqd` is computed",
        }));
        let st = substituted(cx, &partial.value, &map);
        stages.extend(st.stages);
        let out = factor.solve_columns(cx, &mut stages, wrt.tag(), |cx, i, k| cx.neg(st.values[i * n + k]));
        (stages, out, how)
    }

    /// `D^-1` (row-major `n x n`) by the unrolled `L D L^T` of the chosen
    /// `D`, one solve per column of the identity.
    pub(crate) fn mass_matrix_inverse(&self, cx: &mut Ctx) -> (Vec<Stage>, Vec<Id>, Report) {
        let n = self.n;
        let chosen = self.mass_matrix_chosen(cx);
        let report = chosen.report("`D` is computed");
        let Staged { mut stages, values: d } = chosen.value;
        let factor = crate::mechanics::ldlt::bind_and_factor(cx, &mut stages, &d, n);
        let out = factor.inverse(cx, &mut stages);
        (stages, out, report)
    }

    /// `dD/dt = sum_i dD/dq_i qd_i` (row-major `n x n`, symmetric): the
    /// cheaper of tangents of the staged `D` and the derivatives of the
    /// symbolic `D`.
    pub(crate) fn mass_matrix_dot(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        let n = self.n;
        let staged = self.mass_matrix_dot_staged(cx, low);
        let chosen = match &self.lagrangian.d {
            Some(d) if self.lagrangian.differentiable => {
                let mut m = vec![cx.zero(); n * n];
                for i in 0..n {
                    for j in i..n {
                        let terms: Vec<Id> = (0..n)
                            .map(|k| {
                                let dk = cx.diff(d[i][j], low.q[k]);
                                let v = cx.sym_expr(low.qd[k]);
                                cx.mul(dk, v)
                            })
                            .collect();
                        m[i * n + j] = cx.sum(&terms);
                        m[j * n + i] = m[i * n + j];
                    }
                }
                Choice::cheaper(cx, staged, Staged::plain(m))
            }
            _ => Choice::staged_only_because(cx, staged, self.why_not()),
        };
        chosen.named("forward-mode tangents of the staged mass matrix", DYNAMICS_FORMS.1)
    }
}
