//! Staged computations: values computed in terms of intermediates bound
//! to named symbols, stage by stage, as a numeric code would hold them in
//! variables. Derivations build them (Newton-Euler passes, link-by-link
//! products, factorisations); kernels carry their stages.

use super::ir::{count, share_pairs, Stage};
use crate::sym::{Ctx, Id, Node, OpCount, SymId};
use std::collections::HashMap;

/// Values in terms of the symbols bound by `stages` (each stage may use the
/// bindings of earlier ones).
#[derive(Clone, Debug)]
pub(crate) struct Staged {
    /// The intermediate stages, in order.
    pub stages: Vec<Stage>,
    /// The results.
    pub values: Vec<Id>,
}

impl Staged {
    /// Evaluate numerically (f64) through the stages.
    pub(crate) fn eval(&self, cx: &Ctx, env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
        super::ir::eval_stages(cx, &self.stages, &self.values, env)
    }

    /// Values with no intermediate stages.
    pub(crate) fn plain(values: Vec<Id>) -> Staged {
        Staged { stages: vec![], values }
    }

    /// The same values without the bindings nothing uses (a base pass
    /// whose tangents alone are kept, say).
    pub(crate) fn pruned(&self, cx: &Ctx) -> Staged {
        let mut live: std::collections::HashSet<SymId> = cx.free_symbols(&self.values).into_iter().collect();
        let mut stages: Vec<Stage> = Vec::with_capacity(self.stages.len());
        for st in self.stages.iter().rev() {
            let bindings: Vec<(SymId, Id)> = st.bindings.iter().filter(|b| live.contains(&b.0)).copied().collect();
            let ids: Vec<Id> = bindings.iter().map(|b| b.1).collect();
            live.extend(cx.free_symbols(&ids));
            if !bindings.is_empty() {
                stages.push(Stage { bindings });
            }
        }
        stages.reverse();
        Staged {
            stages,
            values: self.values.clone(),
        }
    }

    /// Several staged values computed by one body: the parts' stages one
    /// after the other and their values concatenated, with every
    /// intermediate a later part binds to a value an earlier binding
    /// already holds replaced by that binding, and one bound to the
    /// negation of such a value by the negated binding (global value
    /// numbering over the bindings: the link rotations and poses that
    /// separate passes bind under their own names are computed once, and
    /// so is everything built only from them; within one part, a tangent
    /// that is a rotated value of the pass it differentiates, as
    /// `d/dtheta (Rz(theta)^T w)` is, up to sign, a component of `Rz^T w`,
    /// is not computed again). An intermediate bound again to a different
    /// value gets a new name.
    pub(crate) fn merged(cx: &mut Ctx, parts: &[Staged]) -> Staged {
        let mut held: HashMap<Id, Id> = HashMap::new(); // value -> the symbol holding it
        let mut bound: std::collections::HashSet<SymId> = std::collections::HashSet::new();
        let mut stages = Vec::new();
        let mut values = Vec::new();
        for (p, part) in parts.iter().enumerate() {
            // per part: its own renamings, and a memo that never saw them change
            let mut map: HashMap<SymId, Id> = HashMap::new();
            let mut memo: HashMap<Id, Id> = HashMap::new();
            for st in &part.stages {
                let mut bindings = Vec::new();
                for &(s, e) in &st.bindings {
                    let e = cx.subst_many(&[e], &map, &mut memo)[0];
                    if matches!(cx.node(e), Node::Num(_) | Node::Sym(_)) {
                        map.insert(s, e);
                    } else if let Some(&h) = held.get(&e) {
                        map.insert(s, h);
                    } else if let Some(&h) = {
                        let ne = cx.neg(e);
                        held.get(&ne)
                    } {
                        let v = cx.neg(h);
                        map.insert(s, v);
                    } else {
                        let s = if bound.insert(s) {
                            s
                        } else {
                            let fresh = cx.internal_symbol(&model_dsl::names::join(&[cx.sym_name(s), &p.to_string()]));
                            map.insert(s, cx.sym_expr(fresh));
                            bound.insert(fresh);
                            fresh
                        };
                        held.insert(e, cx.sym_expr(s));
                        bindings.push((s, e));
                    }
                }
                if !bindings.is_empty() {
                    stages.push(Stage { bindings });
                }
            }
            values.extend(cx.subst_many(&part.values, &map, &mut memo));
        }
        Staged { stages, values }
    }

    /// Operations after CSE, all stages included (bindings nothing uses are
    /// not counted: they are not emitted).
    pub(crate) fn op_count(&self, cx: &Ctx) -> OpCount {
        count(cx, &self.stages, &self.values)
    }

