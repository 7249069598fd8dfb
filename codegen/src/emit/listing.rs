//! The equation listing: every generated output as readable infix, after
//! CSE, for reviewing a model change in a diff. It prints the same kernel
//! program as the Rust code (`kernel::program`), so temporaries have the
//! names the Rust code gives them, and constants are printed as the code
//! writes them (see [`crate::sym::print`]).

use super::rust::{clean_line, text_lines};
use crate::kernel::program::{KernelProgram, StmtKind};
use crate::kernel::{Kernel, Shape};
use crate::sym::{Ctx, Id, Node, SymId};
use std::collections::HashMap;
use std::fmt::Write;

/// The name of value `i` of a result part of shape `shape` labelled
/// `label` (a tuple's values are named by their part's label).
fn index_label(label: &str, shape: &Shape, i: usize) -> String {
    match shape {
        Shape::Scalar | Shape::Flag => label.to_string(),
        Shape::Vector(_) => format!("{label}[{i}]"),
        Shape::Matrix(_, c) => format!("{label}[{}][{}]", i / c, i % c),
        Shape::Tuple(_) => unreachable!("the parts of a tuple are not tuples"),
    }
}

/// `# ` comment lines of a listing for `text` (one per line of it, escaped
/// like every text from a model file).
pub fn comment(s: &mut String, prefix: &str, text: &str) {
    for l in text_lines(text) {
        let _ = writeln!(s, "{prefix}{l}");
    }
}

/// The name of `id` if it is a symbol the kernel names differently from its
/// own name (two symbols of one name: see `symbol_names`).
fn sym_name(cx: &Ctx, renamed: &HashMap<SymId, String>, id: Id) -> Option<String> {
    match cx.node(id) {
        Node::Sym(s) => renamed.get(s).cloned(),
        _ => None,
    }
}

/// The listing of one kernel (lowered to its program here: the code
/// generator lowers each kernel once and prints it with `program`).
pub fn kernel(cx: &Ctx, k: &Kernel) -> String {
    program(cx, &KernelProgram::new(cx, k))
}

/// The listing of one kernel program: its statements in evaluation order
/// (a `sin`/`cos` pair as two lines), each with the names bound before it,
/// then its outputs.
pub(crate) fn program(cx: &Ctx, prog: &KernelProgram) -> String {
    let k = prog.kernel;
    let mut s = String::new();
    let _ = writeln!(s, "## {}  ({})", clean_line(&k.name), k.op_count(cx));
    comment(&mut s, "# ", &k.summary);
    let renamed: HashMap<SymId, String> = prog
        .symbols
        .iter()
        .filter(|(sym, n)| cx.sym_name(**sym) != n.as_str())
        .map(|(&sym, n)| (sym, n.clone()))
        .collect();
    let mut names: HashMap<Id, String> = HashMap::new();
    for st in &prog.stmts {
        let temps: Vec<(Id, usize)> = match st.kind {
            StmtKind::Temp { id } => vec![(id, st.defs[0])],
            StmtKind::SinCos { sin, cos, .. } => vec![(sin, st.defs[0]), (cos, st.defs[1])],
            StmtKind::Bind { sym, value } => {
                let name = |id| names.get(&id).cloned().or_else(|| sym_name(cx, &renamed, id));
                let lhs = renamed
                    .get(&sym)
                    .map(String::as_str)
                    .unwrap_or_else(|| cx.sym_name(sym));
                let _ = writeln!(s, "{lhs} = {}", cx.infix_with(value, &name));
                continue;
            }
            StmtKind::Unpack { .. } | StmtKind::Field { .. } => continue,
        };
        for &(id, v) in &temps {
            names.insert(id, prog.vars[v].clone());
        }
        for (me, _) in temps {
            let inner = |id| {
                if id == me {
                    None
                } else {
                    names.get(&id).cloned().or_else(|| sym_name(cx, &renamed, id))
                }
            };
            let _ = writeln!(s, "{} = {}", names[&me], cx.infix_with(me, &inner));
        }
    }
    let name = |id| names.get(&id).cloned().or_else(|| sym_name(cx, &renamed, id));
    for part in &prog.parts {
        for (i, &o) in part.values.iter().enumerate() {
            let label = clean_line(&index_label(&part.label, &part.shape, i));
            let flag = if part.shape == Shape::Flag { " > 1/2" } else { "" };
            let _ = writeln!(s, "{label} = {}{flag}", cx.infix_with(o, &name));
        }
    }
    s
}
