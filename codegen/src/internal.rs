//! What the `modelc` CLI, the test suites and the benchmarks use: the
//! generation loop, derived kernels and the emitters. Not part of the
//! stable API; build scripts use [`crate::compile_models`] and
//! [`crate::Config`].

pub use crate::derive::{derive, derive_with, DeriveError, Derived};
pub use crate::emit::{listing, rust};
pub use crate::files::*;
pub use crate::generate::*;
pub use crate::kernel::choice::{Count, Form, Kind, Report};
pub use crate::kernel::{values, Arg, Kernel, Part, Shape, Stage};
pub use crate::mechanics::limits::LimitHit;
pub use model_dsl::names::ident;
