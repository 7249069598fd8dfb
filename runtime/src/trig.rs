//! Single-precision sine, cosine and arc tangent that never leave single
//! precision: [`sinf`], [`cosf`], [`sincosf`] and [`atan2f`].
//!
//! # Why hand-written
//!
//! `libm`'s `sinf`, `cosf` and `sincosf` (ports of FreeBSD's `s_sinf.c`,
//! `s_cosf.c`, `k_sinf.c`, `k_cosf.c` and `e_rem_pio2f.c`) convert the
//! argument to double precision and run their polynomials and their
//! argument reduction there. On a core with a single-precision FPU only
//! (Cortex-M4F) every one of those operations is a software routine: some
//! two thousand instructions a call, and an 808-byte stack frame for huge
//! arguments. The functions here use only `f32` and integer (`u32`, with
//! `u64` for the 32 x 32 -> 64-bit products of the large-argument
//! reduction) arithmetic, so they run on the single-precision FPU and the
//! integer multiplier.
//!
//! # The contract with generated code
//!
//! Generated single-precision kernels that take their trigonometry from
//! this module call exactly these four free functions, by path
//! (`modelc_runtime::trig::sinf` and so on):
//!
//! ```text
//! pub fn sinf(x: f32) -> f32
//! pub fn cosf(x: f32) -> f32
//! pub fn sincosf(x: f32) -> (f32, f32)   // (sin x, cos x) from one reduction
//! pub fn atan2f(y: f32, x: f32) -> f32
//! ```
//!
//! A firmware that supplies its own provider module in place of this one
//! must offer the same four free functions with the same signatures.
//!
//! # Method
//!
//! `x` is written as `x = k pi/2 + r`, `|r| <= pi/4` (a little more after
//! rounding), and `sin x`, `cos x` follow from `sin r`, `cos r` and `k mod 4`
//! (Muller, *Elementary Functions: Algorithms and Implementation*, ch. 11).
//! The reduced argument is carried as an unevaluated sum `hi + lo` of two
//! `f32`, `|lo| <= ulp(hi) / 2`, and the polynomials use `lo` in their
//! first-order terms.
//!
//! * `|x| < 2^-12`: `sin x = x` (keeps `-0.0` and subnormals), `cos x = 1`;
//!   both are the correctly rounded values there.
//! * `|x| <= pi/4`: no reduction.
//! * `|x| < 2048`: Cody and Waite's reduction (Cody & Waite, *Software
//!   Manual for the Elementary Functions*, 1980) with `k = round(x 2/pi)`
//!   and `pi/2` split into four `f32` parts `C1 + C2 + C3 + C4`, the first
//!   three of 12 significant bits so that `k Ci` is exact for `|k| <= 1304`,
//!   the tail of `pi/2` beyond them below `2^-68`. `x - k C1` is exact; the
//!   next two subtractions are error-free transformations (Dekker's
//!   Fast2Sum: either the larger operand comes first, or the operands'
//!   grids make the difference exact), and `k C4` (below `2^-33`) joins the
//!   low part. The error of `hi + lo` is below `2^-56 + 2^-46 |r|`, while
//!   `|r| >= 2^-27.8` for every `f32` in this range (the closest to a
//!   multiple of `pi/2` is `x = 252.898 20`, `k = 161`), so `hi + lo` has a
//!   relative error below `2^-28` (0.01 ulp after the kernels).
//! * larger finite `|x|`: Payne and Hanek's reduction (Payne & Hanek,
//!   "Radian reduction for trigonometric functions", *SIGNUM Newsletter*
//!   18(1), 1983) in integer arithmetic: the 24-bit significand times a
//!   96-bit window of the bits of `2/pi` chosen by the exponent gives
//!   `x 2/pi mod 4` with 94 fraction bits (error below `2^-70`); its 64
//!   leading fraction bits, normalised, times a 64-bit `pi/2` give `r` to
//!   `64 - n` correct bits when the fraction has `n` leading zeros,
//!   split into `hi + lo`. Over every `f32` from 2048 up, `n <= 29` (a
//!   scan of all of them in the manner of Muller's search for the worst
//!   cases of range reduction, ch. 11; the closest to a multiple of `pi/2`
//!   is `x = 2.199 938 5e10`, bits `0x50a3e87f`), so `r` keeps at least 34
//!   correct bits, 10 more than needed. The state is a few integer words
//!   on the stack, and the table has 8 words.
//! * NaN and infinities give NaN.
//!
//! The polynomials are minimax (Remez, relative error, on `|r| <= pi/4 +
//! 0.001`, coefficients rounded to `f32` one at a time with the rest
//! refitted): `sin r = r + r z (S1 + z S2 + z^2 S3 + z^3 S4)`, `z = r^2`,
//! relative error `2^-32.5`; `cos r = 1 - z/2 + z^2 (K1 + z K2 + z^2 K3)`,
//! relative error `2^-33`, with the rounding error of `1 - z/2` recovered
//! as in FreeBSD's `k_cosf.c`. Evaluation is Horner's rule with plain `*`
//! and `+` (no fused multiply-add, which is not in `core` and is a
//! software routine where the FPU lacks it).
//!
//! # Accuracy
//!
//! Measured on every finite `f32` (the `trig_exhaustive` example, against
//! the double-precision `sin` and `cos` of the host's `std`, errors in
//! `f32` ulps of the reference; "not correctly rounded" counts results that
//! differ from the reference rounded to `f32`):
//!
//! | range | values | function | max error | at | not correctly rounded |
//! |---|---|---|---|---|---|
//! | `[-2 pi, 2 pi]` | 2,173,837,238 | [`sinf`] | 0.775 ulp | `x = 0.826 086 34` | 0.113 % |
//! | | | [`cosf`] | 0.783 ulp | `x = 2.376 818 7` | 0.125 % |
//! | `2 pi <= abs(x) <= f32::MAX` | 2,104,352,842 | [`sinf`] | 0.787 ulp | `x = 6.771 979e20` | 2.93 % |
//! | | | [`cosf`] | 0.788 ulp | `x = 1.036 761 6e15` | 2.93 % |
//!
//! So both are within 0.79 ulp for every `f32`. The largest errors come
//! from the last additions of the kernels (half an ulp) plus the rounding
//! errors of the `r^3` and `r^2/2` terms near `|r| = pi/4`; the reduction
//! adds about 0.01 ulp at most. [`sincosf`] equals `(sinf(x), cosf(x))` bit
//! for bit (checked on all of them too), and `sin` is odd and `cos` even
//! bit for bit.
//!
//! # Arc tangent
//!
//! [`atan2f`] calls `libm::atan2f`, FreeBSD's `e_atan2f.c` and `s_atanf.c`:
//! read in `libm` 0.2.16, both compute in `f32` only (bit tests, `fabsf` as
//! a bit mask, single-precision polynomial and table), so they need no
//! replacement.
//!
//! No allocation, no `unsafe`, no indexing (the one table is read with
//! `get`), no panicking path; integer arithmetic cannot overflow or wraps.

