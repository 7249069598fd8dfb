//! Operation counts of expressions and programs.
//!
//! Counting follows how the emitters print code: a sum of k terms costs
//! k-1 additions (a negative term is a subtraction); a product with k
//! numerator factors (a coefficient other than +-1 counts as one) costs
//! k-1 multiplications, plus one division when there are denominator
//! factors (multiplied together first); `x^n` costs n-1 multiplications.
//!
//! Operations are not equally expensive, so formulation choices compare a
//! weighted [`OpCount::cost`] ([`CostModel`]), not the plain count: a
//! call into `libm` for a sine, cosine or both at once (`sincos`) runs
//! about 70–100 instructions, a division or a square root one instruction
//! of 13–20 cycles' latency, an addition or multiplication one of 3–4.

use super::arena::{Ctx, Id, Node};
use std::collections::HashMap;
use std::ops::AddAssign;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
/// Arithmetic operations of an expression set or program, by kind.
pub struct OpCount {
    /// Additions and subtractions.
    pub add: u64,
    /// Multiplications (negations included).
    pub mul: u64,
    /// Divisions (reciprocals).
    pub div: u64,
    /// sin, cos and atan2 calls.
    pub trig: u64,
    /// Square roots.
    pub sqrt: u64,
    /// Guarded special functions (removable-singularity family).
    pub special: u64,
    /// `sin x`, `cos x` pairs of one argument that one `sincos` call
    /// computes (both are also in `trig`).
    pub sincos: u64,
    /// Unary negations the emitted code evaluates (`-a * b` where no
    /// subtraction absorbs the sign; a negative constant is a literal, not
    /// a negation). Reported beside the count, not in
    /// [`OpCount::total`]: CasADi's generated C counts them as operations.
    pub neg: u64,
}

/// The price of each kind of operation, in additions: what formulation
/// choices minimise ([`OpCount::cost`]).
///
/// The default weights come from instruction counts of the `libm` crate
/// (callgrind, x86-64, arguments in [-3, 3]): `sin` 72 instructions per
/// call, `cos` 75, `atan2` 104, `sincos` 97 (`sincosf` 53); an addition or
/// a multiplication of the generated code is one instruction plus its share
/// of loads and stores, and every call spills the live floating-point
/// registers (all are caller-saved). A lone `sin`, `cos` or `atan2` is
/// priced at 30 additions, a `sincos` at 40, a division or square root
/// (one instruction of 13–20 cycles' latency against 3–4) at 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CostModel {
    /// An addition or subtraction.
    pub add: u64,
    /// A multiplication.
    pub mul: u64,
    /// A division.
    pub div: u64,
    /// A square root.
    pub sqrt: u64,
    /// A call for one sine, cosine or `atan2`.
    pub call: u64,
    /// A call for the sine and cosine of one argument (`sincos`).
    pub sincos: u64,
    /// A guarded special function (a call with a branch).
    pub special: u64,
}

impl Default for CostModel {
    fn default() -> CostModel {
        CostModel {
            add: 1,
            mul: 1,
            div: 4,
            sqrt: 4,
            call: 30,
            sincos: 40,
            special: 50,
        }
    }
}

impl AddAssign for OpCount {
    fn add_assign(&mut self, o: OpCount) {
        self.add = self.add.saturating_add(o.add);
        self.mul = self.mul.saturating_add(o.mul);
        self.div = self.div.saturating_add(o.div);
        self.trig = self.trig.saturating_add(o.trig);
        self.sqrt = self.sqrt.saturating_add(o.sqrt);
        self.special = self.special.saturating_add(o.special);
        self.sincos = self.sincos.saturating_add(o.sincos);
        self.neg = self.neg.saturating_add(o.neg);
    }
}

impl std::fmt::Display for OpCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ops: {} add, {} mul, {} div, {} trig, {} sqrt",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.trig,
            self.sqrt
        )?;
        if self.special > 0 {
            write!(f, ", {} special", self.special)?;
        }
        Ok(())
    }
}

/// Whether `t` is a product with coefficient exactly -1, printed `-a * b`.
fn unit_negative(ctx: &Ctx, t: Id) -> bool {
    matches!(ctx.node(t), Node::Mul(_)) && ctx.coefficient(t).is_minus_one()
}

impl OpCount {
    /// All operations (special functions included).
    pub fn total(&self) -> u64 {
        self.add + self.mul + self.div + self.trig + self.sqrt + self.special
    }

    /// The count as kernel docs give it, e.g. "80 (23 add, 45 mul, 0 div,
    /// 12 trig in 6 libm calls, 0 sqrt), and 3 negations" (a sin/cos pair
    /// of one argument is one `sincos` call; negations beside the total,
    /// as CasADi's generated C counts them).
    pub fn sentence(&self) -> String {
        let special = if self.special > 0 {
            format!(", {} special", self.special)
        } else {
            String::new()
        };
        let plural = |n: u64| if n == 1 { "" } else { "s" };
        let calls = if self.sincos > 0 {
            format!(" in {} call{}", self.calls(), plural(self.calls()))
        } else {
            String::new()
        };
        let neg = match self.neg {
            0 => String::new(),
            n => format!(", and {n} negation{}", plural(n)),
        };
        format!(
            "{} ({} add, {} mul, {} div, {} trig{calls}, {} sqrt{special}){neg}",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.trig,
            self.sqrt
        )
    }

