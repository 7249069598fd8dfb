//! The generated derivative kernels of the dynamics (`inverse_dynamics_dq`,
//! `inverse_dynamics_dqd`, `forward_dynamics_dq`, `forward_dynamics_dqd`,
//! `mass_matrix_inverse`, `mass_matrix_dot`) of the PUMA 560 (standard DH,
//! rotor inertia, viscous and Coulomb friction), of a PCC segment with
//! rigid links (a soft model), and the first four of them of the
//! synthetic 7-DoF chain (full inertia tensors) and of one Barrett finger,
//! each checked at seeded random states against two things:
//!
//! * central differences of the generated kernel it differentiates;
//! * central differences of the independent nalgebra references in
//!   `tests/src/dynamics` (RNEA, CRBA + Cholesky), which share nothing with
//!   the symbolic path.
//!
//! Error bound of a central difference with step `h` on a function of
//! scale `S` whose third derivative is of order `S` on the coordinate scale
//! `L`: truncation `h^2 S / (6 L^2)` plus rounding `eps S / h`. With
//! `h = 1e-5 L` both are below `2e-10 S`, `1e-7 S` leaves a margin of 500
//! for the third derivative's size. Rates are drawn with `|qd_i| >= 0.2`
//! of their scale so that `qd +- h` never crosses `qd = 0`, where Coulomb
//! friction jumps.

use crate::common_dyn::{coordinate_scales, model, sample_q, Rng};
use nalgebra::{DMatrix, DVector};
use tests::dynamics::{crba, forward_dynamics, rnea, Drive};

const STATES: usize = 12;
const REL: f64 = 1e-7;

/// `(q, qd, qdd or tau) -> vector`.
type Vec3Fn = fn(&[f64], &[f64], &[f64]) -> DVector<f64>;
/// `(q, qd, qdd or tau) -> matrix`.
type Mat3Fn = fn(&[f64], &[f64], &[f64]) -> DMatrix<f64>;
/// `q -> matrix`.
type Mat1Fn = fn(&[f64]) -> DMatrix<f64>;
/// `(q, qd) -> matrix`.
type Mat2Fn = fn(&[f64], &[f64]) -> DMatrix<f64>;

/// The compiled f64 derivative kernels of one model, on nalgebra values.
struct Kernels {
    module: &'static str,
    id: Vec3Fn,
    fd: Vec3Fn,
    mass: fn(&[f64]) -> DMatrix<f64>,
    coriolis_matrix: fn(&[f64], &[f64]) -> DMatrix<f64>,
    id_dq: Mat3Fn,
    id_dqd: fn(&[f64], &[f64]) -> DMatrix<f64>,
    fd_dq: Mat3Fn,
    fd_dqd: Mat3Fn,
    /// `None` for the models asking only for the four derivative kernels.
    mass_inverse: Option<Mat1Fn>,
    mass_dot: Option<Mat2Fn>,
}

macro_rules! kernels {
    ($m:ident) => {{
        use generated::$m::f64 as k;
        const N: usize = k::N;
        fn a(x: &[f64]) -> [f64; N] {
            x.try_into().expect("argument length")
        }
        fn mat(m: [[f64; N]; N]) -> DMatrix<f64> {
            DMatrix::from_fn(N, N, |r, c| m[r][c])
        }
        fn inverse(q: &[f64]) -> DMatrix<f64> {
            mat(k::mass_matrix_inverse(&a(q)))
        }
        fn dot(q: &[f64], qd: &[f64]) -> DMatrix<f64> {
            mat(k::mass_matrix_dot(&a(q), &a(qd)))
        }
        Kernels {
            mass_inverse: Some(inverse),
            mass_dot: Some(dot),
            ..kernels!($m, derivatives_only)
        }
    }};
    ($m:ident, derivatives_only) => {{
        use generated::$m::f64 as k;
        const N: usize = k::N;
        fn a(x: &[f64]) -> [f64; N] {
            x.try_into().expect("argument length")
        }
        fn mat(m: [[f64; N]; N]) -> DMatrix<f64> {
            DMatrix::from_fn(N, N, |r, c| m[r][c])
        }
        fn vec(v: [f64; N]) -> DVector<f64> {
            DVector::from_column_slice(&v)
        }
        Kernels {
            module: stringify!($m),
            id: |q, qd, qdd| vec(k::inverse_dynamics(&a(q), &a(qd), &a(qdd))),
            fd: |q, qd, tau| vec(k::forward_dynamics(&a(q), &a(qd), &a(tau))),
            mass: |q| mat(k::mass_matrix(&a(q))),
            coriolis_matrix: |q, qd| mat(k::coriolis_matrix(&a(q), &a(qd))),
            id_dq: |q, qd, qdd| mat(k::inverse_dynamics_dq(&a(q), &a(qd), &a(qdd))),
            id_dqd: |q, qd| mat(k::inverse_dynamics_dqd(&a(q), &a(qd))),
            fd_dq: |q, qd, tau| mat(k::forward_dynamics_dq(&a(q), &a(qd), &a(tau))),
            fd_dqd: |q, qd, tau| mat(k::forward_dynamics_dqd(&a(q), &a(qd), &a(tau))),
            mass_inverse: None,
            mass_dot: None,
        }
    }};
}

