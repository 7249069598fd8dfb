//! The result types of the generated closed-form inverse kinematics
//! (`[outputs] ik_closed_form`), defined once here for every model and
//! precision: each generated precision module names them by type aliases
//! (`IkSolution` for a three-joint finger, `IkSolution2` and `IkPlanar`
//! for a two-joint one) and re-exports [`IkStatus`].

/// The outcome of one closed-form inverse kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkStatus {
    /// A solution within the joint limits, away from singularities.
    Ok,
    /// The target is out of reach (or not finite); the angles are zero.
    Unreachable,
    /// Within the tolerance of a singularity: the elbow straight or
    /// folded (both elbow branches coincide), or the target on the
    /// spread axis (any spread angle works; the middle of its range is
    /// returned). The angles are a solution.
    Singular,
    /// A solution, but outside the joint limits.
    OutsideLimits,
    /// Two-joint (planar) fingers only: the target is farther from the
    /// plane of motion than the caller's tolerance; the angles reach its
    /// projection on the plane.
    OffPlane,
}

/// One closed-form inverse kinematics solution: the `N` joint angles
/// (rad), in the order of the finger's joints (spread, inner, outer for a
/// three-joint finger; first, second for a two-joint one), and how it came
/// out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution<T, const N: usize> {
    /// The joint angles (rad).
    pub q: [T; N],
    /// The outcome.
    pub status: IkStatus,
}

/// The closed-form inverse kinematics of a two-joint (planar) finger:
/// both elbow branches and the target's distance from the plane of motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkPlanar<T> {
    /// Elbow `+`, then elbow `-`.
    pub solutions: [IkSolution<T, 2>; 2],
    /// The target's signed distance (m) from the plane of motion, along
    /// the first joint's axis (zero for a non-finite target).
    pub off_plane: T,
}
