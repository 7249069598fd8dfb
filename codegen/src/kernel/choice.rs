//! Formulation choice: a quantity that can be derived in several equal
//! forms is built in each of them, and the one that costs least after CSE
//! is emitted — decided per kernel by counting, never per model by hand.
//! The cost weighs each operation by its price under the [`CostModel`]
//! the arena holds ([`crate::sym::Ctx::set_cost_model`]; by default a call
//! into `libm` for a sine or cosine is worth 30–40 additions), so a form
//! with a few more multiplications but fewer trigonometric calls wins. The
//! forms are *staged* ones (Newton-Euler passes, the composite-rigid-body
//! algorithm, link-by-link products, forward-mode tangents of staged code)
//! and *symbolic* ones (Lagrangian terms, expanded products); most
//! quantities have one of each, the Coriolis matrix has five.
//!
//! Every candidate is counted as it would be emitted, after CSE and with
//! the factor and term pairs its products and sums share computed once
//! ([`crate::sym::pairs`]) — except a candidate whose count after CSE
//! alone is over [`UNSHARED_RATIO`] times the least count of the
//! candidates listed before it: pair sharing cannot bring it down that
//! far, and sharing the pairs of its long sums costs time that grows with
//! the cube of the chain's length (the expanded Jacobian of an n-link
//! chain with general twists: sums of about 25 n terms), so it is
//! compared, and reported, by its count before pair sharing. A candidate
//! that could not be formed (a symbolic mass matrix over its budget) is
//! listed with the reason.
//!
//! The cheapest candidate wins; of candidates that cost the same, the one
//! listed last (a two-form choice lists its staged form first, so a tie
//! goes to the symbolic one). A [`Choice`] holds the
//! winner and every candidate's count; its [`Report`] is the structured
//! record kernels carry (and `modelc stats` prints), whose
//! [`Display`](std::fmt::Display) is the sentence in the kernel's docs.

use super::staged::Staged;
use crate::sym::{CostModel, Ctx, OpCount};
use std::fmt;

/// How the two forms of a two-form choice are named in docs and reports:
/// (staged, symbolic).
pub(crate) type FormNames = (&'static str, &'static str);

/// The default names: dynamics quantities.
pub(crate) const DYNAMICS_FORMS: FormNames = ("symbolic recursive Newton-Euler passes", "the Lagrangian terms");

/// Why the symbolic form of a quantity was not formed: its mass matrix is
/// too large to differentiate.
pub(crate) const NOT_FORMED: &str = "the symbolic mass matrix being too large to differentiate";

/// Why the symbolic form of a quantity was not formed: its mass matrix
/// itself was over its node budget.
pub(crate) const D_NOT_FORMED: &str = "the symbolic mass matrix being over its node budget";

/// A candidate whose weighted cost after CSE is more than this many times
/// that of a candidate listed before it (after pair sharing) is not
/// pair-shared to be compared: it loses either way. Pair sharing lowered
/// the cost of a form by at most 3.6 times in the shipped models and about
/// 2.9 times in the expanded Jacobians of long chains, and the largest
/// ratio at which a symbolic form of a shipped model is pair-shared is 28.
pub(crate) const UNSHARED_RATIO: u64 = 32;

/// What kind of form a candidate is: the docs say a quantity is computed
/// *by* a staged form and *from* a symbolic one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Staged passes, products or tangents ("computed by").
    Staged,
    /// Symbolic terms or expanded products ("computed from").
    Symbolic,
}

/// How a candidate form was counted, or why it was not formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// As it would be emitted: after CSE, with its angle sums split and
    /// its shared factor and term pairs computed once.
    Emitted(OpCount),
    /// After CSE alone: over 32 times the weighted cost of a candidate
    /// listed before it, so its pairs were not shared (it loses either way).
    Unshared(OpCount),
    /// Not formed, for this reason (e.g. "the symbolic mass matrix being
    /// over its node budget").
    NotFormed(&'static str),
}

