//! Numeric fields: a TOML number or an expression string, lowered to an
//! SI [`Expr`] with a dimension check, name resolution and the rule that
//! joint coordinates appear only where allowed, and only affinely.

use crate::ctx::{Ctx, Sym};
use crate::diag::Diag;
use crate::expr::{parse, BinOp, Node};
use crate::ir::{AngleUnit, Expr, JointId};
use crate::names::did_you_mean;
use crate::raw::{Num, RawNum, Vec3};
use crate::units::{default_scaled, scaled, Dim, FieldKind, Unit};
use std::ops::Range;

/// What a numeric field expects.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Field<'f> {
    /// The key as written in the file, for messages (`theta`, `mass`, ...).
    pub name: &'f str,
    pub kind: FieldKind,
    /// May joint coordinates appear (affinely)?
    pub joints: bool,
    /// Only literals and `pi` (parameter definitions).
    pub consts_only: bool,
}

impl<'f> Field<'f> {
    pub(crate) fn new(name: &'f str, kind: FieldKind) -> Field<'f> {
        Field {
            name,
            kind,
            joints: false,
            consts_only: false,
        }
    }

    pub(crate) fn with_joints(mut self) -> Field<'f> {
        self.joints = true;
        self
    }
}

/// A lowered numeric field.
#[derive(Clone, Debug)]
pub(crate) struct Value {
    pub expr: Expr,
    /// Joints mentioned, with the source span of each mention.
    pub joints: Vec<(JointId, Range<usize>)>,
    /// Span of the whole value in the source.
    pub span: Range<usize>,
    /// Its dimension (`None`: unknown, from a generic joint).
    pub dim: Option<Dim>,
}

impl Value {
    pub(crate) fn distinct_joints(&self) -> Vec<JointId> {
        let mut v: Vec<JointId> = self.joints.iter().map(|j| j.0).collect();
        v.sort();
        v.dedup();
        v
    }
}

/// Maps offsets inside a TOML string to source offsets.
pub(crate) struct Mapper {
    /// Source offset of the string's first content byte, when offsets map
    /// one to one (no escapes).
    base: Option<usize>,
    whole: Range<usize>,
}

impl Mapper {
    pub(crate) fn new(src: &str, span: &Range<usize>) -> Mapper {
        let text = src.get(span.clone()).unwrap_or("");
        let base = if text.starts_with("\"\"\"") || text.starts_with("'''") {
            None
        } else if text.starts_with('\'') || (text.starts_with('"') && !text.contains('\\')) {
            Some(span.start + 1)
        } else {
            None
        };
        Mapper {
            base,
            whole: span.clone(),
        }
    }

    pub(crate) fn map(&self, r: Range<usize>) -> Range<usize> {
        match self.base {
            Some(b) => {
                let end = self.whole.end.saturating_sub(1).max(b);
                (b + r.start).min(end)..(b + r.end).min(end)
            }
            None => self.whole.clone(),
        }
    }
}

/// The analysis of a sub-expression.
struct Info {
    expr: Expr,
    /// `None`: unknown (generic joint), compatible with anything.
    dim: Option<Dim>,
    /// Mentions a joint (then it is affine in the joints).
    varies: bool,
    /// A number without a unit, possibly negated.
    bare: bool,
}

/// An error was reported (or a poisoned name was met): give up on this value.
struct Stop;

fn describe(d: Option<Dim>) -> String {
    d.map(Dim::describe).unwrap_or_else(|| "a generic coordinate".into())
}

