//! The `[lagrangian]` section: energy expressions parsed into
//! [`Formula`]s, with name resolution (parameters, coordinates, velocities
//! `<joint>_d`), dimension checks (`T`, `V` in J, `R` in W), the rule that
//! `T` is a quadratic form in the velocities and `V` and `B(q)` do not
//! mention them, and the dimension rules of powers and functions shared
//! with the numeric fields.

use crate::ctx::{Ctx, Sym};
use crate::diag::Diag;
use crate::expr::{parse, BinOp, Node};
use crate::formula::{Energies, Exponent, Formula, FormulaNode, Func, Inputs};
use crate::ir::Joint;
use crate::names::did_you_mean;
use crate::numeric::Mapper;
use crate::raw::{Checked, RawLagrangian, Spanned};
use crate::units::{dim, scaled_value, Dim};
use std::ops::Range;

/// Joules.
const ENERGY: Dim = dim(2, 1, -2, 0);
/// Watts.
const POWER: Dim = dim(2, 1, -3, 0);
const TIME: Dim = dim(0, 0, 1, 0);

/// A dimension error: (message, label, help).
pub(crate) type DimError = (String, String, String);

/// The dimension of `d^(num/den)`: every exponent times `num` must divide
/// by `den` (angles, dimensionless, are let through).
pub(crate) fn pow_dim(d: Option<Dim>, e: Exponent) -> Result<Option<Dim>, DimError> {
    let Some(d) = d else { return Ok(None) };
    let (p, q) = (e.num, e.den);
    let scale = |x: i8| -> Option<i8> {
        let v = i32::from(x) * p;
        (v % q == 0).then(|| i8::try_from(v / q).ok()).flatten()
    };
    match (scale(d.l), scale(d.m), scale(d.t)) {
        (Some(l), Some(m), Some(t)) => Ok(Some(dim(l, m, t, scale(d.a).unwrap_or(0)))),
        _ => Err((
            format!("cannot raise {} to the power {}/{}", d.describe(), e.num, e.den),
            format!("{} to the power {}/{}", d.describe(), e.num, e.den),
            "the result would have a fractional unit; check the exponent, or raise a combination whose unit allows it (`sqrt(k/m)`)".into(),
        )),
    }
}

/// The dimension of `f(args)`.
pub(crate) fn call_dim(f: Func, args: &[Option<Dim>]) -> Result<Option<Dim>, DimError> {
    let plain = |d: Option<Dim>| d.is_none_or(|d| d.compatible(Dim::NONE));
    match f {
        Func::Sqrt => pow_dim(args[0], Exponent { num: 1, den: 2 }),
        Func::Abs => Ok(args[0]),
        Func::Sin | Func::Cos | Func::Tan | Func::Exp | Func::Log => {
            if plain(args[0]) {
                Ok(Some(Dim::NONE))
            } else {
                let d = args[0].map(Dim::describe).unwrap_or_default();
                Err((
                    format!("`{}` of {d}", f.name()),
                    format!("the argument is {d}"),
                    format!(
                        "`{}` takes an angle or a plain number; divide by a parameter of the same unit, e.g. `{}(x/L)`",
                        f.name(),
                        f.name()
                    ),
                ))
            }
        }
        Func::Atan2 => match (args[0], args[1]) {
            (Some(a), Some(b)) if !a.compatible(b) => Err((
                format!("`atan2` of {} and {}", a.describe(), b.describe()),
                format!("{} and {}", a.describe(), b.describe()),
                "`atan2(y, x)` takes two quantities of the same unit".into(),
            )),
            _ => Ok(Some(Dim::ANGLE)),
        },
    }
}

/// The analysis of a sub-expression.
struct F {
    f: Formula,
    dim: Option<Dim>,
    /// A number without a unit, possibly negated.
    bare: bool,
}

/// An error was reported (or a poisoned name was met).
struct Stop;

