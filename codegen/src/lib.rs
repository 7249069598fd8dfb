//! # codegen: the symbolic engine, the derivations and the emitters
//!
//! The crate is a pipeline of layers; each may import only the layers its
//! row names (a test, `tests/generation/layers.rs`, reads this table and checks every
//! `crate::` path against it):
//!
//! | layer | job | may import |
//! |---|---|---|
//! | [`sym`] | the symbolic engine: hash-consed DAG, simplification, diff, CSE, counts, printing | — |
//! | `kernel` | the target-independent kernel IR, staged values, formulation choice, temporaries' names, validation | `sym` |
//! | `mechanics` | the mathematics of the models: kinematics, Lagrangian terms, Newton-Euler, CRBA, LDLᵀ, soft segments | `sym`, `kernel` |
//! | `derive` | model IR → documented, validated kernels, one file per family | `sym`, `kernel`, `mechanics` |
//! | `emit` | back ends: `no_std` Rust and equation listings | `sym`, `kernel` |
//! | `generate` | the one load → generate loop of the CLI, build.rs and tests | `sym`, `kernel`, `derive`, `emit` |
//! | `files` | model files in; generated files out, all-or-nothing | `generate` |
//! | `build_api` | the build.rs API: [`compile_models`], [`Config`] | `generate`, `files` |
//! | `internal` | what the `modelc` CLI, the tests and the benchmarks use (no stability promise) | all |
//!
//! Every layer may use `model-dsl` (the front end and its IR). Data flows
//! one way: model-dsl → mechanics → derive → kernel → emit → generate.
//!
//! The public API is the build.rs API ([`compile_models`], [`Config`],
//! [`OutputSet`], [`Dynamics`], [`FrameOutput`], [`Limits`], [`CostModel`], [`Error`], [`Precision`];
//! the catalogue of outputs is [`model_dsl::catalogue`]) and the symbolic engine [`sym`].

// Matrix code indexes rows and columns symmetrically (`d[i][j]`, `d[j][i]`);
// iterator rewrites of those loops read worse.
#![allow(clippy::needless_range_loop)]

mod build_api;
mod derive;
mod emit;
mod files;
mod generate;
#[doc(hidden)]
pub mod internal;
mod kernel;
mod mechanics;
pub mod sym;

pub use build_api::{compile_models, Config, Dynamics, Error, FrameOutput, OutputSet, Problem, ProblemKind};
pub use derive::Limits;
pub use model_dsl::{Precision, Trig};
pub use sym::CostModel;
