//! Trigonometric and special-function constructors (`sin`, `cos`,
//! `sqrt`, `atan2`, the removable-singularity functions `S_n`, `sign`),
//! with exact values at multiples of pi/2, parity and shifts, and the rules
//! that rewrite trigonometric pairs inside a sum: `a sin^2 x + a cos^2 x -> a`
//! and the four angle-addition pairs under a common factor.

use super::arena::{Ctx, Id, Node, Special};
use super::build::Factors;
use super::num::Num;
use indexmap::IndexMap;
use std::collections::HashMap;

/// A partner term and the replacement terms (coefficient, term or `None` for 1).
type PairRewrite = (Id, Vec<(Num, Option<Id>)>);

impl Ctx {
    /// The trigonometric pair rules inside a sum (see module docs).
    pub(super) fn trig_pairs(&mut self, map: &mut IndexMap<Id, Num>, konst: &mut Num) {
        let has_sin = map.keys().any(|&m| {
            self.factors_of(m)
                .iter()
                .any(|&(b, _)| matches!(self.node(b), Node::Sin(_)))
        });
        if !has_sin {
            return;
        }
        for _pass in 0..8 {
            let monos: Vec<(Id, Factors)> = map
                .iter()
                .filter(|(_, c)| !c.is_zero())
                .map(|(&m, _)| (m, self.factors_of(m)))
                .collect();
            let mut index: HashMap<Factors, Id> = HashMap::new();
            for (m, f) in &monos {
                let mut k = f.clone();
                k.sort_unstable();
                index.insert(k, *m);
            }
            let mut changed = false;
            for (m, f) in &monos {
                let c1 = map[m];
                if c1.is_zero() {
                    continue;
                }
                if let Some((m2, new_terms)) = self.find_pair(f, c1, &index, map) {
                    if m2 == *m || map[&m2].is_zero() {
                        continue;
                    }
                    map.insert(*m, Num::ZERO);
                    map.insert(m2, Num::ZERO);
                    for (c, t) in new_terms {
                        match t {
                            None => *konst = konst.add(c),
                            Some(t) => {
                                let (c0, tm) = self.split_coef(t);
                                let c = c.mul(c0);
                                match tm {
                                    None => *konst = konst.add(c),
                                    Some(tm) => {
                                        let e = map.entry(tm).or_insert(Num::ZERO);
                                        *e = e.add(c);
                                    }
                                }
                            }
                        }
                    }
                    changed = true;
                }
            }
            map.retain(|_, c| !c.is_zero());
            if !changed || map.len() < 2 {
                break;
            }
        }
    }

    /// Look for the partner of the term `c1 * f` among the sum's terms.
    /// Returns the partner mono and the replacement terms (coefficient, term or None for 1).
    fn find_pair(
        &mut self,
        f: &Factors,
        c1: Num,
        index: &HashMap<Factors, Id>,
        map: &IndexMap<Id, Num>,
    ) -> Option<PairRewrite> {
        let trig: Vec<(usize, bool, Id, i32)> = f
            .iter()
            .enumerate()
            .filter_map(|(i, &(b, e))| match self.node(b) {
                Node::Sin(x) => Some((i, true, *x, e)),
                Node::Cos(x) => Some((i, false, *x, e)),
                _ => None,
            })
            .collect();
        let lookup = |ctx: &Ctx, cand: &Factors| -> Option<(Id, Num)> {
            let mut k = cand.clone();
            k.sort_unstable();
            let m2 = *index.get(&k)?;
            let c2 = *map.get(&m2)?;
            let _ = ctx;
            if c2.is_zero() {
                None
            } else {
                Some((m2, c2))
            }
        };
        // a sin^2 x + a cos^2 x = a
        for &(i, is_sin, x, e) in &trig {
            if !is_sin || e != 2 {
                continue;
            }
            let Some(cx) = self.lookup_node(&Node::Cos(x)) else {
                continue;
            };
            let mut cand = f.clone();
            cand[i] = (cx, 2);
            if let Some((m2, c2)) = lookup(self, &cand) {
                if c2 == c1 {
                    let mut rest = f.clone();
                    rest.remove(i);
                    let r = if rest.is_empty() {
                        None
                    } else {
                        Some(self.build_factors(&rest))
                    };
                    return Some((m2, vec![(c1, r)]));
                }
            }
        }
        // angle-addition pairs
        for (p, &(i, si, x, ei)) in trig.iter().enumerate() {
            if ei != 1 || !si {
                continue;
            }
            for &(j, sj, y, ej) in trig.iter().skip(p + 1).chain(trig.iter().take(p)) {
                if ej != 1 || j == i || x == y {
                    continue;
                }
                // term: sin x * (sin y | cos y); partner: cos x * (cos y | sin y)
                let Some(cx) = self.lookup_node(&Node::Cos(x)) else {
                    continue;
                };
                let partner_y = if sj {
                    self.lookup_node(&Node::Cos(y))
                } else {
                    self.lookup_node(&Node::Sin(y))
                };
                let Some(py) = partner_y else { continue };
                let mut cand = f.clone();
                cand[i] = (cx, 1);
                cand[j] = (py, 1);
                let Some((m2, c2)) = lookup(self, &cand) else {
                    continue;
                };
                let same = c2 == c1;
                let opposite = c2 == c1.neg();
                if !same && !opposite {
                    continue;
                }
                let mut rest = f.clone();
                let (hi, lo) = if i > j { (i, j) } else { (j, i) };
                rest.remove(hi);
                rest.remove(lo);
                let new = if sj {
                    // c1 sin x sin y + c2 cos x cos y
                    if same {
                        let d = self.sub(x, y);
                        (c1, self.cos(d))
                    } else {
                        let s = self.add(x, y);
                        (c2, self.cos(s))
                    }
                } else {
                    // c1 sin x cos y + c2 cos x sin y
                    if same {
                        let s = self.add(x, y);
                        (c1, self.sin(s))
                    } else {
                        let d = self.sub(x, y);
                        (c1, self.sin(d))
                    }
                };
                let r = if rest.is_empty() {
                    new.1
                } else {
                    let r = self.build_factors(&rest);
                    self.mul(r, new.1)
                };
                return Some((m2, vec![(new.0, Some(r))]));
            }
        }
        None
    }

