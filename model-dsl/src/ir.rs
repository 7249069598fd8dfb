//! The model IR: what the front end hands to the rest of the compiler.
//!
//! Over 600 lines because it is the whole IR, one plain data type after
//! another and no logic: a back end reads it top to bottom, and splitting it
//! would scatter what it reads.
//!
//! Everything here is validated and in SI units (m, rad, kg, s, N, Pa).
//! Names are resolved to typed indices. Frames are stored in topological
//! order (a frame's parent always comes before it), so a single forward
//! pass over [`Model::frames`] visits every frame after its parent.
//!
//! Numeric fields are [`Expr`]s rather than plain numbers so that
//! parameters (folded or runtime), exact multiples of pi (from angles in
//! degrees or `pi/2` written in the file) and joint coordinates survive
//! into the symbolic engine without rounding.

pub use crate::catalogue::{Dynamics, DynamicsSet, FrameOutput};

/// Index of a parameter in [`Model::params`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ParamId(pub usize);

/// Index of a joint in [`Model::joints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// Index of a frame in [`Model::frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// A small scalar expression, already converted to SI.
///
/// A length written `50 mm` arrives as `Num(0.05)`; an angle written
/// `90 deg` arrives as `Num(90) * Pi / Num(180)` so that the symbolic
/// engine can fold `sin`/`cos` of it exactly.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A finite number, as written in the file (after unit scaling).
    Num(f64),
    /// The constant pi, kept exact.
    Pi,
    /// A named parameter (folded to its value unless it is runtime).
    Param(ParamId),
    /// A joint coordinate (only where the format allows one: DH `theta`/`d`,
    /// a `Pose` angle or translation, coupling definitions).
    Joint(JointId),
    /// `-a`.
    Neg(Box<Expr>),
    /// `a + b`.
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`.
    Sub(Box<Expr>, Box<Expr>),
    /// `a b`.
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`.
    Div(Box<Expr>, Box<Expr>),
}

impl Expr {
    /// Convenience constructor for a plain number.
    pub fn num(v: f64) -> Expr {
        Expr::Num(v)
    }

    /// Evaluate with parameters at their model values and joints from `q`
    /// (indexed by [`JointId`]). Used by validation and by numeric
    /// references; never by the symbolic path.
    pub fn eval(&self, model: &Model, q: &dyn Fn(JointId) -> f64) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Pi => core::f64::consts::PI,
            Expr::Param(p) => model.params[p.0].value,
            Expr::Joint(j) => q(*j),
            Expr::Neg(a) => -a.eval(model, q),
            Expr::Add(a, b) => a.eval(model, q) + b.eval(model, q),
            Expr::Sub(a, b) => a.eval(model, q) - b.eval(model, q),
            Expr::Mul(a, b) => a.eval(model, q) * b.eval(model, q),
            Expr::Div(a, b) => a.eval(model, q) / b.eval(model, q),
        }
    }

    /// Evaluate an expression that contains no joint coordinate.
    pub fn eval_const(&self, model: &Model) -> f64 {
        self.eval(model, &|_| f64::NAN)
    }

    /// Whether any joint coordinate occurs in the expression.
    pub fn mentions_joint(&self) -> bool {
        match self {
            Expr::Joint(_) => true,
            Expr::Num(_) | Expr::Pi | Expr::Param(_) => false,
            Expr::Neg(a) => a.mentions_joint(),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.mentions_joint() || b.mentions_joint()
            }
        }
    }
}

