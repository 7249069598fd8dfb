//! Robots as published: URDFs of the `example-robot-data` package
//! (`tests/published_urdf/`, unedited; sources and licences in its
//! README), imported as `modelc import` does, derived, and checked against
//! the nalgebra references of `tests/src` on a model built here from the
//! URDF by a reader of this test (roxmltree only: no model-dsl converter,
//! no symbolic engine).
//!
//! The subset covers what published files hold and the shipped URDFs did
//! not: a robot name with a leading digit and continuous joints (the
//! double pendulum, `2dof_planar`); a `-` in a joint name, a link called
//! `base` below the root and chains of fixed joints (UR5); `.` in joint
//! names and a tree of four fingers (Allegro hand, 16 coordinates, the
//! largest tree here); a mimic joint and prismatic joints (Panda's
//! fingers); `<mimic>` tags in fixed joints (Talos's left arm); `/` and
//! `__` in joint names (Iris quadrotor). The whole package runs against
//! Pinocchio in `bench/robots/run.sh` (outside CI).
//!
//! The reference model keeps every movable URDF joint as a coordinate
//! (mimic joints too); its results are reduced to the imported model's
//! independent coordinates with the constant coupling matrix `E`
//! (`q_ref = E q + c`): `J E`, `E^T M E`, `E^T G`, `E^T C(q_ref, E qd) E qd`,
//! `E^T tau(q_ref, E qd, E qdd)`. Kernels outside FK, Jacobians, `M`,
//! `C qd`, `G` and `tau` are not asked for (the test runs in a few seconds
//! in debug). Bound: 1e-12 relative to max(|reference|, 1), as in
//! `urdf_models.rs`.

use super::kernel_eval::{eval, kernel, row_major};
use super::urdf_reading::{el, num, rpy, vec3};
use codegen::internal as generate;
use model_dsl::{Expr, Frame, FrameId, Inertia, Joint, JointId, JointKind, Model, Rotation, Transform};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use tests::sampling::{sample_q, Rng};
use tests::Drive;

const SAMPLES: usize = 6;
const REL: f64 = 1e-12;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("published_urdf")
}

fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= REL * w.abs().max(1.0),
            "{what}[{i}]: generated {g}, reference {w}"
        );
    }
}

// ---------------------------------------------------------------- an independent URDF reader

fn pose(translation: [Expr; 3], rotation: Rotation) -> Transform {
    Transform::Pose { translation, rotation }
}

