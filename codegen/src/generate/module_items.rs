//! Two items of every model module that are not kernels: the `Params`
//! struct of runtime parameters and each kernel's docs (its op-count
//! sentence, the formulation choice and the units of its arguments).

use crate::derive::Derived;
use crate::emit::rust;
use crate::kernel::Kernel;
use model_dsl::Precision;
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
