//! Formulation choice: every quantity that can be derived in two equal
//! forms is built in both, and the one that costs less after CSE is
//! emitted — decided per kernel by counting, never per model by hand. The
//! cost weighs each operation by its price ([`crate::sym::CostModel`]: a
//! call into `libm` for a sine or cosine is worth 30–40 additions), so a form
//! with a few more multiplications but fewer trigonometric calls wins. The
//! forms are a *staged* one (Newton-Euler passes, the composite-rigid-body
//! algorithm, link-by-link products, forward-mode tangents of staged code)
//! and a *symbolic* one (Lagrangian terms, expanded products).
//!
//! Both forms are counted as they are emitted, after CSE and with the
//! factor and term pairs their products and sums share computed once
//! ([`crate::sym::pairs`]) — except a symbolic form whose count after CSE
//! alone is over [`UNSHARED_RATIO`] times the staged form's shared count:
//! pair sharing cannot bring it down that far, and sharing the pairs of its
//! long sums costs time that grows with the cube of the chain's length (the
//! expanded Jacobian of an n-link chain with general twists: sums of about
//! 25 n terms), so it is compared, and reported, by its count before pair
//! sharing.
//!
//! A [`Choice`] holds the winner and both counts; its [`Report`] is the
//! structured record kernels carry (and `modelc stats` prints), whose
//! [`Display`](std::fmt::Display) is the sentence in the kernel's docs.

use super::staged::Staged;
use crate::sym::{CostModel, Ctx, OpCount};
use std::fmt;

/// How the two forms are named in docs and reports: (staged, symbolic).
pub(crate) type FormNames = (&'static str, &'static str);

/// The default names: dynamics quantities.
pub(crate) const DYNAMICS_FORMS: FormNames = ("symbolic recursive Newton-Euler passes", "the Lagrangian terms");

/// Why the symbolic form of a quantity was not formed: its mass matrix is
/// too large to differentiate.
pub(crate) const NOT_FORMED: &str = "the symbolic mass matrix being too large to differentiate";

/// Why the symbolic form of a quantity was not formed: its mass matrix
/// itself was over its node budget.
pub(crate) const D_NOT_FORMED: &str = "the symbolic mass matrix being over its node budget";

/// A symbolic form whose weighted cost after CSE is more than this many
/// times the staged form's (after pair sharing) is not pair-shared to be
/// compared: it loses either way. Pair sharing lowered the cost of a form
/// by at most 3.6 times in the shipped models and about 2.9 times in the
/// expanded Jacobians of long chains, and the largest ratio at which a
/// symbolic form of a shipped model is pair-shared is 28.
pub(crate) const UNSHARED_RATIO: u64 = 32;

/// A quantity computed in whichever of its two forms costs less.
#[derive(Clone, Debug)]
pub(crate) struct Choice {
    /// The emitted form.
    pub value: Staged,
    /// Operations of the staged form.
    pub staged_ops: OpCount,
    /// Operations of the symbolic form; `None` when it was not formed.
    pub symbolic_ops: Option<OpCount>,
    /// How the forms are named.
    pub names: FormNames,
    /// Why the symbolic form was not formed (when it was not).
    pub why_not: &'static str,
    /// Whether `symbolic_ops` is the count before pair sharing (see
    /// [`UNSHARED_RATIO`]).
    pub symbolic_unshared: bool,
}

impl Choice {
    /// Only the staged form exists, the symbolic one not formed because of `why`.
    pub(crate) fn staged_only_because(cx: &mut Ctx, staged: Staged, why: &'static str) -> Choice {
        Choice {
            staged_ops: staged.shared_op_count(cx),
            symbolic_ops: None,
            value: staged,
            names: DYNAMICS_FORMS,
            why_not: why,
            symbolic_unshared: false,
        }
    }

    /// The cheaper of the two forms by weighted cost (the symbolic one on a
    /// tie), each counted as it is emitted: after CSE with the angle sums
    /// split and the shared factor and term pairs computed once
    /// ([`Staged::shared_op_count`]); a symbolic form over
    /// [`UNSHARED_RATIO`] times the staged one by its count after CSE alone
    /// is compared by that count.
    pub(crate) fn cheaper(cx: &mut Ctx, staged: Staged, symbolic: Staged) -> Choice {
        let a = staged.shared_op_count(cx);
        let unshared = symbolic.op_count(cx);
        let far = unshared.cost() > UNSHARED_RATIO.saturating_mul(a.cost());
        let b = if far { unshared } else { symbolic.shared_op_count(cx) };
        Choice {
            value: if a.cost() < b.cost() { staged } else { symbolic },
            staged_ops: a,
            symbolic_ops: Some(b),
            names: DYNAMICS_FORMS,
            why_not: NOT_FORMED,
            symbolic_unshared: far,
        }
    }

