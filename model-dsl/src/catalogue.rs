//! The catalogue of outputs: every kind of kernel a model can ask for, in
//! one table.
//!
//! Each row gives an output's name in the model format, its kind (one
//! kernel set per listed frame, or one for the whole model), what it needs
//! of the model, the functions it generates and what they compute. The
//! front end's `[outputs]` validation (names, "all", needs), the IR's
//! [`Outputs`](crate::Outputs), the build.rs API (`codegen::Dynamics` and
//! `codegen::FrameOutput` are these types; `codegen::OutputSet` keeps its
//! frames by [`FrameOutput`]), `modelc outputs` and the choice of which
//! kernel a singular mass matrix is reported for read these rows.
//!
//! A new dynamics output is a row here and its derivation (an
//! `if outputs.asks(..)` branch in `codegen`'s `derive`); a new per-frame
//! output also needs its raw key and its `Outputs` list, which exhaustive
//! matches ask for. A test in `codegen` derives every row alone and fails
//! when the kernels derived are not the ones its row names.
//!
//! May import: nothing of this crate (it is data).

/// What an output needs of a model; the front end refuses an output whose
/// needs the model does not meet, at the place it is asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Need {
    /// At least one independent coordinate.
    Coordinate,
    /// Inertial data (a frame's `inertia`, a soft segment's `mass`, or a
    /// `[lagrangian]` `kinetic` energy).
    Inertia,
    /// Inertial data, or elastic or potential energy alone (gravity and
    /// energies of a massless elastic model have a meaning).
    InertiaOrElastic,
    /// Rigid bodies and joint drives only: no soft segment, no energy term.
    RigidOnly,
    /// Enough `[[tendon]]`s for the coordinates.
    Tendons,
    /// A frame for which a closed-form inverse kinematics is recognised.
    ClosedForm,
    /// A frame that some coordinate moves.
    MovedFrame,
    /// A mass matrix that is not singular at every state (checked when the
    /// kernels are derived, where it is known).
    InvertibleMass,
}

impl Need {
    /// What it asks of the model, in a few words (for `modelc outputs`).
    pub fn describe(self) -> &'static str {
        match self {
            Need::Coordinate => "a coordinate",
            Need::Inertia => "inertial data",
            Need::InertiaOrElastic => "inertial data or elastic energy",
            Need::RigidOnly => "rigid bodies only",
            Need::Tendons => "tendons",
            Need::ClosedForm => "a recognised closed form",
            Need::MovedFrame => "a moving frame",
            Need::InvertibleMass => "a non-singular mass matrix",
        }
    }
}

/// One row of the catalogue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Row {
    /// The name in the model format (`[outputs]` key, or a name in
    /// `dynamics = [...]`).
    pub name: &'static str,
    /// The functions generated (`<frame>` stands for a listed frame's name).
    pub kernels: &'static str,
    /// What they compute.
    pub what: &'static str,
    /// What the output needs of the model.
    pub needs: &'static [Need],
    /// Whether `dynamics = "all"` includes it (dynamics outputs only).
    pub in_all: bool,
    /// The functions it also generates for a model given by its energies
    /// (`[lagrangian]`), if any.
    pub with_energies: &'static str,
}

