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

/// A model with tube-rotation and elongation joints, for the actuation keys.
fn actuated(soft: &str) -> String {
    format!(
        "[model]\nname = \"soft\"\nunits = {{ length = \"mm\", angle = \"deg\" }}\n\n[joints]\ndx = \"generic\"\n\
         dy = \"generic\"\ndl = \"prismatic\"\nth1 = \"revolute\"\nth2 = \"revolute\"\n\n[[frame]]\nname = \"seg\"\n\
         parent = \"base\"\nsoft = {{ {soft} }}\n"
    )
}

const DELTA: &str = "parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", end_frame = \"no_twist\", length = 60";
const CHAMBER: &str = "chambers = [{ angle = 0, radius = 14, area = \"255 mm^2\" }]";

#[test]
fn chambers_without_bending_stiffness() {
    insta::assert_snapshot!(errors(&actuated(&format!("{DELTA}, {CHAMBER}"))));
}

#[test]
fn chambers_on_extensible_segment_need_elongation_stiffness() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "{DELTA}, dl = \"dl\", bending_stiffness = \"0.01 N*m^2\", {CHAMBER}"
    ))));
}

#[test]
fn bending_stiffness_given_twice() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "{DELTA}, bending_stiffness = \"0.01 N*m^2\", youngs_modulus = \"0.36 MPa\", second_moment = \"1e-8 m^4\""
    ))));
}

#[test]
fn youngs_modulus_without_second_moment() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "{DELTA}, youngs_modulus = \"0.36 MPa\", {CHAMBER}"
    ))));
}

#[test]
fn chamber_area_must_be_an_area() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "{DELTA}, bending_stiffness = \"0.01 N*m^2\", chambers = [{{ angle = 0, radius = 14, area = \"255 mm\" }}]"
    ))));
}

#[test]
fn youngs_modulus_times_second_moment_is_the_bending_stiffness() {
    let m = load_str(
        "soft.toml",
        &actuated(&format!(
            "{DELTA}, youngs_modulus = \"0.36 MPa\", second_moment = \"20000 mm^4\", {CHAMBER}"
        )),
    )
    .unwrap();
    let model_dsl::Transform::Soft(s) = &m.frames[0].transform else {
        panic!()
    };
    let ei = s.bending_stiffness.as_ref().expect("E I").eval_const(&m);
    assert!((ei - 0.36e6 * 2e-8).abs() < 1e-15, "{ei}");
    assert_eq!(s.chambers.len(), 1);
    assert!((s.chambers[0].area.eval_const(&m) - 255e-6).abs() < 1e-18);
    assert!((s.chambers[0].radius.eval_const(&m) - 0.014).abs() < 1e-15);
}

const TUBE1: &str = "{ rotation = \"th1\", precurvature = \"16 1/m\", bending_stiffness = \"1e-3 N*m^2\" }";

#[test]
fn tubes_outside_concentric_tubes() {
    insta::assert_snapshot!(errors(&actuated(&format!("{DELTA}, tubes = [{TUBE1}]"))));
}

#[test]
fn concentric_tubes_without_tubes() {
    insta::assert_snapshot!(errors(&actuated(
        "parametrisation = \"concentric_tubes\", end_frame = \"no_twist\", length = 60"
    )));
}

#[test]
fn tube_without_stiffness_and_tube_on_prismatic_joint() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "parametrisation = \"concentric_tubes\", end_frame = \"no_twist\", length = 60, tubes = [{TUBE1}, \
         {{ rotation = \"th2\", precurvature = \"8 1/m\" }}, {{ rotation = \"dl\", precurvature = \"8 1/m\", \
         bending_stiffness = \"1e-3 N*m^2\" }}]"
    ))));
}

#[test]
fn concentric_tubes_reject_arc_frame_cables_and_segment_stiffness() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "parametrisation = \"concentric_tubes\", end_frame = \"arc\", length = 60, bending_stiffness = \
         \"1e-3 N*m^2\", cables = [{{ angle = 0, radius = 1 }}], tubes = [{TUBE1}]"
    ))));
}

#[test]
fn unknown_parametrisation_lists_concentric_tubes() {
    insta::assert_snapshot!(errors(&actuated(
        "parametrisation = \"concentric_tube\", end_frame = \"no_twist\", length = 60"
    )));
}

#[test]
fn chambers_need_positive_stiffness_and_tubes_their_own_joint() {
    insta::assert_snapshot!(errors(&actuated(&format!(
        "{DELTA}, bending_stiffness = \"0 N*m^2\", {CHAMBER}"
    ))));
    insta::assert_snapshot!(errors(&actuated(&format!(
        "parametrisation = \"concentric_tubes\", end_frame = \"no_twist\", length = 60, disks = 4, tubes = [{TUBE1}, {TUBE1}]"
    ))));
}
