//! Kinematics and inverse kinematics of the generated kernels: the Barrett
//! hand's forward kinematics, closed-form inverse kinematics (general and
//! planar fingers), numeric inverse kinematics (the runtime solvers and the
//! generated `ik_<frame>`), and the Jacobian time derivatives.
//!
//! One binary per theme, as `tests/kinematics/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links the
//! `generated` crate and nalgebra again, and cargo runs the binaries one
//! after another, so 34 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p tests --test kinematics
//! numeric_ik_pose::`.

mod barrett_bh282_kinematics;
mod closed_form_ik;
mod closed_form_ik_planar;
mod jacobian_rate;
mod numeric_ik;
mod numeric_ik_generated;
mod numeric_ik_pose;
