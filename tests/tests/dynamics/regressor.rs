//! The generated identification kernels of the PUMA 560 and the Barrett
//! hand (`regressor`,
//! `standard_parameters`, `base_regressor`, `base_parameters`,
//! `energy_regressor`, `energy_base_regressor`):
//!
//! * `Y pi = tau` with the model's own parameters, against the generated
//!   inverse dynamics, to 1e-12 of the torque scale (both are the same
//!   arithmetic reordered: a few hundred operations of rounding);
//! * `Y` itself against an independent regressor built from the nalgebra
//!   RNEA (`tests/src/dynamics`): inverse dynamics is linear in the
//!   parameters, so column `j` is `(tau(pi0 + e_j) - tau(pi0 - e_j)) / 2`
//!   at any `pi0` (here unit masses and inertias, which keeps every
//!   perturbed body well defined), exact up to rounding: 1e-9;
//! * `Y_b base_parameters(pi) = tau` to 1e-10 (the regrouping coefficients
//!   come from a floating-point QR factorisation);
//! * the base regressor stacked at 40 random states has full column rank,
//!   and the number of base parameters equals the numerical rank (SVD,
//!   relative threshold 1e-9) of the independent regressor stacked the same
//!   way;
//! * the energy regressor `Y_e(q, qd)`: `Y_e pi = T + V` against the
//!   independent energies, column by column, and in the base parameters.

use model_dsl::{Expr, Model};
use nalgebra::{DMatrix, DVector};
use std::path::Path;
use tests::dynamics::{rnea, Drive};
use tests::sampling::{sample_q, Rng};

fn load(name: &str) -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The model with standard parameters `pi` (the generated order: per body
/// `m, m c, I_o` (upper triangle, row by row), then per joint its non-zero
/// drive coefficients: rotor inertia, viscous, Coulomb).
fn with_parameters(m: &Model, pi: &[f64]) -> Model {
    let mut out = m.clone();
    let mut j = 0;
    for f in out.frames.iter_mut() {
        let Some(inertia) = f.inertia.as_mut() else { continue };
        let p = &pi[j..j + 10];
        j += 10;
        let mass = p[0];
        let c = [p[1] / mass, p[2] / mass, p[3] / mass];
        let io = [[p[4], p[5], p[6]], [p[5], p[7], p[8]], [p[6], p[8], p[9]]];
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        inertia.mass = Expr::num(mass);
        for r in 0..3 {
            inertia.com[r] = Expr::num(c[r]);
            for s in 0..3 {
                let par = if r == s { cc - c[r] * c[s] } else { -c[r] * c[s] };
                inertia.inertia[r][s] = Expr::num(io[r][s] - mass * par);
            }
        }
    }
    for joint in out.joints.iter_mut() {
        for field in [&mut joint.rotor_inertia, &mut joint.viscous, &mut joint.coulomb] {
            if field.as_ref().is_some_and(|e| e.eval_const(m) != 0.0) {
                *field = Some(Expr::num(pi[j]));
                j += 1;
            }
        }
    }
    assert_eq!(j, pi.len(), "parameter count");
    out
}

/// The regressor from the nalgebra RNEA, by linearity around `pi0`.
fn reference_regressor(m: &Model, np: usize, q: &DVector<f64>, qd: &DVector<f64>, qdd: &DVector<f64>) -> DMatrix<f64> {
    let pi0 = unit_parameters(m, np);
    let mut y = DMatrix::zeros(q.len(), np);
    for j in 0..np {
        let (mut plus, mut minus) = (pi0.clone(), pi0.clone());
        plus[j] += 0.5;
        minus[j] -= 0.5;
        let tp = rnea(&with_parameters(m, &plus), q, qd, qdd, true, Drive::Included).unwrap();
        let tm = rnea(&with_parameters(m, &minus), q, qd, qdd, true, Drive::Included).unwrap();
        y.set_column(j, &(tp - tm));
    }
    y
}

/// Unit masses and principal inertias, everything else zero: every body
/// stays well defined when one parameter moves by 1/2.
fn unit_parameters(m: &Model, np: usize) -> Vec<f64> {
    let mut pi0 = vec![0.0; np];
    let bodies = m.frames.iter().filter(|f| f.inertia.is_some()).count();
    for b in 0..bodies {
        pi0[10 * b] = 1.0;
        for d in [4, 7, 9] {
            pi0[10 * b + d] = 1.0;
        }
    }
    pi0
}

fn state(m: &Model, rng: &mut Rng) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let n = m.independent_joints().len();
    (sample_q(m, rng), rng.vector(n, -1.5, 1.5), rng.vector(n, -3.0, 3.0))
}

fn mat<const R: usize, const C: usize>(a: [[f64; C]; R]) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |r, c| a[r][c])
}

/// `T + V` from the independent reference (`tests/src/dynamics/energy.rs`:
/// centre-of-mass Jacobians and positions, not the mass matrix), plus the
/// rotors' `1/2 J qd^2`, which that reference leaves to the drive terms.
fn reference_energy(m: &Model, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let t = tests::dynamics::kinetic_energy(m, q, qd).unwrap();
    let v = tests::dynamics::potential_energy(m, q).unwrap();
    let rotor: f64 = m
        .independent_joints()
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let jm = m.joints[j.0].rotor_inertia.as_ref().map_or(0.0, |e| e.eval_const(m));
            0.5 * jm * qd[k] * qd[k]
        })
        .sum();
    t + v + rotor
}

