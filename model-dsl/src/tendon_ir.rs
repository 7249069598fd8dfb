//! The IR of tendon routing (`[[tendon]]`): what each tendon runs over and
//! the spool it ends on. All values in SI (m, rad, N).

use crate::ir::{Expr, JointId};

/// One routing element: the part of a tendon's length that one joint changes.
#[derive(Clone, Debug, PartialEq)]
pub enum Routing {
    /// Wrapped on a pulley of radius `radius` coaxial with the joint:
    /// `l = sign radius q`.
    Pulley {
        /// The (revolute) joint.
        joint: JointId,
        /// Pulley radius, m, > 0.
        radius: Expr,
        /// `+1` or `-1`: whether the tendon lengthens or shortens as `q` grows.
        sign: f64,
    },
    /// Straight between two holes at distances `a` and `b` from a pin
    /// joint's axis, at the angle `beta0 + sign q` to each other (law of
    /// cosines): `l = sqrt(a^2 + b^2 - 2 a b cos(beta0 + sign q))`.
    Pin {
        /// The (revolute) joint.
        joint: JointId,
        /// Distance of the proximal hole from the axis, m, > 0.
        a: Expr,
        /// Distance of the distal hole from the axis, m, > 0.
        b: Expr,
        /// Angle between the holes at `q = 0`, rad.
        beta0: Expr,
        /// `+1` or `-1`.
        sign: f64,
    },
    /// Straight across a rolling contact joint, from the hole `from` (in the
    /// proximal frame, origin at the proximal centre) to the hole `to` (in
    /// the distal frame): `l = |-from + c(theta) + C(theta) to|` with the
    /// joint's centre offset `c` and rotation `C` (see `Frame` docs of the
    /// rolling joint in the format reference).
    Rolling {
        /// The rolling joint's coordinate.
        joint: JointId,
        /// Its radius `R`, m.
        radius: Expr,
        /// Its cone half-angle, rad (0: cylinders).
        cone_half_angle: Expr,
        /// The proximal hole, m, in the proximal frame.
        from: [Expr; 3],
        /// The distal hole, m, in the distal frame.
        to: [Expr; 3],
    },
    /// Any other routing, given by its length as an expression of the
    /// coordinates (`length = "..."` in the file), m.
    Length {
        /// `l(q)`: mentions at least one coordinate and no velocity.
        formula: crate::formula::Formula,
    },
}

impl Routing {
    /// The joint the element runs over (`None` for a length expression,
    /// which may involve several).
    pub fn joint(&self) -> Option<JointId> {
        match self {
            Routing::Pulley { joint, .. } | Routing::Pin { joint, .. } | Routing::Rolling { joint, .. } => Some(*joint),
            Routing::Length { .. } => None,
        }
    }
}

/// A tendon: its routing and the motor spool it is wound on.
#[derive(Clone, Debug, PartialEq)]
pub struct Tendon {
    /// The name as written.
    pub name: String,
    /// Its routing elements, in file order (at least one). Its length is
    /// the sum of theirs.
    pub route: Vec<Routing>,
    /// The spool radius, m, > 0: the motor angle is
    /// `p = offset + (l(0) - l(q)) / spool_radius` (winding in is positive).
    pub spool_radius: Expr,
    /// The motor angle at `q = 0`, rad.
    pub offset: Expr,
    /// The least tension the tension map keeps in this tendon, N, >= 0.
    pub pretension: Expr,
}
