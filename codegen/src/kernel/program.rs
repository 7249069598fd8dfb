//! The typed kernel program: a [`Kernel`] lowered once, by one pipeline of
//! passes, into what every back end prints. Back ends (the Rust emitter,
//! the equation listing; a C or batched back end later) take a
//! [`KernelProgram`] and only print it: they never lower, name, group or
//! split a kernel themselves, and nothing depends on formatting or line
//! width.
//!
//! The pipeline, run once per kernel by [`KernelProgram::new`]:
//!
//! 1. **lower** the stages and outputs to straight-line programs with
//!    cross-stage CSE ([`Kernel::lower`]; value numbering over the stages
//!    and pair sharing were done when the kernel was formed,
//!    [`Kernel::share_pairs`]), each `sin x`/`cos x` pair marked to be
//!    computed by one `sincos` ([`crate::sym::Program::sincos`]);
//! 2. **name** every symbol and temporary ([`super::names`]);
//! 3. **write** the statements in evaluation order, each with the
//!    variables it binds and reads, grouped into sections by the typed
//!    [`Role`] of their stage ([`super::roles`]);
//! 4. **outline** the tangent sections of large kernels into functions of
//!    their own ([`super::outline`]).
//!
//! Statements were measured in evaluation order against two reorderings
//! (all `sin`/`cos` first, each value just before its first use): neither
//! moved the kernels by more than a few per cent, so no scheduling pass
//! runs (see the Rust emitter's docs).
//!
//! An expression of a statement is a node of the symbolic DAG, printed with
//! the names of the temporaries bound *before* the statement: back ends
//! print the statements in [`KernelProgram::stmts`] order (the evaluation
//! order), each after the names of the earlier ones are in scope, and then
//! lay the printed statements out by [`KernelProgram::body`] and
//! [`KernelProgram::outlined`].

use super::ir::{Arg, Kernel, Lowered, Shape};
use super::names::{symbol_names, temp_names, written_order};
use super::outline::{outline, Run};
use super::roles::Role;
use crate::sym::{Ctx, Id, Node, OpCount, SymId};
use std::collections::{HashMap, HashSet};

/// A variable of a kernel program: an index into [`KernelProgram::vars`].
pub(crate) type Var = usize;

/// One statement.
#[derive(Clone, Debug)]
pub(crate) struct Stmt {
    /// What it computes.
    pub kind: StmtKind,
    /// The variables it binds, in order.
    pub defs: Vec<Var>,
    /// The variables its right-hand side reads (each once, in the order
    /// they first occur).
    pub uses: Vec<Var>,
}

/// What a statement computes.
#[derive(Clone, Debug)]
pub(crate) enum StmtKind {
    /// The used entries of array argument `arg` (`let [q1, _, q3] = *q;`).
    Unpack {
        /// The argument's index in [`Kernel::args`].
        arg: usize,
    },
    /// A field of the parameter struct (`let m1 = p.m1;`).
    Field {
        /// The field's name (the statement binds its symbol's variable).
        field: String,
    },
    /// A CSE temporary: the node `id`, its own operation written out and
    /// its operands by name.
    Temp {
        /// The node.
        id: Id,
    },
    /// `sin x` and `cos x` of one argument, computed by one `sincos`.
    SinCos {
        /// The `sin x` node.
        sin: Id,
        /// The `cos x` node.
        cos: Id,
        /// `x`.
        arg: Id,
    },
    /// A stage's bound intermediate: symbol `sym` bound to `value`.
    Bind {
        /// The bound symbol.
        sym: SymId,
        /// Its value.
        value: Id,
    },
}

/// What a section of a body holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum SectionKind {
    /// The inputs unpacked.
    Inputs,
    /// One or more consecutive stages of one role (`None`: of no known
    /// role, "intermediates").
    Stage(Option<Role>),
    /// The outputs' own temporaries, in a kernel without stages.
    Intermediates,
    /// The outputs.
    Outputs,
    /// The calls of outlined tangent sections ([`super::outline`]).
    Outlined,
}

