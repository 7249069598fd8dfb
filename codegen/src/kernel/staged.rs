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
