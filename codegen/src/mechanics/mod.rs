//! # Mechanics derivations
//!
//! From the model IR to symbolic expressions: lowering ([`lower`]),
//! symbolic linear algebra ([`linalg`]), forward kinematics and Jacobians
//! ([`kinematics`]), rigid-body dynamics ([`dynamics`]).

pub mod dynamics;
pub mod kinematics;
pub mod linalg;
pub mod lower;
pub mod rnea;
pub mod soft;
pub mod staged_kin;
