//! Formulation choices among every candidate form, and a settable cost
//! model: the PUMA 560's Coriolis matrix reports all five of its forms,
//! and its docs name the form whose count the function states; a cost
//! model set through `codegen::Config` changes what is emitted (the
//! planar arm's gravity with `sincos` nearly free), names itself in the
//! header, and the kernels it gives compile and compute the default's
//! values, symbolically and as compiled code.

use codegen::internal::{rust, Arg, Count, Derived, Kernel, Report};
use codegen::{Config, CostModel, Limits};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn model(file: &str) -> PathBuf {
    root().join("models").join(file)
}

/// `sincos` nearly free: the staged forms, whose sines and cosines come in
/// pairs of one angle, win where the Lagrangian terms win by default.
fn cheap_sincos() -> CostModel {
    CostModel {
        sincos: 1,
        ..CostModel::default()
    }
}

fn load(file: &str) -> model_dsl::Model {
    codegen::internal::load(&model(file))
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

fn derive<'m>(m: &'m model_dsl::Model, cost: &CostModel) -> Derived<'m> {
    codegen::internal::derive_with(m, &Limits::default(), cost, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn kernel<'a>(d: &'a Derived, name: &str) -> &'a Kernel {
    d.kernels
        .iter()
        .find(|k| k.name == name)
        .unwrap_or_else(|| panic!("no kernel {name}"))
}

/// The one report of a kernel chosen as a whole.
fn whole(k: &Kernel) -> &Report {
    assert_eq!(k.forms.len(), 1, "{}", k.name);
    &k.forms[0]
}

/// The docs of the function `name` of the first precision module of a
/// generated file, each paragraph's wrapped lines joined back, the
/// paragraphs joined by a space.
fn doc_of(rust_src: &str, name: &str) -> String {
    let text = rust::unwrap_docs(rust_src);
    let lines: Vec<&str> = text.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.trim_start().starts_with(&format!("pub fn {name}(")))
        .unwrap_or_else(|| panic!("no function {name}"));
    let mut doc: Vec<&str> = lines[..at]
        .iter()
        .rev()
        .map(|l| l.trim())
        .skip_while(|l| l.starts_with("#["))
        .take_while(|l| l.starts_with("///"))
        .map(|l| l.trim_start_matches("///").trim())
        .filter(|l| !l.is_empty())
        .collect();
    doc.reverse();
    doc.join(" ")
}

#[test]
fn the_puma_coriolis_matrix_reports_all_five_forms_and_names_the_counted_one() {
    let m = load("puma560.toml");
    let d = derive(&m, &CostModel::default());
    let k = kernel(&d, "coriolis_matrix");
    let r = whole(k);
    assert_eq!(r.forms.len(), 5, "{r:#?}");
    let mut names: Vec<&str> = r.forms.iter().map(|f| f.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 5, "the five forms have five names: {names:?}");
    for f in &r.forms {
        assert!(matches!(f.count, Count::Emitted(_)), "{}: {:?}", f.name, f.count);
    }
    // the cheapest is emitted, and its count is the kernel's own
    let cost = CostModel::default();
    let least = r.forms.iter().map(|f| f.ops().unwrap().cost_with(&cost)).min();
    assert_eq!(Some(r.used().ops().unwrap().cost_with(&cost)), least);
    let used = r.used().ops().unwrap();
    assert_eq!(k.op_count(&d.cx), used, "the emitted form's count is the kernel's");
    // the sentence: the emitted form by name, every other with its count
    let sentence = r.to_string();
    assert!(
        sentence.starts_with(&format!("Computed by {} (", r.used().name)),
        "{sentence}"
    );
    for f in r.others() {
        let clause = format!("{} would take {} ops", f.name, f.ops().unwrap().total());
        assert!(sentence.contains(&clause), "`{clause}` not in `{sentence}`");
    }
    assert!(k.doc.contains(&sentence), "{:#?}", k.doc);
    // the committed crate: the function's docs name the emitted form and
    // state its count once, in the operation-count sentence
    let src = std::fs::read_to_string(root().join("generated/src/puma560.rs")).unwrap();
    let doc = doc_of(&src, "coriolis_matrix");
    assert!(doc.contains(&sentence), "`{sentence}` not in the docs:\n{doc}");
    assert!(
        doc.contains(&format!("Operation count after CSE: {} (", used.total())),
        "{doc}"
    );
    assert_eq!(doc.matches(&format!(" {} ops", used.total())).count(), 0, "{doc}");
}

