//! Common-subexpression elimination and linearisation.
//!
//! Because the DAG is hash-consed, every repeated subexpression already is
//! one node; CSE is deciding which nodes get a named temporary. A node gets
//! one when it is used more than once, when it is costly (`sin`, `cos`,
//! `sqrt`, `atan2`, special functions), when it is the base of a power
//! (so `x^3` can be emitted as `x*x*x`) or the argument of `sign` (emitted
//! as two comparisons). Reciprocals `x^-k` never get
//! one: they fold into the division of the product that uses them. Temporaries are in ascending `Id`
//! order, which is a topological order, so the program is straight-line.
//! `sin x` and `cos x` of the same `x` are flagged as a pair so emitters
//! can compute them with one `sincos` call; in a chain of programs (the
//! stages of one function) the pair is computed where the first of the
//! two is needed.

use super::arena::{Ctx, Id, Node};
use super::count::OpCount;
use std::collections::{HashMap, HashSet};

/// A straight-line program computing `outputs`.
#[derive(Clone, Debug)]
pub struct Program {
    /// Temporaries in evaluation order.
    pub temps: Vec<Id>,
    /// The expressions to compute, in the caller's order.
    pub outputs: Vec<Id>,
    index: HashMap<Id, usize>,
    /// For a `Sin(x)` temp whose `Cos(x)` is also a temp: the cos temp index
    /// (keyed by the sin temp index).
    pub sincos: HashMap<usize, usize>,
    /// Nodes computed by an earlier program of the same function (an
    /// earlier stage): leaves here, never recomputed.
    known: HashSet<Id>,
}

fn is_costly(n: &Node) -> bool {
    matches!(
        n,
        Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) | Node::Atan2(_) | Node::Fn(..)
    )
}

impl Program {
    /// The straight-line program computing `outputs`, with no temporaries known before it.
    pub fn build(ctx: &Ctx, outputs: &[Id]) -> Program {
        Self::build_after(ctx, outputs, &HashSet::new())
    }

    /// A program that may use the nodes in `known` (computed before it, e.g.
    /// temporaries of an earlier stage) as inputs.
    pub fn build_after(ctx: &Ctx, outputs: &[Id], known: &HashSet<Id>) -> Program {
        Self::with_temps(ctx, outputs, select_temps(ctx, outputs, known), known)
    }

    fn with_temps(ctx: &Ctx, outputs: &[Id], temps: Vec<Id>, known: &HashSet<Id>) -> Program {
        let index: HashMap<Id, usize> = temps.iter().enumerate().map(|(i, &t)| (t, i)).collect();
        let sincos = pairs_of(ctx, &temps, &index);
        Program {
            temps,
            outputs: outputs.to_vec(),
            index,
            sincos,
            known: known.clone(),
        }
    }

    /// Programs computing `groups` one after the other, each using the
    /// temporaries of those before it (the stages of one function). A sine
    /// or cosine whose partner of the same argument only a later program
    /// needs is computed in the earlier program as well, so that one
    /// `sincos` call gives both.
    pub fn build_chain(ctx: &Ctx, groups: &[Vec<Id>]) -> Vec<Program> {
        let mut known: HashSet<Id> = HashSet::new();
        let mut out = Vec::with_capacity(groups.len());
        for (g, temps) in groups.iter().zip(chain_temps(ctx, groups)) {
            let p = Program::with_temps(ctx, g, temps, &known);
            known.extend(p.temps.iter().copied());
            out.push(p);
        }
        out
    }

    /// The operations after CSE of the programs [`Program::build_chain`]
    /// would build, without building them.
    pub fn count_chain(ctx: &Ctx, groups: &[Vec<Id>]) -> OpCount {
        let mut known: HashSet<Id> = HashSet::new();
        let mut total = OpCount::default();
        for (g, temps) in groups.iter().zip(chain_temps(ctx, groups)) {
            total += count_temps(ctx, g, &temps, &mut known);
        }
        total
    }

    /// The operations after CSE of the program [`Program::build_after`]
    /// would build, without building it; its temporaries are added to
    /// `known` (so successive calls count successive stages).
    pub fn count_after(ctx: &Ctx, outputs: &[Id], known: &mut HashSet<Id>) -> OpCount {
        let temps = select_temps(ctx, outputs, known);
        count_temps(ctx, outputs, &temps, known)
    }

    /// Whether `id` has a name here: a temporary or an inherited node.
    pub fn is_named(&self, id: Id) -> bool {
        self.index.contains_key(&id) || self.known.contains(&id)
    }

    /// The temporary index of a node, if it has one.
    pub fn temp_of(&self, id: Id) -> Option<usize> {
        self.index.get(&id).copied()
    }

    /// Width of zero-padded temporary numbers (`t007`).
    pub fn name_width(&self) -> usize {
        self.temps.len().max(1).to_string().len()
    }

    /// The name of temporary `i`, zero-padded.
    pub fn temp_name(&self, i: usize) -> String {
        format!("t{:0w$}", i, w = self.name_width())
    }