/// A validated robot model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The name as written in the file.
    pub name: String,
    /// A valid Rust module name derived from `name` (snake_case).
    pub module: String,
    /// Free text (no control characters but line feeds and tabs); may be empty.
    pub description: String,
    /// Path of the model file as given to the loader (for messages and headers).
    pub path: String,
    /// The unit system the file was written in (informational; all values are SI).
    pub units: Units,
    /// The parameters, in file order.
    pub params: Vec<Param>,
    /// All joints, independent and coupled, in file order.
    pub joints: Vec<Joint>,
    /// Frames in topological order (parents first).
    pub frames: Vec<Frame>,
    /// Gravity vector in the base frame, m/s^2 (e.g. `[0, 0, -9.81]`).
    pub gravity: [Expr; 3],
    /// What to generate.
    pub outputs: Outputs,
    /// The float types to generate (sorted, no duplicates).
    pub precisions: Vec<Precision>,
    /// The `f32` kernels' trigonometry provider (`[model] trig`).
    pub trig: crate::Trig,
    /// The energies of the `[lagrangian]` section, if any (a model without
    /// frames is described by them alone).
    pub energies: Option<crate::formula::Energies>,
    /// Tendons (`[[tendon]]`), in file order.
    pub tendons: Vec<crate::tendon_ir::Tendon>,
    /// Where the parameters, joints and frames are defined in the model
    /// file.
    pub spans: Spans,
}

/// Where the items of a [`Model`] are defined: the byte span of each
/// parameter's, joint's and frame's name in the model file's text (after a
/// byte-order mark), by index. An item that is not written in the model
/// file itself (one of a URDF, which reports its own positions, or of a
/// model built in code) has none; a model built in code may leave the
/// lists empty.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Spans {
    /// Per parameter, in [`Model::params`] order.
    pub params: Vec<Option<std::ops::Range<usize>>>,
    /// Per joint, in [`Model::joints`] order.
    pub joints: Vec<Option<std::ops::Range<usize>>>,
    /// Per frame, in [`Model::frames`] order.
    pub frames: Vec<Option<std::ops::Range<usize>>>,
    /// Each frame listed in `[outputs]`: the output, the frame and the
    /// span of its entry (which may be in a build script's override: the
    /// loader's diagnostics locate it there).
    pub outputs: Vec<(crate::catalogue::FrameOutput, FrameId, std::ops::Range<usize>)>,
}

impl Spans {
    /// Forget every span from `start` on (the text there is not the model
    /// file's own).
    pub(crate) fn before(&mut self, start: usize) {
        for s in self.params.iter_mut().chain(&mut self.joints).chain(&mut self.frames) {
            if s.as_ref().is_some_and(|r| r.start >= start) {
                *s = None;
            }
        }
    }
}

impl Model {
    /// The span of the definition of the parameter, joint or frame called
    /// `name` in the model file (see [`Spans`]).
    pub fn span_of(&self, name: &str) -> Option<std::ops::Range<usize>> {
        let find = |at: Option<usize>, spans: &[Option<std::ops::Range<usize>>]| spans.get(at?).cloned().flatten();
        find(self.params.iter().position(|p| p.name == name), &self.spans.params)
            .or_else(|| find(self.joints.iter().position(|j| j.name == name), &self.spans.joints))
            .or_else(|| find(self.frames.iter().position(|f| f.name == name), &self.spans.frames))
    }

    /// The span of frame `f`'s entry in the `[outputs]` list of `kind`.
    pub fn output_span(&self, kind: crate::catalogue::FrameOutput, f: FrameId) -> Option<std::ops::Range<usize>> {
        self.spans
            .outputs
            .iter()
            .find(|o| o.0 == kind && o.1 == f)
            .map(|o| o.2.clone())
    }

    /// The independent (generalized) coordinates in file order: the joints
    /// without a coupling. Generated functions take `q` in this order.
    pub fn independent_joints(&self) -> Vec<JointId> {
        (0..self.joints.len())
            .map(JointId)
            .filter(|j| self.joints[j.0].coupling.is_none())
            .collect()
    }

    /// Runtime parameters in file order (the fields of the generated `Params`).
    pub fn runtime_params(&self) -> Vec<ParamId> {
        (0..self.params.len())
            .map(ParamId)
            .filter(|p| self.params[p.0].runtime)
            .collect()
    }

    /// The frame called `name`.
    pub fn frame_by_name(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }

