//! # From a validated model to documented kernels
//!
//! Runs the mechanics derivations and describes each requested output as a
//! [`Kernel`] (arguments, shape, expressions, documentation), one file per
//! family:
//!
//! | module | kernels |
//! |---|---|
//! | [`kinematics`] | `fk_<frame>`, `jacobian_<frame>`, `static_force_<frame>` |
//! | [`dynamics`] | mass matrix, Coriolis vector and matrix, Christoffel symbols, gravity, inverse and forward dynamics, energies |
//! | [`derivatives`] | `d tau / dq`, `d tau / dqd`, `d qdd / dq`, `d qdd / dqd`, `D^-1`, `dD/dt` |
//! | [`identification`] | `regressor`, `standard_parameters`, `base_regressor`, `base_parameters`, `energy_regressor`, `energy_base_regressor` |
//! | [`energies`] | the same kernels for a model given by its energies, its input map and Euler-Lagrange residual |
//! | [`energy_derivatives`] | the derivative kernels of a model given by its energies |
//! | [`paired`] | `inverse_dynamics_dq_dqd`, `forward_dynamics_dq_dqd`: both partials from one body |
//! | [`soft`] | backbone shapes, cable lengths and Jacobians, cable steps and inverse maps, pressure equilibria and forces, tube curvatures |
//! | [`tendons`] | tendon lengths, motor positions, their Jacobians, torques from tensions, fingertip tension maps, motor-to-joint inversion of antagonistic pairs |
//!
//! Every kernel is validated ([`crate::kernel::validate`]) before it is
//! returned. May depend on: `mechanics`, `kernel`, `sym`, `model-dsl`.

pub(crate) mod derivatives;
pub(crate) mod dynamics;
pub(crate) mod energies;
mod energy_derivatives;
pub(crate) mod identification;
pub(crate) mod kinematics;
mod paired;
pub(crate) mod soft;
pub(crate) mod tendons;

pub(crate) use crate::kernel::validate::Invalid;
use crate::kernel::validate::{validate, Owners};
use crate::kernel::{Arg, Kernel, Staged};
use crate::mechanics::kinematics::Kinematics;
pub use crate::mechanics::limits::Limits;
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::{ident, Lowering};
use crate::sym::{CostModel, Ctx, SymId};
use model_dsl::Dynamics;
use model_dsl::{JointKind, Model};

/// Everything derived for one model.
pub struct Derived<'m> {
    /// The expression arena every kernel's expressions live in.
    pub cx: Ctx,
    /// The model's symbols.
    pub low: Lowering<'m>,
    /// The kernels, in emission order.
    pub kernels: Vec<Kernel>,
}

/// Why a model cannot be derived.
#[derive(Debug, thiserror::Error)]
pub enum DeriveError {
    /// A kernel failed validation: a name of the model file stands for
    /// something the generator also names, or (a bug) a kernel is
    /// inconsistent.
    #[error(transparent)]
    Invalid(#[from] Invalid),
    /// A derivation ran into one of its [`Limits`].
    #[error(
        "deriving {} went past {} after {elapsed:.1?}\n  = help: ask for fewer outputs: the inverse dynamics, gravity, forward kinematics and Jacobians grow linearly with the number of joints, the mass matrix and forward dynamics quadratically, the Coriolis matrix and Christoffel symbols quadratically and cubically; or raise the limit (`modelc --max-nodes N --time-limit SECS`, `Config::limits` in build.rs)",
        hit.what,
        hit.limit
    )]
    Limit {
        /// What was being derived and which limit.
        hit: LimitHit,
        /// How long the derivation had run.
        elapsed: std::time::Duration,
    },
    /// A kernel needs the inverse of a mass matrix that is singular at
    /// every state.
    #[error(transparent)]
    Singular(#[from] Box<SingularMass>),
}

/// A mass matrix singular at every state, which a requested kernel
/// (forward dynamics, its derivatives, `D^-1`) would have to invert.
#[derive(Clone, Debug, thiserror::Error)]
#[error(
    "`{kernel}` needs the inverse of the mass matrix, which is singular at every state: {reason}\n  = help: {help}"
)]
pub struct SingularMass {
    /// The first requested kernel that inverts it.
    pub kernel: &'static str,
    /// The coordinate whose pivot of `D = L D L^T` vanishes, as written
    /// in the model file.
    pub coordinate: String,
    /// The span of the `kinetic` formula, for a model given by its
    /// energies (else the coordinate's definition locates the error).
    pub kinetic: Option<std::ops::Range<usize>>,
    /// Why, in words.
    pub reason: String,
    /// How to fix it.
    pub help: String,
}

