//! URDF input: the bad-URDF corpus (`tests/corpus_urdf/*.urdf`, and model
//! files naming URDFs, `*.toml`) is rejected with located diagnostics,
//! snapshotted as `snapshots/urdf__<file stem>.snap`; the accepted files
//! load, and what they hold arrives in the model as the URDF says.

use model_dsl::{load_file, Diagnostics, JointKind, Model, Rotation, Transform};
use std::path::{Path, PathBuf};

fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

/// Every error has a span and is reported at `file:line:col` of `file`.
fn assert_located(file: &str, e: &Diagnostics) {
    assert!(e.count >= 1 && e.count == e.items.len(), "{}", e.rendered);
    for d in &e.items {
        assert!(d.span.is_some(), "`{}` has no position:\n{}", d.message, e.rendered);
        let at = format!("{file}:{}:{}", d.line, d.column);
        assert!(e.rendered.contains(&at), "`{at}` not in\n{}", e.rendered);
        assert!(!d.message.contains('\n'), "multi-line message `{}`", d.message);
        assert!(
            d.notes.iter().any(|n| n.starts_with("help: ")),
            "`{}` has no hint:\n{}",
            d.message,
            e.rendered
        );
    }
}

#[test]
fn bad_urdfs_are_rejected_with_located_diagnostics() {
    let all = files("tests/corpus_urdf", "urdf");
    assert!(all.len() >= 30, "found only {} files", all.len());
    for path in all {
        let shown = path.display().to_string();
        let e = match load_file(&path) {
            Ok(_) => panic!("{shown} loaded, expected errors"),
            Err(e) => e,
        };
        assert_located(&shown, &e);
        // `modelc import` reads the same way
        let text = std::fs::read_to_string(&path).unwrap();
        let again = model_dsl::import_str(&shown, &text).unwrap_err();
        assert_eq!(again.rendered, e.rendered);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(stem, e.rendered);
    }
}

#[test]
fn model_files_naming_urdfs_report_where_the_error_is() {
    for path in files("tests/corpus_urdf", "toml") {
        let e = load_file(&path)
            .err()
            .unwrap_or_else(|| panic!("{} loaded", path.display()));
        // errors of the URDF are located in the URDF, the others in the model file
        let urdf = e.rendered.contains(".urdf:");
        let shown = if urdf {
            "tests/corpus_urdf/planar_joint.urdf".to_string()
        } else {
            path.display().to_string()
        };
        assert_located(&shown, &e);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(stem, e.rendered);
    }
}

fn gripper() -> Model {
    load_file(Path::new("tests/corpus_urdf/accepted/tree_with_mimic.urdf")).unwrap_or_else(|e| panic!("{e}"))
}

fn frame<'m>(m: &'m Model, name: &str) -> &'m model_dsl::Frame {
    &m.frames[m.frame_by_name(name).unwrap_or_else(|| panic!("no frame `{name}`")).0]
}

#[test]
fn a_root_that_is_not_base_is_a_frame_on_the_base() {
    let m = gripper();
    let palm = frame(&m, "palm");
    assert_eq!(palm.parent, None);
    assert!(matches!(
        &palm.transform,
        Transform::Pose {
            rotation: Rotation::Identity,
            ..
        }
    ));
    // leaf links are tool frames and the default outputs
    let tools: Vec<&str> = m.frames.iter().filter(|f| f.tool).map(|f| f.name.as_str()).collect();
    assert_eq!(tools, ["left_tip", "right"]);
    assert_eq!(m.outputs.fk.len(), 2);
    assert!(m.outputs.mass_matrix);
}

#[test]
fn mimic_joints_are_couplings_and_limits_are_read() {
    let m = gripper();
    let left = m.joint_by_name("left_slide").unwrap();
    let right = &m.joints[m.joint_by_name("right_slide").unwrap().0];
    assert_eq!(right.kind, JointKind::Prismatic);
    let c = right.coupling.as_ref().expect("a coupling");
    // q_right = 1 * q_left - 0.001 m, at two values of q_left
    for ql in [0.0, 0.03] {
        let v = c.eval(&m, &|j| if j == left { ql } else { f64::NAN });
        assert!((v - (ql - 0.001)).abs() < 1e-15, "{v}");
    }
    assert_eq!(m.joints[left.0].limits, Some((0.0, 0.04)));
    assert_eq!(m.independent_joints(), [left]);
}

#[test]
fn a_prismatic_joint_with_a_rotated_origin_slides_along_its_axis_in_the_joint_frame() {
    let m = gripper();
    // the rest frame named after the joint: Trans(xyz) Rpy(rpy)
    let rest = frame(&m, "left_slide");
    let Transform::Pose { translation, rotation } = &rest.transform else {
        panic!()
    };
    let t: Vec<f64> = translation.iter().map(|e| e.eval_const(&m)).collect();
    assert_eq!(t, [0.0, 0.01, 0.04]);
    assert!(matches!(rotation, Rotation::Rpy { .. }));
    // the link slides by q along -x of that frame
    let left = frame(&m, "left");
    let Transform::Pose { translation, .. } = &left.transform else {
        panic!()
    };
    let j = m.joint_by_name("left_slide").unwrap();
    let at = |q: f64| -> Vec<f64> { translation.iter().map(|e| e.eval(&m, &|_| q)).collect() };
    assert_eq!(at(0.0), [0.0, 0.0, 0.0]);
    assert_eq!(at(0.02), [-0.02, 0.0, 0.0]);
    assert!(translation[0].mentions_joint());
    let _ = j;
}