/// One candidate form of a quantity and its count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Form {
    /// What the form is, in words.
    pub name: &'static str,
    /// Staged or symbolic.
    pub kind: Kind,
    /// Its count, or why it was not formed.
    pub count: Count,
}

impl Form {
    /// Its operation count (`None`: not formed).
    pub fn ops(&self) -> Option<OpCount> {
        match self.count {
            Count::Emitted(c) | Count::Unshared(c) => Some(c),
            Count::NotFormed(_) => None,
        }
    }
}

/// A form offered to [`Choice::among`]: its name, kind and value, or why
/// it could not be formed.
pub(crate) struct Candidate {
    name: &'static str,
    kind: Kind,
    value: Result<Staged, &'static str>,
}

impl Candidate {
    /// A staged form.
    pub(crate) fn staged(name: &'static str, value: Staged) -> Candidate {
        Candidate {
            name,
            kind: Kind::Staged,
            value: Ok(value),
        }
    }

    /// A symbolic form.
    pub(crate) fn symbolic(name: &'static str, value: Staged) -> Candidate {
        Candidate {
            name,
            kind: Kind::Symbolic,
            value: Ok(value),
        }
    }

    /// A symbolic form that was not formed, because of `why`.
    pub(crate) fn symbolic_not_formed(name: &'static str, why: &'static str) -> Candidate {
        Candidate {
            name,
            kind: Kind::Symbolic,
            value: Err(why),
        }
    }
}

/// A quantity computed in whichever of its candidate forms costs least.
#[derive(Clone, Debug)]
pub(crate) struct Choice {
    /// The emitted form.
    pub value: Staged,
    /// Every candidate, in the order given, with its count.
    pub forms: Vec<Form>,
    /// The index in `forms` of the emitted one.
    pub emitted: usize,
    /// The weights the choice was made by.
    pub cost: CostModel,
}

impl Choice {
    /// The cheapest of `candidates` by weighted cost under the arena's
    /// [`CostModel`], the last listed of the cheapest on a tie. Each is
    /// counted as it is emitted, after CSE with the angle sums split and
    /// the shared factor and term pairs computed once
    /// ([`Staged::shared_op_count`]), in the order given; one whose cost
    /// after CSE alone is over [`UNSHARED_RATIO`] times the least cost of
    /// those before it is counted by that count (and loses). At least one
    /// candidate must be formed.
    pub(crate) fn among(cx: &mut Ctx, candidates: Vec<Candidate>) -> Choice {
        let cost = *cx.cost_model();
        let mut forms = Vec::with_capacity(candidates.len());
        let mut best: Option<(u64, usize, Staged)> = None;
        for (i, c) in candidates.into_iter().enumerate() {
            let st = match c.value {
                Ok(st) => st,
                Err(why) => {
                    forms.push(Form {
                        name: c.name,
                        kind: c.kind,
                        count: Count::NotFormed(why),
                    });
                    continue;
                }
            };
            let count = match &best {
                None => Count::Emitted(st.shared_op_count(cx)),
                Some((least, _, _)) => {
                    let unshared = st.op_count(cx);
                    if unshared.cost_with(&cost) > UNSHARED_RATIO.saturating_mul(*least) {
                        Count::Unshared(unshared)
                    } else {
                        Count::Emitted(st.shared_op_count(cx))
                    }
                }
            };
            let weight = match count {
                Count::Emitted(c) | Count::Unshared(c) => c.cost_with(&cost),
                Count::NotFormed(_) => unreachable!("a formed candidate"),
            };
            forms.push(Form {
                name: c.name,
                kind: c.kind,
                count,
            });
            if best.as_ref().is_none_or(|(least, _, _)| weight <= *least) {
                best = Some((weight, i, st));
            }
        }
        let (_, emitted, value) = best.expect("a formulation choice with no formed candidate");
        Choice {
            value,
            forms,
            emitted,
            cost,
        }
    }

