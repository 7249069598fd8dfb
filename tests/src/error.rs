//! The one error type of the reference library.

use std::fmt;

/// Why a reference quantity could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum RefError {
    /// A vector argument (`q`, `qd`, `qdd`, `tau`) has the wrong length.
    Dimension {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// The frame is a soft (PCC) segment, which the reference does not model yet.
    Soft { frame: String },
    /// An expression that must be affine in the joint coordinates (a coupling,
    /// a DH parameter or pose component used for velocities) is not.
    NotAffine { context: String },
    /// A coupling mentions another coupled joint (the loader should have
    /// resolved chains of couplings into independent joints).
    CouplingChain { joint: String },
    /// The mass matrix is not positive definite (Cholesky failed).
    NotPositiveDefinite,
}

impl fmt::Display for RefError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RefError::Dimension { what, expected, got } => write!(f, "`{what}` has length {got}, expected {expected}"),
            RefError::Soft { frame } => {
                write!(f, "frame `{frame}` is a soft segment (not supported yet)")
            }
            RefError::NotAffine { context } => {
                write!(f, "{context} is not affine in the joint coordinates")
            }
            RefError::CouplingChain { joint } => {
                write!(f, "the coupling of joint `{joint}` mentions another coupled joint")
            }
            RefError::NotPositiveDefinite => write!(f, "the mass matrix is not positive definite"),
        }
    }
}

impl std::error::Error for RefError {}

/// Check the length of a vector argument.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), RefError> {
    if expected == got {
        Ok(())
    } else {
        Err(RefError::Dimension { what, expected, got })
    }
}
