//! Rolling contact joints and tendons of the generated kernels against
//! references written here from the geometry (nalgebra and closed forms).
//!
//! * The rolling joint's forward kinematics against the two-hinge
//!   construction `Rx(theta/2) Tz(2R) Rx(theta/2)` and the closed-form
//!   centre offset `Rx(theta/2) [0, 0, 2R]`; rolling without slip: the
//!   distal body's velocity at the contact point is zero.
//! * The conical joint (evaluated through the derived kernels of a corpus
//!   model) against the contact-point formula of the conical rolling joint:
//!   `C_12 = Rx(theta/2) Ry(beta) Rx(theta/2)` written out entry by entry,
//!   `beta = 2 alpha` the angle between the cone axes, and the centre
//!   offset `Rx(theta/2) Ry(beta/2) [0, 0, 2R]`.
//! * Tendon lengths against the closed form `l = 2R - 2d sin(theta/2)` of a
//!   tendon through holes level with the centres at `d` from the centre
//!   plane, against the distance of the holes placed by the generated
//!   forward kinematics, and pulleys `l = r theta`.
//! * `L`, `J_m` against central differences of `l(q)`, `p(q)`; the power
//!   balance `tau^T qd = T_m^T pd`; `tau` against the virtual work of the
//!   tensions.
//! * The tension map against an independent nalgebra SVD solve
//!   (pseudo-inverse and null space), and finite flags at a singular
//!   configuration.

use codegen::internal::{self as generate, Arg, Kernel};
use generated::tendon_finger::f64 as k;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix4, Translation3, UnitQuaternion, Vector3};
use std::path::Path;
use tests::sampling::{sample_q, Rng};

const MM: f64 = 1e-3;
/// Rolling radii of the three joints, m (the model file's 9, 6, 4.5 mm).
const R: [f64; 3] = [9.0 * MM, 6.0 * MM, 4.5 * MM];
/// Fixed offsets from a body's origin to the next joint's proximal centre, m.
const OFFSET: [f64; 3] = [25.0 * MM, 14.5 * MM, 15.5 * MM];
/// Spool radius of every tendon, m.
const SPOOL: f64 = 6.0 * MM;
/// States per test.
const SAMPLES: usize = 200;

fn model() -> model_dsl::Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/tendon_finger.toml");
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn m4(t: [[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| t[r][c])
}

fn rx(a: f64) -> Matrix4<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a),
    )
    .to_homogeneous()
}

fn tz(z: f64) -> Matrix4<f64> {
    Isometry3::translation(0.0, 0.0, z).to_homogeneous()
}

fn a3(q: &DVector<f64>) -> [f64; 3] {
    [q[0], q[1], q[2]]
}

/// World poses of the three joints' proximal centres and distal frames.
fn joint_frames(q: &[f64; 3]) -> [(Matrix4<f64>, Matrix4<f64>); 3] {
    let d1 = m4(k::fk_proximal(q));
    let d2 = m4(k::fk_middle(q));
    let d3 = m4(k::fk_distal(q));
    [
        (Matrix4::identity(), d1),
        (d1 * tz(OFFSET[0]), d2),
        (d2 * tz(OFFSET[1]), d3),
    ]
}

