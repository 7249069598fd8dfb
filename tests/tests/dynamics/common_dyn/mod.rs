//! Shared helpers of the dynamics integration tests (`dynamics_structure`,
//! `dynamics_physics`, `pcc_rigid_links`): the compiled `generated` f64
//! kernels behind one slice-based interface, the model IR, and a seeded RNG.

#![allow(dead_code)]

use model_dsl::Model;
use nalgebra::{DMatrix, DVector};
use std::path::{Path, PathBuf};
pub use tests::sampling::{sample_q, Rng};

/// `(q, qd, qdd or tau) -> tau or qdd`.
pub type Dynamics3 = fn(&[f64], &[f64], &[f64]) -> DVector<f64>;

/// The compiled f64 dynamics kernels of one generated model, taking and
/// returning nalgebra values (the arrays are converted at the boundary).
pub struct Dyn {
    pub module: &'static str,
    pub n: usize,
    pub mass_matrix: fn(&[f64]) -> DMatrix<f64>,
    pub gravity: fn(&[f64]) -> DVector<f64>,
    pub coriolis_vector: fn(&[f64], &[f64]) -> DVector<f64>,
    pub coriolis_matrix: fn(&[f64], &[f64]) -> DMatrix<f64>,
    pub inverse_dynamics: Dynamics3,
    pub forward_dynamics: Dynamics3,
    pub kinetic_energy: fn(&[f64], &[f64]) -> f64,
    pub potential_energy: fn(&[f64]) -> f64,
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
        fn vec(v: [f64; N]) -> DVector<f64> {
            DVector::from_column_slice(&v)
        }
        Dyn {
            module: stringify!($m),
            n: N,
            mass_matrix: |q| mat(k::mass_matrix(&a(q))),
            gravity: |q| vec(k::gravity(&a(q))),
            coriolis_vector: |q, qd| vec(k::coriolis_vector(&a(q), &a(qd))),
            coriolis_matrix: |q, qd| mat(k::coriolis_matrix(&a(q), &a(qd))),
            inverse_dynamics: |q, qd, qdd| vec(k::inverse_dynamics(&a(q), &a(qd), &a(qdd))),
            forward_dynamics: |q, qd, tau| vec(k::forward_dynamics(&a(q), &a(qd), &a(tau))),
            kinetic_energy: |q, qd| k::kinetic_energy(&a(q), &a(qd)),
            potential_energy: |q| k::potential_energy(&a(q)),
        }
    }};
}

/// [`kernels!`] for a model with runtime parameters: its kernels take
/// `&Params`, evaluated here at `Params::default()` (the model file's
/// values, which the IR of [`model`] holds too).
macro_rules! kernels_with_params {
    ($m:ident) => {{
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
        fn p() -> k::Params {
            k::Params::default()
        }
        Dyn {
            module: stringify!($m),
            n: N,
            mass_matrix: |q| mat(k::mass_matrix(&a(q), &p())),
            gravity: |q| vec(k::gravity(&a(q), &p())),
            coriolis_vector: |q, qd| vec(k::coriolis_vector(&a(q), &a(qd), &p())),
            coriolis_matrix: |q, qd| mat(k::coriolis_matrix(&a(q), &a(qd), &p())),
            inverse_dynamics: |q, qd, qdd| vec(k::inverse_dynamics(&a(q), &a(qd), &a(qdd), &p())),
            forward_dynamics: |q, qd, tau| vec(k::forward_dynamics(&a(q), &a(qd), &a(tau), &p())),
            kinetic_energy: |q, qd| k::kinetic_energy(&a(q), &a(qd), &p()),
            potential_energy: |q| k::potential_energy(&a(q), &p()),
        }
    }};
}