    /// Name lookup for printers: temporaries print as their names.
    pub fn namer(&self) -> impl Fn(Id) -> Option<String> + '_ {
        move |id| self.temp_of(id).map(|i| self.temp_name(i))
    }

    /// The expression that defines temp `i`, as infix with other temps named.
    pub fn temp_infix(&self, ctx: &Ctx, i: usize) -> String {
        let me = self.temps[i];
        let namer = self.namer();
        let inner = |id: Id| if id == me { None } else { namer(id) };
        ctx.infix_with(me, &inner)
    }

    /// Evaluate the program step by step (temporaries first, then outputs),
    /// only ever looking at one node's children: a check that linearisation
    /// computes what the DAG computes.
    pub fn eval(&self, ctx: &Ctx, env: &dyn Fn(super::arena::SymId) -> f64) -> Vec<f64> {
        let mut vals: Vec<f64> = Vec::with_capacity(self.temps.len());
        for &t in &self.temps {
            let v = self.eval_inline(ctx, t, true, &vals, env);
            vals.push(v);
        }
        self.outputs
            .iter()
            .map(|&o| self.eval_inline(ctx, o, false, &vals, env))
            .collect()
    }

    fn eval_inline(&self, ctx: &Ctx, id: Id, top: bool, vals: &[f64], env: &dyn Fn(super::arena::SymId) -> f64) -> f64 {
        if !top {
            if let Some(i) = self.temp_of(id) {
                return vals[i];
            }
        }
        let ch = |c: Id| self.eval_inline(ctx, c, false, vals, env);
        match ctx.node(id) {
            Node::Num(n) => n.to_f64(),
            Node::Pi => std::f64::consts::PI,
            Node::Sym(s) => env(*s),
            Node::Add(c) => c.iter().map(|&x| ch(x)).sum(),
            Node::Mul(c) => c.iter().map(|&x| ch(x)).product(),
            Node::Pow(b, e) => ch(*b).powi(*e),
            Node::Sin(a) => ch(*a).sin(),
            Node::Cos(a) => ch(*a).cos(),
            Node::Sqrt(a) => ch(*a).sqrt(),
            Node::Atan2([y, x]) => ch(*y).atan2(ch(*x)),
            Node::Fn(super::arena::Special::SphJ(n), a) => super::special::sphj(*n, ch(*a)),
            Node::Fn(super::arena::Special::Sign, a) => super::special::sign(ch(*a)),
            Node::Fn(super::arena::Special::Exp, a) => ch(*a).exp(),
            Node::Fn(super::arena::Special::Ln, a) => ch(*a).ln(),
            Node::Fn(super::arena::Special::Abs, a) => ch(*a).abs(),
        }
    }

    /// Operation counts after CSE (each temporary computed once).
    pub fn op_count(&self, ctx: &Ctx) -> OpCount {
        let mut total = OpCount {
            sincos: self.sincos.len() as u64,
            ..OpCount::default()
        };
        for &t in &self.temps {
            total += OpCount::statement(ctx, t, &|id| id != t && self.is_named(id));
        }
        for &o in &self.outputs {
            if !self.is_named(o) {
                total += OpCount::statement(ctx, o, &|id| self.is_named(id));
            }
        }
        total
    }
}

/// The `sin x` temporaries (by index) whose `cos x` is a temporary too, and
/// its index.
fn pairs_of(ctx: &Ctx, temps: &[Id], index: &HashMap<Id, usize>) -> HashMap<usize, usize> {
    let mut sincos = HashMap::new();
    for (i, &t) in temps.iter().enumerate() {
        if let Node::Sin(x) = ctx.node(t) {
            if let Some(&ci) = ctx.lookup_cos(*x).and_then(|c| index.get(&c)) {
                sincos.insert(i, ci);
            }
        }
    }
    sincos
}

/// The operations of the program computing `outputs` with the temporaries
/// `temps` (sorted) after the nodes in `known`, to which `temps` are added.
fn count_temps(ctx: &Ctx, outputs: &[Id], temps: &[Id], known: &mut HashSet<Id>) -> OpCount {
    let mut total = OpCount::default();
    for &t in temps {
        if let Node::Sin(x) = ctx.node(t) {
            if ctx.lookup_cos(*x).is_some_and(|c| temps.binary_search(&c).is_ok()) {
                total.sincos += 1;
            }
        }
    }
    known.extend(temps.iter().copied());
    for &t in temps {
        total += OpCount::statement(ctx, t, &|id| id != t && known.contains(&id));
    }
    for &o in outputs {
        if !known.contains(&o) {
            total += OpCount::statement(ctx, o, &|id| known.contains(&id));
        }
    }
    total
}

