//! codegen
pub mod sym;
