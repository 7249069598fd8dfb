//! Closed-form inverse kinematics of a two-joint (planar) finger to Rust:
//! the `IkSolution2` and `IkPlanar` items of a precision module and one
//! `ik_<frame>` function per frame, from the constants
//! `PlanarIk` of `kernel::ik` (derived in `mechanics::planar_ik`). The
//! status enum is the three-joint one of [`super::ik`].
//!
//! Like the three-joint template, nothing here indexes, divides by a value
//! that can be zero or passes `sqrt` a negative argument: every output is
//! finite for every input.

use super::ik::{ik_eps, lincomb, wraps_and_status};
use super::literal::{float_literal, float_name, float_type, libm_fn, EmitError};
use super::text::doc_attrs;
use crate::kernel::ik::PlanarIk;
use model_dsl::{Model, Precision};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The `libm` calls of one two-joint `ik_<frame>` call (both solutions).
pub const PLANAR_IK_CALLS: &str =
    "at most 4 `atan2`, 1 `sqrt`, 2 `sincos`, 4 `round`, 3 `fabs`, 1 `fmin` and 1 `fmax` calls";

/// The solution and result types of two-joint fingers, once per
/// precision module (with [`super::ik_items`]): aliases of the types
/// `modelc_runtime` defines once.
pub(super) fn planar_items(float: Precision) -> TokenStream {
    let ty = float_type(float);
    quote! {
        /// One closed-form inverse kinematics solution of a two-joint
        /// (planar) finger: the angles (rad) of its first and second joints,
        /// and how it came out.
        pub type IkSolution2 = modelc_runtime::IkSolution<#ty, 2>;

        /// The closed-form inverse kinematics of a two-joint (planar)
        /// finger: both elbow branches and the target's distance from the
        /// plane of motion.
        pub type IkPlanar = modelc_runtime::IkPlanar<#ty>;
    }
}

/// The doc lines of a two-joint `ik_<frame>`.
fn planar_doc(model: &Model, ik: &PlanarIk, float: Precision) -> Vec<String> {
    let frame = &model.frames[ik.frame.0].name;
    let j = |k: usize| model.joints[ik.joints[k].0].name.clone();
    let limits: Vec<String> = ik
        .joints
        .iter()
        .filter_map(|&jid| {
            let jt = &model.joints[jid.0];
            jt.limits
                .map(|(lo, hi)| format!("`{}` in [{lo:.6}, {hi:.6}] rad", jt.name))
        })
        .collect();
    let (l1, l2) = ik.lengths();
    vec![
        format!("Closed-form inverse kinematics of frame `{frame}`'s origin: the angles of the joints `{}` and `{}` (rad, two parallel axes) that put it at `target` (m, base frame), or at the target's projection on the plane of motion.", j(0), j(1)),
        format!("The origin moves in a plane normal to the joints' axes, on the annulus {:.6} m <= r <= {:.6} m around the first axis (link lengths L1 = {l1:.6} m, L2 = {l2:.6} m). With `r` the projected target's distance from that axis, the law of cosines gives the cosine of the elbow angle, `D = (r^2 - L1^2 - L2^2) / (2 L1 L2)`, and each angle is an `atan2` (Craig, Introduction to Robotics, section 4.6; the derivation is in the docs of the compiler's `mechanics::planar_ik` and in the equation listing). Returns both elbow branches (`+`, then `-`: the sign of the bend) and `off_plane`, the target's signed distance (m) from the plane along the first axis. Each angle is the representative nearest the middle of its joint's range.", (l1 - l2).abs(), l1 + l2),
        format!(
            "Status: `Unreachable` (angles zero) when the projection is outside the annulus or the target is not finite; `OffPlane` when `|off_plane| > plane_tol` (m; NaN counts as exceeded; the angles reach the projection); `OutsideLimits` outside {}; `Singular` within {:e} of a straight or folded elbow (cosine) or of the first axis (relative to the link lengths); otherwise `Ok`. Never NaN, never panics.",
            if limits.is_empty() { "no limits (none set)".to_string() } else { limits.join(", ") },
            ik_eps(float)
        ),
        format!("Cost ({}): {PLANAR_IK_CALLS}.", float_name(float)),
    ]
}

