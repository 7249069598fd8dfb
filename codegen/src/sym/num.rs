//! Numeric constants of the expression DAG: exact rationals where they can
//! be kept exact, `f64` otherwise.

use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

/// Relative size below which a float sum counts as cancelled: `8 eps`.
///
/// Each float operand carries up to half an ulp of rounding (from its
/// decimal literal or an earlier fold), so a sum within a few ulps of the
/// larger operand has no correct significant digit; 8 leaves room for
/// residues accumulated over a few folds.
pub const RESIDUE: f64 = 8.0 * f64::EPSILON;

/// A constant: an exact rational `n/d` (d > 0, reduced) or a float.
///
/// Floats that are exact integers of magnitude below 2^53 are normalised to
/// rationals, so `Float(2.0)` never coexists with `Rat(2, 1)`.
#[derive(Clone, Copy, Debug)]
pub enum Num {
    /// An exact rational `n / d` (`d > 0`, in lowest terms).
    Rat(i64, i64),
    /// An inexact value.
    Float(f64),
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

// `add`/`mul`/`neg` are named like the operator traits on purpose but stay
// plain methods: they fold exactly or fall back to floats, a policy worth
// spelling out at every call site.
#[allow(clippy::should_implement_trait)]
impl Num {
    /// 0.
    pub const ZERO: Num = Num::Rat(0, 1);
    /// 1.
    pub const ONE: Num = Num::Rat(1, 1);
    /// -1.
    pub const MINUS_ONE: Num = Num::Rat(-1, 1);

    /// The integer `v`.
    pub fn int(v: i64) -> Num {
        Num::Rat(v, 1)
    }

    /// A reduced rational from a 128-bit numerator/denominator; falls back
    /// to a float when it does not fit in i64.
    pub fn rat(n: i128, d: i128) -> Num {
        if d == 0 {
            return Num::Float(if n == 0 {
                f64::NAN
            } else {
                n.signum() as f64 * f64::INFINITY
            });
        }
        let g = gcd(n, d).max(1);
        let (mut n, mut d) = (n / g, d / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Num::Rat(n, d),
            _ => Num::Float(n as f64 / d as f64),
        }
    }

    /// A float, normalised (exact integers become rationals, -0 becomes 0).
    pub fn float(v: f64) -> Num {
        if v == 0.0 {
            return Num::ZERO;
        }
        if v.fract() == 0.0 && v.abs() < 9.007_199_254_740_992e15 {
            return Num::Rat(v as i64, 1);
        }
        Num::Float(v)
    }

    /// A number read from the input: its shortest decimal representation is
    /// taken as exact (`0.05` becomes 1/20, `2.46` becomes 123/50).
    pub fn from_input(v: f64) -> Num {
        if !v.is_finite() {
            return Num::Float(v);
        }
        // the shortest decimal within a few ulps: `9.5 * 0.001` computed in
        // f64 is 0.009500000000000001, which was meant as 0.0095
        let mut s = format!("{v:e}");
        for digits in 1..=16usize {
            let t = format!("{v:.*e}", digits - 1);
            if let Ok(back) = t.parse::<f64>() {
                if (back - v).abs() <= 4.0 * f64::EPSILON * v.abs() {
                    s = t;
                    break;
                }
            }
        }
        // s looks like "-1.23e-4"
        let (mant, exp) = match s.split_once('e') {
            Some(p) => p,
            None => return Num::float(v),
        };
        let exp: i32 = match exp.parse() {
            Ok(e) => e,
            Err(_) => return Num::float(v),
        };
        let neg = mant.starts_with('-');
        let mant = mant.trim_start_matches('-');
        let (int_part, frac_part) = mant.split_once('.').unwrap_or((mant, ""));
        let digits = format!("{int_part}{frac_part}");
        let Ok(mut n) = digits.parse::<i128>() else {
            return Num::float(v);
        };
        let e10 = exp - frac_part.len() as i32;
        if !(-18..=18).contains(&e10) {
            return Num::float(v);
        }
        if neg {
            n = -n;
        }
        let p = 10i128.pow(e10.unsigned_abs());
        if e10 >= 0 {
            Num::rat(n * p, 1)
        } else {
            Num::rat(n, p)
        }
    }

    /// `v = k * pi` with a small rational `k` (denominator <= 3600, as
    /// angles written in degrees give), if there is one.
    pub fn pi_multiple(v: f64) -> Option<Num> {
        let r = v / std::f64::consts::PI;
        for den in 1..=3600i64 {
            let num = (r * den as f64).round();
            if num.abs() > 1e9 {
                return None;
            }
            let k = Num::rat(num as i128, den as i128);
            if (k.to_f64() * std::f64::consts::PI - v).abs() <= 4.0 * f64::EPSILON * v.abs().max(1e-300) {
                return Some(k);
            }
        }
        None
    }