/// Evaluate `k` with every array argument filled from `next` (in the order
/// of the arguments), so that two derivations of one model get the same
/// values.
fn eval_at(d: &Derived, k: &Kernel, next: &mut dyn FnMut() -> f64) -> Vec<f64> {
    let mut env = Vec::new();
    for a in &k.args {
        match a {
            Arg::Array { syms, .. } => env.extend(syms.iter().map(|&s| (s, next()))),
            Arg::Params { .. } => panic!("{}: the planar arm has no runtime parameters", k.name),
        }
    }
    k.eval(&d.cx, &|s| env.iter().find(|e| e.0 == s).map_or(f64::NAN, |e| e.1))
}

/// Uniform numbers in (-1.5, 1.5) from a fixed linear congruential start.
fn lcg(mut x: u64) -> impl FnMut() -> f64 {
    move || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3.0
    }
}

#[test]
fn a_cost_model_changes_the_emitted_forms_not_the_values() {
    let m = load("planar_2link.toml");
    let def = derive(&m, &CostModel::default());
    let cheap = derive(&m, &cheap_sincos());
    // gravity: the Lagrangian terms by default, the Newton-Euler pass when
    // a `sincos` is nearly free
    let (g0, g1) = (whole(kernel(&def, "gravity")), whole(kernel(&cheap, "gravity")));
    assert_eq!(g0.used().name, "the Lagrangian terms");
    assert_eq!(g1.used().name, "symbolic recursive Newton-Euler passes");
    assert_eq!(g1.cost, cheap_sincos());
    assert_ne!(
        kernel(&def, "gravity").op_count(&def.cx),
        kernel(&cheap, "gravity").op_count(&cheap.cx)
    );
    // every kernel computes the same values at random states
    assert_eq!(def.kernels.len(), cheap.kernels.len());
    let mut flipped = Vec::new();
    for (a, b) in def.kernels.iter().zip(&cheap.kernels) {
        assert_eq!(a.name, b.name);
        let names = |k: &Kernel| -> Vec<&str> { k.forms.iter().map(|r| r.used().name).collect() };
        if names(a) != names(b) {
            flipped.push(a.name.as_str());
        }
        for start in 1..4u64 {
            let (x, y) = (eval_at(&def, a, &mut lcg(start)), eval_at(&cheap, b, &mut lcg(start)));
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).abs() <= 1e-12 * (1.0 + u.abs()), "{}: {x:?} != {y:?}", a.name);
            }
        }
    }
    assert!(
        flipped.contains(&"gravity") && flipped.contains(&"mass_matrix"),
        "{flipped:?}"
    );
}