/// Why the dynamics kernels stopped.
pub(crate) enum Stop {
    /// A limit was reached.
    Limit(LimitHit),
    /// The mass matrix cannot be inverted.
    Singular(SingularMass),
}

impl From<LimitHit> for Stop {
    fn from(h: LimitHit) -> Stop {
        Stop::Limit(h)
    }
}

/// The first kernel the model asks for that inverts the mass matrix.
pub(crate) fn inverting_kernel(o: &model_dsl::Outputs) -> Option<&'static str> {
    // the plainest first: the one a user most likely asked for on purpose
    const BY_PRIORITY: [Dynamics; 4] = [
        Dynamics::ForwardDynamics,
        Dynamics::MassMatrixInverse,
        Dynamics::ForwardDynamicsDerivatives,
        Dynamics::ForwardDynamicsDqDqd,
    ];
    debug_assert!(Dynamics::EVERY
        .iter()
        .filter(|d| d.row().needs.contains(&model_dsl::catalogue::Need::InvertibleMass))
        .all(|d| BY_PRIORITY.contains(d)));
    BY_PRIORITY.into_iter().find(|d| o.asks(*d)).map(Dynamics::name)
}

/// The coordinate at which `d` (the mass matrix, row-major `n x n`) is
/// singular at three generic states of the coordinates (parameters at
/// their values; runtime parameters also at their values plus one), if it
/// is singular at all of them
/// ([`crate::mechanics::ldlt::vanishing_pivot`]).
pub(crate) fn singular_coordinate(cx: &Ctx, low: &Lowering, d: &Staged) -> Option<usize> {
    let mut first: Option<usize> = None;
    // runtime parameters (a payload mass whose default is 0) also at
    // their values plus one: singular only if singular at both
    let runtime = low.param_syms.iter().any(Option::is_some);
    for sample in 0..if runtime { 6 } else { 3 } {
        let shift = if sample >= 3 { 1.0 } else { 0.0 };
        let env = |s: SymId| {
            if let Some(k) = low.q.iter().position(|&q| q == s) {
                // distinct, irrational-looking values in (-1.2, 1.2)
                let x = (k as f64 + 1.0) * 0.618_033_988_749_895 + sample as f64 * 0.414_213_562_373_095;
                return (x.fract() - 0.5) * 2.4;
            }
            match low.param_syms.iter().position(|p| *p == Some(s)) {
                Some(p) => low.model.params[p].value + shift,
                None => 0.0,
            }
        };
        let j = crate::mechanics::ldlt::vanishing_pivot(&d.eval(cx, &env), low.n())?;
        first = Some(first.map_or(j, |f| f.min(j)));
    }
    first
}

/// `text` as a Markdown code span that shows it literally, whatever
/// backticks it holds: delimited by one backtick more than its longest run
/// of them, padded with a space where it starts or ends with one
/// (CommonMark 0.31, 6.1).
pub(crate) fn code_span(text: &str) -> String {
    let longest = text.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    let pad = if text.starts_with('`') || text.ends_with('`') {
        " "
    } else {
        ""
    };
    format!("{fence}{pad}{text}{pad}{fence}")
}

fn coord_unit(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "rad",
        JointKind::Prismatic => "m",
        JointKind::Curvature => "1/m",
        JointKind::Generic => "SI",
    }
}

/// The arguments every family of kernels shares.
pub(crate) struct ArgSet {
    /// Joint positions.
    pub q: Arg,
    /// Joint velocities.
    pub qd: Arg,
    /// Joint accelerations.
    pub qdd: Arg,
    /// The runtime parameters, if the model has any.
    pub params: Option<Arg>,
    /// "Generalized coordinates (n = ...), in order: ..." for the docs.
    pub coord_doc: String,
}

