//! Dynamics of a soft-rigid chain (`soft_hybrid_finger`: rigid revolute base,
//! delta-parametrised PCC segment with 20 g as 3 Gauss-Legendre point masses,
//! bending and elongation stiffness, damping; rigid fingertip) against an
//! independent reference built from the reference kinematics of
//! `tests/src/soft.rs` by central differences, plus structure checks.

use generated::soft_hybrid_finger::f64 as fg;
use model_dsl::{Model, Transform};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use tests::sampling::{sample_q, Rng};
use tests::soft::*;

fn model() -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/soft_hybrid_finger.toml");
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn arr(q: &DVector<f64>) -> [f64; 4] {
    core::array::from_fn(|i| q[i])
}

fn dmat(a: [[f64; 4]; 4]) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |r, c| a[r][c])
}

const G: f64 = 9.81;
const M_SOFT: f64 = 0.020;
const KB: f64 = 3.2e-3;
const KE: f64 = 200.0;
const DAMP: f64 = 1e-4;

/// Point masses of the reference: 3-point Gauss-Legendre on the arc
/// (nodes `0, +-sqrt(3/5)`, weights `8/9, 5/9`), in the base frame, from the
/// reference backbone (parent pose times the arc of length `s`).
fn point_masses(m: &Model, q: &DVector<f64>) -> Vec<(f64, Vector3<f64>)> {
    let all = fk_soft_all(m, q).unwrap();
    let q_full = tests::full_joint_values(m, q).unwrap();
    let fi = m.frame_by_name("soft").unwrap().0;
    let Transform::Soft(seg) = &m.frames[fi].transform else {
        panic!()
    };
    let (k, phi, l) = configuration(m, seg, &q_full);
    let parent = all[m.frames[fi].parent.unwrap().0];
    let r = (3.0f64 / 5.0).sqrt();
    [(-r, 5.0 / 9.0), (0.0, 8.0 / 9.0), (r, 5.0 / 9.0)]
        .iter()
        .map(|&(x, w)| {
            let t = parent * arc_reference(k, phi, l * (1.0 + x) / 2.0, seg.end_frame);
            (M_SOFT * w / 2.0, Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]))
        })
        .collect()
}

/// Rigid bodies: (frame, mass, com in frame, inertia about com in frame axes).
fn rigid(m: &Model) -> Vec<(usize, f64, Vector3<f64>, Matrix3<f64>)> {
    vec![
        (
            m.frame_by_name("knuckle").unwrap().0,
            0.010,
            Vector3::new(-0.015, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(1e-8, 7.5e-7, 7.5e-7)),
        ),
        (
            m.frame_by_name("tip").unwrap().0,
            0.005,
            Vector3::zeros(),
            Matrix3::identity() * 1e-8,
        ),
    ]
}

/// Reference potential: gravity of all masses plus `1/2 k_b kappa^2 l` and
/// `1/2 k_e (l - l0)^2`, with (kappa, l) from the reference configuration.
fn potential(m: &Model, q: &DVector<f64>) -> f64 {
    let all = fk_soft_all(m, q).unwrap();
    let mut v = 0.0;
    for (mass, p) in point_masses(m, q) {
        v += mass * G * p.z;
    }
    for (f, mass, c, _) in rigid(m) {
        let t = all[f];
        let pc = t.fixed_view::<3, 3>(0, 0) * c + Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        v += mass * G * pc.z;
    }
    let q_full = tests::full_joint_values(m, q).unwrap();
    let Transform::Soft(seg) = &m.frames[m.frame_by_name("soft").unwrap().0].transform else {
        panic!()
    };
    let (k, _, l) = configuration(m, seg, &q_full);
    v + 0.5 * KB * k * k * l + 0.5 * KE * (l - 0.06) * (l - 0.06)
}

