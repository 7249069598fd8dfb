//! Large models are bounded: a derivation past a limit stops with an
//! error naming what it was deriving and the limit, and the symbolic forms
//! that swell are not formed (their staged equals are emitted instead,
//! with the same values).

use codegen::internal::{generate_loaded, EmitOptions, GenError, Kernel};
use codegen::Limits;
use model_dsl::Model;
use std::path::Path;
use std::time::{Duration, Instant};

/// A serial chain of `n` revolute joints with general twists and inertias.
fn chain(n: usize, dynamics: &str) -> String {
    chain_asking(n, &format!("dynamics = {dynamics}"))
}

/// [`chain`] with `outputs` as the `[outputs]` table.
fn chain_asking(n: usize, outputs: &str) -> String {
    let mut s = format!("[model]\nname = \"chain_{n}\"\ngravity = [0, 0, -9.81]\n\n[joints]\n");
    for i in 1..=n {
        s.push_str(&format!("q{i} = \"revolute\"\n"));
    }
    s.push_str("\n[[chain]]\nname = \"arm\"\nparent = \"base\"\nconvention = \"modified\"\nrows = [\n");
    for i in 1..=n {
        let (a, alpha) = if i == 1 {
            (0.0, 0.0)
        } else {
            (0.05 + 0.01 * i as f64, 1.2 + 0.1 * i as f64)
        };
        s.push_str(&format!(
            "  {{ frame = \"link{i}\", a = {a}, alpha = {alpha}, d = {}, theta = \"q{i}\" }},\n",
            0.02 * i as f64
        ));
    }
    s.push_str("]\n\n[inertia]\n");
    for i in 1..=n {
        s.push_str(&format!(
            "link{i} = {{ mass = {}, com = [0.01, -0.02, 0.03], ixx = 0.01, iyy = 0.012, izz = 0.009 }}\n",
            0.5 + 0.1 * i as f64
        ));
    }
    s.push_str(&format!("\n[outputs]\n{outputs}\n"));
    s
}

fn load(src: &str) -> Model {
    model_dsl::load_str("chain.toml", src).unwrap_or_else(|e| panic!("{e}"))
}

fn with(limits: Limits) -> EmitOptions {
    EmitOptions {
        limits,
        ..EmitOptions::default()
    }
}

#[test]
fn a_derivation_past_its_node_limit_names_the_part_and_the_cheap_outputs() {
    let m = load(&chain(8, "\"all\""));
    let limits = Limits {
        max_nodes: 20_000,
        ..Limits::default()
    };
    let e = match generate_loaded(&m, Path::new("chain.toml"), "", &with(limits)) {
        Err(e @ GenError::Derive { .. }) => e.to_string(),
        Err(e) => panic!("expected a derive error, got {e}"),
        Ok(_) => panic!("generated past the limit"),
    };
    assert!(e.starts_with("chain.toml: cannot derive: deriving "), "{e}");
    assert!(e.contains("the limit of 20000 expression nodes"), "{e}");
    assert!(
        e.contains("inverse dynamics, gravity, forward kinematics and Jacobians grow linearly"),
        "{e}"
    );
    assert!(e.contains("--max-nodes"), "{e}");
}

#[test]
fn a_derivation_past_its_time_limit_stops() {
    let m = load(&chain(6, "\"all\""));
    let limits = Limits {
        time: Some(Duration::from_nanos(1)),
        ..Limits::default()
    };
    let e = generate_loaded(&m, Path::new("chain.toml"), "", &with(limits))
        .err()
        .expect("stopped")
        .to_string();
    assert!(e.contains("the time limit of"), "{e}");
}

