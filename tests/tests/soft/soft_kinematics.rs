//! Soft (PCC) segments: the generated kernels (compiled `generated` crate)
//! against the independent reference of `tests/src/soft.rs`.
//!
//! Tolerances are absolute on quantities of order 0.1 m (positions), 1
//! (rotations) and 0.1 (Jacobian entries); each is stated with its source.

use generated::soft_cable_arm as arm;
use generated::soft_hybrid_finger as finger;
use generated::soft_needle_1 as needle1;
use generated::soft_needle_2 as needle2;
use model_dsl::{Model, SoftEndFrame, Transform};
use nalgebra::{DMatrix, DVector, Matrix4};
use std::f64::consts::PI;
use tests::sampling::{sample_q, Rng};
use tests::soft::*;

fn model(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn mat4(t: [[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| t[r][c])
}

fn dmat<const R: usize, const C: usize>(j: [[f64; C]; R]) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |r, c| j[r][c])
}

fn arr<const N: usize>(q: &DVector<f64>) -> [f64; N] {
    core::array::from_fn(|i| q[i])
}

/// `max |a - b| / max(1, |b|)` entrywise.
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

fn frame(m: &Model, name: &str) -> model_dsl::FrameId {
    m.frame_by_name(name).unwrap()
}

/// A hand check: kappa = 10 1/m, phi = 30 deg, l = 0.1 m.
/// (1 - cos 1)/10 = 0.0459698, times cos/sin 30 deg; sin(1)/10 = 0.0841471.
/// Printed to 6 decimals: tolerance 5e-7 (half a unit in the last place).
#[test]
fn hand_check_tip_position() {
    let want = [0.039811, 0.022985, 0.084147];
    let phi = PI / 6.0;
    // the reference
    let t = arc_textbook(10.0, phi, 0.1, SoftEndFrame::Arc);
    for i in 0..3 {
        assert!((t[(i, 3)] - want[i]).abs() <= 5e-7, "reference {i}: {}", t[(i, 3)]);
    }
    // the derivation, on a model with l = 0.1 m (symbolic path, f64 evaluation)
    let src = "[model]\nname = \"hand\"\n[joints]\nk = \"curvature\"\nphi = \"revolute\"\n[[frame]]\nname = \"tip\"\n\
               parent = \"base\"\nsoft = { parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", \
               end_frame = \"arc\", length = \"0.1 m\" }\n[outputs]\nfk = [\"tip\"]\n";
    let m = model_dsl::load_str("hand.toml", src).unwrap();
    let d = codegen::internal::derive_model(&m, "hand.toml").unwrap();
    let k = d.kernels.iter().find(|k| k.name == "fk_tip").unwrap();
    let (qk, qp) = (d.low.q[0], d.low.q[1]);
    let v = k.eval(&d.cx, &|s| {
        if s == qk {
            10.0
        } else if s == qp {
            phi
        } else {
            f64::NAN
        }
    });
    for i in 0..3 {
        assert!((v[4 * i + 3] - want[i]).abs() <= 5e-7, "derived {i}: {}", v[4 * i + 3]);
        assert!((v[4 * i + 3] - t[(i, 3)]).abs() <= 1e-16);
    }
    // the generated code: the needle's backbone at s = 0.1 m is the same arc
    let p = needle1::f64::shape_needle(&[10.0, phi], &[0.1]);
    for i in 0..3 {
        assert!((p[i] - want[i]).abs() <= 5e-7, "generated {i}: {}", p[i]);
        assert!((p[i] - t[(i, 3)]).abs() <= 1e-16);
    }
}

