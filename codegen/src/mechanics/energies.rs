//! The dynamics of a system given by its energies (the `[lagrangian]`
//! section): with `L = T(q, qd) - V(q)` the Euler-Lagrange equations with
//! Rayleigh dissipation `R(q, qd)` and the generalized force `Q`,
//!
//! `d/dt dT/dqd - dT/dq + dV/dq + dR/dqd = Q`,
//!
//! are, for `T = 1/2 qd^T M(q) qd` (the front end checks the form),
//! `M qdd + C(q, qd) qd + G(q) + dR/dqd = Q` with `M = d^2T/dqd dqd^T`,
//! `C` from the Christoffel symbols of `M` (the rigid models' code,
//! [`super::lagrange::Lagrangian`]) and `G = dV/dq` (Goldstein, *Classical
//! Mechanics*, 3rd ed., 1.5; Spong et al., *Robot Modeling and Control*,
//! 7.1). With inputs, `Q = B(q) u`.
//!
//! Also: the lowering of [`Formula`]s into the symbolic engine, and the
//! energy terms a model with frames adds to its bodies' dynamics.

use super::body::ExtraDynamics;
use super::lagrange::Lagrangian;
use super::limits::Limits;
use super::lower::Lowering;
use crate::sym::{Ctx, Id};
use model_dsl::{Expr, Formula, FormulaNode, Func};

/// Lower a formula: coordinates through their couplings, velocities as the
/// `qd` symbols, `x^(p/q)` as an integer power (`q = 1`), an integer power
/// of `sqrt(x)` (`q = 2`) or `exp(p/q ln x)` (else; defined for `x > 0`).
pub(crate) fn formula(cx: &mut Ctx, low: &Lowering, f: &Formula) -> Id {
    let go = |cx: &mut Ctx, g: &Formula| formula(cx, low, g);
    match &f.node {
        FormulaNode::Num(v) => low.expr(cx, &Expr::Num(*v)),
        FormulaNode::Pi => cx.pi(),
        FormulaNode::Param(p) => low.expr(cx, &Expr::Param(*p)),
        FormulaNode::Coord(j) => low.joint(*j),
        FormulaNode::Rate(j) => {
            let k = low
                .model
                .independent_joints()
                .iter()
                .position(|i| i == j)
                .unwrap_or_default();
            cx.sym_expr(low.qd[k])
        }
        FormulaNode::Neg(a) => {
            let a = go(cx, a);
            cx.neg(a)
        }
        FormulaNode::Add(a, b) => {
            let (a, b) = (go(cx, a), go(cx, b));
            cx.add(a, b)
        }
        FormulaNode::Sub(a, b) => {
            let (a, b) = (go(cx, a), go(cx, b));
            cx.sub(a, b)
        }
        FormulaNode::Mul(a, b) => {
            let (a, b) = (go(cx, a), go(cx, b));
            cx.mul(a, b)
        }
        FormulaNode::Div(a, b) => {
            let (a, b) = (go(cx, a), go(cx, b));
            cx.div(a, b)
        }
        FormulaNode::Pow(a, e) => {
            let a = go(cx, a);
            match e.den {
                1 => cx.powi(a, e.num),
                2 => {
                    let r = cx.sqrt(a);
                    cx.powi(r, e.num)
                }
                _ => {
                    let l = cx.ln(a);
                    let k = cx.rat(i64::from(e.num), i64::from(e.den));
                    let kl = cx.mul(k, l);
                    cx.exp(kl)
                }
            }
        }
        FormulaNode::Call(func, args) => {
            let a: Vec<Id> = args.iter().map(|g| go(cx, g)).collect();
            match func {
                Func::Sqrt => cx.sqrt(a[0]),
                Func::Sin => cx.sin(a[0]),
                Func::Cos => cx.cos(a[0]),
                Func::Tan => {
                    let (s, c) = (cx.sin(a[0]), cx.cos(a[0]));
                    cx.div(s, c)
                }
                Func::Exp => cx.exp(a[0]),
                Func::Log => cx.ln(a[0]),
                Func::Atan2 => cx.atan2(a[0], a[1]),
                Func::Abs => cx.abs(a[0]),
            }
        }
    }
}

/// The terms of a model described by its energies alone.
pub(crate) struct EnergyTerms {
    /// `M`, `V`, `G` and the Christoffel machinery.
    pub lagrangian: Lagrangian,
    /// `T(q, qd)` as written.
    pub kinetic: Id,
    /// `dR/dqd` (zero without `dissipation`).
    pub dissipation: Vec<Id>,
    /// `R` (zero without `dissipation`).
    pub rayleigh: Id,
    /// `B(q)` (n x m), if the model has inputs.
    pub input_map: Option<Vec<Vec<Id>>>,
}

