//! The hash-consed arena: nodes, typed handles, symbols.
//!
//! Every node is stored once. `Ctx::intern` returns the existing handle
//! for a structurally equal node, so equality of expressions is equality of
//! [`Id`]s. Children are always created before their parents, so ascending
//! `Id` order is a topological order of the DAG. The `HashMap` is only ever
//! used for lookup, never iterated, so nothing downstream depends on its order.

use super::num::Num;
use std::collections::HashMap;

/// Handle of an expression node in a [`Ctx`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// Handle of a named symbol in a [`Ctx`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymId(pub u32);

/// Smooth functions with removable singularities, evaluated through guarded
/// Taylor branches by the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Special {
    /// `S_n(x) = j_n(x) / x^n` with `j_n` the spherical Bessel function:
    /// `S_0(x) = sin x / x`, `S_1(x) = (sin x - x cos x) / x^3`, ...
    /// Entire and even; `S_n(0) = 1 / (2n+1)!!`; `S_n'(x) = -x S_{n+1}(x)`.
    /// `(1 - cos x)/x^2 = S_0(x/2)^2 / 2` is expressed through it.
    SphJ(u8),
    /// `sign(x)`: -1, 0 or 1 (Coulomb friction). Derivative 0 (taken away
    /// from 0, where it is not defined).
    Sign,
    /// `exp(x)`.
    Exp,
    /// The natural logarithm `ln(x)`.
    Ln,
    /// `|x|`; derivative `sign(x)`.
    Abs,
}

/// One node of the DAG. Sums and products are flat, with their numeric
/// constant (if any, and not the neutral element) first and the other
/// children sorted by `Id`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant.
    Num(Num),
    /// The constant pi.
    Pi,
    /// A symbol (an input or a bound intermediate).
    Sym(SymId),
    /// A sum of two or more terms, flattened and ordered.
    Add(Box<[Id]>),
    /// A product of two or more factors, flattened and ordered.
    Mul(Box<[Id]>),
    /// Integer power; the base is never a number.
    Pow(Id, i32),
    /// `sin(x)`.
    Sin(Id),
    /// `cos(x)`.
    Cos(Id),
    /// `sqrt(x)`.
    Sqrt(Id),
    /// `atan2(y, x)`, stored as `[y, x]`.
    Atan2([Id; 2]),
    /// A special function (removable singularities, sign, atan2 parts).
    Fn(Special, Id),
}

impl Node {
    /// Children, in order.
    pub fn children(&self) -> &[Id] {
        match self {
            Node::Num(_) | Node::Pi | Node::Sym(_) => &[],
            Node::Add(c) | Node::Mul(c) => c,
            Node::Pow(b, _) => std::slice::from_ref(b),
            Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) | Node::Fn(_, a) => std::slice::from_ref(a),
            Node::Atan2(yx) => yx,
        }
    }

    /// Calls `f` on every child, in order.
    pub fn for_each_child(&self, f: impl FnMut(Id)) {
        self.children().iter().copied().for_each(f)
    }

    /// Whether the node has no children (a constant, pi or a symbol).
    pub fn is_leaf(&self) -> bool {
        matches!(self, Node::Num(_) | Node::Pi | Node::Sym(_))
    }
}

/// The expression arena and symbol table. All construction goes through
/// the simplifying constructors in [`super::build`].
#[derive(Default)]
pub struct Ctx {
    nodes: Vec<Node>,
    /// (with the fast integer hasher of [`super::pairs`]: nodes are
    /// handles and numbers, and SipHash was a tenth of a long chain's time)
    table: HashMap<Node, Id, super::pairs::Fast>,
    sym_names: Vec<String>,
    sym_table: HashMap<String, SymId>,
    /// Symbols the derivations introduce (intermediates, their own
    /// arguments), interned apart from `sym_table`: a model's joint called
    /// `b0` and the `b0` a derivation binds are different symbols.
    internal_table: HashMap<String, SymId>,
    pub(super) diff_memo: HashMap<(Id, SymId), Id, super::pairs::Fast>,
    /// `mul_expand` distributes only while the result has at most this many
    /// terms (`None`: [`super::build::EXPAND_MAX_TERMS`]).
    pub(super) expand_limit: Option<usize>,
    /// [`Ctx::share_pairs`] results by their input programs.
    pub(super) share_memo: HashMap<Vec<Vec<Id>>, Vec<Vec<Id>>>,
    /// Where the long rewriting passes stop early ([`Ctx::set_stop`]).
    stop: (Option<std::time::Instant>, Option<usize>),
    /// The weights every cost comparison uses ([`Ctx::set_cost_model`]).
    cost_model: super::count::CostModel,
}

impl Ctx {
    /// An empty arena.
    pub fn new() -> Ctx {
        Ctx::default()
    }

    /// Set how many terms [`Ctx::mul_expand`] may produce before it
    /// multiplies without expanding (default
    /// [`EXPAND_MAX_TERMS`](super::build::EXPAND_MAX_TERMS)).
    pub fn set_expand_max_terms(&mut self, n: usize) {
        self.expand_limit = Some(n);
    }