/// With the symbolic mass matrix over its budget, the kernels take the
/// staged forms, say so, and compute the same numbers.
#[test]
fn over_the_symbolic_budget_the_staged_forms_give_the_same_values() {
    let src = chain(5, "[\"mass_matrix\", \"inverse_dynamics\", \"gravity\", \"energy\"]");
    let m = load(&src);
    let full = codegen::internal::derive(&m).unwrap();
    let small = Limits {
        symbolic_mass_matrix_nodes: 10,
        ..Limits::default()
    };
    let lean = codegen::internal::derive_with(&m, &small, &Default::default(), &mut |_| {}).unwrap();
    let mm = lean.kernels.iter().find(|k| k.name == "mass_matrix").unwrap();
    assert!(
        mm.doc.iter().any(|d| d.contains("over its node budget")),
        "{:?}",
        mm.doc
    );
    let eval = |d: &codegen::internal::Derived, k: &Kernel, q: &[f64]| {
        let env = |s: codegen::sym::SymId| {
            let name = d.cx.sym_name(s);
            let i: usize = name
                .trim_start_matches('q')
                .trim_end_matches("_dd")
                .trim_end_matches("_d")
                .parse()
                .unwrap();
            q[i - 1]
                * if name.ends_with("_dd") {
                    -0.7
                } else if name.ends_with("_d") {
                    1.3
                } else {
                    1.0
                }
        };
        k.eval(&d.cx, &env)
    };
    let q = [0.3, -1.1, 0.7, 2.0, -0.4];
    let mut compared = 0;
    for k in &full.kernels {
        let l = lean.kernels.iter().find(|x| x.name == k.name).unwrap();
        let (a, b) = (eval(&full, k, &q), eval(&lean, l, &q));
        let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * scale, "{}: {x} vs {y}", k.name);
        }
        compared += 1;
    }
    assert_eq!(compared, 5, "mass matrix, inverse dynamics, gravity and two energies");
}

/// The Jacobian of a long chain and its numeric IK stop at a time limit of
/// one second, with the limit error, within a bounded time: every pass
/// (the expanded kinematics, the comparison of the two forms, the sharing
/// of factor and term pairs) is under the limit.
#[test]
fn a_long_chain_stops_at_its_time_limit() {
    for outputs in ["jacobian = [\"link60\"]", "ik_numeric = [\"link60\"]"] {
        let m = load(&chain_asking(60, outputs));
        let limits = Limits {
            time: Some(Duration::from_secs(1)),
            ..Limits::default()
        };
        let start = Instant::now();
        let e = match generate_loaded(&m, Path::new("chain.toml"), "", &with(limits)) {
            Err(e @ GenError::Derive { .. }) => e.to_string(),
            Err(e) => panic!("expected a derive error, got {e}"),
            // (a 60-DoF Jacobian takes seconds even in a release build)
            Ok(_) => panic!("{outputs}: finished within the 1 s limit"),
        };
        assert!(e.contains("the time limit of 1s"), "{e}");
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{outputs}: stopped after {:?}",
            start.elapsed()
        );
    }
}

/// The emitted Jacobian (the link-by-link form) grows linearly with the
/// chain (in ops; the time is not tested), and past 32 times its count the expanded form is compared by
/// its count before pair sharing, which the kernel's docs say.
#[test]
fn jacobian_ops_grow_linearly() {
    let ops = |n: usize| {
        let m = load(&chain_asking(n, &format!("jacobian = [\"link{n}\"]")));
        let d = codegen::internal::derive(&m).unwrap();
        let k = d
            .kernels
            .iter()
            .find(|k| k.name == format!("jacobian_link{n}"))
            .unwrap();
        (k.op_count(&d.cx).total(), k.doc.join(" "))
    };
    let (a, _) = ops(8);
    let (b, _) = ops(16);
    let (c, doc) = ops(24);
    // equal steps: a + b n (the first links are cheaper: their rotations
    // are partly fixed)
    let (d1, d2) = (b - a, c - b);
    assert!(d1.abs_diff(d2) <= d1 / 10, "8, 16, 24 links: {a}, {b}, {c} ops");
    assert!(doc.contains("by link-by-link products"), "{doc}");
    assert!(doc.contains("before their shared pairs are computed once"), "{doc}");
}
