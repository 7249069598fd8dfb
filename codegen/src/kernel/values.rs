//! A kernel's numeric values laid out by its [`Shape`], as `modelc eval`
//! prints them: JSON (a number, a boolean for a flag, an array, an array
//! of rows, or an object of a tuple's parts by label) and text (one value
//! a line, a matrix row a line, each tuple part under its label).

use super::ir::Shape;
use std::fmt::Write;

/// The values `vals` (row-major) of shape `shape` labelled `label` as JSON.
pub fn json(shape: &Shape, label: &str, vals: &[f64]) -> serde_json::Value {
    match shape {
        Shape::Scalar => serde_json::json!(vals[0]),
        Shape::Flag => serde_json::json!(vals[0] > 0.5),
        Shape::Vector(_) => serde_json::json!(vals),
        Shape::Matrix(_, c) => serde_json::json!(vals.chunks((*c).max(1)).collect::<Vec<_>>()),
        Shape::Tuple(_) => shape
            .parts(label)
            .into_iter()
            .map(|(l, s, r)| (l.to_string(), json(s, l, &vals[r])))
            .collect::<serde_json::Map<_, _>>()
            .into(),
    }
}

/// The values as text lines.
pub fn text(shape: &Shape, label: &str, vals: &[f64]) -> String {
    let mut s = String::new();
    match shape {
        Shape::Matrix(_, c) => {
            for row in vals.chunks((*c).max(1)) {
                let r: Vec<String> = row.iter().map(|v| format!("{v:>22.15e}")).collect();
                let _ = writeln!(s, "{}", r.join(" "));
            }
        }
        Shape::Flag => {
            let _ = writeln!(s, "{}", vals[0] > 0.5);
        }
        Shape::Tuple(_) => {
            for (l, sh, r) in shape.parts(label) {
                let _ = writeln!(s, "{l}:");
                s.push_str(&text(sh, l, &vals[r]));
            }
        }
        _ => {
            for v in vals {
                let _ = writeln!(s, "{v:.15e}");
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Part;

    /// A tuple of a vector and a flag: JSON by part label, the flag a
    /// boolean that holds only above 1/2 (the threshold itself does not).
    #[test]
    fn a_flag_is_a_boolean() {
        let part = |label: &str, shape| Part {
            label: label.into(),
            shape,
        };
        let shape = Shape::Tuple(vec![part("T", Shape::Vector(2)), part("regular", Shape::Flag)]);
        for (flag, want) in [(1.0, true), (0.5, false), (0.0, false)] {
            let j = json(&shape, "k", &[1.5, -2.0, flag]);
            assert_eq!(j, serde_json::json!({"T": [1.5, -2.0], "regular": want}));
            assert!(text(&shape, "k", &[1.5, -2.0, flag]).ends_with(&format!("regular:\n{want}\n")));
        }
    }
}
