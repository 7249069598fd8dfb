//! The local names of a kernel's temporaries, shared by the Rust code and
//! the equation listing: `sin`/`cos` of a coordinate `q1` are `s_q1`/`c_q1`
//! (of a sum of coordinates `q2 + q3`: `s_q2_q3`) when that name is
//! unambiguous and no symbol of the kernel has it; other temporaries are
//! `t<k>` (`s<k>_t<j>` in the `k`-th stage that has such temporaries).

use crate::kernel::names::{stage_prefix, symbol_names, temp_base};
use crate::kernel::{Arg, Kernel, Lowered};
use crate::sym::{Ctx, Id, Node, Program, SymId};
use std::collections::{HashMap, HashSet};

/// Every name the kernel's own symbols and arguments have: what a
/// generated local name must never be.
fn kernel_names(cx: &Ctx, k: &Kernel) -> HashSet<String> {
    let mut names: HashSet<String> = symbol_names(cx, k).into_values().collect();
    for a in &k.args {
        match a {
            Arg::Array { name, .. } => {
                names.insert(name.clone());
                names.insert(format!("_{name}"));
            }
            Arg::Params { .. } => {
                names.insert("p".into());
                names.insert("_p".into());
            }
        }
    }
    names
}

/// The name stem of a `sin`/`cos` argument that is a symbol (`q1`) or a
/// sum of two symbols (`q2 + q3`: `q2_q3`; longer sums keep numbered
/// temporaries, their names would not read better than the sum).
fn trig_stem(cx: &Ctx, syms: &HashMap<SymId, String>, x: Id) -> Option<String> {
    let name = |s: &SymId| syms.get(s).map(String::as_str).unwrap_or_else(|| cx.sym_name(*s));
    match cx.node(x) {
        Node::Sym(s) => Some(name(s).to_string()),
        Node::Add(ch) if ch.len() == 2 => ch
            .iter()
            .map(|&c| match cx.node(c) {
                Node::Sym(s) => Some(name(s)),
                _ => None,
            })
            .collect::<Option<Vec<&str>>>()
            .map(|v| model_dsl::names::join(&v)),
        _ => None,
    }
}

/// The order in which a program's temporaries are written: their own,
/// except that a `sin x`/`cos x` pair is written together, the sine then
/// the cosine, where the first of the two stands (both depend only on `x`,
/// which is computed before either). The Rust code computes such a pair
/// with one `sincos` call there; the listing writes the two lines there.
pub(crate) fn written_order(prog: &Program) -> Vec<usize> {
    let sin_of: HashMap<usize, usize> = prog.sincos.iter().map(|(&s, &c)| (c, s)).collect();
    let mut order = Vec::with_capacity(prog.temps.len());
    let mut done: HashSet<usize> = HashSet::new();
    for i in 0..prog.temps.len() {
        if done.contains(&i) {
            continue;
        }
        let pair = match (prog.sincos.get(&i), sin_of.get(&i)) {
            (Some(&ci), _) => Some((i, ci)),
            (None, Some(&si)) => Some((si, i)),
            (None, None) => None,
        };
        match pair {
            Some((si, ci)) => {
                order.extend([si, ci]);
                done.extend([si, ci]);
            }
            None => {
                order.push(i);
                done.insert(i);
            }
        }
    }
    order
}

/// The first of `s_<stem>`, `s_<stem>_`, `s_<stem>__`, ... (and the same
/// `c_` name) of which neither name is in `taken`.
fn free_trig_pair(stem: &str, taken: &HashSet<String>) -> (String, String) {
    let mut stem = stem.to_string();
    loop {
        let (s, c) = (format!("s_{stem}"), format!("c_{stem}"));
        if !taken.contains(&s) && !taken.contains(&c) {
            return (s, c);
        }
        stem.push('_');
    }
}

