//! One kernel program (`kernel::program`) printed as one function for one
//! float type: the inputs destructured from fixed-size arrays (no
//! indexing), one `let` per statement (a `sin`/`cos` pair from one
//! `libm::sincos`), the outputs returned as an array literal (a tuple of
//! them for a kernel of several parts); section comments in long bodies,
//! and docs with an `# Arguments` list. The struct and functions of the
//! tangent sections the program outlined (`kernel::outline`) come before
//! the kernel. Everything here is printing: the statements, their names,
//! sections and layout are the program's.

use super::expr::ExprEmitter;
use super::format::{Comments, SECTION_MIN_STATEMENTS};
use super::literal::{float_name, float_type, libm_fn, EmitError};
use super::text::doc_attrs;
use crate::kernel::program::{Item, KernelProgram, StmtKind, Var};
use crate::kernel::{Arg, Kernel, Shape};
use crate::sym::{Ctx, Id, SymId};
use model_dsl::Precision;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::cell::Cell;
use std::collections::HashMap;

/// What a function's documentation adds to its kernel's own docs.
#[derive(Clone, Debug, Default)]
pub struct Docs {
    /// Paragraphs after the kernel's docs (e.g. the operation count).
    pub extra: Vec<String>,
    /// Units of an array argument's entries, by argument name
    /// (`("q", "rad")`), for the `# Arguments` list.
    pub units: Vec<(String, String)>,
}

/// One kernel as a function for one float type (lowered to its program
/// here: the code generator lowers each kernel once and prints it with
/// `program_function`).
pub fn function(
    cx: &Ctx,
    k: &Kernel,
    float: Precision,
    docs: &Docs,
    comments: &mut Comments,
) -> Result<TokenStream, EmitError> {
    program_function(cx, &KernelProgram::new(cx, k), float, docs, comments)
}

