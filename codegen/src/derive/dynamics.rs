//! DynamicsTerms kernels: `mass_matrix`, `gravity`, `coriolis_vector`,
//! `coriolis_matrix`, `christoffel`, `inverse_dynamics`,
//! `forward_dynamics`, `kinetic_energy` and `potential_energy`, each in the
//! form [`DynamicsTerms`] chose, with its docs; and
//! `mass_coriolis_gravity`, the first three from one body
//! ([`Staged::merged`]).

use super::{inverting_kernel, singular_coordinate, ArgSet, SingularMass, Stop};
use crate::kernel::choice::{Report, WHOLE};
use crate::kernel::{Arg, Kernel, Part, Shape, Staged};
use crate::mechanics::dynamics::DynamicsTerms;
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::limits::Budget;
use crate::mechanics::lower::Lowering;
use crate::mechanics::soft_dynamics;
use crate::sym::{Ctx, SymId};
use model_dsl::Dynamics;

/// Append the dynamics kernels the model asks for.
pub(crate) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), Stop> {
    let o = &low.model.outputs;
    if !o.any_dynamics() {
        return Ok(());
    }
    progress("dynamics terms");
    if low.model.energies.as_ref().is_some_and(|e| e.kinetic.is_some()) {
        return super::energies::kernels(cx, low, set, budget, progress, out);
    }
    let mut extra = soft_dynamics::extra_dynamics(cx, low, kin);
    crate::mechanics::energies::add_to_bodies(cx, low, &mut extra);
    let dy = DynamicsTerms::derive(cx, low, kin, &extra, budget)?;
    if let Some(kernel) = inverting_kernel(o) {
        if let Some(j) = singular_coordinate(cx, low, &dy.rnea.d) {
            let name = low.model.joints[low.model.independent_joints()[j].0].name.clone();
            return Err(Stop::Singular(SingularMass {
                kernel,
                reason: format!(
                    "the coordinate `{name}` moves no mass or inertia that the coordinates before it do not \
                     already move (its pivot in D = L D L^T is zero)"
                ),
                help: format!(
                    "give the bodies that `{name}` moves inertial data (a mass off its axis, or an inertia \
                     about it), or ask only for kernels that do not invert `D` (`mass_matrix`, \
                     `inverse_dynamics`, `gravity`, ...)"
                ),
                coordinate: name,
                kinetic: None,
            }));
        }
    }
    let n = dy.n;
    let q_doc = set.q_doc();
    let mut units = "Torques/forces in N m (revolute) or N (prismatic); velocities in rad/s or m/s.".to_string();
    if let Some(en) = &low.model.energies {
        if en.potential.is_some() {
            units.push_str(" `G` and `V` include the potential energy written in the model file's `[lagrangian]`.");
        }
        if en.dissipation.is_some() {
            units.push_str(" `F` includes `dR/dqd` of the Rayleigh dissipation function written there.");
        }
    }
    if o.asks(Dynamics::MassMatrix) {
        progress("mass_matrix");
        let chosen = dy.mass_matrix_chosen(cx);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: dm } = chosen.value;
        out.push(Kernel {
            name: "mass_matrix".into(),
            summary: "Joint-space mass matrix `D(q)` (symmetric, positive definite where every coordinate moves mass).".into(),
            doc: vec![
                format!("Returns `D` ({n} x {n}); each entry of the upper triangle is computed once and mirrored. Units kg m^2 / kg m / kg. `D` is positive semi-definite everywhere and singular where some coordinate moves no mass: a coordinate with no body beyond it, a soft segment's bending-plane angle at zero curvature (`kappa_phi_l`), concentric tubes whose motion moves nothing."),
                report.to_string(),
                q_doc.clone(),
            ],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Matrix(n, n),
            label: "D".into(),
            stages,
            exprs: dm,
            forms: vec![report],
        });
        budget.check(cx, "mass_matrix")?;
    }
    if o.asks(Dynamics::Gravity) {
        progress("gravity");
        let chosen = dy.gravity_chosen(cx);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: gv } = chosen.value;
        out.push(Kernel {
            name: "gravity".into(),
            summary: "Gravity vector `G(q) = dV/dq`.".into(),
            doc: vec![units.clone(), report.to_string(), q_doc.clone()],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Vector(n),
            label: "G".into(),
            stages,
            exprs: gv,
            forms: vec![report],
        });
        budget.check(cx, "gravity")?;
    }
    if o.asks(Dynamics::Coriolis) {
        progress("coriolis");
        let chosen = dy.coriolis_vector(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: cqd } = chosen.value;
        out.push(Kernel {
            name: "coriolis_vector".into(),
            summary: "Coriolis and centrifugal torques `C(q, qd) qd`.".into(),
            doc: vec![units.clone(), report.to_string(), q_doc.clone()],
            args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
            shape: Shape::Vector(n),
            label: "Cqd".into(),
            stages,
            exprs: cqd,
            forms: vec![report],
        });
        budget.check(cx, "coriolis_vector")?;
        let chosen = dy.coriolis_matrix(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: c } = chosen.value;
        out.push(Kernel {
            name: "coriolis_matrix".into(),
            summary: "Coriolis matrix `C(q, qd)` from the Christoffel symbols (`Ddot - 2C` is skew-symmetric).".into(),
            doc: vec![
                format!("Returns `C` ({n} x {n}), `C[k][j] = sum_i c_ijk qd_i`."),
                report.to_string(),
                q_doc.clone(),
            ],
            args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
            shape: Shape::Matrix(n, n),
            label: "C".into(),
            stages,
            exprs: c,
            forms: vec![report],
        });
        budget.check(cx, "coriolis_matrix")?;
    }
    if o.asks(Dynamics::Christoffel) {
        progress("christoffel");
        let chosen = dy.christoffel_chosen(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: tau } = chosen.value;
        out.push(Kernel {
            name: "christoffel".into(),
            summary: "Christoffel symbols of the first kind `c_ijk`.".into(),
            doc: vec![
                format!("Returns `c` ({n} x {}) with `c[i][j * {n} + k] = c_ijk`.", n * n),
                report.to_string(),
                q_doc.clone(),
            ],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Matrix(n, n * n),
            label: "c".into(),
            stages,
            exprs: tau,
            forms: vec![report],
        });
        budget.check(cx, "christoffel")?;
    }
    if o.asks(Dynamics::InverseDynamics) {
        progress("inverse_dynamics");
        let chosen = dy.inverse_dynamics(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values: tau } = chosen.value;
        out.push(Kernel {
            name: "inverse_dynamics".into(),
            summary: "Inverse dynamics `tau = D(q) qdd + C(q, qd) qd + G(q) + F(qd)`, with joint friction `F = viscous qd + coulomb sign(qd)`.".into(),
            doc: vec![units.clone(), report.to_string(), q_doc.clone()],
            args: set.with_params(vec![set.q.clone(), set.qd.clone(), set.qdd.clone()]),
            shape: Shape::Vector(n),
            label: "tau".into(),
            stages,
            exprs: tau,
            forms: vec![report],
        });
        budget.check(cx, "inverse_dynamics")?;
    }
    if o.asks(Dynamics::ForwardDynamics) {
        progress("forward_dynamics");
        let tau_syms: Vec<SymId> = low
            .q_names
            .iter()
            .map(|q| cx.internal_symbol(&model_dsl::names::join(&[q, "tau"])))
            .collect();
        let (stages, x, reports) = dy.forward_dynamics(cx, low, &tau_syms);
        let how: Vec<String> = reports.iter().map(|r| r.to_string()).collect();
        out.push(Kernel {
            name: "forward_dynamics".into(),
            summary: "Forward dynamics `qdd = D^-1 (tau - C qd - G - F(qd))` (friction `F = viscous qd + coulomb sign(qd)`) by an unrolled LDL^T solve."
                .into(),
            doc: vec![
                units.clone(),
                "Defined where `D(q)` is positive definite (see `mass_matrix`); where it is singular a pivot of the factorisation is zero and the result is not finite (no panic: IEEE infinities and NaN propagate). Near such configurations the result is as ill-conditioned as `D` is.".into(),
                how.join(" "),
                q_doc.clone(),
            ],
            args: set.with_params(vec![
                set.q.clone(),
                set.qd.clone(),
                Arg::Array {
                    name: "tau".into(),
                    doc: "joint torques".into(),
                    syms: tau_syms,
                },
            ]),
            shape: Shape::Vector(n),
            label: "qdd".into(),
            stages,
            exprs: x,
            forms: reports,
        });
        budget.check(cx, "forward_dynamics")?;
    }
    if o.asks(Dynamics::Energy) {
        progress("energy");
        let chosen = dy.kinetic_energy(cx, low);
        let report = chosen.report(WHOLE);
        let Staged { stages, values } = chosen.value;
        out.push(Kernel {
            name: "kinetic_energy".into(),
            summary: "Kinetic energy `T = 1/2 qd^T D(q) qd` (J).".into(),
            doc: vec![report.to_string(), q_doc.clone()],
            args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
            shape: Shape::Scalar,
            label: "T".into(),
            stages,
            exprs: values,
            forms: vec![report],
        });
        budget.check(cx, "kinetic_energy")?;
        let chosen = dy.potential_energy(cx);
        let report = chosen.report(WHOLE);
        let Staged { stages, values } = chosen.value;
        out.push(Kernel {
            name: "potential_energy".into(),
            summary: "Potential energy `V = -sum m g . p_c` (J), plus elastic energy of soft segments.".into(),
            doc: vec![report.to_string(), q_doc],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Scalar,
            label: "V".into(),
            stages,
            exprs: values,
            forms: vec![report],
        });
        budget.check(cx, "potential_energy")?;
    }
    if o.asks(Dynamics::MassCoriolisGravity) {
        progress("mass_coriolis_gravity");
        out.push(mass_coriolis_gravity(cx, low, &dy, set, &units, false));
        budget.check(cx, "mass_coriolis_gravity")?;
    }
    if o.asks(Dynamics::MassCoriolisMatrixGravity) {
        progress("mass_coriolis_matrix_gravity");
        out.push(mass_coriolis_gravity(cx, low, &dy, set, &units, true));
        budget.check(cx, "mass_coriolis_matrix_gravity")?;
    }
    super::derivatives::kernels(cx, low, &dy, set, budget, progress, out)?;
    Ok(super::identification::kernels(
        cx, low, kin, &extra, &dy, set, budget, progress, out,
    )?)
}

