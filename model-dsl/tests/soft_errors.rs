//! Snapshot tests of the soft-segment diagnostics added with the PCC
//! derivations (no colour): the `arc` end frame with the `delta`
//! parametrisation, and `radius` outside it.

use model_dsl::load_str;

fn model(soft: &str) -> String {
    format!(
        "[model]\nname = \"soft\"\nunits = {{ length = \"mm\", angle = \"deg\" }}\n\n[joints]\nk = \"curvature\"\n\
         phi = \"revolute\"\ndx = \"generic\"\ndy = \"generic\"\n\n[[frame]]\nname = \"seg\"\nparent = \"base\"\n\
         soft = {{ {soft} }}\n"
    )
}

fn errors(src: &str) -> String {
    match load_str("soft.toml", src) {
        Ok(_) => panic!("the model loaded, expected errors:\n{src}"),
        Err(e) => {
            assert_eq!(e.count, e.items.len());
            assert!(!e.rendered.contains('\u{1b}'), "no colour codes");
            e.rendered
        }
    }
}

#[test]
fn delta_with_arc_end_frame() {
    insta::assert_snapshot!(errors(&model(
        "parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", end_frame = \"arc\", length = 100"
    )));
}

#[test]
fn radius_with_kappa_phi_l() {
    insta::assert_snapshot!(errors(&model(
        "parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", radius = 8, end_frame = \"arc\", length = 100"
    )));
}

#[test]
fn delta_radius_not_positive() {
    insta::assert_snapshot!(errors(&model(
        "parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", radius = 0, end_frame = \"no_twist\", length = 100"
    )));
}

#[test]
fn delta_radius_is_stored_in_si() {
    let m = load_str(
        "soft.toml",
        &model(
            "parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", radius = 8, end_frame = \"no_twist\", length = 100",
        ),
    )
    .unwrap();
    let model_dsl::Transform::Soft(s) = &m.frames[0].transform else {
        panic!()
    };
    let model_dsl::SoftParametrisation::Delta { radius, .. } = &s.parametrisation else {
        panic!()
    };
    assert_eq!(*radius, model_dsl::Expr::Num(0.008));
    // absent: d = 1 (dx, dy are theta cos phi, theta sin phi)
    let m = load_str(
        "soft.toml",
        &model("parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", end_frame = \"no_twist\", length = 100"),
    )
    .unwrap();
    let model_dsl::Transform::Soft(s) = &m.frames[0].transform else {
        panic!()
    };
    let model_dsl::SoftParametrisation::Delta { radius, .. } = &s.parametrisation else {
        panic!()
    };
    assert_eq!(*radius, model_dsl::Expr::Num(1.0));
}
