//! Solving `D x = b` for a symmetric positive definite `D` by an unrolled
//! `L D L^T` factorisation (Golub & Van Loan, *Matrix Computations*,
//! 4th ed., 4.1.2): no pivoting, no general inverse, one reciprocal per
//! pivot, and every quantity of the solve one small stage of its own over
//! opaque symbols, so nothing is re-expanded.

use crate::kernel::{bind_named, Stage};
use crate::sym::{Ctx, Id};

/// The factors of `D = L D L^T`: unit lower `L` (entries bound or zero)
/// and the reciprocals of the pivots.
pub(crate) struct Factor {
    l: Vec<Vec<Id>>,
    rdg: Vec<Id>,
}

fn bind(cx: &mut Ctx, stages: &mut Vec<Stage>, name: String, e: Id) -> Id {
    let s = cx.internal_symbol(&name);
    stages.push(Stage { bindings: vec![(s, e)] });
    cx.sym_expr(s)
}

/// The factorisation of `dsym`, its stages appended (solve with
/// [`Factor::solve`]). `dsym` is the full symmetric `D` (entries normally
/// bound symbols). Zero entries of `L` stay zero (a block-diagonal `D`,
/// such as a hand's independent fingers, costs nothing across its blocks).
pub(crate) fn factor(cx: &mut Ctx, stages: &mut Vec<Stage>, dsym: &[Vec<Id>]) -> Factor {
    let n = dsym.len();
    let mut l = vec![vec![cx.zero(); n]; n];
    let mut dg = vec![cx.zero(); n];
    let mut rdg = vec![cx.zero(); n];
    for j in 0..n {
        let mut t = vec![dsym[j][j]];
        for k in 0..j {
            let p = cx.product(&[l[j][k], l[j][k], dg[k]]);
            t.push(cx.neg(p));
        }
        let e = cx.sum(&t);
        dg[j] = bind(cx, stages, format!("ldl_d{j}"), e);
        let one = cx.one();
        let r = cx.div(one, dg[j]);
        rdg[j] = bind(cx, stages, format!("ldl_r{j}"), r);
        for i in j + 1..n {
            let mut t = vec![dsym[i][j]];
            for k in 0..j {
                let p = cx.product(&[l[i][k], l[j][k], dg[k]]);
                t.push(cx.neg(p));
            }
            let s = cx.sum(&t);
            let e = cx.mul(s, rdg[j]);
            l[i][j] = if cx.is_zero(e) {
                e
            } else {
                bind(cx, stages, format!("ldl_l{i}_{j}"), e)
            };
        }
    }
    Factor { l, rdg }
}

impl Factor {
    /// `x = D^-1 b` by `L y = b`, `z = y / D`, `L^T x = z`, the stages
    /// appended; intermediates are named `ldl_y<tag><i>`, `ldl_x<tag><i>`
    /// (a distinct `tag` per right-hand side).
    pub(crate) fn solve(&self, cx: &mut Ctx, stages: &mut Vec<Stage>, b: &[Id], tag: &str) -> Vec<Id> {
        let (l, rdg) = (&self.l, &self.rdg);
        let n = b.len();
        let mut y = vec![cx.zero(); n];
        for i in 0..n {
            let mut t = vec![b[i]];
            for k in 0..i {
                let p = cx.mul(l[i][k], y[k]);
                t.push(cx.neg(p));
            }
            let e = cx.sum(&t);
            y[i] = if cx.is_zero(e) {
                e
            } else {
                bind(cx, stages, format!("ldl_y{tag}{i}"), e)
            };
        }
        let mut x = vec![cx.zero(); n];
        for i in (0..n).rev() {
            let mut t = vec![cx.mul(y[i], rdg[i])];
            for k in i + 1..n {
                let p = cx.mul(l[k][i], x[k]);
                t.push(cx.neg(p));
            }
            let e = cx.sum(&t);
            x[i] = if i == 0 || cx.is_zero(e) {
                e
            } else {
                bind(cx, stages, format!("ldl_x{tag}{i}"), e)
            };
        }
        x
    }

