//! The dynamics of a model, `D(q) qdd + C(q, qd) qd + G(q) + F(qd) = tau`,
//! every quantity in its equal forms — the Lagrangian terms
//! ([`super::lagrange`]) and staged passes (Newton-Euler, [`super::rnea`];
//! composite-rigid-body, [`super::crba`]; forward-mode tangents of staged
//! code) — of which the cheapest is chosen ([`Choice`]):
//!
//! - inverse dynamics `tau = D qdd + C qd + G + F(qd)` with joint friction
//!   `F = viscous qd + coulomb sign(qd)` (`sign(0) = 0`) and reflected
//!   rotor inertia on the diagonal of `D`;
//! - the Coriolis matrix in five equal forms ([`coriolis`]): summed Christoffel symbols,
//!   `1/2 (Ddot + A)` from `dD/dq`, `1/2 (Ddot + J_p - J_p^T)` by tangents
//!   of the staged mass matrix and momentum `p = D qd`, the split form
//!   over the staged, bound `dD/dq`, and `1/2 d(C qd)/dqd` by tangents of
//!   the Newton-Euler Coriolis pass along the rates;
//! - forward dynamics by an unrolled `L D L^T` solve ([`super::ldlt`]) over
//!   opaque symbols for the entries of `D` and the bias.

use super::body::ExtraDynamics;
use super::kinematics::Kinematics;
use super::lagrange::{self, Lagrangian};
use super::limits::{Budget, LimitHit};
use super::linalg;
use super::lower::Lowering;
use super::{rnea, tree};
use crate::kernel::choice::{Report, DYNAMICS_FORMS, D_NOT_FORMED, NOT_FORMED};
use crate::kernel::{bind_named, jvp, Choice, Stage, Staged};
use crate::sym::{Ctx, Id, SymId};
use std::cell::OnceCell;

mod coriolis;
mod derivatives;
pub(crate) use derivatives::Wrt;

/// The dynamics terms of a model.
pub(crate) struct DynamicsTerms {
    /// Number of coordinates.
    pub n: usize,
    /// The Lagrangian terms (rotor inertia included in `D`).
    pub lagrangian: Lagrangian,
    /// Viscous friction coefficient per coordinate.
    pub viscous: Vec<Id>,
    /// Coulomb friction magnitude per coordinate.
    pub coulomb: Vec<Id>,
    /// Reflected rotor inertia per coordinate (already on the diagonal of `D`).
    pub rotor: Vec<Id>,
    /// `dR/dqd` of the model file's Rayleigh dissipation, per coordinate (zero without one).
    pub dissipation: Vec<Id>,
    /// Recursive Newton-Euler results (soft lumped masses on virtual frames, see [`tree::Tree`]).
    pub rnea: RneaTerms,
    /// Shared by several kernels, so built once: the chosen form of `D`
    /// and the staged `dD/dq`.
    d_chosen: OnceCell<Choice>,
    staged_dd: OnceCell<(Vec<Stage>, Vec<Vec<Id>>)>,
}

/// `V = -sum_b m_b g . p_cb` (plus `extra` terms) over world poses bound
/// link by link.
fn staged_potential(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, extra: &ExtraDynamics) -> Staged {
    let (stages, world) = super::staged_kin::all_world(cx, low, kin);
    let g = low.vec3(cx, &low.model.gravity);
    let mut terms: Vec<Id> = extra.potential.clone();
    for b in &extra.bodies {
        let pc = match b.frame {
            Some(f) => world[f].point(cx, &b.com),
            None => b.com,
        };
        let gp = linalg::dot(cx, &g, &pc);
        let t = cx.mul(b.mass, gp);
        terms.push(cx.neg(t));
    }
    for (b, frame) in low.model.frames.iter().enumerate() {
        let Some(inertia) = &frame.inertia else { continue };
        let m = low.expr(cx, &inertia.mass);
        let c = low.vec3(cx, &inertia.com);
        let pc = world[b].point(cx, &c);
        let gp = linalg::dot(cx, &g, &pc);
        let t = cx.mul(m, gp);
        terms.push(cx.neg(t));
    }
    let v = cx.sum(&terms);
    Staged {
        stages,
        values: vec![v],
    }
}

