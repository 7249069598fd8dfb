//! A small s-expression reader, so tests can be written as
//! `(+ x x) => (* 2 x)`. Input is built through the simplifying
//! constructors, so the result is already simplified.

use super::arena::{Ctx, Id};
use super::num::Num;

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Open,
    Close,
    Atom(String),
}

fn lex(s: &str) -> Vec<Tok> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for ch in s.chars() {
        match ch {
            '(' | ')' | ' ' | '\n' | '\t' => {
                if !cur.is_empty() {
                    out.push(Tok::Atom(std::mem::take(&mut cur)));
                }
                if ch == '(' {
                    out.push(Tok::Open);
                } else if ch == ')' {
                    out.push(Tok::Close);
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(Tok::Atom(cur));
    }
    out
}

impl Ctx {
    /// Parse an s-expression. Operators: `+ - * / ^ neg sin cos sqrt atan2
    /// S0..S9`; atoms: integers, rationals `a/b`, floats, `pi`, symbols.
    pub fn parse(&mut self, src: &str) -> Result<Id, String> {
        let toks = lex(src);
        let mut pos = 0;
        let e = self.parse_at(&toks, &mut pos)?;
        if pos != toks.len() {
            return Err(format!("trailing input after expression in `{src}`"));
        }
        Ok(e)
    }

    fn parse_at(&mut self, toks: &[Tok], pos: &mut usize) -> Result<Id, String> {
        let t = toks.get(*pos).ok_or("unexpected end of input")?.clone();
        *pos += 1;
        match t {
            Tok::Close => Err("unexpected `)`".into()),
            Tok::Atom(a) => Ok(self.atom(&a)),
            Tok::Open => {
                let op = match toks.get(*pos) {
                    Some(Tok::Atom(a)) => a.clone(),
                    _ => return Err("expected an operator after `(`".into()),
                };
                *pos += 1;
                let mut args = Vec::new();
                while toks.get(*pos) != Some(&Tok::Close) {
                    if *pos >= toks.len() {
                        return Err("missing `)`".into());
                    }
                    args.push(self.parse_at(toks, pos)?);
                }
                *pos += 1;
                self.apply(&op, &args)
            }
        }
    }

    fn atom(&mut self, a: &str) -> Id {
        if a == "pi" {
            return self.pi();
        }
        if let Some((n, d)) = a.split_once('/') {
            if let (Ok(n), Ok(d)) = (n.parse::<i64>(), d.parse::<i64>()) {
                return self.rat(n, d);
            }
        }
        if let Ok(i) = a.parse::<i64>() {
            return self.int(i);
        }
        if let Ok(f) = a.parse::<f64>() {
            return self.num(Num::from_input(f));
        }
        self.var(a)
    }

    fn apply(&mut self, op: &str, args: &[Id]) -> Result<Id, String> {
        let one = |args: &[Id]| -> Result<Id, String> {
            match args {
                [a] => Ok(*a),
                _ => Err(format!("`{op}` takes one argument")),
            }
        };
        Ok(match op {
            "+" => self.sum(args),
            "*" => self.product(args),
            "-" => match args {
                [a] => self.neg(*a),
                [a, b] => self.sub(*a, *b),
                _ => return Err("`-` takes one or two arguments".into()),
            },
            "neg" => {
                let a = one(args)?;
                self.neg(a)
            }
            "/" => match args {
                [a, b] => self.div(*a, *b),
                _ => return Err("`/` takes two arguments".into()),
            },
            "^" => match args {
                [b, e] => {
                    let e = self
                        .as_num(*e)
                        .and_then(Num::as_int)
                        .ok_or("exponent must be an integer")?;
                    self.powi(*b, e as i32)
                }
                _ => return Err("`^` takes two arguments".into()),
            },
            "sin" => {
                let a = one(args)?;
                self.sin(a)
            }
            "cos" => {
                let a = one(args)?;
                self.cos(a)
            }
            "sqrt" => {
                let a = one(args)?;
                self.sqrt(a)
            }
            "atan2" => match args {
                [y, x] => self.atan2(*y, *x),
                _ => return Err("`atan2` takes two arguments".into()),
            },
            s if s.len() == 2 && s.starts_with('S') => {
                let n: u8 = s[1..].parse().map_err(|_| format!("unknown operator `{s}`"))?;
                let a = one(args)?;
                self.sphj(n, a)
            }
            _ => return Err(format!("unknown operator `{op}`")),
        })
    }
}