/// What one energy expression is.
#[derive(Clone, Copy)]
pub(crate) struct Key {
    pub(crate) name: &'static str,
    /// The dimension it must have (`None`: unchecked).
    pub(crate) want: Option<Dim>,
    /// May velocities appear?
    pub(crate) rates: bool,
}

struct Pass<'c, 'a> {
    cx: &'c mut Ctx<'a>,
    joints: &'c [Joint],
    m: Mapper,
    key: Key,
}

/// Validate the `[lagrangian]` section. `has_frames`: the model also has
/// frames (a hybrid model: no `kinetic`, the bodies give it).
pub(crate) fn lower(
    cx: &mut Ctx,
    raw: Option<&Spanned<Checked<RawLagrangian>>>,
    joints: &[Joint],
    has_frames: bool,
) -> Option<Energies> {
    let sec = raw?;
    let Checked::Ok(r) = sec.get_ref() else { return None };
    let kinetic = r.kinetic.as_ref().and_then(|k| {
        if has_frames {
            cx.push(
                Diag::new("`kinetic` in a model with frames")
                    .at(k.span(), "the bodies of the frames already give the kinetic energy")
                    .help("a model with frames adds `potential` and `dissipation` to the dynamics of its bodies; write `kinetic` only in a model described by its energies alone (no [[chain]] or [[frame]])"),
            );
            return None;
        }
        let t = expression(cx, joints, k, Key { name: "kinetic", want: Some(ENERGY), rates: true })?;
        let ok = crate::quadratic::check(cx, &t);
        if ok {
            crate::quadratic::check_definite(cx, joints, &t);
        }
        ok.then_some(t)
    });
    if !has_frames && r.kinetic.is_none() {
        cx.push(
            Diag::new("a model without frames needs a kinetic energy")
                .at(
                    sec.span().start..sec.span().start + "[lagrangian]".len().min(sec.span().len()),
                    "no `kinetic` here",
                )
                .help(
                    "write the kinetic energy as a quadratic form in the velocities, e.g. `kinetic = \"0.5*m*x_d^2\"`",
                ),
        );
    }
    let potential = r.potential.as_ref().and_then(|v| {
        expression(
            cx,
            joints,
            v,
            Key {
                name: "potential",
                want: Some(ENERGY),
                rates: false,
            },
        )
    });
    let dissipation = r.dissipation.as_ref().and_then(|v| {
        expression(
            cx,
            joints,
            v,
            Key {
                name: "dissipation",
                want: Some(POWER),
                rates: true,
            },
        )
    });
    let inputs = inputs(cx, r, joints);
    if let (true, Some(i)) = (has_frames, &r.inputs) {
        cx.push(
            Diag::new("`inputs` in a model with frames")
                .at(i.span(), "inputs are for models described by their energies alone")
                .help("a model with frames takes joint torques `tau` in its dynamics kernels; remove `inputs` and `input_map`"),
        );
    }
    Some(Energies {
        kinetic,
        potential,
        dissipation,
        inputs,
    })
}

