//! Cable (tendon) lengths of the generated kernels against cable paths
//! measured on the reference backbone (`tests::soft::cable_length_by_path`).

use generated::soft_cable_arm as arm;
use generated::soft_hybrid_finger as finger;
use model_dsl::{Model, Transform};
use nalgebra::DVector;
use std::f64::consts::PI;
use tests::sampling::{sample_q, Rng};
use tests::soft::*;

fn model(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Polyline samples per continuous segment: the chord error of a polyline
/// of `m` pieces on an arc of angle theta is `l theta^2 / (24 m^2) + O(m^-4)`;
/// one Richardson step `(4 L(2m) - L(m)) / 3` removes the `m^-2` term, leaving
/// `~ l theta^4 / (1920 m^4)`, below 1e-17 m for theta <= 1.3 rad, l <= 0.1 m,
/// m = 2000.
const SAMPLES: usize = 2000;

/// The reference length of each cable ending at soft frame `end`: the sum,
/// over that frame and its soft ancestors, of the measured path length.
fn reference_lengths(m: &Model, q: &DVector<f64>, end: usize) -> Vec<f64> {
    let q_full = tests::full_joint_values(m, q).unwrap();
    let Transform::Soft(last) = &m.frames[end].transform else {
        panic!()
    };
    let mut chain = Vec::new();
    let mut cur = Some(end);
    while let Some(f) = cur {
        if let Transform::Soft(s) = &m.frames[f].transform {
            chain.push(s);
        }
        cur = m.frames[f].parent.map(|p| p.0);
    }
    last.cables
        .iter()
        .map(|c| {
            let beta = tests::eval::eval_at(m, &c.angle, &q_full);
            let r = tests::eval::eval_at(m, &c.radius, &q_full);
            chain
                .iter()
                .map(|s| {
                    let (k, phi, l) = configuration(m, s, &q_full);
                    let coarse = cable_length_by_path(k, phi, l, beta, r, s.disks, SAMPLES);
                    let fine = cable_length_by_path(k, phi, l, beta, r, s.disks, 2 * SAMPLES);
                    match s.disks {
                        Some(_) => fine, // exact chords, independent of SAMPLES
                        None => (4.0 * fine - coarse) / 3.0,
                    }
                })
                .sum()
        })
        .collect()
}

fn arr<const N: usize>(q: &DVector<f64>) -> [f64; N] {
    core::array::from_fn(|i| q[i])
}

/// All cables of the arm (segments 1, 2 continuous, 3 with 10 disks) and the
/// finger (delta parametrisation), at random states and straight: 1e-12 m
/// (extrapolated polyline error < 1e-17, rounding of 4000 summed chords ~1e-14).
#[test]
fn cable_lengths_match_measured_paths() {
    let mut rng = Rng(0xcab1e);
    let ma = model("soft_cable_arm");
    let mf = model("soft_hybrid_finger");
    for i in 0..40 {
        let q = if i == 0 {
            DVector::zeros(6)
        } else {
            sample_q(&ma, &mut rng)
        };
        let got = [
            arm::f64::cable_lengths_seg1(&arr(&q)),
            arm::f64::cable_lengths_seg2(&arr(&q)),
            arm::f64::cable_lengths_seg3(&arr(&q)),
        ];
        for (f, g) in got.iter().enumerate() {
            let want = reference_lengths(&ma, &q, f);
            for c in 0..3 {
                assert!(
                    (g[c] - want[c]).abs() < 1e-12,
                    "seg{} cable {c}: {} vs {}",
                    f + 1,
                    g[c],
                    want[c]
                );
            }
        }
        if i == 0 {
            // straight: every cable as long as the segments it runs through
            assert_eq!(got[0], [0.016; 3]);
            for c in got[2] {
                assert!((c - 0.082).abs() < 1e-16);
            }
        }
        let q = if i == 0 {
            DVector::zeros(4)
        } else {
            sample_q(&mf, &mut rng)
        };
        let g = finger::f64::cable_lengths_soft(&arr(&q));
        let want = reference_lengths(&mf, &q, mf.frame_by_name("soft").unwrap().0);
        for c in 0..3 {
            assert!(
                (g[c] - want[c]).abs() < 1e-12,
                "finger cable {c}: {} vs {}",
                g[c],
                want[c]
            );
        }
    }
}

/// The n-disk length `l_c = 2 n r_i sin(theta / (2n))` (`r_i` the cable's
/// radius of curvature) against the chord sum it models: the half angle
/// `theta / (2n)` is right (1e-15); `sin(theta / n)`, as it is sometimes
/// printed, is not (off by about a factor 2 for small theta). And the
/// inverse `l = (2n/kappa) asin(l_c kappa / 2n)` recovers the arc length
/// from the backbone's chord sum (1e-15) only with the half angle.
#[test]
fn n_disk_formula_needs_the_half_angle() {
    for &(kappa, l, n) in &[(8.0, 0.06, 10u32), (20.0, 0.1, 4), (-5.0, 0.05, 1), (3.0, 0.2, 100)] {
        let theta = kappa * l;
        // the backbone (r = 0) as chords between disks
        let chords = cable_length_by_path(kappa, 0.0, l, 0.0, 0.0, Some(n), 0);
        let nf = n as f64;
        let half = 2.0 * nf * (theta / (2.0 * nf)).sin() / kappa;
        let full = 2.0 * nf * (theta / nf).sin() / kappa;
        assert!((chords - half).abs() < 1e-15, "{chords} vs {half}");
        assert!(
            (chords - full).abs() > 0.1 * l,
            "the full-angle form would agree: {chords} vs {full}"
        );
        let back = 2.0 * nf / kappa * (chords * kappa / (2.0 * nf)).asin();
        assert!((back - l).abs() < 1e-15);
        // a cable at angle beta, radius r: radius of curvature 1/kappa - r cos(beta - phi)
        let (phi, beta, r) = (0.4f64, 2.0f64, 0.01f64);
        let rho = 1.0 / kappa - r * (beta - phi).cos();
        let cable = cable_length_by_path(kappa, phi, l, beta, r, Some(n), 0);
        assert!((cable - 2.0 * nf * rho * (theta / (2.0 * nf)).sin()).abs() < 1e-15);
    }
}

/// The closed-form three-cable inverse map (Jones & Walker 2006; cable 1 at
/// 90 deg, 2 at 210, 3 at 330, radius d): `l = (l1 + l2 + l3)/3`,
/// `kappa = 2 sqrt(l1^2 + l2^2 + l3^2 - l1 l2 - l1 l3 - l2 l3) / (d (l1 + l2 + l3))`,
/// `phi = atan2(sqrt(3) (l2 + l3 - 2 l1), 3 (l2 - l3))` (a commonly printed
/// tan^-1 of the quotient loses the quadrant; atan2 keeps it), applied to
/// the generated continuous cable lengths of the arm's first segment, round
/// trip at random states, by the generated `cable_inverse_seg1` and by the
/// closed form above. The map
/// gives kappa >= 0, so a negative kappa comes back as `|kappa|` with
/// `phi + pi`. Tolerance 1e-9 relative: the square root of a difference of
/// squares of lengths ~0.016 m loses ~7 digits at the smallest curvatures
/// sampled (hence kappa >= 0.5 1/m).
#[test]
fn three_cable_inverse_round_trip() {
    let mut rng = Rng(0x1a7e);
    let d = 0.101;
    for _ in 0..500 {
        let mut kappa = rng.range(0.5, 8.9);
        if rng.next() < 0.5 {
            kappa = -kappa;
        }
        let phi = rng.range(-PI, PI);
        let q = [kappa, phi, 0.0, 0.0, 0.0, 0.0];
        let [l1, l2, l3] = arm::f64::cable_lengths_seg1(&q);
        let l = (l1 + l2 + l3) / 3.0;
        let k = 2.0 * (l1 * l1 + l2 * l2 + l3 * l3 - l1 * l2 - l1 * l3 - l2 * l3).sqrt() / (d * (l1 + l2 + l3));
        let f = (3f64.sqrt() * (l2 + l3 - 2.0 * l1)).atan2(3.0 * (l2 - l3));
        // the generated inverse (sum-of-squares form) agrees with the closed form
        let [gk, gf, gl] = arm::f64::cable_inverse_seg1(&[l1, l2, l3]);
        assert!((gk - k).abs() < 1e-9 * k && (gf - f).abs() < 1e-12 && (gl - l).abs() < 1e-17);
        let gk32 = arm::f32::cable_inverse_seg1(&[l1 as f32, l2 as f32, l3 as f32])[0] as f64;
        assert!((gk32 - k).abs() < 1e-3 * k, "f32 {gk32} vs {k}");
        assert!((l - 0.016).abs() < 1e-17);
        assert!((k - kappa.abs()).abs() < 1e-9 * kappa.abs(), "{k} vs {kappa}");
        let want = if kappa > 0.0 { phi } else { phi + PI };
        let dphi = (f - want).rem_euclid(2.0 * PI);
        assert!(dphi.min(2.0 * PI - dphi) < 1e-9, "{f} vs {want}");
    }
    // a worked case: l = (0.016, 0.006, 0.006) m, d = 0.101 m
    let (l1, l2, l3) = (0.016f64, 0.006f64, 0.006f64);
    let k = 2.0 * (l1 * l1 + l2 * l2 + l3 * l3 - l1 * l2 - l1 * l3 - l2 * l3).sqrt() / (d * (l1 + l2 + l3));
    // by hand: sqrt(1e-4) = 0.01, kappa = 0.02 / (0.101 * 0.028) = 7.0721 1/m, phi = -90 deg
    assert!((k - 7.072136).abs() < 1e-6);
    let f = (3f64.sqrt() * (l2 + l3 - 2.0 * l1)).atan2(3.0 * (l2 - l3));
    assert!((f + PI / 2.0).abs() < 1e-15);
    let g = arm::f64::cable_inverse_seg1(&[l1, l2, l3]);
    assert!((g[0] - 7.072136).abs() < 1e-6 && (g[1] + PI / 2.0).abs() < 1e-15 && (g[2] - 0.028 / 3.0).abs() < 1e-17);
    // straight: equal lengths give kappa = 0 exactly, phi = beta_1 - 90 deg = 0
    assert_eq!(arm::f64::cable_inverse_seg1(&[0.016; 3]), [0.0, 0.0, 0.016]);
    // and forward again: l_i = l - kappa l d cos(beta_i - phi) at l = mean
    let l = (l1 + l2 + l3) / 3.0;
    for (beta, want) in [(90f64, l1), (210.0, l2), (330.0, l3)] {
        let li = l - k * l * d * (beta.to_radians() - f).cos();
        assert!((li - want).abs() < 1e-15, "{beta}: {li}");
    }
}

/// The actuator Jacobians `dl_i/dq` against central differences (step 1e-6)
/// of the measured cable paths, at random states and straight (where the
/// inverse map's derivative does not exist but this one does). The path
/// lengths are smooth in `q` to ~1e-16 m, so the differences carry about
/// 1e-16 / 1e-6 = 1e-10 of rounding: 1e-8 absolute (entries up to ~0.1 m).
#[test]
fn cable_jacobians_match_finite_differences() {
    let mut rng = Rng(0x1ac0b);
    let ma = model("soft_cable_arm");
    let mf = model("soft_hybrid_finger");
    let fd = |m: &Model, q: &DVector<f64>, end: usize| {
        let n = q.len();
        let mut out = vec![[0.0; 3]; n];
        for k in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += 1e-6;
            qm[k] -= 1e-6;
            let (a, b) = (reference_lengths(m, &qp, end), reference_lengths(m, &qm, end));
            for i in 0..3 {
                out[k][i] = (a[i] - b[i]) / 2e-6;
            }
        }
        out
    };
    for i in 0..4 {
        let q = if i == 0 {
            DVector::zeros(6)
        } else {
            sample_q(&ma, &mut rng)
        };
        let got = [
            arm::f64::cable_jacobian_seg1(&arr(&q)),
            arm::f64::cable_jacobian_seg2(&arr(&q)),
            arm::f64::cable_jacobian_seg3(&arr(&q)),
        ];
        for (f, g) in got.iter().enumerate() {
            let want = fd(&ma, &q, f);
            for c in 0..3 {
                for k in 0..6 {
                    assert!(
                        (g[c][k] - want[k][c]).abs() < 1e-8,
                        "seg{} cable {c} q{k}: {} vs {}",
                        f + 1,
                        g[c][k],
                        want[k][c]
                    );
                }
            }
        }
        let q = if i == 0 {
            DVector::zeros(4)
        } else {
            sample_q(&mf, &mut rng)
        };
        let g = finger::f64::cable_jacobian_soft(&arr(&q));
        let want = fd(&mf, &q, mf.frame_by_name("soft").unwrap().0);
        for c in 0..3 {
            for k in 0..4 {
                assert!(
                    (g[c][k] - want[k][c]).abs() < 1e-8,
                    "finger cable {c} q{k}: {} vs {}",
                    g[c][k],
                    want[k][c]
                );
            }
        }
    }
}