fn max_abs(m: &Matrix4<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Relative pose of each rolling joint against `Rx(theta/2) Tz(2R) Rx(theta/2)`
/// and the offset `[0, -2R sin(theta/2), 2R cos(theta/2)]`; bound 1e-12
/// (m and rotation entries): products of a few f64 transforms of size < 0.1 m.
#[test]
fn rolling_joint_is_two_hinges_of_half_the_angle() {
    let m = model();
    let mut rng = Rng::new(7);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        for (j, (p, d)) in joint_frames(&q).iter().enumerate() {
            let rel = p.try_inverse().unwrap() * d;
            let h = q[j] / 2.0;
            let hinge = rx(h) * tz(2.0 * R[j]) * rx(h);
            worst = worst.max(max_abs(&(rel - hinge)));
            let offset = Vector3::new(0.0, -2.0 * R[j] * h.sin(), 2.0 * R[j] * h.cos());
            worst = worst.max((rel.fixed_view::<3, 1>(0, 3) - offset).amax());
            let c12 = rx(q[j]);
            worst = worst.max((rel.fixed_view::<3, 3>(0, 0) - c12.fixed_view::<3, 3>(0, 0)).amax());
        }
    }
    println!("worst rolling-joint pose error {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// `R = 6 mm`, `theta = 60 deg`: the centres are `(0, -6, 10.3923) mm` apart
/// (`2R sin 30 deg = 6`, `2R cos 30 deg = 6 sqrt 3 = 10.39230...`): the
/// printed value to its 4 decimals (bound 5e-5 mm), the exact one to 1e-12 m.
#[test]
fn rolling_joint_offset_at_sixty_degrees() {
    let q = [0.0, 60f64.to_radians(), 0.0];
    let (p, d) = joint_frames(&q)[1];
    let rel = p.try_inverse().unwrap() * d;
    let off = rel.fixed_view::<3, 1>(0, 3) / MM;
    let printed = Vector3::new(0.0, -6.0, 10.3923);
    assert!((off - printed).amax() < 5e-5, "{off}");
    let exact = Vector3::new(0.0, -6.0, 6.0 * 3f64.sqrt());
    assert!((off - exact).amax() * MM < 1e-12, "{off}");
}

/// Rolling without slip: with only `theta_k` moving, the distal body's
/// material point at the contact (midway between the centres) is at rest:
/// `v_tip + w x (c - p_tip) = 0` with column k of `jacobian_fingertip`.
/// Bound 1e-12 m/s per rad/s (velocities of size 0.1 m/s).
#[test]
fn contact_point_does_not_slip() {
    let m = model();
    let mut rng = Rng::new(8);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        let jac = k::jacobian_fingertip(&q);
        let tip = m4(k::fk_fingertip(&q)).fixed_view::<3, 1>(0, 3).into_owned();
        for (j, (p, d)) in joint_frames(&q).iter().enumerate() {
            let c = (p.fixed_view::<3, 1>(0, 3) + d.fixed_view::<3, 1>(0, 3)) / 2.0;
            let v = Vector3::new(jac[0][j], jac[1][j], jac[2][j]);
            let w = Vector3::new(jac[3][j], jac[4][j], jac[5][j]);
            worst = worst.max((v + w.cross(&(c - tip))).amax());
        }
    }
    println!("worst contact slip {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// Hole distances `d` (m) of the flexors at each joint (the model file).
const FLEXORS: [&[f64]; 3] = [&[2.5 * MM, 3.0 * MM, 3.5 * MM], &[3.0 * MM, 3.5 * MM], &[3.0 * MM]];

/// Tendon lengths: each flexor against `sum_k 2 R_k - 2 d_k sin(theta_k/2)`
/// and against the distance of its holes `[0, -d, 0]` placed by the
/// generated forward kinematics; the extensor against `r (th1 + th2 + th3)`.
/// Bound 1e-12 m (sums of a few f64 terms of size < 0.03 m).
#[test]
fn tendon_lengths_match_the_geometry() {
    let m = model();
    let mut rng = Rng::new(9);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        let l = k::tendon_lengths(&q);
        let frames = joint_frames(&q);
        for (i, ds) in FLEXORS.iter().enumerate() {
            let mut closed = 0.0;
            let mut measured = 0.0;
            for (j, &d) in ds.iter().enumerate() {
                closed += 2.0 * R[j] - 2.0 * d * (q[j] / 2.0).sin();
                let hole = nalgebra::Vector4::new(0.0, -d, 0.0, 1.0);
                let (p, dd) = frames[j];
                measured += ((p * hole) - (dd * hole)).norm();
            }
            worst = worst.max((l[i] - closed).abs()).max((l[i] - measured).abs());
        }
        worst = worst.max((l[3] - 6.0 * MM * (q[0] + q[1] + q[2])).abs());
        // p = (l(0) - l(q)) / r_spool (offset 0)
        let p = k::motor_positions(&q);
        let l0 = k::tendon_lengths(&[0.0; 3]);
        for i in 0..4 {
            worst = worst.max((p[i] - (l0[i] - l[i]) / SPOOL).abs() * SPOOL);
        }
    }
    println!("worst tendon length error {worst:e} m");
    assert!(worst < 1e-12, "{worst:e}");
}

fn fd(f: impl Fn(&[f64; 3]) -> [f64; 4], q: &[f64; 3], h: f64) -> DMatrix<f64> {
    DMatrix::from_fn(4, 3, |i, c| {
        let (mut a, mut b) = (*q, *q);
        a[c] += h;
        b[c] -= h;
        (f(&a)[i] - f(&b)[i]) / (2.0 * h)
    })
}

fn mat<const R: usize, const C: usize>(x: [[f64; C]; R]) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |r, c| x[r][c])
}

