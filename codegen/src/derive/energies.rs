//! Kernels of a model given by its energies (`[lagrangian]` with
//! `kinetic`): the dynamics kernels of the rigid models — `mass_matrix`,
//! `gravity`, `coriolis_vector`, `coriolis_matrix`, `christoffel`,
//! `inverse_dynamics`, `forward_dynamics`, `kinetic_energy`,
//! `potential_energy`, `mass_coriolis_gravity` — from `M = d^2T/dqd^2`, `V`, `R` and `B(q)`
//! ([`EnergyTerms`]), plus `input_map` (with inputs),
//! `dissipation_function` (with `energy` and a dissipation) and
//! `euler_lagrange_residual` (with `inverse_dynamics`).
//!
//! Sign convention: every kernel is written with the generalized force on
//! the right, `M qdd + C qd + G + dR/dqd = Q`, `Q = B(q) u` with inputs
//! (else `Q = tau`, a force per coordinate).

use super::energy_derivatives::Force;
use super::{inverting_kernel, singular_coordinate, ArgSet, SingularMass, Stop};
use crate::kernel::choice::Report;
use crate::kernel::{Arg, Kernel, Shape, Stage, Staged};
use crate::mechanics::energies::EnergyTerms;
use crate::mechanics::lagrange::Lagrangian;
use crate::mechanics::limits::Budget;
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, Id, SymId};
use model_dsl::Dynamics;

const FROM: &str = "Derived from the energies of the model file.";

struct Out<'a> {
    set: &'a ArgSet,
    out: &'a mut Vec<Kernel>,
}

impl Out<'_> {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        name: &str,
        summary: String,
        doc: Vec<String>,
        args: Vec<Arg>,
        shape: Shape,
        label: &str,
        stages: Vec<Stage>,
        exprs: Vec<Id>,
    ) {
        let mut d = doc;
        d.push(FROM.into());
        d.push(self.set.q_doc());
        self.out.push(Kernel {
            name: name.into(),
            summary,
            doc: d,
            args: self.set.with_params(args),
            shape,
            label: label.into(),
            stages,
            exprs,
            forms: Vec::<Report>::new(),
        });
    }
}

