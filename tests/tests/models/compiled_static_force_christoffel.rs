//! The compiled `static_force_<frame>` and rigid `christoffel` kernels of
//! the generated crate, as a firmware calls them, against the independent
//! references: `J^T F` with the plain nalgebra geometric Jacobian, and the
//! Christoffel symbols of the first kind from central differences of the
//! reference composite-rigid-body mass matrix
//! (`c_ijk = 1/2 (dD_ki/dq_j + dD_kj/dq_i - dD_ij/dq_k)`, Spong,
//! Hutchinson and Vidyasagar, *Robot Modeling and Control*, 2006, sec. 7.3).
//! (The same kernels' symbolic forms are checked in
//! `symbolic_vs_reference.rs`; this runs the code users run.)

use nalgebra::{DMatrix, DVector};
use tests::dynamics::{Drive, CHRISTOFFEL_REL_ERROR};
use tests::sampling::{sample_q, Rng};
use tests::shipped::model;

const SAMPLES: usize = 25;

/// A static force kernel of a generated module: `(q, wrench) -> tau`.
type StaticForce = fn(&[f64], &[f64; 6]) -> Vec<f64>;

macro_rules! static_force {
    ($m:ident, $frame:literal, $f:ident) => {{
        fn k(q: &[f64], w: &[f64; 6]) -> Vec<f64> {
            generated::$m::f64::$f(&q.try_into().unwrap(), w).to_vec()
        }
        (stringify!($m), $frame, k as StaticForce)
    }};
}

#[test]
fn compiled_static_force_is_the_reference_jacobian_transposed_times_the_wrench() {
    let kernels = [
        static_force!(puma560, "link6", static_force_link6),
        static_force!(planar_2link, "link2", static_force_link2),
        static_force!(planar_3link, "ee", static_force_ee),
        static_force!(barrett_bh282, "f1_tip", static_force_f1_tip),
        static_force!(barrett_bh282_actuated, "f3_tip", static_force_f3_tip),
        static_force!(tendon_finger, "fingertip", static_force_fingertip),
    ];
    let mut rng = Rng(0x5eed_0f57_a71c);
    for (module, f, k) in kernels {
        let m = model(module);
        let id = m.frame_by_name(f).expect("frame");
        for _ in 0..SAMPLES {
            let q = sample_q(&m, &mut rng);
            let w: [f64; 6] = std::array::from_fn(|_| rng.range(-5.0, 5.0));
            let got = k(q.as_slice(), &w);
            let j = tests::geometric_jacobian(&m, &q, id).unwrap();
            let want = j.transpose() * DVector::from_column_slice(&w);
            let scale = want.amax().max(1.0);
            for (i, (g, r)) in got.iter().zip(want.iter()).enumerate() {
                assert!(
                    (g - r).abs() <= 1e-12 * scale,
                    "{module} static_force_{f}[{i}] at q = {:?}: {g} vs {r}",
                    q.as_slice()
                );
            }
            assert_eq!(got.len(), want.len());
        }
    }
}

/// The compiled `christoffel(q)` of a module as an `n x n^2` matrix
/// (`c[(i, j * n + k)] = c_ijk`, the kernel's layout).
macro_rules! christoffel {
    ($m:ident) => {
        (stringify!($m), {
            fn k(q: &[f64]) -> DMatrix<f64> {
                use generated::$m::f64 as g;
                const N: usize = g::N;
                let c = g::christoffel(&q.try_into().unwrap());
                DMatrix::from_fn(N, N * N, |r, col| c[r][col])
            }
            k as fn(&[f64]) -> DMatrix<f64>
        })
    };
}

#[test]
fn compiled_christoffel_symbols_match_central_differences_of_the_reference_mass_matrix() {
    let kernels = [
        christoffel!(puma560),
        christoffel!(chain7),
        christoffel!(planar_2link),
        christoffel!(planar_3link),
        christoffel!(barrett_finger),
        christoffel!(barrett_bh282),
    ];
    let mut rng = Rng(0xc481_570f_f3a5);
    for (module, k) in kernels {
        let m = model(module);
        let mut nonzero = false;
        for _ in 0..SAMPLES {
            let q = sample_q(&m, &mut rng);
            let got = k(q.as_slice());
            let want = tests::christoffel(&m, &q).unwrap();
            // the differences' error, relative to the mass matrix's size
            let tol = CHRISTOFFEL_REL_ERROR * tests::crba(&m, &q, Drive::Excluded).unwrap().amax();
            assert_eq!(got.shape(), want.shape(), "{module}");
            let worst = (&got - &want).amax();
            assert!(
                worst <= tol,
                "{module} christoffel at q = {:?}: off by {worst:e} (tolerance {tol:e})",
                q.as_slice()
            );
            nonzero |= want.amax() > 1e3 * tol;
        }
        assert!(
            nonzero,
            "{module}: the symbols are all near zero, the comparison shows nothing"
        );
    }
}
