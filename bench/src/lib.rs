//! Benchmarks: the generated kernels against a numeric nalgebra
//! implementation (criterion, `cargo bench -p bench`), the generator's cost
//! and growth (`genbench`), the compile cost of its output, and the report
//! that writes `BENCHMARKS.md` (`report`).
//!
//! * [`numeric`]: the rigid-body baseline "a Rust user would write today"
//!   (FK, geometric Jacobian, RNEA, CRBA, forward dynamics), generic over
//!   `f32`/`f64`, fixed-size nalgebra types, no allocation after setup.
//! * [`soft`]: the same for serial PCC soft arms (FK and Jacobian).
//! * [`chains`]: random modified-DH chains with full inertias, as model-file
//!   text, for the generator benchmarks.
//! * [`timing`]: the median-of-N timer, statistics and the least-squares growth fit.
//! * [`baselines`]: the `BENCHMARKS.md` section of the optional Pinocchio
//!   and CasADi baselines (`bench/baselines/`, outside CI).
//!
//! Nothing here shares code with the symbolic path: the baselines read the
//! model IR once (`model_dsl::load_file`) and compute numerically.

// Matrix code indexes rows and columns symmetrically.
#![allow(clippy::needless_range_loop)]

pub mod baselines;
pub mod chains;
pub mod numeric;
pub mod soft;
pub mod timing;

#[cfg(test)]
mod tests;

use std::path::PathBuf;

/// The workspace root (the parent of this crate).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Load `models/<name>.toml` of the workspace.
pub fn load_model(name: &str) -> Result<model_dsl::Model, String> {
    let path = workspace_root().join("models").join(format!("{name}.toml"));
    model_dsl::load_file(&path).map_err(|d| d.to_string())
}

/// A small deterministic generator (SplitMix64), for sample configurations
/// and random chains. Not for anything cryptographic.
///
/// This crate's one generator, on purpose not the `tests` crate's
/// (`tests::sampling`, xorshift64): the benchmark chains and input sets of
/// `BENCHMARKS.md` are defined by this sequence and these seeds, and the
/// `bench` manifest does not depend on `tests`. [`sample_q`] follows the
/// same rule as `tests::sampling::sample_q` (within the joint limits, else
/// `[-pi, pi)`).
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A configuration inside the joint limits of `model` (or in `[-pi, pi]`
/// for joints without limits).
pub fn sample_q<const N: usize>(model: &model_dsl::Model, rng: &mut Rng) -> [f64; N] {
    let ind = model.independent_joints();
    core::array::from_fn(|k| {
        let (lo, hi) = ind
            .get(k)
            .and_then(|j| model.joints[j.0].limits)
            .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
        rng.range(lo, hi)
    })
}

/// A vector with entries uniform in `[lo, hi)`.
pub fn sample_vec<const N: usize>(rng: &mut Rng, lo: f64, hi: f64) -> [f64; N] {
    core::array::from_fn(|_| rng.range(lo, hi))
}

/// `f64` array to `f32`.
pub fn to_f32<const N: usize>(x: &[f64; N]) -> [f32; N] {
    core::array::from_fn(|k| x[k] as f32)
}

/// The cargo target directory (`$CARGO_TARGET_DIR`, else `<workspace>/target`).
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Where `genbench` and `compilebench` leave their raw results (JSON) for `report`.
pub fn results_dir() -> PathBuf {
    target_dir().join("bench-results")
}

/// Peak resident set size of this process (`VmHWM` of /proc/self/status), in kB.
pub fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
