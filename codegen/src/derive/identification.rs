//! Identification kernels: `regressor` (`tau = Y pi`),
//! `standard_parameters`, `base_regressor` and `base_parameters`, with
//! their docs (see [`crate::mechanics::regressor`]).

use super::ArgSet;
use crate::kernel::{Arg, Kernel, Shape, Staged};
use crate::mechanics::body::ExtraDynamics;
use crate::mechanics::dynamics::DynamicsTerms;
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::Lowering;
use crate::mechanics::regressor::Regressor;
use crate::mechanics::tree::Tree;
use crate::sym::Ctx;

/// Append the identification kernels, if the model asks for them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn kernels(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    extra: &ExtraDynamics,
    dy: &DynamicsTerms,
    set: &ArgSet,
    budget: &Budget,
    progress: &mut dyn FnMut(&str),
    out: &mut Vec<Kernel>,
) -> Result<(), LimitHit> {
    if !low.model.outputs.regressor {
        return Ok(());
    }
    progress("regressor");
    let n = dy.n;
    let tree = Tree::new(cx, low, kin, extra);
    let r = Regressor::derive(cx, low, &tree, dy);
    let np = r.params.len();
    let nb = r.base.len();
    let list: Vec<String> = r.names.iter().enumerate().map(|(j, s)| format!("{j}: {s}")).collect();
    let order = format!(
        "The {np} standard parameters, in order (inertia about the frame origin, in the frame's axes; kg, kg m, kg m^2, and the drive coefficients' units): {}.",
        list.join("; ")
    );
    let base_list: Vec<String> = r.base.iter().map(|&j| format!("{j} ({})", r.names[j])).collect();
    let base_doc = format!(
        "The {nb} base parameters are the standard parameters {} each plus the combination of the others that the regressor cannot tell apart from it (see `base_parameters`). Found by a QR decomposition with column pivoting of the regressor stacked at random states (Gautier 1991).",
        base_list.join(", ")
    );
    let pi_arg = Arg::Array {
        name: "pi".into(),
        doc: "standard inertial and drive parameters (see `regressor`)".into(),
        syms: r.params.clone(),
    };
    let Staged { stages, values } = r.y.clone();
    out.push(Kernel {
        name: "regressor".into(),
        summary: "Identification regressor `Y(q, qd, qdd)`: inverse dynamics is `tau = Y pi`.".into(),
        doc: vec![
            format!("Returns `Y` ({n} x {np}, row-major; column `j` is the torque per unit of parameter `j`). Coulomb friction's column is `sign(qd_k)` (`sign(0) = 0`)."),
            order.clone(),
            "Computed by forward-mode tangents, one per parameter, of a Newton-Euler pass in which the bodies' parameters are symbols.".into(),
            set.q_doc(),
        ],
        args: set.with_params(vec![set.q.clone(), set.qd.clone(), set.qdd.clone()]),
        shape: Shape::Matrix(n, np),
        label: "Y".into(),
        stages,
        exprs: values,
        forms: vec![],
    });
    budget.check(cx, "regressor")?;
    out.push(Kernel {
        name: "standard_parameters".into(),
        summary:
            "The model's standard parameters `pi`, so that `regressor(q, qd, qdd) pi = inverse_dynamics(q, qd, qdd)`."
                .into(),
        doc: vec![order],
        args: set.with_params(vec![]),
        shape: Shape::Vector(np),
        label: "pi".into(),
        stages: vec![],
        exprs: r.values.clone(),
        forms: vec![],
    });
    let Staged { stages, values } = r.y.clone();
    let by: Vec<_> = (0..n)
        .flat_map(|i| r.base.iter().map(move |&j| (i, j)))
        .map(|(i, j)| values[i * np + j])
        .collect();
    out.push(Kernel {
        name: "base_regressor".into(),
        summary: "Base-parameter regressor `Y_b(q, qd, qdd)`: `tau = Y_b base_parameters(pi)`, with full column rank."
            .into(),
        doc: vec![
            format!(
                "Returns `Y_b` ({n} x {nb}, row-major): the columns of `regressor` that belong to the base parameters."
            ),
            base_doc.clone(),
            set.q_doc(),
        ],
        args: set.with_params(vec![set.q.clone(), set.qd.clone(), set.qdd.clone()]),
        shape: Shape::Matrix(n, nb),
        label: "Yb".into(),
        stages,
        exprs: by,
        forms: vec![],
    });
    budget.check(cx, "base_regressor")?;
    out.push(Kernel {
        name: "base_parameters".into(),
        summary: "The base parameters `pi_b = pi_1 + K pi_2` of standard parameters `pi` (the regrouping `tau = Y pi = Y_b pi_b`).".into(),
        doc: vec![base_doc],
        args: set.with_params(vec![pi_arg]),
        shape: Shape::Vector(nb),
        label: "pib".into(),
        stages: vec![],
        exprs: r.regroup.clone(),
        forms: vec![],
    });
    Ok(())
}