/// The reference: every link a frame of its URDF name (the root at the
/// base), every joint a fixed frame `Trans(xyz) Rpy(rpy)` and the child
/// link's frame moving under it (revolute and continuous: about the unit
/// axis; prismatic: along it; fixed: not at all), the tree walked from the
/// root in any order; every movable joint, mimic or not, a coordinate of
/// its URDF name. Also returns each mimic joint's (leader, multiplier,
/// offset), by name.
#[allow(clippy::type_complexity)]
fn reference_model(path: &Path) -> (Model, HashMap<String, (String, f64, f64)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let robot = doc.root_element();
    let links: Vec<_> = robot.children().filter(|c| c.has_tag_name("link")).collect();
    let joints: Vec<_> = robot.children().filter(|c| c.has_tag_name("joint")).collect();
    let inertia_of = |link: &str| -> Option<Inertia> {
        let l = links.iter().find(|l| l.attribute("name") == Some(link))?;
        let i = el(*l, "inertial")?;
        let o = el(i, "origin");
        let xyz = vec3(o.and_then(|o| o.attribute("xyz")));
        let r = rpy(vec3(o.and_then(|o| o.attribute("rpy"))));
        let mass: f64 = el(i, "mass")?.attribute("value")?.trim().parse().unwrap();
        let t = el(i, "inertia")?;
        let g = |k: &str| -> f64 { t.attribute(k).unwrap().trim().parse().unwrap() };
        let tensor = Matrix3::new(
            g("ixx"),
            g("ixy"),
            g("ixz"),
            g("ixy"),
            g("iyy"),
            g("iyz"),
            g("ixz"),
            g("iyz"),
            g("izz"),
        );
        if mass == 0.0 && tensor.iter().all(|&x| x == 0.0) {
            return None;
        }
        let tl = r * tensor * r.transpose();
        Some(Inertia {
            mass: num(mass),
            com: xyz.map(num),
            inertia: [0, 1, 2].map(|a| [0, 1, 2].map(|b| num(tl[(a, b)]))),
        })
    };
    let child_of = |j: &roxmltree::Node| el(*j, "child").unwrap().attribute("link").unwrap().to_string();
    let root = links
        .iter()
        .map(|l| l.attribute("name").unwrap())
        .find(|n| !joints.iter().any(|j| child_of(j) == *n))
        .unwrap();
    let mut frames = vec![Frame {
        name: root.to_string(),
        parent: None,
        transform: pose([num(0.0), num(0.0), num(0.0)], Rotation::Identity),
        inertia: inertia_of(root),
        tool: false,
    }];
    let mut model_joints: Vec<Joint> = Vec::new();
    let mut mimics = HashMap::new();
    // breadth first from the root (any order does)
    let mut k = 0;
    while k < frames.len() {
        let parent = frames[k].name.clone();
        for j in joints
            .iter()
            .filter(|j| el(**j, "parent").unwrap().attribute("link") == Some(parent.as_str()))
        {
            let name = j.attribute("name").unwrap();
            let o = el(*j, "origin");
            let xyz = vec3(o.and_then(|o| o.attribute("xyz")));
            let r = vec3(o.and_then(|o| o.attribute("rpy")));
            frames.push(Frame {
                name: format!("{name} at rest"),
                parent: Some(FrameId(k)),
                transform: pose(
                    xyz.map(num),
                    Rotation::Rpy {
                        roll: num(r[0]),
                        pitch: num(r[1]),
                        yaw: num(r[2]),
                    },
                ),
                inertia: None,
                tool: false,
            });
            let kind = j.attribute("type").unwrap();
            let a = Vector3::from(vec3(Some(
                el(*j, "axis").and_then(|a| a.attribute("xyz")).unwrap_or("1 0 0"),
            )))
            .normalize();
            let mut coordinate = |kind: JointKind| {
                model_joints.push(Joint {
                    name: name.to_string(),
                    kind,
                    limits: None,
                    coupling: None,
                    viscous: None,
                    coulomb: None,
                    rotor_inertia: None,
                    urdf_name: None,
                });
                if let Some(m) = el(*j, "mimic") {
                    let f = |k: &str, d: f64| m.attribute(k).map_or(d, |v| v.trim().parse().unwrap());
                    mimics.insert(
                        name.to_string(),
                        (
                            m.attribute("joint").unwrap().to_string(),
                            f("multiplier", 1.0),
                            f("offset", 0.0),
                        ),
                    );
                }
                Expr::Joint(JointId(model_joints.len() - 1))
            };
            let transform = match kind {
                "revolute" | "continuous" => pose(
                    [num(0.0), num(0.0), num(0.0)],
                    Rotation::AxisAngle {
                        axis: [a.x, a.y, a.z],
                        angle: coordinate(JointKind::Revolute),
                    },
                ),
                "prismatic" => {
                    let q = coordinate(JointKind::Prismatic);
                    pose(
                        [0, 1, 2].map(|i| Expr::Mul(Box::new(num(a[i])), Box::new(q.clone()))),
                        Rotation::Identity,
                    )
                }
                "fixed" => pose([num(0.0), num(0.0), num(0.0)], Rotation::Identity),
                other => panic!("this reader takes no `{other}` joint"),
            };
            let child = child_of(j);
            frames.push(Frame {
                inertia: inertia_of(&child),
                name: child,
                parent: Some(FrameId(frames.len() - 1)),
                transform,
                tool: false,
            });
        }
        k += 1;
    }
    assert_eq!(frames.len(), links.len() + joints.len(), "every link reached");
    let model = Model {
        name: "reference".into(),
        module: "reference".into(),
        description: String::new(),
        path: path.display().to_string(),
        units: model_dsl::Units {
            length: model_dsl::LengthUnit::M,
            angle: model_dsl::AngleUnit::Rad,
        },
        params: Vec::new(),
        joints: model_joints,
        frames,
        gravity: [num(0.0), num(0.0), num(-9.81)],
        outputs: model_dsl::Outputs::default(),
        precisions: vec![model_dsl::Precision::F64],
        trig: Default::default(),
        energies: None,
        tendons: Vec::new(),
        spans: Default::default(),
    };
    (model, mimics)
}

// ---------------------------------------------------------------- the comparison

struct Case {
    file: &'static str,
    /// independent coordinates of the import
    n: usize,
    /// leaf frames (FK and Jacobian outputs) of the import
    leaves: usize,
}

