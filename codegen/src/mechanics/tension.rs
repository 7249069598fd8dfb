//! Tendon tensions that balance a fingertip force.
//!
//! With the tendon Jacobian `L = dl/dq` (m x n), tensions `T >= 0` give the
//! joint torques `tau = -L^T T = A T` (a tendon that shortens as `q_k`
//! grows pulls `q_k` forward). A force `F` at a point with position
//! Jacobian `J_v` needs `tau = J_v^T F`, so the tensions solve `A T = b`,
//! `b = J_v^T F`.
//!
//! * `m = n + 1` tendons: the minimum-norm solution
//!   `T_0 = A^T (A A^T)^-1 b` (by the adjugate) plus the null space of `A`,
//!   spanned by the generalised cross product `N_i = (-1)^i det A_(i)` (`A`
//!   without column `i`), with `|N|^2 = det(A A^T)` (Cauchy-Binet). With
//!   `N` oriented so that its entries sum to >= 0 and `n = N / |N|`, every
//!   tension can be raised to its pretension `P_i` iff `min_i n_i > 0`
//!   (the routing is force-closed); then `T = T_0 + lambda n` with
//!   `lambda = max_i (P_i - T0_i) / n_i`, the least tensions with `T >= P`.
//! * `m = n`: `T = A^-1 b = adj(A) b / det A`.
//!
//! Singular configurations are detected, not divided by: the solve counts
//! as regular when `det(A A^T) > 1e-9 (sum A_ij^2)^n` (scale-free; about a
//! condition number below 10^4 for n = 3). A guard `g = (1 + sign(x)) / 2`
//! (1, 1/2 exactly at the threshold, 0) replaces `1/d` by `g / (d + (1 - g))`
//! with `1 - g` computed on its own (so that `d` is not rounded away against
//! the 1), and the result is finite for every finite input.

use crate::kernel::Stage;
use crate::sym::{Ctx, Id, Num, SymId};

/// Relative threshold of the regularity test (see the module docs).
pub(crate) const SINGULAR_REL: f64 = 1e-9;

/// The least closure margin `min_i n_i` at which the tensions are raised to the pretensions.
pub(crate) const CLOSURE_MIN: f64 = 1e-6;

fn det(cx: &mut Ctx, m: &[Vec<Id>]) -> Id {
    let n = m.len();
    if n == 0 {
        return cx.one();
    }
    if n == 1 {
        return m[0][0];
    }
    let terms: Vec<Id> = (0..n)
        .map(|c| {
            let minor: Vec<Vec<Id>> = m[1..]
                .iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .filter(|(k, _)| *k != c)
                        .map(|(_, x)| *x)
                        .collect()
                })
                .collect();
            let d = det(cx, &minor);
            let t = cx.mul(m[0][c], d);
            if c % 2 == 1 {
                cx.neg(t)
            } else {
                t
            }
        })
        .collect();
    cx.sum(&terms)
}

/// The adjugate of a square matrix (transpose of the cofactors).
fn adjugate(cx: &mut Ctx, m: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let n = m.len();
    let mut adj = vec![vec![cx.zero(); n]; n];
    for r in 0..n {
        for c in 0..n {
            let minor: Vec<Vec<Id>> = m
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != r)
                .map(|(_, row)| {
                    row.iter()
                        .enumerate()
                        .filter(|(k, _)| *k != c)
                        .map(|(_, x)| *x)
                        .collect()
                })
                .collect();
            let d = det(cx, &minor);
            adj[c][r] = if (r + c) % 2 == 1 { cx.neg(d) } else { d };
        }
    }
    adj
}

/// `(1 + sign(x)) / 2`: 1 for x > 0, 1/2 at 0, 0 below.
fn step(cx: &mut Ctx, x: Id) -> Id {
    let s = cx.sign(x);
    let one = cx.one();
    let t = cx.add(one, s);
    cx.scale(Num::rat(1, 2), t)
}

/// `(1 - sign(x)) / 2 = 1 - step(x)`, computed on its own: `d + (1 - g)`
/// written as one sum would round `d` away against the 1.
fn step_complement(cx: &mut Ctx, x: Id) -> Id {
    let s = cx.sign(x);
    let one = cx.one();
    let t = cx.sub(one, s);
    cx.scale(Num::rat(1, 2), t)
}

/// `g / (d + gc)` with `gc = 1 - g` a bound symbol: `1/d` when `g = 1`,
/// finite otherwise.
fn guarded_inv(cx: &mut Ctx, d: Id, g: Id, gc: Id) -> Id {
    let den = cx.add(d, gc);
    let inv = cx.powi(den, -1);
    cx.mul(g, inv)
}

fn abs(cx: &mut Ctx, x: Id) -> Id {
    let s = cx.sign(x);
    cx.mul(x, s)
}