/// `L` and `J_m` against central differences (h = 1e-5 rad: truncation
/// `h^2/6 |l'''| < 1e-12`, rounding `1e-16 |l| / h < 1e-12` m/rad); bounds
/// 1e-9 m/rad for `L` and 1e-6 rad/rad for `J_m` (`L / r_spool`, r = 6 mm,
/// and `p` up to ~5 rad). Also `J_m = -L / r_spool` to 1e-12.
#[test]
fn jacobians_match_central_differences() {
    let m = model();
    let mut rng = Rng::new(10);
    let (mut wl, mut wp, mut wr) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        let l = mat(k::tendon_jacobian(&q));
        let jm = mat(k::motor_jacobian(&q));
        wl = wl.max((&l - fd(k::tendon_lengths, &q, 1e-5)).amax());
        wp = wp.max((&jm - fd(k::motor_positions, &q, 1e-5)).amax());
        wr = wr.max((&jm + &l / SPOOL).amax());
    }
    println!("worst L {wl:e} m/rad, J_m {wp:e}, J_m + L/r {wr:e}");
    assert!(wl < 1e-9 && wp < 1e-6 && wr < 1e-12, "{wl:e} {wp:e} {wr:e}");
}

/// Power balance `tau^T qd = T_m^T pd` with `T_m = r_spool T` and
/// `pd = J_m qd` (bound 1e-15 W: an identity in rounding, powers ~1e-2 W),
/// and `tau^T qd` against the virtual work `-T . (l(q + h qd) - l(q - h qd)) / 2h`
/// (h = 1e-5 s; bound 1e-9 W).
#[test]
fn tendon_power_balances() {
    let m = model();
    let mut rng = Rng::new(11);
    let (mut w1, mut w2) = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        let qd = a3(&rng.vector(3, -2.0, 2.0));
        let t: [f64; 4] = std::array::from_fn(|_| rng.range(0.0, 20.0));
        let tau = k::tendon_torques(&q, &t);
        let p_in: f64 = (0..3).map(|c| tau[c] * qd[c]).sum();
        let jm = k::motor_jacobian(&q);
        let p_motor: f64 = (0..4)
            .map(|i| SPOOL * t[i] * (0..3).map(|c| jm[i][c] * qd[c]).sum::<f64>())
            .sum();
        w1 = w1.max((p_in - p_motor).abs());
        let h = 1e-5;
        let qa: [f64; 3] = std::array::from_fn(|c| q[c] + h * qd[c]);
        let qb: [f64; 3] = std::array::from_fn(|c| q[c] - h * qd[c]);
        let (la, lb) = (k::tendon_lengths(&qa), k::tendon_lengths(&qb));
        let virtual_work: f64 = -(0..4).map(|i| t[i] * (la[i] - lb[i]) / (2.0 * h)).sum::<f64>();
        w2 = w2.max((p_in - virtual_work).abs());
    }
    println!("worst power imbalance {w1:e} W, against virtual work {w2:e} W");
    assert!(w1 < 1e-15 && w2 < 1e-9, "{w1:e} {w2:e}");
}

