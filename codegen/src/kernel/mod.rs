//! # The kernel layer
//!
//! What every derivation produces and every emitter consumes, independent
//! of the target language:
//!
//! | module | job |
//! |---|---|
//! | [`ir`] | the kernel IR: [`Kernel`], [`Arg`], [`Shape`] (and a tuple's [`Part`]s), [`Stage`], and its lowering to straight-line programs |
//! | [`staged`] | staged values ([`Staged`]), named bindings, forward-mode tangents through bound intermediates, merging several staged values into one body |
//! | [`choice`] | the choice among any number of equal formulations by weighted cost, with a structured [`Report`] of every candidate |
//! | [`names`] | the names of emitted temporaries, chosen so they never shadow a symbol |
//! | [`validate`] | the checks a kernel passes before any emitter sees it |
//! | [`values`] | a kernel's numeric values laid out by its shape (JSON, text), for `modelc eval` |
//!
//! May depend on: `sym`. Mechanics builds [`Staged`] values and
//! [`Choice`]s; `derive` assembles validated [`Kernel`]s; emitters read them.

pub(crate) mod choice;
pub(crate) mod ir;
pub(crate) mod names;
pub(crate) mod staged;
pub(crate) mod validate;
pub mod values;

pub(crate) use choice::{Candidate, Choice};
pub(crate) use ir::Lowered;
pub use ir::{Arg, Kernel, Part, Shape, Stage};
pub(crate) use staged::{bind_named, jvp, Staged};