/// Append the kernels the model asks for.
pub(crate) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), Stop> {
    let o = &low.model.outputs;
    progress("energy terms");
    let et = EnergyTerms::derive(cx, low, budget.limits);
    budget.check(cx, "the terms of the energies")?;
    if let (Some(kernel), Some(d)) = (inverting_kernel(o), &et.lagrangian.d) {
        let d = Staged::plain(d.iter().flatten().copied().collect());
        if let Some(j) = singular_coordinate(cx, low, &d) {
            let name = low.model.joints[low.model.independent_joints()[j].0].name.clone();
            let rate = model_dsl::names::rate_ident(&name, "d");
            return Err(Stop::Singular(SingularMass {
                kernel,
                reason: format!(
                    "the kinetic energy does not determine the velocity `{rate}`: some motion with `{rate}` \
                     non-zero has no kinetic energy (its pivot in D = L D L^T, D = d^2T/dqd^2, is zero)"
                ),
                help: "a kinetic energy must be positive for every non-zero velocity: add the terms it lacks, \
                       or ask only for kernels that do not invert `D` (`mass_matrix`, `inverse_dynamics`, ...)"
                    .into(),
                coordinate: name,
                kinetic: low
                    .model
                    .energies
                    .as_ref()
                    .and_then(|e| e.kinetic.as_ref())
                    .map(|k| k.span.clone()),
            }));
        }
    }
    let n = low.n();
    let lg = &et.lagrangian;
    let (q, qd, qdd) = (set.q.clone(), set.qd.clone(), set.qdd.clone());
    let inputs = low.model.energies.as_ref().and_then(|e| e.inputs.as_ref());
    // the generalized force: B(q) u with inputs, else tau
    let (force_arg, force): (Arg, Vec<Id>) = match inputs {
        Some(inp) => {
            let syms: Vec<SymId> = (0..inp.names.len())
                .map(|k| cx.internal_symbol(&format!("u_{k}")))
                .collect();
            let u: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
            let f = et.input_force(cx, &u).unwrap_or_default();
            let names: Vec<String> = inp.names.iter().map(|n| format!("`{n}`")).collect();
            (
                Arg::Array {
                    name: "u".into(),
                    doc: format!(
                        "inputs, in order: {} (generalized force `B(q) u`, see `input_map`)",
                        names.join(", ")
                    ),
                    syms,
                },
                f,
            )
        }
        None => {
            let syms: Vec<SymId> = low
                .q_names
                .iter()
                .map(|q| cx.internal_symbol(&model_dsl::names::join(&[q, "tau"])))
                .collect();
            let f = syms.iter().map(|&s| cx.sym_expr(s)).collect();
            (
                Arg::Array {
                    name: "tau".into(),
                    doc: "generalized forces".into(),
                    syms,
                },
                f,
            )
        }
    };
    let force_doc = if inputs.is_some() { "`Q = B(q) u`" } else { "`Q = tau`" };
    let units = "Generalized forces in N m (revolute) or N (prismatic) and SI units for other coordinates.".to_string();
    let mut k = Out { set, out };
    if o.asks(Dynamics::MassMatrix) {
        progress("mass_matrix");
        k.push(
            "mass_matrix",
            "Mass matrix `M(q) = d^2T/dqd dqd^T` of the kinetic energy (symmetric).".into(),
            vec![format!("Returns `M` ({n} x {n}). Positive definite where the kinetic energy is positive for every nonzero velocity.")],
            vec![q.clone()],
            Shape::Matrix(n, n),
            "M",
            Vec::new(),
            lg.full_d().iter().flatten().copied().collect(),
        );
        budget.check(cx, "mass_matrix")?;
    }
    if o.asks(Dynamics::Gravity) {
        progress("gravity");
        k.push(
            "gravity",
            "Potential force `G(q) = dV/dq`.".into(),
            vec![units.clone()],
            vec![q.clone()],
            Shape::Vector(n),
            "G",
            Vec::new(),
            lg.gravity.clone(),
        );
        budget.check(cx, "gravity")?;
    }
    if o.asks(Dynamics::Coriolis) {
        progress("coriolis");
        let cqd = lg.coriolis_vector(cx, low);
        k.push(
            "coriolis_vector",
            "Coriolis and centrifugal forces `C(q, qd) qd = Mdot qd - 1/2 [qd^T (dM/dq_k) qd]_k`.".into(),
            vec![units.clone()],
            vec![q.clone(), qd.clone()],
            Shape::Vector(n),
            "Cqd",
            Vec::new(),
            cqd,
        );
        budget.check(cx, "coriolis_vector")?;
        let c = coriolis_matrix(cx, lg, low);
        k.push(
            "coriolis_matrix",
            "Coriolis matrix `C(q, qd)` from the Christoffel symbols of `M` (`Mdot - 2C` is skew-symmetric).".into(),
            vec![format!("Returns `C` ({n} x {n}), `C[k][j] = sum_i c_ijk qd_i`.")],
            vec![q.clone(), qd.clone()],
            Shape::Matrix(n, n),
            "C",
            Vec::new(),
            c,
        );
        budget.check(cx, "coriolis_matrix")?;
    }
    if o.asks(Dynamics::Christoffel) {
        progress("christoffel");
        let ch = lg.christoffel(cx, low);
        k.push(
            "christoffel",
            "Christoffel symbols of the first kind `c_ijk = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)`.".into(),
            vec![format!(
                "Returns `c` ({n} x {}) with `c[i][j * {n} + k] = c_ijk`.",
                n * n
            )],
            vec![q.clone()],
            Shape::Matrix(n, n * n),
            "c",
            Vec::new(),
            ch.iter().flat_map(|a| a.iter().flatten().copied()).collect(),
        );
        budget.check(cx, "christoffel")?;
    }
    if o.asks(Dynamics::InverseDynamics) {
        progress("inverse_dynamics");
        let tau = inverse_dynamics(cx, low, &et);
        k.push(
            "inverse_dynamics",
            "Inverse dynamics: the generalized force `Q = M(q) qdd + C(q, qd) qd + G(q) + dR/dqd` that produces `qdd`.".into(),
            vec![
                units.clone(),
                format!("With inputs, this is the force `B(q) u` must supply. `dR/dqd` is the dissipative force of the Rayleigh function `R` (zero without one)."),
            ],
            vec![q.clone(), qd.clone(), qdd.clone()],
            Shape::Vector(n),
            "Q",
            Vec::new(),
            tau,
        );
        budget.check(cx, "inverse_dynamics")?;
        progress("euler_lagrange_residual");
        let r = et.residual(cx, low, &force);
        k.push(
            "euler_lagrange_residual",
            format!("Euler-Lagrange residual `d/dt dT/dqd - dT/dq + dV/dq + dR/dqd - Q` with {force_doc}, formed from `T` directly."),
            vec![
                "Zero along every motion of the system: a check of the other kernels, which are formed from `M` and its Christoffel symbols.".into(),
                units.clone(),
            ],
            vec![q.clone(), qd.clone(), qdd.clone(), force_arg.clone()],
            Shape::Vector(n),
            "r",
            Vec::new(),
            r,
        );
        budget.check(cx, "euler_lagrange_residual")?;
    }
    if o.asks(Dynamics::ForwardDynamics) {
        progress("forward_dynamics");
        let cqd = lg.coriolis_vector(cx, low);
        let mut first = Vec::new();
        let mut dsym = vec![vec![cx.zero(); n]; n];
        for i in 0..n {
            for j in i..n {
                let s = cx.internal_symbol(&format!("d{i}_{j}"));
                first.push((s, lg.full_d()[i][j]));
                dsym[i][j] = cx.sym_expr(s);
                dsym[j][i] = dsym[i][j];
            }
        }
        let mut b = Vec::with_capacity(n);
        for i in 0..n {
            let s = cx.internal_symbol(&format!("b{i}"));
            let rest = cx.sum(&[cqd[i], lg.gravity[i], et.dissipation[i]]);
            let e = cx.sub(force[i], rest);
            first.push((s, e));
            b.push(cx.sym_expr(s));
        }
        let mut stages = vec![Stage { bindings: first }];
        let x = crate::mechanics::ldlt::factor(cx, &mut stages, &dsym).solve(cx, &mut stages, &b, "");
        k.push(
            "forward_dynamics",
            format!("Forward dynamics `qdd = M^-1 (Q - C qd - G - dR/dqd)` with {force_doc}, by an unrolled LDL^T solve."),
            vec![
                units.clone(),
                "Defined where `M(q)` is positive definite; where it is singular a pivot is zero and the result is not finite (no panic: IEEE infinities and NaN propagate).".into(),
            ],
            vec![q.clone(), qd.clone(), force_arg.clone()],
            Shape::Vector(n),
            "qdd",
            stages,
            x,
        );
        budget.check(cx, "forward_dynamics")?;
    }
    if let Some(b) = &et.input_map {
        progress("input_map");
        let m = b.first().map_or(0, Vec::len);
        k.push(
            "input_map",
            "Input map `B(q)`: the generalized force of the inputs is `B(q) u`.".into(),
            vec![format!(
                "Returns `B` ({n} x {m}); column k is the force per unit of input k."
            )],
            vec![q.clone()],
            Shape::Matrix(n, m),
            "B",
            Vec::new(),
            b.iter().flatten().copied().collect(),
        );
    }
    if o.asks(Dynamics::Energy) {
        progress("energy");
        k.push(
            "kinetic_energy",
            "Kinetic energy `T(q, qd)` (J), as written in the model file.".into(),
            Vec::new(),
            vec![q.clone(), qd.clone()],
            Shape::Scalar,
            "T",
            Vec::new(),
            vec![et.kinetic],
        );
        k.push(
            "potential_energy",
            "Potential energy `V(q)` (J), as written in the model file.".into(),
            Vec::new(),
            vec![q.clone()],
            Shape::Scalar,
            "V",
            Vec::new(),
            vec![lg.potential],
        );
        if low.model.energies.as_ref().is_some_and(|e| e.dissipation.is_some()) {
            k.push(
                "dissipation_function",
                "Rayleigh dissipation function `R(q, qd)` (W), as written in the model file.".into(),
                vec!["For `R` quadratic in `qd` the system loses energy at the rate `2R` (`qd . dR/dqd = 2R`).".into()],
                vec![q, qd],
                Shape::Scalar,
                "R",
                Vec::new(),
                vec![et.rayleigh],
            );
        }
        budget.check(cx, "energy")?;
    }
    for (asked, matrix) in [
        (o.asks(Dynamics::MassCoriolisGravity), false),
        (o.asks(Dynamics::MassCoriolisMatrixGravity), true),
    ] {
        if !asked {
            continue;
        }
        let name = super::dynamics::mcg_name(matrix);
        progress(name);
        let mut exprs: Vec<Id> = lg.full_d().iter().flatten().copied().collect();
        if matrix {
            exprs.extend(coriolis_matrix(cx, lg, low));
        } else {
            exprs.extend(lg.coriolis_vector(cx, low));
        }
        exprs.extend(lg.gravity.iter().copied());
        k.push(
            name,
            super::dynamics::mcg_summary("M", matrix),
            vec![
                super::dynamics::mcg_parts_doc(n, "m", "SI units", "generalized forces", matrix),
                units.clone(),
            ],
            vec![set.q.clone(), set.qd.clone()],
            super::dynamics::mcg_shape(n, "M", matrix),
            if matrix { "MCG" } else { "MCqdG" },
            Vec::new(),
            exprs,
        );
        budget.check(cx, name)?;
    }
    let tau = inverse_dynamics(cx, low, &et);
    let force = Force {
        arg: &force_arg,
        value: &force,
        doc: force_doc,
    };
    Ok(super::energy_derivatives::kernels(
        cx, low, &et, &tau, &force, set, budget, progress, out,
    )?)
}

