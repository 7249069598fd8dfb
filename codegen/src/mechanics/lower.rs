//! Lowering the model IR into the symbolic engine: symbols for the
//! generalized coordinates, their rates and runtime parameters; folded
//! constants for everything else.

use crate::sym::{Ctx, Id, Num, SymId};
pub(crate) use model_dsl::names::{frame_ident, ident};
use model_dsl::{Expr, JointId, Model, Quantity};

/// The symbols of a model and the value of every joint in terms of them.
pub struct Lowering<'m> {
    pub model: &'m Model,
    /// Independent coordinates, in `Model::independent_joints()` order.
    pub q: Vec<SymId>,
    pub qd: Vec<SymId>,
    pub qdd: Vec<SymId>,
    /// Identifier stems of the coordinates (`j41`).
    pub q_names: Vec<String>,
    /// Runtime parameter symbols, indexed like `Model::params`.
    pub param_syms: Vec<Option<SymId>>,
    /// Each joint's value (independent: its symbol; coupled: its coupling).
    joint_value: Vec<Id>,
}

impl<'m> Lowering<'m> {
    pub fn new(cx: &mut Ctx, model: &'m Model) -> Lowering<'m> {
        let ind = model.independent_joints();
        let q_names: Vec<String> = ind.iter().map(|j| ident(&model.joints[j.0].name)).collect();
        let q: Vec<SymId> = q_names.iter().map(|n| cx.symbol(n)).collect();
        let qd: Vec<SymId> = q_names
            .iter()
            .map(|n| cx.symbol(&model_dsl::names::rate_ident(n, "d")))
            .collect();
        let qdd: Vec<SymId> = q_names
            .iter()
            .map(|n| cx.symbol(&model_dsl::names::rate_ident(n, "dd")))
            .collect();
        let param_syms = model
            .params
            .iter()
            .map(|p| p.runtime.then(|| cx.symbol(&ident(&p.name))))
            .collect();
        let mut low = Lowering {
            model,
            q,
            qd,
            qdd,
            q_names,
            param_syms,
            joint_value: Vec::new(),
        };
        // independent joints first, then couplings (which mention only independent joints)
        let mut values: Vec<Option<Id>> = vec![None; model.joints.len()];
        for (k, j) in ind.iter().enumerate() {
            values[j.0] = Some(cx.sym_expr(low.q[k]));
        }
        low.joint_value = values.iter().map(|v| v.unwrap_or(Id(0))).collect();
        for (i, joint) in model.joints.iter().enumerate() {
            if let Some(c) = &joint.coupling {
                let v = low.expr(cx, c);
                low.joint_value[i] = v;
            }
        }
        low
    }

    pub fn n(&self) -> usize {
        self.q.len()
    }

    /// Lower an IR expression.
    pub fn expr(&self, cx: &mut Ctx, e: &Expr) -> Id {
        match e {
            Expr::Num(v) => cx.num(Num::from_input(*v)),
            Expr::Pi => cx.pi(),
            Expr::Param(p) => match self.param_syms[p.0] {
                Some(s) => cx.sym_expr(s),
                None => {
                    let param = &self.model.params[p.0];
                    if param.quantity == Quantity::Angle {
                        if let Some(k) = Num::pi_multiple(param.value) {
                            let pi = cx.pi();
                            return cx.scale(k, pi);
                        }
                    }
                    cx.num(Num::from_input(param.value))
                }
            },
            Expr::Joint(j) => self.joint(*j),
            Expr::Neg(a) => {
                let a = self.expr(cx, a);
                cx.neg(a)
            }
            Expr::Add(a, b) => {
                let (a, b) = (self.expr(cx, a), self.expr(cx, b));
                cx.add(a, b)
            }
            Expr::Sub(a, b) => {
                let (a, b) = (self.expr(cx, a), self.expr(cx, b));
                cx.sub(a, b)
            }
            Expr::Mul(a, b) => {
                let (a, b) = (self.expr(cx, a), self.expr(cx, b));
                cx.mul(a, b)
            }
            Expr::Div(a, b) => {
                let (a, b) = (self.expr(cx, a), self.expr(cx, b));
                cx.div(a, b)
            }
        }
    }

    pub fn joint(&self, j: JointId) -> Id {
        self.joint_value[j.0]
    }

    /// The Rust identifiers of the model's frames (for naming bound intermediates).
    pub fn frame_names(&self) -> Vec<String> {
        self.model.frames.iter().map(|f| frame_ident(&f.name)).collect()
    }

    /// Lower three expressions.
    pub fn vec3(&self, cx: &mut Ctx, v: &[Expr; 3]) -> [Id; 3] {
        [self.expr(cx, &v[0]), self.expr(cx, &v[1]), self.expr(cx, &v[2])]
    }
}
