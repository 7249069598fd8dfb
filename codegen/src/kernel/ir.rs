//! The kernel IR: one generated function, described independently of the
//! target language — its arguments, its output shape, the expressions it
//! computes (row-major), optionally staged (see [`Stage`]) — and its
//! lowering to straight-line programs.

use super::choice::Report;
use super::staged::Staged;
use crate::sym::{Ctx, Id, OpCount, Program, SymId};
use std::collections::HashSet;

/// An argument of a generated function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Arg {
    /// A fixed-size array of scalars bound to symbols, e.g. `q: &[f64; 3]`.
    Array {
        /// The argument name.
        name: String,
        /// What it holds, in words.
        doc: String,
        /// The symbols bound to its entries, in order.
        syms: Vec<SymId>,
    },
    /// The runtime-parameter struct `p: &Params` (fields bound to symbols).
    Params {
        /// Each field name and its symbol.
        fields: Vec<(String, SymId)>,
    },
}

/// The output shape.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One value.
    Scalar,
    /// A vector of n values.
    Vector(usize),
    /// rows x cols, row-major `[[T; cols]; rows]`.
    Matrix(usize, usize),
    /// A condition, returned as `bool`: its one value is 1 where the
    /// condition holds and 0 where it does not (1/2 exactly at a
    /// threshold, which counts as not holding); the condition is
    /// `value > 1/2`.
    Flag,
    /// A tuple of named parts (each a scalar, vector or matrix), returned
    /// as `(part0, part1, ...)`; the kernel's expressions are the parts'
    /// row-major values one after the other.
    Tuple(Vec<Part>),
}

/// One part of a [`Shape::Tuple`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    /// Its name in the equation listing (`D`, `Cqd`, ...).
    pub label: String,
    /// Its shape (not a tuple).
    pub shape: Shape,
}

impl Shape {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Shape::Scalar | Shape::Flag => 1,
            Shape::Vector(n) => *n,
            Shape::Matrix(r, c) => r * c,
            Shape::Tuple(parts) => parts.iter().map(|p| p.shape.len()).sum(),
        }
    }

    /// Whether it holds no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parts and the range of the kernel's values each holds: a tuple's
    /// parts, else the shape itself labelled `label`.
    pub fn parts<'a>(&'a self, label: &'a str) -> Vec<(&'a str, &'a Shape, std::ops::Range<usize>)> {
        let whole = [(label, self)];
        let parts: Vec<(&str, &Shape)> = match self {
            Shape::Tuple(parts) => parts.iter().map(|p| (p.label.as_str(), &p.shape)).collect(),
            _ => whole.to_vec(),
        };
        let mut at = 0;
        parts
            .into_iter()
            .map(|(l, s)| {
                let r = at..at + s.len();
                at = r.end;
                (l, s, r)
            })
            .collect()
    }
}

/// An intermediate stage: symbols bound to expressions, computed before
/// the outputs. Later stages and the outputs treat the bound symbols as
/// opaque, which keeps e.g. a factorisation from re-expanding the mass
/// matrix entries it is built from.
#[derive(Clone, Debug)]
pub struct Stage {
    /// The symbols bound in this stage and their expressions, in order.
    pub bindings: Vec<(SymId, Id)>,
}

#[derive(Clone, Debug)]
/// One generated function, independent of the target language.
pub struct Kernel {
    /// Function name (snake_case).
    pub name: String,
    /// First doc line.
    pub summary: String,
    /// Further doc paragraphs (maths, units, shapes).
    pub doc: Vec<String>,
    /// Its arguments, in order.
    pub args: Vec<Arg>,
    /// Its output shape.
    pub shape: Shape,
    /// Output names for the equation listing, e.g. `T[0][3]`.
    pub label: String,
    /// The intermediate stages, computed before the outputs.
    pub stages: Vec<Stage>,
    /// Row-major output expressions, `shape.len()` of them.
    pub exprs: Vec<Id>,
    /// The formulation choices that decided this kernel's body (what
    /// `modelc stats` reports); their text is also in `doc`.
    pub forms: Vec<Report>,
}