impl ArgSet {
    fn new(cx: &Ctx, low: &Lowering) -> ArgSet {
        let model = low.model;
        let ind = model.independent_joints();
        let n = ind.len();
        let coords: Vec<String> = ind
            .iter()
            .zip(&low.q_names)
            .map(|(j, name)| {
                // the name as written only where the identifier differs from it
                let joint = &model.joints[j.0];
                let unit = coord_unit(joint.kind);
                if joint.name == *name {
                    format!("`{name}` ({unit})")
                } else {
                    format!("`{name}` ({}, {unit})", code_span(&joint.name))
                }
            })
            .collect();
        let coord_doc = format!("Generalized coordinates (n = {n}), in order: {}.", coords.join(", "));
        let fields: Vec<(String, SymId)> = low
            .param_syms
            .iter()
            .filter_map(|s| *s)
            .map(|s| (cx.sym_name(s).to_string(), s))
            .collect();
        ArgSet {
            q: Arg::Array {
                name: "q".into(),
                doc: "joint positions".into(),
                syms: low.q.clone(),
            },
            qd: Arg::Array {
                name: "qd".into(),
                doc: "joint velocities".into(),
                syms: low.qd.clone(),
            },
            qdd: Arg::Array {
                name: "qdd".into(),
                doc: "joint accelerations".into(),
                syms: low.qdd.clone(),
            },
            params: if fields.is_empty() {
                None
            } else {
                Some(Arg::Params { fields })
            },
            coord_doc,
        }
    }

    /// `args` followed by the runtime parameters, if any.
    pub(crate) fn with_params(&self, mut args: Vec<Arg>) -> Vec<Arg> {
        if let Some(p) = &self.params {
            args.push(p.clone());
        }
        args
    }

    /// The doc paragraph describing `q`.
    pub(crate) fn q_doc(&self) -> String {
        format!("`q`: {}", self.coord_doc)
    }
}

/// Derive every output the model asks for, with the default [`Limits`]
/// and [`CostModel`].
pub fn derive(model: &Model) -> Result<Derived<'_>, DeriveError> {
    derive_with(model, &Limits::default(), &CostModel::default(), &mut |_| {})
}

