//! The items of every model module that are not kernels: the `Params`
//! struct of runtime parameters, each kernel's docs (its op-count
//! sentence, the formulation choice and the units of its arguments) and
//! the index of the kernels at the top of each precision module.

use crate::derive::Derived;
use crate::emit::rust;
use crate::kernel::Kernel;
use model_dsl::{Model, Precision};
use quote::{format_ident, quote};

pub(super) fn params_struct(d: &Derived, float: Precision) -> Result<proc_macro2::TokenStream, rust::EmitError> {
    let ty = rust::float_type(float);
    let model = d.low.model;
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    for (p, s) in model.params.iter().zip(&d.low.param_syms) {
        if let Some(s) = s {
            let f = format_ident!("{}", d.cx.sym_name(*s));
            // the model's text as inert Markdown: no doctest, HTML or link of its own
            let doc = rust::doc_attrs(&[format!(
                "{} ({}). {}",
                rust::inert_markdown(&p.name),
                p.quantity.si_unit(),
                rust::inert_markdown(&p.doc)
            )]);
            fields.push(quote!(#doc pub #f: #ty,));
            let v = rust::float_literal(float, p.value).map_err(|value| rust::EmitError {
                what: format!("the default of runtime parameter `{}`", p.name),
                float,
                value,
            })?;
            defaults.push(quote!(#f: #v,));
        }
    }
    if fields.is_empty() {
        return Ok(quote!());
    }
    Ok(quote! {
        /// Runtime parameters, passed to every kernel; `Default` holds the model file's values (SI units).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params { #(#fields)* }
        impl Default for Params {
            fn default() -> Self { Params { #(#defaults)* } }
        }
    })
}

/// What a function's docs add to its kernel's: the operation count after
/// CSE (one line; [`OpCount::total`] includes the special functions) and
/// the units of the arguments (for the `# Arguments` list).
pub(super) fn op_doc(k: &Kernel, d: &Derived) -> rust::Docs {
    use model_dsl::JointKind as Kind;
    let c = k.op_count(&d.cx);
    let extra = vec![format!("Operation count after CSE: {}.", c.sentence())];
    // units of the coordinates, by kind, for q and its derivatives and forces
    let model = d.low.model;
    let mut kinds: Vec<Kind> = Vec::new();
    for j in model.independent_joints() {
        let kind = model.joints[j.0].kind;
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    let unit = |order: usize| -> String {
        let one = |k: Kind| -> &'static str {
            let u = match k {
                Kind::Revolute => ["rad", "rad/s", "rad/s^2", "N m"],
                Kind::Prismatic => ["m", "m/s", "m/s^2", "N"],
                Kind::Curvature => ["1/m", "1/(m s)", "1/(m s^2)", "N m^2"],
                Kind::Generic => ["SI", "SI", "SI", "SI"],
            };
            u[order]
        };
        let kind_name = |k: Kind| match k {
            Kind::Revolute => "revolute",
            Kind::Prismatic => "prismatic",
            Kind::Curvature => "curvature",
            Kind::Generic => "other",
        };
        match kinds.as_slice() {
            [k] => one(*k).to_string(),
            ks => {
                let each: Vec<String> = ks.iter().map(|&k| format!("{} for {}", one(k), kind_name(k))).collect();
                format!("{} coordinates", each.join(", "))
            }
        }
    };
    let mut units: Vec<(String, String)> = ["q", "qd", "qdd", "tau"]
        .iter()
        .enumerate()
        .map(|(i, a)| (a.to_string(), unit(i)))
        .collect();
    for (a, u) in [
        ("wrench", "N and N m"),
        ("arc", "m"),
        ("pressure", "Pa"),
        ("lengths", "m"),
        ("dp", "m"),
        ("lambda", "m"),
    ] {
        units.push((a.to_string(), u.to_string()));
    }
    rust::Docs { extra, units }
}

/// The module's index: each function with its summary's first sentence
/// (links relative to the model's module, where the outer docs of the
/// precision module `module` resolve).
pub(super) fn kernel_index(d: &Derived, model: &Model, module: &str) -> String {
    // the first sentence: up to the first ". " outside a code span
    let first = |s: &str| {
        let mut in_code = false;
        for (i, c) in s.char_indices() {
            match c {
                '`' => in_code = !in_code,
                '.' if !in_code && s[i + 1..].starts_with(' ') => return s[..=i].to_string(),
                _ => {}
            }
        }
        s.to_string()
    };
    let mut lines: Vec<String> = d
        .kernels
        .iter()
        .map(|k| format!("- [`{0}`]({module}::{0}): {1}", k.name, first(&k.summary)))
        .collect();
    let frame = |f: &model_dsl::FrameId| model_dsl::names::frame_ident(&model.frames[f.0].name);
    for f in &model.outputs.ik_closed_form {
        let f = frame(f);
        lines.push(format!(
            "- [`ik_{f}`]({module}::ik_{f}): closed-form inverse kinematics of frame `{f}`'s position."
        ));
    }
    for f in &model.outputs.ik_numeric {
        let f = frame(f);
        lines.push(format!(
            "- [`ik_{f}`]({module}::ik_{f}): numeric inverse kinematics of frame `{f}`'s pose."
        ));
    }
    lines.join("\n")
}