/// Inverse dynamics `Q = M qdd + C qd + G + dR/dqd`.
fn inverse_dynamics(cx: &mut Ctx, low: &Lowering, et: &EnergyTerms) -> Vec<Id> {
    let lg = &et.lagrangian;
    let cqd = lg.coriolis_vector(cx, low);
    let acc: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
    (0..low.n())
        .map(|i| {
            let mut t: Vec<Id> = (0..low.n()).map(|j| cx.mul(lg.full_d()[i][j], acc[j])).collect();
            t.extend([cqd[i], lg.gravity[i], et.dissipation[i]]);
            cx.sum(&t)
        })
        .collect()
}

/// The Coriolis matrix from the Christoffel symbols of `M` or from the
/// split `1/2 (Mdot + A)`, whichever has the lower weighted cost after CSE
/// ([`crate::sym::OpCount::cost_in`]), as every formulation choice.
fn coriolis_matrix(cx: &mut Ctx, lg: &Lagrangian, low: &Lowering) -> Vec<Id> {
    let a: Vec<Id> = lg.coriolis_matrix_christoffel(cx, low).into_iter().flatten().collect();
    let b: Vec<Id> = lg.coriolis_matrix_split(cx, low).into_iter().flatten().collect();
    let count = |cx: &Ctx, v: &[Id]| crate::kernel::Staged::plain(v.to_vec()).op_count(cx).cost_in(cx);
    if count(cx, &b) < count(cx, &a) {
        b
    } else {
        a
    }
}
