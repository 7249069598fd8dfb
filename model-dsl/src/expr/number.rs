//! Number literals of the expression language, with the unit that may
//! follow them: `50`, `.5`, `1.5e-3`, `50 mm`, `9.81 m/s^2`. Values stay
//! as written; the unit is kept for the dimension checks and scaling.
//! Radix literals (`0x10`) are refused with their decimal value.

use super::{err, Node, ParseError, Parser};
use crate::unit_parse::parse_unit;
use crate::units::{scaled, scaled_value, Unit};

/// The SI unit a unit converts to, for messages (`mm/s^2` -> `m/s^2`).
fn unit_si(u: &Unit) -> String {
    crate::units::Dim::describe(u.dim)
}

impl Parser<'_> {
    /// `0x10`, `0b101`, `0o17`: numbers are decimal; without this check
    /// `0x10` would read as `0` followed by an unknown unit `x10`.
    fn radix_literal(&self) -> Option<ParseError> {
        let b = self.s.as_bytes();
        let (radix, name) = match (b.get(self.pos), b.get(self.pos + 1).map(u8::to_ascii_lowercase)) {
            (Some(b'0'), Some(b'x')) => (16, "hexadecimal"),
            (Some(b'0'), Some(b'b')) => (2, "binary"),
            (Some(b'0'), Some(b'o')) => (8, "octal"),
            _ => return None,
        };
        let digits = b[self.pos + 2..]
            .iter()
            .take_while(|c| c.is_ascii_alphanumeric() || **c == b'_')
            .count();
        let end = self.pos + 2 + digits;
        let text = &self.s[self.pos..end];
        let value = i64::from_str_radix(&text[2..].replace('_', ""), radix).ok()?;
        Some(ParseError {
            help: Some(format!("write numbers in decimal: `{value}`")),
            ..err(
                format!("{name} numbers are not supported: `{text}`"),
                format!("`{value}` in decimal"),
                self.pos..end,
            )
        })
    }

    pub(super) fn digits(&mut self) -> usize {
        let s = self.pos;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
            self.pos += 1;
        }
        self.pos - s
    }

    pub(super) fn number(&mut self) -> Result<Node, ParseError> {
        let start = self.pos;
        if let Some(e) = self.radix_literal() {
            return Err(e);
        }
        let mut n = self.digits();
        if self.peek() == Some(b'.') {
            self.pos += 1;
            n += self.digits();
        }
        if n == 0 {
            return Err(err("malformed number", "expected digits", start..self.pos));
        }
        // Exponent only when digits follow, so `2 e` is not half a number.
        if matches!(self.peek(), Some(b'e' | b'E')) {
            let b = self.s.as_bytes();
            let mut k = self.pos + 1;
            if matches!(b.get(k), Some(b'+' | b'-')) {
                k += 1;
            }
            if matches!(b.get(k), Some(c) if c.is_ascii_digit()) {
                self.pos = k;
                self.digits();
            }
        }
        let text = &self.s[start..self.pos];
        let value: f64 = text
            .parse()
            .map_err(|_| err("malformed number", "not a number", start..self.pos))?;
        if !value.is_finite() {
            return Err(err(
                format!("number `{text}` is too large"),
                "not a finite number",
                start..self.pos,
            ));
        }
        let num_end = self.pos;
        // An optional unit right after the literal.
        let save = self.pos;
        self.skip_ws();
        let at = self.pos;
        match parse_unit(&self.s[at..], text) {
            Ok(Some((unit, len))) => {
                self.pos += len;
                let span = start..self.pos;
                let si = scaled_value(&scaled(value, &unit));
                if !si.is_finite() {
                    return Err(ParseError {
                        help: Some(
                            "the value must stay finite when converted to SI units (m, kg, s, rad, N, Pa)".into(),
                        ),
                        ..err(
                            format!("`{}` is too large: it overflows in SI units", &self.s[span.clone()]),
                            format!("not finite as {} in SI units", unit_si(&unit)),
                            span,
                        )
                    });
                }
                return Ok(Node::Num {
                    value,
                    unit: Some(unit),
                    span,
                });
            }
            Ok(None) => {}
            Err(e) => {
                return Err(ParseError {
                    message: e.message,
                    label: e.label,
                    span: at + e.span.start..at + e.span.end,
                    help: Some(e.help),
                })
            }
        }
        self.pos = save;
        Ok(Node::Num {
            value,
            unit: None,
            span: start..num_end,
        })
    }
}
