//! Identification kernels: `regressor` (`tau = Y pi`),
//! `standard_parameters`, `base_regressor`, `base_parameters`,
//! `energy_regressor` and `energy_base_regressor`, with
//! their docs (see [`crate::mechanics::regressor`]).

use super::ArgSet;
use crate::kernel::{Arg, Kernel, Shape, Staged};
use crate::mechanics::body::ExtraDynamics;
use crate::mechanics::dynamics::DynamicsTerms;
use crate::mechanics::energy_regressor::energy_regressor;
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::limits::{Budget, LimitHit};
use crate::mechanics::lower::Lowering;
use crate::mechanics::regressor::Regressor;
use crate::mechanics::tree::Tree;
use crate::sym::{Ctx, Id};
use model_dsl::Dynamics;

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
    if !low.model.outputs.asks(Dynamics::Regressor) {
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
        doc: vec![base_doc.clone()],
        args: set.with_params(vec![pi_arg]),
        shape: Shape::Vector(nb),
        label: "pib".into(),
        stages: vec![],
        exprs: r.regroup.clone(),
        forms: vec![],
    });
    progress("energy_regressor");
    let ye = energy_regressor(cx, low, kin, &tree, &r);
    let base_cols: Vec<Id> = r.base.iter().map(|&j| ye.values[j]).collect();
    let energy_doc = "Per body (origin velocity `v`, angular velocity `w`, both in the frame's axes; world pose `(R, p)`; gravity `g`): `T = 1/2 m v.v + h.(v x w) + 1/2 w^T I_o w` and `V = -g.(m p + R h)`, linear in `m`, `h = m c`, `I_o`; a rotor inertia adds `1/2 J qd^2`; friction stores no energy (its columns are zero). `v` and `w` come from one velocity pass over the frames (Gautier and Khalil 1988).";
    out.push(Kernel {
        name: "energy_regressor".into(),
        summary: "Energy regressor `Y_e(q, qd)`: the total energy is `T + V = Y_e pi` in the standard parameters of `regressor`.".into(),
        doc: vec![
            format!("Returns `Y_e` (1 x {np}): column `j` is the energy (J) per unit of parameter `j`, in the order of `regressor`."),
            energy_doc.into(),
            "For energy-based identification (`H(t_2) - H(t_1)` is the work of the joint torques less the friction losses), which needs no accelerations.".into(),
            set.q_doc(),
        ],
        args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
        shape: Shape::Matrix(1, np),
        label: "Ye".into(),
        stages: ye.stages.clone(),
        exprs: ye.values.clone(),
        forms: vec![],
    });
    budget.check(cx, "energy_regressor")?;
    out.push(Kernel {
        name: "energy_base_regressor".into(),
        summary: "Energy regressor in the base parameters: `T + V = Y_eb base_parameters(pi) + H_0`, `H_0` a constant.".into(),
        doc: vec![
            format!("Returns `Y_eb` (1 x {nb}): the columns of `energy_regressor` that belong to the base parameters."),
            "The constant `H_0` does not depend on the state, so energy differences between states are `Y_eb pi_b` differences: a dependency among the columns of `Y` (which defines the base parameters) is one among the columns of `Y_e` up to a constant, since a Lagrangian whose Euler-Lagrange equations vanish identically has no kinetic part and a constant potential.".into(),
            base_doc.clone(),
            set.q_doc(),
        ],
        args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
        shape: Shape::Matrix(1, nb),
        label: "Yeb".into(),
        stages: ye.stages,
        exprs: base_cols,
        forms: vec![],
    });
    budget.check(cx, "energy_base_regressor")?;
    Ok(())
}
