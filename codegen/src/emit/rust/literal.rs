//! The target float type in code: its Rust type, its name, its `libm`
//! functions and its literals. A constant that is not finite in the type
//! is an [`EmitError`], not a panic.

use crate::sym::num::{decimal, decimal_f32};
use model_dsl::Precision;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The Rust type of `float`: `f32` or `f64`.
pub fn float_type(float: Precision) -> TokenStream {
    match float {
        Precision::F32 => quote!(f32),
        Precision::F64 => quote!(f64),
    }
}

/// `"f32"` or `"f64"`.
pub fn float_name(float: Precision) -> &'static str {
    float.name()
}

/// The literal of `v` in `float` (shortest round trip, exponent form for
/// very small or large magnitudes; a negative value is `-` and the literal
/// of `|v|`), or `Err(v)` when `v` is not finite in that type.
pub fn float_literal(float: Precision, v: f64) -> Result<TokenStream, f64> {
    let text = match float {
        Precision::F32 => {
            let a = v.abs() as f32;
            if !a.is_finite() {
                return Err(v);
            }
            decimal_f32(a)
        }
        Precision::F64 => {
            if !v.is_finite() {
                return Err(v);
            }
            decimal(v.abs())
        }
    };
    let l: Literal = text.parse().map_err(|_| v)?;
    Ok(if v < 0.0 { quote!(-#l) } else { quote!(#l) })
}

/// The math function `base` in `float`: `libm::sqrtf` in `f32`,
/// `libm::sqrt` in `f64`; the f32 sine, cosine and atan2 through the
/// module's trigonometry provider (`trig::sincosf`, see [`super::trig`]).
pub(super) fn libm_fn(float: Precision, base: &str) -> TokenStream {
    let name = match float {
        Precision::F32 => format_ident!("{}f", base),
        Precision::F64 => format_ident!("{}", base),
    };
    if super::trig::provided(float, base) {
        let alias = format_ident!("{}", super::trig::ALIAS);
        return quote!(#alias::#name);
    }
    quote!(libm::#name)
}

/// A kernel that cannot be written in the target type: one of its
/// constants is not finite there (`1e20 * 1e20` in `f32`, or an overflow
/// already in `f64`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what} ({}): {}", float_name(*float), constant_problem(*value, *float))]
pub struct EmitError {
    /// What could not be emitted, e.g. "kernel `potential_energy`".
    pub what: String,
    /// The target type, in which `value` is not finite.
    pub float: Precision,
    /// The offending constant (as an f64).
    pub value: f64,
}

fn constant_problem(v: f64, float: Precision) -> String {
    if v.is_finite() {
        format!(
            "the constant {v:e} is outside the range of {} (largest finite value {:e}); \
             rescale the model's values or units, or generate f64 only",
            float_name(float),
            f32::MAX
        )
    } else {
        format!(
            "a constant folds to {v} (a product or sum of the model's values overflows f64); \
             rescale the model's values or units"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_shortest_and_non_finite_ones_are_errors() {
        let s = |t: TokenStream| t.to_string().replace(' ', "");
        let f32 = |v| float_literal(Precision::F32, v);
        let f64 = |v| float_literal(Precision::F64, v);
        assert_eq!(s(f64(-3.9145882126782513e-19).unwrap()), "-3.9145882126782513e-19");
        assert_eq!(s(f32(0.1).unwrap()), "0.1");
        assert_eq!(s(f32(1e20).unwrap()), "1e20");
        assert_eq!(s(f64(2.0).unwrap()), "2.0");
        assert_eq!(f32(1e39).err(), Some(1e39));
        assert!(f64(f64::INFINITY).is_err());
        assert!(f64(f64::NAN).is_err());
    }

    #[test]
    fn errors_name_the_type() {
        let e = EmitError {
            what: "kernel `k`".into(),
            float: Precision::F32,
            value: 1e39,
        };
        let m = e.to_string();
        assert!(
            m.starts_with("kernel `k` (f32): the constant 1e39 is outside the range of f32"),
            "{m}"
        );
    }
}
