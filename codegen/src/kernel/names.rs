//! The names of a kernel's temporaries: a base that no symbol of the
//! kernel has, so an emitted temporary can never shadow an argument or a
//! bound intermediate (a joint may be called `t1`).

use super::ir::{Arg, Kernel};
use crate::sym::{Ctx, SymId};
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
