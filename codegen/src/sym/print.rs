//! Printing: a stable s-expression form for tests and a readable infix
//! form with minimal parentheses for equation listings. The infix form
//! prints constants as the generated code writes them (see
//! [`is_plain_fraction`]).

use super::arena::{Ctx, Id, Node, Special};
use super::num::{decimal, Num};

/// Binding strength used to decide parentheses in infix output.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum = 1,
    Prod = 2,
    Neg = 3,
    Pow = 4,
    Atom = 5,
}

/// Whether the rational `a/b` is printed as a fraction (`x/2`, `2*x/3`,
/// `5*x/12`) rather than as a decimal: `b <= 12`, `b` not a multiple of 5
/// (tenths and fifths read better as the decimals the model file wrote:
/// `0.9`, `0.2`) and `|a| < 1000`. Every other constant prints as the
/// shortest decimal that reads back as its f64 value ([`decimal`]:
/// `0.4318`, not `2159/5000`; `1.024e-5`), the value the generated code
/// uses.
pub fn is_plain_fraction(a: i64, b: i64) -> bool {
    b <= 12 && b % 5 != 0 && a.unsigned_abs() < 1000
}

fn special_name(s: Special) -> String {
    match s {
        Special::SphJ(n) => format!("S{n}"),
        Special::Sign => "sign".into(),
        Special::Exp => "exp".into(),
        Special::Ln => "ln".into(),
        Special::Abs => "abs".into(),
    }
}

impl Ctx {
    /// S-expression form, e.g. `(+ x (* 2 y))`.
    pub fn sexpr(&self, id: Id) -> String {
        match self.node(id) {
            Node::Num(n) => n.to_string(),
            Node::Pi => "pi".into(),
            Node::Sym(s) => self.sym_name(*s).into(),
            Node::Add(ch) => self.sexpr_list("+", ch),
            Node::Mul(ch) => self.sexpr_list("*", ch),
            Node::Pow(b, e) => format!("(^ {} {e})", self.sexpr(*b)),
            Node::Sin(a) => format!("(sin {})", self.sexpr(*a)),
            Node::Cos(a) => format!("(cos {})", self.sexpr(*a)),
            Node::Sqrt(a) => format!("(sqrt {})", self.sexpr(*a)),
            Node::Atan2([y, x]) => format!("(atan2 {} {})", self.sexpr(*y), self.sexpr(*x)),
            Node::Fn(s, a) => format!("({} {})", special_name(*s), self.sexpr(*a)),
        }
    }

    fn sexpr_list(&self, op: &str, ch: &[Id]) -> String {
        let parts: Vec<String> = ch.iter().map(|&c| self.sexpr(c)).collect();
        format!("({op} {})", parts.join(" "))
    }

    /// Readable infix form, e.g. `m2*l1*l2*cos(q2)`.
    pub fn infix(&self, id: Id) -> String {
        self.infix_with(id, &|_| None)
    }

    /// Infix form where `name(id)` may replace a subexpression by a name
    /// (used for CSE temporaries).
    pub fn infix_with(&self, id: Id, name: &dyn Fn(Id) -> Option<String>) -> String {
        self.infix_prec(id, name).0
    }

    fn wrap(&self, id: Id, min: Prec, name: &dyn Fn(Id) -> Option<String>) -> String {
        let (s, p) = self.infix_prec(id, name);
        if p < min {
            format!("({s})")
        } else {
            s
        }
    }

    fn num_str(n: Num) -> (String, Prec) {
        let neg = n.is_negative();
        let atom = if neg { Prec::Neg } else { Prec::Atom };
        match n {
            Num::Rat(a, 1) => (a.to_string(), atom),
            Num::Rat(a, b) if is_plain_fraction(a, b) => (format!("{a}/{b}"), Prec::Prod),
            _ => (decimal(n.to_f64()), atom),
        }
    }

