//! The generated Jacobian time derivatives `jdot_<frame>(q, qd)` and
//! `jdot_qd_<frame>(q, qd)` of the PUMA 560's `link6` and of the soft cable
//! arm's tip `seg3`, at seeded random states:
//!
//! * `Jdot` equals the central difference of the generated Jacobian along
//!   `qd`, `(J(q + h qd) - J(q - h qd)) / 2h` (both models);
//! * for the PUMA, also the central difference of the independent nalgebra
//!   Jacobian (`tests/src/jacobian.rs`), and `Jdot qd` equals the
//!   acceleration of the frame at `qdd = 0` from the nalgebra forward
//!   kinematics alone: the second central difference of the origin's
//!   position along `q + t qd`, and the derivative of the angular velocity
//!   `J_w(q + t qd) qd` (the soft arm has no such reference: the nalgebra
//!   kinematics are rigid-only, and its Jacobian is checked against the
//!   independent PCC references in `soft_kinematics`);
//! * `jdot_qd` equals `jdot` times `qd`.
//!
//! Bounds: a central first difference with `h = 1e-5` (rates of order 1)
//! errs by `h^2 |J'''| / 6 + eps |J| / h`, below 1e-9 of the Jacobian's
//! scale; the second difference of positions with `h = 1e-4` by
//! `h^2 |p''''| / 12 + 4 eps |p| / h^2`, below 1e-7. The tests allow 1e-7
//! and 1e-5.

use model_dsl::Model;
use nalgebra::{DMatrix, DVector, Vector3};
use std::path::Path;
use tests::jacobian::geometric_jacobian;
use tests::kinematics::fk;
use tests::sampling::{sample_q, Rng};

fn model(module: &str) -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{module}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn mat(m: [[f64; 6]; 6]) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| m[r][c])
}

fn arr(v: &DVector<f64>) -> [f64; 6] {
    v.as_slice().try_into().unwrap()
}

type JacobianFn = fn(&[f64; 6]) -> [[f64; 6]; 6];
type JdotFn = fn(&[f64; 6], &[f64; 6]) -> [[f64; 6]; 6];
type JdotQdFn = fn(&[f64; 6], &[f64; 6]) -> [f64; 6];

fn check_against_kernel_differences(module: &str, jac: JacobianFn, jdot: JdotFn, jdot_qd: JdotQdFn) {
    let m = model(module);
    let mut rng = Rng::new(0x1D07);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let q = sample_q(&m, &mut rng);
        let qd = rng.vector(6, -1.0, 1.0);
        let h = 1e-5;
        let fd = (mat(jac(&arr(&(&q + &qd * h)))) - mat(jac(&arr(&(&q - &qd * h))))) / (2.0 * h);
        let got = mat(jdot(&arr(&q), &arr(&qd)));
        let scale = got.amax().max(fd.amax()).max(1.0);
        let e = (&got - &fd).amax() / scale;
        worst = worst.max(e);
        assert!(e < 1e-7, "{module}: Jdot against central differences of J: {e:.2e}");
        let prod = &got * &qd;
        let jq = jdot_qd(&arr(&q), &arr(&qd));
        for r in 0..6 {
            assert!(
                (prod[r] - jq[r]).abs() <= 1e-12 * scale,
                "{module}: jdot_qd row {r}: {} vs {}",
                jq[r],
                prod[r]
            );
        }
    }
    println!("{module}: Jdot against central differences of the generated J: {worst:.1e}");
}

#[test]
fn puma_jdot_matches_differences_of_the_generated_jacobian() {
    use generated::puma560::f64 as k;
    check_against_kernel_differences("puma560", k::jacobian_link6, k::jdot_link6, k::jdot_qd_link6);
}

#[test]
fn soft_arm_jdot_matches_differences_of_the_generated_jacobian() {
    use generated::soft_cable_arm::f64 as k;
    check_against_kernel_differences("soft_cable_arm", k::jacobian_seg3, k::jdot_seg3, k::jdot_qd_seg3);
}

#[test]
fn puma_jdot_matches_the_nalgebra_kinematics() {
    use generated::puma560::f64 as k;
    let m = model("puma560");
    let frame = m.frame_by_name("link6").unwrap();
    let mut rng = Rng::new(0x1D08);
    for _ in 0..20 {
        let q = sample_q(&m, &mut rng);
        let qd = rng.vector(6, -1.0, 1.0);
        let got = mat(k::jdot_link6(&arr(&q), &arr(&qd)));
        let j = |x: &DVector<f64>| geometric_jacobian(&m, x, frame).unwrap();
        let h = 1e-5;
        let fd = (j(&(&q + &qd * h)) - j(&(&q - &qd * h))) / (2.0 * h);
        let scale = got.amax().max(1.0);
        let e = (&got - &fd).amax() / scale;
        assert!(e < 1e-7, "Jdot against the nalgebra Jacobian: {e:.2e}");
        // Jdot qd from forward kinematics only (qdd = 0)
        let jq = k::jdot_qd_link6(&arr(&q), &arr(&qd));
        let p = |t: f64| -> Vector3<f64> { fk(&m, &(&q + &qd * t), frame).unwrap().fixed_view::<3, 1>(0, 3).into() };
        let h2 = 1e-4;
        let acc = (p(h2) - p(0.0) * 2.0 + p(-h2)) / (h2 * h2);
        let w = |t: f64| -> Vector3<f64> {
            let jw = j(&(&q + &qd * t));
            (jw * &qd).fixed_rows::<3>(3).into()
        };
        let dw = (w(h) - w(-h)) / (2.0 * h);
        for r in 0..3 {
            let ea = (jq[r] - acc[r]).abs() / scale;
            let ew = (jq[3 + r] - dw[r]).abs() / scale;
            assert!(
                ea < 1e-5,
                "linear row {r}: {} vs FK second difference {}",
                jq[r],
                acc[r]
            );
            assert!(ew < 1e-7, "angular row {r}: {} vs {}", jq[3 + r], dw[r]);
        }
    }
}

/// What the generated crate's docs say about `nalgebra`: `From` reads a
/// row-major `[[T; N]; 6]` Jacobian as columns (giving `J^T`), and
/// `from_fn(|r, c| j[r][c])` gives `J`.
#[test]
fn nalgebra_from_reads_row_major_arrays_as_columns() {
    // a 6 x 7 Jacobian, so that the two readings differ in shape too
    use generated::barrett_bh282::f64::{jacobian_f1_tip, N};
    let j = jacobian_f1_tip(&[0.1, -0.4, 0.7, 0.2, -0.9, 0.3, 0.5]);
    let from = nalgebra::SMatrix::<f64, N, 6>::from(j);
    let by_entry = nalgebra::SMatrix::<f64, 6, N>::from_fn(|r, c| j[r][c]);
    for r in 0..6 {
        for c in 0..N {
            assert_eq!(by_entry[(r, c)], j[r][c]);
            assert_eq!(from[(c, r)], j[r][c]);
        }
    }
    assert_eq!(from, by_entry.transpose());
}
