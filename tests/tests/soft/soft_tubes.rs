//! Concentric-tube section (`models/concentric_tubes.toml`: two precurved
//! nitinol tubes, fully overlapping over 60 mm, rotated by `th_inner`,
//! `th_outer`) against independent references: the stiffness-weighted
//! curvature and the tubes' elastic energy (`tests::soft::tube_curvature`,
//! `tests::soft::tube_energy`), the arc transform of `tests/src/soft.rs`,
//! and central differences.
//!
//! Scales: precurvatures 16 and 8 1/m, stiffnesses `k_1 = 1.021e-3`,
//! `k_2 = 3.416e-3 N m^2`, so `|b|` lies in [2.48, 9.84] 1/m (the tubes never
//! cancel: `k_1 kappa_1 != k_2 kappa_2`), `|b| l <= 0.59` rad; energies up to
//! `~ l sum k_i kappa_i^2 / 2 = 0.014 J`.

use generated::concentric_tubes as ct;
use model_dsl::{Model, SoftParametrisation, Transform, Tube};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4};
use std::f64::consts::PI;
use tests::sampling::Rng;
use tests::soft::*;

fn model() -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/concentric_tubes.toml");
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn tubes(m: &Model) -> (&[Tube], f64) {
    let f = m.frame_by_name("ctr").unwrap();
    let Transform::Soft(seg) = &m.frames[f.0].transform else {
        panic!()
    };
    let SoftParametrisation::ConcentricTubes { tubes, length } = &seg.parametrisation else {
        panic!("not a concentric-tube segment")
    };
    assert!(length.is_none());
    (tubes, seg.length.eval_const(m))
}

fn qv(q: [f64; 2]) -> DVector<f64> {
    DVector::from_column_slice(&q)
}

/// Reference curvature vector at independent coordinates `q`.
fn b_ref(m: &Model, q: [f64; 2]) -> (f64, f64) {
    let q_full = tests::full_joint_values(m, &qv(q)).unwrap();
    tube_curvature(m, tubes(m).0, &q_full)
}

/// Reference energy `V(th)` of the tubes bent to the weighted curvature.
fn v_ref(m: &Model, q: &DVector<f64>) -> f64 {
    let q_full = tests::full_joint_values(m, q).unwrap();
    let (t, l) = tubes(m);
    tube_energy(m, t, &q_full, tube_curvature(m, t, &q_full), l)
}

/// `a - b` wrapped to (-pi, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    if d > PI {
        d - 2.0 * PI
    } else {
        d
    }
}

/// Random states: uniform in (-pi, pi)^2, plus the neighbourhood of the
/// minimum-curvature configuration `th_outer = th_inner + pi`.
fn states(rng: &mut Rng, n: usize) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = (0..n).map(|_| [rng.range(-PI, PI), rng.range(-PI, PI)]).collect();
    for &th in &[0.0, 0.7, -2.9, 3.1] {
        for &e in &[0.0, 1e-12, -1e-8, 1e-4, -0.01] {
            v.push([th, th + PI + e]);
        }
    }
    v
}

/// The model's tube data against the tubes' geometry: `k_i = E I_i` with
/// `I = pi/64 (OD^4 - ID^4)` (inner 0.9/0.7 mm, outer 1.3/1.1 mm), E = 50 GPa;
/// the file prints `I` to 1e-6 mm^4, so 2.5e-5 relative (half that unit of
/// 0.0204 mm^4). Precurvatures 16 and 8 1/m exactly (1e-15 relative).
#[test]
fn tube_data_match_geometry() {
    let m = model();
    let (t, l) = tubes(&m);
    assert_eq!(t.len(), 2);
    assert!((l - 0.06).abs() < 1e-17);
    for (tube, (od, id, kappa)) in t.iter().zip([(0.9e-3, 0.7e-3, 16.0), (1.3e-3, 1.1e-3, 8.0)]) {
        let i: f64 = PI / 64.0 * (f64::powi(od, 4) - f64::powi(id, 4));
        let k = tube.stiffness.eval_const(&m);
        assert!((k - 50e9 * i).abs() <= 2.5e-5 * 50e9 * i, "{k} vs {}", 50e9 * i);
        assert!((tube.precurvature.eval_const(&m) - kappa).abs() <= 1e-15 * kappa);
    }
}