fn inputs(cx: &mut Ctx, r: &RawLagrangian, joints: &[Joint]) -> Option<Inputs> {
    let (names, map) = match (&r.inputs, &r.input_map) {
        (None, None) => return None,
        (Some(n), Some(m)) => (n, m),
        (Some(n), None) => {
            cx.push(
                Diag::new("`inputs` without `input_map`")
                    .at(n.span(), "these inputs act on nothing")
                    .help("add `input_map`: one row per coordinate, one entry per input, e.g. `input_map = [[\"1\"], [\"0\"]]`"),
            );
            return None;
        }
        (None, Some(m)) => {
            cx.push(
                Diag::new("`input_map` without `inputs`")
                    .at(m.span(), "a map of unnamed inputs")
                    .help("name the inputs, e.g. `inputs = [\"force\"]`"),
            );
            return None;
        }
    };
    let n = joints.iter().filter(|j| j.coupling.is_none()).count();
    let mut ok = true;
    let mut out_names: Vec<String> = Vec::new();
    if names.get_ref().is_empty() {
        cx.push(
            Diag::new("`inputs` is empty")
                .at(names.span(), "no input")
                .help("name at least one input, or remove `inputs` and `input_map`"),
        );
        ok = false;
    }
    for nm in names.get_ref() {
        let s = nm.get_ref();
        if !crate::ctx::is_identifier(s) {
            cx.push(
                Diag::new(format!("`{s}` is not a valid input name"))
                    .at(nm.span(), "not an identifier")
                    .help("input names are letters, digits and `_`, not starting with a digit"),
            );
            ok = false;
        } else if out_names.iter().any(|o| o == s) {
            cx.push(Diag::new(format!("input `{s}` is listed twice")).at(nm.span(), "listed again"));
            ok = false;
        }
        out_names.push(s.clone());
    }
    let rows = map.get_ref();
    if rows.len() != n {
        cx.push(
            Diag::new(format!(
                "`input_map` needs {n} rows (one per independent coordinate), found {}",
                rows.len()
            ))
            .at(map.span(), format!("{} rows", rows.len()))
            .help("row i holds the generalized force on coordinate i per unit of each input"),
        );
        return None;
    }
    let mut out = Vec::with_capacity(n);
    for row in rows {
        if row.get_ref().len() != out_names.len() {
            cx.push(
                Diag::new(format!(
                    "`input_map` rows need {} entries (one per input), found {}",
                    out_names.len(),
                    row.get_ref().len()
                ))
                .at(row.span(), format!("{} entries", row.get_ref().len())),
            );
            ok = false;
            continue;
        }
        let mut r = Vec::new();
        for e in row.get_ref() {
            match expression(
                cx,
                joints,
                e,
                Key {
                    name: "input_map",
                    want: None,
                    rates: false,
                },
            ) {
                Some(f) => r.push(f),
                None => ok = false,
            }
        }
        out.push(r);
    }
    ok.then_some(Inputs {
        names: out_names,
        map: out,
    })
}

/// Parse, resolve and check one expression string.
pub(crate) fn expression(cx: &mut Ctx, joints: &[Joint], raw: &Spanned<String>, key: Key) -> Option<Formula> {
    let m = Mapper::new(cx.src, &raw.span());
    let node = match parse(raw.get_ref()) {
        Ok(n) => n,
        Err(e) => {
            let msg = format!("invalid expression in `{}`: {}", key.name, e.message);
            cx.push(Diag::new(msg).at(m.map(e.span), e.label).help_opt(e.help));
            return None;
        }
    };
    let mut p = Pass { cx, joints, m, key };
    let out = p.analyze(&node).ok()?;
    if let (Some(want), Some(got)) = (key.want, out.dim) {
        if !want.compatible(got) {
            let what = if key.name == "dissipation" {
                "a power (W = J/s): the Rayleigh dissipation function"
            } else if key.name == "length" {
                "a length (m): the element's part of the tendon length"
            } else {
                "an energy (J = kg m^2/s^2)"
            };
            p.cx.push(
                Diag::new(format!("`{}` must be {what}, found {}", key.name, got.describe()))
                    .at(out.f.span.clone(), format!("this is {}", got.describe()))
                    .help("check the units of the parameters (`m = \"1.2 kg\"`, `l = \"0.5 m\"`) and of the coordinates (revolute: rad, prismatic: m); velocities are those units per second"),
            );
            return None;
        }
    }
    Some(out.f)
}

impl Pass<'_, '_> {
    fn node(&self, node: FormulaNode, span: &Range<usize>) -> Formula {
        Formula {
            node,
            span: self.m.map(span.clone()),
        }
    }