use core::f32::consts::FRAC_2_PI;

/// `1.5 * 2^23`: adding and subtracting it rounds a value below `2^22` in
/// magnitude to the nearest integer, which then sits in its low bits.
const SHIFTER: f32 = 12_582_912.0;
/// `pi/2` in four parts (Cody and Waite): 12, 12, 12 and 24 bits.
const C1: f32 = 1.570_800_8; // 0x3fc91000
const C2: f32 = -4.453_584_6e-6; // 0xb6957000
const C3: f32 = -8.706_138e-10; // 0xb06f5000
const C4: f32 = 6.223_372e-14; // 0x298c234c

/// Minimax coefficients of `(sin r - r) / r^3` in `z = r^2`.
const S1: f32 = -0.166_666_67; // 0xbe2aaaab
const S2: f32 = 0.008_333_379; // 0x3c0888ba
const S3: f32 = -1.985_306_4e-4; // 0xb9502caa
const S4: f32 = 2.832_51e-6; // 0x363e1627
/// Minimax coefficients of `(cos r - 1 + z/2) / z^2` in `z = r^2`.
const K1: f32 = 0.041_666_646; // 0x3d2aaaa5
const K2: f32 = -0.001_388_731; // 0xbab60614
const K3: f32 = 2.443_232_7e-5; // 0x37ccf406

