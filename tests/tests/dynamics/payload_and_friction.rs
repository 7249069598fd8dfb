//! Optional dynamics terms from the model file, against the independent
//! nalgebra reference: a payload mass at a tool frame given as a runtime
//! parameter (a field of `Params`), Coulomb and viscous joint friction and
//! rotor inertia. Spatial (3-D) arm with a non-planar axis so that every
//! term of the Newton-Euler pass is exercised.

use codegen::internal as generate;
use codegen::internal::{Arg, Kernel};
use model_dsl::Model;
use nalgebra::DVector;
use tests::sampling::Rng;
use tests::Drive;

const MODEL: &str = r#"
[model]
name = "payload_arm"
units = { length = "m", angle = "deg" }
gravity = [0, 0, -9.81]

[params]
payload = { value = "0.5 kg", quantity = "mass", runtime = true, doc = "payload mass at the tool point" }

[joints]
q1 = { kind = "revolute", viscous = 0.2, coulomb = 0.7, rotor_inertia = 0.01 }
q2 = { kind = "revolute", coulomb = 0.3 }
q3 = { kind = "prismatic", viscous = 1.5, coulomb = 2.0 }

[[chain]]
name = "arm"
parent = "base"
convention = "modified"
rows = [
  { frame = "l1", theta = "q1", d = 0.3, a = 0,   alpha = 0 },
  { frame = "l2", theta = "q2", d = 0,   a = 0.1, alpha = 90 },
  { frame = "l3", theta = 0,    d = "q3", a = 0.05, alpha = -90 },
]

[[frame]]
name = "tool"
parent = "l3"
translation = [0.02, 0, 0.12]

[inertia]
l1 = { mass = 2.0, com = [0, 0.01, -0.1], ixx = 0.02, iyy = 0.03, izz = 0.015 }
l2 = { mass = 1.2, com = [0.1, 0, 0.02],  ixx = 0.004, iyy = 0.01, izz = 0.011 }
l3 = { mass = 0.6, com = [0, 0, 0.05],    ixx = 0.002, iyy = 0.002, izz = 0.0006 }
tool = { mass = "payload", com = [0, 0, 0], ixx = 0, iyy = 0, izz = 0 }

[outputs]
fk = ["tool"]
dynamics = "all"
"#;

fn eval(cx: &codegen::sym::Ctx, k: &Kernel, payload: f64, args: &[(&str, &DVector<f64>)]) -> Vec<f64> {
    let mut env = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { name, syms, .. } => {
                let v = args.iter().find(|x| x.0 == name).unwrap().1;
                env.extend(syms.iter().copied().zip(v.iter().copied()));
            }
            Arg::Params { fields } => {
                assert_eq!(fields.len(), 1);
                assert_eq!(fields[0].0, "payload");
                env.push((fields[0].1, payload));
            }
        }
    }
    k.eval(cx, &|s| env.iter().find(|e| e.0 == s).map(|e| e.1).unwrap_or(f64::NAN))
}

fn with_payload(m: &Model, v: f64) -> Model {
    let mut m = m.clone();
    m.params.iter_mut().find(|p| p.name == "payload").unwrap().value = v;
    m
}

#[test]
fn payload_and_friction_match_the_reference() {
    let model = model_dsl::load_str("payload_arm.toml", MODEL).unwrap();
    let d = generate::derive_model(&model, "payload_arm.toml").unwrap();
    let find = |name: &str| d.kernels.iter().find(|k| k.name == name).unwrap();
    let mut rng = Rng(0x853c_49e6_748f_ea9b);
    let unloaded = with_payload(&model, 0.0);
    for payload in [0.0, 0.5, 2.5] {
        let reference = with_payload(&model, payload);
        for s in 0..60 {
            let q = DVector::from_fn(3, |_, _| rng.range(-2.0, 2.0));
            let mut qd = DVector::from_fn(3, |_, _| rng.range(-2.0, 2.0));
            // exactly zero velocities: sign(0) = 0, no Coulomb torque
            if s % 5 == 0 {
                qd[s % 3] = 0.0;
            }
            let qdd = DVector::from_fn(3, |_, _| rng.range(-2.0, 2.0));
            let args = [("q", &q), ("qd", &qd), ("qdd", &qdd)];
            let tau = eval(&d.cx, find("inverse_dynamics"), payload, &args);
            let want = tests::rnea(&reference, &q, &qd, &qdd, true, Drive::Included).unwrap();
            let dm = eval(&d.cx, find("mass_matrix"), payload, &args);
            let dref = tests::crba(&reference, &q, Drive::Included).unwrap();
            let scale = want.amax().max(1.0);
            // what the comparisons must be able to see: the drive terms
            // (rotor inertia, viscous and Coulomb friction) and the payload
            // are many orders of magnitude above the tolerances below
            let bare = tests::rnea(&reference, &q, &qd, &qdd, true, Drive::Excluded).unwrap();
            assert!((&want - &bare).amax() > 1e6 * 1e-10 * scale, "drive terms at qd = {qd}");
            if payload > 0.0 {
                let d0 = tests::crba(&unloaded, &q, Drive::Included).unwrap();
                assert!(
                    (&dref - &d0).amax() > 1e6 * 1e-12 * dref.amax().max(1.0),
                    "payload {payload}"
                );
            }
            for i in 0..3 {
                assert!(
                    (tau[i] - want[i]).abs() <= 1e-10 * scale,
                    "payload {payload}: tau[{i}] {} vs reference {}",
                    tau[i],
                    want[i]
                );
                for j in 0..3 {
                    assert!((dm[3 * i + j] - dref[(i, j)]).abs() <= 1e-12 * dref.amax().max(1.0));
                }
            }
            // forward dynamics inverts the reference inverse dynamics
            let tau_v = DVector::from_column_slice(&want.as_slice()[..3]);
            let fd = eval(
                &d.cx,
                find("forward_dynamics"),
                payload,
                &[("q", &q), ("qd", &qd), ("tau", &tau_v)],
            );
            for i in 0..3 {
                assert!(
                    (fd[i] - qdd[i]).abs() <= 1e-9 * qdd.amax().max(1.0),
                    "fd[{i}] {} vs {}",
                    fd[i],
                    qdd[i]
                );
            }
        }
    }
}

#[test]
fn payload_is_a_params_field_of_the_generated_code() {
    let out = generate::generate_model(std::path::Path::new("payload_arm.toml"), MODEL).unwrap();
    assert!(
        out.rust.contains("pub payload: f64"),
        "f64 Params has the payload field"
    );
    assert!(
        out.rust.contains("pub payload: f32"),
        "f32 Params has the payload field"
    );
    // Coulomb friction is emitted as a panic-free sign expression
    assert!(out.rust.contains("} else if"), "sign(qd) branch present");
}