/// `tube_curvature_ctr` against the weighted mean: `kappa_x`, `kappa_y`,
/// `kappa` to 1e-14 1/m (values up to 10 1/m, a few ulp), `phi` to 1e-14
/// rad (wrapped; `|b| >= 2.48`, so `phi` is well conditioned). Aligned
/// tubes at angles in all four quadrants give `phi = th` exactly there;
/// at `th = 2.8` (`kappa_x < 0`) a commonly printed `asin(kappa_y / kappa_x)`
/// gives -0.36 rad (it loses the quadrant; `atan2` keeps it), at `th = 1.2`
/// it is not even defined (`|kappa_y/kappa_x| > 1`).
#[test]
fn tube_curvature_is_the_weighted_mean_in_all_quadrants() {
    let m = model();
    let (t, _) = tubes(&m);
    let k: Vec<(f64, f64)> = t
        .iter()
        .map(|t| (t.stiffness.eval_const(&m), t.precurvature.eval_const(&m)))
        .collect();
    let aligned = (k[0].0 * k[0].1 + k[1].0 * k[1].1) / (k[0].0 + k[1].0);
    let mut worst = (0.0f64, 0.0f64);
    for th in [0.4, 1.2, 2.0, 2.8, -2.8, -2.0, -1.2, -0.4] {
        let [kx, ky, kappa, phi] = ct::f64::tube_curvature_ctr(&[th, th]);
        assert!((kappa - aligned).abs() <= 1e-14, "{kappa} vs {aligned}");
        assert!((phi - th).abs() <= 1e-14, "th = {th}: phi = {phi}");
        assert!((kx - aligned * th.cos()).abs() <= 1e-14 && (ky - aligned * th.sin()).abs() <= 1e-14);
        // the quadrant is the tubes' own
        assert_eq!((kx < 0.0, ky < 0.0), (th.cos() < 0.0, th.sin() < 0.0));
        let by_asin = (ky / kx).asin();
        if th == 2.8 {
            assert!(kx < 0.0 && (by_asin - phi).abs() > 1.0, "asin would give {by_asin}");
        }
        if th == 1.2 {
            assert!(by_asin.is_nan(), "|ky/kx| > 1: asin undefined");
        }
    }
    let mut rng = Rng(0x7b5);
    for q in states(&mut rng, 300) {
        let (bx, by) = b_ref(&m, q);
        let [kx, ky, kappa, phi] = ct::f64::tube_curvature_ctr(&q);
        let e = (kx - bx).abs().max((ky - by).abs()).max((kappa - bx.hypot(by)).abs());
        worst.0 = worst.0.max(e);
        assert!(e <= 1e-14, "q = {q:?}: [{kx}, {ky}, {kappa}] vs ({bx}, {by})");
        let ep = angle_diff(phi, by.atan2(bx)).abs();
        worst.1 = worst.1.max(ep);
        assert!(
            ep <= 1e-14 && phi > -PI - 1e-15 && phi <= PI + 1e-15,
            "q = {q:?}: phi {phi}"
        );
    }
    eprintln!(
        "tube curvature: b {:.2e} 1/m, phi {:.2e} rad (bounds 1e-14)",
        worst.0, worst.1
    );
}

/// The generated curvature minimises the independent tube energy
/// `V(b) = l sum 1/2 k_i |b - kappa_i u(th_i)|^2`: its central-difference
/// gradient in `b` (step 0.1 1/m; V is exactly quadratic in `b`, so only
/// rounding, a few ulp of V <= 0.014 J, ~1e-17 J / 0.2) vanishes to 1e-12 of
/// `l sum k_i kappa_i` (1.6e-3 N m), and
/// `V(b + d) - V(b) = 1/2 l (sum k_i) |d|^2` (exactly quadratic around the
/// minimum) to 1e-9 relative for `|d| = 0.1 1/m`.
#[test]
fn weighted_curvature_minimises_the_tube_energy() {
    let m = model();
    let (t, l) = tubes(&m);
    let ksum: f64 = t.iter().map(|t| t.stiffness.eval_const(&m)).sum();
    let scale: f64 = l * t
        .iter()
        .map(|t| t.stiffness.eval_const(&m) * t.precurvature.eval_const(&m))
        .sum::<f64>();
    let mut rng = Rng(0x3e4);
    let mut worst = (0.0f64, 0.0f64);
    for q in states(&mut rng, 100) {
        let q_full = tests::full_joint_values(&m, &qv(q)).unwrap();
        let [kx, ky, _, _] = ct::f64::tube_curvature_ctr(&q);
        let v = |b: (f64, f64)| tube_energy(&m, t, &q_full, b, l);
        let h = 0.1;
        let gx = (v((kx + h, ky)) - v((kx - h, ky))) / (2.0 * h);
        let gy = (v((kx, ky + h)) - v((kx, ky - h))) / (2.0 * h);
        let e = gx.abs().max(gy.abs()) / scale;
        worst.0 = worst.0.max(e);
        assert!(e <= 1e-12, "q = {q:?}: grad V = ({gx}, {gy})");
        let a = rng.range(-PI, PI);
        let d = (0.1 * a.cos(), 0.1 * a.sin());
        let rise = v((kx + d.0, ky + d.1)) - v((kx, ky));
        let want = 0.5 * l * ksum * 0.01;
        let e = (rise - want).abs() / want;
        worst.1 = worst.1.max(e);
        assert!(e <= 1e-9, "q = {q:?}: rise {rise} vs {want}");
    }
    eprintln!(
        "tube energy: grad at b {:.2e} (bound 1e-12), quadratic rise {:.2e} (bound 1e-9)",
        worst.0, worst.1
    );
}

