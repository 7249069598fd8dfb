//! Expressions: one node of a lowered program to Rust tokens, with the
//! names of the temporaries already bound in scope.
//!
//! Sums start with a positive term (`b - a`, not `-a + b`), numeric
//! coefficients come first in a product and negative powers become
//! divisions; parentheses only where precedence needs them. Maths goes
//! through `libm`.

use super::literal::{float_literal, float_type, libm_fn};
use crate::sym::{Ctx, Id, Node, Num, Special, SymId};
use model_dsl::Precision;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use std::cell::Cell;
use std::collections::HashMap;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Prec {
    Sum = 1,
    Prod = 2,
    Unary = 3,
    Atom = 4,
}

/// Emits expressions of one program with its names in scope.
pub(super) struct ExprEmitter<'a> {
    pub(super) cx: &'a Ctx,
    pub(super) float: Precision,
    /// node -> local name (temporaries of this and earlier stages)
    pub(super) names: &'a HashMap<Id, Ident>,
    /// symbol -> local name
    pub(super) syms: &'a HashMap<SymId, Ident>,
    /// the first constant that is not finite in `float`
    pub(super) bad: &'a Cell<Option<f64>>,
}

impl ExprEmitter<'_> {
    /// A literal; a non-finite one is recorded in `bad` (and a placeholder
    /// returned: the caller reports the error instead of using the code).
    fn lit(&self, v: f64) -> TokenStream {
        float_literal(self.float, v).unwrap_or_else(|x| {
            if self.bad.get().is_none() {
                self.bad.set(Some(x));
            }
            quote!(0.0)
        })
    }

    pub(super) fn emit(&self, id: Id, top: bool) -> (TokenStream, Prec) {
        if !top {
            if let Some(n) = self.names.get(&id) {
                return (quote!(#n), Prec::Atom);
            }
        }
        let cx = self.cx;
        match cx.node(id) {
            Node::Num(n) => {
                let v = n.to_f64();
                (self.lit(v), if v < 0.0 { Prec::Unary } else { Prec::Atom })
            }
            Node::Pi => {
                let ty = float_type(self.float);
                (quote!(core::#ty::consts::PI), Prec::Atom)
            }
            Node::Sym(s) => {
                let n = &self.syms[s];
                (quote!(#n), Prec::Atom)
            }
            Node::Add(ch) => {
                let mut order: Vec<Id> = ch.iter().copied().filter(|&c| cx.as_num(c).is_none()).collect();
                order.extend(ch.iter().copied().filter(|&c| cx.as_num(c).is_some()));
                // start with a positive term where there is one: `b - a`, not `-a + b`
                if let Some(pos) = order.iter().position(|&t| !self.term_negative(t)) {
                    let t = order.remove(pos);
                    order.insert(0, t);
                }
                let mut out = TokenStream::new();
                for (i, &t) in order.iter().enumerate() {
                    let neg = self.term_negative(t);
                    let body = self.term_magnitude(t);
                    if i == 0 {
                        if neg {
                            out = quote!(-#body);
                        } else {
                            out = body;
                        }
                    } else if neg {
                        // extended in place: rebuilding `#out + ...` would copy
                        // the whole sum per term (quadratic in its length)
                        out.extend(quote!(- #body));
                    } else {
                        out.extend(quote!(+ #body));
                    }
                }
                (out, Prec::Sum)
            }
            Node::Mul(_) => {
                let body = self.term_magnitude(id);
                if self.term_negative(id) {
                    (quote!(-#body), Prec::Unary)
                } else {
                    (body, Prec::Prod)
                }
            }
            Node::Pow(b, e) => {
                let p = self.power(*b, e.unsigned_abs());
                if *e < 0 {
                    let one = self.lit(1.0);
                    let p = if e.unsigned_abs() > 1 { quote!((#p)) } else { p };
                    (quote!(#one / #p), Prec::Prod)
                } else {
                    (p, if *e == 1 { Prec::Atom } else { Prec::Prod })
                }
            }
            Node::Sin(a) => self.call("sin", &[*a]),
            Node::Cos(a) => self.call("cos", &[*a]),
            Node::Sqrt(a) => self.call("sqrt", &[*a]),
            Node::Atan2([y, x]) => self.call("atan2", &[*y, *x]),
            Node::Fn(Special::Sign, a) => {
                // sign(x) in {-1, 0, 1}, branch-free of panics
                let x = self.emit(*a, false).0;
                let (one, zero) = (self.lit(1.0), self.lit(0.0));
                (
                    quote!((if #x > #zero { #one } else if #x < #zero { -#one } else { #zero })),
                    Prec::Atom,
                )
            }
            Node::Fn(Special::Exp, a) => self.call("exp", &[*a]),
            Node::Fn(Special::Ln, a) => self.call("log", &[*a]),
            Node::Fn(Special::Abs, a) => self.call("fabs", &[*a]),
            Node::Fn(Special::SphJ(n), a) => {
                // a helper of the model module's private `special` module (see `special_use`)
                let f = format_ident!("sphj{}", n);
                let x = self.emit(*a, false).0;
                (quote!(#f(#x)), Prec::Atom)
            }
        }
    }

    fn call(&self, f: &str, args: &[Id]) -> (TokenStream, Prec) {
        let f = libm_fn(self.float, f);
        let a: Vec<TokenStream> = args.iter().map(|&x| self.emit(x, false).0).collect();
        (quote!(#f(#(#a),*)), Prec::Atom)
    }

    fn wrapped(&self, id: Id, min: Prec) -> TokenStream {
        let (t, p) = self.emit(id, false);
        if p < min {
            quote!((#t))
        } else {
            t
        }
    }

    fn power(&self, b: Id, e: u32) -> TokenStream {
        let base = self.wrapped(b, Prec::Atom);
        let mut out = base.clone();
        for _ in 1..e {
            out.extend(quote!(* #base));
        }
        out
    }

    fn term_negative(&self, t: Id) -> bool {
        if self.names.contains_key(&t) {
            return false;
        }
        self.cx.coefficient(t).is_negative()
    }

    /// A term of a sum without its sign.
    fn term_magnitude(&self, t: Id) -> TokenStream {
        if let Some(n) = self.names.get(&t) {
            return quote!(#n);
        }
        let cx = self.cx;
        match cx.node(t) {
            Node::Num(n) => self.lit(n.to_f64().abs()),
            Node::Mul(ch) => {
                let (coef, rest) = match cx.as_num(ch[0]) {
                    Some(c) => (c, &ch[1..]),
                    None => (Num::ONE, &ch[..]),
                };
                let mag = coef.to_f64().abs();
                let mut numer: Vec<TokenStream> = Vec::new();
                let mut denom: Vec<TokenStream> = Vec::new();
                if mag != 1.0 {
                    numer.push(self.lit(mag));
                }
                for &f in rest {
                    match cx.node(f) {
                        Node::Pow(b, e) if *e < 0 && !self.names.contains_key(&f) => {
                            denom.push(self.power(*b, e.unsigned_abs()));
                        }
                        _ => numer.push(self.wrapped(f, Prec::Prod)),
                    }
                }
                let n = if numer.is_empty() { self.lit(1.0) } else { join(&numer) };
                match denom.len() {
                    0 => n,
                    1 if !is_product(&denom[0]) => {
                        let d = &denom[0];
                        quote!(#n / #d)
                    }
                    _ => {
                        let d = join(&denom);
                        quote!(#n / (#d))
                    }
                }
            }
            _ => self.wrapped(t, Prec::Prod),
        }
    }
}

fn join(parts: &[TokenStream]) -> TokenStream {
    let mut it = parts.iter();
    let mut out = it.next().cloned().unwrap_or_default();
    for p in it {
        out.extend(quote!(* #p));
    }
    out
}

fn is_product(t: &TokenStream) -> bool {
    t.clone()
        .into_iter()
        .any(|tt| matches!(tt, proc_macro2::TokenTree::Punct(ref p) if p.as_char() == '*'))
}