/// `pi/2 * 2^63`, rounded to nearest.
const PIO2_63: u64 = 0xc90f_daa2_2168_c235;
/// The bits of `2/pi` after the binary point, preceded by one zero word so
/// that a 96-bit window may start up to 31 bits before the point.
const TWO_OVER_PI: [u32; 8] = [
    0x0000_0000,
    0xa2f9_836e,
    0x4e44_1529,
    0xfc27_57d1,
    0xf534_ddc0,
    0xdb62_9599,
    0x3c43_9041,
    0xfe51_63ab,
];

/// Bits of `|x|` below which `sin x = x` and `cos x = 1` (`2^-12`).
const TINY: u32 = 0x3980_0000;
/// Bits of the `f32` just above `pi/4`: no reduction up to here.
const PIO4: u32 = 0x3f49_0fdb;
/// Bits of `2048`: Cody and Waite below, Payne and Hanek from here.
const CW_LIMIT: u32 = 0x4500_0000;
/// Bits of `+inf`.
const INF: u32 = 0x7f80_0000;

/// `sin x` (`x` in radians), within 1 ulp everywhere.
///
/// Measured on every `f32` in `[-2 pi, 2 pi]`: at most 0.775 ulp, 99.89 % of
/// the results correctly rounded (see the [module documentation](self)). `sin(-0.0) = -0.0`; NaN and infinities give NaN.
pub fn sinf(x: f32) -> f32 {
    let ix = x.to_bits() & 0x7fff_ffff;
    if ix < TINY {
        return x;
    }
    if ix <= PIO4 {
        return sin_poly(x);
    }
    if ix >= INF {
        return f32::NAN;
    }
    let (q, hi, lo) = reduce(x, ix);
    let v = if q & 1 == 0 {
        sin_poly2(hi, lo)
    } else {
        cos_poly2(hi, lo)
    };
    // Quadrants 2 and 3 negate.
    f32::from_bits(v.to_bits() ^ ((q & 2) << 30))
}

/// `cos x` (`x` in radians), within 1 ulp everywhere.
///
/// Measured on every `f32` in `[-2 pi, 2 pi]`: at most 0.783 ulp, 99.87 % of
/// the results correctly rounded. NaN and infinities give NaN.
pub fn cosf(x: f32) -> f32 {
    let ix = x.to_bits() & 0x7fff_ffff;
    if ix < TINY {
        return 1.0;
    }
    if ix <= PIO4 {
        return cos_poly(x);
    }
    if ix >= INF {
        return f32::NAN;
    }
    let (q, hi, lo) = reduce(x, ix);
    let v = if q & 1 == 0 {
        cos_poly2(hi, lo)
    } else {
        sin_poly2(hi, lo)
    };
    // Quadrants 1 and 2 negate.
    f32::from_bits(v.to_bits() ^ ((q.wrapping_add(1) & 2) << 30))
}

/// `(sin x, cos x)` from one argument reduction, bit for bit equal to
/// `(sinf(x), cosf(x))`.
pub fn sincosf(x: f32) -> (f32, f32) {
    let ix = x.to_bits() & 0x7fff_ffff;
    if ix < TINY {
        return (x, 1.0);
    }
    if ix <= PIO4 {
        return (sin_poly(x), cos_poly(x));
    }
    if ix >= INF {
        return (f32::NAN, f32::NAN);
    }
    let (q, hi, lo) = reduce(x, ix);
    let (s, c) = (sin_poly2(hi, lo), cos_poly2(hi, lo));
    // (s, c), (c, -s), (-s, -c), (-c, s) in quadrants 0 to 3.
    let (a, b) = if q & 1 == 0 { (s, c) } else { (c, s) };
    (
        f32::from_bits(a.to_bits() ^ ((q & 2) << 30)),
        f32::from_bits(b.to_bits() ^ ((q.wrapping_add(1) & 2) << 30)),
    )
}

