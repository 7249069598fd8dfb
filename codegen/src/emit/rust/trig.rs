//! The f32 kernels' trigonometry provider (`[model] trig`, build.rs
//! `Config::trig`).
//!
//! Every `f32` call of `sinf`, `cosf`, `sincosf` and `atan2f` is printed as
//! `trig::<fn>`, and each module holding such a call gets one `use` naming
//! the provider: `use modelc_runtime::trig;` (the default: f32 and integer
//! arithmetic only), `use libm as trig;`, or the user's module
//! (`use crate::board::trig;`). Switching providers changes that one line
//! per module and nothing else. `f64` kernels always call `libm`.

use model_dsl::{Precision, Trig};
use proc_macro2::{TokenStream, TokenTree};
use quote::{format_ident, quote};

/// The functions a provider offers (the f32 names without the `f`).
const PROVIDED: [&str; 4] = ["sin", "cos", "sincos", "atan2"];

/// Whether `base` (`"sin"`, ...) goes through the provider in `float`.
pub(super) fn provided(float: Precision, base: &str) -> bool {
    float == Precision::F32 && PROVIDED.contains(&base)
}

/// The alias every provided call is printed through.
pub(super) const ALIAS: &str = "trig";

/// Whether tokens call through the alias (`trig::...`).
fn calls_alias(tokens: &TokenStream) -> bool {
    let mut prev_alias = false;
    for t in tokens.clone() {
        match &t {
            TokenTree::Group(g) => {
                if calls_alias(&g.stream()) {
                    return true;
                }
                prev_alias = false;
            }
            TokenTree::Ident(i) => prev_alias = i == ALIAS,
            TokenTree::Punct(p) => {
                if prev_alias && p.as_char() == ':' {
                    return true;
                }
                prev_alias = false;
            }
            TokenTree::Literal(_) => prev_alias = false,
        }
    }
    false
}

/// The `use` of the provider for a module whose items are `items`
/// (nothing when they make no provided call).
pub fn trig_use(trig: &Trig, items: &TokenStream) -> TokenStream {
    if !calls_alias(items) {
        return quote!();
    }
    let alias = format_ident!("{}", ALIAS);
    let path: Vec<proc_macro2::Ident> = match trig {
        Trig::Fast => vec![format_ident!("modelc_runtime"), format_ident!("trig")],
        Trig::Libm => vec![format_ident!("libm")],
        // validated by the front end: ASCII identifiers joined by `::`
        Trig::Path(p) => p.split("::").map(|s| format_ident!("{}", s)).collect(),
    };
    let doc = format!(
        " The provider of `sinf`, `cosf`, `sincosf` and `atan2f` (model file `trig = \"{}\"`).",
        trig.name()
    );
    if path.last().is_some_and(|l| l == ALIAS) {
        quote!(#[doc = #doc] use #(#path)::*;)
    } else {
        quote!(#[doc = #doc] use #(#path)::* as #alias;)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_use_is_there_only_when_called() {
        let with = quote!(
            fn f(x: f32) -> f32 {
                let (s, c) = trig::sincosf(x);
                s + c
            }
        );
        let without = quote!(
            fn f(x: f32) -> f32 {
                libm::sqrtf(x) + trig
            }
        );
        assert!(trig_use(&Trig::Fast, &without).is_empty());
        let u = trig_use(&Trig::Fast, &with).to_string();
        assert!(u.ends_with("use modelc_runtime :: trig ;"), "{u}");
        let u = trig_use(&Trig::Libm, &with).to_string();
        assert!(u.ends_with("use libm as trig ;"), "{u}");
        let u = trig_use(&Trig::Path("crate::board::cordic".into()), &with).to_string();
        assert!(u.ends_with("use crate :: board :: cordic as trig ;"), "{u}");
        assert!(provided(Precision::F32, "sincos") && !provided(Precision::F64, "sin"));
        assert!(!provided(Precision::F32, "sqrt"));
    }
}