/// The local names of the temporaries of a lowered kernel: `names[p][i]`
/// names temporary `i` of program `p` (the stages in order, then the
/// outputs). Shared by the Rust code and the equation listing.
///
/// `sin x` and `cos x` of a symbol `x` (a coordinate, a parameter, a bound
/// intermediate) are `s_<x>` and `c_<x>`, `<x>` its identifier in the
/// function; where a symbol or argument of the kernel (or the names of an
/// earlier symbol's pair) already has one of the two names, `_` is
/// appended to both until neither is taken (`s_q1_`, `c_q1_` beside a
/// coordinate called `s_q1`). The symbols are taken in the order their
/// `sin`/`cos` first occurs, so the names are deterministic. `sin x` and
/// `cos x` of a sum of two symbols are `s_<stem>` and `c_<stem>`
/// ([`trig_stem`]: `s_q2_q3`) when no other argument of `sin`/`cos` in the
/// kernel has the same stem (`a_b + c` and `a + b_c` would) and neither
/// name is taken. The rest are numbered in the order they are written
/// ([`written_order`]: a `sin`/`cos` pair of one argument takes two
/// consecutive numbers, the sine's first), `<base><k>` or
/// `s<stage>_<base><k>` with the clash-free base of [`temp_base`] (stages
/// without numbered temporaries take no number). The trigonometric names
/// cannot have a temporary's form (no digits follow the `s`), so the two
/// kinds never meet.
pub(crate) fn temp_names(cx: &Ctx, k: &Kernel, l: &Lowered) -> Vec<Vec<String>> {
    let base = temp_base(cx, k);
    let mut taken = kernel_names(cx, k);
    let syms = symbol_names(cx, k);
    let progs: Vec<&Program> = l.stages.iter().map(|s| &s.1).chain([&l.outputs]).collect();
    let trig_arg = |t: Id| match cx.node(t) {
        Node::Sin(x) | Node::Cos(x) => Some(*x),
        _ => None,
    };
    // the arguments of sin/cos in the order they first occur
    let mut args: Vec<Id> = Vec::new();
    let mut seen: HashSet<Id> = HashSet::new();
    for p in &progs {
        for x in p.temps.iter().filter_map(|&t| trig_arg(t)) {
            if seen.insert(x) {
                args.push(x);
            }
        }
    }
    let mut pairs: HashMap<Id, (String, String)> = HashMap::new();
    // symbols first: they always get their pair of names
    for &x in &args {
        if let Node::Sym(s) = cx.node(x) {
            let id = syms.get(s).map(String::as_str).unwrap_or_else(|| cx.sym_name(*s));
            let (sn, cn) = free_trig_pair(id, &taken);
            taken.insert(sn.clone());
            taken.insert(cn.clone());
            pairs.insert(x, (sn, cn));
        }
    }
    // then sums of two symbols, where their stem is unambiguous and free
    let mut users: HashMap<String, usize> = HashMap::new();
    let sums: Vec<(Id, String)> = args
        .iter()
        .filter(|x| !pairs.contains_key(x))
        .filter_map(|&x| trig_stem(cx, &syms, x).map(|st| (x, st)))
        .collect();
    for (_, st) in &sums {
        *users.entry(st.clone()).or_default() += 1;
    }
    for (x, st) in sums {
        let (sn, cn) = (format!("s_{st}"), format!("c_{st}"));
        if users[&st] == 1 && !taken.contains(&sn) && !taken.contains(&cn) {
            taken.insert(sn.clone());
            taken.insert(cn.clone());
            pairs.insert(x, (sn, cn));
        }
    }
    let trig_name = |t: Id| {
        let (sn, cn) = pairs.get(&trig_arg(t)?)?;
        Some(match cx.node(t) {
            Node::Sin(_) => sn.clone(),
            _ => cn.clone(),
        })
    };
    let n = l.stages.len();
    // stages are numbered densely: only those with numbered temporaries
    // count, so a kernel of five such stages has `s0_` to `s4_`
    let mut dense = 0;
    progs
        .iter()
        .map(|p| {
            let mut names: Vec<Option<String>> = p.temps.iter().map(|&t| trig_name(t)).collect();
            let plain = names.iter().filter(|f| f.is_none()).count();
            let prefix = stage_prefix(base, dense, n);
            if plain > 0 {
                dense += 1;
            }
            let width = plain.max(1).to_string().len();
            let mut j = 0;
            for i in written_order(p) {
                if names[i].is_none() {
                    names[i] = Some(format!("{prefix}{j:0width$}"));
                    j += 1;
                }
            }
            names.into_iter().map(|f| f.unwrap_or_default()).collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::{format_file, function, Comments, Docs};
    use super::*;
    use crate::kernel::Shape;
    use crate::sym::SymId;
    use model_dsl::Precision;

    /// A kernel of `q = [a, b, a_b, s_a]` computing `sin(a + b)`,
    /// `sin(a_b)`, `sin(a)`, `cos(s_a)` and `cos(b)`.
    fn trig_kernel(cx: &mut Ctx) -> Kernel {
        let syms: Vec<SymId> = ["a", "b", "a_b", "s_a"].iter().map(|n| cx.symbol(n)).collect();
        let v: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
        let ab = cx.add(v[0], v[1]);
        let exprs = vec![cx.sin(ab), cx.sin(v[2]), cx.sin(v[0]), cx.cos(v[3]), cx.cos(v[1])];
        Kernel {
            name: "k".into(),
            summary: "A kernel.".into(),
            doc: vec![],
            args: vec![Arg::Array {
                name: "q".into(),
                doc: "coordinates".into(),
                syms,
            }],
            shape: Shape::Vector(exprs.len()),
            label: "y".into(),
            stages: vec![],
            exprs,
            forms: vec![],
        }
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
        let k = Kernel {
            name: "k".into(),
            summary: "A kernel.".into(),
            doc: vec![],
            args: vec![Arg::Array {
                name: "q".into(),
                doc: "coordinates".into(),
                syms,
            }],
            shape: Shape::Vector(exprs.len()),
            label: "y".into(),
            stages: vec![],
            exprs,
            forms: vec![],
        };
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
