//! The combined kernel `mass_coriolis_gravity(q, qd) -> (D, C qd, G)` of
//! every model that asks for it, at seeded random states, against
//!
//! * the independent nalgebra references of `tests/src/dynamics`: `D` by
//!   Newton-Euler columns (`rnea(q, 0, e_k) - rnea(q, 0, 0)`, rotor
//!   inertia included), `C qd = rnea(q, qd, 0)` without gravity and
//!   `G = rnea(q, 0, 0)`, which share nothing with the symbolic path but
//!   the model IR;
//! * the separate generated kernels `mass_matrix`, `coriolis_vector` and
//!   `gravity`, whose chosen forms it merges.
//!
//! Bounds are norm-wise, per part: `|x - x_ref| <= rel * max |part_ref|`.
//! In f64, `rel = 1e-12`: both sides are straight-line programs of a few
//! hundred operations along any path from the inputs to an entry, each
//! rounding by at most `u = 1.1e-16` relative to the magnitudes the part's
//! sums carry (of the order of the part's largest entry), so their
//! difference is some `1e-14` of it; `1e-12` leaves a factor of 100 for the
//! intermediate sums being larger than the result.
//!
//! In f32 the kernel is evaluated at the inputs rounded to f32 and compared
//! with the f64 reference at those same inputs, so only the kernel's own
//! arithmetic is measured: with `u = 2^-24 = 6.0e-8` and the same path
//! lengths (depth `k` of at most 400 operations, so `gamma_k = k u / (1 - k
//! u) <= 2.4e-5`) the forward error of each entry is at most `gamma_k` of
//! the magnitudes summed; with the factor of 4 for those magnitudes
//! against the part's largest entry that the f64 bound allows for, the
//! bound is `1e-4` of the part's largest entry.

use model_dsl::Model;
use nalgebra::{DMatrix, DVector};
use tests::dynamics::{coriolis_vector, gravity, mass_matrix_by_rnea, Drive};
use tests::sampling::{sample_q, Rng};
use tests::shipped::{asking, model};

const SAMPLES: usize = 100;
const REL_F64: f64 = 1e-12;
const REL_F32: f64 = 1e-4;

/// `(D, C qd, G)` as nalgebra values.
type Parts = (DMatrix<f64>, DVector<f64>, DVector<f64>);

/// One model's combined kernel in both precisions and its separate f64 kernels.
struct Kernels {
    module: &'static str,
    combined: fn(&[f64], &[f64]) -> Parts,
    combined32: fn(&[f32], &[f32]) -> Parts,
    separate: fn(&[f64], &[f64]) -> Parts,
}

macro_rules! kernels {
    ($m:ident) => {{
        use generated::$m::{f32 as k32, f64 as k};
        const N: usize = k::N;
        fn parts<T: Copy + Into<f64>>(p: ([[T; N]; N], [T; N], [T; N])) -> Parts {
            (
                DMatrix::from_fn(N, N, |r, c| p.0[r][c].into()),
                DVector::from_iterator(N, p.1.iter().map(|&x| x.into())),
                DVector::from_iterator(N, p.2.iter().map(|&x| x.into())),
            )
        }
        fn a<T: Copy>(x: &[T]) -> [T; N] {
            x.try_into().expect("argument length")
        }
        Kernels {
            module: stringify!($m),
            combined: |q, qd| parts(k::mass_coriolis_gravity(&a(q), &a(qd))),
            combined32: |q, qd| parts(k32::mass_coriolis_gravity(&a(q), &a(qd))),
            separate: |q, qd| {
                parts((
                    k::mass_matrix(&a(q)),
                    k::coriolis_vector(&a(q), &a(qd)),
                    k::gravity(&a(q)),
                ))
            },
        }
    }};
}

/// Every model of `models/` that asks for `mass_coriolis_gravity`
/// ([`every_model_asking_for_it_is_listed`] keeps this true).
fn all() -> Vec<Kernels> {
    vec![
        kernels!(barrett_bh282),
        kernels!(barrett_finger),
        kernels!(chain7),
        kernels!(puma560),
    ]
}

/// The references at `(q, qd)`.
fn reference(m: &Model, q: &DVector<f64>, qd: &DVector<f64>) -> Parts {
    (
        mass_matrix_by_rnea(m, q, Drive::Included).unwrap(),
        coriolis_vector(m, q, qd).unwrap(),
        gravity(m, q).unwrap(),
    )
}

/// The worst of `|got - want| / max |want|` over the three parts.
fn worst(got: &Parts, want: &Parts) -> [f64; 3] {
    let rel = |g: &[f64], w: &[f64]| {
        let scale = w.iter().fold(f64::MIN_POSITIVE, |s, x| s.max(x.abs()));
        g.iter().zip(w).fold(0.0f64, |e, (a, b)| e.max((a - b).abs())) / scale
    };
    [
        rel(got.0.as_slice(), want.0.as_slice()),
        rel(got.1.as_slice(), want.1.as_slice()),
        rel(got.2.as_slice(), want.2.as_slice()),
    ]
}

/// `f(model, q, qd)` at `SAMPLES` seeded states per model (velocities
/// uniform in [-2, 2]).
fn each_state(mut f: impl FnMut(&Kernels, &Model, &DVector<f64>, &DVector<f64>)) {
    for k in all() {
        let m = model(k.module);
        let mut rng = Rng::new(0x006d_6367);
        for _ in 0..SAMPLES {
            let q = sample_q(&m, &mut rng);
            let qd = rng.vector(q.len(), -2.0, 2.0);
            f(&k, &m, &q, &qd);
        }
    }
}