/// `atan2(y, x)`: the angle of the point `(x, y)` in `[-pi, pi]`.
///
/// `libm::atan2f` (FreeBSD's `e_atan2f.c`), which computes in `f32` only.
pub fn atan2f(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

/// `sin x` for `|x| <= pi/4`.
#[inline(always)]
fn sin_poly(x: f32) -> f32 {
    let z = x * x;
    x + x * (z * (S1 + z * (S2 + z * (S3 + z * S4))))
}

/// `sin(hi + lo)` for `|hi| <= pi/4 + 0.001`, `|lo| <= ulp(hi) / 2`:
/// `sin hi + lo cos hi`, with `cos hi ~ 1 - z/2`.
#[inline(always)]
fn sin_poly2(hi: f32, lo: f32) -> f32 {
    let z = hi * hi;
    let p = z * (S1 + z * (S2 + z * (S3 + z * S4)));
    hi + (lo * (1.0 - 0.5 * z) + hi * p)
}

/// `cos x` for `|x| <= pi/4`.
#[inline(always)]
fn cos_poly(x: f32) -> f32 {
    let z = x * x;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // (1 - w) - hz is the rounding error of w, exactly.
    w + (((1.0 - w) - hz) + z * z * (K1 + z * (K2 + z * K3)))
}

/// `cos(hi + lo)` for `|hi| <= pi/4 + 0.001`, `|lo| <= ulp(hi) / 2`:
/// `cos hi - lo sin hi`, with `sin hi ~ hi`.
#[inline(always)]
fn cos_poly2(hi: f32, lo: f32) -> f32 {
    let z = hi * hi;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * z * (K1 + z * (K2 + z * K3)) - hi * lo))
}

/// `x = q pi/2 + hi + lo` for finite `|x| > pi/4` (`ix` = bits of `|x|`),
/// `|hi + lo| <= pi/4 + 0.001`, `|lo| <= ulp(hi) / 2`; only `q mod 4`
/// matters.
#[inline(always)]
fn reduce(x: f32, ix: u32) -> (u32, f32, f32) {
    if ix < CW_LIMIT {
        cody_waite(x)
    } else {
        payne_hanek(x, ix)
    }
}

/// Cody and Waite's reduction for `|x| < 2048` (`|k| <= 1304`).
#[inline(always)]
fn cody_waite(x: f32) -> (u32, f32, f32) {
    let t = x * FRAC_2_PI + SHIFTER;
    let k = t - SHIFTER;
    // The low bits of t's significand are k (mod 4, two's complement).
    let q = t.to_bits() & 3;
    let a = x - k * C1; // exact: k C1 exact, difference on x's grid
    let p2 = k * C2; // exact (12 + 11 bits)
    let s = a - p2; // Fast2Sum: |a| >= |p2|, or else s is exact
    let e = (a - s) - p2;
    let p3 = k * C3; // exact
    let s2 = s - p3; // Fast2Sum, as above
    let e2 = (s - s2) - p3;
    let lo = (e + e2) - k * C4;
    fast_two_sum(q, s2, lo)
}

/// `(q, h, l)` with `h + l = a + b` exactly, `|l| <= ulp(h) / 2`, for
/// `|a| >= |b|` (or `a`'s exponent at least `b`'s).
#[inline(always)]
fn fast_two_sum(q: u32, a: f32, b: f32) -> (u32, f32, f32) {
    let h = a + b;
    let l = b - (h - a);
    (q, h, l)
}

