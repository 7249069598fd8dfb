//! The combined kernel `mass_coriolis_matrix_gravity(q, qd) -> (D, C, G)`,
//! with the full Coriolis matrix, of every model that asks for it (rigid
//! and energy models), at seeded random states:
//!
//! * in f64, equal to the separate generated kernels `mass_matrix`,
//!   `coriolis_matrix` and `gravity`, whose chosen forms it merges, to
//!   `1e-12` of each part's largest entry (both sides are straight-line
//!   programs of at most a few thousand operations from the same inputs;
//!   see `mass_coriolis_gravity.rs` for the bound);
//! * for the rigid models, `C qd` equal to the independent Newton-Euler
//!   Coriolis vector of `tests/src/dynamics` to `1e-10` (as
//!   `symbolic_vs_reference.rs` holds `coriolis_matrix`, where `C` itself is
//!   also checked against the contraction of differenced Christoffel
//!   symbols, for this kernel too);
//! * in f32 at the rounded inputs, within `1e-4` of the f64 separate
//!   kernels' largest entries, the `gamma_k` bound of
//!   `mass_coriolis_gravity.rs` (measured: 6.5e-7 at worst).

use nalgebra::{DMatrix, DVector};
use tests::dynamics::coriolis_vector;
use tests::sampling::{sample_q, Rng};
use tests::shipped::{asking, model};

const SAMPLES: usize = 100;
const REL_F64: f64 = 1e-12;
const REL_F32: f64 = 1e-4;

/// `(D, C, G)` as nalgebra values.
type Parts = (DMatrix<f64>, DMatrix<f64>, DVector<f64>);

/// One model's combined kernel in both precisions and its separate f64 kernels.
struct Kernels {
    module: &'static str,
    rigid: bool,
    combined: fn(&[f64], &[f64]) -> Parts,
    combined32: fn(&[f32], &[f32]) -> Parts,
    separate: fn(&[f64], &[f64]) -> Parts,
}

macro_rules! kernels {
    ($m:ident, $rigid:expr) => {{
        use generated::$m::{f32 as k32, f64 as k};
        const N: usize = k::N;
        fn parts<T: Copy + Into<f64>>(p: ([[T; N]; N], [[T; N]; N], [T; N])) -> Parts {
            (
                DMatrix::from_fn(N, N, |r, c| p.0[r][c].into()),
                DMatrix::from_fn(N, N, |r, c| p.1[r][c].into()),
                DVector::from_iterator(N, p.2.iter().map(|&x| x.into())),
            )
        }
        fn a<T: Copy>(x: &[T]) -> [T; N] {
            x.try_into().expect("argument length")
        }
        Kernels {
            module: stringify!($m),
            rigid: $rigid,
            combined: |q, qd| parts(k::mass_coriolis_matrix_gravity(&a(q), &a(qd))),
            combined32: |q, qd| parts(k32::mass_coriolis_matrix_gravity(&a(q), &a(qd))),
            separate: |q, qd| {
                parts((
                    k::mass_matrix(&a(q)),
                    k::coriolis_matrix(&a(q), &a(qd)),
                    k::gravity(&a(q)),
                ))
            },
        }
    }};
}

/// Every model of `models/` that asks for `mass_coriolis_matrix_gravity`
/// ([`every_model_asking_for_it_is_listed`] keeps this true).
fn all() -> Vec<Kernels> {
    vec![
        kernels!(barrett_finger, true),
        kernels!(chain7, true),
        kernels!(double_pendulum, false),
        kernels!(puma560, true),
    ]
}

/// `|got - want| / max |want|` of each part.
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

fn check(what: &str, module: &str, errors: [f64; 3], rel: f64, seen: &mut f64) {
    for (e, part) in errors.into_iter().zip(["D", "C", "G"]) {
        *seen = seen.max(e);
        assert!(e <= rel, "{module}: {what} {part} off by {e:.2e} of its largest entry");
    }
}

#[test]
fn parts_equal_the_separate_kernels_and_c_qd_the_reference() {
    let (mut seen64, mut seen32) = (0.0, 0.0);
    for k in all() {
        let m = model(k.module);
        let mut rng = Rng::new(0x6d63_6d67);
        for _ in 0..SAMPLES {
            let q = sample_q(&m, &mut rng);
            let qd = rng.vector(q.len(), -2.0, 2.0);
            let got = (k.combined)(q.as_slice(), qd.as_slice());
            let want = (k.separate)(q.as_slice(), qd.as_slice());
            check(
                "f64 vs the separate kernels:",
                k.module,
                worst(&got, &want),
                REL_F64,
                &mut seen64,
            );
            if k.rigid {
                let cqd = &got.1 * &qd;
                let reference = coriolis_vector(&m, &q, &qd).unwrap();
                let scale = reference.amax().max(f64::MIN_POSITIVE);
                let e = (cqd - &reference).amax() / scale;
                assert!(e <= 1e-10, "{}: C qd off the reference by {e:.2e}", k.module);
            }
            let (q32, qd32): (Vec<f32>, Vec<f32>) = (
                q.iter().map(|&x| x as f32).collect(),
                qd.iter().map(|&x| x as f32).collect(),
            );
            let back = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
            let want = (k.separate)(&back(&q32), &back(&qd32));
            let got = (k.combined32)(&q32, &qd32);
            check(
                "f32 vs f64 at the rounded inputs:",
                k.module,
                worst(&got, &want),
                REL_F32,
                &mut seen32,
            );
        }
    }
    println!("worst relative difference from the separate kernels: f64 {seen64:.1e}, f32 {seen32:.1e}");
}

#[test]
fn every_model_asking_for_it_is_listed() {
    let listed: Vec<String> = all().iter().map(|k| k.module.to_string()).collect();
    assert_eq!(
        asking(|o| o.asks(model_dsl::Dynamics::MassCoriolisMatrixGravity)),
        listed,
        "models asking for mass_coriolis_matrix_gravity vs those tested here"
    );
}
