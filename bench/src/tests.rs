//! The baselines agree with the generated kernels, so the benchmark compares
//! like with like. (The generated kernels themselves are verified against the
//! independent references of the `tests` crate; this checks the *baseline*.)
//!
//! Tolerance: f64, `|numeric - generated| <= 1e-9 (1 + max |generated|)` per
//! output (relative to the output's scale; both sides are double-precision
//! evaluations of the same quantity by different algorithms, so they agree to
//! ~1e-13 in practice). f32: `1e-3 (1 + max |generated_f64|)`, a sanity check
//! that the generic code instantiates correctly in single precision (f32
//! epsilon 1.2e-7, accumulated over ~100 operations and the conditioning of
//! the dynamics).

use crate::numeric::NumericRobot;
use crate::soft::SoftArm;
use crate::{load_model, sample_q, sample_vec, to_f32, Rng};

const SAMPLES: usize = 200;

fn close(what: &str, got: &[f64], want: &[f64], rel: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = 1.0 + want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rel * scale && g.is_finite(),
            "{what}[{i}]: numeric {g} vs generated {w} (tolerance {})",
            rel * scale
        );
    }
}

fn flat<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn flat32<const R: usize, const C: usize>(m: &[[f32; C]; R]) -> Vec<f64> {
    m.iter().flatten().map(|&x| x as f64).collect()
}

fn mat<T: nalgebra::RealField + Copy + Into<f64>, const R: usize, const C: usize>(
    m: &nalgebra::SMatrix<T, R, C>,
) -> Vec<f64> {
    (0..R).flat_map(|r| (0..C).map(move |c| m[(r, c)].into())).collect()
}

fn v32<const N: usize>(x: &[f32; N]) -> Vec<f64> {
    x.iter().map(|&v| v as f64).collect()
}

macro_rules! rigid_agreement {
    ($test:ident, $model:literal, $module:ident, $n:literal, $b:literal, $frame:literal, $fk:ident, $jac:ident) => {
        #[test]
        fn $test() {
            use generated::$module::{f32 as g32, f64 as g64};
            let model = load_model($model).unwrap();
            let num = NumericRobot::<f64, $n, $b>::from_model(&model).unwrap();
            let num32 = NumericRobot::<f32, $n, $b>::from_model(&model).unwrap();
            let t = num.target($frame).unwrap();
            let t32 = num32.target($frame).unwrap();
            let mut rng = Rng(0x5eed_0000 + $n);
            for s in 0..SAMPLES {
                let q: [f64; $n] = sample_q(&model, &mut rng);
                let qd: [f64; $n] = sample_vec(&mut rng, -2.0, 2.0);
                let qdd: [f64; $n] = sample_vec(&mut rng, -2.0, 2.0);
                let tau: [f64; $n] = sample_vec(&mut rng, -1.0, 1.0);
                let at = |k: &str| format!("{} {k} sample {s} q={q:?}", $model);
                close(&at("fk"), &mat(&num.fk(&t, &q)), &flat(&g64::$fk(&q)), 1e-9);
                close(
                    &at("jacobian"),
                    &mat(&num.jacobian(&t, &q)),
                    &flat(&g64::$jac(&q)),
                    1e-9,
                );
                close(
                    &at("mass_matrix"),
                    &mat(&num.mass_matrix(&q)),
                    &flat(&g64::mass_matrix(&q)),
                    1e-9,
                );
                close(&at("gravity"), &num.gravity(&q), &g64::gravity(&q), 1e-9);
                close(
                    &at("coriolis_vector"),
                    &num.coriolis_vector(&q, &qd),
                    &g64::coriolis_vector(&q, &qd),
                    1e-9,
                );
                close(
                    &at("inverse_dynamics"),
                    &num.inverse_dynamics(&q, &qd, &qdd),
                    &g64::inverse_dynamics(&q, &qd, &qdd),
                    1e-9,
                );
                close(
                    &at("forward_dynamics"),
                    &num.forward_dynamics(&q, &qd, &tau).unwrap(),
                    &g64::forward_dynamics(&q, &qd, &tau),
                    1e-9,
                );
                // f32: the same generic code in single precision, against the f64 kernels
                let (q32, qd32, qdd32) = (to_f32(&q), to_f32(&qd), to_f32(&qdd));
                close(
                    &at("fk f32"),
                    &mat(&num32.fk(&t32, &q32)),
                    &flat(&g64::$fk(&q)),
                    1e-3,
                );
                close(
                    &at("jacobian f32"),
                    &mat(&num32.jacobian(&t32, &q32)),
                    &flat(&g64::$jac(&q)),
                    1e-3,
                );
                close(
                    &at("mass_matrix f32"),
                    &mat(&num32.mass_matrix(&q32)),
                    &flat(&g64::mass_matrix(&q)),
                    1e-3,
                );
                close(
                    &at("inverse_dynamics f32"),
                    &v32(&num32.inverse_dynamics(&q32, &qd32, &qdd32)),
                    &g64::inverse_dynamics(&q, &qd, &qdd),
                    1e-3,
                );
                // and the generated f32 kernels against the same f64 values (what the bench times)
                close(
                    &at("generated fk f32"),
                    &flat32(&g32::$fk(&q32)),
                    &flat(&g64::$fk(&q)),
                    1e-3,
                );
            }
        }
    };
}

