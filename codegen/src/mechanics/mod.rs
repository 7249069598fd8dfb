//! # Mechanics: the mathematics of the models
//!
//! From the model IR to symbolic expressions, and nothing else: no kernel
//! literals, no user-facing docs (those are `derive`'s). Staged results are
//! [`crate::kernel::Staged`] values; where a quantity has several equal
//! forms, each is built and the cheapest is taken by
//! [`crate::kernel::Choice`].
//!
//! | module | mathematics |
//! |---|---|
//! | [`lower`] | symbols for coordinates, rates and runtime parameters; folded constants |
//! | [`linalg`] | symbolic 3-vectors, 3x3 matrices and poses |
//! | [`kinematics`] | forward kinematics, joint motions, geometric and position Jacobians |
//! | [`staged_kin`] | the same, link by link with bound world poses |
//! | [`body`] | bodies beyond the frames' rigid inertia (soft lumped masses) |
//! | [`lagrange`] | the Lagrangian terms: `D`, `V`, `G`, Christoffel symbols, `C` forms, `T` |
//! | [`tree`] | the tree the dynamics passes run over, joint motion columns, spatial vectors |
//! | [`rnea`] | symbolic recursive Newton-Euler passes (3-vector form) |
//! | [`factored`] | rotations applied as products of elementary rotations |
//! | [`grouping`] | inertial parameters grouped into the parents for those passes (Khalil-Kleinfinger) |
//! | [`regressor`] | identification: `tau = Y pi`, base parameters by column-pivoted QR |
//! | [`energy_regressor`] | identification from energy: `T + V = Y_e pi` |
//! | [`crba`] | the symbolic composite-rigid-body algorithm |
//! | [`ldlt`] | the unrolled `L D L^T` solve of forward dynamics |
//! | [`dynamics`] | every dynamics quantity in each of its forms (two, five for the Coriolis matrix), the cheapest chosen |
//! | [`energies`] | formulas lowered; `M`, `G`, dissipation and inputs of a model given by its energies |
//! | [`formula_check`] | the parts of formulas that fold to infinity or NaN, located |
//! | [`soft_kinematics`] | the PCC arc transform, its motions and the backbone |
//! | [`soft_actuation`] | cables, pneumatic chambers, concentric tubes, the three-cable inverse |
//! | [`soft_dynamics`] | lumped masses, elastic energy and damping of soft segments |
//! | [`dls`] | the damped-least-squares step through an actuator map |
//! | [`tendons`] | tendon lengths over pulleys, pin and rolling contact joints; spool motor angles |
//! | [`tension`] | tendon tensions for a fingertip force: minimum norm, null space, guarded |
//! | [`finger_ik`] | closed-form inverse kinematics of a spread finger: recognising the chain, its constants |
//! | [`planar_ik`] | the same for a planar two-link finger |
//!
//! May depend on: `sym`, `kernel` (staged values and choices), `model-dsl`.

pub(crate) mod body;
pub(crate) mod crba;
pub(crate) mod dls;
pub(crate) mod dynamics;
pub(crate) mod energies;
pub(crate) mod energy_regressor;
pub(crate) mod factored;
pub(crate) mod finger_ik;
pub(crate) mod formula_check;
pub(crate) mod grouping;
pub(crate) mod kinematics;
pub(crate) mod lagrange;
pub(crate) mod ldlt;
pub(crate) mod limits;
pub(crate) mod linalg;
pub(crate) mod lower;
pub(crate) mod planar_ik;
pub(crate) mod regressor;
pub(crate) mod rnea;
pub(crate) mod soft_actuation;
pub(crate) mod soft_dynamics;
pub(crate) mod soft_kinematics;
pub(crate) mod staged_kin;
pub(crate) mod tendons;
pub(crate) mod tension;
pub(crate) mod tree;

#[cfg(test)]
mod tests;
