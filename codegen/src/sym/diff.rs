//! Symbolic differentiation, memoised per (node, variable): differentiating
//! a shared DAG costs time linear in its number of distinct nodes.

use super::arena::{Ctx, Id, Node, Special, SymId};
use super::num::Num;

impl Ctx {
    /// d e / d s, simplified.
    pub fn diff(&mut self, e: Id, s: SymId) -> Id {
        if let Some(&d) = self.diff_memo.get(&(e, s)) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Num(_) | Node::Pi => self.zero(),
            Node::Sym(t) => {
                if t == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(ch) => {
                let ds: Vec<Id> = ch.iter().map(|&c| self.diff(c, s)).collect();
                self.sum(&ds)
            }
            Node::Mul(ch) => {
                let ds: Vec<Id> = ch.iter().map(|&c| self.diff(c, s)).collect();
                let mut terms = Vec::new();
                for (i, &di) in ds.iter().enumerate() {
                    if self.is_zero(di) {
                        continue;
                    }
                    let mut fs: Vec<Id> = Vec::with_capacity(ch.len());
                    fs.extend(ch.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &c)| c));
                    fs.push(di);
                    terms.push(self.product(&fs));
                }
                self.sum(&terms)
            }
            Node::Pow(b, n) => {
                let db = self.diff(b, s);
                if self.is_zero(db) {
                    self.zero()
                } else {
                    let p = self.powi(b, n - 1);
                    let k = self.int(n as i64);
                    self.product(&[k, p, db])
                }
            }
            Node::Sin(x) => {
                let dx = self.diff(x, s);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    let c = self.cos(x);
                    self.mul(c, dx)
                }
            }
            Node::Cos(x) => {
                let dx = self.diff(x, s);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    let sn = self.sin(x);
                    let m = self.num(Num::MINUS_ONE);
                    self.product(&[m, sn, dx])
                }
            }
            Node::Sqrt(x) => {
                let dx = self.diff(x, s);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    let h = self.rat(1, 2);
                    let r = self.powi(e, -1);
                    self.product(&[h, r, dx])
                }
            }
            Node::Atan2([y, x]) => {
                let dy = self.diff(y, s);
                let dx = self.diff(x, s);
                if self.is_zero(dy) && self.is_zero(dx) {
                    self.zero()
                } else {
                    // (x dy - y dx) / (x^2 + y^2)
                    let a = self.mul(x, dy);
                    let b = self.mul(y, dx);
                    let num = self.sub(a, b);
                    let x2 = self.powi(x, 2);
                    let y2 = self.powi(y, 2);
                    let den = self.add(x2, y2);
                    self.div(num, den)
                }
            }
            Node::Fn(Special::Sign, _) => self.zero(),
            Node::Fn(f @ (Special::Exp | Special::Ln | Special::Abs), x) => {
                let dx = self.diff(x, s);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    // exp' = exp, ln' = 1/x, |x|' = sign(x)
                    let outer = match f {
                        Special::Exp => e,
                        Special::Ln => self.powi(x, -1),
                        _ => self.sign(x),
                    };
                    self.mul(outer, dx)
                }
            }
            Node::Fn(Special::SphJ(n), x) => {
                let dx = self.diff(x, s);
                if self.is_zero(dx) {
                    self.zero()
                } else {
                    // S_n'(x) = -x S_{n+1}(x)
                    let next = self.sphj(n + 1, x);
                    let m = self.num(Num::MINUS_ONE);
                    self.product(&[m, x, next, dx])
                }
            }
        };
        self.diff_memo.insert((e, s), d);
        d
    }

    /// Gradient of `e` with respect to each symbol in `vars`.
    pub fn grad(&mut self, e: Id, vars: &[SymId]) -> Vec<Id> {
        vars.iter().map(|&v| self.diff(e, v)).collect()
    }
}
