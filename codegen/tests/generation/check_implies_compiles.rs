//! Whatever `check` accepts, `generate` turns into code that compiles, and
//! computes what it should: every model of an adversarial-but-valid corpus
//! (`tests/corpus/valid/`: names like the generator's own intermediates and
//! arguments, odd frame names, unicode text, units, a model without joints)
//! is accepted by the front end, generated into one crate together with two
//! shipped models, and that crate is built with warnings denied and run: a
//! model whose joints are named like intermediates (`b0`, `d0_1`, `t1`, ...)
//! must compute exactly what the same model with plain names computes.
//! Model text in docs is inert: `cargo test --doc` runs no doctest of a
//! model's text and `cargo doc` with warnings denied passes
//! (`markdown_text.toml` holds fenced blocks, HTML, links, a bare URL).
//!
//! One nested `cargo run`, `cargo test --doc` and `cargo doc` of a small
//! crate that depends on `libm` only (a few seconds each warm; its target
//! directory is under the workspace's `target/`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/valid");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn the_corpus_passes_check() {
    let files = corpus();
    assert!(files.len() >= 6, "{files:?}");
    for f in &files {
        model_dsl::load_file(f).unwrap_or_else(|e| panic!("{}: check rejects it:\n{e}", f.display()));
    }
}

#[test]
fn accepted_models_generate_code_that_compiles_and_agrees() {
    let mut models = corpus();
    models.push(root().join("models/planar_2link.toml"));
    models.push(root().join("models/soft_needle_1.toml"));
    let files = codegen::internal::generate_crate(&models).unwrap_or_else(|e| {
        let msgs: Vec<String> = e.iter().map(|e| e.to_string()).collect();
        panic!("generate refused models that check accepts:\n{}", msgs.join("\n"))
    });
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("check-implies-compiles");
    let _ = std::fs::remove_dir_all(dir.join("src"));
    std::fs::create_dir_all(dir.join("src")).unwrap();
    for f in &files {
        let p = dir.join(&f.path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, &f.contents).unwrap();
    }
    // the generated numeric IK (`ik_numeric`) calls modelc-runtime's solver
    let runtime = root().join("runtime");
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"corpus\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n[workspace]\n\n\
             [dependencies]\nlibm = \"0.2\"\nmodelc-runtime = {{ path = {:?} }}\n",
            runtime.display().to_string()
        ),
    )
    .unwrap();
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    // the two namings of one model must agree to the last bit: the same
    // operations in the same order, only the identifiers differ
    std::fs::write(
        dir.join("src/main.rs"),
        r#"use corpus::{names_like_intermediates as a, same_as_names_like_intermediates as b};

fn same<const N: usize>(what: &str, x: [f64; N], y: [f64; N]) {
    if x.iter().zip(&y).any(|(u, v)| u.to_bits() != v.to_bits()) {
        eprintln!("{what}: {x:?} != {y:?}");
        std::process::exit(1);
    }
}

fn main() {
    let (pa, pb) = (a::f64::Params::default(), b::f64::Params::default());
    for k in 0..20 {
        let t = k as f64 * 0.37;
        let q = [0.3 + t.sin(), -1.1 + 0.5 * t.cos(), 0.7 - 0.2 * t];
        let qd = [0.4 * t.cos(), -0.3, 1.0 + 0.1 * t];
        let tau = [1.5, -0.7 * t.sin(), 0.2];
        same("forward_dynamics", a::f64::forward_dynamics(&q, &qd, &tau, &pa), b::f64::forward_dynamics(&q, &qd, &tau, &pb));
        same("inverse_dynamics", a::f64::inverse_dynamics(&q, &qd, &tau, &pa), b::f64::inverse_dynamics(&q, &qd, &tau, &pb));
        same("coriolis_vector", a::f64::coriolis_vector(&q, &qd, &pa), b::f64::coriolis_vector(&q, &qd, &pb));
        same("gravity", a::f64::gravity(&q, &pa), b::f64::gravity(&q, &pb));
        let w = [1.0, -2.0, 0.5, 0.1, 0.2, -0.3];
        same("static_force", a::f64::static_force_tip(&q, &w, &pa), b::f64::static_force_tip(&q, &w, &pb));
        let (ma, mb) = (a::f64::mass_matrix(&q, &pa), b::f64::mass_matrix(&q, &pb));
        for r in 0..3 {
            same("mass_matrix", ma[r], mb[r]);
        }
    }
    // the coordinates' names as the URDF and the model file write them
    assert_eq!(
        corpus::urdf_ros_names::f64::JOINT_NAMES,
        ["joint_0.0", "joint_1.0", "arm/joint.2", "2nd wrist \"roll\" \\ 4"]
    );
    assert_eq!(corpus::nasty_names::f64::JOINT_NAMES, ["type_", "fn_", "x__y_", "_z"]);
    println!("ok");
}
"#,
    )
    .unwrap();
    let target = root().join("target/nested/check-implies-compiles");
    // one nested cargo in the corpus crate, with its own target folder
    let cargo = |args: &[&str], flags: (&str, &str)| {
        Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
            .args(args)
            .current_dir(&dir)
            .env("CARGO_TARGET_DIR", &target)
            .env(flags.0, flags.1)
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .output()
            .unwrap()
    };
    let out = cargo(&["run", "--quiet"], ("RUSTFLAGS", "-D warnings"));
    assert!(
        out.status.success(),
        "the generated crate of accepted models failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "ok");
    // model text in docs is inert: no doctest runs (a fenced block in a
    // `doc` would panic), and rustdoc with warnings denied finds no HTML,
    // broken link or bare URL of a model's text
    let doc = cargo(&["test", "--doc", "--quiet"], ("RUSTDOCFLAGS", "-D warnings"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&doc.stdout),
        String::from_utf8_lossy(&doc.stderr)
    );
    assert!(doc.status.success(), "doctests of the generated crate failed:\n{text}");
    assert!(
        !text.contains("a doctest ran") && !text.contains("so did this one"),
        "a doctest ran:\n{text}"
    );
    let doc = cargo(
        &["doc", "--no-deps", "--lib", "--quiet"],
        ("RUSTDOCFLAGS", "-D warnings"),
    );
    assert!(
        doc.status.success(),
        "rustdoc with warnings denied failed on the generated crate:\n{}",
        String::from_utf8_lossy(&doc.stderr)
    );
}

