//! Generating code from models: what `check` accepts compiles
//! (`check_implies_compiles`), model text is only data (`emit_safety`),
//! the choice among every form and a settable cost model (`formulations`),
//! names, limits, runtime parameters, the operation counts in the docs, the
//! planar arm's textbook form, and the layering of `codegen`'s own sources
//! (`layers`).
//!
//! One binary per theme, as `tests/generation/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links
//! `codegen` and its dependencies again, and cargo runs the binaries one
//! after another, so 17 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p codegen --test
//! generation emit_safety::`.

mod check_implies_compiles;
mod emit_safety;
mod formulations;
mod layers;
mod limits;
mod names;
mod op_count_docs;
mod planar_textbook;
mod refused;
mod runtime_params;
