//! Binary sharing inside n-ary sums and products.
//!
//! Sums and products are flat n-ary nodes, so hash-consing shares whole
//! sums and whole products but not the pairs of factors (or terms) several
//! of them have in common: `k s2 r01` and `k s2 r02` are two nodes that
//! both multiply `k s2`, which a binary expression graph (CasADi's SX, a
//! C compiler's CSE over `a*b*c`) would compute once. [`Ctx::share_pairs`]
//! finds such pairs and regroups the products and sums that contain them,
//! greedily, the most widely shared pair first (the classic greedy pair
//! extraction for common subexpressions of n-ary operators; see e.g.
//! Hosangadi, Fallah and Kastner, "Optimizing polynomial expressions by
//! algebraic factorization and common subexpression elimination", IEEE
//! TCAD 25(10), 2006).
//!
//! The regrouped nodes are built as given (a product of a product, a sum
//! of a sum), not through the simplifying constructors, which would
//! flatten them again: the result is for straight-line programs only
//! (counting, evaluation, emission), never for further derivation. The
//! rewrite is kept only when it lowers the weighted cost after CSE
//! ([`OpCount::cost_in`], the arena's [`CostModel`](super::CostModel)).

use super::arena::{Ctx, Id, Node};
use super::count::OpCount;
use super::cse::Program;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

/// A multiplicative hasher for the integer keys of these passes (handles
/// and pairs of handles; the std default, SipHash, is built to resist
/// adversarial keys, which these are not). Maps keyed by it are only used
/// for lookup, or iterated where the order cannot matter.
#[derive(Default, Clone, Copy)]
pub(super) struct IntHasher(u64);

impl std::hash::Hasher for IntHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
    fn finish(&self) -> u64 {
        // the product's low bits depend only on the inputs' low bits, and
        // the table indexes by low bits: keys differing in their high bits
        // (floats) would share buckets and make lookups linear; rotating
        // brings the well-mixed high bits down (as rustc-hash does)
        self.0.rotate_left(26)
    }
}

pub(super) type Fast = std::hash::BuildHasherDefault<IntHasher>;
pub(super) type FastMap<K, V> = HashMap<K, V, Fast>;
pub(super) type FastSet<K> = HashSet<K, Fast>;

/// Tokens of the greedy pairing: a child node (`Id` in the low 32 bits) or,
/// with this bit set, a pair made earlier (its index).
const PAIR: u64 = 1 << 32;

type Pair = (u64, u64);

