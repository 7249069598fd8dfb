//! The equation listing of closed-form finger inverse kinematics: the
//! equations of `ik_<frame>` with the model's constants, for review in a
//! diff (the Rust is in [`super::rust`]'s `ik` template).

use super::listing::comment;
use crate::kernel::ik::PlanarIk;
use crate::kernel::ik::{ClosedFormIk, FingerIk};
use model_dsl::Model;
use std::fmt::Write;

/// The listing of every `ik_<frame>` of the model (empty when none).
pub(crate) fn finger_iks(model: &Model, iks: &[ClosedFormIk]) -> String {
    let mut s = String::new();
    for ik in iks {
        match ik {
            ClosedFormIk::Spread(ik) => finger_ik(&mut s, model, ik),
            ClosedFormIk::Planar(ik) => planar_ik(&mut s, model, ik),
        }
        s.push('\n');
    }
    s
}

fn planar_ik(s: &mut String, model: &Model, ik: &PlanarIk) {
    let frame = &model.frames[ik.frame.0].name;
    let id = model_dsl::names::frame_ident(frame);
    let j: Vec<&str> = ik.joints.iter().map(|j| model.joints[j.0].name.as_str()).collect();
    let _ = writeln!(s, "## ik_{id}  (closed form, planar: 2 solutions)");
    comment(
        s,
        "# ",
        &format!(
            "Closed-form inverse kinematics of frame `{frame}`: parallel joints `{}`, `{}`.",
            j[0], j[1]
        ),
    );
    let r = &ik.r0;
    let (l1, l2) = ik.lengths();
    let lines = [
        format!(
            "w = R0^T (p - t0), R0 = [{:?}, {:?}, {:?}], t0 = {:?}",
            r[0], r[1], r[2], ik.t0
        ),
        format!("off_plane = w_z - c, c = {:?}", ik.c),
        format!("d = (w_x^2 + w_y^2 - L1^2 - L2^2) / (2 L1 L2), L1 = {l1:?}, L2 = {l2:?}"),
        format!(
            "psi = elbow * atan2(sqrt(1 - d^2), d) + tau1 - gamma, tau1 = {:?}, gamma = {:?}",
            ik.t1[1].atan2(ik.t1[0]),
            ik.m2[1].atan2(ik.m2[0])
        ),
        format!("a2 = s (psi - beta), s = {:?}, beta = {:?}", ik.s, ik.beta),
        format!(
            "a1 = atan2(w_y, w_x) - atan2(t1_y + sin(psi) m_x + cos(psi) m_y, t1_x + cos(psi) m_x - sin(psi) m_y), t1 = {:?}, m = {:?}",
            ik.t1, ik.m2
        ),
        format!(
            "{} = {:?} a1, {} = {:?} a2, each wrapped by 2 pi to nearest the middle of its range",
            j[0], ik.signs[0], j[1], ik.signs[1]
        ),
    ];
    for l in lines {
        comment(s, "", &l);
    }
}

fn finger_ik(s: &mut String, model: &Model, ik: &FingerIk) {
    let frame = &model.frames[ik.frame.0].name;
    let id = model_dsl::names::frame_ident(frame);
    let j: Vec<&str> = ik.joints.iter().map(|j| model.joints[j.0].name.as_str()).collect();
    let _ = writeln!(s, "## ik_{id}  (closed form: 4 solutions)");
    comment(
        s,
        "# ",
        &format!(
            "Closed-form inverse kinematics of frame `{frame}`: spread `{}`, inner `{}`, outer `{}`.",
            j[0], j[1], j[2]
        ),
    );
    let r = &ik.r0;
    let (l2, l3) = (ik.t2[0].hypot(ik.t2[1]), ik.m3[0].hypot(ik.m3[1]));
    let lines = [
        format!(
            "w = R0^T (p - t0), R0 = [{:?}, {:?}, {:?}], t0 = {:?}",
            r[0], r[1], r[2], ik.t0
        ),
        format!("rho = branch * sqrt(w_x^2 + w_y^2 - c^2), c = {:?}", ik.c),
        format!("a1 = atan2(w_y, w_x) - phi_n - atan2(rho, c), phi_n = {:?}", ik.phi_n),
        format!("x = rho - rho0, y = w_z - zeta0, rho0 = {:?}, zeta0 = {:?}", ik.rho0, ik.zeta0),
        format!("d = (x^2 + y^2 - L2^2 - L3^2) / (2 L2 L3), L2 = {l2:?}, L3 = {l3:?}"),
        format!(
            "psi = elbow * atan2(sqrt(1 - d^2), d) + tau2 - gamma3, tau2 = {:?}, gamma3 = {:?}",
            ik.t2[1].atan2(ik.t2[0]),
            ik.m3[1].atan2(ik.m3[0])
        ),
        format!("a3 = s (psi - beta), s = {:?}, beta = {:?}", ik.s, ik.beta),
        format!(
            "a2 = phi_a + sigma atan2(y, x) - atan2(t2_y + sin(psi) m3_x + cos(psi) m3_y, t2_x + cos(psi) m3_x - sin(psi) m3_y), phi_a = {:?}, sigma = {:?}, t2 = {:?}, m3 = {:?}",
            ik.phi_a, ik.sigma, ik.t2, ik.m3
        ),
        format!(
            "{} = {:?} a1, {} = {:?} a2, {} = {:?} a3, each wrapped by 2 pi to nearest the middle of its range",
            j[0], ik.signs[0], j[1], ik.signs[1], j[2], ik.signs[2]
        ),
    ];
    for l in lines {
        comment(s, "", &l);
    }
}