/// The name of the combined kernel: with `C qd` or with the Coriolis
/// matrix `C`.
pub(super) fn mcg_name(matrix: bool) -> &'static str {
    if matrix {
        "mass_coriolis_matrix_gravity"
    } else {
        "mass_coriolis_gravity"
    }
}

/// The tuple shape `(D, C qd, G)` (or `(D, C, G)` with the Coriolis
/// `matrix`) of `n` coordinates, `D` labelled `d`.
pub(super) fn mcg_shape(n: usize, d: &str, matrix: bool) -> Shape {
    let part = |label: &str, shape| Part {
        label: label.into(),
        shape,
    };
    let c = if matrix {
        part("C", Shape::Matrix(n, n))
    } else {
        part("Cqd", Shape::Vector(n))
    };
    Shape::Tuple(vec![part(d, Shape::Matrix(n, n)), c, part("G", Shape::Vector(n))])
}

/// The summary of the combined kernel, the mass matrix called `d`.
pub(super) fn mcg_summary(d: &str, matrix: bool) -> String {
    let c = if matrix {
        "the Coriolis matrix `C(q, qd)`"
    } else {
        "Coriolis and centrifugal forces `C(q, qd) qd`"
    };
    format!("Mass matrix `{d}(q)`, {c} and gravity `G(q)` together, for loops that need all three: one body computes what they share once.")
}