const CRBA_NAME: &str = "the symbolic composite-rigid-body algorithm";
const TANGENT_NAME: &str = "forward-mode tangents `dD/dq_i` of the staged mass matrix";

/// The rigid-body joint forces by the symbolic Newton-Euler pass.
pub(crate) struct RneaTerms {
    /// `D qdd + C qd + G` without rotor inertia and friction.
    pub tau: Staged,
    /// `C qd`.
    pub cqd: Staged,
    /// `C qd + G`.
    pub bias: Staged,
    /// `D` (row-major, rotor inertia included).
    pub d: Staged,
    /// Whether `d` is the composite-rigid-body form (else Newton-Euler columns).
    pub d_crba: bool,
    /// `G`.
    pub gravity: Staged,
    /// `p = D qd` without rotor inertia.
    pub momentum: Staged,
    /// `V` with the world poses bound link by link.
    pub potential: Staged,
}

impl DynamicsTerms {
    /// Every term, from the model's frames, their inertia and `extra` (soft
    /// segments' lumped masses, elastic energy and damping).
    pub(crate) fn derive(
        cx: &mut Ctx,
        low: &Lowering,
        kin: &Kinematics,
        extra: &ExtraDynamics,
        budget: &Budget,
    ) -> Result<DynamicsTerms, LimitHit> {
        let model = low.model;
        let n = low.n();
        let (mut d, potential_terms) =
            lagrange::com_terms(cx, low, kin, extra, budget.limits.symbolic_mass_matrix_nodes);
        budget.check(cx, "the Lagrangian mass matrix")?;
        let ind = model.independent_joints();
        let mut viscous = Vec::with_capacity(n);
        let mut coulomb = Vec::with_capacity(n);
        let mut rotor = Vec::with_capacity(n);
        for (k, j) in ind.iter().enumerate() {
            let joint = &model.joints[j.0];
            rotor.push(match &joint.rotor_inertia {
                Some(r) => {
                    let r = low.expr(cx, r);
                    if let Some(d) = d.as_mut() {
                        d[k][k] = cx.add(d[k][k], r);
                    }
                    r
                }
                None => cx.zero(),
            });
            coulomb.push(match &joint.coulomb {
                Some(c) => low.expr(cx, c),
                None => cx.zero(),
            });
            viscous.push(match &joint.viscous {
                Some(v) => low.expr(cx, v),
                None => cx.zero(),
            });
        }
        for &(k, c) in &extra.damping {
            viscous[k] = cx.add(viscous[k], c);
        }
        if let Some(d) = d.as_mut() {
            for i in 0..n {
                for j in 0..i {
                    d[i][j] = d[j][i];
                }
            }
        }
        let potential = cx.sum(&potential_terms);
        let gravity = low.q.iter().map(|&s| cx.diff(potential, s)).collect();
        let tree = tree::Tree::new(cx, low, kin, extra);
        let rnea = {
            let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
            let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
            let zeros = vec![cx.zero(); n];
            // Newton-Euler sees the bodies only: add the gradient of the
            // elastic potential (soft segments) to every term that holds G
            let elastic = cx.sum(&extra.potential);
            let elastic_grad: Vec<Id> = low.q.iter().map(|&s| cx.diff(elastic, s)).collect();
            let with_elastic = |cx: &mut Ctx, mut st: Staged| {
                for (t, &e) in st.values.iter_mut().zip(&elastic_grad) {
                    *t = cx.add(*t, e);
                }
                st
            };
            let tau = rnea::inverse_dynamics(cx, low, &tree, &qd, &qdd, true, "id_");
            let bias = rnea::inverse_dynamics(cx, low, &tree, &qd, &zeros, true, "bi_");
            let grav = rnea::gravity(cx, low, &tree);
            budget.check(cx, "the Newton-Euler passes")?;
            // D: the cheaper of two staged forms, Newton-Euler columns and CRBA
            let cols = rnea::mass_matrix(cx, low, &tree, &rotor);
            budget.check(cx, "the mass matrix by Newton-Euler columns")?;
            let crba = super::crba::crba(cx, low, &tree, &rotor);
            budget.check(cx, "the mass matrix by the composite-rigid-body algorithm")?;
            let d_crba = crba.op_count(cx).cost_in(cx) < cols.op_count(cx).cost_in(cx);
            let d_staged = if d_crba { crba } else { cols };
            RneaTerms {
                tau: with_elastic(cx, tau),
                cqd: rnea::inverse_dynamics(cx, low, &tree, &qd, &zeros, false, "cq_"),
                bias: with_elastic(cx, bias),
                d: d_staged,
                d_crba,
                gravity: with_elastic(cx, grav),
                momentum: rnea::momentum(cx, low, &tree),
                potential: staged_potential(cx, low, kin, extra),
            }
        };
        let dissipation = if extra.dissipation.len() == n {
            extra.dissipation.clone()
        } else {
            vec![cx.zero(); n]
        };
        Ok(DynamicsTerms {
            n,
            dissipation,
            lagrangian: Lagrangian::new(cx, d, potential, gravity, budget.limits),
            viscous,
            coulomb,
            rotor,
            rnea,
            d_chosen: OnceCell::new(),
            staged_dd: OnceCell::new(),
        })
    }

