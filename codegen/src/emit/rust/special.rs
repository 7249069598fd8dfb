//! The `S_n` helpers of soft segments: `S_n(x) = j_n(x) / x^n`, written
//! once per model module (its private `special` module, one submodule per
//! precision) and used by the kernels of its precision modules. What they
//! compute and how accurately is [`SPHJ_NOTES`].

use super::literal::{float_literal, float_name, float_type, libm_fn};
use super::text::doc_attrs;
use crate::kernel::Kernel;
use crate::sym::{Ctx, Id, Node, Special};
use model_dsl::{Precision, Trig};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The orders `n` of every `S_n` the kernels use, ascending.
pub fn special_orders(cx: &Ctx, kernels: &[Kernel]) -> Vec<u8> {
    let mut roots: Vec<Id> = Vec::new();
    for k in kernels {
        roots.extend(k.exprs.iter().copied());
        for s in &k.stages {
            roots.extend(s.bindings.iter().map(|b| b.1));
        }
    }
    let mut orders: Vec<u8> = cx
        .reachable(&roots)
        .into_iter()
        .filter_map(|id| match cx.node(id) {
            Node::Fn(Special::SphJ(n), _) => Some(*n),
            _ => None,
        })
        .collect();
    orders.sort_unstable();
    orders.dedup();
    orders
}

/// Below `|x| = sphj_switch(n)` the helper for `S_n` sums its Taylor series (see [`sphj_helper`]).
pub fn sphj_switch(n: u8) -> f64 {
    if n == 0 {
        0.5
    } else {
        n as f64 + 0.5
    }
}

/// Taylor coefficients of `S_n` in `u = x^2`: `c_k = (-1/2)^k / (k! (2n+2k+1)!!)`,
/// as many as make the first omitted term at the switch point smaller than
/// `2^-(p+2) S_n(switch)` (`p` = 24 or 53 mantissa bits).
pub fn sphj_taylor(n: u8, float: Precision) -> Vec<f64> {
    let bits = match float {
        Precision::F32 => 24,
        Precision::F64 => 53,
    };
    let x0 = sphj_switch(n);
    let target = crate::sym::special::sphj(n, x0).abs() * 2f64.powi(-(bits + 2));
    let mut c = 1.0;
    for m in 0..n as u32 {
        c /= (2 * m + 3) as f64;
    }
    let mut out = vec![c];
    for k in 1..60u32 {
        c *= -0.5 / (k as f64) / ((2 * n as u32 + 2 * k + 1) as f64);
        if (c * x0.powi(2 * k as i32)).abs() < target {
            break;
        }
        out.push(c);
    }
    out
}

/// The conditioning of the Taylor branch of `S_n` at its switch point:
/// `sum_k |t_k| / |sum_k t_k|` over its terms `t_k = c_k x0^(2k)` (1 at
/// `x = 0`, smaller inside the branch); Horner's rounding error is within
/// about that many ulp.
pub fn sphj_condition(n: u8, float: Precision) -> f64 {
    let x0 = sphj_switch(n);
    let (abs_sum, sum) = sphj_taylor(n, float)
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(a, s), (k, c)| {
            let t = c * x0.powi(2 * k as i32);
            (a + t.abs(), s + t)
        });
    abs_sum / sum.abs()
}

/// What the `S_n` helpers compute and how; the crate documentation of the
/// generated crate carries it once (each model module's `special` module
/// points to it).
pub const SPHJ_NOTES: &str = "\
Kernels of soft segments of piecewise constant curvature (Webster & Jones 2010;
Della Santina et al. 2020) contain quotients such as `sin(kappa l) / kappa` that are
finite at zero curvature. The generator writes them with `S_n(x) = j_n(x) / x^n`,
`j_n` the spherical Bessel function of the first kind (Abramowitz & Stegun 10.1):
`S_0(x) = sin x / x`, `S_1(x) = (sin x - x cos x) / x^3`, ... Each `S_n` is even and
entire, `S_n(0) = 1 / (2n+1)!!` and `S_n'(x) = -x S_(n+1)(x)`. A model module whose
kernels use them has a private module `special` with one function per order and
precision (`special::f64::sphj1`), evaluated in two branches:

- `|x| < n + 1/2` (`1/2` for `n = 0`): the Taylor series
  `sum_k (-x^2/2)^k / (k! (2n+2k+1)!!)` (A&S 10.1.2) in Horner form in `u = x^2`,
  truncated where the first omitted term at the switch point is below `2^-(p+2)` of
  `S_n` there (`p` = 24 bits for `f32`, 53 for `f64`). The series alternates; at the
  switch point the magnitudes of its terms add up to at most 4 times the value (for
  `S_0` to `S_3`; less inside the branch, 1 at `x = 0`), which bounds Horner's rounding
  error to about that many ulp. Being a truncated series, the branch has a slope
  accurate to the same relative order.