/// The paragraph naming the parts of the combined kernel.
pub(super) fn mcg_parts_doc(n: usize, m: &str, mass: &str, force: &str, matrix: bool) -> String {
    if matrix {
        format!(
            "Returns the tuple `({m}, c, g)`: `{m}` ({n} x {n}, row-major, symmetric; {mass}), `c = C(q, qd)` ({n} x {n}, row-major, `C[k][j] = sum_i c_ijk qd_i` from the Christoffel symbols, so that `{m}dot - 2 C` is skew-symmetric; {force} per unit rate) and `g = G(q)` ({n}; {force}), equal to what `mass_matrix`, `coriolis_matrix` and `gravity` return."
        )
    } else {
        format!(
            "Returns the tuple `({m}, cqd, g)`: `{m}` ({n} x {n}, row-major, symmetric; {mass}), `cqd = C(q, qd) qd` ({n}; {force}) and `g = G(q)` ({n}; {force}), equal to what `mass_matrix`, `coriolis_vector` and `gravity` return."
        )
    }
}

/// `(D, C qd, G)` (or `(D, C, G)` with the Coriolis `matrix`) in one
/// kernel: the forms chosen for `mass_matrix`, `coriolis_vector` (or
/// `coriolis_matrix`) and `gravity`, merged so that what their passes
/// share is computed once.
fn mass_coriolis_gravity(
    cx: &mut Ctx,
    low: &Lowering,
    dy: &DynamicsTerms,
    set: &ArgSet,
    units: &str,
    matrix: bool,
) -> Kernel {
    let n = dy.n;
    let coriolis = if matrix {
        (
            dy.coriolis_matrix(cx, low),
            "On its own (`coriolis_matrix`), `C` is computed",
        )
    } else {
        (
            dy.coriolis_vector(cx, low),
            "On its own (`coriolis_vector`), `C qd` is computed",
        )
    };
    let chosen = [
        (dy.mass_matrix_chosen(cx), "On its own (`mass_matrix`), `D` is computed"),
        coriolis,
        (dy.gravity_chosen(cx), "On its own (`gravity`), `G` is computed"),
    ];
    let reports: Vec<Report> = chosen.iter().map(|(c, part)| c.report(part)).collect();
    let parts: Vec<Staged> = chosen.into_iter().map(|(c, _)| c.value).collect();
    let Staged { stages, values } = Staged::merged(cx, &parts);
    let separate: Vec<usize> = reports
        .iter()
        .map(|r| r.used().ops().map_or(0, |c| c.total() as usize))
        .collect();
    let how: Vec<String> = reports.iter().map(|r| r.to_string()).collect();
    Kernel {
        name: mcg_name(matrix).into(),
        summary: mcg_summary("D", matrix),
        doc: vec![
            mcg_parts_doc(n, "d", "kg m^2, kg m or kg", "N m or N", matrix),
            units.to_string(),
            how.join(" "),
            format!(
                "Here the three share one body, whose intermediates common to them are computed once; the separate kernels take {} + {} + {} = {} ops.",
                separate[0],
                separate[1],
                separate[2],
                separate.iter().sum::<usize>()
            ),
            set.q_doc(),
        ],
        args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
        shape: mcg_shape(n, "D", matrix),
        label: if matrix { "DCG" } else { "DCqdG" }.into(),
        stages,
        exprs: values,
        forms: reports,
    }
}
