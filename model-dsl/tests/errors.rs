//! Snapshot tests of the rendered diagnostics (no colour): one per kind of
//! error. Each case edits a small valid model.

use model_dsl::load_str;

const BASE: &str = r#"[model]
name = "two_link"
units = { length = "mm", angle = "deg" }

[params]
L1 = "300 mm"

[joints]
q1 = { kind = "revolute", limits = ["-90 deg", "90 deg"] }
q2 = "revolute"

[[chain]]
name = "arm"
parent = "base"
convention = "standard"
rows = [
  { frame = "link1", a = "L1", alpha = 0, d = 0, theta = "q1" },
  { frame = "link2", a = 250, alpha = 0, d = 0, theta = "q2", tool = true },
]

[inertia]
link1 = { mass = "1.2 kg", com = [-150, 0, 0], ixx = 0.0002, iyy = 0.01, izz = 0.01 }

[outputs]
fk = ["link2"]
dynamics = "all"
"#;

/// `BASE` with each `(from, to)` replacement applied (each must match).
fn edit(edits: &[(&str, &str)]) -> String {
    let mut s = BASE.to_string();
    for (from, to) in edits {
        assert!(s.contains(from), "`{from}` not in the base model");
        s = s.replacen(from, to, 1);
    }
    s
}

fn errors(src: &str) -> String {
    match load_str("robot.toml", src) {
        Ok(_) => panic!("the model loaded, expected errors:\n{src}"),
        Err(e) => {
            assert_eq!(e.count, e.items.len());
            assert!(!e.rendered.contains('\u{1b}'), "no colour codes");
            e.rendered
        }
    }
}

#[test]
fn base_model_loads() {
    let m = load_str("robot.toml", BASE).unwrap();
    assert_eq!(m.module, "two_link");
    assert_eq!(m.frames.len(), 2);
}

#[test]
fn toml_syntax_error() {
    insta::assert_snapshot!(errors(&edit(&[("name = \"two_link\"", "name = \"two_link")])));
}

#[test]
fn unknown_key() {
    insta::assert_snapshot!(errors(&edit(&[("a = \"L1\", alpha = 0", "a = \"L1\", alpah = 0")])));
}

#[test]
fn unknown_top_level_table() {
    insta::assert_snapshot!(errors(&edit(&[("[outputs]", "[output]")])));
}

#[test]
fn missing_required_field() {
    insta::assert_snapshot!(errors(&edit(&[("parent = \"base\"\n", "")])));
}

#[test]
fn missing_dh_convention() {
    insta::assert_snapshot!(errors(&edit(&[("convention = \"standard\"\n", "")])));
}

#[test]
fn wrong_type() {
    insta::assert_snapshot!(errors(&edit(&[("tool = true", "tool = \"yes\"")])));
}

#[test]
fn wrong_type_in_numeric_field() {
    insta::assert_snapshot!(errors(&edit(&[("a = 250", "a = [250]")])));
}

#[test]
fn unknown_name_with_suggestion() {
    insta::assert_snapshot!(errors(&edit(&[
        ("a = \"L1\"", "a = \"L_1\""),
        ("theta = \"q2\"", "theta = \"qq2\"")
    ])));
}

#[test]
fn unknown_output_frame() {
    insta::assert_snapshot!(errors(&edit(&[("fk = [\"link2\"]", "fk = [\"lnik2\"]")])));
}

#[test]
fn duplicate_parameter_and_joint() {
    insta::assert_snapshot!(errors(&edit(&[("L1 = \"300 mm\"", "L1 = \"300 mm\"\nq1 = \"1 mm\"")])));
}

#[test]
fn duplicate_frame() {
    let src = edit(&[(
        "[inertia]",
        "[[frame]]\nname = \"link1\"\nparent = \"link2\"\n\n[inertia]",
    )]);
    insta::assert_snapshot!(errors(&src));
}

#[test]
fn unknown_unit() {
    insta::assert_snapshot!(errors(&edit(&[("L1 = \"300 mm\"", "L1 = \"300 mmm\"")])));
}

#[test]
fn unit_does_not_fit_the_field() {
    insta::assert_snapshot!(errors(&edit(&[("a = 250", "a = \"90 deg\"")])));
}

#[test]
fn bare_number_next_to_an_angle() {
    insta::assert_snapshot!(errors(&edit(&[("theta = \"q2\"", "theta = \"q2 + 90\"")])));
}

