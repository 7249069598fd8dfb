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

/// The local names of the temporaries of a lowered kernel: `names[p][i]`
/// names temporary `i` of program `p` (the stages in order, then the
/// outputs). Shared by the Rust code and the equation listing.
///
/// `sin x` and `cos x` are `s_<stem>` and `c_<stem>` ([`trig_stem`]) when
/// no other argument of `sin`/`cos` in the kernel has the same stem (`a_b +
/// c` and `a + b_c` would) and no symbol or argument of the kernel is
/// called either name; the rest are numbered in order, `<base><k>` or
/// `s<stage>_<base><k>` with the clash-free base of [`temp_base`] (stages
/// without numbered temporaries take no number). The
/// trigonometric names cannot have a temporary's form (no digits follow the
/// `s`), so the two kinds never meet.
pub(crate) fn temp_names(cx: &Ctx, k: &Kernel, l: &Lowered) -> Vec<Vec<String>> {
    let base = temp_base(cx, k);
    let taken = kernel_names(cx, k);
    let syms = symbol_names(cx, k);
    let progs: Vec<&Program> = l.stages.iter().map(|s| &s.1).chain([&l.outputs]).collect();
    let trig_arg = |t: Id| match cx.node(t) {
        Node::Sin(x) | Node::Cos(x) => Some(*x),
        _ => None,
    };
    let mut users: HashMap<String, HashSet<Id>> = HashMap::new();
    for p in &progs {
        for x in p.temps.iter().filter_map(|&t| trig_arg(t)) {
            if let Some(stem) = trig_stem(cx, &syms, x) {
                users.entry(stem).or_default().insert(x);
            }
        }
    }
    let stem = |x: Id| {
        trig_stem(cx, &syms, x)
            .filter(|s| users[s].len() == 1 && !taken.contains(&format!("s_{s}")) && !taken.contains(&format!("c_{s}")))
    };
    let trig_name = |t: Id| {
        let x = trig_arg(t)?;
        let s = stem(x)?;
        Some(match cx.node(t) {
            Node::Sin(_) => format!("s_{s}"),
            _ => format!("c_{s}"),
        })
    };
    let n = l.stages.len();
    // stages are numbered densely: only those with numbered temporaries
    // count, so a kernel of five such stages has `s0_` to `s4_`
    let mut dense = 0;
    progs
        .iter()
        .map(|p| {
            let fixed: Vec<Option<String>> = p.temps.iter().map(|&t| trig_name(t)).collect();
            let plain = fixed.iter().filter(|f| f.is_none()).count();
            let prefix = stage_prefix(base, dense, n);
            if plain > 0 {
                dense += 1;
            }
            let width = plain.max(1).to_string().len();
            let mut j = 0;
            fixed
                .into_iter()
                .map(|f| {
                    f.unwrap_or_else(|| {
                        j += 1;
                        format!("{prefix}{:0width$}", j - 1)
                    })
                })
                .collect()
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
        // `a + b` and `a_b` would both be `s_a_b`: neither is
        assert!(!by_node["sin(a + b)"].starts_with("s_"), "{by_node:?}");
        assert!(!by_node["sin(a_b)"].starts_with("s_"), "{by_node:?}");
        // `s_a` is a coordinate: sin(a) is not called so (nor is its cos)
        assert!(!by_node["sin(a)"].starts_with("s_"), "{by_node:?}");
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
}