/// Reference mass matrix: `sum m J_v^T J_v + J_w^T R I R^T J_w`, with the
/// point Jacobians by central differences (step 1e-7) of the reference
/// positions and rotations.
fn mass_matrix(m: &Model, q: &DVector<f64>) -> DMatrix<f64> {
    let h = 1e-7;
    let n = q.len();
    let mut d = DMatrix::zeros(n, n);
    let pm0 = point_masses(m, q);
    let mut jv: Vec<DMatrix<f64>> = vec![DMatrix::zeros(3, n); pm0.len()];
    let rb = rigid(m);
    let mut jr: Vec<DMatrix<f64>> = vec![DMatrix::zeros(3, n); rb.len()];
    let mut jw: Vec<DMatrix<f64>> = vec![DMatrix::zeros(3, n); rb.len()];
    let all0 = fk_soft_all(m, q).unwrap();
    for k in 0..n {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[k] += h;
        qm[k] -= h;
        let (pp, pmm) = (point_masses(m, &qp), point_masses(m, &qm));
        for i in 0..pm0.len() {
            let dv = (pp[i].1 - pmm[i].1) / (2.0 * h);
            jv[i].set_column(k, &dv);
        }
        let (ap, am) = (fk_soft_all(m, &qp).unwrap(), fk_soft_all(m, &qm).unwrap());
        for (i, (f, _, c, _)) in rb.iter().enumerate() {
            let pt = |t: &nalgebra::Matrix4<f64>| {
                t.fixed_view::<3, 3>(0, 0) * c + Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
            };
            jr[i].set_column(k, &((pt(&ap[*f]) - pt(&am[*f])) / (2.0 * h)));
            let dr: Matrix3<f64> = (ap[*f] - am[*f]).fixed_view::<3, 3>(0, 0) / (2.0 * h);
            let r: Matrix3<f64> = all0[*f].fixed_view::<3, 3>(0, 0).into_owned();
            jw[i].set_column(k, &tests::finite_diff::vee(&(dr * r.transpose())));
        }
    }
    for (i, (mass, _)) in pm0.iter().enumerate() {
        d += *mass * jv[i].transpose() * &jv[i];
    }
    for (i, (f, mass, _, inertia)) in rb.iter().enumerate() {
        let r: Matrix3<f64> = all0[*f].fixed_view::<3, 3>(0, 0).into_owned();
        let iw = r * inertia * r.transpose();
        let iw = DMatrix::from_fn(3, 3, |a, b| iw[(a, b)]);
        d += *mass * jr[i].transpose() * &jr[i] + jw[i].transpose() * iw * &jw[i];
    }
    d
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max()
}

/// D, G, V and T against the reference at random states and straight.
/// D: FD Jacobians with step 1e-7 have relative error ~1e-8 (rounding
/// 1e-16 / 1e-7 relative to entries, truncation h^2 |p'''| / 6 ~ 1e-10):
/// 1e-6 relative to max |D|. G: FD gradient of V (step 1e-7; V ~ 1e-3 J,
/// rounding 1e-19/1e-7): 1e-7 relative to max |G|. V: 1e-15 J absolute
/// (sums of a few products). T = 1/2 qd^T D qd: as D.
#[test]
fn dynamics_match_reference() {
    let m = model();
    let mut rng = Rng(0xd1a);
    for i in 0..30 {
        let q = if i == 0 {
            DVector::zeros(4)
        } else {
            sample_q(&m, &mut rng)
        };
        let qd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0) * 0.01);
        let d = dmat(fg::mass_matrix(&arr(&q)));
        let dr = mass_matrix(&m, &q);
        assert!(rel(&d, &dr) < 1e-6, "D at {q}:\n{d}\n{dr}");
        let g = DVector::from_row_slice(&fg::gravity(&arr(&q)));
        let gr = tests::finite_diff::fd_gradient(&q, 1e-7, |q| Ok(potential(&m, q))).unwrap();
        assert!((&g - &gr).abs().max() < 1e-7 * gr.abs().max(), "G at {q}: {g} {gr}");
        let v = fg::potential_energy(&arr(&q));
        assert!((v - potential(&m, &q)).abs() < 1e-15, "{v}");
        let t = fg::kinetic_energy(&arr(&q), &arr(&qd));
        let tr = 0.5 * (qd.transpose() * &dr * &qd)[0];
        assert!((t - tr).abs() < 1e-6 * tr.abs().max(1e-300), "{t} {tr}");
    }
}

