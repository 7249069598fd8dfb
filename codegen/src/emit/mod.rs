//! # Emitters
//!
//! [`kernel`] describes a generated function independently of the target;
//! [`rust`] turns kernels into `no_std` Rust; [`listing`] into readable
//! equation listings.

pub mod kernel;
pub mod listing;
pub mod rust;
