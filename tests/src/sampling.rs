//! Seeded pseudo-random sampling for the integration tests: xorshift64
//! (shifts 13, 7, 17), no dependency, the same sequence on every machine.

use nalgebra::DVector;

/// xorshift64 state; seed with any non-zero value (`Rng(seed)`).
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[0, 1)` (53 random bits). Not an `Iterator`: it never ends
    /// and returns `f64`, not `Option`.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// Uniform in `[-pi, pi)`.
    pub fn angle(&mut self) -> f64 {
        self.range(-std::f64::consts::PI, std::f64::consts::PI)
    }

    /// `n` values uniform in `[lo, hi)`.
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.range(lo, hi))
    }
}