/// D symmetric positive definite (Cholesky) everywhere sampled, including
/// exactly straight (Delta = 0) and near it, where the kappa-phi-l
/// parametrisation would lose rank.
#[test]
fn mass_matrix_is_spd_including_straight() {
    let m = model();
    let mut rng = Rng(0x5bd);
    for i in 0..200 {
        let mut q = sample_q(&m, &mut rng);
        if i % 4 == 0 {
            q[1] *= 1e-9;
            q[2] *= 1e-9;
        }
        if i == 0 {
            q = DVector::zeros(4);
        }
        let d = dmat(fg::mass_matrix(&arr(&q)));
        assert!(d.iter().all(|x| x.is_finite()));
        assert_eq!(d, d.transpose());
        assert!(nalgebra::Cholesky::new(d.clone()).is_some(), "not SPD at {q}: {d}");
        let c = fg::christoffel(&arr(&q));
        assert!(c.iter().flatten().all(|x| x.is_finite()));
    }
}

/// `Ddot - 2 C` is skew symmetric; Ddot by central differences of D along qd
/// (step 1e-6: error ~1e-10 relative): 1e-7 relative to max |Ddot|.
#[test]
fn ddot_minus_two_c_is_skew() {
    let m = model();
    let mut rng = Rng(0x5e3);
    for _ in 0..30 {
        let q = sample_q(&m, &mut rng);
        let qd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0) * 0.01);
        let h = 1e-6;
        let ddot =
            (dmat(fg::mass_matrix(&arr(&(&q + h * &qd)))) - dmat(fg::mass_matrix(&arr(&(&q - h * &qd))))) / (2.0 * h);
        let c = dmat(fg::coriolis_matrix(&arr(&q), &arr(&qd)));
        let nmat = &ddot - 2.0 * &c;
        let sym = &nmat + nmat.transpose();
        assert!(sym.abs().max() < 1e-7 * ddot.abs().max(), "{sym}");
        // C qd is the Coriolis vector
        let cv = DVector::from_row_slice(&fg::coriolis_vector(&arr(&q), &arr(&qd)));
        assert!((&c * &qd - &cv).abs().max() <= 1e-12 * cv.abs().max().max(1e-300));
    }
}