- `|x| >= n + 1/2`: the closed form `j_0 = sin x / x`, `j_1 = (j_0 - cos x) / x` and the
  upward recurrence `j_(m+1) = (2m+1) j_m / x - j_(m-1)` (A&S 10.1.19), divided by
  `x^n`. The recurrence is stable for `x > n`; its cancellation grows like
  `(2n+1)!! (2n-1)!! / x^(2n)` as `x` decreases, which the switch point keeps to a few
  ulp (`libm`'s `sin` and `cos` are within 1 ulp).

No branch divides by zero, and a NaN or infinite argument gives NaN.";

/// The helper `fn sphjN(x) -> T` for `S_n(x) = j_n(x) / x^n` (see
/// [`SPHJ_NOTES`]), public within the private `special` module.
pub fn sphj_helper(n: u8, float: Precision) -> TokenStream {
    // every literal here is finite: coefficients below 1, switch points below 16
    let lit = |v: f64| float_literal(float, v).unwrap_or_else(|_| quote!(0.0));
    let ty = float_type(float);
    let name = format_ident!("sphj{}", n);
    let x0 = sphj_switch(n);
    let x0sq = lit(x0 * x0);
    let coefs = sphj_taylor(n, float);
    let mut horner = lit(*coefs.last().unwrap_or(&1.0));
    for &c in coefs.iter().rev().skip(1) {
        let c = lit(c);
        horner = quote!(#c + u * (#horner));
    }
    let sincos = libm_fn(float, "sincos");
    let sin = libm_fn(float, "sin");
    let mut rec = vec![quote!(let j0 = s_x / x;)];
    if n >= 1 {
        rec.push(quote!(let j1 = (j0 - c_x) / x;));
    }
    for m in 1..n as u32 {
        let (jm1, jm, jn) = (
            format_ident!("j{}", m - 1),
            format_ident!("j{}", m),
            format_ident!("j{}", m + 1),
        );
        let k = lit((2 * m + 1) as f64);
        rec.push(quote!(let #jn = #k * #jm / x - #jm1;));
    }
    let jn = format_ident!("j{}", n);
    let mut result = quote!(#jn);
    for _ in 0..n {
        result = quote!(#result / x);
    }
    let closed = if n == 0 {
        quote!(#sin(x) / x)
    } else {
        quote! {
            let (s_x, c_x) = #sincos(x);
            #(#rec)*
            #result
        }
    };
    let terms = coefs.len();
    let above = if n == 0 {
        "`sin x / x`".to_string()
    } else {
        format!("the closed form by upward recurrence from `j_0 = sin x / x`, divided by `x^{n}`")
    };
    let def = if n == 0 {
        "`S_0(x) = j_0(x) = sin x / x`".to_string()
    } else {
        format!("`S_{n}(x) = j_{n}(x) / x^{n}`")
    };
    let doc = doc_attrs(&[format!(
        "{def} in `{}`: {terms} Taylor terms for `|x| < {x0}`, {above} otherwise.",
        float_name(float)
    )]);
    quote! {
        #doc
        #[inline]
        pub(crate) fn #name(x: #ty) -> #ty {
            let u = x * x;
            if u < #x0sq {
                #horner
            } else {
                #closed
            }
        }
    }
}

/// The private module `special` of a model module: the helpers for every
/// `S_n` that `kernels` use, once per precision in `floats` (`special::f64`,
/// `special::f32`), shared by the precision modules. Empty when no kernel
/// uses one.
pub fn special_module(cx: &Ctx, kernels: &[Kernel], floats: &[Precision], trig: &Trig) -> TokenStream {
    let orders = special_orders(cx, kernels);
    if orders.is_empty() {
        return quote!();
    }
    let mods = floats.iter().map(|&f| {
        let m = format_ident!("{}", float_name(f));
        let fns: TokenStream = orders.iter().map(|&n| sphj_helper(n, f)).collect();
        let provider = super::trig_use(trig, &fns);
        let doc = format!(" `S_n` in `{}`.", float_name(f));
        quote! {
            #[doc = #doc]
            pub(crate) mod #m {
                #provider
                #fns
            }
        }
    });
    let doc = doc_attrs(&[
        "`S_n(x) = j_n(x) / x^n` (`j_n`: spherical Bessel function of the first kind, Abramowitz & Stegun 10.1) \
         for the kernels of the precision modules: finite and smooth at `x = 0`, a Taylor series below \
         `|x| = n + 1/2` and the closed form with upward recurrence above. The crate documentation of the \
         generated crate (`codegen::emit::rust::SPHJ_NOTES` in `modelc`) describes the method and its accuracy."
            .to_string(),
    ]);
    quote! {
        #doc
        #[allow(clippy::excessive_precision, clippy::unreadable_literal)]
        mod special {
            #(#mods)*
        }
    }
}

/// The `use` of the `S_n` helpers in the precision module of `float`
/// (nothing when no kernel uses one).
pub fn special_use(cx: &Ctx, kernels: &[Kernel], float: Precision) -> TokenStream {
    let orders = special_orders(cx, kernels);
    if orders.is_empty() {
        return quote!();
    }
    let m = format_ident!("{}", float_name(float));
    let fns = orders.iter().map(|n| format_ident!("sphj{}", n));
    quote!(use super::special::#m::{#(#fns),*};)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_branches_are_well_conditioned() {
        // the claim of SPHJ_NOTES for the orders the derivations use (S_0 to S_3)
        for n in 0..=3 {
            for f in [Precision::F32, Precision::F64] {
                let c = sphj_condition(n, f);
                assert!((1.0..4.0).contains(&c), "S_{n} {f:?}: {c}");
            }
        }
    }
}