/// The DH route of a constant-curvature arc (Webster & Jones 2010; `T_0^4`
/// after four rows, `T_0^5` after five) against the generated closed form:
/// arc end frame (needle) and no-twist (cable arm's first segment, length
/// 16 mm). About ten flops each side: 1e-14.
#[test]
fn closed_form_matches_the_dh_route() {
    let mut rng = Rng(0x5eed_0001);
    for _ in 0..200 {
        let mut k = rng.range(0.5, 40.0);
        if rng.next() < 0.5 {
            k = -k;
        }
        let phi = rng.range(-PI, PI);
        let (t4, _) = dh_route(k, phi, 0.08);
        let g = mat4(needle1::f64::fk_needle(&[k, phi]));
        assert!((g - t4).abs().max() < 1e-14, "arc: k={k} phi={phi}\n{g}\n{t4}");
        let k = k / 5.0; // within the arm's limits
        let (_, t5) = dh_route(k, phi, 0.016);
        let g = mat4(arm::f64::fk_seg1(&[k, phi, 0.3, 0.1, -2.0, 0.5]));
        assert!((g - t5).abs().max() < 1e-14, "no twist: k={k} phi={phi}\n{g}\n{t5}");
    }
}

const NEAR_ZERO: [f64; 7] = [0.0, 1e-12, -1e-12, 1e-8, -1e-8, 1e-4, -1e-4];

/// At and near zero curvature the generated transform and Jacobian are
/// finite and equal the series reference: within 4 ulp of 1 (rotations,
/// Jacobian entries of order <= 1) = 1e-15.
#[test]
fn finite_and_exact_near_zero_curvature() {
    let mut rng = Rng(0x5eed_0002);
    for &k in &NEAR_ZERO {
        for _ in 0..20 {
            let phi = rng.range(-PI, PI);
            let t = needle1::f64::fk_needle(&[k, phi]);
            let j = needle1::f64::jacobian_needle(&[k, phi]);
            assert!(t.iter().flatten().chain(j.iter().flatten()).all(|x| x.is_finite()));
            let want = arc_series(k, phi, 0.08, SoftEndFrame::Arc);
            assert!((mat4(t) - want).abs().max() <= 1e-15, "k={k}: {:?}", t);
            let jw = arc_jacobian_series(k, phi, 0.08, SoftEndFrame::Arc);
            assert!((dmat(j) - &jw).abs().max() <= 1e-15, "k={k}\n{}\n{jw}", dmat(j));
            // the no-twist frame (arm segment 1)
            let q = [k, phi, 0.0, 0.0, 0.0, 0.0];
            let want = arc_series(k, phi, 0.016, SoftEndFrame::NoTwist);
            assert!((mat4(arm::f64::fk_seg1(&q)) - want).abs().max() <= 1e-15);
        }
        // exactly straight: the exact limit
        if k == 0.0 {
            let t = mat4(needle1::f64::fk_needle(&[0.0, 1.0]));
            let mut want = Matrix4::identity();
            want[(0, 0)] = 1f64.cos();
            want[(0, 1)] = -1f64.sin();
            want[(1, 0)] = 1f64.sin();
            want[(1, 1)] = 1f64.cos();
            want[(2, 3)] = 0.08;
            assert_eq!(t, want);
        }
    }
}

