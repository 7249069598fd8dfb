//! The committed `generated/` crate is exactly what `models/` produce now,
//! generation is deterministic, and the crate is `no_std` with only `libm`
//! (and `modelc-runtime` while a model asks for `ik_numeric`).
//!
//! The whole crate is generated once per run of this binary ([`fresh`]) and
//! shared by the tests that read it.

use codegen::internal::{self as generate, GeneratedFile};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn produce(models: &[PathBuf]) -> Vec<GeneratedFile> {
    generate::generate_crate(models)
        .unwrap_or_else(|errs| panic!("{}", errs.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n")))
}

/// The `generated/` crate as `models/` produce it now (computed once).
fn fresh() -> &'static [GeneratedFile] {
    static FILES: OnceLock<Vec<GeneratedFile>> = OnceLock::new();
    FILES.get_or_init(|| produce(&generate::model_files_in(&root().join("models")).unwrap()))
}

/// Line endings do not count: a checkout with `core.autocrlf` must not
/// report every file as stale (`.gitattributes` asks for LF anyway).
fn normalize(s: &str) -> String {
    s.replace("\r\n", "\n")
}

/// In the manner of rust-analyzer's `ensure_file_contents`: every file that
/// differs from what the models produce now is rewritten with the fresh
/// contents, and the test fails saying so, so that a stale checkout is fixed
/// by running the tests once and committing the result. Files in
/// `generated/src` and `generated/equations` that no model produces, and
/// leftover `*.tmp~` files of an interrupted write, are reported (not
/// deleted).
#[test]
fn generated_crate_is_fresh() {
    let files = fresh();
    let out = root().join("generated");
    let stale: Vec<&GeneratedFile> = files
        .iter()
        .filter(|f| {
            let on_disk = std::fs::read_to_string(out.join(&f.path)).ok();
            on_disk.as_deref().map(normalize) != Some(normalize(&f.contents))
        })
        .collect();
    let mut orphans = Vec::new();
    let mut leftovers = Vec::new();
    for dir in ["", "src", "equations"] {
        let Ok(rd) = std::fs::read_dir(out.join(dir)) else {
            continue;
        };
        for e in rd {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(&out).unwrap().to_path_buf();
            let name = rel.display().to_string();
            if name.ends_with(".tmp~") {
                leftovers.push(name);
            } else if !dir.is_empty() && !files.iter().any(|f| f.path == rel) {
                orphans.push(name);
            }
        }
    }
    orphans.sort();
    leftovers.sort();
    let mut problems = Vec::new();
    if !stale.is_empty() {
        let stale_files: Vec<GeneratedFile> = stale.iter().map(|f| (*f).clone()).collect();
        let written = generate::write_if_changed(&out, &stale_files);
        let names: Vec<String> = stale
            .iter()
            .map(|f| format!("generated/{}", f.path.display()))
            .collect();
        problems.push(match written {
            Ok(_) => format!(
                "generated/ was stale. These files have been updated from models/ and must be committed:\n  {}",
                names.join("\n  ")
            ),
            Err(e) => format!(
                "generated/ is stale ({}) and could not be updated ({e}); regenerate with \
                 `cargo run -p codegen --bin modelc -- generate models/`",
                names.join(", ")
            ),
        });
    }
    if !orphans.is_empty() {
        problems.push(format!(
            "produced by no model in models/ (delete them, or restore their model):\n  generated/{}",
            orphans.join("\n  generated/")
        ));
    }
    if !leftovers.is_empty() {
        problems.push(format!(
            "leftovers of an interrupted write (delete them):\n  generated/{}",
            leftovers.join("\n  generated/")
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Two generations of the same models in one process give the same bytes
/// (hash-map iteration order, for one, differs between the two). Two small
/// models (a rigid chain with a prismatic joint, a soft two-segment needle)
/// keep it cheap; that a fresh generation matches the committed bytes, i.e.
/// is the same across runs and machines, is [`generated_crate_is_fresh`].
#[test]
fn generation_is_deterministic() {
    let models = ["pcc_rigid_links", "soft_needle_2"].map(|m| root().join(format!("models/{m}.toml")));
    let a = produce(&models);
    let b = produce(&models);
    assert_eq!(
        a.len(),
        1 + 2 * models.len(),
        "lib.rs, then a module and a listing per model"
    );
    assert_eq!(a, b);
}

#[test]
fn generated_sources_are_no_std_and_panic_free_by_construction() {
    let mut rust_files = 0;
    for f in fresh() {
        if f.path.extension().is_some_and(|e| e == "rs") {
            rust_files += 1;
            // code only: comments and doc attributes may name what is absent
            let code: String = f
                .contents
                .lines()
                .filter(|l| !l.trim_start().starts_with("//") && !l.trim_start().starts_with("#[doc"))
                .collect::<Vec<_>>()
                .join("\n");
            let c = &code;
            assert!(
                f.contents.starts_with("// @generated by modelc"),
                "{}: header",
                f.path.display()
            );
            for bad in [
                "std::", "unsafe", "unwrap", "expect(", "panic!", "Vec<", "Box<", "alloc", ".sin()", " as f",
            ] {
                assert!(!c.contains(bad), "{}: contains `{bad}`", f.path.display());
            }
            // no indexing at all: inputs are destructured, outputs are array literals
            assert!(!c.contains("q["), "{}: indexes an input", f.path.display());
        }
    }
    // lib.rs and one module per model file
    let models = generate::model_files_in(&root().join("models")).unwrap().len();
    assert_eq!(rust_files, 1 + models);
    let lib = fresh().iter().find(|f| f.path == Path::new("src/lib.rs")).unwrap();
    assert!(lib.contents.contains("\n#![no_std]\n"));
}

/// The manifest's dependencies: `libm` (no dependencies of its own, no
/// std feature enabled here), and `modelc-runtime` (itself `libm` only)
/// exactly when the generated code calls it (the `ik_<frame>` of
/// `[outputs] ik_numeric`).
#[test]
fn generated_depends_only_on_libm_and_the_runtime_when_used() {
    let manifest = std::fs::read_to_string(root().join("generated/Cargo.toml")).unwrap();
    let deps: Vec<&str> = manifest
        .split("[dependencies]")
        .nth(1)
        .unwrap_or("")
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with('['))
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    let uses_runtime = fresh().iter().any(|f| f.contents.contains("modelc_runtime::"));
    let mut want = vec!["libm.workspace = true"];
    if uses_runtime {
        want.push("modelc-runtime.workspace = true");
    }
    assert_eq!(deps, want, "{manifest}");
    assert!(!manifest.contains("[dev-dependencies]") && !manifest.contains("[build-dependencies]"));
    let runtime = std::fs::read_to_string(root().join("runtime/Cargo.toml")).unwrap();
    let rdeps: Vec<&str> = runtime
        .split("[dependencies]")
        .nth(1)
        .unwrap_or("")
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with('['))
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    assert_eq!(rdeps, vec!["libm.workspace = true"], "{runtime}");
}
