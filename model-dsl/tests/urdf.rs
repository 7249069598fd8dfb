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

/// Every error has a span and is reported at `file:line:col` of `file`,
/// a line and column that exist in the file.
fn assert_located(file: &str, e: &Diagnostics) {
    assert!(e.count >= 1 && e.count == e.items.len(), "{}", e.rendered);
    let text = std::fs::read_to_string(file).unwrap_or_else(|_| panic!("cannot read {file}"));
    let lines: Vec<&str> = text.split('\n').collect();
    for d in &e.items {
        assert!(d.span.is_some(), "`{}` has no position:\n{}", d.message, e.rendered);
        let at = format!("{file}:{}:{}", d.line, d.column);
        assert!(
            e.rendered.contains(&format!("--> {at}")),
            "`{at}` not in\n{}",
            e.rendered
        );
        assert!(
            d.line >= 1 && d.line <= lines.len() && d.column <= lines[d.line - 1].chars().count() + 1,
            "`{at}` is not in the {} lines of {file}:\n{}",
            lines.len(),
            e.rendered
        );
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
        let shown = e
            .rendered
            .split("--> ")
            .nth(1)
            .and_then(|s| s.split(':').next())
            .unwrap();
        assert!(
            shown == path.display().to_string() || shown.ends_with(".urdf"),
            "{shown}"
        );
        assert_located(shown, &e);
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
    assert!(m.outputs.asks(model_dsl::Dynamics::MassMatrix));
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

/// Names as published URDFs write them are imported unedited: a fixed
/// joint's name is never a coordinate, a movable joint's coordinate is its
/// name mangled like every name of generated code (`joint_0.0` →
/// `joint_0_0`), and the model keeps the URDF name (`urdf_name`).
#[test]
fn published_joint_names_become_coordinates() {
    let src = r#"<?xml version="1.0"?>
<robot name="names">
  <link name="base_link"/>
  <link name="base-plate.0"/>
  <link name="l.1"/>
  <link name="l-2"/>
  <link name="l3"/>
  <link name="l4"/>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/><child link="base-plate.0"/>
  </joint>
  <joint name="joint_0.0" type="revolute">
    <parent link="base-plate.0"/><child link="l.1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="joint_1.0" type="continuous">
    <parent link="l.1"/><child link="l-2"/><axis xyz="0 1 0"/>
    <mimic joint="joint_0.0" multiplier="2"/>
  </joint>
  <joint name="arm/joint.2" type="prismatic">
    <parent link="l-2"/><child link="l3"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="3rd joint" type="revolute">
    <parent link="l3"/><child link="l4"/><axis xyz="1 0 0"/>
  </joint>
</robot>
"#;
    let text = model_dsl::import_str("names.urdf", src).unwrap_or_else(|e| panic!("{e}"));
    let m = model_dsl::load_str("names.toml", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let coords: Vec<(&str, &str)> = m.joints.iter().map(|j| (j.name.as_str(), j.external_name())).collect();
    assert_eq!(
        coords,
        [
            ("joint_0_0", "joint_0.0"),
            ("joint_1_0", "joint_1.0"),
            ("arm_joint_2", "arm/joint.2"),
            ("q3rd_joint", "3rd joint")
        ]
    );
    assert!(text.contains("coupling = \"2.0*joint_0_0\""), "{text}");
    assert!(text.contains("urdf_name = \"arm/joint.2\""), "{text}");
    assert!(text.contains("translation = [\"1.0*arm_joint_2\""), "{text}");
    assert!(m.frames.iter().any(|f| f.name == "base-plate.0"));
    let idents: Vec<String> = m.joints.iter().map(|j| model_dsl::names::ident(&j.name)).collect();
    assert_eq!(idents, ["joint_0_0", "joint_1_0", "arm_joint_2", "q3rd_joint"]);
    // a name that is already a coordinate name stays as it is, case and all
    let plain = src.replace("joint_0.0", "Shoulder_1");
    let m = model_dsl::load_str("plain.toml", &model_dsl::import_str("plain.urdf", &plain).unwrap()).unwrap();
    assert_eq!(m.joints[0].name, "Shoulder_1");
    assert_eq!(m.joints[0].urdf_name, None);
}

/// Two movable joints whose names mangle to one coordinate are an error
/// at the URDF's line and column, naming both.
#[test]
fn joint_names_that_mangle_together_are_a_located_error() {
    let path = "tests/corpus_urdf/joint_names_collide_after_mangling.urdf";
    let e = load_file(Path::new(path)).unwrap_err();
    assert_eq!(e.count, 1, "{}", e.rendered);
    assert!(
        e.rendered
            .contains("joints `a.b` and `a_b` are both `a_b` in generated code"),
        "{}",
        e.rendered
    );
    assert!(e.rendered.contains(&format!("{path}:11:16")), "{}", e.rendered);
    // a velocity's name counts too: `x` moves at `x_d`
    let src = std::fs::read_to_string(path)
        .unwrap()
        .replace("\"a.b\"", "\"x\"")
        .replace("\"a_b\"", "\"x.d\"");
    let e = model_dsl::import_str("v.urdf", &src).unwrap_err();
    assert!(e.rendered.contains("are both `x_d`"), "{}", e.rendered);
}

/// Point masses and rounding residue, as vendors publish them, are
/// physical: imported, with the tensor as written. A point mass of `m` at
/// distance `r` from a joint axis adds `m r^2` to that joint's inertia,
/// which the dynamics tests of the generated code check; here the model.
#[test]
fn point_masses_and_rounding_residue_are_accepted_as_published() {
    let m = load_file(Path::new("tests/corpus_urdf/accepted/point_mass_and_residue.urdf"))
        .unwrap_or_else(|e| panic!("refused:\n{e}"));
    assert!(
        m.outputs.asks(model_dsl::Dynamics::MassMatrix) && m.outputs.asks(model_dsl::Dynamics::ForwardDynamics),
        "all dynamics asked for"
    );
    for (link, mass) in [("head", 0.3), ("pad", 0.05)] {
        let i = frame(&m, link)
            .inertia
            .as_ref()
            .unwrap_or_else(|| panic!("{link}: no inertia"));
        assert_eq!(i.mass.eval_const(&m), mass, "{link}");
    }
    // a tensor that is really indefinite is still refused
    let bad = std::fs::read_to_string("tests/corpus_urdf/accepted/point_mass_and_residue.urdf")
        .unwrap()
        .replace("ixz=\"2.40741e-35\"", "ixz=\"1e-6\"");
    let e = model_dsl::import_str("bad.urdf", &bad).and_then(|t| model_dsl::load_str("bad.urdf", &t));
    let e = e.unwrap_err();
    assert!(e.rendered.contains("not positive semi-definite"), "{e}");
}

/// Thousands of nested elements are refused at the first level too deep,
/// before the XML parser (which recurses per level) could overflow the
/// stack; quoted `>` and self-closing tags do not count as nesting.
#[test]
fn deeply_nested_elements_are_refused_before_parsing() {
    let n = 20_000;
    let deep = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"deep\">\n{}{}\n</robot>\n",
        "<a>".repeat(n),
        "</a>".repeat(n)
    );
    let e = model_dsl::import_str("deep.urdf", &deep).unwrap_err();
    assert_eq!(e.items.len(), 1, "{e}");
    assert!(e.items[0].message.contains("nested more than 64 levels"), "{e}");
    assert_eq!((e.items[0].line, e.items[0].column), (3, 1 + 3 * 63), "{e}");
    // 63 levels of self-closing tags, `>` in quotes and comments: not deep
    let flat = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"flat\">\n<!-- <a><a> -->{}<b x=\"a>b\"/>\n<link name=\"base\"/>\n</robot>\n",
        "<a/>".repeat(n)
    );
    let e = model_dsl::import_str("flat.urdf", &flat).unwrap_err();
    assert!(!e.rendered.contains("nested more than"), "{e}");
}

/// Any finite non-zero axis is a direction, however large or small its
/// components: the norm is taken after scaling, so it neither overflows
/// nor underflows to "zero".
#[test]
fn huge_and_tiny_axes_are_directions() {
    let src = std::fs::read_to_string("tests/corpus_urdf/accepted/point_mass_and_residue.urdf").unwrap();
    for axis in ["0 1e200 0", "0 1e-200 0", "0 4.9e-324 0", "0 1.7e308 1.7e308"] {
        let urdf = src.replace("<axis xyz=\"0 1 0\"/>", &format!("<axis xyz=\"{axis}\"/>"));
        assert_ne!(urdf, src);
        let m = model_dsl::import_str("a.urdf", &urdf)
            .and_then(|t| model_dsl::load_str("a.urdf", &t))
            .unwrap_or_else(|e| panic!("{axis}: {e}"));
        assert_eq!(m.joints.len(), 2, "{axis}");
    }
    let zero = src.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>");
    let e = model_dsl::import_str("a.urdf", &zero).unwrap_err();
    assert!(e.rendered.contains("the joint axis is zero"), "{e}");
}

/// `<x:link>` and `<x:joint>` of a foreign XML namespace are a tool's
/// extension, not the robot's links and joints.
#[test]
fn elements_of_a_foreign_namespace_are_not_links() {
    let src = std::fs::read_to_string("tests/corpus_urdf/accepted/point_mass_and_residue.urdf").unwrap();
    let with = src
        .replace("<robot name=\"as_published\">", "<robot name=\"as_published\" xmlns:x=\"urn:example:ext\">")
        .replace(
            "<link name=\"base_link\"/>",
            "<link name=\"base_link\"/>\n  <x:link name=\"ghost\"/>\n  <x:joint name=\"g\" type=\"revolute\"><parent link=\"pad\"/><child link=\"ghost\"/></x:joint>",
        );
    assert_ne!(with, src);
    let plain = model_dsl::load_str("a.urdf", &model_dsl::import_str("a.urdf", &src).unwrap()).unwrap();
    let m = model_dsl::import_str("a.urdf", &with)
        .and_then(|t| model_dsl::load_str("a.urdf", &t))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.frames.len(), plain.frames.len());
    assert_eq!(m.joints.len(), plain.joints.len());
    assert!(m.frame_by_name("ghost").is_none());
}
