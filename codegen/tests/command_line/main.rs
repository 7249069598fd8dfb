//! The `modelc` command line and writing an output folder: exit codes and
//! diagnostics (`cli`, `eval_cli`), the cost model flag (`cost_flag`),
//! all-or-nothing writes, locking, orphans and subsets (`crate_writes`).
//! `common` holds the scratch folders they share.
//!
//! One binary per theme, as `tests/command_line/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links
//! `codegen` and its dependencies again, and cargo runs the binaries one
//! after another, so 17 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p codegen --test
//! command_line crate_writes::`.

mod common;

mod cli;
mod cost_flag;
mod crate_writes;
mod eval_cli;