fn min2(cx: &mut Ctx, a: Id, b: Id) -> Id {
    let d = cx.sub(a, b);
    let ad = abs(cx, d);
    let s = cx.add(a, b);
    let t = cx.sub(s, ad);
    cx.scale(Num::rat(1, 2), t)
}

fn max2(cx: &mut Ctx, a: Id, b: Id) -> Id {
    let d = cx.sub(a, b);
    let ad = abs(cx, d);
    let s = cx.add(a, b);
    let t = cx.add(s, ad);
    cx.scale(Num::rat(1, 2), t)
}

fn bind(cx: &mut Ctx, b: &mut Vec<(SymId, Id)>, name: String, e: Id) -> Id {
    let s = cx.internal_symbol(&name);
    b.push((s, e));
    cx.sym_expr(s)
}

/// The tension map's result (see the module docs).
pub(crate) struct Tensions {
    /// The force symbols `[fx, fy, fz]`.
    pub force: Vec<SymId>,
    /// The outputs, the parts one after the other: over-actuated `T (m),
    /// T_0 (m), n (m), margin, regular`; square `T (m), min_i (T_i - P_i),
    /// regular` (`regular` is 1, 0, or 1/2 exactly at the threshold).
    pub out: Vec<Id>,
}

/// Build the tension map: `rates` is `L` (m x n, row-major), `jv` the 3 x n
/// position Jacobian (row-major), `pre` the pretensions. Appends stages.
pub(crate) fn tensions(
    cx: &mut Ctx,
    stages: &mut Vec<Stage>,
    rates: &[Id],
    jv: &[Id],
    pre: &[Id],
    n: usize,
    m: usize,
) -> Tensions {
    let mut b1 = Vec::new();
    // A = -L^T (n x m); b = J_v^T F
    let mut a = vec![vec![cx.zero(); m]; n];
    for i in 0..m {
        for k in 0..n {
            let e = cx.neg(rates[i * n + k]);
            a[k][i] = bind(cx, &mut b1, format!("ten_a_{k}_{i}"), e);
        }
    }
    let force: Vec<SymId> = ["x", "y", "z"]
        .iter()
        .map(|c| cx.internal_symbol(&format!("force_{c}")))
        .collect();
    let f: Vec<Id> = force.iter().map(|&s| cx.sym_expr(s)).collect();
    let mut rhs = Vec::new();
    for k in 0..n {
        let t: Vec<Id> = (0..3).map(|r| cx.mul(jv[r * n + k], f[r])).collect();
        let e = cx.sum(&t);
        rhs.push(bind(cx, &mut b1, format!("ten_b_{k}"), e));
    }
    stages.push(Stage { bindings: b1 });
    let sq: Vec<Id> = a.iter().flatten().map(|&x| cx.powi(x, 2)).collect();
    let scale = cx.sum(&sq);
    let scale_n = cx.powi(scale, n as i32);
    let thr = cx.scale(Num::from_input(SINGULAR_REL), scale_n);
    let mut b2 = Vec::new();
    if m == n {
        let d = det(cx, &a);
        let adj = adjugate(cx, &a);
        let d = bind(cx, &mut b2, "ten_det".into(), d);
        stages.push(Stage { bindings: b2 });
        let d2 = cx.powi(d, 2);
        let x = cx.sub(d2, thr);
        let mut b3 = Vec::new();
        let (g, gc) = (step(cx, x), step_complement(cx, x));
        let g = bind(cx, &mut b3, "ten_regular".into(), g);
        let gc = bind(cx, &mut b3, "ten_singular".into(), gc);
        stages.push(Stage { bindings: b3 });
        // d / d^2 = 1/d, guarded: d g / (d^2 + 1 - g)
        let inv = guarded_inv(cx, d2, g, gc);
        let inv = cx.mul(d, inv);
        let t: Vec<Id> = (0..m)
            .map(|i| {
                let terms: Vec<Id> = (0..n).map(|k| cx.mul(adj[i][k], rhs[k])).collect();
                let s = cx.sum(&terms);
                cx.mul(s, inv)
            })
            .collect();
        let mut slack = cx.sub(t[0], pre[0]);
        for i in 1..m {
            let si = cx.sub(t[i], pre[i]);
            slack = min2(cx, slack, si);
        }
        let mut out = t;
        out.push(slack);
        out.push(g);
        return Tensions { force, out };
    }
    // null vector N_i = (-1)^i det(A without column i)
    let mut nn = Vec::new();
    for i in 0..m {
        let minor: Vec<Vec<Id>> = a
            .iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i)
                    .map(|(_, x)| *x)
                    .collect()
            })
            .collect();
        let d = det(cx, &minor);
        let d = if i % 2 == 1 { cx.neg(d) } else { d };
        nn.push(bind(cx, &mut b2, format!("ten_n_{i}"), d));
    }
    // M = A A^T (n x n, symmetric)
    let mut mm = vec![vec![cx.zero(); n]; n];
    for r in 0..n {
        for c in r..n {
            let t: Vec<Id> = (0..m).map(|i| cx.mul(a[r][i], a[c][i])).collect();
            let e = cx.sum(&t);
            mm[r][c] = bind(cx, &mut b2, format!("ten_m_{r}{c}"), e);
            mm[c][r] = mm[r][c];
        }
    }
    stages.push(Stage { bindings: b2 });
    let mut b3 = Vec::new();
    let sqn: Vec<Id> = nn.iter().map(|&x| cx.powi(x, 2)).collect();
    let d = cx.sum(&sqn);
    let d = bind(cx, &mut b3, "ten_d".into(), d);
    stages.push(Stage { bindings: b3 });
    let mut b3 = Vec::new();
    let x = cx.sub(d, thr);
    let (g, gc) = (step(cx, x), step_complement(cx, x));
    let g = bind(cx, &mut b3, "ten_regular".into(), g);
    let gc = bind(cx, &mut b3, "ten_singular".into(), gc);
    stages.push(Stage { bindings: b3 });
    let mut b3 = Vec::new();
    let adj = adjugate(cx, &mm);
    let inv_d = guarded_inv(cx, d, g, gc);
    let mut y = Vec::new();
    for r in 0..n {
        let t: Vec<Id> = (0..n).map(|k| cx.mul(adj[r][k], rhs[k])).collect();
        let s = cx.sum(&t);
        let e = cx.mul(s, inv_d);
        y.push(bind(cx, &mut b3, format!("ten_y_{r}"), e));
    }
    // orientation: +1 when sum N >= 0, else -1
    let sum_n = cx.sum(&nn);
    let s0 = cx.sign(sum_n);
    let one = cx.one();
    let s1 = cx.add(s0, one);
    let s2 = cx.sign(s1);
    let s3 = cx.scale(Num::int(2), s2);
    let orient = cx.sub(s3, one);
    let root = cx.sqrt(d);
    let inv_root = guarded_inv(cx, root, g, gc);
    let k = cx.mul(orient, inv_root);
    let k = bind(cx, &mut b3, "ten_k".into(), k);
    stages.push(Stage { bindings: b3 });
    let mut b4 = Vec::new();
    let t0: Vec<Id> = (0..m)
        .map(|i| {
            let t: Vec<Id> = (0..n).map(|r| cx.mul(a[r][i], y[r])).collect();
            let e = cx.sum(&t);
            bind(cx, &mut b4, format!("ten_t0_{i}"), e)
        })
        .collect();
    let nu: Vec<Id> = (0..m)
        .map(|i| {
            let e = cx.mul(k, nn[i]);
            bind(cx, &mut b4, format!("ten_nu_{i}"), e)
        })
        .collect();
    stages.push(Stage { bindings: b4 });
    let mut b4 = Vec::new();
    let mut margin = nu[0];
    for &x in &nu[1..] {
        margin = min2(cx, margin, x);
    }
    let margin = bind(cx, &mut b4, "ten_margin".into(), margin);
    stages.push(Stage { bindings: b4 });
    let mut b4 = Vec::new();
    let cm = cx.float(CLOSURE_MIN);
    let xm = cx.sub(margin, cm);
    let (closed, open) = (step(cx, xm), step_complement(cx, xm));
    let closed = bind(cx, &mut b4, "ten_closed".into(), closed);
    let two_open = cx.scale(Num::int(2), open);
    let two_open = bind(cx, &mut b4, "ten_open2".into(), two_open);
    stages.push(Stage { bindings: b4 });
    // lambda = closed * max_i (P_i - T0_i) / (n_i + 2 (1 - closed)): the
    // denominator is n_i > 0 when closed, >= 1e-6 at the threshold, and
    // n_i + 2 >= 1 otherwise (|n_i| <= 1).
    let one = cx.one();
    let mut lam = None;
    for i in 0..m {
        let num = cx.sub(pre[i], t0[i]);
        let den = cx.add(nu[i], two_open);
        let inv = cx.powi(den, -1);
        let q = cx.mul(num, inv);
        lam = Some(match lam {
            None => q,
            Some(l) => max2(cx, l, q),
        });
    }
    let lam = cx.mul(closed, lam.unwrap_or(one));
    let t: Vec<Id> = (0..m)
        .map(|i| {
            let e = cx.mul(lam, nu[i]);
            cx.add(t0[i], e)
        })
        .collect();
    let mut out = t;
    out.extend(t0);
    out.extend(nu);
    out.push(margin);
    out.push(g);
    Tensions { force, out }
}
