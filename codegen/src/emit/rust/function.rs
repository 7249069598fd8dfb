//! One kernel to one function for one float type: the inputs destructured
//! from fixed-size arrays (no indexing), one `let` per CSE temporary
//! (`sin`/`cos` pairs from one `libm::sincos`), the stages' bindings in
//! order, the outputs returned as an array literal (a tuple of them for a
//! kernel of several parts); section comments in
//! long bodies, and docs with an `# Arguments` list. Large kernels of a
//! pass and its tangents get one function per tangent section
//! ([`super::split`]).

use super::expr::ExprEmitter;
use super::format::{Comments, SECTION_MIN_STATEMENTS};
use super::literal::{float_name, float_type, libm_fn, EmitError};
use super::names::temp_names;
use super::table::name_group;
use super::text::doc_attrs;
use crate::kernel::names::symbol_names;
use crate::kernel::{Arg, Kernel, Shape};
use crate::sym::{Ctx, Id, Node, Program, SymId};
use model_dsl::Precision;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::cell::Cell;
use std::collections::{HashMap, HashSet};

/// What a function's documentation adds to its kernel's own docs.
#[derive(Clone, Debug, Default)]
pub struct Docs {
    /// Paragraphs after the kernel's docs (e.g. the operation count).
    pub extra: Vec<String>,
    /// Units of an array argument's entries, by argument name
    /// (`("q", "rad")`), for the `# Arguments` list.
    pub units: Vec<(String, String)>,
}

use super::split::{self, Line};

