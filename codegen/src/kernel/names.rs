//! The local names of a kernel, shared by every back end: the identifier
//! of each symbol, and the names of the temporaries, whose base no symbol
//! of the kernel has, so a temporary can never shadow an argument or a
//! bound intermediate (a joint may be called `t1`). `sin`/`cos` of a
//! coordinate `q1` are `s_q1`/`c_q1` (of a sum of coordinates `q2 + q3`:
//! `s_q2_q3`) when that name is unambiguous and no symbol of the kernel
//! has it; other temporaries are `t<k>` (`s<k>_t<j>` in the `k`-th stage
//! that has such temporaries).

use super::ir::{Arg, Kernel, Lowered};
use crate::sym::{Ctx, Id, Node, Program, SymId};
use std::collections::{HashMap, HashSet};

/// Prefix of the temporaries numbered `si` among a kernel's `n_stages`
/// stages (the emitter numbers only the stages, outputs included, that
/// have numbered temporaries): `<base>` without stages, `s<si>_<base>`
/// with them (`base` from [`temp_base`], normally `t`).
pub(crate) fn stage_prefix(base: &str, si: usize, n_stages: usize) -> String {
    if n_stages == 0 {
        base.into()
    } else {
        format!("s{si}_{base}")
    }
}

/// Whether `name` has the form of a temporary with base `base`
/// (`<base><digits>` or `s<digits>_<base><digits>`).
pub(crate) fn is_temporary_name(name: &str, base: &str) -> bool {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let staged = name
        .strip_prefix('s')
        .and_then(|r| r.split_once('_'))
        .is_some_and(|(a, rest)| digits(a) && rest.strip_prefix(base).is_some_and(digits));
    staged || name.strip_prefix(base).is_some_and(digits)
}

/// The base of the temporaries' names in kernel `k`: `t` (`t07`,
/// `s1_t13`), unless a symbol of `k` (an argument such as a joint called
/// `t1`, or a bound intermediate) already has that form; then the first of
/// `tmp`, `tv`, `tq`, `tz` that none has.
pub(crate) fn temp_base(cx: &Ctx, k: &Kernel) -> &'static str {
    let names = symbol_names(cx, k);
    let names: Vec<&str> = names.values().map(String::as_str).collect();
    ["t", "tmp", "tv", "tq", "tz"]
        .into_iter()
        .find(|base| !names.iter().any(|n| is_temporary_name(n, base)))
        .unwrap_or("tmp_")
}

/// The identifier of every symbol of kernel `k` (arguments and bound
/// intermediates): its name, except where two symbols of the kernel share
/// one — a model's joint `b0` and the bias entry `b0` the forward dynamics
/// binds are different symbols (`Ctx::internal_symbol`) — then the
/// derivation's own symbol gets `_` appended until its name is unique.
/// Symbols of the model file always keep their names.
pub(crate) fn symbol_names(cx: &Ctx, k: &Kernel) -> HashMap<SymId, String> {
    let mut all: Vec<SymId> = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { syms, .. } => all.extend(syms.iter().copied()),
            Arg::Params { fields } => all.extend(fields.iter().map(|f| f.1)),
        }
    }
    for st in &k.stages {
        all.extend(st.bindings.iter().map(|b| b.0));
    }
    let mut names: HashMap<SymId, String> = HashMap::new();
    let mut taken: HashSet<String> = HashSet::new();
    for internal in [false, true] {
        for &s in all.iter().filter(|&&s| cx.is_internal(s) == internal) {
            if names.contains_key(&s) {
                continue;
            }
            let mut name = cx.sym_name(s).to_string();
            while taken.contains(&name) {
                name.push('_');
            }
            taken.insert(name.clone());
            names.insert(s, name);
        }
    }
    names
}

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