/// A kernel lowered to straight-line programs, one per stage plus the outputs.
pub struct Lowered {
    /// (bindings, program computing their values) per stage.
    pub stages: Vec<(Vec<SymId>, Program)>,
    /// The program computing the outputs.
    pub outputs: Program,
}

impl Lowered {
    /// Operation counts after CSE, all programs included.
    pub fn op_count(&self, cx: &Ctx) -> OpCount {
        let mut c = OpCount::default();
        for (_, p) in &self.stages {
            c += p.op_count(cx);
        }
        c += self.outputs.op_count(cx);
        c
    }
}

impl Kernel {
    /// Lower to straight-line programs (see [`lower`]).
    pub fn lower(&self, cx: &Ctx) -> Lowered {
        lower(cx, &self.stages, &self.exprs)
    }

    /// Operation counts after CSE, all stages included.
    pub fn op_count(&self, cx: &Ctx) -> OpCount {
        count(cx, &self.stages, &self.exprs)
    }

    /// Compute the factor and term pairs that the kernel's products and
    /// sums share once (see [`share_pairs`]).
    pub(crate) fn share_pairs(&mut self, cx: &mut Ctx) {
        let (stages, exprs) = share_pairs(cx, &self.stages, &self.exprs);
        self.stages = stages;
        self.exprs = exprs;
    }

    /// Operation counts with no sharing at all (every output written out).
    pub fn tree_count(&self, cx: &Ctx) -> OpCount {
        let mut c = OpCount::default();
        for s in &self.stages {
            let ids: Vec<Id> = s.bindings.iter().map(|b| b.1).collect();
            c += OpCount::tree(cx, &ids);
        }
        c += OpCount::tree(cx, &self.exprs);
        c
    }

    /// Evaluate numerically (f64) through the staged programs.
    pub fn eval(&self, cx: &Ctx, env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
        eval_stages(cx, &self.stages, &self.exprs, env)
    }
}

#[cfg(test)]
impl Kernel {
    /// A kernel `k` of the coordinates `q` computing the vector `exprs`
    /// after `stages` (for tests).
    pub(crate) fn of_coordinates(q: Vec<SymId>, stages: Vec<Stage>, exprs: Vec<Id>) -> Kernel {
        Kernel {
            name: "k".into(),
            summary: "A kernel.".into(),
            doc: vec![],
            args: vec![Arg::Array {
                name: "q".into(),
                doc: "coordinates".into(),
                syms: q,
            }],
            shape: Shape::Vector(exprs.len()),
            label: "y".into(),
            stages,
            exprs,
            forms: vec![],
        }
    }
}

/// Evaluate `exprs` numerically (f64) after binding each stage in turn.
pub(crate) fn eval_stages(cx: &Ctx, stages: &[Stage], exprs: &[Id], env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
    let mut bound: Vec<(SymId, f64)> = Vec::new();
    for s in stages {
        let ids: Vec<Id> = s.bindings.iter().map(|b| b.1).collect();
        let vals = cx.eval_many(&ids, &|sym| lookup(&bound, env, sym));
        bound.extend(s.bindings.iter().map(|b| b.0).zip(vals));
    }
    let look = |sym: SymId| lookup(&bound, env, sym);
    cx.eval_many(exprs, &look)
}

/// Lower staged values to straight-line programs: bindings nothing uses
/// are dropped (walking the stages backwards), and temporaries of earlier
/// stages stay in scope, so later stages reuse them (cross-stage CSE).
pub(crate) fn lower(cx: &Ctx, stages: &[Stage], exprs: &[Id]) -> Lowered {
    let (kept, groups) = program_groups(cx, stages, exprs);
    let mut programs = Program::build_chain(cx, &groups);
    let outputs = programs.pop().expect("the outputs' program");
    Lowered {
        stages: kept
            .iter()
            .map(|s| s.iter().map(|b| b.0).collect())
            .zip(programs)
            .collect(),
        outputs,
    }
}

/// The operations after CSE of [`lower`]'s programs, without building them.
pub(crate) fn count(cx: &Ctx, stages: &[Stage], exprs: &[Id]) -> OpCount {
    Program::count_chain(cx, &program_groups(cx, stages, exprs).1)
}