impl EnergyTerms {
    /// The terms of `low.model`, which has `energies` with a `kinetic` entry.
    pub(crate) fn derive(cx: &mut Ctx, low: &Lowering, limits: &Limits) -> EnergyTerms {
        let n = low.n();
        let en = low.model.energies.as_ref();
        let z = cx.zero();
        let lower = |cx: &mut Ctx, f: Option<&Formula>| f.map_or(z, |f| formula(cx, low, f));
        let kinetic = lower(cx, en.and_then(|e| e.kinetic.as_ref()));
        let potential = lower(cx, en.and_then(|e| e.potential.as_ref()));
        let rayleigh = lower(cx, en.and_then(|e| e.dissipation.as_ref()));
        // M_ij = d^2 T / dqd_i dqd_j: T is quadratic in qd, so M is free of qd
        let p: Vec<Id> = low.qd.iter().map(|&s| cx.diff(kinetic, s)).collect();
        let mut d = vec![vec![z; n]; n];
        for i in 0..n {
            for j in i..n {
                d[i][j] = cx.diff(p[i], low.qd[j]);
                d[j][i] = d[i][j];
            }
        }
        let gravity = low.q.iter().map(|&s| cx.diff(potential, s)).collect();
        let dissipation = low.qd.iter().map(|&s| cx.diff(rayleigh, s)).collect();
        let input_map = en.and_then(|e| e.inputs.as_ref()).map(|inp| {
            inp.map
                .iter()
                .map(|row| row.iter().map(|f| formula(cx, low, f)).collect())
                .collect()
        });
        // an energy model has no other form: its Lagrangian terms are always differentiated
        let mut all = limits.clone();
        all.differentiate_mass_matrix_nodes = usize::MAX;
        EnergyTerms {
            lagrangian: Lagrangian::new(cx, Some(d), potential, gravity, &all),
            kinetic,
            dissipation,
            rayleigh,
            input_map,
        }
    }

    /// The generalized force `B(q) u` for input symbols `u`.
    pub(crate) fn input_force(&self, cx: &mut Ctx, u: &[Id]) -> Option<Vec<Id>> {
        let b = self.input_map.as_ref()?;
        Some(
            b.iter()
                .map(|row| {
                    let t: Vec<Id> = row.iter().zip(u).map(|(&bik, &uk)| cx.mul(bik, uk)).collect();
                    cx.sum(&t)
                })
                .collect(),
        )
    }

    /// The Euler-Lagrange residual `d/dt dT/dqd - dT/dq + dV/dq + dR/dqd - Q`
    /// formed from `T` directly (not from `M` and `C`): `d/dt dT/dqd_i =
    /// sum_j d^2T/dqd_i dq_j qd_j + d^2T/dqd_i dqd_j qdd_j`.
    pub(crate) fn residual(&self, cx: &mut Ctx, low: &Lowering, force: &[Id]) -> Vec<Id> {
        let n = low.n();
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        (0..n)
            .map(|i| {
                let pi = cx.diff(self.kinetic, low.qd[i]);
                let mut t = Vec::new();
                for j in 0..n {
                    let a = cx.diff(pi, low.q[j]);
                    t.push(cx.mul(a, qd[j]));
                    let b = cx.diff(pi, low.qd[j]);
                    t.push(cx.mul(b, qdd[j]));
                }
                let dtq = cx.diff(self.kinetic, low.q[i]);
                t.push(cx.neg(dtq));
                t.push(self.lagrangian.gravity[i]);
                t.push(self.dissipation[i]);
                t.push(cx.neg(force[i]));
                cx.sum(&t)
            })
            .collect()
    }
}

/// Add the energy terms of a model with frames to `extra`: `potential`
/// to its potential energy (so `G` and `V` include it) and `dR/dqd` of
/// `dissipation` to its dissipative forces.
pub(crate) fn add_to_bodies(cx: &mut Ctx, low: &Lowering, extra: &mut ExtraDynamics) {
    let Some(en) = low.model.energies.as_ref() else { return };
    if let Some(v) = &en.potential {
        let v = formula(cx, low, v);
        extra.potential.push(v);
    }
    if let Some(r) = &en.dissipation {
        let r = formula(cx, low, r);
        extra.dissipation = low.qd.iter().map(|&s| cx.diff(r, s)).collect();
    }
}
