//! Large kernels made of one pass and its per-coordinate tangents (`d tau /
//! dq`, the Coriolis matrix, ...) emitted as one function per tangent
//! section: the pass's values the sections read go into a `Copy` struct,
//! each section becomes a private `#[inline(never)]` function of it that
//! returns what the rest of the kernel reads, and the kernel calls them in
//! order. The arithmetic is the same, statement for statement (the op count
//! is unchanged); only the function boundaries move.
//!
//! Why: on one straight-line function of several thousand operations the
//! compiler's scheduling and register allocation degrade (spills and
//! reloads as many as the floating-point operations). Measured on the
//! 7-DoF chain (f64, `-C opt-level=3`, interleaved runs): `d tau / dqd`
//! 1,175 -> 999 ns, the Coriolis matrix 1,286 -> 996 ns, both partials of
//! inverse dynamics 2,656 -> 1,976 ns; the same two derivative kernels
//! force-inlined into one function ran as slowly as the merged one.
//!
//! Only kernels of at least [`SPLIT_MIN_OPS`] operations are split, each
//! run of two or more consecutive tangent sections on its own (a kernel
//! returning both partials of forward dynamics has one run per partial,
//! with the solves between them; one of inverse dynamics, one run). A statement of one section that another section reads (a
//! product pair they share) moves before the run, with what it depends on.

