//! The two symbolic routes to the joint forces agree: the recursive
//! Newton-Euler pass (`mechanics::rnea`) and the Lagrangian terms
//! `D qdd + C qd + G` (mass matrix from COM Jacobians, C qd from dD/dq).
//! They share only the frame transforms and joint motions; each is
//! evaluated through its own staged program at random states of every model
//! with inertial data in `models/`, soft ones included (their lumped masses
//! ride on virtual frames in Newton-Euler and enter the Lagrangian terms
//! through their COM Jacobians). (Both are also checked against independent
//! nalgebra references in `tests/tests/models/symbolic_vs_reference.rs` and
//! `tests/tests/soft/soft_dynamics.rs`.)

use super::dynamics::DynamicsTerms;
use super::kinematics::Kinematics;
use super::lower::Lowering;
use crate::kernel::{Kernel, Shape, Stage};
use crate::sym::{Ctx, Id, SymId};
use std::path::Path;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn staged(stages: &[Stage], exprs: &[Id]) -> Kernel {
    Kernel {
        name: "k".into(),
        summary: String::new(),
        doc: vec![],
        args: vec![],
        shape: Shape::Vector(exprs.len()),
        label: "k".into(),
        stages: stages.to_vec(),
        exprs: exprs.to_vec(),
        forms: vec![],
    }
}

/// The shipped model files, sorted.
fn model_files() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn newton_euler_equals_lagrange_on_every_model_with_mass() {
    let files = model_files();
    let mut compared = 0;
    for file in files {
        let model = model_dsl::load_file(&file).unwrap_or_else(|e| panic!("{e}"));
        let mut cx = Ctx::new();
        let low = Lowering::new(&mut cx, &model);
        let kin = Kinematics::derive(&mut cx, &low);
        let extra = super::soft_dynamics::extra_dynamics(&mut cx, &low, &kin);
        if !model.frames.iter().any(|f| f.inertia.is_some()) && extra.bodies.is_empty() {
            continue;
        }
        let limits = super::limits::Limits::default();
        let budget = super::limits::Budget::new(&limits);
        let dy = DynamicsTerms::derive(&mut cx, &low, &kin, &extra, &budget).unwrap();
        let ne = &dy.rnea;
        let n = low.n();
        let cqd = dy.lagrangian.coriolis_vector(&mut cx, &low);
        let lag_tau = dy.inverse_dynamics_lagrangian(&mut cx, &low, &cqd);
        // the Newton-Euler pass has no rotor inertia and friction: add them
        let mut ne_tau = Vec::new();
        for i in 0..n {
            let qdd = cx.sym_expr(low.qdd[i]);
            let r = cx.mul(dy.rotor[i], qdd);
            let f = dy.friction(&mut cx, &low, i);
            ne_tau.push(cx.sum(&[ne.tau.values[i], r, f]));
        }
        let lag_bias: Vec<Id> = (0..n).map(|i| cx.add(cqd[i], dy.lagrangian.gravity[i])).collect();
        let d_lag: Vec<Id> = dy
            .lagrangian
            .d
            .as_ref()
            .expect("formed")
            .iter()
            .flatten()
            .copied()
            .collect();
        let pairs = [
            ("D", staged(&ne.d.stages, &ne.d.values), staged(&[], &d_lag)),
            ("tau", staged(&ne.tau.stages, &ne_tau), staged(&[], &lag_tau)),
            ("C qd", staged(&ne.cqd.stages, &ne.cqd.values), staged(&[], &cqd)),
            (
                "C qd + G",
                staged(&ne.bias.stages, &ne.bias.values),
                staged(&[], &lag_bias),
            ),
        ];
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        for _ in 0..50 {
            let mut vals: Vec<(SymId, f64)> = Vec::new();
            for &s in &low.q {
                vals.push((s, rng.range(-3.0, 3.0)));
            }
            for &s in low.qd.iter().chain(&low.qdd) {
                vals.push((s, rng.range(-2.0, 2.0)));
            }
            // runtime parameters at their defaults
            for (p, s) in model.params.iter().zip(&low.param_syms) {
                if let Some(s) = s {
                    vals.push((*s, p.value));
                }
            }
            let env = |s: SymId| vals.iter().find(|v| v.0 == s).map(|v| v.1).unwrap_or(f64::NAN);
            for (what, a, b) in &pairs {
                let (x, y) = (a.eval(&cx, &env), b.eval(&cx, &env));
                let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for i in 0..x.len() {
                    assert!(
                        (x[i] - y[i]).abs() <= 1e-10 * scale,
                        "{}: {what}[{i}] Newton-Euler {} vs Lagrange {}",
                        model.name,
                        x[i],
                        y[i]
                    );
                }
            }
        }
        compared += 1;
    }
    assert!(compared >= 9, "only {compared} models compared");
}

/// Every equal form the Newton-Euler pass is built in (rotations factored
/// or not, `I w` bound or not, bodies grouped into their parents or not,
/// standard-DH bodies in their joints' frames or not) gives the same joint
/// forces as the form chosen, which the test above checks against the
/// Lagrangian terms; on every model with mass, at random states.
#[test]
fn every_newton_euler_form_gives_the_same_forces() {
    let files = model_files();
    let mut compared = 0;
    for file in files {
        let model = model_dsl::load_file(&file).unwrap_or_else(|e| panic!("{e}"));
        let mut cx = Ctx::new();
        let low = Lowering::new(&mut cx, &model);
        let kin = Kinematics::derive(&mut cx, &low);
        let extra = super::soft_dynamics::extra_dynamics(&mut cx, &low, &kin);
        if !model.frames.iter().any(|f| f.inertia.is_some()) && extra.bodies.is_empty() {
            continue;
        }
        let tree = super::tree::Tree::new(&mut cx, &low, &kin, &extra);
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        let forms = super::rnea::every_form(&mut cx, &low, &tree, &qd, &qdd, true, "t_");
        let kernels: Vec<Kernel> = forms.iter().map(|f| staged(&f.stages, &f.values)).collect();
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20 {
            let mut vals: Vec<(SymId, f64)> = Vec::new();
            for &s in &low.q {
                vals.push((s, rng.range(-3.0, 3.0)));
            }
            for &s in low.qd.iter().chain(&low.qdd) {
                vals.push((s, rng.range(-2.0, 2.0)));
            }
            for (p, s) in model.params.iter().zip(&low.param_syms) {
                if let Some(s) = s {
                    vals.push((*s, p.value));
                }
            }
            let env = |s: SymId| vals.iter().find(|v| v.0 == s).map(|v| v.1).unwrap_or(f64::NAN);
            let first = kernels[0].eval(&cx, &env);
            let scale = first.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (k, kern) in kernels.iter().enumerate().skip(1) {
                let x = kern.eval(&cx, &env);
                for i in 0..x.len() {
                    assert!(
                        (x[i] - first[i]).abs() <= 1e-10 * scale,
                        "{}: form {k} tau[{i}] {} vs {}",
                        model.name,
                        x[i],
                        first[i]
                    );
                }
            }
        }
        compared += 1;
    }
    assert!(compared >= 9, "only {compared} models compared");
}
