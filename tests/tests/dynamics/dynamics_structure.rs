//! Structural properties of the compiled `generated` f64 dynamics kernels,
//! for every model with dynamics outputs, at `SAMPLES` seeded random states:
//!
//! * `D(q)` is exactly symmetric and positive definite (Cholesky succeeds,
//!   smallest eigenvalue > 0);
//! * `Ddot - 2C` is skew-symmetric, with `Ddot` from central differences of
//!   `mass_matrix` along the motion `q + t qd`;
//! * forward dynamics inverts inverse dynamics (both ways);
//! * `coriolis_matrix(q, qd) qd == coriolis_vector(q, qd)`;
//! * `kinetic_energy == 1/2 qd^T D qd`, and `G` is the gradient of
//!   `potential_energy` (central differences);
//! * `inverse_dynamics == D qdd + C qd + G + friction` with the friction
//!   coefficients read from the model IR.
//!
//! None of these compares against the reference of `tests/src` (that is
//! `symbolic_vs_reference.rs`); they check that the kernels fit together as
//! the Euler-Lagrange equations require. Every test prints the worst figure
//! it saw
//! (`cargo test -p tests --test dynamics dynamics_structure:: -- --nocapture`).

use crate::common_dyn::{
    all, coordinate_scales, dynamics_modules_in_models_dir, friction, max_abs, model, norm_inf, sample_q, Dyn, Rng,
};
use model_dsl::Model;
use nalgebra::{DMatrix, DVector};
use tests::dynamics::sign;

/// Random states per model (at least 100, for coverage of each state space).
const SAMPLES: usize = 200;

/// One random state: `q` inside the joint limits; `qd_i`, `qdd_i` uniform in
/// `[-1, 1] s_i / 3` per s (per s^2), `s_i` the coordinate's scale (its
/// limit range, 6 without limits: then [-2, 2] rad/s); `u` in [-1, 1] (a
/// direction for torques).
struct State {
    q: DVector<f64>,
    qd: DVector<f64>,
    qdd: DVector<f64>,
    u: DVector<f64>,
}

