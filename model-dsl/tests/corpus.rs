//! The diagnostics corpus: every file in `tests/corpus/` is a small model
//! that must be rejected, and its rendered diagnostics are snapshotted
//! (`snapshots/corpus__<file stem>.snap`). Files in `tests/corpus/accepted/`
//! look odd but must load. Inputs that cannot be committed as plain text
//! (invalid UTF-8, a byte-order mark, a FIFO, a huge expression) are made
//! by the tests below.
//!
//! Every rejection is located: each error has a span, and the rendered
//! report names `file:line:col` for it.

use model_dsl::{load_bytes, load_file, load_str, Diagnostics};
use std::path::{Path, PathBuf};

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// Every error carries a span and is reported at its `file:line:col`.
fn assert_located(file: &str, e: &Diagnostics) {
    assert!(e.count >= 1 && e.count == e.items.len(), "{}", e.rendered);
    for d in &e.items {
        assert!(d.span.is_some(), "`{}` has no position:\n{}", d.message, e.rendered);
        let at = format!("{file}:{}:{}", d.line, d.column);
        assert!(e.rendered.contains(&at), "`{at}` not in\n{}", e.rendered);
        assert!(!d.message.contains('\n'), "multi-line message `{}`", d.message);
    }
    assert!(!e.rendered.contains('\u{1b}'), "no colour codes");
    for internal in ["Raw", "struct", "$__toml", "Checked", "Spanned", "enum "] {
        assert!(
            !e.rendered.contains(internal),
            "internal name `{internal}` in\n{}",
            e.rendered
        );
    }
}

#[test]
fn corpus_files_are_rejected_with_located_diagnostics() {
    let all = files("tests/corpus");
    assert!(all.len() >= 30, "found only {} corpus files", all.len());
    for path in all {
        // Relative to the crate root (the tests' working directory), so
        // snapshots do not depend on where the repository is.
        let shown = path.display().to_string();
        let e = match load_file(&path) {
            Ok(_) => panic!("{shown} loaded, expected errors"),
            Err(e) => e,
        };
        assert_located(&shown, &e);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(stem, e.rendered);
    }
}

#[test]
fn accepted_corpus_files_load() {
    let all = files("tests/corpus/accepted");
    assert!(!all.is_empty());
    for path in all {
        if let Err(e) = load_file(&path) {
            panic!("{} does not load:\n{}", path.display(), e.rendered);
        }
    }
}

#[test]
fn adversarial_but_valid_names() {
    let m = load_file(Path::new("tests/corpus/accepted/adversarial_names.toml")).unwrap();
    assert_eq!(m.module, "barrett_hand_bh_282");
    let frames: Vec<&str> = m.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(frames, ["Joint-1", "link.2", "Glied α", "2nd tip"]);
    let idents: Vec<String> = frames.iter().map(|f| model_dsl::names::ident(f)).collect();
    assert_eq!(idents, ["joint_1", "link_2", "glied_u3b1", "q2nd_tip"]);
    assert!(m.description.contains("机器人手, 🤖"));
    assert!(m.description.contains("\n\tTabs"));
    assert!(m.params.iter().any(|p| p.name == "type_" && p.doc.contains("Länge")));
}

#[test]
fn compound_units_are_scaled_to_si() {
    let m = load_file(Path::new("tests/corpus/accepted/compound_units.toml")).unwrap();
    let g: Vec<f64> = m.gravity.iter().map(|e| e.eval_const(&m)).collect();
    assert_eq!(g, [0.0, 0.0, -9.81]);
    let p = |n: &str| m.params.iter().find(|p| p.name == n).unwrap().value;
    assert!((p("k") - 0.5e-3 * 180.0 / std::f64::consts::PI).abs() < 1e-15);
    assert_eq!(p("c"), 2.0);
    assert_eq!(p("E"), 1.5e9);
    let j = &m.joints[0];
    let v = |e: &Option<model_dsl::Expr>| e.as_ref().unwrap().eval_const(&m);
    assert_eq!(v(&j.coulomb), 50.0 * 1e-3);
    assert_eq!(v(&j.rotor_inertia), 3.0 * 1e-7);
    let inertia = m.frames[0].inertia.as_ref().unwrap();
    assert_eq!(inertia.mass.eval_const(&m), 0.25);
    assert_eq!(inertia.inertia[0][0].eval_const(&m), 120.0 * 1e-6);
    assert_eq!(inertia.inertia[2][2].eval_const(&m), 1200.0 * 1e-7);
    // A huge or tiny but finite axis is a direction like any other.
    match &m.frames[0].transform {
        model_dsl::Transform::Pose {
            rotation: model_dsl::Rotation::AxisAngle { axis, .. },
            ..
        } => {
            let h = std::f64::consts::FRAC_1_SQRT_2;
            assert!(
                (axis[0] - h).abs() < 1e-15 && (axis[1] - h).abs() < 1e-15 && axis[2] == 0.0,
                "{axis:?}"
            );
        }
        t => panic!("{t:?}"),
    }
    match &m.frames[1].transform {
        model_dsl::Transform::Pose {
            rotation: model_dsl::Rotation::AxisAngle { axis, .. },
            ..
        } => assert_eq!(*axis, [1.0, 0.0, 0.0]),
        t => panic!("{t:?}"),
    }
}

#[test]
fn description_line_endings_are_normalised() {
    let src = "[model]\nname = \"a\"\ndescription = \"one\\r\\ntwo\\r\\n\\tthree\"\n\n[[frame]]\nname = \"f\"\nparent = \"base\"\n";
    let m = load_str("a.toml", src).unwrap();
    assert_eq!(m.description, "one\ntwo\n\tthree");
}

