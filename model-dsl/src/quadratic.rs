//! The check that a kinetic energy is a quadratic form in the velocities:
//! each term of its top-level sum a polynomial of degree exactly 2 in
//! them, with coefficients of the coordinates and parameters (so that
//! `T = 1/2 qd^T M(q) qd` with `M = d^2T/dqd^2`). Terms of another degree,
//! velocities under functions, in denominators or fractional powers are
//! errors naming the term. A kinetic energy that is negative for some
//! velocity at a sampled configuration is an error too.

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

/// The value of `t` at coordinates `q` and velocities `qd` (both indexed
/// by joint), or `None` where it mentions a coupled joint.
fn value(cx: &Ctx, joints: &[crate::ir::Joint], t: &Formula, q: &[f64], qd: &[f64]) -> Option<f64> {
    let v = |f: &Formula| value(cx, joints, f, q, qd);
    Some(match &t.node {
        FormulaNode::Num(x) => *x,
        FormulaNode::Pi => std::f64::consts::PI,
        FormulaNode::Param(p) => cx.params.get(p.0)?.value,
        FormulaNode::Coord(j) => {
            if joints.get(j.0)?.coupling.is_some() {
                return None;
            }
            q[j.0]
        }
        FormulaNode::Rate(j) => qd[j.0],
        FormulaNode::Neg(a) => -v(a)?,
        FormulaNode::Add(a, b) => v(a)? + v(b)?,
        FormulaNode::Sub(a, b) => v(a)? - v(b)?,
        FormulaNode::Mul(a, b) => v(a)? * v(b)?,
        FormulaNode::Div(a, b) => v(a)? / v(b)?,
        FormulaNode::Pow(a, e) => crate::formula::pow(v(a)?, *e),
        FormulaNode::Call(f, args) => {
            let xs: Option<Vec<f64>> = args.iter().map(v).collect();
            f.apply(&xs?)
        }
    })
}

/// Report a kinetic energy that is negative for some velocity at one of a
/// few sampled configurations (`q = 0` and three fixed points with entries
/// in [-1.5, 1.5]): its `M = d^2T/dqd^2` (by polarisation, exact for a
/// quadratic form) has a negative pivot in an `L D L^T` factorisation. A
/// singular `M` (a coordinate that moves no mass there) is accepted.
#[allow(clippy::needless_range_loop)] // M[a][b] and M[b][a] are filled together
pub(crate) fn check_definite(cx: &mut Ctx, joints: &[crate::ir::Joint], t: &Formula) {
    let n = joints.len();
    let ind: Vec<usize> = (0..n).filter(|&j| joints[j].coupling.is_none()).collect();
    let samples: [[f64; 3]; 4] = [[0.0; 3], [0.7, -1.1, 0.3], [-1.3, 0.4, 1.5], [1.5, 1.2, -0.8]];
    for s in samples {
        // `+ 0.0` turns `-0` into `0` for the message
        let q: Vec<f64> = (0..n)
            .map(|j| s[j % 3] * (if j % 2 == 0 { 1.0 } else { -0.9 }) + 0.0)
            .collect();
        let tv = |a: usize, b: Option<usize>| {
            let mut qd = vec![0.0; n];
            qd[ind[a]] = 1.0;
            if let Some(b) = b {
                qd[ind[b]] += 1.0;
            }
            value(cx, joints, t, &q, &qd)
        };
        let k = ind.len();
        let mut m = vec![vec![0.0; k]; k];
        for a in 0..k {
            let Some(taa) = tv(a, None) else { return };
            m[a][a] = 2.0 * taa;
            for b in 0..a {
                let (Some(tab), Some(tbb)) = (tv(a, Some(b)), tv(b, None)) else {
                    return;
                };
                m[a][b] = tab - taa - tbb;
                m[b][a] = m[a][b];
            }
        }
        let scale = (0..k).map(|a| m[a][a].abs()).fold(0.0, f64::max);
        if !scale.is_finite() || scale == 0.0 {
            continue;
        }
        // L D L^T without pivoting; a pivot below -1e-9 of the scale is negative
        let mut d = vec![0.0; k];
        let mut l = vec![vec![0.0; k]; k];
        let mut negative = false;
        for j in 0..k {
            d[j] = m[j][j] - (0..j).map(|p| l[j][p] * l[j][p] * d[p]).sum::<f64>();
            if d[j] < -1e-9 * scale {
                negative = true;
                break;
            }
            for i in j + 1..k {
                l[i][j] = if d[j].abs() > 1e-12 * scale {
                    (m[i][j] - (0..j).map(|p| l[i][p] * l[j][p] * d[p]).sum::<f64>()) / d[j]
                } else {
                    0.0
                };
            }
        }
        if negative {
            let at: Vec<String> = ind
                .iter()
                .map(|&j| format!("{} = {}", cx.joint_names.get(j).map_or("?", String::as_str), q[j]))
                .collect();
            cx.push(
                Diag::new("the kinetic energy is negative for some velocities")
                    .at(
                        t.span.clone(),
                        format!("`M = d^2T/dqd^2` is not positive semi-definite at {}", at.join(", ")),
                    )
                    .help("a kinetic energy is never negative; check the signs and the parameters of the terms"),
            );
            return;
        }
    }
}
