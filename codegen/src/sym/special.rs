//! Numeric values of the special functions (reference evaluation in f64).
//!
//! `S_n(x) = j_n(x) / x^n`, with `j_n` the spherical Bessel function of the
//! first kind. Near zero the closed forms cancel catastrophically, so a
//! Taylor series is used there:
//! `S_n(x) = sum_k (-x^2/2)^k / (k! (2n+2k+1)!!)`.

/// Below this |x| the Taylor series is used (it converges in a handful of
/// terms there and the closed forms lose digits).
pub const SERIES_RADIUS: f64 = 1.5;

fn double_factorial_odd(m: u32) -> f64 {
    // (2m+1)!! = 1*3*5*...*(2m+1)
    let mut acc = 1.0;
    let mut k = 1.0;
    for _ in 0..m {
        k += 2.0;
        acc *= k;
    }
    acc
}

/// Taylor series of `S_n` around 0 (accurate to rounding for |x| <= 2).
pub fn sphj_series(n: u8, x: f64) -> f64 {
    let x2h = -0.5 * x * x;
    let mut term = 1.0 / double_factorial_odd(n as u32);
    let mut sum = term;
    for k in 1..30u32 {
        term *= x2h / (k as f64) / ((2 * (n as u32) + 2 * k + 1) as f64);
        sum += term;
        if term.abs() <= 1e-18 * sum.abs() {
            break;
        }
    }
    sum
}

/// Closed form of `S_n` by upward recurrence (for |x| away from 0).
pub fn sphj_closed(n: u8, x: f64) -> f64 {
    let (s, c) = x.sin_cos();
    let mut j_prev = s / x; // j_0
    if n == 0 {
        return j_prev;
    }
    let mut j = s / (x * x) - c / x; // j_1
    for m in 1..n as u32 {
        let next = (2 * m + 1) as f64 / x * j - j_prev;
        j_prev = j;
        j = next;
    }
    j / x.powi(n as i32)
}

/// `S_n(x)` in f64.
pub fn sphj(n: u8, x: f64) -> f64 {
    if x.abs() < SERIES_RADIUS {
        sphj_series(n, x)
    } else {
        sphj_closed(n, x)
    }
}

/// `sign(x)`: -1, 0 or 1 (0 at 0 and for NaN).
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_agree_where_they_meet() {
        for n in 0..4u8 {
            for &x in &[1.2, 1.5, 2.0] {
                let a = sphj_series(n, x);
                let b = sphj_closed(n, x);
                assert!((a - b).abs() <= 1e-12 * a.abs(), "n={n} x={x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(sphj(0, 0.0), 1.0);
        assert!((sphj(1, 0.0) - 1.0 / 3.0).abs() < 1e-16);
        assert!((sphj(0, 2.0) - 2f64.sin() / 2.0).abs() < 1e-16);
    }
}
