//! # The symbolic engine
//!
//! A hash-consed expression DAG with simplification at construction,
//! memoised differentiation, substitution, evaluation, CSE into
//! straight-line programs, operation counts and printing.
//!
//! | module | job |
//! |---|---|
//! | [`num`] | exact rational / float constants |
//! | [`arena`] | nodes, typed handles ([`Id`]), the unique table, symbols |
//! | [`build`] | the simplifying constructors (`sum`, `product`, `powi`, ...) |
//! | [`trig`] | trigonometric and special-function constructors, trigonometric pair rules |
//! | [`elementary`] | `exp`, `ln`, `abs` constructors |
//! | [`diff`] | memoised derivatives |
//! | [`eval`] | f64 evaluation and substitution |
//! | [`special`] | numeric values of the removable-singularity functions |
//! | [`cse`] | temporaries and the straight-line [`Program`] |
//! | [`count`] | [`OpCount`]s before and after CSE |
//! | [`factor`] | common factors of a sum's terms taken out |
//! | [`angles`] | sines and cosines of angle sums from those of their parts (addition theorems) |
//! | [`pairs`] | binary sharing of the factor and term pairs n-ary products and sums have in common |
//! | [`print`](mod@print) | s-expression and infix printers |
//! | [`parse`] | an s-expression reader for tests |
//!
//! ```
//! use codegen::sym::Ctx;
//! let mut cx = Ctx::new();
//! let e = cx.parse("(+ (* a (^ (sin x) 2)) (* a (^ (cos x) 2)))").unwrap();
//! assert_eq!(cx.sexpr(e), "a");
//! let x = cx.symbol("x");
//! let f = cx.parse("(* x (sin x))").unwrap();
//! let df = cx.diff(f, x);
//! assert_eq!(cx.infix(df), "sin(x) + x*cos(x)");
//! ```
//!
//! Determinism: nodes are numbered in creation order and hash maps are only
//! used for lookup, so the same sequence of constructor calls gives the same
//! handles and the same printed output on every run.

pub mod angles;
pub mod arena;
pub mod build;
pub mod count;
pub mod cse;
pub mod diff;
pub mod elementary;
pub mod eval;
pub mod factor;
pub mod num;
pub mod pairs;
pub mod parse;
pub mod print;
pub mod special;
pub mod trig;

pub use arena::{Ctx, Id, Node, Special, SymId};
pub use count::{CostModel, OpCount};
pub use cse::Program;
pub use num::Num;
