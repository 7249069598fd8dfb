//! The scalar type of the run-time pieces: [`Real`], implemented for `f32`
//! and `f64` with `libm`'s square root and arc tangent.
//!
//! The generated kernels come in two concrete precisions; the run-time code
//! is hand-written once, generic over this trait, and monomorphised at the
//! firmware's call site.

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point scalar (`f32` or `f64`).
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// `x` converted (exactly for `f64`, identically for `f32`).
    fn from_f32(x: f32) -> Self;
    /// The square root (`libm`); NaN for negative arguments.
    fn sqrt(self) -> Self;
    /// The absolute value.
    fn abs(self) -> Self;
    /// `atan2(self, x)`: the angle of `(x, self)` in `[-pi, pi]` (`libm`).
    fn atan2(self, x: Self) -> Self;
    /// Whether the value is neither infinite nor NaN.
    fn is_finite(self) -> bool;

    /// Whether the value is greater than zero (false for NaN).
    fn is_positive(self) -> bool {
        self > Self::ZERO
    }

    /// `self` limited to `[lo, hi]` (`lo <= hi` is the caller's business;
    /// a NaN passes through unchanged).
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f32(x: f32) -> Self {
        x
    }
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    fn abs(self) -> Self {
        libm::fabsf(self)
    }
    fn atan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f32(x: f32) -> Self {
        f64::from(x)
    }
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    fn abs(self) -> Self {
        libm::fabs(self)
    }
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}