    /// Only the staged form exists, the symbolic one not formed because of `why`.
    pub(crate) fn staged_only_because(cx: &mut Ctx, staged: Staged, why: &'static str) -> Choice {
        Choice::among(
            cx,
            vec![
                Candidate::staged(DYNAMICS_FORMS.0, staged),
                Candidate::symbolic_not_formed(DYNAMICS_FORMS.1, why),
            ],
        )
    }

    /// The cheaper of a staged and a symbolic form ([`Choice::among`] of
    /// the two: the symbolic one on a tie), named [`DYNAMICS_FORMS`]
    /// until [`Choice::named`].
    pub(crate) fn cheaper(cx: &mut Ctx, staged: Staged, symbolic: Staged) -> Choice {
        Choice::among(
            cx,
            vec![
                Candidate::staged(DYNAMICS_FORMS.0, staged),
                Candidate::symbolic(DYNAMICS_FORMS.1, symbolic),
            ],
        )
    }

    /// Rename the two forms of a two-form choice: (staged, symbolic).
    pub(crate) fn named(mut self, staged: &'static str, symbolic: &'static str) -> Choice {
        assert_eq!(
            self.forms.len(),
            2,
            "`named` renames the two forms of a two-form choice"
        );
        self.forms[0].name = staged;
        self.forms[1].name = symbolic;
        self
    }

    /// The emitted form.
    #[cfg(test)]
    pub(crate) fn used(&self) -> &Form {
        &self.forms[self.emitted]
    }

    /// The record of this choice for the part of a kernel called `part`
    /// (e.g. "Computed", "`D` is computed").
    pub(crate) fn report(&self, part: &str) -> Report {
        Report {
            part: part.to_string(),
            forms: self.forms.clone(),
            emitted: self.emitted,
            cost: self.cost,
        }
    }
}

/// The record of one formulation choice in a kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// Which part of the kernel it decided ("Computed", "The bias ... is computed").
    pub part: String,
    /// Every candidate form, in the order they were listed, with its count.
    pub forms: Vec<Form>,
    /// The index in `forms` of the emitted one.
    pub emitted: usize,
    /// The weights the choice was made by.
    pub cost: CostModel,
}

/// The part of a report that covers its whole kernel: the kernel's docs
/// state its operation count once, in their own sentence, so the report's
/// sentence names only the other forms' counts.
pub(crate) const WHOLE: &str = "Computed";

impl Report {
    /// The emitted form.
    pub fn used(&self) -> &Form {
        &self.forms[self.emitted]
    }

    /// Every other candidate, in the order they were listed.
    pub fn others(&self) -> impl Iterator<Item = &Form> {
        self.forms
            .iter()
            .enumerate()
            .filter(move |(i, _)| *i != self.emitted)
            .map(|(_, f)| f)
    }

    /// "a call weighing 30–40 ops": what explains a form with fewer
    /// operations but more calls losing.
    fn call_weight(&self) -> String {
        let (a, b) = (
            self.cost.call.min(self.cost.sincos),
            self.cost.call.max(self.cost.sincos),
        );
        if a == b {
            format!("a call weighing {a} ops")
        } else {
            format!("a call weighing {a}–{b} ops")
        }
    }
}

