//! The kernels returning both partials at once, `inverse_dynamics_dq_dqd`
//! and `forward_dynamics_dq_dqd`, of every model that asks for them (the
//! PUMA 560, the 7-DoF chain and one Barrett finger, by Newton-Euler
//! tangents; the cart-pole, given by its energies), at seeded random
//! states, against
//!
//! * the separate kernels `inverse_dynamics_dq`, `inverse_dynamics_dqd`,
//!   `forward_dynamics_dq`, `forward_dynamics_dqd`, whose bodies they merge
//!   (to `1e-12` of each part's largest entry: both sides are the same
//!   expressions, emitted once with their shared intermediates bound once,
//!   so only the order of a few sums' terms may differ);
//! * central differences of the independent nalgebra references of
//!   `tests/src/dynamics` (RNEA; CRBA + Cholesky for forward dynamics),
//!   which share nothing with the symbolic path; for the cart-pole, which
//!   those references do not cover, central differences of its own
//!   `inverse_dynamics` and `forward_dynamics` kernels. The differences are
//!   Richardson-extrapolated from steps `h` and `2h`, `h = 1e-3` of each
//!   coordinate's scale, so that the step can be large: truncation is
//!   `O(h^4)`, about `1e-12` of the function's scale for a fifth
//!   derivative of order one, and rounding `(5/3) df / h`, where `df`, the
//!   error of an evaluated value, is some `kappa(D) eps` of its magnitude
//!   for forward dynamics (with steps of `1e-5`, this rounding term alone
//!   went past `1e-7` on the Barrett finger, whose light distal links make
//!   `D` ill-conditioned), here `1e3` times smaller. The bound is `1e-7` of
//!   the larger of the part's largest entry and 1; the worst seen is some
//!   `3e-9`.
//!
//! The f32 kernels are held to the f64 ones at the same (rounded) inputs,
//! to `1e-3` of each part's largest entry (at least 1): a few thousand
//! operations deep at `u = 6e-8`, with the conditioning of `D` in the
//! forward dynamics on top.

use crate::common_dyn::{coordinate_scales, model, sample_q, Rng};
use nalgebra::{DMatrix, DVector};
use tests::dynamics::{forward_dynamics, rnea, Drive};

const STATES: usize = 12;
const SAME: f64 = 1e-12;
const REL: f64 = 1e-7;
const REL_F32: f64 = 1e-3;

/// `(q, qd, qdd or input) -> (d/dq, d/dqd)`.
type PairFn = fn(&[f64], &[f64], &[f64]) -> (DMatrix<f64>, DMatrix<f64>);
/// `(q, qd, qdd or input) -> vector`.
type VecFn = fn(&[f64], &[f64], &[f64]) -> DVector<f64>;

/// One model's kernels, on nalgebra values.
struct Kernels {
    module: &'static str,
    /// Length of the forward dynamics' input (`tau`, or the energy model's `u`).
    inputs: usize,
    /// Whether the nalgebra references cover the model.
    rigid: bool,
    id: VecFn,
    fd: VecFn,
    id_pair: PairFn,
    fd_pair: PairFn,
    id_pair32: PairFn,
    fd_pair32: PairFn,
    id_separate: PairFn,
    fd_separate: PairFn,
}