#[test]
fn joint_in_a_constant_field() {
    insta::assert_snapshot!(errors(&edit(&[("a = 250", "a = \"q1\"")])));
}

#[test]
fn non_affine_joint_use() {
    insta::assert_snapshot!(errors(&edit(&[("theta = \"q2\"", "theta = \"q1*q2\"")])));
}

#[test]
fn non_finite_number() {
    insta::assert_snapshot!(errors(&edit(&[("mass = \"1.2 kg\"", "mass = nan")])));
}

#[test]
fn negative_mass() {
    insta::assert_snapshot!(errors(&edit(&[("mass = \"1.2 kg\"", "mass = \"-1.2 kg\"")])));
}

#[test]
fn limits_reversed() {
    insta::assert_snapshot!(errors(&edit(&[(
        "[\"-90 deg\", \"90 deg\"]",
        "[\"90 deg\", \"-90 deg\"]"
    )])));
}

#[test]
fn soft_segment_length_not_positive() {
    let src = edit(&[
        ("q2 = \"revolute\"", "q2 = \"revolute\"\nk = \"curvature\"\nphi = \"revolute\""),
        (
            "[inertia]",
            "[[frame]]\nname = \"seg\"\nparent = \"link2\"\nsoft = { parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", end_frame = \"arc\", length = \"0 mm\" }\n\n[inertia]",
        ),
    ]);
    insta::assert_snapshot!(errors(&src));
}

#[test]
fn cycle_in_frame_tree() {
    let src = edit(&[(
        "[inertia]",
        "[[frame]]\nname = \"a\"\nparent = \"b\"\n\n[[frame]]\nname = \"b\"\nparent = \"a\"\n\n[inertia]",
    )]);
    insta::assert_snapshot!(errors(&src));
}

#[test]
fn missing_parent() {
    insta::assert_snapshot!(errors(&edit(&[("parent = \"base\"", "parent = \"bsae\"")])));
}

#[test]
fn coupling_refers_to_itself() {
    insta::assert_snapshot!(errors(&edit(&[(
        "q2 = \"revolute\"",
        "q2 = { kind = \"revolute\", coupling = \"q2/2\" }"
    )])));
}

#[test]
fn coupling_loop() {
    let src = edit(&[(
        "q2 = \"revolute\"",
        "q2 = { kind = \"revolute\", coupling = \"q3 + 5 deg\" }\nq3 = { kind = \"revolute\", coupling = \"2*q2\" }",
    )]);
    insta::assert_snapshot!(errors(&src));
}

#[test]
fn inertia_not_positive_semidefinite() {
    insta::assert_snapshot!(errors(&edit(&[(
        "iyy = 0.01, izz = 0.01",
        "iyy = 0.01, izz = 0.01, ixy = 0.02"
    )])));
}

#[test]
fn inertia_violates_triangle_inequality() {
    insta::assert_snapshot!(errors(&edit(&[("iyy = 0.01, izz = 0.01", "iyy = 0.01, izz = 0.05")])));
}

#[test]
fn dynamics_without_inertia() {
    let s = edit(&[
        ("[inertia]\n", ""),
        (
            "link1 = { mass = \"1.2 kg\", com = [-150, 0, 0], ixx = 0.0002, iyy = 0.01, izz = 0.01 }\n",
            "",
        ),
    ]);
    insta::assert_snapshot!(errors(&s));
}

#[test]
fn bad_model_name() {
    insta::assert_snapshot!(errors(&edit(&[("name = \"two_link\"", "name = \"Self\"")])));
}

#[test]
fn empty_file() {
    insta::assert_snapshot!(errors("  \n\n"));
}

#[test]
fn several_errors_together() {
    let src = edit(&[
        ("L1 = \"300 mm\"", "L1 = \"300 deg\""),
        ("theta = \"q2\"", "theta = \"q_2\""),
        ("mass = \"1.2 kg\"", "mass = -1"),
        ("fk = [\"link2\"]", "fk = [\"lnk2\"]"),
    ]);
    let out = errors(&src);
    assert!(out.contains("due to 4 errors"), "{out}");
    insta::assert_snapshot!(out);
}

#[test]
fn several_schema_errors_together() {
    let src = edit(&[
        ("tool = true", "tool = 1"),
        ("a = \"L1\", alpha = 0", "a = \"L1\", alpha = 0, b = 2"),
        ("fk = [\"link2\"]", "fk = \"link2\""),
    ]);
    insta::assert_snapshot!(errors(&src));
}
