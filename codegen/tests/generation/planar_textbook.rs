//! The planar 2-link arm, built directly as IR: the derived mass matrix
//! collapses to the textbook form, and every output emits valid Rust.

use codegen::internal::derive;
use codegen::internal::rust::{format_file, function, Comments, Docs};
use model_dsl::*;

fn num(v: f64) -> Expr {
    Expr::Num(v)
}

fn param(name: &str, v: f64, q: Quantity) -> Param {
    Param {
        name: name.into(),
        value: v,
        quantity: q,
        runtime: false,
        doc: String::new(),
    }
}

fn joint(name: &str) -> Joint {
    Joint {
        name: name.into(),
        kind: JointKind::Revolute,
        limits: None,
        coupling: None,
        viscous: None,
        coulomb: None,
        rotor_inertia: None,
        urdf_name: None,
    }
}

fn diag(i: Expr) -> [[Expr; 3]; 3] {
    [
        [num(0.0), num(0.0), num(0.0)],
        [num(0.0), num(0.0), num(0.0)],
        [num(0.0), num(0.0), i],
    ]
}

/// Standard DH: (theta = q_i, d = 0, a = l_i, alpha = 0); COM of link i at
/// x = lc_i - l_i in its own (distal) frame; symbolic lengths and masses.
fn planar_2link() -> Model {
    let p = |i: usize| Expr::Param(ParamId(i));
    let params = vec![
        param("l1", 1.0, Quantity::Length),
        param("l2", 0.8, Quantity::Length),
        param("lc1", 0.5, Quantity::Length),
        param("lc2", 0.4, Quantity::Length),
        param("m1", 1.2, Quantity::Mass),
        param("m2", 0.9, Quantity::Mass),
        param("I1", 0.1, Quantity::Inertia),
        param("I2", 0.05, Quantity::Inertia),
    ];
    let mut params = params;
    for pr in &mut params {
        pr.runtime = true; // keep them symbolic so the form is visible
    }
    let link = |q: usize, a: usize, lc: usize, m: usize, i: usize, parent: Option<FrameId>, name: &str| Frame {
        name: name.into(),
        parent,
        transform: Transform::Dh {
            convention: DhConvention::Standard,
            a: p(a),
            alpha: num(0.0),
            d: num(0.0),
            theta: Expr::Joint(JointId(q)),
        },
        inertia: Some(Inertia {
            mass: p(m),
            com: [Expr::Sub(Box::new(p(lc)), Box::new(p(a))), num(0.0), num(0.0)],
            inertia: diag(p(i)),
        }),
        tool: false,
    };
    Model {
        name: "planar 2-link".into(),
        module: "planar_2link".into(),
        description: "test".into(),
        path: "test".into(),
        units: Units {
            length: LengthUnit::M,
            angle: AngleUnit::Rad,
        },
        params,
        joints: vec![joint("q1"), joint("q2")],
        frames: vec![
            link(0, 0, 2, 4, 6, None, "link1"),
            link(1, 1, 3, 5, 7, Some(FrameId(0)), "link2"),
        ],
        gravity: [num(0.0), num(-9.81), num(0.0)],
        outputs: Outputs {
            fk: vec![FrameId(1)],
            jacobian: vec![FrameId(1)],
            static_force: vec![FrameId(1)],
            tensions: vec![],
            dynamics: model_dsl::Dynamics::all().collect(),
            ..Outputs::default()
        },
        precisions: vec![Precision::F64, Precision::F32],
        trig: Default::default(),
        energies: None,
        tendons: vec![],
        spans: Default::default(),
    }
}

#[test]
fn mass_matrix_has_the_textbook_form() {
    let model = planar_2link();
    let d = derive(&model).unwrap();
    let k = d.kernels.iter().find(|k| k.name == "mass_matrix").unwrap();
    let e: Vec<String> = k.exprs.iter().map(|&e| d.cx.infix(e)).collect();
    // `i2 + m2 lc2^2`, in all four entries, is computed once
    insta::assert_snapshot!(e.join("\n"), @r"
    i1 + m1*lc1^2 + m2*l1^2 + (i2 + m2*lc2^2) + 2*l1*cos(q2)*m2*lc2
    (i2 + m2*lc2^2) + l1*cos(q2)*m2*lc2
    (i2 + m2*lc2^2) + l1*cos(q2)*m2*lc2
    i2 + m2*lc2^2
    ");
    for s in &e {
        assert!(!s.contains("sin"), "no sin^2 + cos^2 left over: {s}");
    }
}

#[test]
fn every_output_emits_valid_rust() {
    let model = planar_2link();
    let d = derive(&model).unwrap();
    for k in &d.kernels {
        for f in [Precision::F64, Precision::F32] {
            let mut comments = Comments::default();
            let t =
                function(&d.cx, k, f, &Docs::default(), &mut comments).unwrap_or_else(|e| panic!("{}: {e}", k.name));
            format_file(t, &comments).unwrap_or_else(|e| panic!("{}: {e}", k.name));
        }
    }
}