macro_rules! kernels {
    ($m:ident, $inputs:expr, $rigid:expr) => {{
        use generated::$m::{f32 as k32, f64 as k};
        const N: usize = k::N;
        const U: usize = $inputs;
        fn a<const L: usize>(x: &[f64]) -> [f64; L] {
            x.try_into().expect("argument length")
        }
        fn a32<const L: usize>(x: &[f64]) -> [f32; L] {
            let v: Vec<f32> = x.iter().map(|&x| x as f32).collect();
            v.try_into().expect("argument length")
        }
        fn mat<T: Copy + Into<f64>>(m: [[T; N]; N]) -> DMatrix<f64> {
            DMatrix::from_fn(N, N, |r, c| m[r][c].into())
        }
        fn pair<T: Copy + Into<f64>>(p: ([[T; N]; N], [[T; N]; N])) -> (DMatrix<f64>, DMatrix<f64>) {
            (mat(p.0), mat(p.1))
        }
        Kernels {
            module: stringify!($m),
            inputs: U,
            rigid: $rigid,
            id: |q, qd, qdd| DVector::from_column_slice(&k::inverse_dynamics(&a(q), &a(qd), &a(qdd))),
            fd: |q, qd, u| DVector::from_column_slice(&k::forward_dynamics(&a(q), &a(qd), &a::<U>(u))),
            id_pair: |q, qd, qdd| pair(k::inverse_dynamics_dq_dqd(&a(q), &a(qd), &a(qdd))),
            fd_pair: |q, qd, u| pair(k::forward_dynamics_dq_dqd(&a(q), &a(qd), &a::<U>(u))),
            id_pair32: |q, qd, qdd| pair(k32::inverse_dynamics_dq_dqd(&a32(q), &a32(qd), &a32(qdd))),
            fd_pair32: |q, qd, u| pair(k32::forward_dynamics_dq_dqd(&a32(q), &a32(qd), &a32::<U>(u))),
            id_separate: |q, qd, qdd| {
                (
                    mat(k::inverse_dynamics_dq(&a(q), &a(qd), &a(qdd))),
                    mat(k::inverse_dynamics_dqd(&a(q), &a(qd))),
                )
            },
            fd_separate: |q, qd, u| {
                (
                    mat(k::forward_dynamics_dq(&a(q), &a(qd), &a::<U>(u))),
                    mat(k::forward_dynamics_dqd(&a(q), &a(qd), &a::<U>(u))),
                )
            },
        }
    }};
}

/// Every model of `models/` that asks for the paired kernels
/// ([`every_model_asking_for_them_is_listed`] keeps this true).
fn all() -> Vec<Kernels> {
    vec![
        kernels!(barrett_finger, 2, true),
        kernels!(cart_pole, 1, false),
        kernels!(chain7, 7, true),
        kernels!(puma560, 6, true),
    ]
}

/// Central differences of `f` along each coordinate `k`, step `h[k]`,
/// Richardson-extrapolated: `(4 c(h) - c(2h)) / 3` cancels the `h^2` term
/// of the truncation error, leaving `O(h^4)`.
fn central(x: &DVector<f64>, h: &DVector<f64>, f: impl Fn(&DVector<f64>) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let diff = |k: usize, h: f64| {
        let (mut p, mut m) = (x.clone(), x.clone());
        p[k] += h;
        m[k] -= h;
        (f(&p) - f(&m)) / (2.0 * h)
    };
    let cols: Vec<DVector<f64>> = (0..n)
        .map(|k| (diff(k, h[k]) * 4.0 - diff(k, 2.0 * h[k])) / 3.0)
        .collect();
    DMatrix::from_fn(n, n, |r, c| cols[c][r])
}

/// `max |a - b|` over the largest entry of `b` (at least `floor`).
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>, floor: f64) -> f64 {
    (a - b).amax() / b.amax().max(floor)
}

struct State {
    q: DVector<f64>,
    qd: DVector<f64>,
    qdd: DVector<f64>,
    u: DVector<f64>,
    h: DVector<f64>,
}

/// Seeded states with `|qd_i|` in `[0.2, 1]` of the coordinate's scale, so
/// that `qd +- 2h` never crosses `qd = 0`, where Coulomb friction jumps.
fn states(k: &Kernels) -> Vec<State> {
    let m = model(k.module);
    let scales = coordinate_scales(&m);
    let mut rng = Rng::new(0x0070_6169);
    (0..STATES)
        .map(|_| {
            let q = sample_q(&m, &mut rng);
            let n = q.len();
            let qd = DVector::from_fn(n, |i, _| {
                let s = if rng.next() < 0.5 { -1.0 } else { 1.0 };
                s * rng.range(0.2, 1.0) * scales[i]
            });
            let qdd = DVector::from_fn(n, |i, _| rng.range(-1.0, 1.0) * scales[i]);
            let u = DVector::from_fn(k.inputs, |_, _| rng.range(-1.0, 1.0));
            State {
                h: &scales * 1e-3,
                q,
                qd,
                qdd,
                u,
            }
        })
        .collect()
}

fn check(what: &str, module: &str, e: f64, bound: f64, worst: &mut f64) {
    *worst = worst.max(e);
    assert!(e <= bound, "{module}: {what} off by {e:.2e} (bound {bound:.0e})");
}