fn key(a: u64, b: u64) -> Pair {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Greedy pair extraction over `lists` (each the tokens of one sum or
/// product, distinct within a list): while some pair of tokens occurs in at
/// least two lists, the most frequent pair (ties: the smallest tokens)
/// becomes a new token in every list holding both. Returns the rewritten
/// lists and the pairs, in creation order (a pair's tokens are earlier).
///
/// The queue holds, for every pair occurring twice or more, an entry whose
/// count is at least the pair's (counts that fall are corrected only when
/// their entry comes first, then pushed again): an entry that comes first
/// with its pair's true count is the most frequent pair, as with exact
/// entries, at a fraction of the queue's traffic. When `stop` holds (it is
/// asked every few thousand pairs) the pairing ends where it is: the lists
/// and pairs so far are consistent, only less is shared.
fn greedy(mut lists: Vec<Vec<u64>>, stop: &dyn Fn() -> bool) -> (Vec<Vec<u64>>, Vec<Pair>) {
    let mut count: FastMap<Pair, u32> = FastMap::default();
    let mut occ: FastMap<u64, Vec<usize>> = FastMap::default();
    let mut heap: BinaryHeap<(u32, Reverse<Pair>)> = BinaryHeap::new();
    for (i, l) in lists.iter().enumerate() {
        for (a, &x) in l.iter().enumerate() {
            occ.entry(x).or_default().push(i);
            for &y in &l[a + 1..] {
                *count.entry(key(x, y)).or_insert(0) += 1;
            }
        }
        if i % 1024 == 1023 && stop() {
            return (lists, Vec::new());
        }
    }
    // the heap's order is total (distinct pairs), so filling it from the
    // map's iteration order does not change what is popped
    for (&p, &c) in &count {
        if c >= 2 {
            heap.push((c, Reverse(p)));
        }
    }
    let mut pairs: Vec<Pair> = Vec::new();
    let mut popped: usize = 0;
    while let Some((c, Reverse(p))) = heap.pop() {
        popped += 1;
        if popped % 4096 == 0 && stop() {
            break;
        }
        let now = count.get(&p).copied().unwrap_or(0);
        if now != c {
            // fallen since it was pushed (counts of existing pairs only fall)
            if now >= 2 {
                heap.push((now, Reverse(p)));
            }
            continue;
        }
        let t = PAIR | pairs.len() as u64;
        pairs.push(p);
        let users: Vec<usize> = occ
            .get(&p.0)
            .map(|v| {
                v.iter()
                    .copied()
                    .filter(|&i| lists[i].contains(&p.0) && lists[i].contains(&p.1))
                    .collect()
            })
            .unwrap_or_default();
        let mut new_pairs: Vec<Pair> = Vec::new();
        for &i in &users {
            let others: Vec<u64> = lists[i].iter().copied().filter(|&x| x != p.0 && x != p.1).collect();
            for &o in &others {
                for k in [key(p.0, o), key(p.1, o)] {
                    if let Some(n) = count.get_mut(&k) {
                        *n -= 1;
                    }
                }
                let k = key(t, o);
                let n = count.entry(k).or_insert(0);
                if *n == 0 {
                    new_pairs.push(k);
                }
                *n += 1;
            }
            if let Some(n) = count.get_mut(&p) {
                *n -= 1;
            }
            let mut l = others;
            l.push(t);
            lists[i] = l;
            occ.entry(t).or_default().push(i);
        }
        for k in new_pairs {
            let n = count[&k];
            if n >= 2 {
                heap.push((n, Reverse(k)));
            }
        }
    }
    (lists, pairs)
}

/// Nodes reachable from `roots` without entering nodes for which `stop`
/// holds, in ascending (topological) order.
pub(super) fn walk(ctx: &Ctx, roots: &[Id], stop: &dyn Fn(Id) -> bool) -> Vec<Id> {
    let mut seen: FastSet<Id> = FastSet::default();
    let mut stack: Vec<Id> = roots.iter().copied().filter(|&r| !stop(r)).collect();
    let mut out = Vec::new();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        out.push(id);
        ctx.node(id).for_each_child(|c| {
            if !seen.contains(&c) && !stop(c) {
                stack.push(c)
            }
        });
    }
    out.sort_unstable();
    out
}

/// Whether a child of a sum or product takes part in pairing: every term
/// of a sum; every factor of a product except a sign (free: it folds into a
/// subtraction) and a reciprocal (it is the product's division).
fn pairable(ctx: &Ctx, parent: &Node, c: Id) -> bool {
    match parent {
        Node::Add(_) => true,
        Node::Mul(_) => match ctx.node(c) {
            Node::Num(n) => !(n.is_one() || n.is_minus_one()),
            Node::Pow(_, e) => *e > 0,
            _ => true,
        },
        _ => false,
    }
}

impl Ctx {
    /// A sum (`add`) or product of `children` as given, constant first and
    /// the rest in `Id` order; one child is that child.
    pub(super) fn grouped(&mut self, add: bool, mut children: Vec<Id>) -> Id {
        if children.len() == 1 {
            return children[0];
        }
        children.sort_unstable_by_key(|&c| (self.as_num(c).is_none(), c));
        let ch: Box<[Id]> = children.into();
        self.intern(if add { Node::Add(ch) } else { Node::Mul(ch) })
    }

    /// `node` with its children replaced through `map` (built as given).
    pub(super) fn remapped(&mut self, id: Id, map: &FastMap<Id, Id>) -> Id {
        let node = self.node(id).clone();
        let m = |c: Id| map.get(&c).copied().unwrap_or(c);
        if node.children().iter().all(|&c| m(c) == c) {
            return id;
        }
        match node {
            Node::Add(ch) => self.grouped(true, ch.iter().map(|&c| m(c)).collect()),
            Node::Mul(ch) => self.grouped(false, ch.iter().map(|&c| m(c)).collect()),
            Node::Pow(b, e) => self.intern(Node::Pow(m(b), e)),
            Node::Sin(a) => self.intern(Node::Sin(m(a))),
            Node::Cos(a) => self.intern(Node::Cos(m(a))),
            Node::Sqrt(a) => self.intern(Node::Sqrt(m(a))),
            Node::Fn(s, a) => self.intern(Node::Fn(s, m(a))),
            Node::Atan2([y, x]) => self.intern(Node::Atan2([m(y), m(x)])),
            Node::Num(_) | Node::Pi | Node::Sym(_) => id,
        }
    }

    /// One program's expressions with the shared pairs of its sums (`add`)
    /// or its products regrouped; `known` are the nodes earlier programs
    /// computed (left as they are).
    fn share_in_program(&mut self, exprs: &[Id], known: &HashSet<Id>, add: bool) -> (Vec<Id>, FastMap<Id, Id>) {
        let order = walk(self, exprs, &|id| known.contains(&id));
        let mut users: Vec<Id> = Vec::new();
        let mut lists: Vec<Vec<u64>> = Vec::new();
        for &id in &order {
            let node = self.node(id);
            if matches!(node, Node::Add(_)) != add || !matches!(node, Node::Add(_) | Node::Mul(_)) {
                continue;
            }
            let l: Vec<u64> = node
                .children()
                .iter()
                .filter(|&&c| pairable(self, node, c))
                .map(|c| c.0 as u64)
                .collect();
            let mut distinct = l.clone();
            distinct.sort_unstable();
            distinct.dedup();
            if l.len() >= 2 && distinct.len() == l.len() {
                users.push(id);
                lists.push(l);
            }
        }
        // a child of one sum (product) only is in no shared pair: only the
        // others take part in the pairing (the rest stay as they are)
        let mut occurs: FastMap<u64, u32> = FastMap::default();
        for l in &lists {
            for &t in l {
                *occurs.entry(t).or_insert(0) += 1;
            }
        }
        let shared: Vec<Vec<u64>> = lists
            .iter()
            .map(|l| l.iter().copied().filter(|t| occurs[t] >= 2).collect())
            .collect();
        let alone: Vec<Vec<u64>> = lists
            .iter()
            .map(|l| l.iter().copied().filter(|t| occurs[t] < 2).collect())
            .collect();
        let (mut lists, pairs) = greedy(shared, &|| self.past_stop());
        for (l, a) in lists.iter_mut().zip(alone) {
            l.extend(a);
        }
        let user_list: FastMap<Id, usize> = users.iter().enumerate().map(|(i, &u)| (u, i)).collect();
        let mut map: FastMap<Id, Id> = FastMap::default();
        let mut pair_node: Vec<Option<Id>> = vec![None; pairs.len()];
        for &id in &order {
            let new = match user_list.get(&id) {
                Some(&u) => {
                    let node = self.node(id).clone();
                    let mut ch: Vec<Id> = node
                        .children()
                        .iter()
                        .filter(|&&c| !pairable(self, &node, c))
                        .map(|c| map.get(c).copied().unwrap_or(*c))
                        .collect();
                    for &t in &lists[u] {
                        let n = self.token_node(t, add, &pairs, &mut pair_node, &map);
                        ch.push(n);
                    }
                    self.grouped(add, ch)
                }
                None => self.remapped(id, &map),
            };
            if new != id {
                map.insert(id, new);
            }
        }
        let out = exprs.iter().map(|e| map.get(e).copied().unwrap_or(*e)).collect();
        (out, map)
    }

    fn token_node(
        &mut self,
        t: u64,
        add: bool,
        pairs: &[Pair],
        pair_node: &mut Vec<Option<Id>>,
        map: &FastMap<Id, Id>,
    ) -> Id {
        if t & PAIR == 0 {
            let id = Id(t as u32);
            return map.get(&id).copied().unwrap_or(id);
        }
        let i = (t & !PAIR) as usize;
        if let Some(n) = pair_node[i] {
            return n;
        }
        let (a, b) = pairs[i];
        let a = self.token_node(a, add, pairs, pair_node, map);
        let b = self.token_node(b, add, pairs, pair_node, map);
        let n = self.grouped(add, vec![a, b]);
        pair_node[i] = Some(n);
        n
    }

    /// One pass over successive programs: pairs of products' factors,
    /// pairs of sums' terms, or common factors of a sum's terms.
    fn share_pass(&mut self, groups: &[Vec<Id>], pass: Pass) -> Vec<Vec<Id>> {
        let mut memo: FastMap<Id, Id> = FastMap::default();
        let mut known: HashSet<Id> = HashSet::new();
        let mut out = Vec::with_capacity(groups.len());
        for g in groups {
            if self.past_stop() {
                return groups.to_vec(); // see [`Ctx::set_stop`]
            }
            // earlier programs' rewrites first, so their temporaries stay known
            let order = walk(self, g, &|id| memo.contains_key(&id) || known.contains(&id));
            for &id in &order {
                let new = self.remapped(id, &memo);
                memo.insert(id, new);
            }
            let ga: Vec<Id> = g.iter().map(|e| memo.get(e).copied().unwrap_or(*e)).collect();
            let (gc, map) = match pass {
                Pass::Products => self.share_in_program(&ga, &known, false),
                Pass::Sums => self.share_in_program(&ga, &known, true),
                Pass::Factors(one_sign) => self.factor_in_program(&ga, &known, one_sign),
            };
            for &id in &order {
                let a = memo[&id];
                if let Some(&c) = map.get(&a) {
                    memo.insert(id, c);
                }
            }
            Program::count_after(self, &gc, &mut known);
            out.push(gc);
        }
        out
    }

    /// The expressions of successive straight-line programs (`groups`:
    /// each program may use the temporaries of the earlier ones, as in
    /// [`Program::build_after`]) with the pairs of factors and of terms
    /// that several products or sums share computed once (see the module
    /// docs) and the common factors of a sum's terms taken out
    /// ([`super::factor`]); of these rewrites, in either order, the one
    /// with the lowest weighted cost after CSE ([`OpCount::cost_in`], the
    /// arena's [`CostModel`](super::CostModel)), or
    /// `groups` itself when none lowers it.
    pub fn share_pairs(&mut self, groups: &[Vec<Id>]) -> Vec<Vec<Id>> {
        // the same programs are counted for a formulation choice and then
        // emitted (and some are chosen for several kernels)
        if let Some(done) = self.share_memo.get(groups) {
            return done.clone();
        }
        let out = self.share_pairs_uncached(groups);
        // a result cut short at the stop is not the answer: not kept
        if !self.past_stop() {
            self.share_memo.insert(groups.to_vec(), out.clone());
        }
        out
    }

    fn share_pairs_uncached(&mut self, groups: &[Vec<Id>]) -> Vec<Vec<Id>> {
        if self.past_stop() {
            return groups.to_vec(); // see [`Ctx::set_stop`]
        }
        let before = programs_count(self, groups).cost_in(self);
        let mut best = (before, groups.to_vec());
        let mut consider = |cx: &Ctx, g: Vec<Vec<Id>>| {
            let c = programs_count(cx, &g).cost_in(cx);
            if c < best.0 {
                best = (c, g);
            }
        };
        // pairs alone; pairs, then common factors; common factors, then pairs
        let products = self.share_pass(groups, Pass::Products);
        let pairs = self.share_pass(&products, Pass::Sums);
        consider(self, pairs.clone());
        // common factors with the inner sums as they come, or with one sign
        // for a sum and its negation (see [`super::factor`])
        for one_sign in [false, true] {
            let then_factors = self.share_pass(&pairs, Pass::Factors(one_sign));
            let factors = self.share_pass(groups, Pass::Factors(one_sign));
            let f_products = self.share_pass(&factors, Pass::Products);
            let factors_then = self.share_pass(&f_products, Pass::Sums);
            consider(self, then_factors);
            consider(self, factors);
            consider(self, factors_then);
        }
        best.1
    }
}

/// The rewrites [`Ctx::share_pairs`] combines.
#[derive(Clone, Copy)]
enum Pass {
    Products,
    Sums,
    /// with one sign for a sum and its negation, or not
    Factors(bool),
}

/// Operations of successive programs after CSE.
pub fn programs_count(ctx: &Ctx, groups: &[Vec<Id>]) -> OpCount {
    Program::count_chain(ctx, groups)
}