    fn analyze(&mut self, n: &Node) -> Result<F, Stop> {
        match n {
            Node::Num { value, unit, span } => Ok(match unit {
                Some(u) => F {
                    f: self.node(FormulaNode::Num(scaled_value(&crate::units::scaled(*value, u))), span),
                    dim: Some(u.dim),
                    bare: false,
                },
                None => F {
                    f: self.node(FormulaNode::Num(*value), span),
                    dim: Some(Dim::NONE),
                    bare: true,
                },
            }),
            Node::Ident { name, span } => self.ident(name, span),
            Node::Neg { inner, span } => {
                let i = self.analyze(inner)?;
                Ok(F {
                    f: self.node(FormulaNode::Neg(Box::new(i.f)), span),
                    dim: i.dim,
                    bare: i.bare,
                })
            }
            Node::Bin { op, lhs, rhs, span } => {
                let l = self.analyze(lhs)?;
                let r = self.analyze(rhs)?;
                let (a, b) = (Box::new(l.f), Box::new(r.f));
                let (node, dim) = match op {
                    BinOp::Add | BinOp::Sub => {
                        if let (Some(x), Some(y)) = (l.dim, r.dim) {
                            if !x.compatible(y) {
                                let verb = if *op == BinOp::Add { "add" } else { "subtract" };
                                let help = if l.bare || r.bare {
                                    "numbers inside an expression have no unit: write it (`0.1 m`) or use a parameter"
                                } else {
                                    "both sides of `+` and `-` must be the same kind of quantity"
                                };
                                self.cx.push(
                                    Diag::new(format!("cannot {verb} {} and {}", x.describe(), y.describe()))
                                        .at(a.span.clone(), format!("this is {}", x.describe()))
                                        .also(b.span.clone(), format!("this is {}", y.describe()))
                                        .help(help),
                                );
                                return Err(Stop);
                            }
                        }
                        let dim = match (l.dim, r.dim) {
                            (Some(x), Some(y)) => Some(if x.a != 0 { x } else { y }),
                            (x, y) => x.or(y),
                        };
                        let node = if *op == BinOp::Add {
                            FormulaNode::Add(a, b)
                        } else {
                            FormulaNode::Sub(a, b)
                        };
                        (node, dim)
                    }
                    BinOp::Mul => (FormulaNode::Mul(a, b), l.dim.zip(r.dim).map(|(x, y)| x.mul(y))),
                    BinOp::Div => {
                        if self.const_value(&b) == Some(0.0) {
                            self.cx.push(
                                Diag::new(format!("division by zero in `{}`", self.key.name))
                                    .at(b.span.clone(), "this is zero"),
                            );
                            return Err(Stop);
                        }
                        (FormulaNode::Div(a, b), l.dim.zip(r.dim).map(|(x, y)| x.div(y)))
                    }
                };
                Ok(F {
                    f: self.node(node, span),
                    dim,
                    bare: false,
                })
            }
            Node::Pow { base, exp, span } => {
                let b = self.analyze(base)?;
                let dim = self.dim_ok(pow_dim(b.dim, *exp), span)?;
                Ok(F {
                    f: self.node(FormulaNode::Pow(Box::new(b.f), *exp), span),
                    dim,
                    bare: false,
                })
            }
            Node::Call { func, args, span } => {
                let mut fs = Vec::with_capacity(args.len());
                let mut dims = Vec::with_capacity(args.len());
                for a in args {
                    let x = self.analyze(a)?;
                    dims.push(x.dim);
                    fs.push(x.f);
                }
                let dim = self.dim_ok(call_dim(*func, &dims), span)?;
                Ok(F {
                    f: self.node(FormulaNode::Call(*func, fs), span),
                    dim,
                    bare: false,
                })
            }
        }
    }

    fn dim_ok(&mut self, r: Result<Option<Dim>, DimError>, span: &Range<usize>) -> Result<Option<Dim>, Stop> {
        r.map_err(|(msg, label, help)| {
            self.cx
                .push(Diag::new(msg).at(self.m.map(span.clone()), label).help(help));
            Stop
        })
    }

