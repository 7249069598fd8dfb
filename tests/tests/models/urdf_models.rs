//! URDF input against independent references.
//!
//! - The URDFs of `models/urdf/` written for robots the project already
//!   models in DH form (the planar arm, the PUMA 560, finger 3 of the
//!   Barrett hand): every kernel derived from the URDF (FK and Jacobian of
//!   the tool, mass matrix, Coriolis vector, gravity, inverse dynamics)
//!   equals the nalgebra references of `tests/src` evaluated on the DH
//!   model at random states. (The DH models' own kernels equal the same
//!   references: `symbolic_vs_reference.rs`.)
//! - The published Kinova Gen3 7-DoF URDF: its kernels against the same
//!   references evaluated on a model built here from the URDF by a reader
//!   of this test (roxmltree and nalgebra only, not model-dsl's converter).
//!
//! Bound: 1e-12 relative to max(|reference|, 1). Both sides are f64
//! evaluations of the same mechanics by different algorithms (unrolled
//! symbolic kernels, recursive nalgebra); each entry takes O(100) roundings
//! of quantities of order 1 to 20 (kg m^2, N m), so they agree to ~1e-14;
//! the URDFs' decimal values differ from the DH models' sums by ~1e-17.

use super::kernel_eval::{eval, kernel, row_major};
use super::urdf_reading::{el, num, rpy, vec3};
use codegen::internal as generate;
use model_dsl::{Expr, Frame, Inertia, Joint, JointKind, Model, Rotation, Transform};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::path::{Path, PathBuf};
use tests::sampling::{sample_q, Rng};
use tests::Drive;

const SAMPLES: usize = 40;
const REL: f64 = 1e-12;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= REL * w.abs().max(1.0),
            "{what}[{i}]: from the URDF {g}, reference {w}"
        );
    }
}

fn frame(m: &Model, name: &str) -> model_dsl::FrameId {
    m.frame_by_name(name).unwrap_or_else(|| panic!("no frame `{name}`"))
}

/// The URDF model's kernels against references on `reference`, a model
/// whose coordinates `map[k]` are the URDF model's coordinate `k` (the
/// others drawn at random: they move other subtrees only).
fn compare(urdf_model: &Model, urdf_tool: &str, reference: &Model, ref_tool: &str, map: &[usize]) {
    let d = generate::derive_model(urdf_model, &urdf_model.path).unwrap();
    let n = urdf_model.independent_joints().len();
    assert_eq!(n, map.len());
    let nr = reference.independent_joints().len();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (fk, jac) = (format!("fk_{urdf_tool}"), format!("jacobian_{urdf_tool}"));
    for _ in 0..SAMPLES {
        let q = sample_q(urdf_model, &mut rng);
        let qd = DVector::from_fn(n, |_, _| rng.range(-2.0, 2.0));
        let qdd = DVector::from_fn(n, |_, _| rng.range(-2.0, 2.0));
        let mut qr = sample_q(reference, &mut rng);
        let mut qdr = DVector::from_fn(nr, |_, _| rng.range(-2.0, 2.0));
        let mut qddr = DVector::from_fn(nr, |_, _| rng.range(-2.0, 2.0));
        for (k, &r) in map.iter().enumerate() {
            qr[r] = q[k];
            qdr[r] = qd[k];
            qddr[r] = qdd[k];
        }
        let args = [("q", &q), ("qd", &qd), ("qdd", &qdd)];
        let at = format!("{} at q = {:?}", urdf_model.name, q.as_slice());
        let f = frame(reference, ref_tool);
        let t = tests::fk(reference, &qr, f).unwrap();
        let want: Vec<f64> = (0..4).flat_map(|r| (0..4).map(move |c| t[(r, c)])).collect();
        assert_close(&format!("{fk} {at}"), &eval(&d, kernel(&d, &fk), &args), &want);
        let j = tests::geometric_jacobian(reference, &qr, f).unwrap();
        let j = DMatrix::from_fn(6, n, |r, c| j[(r, map[c])]);
        assert_close(
            &format!("{jac} {at}"),
            &eval(&d, kernel(&d, &jac), &args),
            &row_major(&j),
        );
        let m = tests::crba(reference, &qr, Drive::Excluded).unwrap();
        let m = DMatrix::from_fn(n, n, |r, c| m[(map[r], map[c])]);
        assert_close(
            &format!("mass_matrix {at}"),
            &eval(&d, kernel(&d, "mass_matrix"), &args),
            &row_major(&m),
        );
        let pick = |v: DVector<f64>| -> Vec<f64> { map.iter().map(|&r| v[r]).collect() };
        let g = pick(tests::gravity(reference, &qr).unwrap());
        assert_close(&format!("gravity {at}"), &eval(&d, kernel(&d, "gravity"), &args), &g);
        let c = pick(tests::coriolis_vector(reference, &qr, &qdr).unwrap());
        assert_close(
            &format!("coriolis_vector {at}"),
            &eval(&d, kernel(&d, "coriolis_vector"), &args),
            &c,
        );
        let id = pick(tests::rnea(reference, &qr, &qdr, &qddr, true, Drive::Excluded).unwrap());
        assert_close(
            &format!("inverse_dynamics {at}"),
            &eval(&d, kernel(&d, "inverse_dynamics"), &args),
            &id,
        );
    }
}

