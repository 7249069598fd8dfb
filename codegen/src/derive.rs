//! From a validated model to the list of kernels to generate: runs the
//! mechanics derivations and describes each requested output as a
//! [`Kernel`] (arguments, shape, expressions, documentation).

use crate::emit::kernel::{Arg, Kernel, Shape};
use crate::mechanics::dynamics::Dynamics;
use crate::mechanics::kinematics::{KinError, Kinematics};
use crate::mechanics::lower::{ident, Lowering};
use crate::sym::{Ctx, Id, SymId};
use model_dsl::{JointKind, Model};

/// Everything derived for one model.
pub struct Derived<'m> {
    pub cx: Ctx,
    pub low: Lowering<'m>,
    pub kernels: Vec<Kernel>,
}

#[derive(Debug, thiserror::Error)]
pub enum DeriveError {
    #[error(transparent)]
    Kinematics(#[from] KinError),
    #[error("{0}")]
    Unsupported(String),
}

fn coord_unit(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "rad",
        JointKind::Prismatic => "m",
        JointKind::Curvature => "1/m",
        JointKind::Generic => "SI",
    }
}

pub struct ArgSet {
    pub q: Arg,
    pub qd: Arg,
    pub qdd: Arg,
    pub params: Option<Arg>,
    pub coord_doc: String,
}

fn arg_set(cx: &Ctx, low: &Lowering) -> ArgSet {
    let model = low.model;
    let ind = model.independent_joints();
    let n = ind.len();
    let coords: Vec<String> = ind
        .iter()
        .zip(&low.q_names)
        .map(|(j, name)| {
            format!(
                "`{name}` ({}, {})",
                model.joints[j.0].name,
                coord_unit(model.joints[j.0].kind)
            )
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

fn with_params(mut args: Vec<Arg>, set: &ArgSet) -> Vec<Arg> {
    if let Some(p) = &set.params {
        args.push(p.clone());
    }
    args
}

/// Derive every output the model asks for.
pub fn derive(model: &Model) -> Result<Derived<'_>, DeriveError> {
    let mut cx = Ctx::new();
    let low = Lowering::new(&mut cx, model);
    let kin = Kinematics::derive(&mut cx, &low)?;
    let set = arg_set(&cx, &low);
    let n = low.n();
    let mut kernels = Vec::new();
    let outs = &model.outputs;
    for &f in &outs.fk {
        let fname = &model.frames[f.0].name;
        let t = kin.transform(&mut cx, f);
        kernels.push(Kernel {
            name: format!("fk_{}", ident(fname)),
            summary: format!("Forward kinematics of frame `{fname}`: its pose in the base frame."),
            doc: vec![
                "Returns the 4x4 homogeneous transform `T` (row-major, `T[row][col]`): rotation in `T[0..3][0..3]`, \
                 position (m) in `T[0..3][3]`, last row `[0, 0, 0, 1]`."
                    .into(),
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(vec![set.q.clone()], &set),
            shape: Shape::Matrix(4, 4),
            label: format!("T_{}", ident(fname)),
            stages: vec![],
            exprs: t.iter().flatten().copied().collect(),
        });
    }
    for &f in &outs.jacobian {
        let fname = &model.frames[f.0].name;
        let j = kin.geometric_jacobian(&mut cx, n, f);
        kernels.push(Kernel {
            name: format!("jacobian_{}", ident(fname)),
            summary: format!("Geometric Jacobian of frame `{fname}`'s origin, in the base frame."),
            doc: vec![
                format!(
                    "Returns `J` (6 x {n}, row-major): rows 0..3 map joint rates to the linear velocity of the \
                     frame origin (m/s), rows 3..6 to the angular velocity of the frame (rad/s), both in base-frame \
                     coordinates; column `k` belongs to `q[k]`."
                ),
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(vec![set.q.clone()], &set),
            shape: Shape::Matrix(6, n),
            label: format!("J_{}", ident(fname)),
            stages: vec![],
            exprs: j.iter().flatten().copied().collect(),
        });
    }
    for &f in &outs.static_force {
        let fname = &model.frames[f.0].name;
        let j = kin.geometric_jacobian(&mut cx, n, f);
        let w: Vec<SymId> = ["fx", "fy", "fz", "mx", "my", "mz"]
            .iter()
            .map(|s| cx.symbol(&format!("w_{s}")))
            .collect();
        let wid: Vec<Id> = w.iter().map(|&s| cx.sym_expr(s)).collect();
        let tau: Vec<Id> = (0..n)
            .map(|c| {
                let terms: Vec<Id> = (0..6).map(|r| cx.mul(j[r][c], wid[r])).collect();
                cx.sum(&terms)
            })
            .collect();
        kernels.push(Kernel {
            name: format!("static_force_{}", ident(fname)),
            summary: format!("Joint torques that balance a wrench applied at frame `{fname}`: `tau = J^T F`."),
            doc: vec![
                "`wrench` = `[fx, fy, fz, mx, my, mz]`: force (N) at the frame origin and moment (N m), both in \
                 base-frame coordinates. Returns `tau` (N m for revolute, N for prismatic coordinates)."
                    .into(),
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(
                vec![
                    set.q.clone(),
                    Arg::Array {
                        name: "wrench".into(),
                        doc: "wrench".into(),
                        syms: w,
                    },
                ],
                &set,
            ),
            shape: Shape::Vector(n),
            label: format!("tau_{}", ident(fname)),
            stages: vec![],
            exprs: tau,
        });
    }
    let wants_dynamics = outs.mass_matrix
        || outs.coriolis
        || outs.christoffel
        || outs.gravity
        || outs.inverse_dynamics
        || outs.forward_dynamics
        || outs.energy;
    if wants_dynamics {
        let dynamics = Dynamics::derive(&mut cx, &low, &kin);
        dynamics.kernels(&mut cx, &low, &set, &mut kernels);
    }
    Ok(Derived { cx, low, kernels })
}

impl ArgSet {
    pub fn with_params(&self, args: Vec<Arg>) -> Vec<Arg> {
        with_params(args, self)
    }
}