/// The over-actuated tension map against nalgebra: `A = -L^T`, `b = J_v^T F`;
/// `T_0 = A^+ b` by SVD, `n` the right singular vector of the zero singular
/// value (sign: entries summing >= 0), `lambda = max (P - T0_i) / n_i`.
/// Bounds: 1e-9 N on tensions of up to ~100 N (rounding times the condition
/// number of `A`, below 100 here), 1e-9 on the unit null vector.
#[test]
fn tension_map_matches_an_svd_solve() {
    let m = model();
    let mut rng = Rng::new(12);
    let (mut worst, mut closed_seen) = (0.0f64, 0);
    for _ in 0..SAMPLES {
        let q = a3(&sample_q(&m, &mut rng));
        let f = rng.unit3() * rng.range(0.1, 5.0);
        let (tensions, t0_map, null, margin_map, regular) = k::tensions_fingertip(&q, &[f[0], f[1], f[2]]);
        let l = mat(k::tendon_jacobian(&q));
        let a = -l.transpose();
        let jac = k::jacobian_fingertip(&q);
        let jv = DMatrix::from_fn(3, 3, |r, c| jac[r][c]);
        let b = jv.transpose() * DVector::from_column_slice(f.as_slice());
        let svd = nalgebra::SVD::new(a.clone().insert_row(3, 0.0), true, true);
        let v_t = svd.v_t.clone().unwrap();
        // the right singular vector of the smallest singular value (the zero row added)
        let smallest = (0..4)
            .min_by(|&x, &y| svd.singular_values[x].total_cmp(&svd.singular_values[y]))
            .unwrap();
        let mut nref = DVector::from_fn(4, |i, _| v_t[(smallest, i)]);
        if nref.sum() < 0.0 {
            nref = -nref;
        }
        let t0 = a.clone().pseudo_inverse(1e-14).unwrap() * &b;
        assert!(regular, "regular at q = {q:?}");
        for i in 0..4 {
            worst = worst
                .max((t0_map[i] - t0[i]).abs())
                .max((null[i] - nref[i]).abs() * 100.0);
        }
        let margin = nref.min();
        worst = worst.max((margin_map - margin).abs() * 100.0);
        if margin > 1e-6 {
            closed_seen += 1;
            let lam = (0..4)
                .map(|i| (1.0 - t0[i]) / nref[i])
                .fold(f64::NEG_INFINITY, f64::max);
            let t = &t0 + lam * &nref;
            for i in 0..4 {
                worst = worst.max((tensions[i] - t[i]).abs());
                assert!(
                    tensions[i] >= 1.0 - 1e-9,
                    "tension {i} below its pretension: {}",
                    tensions[i]
                );
            }
            let tv = DVector::from_column_slice(&tensions);
            worst = worst.max((&a * tv - &b).amax());
        }
    }
    println!("worst tension-map error {worst:e} ({closed_seen} of {SAMPLES} states force-closed)");
    assert!(closed_seen > SAMPLES / 2, "{closed_seen}");
    assert!(worst < 1e-9, "{worst:e}");
}

/// At `q = [pi, pi, pi]` every flexor's moment arm `d cos(theta/2)` vanishes:
/// `A` has rank 1, the map says so (`regular` is false) and returns finite zeros.
#[test]
fn tension_map_flags_a_singular_configuration() {
    let pi = std::f64::consts::PI;
    for f in [[0.0, 0.0, 1.0], [0.3, -2.0, 0.5]] {
        let (t, t0, n, margin, regular) = k::tensions_fingertip(&[pi, pi, pi], &f);
        let all: Vec<f64> = t.iter().chain(&t0).chain(&n).copied().chain([margin]).collect();
        assert!(all.iter().all(|x| x.is_finite()), "{all:?}");
        assert!(t.iter().chain(&t0).chain(&n).all(|&x| x == 0.0), "{all:?}");
        assert!(!regular, "{all:?}");
        let (t, t0, n, margin, regular) = generated::tendon_finger::f32::tensions_fingertip(
            &[pi as f32; 3],
            &[f[0] as f32, f[1] as f32, f[2] as f32],
        );
        let all: Vec<f32> = t.iter().chain(&t0).chain(&n).copied().chain([margin]).collect();
        assert!(all.iter().all(|x| x.is_finite()), "{all:?}");
        assert!(!regular, "{all:?}");
    }
}

fn corpus_kernels() -> (model_dsl::Model, String) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../codegen/tests/corpus/valid/tendon_cone_and_pin.toml");
    let src = std::fs::read_to_string(&p).unwrap();
    (model_dsl::load_str("tendon_cone_and_pin.toml", &src).unwrap(), src)
}

