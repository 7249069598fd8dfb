//! The limits that bound a derivation, with their documented defaults.
//!
//! Symbolic derivation can swell: the Lagrangian mass matrix from COM
//! Jacobians grows like `n^3` in a general chain, the Christoffel symbols
//! like `n^3` entries. The limits below decide when a symbolic form is not
//! formed (its staged equal is used instead, and the kernel's docs and
//! `modelc stats` say so), and when a derivation stops with an error that
//! names the kernel and the limit instead of running for minutes.

use crate::sym::Ctx;
use std::time::{Duration, Instant};

/// Limits of one model's derivation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Expression nodes the Lagrangian (COM-Jacobian) mass matrix may add
    /// to the arena while it is formed; beyond it the symbolic mass matrix
    /// is not formed and the staged forms (composite-rigid-body algorithm,
    /// Newton-Euler) are used. Default 100,000 (a general 7-DoF chain takes
    /// about 19,000; a 45-DoF chain would take minutes and millions).
    pub symbolic_mass_matrix_nodes: usize,
    /// DAG nodes of the symbolic mass matrix above which its partial
    /// derivatives are not formed (the Lagrangian Coriolis, Christoffel and
    /// inverse-dynamics forms), default 2,000: they only swell.
    pub differentiate_mass_matrix_nodes: usize,
    /// Terms an expanded product may have (`mul_expand`), default 16.
    pub expand_max_terms: usize,
    /// Expression nodes in all (a proxy for the derivation's memory:
    /// about 170 bytes a node with the memo tables, measured on 1.5 M
    /// nodes; writing the code takes more, see the README's "Large
    /// models"); a derivation that needs more stops with an error. Default
    /// 20,000,000.
    pub max_nodes: usize,
    /// Wall-clock time for one model's derivation; `None` (the default):
    /// no limit.
    pub time: Option<Duration>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            symbolic_mass_matrix_nodes: 100_000,
            differentiate_mass_matrix_nodes: 2_000,
            expand_max_terms: crate::sym::build::EXPAND_MAX_TERMS,
            max_nodes: 20_000_000,
            time: None,
        }
    }
}

/// A limit a derivation ran into.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LimitHit {
    /// What was being derived (a kernel or a shared term).
    pub what: String,
    /// Which limit, in words, with its value.
    pub limit: String,
}

/// The running budget of one derivation.
pub(crate) struct Budget<'l> {
    pub(crate) limits: &'l Limits,
    start: Instant,
}

impl<'l> Budget<'l> {
    pub(crate) fn new(limits: &'l Limits) -> Budget<'l> {
        Budget {
            limits,
            start: Instant::now(),
        }
    }

    /// Time since the derivation started.
    pub(crate) fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }

    /// When the time limit runs out, if there is one.
    pub(crate) fn deadline(&self) -> Option<Instant> {
        self.limits.time.map(|t| self.start + t)
    }

    /// `Err` when the arena or the clock is past its limit, naming `what`.
    pub(crate) fn check(&self, cx: &Ctx, what: &str) -> Result<(), LimitHit> {
        if cx.len() > self.limits.max_nodes {
            return Err(LimitHit {
                what: what.to_string(),
                limit: format!("the limit of {} expression nodes", self.limits.max_nodes),
            });
        }
        if let Some(t) = self.limits.time {
            if self.start.elapsed() > t {
                return Err(LimitHit {
                    what: what.to_string(),
                    limit: format!("the time limit of {:.0?}", t),
                });
            }
        }
        Ok(())
    }
}
