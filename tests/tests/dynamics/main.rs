//! Dynamics of the generated kernels against independent references:
//! structure and physics of the rigid-body dynamics, their derivatives, the
//! combined mass/Coriolis/gravity kernels, payload and friction,
//! identification (regressors), models given by their energies, the PCC
//! rigid-link equivalent, the Barrett hand in motor coordinates, and the
//! textbook listings. `common_dyn` holds the helpers several of them share.
//!
//! One binary per theme, as `tests/dynamics/main.rs` with one `mod` per
//! former test file, instead of one binary per file: each binary links the
//! `generated` crate and nalgebra again, and cargo runs the binaries one
//! after another, so 34 small binaries cost far more than a few grouped
//! ones. The directory form is the one cargo discovers by itself
//! (`tests/*/main.rs`): no `[[test]]` table or `autotests = false` to keep
//! in step with the files, each file keeps its name with its `snapshots/`
//! or `*.proptest-regressions` beside it, and one file's tests are still
//! run on their own by module path: `cargo test -p tests --test dynamics
//! lagrangian_models::`.

mod common_dyn;

mod barrett_motors;
mod dynamics_derivatives;
mod dynamics_listings;
mod dynamics_physics;
mod dynamics_structure;
mod energy_derivatives;
mod lagrangian_models;
mod mass_coriolis_gravity;
mod mass_coriolis_matrix_gravity;
mod paired_derivatives;
mod payload_and_friction;
mod pcc_rigid_links;
mod regressor;
