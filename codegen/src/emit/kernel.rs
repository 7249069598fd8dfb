//! A kernel: one generated function, described independently of the
//! target language — its arguments, its output shape, the expressions it
//! computes (row-major), optionally staged (see [`Stage`]).

use crate::sym::{Ctx, Id, OpCount, Program, SymId};
use std::collections::HashSet;

/// An argument of a generated function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Arg {
    /// A fixed-size array of scalars bound to symbols, e.g. `q: &[f64; 3]`.
    Array {
        name: String,
        doc: String,
        syms: Vec<SymId>,
    },
    /// The runtime-parameter struct `p: &Params` (fields bound to symbols).
    Params { fields: Vec<(String, SymId)> },
}

/// Prefix of the temporaries of stage `si` of `n_stages` (the outputs are
/// stage `n_stages`): `<base>` without stages, `s<k>_<base>` with them
/// (`base` from [`temp_base`], normally `t`).
pub fn stage_prefix(base: &str, si: usize, n_stages: usize) -> String {
    if n_stages == 0 {
        base.into()
    } else {
        format!("s{si}_{base}")
    }
}

/// Whether `name` has the form of a temporary with base `base`
/// (`<base><digits>` or `s<digits>_<base><digits>`).
pub fn is_temporary_name(name: &str, base: &str) -> bool {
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
pub fn temp_base(cx: &Ctx, k: &Kernel) -> &'static str {
    let mut names: Vec<&str> = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { syms, .. } => names.extend(syms.iter().map(|&s| cx.sym_name(s))),
            Arg::Params { fields } => names.extend(fields.iter().map(|f| cx.sym_name(f.1))),
        }
    }
    for st in &k.stages {
        names.extend(st.bindings.iter().map(|b| cx.sym_name(b.0)));
    }
    ["t", "tmp", "tv", "tq", "tz"]
        .into_iter()
        .find(|base| !names.iter().any(|n| is_temporary_name(n, base)))
        .unwrap_or("tmp_")
}

/// The output shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    Vector(usize),
    /// rows x cols, row-major `[[T; cols]; rows]`.
    Matrix(usize, usize),
}

impl Shape {
    pub fn len(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
        }
    }

    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// An intermediate stage: symbols bound to expressions, computed before
/// the outputs. Later stages and the outputs treat the bound symbols as
/// opaque, which keeps e.g. a factorisation from re-expanding the mass
/// matrix entries it is built from.
#[derive(Clone, Debug)]
pub struct Stage {
    pub bindings: Vec<(SymId, Id)>,
}

#[derive(Clone, Debug)]
pub struct Kernel {
    /// Function name (snake_case).
    pub name: String,
    /// First doc line.
    pub summary: String,
    /// Further doc paragraphs (maths, units, shapes).
    pub doc: Vec<String>,
    pub args: Vec<Arg>,
    pub shape: Shape,
    /// Output names for the equation listing, e.g. `T[0][3]`.
    pub label: String,
    pub stages: Vec<Stage>,
    /// Row-major output expressions, `shape.len()` of them.
    pub exprs: Vec<Id>,
}

/// A kernel lowered to straight-line programs, one per stage plus the outputs.
pub struct Lowered {
    /// (bindings, program computing their values) per stage.
    pub stages: Vec<(Vec<SymId>, Program)>,
    pub outputs: Program,
}

impl Kernel {
    pub fn lower(&self, cx: &Ctx) -> Lowered {
        // bindings nothing uses are dropped (walking the stages backwards)
        let mut live: HashSet<SymId> = cx.free_symbols(&self.exprs).into_iter().collect();
        let mut kept: Vec<Vec<(SymId, Id)>> = vec![Vec::new(); self.stages.len()];
        for (si, s) in self.stages.iter().enumerate().rev() {
            for &(sym, e) in &s.bindings {
                if live.contains(&sym) {
                    kept[si].push((sym, e));
                }
            }
            let ids: Vec<Id> = kept[si].iter().map(|b| b.1).collect();
            live.extend(cx.free_symbols(&ids));
        }
        // temporaries of earlier stages stay in scope: later stages reuse them
        let mut known: HashSet<Id> = HashSet::new();
        let mut stages = Vec::with_capacity(self.stages.len());
        for s in &kept {
            if s.is_empty() {
                continue;
            }
            let ids: Vec<Id> = s.iter().map(|b| b.1).collect();
            let prog = Program::build_after(cx, &ids, &known);
            known.extend(prog.temps.iter().copied());
            stages.push((s.iter().map(|b| b.0).collect(), prog));
        }
        Lowered {
            stages,
            outputs: Program::build_after(cx, &self.exprs, &known),
        }
    }

    /// Operation counts after CSE, all stages included.
    pub fn op_count(&self, cx: &Ctx) -> OpCount {
        let l = self.lower(cx);
        let mut c = OpCount::default();
        for (_, p) in &l.stages {
            c += p.op_count(cx);
        }
        c += l.outputs.op_count(cx);
        c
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
        let mut bound: Vec<(SymId, f64)> = Vec::new();
        for s in &self.stages {
            let ids: Vec<Id> = s.bindings.iter().map(|b| b.1).collect();
            let vals = cx.eval_many(&ids, &|sym| lookup(&bound, env, sym));
            bound.extend(s.bindings.iter().map(|b| b.0).zip(vals));
        }
        let look = |sym: SymId| lookup(&bound, env, sym);
        cx.eval_many(&self.exprs, &look)
    }
}

/// A stage-bound value, else the caller's environment.
fn lookup(bound: &[(SymId, f64)], env: &dyn Fn(SymId) -> f64, sym: SymId) -> f64 {
    bound
        .iter()
        .find(|b| b.0 == sym)
        .map(|b| b.1)
        .unwrap_or_else(|| env(sym))
}