macro_rules! catalogue {
    (
        $(#[$enum_doc:meta])* enum $ty:ident;
        $( $(#[doc = $doc:literal])* $variant:ident {
            name: $name:literal, kernels: $kernels:literal, $(with_energies: $energies:literal,)?
            what: $what:literal, needs: [$($need:ident),*] $(, $flag:ident)?
        } )*
    ) => {
        $(#[$enum_doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $ty {
            $( $(#[doc = $doc])* $variant, )*
        }

        impl $ty {
            /// Every output of this kind, in the catalogue's order.
            pub const EVERY: [$ty; [$(stringify!($variant)),*].len()] = [$($ty::$variant),*];

            /// Its row of the catalogue.
            pub fn row(self) -> &'static Row {
                match self {
                    $( $ty::$variant => &Row {
                        name: $name,
                        kernels: $kernels,
                        what: $what,
                        needs: &[$(Need::$need),*],
                        in_all: catalogue!(@flag $($flag)?),
                        with_energies: catalogue!(@or $($energies)?),
                    }, )*
                }
            }
        }
    };
    (@flag in_all) => { true };
    (@flag) => { false };
    (@or $s:literal) => { $s };
    (@or) => { "" };
}

catalogue! {
    /// An output listed with frames: one kernel set per frame
    /// (`fk = ["tip"]` ...).
    enum FrameOutput;
    /// Forward kinematics.
    Fk { name: "fk", kernels: "fk_<frame>(q)",
        what: "the 4x4 homogeneous transform of the frame in the base frame", needs: [] }
    /// Geometric Jacobian.
    Jacobian { name: "jacobian", kernels: "jacobian_<frame>(q)",
        what: "the 6 x n geometric Jacobian (linear rows, then angular; base frame)", needs: [Coordinate] }
    /// Static force map.
    StaticForce { name: "static_force", kernels: "static_force_<frame>(q, wrench)",
        what: "tau = J^T F for a wrench at the frame", needs: [Coordinate] }
    /// Jacobian time derivative.
    JacobianDerivative { name: "jacobian_derivative", kernels: "jdot_<frame>(q, qd), jdot_qd_<frame>(q, qd)",
        what: "dJ/dt and dJ/dt qd", needs: [Coordinate] }
    /// Closed-form inverse kinematics.
    IkClosedForm { name: "ik_closed_form", kernels: "ik_<frame>(target, ...)",
        what: "the closed-form inverse kinematics of a finger-like chain", needs: [ClosedForm] }
    /// Numeric full-pose inverse kinematics.
    IkNumeric { name: "ik_numeric", kernels: "ik_<frame>(target, q0, opts)",
        what: "numeric full-pose inverse kinematics (damped least squares; brings fk_ and jacobian_)",
        needs: [Coordinate, MovedFrame] }
    /// Tendon tension map.
    Tensions { name: "tensions", kernels: "tensions_<frame>(q, force)",
        what: "tendon tensions that balance a force at the frame", needs: [Coordinate, Tendons] }
}

catalogue! {
    /// A dynamics output: one kernel set for the whole model, named in
    /// `dynamics = [...]`. The basic ones are what `dynamics = "all"`
    /// means ([`Dynamics::in_all`]); the others are asked for by name.
    enum Dynamics;
    /// `mass_matrix(q)`: `D(q)`.
    MassMatrix { name: "mass_matrix", kernels: "mass_matrix(q)",
        what: "the joint-space mass matrix D(q)", needs: [Coordinate, Inertia], in_all }
    /// `coriolis_vector(q, qd)` and `coriolis_matrix(q, qd)`.
    Coriolis { name: "coriolis", kernels: "coriolis_vector(q, qd), coriolis_matrix(q, qd)",
        what: "C(q, qd) qd and the Christoffel-form C(q, qd)", needs: [Coordinate, Inertia], in_all }
    /// `christoffel(q)`: Christoffel symbols of the first kind.
    Christoffel { name: "christoffel", kernels: "christoffel(q)",
        what: "the Christoffel symbols of the first kind", needs: [Coordinate, Inertia], in_all }
    /// `gravity(q)`: `G(q)`.
    Gravity { name: "gravity", kernels: "gravity(q)",
        what: "the generalized gravity and elastic force G(q) = dV/dq", needs: [Coordinate, InertiaOrElastic], in_all }
    /// `inverse_dynamics(q, qd, qdd)`.
    InverseDynamics { name: "inverse_dynamics", kernels: "inverse_dynamics(q, qd, qdd)",
        with_energies: "euler_lagrange_residual(q, qd, qdd, u)",
        what: "tau = D qdd + C qd + G + friction", needs: [Coordinate, Inertia], in_all }
    /// `forward_dynamics(q, qd, tau)`.
    ForwardDynamics { name: "forward_dynamics", kernels: "forward_dynamics(q, qd, tau)",
        what: "qdd = D^-1 (tau - C qd - G - friction)", needs: [Coordinate, Inertia, InvertibleMass], in_all }
    /// `kinetic_energy(q, qd)` and `potential_energy(q)`.
    Energy { name: "energy", kernels: "kinetic_energy(q, qd), potential_energy(q)",
        what: "the kinetic and potential energies", needs: [Coordinate, InertiaOrElastic], in_all }
    /// `inverse_dynamics_dq(q, qd, qdd)` and `inverse_dynamics_dqd(q, qd)`.
    InverseDynamicsDerivatives { name: "inverse_dynamics_derivatives",
        kernels: "inverse_dynamics_dq(q, qd, qdd), inverse_dynamics_dqd(q, qd)",
        what: "d tau / dq, d tau / dqd (d tau / dqdd is the mass matrix)", needs: [Coordinate, Inertia] }
    /// `forward_dynamics_dq(q, qd, tau)` and `forward_dynamics_dqd(q, qd, tau)`.
    ForwardDynamicsDerivatives { name: "forward_dynamics_derivatives",
        kernels: "forward_dynamics_dq(q, qd, tau), forward_dynamics_dqd(q, qd, tau)",
        what: "d qdd / dq, d qdd / dqd, as -D^-1 d tau / d(q, qd) at the forward dynamics' qdd",
        needs: [Coordinate, Inertia, InvertibleMass] }
    /// `mass_matrix_inverse(q)`: `D^-1`.
    MassMatrixInverse { name: "mass_matrix_inverse", kernels: "mass_matrix_inverse(q)",
        what: "D^-1 (= d qdd / dtau)", needs: [Coordinate, Inertia, InvertibleMass] }
    /// `mass_matrix_dot(q, qd)`: `dD/dt` along `qd`.
    MassMatrixDerivative { name: "mass_matrix_derivative", kernels: "mass_matrix_dot(q, qd)",
        what: "dD/dt = sum_i dD/dq_i qd_i", needs: [Coordinate, Inertia] }
    /// `regressor(q, qd, qdd)`, `standard_parameters()`, `base_regressor(q, qd, qdd)`,
    /// `base_parameters(pi)`, `energy_regressor(q, qd)`, `energy_base_regressor(q, qd)`.
    Regressor { name: "regressor",
        kernels: "regressor(q, qd, qdd), standard_parameters(), base_regressor(q, qd, qdd), base_parameters(pi), energy_regressor(q, qd), energy_base_regressor(q, qd)",
        what: "identification: tau = Y pi in the standard parameters, and its base-parameter and energy forms",
        needs: [Coordinate, Inertia, RigidOnly] }
    /// `mass_coriolis_gravity(q, qd)`: `(D, C qd, G)` from one shared body.
    MassCoriolisGravity { name: "mass_coriolis_gravity", kernels: "mass_coriolis_gravity(q, qd)",
        what: "the tuple (D, C qd, G) from one body that computes what they share once", needs: [Coordinate, Inertia] }
    /// `mass_coriolis_matrix_gravity(q, qd)`: `(D, C, G)`, the full Coriolis matrix, from one shared body.
    MassCoriolisMatrixGravity { name: "mass_coriolis_matrix_gravity", kernels: "mass_coriolis_matrix_gravity(q, qd)",
        what: "the tuple (D, C, G), with the Coriolis matrix itself, from one body", needs: [Coordinate, Inertia] }
    /// `inverse_dynamics_dq_dqd(q, qd, qdd)`: `(d tau / dq, d tau / dqd)` from one shared body.
    InverseDynamicsDqDqd { name: "inverse_dynamics_dq_dqd", kernels: "inverse_dynamics_dq_dqd(q, qd, qdd)",
        what: "the tuple (d tau / dq, d tau / dqd) from one body", needs: [Coordinate, Inertia] }
    /// `forward_dynamics_dq_dqd(q, qd, tau)`: `(d qdd / dq, d qdd / dqd)` from one shared body.
    ForwardDynamicsDqDqd { name: "forward_dynamics_dq_dqd", kernels: "forward_dynamics_dq_dqd(q, qd, tau)",
        what: "the tuple (d qdd / dq, d qdd / dqd) from one body", needs: [Coordinate, Inertia, InvertibleMass] }
}

impl FrameOutput {
    /// Its name in the model format (an `[outputs]` key).
    pub fn name(self) -> &'static str {
        self.row().name
    }
}

impl Dynamics {
    /// Its name in the model format's `dynamics = [...]`.
    pub fn name(self) -> &'static str {
        self.row().name
    }

    /// The output named `name` in `dynamics = [...]`.
    pub fn from_name(name: &str) -> Option<Dynamics> {
        Dynamics::EVERY.iter().copied().find(|d| d.name() == name)
    }

    /// Whether `dynamics = "all"` includes it (the others, derivatives and
    /// combined kernels, each about `n` times the size of a basic kernel
    /// or repeating several, are asked for by name).
    pub fn in_all(self) -> bool {
        self.row().in_all
    }

    /// What `dynamics = "all"` means (the rows marked `in_all`; a test
    /// keeps the two equal).
    pub const ALL: [Dynamics; 7] = [
        Dynamics::MassMatrix,
        Dynamics::Coriolis,
        Dynamics::Christoffel,
        Dynamics::Gravity,
        Dynamics::InverseDynamics,
        Dynamics::ForwardDynamics,
        Dynamics::Energy,
    ];

    /// What `dynamics = "all"` means, as an iterator.
    pub fn all() -> impl Iterator<Item = Dynamics> {
        Dynamics::EVERY.into_iter().filter(|d| d.in_all())
    }
}

