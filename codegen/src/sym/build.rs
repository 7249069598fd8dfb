//! Simplifying constructors: every expression is built through these, so
//! every node in the arena is already in canonical, simplified form.
//!
//! Rules applied at construction:
//! - constant folding (exact for rationals), `x+0`, `x*1`, `x*0`, `x^1`, `x^0`;
//! - flattening and canonical ordering of sums and products;
//! - collecting like terms (`2x + 3x -> 5x`) and like factors (`x*x -> x^2`);
//!   inside a sum, `c * (a + b)` is distributed (a sum with coefficient 1 is
//!   flattened into its parent, so its multiples must be too, or `S - S`
//!   would not cancel; the cost is linear);
//! - `sin(-x) = -sin x`, `cos(-x) = cos x`, exact `sin`/`cos` at multiples
//!   of pi/2 and shifts `sin(x + pi/2) = cos x`;
//! - in sums: `a sin^2 x + a cos^2 x -> a` and the angle-addition pairs
//!   `a sin x sin y + a cos x cos y -> a cos(x - y)` (and the three sibling
//!   forms), also under a common factor.
//!
//! Nothing is expanded: a product of sums stays a product of sums.

use super::arena::{Ctx, Id, Node};
use super::num::Num;
use indexmap::IndexMap;

pub(super) type Factors = Vec<(Id, i32)>;

/// [`Ctx::mul_expand`] distributes only while the result has at most this
/// many terms; beyond that it multiplies without expanding.
pub const EXPAND_MAX_TERMS: usize = 16;

impl Ctx {
    /// The constant `n`.
    pub fn num(&mut self, n: Num) -> Id {
        self.intern(Node::Num(n))
    }

    /// The integer constant `v`.
    pub fn int(&mut self, v: i64) -> Id {
        self.num(Num::int(v))
    }

    /// The exact rational constant `n / d`.
    pub fn rat(&mut self, n: i64, d: i64) -> Id {
        self.num(Num::rat(n as i128, d as i128))
    }

    /// A float constant (normalised: exact integers become rationals).
    pub fn float(&mut self, v: f64) -> Id {
        self.num(Num::float(v))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.num(Num::ZERO)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.num(Num::ONE)
    }

    /// The constant pi.
    pub fn pi(&mut self) -> Id {
        self.intern(Node::Pi)
    }

