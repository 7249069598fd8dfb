//! Shared state of the validation pass: source, units, symbol table and
//! the diagnostics collected so far.

use crate::diag::Diag;
use crate::ir::{Expr, JointId, Param, ParamId, Units};
use crate::names::{
    control_character, describe_char, ident, is_control_char, is_keyword, rename_hint, symbol_problem, RESERVED_NAMES,
};
use crate::raw::Spanned;
use crate::units::Dim;
use std::collections::HashMap;
use std::ops::Range;

/// What a name in an expression refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sym {
    Param(ParamId),
    Joint(JointId),
    /// Declared, but its definition has errors (already reported):
    /// expressions using it fail silently instead of piling up errors.
    Poisoned,
}

pub(crate) struct Ctx<'a> {
    pub src: &'a str,
    pub units: Units,
    pub diags: Vec<Diag>,
    pub syms: HashMap<String, (Sym, Range<usize>)>,
    pub params: Vec<Param>,
    pub param_dims: Vec<Dim>,
    /// Dimension of each joint coordinate (`None`: generic, unchecked).
    pub joint_dims: Vec<Option<Dim>>,
    pub joint_names: Vec<String>,
    /// Every declared joint and parameter name with its span and kind
    /// (`"joint"`, `"parameter"`), in declaration order.
    pub declared: Vec<(String, Range<usize>, &'static str)>,
    /// The rolling contact joints lowered so far (for tendon routing).
    pub rolling: Vec<crate::rolling::RollingJoint>,
    /// The model is generated in f32: constant values must fit its range.
    pub f32_range: bool,
    /// The span of each frame's name (the first definition of a name).
    pub frame_spans: HashMap<String, Range<usize>>,
    /// The span of each frame listed in `[outputs]`, by output.
    pub output_spans: Vec<(crate::catalogue::FrameOutput, crate::ir::FrameId, Range<usize>)>,
}

impl<'a> Ctx<'a> {
    pub(crate) fn new(src: &'a str, units: Units) -> Ctx<'a> {
        Ctx {
            src,
            units,
            diags: Vec::new(),
            syms: HashMap::new(),
            params: Vec::new(),
            param_dims: Vec::new(),
            joint_dims: Vec::new(),
            joint_names: Vec::new(),
            declared: Vec::new(),
            rolling: Vec::new(),
            f32_range: false,
            frame_spans: HashMap::new(),
            output_spans: Vec::new(),
        }
    }

    pub(crate) fn push(&mut self, d: Diag) {
        self.diags.push(d);
    }

    /// Declare a name for expressions; reports clashes and bad spellings.
    /// Returns false (and declares nothing) when the name cannot be used.
    pub(crate) fn declare(&mut self, name: &str, span: Range<usize>, what: &'static str, sym: Sym) -> bool {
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
        if let Some(problem) = symbol_problem(name) {
            // Uses of the name stay quiet: the name is the error.
            self.syms.insert(name.to_string(), (Sym::Poisoned, span.clone()));
            let id = ident(name);
            let lower = name.to_ascii_lowercase();
            let label = if is_keyword(&lower) && lower != name {
                format!("`{lower}`: {problem}")
            } else if RESERVED_NAMES.contains(&id.as_str()) && id != name && !name.chars().all(|c| c == '_') {
                format!("`{id}` in generated code: {problem}")
            } else {
                problem.to_string()
            };
            self.push(
                Diag::new(format!("{what} name `{name}` cannot be used in generated code"))
                    .at(span, label)
                    .note(format!(
                        "joints and parameters become lower-case Rust identifiers (`_` at the ends and in runs dropped), \
                         which must not be Rust keywords, `_`, or names the generated functions use ({})",
                        RESERVED_NAMES.join(", ")
                    ))
                    .help(format!("rename it, e.g. `{}`", rename_hint(name))),
            );
            return false;
        }
        self.syms.insert(name.to_string(), (sym, span.clone()));
        self.declared.push((name.to_string(), span, what));
        true
    }

    /// Free text (`description`, `doc`): CRLF line endings become LF; line
    /// feeds and tabs are kept; any other control character is an error
    /// at the text (then the text is dropped).
    pub(crate) fn free_text(&mut self, text: &Spanned<String>, key: &str) -> String {
        let t = text.get_ref().replace("\r\n", "\n");
        let bad = t
            .char_indices()
            .find(|&(_, c)| c != '\n' && c != '\t' && is_control_char(c));
        if let Some((at, c)) = bad {
            self.push(
                Diag::new(format!("`{key}` contains the control character {}", describe_char(c)))
                    .at(text.span(), format!("character {} of the text", t[..at].chars().count() + 1))
                    .help("text may span lines (line feeds and tabs are fine) but holds no other control characters; remove it"),
            );
            return String::new();
        }
        t
    }

    /// Report a control character in a name; `true` when there is none.
    pub(crate) fn name_is_clean(&mut self, name: &str, span: Range<usize>, what: &str) -> bool {
        let Some((at, c)) = control_character(name) else {
            return true;
        };
        self.push(
            Diag::new(format!(
                "{what} name `{name}` contains the control character {}",
                describe_char(c)
            ))
            .at(
                span,
                format!("character {} of the name", name[..at].chars().count() + 1),
            )
            .help("names are one line of text without control characters; remove it"),
        );
        false
    }

    /// All declared names (for "did you mean").
    pub(crate) fn sym_names(&self) -> Vec<&str> {
        self.syms.keys().map(String::as_str).collect()
    }

    /// Evaluate a joint-free expression with parameters at their values
    /// (joints, if any, read as 0).
    pub(crate) fn eval(&self, e: &Expr) -> f64 {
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

pub(crate) fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}