    /// The joint called `name`.
    pub fn joint_by_name(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(JointId)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// The default unit of bare lengths in a file.
pub enum LengthUnit {
    /// Metres.
    M,
    /// Millimetres.
    Mm,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// The default unit of bare angles in a file.
pub enum AngleUnit {
    /// Radians.
    Rad,
    /// Degrees.
    Deg,
}

/// Default units of the file (a value may override with an explicit unit).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Units {
    /// Bare lengths.
    pub length: LengthUnit,
    /// Bare angles.
    pub angle: AngleUnit,
}

/// What physical quantity a parameter holds (decides its unit and docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A length, m.
    Length,
    /// An angle, rad.
    Angle,
    /// A mass, kg.
    Mass,
    /// A moment of inertia, kg m^2.
    Inertia,
    /// A stiffness (N/m, N m/rad or N m^2).
    Stiffness,
    /// A damping coefficient.
    Damping,
    /// A pressure, Pa.
    Pressure,
    /// A pure number.
    Dimensionless,
    /// Any other quantity (SI).
    Other,
}

impl Quantity {
    /// The SI unit symbol, for generated docs.
    pub fn si_unit(self) -> &'static str {
        match self {
            Quantity::Length => "m",
            Quantity::Angle => "rad",
            Quantity::Mass => "kg",
            Quantity::Inertia => "kg m^2",
            Quantity::Stiffness => "N m/rad",
            Quantity::Damping => "N m s/rad",
            Quantity::Pressure => "Pa",
            Quantity::Dimensionless => "1",
            Quantity::Other => "SI",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
/// A named constant of the model file.
pub struct Param {
    /// The name as written.
    pub name: String,
    /// Value in SI units.
    pub value: f64,
    /// What kind of quantity it is.
    pub quantity: Quantity,
    /// Runtime parameters are passed to the generated functions (in a
    /// `Params` struct whose `Default` holds `value`) instead of being folded.
    pub runtime: bool,
    /// Its description (may be empty).
    pub doc: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// What a coordinate measures.
pub enum JointKind {
    /// An angle, rad.
    Revolute,
    /// A length, m.
    Prismatic,
    /// A curvature, 1/m (soft segments).
    Curvature,
    /// Any other generalized coordinate (e.g. Delta_x of a soft segment, m rad).
    Generic,
}

#[derive(Clone, Debug, PartialEq)]
/// A generalized coordinate (independent) or a coupled one.
pub struct Joint {
    /// The name as written.
    pub name: String,
    /// What it measures.
    pub kind: JointKind,
    /// Position limits (min, max) in rad or m; min <= max.
    pub limits: Option<(f64, f64)>,
    /// `Some(e)`: this joint is dependent, `q_this = e`, `e` affine in
    /// *independent* joints (the loader resolves chains, rejects loops).
    pub coupling: Option<Expr>,
    /// Viscous friction coefficient (N m s/rad or N s/m), independent joints only.
    pub viscous: Option<Expr>,
    /// Coulomb friction magnitude (N m or N), independent joints only.
    pub coulomb: Option<Expr>,
    /// Reflected rotor inertia added to the mass-matrix diagonal (kg m^2 or kg).
    pub rotor_inertia: Option<Expr>,
    /// `urdf_name`: the name outside the model (`joint_0.0` for `joint_0_0`).
    pub urdf_name: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// Which Denavit-Hartenberg convention a row uses.
pub enum DhConvention {
    /// Standard (distal) DH: `Rz(theta) Tz(d) Tx(a) Rx(alpha)`; the joint
    /// axis is the parent frame's z axis.
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`;
    /// the joint axis is this frame's z axis.
    Modified,
}

#[derive(Clone, Debug, PartialEq)]
/// The rotation of a fixed or joint pose.
pub enum Rotation {
    /// No rotation.
    Identity,
    /// Roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed-axis X-Y-Z).
    Rpy {
        /// About x, rad.
        roll: Expr,
        /// About y, rad.
        pitch: Expr,
        /// About z, rad.
        yaw: Expr,
    },
    /// Rotation by `angle` about the unit `axis` (normalised by the loader).
    AxisAngle {
        /// The unit axis.
        axis: [f64; 3],
        /// The angle, rad (may mention one joint affinely).
        angle: Expr,
    },
    /// A rotation matrix, row-major, checked orthonormal with det +1.
    Matrix([[f64; 3]; 3]),
}

/// The transform from a frame's parent to the frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Transform {
    /// One Denavit-Hartenberg row.
    Dh {
        /// Standard or modified.
        convention: DhConvention,
        /// Link length, m.
        a: Expr,
        /// Link twist, rad.
        alpha: Expr,
        /// Link offset, m.
        d: Expr,
        /// Joint angle, rad.
        theta: Expr,
    },
    /// A pose relative to the parent: `T = Trans(translation) * Rot(rotation)`.
    ///
    /// Fixed (base, tool, mounting) transforms have no joint in them. A
    /// URDF-style joint is a `Pose` whose `AxisAngle` angle mentions exactly
    /// one joint affinely (revolute about `axis`), or whose translation
    /// components mention a joint affinely (prismatic). `Rpy` and `Matrix`
    /// rotations never mention joints.
    Pose {
        /// The translation, m.
        translation: [Expr; 3],
        /// The rotation.
        rotation: Rotation,
    },
    /// A piecewise-constant-curvature soft segment (see [`SoftSegment`]).
    Soft(SoftSegment),
}

impl Transform {
    /// Whether a joint coordinate moves it (a soft segment always has
    /// coordinates).
    pub fn mentions_joint(&self) -> bool {
        match self {
            Transform::Dh { a, alpha, d, theta, .. } => [a, alpha, d, theta].iter().any(|e| e.mentions_joint()),
            Transform::Pose { translation, rotation } => {
                translation.iter().any(Expr::mentions_joint)
                    || match rotation {
                        Rotation::Identity | Rotation::Matrix(_) => false,
                        Rotation::Rpy { roll, pitch, yaw } => [roll, pitch, yaw].iter().any(|e| e.mentions_joint()),
                        Rotation::AxisAngle { angle, .. } => angle.mentions_joint(),
                    }
            }
            Transform::Soft(_) => true,
        }
    }
}

/// Inertial data of the body rigidly attached to a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Inertia {
    /// kg, >= 0 (or a runtime parameter). The loader accepts 0 only with a
    /// non-zero tensor: a body with rotational inertia only (e.g. PUMA 560
    /// link 1 in Corke's data set).
    pub mass: Expr,
    /// Centre of mass in the frame's coordinates, m.
    pub com: [Expr; 3],
    /// Inertia tensor about the centre of mass, in the frame's axes, kg m^2,
    /// symmetric, positive semi-definite, triangle inequality holds (unless
    /// the file opts out with `check_triangle = false` for published data
    /// that violate it).
    pub inertia: [[Expr; 3]; 3],
}

#[derive(Clone, Debug, PartialEq)]
/// A frame of the kinematic tree.
pub struct Frame {
    /// The name as written.
    pub name: String,
    /// `None`: attached to the base (world) frame.
    pub parent: Option<FrameId>,
    /// The transform from the parent.
    pub transform: Transform,
    /// The rigid body attached to it, if any.
    pub inertia: Option<Inertia>,
    /// Tool frames are listed first in docs; otherwise they behave like any frame.
    pub tool: bool,
}

/// How the configuration of a PCC segment is parametrised.
#[derive(Clone, Debug, PartialEq)]
pub enum SoftParametrisation {
    /// Curvature kappa (1/m), bending-plane angle phi (rad), arc length l (m).
    /// `length` is `None` when the length is fixed (then [`SoftSegment::length`] is used).
    KappaPhiL {
        /// The curvature coordinate.
        kappa: JointId,
        /// The bending-plane angle coordinate.
        phi: JointId,
        /// The arc-length coordinate, if the length varies.
        length: Option<JointId>,
    },
    /// Della Santina-Bicchi-Rus 2020: Delta_x = d theta cos phi,
    /// Delta_y = d theta sin phi, optional elongation delta_l; analytic everywhere.
    Delta {
        /// `Delta_x` (m).
        dx: JointId,
        /// `Delta_y` (m).
        dy: JointId,
        /// The elongation coordinate, if any.
        dl: Option<JointId>,
        /// The scale `d` (m) of `Delta = d theta` (the file's `radius`;
        /// absent: `Num(1.0)`, so that `dx`, `dy` are `theta cos phi`, `theta sin phi`).
        radius: Expr,
    },
    /// Concentric precurved tubes overlapping along the whole segment: the
    /// segment bends with the stiffness-weighted mean of the tubes' rotated
    /// precurvatures (see [`Tube`]); no torsion.
    ConcentricTubes {
        /// The tubes, in file order.
        tubes: Vec<Tube>,
        /// Overlap length joint (prismatic); `None`: [`SoftSegment::length`].
        length: Option<JointId>,
    },
}

/// One precurved tube of a concentric-tube segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Tube {
    /// The revolute joint rotating the tube about the backbone (its base angle
    /// equals its angle along the segment: torsionally rigid).
    pub rotation: JointId,
    /// Precurvature (1/m), in the tube's own bending plane at angle `rotation`.
    pub precurvature: Expr,
    /// Bending stiffness `E I` (N m^2).
    pub stiffness: Expr,
}

/// A pneumatic chamber running along a soft segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Chamber {
    /// Angular position of the chamber around the backbone, rad.
    pub angle: Expr,
    /// Distance from the backbone (the neutral axis) to the chamber's pressure centroid, m.
    pub radius: Expr,
    /// Cross-section area the pressure acts on, m^2.
    pub area: Expr,
}

/// Which end frame a PCC segment produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoftEndFrame {
    /// The arc transform of Webster & Jones 2010, `Rz(phi) Ry(kappa l)` with its translation.
    Arc,
    /// The arc frame turned back by `Rz(-phi)`, so the end frame does not twist about the backbone.
    NoTwist,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// How a soft segment's mass is lumped.
pub enum MassLumping {
    /// One point mass at the chord midpoint.
    ChordMidpoint,
    /// One point mass at the arc's centroid.
    ArcCentroid,
    /// Mass spread along the arc, integrated with this many quadrature points.
    Distributed(u32),
}

#[derive(Clone, Debug, PartialEq)]
/// A cable running along a soft segment, parallel to the backbone.
pub struct Cable {
    /// Angular position beta_i of the cable around the backbone, rad.
    pub angle: Expr,
    /// Radial distance from the backbone, m.
    pub radius: Expr,
}

#[derive(Clone, Debug, PartialEq)]
/// A piecewise-constant-curvature soft segment.
pub struct SoftSegment {
    /// Its coordinates.
    pub parametrisation: SoftParametrisation,
    /// Which end frame it produces.
    pub end_frame: SoftEndFrame,
    /// Rest (nominal) length, m.
    pub length: Expr,
    /// Its cables, in file order.
    pub cables: Vec<Cable>,
    /// Number of disks for the n-disk discretised cable model (None: continuous).
    pub disks: Option<u32>,
    /// Bending stiffness (N m^2 or N m/rad per unit curvature), elongation stiffness (N/m).
    pub bending_stiffness: Option<Expr>,
    /// Elongation stiffness, N/m.
    pub elongation_stiffness: Option<Expr>,
    /// Viscous damping on its deformation coordinates.
    pub damping: Option<Expr>,
    /// Its mass, kg.
    pub mass: Option<Expr>,
    /// How the mass is lumped.
    pub lumping: MassLumping,
    /// Young's modulus and second moment of area as written (when both are
    /// given, [`SoftSegment::bending_stiffness`] is their product).
    pub youngs_modulus: Option<Expr>,
    /// Second moment of area, m^4.
    pub second_moment: Option<Expr>,
    /// Pneumatic chambers (pressure-driven bending).
    pub chambers: Vec<Chamber>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
/// A float type of the generated code.
pub enum Precision {
    /// `f32`.
    F32,
    /// `f64`.
    F64,
}

impl Precision {
    /// Its name in the model format and in Rust (`"f32"`, `"f64"`).
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// Which functions to generate for a model.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Outputs {
    /// Homogeneous transform (4x4) of each listed frame in the base frame.
    pub fk: Vec<FrameId>,
    /// 6 x n geometric Jacobian (linear rows then angular, base frame) of each listed frame.
    pub jacobian: Vec<FrameId>,
    /// tau = J^T F for a wrench at each listed frame.
    pub static_force: Vec<FrameId>,
    /// `jdot_<frame>(q, qd)`, the time derivative of the geometric
    /// Jacobian, and `jdot_qd_<frame>(q, qd) = Jdot qd`, of each listed frame.
    pub jacobian_derivative: Vec<FrameId>,
    /// Closed-form finger inverse kinematics `ik_<frame>` of each listed
    /// frame (the code generator checks that each has one).
    pub ik_closed_form: Vec<FrameId>,
    /// Numeric full-pose inverse kinematics `ik_<frame>` of each listed
    /// frame (damped least squares on its `fk_<frame>` and
    /// `jacobian_<frame>`, which the frame is added to).
    pub ik_numeric: Vec<FrameId>,
    /// Tendon tensions that balance a force at each listed frame.
    pub tensions: Vec<FrameId>,
    /// The dynamics outputs asked for (see [`Dynamics`] for what each
    /// generates).
    pub dynamics: DynamicsSet,
}

impl Outputs {
    /// Whether any dynamics output is asked for.
    pub fn any_dynamics(&self) -> bool {
        !self.dynamics.is_empty()
    }

    /// Whether the dynamics output `d` is asked for.
    pub fn asks(&self, d: Dynamics) -> bool {
        self.dynamics.contains(d)
    }

    /// The frames listed for a per-frame output.
    pub fn frames(&self, kind: FrameOutput) -> &[FrameId] {
        match kind {
            FrameOutput::Fk => &self.fk,
            FrameOutput::Jacobian => &self.jacobian,
            FrameOutput::StaticForce => &self.static_force,
            FrameOutput::JacobianDerivative => &self.jacobian_derivative,
            FrameOutput::IkClosedForm => &self.ik_closed_form,
            FrameOutput::IkNumeric => &self.ik_numeric,
            FrameOutput::Tensions => &self.tensions,
        }
    }

    /// The list of frames of a per-frame output, to fill in.
    pub fn frames_mut(&mut self, kind: FrameOutput) -> &mut Vec<FrameId> {
        match kind {
            FrameOutput::Fk => &mut self.fk,
            FrameOutput::Jacobian => &mut self.jacobian,
            FrameOutput::StaticForce => &mut self.static_force,
            FrameOutput::JacobianDerivative => &mut self.jacobian_derivative,
            FrameOutput::IkClosedForm => &mut self.ik_closed_form,
            FrameOutput::IkNumeric => &mut self.ik_numeric,
            FrameOutput::Tensions => &mut self.tensions,
        }
    }

    /// Whether `d tau / dq` and `d tau / dqd` are derived: for their own
    /// kernels or for `inverse_dynamics_dq_dqd`.
    pub fn inverse_dynamics_partials(&self) -> bool {
        self.asks(Dynamics::InverseDynamicsDerivatives) || self.asks(Dynamics::InverseDynamicsDqDqd)
    }

    /// Whether `d qdd / dq` and `d qdd / dqd` are derived: for their own
    /// kernels or for `forward_dynamics_dq_dqd`.
    pub fn forward_dynamics_partials(&self) -> bool {
        self.asks(Dynamics::ForwardDynamicsDerivatives) || self.asks(Dynamics::ForwardDynamicsDqDqd)
    }
}
