//! Every shipped model in `models/` loads.

use std::path::PathBuf;

fn model_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_model_loads() {
    let files = model_files();
    assert!(files.len() >= 5, "expected the shipped models, found {files:?}");
    for f in files {
        match model_dsl::load_file(&f) {
            Ok(m) => {
                if std::env::var("SHOW_MODELS").is_ok() {
                    println!("{m:#?}");
                }
                assert!(
                    !m.frames.is_empty() || m.energies.as_ref().is_some_and(|e| e.kinetic.is_some()),
                    "{} has neither frames nor a kinetic energy",
                    f.display()
                );
            }
            Err(e) => panic!("{} does not load:\n{}", f.display(), e.rendered),
        }
    }
}

type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn rz(t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    [[c, -s, 0., 0.], [s, c, 0., 0.], [0., 0., 1., 0.], [0., 0., 0., 1.]]
}

fn rx(t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    [[1., 0., 0., 0.], [0., c, -s, 0.], [0., s, c, 0.], [0., 0., 0., 1.]]
}

fn tr(x: f64, y: f64, z: f64) -> M4 {
    [[1., 0., 0., x], [0., 1., 0., y], [0., 0., 1., z], [0., 0., 0., 1.]]
}

/// Reference forward kinematics from the IR (DH and translation-only poses).
fn fk(m: &model_dsl::Model, frame: &str, q: &dyn Fn(model_dsl::JointId) -> f64) -> M4 {
    use model_dsl::{DhConvention, Rotation, Transform};
    let mut id = m.frame_by_name(frame).expect("frame exists");
    let mut t = tr(0., 0., 0.);
    loop {
        let f = &m.frames[id.0];
        let local = match &f.transform {
            Transform::Dh {
                convention,
                a,
                alpha,
                d,
                theta,
            } => {
                let (a, al, d, th) = (a.eval(m, q), alpha.eval(m, q), d.eval(m, q), theta.eval(m, q));
                match convention {
                    DhConvention::Standard => mul(&mul(&rz(th), &tr(0., 0., d)), &mul(&tr(a, 0., 0.), &rx(al))),
                    DhConvention::Modified => mul(&mul(&rx(al), &tr(a, 0., 0.)), &mul(&rz(th), &tr(0., 0., d))),
                }
            }
            Transform::Pose {
                translation,
                rotation: Rotation::Identity,
            } => tr(
                translation[0].eval(m, q),
                translation[1].eval(m, q),
                translation[2].eval(m, q),
            ),
            other => panic!("reference fk does not handle {other:?}"),
        };
        t = mul(&local, &t);
        match f.parent {
            Some(p) => id = p,
            None => return t,
        }
    }
}

#[test]
fn barrett_finger1_matches_the_published_pose() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/barrett_bh282.toml");
    let m = model_dsl::load_file(&path).unwrap();
    let j = |n: &str| m.joint_by_name(n).unwrap();
    let (j41, j11, j12) = (j("J41"), j("J11"), j("J12"));
    let q = move |id: model_dsl::JointId| {
        let pi = std::f64::consts::PI;
        if id == j41 {
            pi / 18.0
        } else if id == j11 {
            pi / 9.0
        } else if id == j12 {
            pi / 6.0
        } else {
            0.0
        }
    };
    let t = fk(&m, "f1_tip", &q);
    // Finger 1 pose at a reference configuration (mm), from the product of its modified-DH transforms.
    let want = [
        [
            -0.21248012956429566,
            0.17364817766693033,
            -0.9616124504878741,
            93.18852554685857,
        ],
        [
            0.03746597970661569,
            0.984807753012208,
            0.1695582200061951,
            -41.431651346351224,
        ],
        [0.9764468725460508, 0.0, -0.21575797805651686, 73.51532730569997],
    ];
    for i in 0..3 {
        for k in 0..4 {
            let got = if k == 3 { t[i][k] * 1000.0 } else { t[i][k] };
            assert!(
                (got - want[i][k]).abs() < 1e-9,
                "T[{i}][{k}] = {got}, reference {}",
                want[i][k]
            );
        }
    }
    // Actuated variant: the same tip pose when J12 = J11 / 3.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/barrett_bh282_actuated.toml");
    let a = model_dsl::load_file(&path).unwrap();
    assert_eq!(a.independent_joints().len(), 4);
    let j12a = a.joint_by_name("J12").unwrap();
    let c = a.joints[j12a.0].coupling.as_ref().unwrap();
    // Resolved in independent joints only: dependent ones read as NaN.
    let indep = |id: model_dsl::JointId| {
        if a.joints[id.0].coupling.is_none() {
            1.0
        } else {
            f64::NAN
        }
    };
    assert!(c.mentions_joint() && c.eval(&a, &indep).is_finite());
    let qa = |id: model_dsl::JointId| {
        if id == a.joint_by_name("J11").unwrap() {
            0.9
        } else {
            0.0
        }
    };
    assert!((c.eval(&a, &qa) - 0.3).abs() < 1e-15);
}