impl Ctx<'_> {
    /// Lower a numeric field; `None` after reporting an error. A value
    /// without joints must evaluate to a finite number.
    pub(crate) fn num(&mut self, raw: &Num, f: Field) -> Option<Value> {
        let v = self.num_unchecked(raw, f)?;
        if v.joints.is_empty() {
            let x = self.eval(&v.expr);
            if !x.is_finite() {
                self.push(
                    Diag::new(format!("`{}` is not a finite number", f.name))
                        .at(v.span, format!("evaluates to {x}"))
                        .help("every value must be a finite number in SI units (m, kg, s, rad, N, Pa)"),
                );
                return None;
            }
            if self.f32_range && x.abs() > f64::from(f32::MAX) {
                self.push(beyond_f32(f.name, v.span.clone(), x));
                return None;
            }
        }
        Some(v)
    }

    fn num_unchecked(&mut self, raw: &Num, f: Field) -> Option<Value> {
        let span = raw.span();
        match raw.get_ref() {
            RawNum::Int(i) => Some(self.literal(*i as f64, span, f)),
            RawNum::Float(v) if v.is_finite() => Some(self.literal(*v, span, f)),
            RawNum::Float(v) => {
                self.push(
                    Diag::new(format!("`{}` is not a finite number", f.name))
                        .at(span, format!("`{v}` is not finite"))
                        .help("every value must be a finite number"),
                );
                None
            }
            RawNum::Wrong(found) => {
                self.push(
                    Diag::new(format!(
                        "wrong type for `{}`: expected a number or an expression string, found {found}",
                        f.name
                    ))
                    .at(span, "expected a number or a string")
                    .help(format!(
                        "`{}` is {}; write e.g. {}",
                        f.name,
                        describe(f.kind.dim()),
                        example(f.kind)
                    )),
                );
                None
            }
            RawNum::Str(s) => self.expression(s, span, f),
        }
    }

    fn literal(&self, v: f64, span: Range<usize>, f: Field) -> Value {
        Value {
            expr: default_scaled(v, f.kind, self.units),
            joints: Vec::new(),
            span,
            dim: Some(f.kind.dim().unwrap_or(Dim::NONE)),
        }
    }

    fn expression(&mut self, s: &str, span: Range<usize>, f: Field) -> Option<Value> {
        let m = Mapper::new(self.src, &span);
        let node = match parse(s) {
            Ok(n) => n,
            Err(e) => {
                let msg = format!("invalid expression in `{}`: {}", f.name, e.message);
                self.push(Diag::new(msg).at(m.map(e.span), e.label).help_opt(e.help));
                return None;
            }
        };
        if let Some(v) = node.bare_literal() {
            return Some(self.literal(v, span, f));
        }
        let mut joints = Vec::new();
        let info = self.analyze(&node, &m, f, &mut joints).ok()?;
        if let (Some(want), Some(got)) = (f.kind.dim(), info.dim) {
            if !want.compatible(got) {
                let mut d = Diag::new(format!(
                    "`{}` expects {}, found {}",
                    f.name,
                    want.describe(),
                    got.describe()
                ))
                .at(m.map(node.span()), format!("this is {}", got.describe()));
                if let Node::Ident { name, .. } = &node {
                    if let Some((Sym::Param(_), at)) = self.syms.get(name) {
                        d = d.also(at.clone(), format!("`{name}` is defined here"));
                    }
                }
                if got == Dim::NONE {
                    d = d.help("numbers inside an expression have no unit, nor do parameters defined without one; write the unit, e.g. `50 mm`, `90 deg`");
                } else {
                    d = d.help(format!("write e.g. {}", example(f.kind)));
                }
                self.push(d);
                return None;
            }
        }
        Some(Value {
            expr: info.expr,
            joints,
            span,
            dim: info.dim,
        })
    }

    fn analyze(
        &mut self,
        n: &Node,
        m: &Mapper,
        f: Field,
        joints: &mut Vec<(JointId, Range<usize>)>,
    ) -> Result<Info, Stop> {
        match n {
            Node::Num { value, unit, .. } => Ok(self.num_info(*value, unit.as_ref())),
            Node::Neg { inner, .. } => {
                if let Node::Num { value, unit, .. } = &**inner {
                    return Ok(self.num_info(-value, unit.as_ref()));
                }
                let i = self.analyze(inner, m, f, joints)?;
                Ok(Info {
                    expr: Expr::Neg(Box::new(i.expr)),
                    ..i
                })
            }
            Node::Ident { name, span } => self.ident(name, m.map(span.clone()), f, joints),
            Node::Pow { .. } | Node::Call { .. } => self.folded(n, m, f, joints),
            Node::Bin { op, lhs, rhs, span } => {
                let l = self.analyze(lhs, m, f, joints)?;
                let r = self.analyze(rhs, m, f, joints)?;
                let (ls, rs) = (m.map(lhs.span()), m.map(rhs.span()));
                match op {
                    BinOp::Add | BinOp::Sub => self.additive(*op, l, r, ls, rs),
                    BinOp::Mul => {
                        if l.varies && r.varies {
                            self.push(
                                Diag::new(format!(
                                    "`{}` must be affine in the joint coordinates",
                                    f.name
                                ))
                                .at(m.map(span.clone()), "a product of two joint-dependent terms")
                                .help("joints may be scaled by constants and added (`2*J1 + J2/3 + 5 deg`), not multiplied together"),
                            );
                            return Err(Stop);
                        }
                        Ok(Info {
                            expr: Expr::Mul(Box::new(l.expr), Box::new(r.expr)),
                            dim: l.dim.zip(r.dim).map(|(a, b)| a.mul(b)),
                            varies: l.varies || r.varies,
                            bare: false,
                        })
                    }
                    BinOp::Div => {
                        if r.varies {
                            self.push(
                                Diag::new(format!("`{}` must be affine in the joint coordinates", f.name))
                                    .at(rs, "division by a joint-dependent term")
                                    .help("divide joints by constants only (`J11/3`)"),
                            );
                            return Err(Stop);
                        }
                        if self.eval(&r.expr) == 0.0 {
                            self.push(Diag::new(format!("division by zero in `{}`", f.name)).at(rs, "this is zero"));
                            return Err(Stop);
                        }
                        Ok(Info {
                            expr: Expr::Div(Box::new(l.expr), Box::new(r.expr)),
                            dim: l.dim.zip(r.dim).map(|(a, b)| a.div(b)),
                            varies: l.varies,
                            bare: false,
                        })
                    }
                }
            }
        }
    }

    /// A power or function call of constants, folded to its value (the
    /// numeric fields' IR has neither; energy expressions keep them).
    fn folded(
        &mut self,
        n: &Node,
        m: &Mapper,
        f: Field,
        joints: &mut Vec<(JointId, Range<usize>)>,
    ) -> Result<Info, Stop> {
        let kids: Vec<&Node> = match n {
            Node::Pow { base, .. } => vec![&**base],
            Node::Call { args, .. } => args.iter().collect(),
            _ => Vec::new(),
        };
        let mut infos = Vec::with_capacity(kids.len());
        for k in kids {
            infos.push(self.analyze(k, m, f, joints)?);
        }
        let span = m.map(n.span());
        if infos.iter().any(|i| i.varies) {
            self.push(
                Diag::new(format!("`{}` must be affine in the joint coordinates", f.name))
                    .at(span, "a power or function of a joint coordinate")
                    .help("powers and functions of the coordinates are written in energy expressions (`[lagrangian]`); here joints may only be scaled and added"),
            );
            return Err(Stop);
        }
        if infos.iter().any(|i| self.mentions_runtime(&i.expr)) {
            self.push(
                Diag::new(format!("`{}` applies a power or function to a runtime parameter", f.name))
                    .at(span, "folded to a number at compile time")
                    .help("powers and functions in numeric fields are evaluated when the model is compiled; make the parameter a compile-time one, or write the field without them"),
            );
            return Err(Stop);
        }
        let dims: Vec<Option<Dim>> = infos.iter().map(|i| i.dim).collect();
        let vals: Vec<f64> = infos.iter().map(|i| self.eval(&i.expr)).collect();
        let (dim, value) = match n {
            Node::Pow { exp, .. } => (
                crate::energies::pow_dim(dims[0], *exp),
                crate::formula::pow(vals[0], *exp),
            ),
            Node::Call { func, .. } => (crate::energies::call_dim(*func, &dims), func.apply(&vals)),
            _ => (Ok(None), f64::NAN),
        };
        match dim {
            Ok(dim) => Ok(Info {
                expr: Expr::Num(value),
                dim,
                varies: false,
                bare: false,
            }),
            Err(msg) => {
                self.push(Diag::new(msg.0).at(span, msg.1).help(msg.2));
                Err(Stop)
            }
        }
    }

    fn mentions_runtime(&self, e: &Expr) -> bool {
        match e {
            Expr::Param(p) => self.params.get(p.0).is_some_and(|p| p.runtime),
            Expr::Num(_) | Expr::Pi | Expr::Joint(_) => false,
            Expr::Neg(a) => self.mentions_runtime(a),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                self.mentions_runtime(a) || self.mentions_runtime(b)
            }
        }
    }

    fn num_info(&self, v: f64, unit: Option<&Unit>) -> Info {
        match unit {
            Some(u) => Info {
                expr: scaled(v, u),
                dim: Some(u.dim),
                varies: false,
                bare: false,
            },
            None => Info {
                expr: Expr::Num(v),
                dim: Some(Dim::NONE),
                varies: false,
                bare: true,
            },
        }
    }

    fn additive(&mut self, op: BinOp, l: Info, r: Info, ls: Range<usize>, rs: Range<usize>) -> Result<Info, Stop> {
        let verb = if op == BinOp::Add { "add" } else { "subtract" };
        if let (Some(a), Some(b)) = (l.dim, r.dim) {
            if !a.compatible(b) {
                let help = if l.bare || r.bare {
                    "numbers inside an expression have no unit: write it, e.g. `A1 + 5 mm`"
                } else {
                    "both sides of `+` and `-` must be the same kind of quantity"
                };
                self.push(
                    Diag::new(format!("cannot {verb} {} and {}", a.describe(), b.describe()))
                        .at(ls, format!("this is {}", a.describe()))
                        .also(rs, format!("this is {}", b.describe()))
                        .help(help),
                );
                return Err(Stop);
            }
            // `J41 + 90` in a file whose angles are in degrees: 90 what?
            if self.units.angle == AngleUnit::Deg {
                let bare_vs_angle = |x: &Info, y: &Info| x.bare && y.dim.is_some_and(|d| d.a != 0);
                let bad = if bare_vs_angle(&l, &r) {
                    Some(ls.clone())
                } else if bare_vs_angle(&r, &l) {
                    Some(rs.clone())
                } else {
                    None
                };
                if let Some(at) = bad {
                    let text = self.src.get(at.clone()).unwrap_or("").to_string();
                    self.push(
                        Diag::new(format!("number without a unit next to an angle: `{text}`"))
                            .at(at, "radians or degrees?")
                            .help(format!("inside an expression a plain number is read in radians, although this file's default angle unit is deg; write `{text} deg` or `{text} rad`")),
                    );
                    return Err(Stop);
                }
            }
        }
        let dim = match (l.dim, r.dim) {
            (Some(a), Some(b)) => Some(if a.a != 0 { a } else { b }),
            (a, b) => a.or(b),
        };
        let (a, b) = (Box::new(l.expr), Box::new(r.expr));
        Ok(Info {
            expr: if op == BinOp::Add {
                Expr::Add(a, b)
            } else {
                Expr::Sub(a, b)
            },
            dim,
            varies: l.varies || r.varies,
            bare: false,
        })
    }

    fn ident(
        &mut self,
        name: &str,
        span: Range<usize>,
        f: Field,
        joints: &mut Vec<(JointId, Range<usize>)>,
    ) -> Result<Info, Stop> {
        if name == "pi" {
            return Ok(Info {
                expr: Expr::Pi,
                dim: Some(Dim::NONE),
                varies: false,
                bare: false,
            });
        }
        if f.consts_only {
            self.push(
                Diag::new(format!("a parameter value cannot refer to `{name}`"))
                    .at(span, "not a constant")
                    .help("parameter values are numbers with units and `pi`, e.g. `\"50 mm\"`, `\"pi/4\"`"),
            );
            return Err(Stop);
        }
        match self.syms.get(name).map(|s| s.0) {
            Some(Sym::Param(p)) => Ok(Info {
                expr: Expr::Param(p),
                dim: Some(self.param_dims[p.0]),
                varies: false,
                bare: false,
            }),
            Some(Sym::Joint(j)) if f.joints => {
                joints.push((j, span));
                Ok(Info {
                    expr: Expr::Joint(j),
                    dim: self.joint_dims[j.0],
                    varies: true,
                    bare: false,
                })
            }
            Some(Sym::Joint(_)) => {
                self.push(
                    Diag::new(format!("joint `{name}` cannot be used in `{}`", f.name))
                        .at(span, "a joint coordinate")
                        .help("joint coordinates may appear only in DH `theta` and `d`, in a frame's `axis_angle.angle` and `translation`, and in `coupling`"),
                );
                Err(Stop)
            }
            Some(Sym::Poisoned) => Err(Stop),
            None => {
                let names = self.sym_names();
                let hint = did_you_mean(name, names.iter().copied().chain(["pi"]));
                let mut d =
                    Diag::new(format!("unknown name `{name}` in `{}`", f.name)).at(span, "not a parameter or joint");
                d = match hint {
                    Some(h) => d.help(h),
                    None => d.help("declare it in `[params]` or `[joints]`"),
                };
                self.push(d);
                Err(Stop)
            }
        }
    }

    /// A field that must not mention joints, evaluated (parameters at
    /// their values). Reports a non-finite result.
    pub(crate) fn constant(&mut self, raw: &Num, f: Field) -> Option<(Value, f64)> {
        let v = self.num(raw, f)?;
        let x = self.eval(&v.expr);
        if !x.is_finite() {
            self.push(
                Diag::new(format!("`{}` is not a finite number", f.name)).at(v.span, format!("evaluates to {x}")),
            );
            return None;
        }
        Some((v, x))
    }

    /// A field of three numbers (`[x, y, z]`).
    pub(crate) fn vec3(&mut self, raw: &Vec3, f: Field) -> Option<[Value; 3]> {
        let items = raw.get_ref();
        if items.len() != 3 {
            self.push(
                Diag::new(format!("`{}` needs 3 values, found {}", f.name, items.len()))
                    .at(raw.span(), "expected `[x, y, z]`"),
            );
            return None;
        }
        let a = self.num(&items[0], f);
        let b = self.num(&items[1], f);
        let c = self.num(&items[2], f);
        Some([a?, b?, c?])
    }

    /// Three constant numbers.
    pub(crate) fn const_vec3(&mut self, raw: &Vec3, f: Field) -> Option<([Expr; 3], [f64; 3])> {
        let [a, b, c] = self.vec3(raw, f)?;
        let mut out = [0.0; 3];
        for (o, v) in out.iter_mut().zip([&a, &b, &c]) {
            *o = self.eval(&v.expr);
            if !o.is_finite() {
                self.push(Diag::new(format!("`{}` is not a finite number", f.name)).at(v.span.clone(), "not finite"));
                return None;
            }
        }
        Some(([a.expr, b.expr, c.expr], out))
    }
}

