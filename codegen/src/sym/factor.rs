//! Common factors of the terms of a sum: `a x + a y -> a (x + y)`.
//!
//! Construction never factors (sums stay flat so that like terms and
//! trigonometric pairs meet), so a sum such as `-0.13 wy^2 - 0.13 wz^2`
//! (the centripetal part of a point's acceleration) or `wx u + wx v`
//! multiplies by the same factor once per term. Taking a factor shared by
//! `k` products out saves `k - 1` multiplications when those products are
//! used nowhere else. A sum's terms are grouped greedily, the factor shared
//! by the most terms first (the single-level "kernel" extraction of
//! multivariate polynomial factoring; Hosangadi, Fallah and Kastner, IEEE
//! TCAD 25(10), 2006). Numeric coefficients count as factors by magnitude:
//! `0.5 x - 0.5 y -> 0.5 (x - y)`.
//!
//! Optionally (`one_sign`; [`super::pairs`] counts both) an inner sum gets
//! one sign: `-s1 x - s1 y -> -(s1 (x + y))`, so that it is the node `x +
//! y` another sum formed (`c1 x + c1 y -> c1 (x + y)`) and is computed once
//! (in a rotation `Rz(q) M`, the rows `c M_0 - s M_1` and `s M_0 + c M_1`).
//!
//! Like [`super::pairs`], the factored nodes are built as given, for
//! straight-line programs only.

use super::arena::{Ctx, Id, Node};
use super::pairs::{walk, FastMap};
use std::collections::HashSet;

/// A term of a sum as a sign (`true`: negative) and its factors other than
/// a sign (a coefficient by magnitude); `None` when it is no product of at
/// least two such factors or has a denominator.
fn split(ctx: &mut Ctx, t: Id) -> Option<(bool, Vec<Id>)> {
    let Node::Mul(ch) = ctx.node(t).clone() else {
        return None;
    };
    let mut neg = false;
    let mut fs = Vec::with_capacity(ch.len());
    for &c in ch.iter() {
        match ctx.node(c).clone() {
            Node::Num(n) => {
                neg = n.is_negative();
                let m = if neg { n.neg() } else { n };
                if !m.is_one() {
                    fs.push(ctx.num(m));
                }
            }
            Node::Pow(_, e) if e < 0 => return None,
            _ => fs.push(c),
        }
    }
    (fs.len() >= 2).then_some((neg, fs))
}

impl Ctx {
    /// One program's sums with their common factors taken out; `known` are
    /// the nodes earlier programs computed (left as they are).
    pub(super) fn factor_in_program(
        &mut self,
        exprs: &[Id],
        known: &HashSet<Id>,
        one_sign: bool,
    ) -> (Vec<Id>, FastMap<Id, Id>) {
        let order = walk(self, exprs, &|id| known.contains(&id));
        let mut uses: FastMap<Id, u32> = FastMap::default();
        for &id in &order {
            self.node(id).for_each_child(|c| *uses.entry(c).or_insert(0) += 1);
        }
        for &e in exprs {
            *uses.entry(e).or_insert(0) += 1;
        }
        let mut map: FastMap<Id, Id> = FastMap::default();
        for (i, &id) in order.iter().enumerate() {
            if i % 1024 == 1023 && self.past_stop() {
                // the rest as it was (see [`Ctx::set_stop`])
                return (exprs.to_vec(), FastMap::default());
            }
            let new = match self.node(id).clone() {
                Node::Add(ch) => self.factored_sum(&ch, &uses, known, &map, one_sign),
                _ => self.remapped(id, &map),
            };
            if new != id {
                map.insert(id, new);
            }
        }
        let out = exprs.iter().map(|e| map.get(e).copied().unwrap_or(*e)).collect();
        (out, map)
    }

    /// The sum of `terms` (children of one sum node) with common factors
    /// of its single-use product terms taken out, greedily.
    fn factored_sum(
        &mut self,
        terms: &[Id],
        uses: &FastMap<Id, u32>,
        known: &HashSet<Id>,
        map: &FastMap<Id, Id>,
        one_sign: bool,
    ) -> Id {
        let m = |c: Id| map.get(&c).copied().unwrap_or(c);
        let mut kept: Vec<Id> = Vec::new();
        // open terms: (sign, factors, the term itself)
        let mut open: Vec<(bool, Vec<Id>, Id)> = Vec::new();
        for &t in terms {
            let single = uses.get(&t) == Some(&1) && !known.contains(&t);
            match single.then(|| split(self, m(t))).flatten() {
                Some((neg, fs)) => open.push((neg, fs, m(t))),
                None => kept.push(m(t)),
            }
        }
        self.factor_terms(open, kept, one_sign)
    }

    /// `kept` plus the `open` terms (sign, factors, the term), with the
    /// factors the open terms share taken out, the most shared first, and
    /// the inner sums factored in turn (Horner's scheme, greedily).
    fn factor_terms(&mut self, mut open: Vec<(bool, Vec<Id>, Id)>, mut kept: Vec<Id>, one_sign: bool) -> Id {
        loop {
            // the factor shared by the most open terms (ties: smallest Id)
            let mut count: FastMap<Id, usize> = FastMap::default();
            for (_, fs, _) in &open {
                for &f in fs {
                    *count.entry(f).or_insert(0) += 1;
                }
            }
            let best = open
                .iter()
                .flat_map(|(_, fs, _)| fs.iter().copied())
                .filter(|f| count[f] >= 2)
                .max_by_key(|&f| (count[&f], std::cmp::Reverse(f)));
            let Some(f) = best else { break };
            let (mut with, without): (Vec<_>, Vec<_>) = open.into_iter().partition(|(_, fs, _)| fs.contains(&f));
            open = without;
            // with `one_sign`, one sign for `f (x + y)` and `f (-x - y)`: the
            // term with the least remaining factors is positive inside, so
            // that a sum and its negation are one node (computed once)
            let lead = with
                .iter()
                .map(|(neg, fs, _)| {
                    let mut rest: Vec<Id> = fs.iter().copied().filter(|&x| x != f).collect();
                    rest.sort_unstable();
                    (rest, *neg)
                })
                .min();
            let flip = one_sign && lead.is_some_and(|(_, neg)| neg);
            if flip {
                for e in &mut with {
                    e.0 = !e.0;
                }
            }
            let mut inner_open = Vec::new();
            let mut inner_kept = Vec::new();
            for (neg, fs, _) in with {
                let rest: Vec<Id> = fs.into_iter().filter(|&x| x != f).collect();
                let mut signed = rest.clone();
                if neg {
                    // the sign joins the coefficient, or is one
                    match signed
                        .iter()
                        .enumerate()
                        .find_map(|(i, &x)| self.as_num(x).map(|c| (i, c)))
                    {
                        Some((i, c)) => signed[i] = self.num(c.neg()),
                        None => signed.push(self.int(-1)),
                    }
                }
                let t = self.grouped(false, signed);
                if rest.len() >= 2 {
                    inner_open.push((neg, rest, t));
                } else {
                    inner_kept.push(t);
                }
            }
            let s = self.factor_terms(inner_open, inner_kept, one_sign);
            let outer = match (flip, self.as_num(f)) {
                (false, _) => f,
                (true, Some(c)) => self.num(c.neg()),
                (true, None) => {
                    let m1 = self.int(-1);
                    kept.push(self.grouped(false, vec![m1, f, s]));
                    continue;
                }
            };
            kept.push(self.grouped(false, vec![outer, s]));
        }
        kept.extend(open.into_iter().map(|(_, _, t)| t));
        self.grouped(true, kept)
    }
}
