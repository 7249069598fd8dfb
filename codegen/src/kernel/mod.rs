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
//! | [`names`] | the local names of symbols and temporaries, chosen so they never shadow a symbol |
//! | [`roles`] | the typed role of a stage (a Newton-Euler pass, the tangents along one coordinate, a factorisation, ...) |
//! | [`program`] | the typed kernel program back ends print: the pass pipeline (lower, name, write statements by section, outline) |
//! | [`outline`] | the outlining pass: large kernels' tangent sections as functions of their own |
//! | [`ik`] | closed-form inverse kinematics as the constants of a fixed template |
//! | [`validate`] | the checks a kernel passes before any emitter sees it |
//! | [`values`] | a kernel's numeric values laid out by its shape (JSON, text), for `modelc eval` |
//!
//! May depend on: `sym`. Mechanics builds [`Staged`] values and
//! [`Choice`]s; `derive` assembles validated [`Kernel`]s; back ends turn
//! each into a [`KernelProgram`] once and only print that. A new back end
//! (C for C firmware, a batched SIMD form) is one more printer of
//! [`KernelProgram`]: the statements, names, sections, output parts and
//! outlined functions are decided here, target-independently.

pub(crate) mod choice;
pub(crate) mod ik;
pub(crate) mod ir;
pub(crate) mod names;
pub(crate) mod outline;
pub(crate) mod program;
pub(crate) mod roles;
pub(crate) mod staged;
pub(crate) mod validate;
pub mod values;

pub(crate) use choice::{Candidate, Choice};
pub use ir::{Arg, Kernel, Part, Shape, Stage};
pub(crate) use program::KernelProgram;
pub(crate) use staged::{bind_named, jvp, Staged};