/// A constant value the f32 kernels cannot hold.
fn beyond_f32(name: &str, span: Range<usize>, x: f64) -> Diag {
    Diag::new(format!("`{name}` is {x:e}, beyond the range of f32"))
        .at(
            span,
            format!("larger in magnitude than f32's largest value, {:e}", f32::MAX),
        )
        .help(
            "the model is generated in f32 (`precisions` in [model], or a build script's `Config::precisions`); rescale the value or its units, \
             or generate f64 only: precisions = [\"f64\"]",
        )
}

/// An example value for help texts.
pub(crate) fn example(k: FieldKind) -> &'static str {
    match k {
        FieldKind::Length => "`0.05`, `\"50 mm\"` or `\"2*A1\"`",
        FieldKind::Angle => "`90`, `\"90 deg\"`, `\"pi/2\"` or `\"J1 + 5 deg\"`",
        FieldKind::Mass => "`0.16` or `\"160 g\"`",
        FieldKind::Inertia => "`1.2e-4` or `\"120 kg*mm^2\"`",
        FieldKind::Acceleration => "`-9.81` or `\"-9.81 m/s^2\"`",
        FieldKind::Curvature => "`5` or `\"5 1/m\"`",
        FieldKind::Dimensionless => "`1` or `\"0.5\"`",
        _ => "a number in SI units",
    }
}

#[cfg(test)]
#[path = "numeric_tests.rs"]
mod tests;
