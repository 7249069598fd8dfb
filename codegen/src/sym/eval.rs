//! Numeric evaluation (f64, for tests and `modelc eval`) and substitution.

use super::arena::{Ctx, Id, Node, Special, SymId};
use super::special::sphj;
use std::collections::HashMap;

impl Ctx {
    /// Evaluate several expressions at once; `env` gives each symbol's value.
    pub fn eval_many(&self, roots: &[Id], env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
        let order = self.reachable(roots);
        let mut val: HashMap<Id, f64> = HashMap::with_capacity(order.len());
        for &id in &order {
            let v = |c: &Id| val[c];
            let x = match self.node(id) {
                Node::Num(n) => n.to_f64(),
                Node::Pi => std::f64::consts::PI,
                Node::Sym(s) => env(*s),
                Node::Add(ch) => ch.iter().map(v).sum(),
                Node::Mul(ch) => ch.iter().map(v).product(),
                Node::Pow(b, e) => val[b].powi(*e),
                Node::Sin(a) => val[a].sin(),
                Node::Cos(a) => val[a].cos(),
                Node::Sqrt(a) => val[a].sqrt(),
                Node::Atan2([y, x]) => val[y].atan2(val[x]),
                Node::Fn(Special::SphJ(n), a) => sphj(*n, val[a]),
                Node::Fn(Special::Sign, a) => super::special::sign(val[a]),
                Node::Fn(Special::Exp, a) => val[a].exp(),
                Node::Fn(Special::Ln, a) => val[a].ln(),
                Node::Fn(Special::Abs, a) => val[a].abs(),
            };
            val.insert(id, x);
        }
        roots.iter().map(|r| val[r]).collect()
    }

    /// Evaluate one expression with symbols looked up by name.
    pub fn eval_named(&self, e: Id, env: &[(&str, f64)]) -> f64 {
        let lookup = |s: SymId| {
            let name = self.sym_name(s);
            env.iter()
                .find(|(n, _)| *n == name)
                .map(|&(_, v)| v)
                .unwrap_or(f64::NAN)
        };
        self.eval_many(&[e], &lookup)[0]
    }

    /// Replace symbols by expressions (rebuilding through the simplifying
    /// constructors, so the result is simplified again).
    pub fn subst(&mut self, e: Id, map: &HashMap<SymId, Id>) -> Id {
        let mut memo: HashMap<Id, Id> = HashMap::new();
        self.subst_many(&[e], map, &mut memo)[0]
    }

    /// [`Ctx::subst`] over several roots sharing one memo table.
    pub fn subst_many(&mut self, roots: &[Id], map: &HashMap<SymId, Id>, memo: &mut HashMap<Id, Id>) -> Vec<Id> {
        let order = self.reachable(roots);
        for id in order {
            if memo.contains_key(&id) {
                continue;
            }
            let node = self.node(id).clone();
            let m = |c: &Id| memo[c];
            let r = match &node {
                Node::Num(_) | Node::Pi => id,
                Node::Sym(s) => map.get(s).copied().unwrap_or(id),
                Node::Add(ch) => {
                    let v: Vec<Id> = ch.iter().map(m).collect();
                    self.sum(&v)
                }
                Node::Mul(ch) => {
                    let v: Vec<Id> = ch.iter().map(m).collect();
                    self.product(&v)
                }
                Node::Pow(b, e) => {
                    let b = memo[b];
                    self.powi(b, *e)
                }
                Node::Sin(a) => {
                    let a = memo[a];
                    self.sin(a)
                }
                Node::Cos(a) => {
                    let a = memo[a];
                    self.cos(a)
                }
                Node::Sqrt(a) => {
                    let a = memo[a];
                    self.sqrt(a)
                }
                Node::Atan2([y, x]) => {
                    let (y, x) = (memo[y], memo[x]);
                    self.atan2(y, x)
                }
                Node::Fn(Special::SphJ(n), a) => {
                    let a = memo[a];
                    self.sphj(*n, a)
                }
                Node::Fn(Special::Sign, a) => {
                    let a = memo[a];
                    self.sign(a)
                }
                Node::Fn(Special::Exp, a) => {
                    let a = memo[a];
                    self.exp(a)
                }
                Node::Fn(Special::Ln, a) => {
                    let a = memo[a];
                    self.ln(a)
                }
                Node::Fn(Special::Abs, a) => {
                    let a = memo[a];
                    self.abs(a)
                }
            };
            memo.insert(id, r);
        }
        roots.iter().map(|r| memo[r]).collect()
    }
}