    /// Rename the two forms: (staged, symbolic).
    pub(crate) fn named(mut self, staged: &'static str, symbolic: &'static str) -> Choice {
        self.names = (staged, symbolic);
        self
    }

    /// Whether the staged form is the emitted one.
    pub(crate) fn staged_won(&self) -> bool {
        !matches!(self.symbolic_ops, Some(b) if self.staged_ops.cost() >= b.cost())
    }

    /// The record of this choice for the part of a kernel called `part`
    /// (e.g. "Computed", "`D` is computed").
    pub(crate) fn report(&self, part: &str) -> Report {
        let (staged, symbolic) = self.names;
        let (used, other) = if self.staged_won() {
            (
                Form {
                    name: staged,
                    ops: Some(self.staged_ops),
                },
                Form {
                    name: symbolic,
                    ops: self.symbolic_ops,
                },
            )
        } else {
            (
                Form {
                    name: symbolic,
                    ops: self.symbolic_ops,
                },
                Form {
                    name: staged,
                    ops: Some(self.staged_ops),
                },
            )
        };
        Report {
            part: part.to_string(),
            staged_won: self.staged_won(),
            used,
            other,
            why_not: self.why_not,
            other_unshared: self.symbolic_unshared && self.staged_won(),
        }
    }
}

/// One form of a quantity and its operation count after CSE (`None`: not
/// formed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Form {
    /// What the form is, in words.
    pub name: &'static str,
    /// Its operation count.
    pub ops: Option<OpCount>,
}

/// The record of one formulation choice in a kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// Which part of the kernel it decided ("Computed", "The bias ... is computed").
    pub part: String,
    /// Whether the staged form won.
    pub staged_won: bool,
    /// The emitted form.
    pub used: Form,
    /// The other form (its count is `None` when it was not formed).
    pub other: Form,
    /// Why the other form was not formed (when it was not).
    pub why_not: &'static str,
    /// Whether the other form's count is before pair sharing (it was over
    /// 32 times the emitted form's, so its pairs were not shared).
    pub other_unshared: bool,
}

/// The part of a report that covers its whole kernel: the kernel's docs
/// state its operation count once, in their own sentence, so the report's
/// sentence names only the other form's count.
pub(crate) const WHOLE: &str = "Computed";

impl fmt::Display for Report {
    /// The sentence in the kernel's docs: the emitted form, the other's
    /// count and, for a part of a kernel (not [`WHOLE`]), the part's count.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, used, other) = (&self.part, self.used.name, self.other.name);
        let ops = self.used.ops.unwrap_or_default();
        let by = if self.staged_won { "by" } else { "from" };
        let whole = what == WHOLE;
        // the part's own count, `"N ops for this part; "`, for a part only
        let own = |calls: bool| -> String {
            match (whole, calls) {
                (true, _) => String::new(),
                (false, false) => format!("{} ops for this part; ", ops.total()),
                (false, true) => format!(
                    "{} ops and {} sin/cos call{} for this part; ",
                    ops.total(),
                    ops.calls(),
                    if ops.calls() == 1 { "" } else { "s" }
                ),
            }
        };
        match self.other.ops {
            None => write!(f, "{what} {by} {used} ({}{other} were not formed, {}).", own(false), self.why_not),
            // the emitted form has more operations but fewer calls: say
            // so, the counts alone would not explain the choice
            Some(b) if b.total() < ops.total() && whole => write!(
                f,
                "{what} {by} {used} ({other} would take fewer ops, {}, but {} sin/cos calls, a call weighing {}–{} ops).",
                b.total(),
                b.calls(),
                CostModel::default().call,
                CostModel::default().sincos
            ),
            Some(b) if b.total() < ops.total() => write!(
                f,
                "{what} {by} {used} ({}{other} would take {} ops and {} calls, a call weighing {}–{} ops).",
                own(true),
                b.total(),
                b.calls(),
                CostModel::default().call,
                CostModel::default().sincos
            ),
            Some(b) => write!(
                f,
                "{what} {by} {used} ({}{other} would take {} ops{}).",
                own(false),
                b.total(),
                if self.other_unshared {
                    " before their shared pairs are computed once"
                } else {
                    ""
                }
            ),
        }
    }
}