/// Derive every output the model asks for within `limits`, every cost
/// compared under `cost` (formulation choices and cost-lowering rewrites,
/// [`Ctx::set_cost_model`]), calling `progress` with the name of each part
/// as it starts.
pub fn derive_with<'m>(
    model: &'m Model,
    limits: &Limits,
    cost: &CostModel,
    progress: &mut dyn FnMut(&str),
) -> Result<Derived<'m>, DeriveError> {
    let budget = Budget::new(limits);
    let hit = |hit: LimitHit| DeriveError::Limit {
        hit,
        elapsed: budget.elapsed(),
    };
    let mut cx = Ctx::new();
    cx.set_cost_model(*cost);
    cx.set_expand_max_terms(limits.expand_max_terms);
    // the rewriting passes stop early past the limits; every part is
    // checked after it, and the whole derivation at the end
    cx.set_stop(budget.deadline(), Some(limits.max_nodes));
    let low = Lowering::new(&mut cx, model);
    progress("kinematics");
    let kin = Kinematics::derive_within(&mut cx, &low, &|cx, what| budget.check(cx, what)).map_err(hit)?;
    let set = ArgSet::new(&cx, &low);
    let mut kernels = Vec::new();
    kinematics::kernels(&mut cx, &low, &kin, &set, &budget, progress, &mut kernels).map_err(hit)?;
    soft::shape_and_actuation_kernels(&mut cx, &low, &kin, &set, &mut kernels);
    budget.check(&cx, "the soft-segment kernels").map_err(hit)?;
    tendons::kernels(&mut cx, &low, &kin, &set, &mut kernels);
    budget.check(&cx, "the tendon kernels").map_err(hit)?;
    dynamics::kernels(&mut cx, &low, &kin, &set, &budget, progress, &mut kernels).map_err(|s| match s {
        Stop::Limit(h) => hit(h),
        Stop::Singular(s) => DeriveError::Singular(Box::new(s)),
    })?;
    paired::pair_derivatives(&mut cx, &model.outputs, &mut kernels);
    budget.check(&cx, "the merged derivative kernels").map_err(hit)?;
    if !kernels.is_empty() {
        if let Some(k) = soft::pressure_forces_kernel(&mut cx, &low, &set) {
            kernels.push(k);
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for k in &kernels {
        if !seen.insert(k.name.as_str()) {
            return Err(DeriveError::Invalid(Invalid::NameClash {
                name: k.name.clone(),
                message: format!(
                    "two kernels would be named `{}` (frame kernels are `<kind>_<frame>`); rename one of the frames",
                    k.name
                ),
            }));
        }
    }
    // the factor and term pairs a kernel's products and sums share, once
    for k in &mut kernels {
        progress(&format!("{}: shared pairs", k.name));
        k.share_pairs(&mut cx);
        budget
            .check(&cx, &format!("the shared pairs of `{}`", k.name))
            .map_err(hit)?;
    }
    // a rewriting pass stopped early by the limits shares less: never emitted
    budget.check(&cx, "the kernels").map_err(hit)?;
    cx.set_stop(None, None);
    let owners = owners(&cx, &low)?;
    validate(&cx, &kernels, &owners)?;
    Ok(Derived { cx, low, kernels })
}

/// Who owns each symbol that comes from the model file. Symbols are
/// interned by name, so two joints `J1`, `j1` would be one coordinate `j1`,
/// and a joint `x_d` would be the velocity of a joint `x`: each file name
/// (coordinates with their `_d`, `_dd` forms, runtime parameters) must have
/// a symbol of its own.
fn owners(cx: &Ctx, low: &Lowering) -> Result<Owners, DeriveError> {
    let model = low.model;
    let ind = model.independent_joints();
    let mut owner = Owners::new();
    let mut claim = |s: SymId, name: &str, what: String| -> Result<(), DeriveError> {
        if let Some((other, what_other)) = owner.get(&s) {
            let why = if ident(name) == ident(other) {
                "names are lower-cased and non-identifier characters become `_`"
            } else {
                "velocities are named `<joint>_d`, accelerations `<joint>_dd`"
            };
            return Err(DeriveError::Invalid(Invalid::NameClash {
                name: name.to_string(),
                message: format!(
                    "{what} and {what_other} are both `{}` in generated code ({why}); rename one of `{name}` \
                     and `{other}`",
                    cx.sym_name(s)
                ),
            }));
        }
        owner.insert(s, (name.to_string(), what));
        Ok(())
    };
    for (k, j) in ind.iter().enumerate() {
        let name = &model.joints[j.0].name;
        claim(low.q[k], name, format!("joint `{name}`"))?;
        claim(low.qd[k], name, format!("the velocity of joint `{name}`"))?;
        claim(low.qdd[k], name, format!("the acceleration of joint `{name}`"))?;
    }
    for (p, s) in model.params.iter().zip(&low.param_syms) {
        if let Some(s) = s {
            claim(*s, &p.name, format!("runtime parameter `{}`", p.name))?;
        }
    }
    Ok(owner)
}

/// What the code generator refuses of a model the front end accepts, as
/// findings located in the model file (or a build script's override), so
/// loading refuses them before any derivation runs: the parts of the
/// model's formulas (energies, input map, tendon lengths) that fold to
/// infinity or NaN ([`crate::mechanics::formula_check`]), and then the
/// frames of `ik_closed_form` that have no closed form
/// ([`crate::mechanics::finger_ik`]).
pub(crate) fn model_checks(model: &Model) -> Vec<model_dsl::Finding> {
    let mut found: Vec<model_dsl::Finding> = crate::mechanics::formula_check::non_finite(model)
        .into_iter()
        .map(|p| model_dsl::Finding {
            message: format!("a part of {} has no finite value", p.place),
            span: p.span,
            label: format!("folds to {}", p.value),
            help: "a formula must have a finite value at the parameters' values: look for a division by \
                   zero (also one that cancels, like `x - x`), the logarithm of a number <= 0, the root of a \
                   negative number, `tan` at an odd multiple of pi/2 or an `exp` that overflows"
                .into(),
            notes: Vec::new(),
        })
        .collect();
    // only a model whose formulas fold is analysed for inverse kinematics
    if found.is_empty() {
        found = crate::mechanics::finger_ik::findings(model);
    }
    found
}

/// The closed forms of the frames of `[outputs] ik_closed_form` (a model
/// loaded with [`formula_findings`] has one for each; `Err` says why one
/// has none).
pub(crate) fn closed_form_iks(model: &Model) -> Result<Vec<crate::kernel::ik::ClosedFormIk>, String> {
    model
        .outputs
        .ik_closed_form
        .iter()
        .map(|&f| crate::mechanics::finger_ik::analyse(&model.frames, &model.joints, &model.params, f))
        .collect()
}

#[cfg(test)]
mod catalogue_tests;

#[cfg(test)]
mod tests {
    use super::code_span;

    #[test]
    fn code_spans_show_any_text_literally() {
        assert_eq!(code_span("q1"), "`q1`");
        assert_eq!(code_span("Glied α"), "`Glied α`");
        assert_eq!(code_span("a`b"), "``a`b``");
        assert_eq!(code_span("`x``"), "``` `x`` ```");
    }
}
