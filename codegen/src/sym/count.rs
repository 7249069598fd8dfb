//! Operation counts of expressions and programs.
//!
//! Counting follows how the emitters print code: a sum of k terms costs
//! k-1 additions (a negative term is a subtraction); a product with k
//! numerator factors (a coefficient other than +-1 counts as one) costs
//! k-1 multiplications, plus one division when there are denominator
//! factors (multiplied together first); `x^n` costs n-1 multiplications.
//!
//! Operations are not equally expensive, so formulation choices compare a
//! weighted cost ([`OpCount::cost_in`], under the [`CostModel`] the arena
//! holds), not the plain count: a call into `libm` for a sine, cosine or
//! both at once (`sincos`) runs about 70–100 instructions, a division or a
//! square root one instruction of 13–20 cycles' latency, an addition or
//! multiplication one of 3–4.

use super::arena::{Ctx, Id, Node};
use std::collections::HashMap;
use std::fmt;
use std::ops::AddAssign;
use std::str::FromStr;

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
/// choices and the rewrites kept only when they lower the cost minimise
/// ([`OpCount::cost_with`]). A derivation weighs by the model its arena
/// holds ([`Ctx::set_cost_model`], [`OpCount::cost_in`]); build scripts set
/// it with `codegen::Config::cost_model`, the command line with `--cost`.
///
/// The default weights come from instruction counts of the `libm` crate
/// (callgrind, x86-64, arguments in [-3, 3]): `sin` 72 instructions per
/// call, `cos` 75, `atan2` 104, `sincos` 97 (`sincosf` 53); an addition or
/// a multiplication of the generated code is one instruction plus its share
/// of loads and stores, and every call spills the live floating-point
/// registers (all are caller-saved). A lone `sin`, `cos` or `atan2` is
/// priced at 30 additions, a `sincos` at 40, a division or square root
/// (one instruction of 13–20 cycles' latency against 3–4) at 4, a guarded
/// special function (a call with a branch) at 50: `add=1, mul=1, div=4,
/// sqrt=4, call=30, sincos=40, special=50`, the form [`fmt::Display`]
/// writes and [`str::parse`] reads (see [`CostModel::from_str`]). A target
/// whose divisions, square roots or calls cost otherwise (a Cortex-M4F
/// without a double-precision unit, a CORDIC sine) may weigh them so.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CostModel {
    /// An addition or subtraction (default 1).
    pub add: u64,
    /// A multiplication (default 1).
    pub mul: u64,
    /// A division (default 4).
    pub div: u64,
    /// A square root (default 4).
    pub sqrt: u64,
    /// A call for one sine, cosine or `atan2` (default 30).
    pub call: u64,
    /// A call for the sine and cosine of one argument, `sincos` (default 40).
    pub sincos: u64,
    /// A guarded special function, a call with a branch (default 50).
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

impl CostModel {
    /// The largest weight [`CostModel::from_str`] accepts: every cost stays
    /// far from `u64::MAX` (the sums saturate anyway).
    pub const MAX_WEIGHT: u64 = 1_000_000;

    /// The weights by name, in the order [`fmt::Display`] writes them.
    fn weights(&self) -> [(&'static str, u64); 7] {
        [
            ("add", self.add),
            ("mul", self.mul),
            ("div", self.div),
            ("sqrt", self.sqrt),
            ("call", self.call),
            ("sincos", self.sincos),
            ("special", self.special),
        ]
    }

    fn weight_mut(&mut self, name: &str) -> Option<&mut u64> {
        Some(match name {
            "add" => &mut self.add,
            "mul" => &mut self.mul,
            "div" => &mut self.div,
            "sqrt" => &mut self.sqrt,
            "call" => &mut self.call,
            "sincos" => &mut self.sincos,
            "special" => &mut self.special,
            _ => return None,
        })
    }
}

/// `add=1, mul=1, div=4, sqrt=4, call=30, sincos=40, special=50`: every
/// weight, by name.
impl fmt::Display for CostModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w: Vec<String> = self.weights().iter().map(|(n, v)| format!("{n}={v}")).collect();
        f.write_str(&w.join(", "))
    }
}

/// Why a text is not a [`CostModel`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CostModelError(String);

impl fmt::Display for CostModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CostModelError {}

impl FromStr for CostModel {
    type Err = CostModelError;

