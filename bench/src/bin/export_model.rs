//! Prints a rigid model as a joint tree in JSON, for the optional baselines
//! of `bench/baselines/` (Pinocchio and CasADi build the same robot from it).
//!
//! ```sh
//! cargo run -p bench --release --bin export_model -- models/puma560.toml
//! ```
//!
//! The tree is the folded node list of the numeric baseline
//! ([`bench::numeric::NumericRobot::tree_joints`]): one revolute joint per
//! moving frame, about `axis_sign * z` of its own frame, placed in its
//! parent's frame (`rotation` row-major, `translation` in m), each with one
//! body (mass in kg, centre of mass in m and inertia about it in kg m^2, in
//! the joint frame). Also: the coordinates (names, limits in rad), the
//! rotor inertia, viscous and Coulomb friction per coordinate, gravity, and
//! each frame the model lists for forward kinematics or a Jacobian, with the
//! names of the generated kernels. Exit 2 when the model cannot be
//! exported (couplings, pose or prismatic joints, soft segments).
//!
//! Models imported from a URDF (pose joints) do not come through here: for
//! them the baselines' harness builds Pinocchio's model from the URDF file
//! itself, with Pinocchio's URDF parser (`bench/baselines/urdf_models.py`).
//!
//! Numbers of the placements and bodies below 1e-14 in magnitude are
//! written as 0: they are the rounding residue of `cos(pi/2)` and the like
//! in the folding (the generator folds those exactly), and a 6e-17 left in
//! would make the other libraries multiply by it.

use bench::numeric::{NumericRobot, TreeFrame, Unsupported};
use model_dsl::Model;
use serde_json::{json, Value};

/// `x`, or 0 when it is rounding residue (see the module docs).
fn snap(x: f64) -> f64 {
    if x.abs() < 1e-14 {
        0.0
    } else {
        x
    }
}

fn snap3(v: &[f64; 3]) -> [f64; 3] {
    v.map(snap)
}

fn snap33(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    m.map(|r| r.map(snap))
}

fn frame_json(name: &str, f: &TreeFrame) -> Value {
    json!({
        "name": name,
        "joint": f.joint.map_or(-1, |j| j as i64),
        "rotation": snap33(&f.rotation),
        "translation": snap3(&f.translation),
        "fk_kernel": format!("fk_{name}"),
        "jacobian_kernel": format!("jacobian_{name}"),
    })
}

fn export<const N: usize, const B: usize>(model: &Model) -> Result<Value, Unsupported> {
    let robot = NumericRobot::<f64, N, B>::from_model(model)?;
    let joints = robot.tree_joints()?;
    let drive = robot.tree_drive();
    let ind = model.independent_joints();
    let coords: Vec<Value> = ind
        .iter()
        .map(|j| {
            let joint = &model.joints[j.0];
            let (lo, hi) = joint.limits.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            json!({ "name": joint.name, "lower": lo, "upper": hi })
        })
        .collect();
    let mut frames = Vec::new();
    for &f in &model.outputs.fk {
        let name = &model.frames[f.0].name;
        if !model.outputs.jacobian.contains(&f) {
            continue;
        }
        frames.push(frame_json(name, &robot.tree_frame(name)?));
    }
    let joints_json: Vec<Value> = joints
        .iter()
        .map(|j| {
            json!({
                "parent": j.parent.map_or(-1, |p| p as i64),
                "q_index": j.q_index,
                "axis_sign": j.axis_sign,
                "rotation": snap33(&j.rotation),
                "translation": snap3(&j.translation),
                "mass": j.mass,
                "com": snap3(&j.com),
                "inertia": snap33(&j.inertia),
            })
        })
        .collect();
    let o = &model.outputs;
    Ok(json!({
        "model": model.module,
        "n": N,
        "coordinates": coords,
        "gravity": drive.gravity,
        "rotor_inertia": drive.rotor_inertia,
        "viscous": drive.viscous,
        "coulomb": drive.coulomb,
        "joints": joints_json,
        "frames": frames,
        "kernels": {
            "mass_matrix": o.asks(model_dsl::Dynamics::MassMatrix),
            "coriolis": o.asks(model_dsl::Dynamics::Coriolis),
            "gravity": o.asks(model_dsl::Dynamics::Gravity),
            "inverse_dynamics": o.asks(model_dsl::Dynamics::InverseDynamics),
            "forward_dynamics": o.asks(model_dsl::Dynamics::ForwardDynamics),
            "inverse_dynamics_derivatives": o.asks(model_dsl::Dynamics::InverseDynamicsDerivatives),
            "forward_dynamics_derivatives": o.asks(model_dsl::Dynamics::ForwardDynamicsDerivatives),
        },
    }))
}

/// `export::<N, B>` for the (coordinates, moving nodes) pairs of small serial and tree models.
fn dispatch(model: &Model, n: usize, b: usize) -> Result<Value, Unsupported> {
    macro_rules! pairs {
        ($(($nn:literal, $bb:literal)),*) => {
            match (n, b) {
                $(($nn, $bb) => export::<$nn, $bb>(model),)*
                _ => Err(Unsupported(format!("{n} coordinates and {b} moving frames: add the pair to `dispatch`"))),
            }
        };
    }
    pairs!(
        (1, 1),
        (2, 2),
        (3, 3),
        (4, 4),
        (5, 5),
        (6, 6),
        (7, 7),
        (7, 8),
        (8, 8),
        (9, 9),
        (10, 10)
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path] = args.as_slice() else {
        eprintln!("usage: export_model <model.toml>");
        std::process::exit(64);
    };
    let model = match model_dsl::load_file(std::path::Path::new(path)) {
        Ok(m) => m,
        Err(d) => {
            eprintln!("{d}");
            std::process::exit(2);
        }
    };
    let n = model.independent_joints().len();
    let b = bench::numeric::node_count(&model);
    match dispatch(&model, n, b) {
        Ok(v) => println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default()),
        Err(e) => {
            eprintln!("{path}: cannot export: {e}");
            std::process::exit(2);
        }
    }
}