/// The temporaries of each program of a chain ([`Program::build_chain`]).
///
/// Where one program computes `sin x` (or `cos x`) and a later one `cos x`
/// (`sin x`), the earlier computes both, by one `sincos` call, instead of
/// two calls in two programs: `x` is available there, as that program
/// takes its sine, and it gets a temporary, as when both are in one
/// program. The later programs are then selected again, with the moved
/// nodes known, and the move is kept when it lowers the weighted cost
/// ([`OpCount::cost_in`], the arena's [`CostModel`](super::CostModel));
/// when nothing moves (the common case) the first selection stands.
fn chain_temps(ctx: &Ctx, groups: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let mut known: HashSet<Id> = HashSet::new();
    let mut temps: Vec<Vec<Id>> = Vec::with_capacity(groups.len());
    for g in groups {
        let t = select_temps(ctx, g, &known);
        known.extend(t.iter().copied());
        temps.push(t);
    }
    if groups.len() < 2 {
        return temps;
    }
    let owner: HashMap<Id, usize> = temps
        .iter()
        .enumerate()
        .flat_map(|(i, t)| t.iter().map(move |&id| (id, i)))
        .collect();
    let mut extra: Vec<Vec<Id>> = vec![Vec::new(); groups.len()];
    for (i, ts) in temps.iter().enumerate() {
        for &t in ts {
            let (partner, x) = match *ctx.node(t) {
                Node::Sin(x) => (ctx.lookup_cos(x), x),
                Node::Cos(x) => (ctx.lookup_node(&Node::Sin(x)), x),
                _ => continue,
            };
            let Some(p) = partner.filter(|p| owner.get(p).is_some_and(|&j| j > i)) else {
                continue;
            };
            match ctx.node(x) {
                Node::Pow(_, e) if *e < 0 => continue, // a reciprocal is never a temporary
                n if n.is_leaf() || owner.get(&x).is_some_and(|&o| o <= i) => {}
                _ => extra[i].push(x),
            }
            extra[i].push(p);
        }
    }
    let Some(first) = extra.iter().position(|e| !e.is_empty()) else {
        return temps;
    };
    let mut moved = temps.clone();
    let mut known: HashSet<Id> = temps[..first].iter().flatten().copied().collect();
    for i in first..groups.len() {
        let mut t = if i == first {
            std::mem::take(&mut moved[i])
        } else {
            select_temps(ctx, &groups[i], &known)
        };
        t.extend(extra[i].iter().copied().filter(|e| !known.contains(e)));
        t.sort_unstable();
        t.dedup();
        known.extend(t.iter().copied());
        moved[i] = t;
    }
    // a node under `x` that a later program named may now be computed in
    // both: keep the move only when it pays
    let cost = |ts: &[Vec<Id>]| {
        let mut known: HashSet<Id> = HashSet::new();
        let mut total = OpCount::default();
        for (g, t) in groups.iter().zip(ts) {
            total += count_temps(ctx, g, t, &mut known);
        }
        total.cost_in(ctx)
    };
    if cost(&moved) < cost(&temps) {
        moved
    } else {
        temps
    }
}

/// The nodes that get a temporary in the program computing `outputs`
/// after the nodes in `known` (see [`Program::build_after`]), in order.
fn select_temps(ctx: &Ctx, outputs: &[Id], known: &HashSet<Id>) -> Vec<Id> {
    let order = ctx.reachable_until(outputs, known);
    let mut uses: HashMap<Id, u32> = HashMap::with_capacity(order.len());
    let mut pow_base: HashMap<Id, bool> = HashMap::new();
    for &id in &order {
        let node = ctx.node(id);
        node.for_each_child(|c| *uses.entry(c).or_insert(0) += 1);
        if let Node::Pow(b, e) = node {
            if e.abs() >= 2 {
                pow_base.insert(*b, true);
            }
        }
        // `sign x` is emitted as two comparisons of `x`: evaluate it once
        if let Node::Fn(super::arena::Special::Sign, x) = node {
            pow_base.insert(*x, true);
        }
    }
    for &o in outputs {
        *uses.entry(o).or_insert(0) += 1;
    }
    let mut temps = Vec::new();
    for &id in &order {
        let node = ctx.node(id);
        if node.is_leaf() {
            continue;
        }
        // reciprocals fold into a division wherever they are used
        if matches!(node, Node::Pow(_, e) if *e < 0) {
            continue;
        }
        let u = uses.get(&id).copied().unwrap_or(0);
        if u >= 2 || is_costly(node) || pow_base.contains_key(&id) {
            temps.push(id);
        }
    }
    temps
}

impl Ctx {
    /// Like [`Ctx::reachable`], but not descending into (nor listing) `stop`.
    pub fn reachable_until(&self, roots: &[Id], stop: &HashSet<Id>) -> Vec<Id> {
        if stop.is_empty() {
            return self.reachable(roots);
        }
        let mut seen: HashSet<Id> = HashSet::new();
        let mut stack: Vec<Id> = roots.iter().copied().filter(|r| !stop.contains(r)).collect();
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            out.push(id);
            self.node(id).for_each_child(|c| {
                if !seen.contains(&c) && !stop.contains(&c) {
                    stack.push(c)
                }
            });
        }
        out.sort_unstable();
        out
    }

    pub(super) fn lookup_cos(&self, x: Id) -> Option<Id> {
        self.lookup_node(&Node::Cos(x))
    }
}
