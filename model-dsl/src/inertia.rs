//! Inertial data: mass, centre of mass and a physically valid tensor.

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{Expr, Inertia};
use crate::numeric::Field;
use crate::raw::{Num, RawInertia};
use crate::units::FieldKind;
use std::ops::Range;

/// Relative tolerance (of the trace) for the PSD and triangle checks:
/// published data are rounded, exact slender rods sit on the boundary.
const REL_TOL: f64 = 1e-6;
/// Absolute tolerance (kg m^2) beside it: a point mass (an all-zero
/// tensor) is physical, and vendors' tensors carry rounding residue such as
/// products of inertia of 1e-35 beside zero moments. A real body's moments
/// are far above it (a 0.1 g body of 1 mm radius has about 1e-10 kg m^2).
pub(crate) const ABS_TOL: f64 = 1e-12;

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form).
pub(crate) fn sym_eigenvalues(a: &[[f64; 3]; 3]) -> [f64; 3] {
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let mut e = if p1 == 0.0 {
        [a[0][0], a[1][1], a[2][2]]
    } else {
        let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
        let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let mut b = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i][j] = (a[i][j] - if i == j { q } else { 0.0 }) / p;
            }
        }
        let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
            + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
        let r = (det / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let e1 = q + 2.0 * p * phi.cos();
        let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
        [e3, 3.0 * q - e1 - e3, e1]
    };
    e.sort_by(|x, y| x.total_cmp(y));
    e
}

/// What is wrong with a tensor, if anything.
#[derive(Debug, PartialEq)]
pub(crate) enum TensorError {
    NotSymmetric { i: usize, j: usize },
    NotPsd { eigenvalues: [f64; 3] },
    Triangle { eigenvalues: [f64; 3] },
}

/// Check symmetry, positive semi-definiteness and (optionally) the
/// triangle inequality of the principal moments.
pub(crate) fn check_tensor(t: &[[f64; 3]; 3], triangle: bool) -> Result<(), TensorError> {
    let scale = t.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (t[i][j] - t[j][i]).abs() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
            return Err(TensorError::NotSymmetric { i, j });
        }
    }
    let e = sym_eigenvalues(t);
    let tol = REL_TOL * (e[0].abs() + e[1].abs() + e[2].abs()) + ABS_TOL;
    if e[0] < -tol {
        return Err(TensorError::NotPsd { eigenvalues: e });
    }
    if triangle && e[0] + e[1] < e[2] - tol {
        return Err(TensorError::Triangle { eigenvalues: e });
    }
    Ok(())
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn fmt3(e: &[f64; 3]) -> String {
    format!("{:.6e}, {:.6e}, {:.6e}", e[0], e[1], e[2])
}

/// Lower an `inertia = { ... }` table.
pub(crate) fn lower(cx: &mut Ctx, t: &RawInertia, span: Range<usize>) -> Option<Inertia> {
    let mut ok = true;
    let mass = cx.constant(&t.mass, Field::new("mass", FieldKind::Mass));
    let com = match &t.com {
        Some(c) => cx.const_vec3(c, Field::new("com", FieldKind::Length)).map(|x| x.0),
        None => Some([Expr::Num(0.0), Expr::Num(0.0), Expr::Num(0.0)]),
    };
    let tensor = tensor(cx, t, &span);
    let (Some((mv, m)), Some(com), Some((tensor_e, tensor_v, tspan))) = (mass, com, tensor) else {
        return None;
    };
    if m < 0.0 {
        cx.push(
            Diag::new("mass must not be negative")
                .at(mv.span.clone(), format!("mass = {m} kg"))
                .help("masses are in kg and >= 0"),
        );
        ok = false;
    }
    let zero_tensor = tensor_v.iter().flatten().all(|x| *x == 0.0);
    if m == 0.0 && zero_tensor {
        cx.push(
            Diag::new("a body with zero mass and zero inertia")
                .at(mv.span.clone(), "mass = 0")
                .help("remove the `inertia` table, or give the body its mass"),
        );
        ok = false;
    }
    let triangle = t.check_triangle.unwrap_or(true);
    match check_tensor(&tensor_v, triangle) {
        Ok(()) => {}
        Err(TensorError::NotSymmetric { i, j }) => {
            cx.push(
                Diag::new("inertia tensor is not symmetric")
                    .at(
                        tspan,
                        format!(
                            "i{}{} = {} but i{}{} = {}",
                            AXES[i], AXES[j], tensor_v[i][j], AXES[j], AXES[i], tensor_v[j][i]
                        ),
                    )
                    .help("an inertia tensor is symmetric: element [i][j] equals [j][i]"),
            );
            ok = false;
        }
        Err(TensorError::NotPsd { eigenvalues }) => {
            cx.push(
                Diag::new("inertia tensor is not positive semi-definite")
                    .at(tspan, format!("principal moments {}", fmt3(&eigenvalues)))
                    .note("a negative principal moment would give negative kinetic energy")
                    .help("check signs and units of the moments and products (products of inertia are tensor elements, i.e. -∫xy dm)"),
            );
            ok = false;
        }
        Err(TensorError::Triangle { eigenvalues }) => {
            cx.push(
                Diag::new("inertia tensor violates the triangle inequality")
                    .at(tspan, format!(
                        "principal moments {}: {:.6e} + {:.6e} < {:.6e}",
                        fmt3(&eigenvalues), eigenvalues[0], eigenvalues[1], eigenvalues[2]
                    ))
                    .note("for a real body every principal moment is at most the sum of the other two")
                    .help("check the data; for a published data set that violates it knowingly, add `check_triangle = false`"),
            );
            ok = false;
        }
    }
    ok.then_some(Inertia {
        mass: mv.expr,
        com,
        inertia: tensor_e,
    })
}