/// Multi-segment and hybrid models near zero bending: finite, the transform
/// equals the reference (series near zero) to 1e-15, and the Jacobian equals
/// central differences of the reference (step 1e-6: rounding error about
/// 1e-16 * 0.1 / 1e-6 = 1e-11, truncation below 1e-12) to 1e-9. The finger's
/// `dx`, `dy` act through 1/d = 125 1/m (third derivatives ~ 2e6): step 1e-7
/// (truncation 1e-14 * 2e6 / 6 = 3e-9, rounding 1e-9) and 1e-8 relative to
/// max(1, |entry|).
#[test]
fn chains_near_zero_bending() {
    let mut rng = Rng(0x5eed_0003);
    let (m2, ma, mf) = (
        model("soft_needle_2"),
        model("soft_cable_arm"),
        model("soft_hybrid_finger"),
    );
    for &k in &NEAR_ZERO {
        for _ in 0..5 {
            let (p1, p2, p3) = (rng.range(-PI, PI), rng.range(-PI, PI), rng.range(-PI, PI));
            let q = DVector::from_vec(vec![k, p1, -k, p2]);
            let t = needle2::f64::fk_section2(&arr(&q));
            let j = needle2::f64::jacobian_section2(&arr(&q));
            assert!(t.iter().flatten().chain(j.iter().flatten()).all(|x| x.is_finite()));
            let want = fk_soft(&m2, &q, frame(&m2, "section2")).unwrap();
            assert!((mat4(t) - want).abs().max() <= 1e-15);
            let fd = fd_jacobian_soft(&m2, &q, frame(&m2, "section2"), 1e-6);
            assert!((dmat(j) - &fd).abs().max() <= 1e-9, "{}\n{fd}", dmat(j));

            let q = DVector::from_vec(vec![k, p1, k, p2, -k, p3]);
            let t = arm::f64::fk_seg3(&arr(&q));
            let j = arm::f64::jacobian_seg3(&arr(&q));
            assert!(t.iter().flatten().chain(j.iter().flatten()).all(|x| x.is_finite()));
            let want = fk_soft(&ma, &q, frame(&ma, "seg3")).unwrap();
            assert!((mat4(t) - want).abs().max() <= 1e-15);
            let fd = fd_jacobian_soft(&ma, &q, frame(&ma, "seg3"), 1e-6);
            assert!((dmat(j) - &fd).abs().max() <= 1e-9, "{}\n{fd}", dmat(j));

            // delta parametrisation: Delta = k scaled to the finger (d = 8 mm, dx ~ d theta)
            let q = DVector::from_vec(vec![p1 / 4.0, k * 0.008 * p2.cos(), k * 0.008 * p2.sin(), 0.004]);
            let t = finger::f64::fk_tip(&arr(&q));
            let j = finger::f64::jacobian_tip(&arr(&q));
            assert!(
                t.iter().flatten().chain(j.iter().flatten()).all(|x| x.is_finite()),
                "{q}"
            );
            let want = fk_soft(&mf, &q, frame(&mf, "tip")).unwrap();
            assert!((mat4(t) - want).abs().max() <= 1e-15);
            let fd = fd_jacobian_soft(&mf, &q, frame(&mf, "tip"), 1e-7);
            assert!(rel_err(&dmat(j), &fd) <= 1e-8, "{}\n{fd}", dmat(j));
        }
    }
}

/// Away from zero, at random states within the joint limits: transforms to
/// 1e-14 and Jacobians to central differences (step 1e-6; see above) to 1e-8
/// (the finger's `dx`, `dy` act through 1/d = 125 1/m: its angular entries
/// reach ~100 and its third derivatives ~1e5, so there the bound is 1e-8
/// relative to max(1, |entry|)).
#[test]
fn random_states_against_reference() {
    let mut rng = Rng(0x5eed_0004);
    let (m1, m2, ma, mf) = (
        model("soft_needle_1"),
        model("soft_needle_2"),
        model("soft_cable_arm"),
        model("soft_hybrid_finger"),
    );
    for _ in 0..100 {
        let q = sample_q(&m1, &mut rng);
        let t = mat4(needle1::f64::fk_needle(&arr(&q)));
        assert!((t - fk_soft(&m1, &q, frame(&m1, "needle")).unwrap()).abs().max() < 1e-14);
        let fd = fd_jacobian_soft(&m1, &q, frame(&m1, "needle"), 1e-6);
        assert!((dmat(needle1::f64::jacobian_needle(&arr(&q))) - fd).abs().max() < 1e-8);

        let q = sample_q(&m2, &mut rng);
        for (name, t, j) in [
            (
                "section1",
                needle2::f64::fk_section1(&arr(&q)),
                needle2::f64::jacobian_section1(&arr(&q)),
            ),
            (
                "section2",
                needle2::f64::fk_section2(&arr(&q)),
                needle2::f64::jacobian_section2(&arr(&q)),
            ),
        ] {
            let f = frame(&m2, name);
            assert!((mat4(t) - fk_soft(&m2, &q, f).unwrap()).abs().max() < 1e-14);
            let fd = fd_jacobian_soft(&m2, &q, f, 1e-6);
            assert!((dmat(j) - fd).abs().max() < 1e-8, "{name}");
        }

        let q = sample_q(&ma, &mut rng);
        for (name, t) in [
            ("seg1", arm::f64::fk_seg1(&arr(&q))),
            ("seg2", arm::f64::fk_seg2(&arr(&q))),
            ("seg3", arm::f64::fk_seg3(&arr(&q))),
        ] {
            assert!((mat4(t) - fk_soft(&ma, &q, frame(&ma, name)).unwrap()).abs().max() < 1e-14);
        }
        let fd = fd_jacobian_soft(&ma, &q, frame(&ma, "seg3"), 1e-6);
        assert!((dmat(arm::f64::jacobian_seg3(&arr(&q))) - fd).abs().max() < 1e-8);

        let q = sample_q(&mf, &mut rng);
        for (name, t, j) in [
            (
                "soft",
                finger::f64::fk_soft(&arr(&q)),
                finger::f64::jacobian_soft(&arr(&q)),
            ),
            (
                "tip",
                finger::f64::fk_tip(&arr(&q)),
                finger::f64::jacobian_tip(&arr(&q)),
            ),
        ] {
            let f = frame(&mf, name);
            assert!(
                (mat4(t) - fk_soft(&mf, &q, f).unwrap()).abs().max() < 1e-14,
                "{name} {q} {} {}",
                mat4(t),
                fk_soft(&mf, &q, f).unwrap()
            );
            let fd = fd_jacobian_soft(&mf, &q, f, 1e-6);
            assert!(rel_err(&dmat(j), &fd) < 1e-8, "{name}\n{}\n{fd}", dmat(j));
        }
    }
}