fn load(rel: &str) -> Model {
    model_dsl::load_file(&root().join(rel)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn planar_arm_urdf_equals_its_dh_model() {
    // read through a model file's `urdf = "..."` key (with in-plane gravity)
    let urdf = load("models/urdf/planar_2link.toml");
    let dh = load("models/planar_2link.toml");
    compare(&urdf, "link2_tip", &dh, "link2", &[0, 1]);
}

#[test]
fn puma560_urdf_equals_its_dh_model() {
    let urdf = load("models/urdf/puma560.urdf");
    let dh = load("models/puma560.toml");
    // the motor inertias and friction of the DH model have no URDF field:
    // the references exclude them (Drive::Excluded)
    compare(&urdf, "flange", &dh, "link6", &[0, 1, 2, 3, 4, 5]);
}

#[test]
fn barrett_finger_urdf_equals_finger_3_of_the_dh_hand() {
    let urdf = load("models/urdf/barrett_finger.urdf");
    let dh = load("models/barrett_bh282.toml");
    let ind = dh.independent_joints();
    let at = |name: &str| ind.iter().position(|j| dh.joints[j.0].name == name).unwrap();
    compare(&urdf, "f3_tip", &dh, "f3_tip", &[at("J31"), at("J32")]);
}

// ---------------------------------------------------------------- an independent URDF reader

/// The rigid-body model of a URDF of revolute, continuous and fixed
/// joints, read with roxmltree: per joint a fixed frame `Trans(xyz)
/// Rot(rpy)` named after the joint and the child link's frame turning about
/// the axis; inertias rotated into the link frame as `R I R^T`.
fn reference_model(path: &Path) -> Model {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let robot = doc.root_element();
    let links: Vec<_> = robot.children().filter(|c| c.has_tag_name("link")).collect();
    let joints: Vec<_> = robot.children().filter(|c| c.has_tag_name("joint")).collect();
    let mut frames: Vec<Frame> = Vec::new();
    let mut model_joints: Vec<Joint> = Vec::new();
    let inertia_of = |link: &str| -> Option<Inertia> {
        let l = links.iter().find(|l| l.attribute("name") == Some(link))?;
        let i = el(*l, "inertial")?;
        let o = el(i, "origin");
        let xyz = vec3(o.and_then(|o| o.attribute("xyz")));
        let r = rpy(vec3(o.and_then(|o| o.attribute("rpy"))));
        let mass: f64 = el(i, "mass")?.attribute("value")?.parse().unwrap();
        let t = el(i, "inertia")?;
        let g = |k: &str| -> f64 { t.attribute(k).unwrap().parse().unwrap() };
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
    let root = links
        .iter()
        .map(|l| l.attribute("name").unwrap())
        .find(|n| {
            !joints
                .iter()
                .any(|j| el(*j, "child").unwrap().attribute("link") == Some(*n))
        })
        .unwrap();
    frames.push(Frame {
        name: root.to_string(),
        parent: None,
        transform: Transform::Pose {
            translation: [num(0.0), num(0.0), num(0.0)],
            rotation: Rotation::Identity,
        },
        inertia: inertia_of(root),
        tool: false,
    });
    // a serial chain in file order is enough for this test's robot
    for j in &joints {
        let name = j.attribute("name").unwrap();
        let parent = el(*j, "parent").unwrap().attribute("link").unwrap();
        let child = el(*j, "child").unwrap().attribute("link").unwrap();
        let pid = frames.iter().position(|f| f.name == parent).expect("parents first");
        let o = el(*j, "origin");
        let xyz = vec3(o.and_then(|o| o.attribute("xyz")));
        let r = vec3(o.and_then(|o| o.attribute("rpy")));
        frames.push(Frame {
            name: format!("{name}_at_rest"),
            parent: Some(model_dsl::FrameId(pid)),
            transform: Transform::Pose {
                translation: xyz.map(num),
                rotation: Rotation::Rpy {
                    roll: num(r[0]),
                    pitch: num(r[1]),
                    yaw: num(r[2]),
                },
            },
            inertia: None,
            tool: false,
        });
        let kind = j.attribute("type").unwrap();
        let rotation = match kind {
            "revolute" | "continuous" => {
                let a = Vector3::from(vec3(el(*j, "axis").and_then(|a| a.attribute("xyz")))).normalize();
                model_joints.push(Joint {
                    name: name.to_string(),
                    kind: JointKind::Revolute,
                    limits: None,
                    coupling: None,
                    viscous: None,
                    coulomb: None,
                    rotor_inertia: None,
                    urdf_name: None,
                });
                Rotation::AxisAngle {
                    axis: [a.x, a.y, a.z],
                    angle: Expr::Joint(model_dsl::JointId(model_joints.len() - 1)),
                }
            }
            "fixed" => Rotation::Identity,
            other => panic!("this reader takes no `{other}` joint"),
        };
        frames.push(Frame {
            name: child.to_string(),
            parent: Some(model_dsl::FrameId(frames.len() - 1)),
            transform: Transform::Pose {
                translation: [num(0.0), num(0.0), num(0.0)],
                rotation,
            },
            inertia: inertia_of(child),
            tool: false,
        });
    }
    Model {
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
    }
}

#[test]
fn kinova_gen3_urdf_matches_the_references_on_an_independent_reading() {
    let path = root().join("models/urdf/kinova_gen3.urdf");
    let imported = model_dsl::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let reference = reference_model(&path);
    assert_eq!(imported.independent_joints().len(), 7);
    assert_eq!(reference.joints.len(), 7);
    compare(
        &imported,
        "end_effector_link",
        &reference,
        "end_effector_link",
        &[0, 1, 2, 3, 4, 5, 6],
    );
}

// ---------------------------------------------------------------- import round trip

/// URDF -> `modelc import` -> model file -> generate equals URDF ->
/// generate, byte for byte, but for the source file named in the header.
#[test]
fn import_round_trip_generates_the_same_code() {
    let dir = root().join("target/urdf_round_trip");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["planar_2link", "puma560", "barrett_finger", "kinova_gen3"] {
        let urdf = root().join("models/urdf").join(format!("{name}.urdf"));
        let (m1, src1) = generate::load(&urdf).unwrap_or_else(|e| panic!("{e}"));
        let out1 = generate::generate_loaded(&m1, &urdf, &src1, &generate::EmitOptions::default()).unwrap();
        let imported = model_dsl::import_str(&urdf.display().to_string(), &std::fs::read_to_string(&urdf).unwrap())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(imported, src1, "{name}: the loader reads a URDF as its import");
        let toml = dir.join(format!("{name}.toml"));
        std::fs::write(&toml, &imported).unwrap();
        let (m2, src2) = generate::load(&toml).unwrap_or_else(|e| panic!("{e}"));
        let out2 = generate::generate_loaded(&m2, &toml, &src2, &generate::EmitOptions::default()).unwrap();
        let (a, b) = (generate::display_path(&toml), generate::display_path(&urdf));
        assert!(out2.rust.starts_with("// @generated") && out2.rust.lines().next().unwrap().contains(&a));
        assert_eq!(out2.rust.replace(&a, &b), out1.rust, "{name}: generated module");
        assert_eq!(out2.listing.replace(&a, &b), out1.listing, "{name}: equation listing");
    }
}

/// A model file with `urdf = "..."` has the URDF's frames and joints, as
/// the imported model file does.
#[test]
fn the_urdf_key_reads_the_same_robot_as_import() {
    let keyed = load("models/urdf/planar_2link.toml");
    let imported = load("models/urdf/planar_2link.urdf");
    assert_eq!(keyed.frames, imported.frames);
    assert_eq!(keyed.joints, imported.joints);
    assert_eq!(keyed.name, "planar_2link_urdf");
    assert_eq!(keyed.gravity[1], Expr::Num(-9.81));
    assert_eq!(imported.gravity[2], Expr::Num(-9.81));
}