#[test]
fn inertial_origin_rotations_are_applied_to_the_tensor() {
    let m = gripper();
    let palm = frame(&m, "palm");
    let i = palm.inertia.as_ref().unwrap();
    let t: Vec<Vec<f64>> = i
        .inertia
        .iter()
        .map(|r| r.iter().map(|e| e.eval_const(&m)).collect())
        .collect();
    // R I R^T with R = Rz(0.1) Ry(-0.2) Rx(0.3), computed here independently
    let (r, p, y): (f64, f64, f64) = (0.3, -0.2, 0.1);
    let rx = [[1.0, 0.0, 0.0], [0.0, r.cos(), -r.sin()], [0.0, r.sin(), r.cos()]];
    let ry = [[p.cos(), 0.0, p.sin()], [0.0, 1.0, 0.0], [-p.sin(), 0.0, p.cos()]];
    let rz = [[y.cos(), -y.sin(), 0.0], [y.sin(), y.cos(), 0.0], [0.0, 0.0, 1.0]];
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
        let mut c = [[0.0; 3]; 3];
        for (i, row) in c.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    };
    let rot = mul(rz, mul(ry, rx));
    let i0 = [[4e-4, 1e-5, -2e-5], [1e-5, 3e-4, 0.0], [-2e-5, 0.0, 2e-4]];
    let tr = |a: [[f64; 3]; 3]| [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]));
    let want = mul(rot, mul(i0, tr(rot)));
    for a in 0..3 {
        for b in 0..3 {
            assert!(
                (t[a][b] - want[a][b]).abs() < 1e-18,
                "[{a}][{b}] {} vs {}",
                t[a][b],
                want[a][b]
            );
        }
    }
    // the trace is invariant, the products changed
    let tr0 = 9e-4;
    assert!((t[0][0] + t[1][1] + t[2][2] - tr0).abs() < 1e-18);
    assert!((t[0][1] - 1e-5).abs() > 1e-6);
    let com: Vec<f64> = i.com.iter().map(|e| e.eval_const(&m)).collect();
    assert_eq!(com, [0.0, 0.0, 0.02]);
}

#[test]
fn the_imported_text_is_a_model_file_check_accepts() {
    let path = "tests/corpus_urdf/accepted/tree_with_mimic.urdf";
    let text = model_dsl::import_str(path, &std::fs::read_to_string(path).unwrap()).unwrap();
    let m = model_dsl::load_str("gripper.toml", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let mut direct = gripper();
    direct.path = m.path.clone();
    assert_eq!(m, direct);
    // comments say where values came from
    assert!(
        text.contains("# ---- joint `right_slide` (prismatic, tree_with_mimic.urdf line 41)"),
        "{text}"
    );
    assert!(text.contains("coupling = \"left_slide - 0.001 m\"  # <mimic joint multiplier offset>"));
    assert!(text.contains("# <dynamics>: damping 0.5, friction 0.1"));
    assert!(!text.contains("package://"));
}

/// Truncated and corrupted URDFs give diagnostics, never a panic.
#[test]
fn mangled_urdfs_never_panic() {
    let path = "tests/corpus_urdf/accepted/tree_with_mimic.urdf";
    let text = std::fs::read_to_string(path).unwrap();
    let mut cuts = 0;
    for end in (0..text.len()).step_by(5).filter(|&e| text.is_char_boundary(e)) {
        if model_dsl::import_str("cut.urdf", &text[..end]).is_err() {
            cuts += 1;
        }
    }
    assert!(cuts > 100, "{cuts}");
    // every number replaced in turn by something that is not a usable number
    let mut at = 0;
    let mut n = 0;
    while let Some(i) = text[at..].find(|c: char| c.is_ascii_digit()) {
        let i = at + i;
        for bad in ["nan", "-inf", "1e999", "x", "", "0 0", "-1"] {
            let mangled = format!("{}{bad}{}", &text[..i], &text[i + 1..]);
            let _ = model_dsl::import_str("mangled.urdf", &mangled);
            n += 1;
        }
        at = i + 1;
    }
    assert!(n > 500, "{n}");
}

#[test]
fn the_urdf_part_means_the_same_in_a_file_of_mm_and_degrees() {
    let m =
        load_file(Path::new("tests/corpus_urdf/accepted/gripper_in_mm_and_deg.toml")).unwrap_or_else(|e| panic!("{e}"));
    let g = gripper();
    assert_eq!(m.frames, g.frames);
    assert_eq!(m.joints, g.joints);
    // the rest frame's yaw, 1.5707963267948966 in the URDF, is exactly pi/2
    let Transform::Pose {
        rotation: Rotation::Rpy { yaw, .. },
        ..
    } = &frame(&m, "left_slide").transform
    else {
        panic!()
    };
    assert_eq!(yaw.eval_const(&m), std::f64::consts::FRAC_PI_2);
    assert!(format!("{yaw:?}").contains("Pi"), "{yaw:?}");
}