/// The same `SAMPLES` states for a model in every test (seed per module).
fn states(m: &Model, n: usize) -> Vec<State> {
    let seed = m.module.bytes().fold(0x9e37_79b9_7f4a_7c15u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    let mut rng = Rng(seed | 1);
    let rate = coordinate_scales(m) / 3.0;
    (0..SAMPLES)
        .map(|_| State {
            q: sample_q(m, &mut rng),
            qd: rng.vector(n, -1.0, 1.0).component_mul(&rate),
            qdd: rng.vector(n, -1.0, 1.0).component_mul(&rate),
            u: rng.vector(n, -1.0, 1.0),
        })
        .collect()
}

fn each_model(mut f: impl FnMut(&Dyn, &Model, &[State])) {
    for k in all() {
        let m = model(k.module);
        assert_eq!(m.independent_joints().len(), k.n, "{}: N", k.module);
        let s = states(&m, k.n);
        f(&k, &m, &s);
    }
}

#[test]
fn all_dynamics_models_listed() {
    let mut listed: Vec<String> = all().iter().map(|k| k.module.to_string()).collect();
    listed.sort();
    assert_eq!(
        listed,
        dynamics_modules_in_models_dir(),
        "add the new model to common_dyn::all()"
    );
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    each_model(|k, _, states| {
        let mut worst_ratio = f64::INFINITY;
        for s in states {
            let d = (k.mass_matrix)(s.q.as_slice());
            // the upper triangle is computed once and mirrored: exactly symmetric
            assert_eq!(
                d,
                d.transpose(),
                "{} D not symmetric at q = {:?}",
                k.module,
                s.q.as_slice()
            );
            assert!(
                d.clone().cholesky().is_some(),
                "{}: Cholesky of D fails at q = {:?}: D = {d}",
                k.module,
                s.q.as_slice()
            );
            let ev = d.symmetric_eigenvalues();
            let (lo, hi) = (ev.min(), ev.max());
            assert!(
                lo > 0.0,
                "{}: eigenvalue {lo} <= 0 at q = {:?}",
                k.module,
                s.q.as_slice()
            );
            worst_ratio = worst_ratio.min(lo / hi);
        }
        eprintln!("{:24} D spd: min lambda_min/lambda_max = {worst_ratio:.3e}", k.module);
    });
}

/// `Ddot` along the motion through `q` with velocity `qd`, i.e.
/// `d/dt D(q + t qd)` at t = 0, by the fourth-order central difference
/// `(-D(2h) + 8 D(h) - 8 D(-h) + D(-2h)) / 12h`.
///
/// The step `h` (s) is `1e-4 min_i s_i / |qd_i|`: no coordinate moves more
/// than 1e-4 of its scale `s_i` per step. D varies on the scale of its
/// coordinates (sines and cosines of angles, low-degree polynomials of
/// prismatic ones, analytic functions of a soft segment's deformation on
/// the scale of its range), so with `r = h max_i |qd_i| / s_i <= 1e-4` the
/// truncation `h^4/30 |d^5 D/dt^5|` is ~`r^4 (2 pi)^5 |D|/30 ~ 3e-14 |D|`,
/// and the rounding `1.5 eps |D| / h` relative to `|Ddot| ~ |D| r / h` is
/// ~`1.5 eps / r ~ 3e-12`.
/// Returns `(Ddot, h)`.
fn ddot(k: &Dyn, scales: &DVector<f64>, q: &DVector<f64>, qd: &DVector<f64>) -> (DMatrix<f64>, f64) {
    let h = 1e-4
        * scales
            .iter()
            .zip(qd.iter())
            .map(|(s, v)| s / v.abs())
            .fold(f64::INFINITY, f64::min);
    let at = |t: f64| (k.mass_matrix)((q + qd * t).as_slice());
    ((at(-2.0 * h) - at(2.0 * h) + (at(h) - at(-h)) * 8.0) / (12.0 * h), h)
}

#[test]
fn ddot_minus_two_c_is_skew_symmetric() {
    // Tolerance: max |N + N^T| <= 1e-9 * scale, N = Ddot - 2C, scale = the
    // largest entry of Ddot or 2C (relative, so that the hand models with D
    // ~ 1e-5 kg m^2 are held to the same standard as the PUMA). The finite
    // differences contribute ~3e-12 of it (see `ddot`; measured up to
    // 4.4e-11, planar_2link, where Ddot is small against D); a wrong
    // Christoffel symbol contributes O(1). Plus the rounding floor of the
    // difference quotient itself, 1.5 * 16 eps max|D| / h (the weights
    // (1 + 8 + 8 + 1) / 12 times an error of 16 eps max|D| per evaluated
    // entry): it matters only where D is mostly constant, as in the Barrett
    // motor-coordinate models, whose rotor inertias (2e-6 kg m^2) are ~200
    // times the reflected link inertias that Ddot sees.
    each_model(|k, m, states| {
        let scales = coordinate_scales(m);
        let (mut worst, mut moving) = (0.0f64, 0.0f64);
        for s in states {
            let (dd, h) = ddot(k, &scales, &s.q, &s.qd);
            let c = (k.coriolis_matrix)(s.q.as_slice(), s.qd.as_slice());
            let n = &dd - &c * 2.0;
            let sym = &n + n.transpose();
            let scale = max_abs(&dd).max(2.0 * max_abs(&c)).max(f64::MIN_POSITIVE);
            let floor = 1.5 * 16.0 * f64::EPSILON * max_abs(&(k.mass_matrix)(s.q.as_slice())) / h;
            // N + N^T adds two entries of Ddot: twice the floor
            let err = (max_abs(&sym) - 2.0 * floor).max(0.0) / scale;
            assert!(
                err <= 1e-9,
                "{}: Ddot - 2C not skew-symmetric at q = {:?}, qd = {:?}: max |N + N^T| = {:.3e}, scale {scale:.3e}\nN = {n}",
                k.module,
                s.q.as_slice(),
                s.qd.as_slice(),
                max_abs(&sym)
            );
            worst = worst.max(err);
            // not vacuous: D does change along the motion
            moving = moving.max(max_abs(&dd) / max_abs(&(k.mass_matrix)(s.q.as_slice())));
        }
        assert!(moving > 1e-3, "{}: Ddot ~ 0 at every sample ({moving:.3e})", k.module);
        eprintln!(
            "{:24} Ddot - 2C skew: max |N + N^T| / scale = {worst:.3e} (max |Ddot| / |D| = {moving:.2})",
            k.module
        );
    });
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    // Tolerance 1e-10, relative, infinity norm:
    //   (a) ||FD(q, qd, ID(q, qd, qdd)) - qdd|| <= 1e-10 max(||qdd||, ||FD(q, qd, 0)||);
    //   (b) ||ID(q, qd, FD(q, qd, tau)) - tau|| <= 1e-10 max(||tau||, ||ID(q, qd, 0)||),
    // tau random with the size of the bias torques. The scales are the
    // quantities the round trip cancels: in (a) FD computes D^-1 (tau - bias)
    // with tau - bias = D qdd, so its rounding is ~eps cond(D) relative to
    // the free acceleration D^-1 bias = -FD(q, qd, 0), which can be far
    // larger than the sampled qdd (the soft finger's elastic forces). cond(D)
    // <= 3e4 at these samples (pcc_rigid_links, soft_hybrid_finger; the
    // others < 1e4, see the SPD test's output).
    each_model(|k, _, states| {
        let (mut worst_a, mut worst_b) = (0.0f64, 0.0f64);
        for s in states {
            let (q, qd) = (s.q.as_slice(), s.qd.as_slice());
            let tau = (k.inverse_dynamics)(q, qd, s.qdd.as_slice());
            let back = (k.forward_dynamics)(q, qd, tau.as_slice());
            let free = (k.forward_dynamics)(q, qd, &vec![0.0; k.n]);
            let err_a = norm_inf(&(&back - &s.qdd)) / norm_inf(&s.qdd).max(norm_inf(&free));
            assert!(
                err_a <= 1e-10,
                "{}: FD(ID(qdd)) = {:?} != qdd = {:?} (rel {err_a:.3e}) at q = {q:?}, qd = {qd:?}",
                k.module,
                back.as_slice(),
                s.qdd.as_slice()
            );
            let bias = (k.inverse_dynamics)(q, qd, &vec![0.0; k.n]);
            let tau = &s.u * norm_inf(&bias).max(1e-3);
            let qdd = (k.forward_dynamics)(q, qd, tau.as_slice());
            let again = (k.inverse_dynamics)(q, qd, qdd.as_slice());
            let err_b = norm_inf(&(&again - &tau)) / norm_inf(&tau).max(norm_inf(&bias));
            assert!(
                err_b <= 1e-10,
                "{}: ID(FD(tau)) = {:?} != tau = {:?} (rel {err_b:.3e}) at q = {q:?}, qd = {qd:?}",
                k.module,
                again.as_slice(),
                tau.as_slice()
            );
            worst_a = worst_a.max(err_a);
            worst_b = worst_b.max(err_b);
        }
        eprintln!(
            "{:24} FD o ID: max rel err {worst_a:.3e} (qdd), ID o FD: {worst_b:.3e} (tau)",
            k.module
        );
    });
}

#[test]
fn coriolis_matrix_times_qd_is_coriolis_vector() {
    // Tolerance 1e-12 relative to max_i sum_j |C_ij qd_j| (the size of the
    // terms summed): the two kernels are different expressions of the same
    // quantity, equal up to rounding.
    each_model(|k, _, states| {
        let mut worst = 0.0f64;
        for s in states {
            let (q, qd) = (s.q.as_slice(), s.qd.as_slice());
            let c = (k.coriolis_matrix)(q, qd);
            let cqd = (k.coriolis_vector)(q, qd);
            let terms = c.abs() * s.qd.abs();
            let scale = norm_inf(&terms).max(f64::MIN_POSITIVE);
            let err = norm_inf(&(&c * &s.qd - &cqd)) / scale;
            assert!(
                err <= 1e-12,
                "{}: C qd = {:?} != coriolis_vector = {:?} (rel {err:.3e}) at q = {q:?}, qd = {qd:?}",
                k.module,
                (&c * &s.qd).as_slice(),
                cqd.as_slice()
            );
            worst = worst.max(err);
        }
        eprintln!("{:24} C(q,qd) qd vs coriolis_vector: max rel err {worst:.3e}", k.module);
    });
}

#[test]
fn kinetic_energy_is_half_qd_d_qd() {
    // Tolerance 1e-12 relative to T (a positive quadratic form: no cancellation).
    each_model(|k, _, states| {
        let mut worst = 0.0f64;
        for s in states {
            let (q, qd) = (s.q.as_slice(), s.qd.as_slice());
            let d = (k.mass_matrix)(q);
            let want = 0.5 * s.qd.dot(&(&d * &s.qd));
            let got = (k.kinetic_energy)(q, qd);
            let err = (got - want).abs() / want;
            assert!(
                err <= 1e-12,
                "{}: T = {got} != 1/2 qd^T D qd = {want} at q = {q:?}, qd = {qd:?}",
                k.module
            );
            worst = worst.max(err);
        }
        eprintln!("{:24} T vs 1/2 qd^T D qd: max rel err {worst:.3e}", k.module);
    });
}

#[test]
fn gravity_is_the_gradient_of_potential_energy() {
    // G_i vs the fourth-order central difference of V along coordinate i,
    // step h_i = 1e-4 s_i (s_i the coordinate's scale, see `ddot`):
    // truncation ~(1e-4)^4 (2 pi)^5 |V| / 30 ~ 3e-14 |V|, rounding
    // ~1.5 eps |V| / h_i, relative to |G| ~ |V| / s_i: ~3e-12 (measured
    // up to 3.8e-12). Tolerance 1e-10 relative to max(||G||, |V| / min s_i,
    // 1e-12) (inf norm).
    each_model(|k, m, states| {
        let scales = coordinate_scales(m);
        let mut worst = 0.0f64;
        for s in states {
            let g = (k.gravity)(s.q.as_slice());
            let v_at = |i: usize, t: f64| {
                let mut q = s.q.clone();
                q[i] += t;
                (k.potential_energy)(q.as_slice())
            };
            let fd = DVector::from_fn(k.n, |i, _| {
                let h = 1e-4 * scales[i];
                (v_at(i, -2.0 * h) - v_at(i, 2.0 * h) + 8.0 * (v_at(i, h) - v_at(i, -h))) / (12.0 * h)
            });
            let scale = norm_inf(&g)
                .max((k.potential_energy)(s.q.as_slice()).abs() / scales.min())
                .max(1e-12);
            let err = norm_inf(&(&g - &fd)) / scale;
            assert!(
                err <= 1e-10,
                "{}: G = {:?} vs dV/dq = {:?} (rel {err:.3e}) at q = {:?}",
                k.module,
                g.as_slice(),
                fd.as_slice(),
                s.q.as_slice()
            );
            worst = worst.max(err);
        }
        eprintln!("{:24} G vs central-difference dV/dq: max rel err {worst:.3e}", k.module);
    });
}

#[test]
fn inverse_dynamics_is_the_sum_of_the_lagrangian_terms() {
    // ID(q, qd, qdd) == D qdd + C(q, qd) qd + G + viscous qd + coulomb sign(qd),
    // with D, C, G from their own kernels and the friction coefficients from
    // the model IR (the generated docs: `tau = D qdd + C qd + G + viscous qd`).
    // Tolerance 1e-10 relative to the largest of the summed terms (inf norm).
    each_model(|k, m, states| {
        let (viscous, coulomb) = friction(m);
        let mut worst = 0.0f64;
        for s in states {
            let (q, qd) = (s.q.as_slice(), s.qd.as_slice());
            let d = (k.mass_matrix)(q);
            let terms = [
                &d * &s.qdd,
                (k.coriolis_matrix)(q, qd) * &s.qd,
                (k.gravity)(q),
                viscous.component_mul(&s.qd),
                coulomb.component_mul(&s.qd.map(sign)),
            ];
            let want = terms.iter().fold(DVector::zeros(k.n), |a, t| a + t);
            let scale = terms.iter().map(norm_inf).fold(f64::MIN_POSITIVE, f64::max);
            let got = (k.inverse_dynamics)(q, qd, s.qdd.as_slice());
            let err = norm_inf(&(&got - &want)) / scale;
            assert!(
                err <= 1e-10,
                "{}: ID = {:?} != D qdd + C qd + G + friction = {:?} (rel {err:.3e}) at q = {q:?}, qd = {qd:?}",
                k.module,
                got.as_slice(),
                want.as_slice()
            );
            worst = worst.max(err);
        }
        eprintln!(
            "{:24} ID vs D qdd + C qd + G + friction: max rel err {worst:.3e}",
            k.module
        );
    });
}