/// Forward dynamics inverts inverse dynamics (1e-9 relative), inverse
/// dynamics is `D qdd + C qd + G + c qd` with the segment's damping `c` on
/// its deformation coordinates (1e-12 relative), and RK4
/// integration of the forward dynamics with the damping cancelled
/// (`tau = c qd` on dx, dy, dl) conserves T + V: 0.5 s at dt = 1e-4 s from a
/// bent, moving state; the fastest mode (~90 rad/s, elongation) has
/// (omega dt)^5 ~ 6e-11 local error per step, so over 5000 steps the drift stays well below 1e-6 of the
/// energy exchanged (measured: 1.0e-11 J of 7.9e-3 J, 1.3e-9; bound 1e-8).
#[test]
fn forward_dynamics_conserves_energy_without_damping() {
    let m = model();
    let mut rng = Rng(0xe4e);
    for _ in 0..20 {
        let q = sample_q(&m, &mut rng);
        let qd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0) * 0.01);
        let qdd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0));
        let tau = fg::inverse_dynamics(&arr(&q), &arr(&qd), &arr(&qdd));
        let back = DVector::from_row_slice(&fg::forward_dynamics(&arr(&q), &arr(&qd), &tau));
        assert!((&back - &qdd).abs().max() < 1e-9 * qdd.abs().max(), "{back} {qdd}");
    }
    // inverse dynamics = D qdd + C qd + G + damping qd (damping 1e-4 on dx, dy, dl only)
    let damping = soft_damping(&m);
    assert_eq!(damping.as_slice(), &[0.0, DAMP, DAMP, DAMP]);
    for _ in 0..20 {
        let q = sample_q(&m, &mut rng);
        let qd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0));
        let qdd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0));
        let tau = DVector::from_row_slice(&fg::inverse_dynamics(&arr(&q), &arr(&qd), &arr(&qdd)));
        let d = dmat(fg::mass_matrix(&arr(&q)));
        let cv = DVector::from_row_slice(&fg::coriolis_vector(&arr(&q), &arr(&qd)));
        let g = DVector::from_row_slice(&fg::gravity(&arr(&q)));
        let want = &d * &qdd + cv + g + damping.component_mul(&qd);
        assert!((&tau - &want).abs().max() < 1e-12 * want.abs().max(), "{tau} {want}");
    }
    let cancel = |qd: &DVector<f64>| [0.0, DAMP * qd[1], DAMP * qd[2], DAMP * qd[3]];
    let f = |q: &DVector<f64>, qd: &DVector<f64>| {
        DVector::from_row_slice(&fg::forward_dynamics(&arr(q), &arr(qd), &cancel(qd)))
    };
    let energy =
        |q: &DVector<f64>, qd: &DVector<f64>| fg::kinetic_energy(&arr(q), &arr(qd)) + fg::potential_energy(&arr(q));
    let mut q = DVector::from_vec(vec![0.3, 0.004, -0.002, 0.003]);
    let mut qd = DVector::from_vec(vec![0.5, 0.02, 0.01, -0.05]);
    let e0 = energy(&q, &qd);
    let (mut emin, mut emax) = (e0, e0);
    let v0 = fg::potential_energy(&arr(&q));
    let mut vmin = v0;
    let dt = 1e-4;
    for _ in 0..5000 {
        let k1q = qd.clone();
        let k1v = f(&q, &qd);
        let k2q = &qd + 0.5 * dt * &k1v;
        let k2v = f(&(&q + 0.5 * dt * &k1q), &k2q);
        let k3q = &qd + 0.5 * dt * &k2v;
        let k3v = f(&(&q + 0.5 * dt * &k2q), &k3q);
        let k4q = &qd + dt * &k3v;
        let k4v = f(&(&q + dt * &k3q), &k4q);
        q += dt / 6.0 * (&k1q + 2.0 * &k2q + 2.0 * &k3q + &k4q);
        qd += dt / 6.0 * (&k1v + 2.0 * &k2v + 2.0 * &k3v + &k4v);
        let e = energy(&q, &qd);
        emin = emin.min(e);
        emax = emax.max(e);
        vmin = vmin.min(fg::potential_energy(&arr(&q)));
    }
    let exchanged = v0 - vmin;
    assert!(exchanged > 1e-5, "the state hardly moved: {exchanged}");
    let drift = emax - emin;
    eprintln!("energy drift {drift:.3e} J of {exchanged:.3e} J exchanged");
    assert!(drift < 1e-8 * exchanged, "drift {drift} vs {exchanged}");
}

