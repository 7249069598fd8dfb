//! Formulas: expressions of the generalized coordinates, their velocities
//! and the parameters, as written in energy expressions (`[lagrangian]`).
//!
//! A [`Formula`] is a small tree whose every node carries the byte span of
//! its text in the model file, so that a later pass (the code generator, or
//! another section that reuses formulas for a quantity of the coordinates,
//! such as a tendon length `l(q)`) can report an error at the column inside
//! the string. Values are in SI units (a literal `50 mm` arrives as `0.05`);
//! exponents are exact rationals, and parameters, coordinates and velocities
//! are resolved to typed indices. The front end has checked names, arity
//! and dimensions; nothing here depends on the symbolic engine.

use crate::ir::{JointId, Model, ParamId};
use std::ops::Range;

/// A function a formula may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sqrt(x)`, `x >= 0`.
    Sqrt,
    /// `sin(x)`, `x` an angle or a plain number.
    Sin,
    /// `cos(x)`.
    Cos,
    /// `tan(x)`.
    Tan,
    /// `exp(x)`, `x` a plain number.
    Exp,
    /// The natural logarithm `log(x)`, `x > 0` a plain number.
    Log,
    /// `atan2(y, x)`, the quadrant-correct angle of the point `(x, y)`;
    /// `y` and `x` of the same dimension.
    Atan2,
    /// `abs(x)`.
    Abs,
}

impl Func {
    /// Every function, in the order the docs list them.
    pub const ALL: [Func; 8] = [
        Func::Sqrt,
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Exp,
        Func::Log,
        Func::Atan2,
        Func::Abs,
    ];

    /// The name written in a model file.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sqrt => "sqrt",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Log => "log",
            Func::Atan2 => "atan2",
            Func::Abs => "abs",
        }
    }

    /// The function called `name`.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 => 2,
            _ => 1,
        }
    }

    /// Its value (f64, for validation and numeric references).
    pub fn apply(self, a: &[f64]) -> f64 {
        match self {
            Func::Sqrt => a[0].sqrt(),
            Func::Sin => a[0].sin(),
            Func::Cos => a[0].cos(),
            Func::Tan => a[0].tan(),
            Func::Exp => a[0].exp(),
            Func::Log => a[0].ln(),
            Func::Atan2 => a[0].atan2(a[1]),
            Func::Abs => a[0].abs(),
        }
    }
}

/// An exact rational exponent `num/den`, reduced, `den >= 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Exponent {
    /// Numerator (may be negative).
    pub num: i32,
    /// Denominator, at least 1.
    pub den: i32,
}

impl Exponent {
    /// Its value.
    pub fn value(self) -> f64 {
        f64::from(self.num) / f64::from(self.den)
    }
}

/// One node of a [`Formula`].
#[derive(Clone, Debug, PartialEq)]
pub enum FormulaNode {
    /// A finite number in SI units.
    Num(f64),
    /// The constant pi.
    Pi,
    /// A parameter (folded to its value unless it is runtime).
    Param(ParamId),
    /// A joint coordinate `q` (independent or coupled).
    Coord(JointId),
    /// The velocity `qd` of an independent joint, written `<joint>_d`.
    Rate(JointId),
    /// `-a`.
    Neg(Box<Formula>),
    /// `a + b`.
    Add(Box<Formula>, Box<Formula>),
    /// `a - b`.
    Sub(Box<Formula>, Box<Formula>),
    /// `a b`.
    Mul(Box<Formula>, Box<Formula>),
    /// `a / b`.
    Div(Box<Formula>, Box<Formula>),
    /// `a^(num/den)`.
    Pow(Box<Formula>, Exponent),
    /// `f(args)`, with as many arguments as [`Func::arity`].
    Call(Func, Vec<Formula>),
}

/// A span-carrying expression tree (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    /// What it is.
    pub node: FormulaNode,
    /// Byte offsets of its text in the model file (the whole string when
    /// the string has escapes, so offsets inside it are not known).
    pub span: Range<usize>,
}