/// The damped-least-squares cable step against nalgebra: with the generated
/// position Jacobian `J` and actuator Jacobian `L` (both checked against
/// finite differences elsewhere), `Delta l = L J^T (J J^T + lambda^2 I)^-1 dp`
/// by an LU solve: 1e-10 relative (the 3 x 3 system has condition number up
/// to ~1e6 at lambda = 1e-3 m). Finite at the straight configuration.
#[test]
fn damped_least_squares_cable_step() {
    use nalgebra::{DMatrix, Matrix3, Vector3};
    let mut rng = Rng(0xd15);
    let ma = model("soft_cable_arm");
    let mf = model("soft_hybrid_finger");
    let check = |j6: DMatrix<f64>, l: DMatrix<f64>, dp: Vector3<f64>, lam: f64, got: &[f64]| {
        let jv = j6.rows(0, 3).into_owned();
        let a: Matrix3<f64> =
            Matrix3::from_fn(|r, c| (jv.row(r) * jv.row(c).transpose())[0]) + Matrix3::identity() * lam * lam;
        let y = a.lu().solve(&dp).unwrap();
        let dq = jv.transpose() * DMatrix::from_column_slice(3, 1, y.as_slice());
        let want = l * dq;
        let scale = want.abs().max().max(1e-300);
        for (i, g) in got.iter().enumerate() {
            assert!(g.is_finite());
            assert!((g - want[i]).abs() < 1e-10 * scale, "{got:?} vs {want}");
        }
    };
    for i in 0..30 {
        let lam = [1e-3, 1e-2, 0.1][i % 3];
        let dp = Vector3::new(rng.range(-1e-3, 1e-3), rng.range(-1e-3, 1e-3), rng.range(-1e-3, 1e-3));
        let q = if i == 0 {
            DVector::zeros(6)
        } else {
            sample_q(&ma, &mut rng)
        };
        let j6 = arm::f64::jacobian_seg3(&arr(&q));
        let l = arm::f64::cable_jacobian_seg3(&arr(&q));
        let got = arm::f64::cable_step_seg3(&arr(&q), &[dp.x, dp.y, dp.z], &[lam]);
        check(
            DMatrix::from_fn(6, 6, |r, c| j6[r][c]),
            DMatrix::from_fn(3, 6, |r, c| l[r][c]),
            dp,
            lam,
            &got,
        );
        let q = if i == 0 {
            DVector::zeros(4)
        } else {
            sample_q(&mf, &mut rng)
        };
        let j6 = finger::f64::jacobian_soft(&arr(&q));
        let l = finger::f64::cable_jacobian_soft(&arr(&q));
        let got = finger::f64::cable_step_soft(&arr(&q), &[dp.x, dp.y, dp.z], &[lam]);
        check(
            DMatrix::from_fn(6, 4, |r, c| j6[r][c]),
            DMatrix::from_fn(3, 4, |r, c| l[r][c]),
            dp,
            lam,
            &got,
        );
    }
}

