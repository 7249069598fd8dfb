//! Forward kinematics of the Barrett BH8-282 hand (`models/barrett_bh282.toml`):
//! finger 1's tip pose at two configurations, recorded to 16 digits, against
//! the generated f64 kernel, the recorded values themselves checked against
//! the explicit product of finger 1's modified (Craig) DH transforms with
//! Barrett's published BH8-series parameters, written out here; plus all
//! three fingers' generated FK and Jacobians against the independent
//! nalgebra reference, and f32 against f64.

use generated::barrett_bh282::{f32 as h32, f64 as h64};
use nalgebra::{DVector, Matrix4};
use std::f64::consts::PI;
use tests::sampling::Rng;
use tests::transforms::dh_modified;

/// q = [J41, J11, J12, J21, J22, J31, J32]
fn q_f1(j41: f64, j11: f64, j12: f64) -> [f64; 7] {
    [j41, j11, j12, 0.0, 0.0, 0.0, 0.0]
}

/// Finger 1's tip pose (positions in mm) as the product
/// `Trans(0, -D0, 0) T(0, 180 deg, 0, J41) T(A1, -90 deg, 0, J11 + Phi2)
/// T(A2, 0, 0, J12 + Phi3) T(A3, -90 deg, D3, 0)` of modified-DH transforms
/// `T(a, alpha, d, theta)`, with A1 = 50, A2 = 70, A3 = 50, D3 = 9.5 and
/// D0 = 25 mm, Phi2 = 2.46 deg, Phi3 = 50 deg (not read from the model file).
fn finger1_by_hand(j41: f64, j11: f64, j12: f64) -> Matrix4<f64> {
    let deg = PI / 180.0;
    let mut base = Matrix4::identity();
    base[(1, 3)] = -25.0;
    base * dh_modified(0.0, 180.0 * deg, 0.0, j41)
        * dh_modified(50.0, -90.0 * deg, 0.0, j11 + 2.46 * deg)
        * dh_modified(70.0, 0.0, 0.0, j12 + 50.0 * deg)
        * dh_modified(50.0, -90.0 * deg, 9.5, 0.0)
}

/// `t` (the generated kernel's, in m) against the recorded pose `want`
/// (rows 1-3, positions in mm), 1e-9 relative to max(|entry|, 1).
fn assert_pose(t: [[f64; 4]; 4], want: [[f64; 4]; 3]) {
    for r in 0..3 {
        for c in 0..4 {
            let got = if c == 3 { t[r][c] * 1000.0 } else { t[r][c] };
            let w = want[r][c];
            assert!(
                (got - w).abs() <= 1e-9 * w.abs().max(1.0),
                "T[{r}][{c}] = {got}, recorded {w}"
            );
        }
    }
    assert_eq!(t[3], [0.0, 0.0, 0.0, 1.0]);
}

/// `(J41, J11, J12)` (rad) and finger 1's tip pose there (rows 1-3, mm).
type Case = ((f64, f64, f64), [[f64; 4]; 3]);

#[test]
fn finger1_reproduces_the_recorded_poses() {
    #[rustfmt::skip]
    let cases: [Case; 2] = [
        (
            (PI / 18.0, PI / 9.0, PI / 6.0),
            [
                [-0.21248012956429566, 0.17364817766693033, -0.9616124504878741, 93.18852554685857],
                [0.03746597970661569, 0.984807753012208, 0.1695582200061951, -41.431651346351224],
                [0.9764468725460508, 0.0, -0.21575797805651686, 73.51532730569997],
            ],
        ),
        (
            (4.0 * PI / 18.0, 45.0 * PI / 180.0, 50.0 * PI / 180.0),
            [
                [-0.6457878252355835, 0.6427876096865393, -0.4120463245934376, 38.35323139553366],
                [0.5418803259739559, 0.766044443118978, 0.3457479189943073, -57.18218231844918],
                [0.5378882756668476, 0.0, -0.8430161344245704, 70.462145942951],
            ],
        ),
    ];
    for ((j41, j11, j12), want) in cases {
        // the recorded values are the product of the published transforms
        let by_hand = finger1_by_hand(j41, j11, j12);
        for r in 0..3 {
            for c in 0..4 {
                assert!(
                    (by_hand[(r, c)] - want[r][c]).abs() <= 1e-12 * want[r][c].abs().max(1.0),
                    "by hand T[{r}][{c}] = {}, recorded {}",
                    by_hand[(r, c)],
                    want[r][c]
                );
            }
        }
        assert_pose(h64::fk_f1_tip(&q_f1(j41, j11, j12)), want);
    }
}