const PARTS: [&str; 3] = ["D", "C qd", "G"];

fn check(what: &str, module: &str, errors: [f64; 3], rel: f64, seen: &mut [f64; 3]) {
    for (i, e) in errors.into_iter().enumerate() {
        seen[i] = seen[i].max(e);
        assert!(
            e <= rel,
            "{module}: {what} {} off by {e:.2e} of its largest entry",
            PARTS[i]
        );
    }
}

#[test]
fn f64_parts_equal_the_independent_references() {
    let mut seen = [0.0; 3];
    each_state(|k, m, q, qd| {
        let got = (k.combined)(q.as_slice(), qd.as_slice());
        check("f64", k.module, worst(&got, &reference(m, q, qd)), REL_F64, &mut seen);
    });
    println!(
        "worst relative error (D, C qd, G) in f64: {:?}",
        seen.map(|x| format!("{x:.1e}"))
    );
}

#[test]
fn f32_parts_are_within_their_rounding_bound() {
    let mut seen = [0.0; 3];
    each_state(|k, m, q, qd| {
        let (q32, qd32): (Vec<f32>, Vec<f32>) = (
            q.iter().map(|&x| x as f32).collect(),
            qd.iter().map(|&x| x as f32).collect(),
        );
        // the reference at the rounded inputs: only the kernel's arithmetic differs
        let back = |v: &[f32]| DVector::from_iterator(v.len(), v.iter().map(|&x| x as f64));
        let want = reference(m, &back(&q32), &back(&qd32));
        let got = (k.combined32)(&q32, &qd32);
        check("f32", k.module, worst(&got, &want), REL_F32, &mut seen);
    });
    println!(
        "worst relative error (D, C qd, G) in f32: {:?}",
        seen.map(|x| format!("{x:.1e}"))
    );
}

#[test]
fn parts_equal_the_separate_kernels() {
    let mut seen = [0.0; 3];
    each_state(|k, _, q, qd| {
        let (q, qd) = (q.as_slice(), qd.as_slice());
        let got = (k.combined)(q, qd);
        let want = (k.separate)(q, qd);
        check(
            "vs the separate kernels:",
            k.module,
            worst(&got, &want),
            REL_F64,
            &mut seen,
        );
    });
    println!(
        "worst relative difference (D, C qd, G) from the separate kernels: {:?}",
        seen.map(|x| format!("{x:.1e}"))
    );
}

#[test]
fn every_model_asking_for_it_is_listed() {
    let listed: Vec<String> = all().iter().map(|k| k.module.to_string()).collect();
    assert_eq!(
        asking(|o| o.asks(model_dsl::Dynamics::MassCoriolisGravity)),
        listed,
        "models asking for mass_coriolis_gravity vs those tested here"
    );
}

/// A model given by its energies forms the kernel from its symbolic `M`,
/// `C qd` and `G`: asked of `planar_2link_energies`, it evaluates to the
/// values of that model's separate kernels and of the DH model it equals
/// (`planar_2link`) by the independent references.
#[test]
fn an_energy_model_gets_it_from_its_terms() {
    use codegen::internal::{Arg, Kernel};
    let mut m = model("planar_2link_energies");
    m.outputs.dynamics.insert(model_dsl::Dynamics::MassCoriolisGravity);
    let d = codegen::internal::derive(&m).unwrap();
    let rigid = model("planar_2link");
    let eval = |k: &Kernel, q: &DVector<f64>, qd: &DVector<f64>| {
        let mut env = Vec::new();
        for a in &k.args {
            if let Arg::Array { name, syms, .. } = a {
                let v = if name == "q" { q } else { qd };
                env.extend(syms.iter().copied().zip(v.iter().copied()));
            }
        }
        k.eval(&d.cx, &|s| env.iter().find(|e| e.0 == s).map_or(f64::NAN, |e| e.1))
    };
    let kernel = |name: &str| d.kernels.iter().find(|k| k.name == name).unwrap();
    let mut rng = Rng::new(0x656e);
    for _ in 0..SAMPLES {
        let q = sample_q(&m, &mut rng);
        let qd = rng.vector(q.len(), -2.0, 2.0);
        let got = eval(kernel("mass_coriolis_gravity"), &q, &qd);
        let n = q.len();
        let as_parts = |v: &[f64]| -> Parts {
            (
                DMatrix::from_row_slice(n, n, &v[..n * n]),
                DVector::from_column_slice(&v[n * n..n * n + n]),
                DVector::from_column_slice(&v[n * n + n..]),
            )
        };
        let mut separate = eval(kernel("mass_matrix"), &q, &qd);
        separate.extend(eval(kernel("coriolis_vector"), &q, &qd));
        separate.extend(eval(kernel("gravity"), &q, &qd));
        let got = as_parts(&got);
        check(
            "energies vs the separate kernels:",
            "planar_2link_energies",
            worst(&got, &as_parts(&separate)),
            REL_F64,
            &mut [0.0; 3],
        );
        check(
            "energies vs the references of planar_2link:",
            "planar_2link_energies",
            worst(&got, &reference(&rigid, &q, &qd)),
            REL_F64,
            &mut [0.0; 3],
        );
    }
}
