//! The check that a kinetic energy is a quadratic form in the velocities:
//! each term of its top-level sum a polynomial of degree exactly 2 in
//! them, with coefficients of the coordinates and parameters (so that
//! `T = 1/2 qd^T M(q) qd` with `M = d^2T/dqd^2`). Terms of another degree,
//! velocities under functions, in denominators or fractional powers are
//! errors naming the term.

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::formula::{Formula, FormulaNode};
use std::ops::Range;

/// The degree of a formula in the velocities, or the part that is not a
/// polynomial of one degree in them: (span, why).
fn degree(f: &Formula) -> Result<u32, (Range<usize>, String)> {
    match &f.node {
        FormulaNode::Rate(_) => Ok(1),
        FormulaNode::Num(_) | FormulaNode::Pi | FormulaNode::Param(_) | FormulaNode::Coord(_) => Ok(0),
        FormulaNode::Neg(a) => degree(a),
        FormulaNode::Add(a, b) | FormulaNode::Sub(a, b) => {
            let (x, y) = (degree(a)?, degree(b)?);
            if x == y {
                Ok(x)
            } else {
                Err((
                    f.span.clone(),
                    format!("adds terms of degree {x} and {y} in the velocities"),
                ))
            }
        }
        FormulaNode::Mul(a, b) => Ok(degree(a)? + degree(b)?),
        FormulaNode::Div(a, b) => {
            if degree(b)? > 0 {
                return Err((b.span.clone(), "divides by a velocity".into()));
            }
            degree(a)
        }
        FormulaNode::Pow(a, e) => {
            let d = degree(a)?;
            if d == 0 {
                Ok(0)
            } else if e.den == 1 && e.num >= 0 {
                Ok(d * e.num as u32)
            } else {
                Err((
                    f.span.clone(),
                    format!("raises a velocity to the power {}/{}", e.num, e.den),
                ))
            }
        }
        FormulaNode::Call(func, args) => {
            for a in args {
                if degree(a)? > 0 {
                    return Err((f.span.clone(), format!("applies `{}` to a velocity", func.name())));
                }
            }
            Ok(0)
        }
    }
}

/// The terms of a sum, through `+` and `-`.
fn terms(f: &Formula, out: &mut Vec<Formula>) {
    match &f.node {
        FormulaNode::Add(a, b) | FormulaNode::Sub(a, b) => {
            terms(a, out);
            terms(b, out);
        }
        _ => out.push(f.clone()),
    }
}

const QUADRATIC_HELP: &str = "`kinetic` must be a quadratic form in the velocities, `1/2 qd^T M(q) qd`: every term a product of exactly two velocities (or a square) with factors of the coordinates and parameters. Terms linear in or free of the velocities (a moving frame, a rheonomic constraint) are not supported: write the model in coordinates of an inertial frame, or put a velocity-free term, with its sign reversed, into `potential`";

/// Report every term of `T` that is not of degree 2 in the velocities.
pub(crate) fn check(cx: &mut Ctx, t: &Formula) -> bool {
    let mut ts = Vec::new();
    terms(t, &mut ts);
    let mut ok = true;
    for term in &ts {
        let text = cx.src.get(term.span.clone()).unwrap_or("").trim().to_string();
        let problem = match degree(term) {
            Ok(2) => continue,
            Ok(0) => (term.span.clone(), "does not depend on the velocities".to_string()),
            Ok(1) => (term.span.clone(), "is linear in the velocities".to_string()),
            Ok(k) => (term.span.clone(), format!("is of degree {k} in the velocities")),
            Err(e) => e,
        };
        ok = false;
        cx.push(
            Diag::new(format!(
                "the kinetic energy is not quadratic in the velocities: the term `{text}` {}",
                if problem.0 == term.span {
                    problem.1.clone()
                } else {
                    format!("has a part that {}", problem.1)
                }
            ))
            .at(problem.0, problem.1)
            .help(QUADRATIC_HELP),
        );
    }
    ok
}
