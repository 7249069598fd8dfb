//! Formulas that fold to a non-finite value.
//!
//! A formula written in a model file (an energy, an entry of the input map,
//! a tendon's `length`) may hold a part that the symbolic engine folds to a
//! constant that is not finite: `log(0)`, `sqrt(-1)`, `(-1)^(1/3)`, `0^-1`,
//! `exp(1000)`, `tan(pi/2)`, `1/sin(pi)`, or `l/(x - x)`, whose denominator
//! cancels to zero. Such a part has no value, so no kernel can be emitted
//! from it. This pass lowers every part of every formula exactly as the
//! derivation will (through [`super::energies::formula`], so the two cannot
//! disagree) and reports the innermost part that folds to infinity or NaN,
//! with its byte span in the model file, before anything is derived. A
//! part that is non-finite only at some coordinates (`1/x` at `x = 0`) is
//! not constant and is not reported: the kernels then return what the
//! formula does there.
//!
//! May depend on: `sym`, the lowering of formulas, `model-dsl`.

use super::energies::formula;
use super::lower::Lowering;
use crate::sym::{Ctx, Id};
use model_dsl::{Formula, Model};
use std::ops::Range;

/// A part of a formula that folds to a non-finite constant.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NonFinite {
    /// Byte span of the part in the model file.
    pub span: Range<usize>,
    /// What it folds to (infinite or NaN).
    pub value: f64,
    /// Where the formula is written, e.g. "`potential`".
    pub place: String,
}

/// Every innermost non-finite part of the model's formulas, in file order
/// of the formulas.
pub(crate) fn non_finite(model: &Model) -> Vec<NonFinite> {
    let mut all: Vec<(String, &Formula)> = Vec::new();
    if let Some(en) = &model.energies {
        let named = [
            ("`kinetic`", &en.kinetic),
            ("`potential`", &en.potential),
            ("`dissipation`", &en.dissipation),
        ];
        for (place, f) in named {
            if let Some(f) = f {
                all.push((place.to_string(), f));
            }
        }
        if let Some(inputs) = &en.inputs {
            for (i, row) in inputs.map.iter().enumerate() {
                for (k, f) in row.iter().enumerate() {
                    all.push((format!("`input_map[{i}][{k}]`"), f));
                }
            }
        }
    }
    for t in &model.tendons {
        for r in &t.route {
            if let model_dsl::tendon_ir::Routing::Length { formula } = r {
                all.push((format!("the `length` of tendon `{}`", t.name), formula));
            }
        }
    }
    if all.is_empty() {
        return Vec::new();
    }
    let mut cx = Ctx::new();
    let low = Lowering::new(&mut cx, model);
    let mut out = Vec::new();
    for (place, f) in all {
        innermost(&mut cx, &low, f, &place, &mut out);
    }
    out
}

/// Check `f`'s parts bottom-up; whether one of them (or `f`) is reported.
fn innermost(cx: &mut Ctx, low: &Lowering, f: &Formula, place: &str, out: &mut Vec<NonFinite>) -> bool {
    let mut inner = false;
    for g in f.children() {
        inner |= innermost(cx, low, g, place, out);
    }
    if inner {
        return true;
    }
    let id = formula(cx, low, f);
    match folded(cx, id) {
        Some(v) => {
            out.push(NonFinite {
                span: f.span.clone(),
                value: v,
                place: place.to_string(),
            });
            true
        }
        None => false,
    }
}

/// The non-finite value `id` holds, if any: a constant inside it that is
/// infinite or NaN (`x (0)^-1` lowers to `inf x`), or its own value when it
/// is constant (`1/sin(pi)`, `exp(700) exp(700)`: the printer folds those).
fn folded(cx: &Ctx, id: Id) -> Option<f64> {
    let inner = cx.reachable(&[id]).into_iter().find_map(|n| {
        let v = cx.as_num(n)?.to_f64();
        (!v.is_finite()).then_some(v)
    });
    if inner.is_some() {
        return inner;
    }
    if !cx.free_symbols(&[id]).is_empty() {
        return None;
    }
    let v = cx.eval_many(&[id], &|_| 0.0)[0];
    (!v.is_finite()).then_some(v)
}