/// A section heading of a body: data, printed as a comment where the body
/// is long enough to need them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Section {
    /// What it holds.
    pub kind: SectionKind,
    /// Its title.
    pub title: String,
}

impl Section {
    pub(crate) fn new(kind: SectionKind, title: &str) -> Section {
        Section {
            kind,
            title: title.into(),
        }
    }
}

/// One item of a function body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Item {
    /// A section heading.
    Section(Section),
    /// Statement `i` of [`KernelProgram::stmts`].
    Stmt(usize),
    /// The values run `r` of [`KernelProgram::outlined`] reads, packed into
    /// its struct.
    Pack(usize),
    /// The call of function `f` of run `r`, binding what it returns.
    Call {
        /// The run.
        run: usize,
        /// The function within it.
        f: usize,
    },
}

/// One argument of the generated function, as the body uses it.
#[derive(Clone, Debug)]
pub(crate) struct Input {
    /// Whether any entry (field) is used; an unused argument is still
    /// taken, under a name that says so.
    pub used: bool,
    /// Each entry's variable, `None` where unused (array arguments).
    pub entries: Vec<Option<Var>>,
}

/// One named part of the result (the whole result for a kernel that is
/// not a tuple).
#[derive(Clone, Debug)]
pub(crate) struct OutputPart {
    /// Its label (`D`, `Cqd`, the kernel's label for a single part).
    pub label: String,
    /// Its shape (not a tuple).
    pub shape: Shape,
    /// Its values, row-major.
    pub values: Vec<Id>,
}

/// A kernel lowered for printing. See the module docs.
pub(crate) struct KernelProgram<'k> {
    /// The kernel: its name, docs, arguments and shape.
    pub kernel: &'k Kernel,
    /// Its straight-line programs, one per stage, then the outputs.
    pub lowered: Lowered,
    /// The identifier of each symbol (arguments and bound intermediates).
    pub symbols: HashMap<SymId, String>,
    /// Every variable's name.
    pub vars: Vec<String>,
    /// The symbols the body binds, with their variables.
    pub sym_vars: HashMap<SymId, Var>,
    /// The temporaries' nodes, with their variables.
    pub temp_vars: HashMap<Id, Var>,
    /// The arguments, in order.
    pub inputs: Vec<Input>,
    /// The statements, in evaluation order.
    pub stmts: Vec<Stmt>,
    /// The function body, in order.
    pub body: Vec<Item>,
    /// The output expressions (row-major, a tuple's parts one after the
    /// other).
    pub outputs: Vec<Id>,
    /// The result's named parts.
    pub parts: Vec<OutputPart>,
    /// The variables the outputs read.
    pub output_uses: Vec<Var>,
    /// The tangent sections outlined into functions.
    pub outlined: Vec<Run>,
    /// Operations after CSE.
    pub ops: OpCount,
}