fn models() -> Vec<Kernels> {
    vec![
        kernels!(puma560),
        kernels!(pcc_rigid_links),
        kernels!(chain7, derivatives_only),
        kernels!(barrett_finger, derivatives_only),
    ]
}

/// Central differences of `f` along each coordinate `k`, step `h[k]`.
fn central(x: &DVector<f64>, h: &DVector<f64>, f: impl Fn(&DVector<f64>) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let cols: Vec<DVector<f64>> = (0..n)
        .map(|k| {
            let (mut p, mut m) = (x.clone(), x.clone());
            p[k] += h[k];
            m[k] -= h[k];
            (f(&p) - f(&m)) / (2.0 * h[k])
        })
        .collect();
    DMatrix::from_fn(n, n, |r, c| cols[c][r])
}

/// `max |a - b|` over the largest entry of either (at least 1).
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax()).max(1.0)
}

struct State {
    q: DVector<f64>,
    qd: DVector<f64>,
    qdd: DVector<f64>,
    tau: DVector<f64>,
    scales: DVector<f64>,
}

fn states(k: &Kernels, seed: u64) -> Vec<State> {
    let m = model(k.module);
    let scales = coordinate_scales(&m);
    let mut rng = Rng::new(seed);
    (0..STATES)
        .map(|_| {
            let q = sample_q(&m, &mut rng);
            let n = q.len();
            // |qd_i| in [0.2, 1] of the coordinate's scale (per second), either sign
            let qd = DVector::from_fn(n, |i, _| {
                let s = if rng.next() < 0.5 { -1.0 } else { 1.0 };
                s * rng.range(0.2, 1.0) * scales[i]
            });
            let qdd = DVector::from_fn(n, |i, _| rng.range(-1.0, 1.0) * scales[i]);
            let tau = (k.id)(q.as_slice(), qd.as_slice(), qdd.as_slice());
            State {
                q,
                qd,
                qdd,
                tau,
                scales: scales.clone(),
            }
        })
        .collect()
}

