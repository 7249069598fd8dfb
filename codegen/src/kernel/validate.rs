//! Validation of kernels before emission: every name in generated code
//! stands for one thing, and every symbol a kernel reads is an argument or
//! computed before it is read, and the outputs fill the kernel's shape
//! (a tuple's parts are scalars, vectors or matrices).
//!
//! Symbols are interned by name, so a joint called `b0` would *be* the
//! bias entry that the forward dynamics binds under that name; both would
//! compute silently wrong numbers. So within each kernel no argument symbol
//! may repeat or be bound by a stage. (Temporaries never clash: their base
//! name avoids the kernel's symbols, see [`super::names::temp_base`].)

use super::ir::{Arg, Kernel, Shape};
use crate::sym::{Ctx, Id, SymId};
use std::collections::{BTreeMap, BTreeSet};

/// Who owns a symbol, for messages: the name as written in the model file
/// and what it is (e.g. "joint `b0`").
pub(crate) type Owners = BTreeMap<SymId, (String, String)>;

/// Why a kernel cannot be emitted.
#[derive(Debug, thiserror::Error)]
pub enum Invalid {
    /// A name of the model file stands for something the generator also
    /// names (an intermediate, another argument).
    #[error("{message}")]
    NameClash {
        /// The name as written in the model file.
        name: String,
        /// The full message.
        message: String,
    },
    /// A derivation produced an inconsistent kernel: a bug of the compiler.
    #[error("internal error: {0}; please report this model")]
    Internal(String),
}

/// Check every kernel; `owners` names the symbols that come from the file.
pub(crate) fn validate(cx: &Ctx, kernels: &[Kernel], owners: &Owners) -> Result<(), Invalid> {
    // a file name (or, failing that, the symbol itself) clashing in kernel `k`
    let clash = |s: SymId, role: String| {
        let (name, what) = owners
            .get(&s)
            .cloned()
            .unwrap_or_else(|| (cx.sym_name(s).to_string(), format!("`{}`", cx.sym_name(s))));
        Invalid::NameClash {
            name,
            message: format!("{what} has the name `{}` {role}; rename it", cx.sym_name(s)),
        }
    };
    for k in kernels {
        let mut args = BTreeSet::new();
        for a in &k.args {
            let syms: Vec<SymId> = match a {
                Arg::Array { syms, .. } => syms.clone(),
                Arg::Params { fields } => fields.iter().map(|f| f.1).collect(),
            };
            for s in syms {
                if !args.insert(s) {
                    return Err(clash(
                        s,
                        format!("that `{}` also gives one of its other arguments", k.name),
                    ));
                }
            }
        }
        // every binding is new, and every free symbol is an argument or bound by an earlier stage
        let mut known = args.clone();
        let free_ok = |cx: &Ctx, known: &BTreeSet<SymId>, e: &[Id]| -> Result<(), Invalid> {
            match cx.free_symbols(e).into_iter().find(|s| !known.contains(s)) {
                Some(s) => Err(Invalid::Internal(format!(
                    "`{}` depends on `{}`, which is neither an argument nor computed",
                    k.name,
                    cx.sym_name(s)
                ))),
                None => Ok(()),
            }
        };
        for st in &k.stages {
            let es: Vec<Id> = st.bindings.iter().map(|b| b.1).collect();
            free_ok(cx, &known, &es)?;
            for &(s, _) in &st.bindings {
                if !known.insert(s) {
                    return Err(clash(s, format!("of an intermediate that `{}` computes", k.name)));
                }
            }
        }
        free_ok(cx, &known, &k.exprs)?;
        if k.exprs.len() != k.shape.len() {
            return Err(Invalid::Internal(format!(
                "`{}` has {} outputs for a shape of {}",
                k.name,
                k.exprs.len(),
                k.shape.len()
            )));
        }
        if let Shape::Tuple(parts) = &k.shape {
            if parts.iter().any(|p| matches!(p.shape, Shape::Tuple(_))) {
                return Err(Invalid::Internal(format!("`{}` has a tuple inside its tuple", k.name)));
            }
        }
    }
    Ok(())
}