#[test]
fn a_cost_model_set_through_config_is_named_and_compiles_to_the_same_values() {
    let gen = |cost: Option<CostModel>, module: &str| -> String {
        let mut c = Config::new().cargo_metadata(false).module_name(module);
        if let Some(cost) = cost {
            c = c.cost_model(cost);
        }
        let files = c
            .generate(&[model("planar_2link.toml")])
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(files.len(), 1);
        files[0].contents.clone()
    };
    let default = gen(None, "default_cost");
    let explicit = gen(Some(CostModel::default()), "default_cost");
    let cheap = gen(Some(cheap_sincos()), "cheap_sincos");
    // the default, given or not, writes the same bytes and names no model
    assert_eq!(default, explicit);
    assert!(!default.contains("Cost model"), "{}", &default[..600]);
    let note = format!(
        "// Cost model: add=1, mul=1, div=4, sqrt=4, call=30, sincos=1, special=50 (the default: {}).\n",
        CostModel::default()
    );
    assert!(cheap.contains(&note), "{}", &cheap[..800]);
    let (d0, d1) = (doc_of(&default, "gravity"), doc_of(&cheap, "gravity"));
    assert!(d0.contains("Computed from the Lagrangian terms ("), "{d0}");
    assert!(
        d1.contains("Computed by symbolic recursive Newton-Euler passes ("),
        "{d1}"
    );
    // a crate holding both modules builds with warnings denied, and each
    // kernel of the cheap-sincos module computes the default's values
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cost-model-compiles");
    let _ = std::fs::remove_dir_all(dir.join("src"));
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(dir.join("src/default_cost.rs"), &default).unwrap();
    std::fs::write(dir.join("src/cheap_sincos.rs"), &cheap).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"cost_model\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n[workspace]\n\n\
             [dependencies]\nlibm = \"0.2\"\nmodelc-runtime = {{ path = {:?} }}\n",
            root().join("runtime").display().to_string()
        ),
    )
    .unwrap();
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::write(
        dir.join("src/lib.rs"),
        "pub mod default_cost {\n    include!(\"default_cost.rs\");\n}\n\
         pub mod cheap_sincos {\n    include!(\"cheap_sincos.rs\");\n}\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("src/main.rs"),
        r#"use cost_model::cheap_sincos::f64 as b;
use cost_model::default_cost::f64 as a;

fn same(what: &str, x: &[f64], y: &[f64]) {
    if x.len() != y.len() || x.iter().zip(y).any(|(u, v)| (u - v).abs() > 1e-12 * (1.0 + u.abs())) {
        eprintln!("{what}: {x:?} != {y:?}");
        std::process::exit(1);
    }
}

fn flat<const R: usize, const C: usize>(m: [[f64; C]; R]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn main() {
    // pseudo-random states from a fixed linear congruential start
    let mut x: u64 = 12345;
    let mut next = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3.0
    };
    for _ in 0..20 {
        let q = [next(), next()];
        let qd = [next(), next()];
        let v = [next(), next()];
        same("gravity", &a::gravity(&q), &b::gravity(&q));
        same("mass_matrix", &flat(a::mass_matrix(&q)), &flat(b::mass_matrix(&q)));
        same("coriolis_vector", &a::coriolis_vector(&q, &qd), &b::coriolis_vector(&q, &qd));
        same("coriolis_matrix", &flat(a::coriolis_matrix(&q, &qd)), &flat(b::coriolis_matrix(&q, &qd)));
        same("christoffel", &flat(a::christoffel(&q)), &flat(b::christoffel(&q)));
        same("inverse_dynamics", &a::inverse_dynamics(&q, &qd, &v), &b::inverse_dynamics(&q, &qd, &v));
        same("forward_dynamics", &a::forward_dynamics(&q, &qd, &v), &b::forward_dynamics(&q, &qd, &v));
        same("kinetic_energy", &[a::kinetic_energy(&q, &qd)], &[b::kinetic_energy(&q, &qd)]);
        same("potential_energy", &[a::potential_energy(&q)], &[b::potential_energy(&q)]);
        same("fk_link2", &flat(a::fk_link2(&q)), &flat(b::fk_link2(&q)));
        same("jacobian_link2", &flat(a::jacobian_link2(&q)), &flat(b::jacobian_link2(&q)));
    }
    println!("ok");
}
"#,
    )
    .unwrap();
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["run", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", root().join("target/nested/cost-model"))
        .env("RUSTFLAGS", "-D warnings")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the crate of both cost models failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "ok");
}
