//! The outlining pass of a [`KernelProgram`]: large kernels made of one
//! pass and its per-coordinate tangents (`d tau / dq`, the Coriolis
//! matrix, ...) become one function per tangent section. The pass's values
//! the sections read go into a `Copy` struct, each section becomes a
//! private non-inlined function of it that returns what the rest of the
//! kernel reads, and the kernel calls them in order. The arithmetic is the
//! same, statement for statement (the op count is unchanged); only the
//! function boundaries move. The pass works on the typed statements (the
//! variables each binds and reads), never on printed code.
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
//! with the solves between them; one of inverse dynamics, one run). A
//! statement of one section that another section reads (a product pair
//! they share) moves before the run, with what it depends on.

use super::program::{Item, KernelProgram, Section, SectionKind, Var};
use std::collections::{HashMap, HashSet};

/// Kernels below this many operations (after CSE) stay one function.
pub(crate) const SPLIT_MIN_OPS: u64 = 4000;

/// One run of tangent sections moved into functions.
#[derive(Clone, Debug)]
pub(crate) struct Run {
    /// The struct of the values the functions read.
    pub struct_name: String,
    /// The kernel's variable holding that struct.
    pub pass: String,
    /// The struct's fields, in order.
    pub fields: Vec<Var>,
    /// The functions, one per section that returns anything.
    pub fns: Vec<Outlined>,
}

/// One tangent section as a function.
#[derive(Clone, Debug)]
pub(crate) struct Outlined {
    /// The function's name.
    pub name: String,
    /// The section's title.
    pub title: String,
    /// The fields it reads.
    pub reads: Vec<Var>,
    /// Its statements (indices into [`KernelProgram::stmts`]), in order.
    pub body: Vec<usize>,
    /// The variables it returns, which the kernel binds from its call.
    pub returns: Vec<Var>,
}