/// Print one kernel program as a function for one float type (after the
/// struct and functions of its outlined tangent sections, if any).
pub(crate) fn program_function(
    cx: &Ctx,
    prog: &KernelProgram,
    float: Precision,
    docs: &Docs,
    comments: &mut Comments,
) -> Result<TokenStream, EmitError> {
    let k = prog.kernel;
    let ty = float_type(float);
    let ty_name = float_name(float);
    let bad: Cell<Option<f64>> = Cell::new(None);
    let ident = |v: Var| Ident::new(&prog.vars[v], Span::call_site());
    // the signature and its docs
    let mut params = Vec::new();
    let mut arg_docs = Vec::new();
    for (a, input) in k.args.iter().zip(&prog.inputs) {
        match a {
            Arg::Array { name, doc, syms } => {
                let len = Literal::usize_unsuffixed(syms.len());
                let unit = docs.units.iter().find(|u| &u.0 == name).map(|u| format!(" ({})", u.1));
                let unit = unit.unwrap_or_default();
                // an argument none of whose entries is used (e.g. a constant
                // Jacobian) is named `_q` so the function stays warning-free
                if input.used {
                    let n = format_ident!("{}", name);
                    params.push(quote!(#n: &[#ty; #len]));
                    arg_docs.push(format!("* `{name}: &[{ty_name}; {}]`: {doc}{unit}", syms.len()));
                } else {
                    let un = format_ident!("_{}", name);
                    params.push(quote!(#un: &[#ty; #len]));
                    arg_docs.push(format!(
                        "* `_{name}: &[{ty_name}; {}]`: {doc}{unit}; unused (the result does not depend on it)",
                        syms.len()
                    ));
                }
            }
            Arg::Params { .. } => {
                let doc = "runtime parameters (SI units; `Params::default()` holds the model file's values)";
                // unused like an array argument: `_p`
                if input.used {
                    params.push(quote!(p: &Params));
                    arg_docs.push(format!("* `p: &Params`: {doc}"));
                } else {
                    params.push(quote!(_p: &Params));
                    arg_docs.push(format!(
                        "* `_p: &Params`: {doc}; unused (the result does not depend on it)"
                    ));
                }
            }
        }
    }
    // every statement, in evaluation order, with the names bound before it
    let syms: HashMap<SymId, Ident> = prog.sym_vars.iter().map(|(&s, &v)| (s, ident(v))).collect();
    let mut names: HashMap<Id, Ident> = HashMap::new();
    let mut stmts: Vec<TokenStream> = Vec::with_capacity(prog.stmts.len());
    for st in &prog.stmts {
        let em = ExprEmitter {
            cx,
            float,
            names: &names,
            syms: &syms,
            bad: &bad,
        };
        let line = match &st.kind {
            StmtKind::Unpack { arg } => {
                let Arg::Array { name, .. } = &k.args[*arg] else {
                    unreachable!("only array arguments are unpacked")
                };
                let n = format_ident!("{}", name);
                let pats = prog.inputs[*arg].entries.iter().map(|e| match e {
                    Some(v) => {
                        let id = ident(*v);
                        quote!(#id)
                    }
                    None => quote!(_),
                });
                quote!(let [#(#pats),*] = *#n;)
            }
            StmtKind::Field { field } => {
                let (id, fi) = (ident(st.defs[0]), format_ident!("{}", field));
                quote!(let #id = p.#fi;)
            }
            StmtKind::Temp { id } => {
                let e = unparen(em.emit(*id, true).0);
                let n = ident(st.defs[0]);
                names.insert(*id, n.clone());
                quote!(let #n = #e;)
            }
            StmtKind::SinCos { sin, cos, arg } => {
                let x = em.emit(*arg, false).0;
                let f = libm_fn(float, "sincos");
                let (s, c) = (ident(st.defs[0]), ident(st.defs[1]));
                names.insert(*sin, s.clone());
                names.insert(*cos, c.clone());
                quote!(let (#s, #c) = #f(#x);)
            }
            StmtKind::Bind { value, .. } => {
                let id = ident(st.defs[0]);
                let e = unparen(em.emit(*value, false).0);
                quote!(let #id = #e;)
            }
        };
        stmts.push(line);
    }
    let em = ExprEmitter {
        cx,
        float,
        names: &names,
        syms: &syms,
        bad: &bad,
    };
    // the result: one value, array or matrix, or a tuple of the named parts
    let (tys, vals): (Vec<TokenStream>, Vec<TokenStream>) = prog
        .parts
        .iter()
        .map(|part| {
            let outs: Vec<TokenStream> = part.values.iter().map(|&o| unparen(em.emit(o, false).0)).collect();
            returned(&ty, &part.shape, &outs)
        })
        .unzip();
    let (ret_ty, ret) = match k.shape {
        Shape::Tuple(_) => (quote!((#(#tys),*)), quote!((#(#vals),*))),
        _ => (tys[0].clone(), vals[0].clone()),
    };
    if let Some(value) = bad.get() {
        return Err(EmitError {
            what: format!("kernel `{}`", k.name),
            float,
            value,
        });
    }
    let helpers = outlined(prog, &ty, &stmts, comments);
    // section comments only where a body is long enough to need them
    let sections = prog.statements() > SECTION_MIN_STATEMENTS;
    let body: Vec<TokenStream> = prog
        .body
        .iter()
        .filter_map(|item| match item {
            Item::Section(s) => sections.then(|| comments.mark(&s.title)),
            Item::Stmt(i) => Some(stmts[*i].clone()),
            Item::Pack(r) => {
                let run = &prog.outlined[*r];
                let (s, pass) = (format_ident!("{}", run.struct_name), format_ident!("{}", run.pass));
                let fields = run.fields.iter().map(|&v| ident(v));
                Some(quote!(let #pass = #s { #(#fields),* };))
            }
            Item::Call { run, f } => {
                let run = &prog.outlined[*run];
                let (f, pass) = (&run.fns[*f], format_ident!("{}", run.pass));
                let (name, returns) = (format_ident!("{}", f.name), f.returns.iter().map(|&v| ident(v)));
                Some(quote!(let [#(#returns),*] = #name(&#pass);))
            }
        })
        .collect();
    let name = format_ident!("{}", k.name);
    let mut paragraphs: Vec<String> = vec![k.summary.clone()];
    paragraphs.extend(k.doc.iter().chain(&docs.extra).cloned());
    if !arg_docs.is_empty() {
        paragraphs.push("# Arguments".into());
        paragraphs.push(arg_docs.join("\n"));
    }
    let doc_attrs = doc_attrs(&paragraphs);
    Ok(quote! {
        #helpers
        #doc_attrs
        #[inline]
        pub fn #name(#(#params),*) -> #ret_ty {
            #(#body)*
            #ret
        }
    })
}

/// The items of the outlined tangent sections of `prog` (whose statements
/// are printed as `stmts`): per run, the struct of what its functions read
/// and the functions.
fn outlined(prog: &KernelProgram, ty: &TokenStream, stmts: &[TokenStream], comments: &mut Comments) -> TokenStream {
    let ident = |v: Var| Ident::new(&prog.vars[v], Span::call_site());
    let name = &prog.kernel.name;
    let mut out = TokenStream::new();
    for run in &prog.outlined {
        let s = format_ident!("{}", run.struct_name);
        let pass = format_ident!("{}", run.pass);
        let fields = run.fields.iter().map(|&v| ident(v));
        let doc = format!(" The values of `{name}` that its tangent sections read.");
        out.extend(quote! {
            #[doc = #doc]
            #[derive(Clone, Copy)]
            struct #s { #(#fields: #ty,)* }
        });
        for f in &run.fns {
            let fname = format_ident!("{}", f.name);
            let reads: Vec<Ident> = f.reads.iter().map(|&v| ident(v)).collect();
            let returns = f.returns.iter().map(|&v| ident(v));
            let n = Literal::usize_unsuffixed(f.returns.len());
            let doc = format!(" Part of `{name}`: {}.", f.title);
            let (arg, unpack) = if reads.is_empty() {
                (quote!(_pass: &#s), quote!())
            } else {
                (quote!(#pass: &#s), quote!(let #s { #(#reads,)* .. } = *#pass;))
            };
            let marker = comments.mark(&f.title);
            let body = f.body.iter().map(|&i| &stmts[i]);
            out.extend(quote! {
                #[doc = #doc]
                #[inline(never)]
                fn #fname(#arg) -> [#ty; #n] {
                    #unpack
                    #marker
                    #(#body)*
                    [#(#returns),*]
                }
            });
        }
    }
    out
}

/// The type and value of a result part of shape `shape` whose values are
/// `outs` (row-major).
fn returned(ty: &TokenStream, shape: &Shape, outs: &[TokenStream]) -> (TokenStream, TokenStream) {
    match shape {
        Shape::Scalar => (quote!(#ty), outs[0].clone()),
        Shape::Flag => {
            let (v, half) = (&outs[0], Literal::f64_unsuffixed(0.5));
            let v = if v.clone().into_iter().count() == 1 {
                quote!(#v)
            } else {
                quote!((#v))
            };
            (quote!(bool), quote!(#v > #half))
        }
        Shape::Vector(n) => {
            let n = Literal::usize_unsuffixed(*n);
            (quote!([#ty; #n]), quote!([#(#outs),*]))
        }
        Shape::Matrix(r, c) => {
            let rows: Vec<TokenStream> = outs.chunks((*c).max(1)).map(|row| quote!([#(#row),*])).collect();
            let (r, c) = (Literal::usize_unsuffixed(*r), Literal::usize_unsuffixed(*c));
            (quote!([[#ty; #c]; #r]), quote!([#(#rows),*]))
        }
        Shape::Tuple(_) => unreachable!("the parts of a tuple are not tuples"),
    }
}

/// `e` without its outer parentheses when it is one parenthesised group
/// (the `if` of `sign(x)` is emitted as an atom, `(if ...)`): a `let`
/// initialiser or an array element needs none, and `rustc` warns about them.
fn unparen(e: TokenStream) -> TokenStream {
    let mut it = e.clone().into_iter();
    match (it.next(), it.next()) {
        (Some(proc_macro2::TokenTree::Group(g)), None) if g.delimiter() == proc_macro2::Delimiter::Parenthesis => {
            g.stream()
        }
        _ => e,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{format_file, Comments};
    use super::*;
    use crate::kernel::names::temp_names;

    /// A kernel of `q = [a, b, a_b, s_a]` computing `sin(a + b)`,
    /// `sin(a_b)`, `sin(a)`, `cos(s_a)` and `cos(b)`.
    fn trig_kernel(cx: &mut Ctx) -> Kernel {
        let syms: Vec<SymId> = ["a", "b", "a_b", "s_a"].iter().map(|n| cx.symbol(n)).collect();
        let v: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
        let ab = cx.add(v[0], v[1]);
        let exprs = vec![cx.sin(ab), cx.sin(v[2]), cx.sin(v[0]), cx.cos(v[3]), cx.cos(v[1])];
        Kernel::of_coordinates(syms, vec![], exprs)
    }

    #[test]
    fn trig_names_are_unambiguous_and_never_a_symbol() {
        let mut cx = Ctx::new();
        let k = trig_kernel(&mut cx);
        let l = k.lower(&cx);
        let names = temp_names(&cx, &k, &l);
        let by_node: HashMap<String, String> = l
            .outputs
            .temps
            .iter()
            .zip(&names[0])
            .map(|(&t, n)| (cx.infix(t), n.clone()))
            .collect();
        // the symbol `a_b` has its names; the sum `a + b`, whose stem they
        // would be too, is numbered
        assert_eq!(by_node["sin(a_b)"], "s_a_b", "{by_node:?}");
        assert!(!by_node["sin(a + b)"].starts_with("s_"), "{by_node:?}");
        // `s_a` is a coordinate: sin(a) takes the next free pair of names
        assert_eq!(by_node["sin(a)"], "s_a_", "{by_node:?}");
        assert_eq!(by_node["cos(s_a)"], "c_s_a");
        assert_eq!(by_node["cos(b)"], "c_b");
        let mut all: Vec<&String> = names[0].iter().collect();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), names[0].len(), "unique: {names:?}");
        // and the function is valid Rust in which `s_a` is only the coordinate
        let mut comments = Comments::default();
        let f = function(&cx, &k, Precision::F64, &Docs::default(), &mut comments).unwrap();
        let text = format_file(f, &comments).unwrap();
        assert!(text.contains("let [a, b, a_b, s_a] = *q;"), "{text}");
        assert_eq!(
            text.matches("let s_a ").count() + text.matches("(s_a,").count(),
            0,
            "{text}"
        );
    }

    /// A sin/cos pair is bound sine first: `(s_x, c_x)` for a symbol `x`
    /// (with `_` appended while a coordinate has either name), ascending
    /// numbers for any other argument.
    #[test]
    fn sincos_pairs_bind_the_sine_first() {
        let mut cx = Ctx::new();
        let syms: Vec<SymId> = ["q1", "s_q1", "q2"].iter().map(|n| cx.symbol(n)).collect();
        let v: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
        let two = cx.int(2);
        let x = cx.mul(two, v[2]);
        // each argument's cos is created before its sin
        let exprs = vec![
            cx.cos(v[0]),
            cx.sin(v[0]),
            cx.cos(x),
            cx.sin(x),
            cx.cos(v[1]),
            cx.sin(v[1]),
        ];
        let k = Kernel::of_coordinates(syms, vec![], exprs);
        let mut comments = Comments::default();
        let f = function(&cx, &k, Precision::F64, &Docs::default(), &mut comments).unwrap();
        let text = format_file(f, &comments).unwrap();
        let binds: Vec<&str> = text.lines().map(str::trim).filter(|l| l.contains("sincos(")).collect();
        assert_eq!(
            binds,
            [
                "let (s_q1_, c_q1_) = libm::sincos(q1);",
                "let (t1, t2) = libm::sincos(t0);",
                "let (s_s_q1, c_s_q1) = libm::sincos(s_q1);",
            ],
            "{text}"
        );
    }
}
