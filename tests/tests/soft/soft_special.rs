//! Accuracy of the generated `S_n(x) = j_n(x)/x^n` helpers (in the private
//! `special` module of each generated model module), measured through
//! kernels that expose them exactly,
//! against a double-double Taylor series (`tests::soft::sphj_dd`).
//!
//! * `S_0`: the needle's backbone at `s = 1 m` has `p_z = s S0(kappa s) = S0(kappa)`
//!   with no other rounding (multiplications by 1).
//! * `S_1`: the needle's Jacobian entry `dz/dkappa = -L^3 kappa S1(kappa L)`
//!   (L = 0.08 m) adds two products (at most 1 ulp each, relative to the
//!   scale below) to the helper's own error.
//!
//! Error unit: ulp of the reference value, or of `S_n(0)/64` where the value
//! is smaller (near the zeros of `S_n` beyond the switch only the absolute
//! error is meaningful). Sweep: 20001 points in [-12, 12], 2000 points in
//! [-1e-3, 1e-3], and the neighbourhood (+-64 ulp) of each switch point.

use generated::soft_needle_1 as needle;

fn ulp64(x: f64) -> f64 {
    let x = x.abs();
    f64::from_bits(x.to_bits() + 1) - x
}

fn ulp32(x: f64) -> f64 {
    let x = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(x.to_bits() + 1) - x) as f64
}

fn points(switches: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = (0..=20000).map(|i| -12.0 + 24.0 * i as f64 / 20000.0).collect();
    v.extend((0..2000).map(|i| -1e-3 + 2e-3 * i as f64 / 1999.0));
    v.push(0.0);
    for &s in switches {
        let mut a = s;
        let mut b = s;
        for _ in 0..64 {
            v.push(a);
            v.push(-b);
            a = f64::from_bits(a.to_bits() + 1);
            b = f64::from_bits(b.to_bits() - 1);
            v.push(b);
        }
    }
    v
}

/// (max error f64 in ulp, max error f32 in f32-ulp) of `S_0`.
fn s0_errors() -> (f64, f64) {
    let (mut e64, mut e32) = (0.0f64, 0.0f64);
    for x in points(&[0.5]) {
        let want = tests::soft::sphj_dd(0, x);
        let scale = want.abs().max(1.0 / 64.0);
        let got = needle::f64::shape_needle(&[x, 0.3], &[1.0])[2];
        e64 = e64.max((got - want).abs() / ulp64(scale));
        let xf = x as f32;
        let want32 = tests::soft::sphj_dd(0, xf as f64);
        let got32 = needle::f32::shape_needle(&[xf, 0.3], &[1.0])[2] as f64;
        e32 = e32.max((got32 - want32).abs() / ulp32(want32.abs().max(1.0 / 64.0)));
    }
    (e64, e32)
}

/// The kernel computes `-0.000512 * kappa * S1(0.08 * kappa)` with its literals
/// rounded to the target precision; the reference uses the same rounded
/// argument and factor (so that only the helper and the two products differ).
fn s1_errors() -> (f64, f64) {
    let (mut e64, mut e32) = (0.0f64, 0.0f64);
    for x in points(&[1.5]) {
        let kappa = x / 0.08;
        if kappa == 0.0 {
            continue;
        }
        let s1 = tests::soft::sphj_dd(1, 0.08 * kappa);
        let want = -0.000512 * kappa * s1;
        // the scale: the same product with S1 replaced by max(|S1|, S1(0)/64)
        let scale = (0.000512 * kappa).abs() * s1.abs().max(1.0 / 3.0 / 64.0);
        let got = needle::f64::jacobian_needle(&[kappa, 0.3])[2][0];
        e64 = e64.max((got - want).abs() / ulp64(scale));
        let kf = kappa as f32;
        let s1f = tests::soft::sphj_dd(1, (0.08f32 * kf) as f64);
        let want32 = -(0.000512f32 as f64) * kf as f64 * s1f;
        let scale32 = (0.000512f32 as f64 * kf as f64).abs() * s1f.abs().max(1.0 / 3.0 / 64.0);
        let got32 = needle::f32::jacobian_needle(&[kf, 0.3])[2][0] as f64;
        e32 = e32.max((got32 - want32).abs() / ulp32(scale32));
    }
    (e64, e32)
}