impl fmt::Display for Report {
    /// The sentence in the kernel's docs: the emitted form, every other
    /// candidate's count (those not formed grouped by the reason) and, for
    /// a part of a kernel (not [`WHOLE`]), the part's count.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = &self.part;
        let used = self.used();
        let ops = used.ops().unwrap_or_default();
        let by = match used.kind {
            Kind::Staged => "by",
            Kind::Symbolic => "from",
        };
        let whole = what == WHOLE;
        let plural = |n: u64| if n == 1 { "" } else { "s" };
        // a formed form with fewer operations lost: it costs more
        let fewer = |o: OpCount| o.total() < ops.total();
        let any_fewer = self.others().any(|o| o.ops().is_some_and(fewer));
        let mut clauses: Vec<String> = Vec::new();
        let mut calls_explain = false;
        // those not formed, by reason, in the order the reasons first come
        let mut reasons: Vec<(&'static str, Vec<&'static str>)> = Vec::new();
        for o in self.others() {
            let b = match o.count {
                Count::NotFormed(why) => {
                    match reasons.iter_mut().find(|r| r.0 == why) {
                        Some(r) => r.1.push(o.name),
                        None => reasons.push((why, vec![o.name])),
                    }
                    continue;
                }
                Count::Emitted(b) | Count::Unshared(b) => b,
            };
            let unshared = matches!(o.count, Count::Unshared(_));
            clauses.push(if !fewer(b) {
                format!(
                    "{} would take {} ops{}",
                    o.name,
                    b.total(),
                    if unshared {
                        " before their shared pairs are computed once"
                    } else {
                        ""
                    }
                )
            } else if b.calls() > ops.calls() {
                // more calls explain the choice: the counts alone would not
                calls_explain = true;
                if whole {
                    format!(
                        "{} would take fewer ops, {}, but {} sin/cos call{}",
                        o.name,
                        b.total(),
                        b.calls(),
                        plural(b.calls())
                    )
                } else {
                    format!(
                        "{} would take {} ops and {} call{}",
                        o.name,
                        b.total(),
                        b.calls(),
                        plural(b.calls())
                    )
                }
            } else {
                format!(
                    "{} would take fewer ops, {}, but weigh {} against {} by the cost model",
                    o.name,
                    b.total(),
                    b.cost_with(&self.cost),
                    ops.cost_with(&self.cost)
                )
            });
        }
        for (why, names) in reasons {
            let names = match names.as_slice() {
                [one] => one.to_string(),
                [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
                [] => unreachable!("a reason has a form"),
            };
            clauses.push(format!("{names} were not formed, {why}"));
        }
        // the part's own count, `"N ops for this part; "`, for a part only
        let own = if whole {
            String::new()
        } else if any_fewer {
            format!(
                "{} ops and {} sin/cos call{} for this part; ",
                ops.total(),
                ops.calls(),
                plural(ops.calls())
            )
        } else {
            format!("{} ops for this part; ", ops.total())
        };
        let weight = if calls_explain {
            format!(", {}", self.call_weight())
        } else {
            String::new()
        };
        write!(f, "{what} {by} {} ({own}{}{weight}).", used.name, clauses.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::Id;

    /// A form whose count is `n` sines (each a lone call) and `m` additions
    /// of `a, b`.
    fn form(cx: &mut Ctx, sines: usize, adds: usize) -> Staged {
        let a = cx.symbol("a");
        let b = cx.symbol("b");
        let (a, b) = (cx.sym_expr(a), cx.sym_expr(b));
        let mut values: Vec<Id> = Vec::new();
        for k in 0..sines {
            let c = cx.int(k as i64 + 2);
            let x = cx.mul(c, a);
            values.push(cx.sin(x));
        }
        for k in 0..adds {
            let c = cx.int(k as i64 + 2);
            let x = cx.mul(c, b);
            let s = cx.add(a, x);
            values.push(s);
        }
        Staged::plain(values)
    }

    /// Three forms: many additions and no calls; a few calls; between.
    fn three(cx: &mut Ctx) -> Vec<Candidate> {
        vec![
            Candidate::staged("adds", form(cx, 0, 40)),
            Candidate::staged("calls", form(cx, 2, 0)),
            Candidate::symbolic("mixed", form(cx, 1, 10)),
        ]
    }

    #[test]
    fn the_cheapest_candidate_under_the_model_wins() {
        let mut cx = Ctx::new();
        let forms = three(&mut cx);
        let c = Choice::among(&mut cx, forms);
        // default: 40 adds and 40 muls (80) against 2 calls and 2 muls (62)
        // against 1 call, 11 muls, 10 adds (51)
        let costs: Vec<u64> = c.forms.iter().map(|f| f.ops().unwrap().cost_with(&c.cost)).collect();
        assert_eq!(c.used().name, "mixed", "{costs:?}");
        assert_eq!(costs[c.emitted], *costs.iter().min().unwrap());
        assert_eq!(c.value.values.len(), 11);
        // every candidate reported, in the order given
        let r = c.report(WHOLE);
        let names: Vec<&str> = r.forms.iter().map(|f| f.name).collect();
        assert_eq!(names, ["adds", "calls", "mixed"]);
        let s = r.to_string();
        assert!(s.starts_with("Computed from mixed ("), "{s}");
        assert!(s.contains("adds would take 80 ops; calls would take "), "{s}");
    }

    #[test]
    fn another_cost_model_changes_the_winner() {
        // calls nearly free: the form of two sines wins
        let mut cx = Ctx::new();
        cx.set_cost_model(CostModel {
            call: 1,
            ..CostModel::default()
        });
        let forms = three(&mut cx);
        let c = Choice::among(&mut cx, forms);
        assert_eq!(c.used().name, "calls");
        assert_eq!(c.report(WHOLE).cost.call, 1);
        // calls very dear: the one without calls
        let mut cx = Ctx::new();
        cx.set_cost_model(CostModel {
            call: 1000,
            ..CostModel::default()
        });
        let forms = three(&mut cx);
        let c = Choice::among(&mut cx, forms);
        assert_eq!(c.used().name, "adds");
        // the others have fewer operations but more calls: said so, with the weight
        let s = c.report(WHOLE).to_string();
        assert!(
            s.contains("calls would take fewer ops, 4, but 2 sin/cos calls; mixed would take fewer ops, 22, but 1 sin/cos call, a call weighing 40–1000 ops)."),
            "{s}"
        );
    }

    #[test]
    fn a_tie_goes_to_the_last_listed_of_the_cheapest() {
        for order in [[0, 1, 2], [2, 1, 0], [1, 2, 0]] {
            let mut cx = Ctx::new();
            // every weight zero: all cost the same
            cx.set_cost_model(CostModel {
                add: 0,
                mul: 0,
                div: 0,
                sqrt: 0,
                call: 0,
                sincos: 0,
                special: 0,
            });
            let mut forms: Vec<Option<Candidate>> = three(&mut cx).into_iter().map(Some).collect();
            let listed: Vec<Candidate> = order.iter().map(|&i| forms[i].take().unwrap()).collect();
            let names = ["adds", "calls", "mixed"];
            let c = Choice::among(&mut cx, listed);
            assert_eq!(c.emitted, 2);
            assert_eq!(c.used().name, names[order[2]]);
        }
        // a two-form tie goes to the symbolic form, listed second
        let mut cx = Ctx::new();
        let (s, t) = (form(&mut cx, 1, 1), form(&mut cx, 1, 1));
        assert_eq!(Choice::cheaper(&mut cx, s, t).used().kind, Kind::Symbolic);
    }

    #[test]
    fn forms_not_formed_are_listed_by_their_reason() {
        let mut cx = Ctx::new();
        let st = form(&mut cx, 1, 2);
        let c = Choice::among(
            &mut cx,
            vec![
                Candidate::staged("the passes", st),
                Candidate::symbolic_not_formed("the sums", NOT_FORMED),
                Candidate::symbolic_not_formed("the split", NOT_FORMED),
            ],
        );
        assert_eq!(c.used().name, "the passes");
        let s = c.report("`C` is computed").to_string();
        assert_eq!(
            s,
            format!(
                "`C` is computed by the passes ({} ops for this part; the sums and the split were not formed, {NOT_FORMED}).",
                c.used().ops().unwrap().total()
            )
        );
    }

    /// A candidate far dearer than one before it is counted before pair
    /// sharing, and says so.
    #[test]
    fn a_far_dearer_candidate_is_counted_unshared() {
        let mut cx = Ctx::new();
        let cheap = form(&mut cx, 0, 1);
        let dear = form(&mut cx, 0, 200);
        let c = Choice::cheaper(&mut cx, cheap, dear);
        assert!(matches!(c.forms[1].count, Count::Unshared(_)));
        assert_eq!(c.emitted, 0);
        assert!(c
            .report(WHOLE)
            .to_string()
            .ends_with("would take 400 ops before their shared pairs are computed once)."));
    }
}