fn model() -> model_dsl::Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/barrett_bh282.toml");
    model_dsl::load_file(&p).unwrap()
}

type Fk = fn(&[f64; 7]) -> [[f64; 4]; 4];
type Jac = fn(&[f64; 7]) -> [[f64; 7]; 6];

#[test]
fn all_fingers_match_the_numeric_reference() {
    let m = model();
    let fingers: [(&str, Fk, Jac); 3] = [
        ("f1_tip", h64::fk_f1_tip, h64::jacobian_f1_tip),
        ("f2_tip", h64::fk_f2_tip, h64::jacobian_f2_tip),
        ("f3_tip", h64::fk_f3_tip, h64::jacobian_f3_tip),
    ];
    let mut rng = Rng(12345);
    for _ in 0..200 {
        let q: [f64; 7] = std::array::from_fn(|_| rng.angle());
        let qv = DVector::from_row_slice(&q);
        for (name, fk, jac) in fingers {
            let f = m.frame_by_name(name).unwrap();
            let t_ref = tests::fk(&m, &qv, f).unwrap();
            let t = fk(&q);
            let j_ref = tests::geometric_jacobian(&m, &qv, f).unwrap();
            let j_fd = tests::fd_position_jacobian(&m, &qv, f).unwrap();
            let j = jac(&q);
            for r in 0..4 {
                for c in 0..4 {
                    assert!(
                        (t[r][c] - t_ref[(r, c)]).abs() <= 1e-12 * t_ref[(r, c)].abs().max(1.0),
                        "{name} T[{r}][{c}]"
                    );
                }
            }
            for r in 0..6 {
                for c in 0..7 {
                    assert!(
                        (j[r][c] - j_ref[(r, c)]).abs() <= 1e-12 * j_ref[(r, c)].abs().max(1.0),
                        "{name} J[{r}][{c}]"
                    );
                    if r < 3 {
                        // central differences, step 1e-6: rounding ~eps |p| / h
                        // ~3e-11 for the 0.15 m finger, truncation ~1e-13
                        assert!(
                            (j[r][c] - j_fd[(r, c)]).abs() <= 1e-9 * j_fd[(r, c)].abs().max(1.0),
                            "{name} J[{r}][{c}] vs fd"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn f32_matches_f64() {
    let mut rng = Rng(777);
    for _ in 0..200 {
        let q: [f64; 7] = std::array::from_fn(|_| rng.angle());
        let q32: [f32; 7] = q.map(|x| x as f32);
        type Pair = ([[f64; 4]; 4], [[f32; 4]; 4]);
        let pairs: [Pair; 3] = [
            (h64::fk_f1_tip(&q), h32::fk_f1_tip(&q32)),
            (h64::fk_f2_tip(&q), h32::fk_f2_tip(&q32)),
            (h64::fk_f3_tip(&q), h32::fk_f3_tip(&q32)),
        ];
        for (a, b) in pairs {
            for r in 0..4 {
                for c in 0..4 {
                    // positions are ~0.1 m, rotations ~1: compare on those scales
                    let scale = if c == 3 { 0.1 } else { 1.0 };
                    assert!(
                        (a[r][c] - b[r][c] as f64).abs() <= 1e-5 * scale,
                        "T[{r}][{c}]: {} vs {}",
                        a[r][c],
                        b[r][c]
                    );
                }
            }
        }
        let (ja, jb) = (h64::jacobian_f1_tip(&q), h32::jacobian_f1_tip(&q32));
        for r in 0..6 {
            for c in 0..7 {
                assert!(
                    (ja[r][c] - jb[r][c] as f64).abs() <= 1e-5 * ja[r][c].abs().max(0.1),
                    "J[{r}][{c}]"
                );
            }
        }
    }
}
