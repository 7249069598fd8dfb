//! The Rust emitter: kernels to `#![no_std]` functions built with `quote`,
//! checked by parsing with `syn` and formatted with `prettyplease`.
//!
//! Every function is straight-line code: inputs destructured from fixed-size
//! arrays (no indexing), one `let` per CSE temporary (`sin`/`cos` pairs from
//! one `libm::sincos`), outputs returned as array literals. Maths goes
//! through `libm` (`sin`/`sinf`, ...), so nothing needs `std`.

use super::kernel::{stage_prefix, Arg, Kernel, Shape};
use crate::sym::{Ctx, Id, Node, Num, Program, Special, SymId};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// Target float type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Float {
    F32,
    F64,
}

impl Float {
    pub fn ty(self) -> TokenStream {
        match self {
            Float::F32 => quote!(f32),
            Float::F64 => quote!(f64),
        }
    }

    fn lit(self, v: f64) -> TokenStream {
        let l = match self {
            Float::F32 => Literal::f32_unsuffixed(v.abs() as f32),
            Float::F64 => Literal::f64_unsuffixed(v.abs()),
        };
        if v < 0.0 {
            quote!(-#l)
        } else {
            quote!(#l)
        }
    }

    fn func(self, base: &str) -> TokenStream {
        let name = match self {
            Float::F32 => format_ident!("{}f", base),
            Float::F64 => format_ident!("{}", base),
        };
        quote!(libm::#name)
    }
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum = 1,
    Prod = 2,
    Unary = 3,
    Atom = 4,
}

/// Emits expressions of one program with its names in scope.
struct ExprEmitter<'a> {
    cx: &'a Ctx,
    float: Float,
    /// node -> local name (temporaries of this and earlier stages)
    names: &'a HashMap<Id, Ident>,
    /// symbol -> local name
    syms: &'a HashMap<SymId, Ident>,
}

impl ExprEmitter<'_> {
    fn emit(&self, id: Id, top: bool) -> (TokenStream, Prec) {
        if !top {
            if let Some(n) = self.names.get(&id) {
                return (quote!(#n), Prec::Atom);
            }
        }
        let cx = self.cx;
        match cx.node(id) {
            Node::Num(n) => {
                let v = n.to_f64();
                (self.float.lit(v), if v < 0.0 { Prec::Unary } else { Prec::Atom })
            }
            Node::Pi => {
                let ty = self.float.ty();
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
                        out = quote!(#out - #body);
                    } else {
                        out = quote!(#out + #body);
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
                    let one = self.float.lit(1.0);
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
            Node::Fn(Special::SphJ(n), a) => {
                let f = format_ident!("sphj{}", n);
                let ty = self.float.ty();
                let x = self.emit(*a, false).0;
                (quote!(crate::special::#ty::#f(#x)), Prec::Atom)
            }
        }
    }

    fn call(&self, f: &str, args: &[Id]) -> (TokenStream, Prec) {
        let f = self.float.func(f);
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
            out = quote!(#out * #base);
        }
        out
    }

    fn coef(&self, id: Id) -> Num {
        match self.cx.node(id) {
            Node::Mul(ch) => self.cx.as_num(ch[0]).unwrap_or(Num::ONE),
            Node::Num(n) => *n,
            _ => Num::ONE,
        }
    }

    fn term_negative(&self, t: Id) -> bool {
        if self.names.contains_key(&t) {
            return false;
        }
        self.coef(t).is_negative()
    }

    /// A term of a sum without its sign.
    fn term_magnitude(&self, t: Id) -> TokenStream {
        if let Some(n) = self.names.get(&t) {
            return quote!(#n);
        }
        let cx = self.cx;
        match cx.node(t) {
            Node::Num(n) => self.float.lit(n.to_f64().abs()),
            Node::Mul(ch) => {
                let (coef, rest) = match cx.as_num(ch[0]) {
                    Some(c) => (c, &ch[1..]),
                    None => (Num::ONE, &ch[..]),
                };
                let mag = coef.to_f64().abs();
                let mut numer: Vec<TokenStream> = Vec::new();
                let mut denom: Vec<TokenStream> = Vec::new();
                if mag != 1.0 {
                    numer.push(self.float.lit(mag));
                }
                for &f in rest {
                    match cx.node(f) {
                        Node::Pow(b, e) if *e < 0 && !self.names.contains_key(&f) => {
                            denom.push(self.power(*b, e.unsigned_abs()));
                        }
                        _ => numer.push(self.wrapped(f, Prec::Prod)),
                    }
                }
                let n = if numer.is_empty() {
                    self.float.lit(1.0)
                } else {
                    join(&numer)
                };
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
        out = quote!(#out * #p);
    }
    out
}

fn is_product(t: &TokenStream) -> bool {
    t.clone()
        .into_iter()
        .any(|tt| matches!(tt, proc_macro2::TokenTree::Punct(ref p) if p.as_char() == '*'))
}

/// Identifier for a symbol's local variable.
fn sym_ident(cx: &Ctx, s: SymId) -> Ident {
    Ident::new(cx.sym_name(s), Span::call_site())
}

/// Emit one kernel as a function for one float type.
pub fn function(cx: &Ctx, k: &Kernel, float: Float, extra_doc: &[String]) -> TokenStream {
    let ty = float.ty();
    let lowered = k.lower(cx);
    // which symbols are used at all
    let mut roots: Vec<Id> = k.exprs.clone();
    for s in &k.stages {
        roots.extend(s.bindings.iter().map(|b| b.1));
    }
    let used: Vec<SymId> = cx.free_symbols(&roots);
    let bound: Vec<SymId> = k.stages.iter().flat_map(|s| s.bindings.iter().map(|b| b.0)).collect();
    let mut syms: HashMap<SymId, Ident> = HashMap::new();
    let mut params = Vec::new();
    let mut prologue = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { name, syms: ss, .. } => {
                let n = format_ident!("{}", name);
                let len = ss.len();
                params.push(quote!(#n: &[#ty; #len]));
                let pats: Vec<TokenStream> = ss
                    .iter()
                    .map(|&s| {
                        if used.contains(&s) {
                            let id = sym_ident(cx, s);
                            syms.insert(s, id.clone());
                            quote!(#id)
                        } else {
                            quote!(_)
                        }
                    })
                    .collect();
                if pats.iter().any(|p| p.to_string() != "_") {
                    prologue.push(quote!(let [#(#pats),*] = *#n;));
                }
            }
            Arg::Params { fields } => {
                params.push(quote!(p: &Params));
                for (f, s) in fields {
                    if used.contains(s) {
                        let id = sym_ident(cx, *s);
                        let fi = format_ident!("{}", f);
                        syms.insert(*s, id.clone());
                        prologue.push(quote!(let #id = p.#fi;));
                    }
                }
            }
        }
    }
    for &b in &bound {
        syms.insert(b, sym_ident(cx, b));
    }
    // body
    let mut body = Vec::new();
    let mut names: HashMap<Id, Ident> = HashMap::new();
    let n_stages = lowered.stages.len();
    for (si, (bindings, prog)) in lowered.stages.iter().enumerate() {
        let prefix = stage_prefix(si, n_stages);
        emit_temps(cx, prog, float, &prefix, &mut names, &syms, &mut body);
        for (i, &b) in bindings.iter().enumerate() {
            let id = &syms[&b];
            let e = ExprEmitter {
                cx,
                float,
                names: &names,
                syms: &syms,
            }
            .emit(prog.outputs[i], false)
            .0;
            body.push(quote!(let #id = #e;));
        }
    }
    let prefix = stage_prefix(n_stages, n_stages);
    emit_temps(cx, &lowered.outputs, float, &prefix, &mut names, &syms, &mut body);
    let em = ExprEmitter {
        cx,
        float,
        names: &names,
        syms: &syms,
    };
    let outs: Vec<TokenStream> = lowered.outputs.outputs.iter().map(|&o| em.emit(o, false).0).collect();
    let (ret_ty, ret) = match k.shape {
        Shape::Scalar => (quote!(#ty), outs[0].clone()),
        Shape::Vector(n) => (quote!([#ty; #n]), quote!([#(#outs),*])),
        Shape::Matrix(r, c) => {
            let rows: Vec<TokenStream> = outs.chunks(c.max(1)).map(|row| quote!([#(#row),*])).collect();
            let _ = r;
            (quote!([[#ty; #c]; #r]), quote!([#(#rows),*]))
        }
    };
    let name = format_ident!("{}", k.name);
    let mut docs: Vec<String> = vec![k.summary.clone(), String::new()];
    for d in k.doc.iter().chain(extra_doc) {
        docs.push(d.clone());
    }
    let doc_attrs: Vec<TokenStream> = docs
        .iter()
        .flat_map(|d| d.split('\n').map(|l| format!(" {l}")).collect::<Vec<_>>())
        .map(|l| {
            let l = l.trim_end().to_string();
            quote!(#[doc = #l])
        })
        .collect();
    quote! {
        #(#doc_attrs)*
        #[inline]
        #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
        pub fn #name(#(#params),*) -> #ret_ty {
            #(#prologue)*
            #(#body)*
            #ret
        }
    }
}

fn emit_temps(
    cx: &Ctx,
    prog: &Program,
    float: Float,
    prefix: &str,
    names: &mut HashMap<Id, Ident>,
    syms: &HashMap<SymId, Ident>,
    body: &mut Vec<TokenStream>,
) {
    let width = prog.name_width();
    let tname = |i: usize| Ident::new(&format!("{prefix}{i:0width$}"), Span::call_site());
    // a sin/cos pair is computed by one sincos call at the first of the two
    let mut pair: HashMap<usize, (usize, usize)> = HashMap::new();
    for (&si, &ci) in &prog.sincos {
        pair.insert(si, (si, ci));
        pair.insert(ci, (si, ci));
    }
    for (i, &t) in prog.temps.iter().enumerate() {
        if names.contains_key(&t) {
            continue;
        }
        let em = ExprEmitter { cx, float, names, syms };
        let line = if let Some(&(si, ci)) = pair.get(&i) {
            let arg = match cx.node(prog.temps[si]) {
                Node::Sin(x) => *x,
                _ => unreachable!("sincos pairs start at a sin temporary"),
            };
            let x = em.emit(arg, false).0;
            let f = float.func("sincos");
            let (s, c) = (tname(si), tname(ci));
            names.insert(prog.temps[si], tname(si));
            names.insert(prog.temps[ci], tname(ci));
            quote!(let (#s, #c) = #f(#x);)
        } else {
            let e = em.emit(t, true).0;
            let n = tname(i);
            names.insert(t, n.clone());
            quote!(let #n = #e;)
        };
        body.push(line);
    }
}

/// Parse and pretty-print a whole file's tokens.
pub fn format_file(tokens: TokenStream) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(tokens)?;
    Ok(prettyplease::unparse(&file))
}
