//! Soft (PCC) segments and tendons: kinematics, dynamics (also at and near
//! the straight configuration), cables, pneumatic chambers, concentric
//! tubes, the `S_n` special functions, the soft equation listings, and
//! tendon-driven fingers (rolling joints, tendon lengths by expressions).
//!
//! One binary per theme, as `tests/soft/main.rs` with one `mod` per former
//! test file, instead of one binary per file: each binary links the
//! `generated` crate and nalgebra again, and cargo runs the binaries one
//! after another, so 34 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p tests --test soft
//! soft_tubes::`.

mod soft_cables;
mod soft_dynamics;
mod soft_kinematics;
mod soft_listings;
mod soft_pressure;
mod soft_special;
mod soft_straight_dynamics;
mod soft_tubes;
mod tendon_expressions;
mod tendon_finger;