fn zeros() -> [[Expr; 3]; 3] {
    std::array::from_fn(|_| std::array::from_fn(|_| Expr::Num(0.0)))
}

type Tensor = ([[Expr; 3]; 3], [[f64; 3]; 3], Range<usize>);

/// The tensor, from `inertia = [[..],[..],[..]]` or the `ixx..iyz` keys.
fn tensor(cx: &mut Ctx, t: &RawInertia, span: &Range<usize>) -> Option<Tensor> {
    let short = [&t.ixx, &t.iyy, &t.izz, &t.ixy, &t.ixz, &t.iyz];
    let any_short = short.iter().any(|s| s.is_some());
    let f = Field::new("inertia", FieldKind::Inertia);
    match (&t.inertia, any_short) {
        (Some(m), true) => {
            cx.push(
                Diag::new("inertia given twice: as `inertia` and as `ixx`...`iyz`")
                    .at(m.span(), "the matrix form")
                    .help("use one of the two forms"),
            );
            None
        }
        (None, false) => {
            cx.push(
                Diag::new("inertia table has no tensor")
                    .at(span.clone(), "no `inertia` or `ixx`, `iyy`, `izz`")
                    .help("add `inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]` or `ixx = ..., iyy = ..., izz = ...` (kg m^2, about the centre of mass)"),
            );
            None
        }
        (Some(m), false) => {
            let rows = m.get_ref();
            if rows.len() != 3 || rows.iter().any(|r| r.get_ref().len() != 3) {
                cx.push(Diag::new("`inertia` must be a 3x3 matrix").at(
                    m.span(),
                    "expected `[[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]`",
                ));
                return None;
            }
            let mut e: [[Expr; 3]; 3] = zeros();
            let mut v = [[0.0; 3]; 3];
            let mut ok = true;
            for i in 0..3 {
                for j in 0..3 {
                    match cx.constant(&rows[i].get_ref()[j], f) {
                        Some((x, val)) => {
                            e[i][j] = x.expr;
                            v[i][j] = val;
                        }
                        None => ok = false,
                    }
                }
            }
            ok.then_some((e, v, m.span()))
        }
        (None, true) => {
            let mut vals: [Option<(Expr, f64)>; 6] = Default::default();
            let names = ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"];
            let mut ok = true;
            for k in 0..6 {
                match short[k] {
                    Some(raw) => match cx.constant(raw, Field::new(names[k], FieldKind::Inertia)) {
                        Some((x, val)) => vals[k] = Some((x.expr, val)),
                        None => ok = false,
                    },
                    None if k < 3 => {
                        cx.push(
                            Diag::new(format!("missing `{}` in the inertia table", names[k]))
                                .at(span.clone(), format!("no `{}`", names[k]))
                                .help("the short form needs `ixx`, `iyy` and `izz`; `ixy`, `ixz`, `iyz` default to 0"),
                        );
                        ok = false;
                    }
                    None => vals[k] = Some((Expr::Num(0.0), 0.0)),
                }
            }
            if !ok {
                return None;
            }
            let g = |k: usize| vals[k].clone().unwrap_or((Expr::Num(0.0), 0.0));
            let idx = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
            let mut e: [[Expr; 3]; 3] = zeros();
            let mut v = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let (x, val) = g(idx[i][j]);
                    e[i][j] = x;
                    v[i][j] = val;
                }
            }
            let s = short.iter().filter_map(|n| n.as_ref()).map(Num::span);
            let tspan =
                s.clone().map(|r| r.start).min().unwrap_or(span.start)..s.map(|r| r.end).max().unwrap_or(span.end);
            Some((e, v, tspan))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues() {
        let e = sym_eigenvalues(&[[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(e, [1.0, 2.0, 3.0]);
        let e = sym_eigenvalues(&[[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (a, b) in e.iter().zip([1.0, 3.0, 5.0]) {
            assert!((a - b).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn tensor_checks() {
        let rod = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(check_tensor(&rod, true), Ok(()));
        let bad = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
        assert!(matches!(check_tensor(&bad, true), Err(TensorError::Triangle { .. })));
        assert_eq!(check_tensor(&bad, false), Ok(()));
        let neg = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(check_tensor(&neg, true), Err(TensorError::NotPsd { .. })));
        let asym = [[1.0, 0.1, 0.0], [0.2, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(check_tensor(&asym, true), Err(TensorError::NotSymmetric { i: 0, j: 1 }));
    }
}