/// The symbolic derivation (f64 evaluation of the kernels) for segments on
/// the base (the mass is then expressed in the segment's own frame,
/// `R^T (c - p)`) with `chord_midpoint` and `arc_centroid` lumping, in both
/// parametrisations, with bending and elongation energy, against the
/// reference: one point mass at half the reference tip position, or at the
/// arc's centroid by composite Simpson quadrature of the reference backbone
/// (2000 intervals: error ~ l theta^4 / (180 * 2000^4) < 2e-17 m);
/// `V = m g z + 1/2 k_b kappa^2 l + 1/2 k_e (l - l0)^2`. Tolerances as in
/// `dynamics_match_reference` (FD step 1e-7): D 1e-6, G 1e-7 relative, V 1e-15 J.
#[test]
fn single_point_lumping_on_the_base() {
    let cases = [
        (
            "dx = \"generic\"\ndy = \"generic\"\ndl = \"prismatic\"",
            "parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", dl = \"dl\", radius = \"10 mm\", end_frame = \"no_twist\"",
            [0.004, -0.003, 0.01],
        ),
        (
            "k = \"curvature\"\nphi = \"revolute\"\nl = \"prismatic\"",
            "parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", arc_length = \"l\", end_frame = \"arc\"",
            [7.0, 0.6, 0.11],
        ),
    ];
    let (mass, kb, ke, l0) = (0.03, 2e-3, 150.0, 0.1);
    for (joints, soft, q0) in cases {
        for lumping in ["chord_midpoint", "arc_centroid"] {
            let src = format!(
                "[model]\nname = \"seg\"\ngravity = [0, 0, -9.81]\n[joints]\n{joints}\n[[frame]]\nname = \"s\"\n\
                 parent = \"base\"\nsoft = {{ {soft}, length = \"{l0} m\", mass = \"{mass} kg\", \
                 lumping = \"{lumping}\", bending_stiffness = \"{kb} N*m^2\", elongation_stiffness = \"{ke} N/m\" }}\n\
                 [outputs]\ndynamics = [\"mass_matrix\", \"gravity\", \"energy\"]\n"
            );
            let m = model_dsl::load_str("seg.toml", &src).unwrap_or_else(|e| panic!("{e}"));
            let d = codegen::internal::derive_model(&m, "seg.toml").unwrap();
            let eval = |name: &str, q: &DVector<f64>| {
                let k = d.kernels.iter().find(|k| k.name == name).unwrap();
                k.eval(&d.cx, &|s| {
                    d.low.q.iter().position(|&x| x == s).map_or(f64::NAN, |i| q[i])
                })
            };
            let Transform::Soft(seg) = &m.frames[0].transform else {
                panic!()
            };
            let com = |q: &DVector<f64>| {
                let q_full = tests::full_joint_values(&m, q).unwrap();
                let (k, phi, l) = configuration(&m, seg, &q_full);
                let at = |s: f64| {
                    let t = arc_reference(k, phi, s, seg.end_frame);
                    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
                };
                if lumping == "chord_midpoint" {
                    at(l) / 2.0
                } else {
                    let n = 2000;
                    let hs = l / n as f64;
                    let mut acc = at(0.0) + at(l);
                    for i in 1..n {
                        acc += at(i as f64 * hs) * if i % 2 == 1 { 4.0 } else { 2.0 };
                    }
                    acc * hs / 3.0 / l
                }
            };
            let v_ref = |q: &DVector<f64>| {
                let q_full = tests::full_joint_values(&m, q).unwrap();
                let (k, _, l) = configuration(&m, seg, &q_full);
                mass * G * com(q).z + 0.5 * kb * k * k * l + 0.5 * ke * (l - l0) * (l - l0)
            };
            let mut rng = Rng(0xc40d);
            for i in 0..20 {
                let mut q = DVector::from_fn(3, |r, _| q0[r] * rng.range(-1.0, 1.0));
                q[2] = q0[2] + 0.01 * rng.range(-1.0, 1.0);
                if i == 0 {
                    q[0] = 0.0;
                    q[1] = 0.0;
                }
                let h = 1e-7;
                let mut jv = DMatrix::zeros(3, 3);
                for k in 0..3 {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[k] += h;
                    qm[k] -= h;
                    jv.set_column(k, &((com(&qp) - com(&qm)) / (2.0 * h)));
                }
                let d_ref = mass * jv.transpose() * &jv;
                let d_got = DMatrix::from_row_slice(3, 3, &eval("mass_matrix", &q));
                // kappa-phi-l at kappa = 0: phi moves nothing, D is singular there (compared absolutely)
                assert!(
                    (&d_got - &d_ref).abs().max() < 1e-6 * d_ref.abs().max(),
                    "{soft} {lumping}\nD at {q}: {d_got} {d_ref}"
                );
                let g_ref = tests::finite_diff::fd_gradient(&q, 1e-7, |q| Ok(v_ref(q))).unwrap();
                let g_got = DVector::from_row_slice(&eval("gravity", &q));
                assert!(
                    (&g_got - &g_ref).abs().max() < 1e-7 * g_ref.abs().max().max(1e-3),
                    "{lumping} G at {q}: {g_got} {g_ref}"
                );
                let v = eval("potential_energy", &q)[0];
                assert!((v - v_ref(&q)).abs() < 1e-15, "{lumping} V {v} {}", v_ref(&q));
            }
        }
    }
}