    /// Christoffel symbols `c[i][j * n + k]`, the cheaper of differentiating
    /// the symbolic `D` and forward-mode tangents of the staged `D` along each
    /// `q_i` (`dD/dq_i` bound once, then three terms per symbol).
    pub(crate) fn christoffel_chosen(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        let n = self.n;
        let staged = {
            let (stages, dd) = self.staged_partials(cx, low);
            let half = cx.rat(1, 2);
            let mut c = Vec::with_capacity(n * n * n);
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let a = cx.add(dd[i][k * n + j], dd[j][k * n + i]);
                        let s = cx.sub(a, dd[k][i * n + j]);
                        c.push(cx.mul(half, s));
                    }
                }
            }
            Staged { stages, values: c }
        };
        let chosen = if self.lagrangian.differentiable {
            let ch = self.lagrangian.christoffel(cx, low);
            let lag = Staged::plain(ch.iter().flat_map(|a| a.iter().flatten().copied()).collect());
            Choice::cheaper(cx, staged, lag)
        } else {
            Choice::staged_only_because(cx, staged, self.why_not())
        };
        chosen.named(TANGENT_NAME, DYNAMICS_FORMS.1)
    }

    /// `dD/dq_i` by forward-mode tangents of the chosen staged `D`, each
    /// bound: `(stages, dd)` with `dd[i][k * n + j] = dD_kj/dq_i`. Built once.
    fn staged_partials(&self, cx: &mut Ctx, low: &Lowering) -> (Vec<Stage>, Vec<Vec<Id>>) {
        if let Some(p) = self.staged_dd.get() {
            return p.clone();
        }
        let n = self.n;
        let dm = self.mass_matrix_chosen(cx).value;
        let mut stages = dm.stages.clone();
        let one = cx.one();
        let mut dd = Vec::with_capacity(n);
        for i in 0..n {
            let t = jvp(cx, &dm, &[(low.q[i], one)], &format!("dd{i}_"));
            stages.extend(t.stages);
            let mut bindings = Vec::new();
            let mut m = t.values.clone();
            for k in 0..n {
                for j in k..n {
                    let v = bind_named(cx, &mut bindings, &format!("dd{i}_{k}_{j}"), t.values[k * n + j]);
                    m[k * n + j] = v;
                    m[j * n + k] = v;
                }
            }
            stages.push(Stage { bindings });
            dd.push(m);
        }
        self.staged_dd.get_or_init(|| (stages, dd)).clone()
    }

    /// Joint friction of coordinate `i`: `viscous qd + coulomb sign(qd)`,
    /// plus `dR/dqd` of the model file's dissipation.
    pub(crate) fn friction(&self, cx: &mut Ctx, low: &Lowering, i: usize) -> Id {
        let qd = cx.sym_expr(low.qd[i]);
        let v = cx.mul(self.viscous[i], qd);
        let sg = cx.sign(qd);
        let c = cx.mul(self.coulomb[i], sg);
        cx.sum(&[v, c, self.dissipation[i]])
    }

    /// `D qdd + C qd + G + viscous qd` from the Lagrangian terms (for
    /// comparison with the Newton-Euler path, and for models it does not cover).
    pub(crate) fn inverse_dynamics_lagrangian(&self, cx: &mut Ctx, low: &Lowering, cqd: &[Id]) -> Vec<Id> {
        let n = self.n;
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        (0..n)
            .map(|i| {
                let d = self.lagrangian.full_d();
                let mut t: Vec<Id> = (0..n).map(|j| cx.mul(d[i][j], qdd[j])).collect();
                t.push(cqd[i]);
                t.push(self.lagrangian.gravity[i]);
                t.push(self.friction(cx, low, i));
                cx.sum(&t)
            })
            .collect()
    }

    /// `tau = D qdd + C qd + G + viscous qd`: the cheaper of the
    /// Newton-Euler pass (plus rotor inertia and friction) and the Lagrangian
    /// form, with the choice and both operation counts.
    pub(crate) fn inverse_dynamics(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        let lagrangian = |cx: &mut Ctx| {
            let cqd = self.lagrangian.coriolis_vector(cx, low);
            Staged::plain(self.inverse_dynamics_lagrangian(cx, low, &cqd))
        };
        let ne = self.inverse_dynamics_staged(cx, low);
        if !self.lagrangian.differentiable {
            return Choice::staged_only_because(cx, ne, self.why_not());
        }
        let lag = lagrangian(cx);
        Choice::cheaper(cx, ne, lag)
    }

    /// `tau` by the Newton-Euler pass, plus rotor inertia and friction.
    pub(crate) fn inverse_dynamics_staged(&self, cx: &mut Ctx, low: &Lowering) -> Staged {
        let r = &self.rnea;
        let tau = (0..self.n)
            .map(|i| {
                let qdd = cx.sym_expr(low.qdd[i]);
                let rot = cx.mul(self.rotor[i], qdd);
                let fr = self.friction(cx, low, i);
                cx.sum(&[r.tau.values[i], rot, fr])
            })
            .collect();
        Staged {
            stages: r.tau.stages.clone(),
            values: tau,
        }
    }

    /// `C(q, qd) qd`: the cheaper of the Newton-Euler pass (`qdd = 0`, no
    /// gravity) and `Ddot qd - 1/2 qd^T dD/dq qd`.
    pub(crate) fn coriolis_vector(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        if !self.lagrangian.differentiable {
            return Choice::staged_only_because(cx, self.rnea.cqd.clone(), self.why_not());
        }
        let lag = Staged::plain(self.lagrangian.coriolis_vector(cx, low));
        Choice::cheaper(cx, self.rnea.cqd.clone(), lag)
    }

    /// `D` (row-major), the cheaper of the COM-Jacobian form and
    /// Newton-Euler columns.
    pub(crate) fn mass_matrix_chosen(&self, cx: &mut Ctx) -> Choice {
        if let Some(c) = self.d_chosen.get() {
            return c.clone();
        }
        let c = match &self.lagrangian.d {
            Some(d) => Choice::cheaper(
                cx,
                self.rnea.d.clone(),
                Staged::plain(d.iter().flatten().copied().collect()),
            ),
            None => Choice::staged_only_because(cx, self.rnea.d.clone(), D_NOT_FORMED),
        };
        let c = if self.rnea.d_crba {
            c.named(CRBA_NAME, DYNAMICS_FORMS.1)
        } else {
            c
        };
        self.d_chosen.get_or_init(|| c).clone()
    }

    /// `G`, the cheaper of `dV/dq` and a Newton-Euler pass.
    pub(crate) fn gravity_chosen(&self, cx: &mut Ctx) -> Choice {
        let lag = Staged::plain(self.lagrangian.gravity.clone());
        Choice::cheaper(cx, self.rnea.gravity.clone(), lag)
    }

    /// `C qd + G`, the cheaper way.
    fn bias(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        if !self.lagrangian.differentiable {
            return Choice::staged_only_because(cx, self.rnea.bias.clone(), self.why_not());
        }
        let c = self.lagrangian.coriolis_vector(cx, low);
        let lag = Staged::plain((0..self.n).map(|i| cx.add(c[i], self.lagrangian.gravity[i])).collect());
        Choice::cheaper(cx, self.rnea.bias.clone(), lag)
    }

    /// Forward dynamics as a staged kernel body: the first stage binds the
    /// upper triangle of D and `b = tau - C qd - G - viscous qd` to symbols;
    /// every quantity of the `L D L^T` solve is then one small stage of its
    /// own over those symbols (so nothing is re-expanded), with one
    /// reciprocal per pivot.
    pub(crate) fn forward_dynamics(
        &self,
        cx: &mut Ctx,
        low: &Lowering,
        tau: &[SymId],
    ) -> (Vec<Stage>, Vec<Id>, Vec<Report>) {
        let (stages, x, how, _) = self.forward_dynamics_factored(cx, low, tau);
        (stages, x, how)
    }

    /// [`Self::forward_dynamics`], and the factorisation of `D` it used.
    pub(crate) fn forward_dynamics_factored(
        &self,
        cx: &mut Ctx,
        low: &Lowering,
        tau: &[SymId],
    ) -> (Vec<Stage>, Vec<Id>, Vec<Report>, super::ldlt::Factor) {
        let n = self.n;
        let chosen = self.bias(cx, low);
        let mut how = vec![chosen.report("The bias `C qd + G` is computed")];
        let Staged { stages, values: bias } = chosen.value;
        let mut stages = stages;
        let dchosen = self.mass_matrix_chosen(cx);
        how.push(dchosen.report("`D` is computed"));
        let Staged {
            stages: dstages,
            values: dflat,
        } = dchosen.value;
        stages.extend(dstages);
        let mut first = Vec::new();
        let mut dsym = vec![vec![cx.zero(); n]; n];
        for i in 0..n {
            for j in i..n {
                let s = cx.internal_symbol(&format!("d{i}_{j}"));
                first.push((s, dflat[i * n + j]));
                dsym[i][j] = cx.sym_expr(s);
                dsym[j][i] = dsym[i][j];
            }
        }
        let mut b = Vec::with_capacity(n);
        for i in 0..n {
            let s = cx.internal_symbol(&format!("b{i}"));
            let t = cx.sym_expr(tau[i]);
            let fr = self.friction(cx, low, i);
            let rest = cx.add(bias[i], fr);
            let e = cx.sub(t, rest);
            first.push((s, e));
            b.push(cx.sym_expr(s));
        }
        stages.push(Stage { bindings: first });
        let f = super::ldlt::factor(cx, &mut stages, &dsym);
        let x = f.solve(cx, &mut stages, &b, "");
        (stages, x, how, f)
    }

    /// Why the Lagrangian forms were not formed: the mass matrix was over
    /// its node budget, or too large to differentiate.
    fn why_not(&self) -> &'static str {
        if self.lagrangian.d.is_none() {
            D_NOT_FORMED
        } else {
            NOT_FORMED
        }
    }

    /// `T = 1/2 qd^T D qd` (J): the cheaper of a Newton-Euler momentum pass,
    /// `T = 1/2 qd . (p + rotor qd)`, and the Lagrangian quadratic form.
    pub(crate) fn kinetic_energy(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        let n = self.n;
        let lag = self
            .lagrangian
            .d
            .is_some()
            .then(|| Staged::plain(vec![self.lagrangian.kinetic_energy(cx, low)]));
        let half = cx.rat(1, 2);
        let t: Vec<Id> = (0..n)
            .map(|i| {
                let qd = cx.sym_expr(low.qd[i]);
                let rq = cx.mul(self.rotor[i], qd);
                let pi = cx.add(self.rnea.momentum.values[i], rq);
                cx.product(&[half, qd, pi])
            })
            .collect();
        let ne = Staged {
            stages: self.rnea.momentum.stages.clone(),
            values: vec![cx.sum(&t)],
        };
        match lag {
            Some(lag) => Choice::cheaper(cx, ne, lag),
            None => Choice::staged_only_because(cx, ne, D_NOT_FORMED),
        }
        .named("a Newton-Euler momentum pass, `1/2 qd . p`", "`1/2 qd^T D qd`")
    }

    /// `V` (J): the cheaper of world poses bound link by link and expanded
    /// world positions.
    pub(crate) fn potential_energy(&self, cx: &mut Ctx) -> Choice {
        let lag = Staged::plain(vec![self.lagrangian.potential]);
        Choice::cheaper(cx, self.rnea.potential.clone(), lag)
            .named("world poses bound link by link", "expanded world positions")
    }
}
