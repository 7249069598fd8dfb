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

/// The tokens of code, without doc attributes (their text may name `f64`).
fn code_tokens(ts: proc_macro2::TokenStream, out: &mut Vec<String>) {
    use proc_macro2::TokenTree;
    let mut it = ts.into_iter().peekable();
    while let Some(t) = it.next() {
        match t {
            TokenTree::Punct(p) if p.as_char() == '#' => {
                if let Some(TokenTree::Group(g)) = it.peek() {
                    if g.stream().into_iter().next().is_some_and(|f| f.to_string() == "doc") {
                        it.next();
                        continue;
                    }
                }
                out.push("#".into());
            }
            TokenTree::Group(g) => code_tokens(g.stream(), out),
            other => out.push(other.to_string()),
        }
    }
}

/// The f32 modules compute in f32 only: no `f64` anywhere in their source
/// (nor in the `special` helpers' f32 module), and their sines, cosines and
/// arc tangents go through the model's provider (`trig::`), never
/// `libm`'s, whose f32 sine and cosine compute in f64 (software-emulated on
/// a single-precision FPU such as the Cortex-M4F's).
#[test]
fn f32_modules_never_compute_in_f64() {
    fn f32_modules<'a>(items: &'a [syn::Item], out: &mut Vec<&'a syn::ItemMod>) {
        for it in items {
            if let syn::Item::Mod(m) = it {
                if m.ident == "f32" {
                    out.push(m);
                } else if let Some((_, inner)) = &m.content {
                    f32_modules(inner, out);
                }
            }
        }
    }
    let mut checked = 0;
    for f in fresh().iter().filter(|f| f.path.extension().is_some_and(|e| e == "rs")) {
        let ast = syn::parse_file(&f.contents).unwrap_or_else(|e| panic!("{}: {e}", f.path.display()));
        let mut mods = Vec::new();
        f32_modules(&ast.items, &mut mods);
        for m in mods {
            let mut code = Vec::new();
            code_tokens(quote::quote!(#m), &mut code);
            let text = code.join(" ");
            assert!(!text.contains("f64"), "{}: `f64` in an f32 module", f.path.display());
            for call in ["libm : : sinf", "libm : : cosf", "libm : : sincosf", "libm : : atan2f"] {
                assert!(!text.contains(call), "{}: {call} in an f32 module", f.path.display());
            }
            if text.contains("trig : :") {
                assert!(text.contains("use modelc_runtime : : trig ;"), "{}", f.path.display());
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} f32 modules");
}

/// The f32 kernels agree with the f64 ones to what f32 arithmetic allows
/// (inputs rounded to f32 on both sides, so only the evaluation differs):
/// normwise relative error of each output below the bounds measured with
/// `libm`'s correctly rounded-ish trigonometry (3.2e-7 to 4.8e-6 at 10^4
/// states) with a factor of 4 of margin. The fast f32 trigonometry must not
/// make them worse.
#[test]
fn f32_kernels_agree_with_f64() {
    use generated::{barrett_bh282 as bh, chain7 as c7, puma560 as pu};
    fn err(a: &[f32], b: &[f64]) -> f64 {
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-12);
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((f64::from(*x) - y).abs()))
            / scale
    }
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let mut worst = [0.0f64; 6];
    for _ in 0..2000 {
        let q7: [f32; 7] = std::array::from_fn(|_| next() * 3.1);
        let qd7: [f32; 7] = std::array::from_fn(|_| next());
        let a7: [f32; 7] = std::array::from_fn(|_| next());
        let (q6, qd6, a6): ([f32; 6], [f32; 6], [f32; 6]) = (
            std::array::from_fn(|i| q7[i]),
            std::array::from_fn(|i| qd7[i]),
            std::array::from_fn(|i| a7[i]),
        );
        let d6 = |v: &[f32; 6]| -> [f64; 6] { std::array::from_fn(|i| f64::from(v[i])) };
        let d7 = |v: &[f32; 7]| -> [f64; 7] { std::array::from_fn(|i| f64::from(v[i])) };
        let flat4 = |m: [[f32; 4]; 4]| m.concat();
        let flat4d = |m: [[f64; 4]; 4]| m.concat();
        let e = [
            err(&flat4(pu::f32::fk_link6(&q6)), &flat4d(pu::f64::fk_link6(&d6(&q6)))),
            err(
                &pu::f32::inverse_dynamics(&q6, &qd6, &a6),
                &pu::f64::inverse_dynamics(&d6(&q6), &d6(&qd6), &d6(&a6)),
            ),
            err(
                &pu::f32::forward_dynamics(&q6, &qd6, &a6),
                &pu::f64::forward_dynamics(&d6(&q6), &d6(&qd6), &d6(&a6)),
            ),
            err(
                &bh::f32::inverse_dynamics(&q7, &qd7, &a7),
                &bh::f64::inverse_dynamics(&d7(&q7), &d7(&qd7), &d7(&a7)),
            ),
            err(
                &c7::f32::inverse_dynamics(&q7, &qd7, &a7),
                &c7::f64::inverse_dynamics(&d7(&q7), &d7(&qd7), &d7(&a7)),
            ),
            err(
                &c7::f32::forward_dynamics(&q7, &qd7, &a7),
                &c7::f64::forward_dynamics(&d7(&q7), &d7(&qd7), &d7(&a7)),
            ),
        ];
        for (w, e) in worst.iter_mut().zip(e) {
            *w = w.max(e);
        }
    }
    let bound = [1.3e-6, 4.4e-6, 2.6e-6, 1.9e-6, 1.3e-5, 1.9e-5];
    for (i, (w, b)) in worst.iter().zip(bound).enumerate() {
        assert!(*w < b, "kernel {i}: f32 vs f64 relative error {w:e} above {b:e}");
        assert!(*w > 1e-9, "kernel {i}: {w:e}: the f32 kernel cannot be exact");
    }
}
