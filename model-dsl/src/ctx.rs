//! Shared state of the validation pass: source, units, symbol table and
//! the diagnostics collected so far.

use crate::diag::Diag;
use crate::ir::{Expr, JointId, Param, ParamId, Units};
use crate::units::Dim;
use std::collections::HashMap;
use std::ops::Range;

/// What a name in an expression refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sym {
    Param(ParamId),
    Joint(JointId),
    /// Declared, but its definition has errors (already reported):
    /// expressions using it fail silently instead of piling up errors.
    Poisoned,
}

pub struct Ctx<'a> {
    pub src: &'a str,
    pub units: Units,
    pub diags: Vec<Diag>,
    pub syms: HashMap<String, (Sym, Range<usize>)>,
    pub params: Vec<Param>,
    pub param_dims: Vec<Dim>,
    /// Dimension of each joint coordinate (`None`: generic, unchecked).
    pub joint_dims: Vec<Option<Dim>>,
    pub joint_names: Vec<String>,
}

impl<'a> Ctx<'a> {
    pub fn new(src: &'a str, units: Units) -> Ctx<'a> {
        Ctx {
            src,
            units,
            diags: Vec::new(),
            syms: HashMap::new(),
            params: Vec::new(),
            param_dims: Vec::new(),
            joint_dims: Vec::new(),
            joint_names: Vec::new(),
        }
    }

    pub fn push(&mut self, d: Diag) {
        self.diags.push(d);
    }

    /// Declare a name for expressions; reports clashes and bad spellings.
    /// Returns false (and declares nothing) when the name cannot be used.
    pub fn declare(&mut self, name: &str, span: Range<usize>, what: &str, sym: Sym) -> bool {
        if let Some((_, prev)) = self.syms.get(name).cloned() {
            // Both definitions are suspect now: uses of the name stay quiet.
            self.syms.insert(name.to_string(), (Sym::Poisoned, prev.clone()));
            self.push(
                Diag::new(format!("duplicate name `{name}`"))
                    .at(span, format!("this {what} is named `{name}`"))
                    .also(prev, "the name is already used here")
                    .help("parameters and joints share one namespace (expressions refer to both by name); rename one of them"),
            );
            return false;
        }
        if !is_identifier(name) {
            self.push(
                Diag::new(format!("`{name}` is not a valid {what} name"))
                    .at(span, "not an identifier")
                    .help("names used in expressions are letters, digits and `_`, not starting with a digit"),
            );
            return false;
        }
        if name == "pi" {
            self.push(
                Diag::new(format!("`pi` cannot be a {what} name"))
                    .at(span, "reserved for the constant pi")
                    .help("choose another name"),
            );
            return false;
        }
        self.syms.insert(name.to_string(), (sym, span));
        true
    }

    /// All declared names (for "did you mean").
    pub fn sym_names(&self) -> Vec<&str> {
        self.syms.keys().map(String::as_str).collect()
    }

    /// Evaluate a joint-free expression with parameters at their values
    /// (joints, if any, read as 0).
    pub fn eval(&self, e: &Expr) -> f64 {
        match e {
            Expr::Num(v) => *v,
            Expr::Pi => std::f64::consts::PI,
            Expr::Param(p) => self.params.get(p.0).map(|p| p.value).unwrap_or(f64::NAN),
            Expr::Joint(_) => 0.0,
            Expr::Neg(a) => -self.eval(a),
            Expr::Add(a, b) => self.eval(a) + self.eval(b),
            Expr::Sub(a, b) => self.eval(a) - self.eval(b),
            Expr::Mul(a, b) => self.eval(a) * self.eval(b),
            Expr::Div(a, b) => self.eval(a) / self.eval(b),
        }
    }
}

pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}
