//! The expression language of numeric fields: a recursive-descent parser.
//!
//! ```text
//! expr    := term   (('+' | '-') term)*
//! term    := unary  (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := atom ['^' exponent]
//! exponent:= ['-'] digits | '(' ['-'] digits ['/' digits] ')'
//! atom    := number [unit] | identifier | func '(' expr (',' expr)* ')' | '(' expr ')'
//! func    := sqrt | sin | cos | tan | exp | log | atan2 | abs
//! number  := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits]   (also `.5`, `5.`)
//! ident   := [A-Za-z_][A-Za-z0-9_]*
//! ```
//!
//! A unit (see [`crate::units::parse_unit`]) binds to the number literal
//! right before it (so `2 m^2` is an area, while `L^2` squares the
//! parameter `L`). `^` binds tighter than a sign: `-x^2` is `-(x^2)`.
//! Exponents are exact rationals. Spans are byte offsets into the
//! expression string.

use crate::formula::{Exponent, Func};
use crate::names::did_you_mean;
use crate::units::Unit;
use std::ops::Range;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

/// A parsed expression, with spans into the expression string.
#[derive(Debug, PartialEq)]
pub(crate) enum Node {
    Num {
        value: f64,
        unit: Option<Unit>,
        span: Range<usize>,
    },
    Ident {
        name: String,
        span: Range<usize>,
    },
    Neg {
        inner: Box<Node>,
        span: Range<usize>,
    },
    Bin {
        op: BinOp,
        lhs: Box<Node>,
        rhs: Box<Node>,
        span: Range<usize>,
    },
    Pow {
        base: Box<Node>,
        exp: Exponent,
        span: Range<usize>,
    },
    Call {
        func: Func,
        args: Vec<Node>,
        span: Range<usize>,
    },
}

impl Node {
    pub(crate) fn span(&self) -> Range<usize> {
        match self {
            Node::Num { span, .. }
            | Node::Ident { span, .. }
            | Node::Neg { span, .. }
            | Node::Bin { span, .. }
            | Node::Pow { span, .. }
            | Node::Call { span, .. } => span.clone(),
        }
    }

    /// The same node, covering `span` (its text with enclosing parentheses).
    fn spanning(mut self, to: Range<usize>) -> Node {
        match &mut self {
            Node::Num { span, .. }
            | Node::Ident { span, .. }
            | Node::Neg { span, .. }
            | Node::Bin { span, .. }
            | Node::Pow { span, .. }
            | Node::Call { span, .. } => *span = to,
        }
        self
    }

    /// A number without unit, possibly negated: the only form that takes
    /// the field's default unit.
    pub(crate) fn bare_literal(&self) -> Option<f64> {
        match self {
            Node::Num { value, unit: None, .. } => Some(*value),
            Node::Neg { inner, .. } => inner.bare_literal().map(|v| -v),
            _ => None,
        }
    }
}

/// A syntax error at `span` (offsets in the expression string).
#[derive(Debug, PartialEq)]
pub(crate) struct ParseError {
    pub message: String,
    pub label: String,
    pub span: Range<usize>,
    pub help: Option<String>,
}

fn err(message: impl Into<String>, label: impl Into<String>, span: Range<usize>) -> ParseError {
    ParseError {
        message: message.into(),
        label: label.into(),
        span,
        help: None,
    }
}

struct Parser<'a> {
    s: &'a str,
    pos: usize,
    depth: usize,
    ops: usize,
}

/// Largest numerator or denominator of an exponent (`x^1000` is plenty).
const MAX_EXPONENT: i64 = 1000;

/// Most binary operators accepted in one expression (keeps trees shallow
/// enough for the recursive passes that follow).
const MAX_OPS: usize = 256;

/// Deepest nesting of parentheses and unary signs accepted (keeps the
/// recursive parser far away from the stack limit on hostile input).
const MAX_DEPTH: usize = 64;