fn eval(cx: &codegen::sym::Ctx, k: &Kernel, args: &[(&str, &[f64])]) -> Vec<f64> {
    let mut env = Vec::new();
    for a in &k.args {
        if let Arg::Array { name, syms, .. } = a {
            let v = args.iter().find(|x| x.0 == name).unwrap().1;
            env.extend(syms.iter().copied().zip(v.iter().copied()));
        }
    }
    k.eval(cx, &|s| env.iter().find(|e| e.0 == s).map(|e| e.1).unwrap_or(f64::NAN))
}

/// The conical rolling joint (R = 6 mm, half-angle 10 deg: beta = 20 deg)
/// against the contact-point formula entry by entry, the pin joint's law
/// of cosines and the square tension map against an nalgebra LU solve.
/// Bounds 1e-12 (poses, lengths) and 1e-9 N (tensions).
#[test]
fn conical_joint_pin_joint_and_square_tension_map() {
    let (m, _) = corpus_kernels();
    let d = generate::derive(&m).unwrap();
    let kern = |name: &str| d.kernels.iter().find(|k| k.name == name).unwrap();
    let (r, beta) = (6.0 * MM, 20f64.to_radians());
    let mut rng = Rng::new(13);
    let (mut worst, mut worst_t) = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = sample_q(&m, &mut rng);
        let (th, pin) = (q[0], q[1]);
        let t = eval(&d.cx, kern("fk_proximal"), &[("q", q.as_slice())]);
        let (s, c) = ((th / 2.0).sin(), (th / 2.0).cos());
        let (sb, cb) = (beta.sin(), beta.cos());
        // C_12 of the conical rolling joint, written out
        let c12 = Matrix3::new(
            cb,
            s * sb,
            c * sb,
            s * sb,
            c * c - s * s * cb,
            -c * s * (1.0 + cb),
            -c * sb,
            c * s * (1.0 + cb),
            c * c * cb - s * s,
        );
        // C_10 = Rx(theta/2) Ry(beta/2), written out; offset C_10 [0, 0, 2R]
        let (sh, ch) = ((beta / 2.0).sin(), (beta / 2.0).cos());
        let c10 = Matrix3::new(ch, 0.0, sh, sh * s, c, -ch * s, -sh * c, s, ch * c);
        let off = c10 * Vector3::new(0.0, 0.0, 2.0 * r);
        for i in 0..3 {
            for j in 0..3 {
                worst = worst.max((t[4 * i + j] - c12[(i, j)]).abs());
            }
            worst = worst.max((t[4 * i + 3] - off[i]).abs());
        }
        // flexor: |-u + C_10 [0,0,2R] + C_12 v| + law of cosines; extensor: pulleys
        let (u, v) = (Vector3::new(1.0, -3.0, 0.5) * MM, Vector3::new(-1.0, -3.0, -0.5) * MM);
        let rolling = (-u + off + c12 * v).norm();
        let (a, b, b0) = (8.0 * MM, 6.0 * MM, 150f64.to_radians());
        let law = (a * a + b * b - 2.0 * a * b * (b0 - pin).cos()).sqrt();
        let l = eval(&d.cx, kern("tendon_lengths"), &[("q", q.as_slice())]);
        worst = worst.max((l[0] - rolling - law).abs());
        worst = worst.max((l[1] - (6.0 * MM * th + 5.0 * MM * pin)).abs());
        // square map: A T = J_v^T F by LU
        let f = rng.unit3();
        let out = eval(
            &d.cx,
            kern("tensions_tip"),
            &[("q", q.as_slice()), ("force", f.as_slice())],
        );
        let lj = eval(&d.cx, kern("tendon_jacobian"), &[("q", q.as_slice())]);
        let jac = eval(&d.cx, kern("jacobian_tip"), &[("q", q.as_slice())]);
        let amat = -DMatrix::from_row_slice(2, 2, &lj).transpose();
        let jv = DMatrix::from_row_slice(6, 2, &jac).rows(0, 3).into_owned();
        let bvec = jv.transpose() * DVector::from_column_slice(f.as_slice());
        let tref = amat.clone().lu().solve(&bvec).unwrap();
        assert_eq!(out[3], 1.0);
        worst_t = worst_t.max((out[0] - tref[0]).abs()).max((out[1] - tref[1]).abs());
        let slack = (tref[0] - 0.5).min(tref[1]);
        worst_t = worst_t.max((out[2] - slack).abs());
    }
    println!("worst conical-joint / pin error {worst:e}, square tension map {worst_t:e} N");
    assert!(worst < 1e-12 && worst_t < 1e-9, "{worst:e} {worst_t:e}");
}