    /// The value of a formula without coordinates or velocities.
    fn const_value(&self, f: &Formula) -> Option<f64> {
        let c = |x: &Formula| self.const_value(x);
        Some(match &f.node {
            FormulaNode::Num(v) => *v,
            FormulaNode::Pi => std::f64::consts::PI,
            FormulaNode::Param(p) => self.cx.params.get(p.0)?.value,
            FormulaNode::Coord(_) | FormulaNode::Rate(_) => return None,
            FormulaNode::Neg(a) => -c(a)?,
            FormulaNode::Add(a, b) => c(a)? + c(b)?,
            FormulaNode::Sub(a, b) => c(a)? - c(b)?,
            FormulaNode::Mul(a, b) => c(a)? * c(b)?,
            FormulaNode::Div(a, b) => c(a)? / c(b)?,
            FormulaNode::Pow(a, e) => crate::formula::pow(c(a)?, *e),
            FormulaNode::Call(func, args) => {
                let v: Option<Vec<f64>> = args.iter().map(c).collect();
                func.apply(&v?)
            }
        })
    }

    fn ident(&mut self, name: &str, span: &Range<usize>) -> Result<F, Stop> {
        let at = self.m.map(span.clone());
        if name == "pi" {
            return Ok(F {
                f: self.node(FormulaNode::Pi, span),
                dim: Some(Dim::NONE),
                bare: false,
            });
        }
        match self.cx.syms.get(name).map(|s| s.0) {
            Some(Sym::Param(p)) => {
                return Ok(F {
                    f: self.node(FormulaNode::Param(p), span),
                    dim: Some(self.cx.param_dims[p.0]),
                    bare: false,
                })
            }
            Some(Sym::Joint(j)) => {
                return Ok(F {
                    f: self.node(FormulaNode::Coord(j), span),
                    dim: self.cx.joint_dims[j.0],
                    bare: false,
                })
            }
            Some(Sym::Poisoned) => return Err(Stop),
            None => {}
        }
        let rate = name
            .strip_suffix("_d")
            .and_then(|stem| match self.cx.syms.get(stem).map(|s| s.0) {
                Some(Sym::Joint(j)) => Some((stem, j)),
                _ => None,
            });
        if let Some((stem, j)) = rate {
            if !self.key.rates {
                self.cx.push(
                    Diag::new(format!("`{}` cannot depend on velocities", self.key.name))
                        .at(at, format!("the velocity of joint `{stem}`"))
                        .help(if self.key.name == "potential" {
                            "the potential energy is a function of the coordinates only; velocity terms belong in `kinetic` (or `dissipation`)"
                        } else {
                            "the input map `B(q)` is a function of the coordinates only"
                        }),
                );
                return Err(Stop);
            }
            if self.joints[j.0].coupling.is_some() {
                self.cx.push(
                    Diag::new(format!("the velocity of coupled joint `{stem}` cannot be used"))
                        .at(at, "a coupled joint")
                        .help("write it through the velocities of the independent joints it is coupled to"),
                );
                return Err(Stop);
            }
            return Ok(F {
                f: self.node(FormulaNode::Rate(j), span),
                dim: self.cx.joint_dims[j.0].map(|d| d.div(TIME)),
                bare: false,
            });
        }
        let mut names: Vec<String> = self.cx.sym_names().into_iter().map(str::to_string).collect();
        names.extend(self.cx.joint_names.iter().map(|j| format!("{j}_d")));
        names.extend(Func::ALL.iter().map(|f| f.name().to_string()));
        names.push("pi".into());
        names.sort();
        let hint = did_you_mean(name, names.iter().map(String::as_str));
        let d = Diag::new(format!("unknown name `{name}` in `{}`", self.key.name))
            .at(at, "not a parameter, joint or joint velocity");
        self.cx.push(match hint {
            Some(h) => d.help(h),
            None => d.help("declare it in `[params]` or `[joints]`; the velocity of joint `x` is `x_d`"),
        });
        Err(Stop)
    }
}