/// The actuator-space Jacobians of the arm's first segment (three
/// cables at 90, 210, 330 deg, radius 0.101 m, continuous):
/// `J_spec = d(kappa, phi, l)/d(l1, l2, l3)` (`cable_inverse_jacobian_seg1`)
/// and `J = J_ind J_spec` (`cable_task_jacobian_seg1`), against the measured
/// cable paths and the reference arc. With `M = dl/d(kappa, phi, l)` by
/// central differences (step 1e-6 in each) of the measured path lengths,
/// `J_spec M = I` and `J M = J_ind` (the reference arc's Jacobian in
/// `(kappa, phi, l)`, central differences). Error budget: a measured length
/// is a sum of 4000 chords of ~4e-6 m, whose rounding random-walks to
/// ~sqrt(4000) * 3.5e-18 ~ 2e-16 m; over the step 1e-6 that is ~2e-10 in
/// `M` (truncation h^2 l'''/6 is far below). `J_spec` entries reach
/// `1/(kappa l d)` ~ 1.2e3 at the smallest sampled kappa (0.5 1/m), three
/// terms per entry: `J_spec M` within ~7e-7 of `I`, bound 1e-6. `J M - J_ind
/// = J_ind (J_spec M - I)` with `J_ind` entries up to ~9 (`dw/dl = kappa`),
/// plus the ~1e-10 differencing error of `J_ind`: bound 1e-5. (Measured:
/// printed with `--nocapture`, ~6e-8 and ~8e-10.) kappa >= 0.5 1/m: at equal
/// lengths (kappa = 0) the inverse map has a branch point and both matrices
/// are undefined (documented).
#[test]
fn spec_and_task_jacobians_of_the_three_cable_inverse() {
    let mut rng = Rng(0x5bec);
    let (d, l0) = (0.101, 0.016);
    let betas = [90f64.to_radians(), 210f64.to_radians(), 330f64.to_radians()];
    let measured = |k: f64, phi: f64, l: f64| -> [f64; 3] {
        betas.map(|beta| {
            let coarse = cable_length_by_path(k, phi, l, beta, d, None, SAMPLES);
            let fine = cable_length_by_path(k, phi, l, beta, d, None, 2 * SAMPLES);
            (4.0 * fine - coarse) / 3.0
        })
    };
    let (mut worst_spec, mut worst_task) = (0.0f64, 0.0f64);
    for _ in 0..40 {
        let k = rng.range(0.5, 8.9);
        let phi = rng.range(-PI, PI);
        let x = [k, phi, l0];
        let lengths = measured(k, phi, l0);
        let h = 1e-6;
        // M[i][c] = d l_i / d x_c
        let mut mm = nalgebra::Matrix3::<f64>::zeros();
        let mut jind = nalgebra::Matrix6x3::<f64>::zeros();
        for c in 0..3 {
            let (mut xp, mut xm) = (x, x);
            xp[c] += h;
            xm[c] -= h;
            let (lp, lm) = (measured(xp[0], xp[1], xp[2]), measured(xm[0], xm[1], xm[2]));
            for i in 0..3 {
                mm[(i, c)] = (lp[i] - lm[i]) / (2.0 * h);
            }
            let end = model_dsl::SoftEndFrame::NoTwist;
            let (tp, tm) = (
                arc_reference(xp[0], xp[1], xp[2], end),
                arc_reference(xm[0], xm[1], xm[2], end),
            );
            let t0 = arc_reference(x[0], x[1], x[2], end);
            let dt = (tp - tm) / (2.0 * h);
            let r0 = t0.fixed_view::<3, 3>(0, 0);
            let w = dt.fixed_view::<3, 3>(0, 0) * r0.transpose();
            for r in 0..3 {
                jind[(r, c)] = dt[(r, 3)];
            }
            jind[(3, c)] = w[(2, 1)];
            jind[(4, c)] = w[(0, 2)];
            jind[(5, c)] = w[(1, 0)];
        }
        let js = arm::f64::cable_inverse_jacobian_seg1(&lengths);
        let js = nalgebra::Matrix3::from_fn(|r, c| js[r][c]);
        let e = (js * mm - nalgebra::Matrix3::identity()).abs().max();
        assert!(e < 1e-6, "J_spec M - I = {e} at kappa {k}, phi {phi}");
        worst_spec = worst_spec.max(e);
        let jt = arm::f64::cable_task_jacobian_seg1(&lengths);
        let jt = nalgebra::Matrix6x3::from_fn(|r, c| jt[r][c]);
        let e = (jt * mm - jind).abs().max();
        assert!(e < 1e-5, "J M - J_ind = {e} at kappa {k}, phi {phi}\n{jt}\n{jind}");
        worst_task = worst_task.max(e);
        let jt32 = arm::f32::cable_task_jacobian_seg1(&lengths.map(|v| v as f32));
        assert!(jt32.iter().flatten().all(|v| v.is_finite()));
    }
    println!("J_spec M - I: {worst_spec:.2e} (bound 1e-6); J M - J_ind: {worst_task:.2e} (bound 1e-5)");
}
