//! The equation listing: every generated output as readable infix, after
//! CSE, for reviewing a model change in a diff.

use super::kernel::{Kernel, Shape};
use crate::sym::{Ctx, Id, Program};
use std::fmt::Write;

fn index_label(label: &str, shape: Shape, i: usize) -> String {
    match shape {
        Shape::Scalar => label.to_string(),
        Shape::Vector(_) => format!("{label}[{i}]"),
        Shape::Matrix(_, c) => format!("{label}[{}][{}]", i / c, i % c),
    }
}

/// Write a program's temporaries; returns the namer for its outputs.
fn temps<'p>(s: &mut String, cx: &Ctx, prog: &'p Program, pre: &str) -> impl Fn(Id) -> Option<String> + 'p {
    let pre = pre.to_string();
    let name = move |id| {
        prog.temp_of(id)
            .map(|i| format!("{pre}{:0w$}", i, w = prog.name_width()))
    };
    for &me in &prog.temps {
        let inner = |id| if id == me { None } else { name(id) };
        let _ = writeln!(s, "{} = {}", name(me).unwrap_or_default(), cx.infix_with(me, &inner));
    }
    name
}

/// The listing of one kernel.
pub fn kernel(cx: &Ctx, k: &Kernel) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## {}  ({})", k.name, k.op_count(cx));
    let _ = writeln!(s, "# {}", k.summary);
    let l = k.lower(cx);
    let n = l.stages.len();
    for (si, (bindings, prog)) in l.stages.iter().enumerate() {
        let pre = super::kernel::stage_prefix(si, n);
        let name = temps(&mut s, cx, prog, &pre);
        for (b, &o) in bindings.iter().zip(&prog.outputs) {
            let _ = writeln!(s, "{} = {}", cx.sym_name(*b), cx.infix_with(o, &name));
        }
    }
    let prog = &l.outputs;
    let pre = super::kernel::stage_prefix(n, n);
    let name = temps(&mut s, cx, prog, &pre);
    for (i, &o) in prog.outputs.iter().enumerate() {
        let _ = writeln!(s, "{} = {}", index_label(&k.label, k.shape, i), cx.infix_with(o, &name));
    }
    s
}