#[test]
fn parts_equal_the_separate_kernels() {
    for k in all() {
        let mut worst = 0.0f64;
        for s in states(&k) {
            let (q, qd) = (s.q.as_slice(), s.qd.as_slice());
            for (what, got, want) in [
                (
                    "inverse dynamics",
                    (k.id_pair)(q, qd, s.qdd.as_slice()),
                    (k.id_separate)(q, qd, s.qdd.as_slice()),
                ),
                (
                    "forward dynamics",
                    (k.fd_pair)(q, qd, s.u.as_slice()),
                    (k.fd_separate)(q, qd, s.u.as_slice()),
                ),
            ] {
                check(
                    &format!("{what} d/dq"),
                    k.module,
                    rel(&got.0, &want.0, f64::MIN_POSITIVE),
                    SAME,
                    &mut worst,
                );
                check(
                    &format!("{what} d/dqd"),
                    k.module,
                    rel(&got.1, &want.1, f64::MIN_POSITIVE),
                    SAME,
                    &mut worst,
                );
            }
        }
        println!(
            "{}: worst relative difference from the separate kernels {worst:.1e}",
            k.module
        );
    }
}

#[test]
fn parts_match_central_differences_of_the_references() {
    for k in all() {
        let m = model(k.module);
        let mut worst = 0.0f64;
        for s in states(&k) {
            let (q, qd, qdd, u) = (s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice(), s.u.as_slice());
            // the references: nalgebra RNEA and CRBA + Cholesky where they
            // cover the model, else the model's own value kernels
            let tau_at = |q: &DVector<f64>, qd: &DVector<f64>| {
                if k.rigid {
                    rnea(&m, q, qd, &s.qdd, true, Drive::Included).unwrap()
                } else {
                    (k.id)(q.as_slice(), qd.as_slice(), qdd)
                }
            };
            let qdd_at = |q: &DVector<f64>, qd: &DVector<f64>| {
                if k.rigid {
                    forward_dynamics(&m, q, qd, &s.u, Drive::Included).unwrap()
                } else {
                    (k.fd)(q.as_slice(), qd.as_slice(), u)
                }
            };
            let (id_q, id_v) = (k.id_pair)(q, qd, qdd);
            let (fd_q, fd_v) = (k.fd_pair)(q, qd, u);
            let errs = [
                ("d tau/dq", rel(&id_q, &central(&s.q, &s.h, |x| tau_at(x, &s.qd)), 1.0)),
                ("d tau/dqd", rel(&id_v, &central(&s.qd, &s.h, |x| tau_at(&s.q, x)), 1.0)),
                ("d qdd/dq", rel(&fd_q, &central(&s.q, &s.h, |x| qdd_at(x, &s.qd)), 1.0)),
                ("d qdd/dqd", rel(&fd_v, &central(&s.qd, &s.h, |x| qdd_at(&s.q, x)), 1.0)),
            ];
            for (what, e) in errs {
                check(what, k.module, e, REL, &mut worst);
            }
        }
        println!(
            "{}: worst relative error against central differences {worst:.1e}",
            k.module
        );
    }
}

#[test]
fn f32_parts_agree_with_f64() {
    for k in all() {
        let mut worst = 0.0f64;
        for s in states(&k) {
            // the f64 kernels at the inputs rounded to f32: only the arithmetic differs
            let r = |v: &DVector<f64>| v.map(|x| x as f32 as f64);
            let (q, qd, qdd, u) = (r(&s.q), r(&s.qd), r(&s.qdd), r(&s.u));
            let (q, qd, qdd, u) = (q.as_slice(), qd.as_slice(), qdd.as_slice(), u.as_slice());
            for (got, want) in [
                ((k.id_pair32)(q, qd, qdd), (k.id_pair)(q, qd, qdd)),
                ((k.fd_pair32)(q, qd, u), (k.fd_pair)(q, qd, u)),
            ] {
                check("f32 d/dq", k.module, rel(&got.0, &want.0, 1.0), REL_F32, &mut worst);
                check("f32 d/dqd", k.module, rel(&got.1, &want.1, 1.0), REL_F32, &mut worst);
            }
        }
        println!("{}: worst f32 relative error {worst:.1e}", k.module);
    }
}

#[test]
fn every_model_asking_for_them_is_listed() {
    let listed: Vec<String> = all().iter().map(|k| k.module.to_string()).collect();
    assert_eq!(
        tests::shipped::asking(
            |o| o.asks(model_dsl::Dynamics::InverseDynamicsDqDqd) || o.asks(model_dsl::Dynamics::ForwardDynamicsDqDqd)
        ),
        listed,
        "models asking for the paired derivative kernels vs those tested here"
    );
}