    /// The default model with the weights `text` names changed:
    /// comma-separated `name=weight` pairs (spaces around them ignored),
    /// e.g. `sincos=35, div=10`, a name one of `add`, `mul`, `div`, `sqrt`,
    /// `call` (a lone `sin`, `cos` or `atan2`), `sincos` and `special`, a
    /// weight a whole number from 0 to [`CostModel::MAX_WEIGHT`]. A name
    /// given twice, an unknown name or a weight that is not such a number
    /// is an error saying which; an empty text is the default model.
    fn from_str(text: &str) -> Result<CostModel, CostModelError> {
        let mut m = CostModel::default();
        let mut seen: Vec<&str> = Vec::new();
        let names = || {
            CostModel::default()
                .weights()
                .iter()
                .map(|(n, _)| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        for pair in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((name, value)) = pair.split_once('=') else {
                return Err(CostModelError(format!(
                    "`{pair}` is not `name=weight` (e.g. `sincos=35`)"
                )));
            };
            let (name, value) = (name.trim(), value.trim());
            if seen.contains(&name) {
                return Err(CostModelError(format!("the weight `{name}` is given twice")));
            }
            let Some(w) = m.weight_mut(name) else {
                return Err(CostModelError(format!(
                    "`{name}` is not a weight of the cost model; the weights are {}",
                    names()
                )));
            };
            match value.parse::<u64>() {
                Ok(v) if v <= CostModel::MAX_WEIGHT => *w = v,
                _ => {
                    return Err(CostModelError(format!(
                        "`{name}={value}`: a weight is a whole number from 0 to {}",
                        CostModel::MAX_WEIGHT
                    )))
                }
            }
            seen.push(name);
        }
        Ok(m)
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

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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

    /// The weighted cost under the default [`CostModel`] (a derivation
    /// weighs by its arena's model: [`OpCount::cost_in`]).
    pub fn cost(&self) -> u64 {
        self.cost_with(&CostModel::default())
    }

    /// The weighted cost under the model `cx` holds ([`Ctx::cost_model`]):
    /// what formulation choices and cost-lowering rewrites compare.
    pub fn cost_in(&self, cx: &Ctx) -> u64 {
        self.cost_with(cx.cost_model())
    }

    /// The weighted cost under `m` (saturating: any weights are safe).
    pub fn cost_with(&self, m: &CostModel) -> u64 {
        let lone = self.trig.saturating_sub(2 * self.sincos);
        [
            (self.add, m.add),
            (self.mul, m.mul),
            (self.div, m.div),
            (self.sqrt, m.sqrt),
            (lone, m.call),
            (self.sincos, m.sincos),
            (self.special, m.special),
        ]
        .iter()
        .fold(0u64, |acc, &(n, w)| acc.saturating_add(n.saturating_mul(w)))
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

#[cfg(test)]
mod tests {
    use super::{CostModel, OpCount};

    #[test]
    fn a_cost_model_reads_what_it_writes_and_says_what_is_wrong() {
        let d = CostModel::default();
        assert_eq!(
            d.to_string(),
            "add=1, mul=1, div=4, sqrt=4, call=30, sincos=40, special=50"
        );
        assert_eq!(d.to_string().parse::<CostModel>(), Ok(d));
        assert_eq!("".parse::<CostModel>(), Ok(d));
        let m: CostModel = " sincos = 35, div=10 ,".parse().unwrap();
        assert_eq!(
            m,
            CostModel {
                sincos: 35,
                div: 10,
                ..d
            }
        );
        let err = |s: &str| s.parse::<CostModel>().unwrap_err().to_string();
        assert_eq!(err("div=x"), "`div=x`: a weight is a whole number from 0 to 1000000");
        assert_eq!(
            err("div=1.5"),
            "`div=1.5`: a weight is a whole number from 0 to 1000000"
        );
        assert_eq!(
            err("div=1000001"),
            "`div=1000001`: a weight is a whole number from 0 to 1000000"
        );
        assert!(err("cos=1").starts_with("`cos` is not a weight of the cost model; the weights are `add`, "));
        assert_eq!(err("add=1,add=2"), "the weight `add` is given twice");
        assert_eq!(err("add"), "`add` is not `name=weight` (e.g. `sincos=35`)");
    }

    #[test]
    fn the_cost_weighs_each_kind_and_saturates() {
        // 2 lone calls and one sincos pair among 4 trig
        let c = OpCount {
            add: 3,
            mul: 5,
            div: 1,
            trig: 4,
            sqrt: 1,
            special: 1,
            sincos: 1,
            neg: 7,
        };
        assert_eq!(c.cost(), 3 + 5 + 4 + 4 + 2 * 30 + 40 + 50);
        let dear = CostModel {
            call: CostModel::MAX_WEIGHT,
            ..CostModel::default()
        };
        assert_eq!(c.cost_with(&dear), 3 + 5 + 4 + 4 + 2 * CostModel::MAX_WEIGHT + 40 + 50);
        let huge = OpCount {
            mul: u64::MAX / 2,
            add: u64::MAX / 2,
            ..OpCount::default()
        };
        assert_eq!(
            huge.cost_with(&CostModel {
                mul: 3,
                ..CostModel::default()
            }),
            u64::MAX
        );
    }
}