fn check(case: &Case) {
    let path = dir().join(case.file);
    // what `modelc import` prints, read back as a model file
    let text = model_dsl::read_model_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut m = model_dsl::load_str(&format!("{}.toml", case.file), &text).unwrap_or_else(|e| panic!("{e}"));
    use model_dsl::Dynamics as D;
    let o = &mut m.outputs;
    assert!(
        [D::MassMatrix, D::Gravity, D::InverseDynamics]
            .into_iter()
            .all(|d| o.asks(d)),
        "{}: the import asks for dynamics",
        case.file
    );
    o.dynamics = [D::MassMatrix, D::Coriolis, D::Gravity, D::InverseDynamics]
        .into_iter()
        .collect();
    let ind = m.independent_joints();
    assert_eq!((ind.len(), m.outputs.fk.len()), (case.n, case.leaves), "{}", case.file);
    let d = generate::derive_model(&m, &m.path).unwrap_or_else(|e| panic!("{}: {e}", case.file));

    let (reference, mimics) = reference_model(&path);
    let nr = reference.joints.len();
    let by_name: HashMap<&str, usize> = reference
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    // E and c: q_ref = E q + c
    let urdf_name = |j: JointId| {
        m.joints[j.0]
            .urdf_name
            .clone()
            .unwrap_or_else(|| m.joints[j.0].name.clone())
    };
    let mut e = DMatrix::zeros(nr, case.n);
    let mut c = DVector::zeros(nr);
    fn row(
        name: &str,
        ind: &HashMap<String, usize>,
        mimics: &HashMap<String, (String, f64, f64)>,
        n: usize,
    ) -> (DVector<f64>, f64) {
        if let Some(&k) = ind.get(name) {
            return (DVector::from_fn(n, |i, _| if i == k { 1.0 } else { 0.0 }), 0.0);
        }
        let (leader, mult, off) = &mimics[name];
        let (r, c) = row(leader, ind, mimics, n);
        (r * *mult, mult * c + off)
    }
    let ind_names: HashMap<String, usize> = ind.iter().enumerate().map(|(k, &j)| (urdf_name(j), k)).collect();
    for (name, &r) in &by_name {
        let (er, cr) = row(name, &ind_names, &mimics, case.n);
        e.set_row(r, &er.transpose());
        c[r] = cr;
    }
    for name in ind_names.keys() {
        assert!(
            by_name.contains_key(name.as_str()),
            "{}: `{name}` not in the reference",
            case.file
        );
    }
    let et = e.transpose();

    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..SAMPLES {
        let q = sample_q(&m, &mut rng);
        let qd = DVector::from_fn(case.n, |_, _| rng.range(-2.0, 2.0));
        let qdd = DVector::from_fn(case.n, |_, _| rng.range(-2.0, 2.0));
        let (qr, qdr, qddr) = (&e * &q + &c, &e * &qd, &e * &qdd);
        let args = [("q", &q), ("qd", &qd), ("qdd", &qdd)];
        let at = format!("{} at q = {:?}", case.file, q.as_slice());
        for &f in &m.outputs.fk {
            let frame = &m.frames[f.0].name;
            // the import names a link `base` below the root `urdf_base`
            let link = if frame == "urdf_base" { "base" } else { frame.as_str() };
            let rf = reference
                .frame_by_name(link)
                .unwrap_or_else(|| panic!("no link `{link}`"));
            let id = model_dsl::names::frame_ident(frame);
            let t = tests::fk(&reference, &qr, rf).unwrap();
            let want: Vec<f64> = (0..4).flat_map(|r| (0..4).map(move |c| t[(r, c)])).collect();
            let fk = format!("fk_{id}");
            assert_close(&format!("{fk} {at}"), &eval(&d, kernel(&d, &fk), &args), &want);
            let j = tests::geometric_jacobian(&reference, &qr, rf).unwrap() * &e;
            let jac = format!("jacobian_{id}");
            assert_close(
                &format!("{jac} {at}"),
                &eval(&d, kernel(&d, &jac), &args),
                &row_major(&j),
            );
        }
        let mm = &et * tests::crba(&reference, &qr, Drive::Excluded).unwrap() * &e;
        assert_close(
            &format!("mass_matrix {at}"),
            &eval(&d, kernel(&d, "mass_matrix"), &args),
            &row_major(&mm),
        );
        let g = &et * tests::gravity(&reference, &qr).unwrap();
        assert_close(
            &format!("gravity {at}"),
            &eval(&d, kernel(&d, "gravity"), &args),
            g.as_slice(),
        );
        let cv = &et * tests::coriolis_vector(&reference, &qr, &qdr).unwrap();
        assert_close(
            &format!("coriolis_vector {at}"),
            &eval(&d, kernel(&d, "coriolis_vector"), &args),
            cv.as_slice(),
        );
        let tau = &et * tests::rnea(&reference, &qr, &qdr, &qddr, true, Drive::Excluded).unwrap();
        assert_close(
            &format!("inverse_dynamics {at}"),
            &eval(&d, kernel(&d, "inverse_dynamics"), &args),
            tau.as_slice(),
        );
    }
}

#[test]
fn double_pendulum_continuous() {
    check(&Case {
        file: "double_pendulum_continuous.urdf",
        n: 2,
        leaves: 1,
    });
}

#[test]
fn ur5() {
    check(&Case {
        file: "ur5_robot.urdf",
        n: 6,
        leaves: 3,
    });
}

#[test]
fn allegro_right_hand() {
    check(&Case {
        file: "allegro_right_hand.urdf",
        n: 16,
        leaves: 4,
    });
}

#[test]
fn panda_with_its_mimic_finger() {
    check(&Case {
        file: "panda.urdf",
        n: 8,
        leaves: 3,
    });
}

#[test]
fn talos_left_arm_with_mimic_tags_in_fixed_joints() {
    check(&Case {
        file: "talos_left_arm.urdf",
        n: 7,
        leaves: 5,
    });
}

#[test]
fn iris_quadrotor() {
    check(&Case {
        file: "iris.urdf",
        n: 4,
        leaves: 5,
    });
}