/// Measured: S0 1.0 ulp (f64), 1.3 ulp (f32); S1 through its kernel 3.0 /
/// 3.4 ulp. Bounds: S0 2 ulp; S1 4 ulp (helper error plus the products
/// around it).
#[test]
fn special_helpers_are_accurate_to_a_few_ulp() {
    let (a, b) = s0_errors();
    eprintln!("S0: {a:.2} ulp (f64), {b:.2} ulp (f32)");
    let (c, d) = s1_errors();
    eprintln!("S1 via jacobian: {c:.2} ulp (f64), {d:.2} ulp (f32)");
    assert!(a <= 2.0 && b <= 2.0, "S0: {a} {b}");
    assert!(c <= 4.0 && d <= 4.0, "S1: {c} {d}");
}

/// Exactly 0 and non-finite inputs: finite values at 0, NaN (no panic) for
/// NaN and infinity.
#[test]
fn special_helpers_at_zero_and_non_finite() {
    assert_eq!(needle::f64::shape_needle(&[0.0, 0.0], &[1.0])[2], 1.0);
    assert_eq!(needle::f32::shape_needle(&[0.0, 0.0], &[1.0])[2], 1.0);
    let j = needle::f64::jacobian_needle(&[0.0, 0.0]);
    assert!(j.iter().flatten().all(|x| x.is_finite()));
    assert!(needle::f64::shape_needle(&[f64::NAN, 0.0], &[1.0])[2].is_nan());
    assert!(needle::f64::shape_needle(&[f64::INFINITY, 0.0], &[1.0])[2].is_nan());
    assert!(needle::f32::shape_needle(&[f32::INFINITY, 0.0], &[1.0])[2].is_nan());
}

/// The emitted algorithm for every order the kernels can use (S_2 and S_3
/// appear only inside Coriolis terms, where no kernel exposes them alone):
/// the same Taylor coefficients (`codegen::internal::rust::sphj_taylor`), switch
/// (`sphj_switch`) and recurrence as the helpers, evaluated here in f64 and
/// f32 arithmetic (std sin/cos), against the double-double series. This
/// checks the numerical design (switch points, term counts), not the
/// emitted text, which the S0/S1 test above covers.
#[test]
fn helper_design_is_accurate_for_higher_orders() {
    use codegen::internal::rust::{sphj_switch, sphj_taylor};
    use codegen::Precision;
    fn eval64(n: u8, x: f64) -> f64 {
        let u = x * x;
        let x0 = sphj_switch(n);
        if u < x0 * x0 {
            let c = sphj_taylor(n, Precision::F64);
            c.iter().rev().fold(0.0, |acc, &ck| ck + u * acc)
        } else if n == 0 {
            x.sin() / x
        } else {
            let (s, c) = x.sin_cos();
            let mut jm = s / x;
            let mut j = (jm - c) / x;
            for m in 1..n as u32 {
                let next = (2 * m + 1) as f64 * j / x - jm;
                jm = j;
                j = next;
            }
            (0..n).fold(j, |acc, _| acc / x)
        }
    }
    fn eval32(n: u8, x: f32) -> f32 {
        let u = x * x;
        let x0 = sphj_switch(n) as f32;
        if u < x0 * x0 {
            let c: Vec<f32> = sphj_taylor(n, Precision::F32).iter().map(|&c| c as f32).collect();
            c.iter().rev().fold(0.0, |acc, &ck| ck + u * acc)
        } else if n == 0 {
            x.sin() / x
        } else {
            let (s, c) = x.sin_cos();
            let mut jm = s / x;
            let mut j = (jm - c) / x;
            for m in 1..n as u32 {
                let next = (2 * m + 1) as f32 * j / x - jm;
                jm = j;
                j = next;
            }
            (0..n).fold(j, |acc, _| acc / x)
        }
    }
    for n in 0..4u8 {
        let s0 = tests::soft::sphj_dd(n as u32, 0.0);
        let (mut e64, mut e32) = (0.0f64, 0.0f64);
        for x in points(&[sphj_switch(n)]) {
            let want = tests::soft::sphj_dd(n as u32, x);
            e64 = e64.max((eval64(n, x) - want).abs() / ulp64(want.abs().max(s0 / 64.0)));
            let xf = x as f32;
            let want = tests::soft::sphj_dd(n as u32, xf as f64);
            e32 = e32.max((eval32(n, xf) as f64 - want).abs() / ulp32(want.abs().max(s0 / 64.0)));
        }
        eprintln!("S{n}: {e64:.2} ulp (f64), {e32:.2} ulp (f32)");
        // measured: S0 1.0 / 1.3, S1 3.0 / 2.8, S2 5.0 / 4.6, S3 4.0 / 4.4 (f64 / f32)
        let bound = [2.0, 4.0, 6.0, 6.0][n as usize];
        assert!(e64 <= bound && e32 <= bound, "S{n}: {e64} {e32}");
    }
}