/// The committed listing (kept fresh by `generated_crate.rs`) shows the
/// tendon kernels a reviewer checks: lengths without any division (finite
/// for every `q`: each rolling path is bounded below by `2(R - d) > 0`), the
/// tension map's guards through `sign`, and every tendon kernel present.
#[test]
fn listing_shows_the_tendon_kernels() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/equations/tendon_finger.txt");
    let text = std::fs::read_to_string(p).unwrap();
    for name in [
        "tendon_lengths",
        "motor_positions",
        "tendon_jacobian",
        "motor_jacobian",
        "tendon_torques",
        "tensions_fingertip",
    ] {
        let head = text
            .lines()
            .find(|l| l.starts_with(&format!("## {name}  (")))
            .unwrap_or_else(|| panic!("no section {name}"));
        if name == "tendon_lengths" || name == "motor_positions" {
            assert!(head.contains(" 0 div,") && head.contains("5 sqrt"), "{head}");
        }
        if name == "tensions_fingertip" {
            assert!(head.contains("special"), "{head}");
        }
    }
    assert!(text.contains("sign("), "the guards are written with sign()");
    // the map's named parts, its flag a condition
    for part in [
        "T[0] = ",
        "T0[3] = ",
        "n[2] = ",
        "margin = ",
        "regular = ten_regular > 1/2",
    ] {
        assert!(
            text.contains(&format!("\n{part}")),
            "no `{part}` in the tension map's listing"
        );
    }
}

/// Motor-to-joint inversion of an antagonistic pulley pair (corpus model
/// `antagonistic_pulleys.toml`): `joints_from_motors(motor_positions(q))`
/// recovers `q1` (bound 1e-12 rad); with the motor angles perturbed it is
/// the least-squares solution of `p - offset = -a q1`, `a = sign r / r_spool`
/// from the file's numbers, solved by nalgebra's SVD (bound 1e-12 rad).
#[test]
fn antagonistic_pair_inverts_motor_angles() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../codegen/tests/corpus/valid/antagonistic_pulleys.toml");
    let m = model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let d = generate::derive(&m).unwrap();
    let kern = |name: &str| d.kernels.iter().find(|k| k.name == name).unwrap();
    // y = p - offset = -a q1 with a = sign r / r_spool: -a = [8/6, -7/5]
    let a = DMatrix::from_column_slice(2, 1, &[8.0 / 6.0, -7.0 / 5.0]);
    let off = [30f64.to_radians(), -10f64.to_radians()];
    let mut rng = Rng::new(14);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = sample_q(&m, &mut rng);
        let pm = eval(&d.cx, kern("motor_positions"), &[("q", q.as_slice())]);
        let back = eval(&d.cx, kern("joints_from_motors"), &[("p", &pm)]);
        assert_eq!(back.len(), 1, "only q1 is driven antagonistically");
        worst = worst.max((back[0] - q[0]).abs());
        let noisy: Vec<f64> = pm.iter().map(|x| x + rng.range(-0.01, 0.01)).collect();
        let got = eval(&d.cx, kern("joints_from_motors"), &[("p", &noisy)]);
        let y = DVector::from_column_slice(&[noisy[0] - off[0], noisy[1] - off[1]]);
        let want = a.clone().svd(true, true).solve(&y, 1e-14).unwrap();
        worst = worst.max((got[0] - want[0]).abs());
    }
    println!("worst motor-to-joint inversion error {worst:e} rad");
    assert!(worst < 1e-12, "{worst:e}");
}