/// Model text reaches the docs escaped: the fenced block, the HTML and the
/// links of `markdown_text.toml` are there as literal text.
#[test]
fn model_text_is_escaped_markdown_in_docs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/valid/markdown_text.toml");
    let src = std::fs::read_to_string(&path).unwrap();
    let out = codegen::internal::generate_model(&path, &src).unwrap_or_else(|e| panic!("{e}"));
    // the docs are wrapped: a phrase is on one line of them or of their
    // paragraphs joined back (a line of model text stays a line of its own)
    let docs = codegen::internal::rust::unwrap_docs(&out.rust);
    for want in [
        r#"(m). \`\`\`rust"#,
        r#"/// \`\`\`"#,
        r#"/// \~\~\~"#,
        r#"\<div\>\[broken\] link\</div\> \<script\>x\</script\> \| a \| b \|"#,
        "/// indented code",
        r#"/// \# heading"#,
        r#"/// \- list item"#,
        r#"/// 1\. ordered"#,
        r#"\<https\://example.com\> \[\`Params\`\] \*bold\*"#,
        r#"\_mass\_ (kg). \_mass\_ of the \`link\`"#,
    ] {
        assert!(
            out.rust.contains(want) || docs.contains(want),
            "`{want}` not in\n{}",
            out.rust
        );
    }
    assert!(!out.rust.contains("/// ```"), "{}", out.rust);
    let files = codegen::internal::generate_crate(&[path]).unwrap_or_else(|e| panic!("{}", e[0]));
    let lib = files.iter().find(|f| f.path.ends_with("lib.rs")).unwrap();
    assert!(
        lib.contents
            .contains(r#"Text with \\`code\\`, \\<script\\>alert(1)\\</script\\>"#),
        "{}",
        lib.contents
    );
}
