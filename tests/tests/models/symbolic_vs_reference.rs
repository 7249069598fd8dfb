//! Every output of every shipped model, as derived symbolically, against
//! the independent nalgebra references of `tests/src` (which share nothing
//! with the symbolic path but the model IR), at many random states.

use super::kernel_eval::{eval, row_major};
use codegen::internal as generate;
use model_dsl::Model;
use nalgebra::{DMatrix, DVector};
use std::collections::{BTreeMap, BTreeSet};
use tests::sampling::{sample_q, Rng};
use tests::Drive;

const SAMPLES: usize = 200;

fn models() -> Vec<(std::path::PathBuf, Model)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    generate::model_files_in(&dir)
        .unwrap()
        .into_iter()
        .map(|p| {
            let m = model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
            (p, m)
        })
        .collect()
}

fn close(got: f64, want: f64, rel: f64, scale: f64) -> bool {
    (got - want).abs() <= rel * want.abs().max(scale)
}

fn assert_all_close(what: &str, got: &[f64], want: &[f64], rel: f64, scale: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w, rel, scale), "{what}[{i}]: generated {g} vs reference {w}");
    }
}

/// Within `tol` absolute, entry by entry.
fn assert_all_within(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol,
            "{what}[{i}]: generated {g} vs reference {w} (tolerance {tol:e})"
        );
    }
}

/// The kinds of output the comparison knows, by kernel name (`fk_<frame>`,
/// ..., `mass_matrix`, ...). A kernel of any other name fails the test.
const KINDS: [&str; 14] = [
    "fk_",
    "jacobian_",
    "static_force_",
    "mass_matrix",
    "gravity",
    "coriolis_vector",
    "coriolis_matrix",
    "christoffel",
    "inverse_dynamics",
    "forward_dynamics",
    "kinetic_energy",
    "potential_energy",
    "mass_coriolis_gravity",
    "mass_coriolis_matrix_gravity",
];

fn kind_of(name: &str) -> Option<&'static str> {
    KINDS
        .iter()
        .find(|k| {
            if k.ends_with('_') {
                name.starts_with(*k)
            } else {
                name == **k
            }
        })
        .copied()
}

/// The models deliberately not compared here, and where they are tested
/// instead: the rigid-body references of `tests/src` do not model soft
/// (PCC) segments (they return `RefError::Soft`); those have their own
/// references in `tests/src/soft.rs` and `tests/src/soft_actuation.rs`.
const SOFT_MODELS: [(&str, &str); 6] = [
    ("concentric_tubes", "soft_tubes.rs"),
    ("soft_cable_arm", "soft_cables.rs, soft_kinematics.rs"),
    (
        "soft_hybrid_finger",
        "soft_dynamics.rs, soft_kinematics.rs, soft_straight_dynamics.rs",
    ),
    ("soft_needle_1", "soft_kinematics.rs, soft_special.rs"),
    ("soft_needle_2", "soft_kinematics.rs"),
    ("soft_pneumatic_finger", "soft_pressure.rs, soft_straight_dynamics.rs"),
];

/// Kernels compared elsewhere: tendon kernels in `tendon_finger.rs`
/// (against the rolling-joint geometry, central differences, the power
/// balance and an SVD solve: the rigid-body references here have no
/// tendons); the derivatives of the dynamics and of the Jacobians in
/// `dynamics_derivatives.rs`, `paired_derivatives.rs` and `jacobian_rate.rs`
/// (central differences of these references); the identification kernels
/// in `regressor.rs`.
fn tendon_kernel(name: &str) -> bool {
    [
        "tendon_lengths",
        "motor_positions",
        "tendon_jacobian",
        "motor_jacobian",
        "tendon_torques",
        "inverse_dynamics_dq",
        "inverse_dynamics_dqd",
        "forward_dynamics_dq",
        "forward_dynamics_dqd",
        "inverse_dynamics_dq_dqd",
        "forward_dynamics_dq_dqd",
        "mass_matrix_inverse",
        "mass_matrix_dot",
        "regressor",
        "standard_parameters",
        "base_regressor",
        "base_parameters",
        "energy_regressor",
        "energy_base_regressor",
    ]
    .contains(&name)
        || name.starts_with("tensions_")
        || name.starts_with("jdot_")
}