/// `{ distributed = N }`: the mass matrix and potential of N Gauss-Legendre
/// point masses converge to those of the uniform rod,
/// `D = int_0^l (m/l) J(s)^T J(s) ds`, `V = int_0^l (m/l) g z(s) ds`
/// (reference: composite Simpson, 1000 intervals, over the reference backbone,
/// with `J(s)` by central differences, step 1e-6: better than 1e-8 relative).
/// Measured errors fall spectrally with N (about two digits per point); the
/// test requires a tenfold fall per step until the reference's own accuracy
/// (1e-8 relative) and N = 6 below 1e-8.
#[test]
fn distributed_mass_converges_with_quadrature_points() {
    let (mass, l0) = (0.03, 0.1);
    let q = DVector::from_vec(vec![0.012, -0.007, 0.01]); // theta = 1.39 rad, l = 0.11 m
    let mut errors = Vec::new();
    let model_n = |n: u32| {
        let src = format!(
            "[model]\nname = \"seg\"\ngravity = [0, 0, -9.81]\n[joints]\ndx = \"generic\"\ndy = \"generic\"\n\
             dl = \"prismatic\"\n[[frame]]\nname = \"s\"\nparent = \"base\"\nsoft = {{ parametrisation = \"delta\", \
             dx = \"dx\", dy = \"dy\", dl = \"dl\", radius = \"10 mm\", end_frame = \"no_twist\", length = \"{l0} m\", \
             mass = \"{mass} kg\", lumping = {{ distributed = {n} }} }}\n[outputs]\ndynamics = [\"mass_matrix\", \"energy\"]\n"
        );
        model_dsl::load_str("seg.toml", &src).unwrap_or_else(|e| panic!("{e}"))
    };
    let m1 = model_n(1);
    let Transform::Soft(seg) = &m1.frames[0].transform else {
        panic!()
    };
    let point = |q: &DVector<f64>, frac: f64| {
        let q_full = tests::full_joint_values(&m1, q).unwrap();
        let (k, phi, l) = configuration(&m1, seg, &q_full);
        let t = arc_reference(k, phi, frac * l, seg.end_frame);
        Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
    };
    // reference by Simpson over s = frac l (the density m/l ds = m dfrac)
    let intervals = 1000;
    let (mut d_ref, mut v_ref) = (DMatrix::zeros(3, 3), 0.0);
    for i in 0..=intervals {
        let frac = i as f64 / intervals as f64;
        let w = if i == 0 || i == intervals {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        } / (3.0 * intervals as f64);
        let mut j = DMatrix::zeros(3, 3);
        for k in 0..3 {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += 1e-6;
            qm[k] -= 1e-6;
            j.set_column(k, &((point(&qp, frac) - point(&qm, frac)) / 2e-6));
        }
        d_ref += w * mass * j.transpose() * &j;
        v_ref += w * mass * G * point(&q, frac).z;
    }
    for n in [1u32, 2, 3, 4, 6] {
        let m = model_n(n);
        let d = codegen::internal::derive_model(&m, "seg.toml").unwrap();
        let eval = |name: &str| {
            let k = d.kernels.iter().find(|k| k.name == name).unwrap();
            k.eval(&d.cx, &|s| {
                d.low.q.iter().position(|&x| x == s).map_or(f64::NAN, |i| q[i])
            })
        };
        let dm = DMatrix::from_row_slice(3, 3, &eval("mass_matrix"));
        let v = eval("potential_energy")[0];
        let err = rel(&dm, &d_ref).max((v - v_ref).abs() / v_ref.abs());
        eprintln!("distributed = {n}: relative error {err:.2e}");
        errors.push(err);
    }
    // measured: 6.6e-1, 1.4e-2, 1.3e-4, 8.3e-7, 1.2e-9 (N = 1, 2, 3, 4, 6)
    for w in errors.windows(2) {
        assert!(w[1] < 0.1 * w[0] || w[1] < 1e-8, "not converging: {errors:?}");
    }
    assert!(errors[4] < 1e-8, "{errors:?}");
    assert!(errors[0] > 1e-3, "one point should be visibly off: {errors:?}");
}