/// `ik_<ident>(target, plane_tol) -> IkPlanar`.
pub(super) fn planar_function(model: &Model, ik: &PlanarIk, float: Precision) -> Result<TokenStream, EmitError> {
    let ident = model_dsl::names::frame_ident(&model.frames[ik.frame.0].name);
    let ident = ident.as_str();
    let doc = doc_attrs(&planar_doc(model, ik, float));
    let err = |what: &str, value: f64| EmitError {
        what: format!("closed-form IK of `{ident}`, {what}"),
        float,
        value,
    };
    let lit = |what: &str, v: f64| float_literal(float, v).map_err(|value| err(what, value));
    let lin =
        |what: &str, terms: &[(f64, TokenStream)], k: f64| lincomb(float, terms, k).map_err(|value| err(what, value));
    let ty = float_type(float);
    let name = format_ident!("ik_{}", ident);
    let (sqrt, atan2, fabs, sincos) = (
        libm_fn(float, "sqrt"),
        libm_fn(float, "atan2"),
        libm_fn(float, "fabs"),
        libm_fn(float, "sincos"),
    );
    let (fmin, fmax) = (libm_fn(float, "fmin"), libm_fn(float, "fmax"));
    let r = &ik.r0;
    let dx = lin("t0", &[(1.0, quote!(px))], -ik.t0[0])?;
    let dy = lin("t0", &[(1.0, quote!(py))], -ik.t0[1])?;
    let dz = lin("t0", &[(1.0, quote!(pz))], -ik.t0[2])?;
    let w: Vec<TokenStream> = (0..3)
        .map(|i| {
            lin(
                "R0",
                &[(r[0][i], quote!(dx)), (r[1][i], quote!(dy)), (r[2][i], quote!(dz))],
                0.0,
            )
        })
        .collect::<Result<_, _>>()?;
    let (wxe, wye, wze) = (&w[0], &w[1], &w[2]);
    let (l1, l2) = ik.lengths();
    let eps = ik_eps(float);
    let scale = l1 + l2 + ik.c.abs();
    let off_e = lin("c", &[(1.0, quote!(wz))], -ik.c)?;
    let lsum = lit("L1^2 + L2^2", l1 * l1 + l2 * l2)?;
    let inv2l = lit("1 / (2 L1 L2)", 1.0 / (2.0 * l1 * l2))?;
    let eps_t = lit("tolerance", eps)?;
    let eps_len2 = lit("length tolerance", (eps * scale) * (eps * scale))?;
    let (zero, one) = (lit("0", 0.0)?, lit("1", 1.0)?);
    let (wraps, limited) = wraps_and_status(float, &ik.signs, &ik.limits, eps, &err)?;
    let a1_mid = lit(
        "first joint's middle",
        ik.signs[0] * ik.limits[0].map(|(lo, hi)| 0.5 * (lo + hi)).unwrap_or(0.0),
    )?;
    let psi_e = lin(
        "tau1 - gamma",
        &[(1.0, quote!(elbow * bend))],
        ik.t1[1].atan2(ik.t1[0]) - ik.m2[1].atan2(ik.m2[0]),
    )?;
    let a2_e = lin("s", &[(ik.s, quote!(psi))], -ik.s * ik.beta)?;
    let rx_e = lin(
        "t1, m",
        &[(ik.m2[0], quote!(c_psi)), (-ik.m2[1], quote!(s_psi))],
        ik.t1[0],
    )?;
    let ry_e = lin(
        "t1, m",
        &[(ik.m2[0], quote!(s_psi)), (ik.m2[1], quote!(c_psi))],
        ik.t1[1],
    )?;
    Ok(quote! {
        #doc
        pub fn #name(target: &[#ty; 3], plane_tol: #ty) -> IkPlanar {
            let [px, py, pz] = *target;
            // the target in the first joint's frame: w = R0^T (p - t0)
            let (dx, dy, dz) = (#dx, #dy, #dz);
            let (wx, wy, wz) = (#wxe, #wye, #wze);
            // signed distance from the plane of motion (false for NaN)
            let off = #off_e;
            let finite = off.is_finite();
            let off_plane = if finite { off } else { #zero };
            let in_plane = #fabs(off_plane) <= plane_tol;
            // law of cosines: d = cos of the elbow angle
            let r2 = wx * wx + wy * wy;
            let d = (r2 - #lsum) * #inv2l;
            let reach = finite && #fabs(d) <= #one + #eps_t;
            let d = #fmax(-#one, #fmin(d, #one));
            let straight = #one - #fabs(d) <= #eps_t;
            // on the first axis any first angle works: the middle of its range
            let on_axis = r2 <= #eps_len2;
            let bend = #atan2(#sqrt(#one - d * d), d);
            let azimuth = #atan2(wy, wx);
            let solve = |elbow: #ty| -> IkSolution2 {
                if !reach {
                    return IkSolution2 { q: [#zero; 2], status: IkStatus::Unreachable };
                }
                let psi = #psi_e;
                let a2 = #a2_e;
                let (s_psi, c_psi) = #sincos(psi);
                let (rx, ry) = (#rx_e, #ry_e);
                let a1 = if on_axis { #a1_mid } else { azimuth - #atan2(ry, rx) };
                #(#wraps)*
                let status = if !in_plane {
                    IkStatus::OffPlane
                } else #limited;
                IkSolution2 { q: [q1, q2], status }
            };
            IkPlanar { solutions: [solve(#one), solve(-#one)], off_plane }
        }
    })
}