    /// Calls into `libm` for trigonometric functions: one per `sin`,
    /// `cos` or `atan2`, one per `sin`/`cos` pair of one argument.
    pub fn calls(&self) -> u64 {
        self.trig.saturating_sub(self.sincos)
    }

    /// The weighted cost under the default [`CostModel`].
    pub fn cost(&self) -> u64 {
        self.cost_with(&CostModel::default())
    }

    /// The weighted cost under `m`.
    pub fn cost_with(&self, m: &CostModel) -> u64 {
        let lone = self.trig.saturating_sub(2 * self.sincos);
        self.add * m.add
            + self.mul * m.mul
            + self.div * m.div
            + self.sqrt * m.sqrt
            + lone * m.call
            + self.sincos * m.sincos
            + self.special * m.special
    }

    /// The cost of computing one node's own operation, its children given.
    fn own(ctx: &Ctx, id: Id) -> OpCount {
        let mut c = OpCount::default();
        match ctx.node(id) {
            Node::Num(_) | Node::Pi | Node::Sym(_) => {}
            Node::Add(ch) => c.add = ch.len() as u64 - 1,
            Node::Mul(ch) => {
                let mut numer = 0u64;
                let mut denom = 0u64;
                for &f in ch.iter() {
                    match ctx.node(f) {
                        Node::Num(n) if n.is_one() || n.is_minus_one() => {}
                        Node::Pow(_, e) if *e < 0 => denom += 1,
                        _ => numer += 1,
                    }
                }
                c.mul = numer.saturating_sub(1) + denom.saturating_sub(1);
                if denom > 0 {
                    c.div = 1;
                }
                if numer == 0 && denom == 0 {
                    c.add = 1; // a bare negation
                }
            }
            Node::Pow(_, e) => {
                c.mul = e.unsigned_abs() as u64 - 1;
                if *e < 0 {
                    c.div = 1;
                }
            }
            Node::Sin(_) | Node::Cos(_) | Node::Atan2(_) => c.trig = 1,
            Node::Sqrt(_) => c.sqrt = 1,
            Node::Fn(..) => c.special = 1,
        }
        c
    }

    /// Cost of evaluating `id` as a statement of a program (a temporary's
    /// definition or an output), treating nodes for which `is_leaf` holds
    /// as already computed: [`OpCount::inline`] and the negation of a
    /// product that is the whole statement.
    pub fn statement(ctx: &Ctx, id: Id, is_leaf: &dyn Fn(Id) -> bool) -> OpCount {
        let mut c = OpCount::inline(ctx, id, is_leaf);
        if unit_negative(ctx, id) {
            c.neg += 1;
        }
        c
    }

    /// Cost of evaluating `id` as an inlined tree, treating nodes for which
    /// `is_leaf` holds as already computed.
    pub fn inline(ctx: &Ctx, id: Id, is_leaf: &dyn Fn(Id) -> bool) -> OpCount {
        let mut c = OpCount::own(ctx, id);
        let parent_is_sum = matches!(ctx.node(id), Node::Add(_));
        if let Node::Add(terms) = ctx.node(id) {
            // a sum starts with a positive term where it has one (`b - a`);
            // with none, its first term's sign is a negation unless the
            // term's coefficient is a literal other than -1
            let negative = |t: Id| !is_leaf(t) && ctx.coefficient(t).is_negative();
            let first = terms.iter().copied().find(|&t| ctx.as_num(t).is_none());
            if terms.iter().all(|&t| negative(t)) && first.is_some_and(|t| !is_leaf(t) && unit_negative(ctx, t)) {
                c.neg += 1;
            }
        }
        ctx.node(id).for_each_child(|ch| {
            // a product with coefficient -1 anywhere but in a sum is `-a * b`
            if !parent_is_sum && !is_leaf(ch) && unit_negative(ctx, ch) {
                c.neg += 1;
            }
            // a negative-exponent factor inside a product is a denominator:
            // its reciprocal is not a separate division
            let sub = if is_leaf(ch) {
                OpCount::default()
            } else {
                let mut s = OpCount::inline(ctx, ch, is_leaf);
                if matches!(ctx.node(id), Node::Mul(_)) {
                    if let Node::Pow(_, e) = ctx.node(ch) {
                        if *e < 0 {
                            s.div -= 1;
                        }
                    }
                }
                s
            };
            c += sub;
        });
        c
    }

    /// Cost of evaluating `roots` as trees with no sharing at all (the size
    /// of the expressions written out): the "before CSE" figure.
    pub fn tree(ctx: &Ctx, roots: &[Id]) -> OpCount {
        let mut memo: HashMap<Id, OpCount> = HashMap::new();
        let mut total = OpCount::default();
        for id in ctx.reachable(roots) {
            let mut c = OpCount::own(ctx, id);
            ctx.node(id).for_each_child(|ch| {
                let mut s = memo[&ch];
                if matches!(ctx.node(id), Node::Mul(_)) {
                    if let Node::Pow(_, e) = ctx.node(ch) {
                        if *e < 0 {
                            s.div = s.div.saturating_sub(1);
                        }
                    }
                }
                c += s;
            });
            memo.insert(id, c);
        }
        for r in roots {
            total += memo[r];
        }
        total
    }

    /// Cost of the DAG with every distinct node computed once (an upper
    /// bound on what CSE achieves; equal to it up to emission details).
    pub fn dag(ctx: &Ctx, roots: &[Id]) -> OpCount {
        let mut total = OpCount::default();
        for id in ctx.reachable(roots) {
            total += OpCount::own(ctx, id);
        }
        total
    }
}