    /// Split `x = k*pi + rest` when `x` contains a rational multiple of pi.
    fn pi_split(&mut self, x: Id) -> Option<(Num, Id)> {
        let pi = self.pi();
        let coef_of = |ctx: &Ctx, t: Id| -> Option<Num> {
            if t == pi {
                return Some(Num::ONE);
            }
            match ctx.node(t) {
                Node::Mul(ch) if ch.len() == 2 && ch[1] == pi => match ctx.node(ch[0]) {
                    Node::Num(c @ Num::Rat(..)) => Some(*c),
                    _ => None,
                },
                _ => None,
            }
        };
        if let Some(k) = coef_of(self, x) {
            let z = self.zero();
            return Some((k, z));
        }
        if let Node::Add(ch) = self.node(x).clone() {
            for (i, &t) in ch.iter().enumerate() {
                if let Some(k) = coef_of(self, t) {
                    let rest: Vec<Id> = ch
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, &c)| c)
                        .collect();
                    let r = self.sum(&rest);
                    return Some((k, r));
                }
            }
        }
        None
    }

    /// Quarter turns in `k*pi` when `2k` is an integer, reduced mod 4.
    fn quarter_turns(k: Num) -> Option<i64> {
        let twice = k.mul(Num::int(2)).as_int()?;
        Some(twice.rem_euclid(4))
    }

    /// `sin(x)`, with parity and exact values at multiples of pi/2.
    pub fn sin(&mut self, x: Id) -> Id {
        if let Some((k, rest)) = self.pi_split(x) {
            if let Some(m) = Self::quarter_turns(k) {
                return match m {
                    0 => self.sin(rest),
                    1 => self.cos(rest),
                    2 => {
                        let s = self.sin(rest);
                        self.neg(s)
                    }
                    _ => {
                        let c = self.cos(rest);
                        self.neg(c)
                    }
                };
            }
            if self.is_zero(rest) {
                return self.float((k.to_f64() * std::f64::consts::PI).sin());
            }
        }
        if let Some(n) = self.as_num(x) {
            return self.float(n.to_f64().sin());
        }
        if let Some(nx) = self.sign_flipped(x) {
            let s = self.sin(nx);
            return self.neg(s);
        }
        self.intern(Node::Sin(x))
    }

    /// `cos(x)`, with parity and exact values at multiples of pi/2.
    pub fn cos(&mut self, x: Id) -> Id {
        if let Some((k, rest)) = self.pi_split(x) {
            if let Some(m) = Self::quarter_turns(k) {
                return match m {
                    0 => self.cos(rest),
                    1 => {
                        let s = self.sin(rest);
                        self.neg(s)
                    }
                    2 => {
                        let c = self.cos(rest);
                        self.neg(c)
                    }
                    _ => self.sin(rest),
                };
            }
            if self.is_zero(rest) {
                return self.float((k.to_f64() * std::f64::consts::PI).cos());
            }
        }
        if let Some(n) = self.as_num(x) {
            return self.float(n.to_f64().cos());
        }
        if let Some(nx) = self.sign_flipped(x) {
            return self.cos(nx);
        }
        self.intern(Node::Cos(x))
    }

    /// `sqrt(x)` (as `x^(1/2)`).
    pub fn sqrt(&mut self, x: Id) -> Id {
        if let Some(n) = self.as_num(x) {
            return self.num(n.sqrt());
        }
        self.intern(Node::Sqrt(x))
    }

    /// `atan2(y, x)`, the quadrant-correct angle of `(x, y)`.
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(a), Some(b)) = (self.as_num(y), self.as_num(x)) {
            return self.float(a.to_f64().atan2(b.to_f64()));
        }
        self.intern(Node::Atan2([y, x]))
    }

    /// `S_n(x) = j_n(x)/x^n` (see [`Special::SphJ`]).
    pub fn sphj(&mut self, n: u8, x: Id) -> Id {
        if let Some(v) = self.as_num(x) {
            return self.float(super::special::sphj(n, v.to_f64()));
        }
        if let Some(nx) = self.sign_flipped(x) {
            return self.sphj(n, nx);
        }
        self.intern(Node::Fn(Special::SphJ(n), x))
    }

    /// `sign(x)` (-1, 0, 1); odd: `sign(-x) = -sign(x)`.
    pub fn sign(&mut self, x: Id) -> Id {
        if let Some(v) = self.as_num(x) {
            let v = v.to_f64();
            return self.int(if v > 0.0 {
                1
            } else if v < 0.0 {
                -1
            } else {
                0
            });
        }
        if let Some(nx) = self.sign_flipped(x) {
            let s = self.sign(nx);
            return self.neg(s);
        }
        self.intern(Node::Fn(Special::Sign, x))
    }

    /// `sin(x)/x`, finite at 0.
    pub fn sinc(&mut self, x: Id) -> Id {
        self.sphj(0, x)
    }

    /// `(1 - cos x)/x^2 = S_0(x/2)^2 / 2`, finite at 0.
    pub fn cosc(&mut self, x: Id) -> Id {
        let h = self.rat(1, 2);
        let hx = self.mul(h, x);
        let s = self.sphj(0, hx);
        let s2 = self.powi(s, 2);
        self.mul(h, s2)
    }
}