/// `base`, or `base` with `_` appended until no name in `taken` is it.
fn fresh(base: String, taken: &HashSet<String>) -> String {
    let mut n = base;
    while taken.contains(&n) {
        n.push('_');
    }
    n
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

/// Whether `item` starts a tangent section.
fn tangent(item: &Item) -> bool {
    matches!(item, Item::Section(Section { kind: SectionKind::Stage(Some(r)), .. }) if r.is_tangent())
}

/// Outline the runs of tangent sections of `p` when it is large enough
/// (see the module docs); `p.body` and `p.outlined` change, its statements
/// do not.
pub(crate) fn outline(p: &mut KernelProgram) {
    outline_from(p, SPLIT_MIN_OPS);
}

/// [`outline`] with the threshold `min_ops` in place of [`SPLIT_MIN_OPS`].
fn outline_from(p: &mut KernelProgram, min_ops: u64) {
    if p.ops.total() < min_ops {
        return;
    }
    // every name the kernel uses: the variables and functions added here
    // must be none of them (a joint may be called `pass`)
    let mut taken: HashSet<String> = p.vars.iter().cloned().collect();
    for a in &p.kernel.args {
        match a {
            super::Arg::Array { name, .. } => {
                taken.insert(name.clone());
            }
            super::Arg::Params { fields } => {
                taken.insert("p".into());
                taken.extend(fields.iter().map(|f| f.0.clone()));
            }
        }
    }
    let mut from = 0;
    while let Some((first, last)) = next_run(&p.body, from) {
        match outline_run(p, first, last, &taken) {
            Some((run, body, resume)) => {
                p.outlined.push(run);
                p.body = body;
                from = resume;
            }
            None => from = last + 1,
        }
    }
}

/// The next run of two or more consecutive tangent sections at or after
/// item `from`: its first and last item.
fn next_run(body: &[Item], from: usize) -> Option<(usize, usize)> {
    let mut i = from;
    while i < body.len() {
        if !tangent(&body[i]) {
            i += 1;
            continue;
        }
        let first = i;
        let mut sections = 0;
        let mut j = i;
        while j < body.len() {
            if let Item::Section(_) = &body[j] {
                if !tangent(&body[j]) {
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

/// One run (`p.body[first..=last]`) moved into functions: the run, the new
/// body, and where the items after the run now start. `None` when fewer
/// than two of its sections return anything (nothing to gain).
fn outline_run(
    p: &KernelProgram,
    first: usize,
    last: usize,
    taken: &HashSet<String>,
) -> Option<(Run, Vec<Item>, usize)> {
    let body = &p.body;
    let run = p.outlined.len();
    let name = &p.kernel.name;
    // the section of each item of the run
    let mut section: Vec<Option<usize>> = vec![None; body.len()];
    let mut titles: Vec<&Section> = Vec::new();
    for i in first..=last {
        if let Item::Section(s) = &body[i] {
            titles.push(s);
        }
        section[i] = titles.len().checked_sub(1);
    }
    // what each item binds and reads (the call of an earlier run's
    // function binds what it returns)
    let parts: Vec<Option<(&[Var], &[Var])>> = body
        .iter()
        .map(|item| match item {
            Item::Stmt(s) => Some((&p.stmts[*s].defs[..], &p.stmts[*s].uses[..])),
            Item::Call { run, f } => Some((&p.outlined[*run].fns[*f].returns[..], &[][..])),
            Item::Pack(run) => Some((&[][..], &p.outlined[*run].fields[..])),
            Item::Section(_) => None,
        })
        .collect();
    let mut home: HashMap<Var, usize> = HashMap::new();
    for (i, d) in parts.iter().enumerate() {
        for &v in d.iter().flat_map(|d| d.0) {
            home.insert(v, i);
        }
    }
    // statements another section reads move before the sections, with what
    // they depend on, until nothing crosses from one section into another
    let mut hoisted = vec![false; body.len()];
    let sec_of = |i: usize, hoisted: &[bool]| if hoisted[i] { None } else { section[i] };
    loop {
        let mut moved = false;
        for i in first..=last {
            let Some((_, uses)) = parts[i] else { continue };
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
    let mut after: HashSet<Var> = p.output_uses.iter().copied().collect();
    for d in parts[last + 1..].iter().flatten() {
        after.extend(d.1.iter().copied());
    }
    let base_before = |j: usize, hoisted: &[bool]| j < first || hoisted[j];
    let struct_name = match run {
        0 => format!("{}Pass", camel(name)),
        r => format!("{}Pass{}", camel(name), r + 1),
    };
    let pass = match run {
        0 => fresh("pass".into(), taken),
        r => fresh(format!("pass{}", r + 1), taken),
    };
    let mut fields: Vec<Var> = Vec::new();
    let mut field_set: HashSet<Var> = HashSet::new();
    let mut fns = Vec::new();
    for (k, title) in titles.iter().enumerate() {
        let mine: Vec<usize> = (first..=last)
            .filter(|&i| parts[i].is_some() && sec_of(i, &hoisted) == Some(k))
            .collect();
        // what the section reads of the pass, in the order its statements
        // read them (each statement's by name)
        let mut reads: Vec<Var> = Vec::new();
        let mut seen = HashSet::new();
        for &i in &mine {
            let mut us: Vec<Var> = parts[i].map(|d| d.1.to_vec()).unwrap_or_default();
            us.sort_by(|a, b| p.vars[*a].cmp(&p.vars[*b]));
            for u in us {
                if let Some(&j) = home.get(&u) {
                    if base_before(j, &hoisted) && seen.insert(u) {
                        reads.push(u);
                    }
                }
            }
        }
        let returns: Vec<Var> = mine
            .iter()
            .flat_map(|&i| parts[i].into_iter().flat_map(|d| d.0.iter().copied()))
            .filter(|v| after.contains(v))
            .collect();
        if returns.is_empty() {
            continue;
        }
        for &r in &reads {
            if field_set.insert(r) {
                fields.push(r);
            }
        }
        let tag = match &title.kind {
            SectionKind::Stage(Some(r)) => r.tag().unwrap_or_default(),
            _ => String::new(),
        };
        fns.push(Outlined {
            name: fresh(format!("{name}_{tag}"), taken),
            title: title.title.clone(),
            reads,
            body: mine
                .iter()
                .filter_map(|&i| match body[i] {
                    Item::Stmt(s) => Some(s),
                    _ => None,
                })
                .collect(),
            returns,
        });
    }
    if fns.len() < 2 {
        return None;
    }
    // the kernel: what comes before the run and what moved out of it, the
    // struct, the calls, then the rest
    let mut out: Vec<Item> = body[..first].to_vec();
    out.extend((first..=last).filter(|&i| hoisted[i]).map(|i| body[i].clone()));
    out.push(Item::Section(Section::new(
        SectionKind::Outlined,
        "the tangent sections, one function each",
    )));
    out.push(Item::Pack(run));
    out.extend((0..fns.len()).map(|f| Item::Call { run, f }));
    let resume = out.len();
    out.extend(body[last + 1..].iter().cloned());
    let run = Run {
        struct_name,
        pass,
        fields,
        fns,
    };
    Some((run, out, resume))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Kernel, Stage};
    use crate::sym::{Ctx, Id, SymId};

    /// A binding of a test stage: its name, and its value from the
    /// symbols bound so far (the coordinate first).
    type Binding<'a> = (&'a str, &'a dyn Fn(&mut Ctx, &[Id]) -> Id);

    /// A kernel of coordinate `q0` whose stages bind `stages` and whose
    /// outputs are the symbols `outputs`.
    fn kernel(cx: &mut Ctx, q0: &str, stages: &[&[Binding]], outputs: &[&str]) -> Kernel {
        let q = cx.symbol(q0);
        let mut bound: Vec<(String, SymId)> = vec![(q0.to_string(), q)];
        let mut st = Vec::new();
        for s in stages {
            let mut bindings = Vec::new();
            for (name, f) in s.iter() {
                let vals: Vec<Id> = bound.iter().map(|b| cx.sym_expr(b.1)).collect();
                let e = f(cx, &vals);
                let sym = cx.internal_symbol(name);
                bindings.push((sym, e));
                bound.push((name.to_string(), sym));
            }
            st.push(Stage { bindings });
        }
        let exprs: Vec<Id> = outputs
            .iter()
            .map(|o| {
                let s = bound.iter().find(|b| b.0 == *o).unwrap().1;
                cx.sym_expr(s)
            })
            .collect();
        Kernel::of_coordinates(vec![q], st, exprs)
    }

    /// The program of `k`, outlined whatever its size.
    fn outlined<'k>(cx: &Ctx, k: &'k Kernel) -> KernelProgram<'k> {
        let mut p = KernelProgram::new(cx, k);
        outline_from(&mut p, 0);
        p
    }

    fn names(p: &KernelProgram, vars: &[Var]) -> Vec<String> {
        vars.iter().map(|&v| p.vars[v].clone()).collect()
    }

    /// Two tangent sections that share a value: it moves before them, each
    /// section returns what the outputs read, and the struct holds what
    /// the sections read of the pass.
    #[test]
    fn sections_become_functions_and_shared_statements_move_before_them() {
        let mut cx = Ctx::new();
        let k = kernel(
            &mut cx,
            "q1",
            &[
                &[("cq_w", &|cx, v| cx.sin(v[0]))],
                &[
                    ("tv0_s", &|cx, v| cx.mul(v[1], v[1])),
                    ("tv0_a", &|cx, v| cx.add(v[2], v[1])),
                ],
                &[("tv1_a", &|cx, v| {
                    let three = cx.int(3);
                    cx.mul(three, v[2])
                })],
            ],
            &["tv0_a", "tv1_a"],
        );
        let small = KernelProgram::new(&cx, &k);
        assert!(small.outlined.is_empty(), "below the threshold nothing moves");
        let p = outlined(&cx, &k);
        assert_eq!(p.outlined.len(), 1);
        let run = &p.outlined[0];
        assert_eq!((run.struct_name.as_str(), run.pass.as_str()), ("KPass", "pass"));
        let fns: Vec<&str> = run.fns.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(fns, ["k_tv0", "k_tv1"]);
        assert_eq!(names(&p, &run.fields), ["cq_w", "tv0_s"]);
        assert_eq!(names(&p, &run.fns[0].returns), ["tv0_a"]);
        assert_eq!(names(&p, &run.fns[1].reads), ["tv0_s"]);
        // the shared `tv0_s` is bound before the struct is packed
        let at = |want: &str| {
            p.body.iter().position(|i| match i {
                Item::Stmt(s) => p.stmts[*s].defs.iter().any(|&v| p.vars[v] == want),
                _ => false,
            })
        };
        let pack = p.body.iter().position(|i| *i == Item::Pack(0)).unwrap();
        assert!(at("tv0_s").unwrap() < pack, "{:?}", p.body);
        assert_eq!(at("tv0_a"), None, "moved into the function");
        let calls = p.body.iter().filter(|i| matches!(i, Item::Call { run: 0, .. })).count();
        assert_eq!(calls, 2);
    }

    /// A kernel with its own `pass` (a coordinate may be called so) and a
    /// local of the name a section function would get: the added names
    /// differ.
    #[test]
    fn added_names_avoid_the_kernels_own() {
        let mut cx = Ctx::new();
        let k = kernel(
            &mut cx,
            "pass",
            &[
                &[("cq_w", &|cx, v| cx.sin(v[0])), ("k_tv1", &|cx, v| cx.cos(v[0]))],
                &[("tv0_a", &|cx, v| cx.mul(v[1], v[1]))],
                &[("tv1_a", &|cx, v| {
                    let three = cx.int(3);
                    cx.mul(three, v[2])
                })],
            ],
            &["tv0_a", "tv1_a", "cq_w", "k_tv1"],
        );
        let p = outlined(&cx, &k);
        let run = &p.outlined[0];
        assert_eq!(run.pass, "pass_");
        let fns: Vec<&str> = run.fns.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(fns, ["k_tv0", "k_tv1_"]);
    }
}