fn snapshot_rejection(name: &str, file: &str, e: Result<model_dsl::Model, Diagnostics>) {
    let e = match e {
        Ok(_) => panic!("{name}: loaded, expected errors"),
        Err(e) => e,
    };
    assert_located(file, &e);
    insta::assert_snapshot!(name, e.rendered);
}

#[test]
fn invalid_utf8_is_a_located_diagnostic() {
    let mut bytes = b"[model]\nname = \"arm\"\ndescription = \"caf".to_vec();
    bytes.extend([0xE9, b'"', b'\n']); // Latin-1 e-acute
    bytes.extend(b"\n[[frame]]\nname = \"f\"\nparent = \"base\"\n");
    let e = load_bytes("latin1.toml", &bytes);
    let d = &e.as_ref().unwrap_err().items[0];
    assert_eq!((d.line, d.column), (3, 19));
    assert_eq!(d.span, Some(39..40));
    snapshot_rejection("generated_invalid_utf8", "latin1.toml", e);
}

#[test]
fn invalid_utf8_file_on_disk() {
    let dir = std::env::temp_dir().join(format!("model-dsl-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, b"[model]\nname = \"\xff\"\n").unwrap();
    let e = load_file(&path).unwrap_err();
    assert_located(&path.display().to_string(), &e);
    assert!(e.rendered.contains("not valid UTF-8"), "{}", e.rendered);
    assert!(model_dsl::read_model_file(&path).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn byte_order_mark_does_not_shift_columns() {
    let src = "\u{feff}[model]\nname = \"arm\"\nunits = { length = \"inch\" }\n\n[[frame]]\nname = \"f\"\nparent = \"base\"\n";
    let e = load_str("bom.toml", src).unwrap_err();
    let d = &e.items[0];
    assert_eq!((d.line, d.column), (3, 20));
    // The span indexes the text as given (BOM included).
    assert_eq!(&src[d.span.clone().unwrap()], "\"inch\"");
    // And a BOM before the first key is no error at all.
    assert!(load_str(
        "bom.toml",
        "\u{feff}[model]\nname = \"a\"\n[[frame]]\nname = \"f\"\nparent = \"base\"\n"
    )
    .is_ok());
    let first_line = "\u{feff}modle = 1\n";
    let e = load_str("bom.toml", first_line).unwrap_err();
    assert_eq!((e.items[0].line, e.items[0].column), (1, 1));
    snapshot_rejection("generated_byte_order_mark", "bom.toml", load_str("bom.toml", src));
}

#[test]
fn huge_expression_is_excerpted() {
    let terms = vec!["1 mm"; 100_000].join(" + ");
    let src = format!(
        "[model]\nname = \"arm\"\n\n[[frame]]\nname = \"f\"\nparent = \"base\"\ntranslation = [\"{terms}\", 0, 0]\n"
    );
    let e = load_str("huge.toml", &src).unwrap_err();
    assert!(e.rendered.len() < 2_000, "{} bytes of report", e.rendered.len());
    assert!(e.rendered.contains("..."), "{}", e.rendered);
    snapshot_rejection("generated_huge_expression", "huge.toml", load_str("huge.toml", &src));
    // A long line with the error at its end: the window follows the column.
    let src = format!(
        "[model]\nname = \"arm\"\n\n[[frame]]\nname = \"f\"\nparent = \"base\"\ntranslation = [0, 0,{}\"1 mmm\"]\n",
        " ".repeat(8_000)
    );
    let e = load_str("long.toml", &src).unwrap_err();
    assert!(e.rendered.len() < 2_000, "{}", e.rendered);
    assert!(e.rendered.contains("1 mmm"), "{}", e.rendered);
    assert_located("long.toml", &e);
    // Multi-byte characters before, in and after the window; errors on
    // two long lines at once.
    let src = format!(
        "[model]\nname = \"arm\"\ndescription = \"{}\"\n\n[[frame]]\nname = \"f\"\nparent = \"base\"\ntranslation = [\"{} é\", 0, \"1 {}\"]\n",
        "α".repeat(500),
        "β".repeat(400),
        "γ".repeat(400)
    );
    let e = load_str("wide.toml", &src).unwrap_err();
    assert_located("wide.toml", &e);
    assert!(e.rendered.len() < 4_000, "{}", e.rendered);
}

#[cfg(unix)]
#[test]
fn fifo_is_refused_without_blocking() {
    let dir = std::env::temp_dir().join(format!("model-dsl-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("x.toml");
    let made = std::process::Command::new("mkfifo").arg(&path).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("mkfifo unavailable; skipped");
        return;
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let p = path.clone();
    std::thread::spawn(move || {
        let _ = tx.send(load_file(&p).map(|_| ()));
    });
    let r = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("load_file blocked on a FIFO");
    let e = r.unwrap_err();
    assert!(e.rendered.contains("not a regular file"), "{}", e.rendered);
    assert!(e.rendered.contains("help:"), "{}", e.rendered);
    let e = load_file(&dir).unwrap_err();
    assert!(e.rendered.contains("not a regular file"), "{}", e.rendered);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_file_is_an_error() {
    let e = load_file(Path::new("tests/corpus/no such file.toml")).unwrap_err();
    assert!(
        e.rendered.starts_with("error: cannot read model file"),
        "{}",
        e.rendered
    );
    assert!(e.rendered.contains("help:"), "{}", e.rendered);
}
