//! The Rust emitter: kernels to `#![no_std]` functions built with `quote`,
//! checked by parsing with `syn` and formatted with `prettyplease`.
//!
//! Every function is straight-line code: inputs destructured from fixed-size
//! arrays (no indexing), one `let` per CSE temporary (`sin`/`cos` pairs from
//! one `sincos`), outputs returned as array literals. Maths goes
//! through `libm` (`sqrt`/`sqrtf`, ...), and the f32 sine, cosine and
//! atan2 through the model's trigonometry provider (`trig`), so nothing
//! needs `std`.
//!
//! Statements come in CSE order. Two reorderings were measured with
//! callgrind instruction counts on the Barrett hand, the PUMA 560 and a
//! 7-DoF chain (M, C qd, G, ID, FD, FK, J, C; f32 and f64): all `sin`/`cos`
//! of the inputs first (a `libm` call in the middle of the arithmetic
//! spills every live value), and each value just before its first use.
//! Both moved most kernels by less than 3 % either way (the chain's
//! forward dynamics got 5 % slower): the compiler already schedules the
//! arithmetic, so neither is done.
//!
//! No fused multiply-add is emitted. Rust never contracts `a * b + c` on
//! its own, and a `no_std` crate with `libm` as its only maths has no
//! fast, safe way to ask for one (Rust 1.95, libm 0.2.16): `f64::mul_add`
//! is in `std` only; `core::arch::x86_64::_mm_fmadd_sd` is a
//! `#[target_feature]` function, which safe code may call only from a
//! function that itself enables `fma` (a global `-C target-feature=+fma`
//! does not count), so it needs `unsafe`; and `libm::fma` picks its
//! implementation at run time on x86-64 even when `fma` is enabled at
//! compile time, so every call is an indirect call (12 instructions per
//! fused operation against 2.3 for `a * b + c`).
//!
//! Presentation, for the engineer who reviews a diff of the output:
//!
//! - Constants are the shortest decimals that read back as the value in the
//!   target type ([`crate::sym::num::decimal`]), in exponent form below
//!   `1e-4` and from `1e16` on. A constant that is not finite in the target
//!   type is an [`EmitError`], not a panic.
//! - `sin`/`cos` of a coordinate `q1` are named `s_q1`/`c_q1` (`_`
//!   appended to both while a symbol of the kernel has either name; of a
//!   sum of coordinates `q2 + q3`: `s_q2_q3` when that name is unambiguous
//!   and free), computed by one `sincos` call as `let (s_q1, c_q1) = ...`;
//!   other temporaries are `t<k>` (`s<k>_t<j>` in the `k`-th stage that has
//!   such temporaries), numbered in the order they are written, the sine of
//!   a pair before its cosine (the kernel layer names them).
//! - Bodies longer than [`SECTION_MIN_STATEMENTS`] statements get section
//!   comments (`// inputs`, one per group of stages, `// outputs`):
//!   `prettyplease` drops comments, so they are emitted as marker
//!   statements and turned into comments by [`format_file`].
//! - All text that comes from a model file goes through one path
//!   ([`text_lines`], [`clean_line`], [`doc_attrs`]) before it reaches a
//!   doc attribute, a comment or a listing.
//! - Doc comments are written a paragraph per line and wrapped at
//!   [`DOC_WIDTH`] columns by [`format_file`] ([`wrap_docs`]): prose breaks
//!   at spaces; code spans, links, headings, tables and code blocks do not.
//!
//! | module | job |
//! |---|---|
//! | `function` | a kernel program printed as one function (and its outlined tangent sections): signature, statements, outputs, docs |
//! | `expr` | one expression to tokens, parenthesised by precedence |
//! | `table` | the names table of a model module's docs |
//! | `literal` | the target type ([`model_dsl::Precision`]): its name, `libm` functions, literals, [`EmitError`] |
//! | `text` | the one escaping path for model text |
//! | `format` | `prettyplease` formatting and section comments |
//! | `wrap` | doc comments wrapped at a fixed width |
//! | `special` | the `S_n` helpers of soft segments |
//! | `trig` | the f32 trigonometry provider: one `use` per module that calls it |
//! | `ik`, `ik_planar` | closed-form finger inverse kinematics (three-joint, two-joint) from a fixed template |
//! | `ik_numeric` | numeric full-pose inverse kinematics: the model's kernels and limits passed to the runtime's solver |

mod expr;
mod format;
mod function;
mod ik;
mod ik_numeric;
mod ik_planar;
mod literal;
mod special;
mod table;
mod text;
mod trig;
mod wrap;

pub use format::{format_file, format_items, strip_sections, Comments, SECTION_MIN_STATEMENTS};
pub(crate) use function::program_function;
pub use function::{function, Docs};
pub use ik::{ik_eps, ik_items, ik_module_items, IK_CALLS};
pub use ik_numeric::{
    coordinate_limits, numeric_ik_defaults, numeric_ik_frames, numeric_ik_items, NumericIkDefaults, NumericIkFrame,
};
pub use ik_planar::PLANAR_IK_CALLS;
pub use literal::{float_literal, float_name, float_type, EmitError};
pub use special::{
    special_module, special_orders, special_use, sphj_condition, sphj_helper, sphj_switch, sphj_taylor, SPHJ_NOTES,
};
pub(crate) use table::names_doc;
pub use text::{clean_line, doc_attrs, inert_markdown, text_lines};
pub use trig::trig_use;
pub use wrap::{unwrap_docs, wrap_docs, DOC_WIDTH};