// the set is one `u32`
const _: () = assert!(Dynamics::EVERY.len() <= 32);

/// A set of [`Dynamics`] outputs, iterated in the catalogue's order.
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct DynamicsSet(u32);

impl DynamicsSet {
    /// The empty set.
    pub const fn new() -> Self {
        DynamicsSet(0)
    }

    fn bit(d: Dynamics) -> u32 {
        1 << (d as u32)
    }

    /// Whether `d` is in the set.
    pub fn contains(self, d: Dynamics) -> bool {
        self.0 & Self::bit(d) != 0
    }

    /// Add `d`; whether it was new.
    pub fn insert(&mut self, d: Dynamics) -> bool {
        let new = !self.contains(d);
        self.0 |= Self::bit(d);
        new
    }

    /// Remove `d`.
    pub fn remove(&mut self, d: Dynamics) {
        self.0 &= !Self::bit(d);
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The members, in the catalogue's order.
    pub fn iter(self) -> impl Iterator<Item = Dynamics> {
        Dynamics::EVERY.iter().copied().filter(move |d| self.contains(*d))
    }
}

impl FromIterator<Dynamics> for DynamicsSet {
    fn from_iter<I: IntoIterator<Item = Dynamics>>(it: I) -> Self {
        let mut s = DynamicsSet::new();
        for d in it {
            s.insert(d);
        }
        s
    }
}

impl std::fmt::Debug for DynamicsSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_set().entries(self.iter().map(Dynamics::name)).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_all_is_the_marked_rows() {
        assert_eq!(Dynamics::all().collect::<Vec<_>>(), Dynamics::ALL);
        let mut names: Vec<&str> = Dynamics::EVERY.iter().map(|d| d.name()).collect();
        names.extend(FrameOutput::EVERY.iter().map(|f| f.name()));
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
        for d in Dynamics::EVERY {
            assert_eq!(Dynamics::from_name(d.name()), Some(d));
        }
        assert_eq!(Dynamics::from_name("all"), None);
    }

    #[test]
    fn the_set_keeps_members() {
        let mut s = DynamicsSet::new();
        assert!(s.insert(Dynamics::ForwardDynamicsDqDqd));
        assert!(!s.insert(Dynamics::ForwardDynamicsDqDqd));
        s.insert(Dynamics::MassMatrix);
        assert_eq!(
            s.iter().collect::<Vec<_>>(),
            [Dynamics::MassMatrix, Dynamics::ForwardDynamicsDqDqd]
        );
        s.remove(Dynamics::MassMatrix);
        assert!(!s.contains(Dynamics::MassMatrix) && !s.is_empty());
        assert_eq!(format!("{s:?}"), "{\"forward_dynamics_dq_dqd\"}");
    }
}