    /// Operations after CSE once the factor and term pairs the products
    /// and sums share are computed once, as the kernel is emitted (see
    /// [`super::ir::share_pairs`]).
    pub(crate) fn shared_op_count(&self, cx: &mut Ctx) -> OpCount {
        let (stages, values) = share_pairs(cx, &self.stages, &self.values);
        count(cx, &stages, &values)
    }
}

/// Bind `e` to a new symbol `name` (pushed onto `bindings`) and return the
/// symbol, unless `e` is a number or a symbol already.
pub(crate) fn bind_named(cx: &mut Ctx, bindings: &mut Vec<(SymId, Id)>, name: &str, e: Id) -> Id {
    if matches!(cx.node(e), Node::Num(_) | Node::Sym(_)) {
        return e;
    }
    let s = cx.internal_symbol(name);
    bindings.push((s, e));
    cx.sym_expr(s)
}

/// Forward-mode derivative of a staged computation along a direction in
/// the input symbols (`seeds`: symbol and its tangent), through the bound
/// intermediates by the chain rule. Returns only the tangent stages (to be
/// placed after the stages of `base`) and the tangents of `base.values`;
/// tangent intermediates are named `<prefix><name>`.
pub(crate) fn jvp(cx: &mut Ctx, base: &Staged, seeds: &[(SymId, Id)], prefix: &str) -> Staged {
    let mut tangent: HashMap<SymId, Id> = HashMap::new();
    let derive = |cx: &mut Ctx, tangent: &HashMap<SymId, Id>, e: Id| -> Id {
        let mut terms = Vec::new();
        for &(s, t) in seeds {
            let d = cx.diff(e, s);
            if !cx.is_zero(d) {
                terms.push(cx.mul(d, t));
            }
        }
        for s in cx.free_symbols(&[e]) {
            if let Some(&t) = tangent.get(&s) {
                if !cx.is_zero(t) {
                    let d = cx.diff(e, s);
                    terms.push(cx.mul(d, t));
                }
            }
        }
        cx.sum(&terms)
    };
    let mut stages = Vec::new();
    for st in &base.stages {
        let mut bindings = Vec::new();
        for &(s, e) in &st.bindings {
            let de = derive(cx, &tangent, e);
            let name = format!("{prefix}{}", cx.sym_name(s));
            let de = bind_named(cx, &mut bindings, &name, de);
            tangent.insert(s, de);
        }
        if !bindings.is_empty() {
            stages.push(Stage { bindings });
        }
    }
    let values = base.values.iter().map(|&e| derive(cx, &tangent, e)).collect();
    Staged { stages, values }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two passes binding `sin(x) cos(y)` under their own names, and one
    /// name bound to two different values: the merged body binds the
    /// shared value once, renames the clash, and computes the same values.
    #[test]
    fn merged_binds_a_shared_value_once_and_renames_a_clash() {
        let mut cx = Ctx::new();
        let (x, y) = (cx.symbol("x"), cx.symbol("y"));
        let (xe, ye) = (cx.sym_expr(x), cx.sym_expr(y));
        let (s, c) = (cx.sin(xe), cx.cos(ye));
        let sc = cx.mul(s, c);
        let part = |cx: &mut Ctx, shared: &str, other: Id| {
            let mut b = Vec::new();
            let r = bind_named(cx, &mut b, shared, sc);
            let t = bind_named(cx, &mut b, "t", other);
            let v = cx.add(r, t);
            Staged {
                stages: vec![Stage { bindings: b }],
                values: vec![v],
            }
        };
        let (xy, x2) = (cx.add(xe, ye), cx.mul(xe, xe));
        let parts = [part(&mut cx, "a_r", xy), part(&mut cx, "b_r", x2)];
        let m = Staged::merged(&mut cx, &parts);
        let bound: Vec<SymId> = m.stages.iter().flat_map(|s| s.bindings.iter().map(|b| b.0)).collect();
        assert_eq!(bound.len(), 3, "a_r, t and the renamed second t");
        let unique: std::collections::HashSet<SymId> = bound.iter().copied().collect();
        assert_eq!(unique.len(), 3);
        let env = |s: SymId| if s == x { 0.3 } else { -1.1 };
        let eval = |cx: &Ctx, st: &Staged| {
            crate::kernel::Kernel {
                name: "k".into(),
                summary: String::new(),
                doc: vec![],
                args: vec![],
                shape: super::super::Shape::Vector(st.values.len()),
                label: "k".into(),
                stages: st.stages.clone(),
                exprs: st.values.clone(),
                forms: vec![],
            }
            .eval(cx, &env)
        };
        let want: Vec<f64> = parts.iter().flat_map(|p| eval(&cx, p)).collect();
        assert_eq!(eval(&cx, &m), want);
        assert!(m.op_count(&cx).total() < parts[0].op_count(&cx).total() + parts[1].op_count(&cx).total());
    }
}