/// The tests of one model's generated identification kernels.
macro_rules! identification_tests {
    ($model:ident, $n:literal) => {
        mod $model {
            use super::*;
            use generated::$model::f64 as k;

            const MODEL: &str = stringify!($model);
            const N: usize = $n;

            fn arr(v: &DVector<f64>) -> [f64; N] {
                v.as_slice().try_into().unwrap()
            }

        #[test]
        fn regressor_times_the_standard_parameters_is_inverse_dynamics() {
            let m = load(MODEL);
            let pi = DVector::from_column_slice(&k::standard_parameters());
            let mut rng = Rng::new(0x1D);
            for _ in 0..30 {
                let (q, qd, qdd) = state(&m, &mut rng);
                let y = mat(k::regressor(&arr(&q), &arr(&qd), &arr(&qdd)));
                let tau = DVector::from_column_slice(&k::inverse_dynamics(&arr(&q), &arr(&qd), &arr(&qdd)));
                let scale = tau.amax().max(1.0);
                let e = (&y * &pi - &tau).amax() / scale;
                assert!(e < 1e-12, "Y pi - tau: {e:.2e} of {scale:.1}");
                let yb = mat(k::base_regressor(&arr(&q), &arr(&qd), &arr(&qdd)));
                let pib = DVector::from_column_slice(&k::base_parameters(&k::standard_parameters()));
                let eb = (&yb * &pib - &tau).amax() / scale;
                assert!(eb < 1e-10, "Y_b pi_b - tau: {eb:.2e}");
            }
        }

        #[test]
        fn regressor_matches_an_independent_regressor_and_the_base_count_its_rank() {
            let m = load(MODEL);
            let np = k::standard_parameters().len();
            let nb = k::base_parameters(&k::standard_parameters()).len();
            let mut rng = Rng::new(0x2D);
            let states = 40;
            let n = N;
            let mut w_ref = DMatrix::zeros(states * N, np);
            let mut w_base = DMatrix::zeros(states * N, nb);
            for s in 0..states {
                let (q, qd, qdd) = state(&m, &mut rng);
                let y = mat(k::regressor(&arr(&q), &arr(&qd), &arr(&qdd)));
                let r = reference_regressor(&m, np, &q, &qd, &qdd);
                let scale = r.amax().max(1.0);
                let e = (&y - &r).amax() / scale;
                assert!(e < 1e-9, "regressor against the RNEA regressor: {e:.2e}");
                w_ref.rows_mut(s * n, n).copy_from(&r);
                w_base
                    .rows_mut(s * n, n)
                    .copy_from(&mat(k::base_regressor(&arr(&q), &arr(&qd), &arr(&qdd))));
            }
            let sv = w_ref.singular_values();
            let rank = sv.iter().filter(|&&x| x > 1e-9 * sv.max()).count();
            let svb = w_base.singular_values();
            let cond = svb.max() / svb.min();
            println!(
                "{MODEL}: {np} standard parameters, {nb} base (independent rank {rank}), base regressor condition {cond:.1e}"
            );
            assert_eq!(nb, rank, "base parameter count against the independent rank");
            assert!(
                cond < 1e9,
                "base regressor not of full column rank: condition {cond:.1e}"
            );
        }

        /// The energy regressor: `Y_e pi = T + V` with the model's parameters; each
        /// column against the reference energy by linearity around `pi0` (as for
        /// `Y`; exact up to rounding, 1e-9); energy differences between states
        /// from the base columns and the base parameters, to 1e-10 (the
        /// regrouping's floating-point coefficients; the constant `H_0` cancels).
        #[test]
        fn energy_regressor_gives_the_energy_and_matches_an_independent_one() {
            let m = load(MODEL);
            let pi = k::standard_parameters();
            let np = pi.len();
            let pib = k::base_parameters(&pi);
            let pi0 = unit_parameters(&m, np);
            let mut rng = Rng::new(0x3D);
            let mut prev: Option<(f64, f64)> = None;
            for _ in 0..20 {
                let (q, qd, _) = state(&m, &mut rng);
                let ye = k::energy_regressor(&arr(&q), &arr(&qd))[0];
                let h: f64 = ye.iter().zip(&pi).map(|(a, b)| a * b).sum();
                let want = reference_energy(&m, &q, &qd);
                let scale = want.abs().max(1.0);
                assert!((h - want).abs() < 1e-12 * scale, "Y_e pi = {h}, T + V = {want}");
                for j in 0..np {
                    let (mut plus, mut minus) = (pi0.clone(), pi0.clone());
                    plus[j] += 0.5;
                    minus[j] -= 0.5;
                    let col = reference_energy(&with_parameters(&m, &plus), &q, &qd)
                        - reference_energy(&with_parameters(&m, &minus), &q, &qd);
                    assert!(
                        (ye[j] - col).abs() < 1e-9 * col.abs().max(1.0),
                        "column {j}: {} against {col}",
                        ye[j]
                    );
                }
                let yeb = k::energy_base_regressor(&arr(&q), &arr(&qd))[0];
                let hb: f64 = yeb.iter().zip(&pib).map(|(a, b)| a * b).sum();
                if let Some((h0, hb0)) = prev {
                    let (d, db) = (h - h0, hb - hb0);
                    assert!(
                        (d - db).abs() < 1e-10 * scale,
                        "energy difference {d} against {db} from the base columns"
                    );
                }
                prev = Some((h, hb));
            }
        }
        }
    };
}

identification_tests!(puma560, 6);
identification_tests!(barrett_bh282, 7);