    /// The value as an `f64`.
    pub fn to_f64(self) -> f64 {
        match self {
            Num::Rat(n, d) => n as f64 / d as f64,
            Num::Float(v) => v,
        }
    }

    /// Whether it is 0.
    pub fn is_zero(self) -> bool {
        matches!(self, Num::Rat(0, _))
    }

    /// Whether it is 1.
    pub fn is_one(self) -> bool {
        matches!(self, Num::Rat(1, 1))
    }

    /// Whether it is -1.
    pub fn is_minus_one(self) -> bool {
        matches!(self, Num::Rat(-1, 1))
    }

    /// Whether it is below 0.
    pub fn is_negative(self) -> bool {
        self.to_f64() < 0.0
    }

    /// The integer value, if this is an exact integer.
    pub fn as_int(self) -> Option<i64> {
        match self {
            Num::Rat(n, 1) => Some(n),
            _ => None,
        }
    }

    /// The sum (exact when both are rational and it fits, else a float).
    ///
    /// A float sum that cancels to within [`RESIDUE`] of its larger operand
    /// is 0: such a value is the rounding error of the operands, not a
    /// quantity of the model. Two inertias given as equal decimals but
    /// reached by different products (`Ixx - Iyy` of a symmetric body,
    /// `m c^2` terms regrouped) otherwise leave terms like `8.7e-19 * x` in
    /// the generated code, which cost an operation each and mean nothing.
    pub fn add(self, o: Num) -> Num {
        match (self, o) {
            (Num::Rat(a, b), Num::Rat(c, d)) => {
                Num::rat(a as i128 * d as i128 + c as i128 * b as i128, b as i128 * d as i128)
            }
            _ => {
                let (x, y) = (self.to_f64(), o.to_f64());
                let s = x + y;
                if s != 0.0 && s.is_finite() && s.abs() <= RESIDUE * x.abs().max(y.abs()) {
                    Num::ZERO
                } else {
                    Num::float(s)
                }
            }
        }
    }

    /// The product (exact when both are rational and it fits, else a float).
    pub fn mul(self, o: Num) -> Num {
        match (self, o) {
            (Num::Rat(a, b), Num::Rat(c, d)) => Num::rat(a as i128 * c as i128, b as i128 * d as i128),
            _ => Num::float(self.to_f64() * o.to_f64()),
        }
    }

    /// The negation.
    pub fn neg(self) -> Num {
        self.mul(Num::MINUS_ONE)
    }

    /// 1/x; a rational zero gives a non-finite float.
    pub fn recip(self) -> Num {
        match self {
            Num::Rat(a, b) => Num::rat(b as i128, a as i128),
            Num::Float(v) => Num::float(1.0 / v),
        }
    }

    /// Integer power, exact for rationals while it fits.
    pub fn powi(self, e: i32) -> Num {
        let base = if e < 0 { self.recip() } else { self };
        let mut acc = Num::ONE;
        for _ in 0..e.unsigned_abs() {
            acc = acc.mul(base);
        }
        acc
    }

    /// Exact square root of a rational perfect square, else a float.
    pub fn sqrt(self) -> Num {
        if let Num::Rat(n, d) = self {
            if n >= 0 {
                let rn = (n as f64).sqrt().round() as i64;
                let rd = (d as f64).sqrt().round() as i64;
                if rn.checked_mul(rn) == Some(n) && rd.checked_mul(rd) == Some(d) {
                    return Num::Rat(rn, rd);
                }
            }
        }
        Num::float(self.to_f64().sqrt())
    }