    /// Weigh operations by `m` ([`CostModel`](super::CostModel), default
    /// [`CostModel::default`](super::CostModel::default)) wherever a
    /// derivation in this arena compares costs: formulation choices, and
    /// the rewrites kept only when they lower the cost (pair sharing,
    /// common factors, angle-sum splits, CSE's moves). Set it before
    /// deriving: results already memoised under another model are dropped.
    pub fn set_cost_model(&mut self, m: super::count::CostModel) {
        if m != self.cost_model {
            self.share_memo.clear();
        }
        self.cost_model = m;
    }

    /// The weights costs are compared by ([`Ctx::set_cost_model`]).
    pub fn cost_model(&self) -> &super::count::CostModel {
        &self.cost_model
    }

    /// Let the long rewriting passes (pair sharing, common factors) stop
    /// early, leaving their input as it was, once the clock is past
    /// `deadline` or the arena holds more than `max_nodes` nodes. A
    /// derivation sets these to its limits and checks them itself after
    /// every part (its `Limits`), so a stopped pass never
    /// reaches the output: the result is the same as without them unless
    /// the derivation fails.
    pub fn set_stop(&mut self, deadline: Option<std::time::Instant>, max_nodes: Option<usize>) {
        self.stop = (deadline, max_nodes);
    }

    /// Whether the clock or the arena is past what [`Ctx::set_stop`] set.
    pub fn past_stop(&self) -> bool {
        self.stop.1.is_some_and(|m| self.len() > m) || self.stop.0.is_some_and(|d| std::time::Instant::now() > d)
    }

    /// The unique handle of `node` (inserted if new). Constructors call
    /// this after simplifying; calling it directly bypasses simplification.
    pub(super) fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.table.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression arena overflow"));
        self.nodes.push(node.clone());
        self.table.insert(node, id);
        id
    }

    /// The handle of `node` if it already exists (never inserts).
    pub(super) fn lookup_node(&self, node: &Node) -> Option<Id> {
        self.table.get(node).copied()
    }

    /// The node behind a handle.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.0 as usize]
    }

    /// Number of distinct nodes ever created.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The symbol called `name`, created on first use.
    pub fn symbol(&mut self, name: &str) -> SymId {
        if let Some(&s) = self.sym_table.get(name) {
            return s;
        }
        let s = SymId(self.sym_names.len() as u32);
        self.sym_names.push(name.to_string());
        self.sym_table.insert(name.to_string(), s);
        s
    }

    /// The internal symbol `name`: interned apart from [`Ctx::symbol`]'s, so
    /// a name a derivation chooses never *is* a symbol of the model (the
    /// emitters give two symbols of one name distinct identifiers).
    pub fn internal_symbol(&mut self, name: &str) -> SymId {
        if let Some(&s) = self.internal_table.get(name) {
            return s;
        }
        let s = SymId(self.sym_names.len() as u32);
        self.sym_names.push(name.to_string());
        self.internal_table.insert(name.to_string(), s);
        s
    }

    /// Whether `s` was made by [`Ctx::internal_symbol`].
    pub fn is_internal(&self, s: SymId) -> bool {
        self.internal_table.get(self.sym_name(s)) == Some(&s)
    }

    /// The name of a symbol.
    pub fn sym_name(&self, s: SymId) -> &str {
        &self.sym_names[s.0 as usize]
    }

    /// The expression node for symbol `name`.
    pub fn var(&mut self, name: &str) -> Id {
        let s = self.symbol(name);
        self.intern(Node::Sym(s))
    }

    /// The expression that is just the symbol `s`.
    pub fn sym_expr(&mut self, s: SymId) -> Id {
        self.intern(Node::Sym(s))
    }

    /// The constant value of `id`, if it is a constant.
    pub fn as_num(&self, id: Id) -> Option<Num> {
        match self.node(id) {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// Whether `id` is the constant 0.
    pub fn is_zero(&self, id: Id) -> bool {
        self.as_num(id).is_some_and(Num::is_zero)
    }

    /// All nodes reachable from `roots`, in ascending (topological) order.
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.0 as usize], true) {
                continue;
            }
            out.push(id);
            self.node(id).for_each_child(|c| {
                if !seen[c.0 as usize] {
                    stack.push(c)
                }
            });
        }
        out.sort_unstable();
        out
    }

    /// Number of distinct nodes reachable from `roots` (the DAG size).
    pub fn dag_size(&self, roots: &[Id]) -> usize {
        self.reachable(roots).len()
    }

    /// Symbols occurring in the expressions, in `SymId` order.
    pub fn free_symbols(&self, roots: &[Id]) -> Vec<SymId> {
        let mut s: Vec<SymId> = self
            .reachable(roots)
            .into_iter()
            .filter_map(|id| match self.node(id) {
                Node::Sym(s) => Some(*s),
                _ => None,
            })
            .collect();
        s.sort_unstable();
        s.dedup();
        s
    }
}
