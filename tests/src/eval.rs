//! Numeric evaluation of the IR: affine forms of expressions, joint values
//! from the independent coordinates, the coupling matrix `E`, and the model
//! constants (gravity, inertial data).
//!
//! Joint vectors come in two sizes:
//! * `q` (independent coordinates), ordered as [`Model::independent_joints`];
//! * `q_full` (every joint of the model), indexed by [`JointId`].
//!
//! They are related by `q_full = E q + c` (couplings are affine).

use std::cell::Cell;

use model_dsl::{Expr, Inertia, JointId, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::{check_len, RefError};

/// An affine function of the full joint vector: `constant + coeffs . q_full`.
#[derive(Clone, Debug, PartialEq)]
pub struct Affine {
    pub constant: f64,
    /// One coefficient per joint of the model, indexed by [`JointId`].
    pub coeffs: DVector<f64>,
}

impl Affine {
    /// The value at the full joint vector `q_full`.
    pub fn value(&self, q_full: &DVector<f64>) -> f64 {
        self.constant + self.coeffs.dot(q_full)
    }

    /// Whether the value depends on any joint.
    pub fn mentions_joint(&self) -> bool {
        self.coeffs.iter().any(|&c| c != 0.0)
    }

    fn constant(n_joints: usize, value: f64) -> Affine {
        Affine {
            constant: value,
            coeffs: DVector::zeros(n_joints),
        }
    }

    fn scaled(self, k: f64) -> Affine {
        Affine {
            constant: self.constant * k,
            coeffs: self.coeffs * k,
        }
    }
}

/// The affine form of `expr` in the joint coordinates, or `None` when the
/// expression is not affine (a product or quotient of joint-dependent terms).
///
/// This is an exact linear extraction (no differencing): sums and scalings
/// by joint-free subexpressions are propagated, joint-free subexpressions
/// are evaluated with [`Expr::eval_const`].
pub fn affine(model: &Model, expr: &Expr) -> Option<Affine> {
    let n = model.joints.len();
    let form = match expr {
        Expr::Num(_) | Expr::Pi | Expr::Param(_) => Affine::constant(n, expr.eval_const(model)),
        Expr::Joint(j) => {
            let mut a = Affine::constant(n, 0.0);
            a.coeffs[j.0] = 1.0;
            a
        }
        Expr::Neg(a) => affine(model, a)?.scaled(-1.0),
        Expr::Add(a, b) => {
            let (a, b) = (affine(model, a)?, affine(model, b)?);
            Affine {
                constant: a.constant + b.constant,
                coeffs: a.coeffs + b.coeffs,
            }
        }
        Expr::Sub(a, b) => {
            let (a, b) = (affine(model, a)?, affine(model, b)?);
            Affine {
                constant: a.constant - b.constant,
                coeffs: a.coeffs - b.coeffs,
            }
        }
        Expr::Mul(a, b) => {
            if !a.mentions_joint() {
                affine(model, b)?.scaled(a.eval_const(model))
            } else if !b.mentions_joint() {
                affine(model, a)?.scaled(b.eval_const(model))
            } else {
                return None;
            }
        }
        Expr::Div(a, b) => {
            if b.mentions_joint() {
                return None;
            }
            affine(model, a)?.scaled(1.0 / b.eval_const(model))
        }
    };
    Some(form)
}

/// Like [`affine`], with an error naming `context` when it is not affine.
pub(crate) fn affine_or_err(model: &Model, expr: &Expr, context: &str) -> Result<Affine, RefError> {
    affine(model, expr).ok_or_else(|| RefError::NotAffine {
        context: context.to_string(),
    })
}

/// `q_full = E q + c`: how every joint depends on the independent coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingMap {
    /// The independent joints, in the order of `q`.
    pub independent: Vec<JointId>,
    /// `d q_full / d q`, `n_joints x n_independent`. Row `j` of an independent
    /// joint is a unit row; row `j` of a coupled joint holds its coefficients.
    pub e: DMatrix<f64>,
    /// The constant part, `n_joints` (zero for independent joints).
    pub c: DVector<f64>,
}

impl CouplingMap {
    /// Number of independent coordinates.
    pub fn n(&self) -> usize {
        self.independent.len()
    }

    /// `E q + c`.
    pub fn full(&self, q: &DVector<f64>) -> DVector<f64> {
        &self.e * q + &self.c
    }
}

/// Extract the coupling map of the model from the (affine) couplings.
pub fn coupling_map(model: &Model) -> Result<CouplingMap, RefError> {
    let independent = model.independent_joints();
    let n_full = model.joints.len();
    let mut e = DMatrix::zeros(n_full, independent.len());
    let mut c = DVector::zeros(n_full);
    for (k, j) in independent.iter().enumerate() {
        e[(j.0, k)] = 1.0;
    }
    for (j, joint) in model.joints.iter().enumerate() {
        let Some(expr) = &joint.coupling else {
            continue;
        };
        let context = format!("the coupling of joint `{}`", joint.name);
        let form = affine_or_err(model, expr, &context)?;
        for (other, &coeff) in form.coeffs.iter().enumerate() {
            if coeff != 0.0 && model.joints[other].coupling.is_some() {
                return Err(RefError::CouplingChain {
                    joint: joint.name.clone(),
                });
            }
        }
        for (k, ind) in independent.iter().enumerate() {
            e[(j, k)] = form.coeffs[ind.0];
        }
        c[j] = form.constant;
    }
    Ok(CouplingMap { independent, e, c })
}