    fn key(self) -> (u8, i64, i64, u64) {
        match self {
            Num::Rat(n, d) => (0, n, d, 0),
            Num::Float(v) => (1, 0, 0, v.to_bits()),
        }
    }
}

impl PartialEq for Num {
    fn eq(&self, o: &Num) -> bool {
        self.key() == o.key()
    }
}
impl Eq for Num {}
impl Hash for Num {
    fn hash<H: Hasher>(&self, h: &mut H) {
        self.key().hash(h)
    }
}
impl PartialOrd for Num {
    fn partial_cmp(&self, o: &Num) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Num {
    fn cmp(&self, o: &Num) -> Ordering {
        self.key().cmp(&o.key())
    }
}

/// Below this magnitude (and from [`EXP_MAX`] on) [`decimal`] writes
/// exponent form: `3.9145882126782513e-19` rather than eighteen leading zeros.
pub const EXP_MIN: f64 = 1e-4;
/// See [`EXP_MIN`].
pub const EXP_MAX: f64 = 1e16;

/// The shortest decimal that reads back as `v` (`0.4318`, `2.0`,
/// `-3.9145882126782513e-19`): positional for `EXP_MIN <= |v| < EXP_MAX`
/// (and 0), exponent form otherwise. Always a valid Rust float literal for
/// finite `v` (it has a `.` or an `e`).
pub fn decimal(v: f64) -> String {
    let a = v.abs();
    if a.is_finite() && a != 0.0 && !(EXP_MIN..EXP_MAX).contains(&a) {
        return format!("{v:e}");
    }
    point(format!("{v}"))
}

/// [`decimal`] for `f32`: the shortest decimal that reads back as `v` in
/// `f32`, with the same switch to exponent form.
pub fn decimal_f32(v: f32) -> String {
    let a = v.abs() as f64;
    if a.is_finite() && a != 0.0 && !(EXP_MIN..EXP_MAX).contains(&a) {
        return format!("{v:e}");
    }
    point(format!("{v}"))
}

fn point(mut s: String) -> String {
    if s.bytes().all(|b| b == b'-' || b.is_ascii_digit()) {
        s.push_str(".0");
    }
    s
}

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Num::Rat(n, 1) => write!(f, "{n}"),
            Num::Rat(n, d) => write!(f, "{n}/{d}"),
            Num::Float(v) => write!(f, "{v:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_decimals_are_exact() {
        assert_eq!(Num::from_input(0.05), Num::Rat(1, 20));
        assert_eq!(Num::from_input(2.46), Num::Rat(123, 50));
        assert_eq!(Num::from_input(-9.81), Num::Rat(-981, 100));
        assert_eq!(Num::from_input(3.0), Num::Rat(3, 1));
        assert_eq!(Num::from_input(1e-20), Num::Float(1e-20));
        assert_eq!(Num::from_input(9.5 * 0.001), Num::Rat(19, 2000));
    }

    #[test]
    fn decimals_are_shortest_and_round_trip() {
        assert_eq!(decimal(0.4318), "0.4318");
        assert_eq!(decimal(2.0), "2.0");
        assert_eq!(decimal(-9.81), "-9.81");
        assert_eq!(decimal(1e-4), "0.0001");
        assert_eq!(decimal(0.00001024), "1.024e-5");
        assert_eq!(decimal(-3.9145882126782513e-19), "-3.9145882126782513e-19");
        assert_eq!(decimal(1e20), "1e20");
        assert_eq!(decimal(1.5e16), "1.5e16");
        assert_eq!(decimal(0.0), "0.0");
        assert_eq!(decimal_f32(0.1), "0.1");
        assert_eq!(decimal_f32(2.5052108e-8), "2.5052108e-8");
        assert_eq!(decimal_f32(3.0), "3.0");
        for v in [
            0.1,
            1.0 / 3.0,
            2.0f64.sqrt() * 1e-9,
            6.02e23,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(decimal(v).parse::<f64>().unwrap(), v);
            let f = v as f32;
            assert_eq!(decimal_f32(f).parse::<f32>().unwrap(), f);
        }
    }

    #[test]
    fn arithmetic_is_exact() {
        let third = Num::rat(1, 3);
        assert_eq!(third.add(third).add(third), Num::ONE);
        assert_eq!(Num::rat(2, 3).powi(-2), Num::rat(9, 4));
        assert_eq!(Num::rat(9, 4).sqrt(), Num::rat(3, 2));
        assert_eq!(Num::float(2.0), Num::Rat(2, 1));
    }

    #[test]
    fn float_sums_that_cancel_to_rounding_error_are_zero() {
        // 0.1 + 0.2 - 0.3 in floats is 5.6e-17, a quarter ulp of 0.3.
        let r = Num::Float(0.1).add(Num::Float(0.2)).add(Num::Float(-0.3));
        assert_eq!(r, Num::ZERO);
        // Values reached by two products that overflow the rationals.
        let a = Num::Float(1.0 / 3.0).mul(Num::Float(0.3));
        let b = Num::Float(0.3 / 3.0);
        assert_eq!(a.add(b.neg()), Num::ZERO);
        // A small value is kept when nothing cancels, and a difference
        // above the residue bound is kept.
        assert_eq!(Num::Float(1e-20).add(Num::ZERO), Num::Float(1e-20));
        assert_eq!(Num::Float(1e-20).add(Num::Float(1e-20)), Num::Float(2e-20));
        let d = Num::Float(1.0 + 16.0 * f64::EPSILON).add(Num::MINUS_ONE);
        assert_eq!(d, Num::Float(16.0 * f64::EPSILON));
        let e = Num::Float(1.0 + 8.0 * f64::EPSILON).add(Num::MINUS_ONE);
        assert_eq!(e, Num::ZERO);
        // an overflow stays an overflow
        let inf = Num::Float(f64::MAX).add(Num::Float(f64::MAX));
        assert_eq!(inf, Num::Float(f64::INFINITY));
        assert_eq!(inf.add(Num::ONE), Num::Float(f64::INFINITY));
    }
}