impl<'k> KernelProgram<'k> {
    /// Run the pipeline on kernel `k` (see the module docs).
    pub(crate) fn new(cx: &Ctx, k: &'k Kernel) -> KernelProgram<'k> {
        let lowered = k.lower(cx);
        let temps = temp_names(cx, k, &lowered);
        let symbols = symbol_names(cx, k);
        let mut p = KernelProgram {
            kernel: k,
            ops: lowered.op_count(cx),
            outputs: lowered.outputs.outputs.clone(),
            parts: Vec::new(),
            lowered,
            symbols,
            vars: Vec::new(),
            sym_vars: HashMap::new(),
            temp_vars: HashMap::new(),
            inputs: Vec::new(),
            stmts: Vec::new(),
            body: Vec::new(),
            output_uses: Vec::new(),
            outlined: Vec::new(),
        };
        p.parts = k
            .shape
            .parts(&k.label)
            .into_iter()
            .map(|(label, shape, r)| OutputPart {
                label: label.to_string(),
                shape: shape.clone(),
                values: p.outputs[r].to_vec(),
            })
            .collect();
        p.write(cx, &temps);
        outline(&mut p);
        p
    }

    /// The identifier of symbol `s`.
    pub(crate) fn sym_name<'a>(&'a self, cx: &'a Ctx, s: SymId) -> &'a str {
        self.symbols
            .get(&s)
            .map(String::as_str)
            .unwrap_or_else(|| cx.sym_name(s))
    }

    fn var(&mut self, name: String) -> Var {
        self.vars.push(name);
        self.vars.len() - 1
    }

    fn sym_var(&mut self, cx: &Ctx, s: SymId) -> Var {
        if let Some(&v) = self.sym_vars.get(&s) {
            return v;
        }
        let v = self.var(self.sym_name(cx, s).to_string());
        self.sym_vars.insert(s, v);
        v
    }

    fn push(&mut self, kind: StmtKind, defs: Vec<Var>, uses: Vec<Var>) {
        self.body.push(Item::Stmt(self.stmts.len()));
        self.stmts.push(Stmt { kind, defs, uses });
    }

    /// The variables `id` reads when written with the temporaries bound so
    /// far (`top`: its own operation written out even if it is one).
    fn uses(&self, cx: &Ctx, id: Id, top: bool) -> Vec<Var> {
        let mut out = Vec::new();
        let mut seen_vars = HashSet::new();
        let mut seen: HashSet<Id> = HashSet::new();
        let mut stack = vec![(id, top)];
        while let Some((id, top)) = stack.pop() {
            if !top {
                if let Some(&v) = self.temp_vars.get(&id) {
                    if seen_vars.insert(v) {
                        out.push(v);
                    }
                    continue;
                }
            }
            if !seen.insert(id) {
                continue;
            }
            match cx.node(id) {
                Node::Sym(s) => {
                    if let Some(&v) = self.sym_vars.get(s) {
                        if seen_vars.insert(v) {
                            out.push(v);
                        }
                    }
                }
                n => stack.extend(n.children().iter().rev().map(|&c| (c, false))),
            }
        }
        out
    }

    /// Steps 3 of the pipeline: the inputs, the statements and sections.
    fn write(&mut self, cx: &Ctx, temps: &[Vec<String>]) {
        let k = self.kernel;
        // which symbols are used at all (after pruning: bindings nothing
        // uses are not written)
        let mut roots: Vec<Id> = k.exprs.clone();
        for (_, prog) in &self.lowered.stages {
            roots.extend(prog.outputs.iter().copied());
        }
        let used: HashSet<SymId> = cx.free_symbols(&roots).into_iter().collect();
        self.body
            .push(Item::Section(Section::new(SectionKind::Inputs, "inputs")));
        for (ai, a) in k.args.iter().enumerate() {
            match a {
                Arg::Array { syms, .. } => {
                    let entries: Vec<Option<Var>> = syms
                        .iter()
                        .map(|&s| used.contains(&s).then(|| self.sym_var(cx, s)))
                        .collect();
                    let any = entries.iter().any(Option::is_some);
                    if any {
                        let defs = entries.iter().flatten().copied().collect();
                        self.push(StmtKind::Unpack { arg: ai }, defs, Vec::new());
                    }
                    self.inputs.push(Input { used: any, entries });
                }
                Arg::Params { fields } => {
                    let mut entries = Vec::new();
                    for (f, s) in fields {
                        if used.contains(s) {
                            let v = self.sym_var(cx, *s);
                            entries.push(Some(v));
                            self.push(StmtKind::Field { field: f.clone() }, vec![v], Vec::new());
                        } else {
                            entries.push(None);
                        }
                    }
                    let any = entries.iter().any(Option::is_some);
                    self.inputs.push(Input { used: any, entries });
                }
            }
        }
        let bound: Vec<SymId> = self.lowered.stages.iter().flat_map(|s| s.0.iter().copied()).collect();
        for b in bound {
            self.sym_var(cx, b);
        }
        let coords: Vec<&str> = match k.args.first() {
            Some(Arg::Array { name, syms, .. }) if name == "q" => syms.iter().map(|&s| cx.sym_name(s)).collect(),
            _ => Vec::new(),
        };
        let n_stages = self.lowered.stages.len();
        let mut group: Option<String> = None;
        for si in 0..n_stages {
            let role = self.lowered.stages[si]
                .0
                .first()
                .and_then(|&b| Role::of(cx.sym_name(b)));
            let title = role
                .as_ref()
                .map_or_else(|| "intermediates".to_string(), |r| r.title(&coords));
            if group.as_ref() != Some(&title) {
                self.body
                    .push(Item::Section(Section::new(SectionKind::Stage(role), &title)));
                group = Some(title);
            }
            self.temps(cx, si, &temps[si]);
            let bindings = self.lowered.stages[si].0.clone();
            for (i, b) in bindings.into_iter().enumerate() {
                let value = self.lowered.stages[si].1.outputs[i];
                let uses = self.uses(cx, value, false);
                let def = self.sym_vars[&b];
                self.push(StmtKind::Bind { sym: b, value }, vec![def], uses);
            }
        }
        if n_stages > 0 {
            self.body
                .push(Item::Section(Section::new(SectionKind::Outputs, "outputs")));
        } else if !self.lowered.outputs.temps.is_empty() {
            let s = Section::new(SectionKind::Intermediates, "intermediates");
            self.body.push(Item::Section(s));
        }
        self.temps(cx, n_stages, &temps[n_stages]);
        if n_stages == 0 {
            self.body
                .push(Item::Section(Section::new(SectionKind::Outputs, "outputs")));
        }
        let mut uses = Vec::new();
        for &o in &self.outputs {
            for v in self.uses(cx, o, false) {
                if !uses.contains(&v) {
                    uses.push(v);
                }
            }
        }
        self.output_uses = uses;
    }

    /// The temporaries of program `pi` (a stage, or the outputs), in the
    /// order they are written: a `sin x`/`cos x` pair at the first of the
    /// two, by one statement.
    fn temps(&mut self, cx: &Ctx, pi: usize, names: &[String]) {
        let prog = if pi < self.lowered.stages.len() {
            &self.lowered.stages[pi].1
        } else {
            &self.lowered.outputs
        };
        let order = written_order(prog);
        let temps = prog.temps.clone();
        let mut pair: HashMap<usize, (usize, usize)> = HashMap::new();
        for (&si, &ci) in &prog.sincos {
            pair.insert(si, (si, ci));
            pair.insert(ci, (si, ci));
        }
        let mut done: HashSet<usize> = HashSet::new();
        for i in order {
            if !done.insert(i) || self.temp_vars.contains_key(&temps[i]) {
                continue;
            }
            if let Some(&(si, ci)) = pair.get(&i) {
                done.extend([si, ci]);
                let arg = match cx.node(temps[si]) {
                    Node::Sin(x) => *x,
                    _ => unreachable!("sincos pairs start at a sin temporary"),
                };
                let uses = self.uses(cx, arg, false);
                let (s, c) = (self.var(names[si].clone()), self.var(names[ci].clone()));
                self.temp_vars.insert(temps[si], s);
                self.temp_vars.insert(temps[ci], c);
                let kind = StmtKind::SinCos {
                    sin: temps[si],
                    cos: temps[ci],
                    arg,
                };
                self.push(kind, vec![s, c], uses);
            } else {
                let uses = self.uses(cx, temps[i], true);
                let v = self.var(names[i].clone());
                self.temp_vars.insert(temps[i], v);
                self.push(StmtKind::Temp { id: temps[i] }, vec![v], uses);
            }
        }
    }

    /// The number of statements the body writes (calls and packing
    /// included): what decides whether it gets section comments.
    pub(crate) fn statements(&self) -> usize {
        self.body.iter().filter(|i| !matches!(i, Item::Section(_))).count()
    }
}