    /// `a + b`, simplified.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.sum(&[a, b])
    }

    /// `a - b`, simplified.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// `a b`, simplified.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.product(&[a, b])
    }

    /// `a * b` with sums distributed (`(x + y) z -> x z + y z`) when the
    /// result stays small, so that trigonometric pairs can meet and cancel.
    /// Used by the mechanics layer for rotation products; never implicit.
    pub fn mul_expand(&mut self, a: Id, b: Id) -> Id {
        let terms = |cx: &Ctx, e: Id| -> Vec<Id> {
            match cx.node(e) {
                Node::Add(ch) => ch.to_vec(),
                _ => vec![e],
            }
        };
        let (ta, tb) = (terms(self, a), terms(self, b));
        let limit = self.expand_limit.unwrap_or(EXPAND_MAX_TERMS);
        if ta.len() * tb.len() > limit || (ta.len() == 1 && tb.len() == 1) {
            return self.mul(a, b);
        }
        let mut prods = Vec::with_capacity(ta.len() * tb.len());
        for &x in &ta {
            for &y in &tb {
                prods.push(self.mul(x, y));
            }
        }
        self.sum(&prods)
    }

    /// `a / b` (as `a b^-1`), simplified.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let rb = self.powi(b, -1);
        self.product(&[a, rb])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        let m1 = self.num(Num::MINUS_ONE);
        self.product(&[m1, a])
    }

    /// `c a` for a constant `c`, distributed into sums.
    pub fn scale(&mut self, c: Num, a: Id) -> Id {
        let c = self.num(c);
        self.product(&[c, a])
    }

    /// The numeric coefficient of a term: its leading number for a
    /// product, itself for a number, 1 otherwise (what a printer's sign and
    /// magnitude of the term come from).
    pub fn coefficient(&self, t: Id) -> Num {
        match self.node(t) {
            Node::Mul(ch) => self.as_num(ch[0]).unwrap_or(Num::ONE),
            Node::Num(n) => *n,
            _ => Num::ONE,
        }
    }

    /// Split a term into its numeric coefficient and the rest (`None` for a pure number).
    pub(super) fn split_coef(&mut self, t: Id) -> (Num, Option<Id>) {
        match self.node(t) {
            Node::Num(n) => (*n, None),
            Node::Mul(ch) => {
                if let Node::Num(c) = self.node(ch[0]) {
                    let c = *c;
                    let rest: Vec<Id> = ch[1..].to_vec();
                    let m = if rest.len() == 1 {
                        rest[0]
                    } else {
                        self.intern(Node::Mul(rest.into()))
                    };
                    (c, Some(m))
                } else {
                    (Num::ONE, Some(t))
                }
            }
            _ => (Num::ONE, Some(t)),
        }
    }

    /// Sum of terms, simplified.
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        let mut konst = Num::ZERO;
        let mut map: IndexMap<Id, Num> = IndexMap::new();
        let mut stack: Vec<Id> = terms.iter().rev().copied().collect();
        while let Some(t) = stack.pop() {
            match self.node(t) {
                Node::Num(n) => konst = konst.add(*n),
                Node::Add(ch) => stack.extend(ch.iter().rev().copied()),
                _ => {
                    let (c, m) = self.split_coef(t);
                    // a numeric multiple of a sum is distributed, so that
                    // `x - (x + y)` collects to `-y`
                    if let Some(Node::Add(inner)) = m.map(|m| self.node(m).clone()) {
                        for &it in inner.iter().rev() {
                            let scaled = self.scale(c, it);
                            stack.push(scaled);
                        }
                        continue;
                    }
                    if let Some(m) = m {
                        let e = map.entry(m).or_insert(Num::ZERO);
                        *e = e.add(c);
                    }
                }
            }
        }
        map.retain(|_, c| !c.is_zero());
        if map.len() >= 2 {
            self.trig_pairs(&mut map, &mut konst);
        }
        let mut out: Vec<Id> = Vec::with_capacity(map.len() + 1);
        for (m, c) in map {
            if c.is_zero() {
                continue;
            }
            let t = if c.is_one() { m } else { self.scale(c, m) };
            out.push(t);
        }
        out.sort_unstable();
        if out.is_empty() {
            return self.num(konst);
        }
        if konst.is_zero() && out.len() == 1 {
            return out[0];
        }
        if !konst.is_zero() {
            let k = self.num(konst);
            out.insert(0, k);
        }
        self.intern(Node::Add(out.into()))
    }

    pub(super) fn factors_of(&self, m: Id) -> Factors {
        let one = |id: Id| match self.node(id) {
            Node::Pow(b, e) => (*b, *e),
            _ => (id, 1),
        };
        match self.node(m) {
            Node::Mul(ch) => ch.iter().map(|&c| one(c)).collect(),
            _ => vec![one(m)],
        }
    }

    pub(super) fn build_factors(&mut self, f: &Factors) -> Id {
        let parts: Vec<Id> = f.iter().map(|&(b, e)| self.powi(b, e)).collect();
        self.product(&parts)
    }

    /// Product of factors, simplified.
    pub fn product(&mut self, factors: &[Id]) -> Id {
        let mut coef = Num::ONE;
        let mut map: IndexMap<Id, i32> = IndexMap::new();
        let mut stack: Vec<Id> = factors.iter().rev().copied().collect();
        while let Some(f) = stack.pop() {
            match self.node(f) {
                Node::Num(n) => coef = coef.mul(*n),
                Node::Mul(ch) => stack.extend(ch.iter().rev().copied()),
                Node::Pow(b, e) => *map.entry(*b).or_insert(0) += *e,
                _ => *map.entry(f).or_insert(0) += 1,
            }
        }
        if coef.is_zero() {
            return self.num(Num::ZERO);
        }
        // sqrt(x)^2 = x
        let sqrt_bases: Vec<(Id, Id, i32)> = map
            .iter()
            .filter(|(_, e)| e.abs() >= 2)
            .filter_map(|(&b, &e)| match self.node(b) {
                Node::Sqrt(x) => Some((b, *x, e)),
                _ => None,
            })
            .collect();
        for (b, x, e) in sqrt_bases {
            map.insert(b, e % 2);
            let px = self.powi(x, e / 2);
            match self.node(px) {
                Node::Num(n) => coef = coef.mul(*n),
                Node::Pow(pb, pe) => *map.entry(*pb).or_insert(0) += *pe,
                Node::Mul(_) => {
                    let fs = self.factors_of(px);
                    for (fb, fe) in fs {
                        match self.node(fb) {
                            Node::Num(n) => coef = coef.mul(n.powi(fe)),
                            _ => *map.entry(fb).or_insert(0) += fe,
                        }
                    }
                }
                _ => *map.entry(px).or_insert(0) += 1,
            }
        }
        // a float coefficient times pi folds to a float
        if matches!(coef, Num::Float(_)) {
            let pi = self.pi();
            if let Some(&e) = map.get(&pi) {
                coef = coef.mul(Num::float(std::f64::consts::PI.powi(e)));
                map.shift_remove(&pi);
            }
        }
        let mut out: Vec<Id> = Vec::with_capacity(map.len() + 1);
        for (b, e) in map {
            match e {
                0 => {}
                1 => out.push(b),
                _ => out.push(self.intern(Node::Pow(b, e))),
            }
        }
        out.sort_unstable();
        if out.is_empty() {
            return self.num(coef);
        }
        if coef.is_one() && out.len() == 1 {
            return out[0];
        }
        if !coef.is_one() {
            let c = self.num(coef);
            out.insert(0, c);
        }
        self.intern(Node::Mul(out.into()))
    }

    /// Integer power, simplified.
    pub fn powi(&mut self, b: Id, e: i32) -> Id {
        if e == 0 {
            return self.one();
        }
        if e == 1 {
            return b;
        }
        match self.node(b).clone() {
            Node::Num(n) => self.num(n.powi(e)),
            Node::Pow(c, m) => self.powi(c, m * e),
            Node::Mul(ch) => {
                let parts: Vec<Id> = ch.iter().map(|&f| self.powi(f, e)).collect();
                self.product(&parts)
            }
            Node::Sqrt(x) if e % 2 == 0 => self.powi(x, e / 2),
            _ => self.intern(Node::Pow(b, e)),
        }
    }

    /// `-x`, with the sign pushed into every term when `x` is a sum (so that
    /// `looks_negative(negate_terms(x))` is false whenever `looks_negative(x)`, except where terms tie; see [`Self::sign_flipped`]).
    pub fn negate_terms(&mut self, x: Id) -> Id {
        match self.node(x).clone() {
            Node::Add(ch) => {
                let terms: Vec<Id> = ch.iter().map(|&t| self.neg(t)).collect();
                self.sum(&terms)
            }
            _ => self.neg(x),
        }
    }

    /// `negate_terms(x)` when `x` looks negative and its negation does not:
    /// the argument an odd or even function is rewritten to. `None` also
    /// where both look negative (terms whose smallest monomial ties can
    /// reorder when negated), so that such a rewrite never loops.
    pub fn sign_flipped(&mut self, x: Id) -> Option<Id> {
        if !self.looks_negative(x) {
            return None;
        }
        let nx = self.negate_terms(x);
        (!self.looks_negative(nx)).then_some(nx)
    }

    /// Whether an expression "looks negative": exactly one of `x` and `-x`
    /// does (for `x != 0`), which gives trig functions a canonical sign.
    pub fn looks_negative(&self, x: Id) -> bool {
        match self.node(x) {
            Node::Num(n) => n.is_negative(),
            Node::Mul(ch) => matches!(self.node(ch[0]), Node::Num(c) if c.is_negative()),
            Node::Add(ch) => {
                // the term with the smallest mono decides
                let mut best: Option<(Id, bool)> = None;
                for &t in ch.iter() {
                    let (m, neg) = match self.node(t) {
                        Node::Num(_) => continue,
                        Node::Mul(mc) => match self.node(mc[0]) {
                            Node::Num(c) => (mc[1], c.is_negative()),
                            _ => (mc[0], false),
                        },
                        _ => (t, false),
                    };
                    if best.is_none_or(|(bm, _)| m < bm) {
                        best = Some((m, neg));
                    }
                }
                best.is_some_and(|(_, n)| n)
            }
            _ => false,
        }
    }
}