fn mat4(t: [[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| t[r][c])
}

/// `fk_ctr` and `shape_ctr` against the arc transform built from the
/// reference curvature (`arc_reference(|b|, atan2(b_y, b_x), l, no_twist)`),
/// at random states and around the minimum-curvature configuration:
/// 1e-15 (entries of order 1 and positions of order 0.06 m, ~30-operation
/// kernels: a few ulp).
#[test]
fn fk_matches_reference_arc() {
    let m = model();
    let (_, l) = tubes(&m);
    let f = m.frame_by_name("ctr").unwrap();
    let mut rng = Rng(0xf4c);
    let mut worst = 0.0f64;
    for q in states(&mut rng, 300) {
        let (bx, by) = b_ref(&m, q);
        let want = arc_reference(bx.hypot(by), by.atan2(bx), l, model_dsl::SoftEndFrame::NoTwist);
        // the same through the whole-model reference
        assert!((fk_soft(&m, &qv(q), f).unwrap() - want).abs().max() <= 1e-15);
        let t = ct::f64::fk_ctr(&q);
        assert!(t.iter().flatten().all(|v| v.is_finite()));
        let e = (mat4(t) - want).abs().max();
        worst = worst.max(e);
        assert!(e <= 1e-15, "q = {q:?}: {e:e}\n{}\n{want}", mat4(t));
        for s in [0.0, 0.015, 0.03, 0.06] {
            let p = arc_reference(bx.hypot(by), by.atan2(bx), s, model_dsl::SoftEndFrame::NoTwist);
            let got = ct::f64::shape_ctr(&q, &[s]);
            for i in 0..3 {
                assert!((got[i] - p[(i, 3)]).abs() <= 1e-15, "shape q = {q:?} s = {s}");
            }
        }
    }
    eprintln!("fk_ctr / shape_ctr: {worst:.2e} (bound 1e-15)");
}

/// Jacobian by central differences (step `h`) of the reference FK: linear
/// rows `dp/dq`, angular rows `R vee(R^T dR/dq)` (the body-frame angular
/// velocity rotated to the base frame).
fn fd_jacobian(m: &Model, q: [f64; 2], h: f64) -> DMatrix<f64> {
    let f = m.frame_by_name("ctr").unwrap();
    let t = fk_soft(m, &qv(q), f).unwrap();
    let r: Matrix3<f64> = t.fixed_view::<3, 3>(0, 0).into_owned();
    let mut j = DMatrix::zeros(6, 2);
    for k in 0..2 {
        let (mut qp, mut qm) = (q, q);
        qp[k] += h;
        qm[k] -= h;
        let d = (fk_soft(m, &qv(qp), f).unwrap() - fk_soft(m, &qv(qm), f).unwrap()) / (2.0 * h);
        let dr: Matrix3<f64> = d.fixed_view::<3, 3>(0, 0).into_owned();
        let w = r * tests::finite_diff::vee(&(r.transpose() * dr));
        for i in 0..3 {
            j[(i, k)] = d[(i, 3)];
            j[(3 + i, k)] = w[i];
        }
    }
    j
}

/// `jacobian_ctr` against [`fd_jacobian`] (h = 1e-5 rad): 1e-9 relative to
/// max |J| (~0.3: FD rounding of the rotation entries ~1e-16 / 2e-5 = 5e-12,
/// truncation `h^2 |T'''| / 6 ~ 1e-11`), including the minimum-curvature
/// neighbourhood.
#[test]
fn jacobian_matches_central_differences() {
    let m = model();
    let mut rng = Rng(0x1ac);
    let mut worst = 0.0f64;
    for q in states(&mut rng, 200) {
        let jg = ct::f64::jacobian_ctr(&q);
        let jg = DMatrix::from_fn(6, 2, |r, c| jg[r][c]);
        let jr = fd_jacobian(&m, q, 1e-5);
        let e = (&jg - &jr).abs().max() / jr.abs().max();
        worst = worst.max(e);
        assert!(e <= 1e-9, "q = {q:?}: {e:e}\n{jg}\n{jr}");
    }
    eprintln!("jacobian_ctr: rel {worst:.2e} (bound 1e-9)");
}

/// `gravity(q)` (here purely elastic: `dV/dth`) against central differences
/// (h = 1e-5 rad) of the independent `V(th)`: 1e-9 of the energy scale
/// `l sum k_i kappa_i^2 / 2` (FD rounding 1e-18 J / 1e-5 = 1e-13, truncation
/// `h^2 V''' / 6 ~ 2e-13`, against 0.014). Rotating both tubes together
/// leaves V unchanged, so the entries sum to zero (1e-17 N m), and they
/// vanish where the tubes are aligned or opposed (1e-17 N m).
#[test]
fn gravity_is_the_tube_energy_gradient() {
    let m = model();
    let (t, l) = tubes(&m);
    let scale = 0.5
        * l
        * t.iter()
            .map(|t| t.stiffness.eval_const(&m) * t.precurvature.eval_const(&m).powi(2))
            .sum::<f64>();
    let mut rng = Rng(0x96a);
    let mut worst = (0.0f64, 0.0f64);
    for q in states(&mut rng, 200) {
        let g = ct::f64::gravity(&q);
        let want = tests::finite_diff::fd_gradient(&qv(q), 1e-5, |q| Ok(v_ref(&m, q))).unwrap();
        let e = (g[0] - want[0]).abs().max((g[1] - want[1]).abs()) / scale;
        worst.0 = worst.0.max(e);
        assert!(e <= 1e-9, "q = {q:?}: {g:?} vs {want}");
        worst.1 = worst.1.max((g[0] + g[1]).abs());
        assert!((g[0] + g[1]).abs() <= 1e-17, "q = {q:?}: {g:?} does not sum to zero");
    }
    for th in [0.0, 1.0, -2.5] {
        for q in [[th, th], [th, th + PI]] {
            let g = ct::f64::gravity(&q);
            assert!(g[0].abs() <= 1e-17 && g[1].abs() <= 1e-17, "q = {q:?}: {g:?}");
        }
    }
    eprintln!(
        "gravity (dV/dth): {:.2e} of scale (bound 1e-9), |G1 + G2| {:.2e} N m (bound 1e-17)",
        worst.0, worst.1
    );
}

/// f32 kernels against f64 at the same f32 inputs, relative to each
/// output's largest entry: 2e-6 (~17 f32 unit roundoffs; kernels of at most
/// ~140 operations without catastrophic cancellation at `|b| >= 2.48`).
/// `phi` compared as an angle.
#[test]
fn f32_agrees_with_f64() {
    let mut rng = Rng(0x3232);
    let mut worst = 0.0f64;
    let mut check = |name: &str, a: &[f32], b: &[f64]| {
        let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let e = a
            .iter()
            .zip(b)
            .map(|(x, y)| (*x as f64 - y).abs())
            .fold(0.0f64, f64::max)
            / scale;
        worst = worst.max(e);
        assert!(e <= 2e-6, "{name}: {a:?} vs {b:?} ({e:e})");
    };
    for q in states(&mut rng, 100) {
        let q32 = [q[0] as f32, q[1] as f32];
        let q64 = [q32[0] as f64, q32[1] as f64];
        let (a, b) = (ct::f32::tube_curvature_ctr(&q32), ct::f64::tube_curvature_ctr(&q64));
        check("tube_curvature_ctr", &a[..3], &b[..3]);
        assert!(
            angle_diff(a[3] as f64, b[3]).abs() <= 2e-6 * PI,
            "phi {} vs {}",
            a[3],
            b[3]
        );
        check(
            "fk_ctr",
            ct::f32::fk_ctr(&q32).as_flattened(),
            ct::f64::fk_ctr(&q64).as_flattened(),
        );
        check(
            "jacobian_ctr",
            ct::f32::jacobian_ctr(&q32).as_flattened(),
            ct::f64::jacobian_ctr(&q64).as_flattened(),
        );
        check(
            "shape_ctr",
            &ct::f32::shape_ctr(&q32, &[0.03]),
            &ct::f64::shape_ctr(&q64, &[0.03f32 as f64]),
        );
    }
    eprintln!("f32 vs f64: max rel {worst:.2e} (bound 2e-6)");
}

/// The straight limit, which this model cannot reach: a variant with two
/// identical tubes of opposite precurvature (`k kappa - k kappa = 0`
/// exactly at equal angles), derived by the compiler in-process and its
/// kernels evaluated, must give the straight section `(I, (0, 0, l))` at
/// exact cancellation (1e-17) with a finite Jacobian equal to central
/// differences of the reference (1e-9 relative, as above), and match the
/// reference arc near cancellation (1e-15). Also two equal tubes at
/// `th_outer = th_inner + pi` (cancellation up to the rounding of `cos`,
/// `sin` of `pi`: `|b| <~ 1e-15 1/m`, so straight to `|b| l + 1e-17 <= 1e-16`).
/// Gravity (`dV/dth`) to 1e-12 N m of the FD gradient (scale 0.02 J).
#[test]
fn straight_limit_of_cancelling_tubes() {
    let tube = |rot: &str, k: &str| {
        format!(
            "{{ rotation = \"{rot}\", precurvature = \"{k} 1/m\", youngs_modulus = \"50 GPa\", second_moment = \"0.068329 mm^4\" }}"
        )
    };
    for (k2, opposed) in [("-10", false), ("10", true)] {
        let src = format!(
            "[model]\nname = \"ctr_cancel\"\nunits = {{ length = \"mm\", angle = \"deg\" }}\n\
             [joints]\nth_inner = \"revolute\"\nth_outer = \"revolute\"\n\
             [[frame]]\nname = \"ctr\"\nparent = \"base\"\ntool = true\n\
             soft = {{ parametrisation = \"concentric_tubes\", end_frame = \"no_twist\", length = 60, tubes = [{}, {}] }}\n\
             [outputs]\nfk = [\"ctr\"]\njacobian = [\"ctr\"]\ndynamics = [\"gravity\"]\n",
            tube("th_inner", "10"),
            tube("th_outer", k2)
        );
        let m = model_dsl::load_str("ctr_cancel.toml", &src).unwrap_or_else(|e| panic!("{e}"));
        let d = codegen::internal::derive_model(&m, "ctr_cancel.toml").unwrap();
        let eval = |name: &str, q: [f64; 2]| {
            let k = d
                .kernels
                .iter()
                .find(|k| k.name == name)
                .unwrap_or_else(|| panic!("no {name}"));
            k.eval(&d.cx, &|s| {
                d.low.q.iter().position(|&x| x == s).map_or(f64::NAN, |i| q[i])
            })
        };
        let f = m.frame_by_name("ctr").unwrap();
        for th in [0.0, 0.9, -2.2] {
            let q0 = [th, if opposed { th + PI } else { th }];
            for e in [0.0, 1e-12, 1e-6, -1e-3] {
                let q = [q0[0], q0[1] + e];
                let t = eval("fk_ctr", q);
                assert!(t.iter().all(|v| v.is_finite()), "q = {q:?}: {t:?}");
                let t = Matrix4::from_row_slice(&t);
                let want = fk_soft(&m, &qv(q), f).unwrap();
                assert!((t - want).abs().max() <= 1e-15, "q = {q:?}:\n{t}\n{want}");
                if e == 0.0 {
                    let tol = if opposed { 1e-16 } else { 1e-17 };
                    let mut straight = Matrix4::identity();
                    straight[(2, 3)] = 0.06;
                    assert!((t - straight).abs().max() <= tol, "q = {q:?}: not straight\n{t}");
                    let c = eval("tube_curvature_ctr", q);
                    assert!(c.iter().all(|v| v.is_finite()) && c[2] <= 1e-15, "{c:?}");
                    if !opposed {
                        assert_eq!(&c[..3], &[0.0, 0.0, 0.0], "exact cancellation");
                    }
                }
                let j = eval("jacobian_ctr", q);
                assert!(j.iter().all(|v| v.is_finite()), "q = {q:?}: {j:?}");
                let j = DMatrix::from_row_slice(6, 2, &j);
                let jr = fd_jacobian(&m, q, 1e-5);
                let err = (&j - &jr).abs().max() / jr.abs().max();
                assert!(err <= 1e-9, "q = {q:?}: {err:e}\n{j}\n{jr}");
                let g = eval("gravity", q);
                let want = tests::finite_diff::fd_gradient(&qv(q), 1e-5, |q| Ok(v_ref(&m, q))).unwrap();
                assert!(
                    g.iter().zip(want.iter()).all(|(a, b)| (a - b).abs() <= 1e-12),
                    "{g:?} vs {want}"
                );
            }
        }
    }
}