/// Every generated model with dynamics outputs. [`all_dynamics_models_listed`]
/// fails when `models/` has one that is missing here.
pub fn all() -> Vec<Dyn> {
    vec![
        kernels!(barrett_bh282),
        kernels!(barrett_bh282_actuated),
        kernels!(barrett_bh282_motors),
        kernels_with_params!(barrett_bh282_motors_broken),
        kernels_with_params!(barrett_bh282_motors_mixed),
        kernels!(chain7),
        kernels!(double_pendulum),
        kernels!(pcc_rigid_links),
        kernels!(planar_2link),
        kernels!(planar_2link_energies),
        kernels!(planar_3link),
        kernels!(puma560),
        kernels!(soft_hybrid_finger),
        kernels!(soft_pneumatic_finger),
        kernels!(tendon_finger),
        // added after the others: several tests draw the states of all
        // models from one RNG in this order, so a model appended here
        // leaves the states of the others as they were
        kernels!(barrett_finger),
    ]
}

pub fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// The model IR of a generated module (`models/<module>.toml`).
pub fn model(module: &str) -> Model {
    let p = models_dir().join(format!("{module}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Whether a model asks for the whole set of dynamics kernels used here.
pub fn has_dynamics(m: &Model) -> bool {
    let o = &m.outputs;
    use model_dsl::Dynamics as D;
    [
        D::MassMatrix,
        D::Coriolis,
        D::Gravity,
        D::InverseDynamics,
        D::ForwardDynamics,
        D::Energy,
    ]
    .into_iter()
    .all(|d| o.asks(d))
}

/// The modules of `models/*.toml` with dynamics outputs, sorted.
pub fn dynamics_modules_in_models_dir() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(models_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| {
            let m = model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            // energy models with inputs (`forward_dynamics(q, qd, u)`) or a
            // Rayleigh dissipation (not a joint coefficient the friction
            // helpers read) are checked in lagrangian_models.rs
            let own = m
                .energies
                .as_ref()
                .is_some_and(|e| e.inputs.is_some() || e.dissipation.is_some());
            (has_dynamics(&m) && !own).then(|| m.module.clone())
        })
        .collect();
    v.sort();
    v
}

/// The natural scale of each independent coordinate: its limit range
/// `hi - lo`, or 6 (rad or m, the range `sample_q` draws from) without
/// limits. Velocities, accelerations and finite-difference steps are sized
/// by it, so that a coordinate with a range of millimetres (a soft
/// segment's `dx`) is not driven across its range in a millisecond.
pub fn coordinate_scales(m: &Model) -> DVector<f64> {
    let ind = m.independent_joints();
    DVector::from_iterator(
        ind.len(),
        ind.iter().map(|j| match m.joints[j.0].limits {
            Some((lo, hi)) if hi > lo => hi - lo,
            _ => 6.0,
        }),
    )
}

/// Viscous and Coulomb coefficients of the independent joints, from the IR
/// (0 where the model gives none). A soft segment's `damping` is a viscous
/// coefficient on its deformation coordinates (`kappa` and `arc_length`, or
/// `dx`, `dy`, `dl`; not `phi`), as `codegen/src/mechanics/soft.rs`
/// documents it.
pub fn friction(m: &Model) -> (DVector<f64>, DVector<f64>) {
    use model_dsl::{SoftParametrisation, Transform};
    let ind = m.independent_joints();
    let coef = |e: &Option<model_dsl::Expr>| e.as_ref().map_or(0.0, |e| e.eval_const(m));
    let mut viscous = DVector::from_iterator(ind.len(), ind.iter().map(|j| coef(&m.joints[j.0].viscous)));
    for f in &m.frames {
        if let Transform::Soft(seg) = &f.transform {
            let c = coef(&seg.damping);
            let coords = match &seg.parametrisation {
                SoftParametrisation::KappaPhiL { kappa, length, .. } => vec![Some(*kappa), *length],
                SoftParametrisation::Delta { dx, dy, dl, .. } => vec![Some(*dx), Some(*dy), *dl],
                SoftParametrisation::ConcentricTubes { length, .. } => vec![*length],
            };
            for j in coords.into_iter().flatten() {
                if let Some(k) = ind.iter().position(|&i| i == j) {
                    viscous[k] += c;
                }
            }
        }
    }
    let coulomb = DVector::from_iterator(ind.len(), ind.iter().map(|j| coef(&m.joints[j.0].coulomb)));
    (viscous, coulomb)
}

/// Largest absolute entry.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

pub fn norm_inf(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}