/// The full joint vector (indexed by [`JointId`]) from the independent
/// coordinates `q`, by evaluating each coupling expression directly.
pub fn full_joint_values(model: &Model, q: &DVector<f64>) -> Result<DVector<f64>, RefError> {
    let independent = model.independent_joints();
    check_len("q", independent.len(), q.len())?;
    let mut q_full = DVector::zeros(model.joints.len());
    for (k, j) in independent.iter().enumerate() {
        q_full[j.0] = q[k];
    }
    for (j, joint) in model.joints.iter().enumerate() {
        let Some(expr) = &joint.coupling else {
            continue;
        };
        let touched_coupled = Cell::new(false);
        let lookup = |id: JointId| {
            if model.joints[id.0].coupling.is_some() {
                touched_coupled.set(true);
            }
            q_full[id.0]
        };
        let value = expr.eval(model, &lookup);
        if touched_coupled.get() {
            return Err(RefError::CouplingChain {
                joint: joint.name.clone(),
            });
        }
        q_full[j] = value;
    }
    Ok(q_full)
}

/// Evaluate an expression at the full joint vector.
pub fn eval_at(model: &Model, expr: &Expr, q_full: &DVector<f64>) -> f64 {
    expr.eval(model, &|j| q_full[j.0])
}

/// The gravity acceleration vector in the base frame (e.g. `[0, 0, -9.81]`).
pub fn gravity_vector(model: &Model) -> Vector3<f64> {
    Vector3::from_fn(|i, _| model.gravity[i].eval_const(model))
}

/// Inertial data of a body in its frame: mass, centre of mass, and inertia
/// tensor about the centre of mass (frame axes).
#[derive(Clone, Debug, PartialEq)]
pub struct LocalInertia {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

/// Evaluate the inertial data of a frame.
pub fn local_inertia(model: &Model, inertia: &Inertia) -> LocalInertia {
    LocalInertia {
        mass: inertia.mass.eval_const(model),
        com: Vector3::from_fn(|i, _| inertia.com[i].eval_const(model)),
        inertia: Matrix3::from_fn(|r, c| inertia.inertia[r][c].eval_const(model)),
    }
}

/// Evaluate an optional joint constant (friction, rotor inertia); absent is 0.
pub(crate) fn optional_const(model: &Model, expr: &Option<Expr>) -> f64 {
    expr.as_ref().map_or(0.0, |e| e.eval_const(model))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::*;
    use approx::assert_relative_eq;
    use model_dsl::JointKind;

    #[test]
    fn affine_extraction_agrees_with_evaluation() {
        let mut b = Builder::new("m");
        let p = b.param("p", 0.7);
        let x = b.joint("x", JointKind::Revolute);
        let y = b.joint("y", JointKind::Revolute);
        let model = b.build();
        // (2 x - y / p) * (pi / 3) - (-(x + 0.5)) / 4
        let e = sub(
            mul(sub(mul(num(2.0), jt(x)), div(jt(y), Expr::Param(p))), pi_over(3.0)),
            div(Expr::Neg(Box::new(add(jt(x), num(0.5)))), num(4.0)),
        );
        let form = affine(&model, &e).expect("affine");
        let third = std::f64::consts::PI / 3.0;
        assert_relative_eq!(form.coeffs[0], 2.0 * third + 0.25, epsilon = 1e-15);
        assert_relative_eq!(form.coeffs[1], -third / 0.7, epsilon = 1e-15);
        assert_relative_eq!(form.constant, 0.125, epsilon = 1e-15);
        let q = DVector::from_vec(vec![0.3, -1.7]);
        assert_relative_eq!(form.value(&q), eval_at(&model, &e, &q), epsilon = 1e-14);

        assert!(affine(&model, &mul(jt(x), jt(y))).is_none());
        assert!(affine(&model, &div(num(1.0), jt(x))).is_none());
    }

    #[test]
    fn coupling_map_of_the_tree() {
        let model = branching_tree(&mut Rng::new(1));
        let map = coupling_map(&model).unwrap();
        let names: Vec<&str> = map
            .independent
            .iter()
            .map(|j| model.joints[j.0].name.as_str())
            .collect();
        assert_eq!(names, ["j0", "j1", "j3", "j2", "j4", "j5"]);
        let jc = model.joint_by_name("jc").unwrap().0;
        let row: Vec<f64> = map.e.row(jc).iter().copied().collect();
        assert_eq!(row, [0.0, 2.0, -0.5, 0.0, 0.0, 0.0]);
        assert_eq!(map.c[jc], 0.3);

        let q = Rng::new(2).vector(6, -1.0, 1.0);
        let direct = full_joint_values(&model, &q).unwrap();
        assert_relative_eq!(direct, map.full(&q), epsilon = 1e-15);
        assert_relative_eq!(direct[jc], 0.3 + 2.0 * q[1] - 0.5 * q[2], epsilon = 1e-15);
    }

    #[test]
    fn coupling_errors() {
        let mut b = Builder::new("m");
        let x = b.joint("x", JointKind::Revolute);
        let y = b.coupled("y", JointKind::Revolute, mul(num(2.0), jt(x)));
        b.coupled("z", JointKind::Revolute, add(jt(y), num(1.0)));
        let model = b.build();
        let q = DVector::from_vec(vec![0.1]);
        assert!(matches!(coupling_map(&model), Err(RefError::CouplingChain { .. })));
        assert!(matches!(
            full_joint_values(&model, &q),
            Err(RefError::CouplingChain { .. })
        ));

        let mut b = Builder::new("m");
        let x = b.joint("x", JointKind::Revolute);
        b.coupled("y", JointKind::Revolute, mul(jt(x), jt(x)));
        let model = b.build();
        assert!(matches!(coupling_map(&model), Err(RefError::NotAffine { .. })));
        assert!(matches!(
            full_joint_values(&model, &DVector::zeros(2)),
            Err(RefError::Dimension { .. })
        ));
    }
}