rigid_agreement!(
    barrett_finger_agrees,
    "barrett_bh282",
    barrett_bh282,
    7,
    8,
    "f1_tip",
    fk_f1_tip,
    jacobian_f1_tip
);
rigid_agreement!(
    puma560_agrees,
    "puma560",
    puma560,
    6,
    6,
    "link6",
    fk_link6,
    jacobian_link6
);
rigid_agreement!(chain7_agrees, "chain7", chain7, 7, 7, "tool", fk_tool, jacobian_tool);

#[test]
fn soft_cable_arm_agrees() {
    use generated::soft_cable_arm::f64 as g64;
    let model = load_model("soft_cable_arm").unwrap();
    let arm = SoftArm::<f64, 6, 3>::from_model(&model).unwrap();
    let arm32 = SoftArm::<f32, 6, 3>::from_model(&model).unwrap();
    let mut rng = Rng(0x50f7);
    for s in 0..SAMPLES {
        let mut q: [f64; 6] = sample_q(&model, &mut rng);
        // every tenth sample near or at zero curvature (the series branch)
        if s % 10 == 0 {
            q[0] = 0.0;
            q[2] *= 1e-7;
            q[4] *= 1e-3;
        }
        let at = |k: &str| format!("soft_cable_arm {k} sample {s} q={q:?}");
        close(&at("fk"), &mat(&arm.fk(&q)), &flat(&g64::fk_seg3(&q)), 1e-9);
        close(
            &at("jacobian"),
            &mat(&arm.jacobian(&q)),
            &flat(&g64::jacobian_seg3(&q)),
            1e-9,
        );
        let q32 = to_f32(&q);
        close(&at("fk f32"), &mat(&arm32.fk(&q32)), &flat(&g64::fk_seg3(&q)), 1e-3);
        close(
            &at("jacobian f32"),
            &mat(&arm32.jacobian(&q32)),
            &flat(&g64::jacobian_seg3(&q)),
            1e-3,
        );
    }
}

#[test]
fn unsupported_models_are_errors_not_panics() {
    // pose joints (planar_3link) and soft segments are outside the rigid baseline
    let m = load_model("planar_3link").unwrap();
    assert!(NumericRobot::<f64, 3, 3>::from_model(&m).is_err());
    let m = load_model("soft_cable_arm").unwrap();
    assert!(NumericRobot::<f64, 6, 3>::from_model(&m).is_err());
    // wrong const sizes
    let m = load_model("puma560").unwrap();
    assert!(NumericRobot::<f64, 5, 6>::from_model(&m).is_err());
    assert!(NumericRobot::<f64, 6, 5>::from_model(&m).is_err());
}