    /// `D^-1` (row-major `n x n`), one solve per column of the identity
    /// (tags `e<k>_`).
    pub(crate) fn inverse(&self, cx: &mut Ctx, stages: &mut Vec<Stage>) -> Vec<Id> {
        self.solve_columns(cx, stages, "e", |cx, i, k| if i == k { cx.one() } else { cx.zero() })
    }

    /// `D^-1 B` (row-major `n x n`) for the columns `B[.][k]` given by
    /// `b(cx, i, k)`, one solve per column (tags `<tag><k>_`).
    pub(crate) fn solve_columns(
        &self,
        cx: &mut Ctx,
        stages: &mut Vec<Stage>,
        tag: &str,
        mut b: impl FnMut(&mut Ctx, usize, usize) -> Id,
    ) -> Vec<Id> {
        let n = self.rdg.len();
        let mut out = vec![cx.zero(); n * n];
        for k in 0..n {
            let col: Vec<Id> = (0..n).map(|i| b(cx, i, k)).collect();
            let x = self.solve(cx, stages, &col, &format!("{tag}{k}_"));
            for i in 0..n {
                out[i * n + k] = x[i];
            }
        }
        out
    }
}

/// Bind the upper triangle of the symmetric `D` (row-major `n x n`) as
/// `d<i>_<j>` in one stage, then factor it ([`factor`]).
pub(crate) fn bind_and_factor(cx: &mut Ctx, stages: &mut Vec<Stage>, d: &[Id], n: usize) -> Factor {
    let mut bindings = Vec::new();
    let mut dsym = vec![vec![cx.zero(); n]; n];
    for i in 0..n {
        for j in i..n {
            dsym[i][j] = bind_named(cx, &mut bindings, &format!("d{i}_{j}"), d[i * n + j]);
            dsym[j][i] = dsym[i][j];
        }
    }
    stages.push(Stage { bindings });
    factor(cx, stages, &dsym)
}

/// The first coordinate at which the symmetric `D` (its values, row-major
/// `n x n`) has no positive pivot in `L D L^T`: a pivot at most `1e-12`
/// times the largest diagonal entry. `None` when every pivot is positive,
/// or when `D` holds a value that is not finite (no verdict).
pub(crate) fn vanishing_pivot(d: &[f64], n: usize) -> Option<usize> {
    if d.len() != n * n || d.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let scale = (0..n).map(|i| d[i * n + i].abs()).fold(0.0, f64::max);
    let mut l = vec![0.0; n * n];
    let mut dg = vec![0.0; n];
    for j in 0..n {
        dg[j] = d[j * n + j] - (0..j).map(|k| l[j * n + k] * l[j * n + k] * dg[k]).sum::<f64>();
        if dg[j] <= 1e-12 * scale || scale == 0.0 {
            return Some(j);
        }
        for i in j + 1..n {
            l[i * n + j] = (d[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k] * dg[k]).sum::<f64>()) / dg[j];
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::vanishing_pivot;

    #[test]
    fn vanishing_pivots_are_found_at_their_coordinate() {
        // positive definite
        assert_eq!(vanishing_pivot(&[4.0, 1.0, 1.0, 3.0], 2), None);
        // a coordinate that moves no mass
        assert_eq!(vanishing_pivot(&[4.0, 0.0, 0.0, 0.0], 2), Some(1));
        // rank one: m (x_d + l th_d)^2 / 2 with m = 2, l = 0.5
        assert_eq!(vanishing_pivot(&[2.0, 1.0, 1.0, 0.5], 2), Some(1));
        assert_eq!(vanishing_pivot(&[0.0; 4], 2), Some(0));
        // no verdict on non-finite values
        assert_eq!(vanishing_pivot(&[f64::NAN, 0.0, 0.0, 1.0], 2), None);
    }
}
