//! Whole-model checks: every output of every shipped model against the
//! independent references (`symbolic_vs_reference`), the compiled static
//! force and Christoffel kernels against them
//! (`compiled_static_force_christoffel`), the URDF inputs (`urdf_models`),
//! published URDFs as their makers ship them (`published_urdf`), and the
//! committed `generated/` crate being exactly what `models/` produce now
//! (`generated_crate`).
//!
//! One binary per theme, as `tests/models/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links the
//! `generated` crate and nalgebra again, and cargo runs the binaries one
//! after another, so 34 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p tests --test models
//! generated_crate::`.

mod compiled_static_force_christoffel;
mod generated_crate;
mod kernel_eval;
mod published_urdf;
mod symbolic_vs_reference;
mod urdf_models;
mod urdf_reading;