/// Parse an expression string.
pub(crate) fn parse(s: &str) -> Result<Node, ParseError> {
    let mut p = Parser {
        s,
        pos: 0,
        depth: 0,
        ops: 0,
    };
    p.skip_ws();
    if p.pos == s.len() {
        return Err(ParseError {
            help: Some(
                "write a number (`0.05`), a number with a unit (`50 mm`) or an expression (`J11 + Phi2`)".into(),
            ),
            ..err("empty expression", "expected an expression here", 0..s.len())
        });
    }
    let node = p.expr()?;
    p.skip_ws();
    if p.pos < s.len() {
        let c = p.peek_char().unwrap_or(' ');
        let span = p.pos..p.pos + c.len_utf8();
        return Err(if c == ')' {
            err("unmatched `)`", "no `(` opens this", span)
        } else {
            ParseError {
                help: Some("expressions combine terms with `+`, `-`, `*` and `/`; write `2*A1`, not `2 A1`".into()),
                ..err(
                    format!("expected an operator, found `{}`", p.word_at(p.pos)),
                    "expected `+`, `-`, `*`, `/` or the end here",
                    span,
                )
            }
        });
    }
    Ok(node)
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.s.as_bytes().get(self.pos).copied()
    }

    fn peek_char(&self) -> Option<char> {
        self.s[self.pos..].chars().next()
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.pos += 1;
        }
    }

    /// The identifier-like word (or single char) at `at`, for messages.
    fn word_at(&self, at: usize) -> &str {
        let rest = &self.s[at..];
        let n = rest
            .char_indices()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
            .map(|(i, _)| i)
            .unwrap_or(rest.len());
        if n == 0 {
            let c = rest.chars().next().map(|c| c.len_utf8()).unwrap_or(0);
            &rest[..c]
        } else {
            &rest[..n]
        }
    }

    fn count_op(&mut self) -> Result<(), ParseError> {
        self.ops += 1;
        if self.ops > MAX_OPS {
            return Err(err(
                "expression too long",
                format!("more than {MAX_OPS} operators"),
                self.pos - 1..self.pos,
            ));
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Node, ParseError> {
        let start = self.pos;
        let mut lhs = self.term()?;
        loop {
            self.skip_ws();
            let op = match self.peek() {
                Some(b'+') => BinOp::Add,
                Some(b'-') => BinOp::Sub,
                _ => return Ok(lhs),
            };
            self.pos += 1;
            self.count_op()?;
            let rhs = self.term()?;
            let span = start..rhs.span().end;
            lhs = Node::Bin {
                op,
                lhs: Box::new(lhs),
                rhs: Box::new(rhs),
                span,
            };
        }
    }

    fn term(&mut self) -> Result<Node, ParseError> {
        self.skip_ws();
        let start = self.pos;
        let mut lhs = self.unary()?;
        loop {
            self.skip_ws();
            let op = match self.peek() {
                Some(b'*') => BinOp::Mul,
                Some(b'/') => BinOp::Div,
                _ => return Ok(lhs),
            };
            self.pos += 1;
            self.count_op()?;
            let rhs = self.unary()?;
            let span = start..rhs.span().end;
            lhs = Node::Bin {
                op,
                lhs: Box::new(lhs),
                rhs: Box::new(rhs),
                span,
            };
        }
    }

    fn unary(&mut self) -> Result<Node, ParseError> {
        self.skip_ws();
        let start = self.pos;
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(err(
                "expression nested too deeply",
                "too many nested parentheses or signs",
                start..start + 1,
            ));
        }
        let r = self.unary_inner(start);
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self, start: usize) -> Result<Node, ParseError> {
        match self.peek() {
            Some(b'-') => {
                self.pos += 1;
                let inner = self.unary()?;
                let span = start..inner.span().end;
                Ok(Node::Neg {
                    inner: Box::new(inner),
                    span,
                })
            }
            Some(b'+') => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Node, ParseError> {
        let start = self.pos;
        let base = self.atom()?;
        let save = self.pos;
        self.skip_ws();
        if self.peek() != Some(b'^') {
            self.pos = save;
            return Ok(base);
        }
        let caret = self.pos;
        self.pos += 1;
        self.count_op()?;
        let exp = self.exponent(caret)?;
        Ok(Node::Pow {
            base: Box::new(base),
            exp,
            span: start..self.pos,
        })
    }

    /// The exponent after `^` (at `caret`): an integer, or a fraction in parentheses.
    fn exponent(&mut self, caret: usize) -> Result<Exponent, ParseError> {
        let bad = |p: &Parser, at: usize| ParseError {
            help: Some(
                "an exponent is an integer or a fraction in parentheses: `x^2`, `x^-1`, `x^(1/2)`, `x^(-3/2)`".into(),
            ),
            ..err(
                "malformed exponent",
                "expected an integer or a fraction in parentheses here",
                at..(at + p.s[at..].chars().next().map(char::len_utf8).unwrap_or(0)).max(caret + 1),
            )
        };
        self.skip_ws();
        let paren = self.peek() == Some(b'(');
        if paren {
            self.pos += 1;
            self.skip_ws();
        }
        let neg = self.peek() == Some(b'-');
        if neg {
            self.pos += 1;
            self.skip_ws();
        }
        let int = |p: &mut Parser| -> Result<i64, ParseError> {
            let at = p.pos;
            if p.digits() == 0 {
                return Err(bad(p, at));
            }
            if matches!(p.peek(), Some(b'.' | b'e' | b'E')) {
                return Err(bad(p, at));
            }
            match p.s[at..p.pos].parse::<i64>() {
                Ok(v) if v <= MAX_EXPONENT => Ok(v),
                _ => Err(err("exponent too large", format!("at most {MAX_EXPONENT}"), at..p.pos)),
            }
        };
        let mut num = int(self)?;
        let mut den = 1;
        if paren {
            self.skip_ws();
            if self.peek() == Some(b'/') {
                self.pos += 1;
                self.skip_ws();
                let at = self.pos;
                den = int(self)?;
                if den == 0 {
                    return Err(err("exponent divides by zero", "this is zero", at..self.pos));
                }
                self.skip_ws();
            }
            if self.peek() != Some(b')') {
                return Err(bad(self, self.pos));
            }
            self.pos += 1;
        }
        if neg {
            num = -num;
        }
        let g = gcd(num.unsigned_abs(), den as u64).max(1) as i64;
        Ok(Exponent {
            num: (num / g) as i32,
            den: (den / g) as i32,
        })
    }

    /// A function call whose name is `s[start..name_end]`; the `(` is next.
    fn call(&mut self, start: usize, name_end: usize) -> Result<Node, ParseError> {
        let name = &self.s[start..name_end];
        let Some(func) = Func::from_name(name) else {
            let names = Func::ALL.map(Func::name);
            let hint = did_you_mean(name, names.iter().copied());
            return Err(ParseError {
                help: Some(match hint {
                    Some(h) => {
                        format!("{h} (a name followed by `(` is a function call; write `{name}*(...)` to multiply)")
                    }
                    None => format!(
                        "the functions are {}; write `{name}*(...)` to multiply by `{name}`",
                        names.map(|n| format!("`{n}`")).join(", ")
                    ),
                }),
                ..err(format!("unknown function `{name}`"), "not a function", start..name_end)
            });
        };
        self.skip_ws();
        let open = self.pos;
        self.pos += 1; // `(`
        let mut args = Vec::new();
        loop {
            args.push(self.expr()?);
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => {
                    return Err(err("unclosed `(`", "this `(` is never closed", open..open + 1));
                }
                Some(_) => {
                    let at = self.pos;
                    let c = self.peek_char().map(char::len_utf8).unwrap_or(1);
                    return Err(err(
                        format!(
                            "expected `,` or `)` in the arguments of `{name}`, found `{}`",
                            self.word_at(at)
                        ),
                        "expected `,` or `)` here",
                        at..at + c,
                    ));
                }
            }
        }
        let span = start..self.pos;
        if args.len() != func.arity() {
            let want = func.arity();
            let plural = |n: usize| if n == 1 { "argument" } else { "arguments" };
            return Err(ParseError {
                help: Some(match func {
                    Func::Atan2 => "write `atan2(y, x)`".to_string(),
                    _ => format!("write `{name}(x)`"),
                }),
                ..err(
                    format!("`{name}` takes {want} {}, found {}", plural(want), args.len()),
                    format!("{} {} here", args.len(), plural(args.len())),
                    span,
                )
            });
        }
        Ok(Node::Call { func, args, span })
    }

    fn atom(&mut self) -> Result<Node, ParseError> {
        self.skip_ws();
        let start = self.pos;
        match self.peek() {
            None => Err(err(
                "unexpected end of expression",
                "expected a number, a name or `(` here",
                start..start,
            )),
            Some(b'(') => {
                self.pos += 1;
                let inner = self.expr()?;
                self.skip_ws();
                if self.peek() == Some(b')') {
                    self.pos += 1;
                    // the parentheses belong to the part they enclose, so
                    // a caret under it (and under `a/(b - c)`) covers them
                    Ok(inner.spanning(start..self.pos))
                } else {
                    Err(ParseError {
                        help: None,
                        ..err("unclosed `(`", "this `(` is never closed", start..start + 1)
                    })
                }
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                while matches!(self.peek(), Some(c) if c.is_ascii_alphanumeric() || c == b'_') {
                    self.pos += 1;
                }
                let name_end = self.pos;
                self.skip_ws();
                if self.peek() == Some(b'(') {
                    return self.call(start, name_end);
                }
                self.pos = name_end;
                Ok(Node::Ident {
                    name: self.s[start..self.pos].to_string(),
                    span: start..self.pos,
                })
            }
            Some(_) => {
                let c = self.peek_char().unwrap_or(' ');
                Err(err(
                    format!("unexpected character `{c}`"),
                    "expected a number, a name or `(` here",
                    start..start + c.len_utf8(),
                ))
            }
        }
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

mod number;

#[cfg(test)]
#[path = "expr_tests.rs"]
mod tests;