#[test]
fn inverse_dynamics_derivatives_match_central_differences_of_the_kernel_and_of_rnea() {
    for k in models() {
        let m = model(k.module);
        let mut worst = [0.0f64; 4];
        for s in states(&k, 0xD1D) {
            let h = &s.scales * 1e-5;
            let got_q = (k.id_dq)(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice());
            let got_v = (k.id_dqd)(s.q.as_slice(), s.qd.as_slice());
            let fd_q = central(&s.q, &h, |q| (k.id)(q.as_slice(), s.qd.as_slice(), s.qdd.as_slice()));
            let fd_v = central(&s.qd, &h, |qd| (k.id)(s.q.as_slice(), qd.as_slice(), s.qdd.as_slice()));
            let reference =
                |q: &DVector<f64>, qd: &DVector<f64>| rnea(&m, q, qd, &s.qdd, true, Drive::Included).unwrap();
            let ref_q = central(&s.q, &h, |q| reference(q, &s.qd));
            let ref_v = central(&s.qd, &h, |qd| reference(&s.q, qd));
            let errs = [
                rel_err(&got_q, &fd_q),
                rel_err(&got_v, &fd_v),
                rel_err(&got_q, &ref_q),
                rel_err(&got_v, &ref_v),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
        }
        println!(
            "{}: d tau/dq vs kernel FD {:.1e}, d tau/dqd vs kernel FD {:.1e}, vs RNEA FD {:.1e} / {:.1e}",
            k.module, worst[0], worst[1], worst[2], worst[3]
        );
        for (i, w) in worst.iter().enumerate() {
            assert!(
                *w < REL,
                "{}: check {i}: relative error {w:.2e} over {REL:.0e}",
                k.module
            );
        }
    }
}

#[test]
fn forward_dynamics_derivatives_match_central_differences_of_the_kernel_and_of_the_reference() {
    for k in models() {
        let m = model(k.module);
        let mut worst = [0.0f64; 4];
        for s in states(&k, 0xFD) {
            let h = &s.scales * 1e-5;
            let (q, qd, tau) = (s.q.as_slice(), s.qd.as_slice(), s.tau.as_slice());
            let got_q = (k.fd_dq)(q, qd, tau);
            let got_v = (k.fd_dqd)(q, qd, tau);
            let fd_q = central(&s.q, &h, |q| (k.fd)(q.as_slice(), qd, tau));
            let fd_v = central(&s.qd, &h, |qd| (k.fd)(q, qd.as_slice(), tau));
            let reference =
                |q: &DVector<f64>, qd: &DVector<f64>| forward_dynamics(&m, q, qd, &s.tau, Drive::Included).unwrap();
            let ref_q = central(&s.q, &h, |q| reference(q, &s.qd));
            let ref_v = central(&s.qd, &h, |qd| reference(&s.q, qd));
            let errs = [
                rel_err(&got_q, &fd_q),
                rel_err(&got_v, &fd_v),
                rel_err(&got_q, &ref_q),
                rel_err(&got_v, &ref_v),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
        }
        println!(
            "{}: d qdd/dq vs kernel FD {:.1e}, d qdd/dqd vs kernel FD {:.1e}, vs reference FD {:.1e} / {:.1e}",
            k.module, worst[0], worst[1], worst[2], worst[3]
        );
        for (i, w) in worst.iter().enumerate() {
            assert!(
                *w < REL,
                "{}: check {i}: relative error {w:.2e} over {REL:.0e}",
                k.module
            );
        }
    }
}

#[test]
fn mass_matrix_inverse_inverts_the_reference_mass_matrix() {
    for k in models() {
        let Some(mass_inverse) = k.mass_inverse else { continue };
        let m = model(k.module);
        for s in states(&k, 0x1AB) {
            let got = mass_inverse(s.q.as_slice());
            let d = crba(&m, &s.q, Drive::Included).unwrap();
            let n = d.nrows();
            // |D^-1 D - I| <= cond(D) * n * eps for a backward-stable solve
            let sv = d.singular_values();
            let cond = sv.max() / sv.min();
            let err = (&got * &d - DMatrix::identity(n, n)).amax();
            let bound = cond * n as f64 * 1e-14;
            assert!(
                err < bound,
                "{}: |D^-1 D - I| = {err:.2e} over {bound:.2e} (cond {cond:.1e})",
                k.module
            );
            let reference = d.try_inverse().unwrap();
            let rel = (&got - &reference).amax() / reference.amax();
            assert!(rel < bound, "{}: D^-1 against nalgebra's inverse {rel:.2e}", k.module);
        }
    }
}

#[test]
fn mass_matrix_dot_is_the_rate_of_the_mass_matrix_and_ddot_minus_2c_is_skew() {
    for k in models() {
        let Some(mass_dot) = k.mass_dot else { continue };
        let m = model(k.module);
        for s in states(&k, 0xDD07) {
            let got = mass_dot(s.q.as_slice(), s.qd.as_slice());
            // d/dt D(q + t qd) at t = 0, central differences in t
            let h = 1e-5;
            let along = |t: f64| -> DVector<f64> { &s.q + &s.qd * t };
            let kernel_fd = ((k.mass)(along(h).as_slice()) - (k.mass)(along(-h).as_slice())) / (2.0 * h);
            let reference_fd = (crba(&m, &along(h), Drive::Included).unwrap()
                - crba(&m, &along(-h), Drive::Included).unwrap())
                / (2.0 * h);
            let scale = got.amax().max(1.0);
            let e1 = (&got - &kernel_fd).amax() / scale;
            let e2 = (&got - &reference_fd).amax() / scale;
            assert!(
                e1 < REL && e2 < REL,
                "{}: dD/dt vs FD {e1:.2e}, vs CRBA FD {e2:.2e}",
                k.module
            );
            let c = (k.coriolis_matrix)(s.q.as_slice(), s.qd.as_slice());
            let n_mat = &got - &c * 2.0;
            let skew = (&n_mat + n_mat.transpose()).amax() / scale;
            assert!(skew < 1e-12, "{}: dD/dt - 2C not skew-symmetric: {skew:.2e}", k.module);
        }
    }
}

#[test]
fn f32_kernels_agree_with_f64() {
    use generated::puma560::{f32 as k32, f64 as k64};
    let m = model("puma560");
    let mut rng = Rng::new(32);
    for _ in 0..STATES {
        let q = sample_q(&m, &mut rng);
        let qd = rng.vector(q.len(), -1.0, 1.0);
        let qdd = rng.vector(q.len(), -1.0, 1.0);
        let a64 = |v: &DVector<f64>| -> [f64; 6] { v.as_slice().try_into().unwrap() };
        let a32 = |v: &DVector<f64>| -> [f32; 6] { v.map(|x| x as f32).as_slice().try_into().unwrap() };
        let d64 = k64::inverse_dynamics_dq(&a64(&q), &a64(&qd), &a64(&qdd));
        let d32 = k32::inverse_dynamics_dq(&a32(&q), &a32(&qd), &a32(&qdd));
        let scale = d64.iter().flatten().fold(1.0f64, |s, x| s.max(x.abs()));
        for (r64, r32) in d64.iter().zip(&d32) {
            for (x64, x32) in r64.iter().zip(r32) {
                // f32 rounding (6e-8) times the few hundred operations on a path
                assert!((x64 - *x32 as f64).abs() / scale < 1e-4, "{x64} vs {x32}");
            }
        }
    }
}