/// `2^e` for `-126 <= e <= 127` (`e + 127` given as `biased`).
#[inline(always)]
fn pow2(biased: u32) -> f32 {
    f32::from_bits((biased & 0xff) << 23)
}

/// Payne and Hanek's reduction for finite `|x| >= 2048` (`ix` = bits of
/// `|x|`), in integer arithmetic.
fn payne_hanek(x: f32, ix: u32) -> (u32, f32, f32) {
    // |x| = m 2^(e - 150), m a 24-bit integer, e in [138, 254].
    let m = u64::from((ix & 0x007f_ffff) | 0x0080_0000);
    let e = ix >> 23;
    // Bit i after the point of 2/pi sits at bit position i + 31 of the
    // table; terms m b_i 2^(e - 150 - i) with e - 150 - i >= 2 are
    // multiples of 4 and drop out, so the window starts at i = e - 151,
    // position t0 = e - 120 (18 ..= 134: word 0 ..= 4, all in the table).
    let t0 = e.wrapping_sub(120);
    let j = (t0 >> 5) as usize;
    let sh = t0 & 31;
    let table = |i: usize| -> u64 { u64::from(TWO_OVER_PI.get(i).copied().unwrap_or(0)) };
    let word = |i: usize| -> u32 { (((table(j + i) << 32) | table(j + i + 1)) >> (32 - sh)) as u32 };
    let (w0, w1, w2) = (word(0), word(1), word(2));
    // m * (w0 w1 w2) mod 2^96 = 2 integer bits and 94 fraction bits of
    // x 2/pi (mod 4).
    let p2 = m * u64::from(w2);
    let p1 = m * u64::from(w1);
    let p0 = m * u64::from(w0);
    let lo_word = p2 as u32;
    let mid = (p2 >> 32) + (p1 & 0xffff_ffff);
    let mid_word = mid as u32;
    let hi_word = ((p1 >> 32) as u32)
        .wrapping_add(p0 as u32)
        .wrapping_add((mid >> 32) as u32);
    let mut q = hi_word >> 30;
    // The 64 leading fraction bits.
    let mut f = (((u64::from(hi_word) << 32) | u64::from(mid_word)) << 2) | u64::from(lo_word >> 30);
    let mut neg = false;
    if f >> 63 != 0 {
        // Fraction >= 1/2: round to the next quadrant, r = -(1 - fraction).
        q = q.wrapping_add(1);
        f = f.wrapping_neg();
        neg = true;
    }
    let lz = f.leading_zeros(); // at most 29 for an f32 (module doc)
    let n = f.wrapping_shl(lz);
    // r = n 2^-(64 + lz) * pi/2 = top64(n * PIO2_63) 2^-(63 + lz).
    let t = mul_hi(n, PIO2_63);
    let hi = ((t >> 40) as u32) as f32 * pow2(104u32.wrapping_sub(lz));
    let lo = (((t >> 16) as u32) & 0x00ff_ffff) as f32 * pow2(80u32.wrapping_sub(lz));
    let (hi, lo) = if neg { (-hi, -lo) } else { (hi, lo) };
    let (hi, lo) = if x.to_bits() >> 31 != 0 {
        // -x = (-q) pi/2 - r
        q = q.wrapping_neg();
        (-hi, -lo)
    } else {
        (hi, lo)
    };
    fast_two_sum(q, hi, lo)
}

/// The high 64 bits of the 128-bit product `a b`, from 32 x 32 -> 64-bit
/// products.
#[inline(always)]
fn mul_hi(a: u64, b: u64) -> u64 {
    let (a1, a0) = (a >> 32, a & 0xffff_ffff);
    let (b1, b0) = (b >> 32, b & 0xffff_ffff);
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 32) + (p01 & 0xffff_ffff) + (p10 & 0xffff_ffff);
    p11.wrapping_add(p01 >> 32)
        .wrapping_add(p10 >> 32)
        .wrapping_add(mid >> 32)
}