impl Formula {
    /// Evaluate with parameters at their model values, coordinates from
    /// `q` and velocities from `qd` (both indexed by [`JointId`]). For
    /// validation and numeric references; never used by the symbolic path.
    pub fn eval(&self, model: &Model, q: &dyn Fn(JointId) -> f64, qd: &dyn Fn(JointId) -> f64) -> f64 {
        let e = |f: &Formula| f.eval(model, q, qd);
        match &self.node {
            FormulaNode::Num(v) => *v,
            FormulaNode::Pi => std::f64::consts::PI,
            FormulaNode::Param(p) => model.params[p.0].value,
            FormulaNode::Coord(j) => match &model.joints[j.0].coupling {
                Some(c) => c.eval(model, q),
                None => q(*j),
            },
            FormulaNode::Rate(j) => qd(*j),
            FormulaNode::Neg(a) => -e(a),
            FormulaNode::Add(a, b) => e(a) + e(b),
            FormulaNode::Sub(a, b) => e(a) - e(b),
            FormulaNode::Mul(a, b) => e(a) * e(b),
            FormulaNode::Div(a, b) => e(a) / e(b),
            FormulaNode::Pow(a, x) => pow(e(a), *x),
            FormulaNode::Call(f, args) => {
                let v: Vec<f64> = args.iter().map(e).collect();
                f.apply(&v)
            }
        }
    }

    /// Its direct parts (operands, arguments), in order.
    pub fn children(&self) -> Vec<&Formula> {
        match &self.node {
            FormulaNode::Num(_)
            | FormulaNode::Pi
            | FormulaNode::Param(_)
            | FormulaNode::Coord(_)
            | FormulaNode::Rate(_) => Vec::new(),
            FormulaNode::Neg(a) | FormulaNode::Pow(a, _) => vec![a],
            FormulaNode::Add(a, b) | FormulaNode::Sub(a, b) | FormulaNode::Mul(a, b) | FormulaNode::Div(a, b) => {
                vec![a, b]
            }
            FormulaNode::Call(_, args) => args.iter().collect(),
        }
    }

    /// Whether `hit` holds for its node or the node of one of its parts.
    pub fn any(&self, hit: &dyn Fn(&FormulaNode) -> bool) -> bool {
        hit(&self.node) || self.children().into_iter().any(|c| c.any(hit))
    }

    /// Whether a velocity occurs in it.
    pub fn mentions_rate(&self) -> bool {
        self.any(&|n| matches!(n, FormulaNode::Rate(_)))
    }
}

/// `x^(num/den)`: an integer power, a square root to an integer power, or
/// `exp(num/den ln x)` (defined for `x > 0`).
pub(crate) fn pow(x: f64, e: Exponent) -> f64 {
    match e.den {
        1 => x.powi(e.num),
        2 => x.sqrt().powi(e.num),
        _ => x.powf(e.value()),
    }
}

/// The energies of a model (the `[lagrangian]` section), in joules (`R` in
/// watts).
///
/// A model without frames is described by them alone: `M(q) = d^2T/dqd^2`,
/// `V(q)`, the dissipation force `dR/dqd` and the generalized input force
/// `B(q) u`. A model with frames takes its kinetic energy from its bodies
/// and adds `potential` and `dissipation` to its derived dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct Energies {
    /// Kinetic energy `T(q, qd)`, a quadratic form in the velocities
    /// (models without frames only).
    pub kinetic: Option<Formula>,
    /// Potential energy `V(q)`.
    pub potential: Option<Formula>,
    /// Rayleigh dissipation function `R(q, qd)`; the dissipative force is
    /// `dR/dqd`, opposing the motion.
    pub dissipation: Option<Formula>,
    /// The generalized input force `B(q) u`, if the file declares inputs.
    pub inputs: Option<Inputs>,
}

/// Named inputs `u` and their map `B(q)` (n x m, one row per independent
/// coordinate): the generalized force they apply is `B(q) u`.
#[derive(Clone, Debug, PartialEq)]
pub struct Inputs {
    /// The input names, in order (the entries of `u`).
    pub names: Vec<String>,
    /// `B(q)`, row-major: `map[i][k]` is the force on coordinate `i` per
    /// unit of input `k`.
    pub map: Vec<Vec<Formula>>,
}
