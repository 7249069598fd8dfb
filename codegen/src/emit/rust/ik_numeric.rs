//! Numeric full-pose inverse kinematics to Rust: for each frame of
//! `[outputs] ik_numeric`, a `const IK_<FRAME>_OPTIONS` (the model's joint
//! limits and default settings) and an `ik_<frame>` that calls the
//! runtime's damped-least-squares solver (`modelc_runtime::solve_pose`)
//! with the module's own `fk_<frame>` and `jacobian_<frame>` at the
//! model's fixed `N`. The solver's mathematics is in the runtime's `ik`
//! module docs; nothing here is derived.

use super::literal::{float_literal, float_name, float_type, EmitError};
use super::text::doc_attrs;
use crate::kernel::Kernel;
use crate::sym::Ctx;
use model_dsl::{Model, Precision};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// What the emitter needs to know of one frame of `ik_numeric`.
pub struct NumericIkFrame {
    /// The frame's name in the model file.
    pub name: String,
    /// Its Rust identifier (`fk_<ident>`, `ik_<ident>`).
    pub ident: String,
    /// How many coordinates move it (non-zero columns of its Jacobian).
    pub moving: usize,
}

/// The frames of `[outputs] ik_numeric`, with the number of coordinates
/// that move each: the columns of its `jacobian_<frame>` kernel (among
/// `kernels`, `n` coordinates) that are not identically zero.
pub fn numeric_ik_frames(model: &Model, cx: &Ctx, kernels: &[Kernel], n: usize) -> Vec<NumericIkFrame> {
    model
        .outputs
        .ik_numeric
        .iter()
        .map(|&f| {
            let name = model.frames[f.0].name.clone();
            let ident = model_dsl::names::frame_ident(&name);
            let jac = format!("jacobian_{ident}");
            let moving = kernels.iter().find(|k| k.name == jac).map_or(n, |k| {
                (0..n)
                    .filter(|&c| (0..6).any(|r| k.exprs.get(r * n + c).is_some_and(|&e| !cx.is_zero(e))))
                    .count()
            });
            NumericIkFrame { name, ident, moving }
        })
        .collect()
}

/// The limits of the `n` coordinates: the independent joints', in order
/// (if they were not the coordinates, which nothing known does, every
/// coordinate is left unlimited).
pub fn coordinate_limits(model: &Model, n: usize) -> Vec<Option<(f64, f64)>> {
    let independent = model.independent_joints();
    if independent.len() == n {
        independent.iter().map(|j| model.joints[j.0].limits).collect()
    } else {
        vec![None; n]
    }
}

/// The default settings of the generated solvers (documented on each
/// `IK_<FRAME>_OPTIONS`): tolerances (m, rad), damping (m), iteration cap,
/// and the orientation weight (m/rad) of a frame that at least six
/// coordinates move (0, position only, for fewer).
pub struct NumericIkDefaults {
    /// Position and angle tolerance: f64 1e-9, f32 1e-4.
    pub tolerance: f64,
    /// `lambda` (m), the bias of the error-dependent damping.
    pub damping: f64,
    /// Iteration cap of one attempt.
    pub max_iterations: u32,
    /// Attempts from spread starts after the first fails.
    pub restarts: u32,
    /// `w_o` (m/rad) when the frame can reach every orientation locally.
    pub orientation_weight: f64,
}

/// The defaults for a precision.
pub fn numeric_ik_defaults(float: Precision) -> NumericIkDefaults {
    NumericIkDefaults {
        tolerance: match float {
            Precision::F64 => 1e-9,
            Precision::F32 => 1e-4,
        },
        damping: 1e-4,
        max_iterations: 200,
        restarts: 8,
        orientation_weight: 0.1,
    }
}

