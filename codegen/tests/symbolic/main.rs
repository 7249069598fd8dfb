//! The symbolic engine (`codegen::sym`): simplification rules, property
//! tests over random expression trees, angle addition, binary sharing of
//! products and sums, and expression swell.
//!
//! One binary per theme, as `tests/symbolic/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links
//! `codegen` and its dependencies again, and cargo runs the binaries one
//! after another, so 17 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p codegen --test symbolic
//! sym_rules::`.

mod sym_angles;
mod sym_props;
mod sym_rules;
mod sym_share;
mod sym_swell;
