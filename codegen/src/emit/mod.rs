//! # Emitters
//!
//! Back ends that consume validated [`crate::kernel::Kernel`]s: [`rust`]
//! turns them into `no_std` Rust, [`listing`] into readable equation
//! listings; [`ik_listing`] lists closed-form finger inverse kinematics
//! (emitted from a template, not from kernels). May depend on: `kernel`,
//! `sym`.

pub(crate) mod ik_listing;
pub mod listing;
pub mod rust;
