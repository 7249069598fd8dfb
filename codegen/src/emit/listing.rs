//! The equation listing: every generated output as readable infix, after
//! CSE, for reviewing a model change in a diff. Temporaries have the names
//! the Rust code gives them (`rust::temp_names`) and constants are
//! printed as the code writes them (see [`crate::sym::print`]).

use super::rust::{clean_line, temp_names, text_lines, written_order};
use crate::kernel::names::symbol_names;
use crate::kernel::{Kernel, Shape};
use crate::sym::{Ctx, Id, Node, Program, SymId};
use std::collections::HashMap;
use std::fmt::Write;

/// The name of output `i` of a kernel of shape `shape` labelled `label`
/// (a tuple's entries are named by their part's label).
fn index_label(label: &str, shape: &Shape, i: usize) -> String {
    match shape {
        Shape::Scalar => label.to_string(),
        Shape::Vector(_) => format!("{label}[{i}]"),
        Shape::Matrix(_, c) => format!("{label}[{}][{}]", i / c, i % c),
        Shape::Tuple(_) => shape
            .parts(label)
            .into_iter()
            .find(|p| p.2.contains(&i))
            .map(|(l, s, r)| index_label(l, s, i - r.start))
            .unwrap_or_default(),
    }
}

/// Write a program's temporaries, adding their names to `names` (which
/// holds the temporaries of earlier stages too).
fn temps(
    s: &mut String,
    cx: &Ctx,
    prog: &Program,
    local: &[String],
    names: &mut HashMap<Id, String>,
    renamed: &HashMap<SymId, String>,
) {
    for (&me, n) in prog.temps.iter().zip(local) {
        names.insert(me, n.clone());
    }
    // in the order the Rust code computes them: a sin/cos pair together
    for me in written_order(prog).into_iter().map(|i| prog.temps[i]) {
        let inner = |id| {
            if id == me {
                None
            } else {
                names.get(&id).cloned().or_else(|| sym_name(cx, renamed, id))
            }
        };
        let _ = writeln!(s, "{} = {}", names[&me], cx.infix_with(me, &inner));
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

/// The listing of one kernel.
pub fn kernel(cx: &Ctx, k: &Kernel) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## {}  ({})", clean_line(&k.name), k.op_count(cx));
    comment(&mut s, "# ", &k.summary);
    let l = k.lower(cx);
    let local = temp_names(cx, k, &l);
    let renamed: HashMap<SymId, String> = symbol_names(cx, k)
        .into_iter()
        .filter(|(sym, n)| cx.sym_name(*sym) != n)
        .collect();
    let mut names: HashMap<Id, String> = HashMap::new();
    for (si, (bindings, prog)) in l.stages.iter().enumerate() {
        temps(&mut s, cx, prog, &local[si], &mut names, &renamed);
        let name = |id| names.get(&id).cloned().or_else(|| sym_name(cx, &renamed, id));
        for (b, &o) in bindings.iter().zip(&prog.outputs) {
            let lhs = renamed.get(b).map(String::as_str).unwrap_or_else(|| cx.sym_name(*b));
            let _ = writeln!(s, "{lhs} = {}", cx.infix_with(o, &name));
        }
    }
    let prog = &l.outputs;
    temps(&mut s, cx, prog, &local[l.stages.len()], &mut names, &renamed);
    let name = |id| names.get(&id).cloned().or_else(|| sym_name(cx, &renamed, id));
    for (i, &o) in prog.outputs.iter().enumerate() {
        let label = clean_line(&index_label(&k.label, &k.shape, i));
        let _ = writeln!(s, "{label} = {}", cx.infix_with(o, &name));
    }
    s
}
