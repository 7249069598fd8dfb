//! Angle addition in straight-line programs: the sine and cosine of an
//! angle that is the sum of two angles whose sines and cosines the program
//! computes anyway.
//!
//! Kinematic chains with parallel joints, coupled joints or constant
//! offsets produce arguments such as `q2 + q3`, `j11 + c` or
//! `2 j11 + j12 + c`. When the program also evaluates `sin`/`cos` of `b`
//! and `d` with `a = b + d` (or `d` is a constant), the addition theorems
//!
//! ```text
//! sin(b + d) = sin b cos d + cos b sin d
//! cos(b + d) = cos b cos d - sin b sin d
//! ```
//!
//! replace a call into `libm` (about 100 instructions, and a spill of
//! every live register) by at most four multiplications and two additions.
//! Whether that pays is decided by the weighted cost of the whole program
//! set under the arena's [`super::count::CostModel`], not per rewrite: the
//! rewrite is kept only when it lowers that cost
//! ([`OpCount::cost_in`](super::OpCount::cost_in)).
//!
//! Like [`super::pairs`], the rewritten nodes are built as given (the
//! simplifying constructors would fold the products back into `sin(b + d)`
//! by their angle-addition rule): the result is for straight-line programs
//! only, never for further derivation.

use super::arena::{Ctx, Id, Node};
use super::pairs::{programs_count, walk, FastMap, FastSet};

/// Above this many distinct trigonometric arguments the search (quadratic
/// in their number) is skipped.
const MAX_ARGS: usize = 256;

/// How an argument `a` is split: `a = b + sign * d`, with `d` an argument of
/// the program (or a constant).
#[derive(Clone, Copy)]
struct Split {
    b: Id,
    d: Id,
    negative: bool,
}

impl Ctx {
    /// The programs `groups` (successive, as in [`Ctx::share_pairs`]) with
    /// the sines and cosines of angle sums computed from the sines and
    /// cosines of their parts (see the module docs), when that lowers the
    /// weighted cost; `groups` itself otherwise.
    pub fn split_angle_sums(&mut self, groups: &[Vec<Id>]) -> Vec<Vec<Id>> {
        let roots: Vec<Id> = groups.iter().flatten().copied().collect();
        let nodes = walk(self, &roots, &|_| false);
        let mut args: Vec<Id> = Vec::new();
        for &id in &nodes {
            if let Node::Sin(x) | Node::Cos(x) = self.node(id) {
                args.push(*x);
            }
        }
        args.sort_unstable();
        args.dedup();
        if args.len() > MAX_ARGS || !args.iter().any(|&a| matches!(self.node(a), Node::Add(_))) {
            return groups.to_vec();
        }
        // simpler arguments first: a split only uses arguments before it
        let terms = |cx: &Ctx, a: Id| match cx.node(a) {
            Node::Add(ch) => ch.len(),
            _ => 1,
        };
        args.sort_by_key(|&a| (terms(self, a), a));
        let mut splits: Vec<(Id, Split)> = Vec::new();
        let mut before: FastSet<Id> = FastSet::default();
        for &a in &args {
            if matches!(self.node(a), Node::Add(_)) {
                if let Some(s) = self.find_split(a, &args, &before) {
                    splits.push((a, s));
                }
            }
            before.insert(a);
        }
        if splits.is_empty() {
            return groups.to_vec();
        }
        let rewritten = self.apply_splits(groups, &splits);
        if programs_count(self, &rewritten).cost_in(self) < programs_count(self, groups).cost_in(self) {
            rewritten
        } else {
            groups.to_vec()
        }
    }

    /// The first argument `b` before `a` (in `args` order) with `a - b` a
    /// constant, an argument before `a`, or the negative of one.
    fn find_split(&mut self, a: Id, args: &[Id], before: &FastSet<Id>) -> Option<Split> {
        for &b in args {
            if !before.contains(&b) {
                continue;
            }
            let d = self.sub(a, b);
            if self.free_symbols(&[d]).is_empty() {
                return Some(Split { b, d, negative: false });
            }
            if d != a && before.contains(&d) {
                return Some(Split { b, d, negative: false });
            }
            let nd = self.negate_terms(d);
            if nd != a && before.contains(&nd) {
                return Some(Split {
                    b,
                    d: nd,
                    negative: true,
                });
            }
        }
        None
    }

    /// `groups` with `sin a`, `cos a` of every split argument replaced by
    /// the addition theorems in the (already replaced) sines and cosines of
    /// its parts.
    fn apply_splits(&mut self, groups: &[Vec<Id>], splits: &[(Id, Split)]) -> Vec<Vec<Id>> {
        // (sin, cos) of each argument as the rewritten programs compute them
        let mut sc: FastMap<Id, (Id, Id)> = FastMap::default();
        let mut map: FastMap<Id, Id> = FastMap::default();
        for &(a, Split { b, d, negative }) in splits {
            let (sb, cb) = self.sin_cos_of(b, &sc);
            let (sd, cd) = self.sin_cos_of(d, &sc);
            let sign = if negative { -1 } else { 1 };
            let p1 = self.product_as_given(1, &[sb, cd]);
            let p2 = self.product_as_given(sign, &[cb, sd]);
            let sin_a = self.sum_as_given(p1, p2);
            let p3 = self.product_as_given(1, &[cb, cd]);
            let p4 = self.product_as_given(-sign, &[sb, sd]);
            let cos_a = self.sum_as_given(p3, p4);
            sc.insert(a, (sin_a, cos_a));
            if let Some(s) = self.lookup_node(&Node::Sin(a)) {
                map.insert(s, sin_a);
            }
            if let Some(c) = self.lookup_node(&Node::Cos(a)) {
                map.insert(c, cos_a);
            }
        }
        let roots: Vec<Id> = groups.iter().flatten().copied().collect();
        let order = walk(self, &roots, &|id| map.contains_key(&id));
        for &id in &order {
            let new = self.remapped(id, &map);
            if new != id {
                map.insert(id, new);
            }
        }
        groups
            .iter()
            .map(|g| g.iter().map(|e| map.get(e).copied().unwrap_or(*e)).collect())
            .collect()
    }

    /// `(sin x, cos x)`: the rewritten ones of a split argument, else the
    /// plain nodes (numbers for a constant `x`).
    fn sin_cos_of(&mut self, x: Id, sc: &FastMap<Id, (Id, Id)>) -> (Id, Id) {
        match sc.get(&x) {
            Some(&p) => p,
            None => (self.sin(x), self.cos(x)),
        }
    }

    /// `x + y` built as given, a zero term left out.
    fn sum_as_given(&mut self, x: Id, y: Id) -> Id {
        let terms: Vec<Id> = [x, y].into_iter().filter(|&t| !self.is_zero(t)).collect();
        match terms.len() {
            0 => self.zero(),
            _ => self.grouped(true, terms),
        }
    }

    /// `sign * f1 * f2 ...` built as given (numbers multiplied out).
    fn product_as_given(&mut self, sign: i64, factors: &[Id]) -> Id {
        let mut k = super::num::Num::int(sign);
        let mut rest = Vec::new();
        for &f in factors {
            match self.as_num(f) {
                Some(n) => k = k.mul(n),
                None => rest.push(f),
            }
        }
        if k.is_zero() {
            return self.zero();
        }
        if !k.is_one() || rest.is_empty() {
            let kn = self.num(k);
            rest.push(kn);
        }
        self.grouped(false, rest)
    }
}
