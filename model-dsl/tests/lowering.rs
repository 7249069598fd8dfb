//! What the loader hands to the rest of the compiler: IR shapes, units,
//! coupling resolution, frame order, soft segments.

use model_dsl::*;

fn load(src: &str) -> Model {
    match load_str("t.toml", src) {
        Ok(m) => m,
        Err(e) => panic!("{}", e.rendered),
    }
}

fn deg(v: f64) -> Expr {
    Expr::Div(
        Box::new(Expr::Mul(Box::new(Expr::Num(v)), Box::new(Expr::Pi))),
        Box::new(Expr::Num(180.0)),
    )
}

const HEAD: &str = r#"
[model]
name = "Test Robot"
units = { length = "mm", angle = "deg" }
"#;

#[test]
fn units_and_exact_angles() {
    let m = load(&format!(
        "{HEAD}
[joints]
q1 = \"revolute\"
[[chain]]
parent = \"base\"
convention = \"standard\"
rows = [ {{ frame = \"f\", a = 50, alpha = 90, d = \"0.2 m\", theta = \"q1 + pi/2\" }} ]
"
    ));
    assert_eq!(m.module, "test_robot");
    let Transform::Dh {
        convention,
        a,
        alpha,
        d,
        theta,
    } = &m.frames[0].transform
    else {
        panic!("not DH")
    };
    assert_eq!(*convention, DhConvention::Standard);
    assert_eq!(*a, Expr::Num(0.05));
    assert_eq!(*alpha, deg(90.0));
    assert_eq!(*d, Expr::Num(0.2));
    assert_eq!(
        *theta,
        Expr::Add(
            Box::new(Expr::Joint(JointId(0))),
            Box::new(Expr::Div(Box::new(Expr::Pi), Box::new(Expr::Num(2.0))))
        )
    );
    assert_eq!(m.gravity, [Expr::Num(0.0), Expr::Num(0.0), Expr::Num(-9.81)]);
    assert_eq!(m.precisions, vec![Precision::F32, Precision::F64]);
}

#[test]
fn params_quantities_and_runtime() {
    let m = load(&format!(
        "{HEAD}
[params]
A = \"50 mm\"
Phi = {{ value = \"2.46 deg\", doc = \"offset\" }}
M = {{ value = 0.3, quantity = \"mass\", runtime = true }}
R = \"pi/4\"
[[frame]]
name = \"f\"
parent = \"base\"
translation = [\"A\", 0, 0]
inertia = {{ mass = \"M\", ixx = 1e-4, iyy = 1e-4, izz = 1e-4 }}
"
    ));
    let p = |n: &str| m.params.iter().find(|p| p.name == n).unwrap();
    assert_eq!(p("A").quantity, Quantity::Length);
    assert!((p("A").value - 0.05).abs() < 1e-15);
    assert_eq!(p("Phi").quantity, Quantity::Angle);
    assert!((p("Phi").value - 2.46f64.to_radians()).abs() < 1e-15);
    assert_eq!(p("Phi").doc, "offset");
    assert_eq!(p("M").quantity, Quantity::Mass);
    assert!(p("M").runtime);
    assert_eq!(m.runtime_params(), vec![ParamId(2)]);
    assert_eq!(p("R").quantity, Quantity::Dimensionless);
    let inertia = m.frames[0].inertia.as_ref().unwrap();
    assert_eq!(inertia.mass, Expr::Param(ParamId(2)));
    assert_eq!(inertia.inertia[0][1], Expr::Num(0.0));
}

#[test]
fn coupling_chains_resolve_to_independent_joints() {
    let m = load(&format!(
        "{HEAD}
[joints]
c = {{ kind = \"revolute\", coupling = \"b/2\" }}
b = {{ kind = \"revolute\", coupling = \"a/3 + 10 deg\" }}
a = \"revolute\"
[[frame]]
name = \"f\"
parent = \"base\"
axis_angle = {{ axis = [0, 0, 2], angle = \"c\" }}
"
    ));
    assert_eq!(m.independent_joints(), vec![JointId(2)]);
    let c = m.joints[0].coupling.as_ref().unwrap();
    let a = JointId(2);
    assert_eq!(
        *c,
        Expr::Div(
            Box::new(Expr::Add(
                Box::new(Expr::Div(Box::new(Expr::Joint(a)), Box::new(Expr::Num(3.0)))),
                Box::new(deg(10.0))
            )),
            Box::new(Expr::Num(2.0))
        )
    );
    let v = c.eval(&m, &|j| if j == a { 0.6 } else { f64::NAN });
    assert!((v - (0.2 + 10f64.to_radians()) / 2.0).abs() < 1e-15);
    // The pose keeps the dependent joint; its axis is normalised.
    let Transform::Pose {
        rotation: Rotation::AxisAngle { axis, angle },
        ..
    } = &m.frames[0].transform
    else {
        panic!("not a revolute pose")
    };
    assert_eq!(*axis, [0.0, 0.0, 1.0]);
    assert_eq!(*angle, Expr::Joint(JointId(0)));
}

#[test]
fn frames_come_parents_first() {
    let m = load(&format!(
        "{HEAD}
[[frame]]
name = \"tip\"
parent = \"mid\"
tool = true
[[frame]]
name = \"mid\"
parent = \"root\"
rpy = [0, 0, 90]
[[frame]]
name = \"root\"
parent = \"base\"
matrix = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
[outputs]
fk = [\"tip\"]
"
    ));
    let names: Vec<&str> = m.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["root", "mid", "tip"]);
    assert_eq!(m.frames[1].parent, Some(FrameId(0)));
    assert!(m.frames[2].tool);
    assert_eq!(m.outputs.fk, vec![FrameId(2)]);
    assert!(matches!(
        m.frames[0].transform,
        Transform::Pose {
            rotation: Rotation::Matrix(_),
            ..
        }
    ));
}

#[test]
fn soft_segments() {
    let m = load(&format!(
        "{HEAD}
[joints]
k = \"curvature\"
phi = \"revolute\"
dx = \"generic\"
dy = \"generic\"
[[frame]]
name = \"s1\"
parent = \"base\"
soft = {{ parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", end_frame = \"arc\", length = 100, cables = [{{ angle = 0, radius = 8 }}, {{ angle = 120, radius = 8 }}], disks = 10, mass = \"20 g\", lumping = {{ distributed = 5 }}, bending_stiffness = \"0.01 N*m^2\" }}
[[chain]]
parent = \"s1\"
rows = [ {{ frame = \"s2\", soft = {{ parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", end_frame = \"no_twist\", length = \"0.1 m\", youngs_modulus = \"1 MPa\", second_moment = \"10 mm^4\" }} }} ]
"
    ));
    let Transform::Soft(s) = &m.frames[0].transform else {
        panic!()
    };
    assert!(matches!(
        s.parametrisation,
        SoftParametrisation::KappaPhiL { length: None, .. }
    ));
    assert_eq!(s.end_frame, SoftEndFrame::Arc);
    assert_eq!(s.length, Expr::Num(0.1));
    assert_eq!(s.cables.len(), 2);
    assert_eq!(s.cables[1].angle, deg(120.0));
    assert_eq!(s.cables[1].radius, Expr::Num(0.008));
    assert_eq!(s.disks, Some(10));
    assert_eq!(s.mass, Some(Expr::Num(0.02)));
    assert_eq!(s.lumping, MassLumping::Distributed(5));
    let Transform::Soft(s) = &m.frames[1].transform else {
        panic!()
    };
    assert!(matches!(s.parametrisation, SoftParametrisation::Delta { dl: None, .. }));
    assert_eq!(s.end_frame, SoftEndFrame::NoTwist);
    assert_eq!(s.lumping, MassLumping::ChordMidpoint);
    assert!(matches!(s.second_moment, Some(Expr::Num(v)) if (v - 1e-11).abs() < 1e-25));
}

#[test]
fn diagnostics_carry_positions() {
    let e = load_str(
        "t.toml",
        "[model]\nname = \"x\"\n[[frame]]\nname = \"f\"\nparent = \"nowhere\"\n",
    )
    .unwrap_err();
    assert_eq!(e.count, 1);
    let d = &e.items[0];
    assert_eq!((d.line, d.column), (5, 10));
    assert!(d.message.contains("unknown parent frame `nowhere`"));
    assert!(e.rendered.contains("t.toml:5:10"));
}

#[test]
fn unreadable_file_is_an_error_value() {
    let e = load_file(std::path::Path::new("/definitely/not/here.toml")).unwrap_err();
    assert_eq!(e.count, 1);
    assert!(e.rendered.contains("cannot read model file"));
}

/// The IR says where each parameter, joint and frame is defined: the span
/// of its name in the file (through a byte-order mark too); the items a
/// URDF file brings in have none (the URDF reports its own positions).
#[test]
fn spans_locate_the_definitions() {
    let src = "[model]\nname = \"s\"\n[params]\nl1 = \"0.3 m\"\n[joints]\nq1 = \"revolute\"\n\"q2\" = \"revolute\"\n\
               [[chain]]\nparent = \"base\"\nconvention = \"standard\"\nrows = [\n\
               { frame = \"link1\", a = \"l1\", alpha = 0, d = 0, theta = \"q1\" },\n\
               { frame = \"link2\", a = 0.2, alpha = 0, d = 0, theta = \"q2\" },\n]\n\
               [[frame]]\nname = \"tip\"\nparent = \"link2\"\ntranslation = [0.1, 0, 0]\n";
    for bom in ["", "\u{feff}"] {
        let text = format!("{bom}{src}");
        let m = load_str("s.toml", &text).unwrap_or_else(|e| panic!("{}", e.rendered));
        let body = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let at = |name: &str| &body[m.span_of(name).unwrap_or_else(|| panic!("no span for {name}"))];
        assert_eq!(at("l1"), "l1");
        assert_eq!(at("q1"), "q1");
        assert!(at("q2").contains("q2"), "{}", at("q2"));
        assert!(at("link1").contains("link1") && at("tip").contains("tip"));
        assert_eq!(m.spans.frames.len(), m.frames.len());
        assert_eq!(m.span_of("nothing"), None);
    }
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/urdf/planar_2link.toml");
    let m = load_file(&p).unwrap_or_else(|e| panic!("{}", e.rendered));
    assert!(!m.joints.is_empty() && m.joints.iter().all(|j| m.span_of(&j.name).is_none()));
}