#[cfg(test)]
mod tests {
    use super::non_finite;

    /// The text of every reported part of a model file, with its value.
    fn reported(src: &str) -> Vec<(String, String)> {
        let model = model_dsl::load_str("t.toml", src).unwrap_or_else(|e| panic!("{e}"));
        non_finite(&model)
            .into_iter()
            .map(|p| (src[p.span].to_string(), format!("{}", p.value)))
            .collect()
    }

    fn energies(potential: &str) -> String {
        format!(
            "[model]\nname = \"e\"\n[params]\nm = \"2 kg\"\nl = \"0.5 m\"\ng = \"9.81 m/s^2\"\n\
             [joints]\nx = \"prismatic\"\nth = \"revolute\"\n[lagrangian]\n\
             kinetic = \"0.5*m*x_d^2 + 0.5*m*l^2*th_d^2\"\npotential = \"{potential}\"\n\
             inputs = [\"F\"]\ninput_map = [[\"1\"], [\"(th - th)^-1\"]]\n"
        )
    }

    #[test]
    fn constant_parts_that_fold_to_inf_or_nan_are_reported_innermost() {
        let cases = [
            ("m*g*l*(1 - cos(th))*log(0)", "log(0)", "-inf"),
            ("m*g*l*(1 - cos(th))*log(-2)", "log(-2)", "NaN"),
            ("m*g*l*(1 - cos(th))*sqrt(-1)", "sqrt(-1)", "NaN"),
            ("m*g*l*(1 - cos(th))*(-1)^(1/3)", "(-1)^(1/3)", "NaN"),
            ("m*g*l*(1 - cos(th))*0^-1", "0^-1", "inf"),
            ("m*g*l*(1 - cos(th))*exp(1000)", "exp(1000)", "inf"),
            ("m*g*l*(1 - cos(th))*tan(pi/2)", "tan(pi/2)", "inf"),
            ("m*g*l*(1 - cos(th))*(1/sin(pi))", "(1/sin(pi))", "inf"),
            ("m*g*l*(1 - cos(th))*(exp(700)*exp(700))", "(exp(700)*exp(700))", "inf"),
            ("m*g*l*(l/(x - x))", "(l/(x - x))", "inf"),
        ];
        for (potential, part, value) in cases {
            let got = reported(&energies(potential));
            // the input map's `(th - th)^-1` is reported in every case
            assert_eq!(got.len(), 2, "{potential}: {got:?}");
            assert_eq!(got[0], (part.to_string(), value.to_string()), "{potential}");
            assert_eq!(got[1].0, "(th - th)^-1", "{potential}");
        }
    }

    #[test]
    fn parts_singular_only_at_some_coordinates_are_not_reported() {
        let src = energies("m*g*l*(1/th + log(th) + sqrt(x/l) + tan(th))").replace("(th - th)^-1", "1/cos(th)");
        assert_eq!(reported(&src), []);
    }

    #[test]
    fn tendon_lengths_are_checked() {
        let src = "[model]\nname = \"t\"\nunits = { length = \"mm\" }\n[joints]\nth = \"revolute\"\n\
                   [[frame]]\nname = \"a\"\nparent = \"base\"\naxis_angle = { axis = [1, 0, 0], angle = \"th\" }\n\
                   [[frame]]\nname = \"tip\"\nparent = \"a\"\ntranslation = [0, 0, 30]\ntool = true\n\
                   [[tendon]]\nname = \"f\"\nspool = { radius = 6 }\n\
                   route = [{ length = \"4 mm * th + sqrt(-(3 mm)^2)\" }]\n[outputs]\nfk = [\"tip\"]\n";
        assert_eq!(reported(src), [("sqrt(-(3 mm)^2)".to_string(), "NaN".to_string())]);
    }
}
