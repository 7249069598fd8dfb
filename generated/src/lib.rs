//! @generated placeholder; regenerate with `cargo run -p codegen --bin modelc -- generate models/`.
#![no_std]