/// The bindings of one stage, in order.
type Bindings = Vec<(SymId, Id)>;

/// The live bindings of each stage that has any, and the expressions of
/// the programs computing them: one per such stage, then the outputs.
fn program_groups(cx: &Ctx, stages: &[Stage], exprs: &[Id]) -> (Vec<Bindings>, Vec<Vec<Id>>) {
    let kept: Vec<Bindings> = live_bindings(cx, stages, exprs)
        .into_iter()
        .filter(|s| !s.is_empty())
        .collect();
    let mut groups: Vec<Vec<Id>> = kept.iter().map(|s| s.iter().map(|b| b.1).collect()).collect();
    groups.push(exprs.to_vec());
    (kept, groups)
}

/// The stages' bindings something uses, per stage (bindings nothing uses
/// are dropped, walking the stages backwards).
fn live_bindings(cx: &Ctx, stages: &[Stage], exprs: &[Id]) -> Vec<Vec<(SymId, Id)>> {
    let mut live: HashSet<SymId> = cx.free_symbols(exprs).into_iter().collect();
    let mut kept: Vec<Vec<(SymId, Id)>> = vec![Vec::new(); stages.len()];
    for (si, s) in stages.iter().enumerate().rev() {
        for &(sym, e) in &s.bindings {
            if live.contains(&sym) {
                kept[si].push((sym, e));
            }
        }
        let ids: Vec<Id> = kept[si].iter().map(|b| b.1).collect();
        live.extend(cx.free_symbols(&ids));
    }
    kept
}

/// Stages and outputs with the sines and cosines of angle sums taken from
/// those of their parts where that is cheaper ([`Ctx::split_angle_sums`]),
/// then the factor and term pairs their products and
/// sums share computed once ([`Ctx::share_pairs`], kept only when it
/// lowers the count after CSE); the bindings nothing uses are dropped.
/// This is done twice, to the body as given and to the body with every
/// binding whose value (or its negation) an earlier binding holds replaced
/// by that one ([`Staged::merged`] of the one body: global value numbering
/// over the stages), and the cheaper result is kept: the numbering removes
/// recomputed values, but the pairs then shared can differ, and a
/// negation can stand where a factor pair was.
pub(crate) fn share_pairs(cx: &mut Ctx, stages: &[Stage], exprs: &[Id]) -> (Vec<Stage>, Vec<Id>) {
    let numbered = Staged::merged(
        cx,
        &[Staged {
            stages: stages.to_vec(),
            values: exprs.to_vec(),
        }],
    );
    let same = numbered.values == exprs
        && numbered.stages.len() == stages.len()
        && numbered
            .stages
            .iter()
            .zip(stages)
            .all(|(a, b)| a.bindings == b.bindings);
    let with = share_pairs_of(cx, &numbered.stages, &numbered.values);
    if same {
        return with;
    }
    let plain = share_pairs_of(cx, stages, exprs);
    let cost = |cx: &Ctx, r: &(Vec<Stage>, Vec<Id>)| count(cx, &r.0, &r.1).cost_in(cx);
    if cost(cx, &with) < cost(cx, &plain) {
        with
    } else {
        plain
    }
}

fn share_pairs_of(cx: &mut Ctx, stages: &[Stage], exprs: &[Id]) -> (Vec<Stage>, Vec<Id>) {
    let (kept, groups) = program_groups(cx, stages, exprs);
    let groups = cx.split_angle_sums(&groups);
    let mut shared = cx.share_pairs(&groups);
    let exprs = shared.pop().unwrap_or_default();
    let stages = kept
        .iter()
        .zip(shared)
        .map(|(s, ids)| Stage {
            bindings: s.iter().map(|b| b.0).zip(ids).collect(),
        })
        .collect();
    (stages, exprs)
}

/// A stage-bound value, else the caller's environment.
fn lookup(bound: &[(SymId, f64)], env: &dyn Fn(SymId) -> f64, sym: SymId) -> f64 {
    bound
        .iter()
        .find(|b| b.0 == sym)
        .map(|b| b.1)
        .unwrap_or_else(|| env(sym))
}
