//! Evaluating a derived kernel symbolically with named argument arrays,
//! shared by the whole-model checks of this binary.

use codegen::internal::{Arg, Kernel};
use nalgebra::{DMatrix, DVector};

/// Evaluate a kernel with named argument arrays (runtime parameters at
/// their values in the model file).
pub fn eval(d: &codegen::internal::Derived, k: &Kernel, args: &[(&str, &DVector<f64>)]) -> Vec<f64> {
    let mut env = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { name, syms, .. } => {
                let v = args
                    .iter()
                    .find(|x| x.0 == name)
                    .unwrap_or_else(|| panic!("{}: no {name}", k.name))
                    .1;
                env.extend(syms.iter().copied().zip(v.iter().copied()));
            }
            Arg::Params { fields } => {
                for (f, s) in fields {
                    let p = d
                        .low
                        .model
                        .params
                        .iter()
                        .find(|p| codegen::internal::ident(&p.name) == *f)
                        .unwrap();
                    env.push((*s, p.value));
                }
            }
        }
    }
    k.eval(&d.cx, &|s| {
        env.iter().find(|e| e.0 == s).map(|e| e.1).unwrap_or(f64::NAN)
    })
}

/// The kernel called `name`.
pub fn kernel<'a>(d: &'a codegen::internal::Derived, name: &str) -> &'a Kernel {
    d.kernels
        .iter()
        .find(|k| k.name == name)
        .unwrap_or_else(|| panic!("no kernel `{name}`"))
}

/// A matrix's entries, row by row (the generated kernels' layout).
pub fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)]))
        .collect()
}