/// The backbone kernel: at `s = l` it is the frame origin (1e-15), at `s = 0`
/// the segment's base, and in between the reference arc of length `s` composed
/// with the parent's pose (1e-15).
#[test]
fn backbone_shape() {
    let mut rng = Rng(0x5eed_0005);
    let ma = model("soft_cable_arm");
    for _ in 0..50 {
        let q = sample_q(&ma, &mut rng);
        let all = fk_soft_all(&ma, &q).unwrap();
        let q_full = tests::full_joint_values(&ma, &q).unwrap();
        type Shape = fn(&[f64; 6], &[f64; 1]) -> [f64; 3];
        let shapes: [Shape; 3] = [arm::f64::shape_seg1, arm::f64::shape_seg2, arm::f64::shape_seg3];
        for (i, shape) in shapes.iter().enumerate() {
            let f = &ma.frames[i];
            let Transform::Soft(seg) = &f.transform else { panic!() };
            let (k, phi, l) = configuration(&ma, seg, &q_full);
            let parent = f.parent.map_or(Matrix4::identity(), |p| all[p.0]);
            for frac in [0.0, 0.25, 0.5, 0.9, 1.0] {
                let s = frac * l;
                let p = shape(&arr(&q), &[s]);
                let want = parent * arc_reference(k, phi, s, seg.end_frame);
                for r in 0..3 {
                    assert!((p[r] - want[(r, 3)]).abs() < 1e-15, "seg{} s={s} {p:?} {want}", i + 1);
                }
            }
            let end = shape(&arr(&q), &[l]);
            for r in 0..3 {
                assert!((end[r] - all[i][(r, 3)]).abs() < 1e-15);
            }
        }
    }
    // the finger (delta parametrisation with elongation): s / l of the current length
    let mf = model("soft_hybrid_finger");
    let fi = mf.frame_by_name("soft").unwrap().0;
    for _ in 0..50 {
        let q = sample_q(&mf, &mut rng);
        let all = fk_soft_all(&mf, &q).unwrap();
        let q_full = tests::full_joint_values(&mf, &q).unwrap();
        let Transform::Soft(seg) = &mf.frames[fi].transform else {
            panic!()
        };
        let (k, phi, l) = configuration(&mf, seg, &q_full);
        let parent = all[mf.frames[fi].parent.unwrap().0];
        for frac in [0.0, 0.3, 0.7, 1.0] {
            let p = finger::f64::shape_soft(&arr(&q), &[frac * l]);
            let want = parent * arc_reference(k, phi, frac * l, seg.end_frame);
            for r in 0..3 {
                assert!((p[r] - want[(r, 3)]).abs() < 1e-15, "finger s={} {p:?}", frac * l);
            }
        }
    }
    // straight finger backbone: points along the knuckle's z axis
    let p = finger::f64::shape_soft(&[0.0, 0.0, 0.0, 0.0], &[0.03]);
    let knuckle = fk_soft(&model("soft_hybrid_finger"), &DVector::zeros(4), model_dsl::FrameId(0)).unwrap();
    for r in 0..3 {
        assert!((p[r] - (knuckle[(r, 3)] + 0.03 * knuckle[(r, 2)])).abs() < 1e-15);
    }
}

