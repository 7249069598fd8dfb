//! Closed-form finger inverse kinematics to Rust: the `IkStatus` and
//! `IkSolution` items of a precision module and one `ik_<frame>` function
//! per frame, from the constants `FingerIk` of `kernel::ik` (derived in
//! `mechanics::finger_ik`); two-joint frames (`PlanarIk`) are written by
//! `ik_planar`.
//!
//! Unlike the kernels these functions branch (four solutions, a status
//! each), so they are written from a fixed template with the model's
//! constants as literals. Nothing in them indexes, divides by a value that
//! can be zero or passes `sqrt` a negative argument: every output is
//! finite for every input (a non-finite target is `Unreachable`, with
//! zero angles).

use super::literal::{float_literal, float_name, float_type, libm_fn, EmitError};
use super::text::doc_attrs;
use crate::kernel::ik::{ClosedFormIk, FingerIk};
use model_dsl::{Model, Precision};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Tolerance of the status tests, relative: `f64` 1e-9, `f32` 1e-4 (about
/// 1000 rounding errors of `D`, the elbow cosine).
pub fn ik_eps(float: Precision) -> f64 {
    match float {
        Precision::F64 => 1e-9,
        Precision::F32 => 1e-4,
    }
}

/// The `libm` calls of one `ik_<frame>` call (all four solutions; fewer
/// for an unreachable target), for the docs.
pub const IK_CALLS: &str =
    "at most 17 `atan2`, 5 `sqrt`, 4 `sincos`, 12 `round`, 8 `fabs`, 4 `fmin` and 4 `fmax` calls";

/// `sum coef_i var_i + constant`, dropping zero terms and unit factors.
pub(super) fn lincomb(float: Precision, terms: &[(f64, TokenStream)], constant: f64) -> Result<TokenStream, f64> {
    let mut out = TokenStream::new();
    let mut first = true;
    for (c, v) in terms.iter().filter(|(c, _)| *c != 0.0) {
        let mag = c.abs();
        let term = if mag == 1.0 {
            v.clone()
        } else {
            let l = float_literal(float, mag)?;
            quote!(#l * #v)
        };
        out = match (first, *c < 0.0) {
            (true, false) => term,
            (true, true) => quote!(-#term),
            (false, false) => quote!(#out + #term),
            (false, true) => quote!(#out - #term),
        };
        first = false;
    }
    if constant != 0.0 || first {
        let l = float_literal(float, constant.abs())?;
        out = match (first, constant < 0.0) {
            (true, false) => quote!(#l),
            (true, true) => quote!(-#l),
            (false, false) => quote!(#out + #l),
            (false, true) => quote!(#out - #l),
        };
    }
    Ok(out)
}

/// The result types, once per precision module: `IkStatus` and
/// `IkSolution`, defined once in `modelc_runtime` (a re-export and an alias).
pub fn ik_items(float: Precision) -> TokenStream {
    let ty = float_type(float);
    quote! {
        pub use modelc_runtime::IkStatus;

        /// One closed-form inverse kinematics solution: joint angles (rad)
        /// of the spread, inner and outer joints, and how it came out.
        pub type IkSolution = modelc_runtime::IkSolution<#ty, 3>;
    }
}

/// The items and functions of a precision module for the frames of
/// `[outputs] ik_closed_form` (nothing when there are none).
pub fn ik_module_items(model: &Model, iks: &[ClosedFormIk], float: Precision) -> Result<TokenStream, EmitError> {
    if iks.is_empty() {
        return Ok(TokenStream::new());
    }
    let items = ik_items(float);
    let planar_items = if iks.iter().any(|ik| matches!(ik, ClosedFormIk::Planar(_))) {
        super::ik_planar::planar_items(float)
    } else {
        TokenStream::new()
    };
    let fns = iks
        .iter()
        .map(|ik| match ik {
            ClosedFormIk::Spread(ik) => ik_function(model, ik, float),
            ClosedFormIk::Planar(ik) => super::ik_planar::planar_function(model, ik, float),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(quote!(#items #planar_items #(#fns)*))
}

/// The doc lines of `ik_<frame>`.
fn ik_doc(model: &Model, ik: &FingerIk, float: Precision) -> Vec<String> {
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
    vec![
        format!("Closed-form inverse kinematics of frame `{frame}`'s origin: the angles of the spread joint `{}`, the inner joint `{}` and the outer joint `{}` (rad) that put it at `target` (m, base frame).", j(0), j(1), j(2)),
        "The chain is a spread joint followed by two parallel joints, solved by `atan2` and the law of cosines (the derivation is in the docs of the compiler's `mechanics::finger_ik` and in the equation listing). Returns the four solutions, in the order (spread branch `rho >= 0`, elbow `+`), (`rho >= 0`, elbow `-`), (`rho <= 0`, elbow `+`), (`rho <= 0`, elbow `-`): `rho` is the target's signed distance from the spread axis in the finger's plane, the elbow sign that of the outer joint's bend. Each angle is the representative nearest the middle of its joint's range.".to_string(),
        format!(
            "Status: `Unreachable` (angles zero) when the target is out of reach or not finite; `OutsideLimits` outside {}; `Singular` within {:e} of a straight or folded elbow (cosine) or of the spread axis (relative to the link lengths); otherwise `Ok`. Never NaN, never panics.",
            if limits.is_empty() { "no limits (none set)".to_string() } else { limits.join(", ") },
            ik_eps(float)
        ),
        format!("Cost ({}): {IK_CALLS}.", float_name(float)),
    ]
}

/// `ik_<ident>(target) -> [IkSolution; 4]`.
fn ik_function(model: &Model, ik: &FingerIk, float: Precision) -> Result<TokenStream, EmitError> {
    let ident = model_dsl::names::frame_ident(&model.frames[ik.frame.0].name);
    let ident = ident.as_str();
    let doc = doc_attrs(&ik_doc(model, ik, float));
    let lit = |what: &str, v: f64| {
        float_literal(float, v).map_err(|value| EmitError {
            what: format!("closed-form IK of `{ident}`, {what}"),
            float,
            value,
        })
    };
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
    let lin = |what: &str, terms: &[(f64, TokenStream)], k: f64| {
        lincomb(float, terms, k).map_err(|value| EmitError {
            what: format!("closed-form IK of `{ident}`, {what}"),
            float,
            value,
        })
    };
    let (px, py, pz) = (quote!(px), quote!(py), quote!(pz));
    let dx = lin("t0", &[(1.0, px)], -ik.t0[0])?;
    let dy = lin("t0", &[(1.0, py)], -ik.t0[1])?;
    let dz = lin("t0", &[(1.0, pz)], -ik.t0[2])?;
    let (vx, vy, vz) = (quote!(dx), quote!(dy), quote!(dz));
    let w: Vec<TokenStream> = (0..3)
        .map(|i| {
            lin(
                "R0",
                &[(r[0][i], vx.clone()), (r[1][i], vy.clone()), (r[2][i], vz.clone())],
                0.0,
            )
        })
        .collect::<Result<_, _>>()?;
    let (wxe, wye, wze) = (&w[0], &w[1], &w[2]);
    let l2sq = ik.t2[0] * ik.t2[0] + ik.t2[1] * ik.t2[1];
    let l3sq = ik.m3[0] * ik.m3[0] + ik.m3[1] * ik.m3[1];
    let scale = l2sq.sqrt() + l3sq.sqrt() + ik.c.abs() + ik.rho0.abs() + ik.zeta0.abs();
    let eps = ik_eps(float);
    let c = lit("c", ik.c)?;
    let lsum = lit("L2^2 + L3^2", l2sq + l3sq)?;
    let inv2l = lit("1 / (2 L2 L3)", 1.0 / (2.0 * l2sq.sqrt() * l3sq.sqrt()))?;
    let eps_t = lit("tolerance", eps)?;
    let eps_len = lit("length tolerance", eps * scale)?;
    let err = |what: &str, value: f64| EmitError {
        what: format!("closed-form IK of `{ident}`, {what}"),
        float,
        value,
    };
    let (wraps, status) = wraps_and_status(float, &ik.signs, &ik.limits, eps, &err)?;
    let zero = lit("0", 0.0)?;
    let rho2_e = lin("c^2", &[(1.0, quote!(wx * wx)), (1.0, quote!(wy * wy))], -ik.c * ik.c)?;
    let one = lit("1", 1.0)?;
    let a1_mid = lit(
        "spread middle",
        ik.signs[0] * ik.limits[0].map(|(lo, hi)| 0.5 * (lo + hi)).unwrap_or(0.0),
    )?;
    let y_e = lin("zeta0", &[(1.0, quote!(wz))], -ik.zeta0)?;
    let x_e = lin("rho0", &[(1.0, quote!(rho))], -ik.rho0)?;
    let a1_e = lin(
        "phi_n",
        &[(1.0, quote!(azimuth)), (-1.0, quote!(#atan2(rho, #c)))],
        -ik.phi_n,
    )?;
    let psi_e = lin(
        "tau2 - gamma3",
        &[(1.0, quote!(elbow * #atan2(#sqrt(#one - d * d), d)))],
        ik.t2[1].atan2(ik.t2[0]) - ik.m3[1].atan2(ik.m3[0]),
    )?;
    let a3_e = lin("s", &[(ik.s, quote!(psi))], -ik.s * ik.beta)?;
    let (cp, sp) = (quote!(c_psi), quote!(s_psi));
    let rx_e = lin("t2, m3", &[(ik.m3[0], cp.clone()), (-ik.m3[1], sp.clone())], ik.t2[0])?;
    let ry_e = lin("t2, m3", &[(ik.m3[0], sp), (ik.m3[1], cp)], ik.t2[1])?;
    let a2_e = lin(
        "phi_a",
        &[(ik.sigma, quote!(#atan2(y, x))), (-1.0, quote!(#atan2(ry, rx)))],
        ik.phi_a,
    )?;
    Ok(quote! {
        #doc
        pub fn #name(target: &[#ty; 3]) -> [IkSolution; 4] {
            let [px, py, pz] = *target;
            // the target in the spread joint's frame: w = R0^T (p - t0)
            let (dx, dy, dz) = (#dx, #dy, #dz);
            let (wx, wy, wz) = (#wxe, #wye, #wze);
            // spread: |w_xy|^2 = c^2 + rho^2 (false for NaN)
            let rho2 = #rho2_e;
            let reach_spread = rho2 >= -#eps_len * #eps_len && wz.is_finite();
            let rho_abs = #sqrt(if rho2 > #zero { rho2 } else { #zero });
            let on_axis = rho_abs <= #eps_len;
            let azimuth = #atan2(wy, wx);
            let y = #y_e;
            let solve = |branch: #ty, elbow: #ty| -> IkSolution {
                let rho = branch * rho_abs;
                let x = #x_e;
                // law of cosines: d = cos of the elbow angle
                let d = (x * x + y * y - #lsum) * #inv2l;
                if !(reach_spread && #fabs(d) <= #one + #eps_t) {
                    return IkSolution { q: [#zero; 3], status: IkStatus::Unreachable };
                }
                let d = #fmax(-#one, #fmin(d, #one));
                let straight = #one - #fabs(d) <= #eps_t;
                // on the spread axis any spread angle works: the middle of its range
                let a1 = if on_axis { #a1_mid } else { #a1_e };
                let psi = #psi_e;
                let a3 = #a3_e;
                let (s_psi, c_psi) = #sincos(psi);
                let (rx, ry) = (#rx_e, #ry_e);
                let a2 = #a2_e;
                #(#wraps)*
                let status = #status;
                IkSolution { q: [q1, q2, q3], status }
            };
            [solve(#one, #one), solve(#one, -#one), solve(-#one, #one), solve(-#one, -#one)]
        }
    })
}

/// The wrap of each joint angle `a<k>` (times its sign) to `q<k>`, the
/// representative nearest the middle of its range, and the status of a
/// reachable solution: `OutsideLimits` when an angle is outside its range
/// (widened by `eps`), else `Singular` when `straight || on_axis`, else
/// `Ok`. Shared by the three-joint and the planar closed forms.
pub(super) fn wraps_and_status(
    float: Precision,
    signs: &[f64],
    limits: &[Option<(f64, f64)>],
    eps: f64,
    err: &dyn Fn(&str, f64) -> EmitError,
) -> Result<(Vec<TokenStream>, TokenStream), EmitError> {
    let lit = |what: &str, v: f64| float_literal(float, v).map_err(|value| err(what, value));
    let round = libm_fn(float, "round");
    let two_pi = lit("2 pi", 2.0 * core::f64::consts::PI)?;
    let mut wraps = Vec::new();
    let mut inside = Vec::new();
    for (k, (&sign, lim)) in signs.iter().zip(limits).enumerate() {
        let raw = format_ident!("a{}", k + 1);
        let q = format_ident!("q{}", k + 1);
        let v = lincomb(float, &[(sign, quote!(#raw))], 0.0).map_err(|value| err("joint sign", value))?;
        let turns = lincomb(
            float,
            &[(1.0, quote!(v))],
            -lim.map(|(lo, hi)| 0.5 * (lo + hi)).unwrap_or(0.0),
        )
        .map_err(|value| err("limits' middle", value))?;
        // the representative nearest the middle of the joint's range
        wraps.push(quote! {
            let #q = {
                let v = #v;
                v - #two_pi * #round((#turns) / #two_pi)
            };
        });
        if let Some((lo, hi)) = lim {
            let lo = lit("lower limit", lo - eps)?;
            let hi = lit("upper limit", hi + eps)?;
            inside.push(quote!((#lo..=#hi).contains(&#q)));
        }
    }
    let singular = quote! {
        if straight || on_axis {
            IkStatus::Singular
        } else {
            IkStatus::Ok
        }
    };
    let status = if inside.is_empty() {
        singular
    } else {
        quote! {
            if !(#(#inside)&&*) {
                IkStatus::OutsideLimits
            } else #singular
        }
    };
    Ok((wraps, status))
}