/// Emit one kernel as a function for one float type.
pub fn function(
    cx: &Ctx,
    k: &Kernel,
    float: Precision,
    docs: &Docs,
    comments: &mut Comments,
) -> Result<TokenStream, EmitError> {
    let ty = float_type(float);
    let ty_name = float_name(float);
    let bad: Cell<Option<f64>> = Cell::new(None);
    let lowered = k.lower(cx);
    let temp_names = temp_names(cx, k, &lowered);
    // a model's joint `b0` and a derivation's `b0` are different symbols:
    // they get different identifiers
    let sym_names = symbol_names(cx, k);
    let sym_ident = |_: &Ctx, s: SymId| {
        Ident::new(
            sym_names.get(&s).map(String::as_str).unwrap_or_else(|| cx.sym_name(s)),
            Span::call_site(),
        )
    };
    // which symbols are used at all
    // (after pruning: bindings nothing uses are not emitted)
    let mut roots: Vec<Id> = k.exprs.clone();
    for (_, prog) in &lowered.stages {
        roots.extend(prog.outputs.iter().copied());
    }
    let used: HashSet<SymId> = cx.free_symbols(&roots).into_iter().collect();
    let bound: Vec<SymId> = lowered.stages.iter().flat_map(|s| s.0.iter().copied()).collect();
    let mut syms: HashMap<SymId, Ident> = HashMap::new();
    let mut params = Vec::new();
    let mut arg_docs = Vec::new();
    let mut prologue = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { name, doc, syms: ss } => {
                let n = format_ident!("{}", name);
                let len = Literal::usize_unsuffixed(ss.len());
                let unit = docs.units.iter().find(|u| &u.0 == name).map(|u| format!(" ({})", u.1));
                let unit = unit.unwrap_or_default();
                // an argument none of whose entries is used (e.g. a constant
                // Jacobian) is named `_q` so the function stays warning-free
                if ss.iter().any(|s| used.contains(s)) {
                    params.push(quote!(#n: &[#ty; #len]));
                    arg_docs.push(format!("* `{name}: &[{ty_name}; {}]`: {doc}{unit}", ss.len()));
                } else {
                    let un = format_ident!("_{}", name);
                    params.push(quote!(#un: &[#ty; #len]));
                    arg_docs.push(format!(
                        "* `_{name}: &[{ty_name}; {}]`: {doc}{unit}; unused (the result does not depend on it)",
                        ss.len()
                    ));
                }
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
                if ss.iter().any(|s| used.contains(s)) {
                    prologue.push(quote!(let [#(#pats),*] = *#n;));
                }
            }
            Arg::Params { fields } => {
                let doc = "runtime parameters (SI units; `Params::default()` holds the model file's values)";
                // unused like an array argument: `_p`
                if fields.iter().any(|f| used.contains(&f.1)) {
                    params.push(quote!(p: &Params));
                    arg_docs.push(format!("* `p: &Params`: {doc}"));
                } else {
                    params.push(quote!(_p: &Params));
                    arg_docs.push(format!(
                        "* `_p: &Params`: {doc}; unused (the result does not depend on it)"
                    ));
                }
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
    let mut lines: Vec<Line> = vec![Line::Section("inputs".into())];
    lines.extend(prologue.into_iter().map(Line::Code));
    let mut names: HashMap<Id, Ident> = HashMap::new();
    let n_stages = lowered.stages.len();
    let coords: Vec<&str> = match k.args.first() {
        Some(Arg::Array { name, syms, .. }) if name == "q" => syms.iter().map(|&s| cx.sym_name(s)).collect(),
        _ => Vec::new(),
    };
    let mut group: Option<String> = None;
    for (si, (bindings, prog)) in lowered.stages.iter().enumerate() {
        let label = bindings
            .first()
            .and_then(|&b| name_group(cx.sym_name(b), &coords))
            .map_or_else(|| "intermediates".to_string(), |g| g.1);
        if group.as_ref() != Some(&label) {
            lines.push(Line::Section(label.clone()));
            group = Some(label);
        }
        emit_temps(cx, prog, float, &temp_names[si], &mut names, &syms, &bad, &mut lines);
        for (i, &b) in bindings.iter().enumerate() {
            let id = &syms[&b];
            let e = ExprEmitter {
                cx,
                float,
                names: &names,
                syms: &syms,
                bad: &bad,
            }
            .emit(prog.outputs[i], false)
            .0;
            let e = unparen(e);
            lines.push(Line::Code(quote!(let #id = #e;)));
        }
    }
    if n_stages > 0 {
        lines.push(Line::Section("outputs".into()));
    } else if !lowered.outputs.temps.is_empty() {
        lines.push(Line::Section("intermediates".into()));
    }
    emit_temps(
        cx,
        &lowered.outputs,
        float,
        &temp_names[n_stages],
        &mut names,
        &syms,
        &bad,
        &mut lines,
    );
    if n_stages == 0 {
        lines.push(Line::Section("outputs".into()));
    }
    let em = ExprEmitter {
        cx,
        float,
        names: &names,
        syms: &syms,
        bad: &bad,
    };
    let outs: Vec<TokenStream> = lowered
        .outputs
        .outputs
        .iter()
        .map(|&o| unparen(em.emit(o, false).0))
        .collect();
    let (ret_ty, ret) = returned(&ty, &k.shape, &outs);
    // large pass-and-tangents kernels: one function per tangent section
    let (helpers, lines) = match split::split(&k.name, &ty, lowered.op_count(cx).total(), &lines, &ret, comments) {
        Some((items, lines)) => (items, lines),
        None => (TokenStream::new(), lines),
    };
    if let Some(value) = bad.get() {
        return Err(EmitError {
            what: format!("kernel `{}`", k.name),
            float,
            value,
        });
    }
    // section comments only where a body is long enough to need them
    let statements = lines.iter().filter(|l| matches!(l, Line::Code(_))).count();
    let sections = statements > SECTION_MIN_STATEMENTS;
    let body: Vec<TokenStream> = lines
        .into_iter()
        .filter_map(|l| match l {
            Line::Code(t) => Some(t),
            Line::Section(s) if sections => Some(comments.mark(&s)),
            Line::Section(_) => None,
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

/// The return type and value of a function of shape `shape` whose output
/// expressions are `outs` (row-major; a tuple's parts one after the other).
fn returned(ty: &TokenStream, shape: &Shape, outs: &[TokenStream]) -> (TokenStream, TokenStream) {
    match shape {
        Shape::Scalar => (quote!(#ty), outs[0].clone()),
        Shape::Vector(n) => {
            let n = Literal::usize_unsuffixed(*n);
            (quote!([#ty; #n]), quote!([#(#outs),*]))
        }
        Shape::Matrix(r, c) => {
            let rows: Vec<TokenStream> = outs.chunks((*c).max(1)).map(|row| quote!([#(#row),*])).collect();
            let (r, c) = (Literal::usize_unsuffixed(*r), Literal::usize_unsuffixed(*c));
            (quote!([[#ty; #c]; #r]), quote!([#(#rows),*]))
        }
        Shape::Tuple(_) => {
            let (tys, vals): (Vec<TokenStream>, Vec<TokenStream>) = shape
                .parts("")
                .into_iter()
                .map(|(_, s, r)| returned(ty, s, &outs[r]))
                .unzip();
            (quote!((#(#tys),*)), quote!((#(#vals),*)))
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn emit_temps(
    cx: &Ctx,
    prog: &Program,
    float: Precision,
    temp_names: &[String],
    names: &mut HashMap<Id, Ident>,
    syms: &HashMap<SymId, Ident>,
    bad: &Cell<Option<f64>>,
    lines: &mut Vec<Line>,
) {
    let tname = |i: usize| Ident::new(&temp_names[i], Span::call_site());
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
        let em = ExprEmitter {
            cx,
            float,
            names,
            syms,
            bad,
        };
        let line = if let Some(&(si, ci)) = pair.get(&i) {
            let arg = match cx.node(prog.temps[si]) {
                Node::Sin(x) => *x,
                _ => unreachable!("sincos pairs start at a sin temporary"),
            };
            let x = em.emit(arg, false).0;
            let f = libm_fn(float, "sincos");
            let (s, c) = (tname(si), tname(ci));
            names.insert(prog.temps[si], tname(si));
            names.insert(prog.temps[ci], tname(ci));
            quote!(let (#s, #c) = #f(#x);)
        } else {
            let e = unparen(em.emit(t, true).0);
            let n = tname(i);
            names.insert(t, n.clone());
            quote!(let #n = #e;)
        };
        lines.push(Line::Code(line));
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