#[test]
fn every_output_matches_the_independent_reference() {
    // (model, kind) -> comparisons made
    let mut checked: BTreeMap<(String, &str), usize> = BTreeMap::new();
    let mut expected: BTreeMap<(String, &str), usize> = BTreeMap::new();
    for (path, m) in models() {
        let soft = m
            .frames
            .iter()
            .any(|f| matches!(f.transform, model_dsl::Transform::Soft(_)));
        let listed = SOFT_MODELS.iter().any(|s| s.0 == m.module);
        assert_eq!(
            soft, listed,
            "{}: soft segments {soft}, listed in SOFT_MODELS {listed}",
            m.module
        );
        // models given by (or adding) energy expressions: the rigid-body
        // references know no springs or Lagrangians; `lagrangian_models.rs`
        // compares them with hand-derived equations and their DH versions
        if soft || m.energies.is_some() {
            continue;
        }
        let d = generate::derive_model(&m, &path.display().to_string()).unwrap();
        for k in d.kernels.iter().filter(|k| !tendon_kernel(&k.name)) {
            let kind = kind_of(&k.name)
                .unwrap_or_else(|| panic!("{}: kernel `{}` of a kind this test does not know", m.module, k.name));
            *expected.entry((m.module.clone(), kind)).or_default() += SAMPLES;
        }
        let n = d.low.n();
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..SAMPLES {
            let q = sample_q(&m, &mut rng);
            let qd = DVector::from_fn(n, |_, _| rng.range(-2.0, 2.0));
            let qdd = DVector::from_fn(n, |_, _| rng.range(-2.0, 2.0));
            let tau = DVector::from_fn(n, |_, _| rng.range(-1.0, 1.0));
            let w = DVector::from_fn(6, |_, _| rng.range(-5.0, 5.0));
            let args = [("q", &q), ("qd", &qd), ("qdd", &qdd), ("tau", &tau), ("wrench", &w)];
            // the differenced symbols, shared by `christoffel` and `coriolis_matrix`
            let symbols = std::cell::OnceCell::new();
            let christoffel = || symbols.get_or_init(|| tests::christoffel(&m, &q).unwrap());
            for k in d.kernels.iter().filter(|k| !tendon_kernel(&k.name)) {
                let got = eval(&d, k, &args);
                let what = format!("{} {} at q={:?}", m.module, k.name, q.as_slice());
                let frame = |prefix: &str| m.frame_by_name_ident(&k.name[prefix.len()..]);
                let kind = kind_of(&k.name).unwrap();
                match kind {
                    "fk_" => {
                        let t = tests::fk(&m, &q, frame(kind)).unwrap();
                        let want = row_major(&DMatrix::from_fn(4, 4, |r, c| t[(r, c)]));
                        assert_all_close(&what, &got, &want, 1e-12, 1.0);
                    }
                    "jacobian_" => {
                        let f = frame(kind);
                        let j = tests::geometric_jacobian(&m, &q, f).unwrap();
                        assert_all_close(&what, &got, &row_major(&j), 1e-12, 1.0);
                        // central differences of the reference fk, step 1e-6:
                        // rounding ~eps |p| / h, 4e-10 for the 1.8 m reach of
                        // planar_2link (measured 2.6e-10), truncation
                        // h^2/6 |d^3 p/dq^3| ~ 1e-13
                        let fd = tests::fd_position_jacobian(&m, &q, f).unwrap();
                        assert_all_close(
                            &format!("{what} vs finite differences"),
                            &got[..3 * n],
                            &row_major(&fd),
                            1e-8,
                            1.0,
                        );
                    }
                    "static_force_" => {
                        let j = tests::geometric_jacobian(&m, &q, frame(kind)).unwrap();
                        let want = j.transpose() * &w;
                        assert_all_close(&what, &got, want.as_slice(), 1e-12, 1.0);
                    }
                    "mass_matrix" => {
                        let want = row_major(&tests::crba(&m, &q, Drive::Included).unwrap());
                        assert_all_close(&what, &got, &want, 1e-10, 1.0);
                    }
                    "gravity" => {
                        let want = tests::gravity(&m, &q).unwrap();
                        assert_all_close(&what, &got, want.as_slice(), 1e-10, 1.0);
                    }
                    "coriolis_vector" => {
                        let want = tests::coriolis_vector(&m, &q, &qd).unwrap();
                        assert_all_close(&what, &got, want.as_slice(), 1e-10, 1.0);
                    }
                    "coriolis_matrix" => {
                        // C qd must equal the reference Coriolis vector, and C
                        // be the Christoffel contraction C_kj = sum_i c_ijk qd_i
                        let c = DMatrix::from_row_slice(n, n, &got);
                        let want = tests::coriolis_vector(&m, &q, &qd).unwrap();
                        assert_all_close(&what, (&c * &qd).as_slice(), want.as_slice(), 1e-10, 1.0);
                        let ch = christoffel();
                        let contracted =
                            DMatrix::from_fn(n, n, |k, j| (0..n).map(|i| ch[(i, j * n + k)] * qd[i]).sum());
                        // n symbols per entry, each within the tolerance, times |qd_i|
                        let tol = christoffel_tolerance(&m, &q) * qd.amax() * n as f64;
                        assert_all_within(
                            &format!("{what} vs sum_i c_ijk qd_i"),
                            &got,
                            &row_major(&contracted),
                            tol,
                        );
                    }
                    "christoffel" => {
                        let want = row_major(christoffel());
                        assert_all_within(&what, &got, &want, christoffel_tolerance(&m, &q));
                    }
                    "inverse_dynamics" => {
                        let want = tests::rnea(&m, &q, &qd, &qdd, true, Drive::Included).unwrap();
                        assert_all_close(&what, &got, want.as_slice(), 1e-10, 1.0);
                    }
                    "forward_dynamics" => {
                        let want = tests::forward_dynamics(&m, &q, &qd, &tau, Drive::Included).unwrap();
                        assert_all_close(&what, &got, want.as_slice(), 1e-9, 1.0);
                    }
                    "kinetic_energy" => {
                        // the reference counts the links only; the generated T = 1/2 qd^T D qd
                        // includes the reflected rotor inertia on D's diagonal
                        let rotor: f64 = m
                            .independent_joints()
                            .iter()
                            .enumerate()
                            .map(|(k, j)| {
                                let r = m.joints[j.0].rotor_inertia.as_ref().map_or(0.0, |e| e.eval_const(&m));
                                0.5 * r * qd[k] * qd[k]
                            })
                            .sum();
                        let want = tests::kinetic_energy(&m, &q, &qd).unwrap() + rotor;
                        assert_all_close(&what, &got, &[want], 1e-10, 1.0);
                    }
                    "potential_energy" => {
                        let want = tests::potential_energy(&m, &q).unwrap();
                        assert_all_close(&what, &got, &[want], 1e-10, 1.0);
                    }
                    "mass_coriolis_gravity" => {
                        // (D, C qd, G) one after the other, each as its own kernel above
                        let mut want = row_major(&tests::crba(&m, &q, Drive::Included).unwrap());
                        want.extend(tests::coriolis_vector(&m, &q, &qd).unwrap().iter());
                        want.extend(tests::gravity(&m, &q).unwrap().iter());
                        assert_all_close(&what, &got, &want, 1e-10, 1.0);
                    }
                    "mass_coriolis_matrix_gravity" => {
                        // (D, C, G): D and G as their own kernels above, C as
                        // `coriolis_matrix` (C qd the reference Coriolis
                        // vector, C the contraction of the symbols)
                        let mut want = row_major(&tests::crba(&m, &q, Drive::Included).unwrap());
                        let (dn, cn) = (n * n, 2 * n * n);
                        assert_all_close(&what, &got[..dn], &want, 1e-10, 1.0);
                        want = tests::gravity(&m, &q).unwrap().as_slice().to_vec();
                        assert_all_close(&what, &got[cn..], &want, 1e-10, 1.0);
                        let c = DMatrix::from_row_slice(n, n, &got[dn..cn]);
                        let cqd = tests::coriolis_vector(&m, &q, &qd).unwrap();
                        assert_all_close(&what, (&c * &qd).as_slice(), cqd.as_slice(), 1e-10, 1.0);
                        let ch = christoffel();
                        let contracted =
                            DMatrix::from_fn(n, n, |k, j| (0..n).map(|i| ch[(i, j * n + k)] * qd[i]).sum());
                        let tol = christoffel_tolerance(&m, &q) * qd.amax() * n as f64;
                        assert_all_within(
                            &format!("{what}: C vs sum_i c_ijk qd_i"),
                            &got[dn..cn],
                            &row_major(&contracted),
                            tol,
                        );
                    }
                    _ => unreachable!("{kind} is in KINDS but not compared"),
                }
                *checked.entry((m.module.clone(), kind)).or_default() += 1;
            }
        }
    }
    assert_eq!(checked, expected, "comparisons per (model, kind) vs kernels generated");
    // every kind is exercised by some model, and the models are all there
    for kind in KINDS {
        assert!(checked.keys().any(|k| k.1 == kind), "no model has a `{kind}` kernel");
    }
    let rigid: BTreeSet<&str> = checked.keys().map(|k| k.0.as_str()).collect();
    let energy_models = models().iter().filter(|(_, m)| m.energies.is_some()).count();
    assert_eq!(
        rigid.len() + SOFT_MODELS.len() + energy_models,
        models().len(),
        "rigid models compared: {rigid:?}"
    );
}

/// Absolute tolerance of the Christoffel symbols against
/// [`tests::christoffel`] (central differences of the reference CRBA):
/// [`tests::dynamics::CHRISTOFFEL_REL_ERROR`] (2e-11, from the differences'
/// truncation and rounding error) of `max |D(q)|`. Mixing up the index
/// convention (first index free instead of the last) is off by 7e-3 of
/// `max |D|` or more on every model here.
fn christoffel_tolerance(m: &Model, q: &DVector<f64>) -> f64 {
    tests::dynamics::CHRISTOFFEL_REL_ERROR * tests::crba(m, q, Drive::Excluded).unwrap().amax()
}

trait FrameByIdent {
    fn frame_by_name_ident(&self, ident: &str) -> model_dsl::FrameId;
}

impl FrameByIdent for Model {
    fn frame_by_name_ident(&self, ident: &str) -> model_dsl::FrameId {
        let i = self
            .frames
            .iter()
            .position(|f| codegen::internal::ident(&f.name) == ident)
            .unwrap_or_else(|| panic!("no frame `{ident}`"));
        model_dsl::FrameId(i)
    }
}