/// f32 kernels against f64 at random states and at zero bending. The f32
/// code carries ~1e-7 relative rounding per operation through chains of up
/// to a few hundred dependent operations on values of order 1: 2e-5 relative
/// to max(1, |value|) (the finger's angular Jacobian entries reach 125).
#[test]
fn f32_agrees_with_f64() {
    let mut rng = Rng(0x5eed_0006);
    let close = |a: &[f32], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (*x as f64 - y).abs() <= 2e-5 * y.abs().max(1.0))
    };
    let f32s = |q: &DVector<f64>| -> Vec<f32> { q.iter().map(|&x| x as f32).collect() };
    let (m1, m2, ma, mf) = (
        model("soft_needle_1"),
        model("soft_needle_2"),
        model("soft_cable_arm"),
        model("soft_hybrid_finger"),
    );
    for i in 0..100 {
        let zero = i % 10 == 0;
        let pick = |m: &Model, rng: &mut Rng| {
            if zero {
                DVector::zeros(m.independent_joints().len())
            } else {
                sample_q(m, rng)
            }
        };
        let q = pick(&m1, &mut rng);
        let (qf, q64) = (f32s(&q), arr::<2>(&q));
        let qf: [f32; 2] = core::array::from_fn(|i| qf[i]);
        assert!(close(
            needle1::f32::fk_needle(&qf).as_flattened(),
            needle1::f64::fk_needle(&q64).as_flattened()
        ));
        assert!(close(
            needle1::f32::jacobian_needle(&qf).as_flattened(),
            needle1::f64::jacobian_needle(&q64).as_flattened()
        ));
        assert!(close(
            &needle1::f32::shape_needle(&qf, &[0.05]),
            &needle1::f64::shape_needle(&q64, &[0.05])
        ));

        let q = pick(&m2, &mut rng);
        let (qf, q64) = (f32s(&q), arr::<4>(&q));
        let qf: [f32; 4] = core::array::from_fn(|i| qf[i]);
        assert!(close(
            needle2::f32::fk_section2(&qf).as_flattened(),
            needle2::f64::fk_section2(&q64).as_flattened()
        ));
        assert!(close(
            needle2::f32::jacobian_section2(&qf).as_flattened(),
            needle2::f64::jacobian_section2(&q64).as_flattened()
        ));

        let q = pick(&ma, &mut rng);
        let (qf, q64) = (f32s(&q), arr::<6>(&q));
        let qf: [f32; 6] = core::array::from_fn(|i| qf[i]);
        assert!(close(
            arm::f32::fk_seg3(&qf).as_flattened(),
            arm::f64::fk_seg3(&q64).as_flattened()
        ));
        assert!(close(
            arm::f32::jacobian_seg3(&qf).as_flattened(),
            arm::f64::jacobian_seg3(&q64).as_flattened()
        ));
        assert!(close(
            &arm::f32::cable_lengths_seg3(&qf),
            &arm::f64::cable_lengths_seg3(&q64)
        ));
        assert!(close(
            &arm::f32::shape_seg3(&qf, &[0.03]),
            &arm::f64::shape_seg3(&q64, &[0.03])
        ));

        let q = pick(&mf, &mut rng);
        let (qf, q64) = (f32s(&q), arr::<4>(&q));
        let qf: [f32; 4] = core::array::from_fn(|i| qf[i]);
        assert!(close(
            finger::f32::fk_tip(&qf).as_flattened(),
            finger::f64::fk_tip(&q64).as_flattened()
        ));
        assert!(close(
            finger::f32::jacobian_tip(&qf).as_flattened(),
            finger::f64::jacobian_tip(&q64).as_flattened()
        ));
    }
}