use proc_macro2::{Ident, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// Kernels below this many operations (after CSE) stay one function.
pub(super) const SPLIT_MIN_OPS: u64 = 4000;

/// One statement (`let <pattern> = <expression>;`) or a section start.
pub(super) enum Line {
    Code(TokenStream),
    Section(String),
}

/// Whether a section label names a per-coordinate tangent section
/// (`tq3_: ...`, `tv0_: ...`, `dd2_: ...`, `dq1_: ...`).
fn tangent_section(label: &str) -> bool {
    let Some((tag, _)) = label.split_once("_:") else {
        return false;
    };
    ["tq", "tv", "dd", "dq"].iter().any(|p| {
        tag.strip_prefix(p)
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// The identifiers a `let` statement binds and those its right-hand side
/// names (`None` for a statement of another form).
fn let_parts(t: &TokenStream) -> Option<(Vec<String>, HashSet<String>)> {
    let toks: Vec<TokenTree> = t.clone().into_iter().collect();
    match toks.first() {
        Some(TokenTree::Ident(i)) if i == "let" => {}
        _ => return None,
    }
    let eq = toks.iter().position(
        |t| matches!(t, TokenTree::Punct(p) if p.as_char() == '=' && p.spacing() == proc_macro2::Spacing::Alone),
    )?;
    let mut defs = Vec::new();
    collect(&toks[1..eq], &mut |s| {
        if s != "_" {
            defs.push(s.to_string());
        }
    });
    let mut uses = HashSet::new();
    collect(&toks[eq + 1..], &mut |s| {
        uses.insert(s.to_string());
    });
    Some((defs, uses))
}

/// The identifiers of `toks` that name variables, in groups too: not the
/// segments of a path (`libm::sincos`, `core::f64::consts::PI`), which a
/// model's joint or parameter may share a name with.
fn collect(toks: &[TokenTree], f: &mut dyn FnMut(&str)) {
    let colons = |a: Option<&TokenTree>, b: Option<&TokenTree>| matches!((a, b), (Some(TokenTree::Punct(x)), Some(TokenTree::Punct(y))) if x.as_char() == ':' && y.as_char() == ':');
    for (i, t) in toks.iter().enumerate() {
        match t {
            TokenTree::Ident(id) => {
                let path_next = colons(toks.get(i + 1), toks.get(i + 2));
                let path_prev = i >= 2 && colons(toks.get(i - 2), toks.get(i - 1));
                if !path_next && !path_prev {
                    f(&id.to_string());
                }
            }
            TokenTree::Group(g) => {
                let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                collect(&inner, f);
            }
            _ => {}
        }
    }
}

fn idents(ts: &TokenStream, out: &mut HashSet<String>) {
    let toks: Vec<TokenTree> = ts.clone().into_iter().collect();
    collect(&toks, &mut |s| {
        out.insert(s.to_string());
    });
}

/// `base`, or `base` with `_` appended until no name in `taken` is it.
fn fresh(base: String, taken: &HashSet<String>) -> String {
    let mut n = base;
    while taken.contains(&n) {
        n.push('_');
    }
    n
}

/// `lines` of kernel `name` (float type `ty`, returning `ret`) with its
/// runs of tangent sections moved into functions: the items to emit before
/// the kernel (a struct per run and the section functions) and the
/// kernel's new lines. `None` when the kernel is not split.
pub(super) fn split(
    name: &str,
    ty: &TokenStream,
    ops: u64,
    lines: &[Line],
    ret: &TokenStream,
    comments: &mut super::format::Comments,
) -> Option<(TokenStream, Vec<Line>)> {
    if ops < SPLIT_MIN_OPS {
        return None;
    }
    // every name the kernel uses: the variables and functions added here
    // must be none of them (a joint may be called `pass`)
    let mut taken: HashSet<String> = HashSet::new();
    idents(ret, &mut taken);
    for l in lines {
        if let Line::Code(t) = l {
            idents(t, &mut taken);
        }
    }
    let mut items = TokenStream::new();
    let mut lines: Vec<Line> = lines.iter().map(copy).collect();
    let mut runs = 0;
    let mut from = 0;
    while let Some((first, last)) = next_run(&lines, from) {
        match split_run(name, ty, &lines, first, last, ret, runs, &taken, comments) {
            Some((it, new_lines, resume)) => {
                items.extend(it);
                lines = new_lines;
                runs += 1;
                from = resume;
            }
            None => from = last + 1,
        }
    }
    (runs > 0).then_some((items, lines))
}

/// The next run of two or more consecutive tangent sections at or after
/// line `from`: its first and last line.
fn next_run(lines: &[Line], from: usize) -> Option<(usize, usize)> {
    let mut i = from;
    while i < lines.len() {
        let starts = matches!(&lines[i], Line::Section(s) if tangent_section(s));
        if !starts {
            i += 1;
            continue;
        }
        let first = i;
        let mut sections = 0;
        let mut j = i;
        while j < lines.len() {
            if let Line::Section(s) = &lines[j] {
                if !tangent_section(s) {
                    break;
                }
                sections += 1;
            }
            j += 1;
        }
        if sections >= 2 {
            return Some((first, j - 1));
        }
        i = j;
    }
    None
}

/// One run (`lines[first..=last]`, the `run`-th of the kernel) moved into
/// functions: the items, the new lines, and where the lines after the run
/// now start.
#[allow(clippy::too_many_arguments)]
fn split_run(
    name: &str,
    ty: &TokenStream,
    lines: &[Line],
    first: usize,
    last: usize,
    ret: &TokenStream,
    run: usize,
    taken: &HashSet<String>,
    comments: &mut super::format::Comments,
) -> Option<(TokenStream, Vec<Line>, usize)> {
    // the section of each line of the run
    let mut section: Vec<Option<usize>> = vec![None; lines.len()];
    let mut labels: Vec<String> = Vec::new();
    for i in first..=last {
        if let Line::Section(s) = &lines[i] {
            labels.push(s.clone());
        }
        section[i] = labels.len().checked_sub(1);
    }
    // what each statement binds and reads
    let mut parts: Vec<Option<(Vec<String>, HashSet<String>)>> = Vec::with_capacity(lines.len());
    for l in lines {
        parts.push(match l {
            Line::Code(t) => Some(let_parts(t)?),
            Line::Section(_) => None,
        });
    }
    let mut home: HashMap<String, usize> = HashMap::new();
    for (i, p) in parts.iter().enumerate() {
        for d in p.iter().flat_map(|p| &p.0) {
            home.insert(d.clone(), i);
        }
    }
    // statements another section reads move before the sections, with what
    // they depend on, until nothing crosses from one section into another
    let mut hoisted = vec![false; lines.len()];
    let sec_of = |i: usize, hoisted: &[bool]| if hoisted[i] { None } else { section[i] };
    loop {
        let mut moved = false;
        for i in first..=last {
            let Some((_, uses)) = &parts[i] else { continue };
            let me = sec_of(i, &hoisted);
            for u in uses {
                let Some(&j) = home.get(u) else { continue };
                let them = sec_of(j, &hoisted);
                if them.is_some() && them != me {
                    hoisted[j] = true;
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
    // what the rest of the kernel reads of each section
    let mut after: HashSet<String> = HashSet::new();
    idents(ret, &mut after);
    for p in parts[last + 1..].iter().flatten() {
        after.extend(p.1.iter().cloned());
    }
    let base_before = |j: usize, hoisted: &[bool]| j < first || hoisted[j];
    let struct_name = match run {
        0 => format_ident!("{}Pass", camel(name)),
        r => format_ident!("{}Pass{}", camel(name), r + 1),
    };
    let pass = match run {
        0 => fresh("pass".into(), taken),
        r => fresh(format!("pass{}", r + 1), taken),
    };
    let pass = Ident::new(&pass, Span::call_site());
    let mut fields: Vec<String> = Vec::new();
    let mut field_set: HashSet<String> = HashSet::new();
    let mut items = Vec::new();
    let mut calls = Vec::new();
    for (k, label) in labels.iter().enumerate() {
        let mine: Vec<usize> = (first..=last)
            .filter(|&i| parts[i].is_some() && sec_of(i, &hoisted) == Some(k))
            .collect();
        let mut reads: Vec<String> = Vec::new();
        let mut seen = HashSet::new();
        for &i in &mine {
            let mut us: Vec<&String> = parts[i].as_ref().map(|p| p.1.iter().collect()).unwrap_or_default();
            us.sort();
            for u in us {
                if let Some(&j) = home.get(u) {
                    if base_before(j, &hoisted) && seen.insert(u.clone()) {
                        reads.push(u.clone());
                    }
                }
            }
        }
        let returns: Vec<Ident> = mine
            .iter()
            .flat_map(|&i| parts[i].iter().flat_map(|p| p.0.iter()))
            .filter(|d| after.contains(*d))
            .map(|d| Ident::new(d, Span::call_site()))
            .collect();
        if returns.is_empty() {
            continue;
        }
        for r in &reads {
            if field_set.insert(r.clone()) {
                fields.push(r.clone());
            }
        }
        let tag = label.split_once("_:").map_or(label.as_str(), |t| t.0);
        let f = Ident::new(&fresh(format!("{name}_{tag}"), taken), Span::call_site());
        let body: Vec<TokenStream> = mine
            .iter()
            .filter_map(|&i| match &lines[i] {
                Line::Code(t) => Some(t.clone()),
                Line::Section(_) => None,
            })
            .collect();
        let read_ids: Vec<Ident> = reads.iter().map(|r| Ident::new(r, Span::call_site())).collect();
        let n = proc_macro2::Literal::usize_unsuffixed(returns.len());
        let doc = format!(" Part of `{name}`: {label}.");
        let (arg, unpack) = if read_ids.is_empty() {
            (quote!(_pass: &#struct_name), quote!())
        } else {
            (
                quote!(#pass: &#struct_name),
                quote!(let #struct_name { #(#read_ids,)* .. } = *#pass;),
            )
        };
        let marker = comments.mark(label);
        items.push(quote! {
            #[doc = #doc]
            #[inline(never)]
            fn #f(#arg) -> [#ty; #n] {
                #unpack
                #marker
                #(#body)*
                [#(#returns),*]
            }
        });
        calls.push(quote!(let [#(#returns),*] = #f(&#pass);));
    }
    if calls.len() < 2 {
        return None;
    }
    let field_ids: Vec<Ident> = fields.iter().map(|f| Ident::new(f, Span::call_site())).collect();
    let doc = format!(" The values of `{name}` that its tangent sections read.");
    let structure = quote! {
        #[doc = #doc]
        #[derive(Clone, Copy)]
        struct #struct_name { #(#field_ids: #ty,)* }
    };
    // the kernel: what comes before the run and what moved out of it, the
    // struct, the calls, then the rest
    let mut out: Vec<Line> = lines[..first].iter().map(copy).collect();
    for i in first..=last {
        if hoisted[i] {
            out.push(copy(&lines[i]));
        }
    }
    out.push(Line::Section("the tangent sections, one function each".into()));
    out.push(Line::Code(quote!(let #pass = #struct_name { #(#field_ids),* };)));
    out.extend(calls.into_iter().map(Line::Code));
    let resume = out.len();
    out.extend(lines[last + 1..].iter().map(copy));
    Some((quote!(#structure #(#items)*), out, resume))
}

fn copy(l: &Line) -> Line {
    match l {
        Line::Code(t) => Line::Code(t.clone()),
        Line::Section(s) => Line::Section(s.clone()),
    }
}

/// `inverse_dynamics_dq` -> `InverseDynamicsDq`.
fn camel(name: &str) -> String {
    name.split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The statements of `lines`, as text.
    fn code_lines(lines: &[Line]) -> Vec<String> {
        lines
            .iter()
            .filter_map(|l| match l {
                Line::Code(t) => Some(t.to_string()),
                Line::Section(_) => None,
            })
            .collect()
    }

    #[test]
    fn tangent_sections_are_recognised_by_their_label() {
        assert!(tangent_section("tq3_: Newton-Euler tangents along q4"));
        assert!(tangent_section("tv0_: Newton-Euler tangents along the rate of q1"));
        assert!(tangent_section("dd12_: derivatives along q13"));
        assert!(!tangent_section("dt_: derivatives along qd"));
        assert!(!tangent_section("id_: Newton-Euler pass, D qdd + C qd + G"));
        assert!(!tangent_section("outputs"));
    }

    #[test]
    fn a_let_statement_binds_its_pattern_and_reads_its_right_side() {
        let (d, u) = let_parts(&quote!(let (s, c) = libm::sincos(x + y);)).unwrap();
        assert_eq!(d, vec!["s".to_string(), "c".to_string()]);
        assert!(u.contains("x") && u.contains("y"));
        assert!(let_parts(&quote!(x += 1;)).is_none());
        // path segments are not variables
        let (_, u) = let_parts(&quote!(let a = core::f64::consts::PI * consts + libm::sin(sin);)).unwrap();
        let mut u: Vec<&String> = u.iter().collect();
        u.sort();
        assert_eq!(u, ["consts", "sin"]);
    }

    /// A kernel with its own `pass` (a joint may be called so) and a local
    /// of the name a section function would get: the added names differ.
    #[test]
    fn added_names_avoid_the_kernels_own() {
        let ty = quote!(f64);
        let lines = vec![
            Line::Section("cq_: pass".into()),
            Line::Code(quote!(let pass = q1 * 2.0;)),
            Line::Code(quote!(let k_tv1 = pass + 1.0;)),
            Line::Section("tv0_: tangents along the rate of q1".into()),
            Line::Code(quote!(let a0 = pass * pass;)),
            Line::Section("tv1_: tangents along the rate of q2".into()),
            Line::Code(quote!(let a1 = k_tv1 * 3.0;)),
            Line::Section("outputs".into()),
        ];
        let ret = quote!([a0, a1, pass, k_tv1]);
        let (items, body) = split("k", &ty, SPLIT_MIN_OPS, &lines, &ret, &mut Default::default()).unwrap();
        let items = items.to_string();
        assert!(items.contains("fn k_tv0 (pass_ : & KPass)"), "{items}");
        assert!(items.contains("fn k_tv1_ (pass_ : & KPass)"), "{items}");
        let body = code_lines(&body);
        assert!(body.iter().any(|l| l.starts_with("let pass_ = KPass")), "{body:?}");
        assert!(
            body.iter().any(|l| l.contains("let [a1] = k_tv1_ (& pass_)")),
            "{body:?}"
        );
    }

    /// Two tangent sections that share a product pair: the pair moves
    /// before them, each section returns what the outputs read, and the
    /// struct holds what the sections read of the pass.
    #[test]
    fn sections_become_functions_and_shared_statements_move_before_them() {
        let ty = quote!(f64);
        let lines = vec![
            Line::Section("cq_: pass".into()),
            Line::Code(quote!(let w = q1 * 2.0;)),
            Line::Section("tv0_: tangents along the rate of q1".into()),
            Line::Code(quote!(let s1 = w * w;)),
            Line::Code(quote!(let a0 = s1 + w;)),
            Line::Section("tv1_: tangents along the rate of q2".into()),
            Line::Code(quote!(let a1 = s1 * 3.0;)),
            Line::Section("outputs".into()),
        ];
        let ret = quote!([a0, a1]);
        assert!(split("k", &ty, SPLIT_MIN_OPS - 1, &lines, &ret, &mut Default::default()).is_none());
        let (items, body) = split("k", &ty, SPLIT_MIN_OPS, &lines, &ret, &mut Default::default()).unwrap();
        let items = items.to_string();
        assert!(items.contains("struct KPass"), "{items}");
        assert!(items.contains("fn k_tv0"), "{items}");
        assert!(items.contains("fn k_tv1"), "{items}");
        let body = code_lines(&body);
        // the shared `s1` moved before the sections and into the struct
        let s1 = body.iter().position(|l| l.starts_with("let s1")).unwrap();
        let pass = body.iter().position(|l| l.starts_with("let pass")).unwrap();
        assert!(s1 < pass, "{body:?}");
        assert!(body[pass].contains("s1") && body[pass].contains('w'), "{body:?}");
        assert!(body.iter().any(|l| l.contains("let [a0] = k_tv0 (& pass)")), "{body:?}");
        assert!(body.iter().any(|l| l.contains("let [a1] = k_tv1 (& pass)")), "{body:?}");
    }
}