/// The items of a precision module for the frames of `ik_numeric`
/// (nothing when there are none). `limits` are the coordinates' limits
/// (rad or m; `None`: unlimited), `n` their number, `params` whether the
/// module's kernels take `p: &Params`.
pub fn numeric_ik_items(
    frames: &[NumericIkFrame],
    limits: &[Option<(f64, f64)>],
    n: usize,
    params: bool,
    float: Precision,
) -> Result<TokenStream, EmitError> {
    let mut out = TokenStream::new();
    let ty = float_type(float);
    let lit = |what: &str, v: f64| {
        float_literal(float, v).map_err(|value| EmitError {
            what: format!("numeric IK, {what}"),
            float,
            value,
        })
    };
    let def = numeric_ik_defaults(float);
    let nn = proc_macro2::Literal::usize_unsuffixed(n);
    let bound = |lo: bool| -> Result<Vec<TokenStream>, EmitError> {
        (0..n)
            .map(|k| match limits.get(k).copied().flatten() {
                Some((a, b)) => lit("joint limit", if lo { a } else { b }).map(|l| quote!(#l)),
                None if lo => Ok(quote!(#ty::NEG_INFINITY)),
                None => Ok(quote!(#ty::INFINITY)),
            })
            .collect()
    };
    let (lower, upper) = (bound(true)?, bound(false)?);
    let limit_text = if limits.iter().all(Option::is_none) {
        "none (every coordinate unlimited)".to_string()
    } else {
        "the model file's joint limits (coordinates without limits unlimited)".to_string()
    };
    for f in frames {
        let full = f.moving >= 6;
        let wo = if full { def.orientation_weight } else { 0.0 };
        let (tol, lam, wo_l, one) = (
            lit("tolerance", def.tolerance)?,
            lit("damping", def.damping)?,
            lit("orientation weight", wo)?,
            lit("1", 1.0)?,
        );
        let cap = def.max_iterations;
        let restarts = def.restarts;
        let id = &f.ident;
        let cname = format_ident!("IK_{}_OPTIONS", id.to_uppercase());
        let fname = format_ident!("ik_{}", id);
        let (fk, jac) = (format_ident!("fk_{}", id), format_ident!("jacobian_{}", id));
        let weight_doc = if full {
            format!(
                "`orientation_weight` {wo} m/rad ({} of the {n} coordinates move the frame: the full pose is solved)",
                f.moving
            )
        } else {
            format!("`orientation_weight` 0 (only {} of the {n} coordinates move the frame, fewer than the 6 of a pose: the orientation is left free and reported in `orientation_residual`; set a weight to trade position for orientation)", f.moving)
        };
        let cdoc = doc_attrs(&[
            format!("Default settings of [`{fname}`] for frame `{}`.", f.name),
            format!(
                "`tolerance` {:e} m, `angle_tolerance` {:e} rad, `position_weight` 1, {weight_doc}, `damping` {} m, `max_iterations` {cap} per attempt, `restarts` {restarts}; `lower` and `upper`: {limit_text} (each in its coordinate's SI unit: rad, m or 1/m).",
                def.tolerance, def.tolerance, def.damping
            ),
        ]);
        let fdoc = doc_attrs(&[
            format!("Numeric inverse kinematics of frame `{}`'s pose: joint coordinates `q` ({n}) that put the frame at `target` (4 x 4 homogeneous transform, row-major, base frame, m), from the start `q0`.", f.name),
            format!("Damped least squares on the 6-D pose error (position `p* - p(q)`, orientation the rotation vector of `R* R(q)^T`), with this module's `{fk}` and `{jac}` (`modelc_runtime::solve_pose`; Siciliano et al., Robotics, section 3.7). Pass [`{cname}`] for the defaults (the model's joint limits) or a modified copy."),
            "Returns the solution (within the limits), the position (m) and orientation (rad) residuals, the iterations taken, whether every weighted part met its tolerance and the attempt that gave it. Never NaN for finite inputs, never panics, no allocation.".to_string(),
            format!(
                "Cost ({}): per iteration one `{fk}`, one `{jac}` and a 6 x 6 Cholesky solve (6 `sqrt`) plus an `atan2` and a `sqrt` for the orientation error; at most `(restarts + 1) (max_iterations + 1)` evaluations of the error (an attempt that stalls, its error not halving in 20 steps, ends early and the next starts elsewhere in the limits).",
                float_name(float)
            ),
        ]);
        let (sig_p, fk_call, jac_call) = if params {
            (
                quote!(p: &Params,),
                quote!(|q: &[#ty; #nn]| #fk(q, p)),
                quote!(|q: &[#ty; #nn]| #jac(q, p)),
            )
        } else {
            (quote!(), quote!(#fk), quote!(#jac))
        };
        out.extend(quote! {
            #cdoc
            pub const #cname: modelc_runtime::PoseOptions<#ty, #nn> = modelc_runtime::PoseOptions {
                tolerance: #tol,
                angle_tolerance: #tol,
                position_weight: #one,
                orientation_weight: #wo_l,
                damping: #lam,
                max_iterations: #cap,
                restarts: #restarts,
                lower: [#(#lower),*],
                upper: [#(#upper),*],
            };
            #fdoc
            pub fn #fname(
                target: &[[#ty; 4]; 4],
                q0: &[#ty; #nn],
                #sig_p
                opts: &modelc_runtime::PoseOptions<#ty, #nn>,
            ) -> modelc_runtime::PoseResult<#ty, #nn> {
                modelc_runtime::solve_pose(#fk_call, #jac_call, target, q0, opts)
            }
        });
    }
    Ok(out)
}