    fn infix_prec(&self, id: Id, name: &dyn Fn(Id) -> Option<String>) -> (String, Prec) {
        if let Some(n) = name(id) {
            return (n, Prec::Atom);
        }
        match self.node(id) {
            Node::Num(n) => Self::num_str(*n),
            Node::Pi => ("pi".into(), Prec::Atom),
            Node::Sym(s) => (self.sym_name(*s).into(), Prec::Atom),
            Node::Add(ch) => {
                let mut out = String::new();
                // constant last reads better: `a*x + b*y + 3`
                let mut order: Vec<Id> = ch.iter().copied().filter(|&c| self.as_num(c).is_none()).collect();
                order.extend(ch.iter().copied().filter(|&c| self.as_num(c).is_some()));
                for (i, &t) in order.iter().enumerate() {
                    let (neg, body) = self.signed_term(t, name);
                    if i == 0 {
                        if neg {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if neg { " - " } else { " + " });
                    }
                    out.push_str(&body);
                }
                (out, Prec::Sum)
            }
            Node::Mul(_) => {
                let (neg, body) = self.signed_term(id, name);
                if neg {
                    (format!("-{body}"), Prec::Neg)
                } else {
                    (body, Prec::Prod)
                }
            }
            Node::Pow(b, e) if *e < 0 => {
                let den = self.pow_str(*b, -e, name);
                (format!("1/{den}"), Prec::Prod)
            }
            Node::Pow(b, e) => (self.pow_str(*b, *e, name), Prec::Pow),
            Node::Sin(a) => (format!("sin({})", self.infix_with(*a, name)), Prec::Atom),
            Node::Cos(a) => (format!("cos({})", self.infix_with(*a, name)), Prec::Atom),
            Node::Sqrt(a) => (format!("sqrt({})", self.infix_with(*a, name)), Prec::Atom),
            Node::Atan2([y, x]) => (
                format!("atan2({}, {})", self.infix_with(*y, name), self.infix_with(*x, name)),
                Prec::Atom,
            ),
            Node::Fn(s, a) => (
                format!("{}({})", special_name(*s), self.infix_with(*a, name)),
                Prec::Atom,
            ),
        }
    }

    fn pow_str(&self, b: Id, e: i32, name: &dyn Fn(Id) -> Option<String>) -> String {
        let base = self.wrap(b, Prec::Atom, name);
        if e == 1 {
            base
        } else {
            format!("{base}^{e}")
        }
    }

    /// A term of a sum as (is negative, text of its magnitude).
    fn signed_term(&self, t: Id, name: &dyn Fn(Id) -> Option<String>) -> (bool, String) {
        if name(t).is_some() {
            return (false, self.infix_with(t, name));
        }
        match self.node(t) {
            Node::Num(n) => {
                let neg = n.is_negative();
                let m = if neg { n.neg() } else { *n };
                (neg, Self::num_str(m).0)
            }
            Node::Mul(ch) => {
                let (coef, rest) = match self.node(ch[0]) {
                    Node::Num(c) => (*c, &ch[1..]),
                    _ => (Num::ONE, &ch[..]),
                };
                let neg = coef.is_negative();
                let mag = if neg { coef.neg() } else { coef };
                let mut numer: Vec<String> = Vec::new();
                let mut denom: Vec<String> = Vec::new();
                match mag {
                    Num::Rat(1, 1) => {}
                    Num::Rat(a, 1) => numer.push(a.to_string()),
                    Num::Rat(a, b) if is_plain_fraction(a, b) => {
                        if a != 1 {
                            numer.push(a.to_string());
                        }
                        denom.push(b.to_string());
                    }
                    _ => numer.push(decimal(mag.to_f64())),
                }
                for &f in rest {
                    match self.node(f) {
                        Node::Pow(b, e) if *e < 0 && name(f).is_none() => {
                            denom.push(self.pow_str(*b, -e, name));
                        }
                        _ => numer.push(self.wrap(f, Prec::Prod, name)),
                    }
                }
                let n = if numer.is_empty() {
                    "1".to_string()
                } else {
                    numer.join("*")
                };
                let s = match denom.len() {
                    0 => n,
                    1 => format!("{n}/{}", denom[0]),
                    _ => format!("{n}/({})", denom.join("*")),
                };
                (neg, s)
            }
            _ => (false, self.wrap(t, Prec::Prod, name)),
        }
    }
}
