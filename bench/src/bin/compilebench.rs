//! Table 3 of BENCHMARKS.md: the compile cost of the generated code.
//!
//! `cargo run -p bench --release --bin compilebench [-- --max-bytes 6000000] [--only chain7]`
//!
//! For each module (the committed `generated/src/{barrett_bh282, puma560,
//! chain7, soft_cable_arm}.rs`, and the random chains and soft arms that
//! `genbench` left under `<target>/bench-results/gen/`), builds a throwaway
//! crate in a temporary directory: `#![no_std]`, the module `include!`d,
//! `libm` as the only dependency, and a `pub fn keep()` taking the address
//! of every kernel (so every kernel is really compiled: they are `#[inline]`
//! and would otherwise only be type-checked). It records the wall time of
//! `cargo build --release --offline` of that crate (libm built beforehand, so
//! only our crate is timed), the `.rlib` size and the machine-code size
//! (`size -t`, text). For `chain7` it also builds one crate per f64 kernel
//! and subtracts the "no kernel kept" build (parsing, type checking) to show
//! each function's own compile time. Modules with more than `--max-bytes`
//! of source (default 6 MB, to keep the run short) are listed as skipped. Writes `<target>/bench-results/compilebench.json`.

use bench::{results_dir, workspace_root};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn kernel_names(src: &str) -> Vec<String> {
    // every `pub fn name(` of the `f64` module (the f32 module has the same names)
    let f64_part = src.split("pub mod f32").next().unwrap_or(src);
    let mut v: Vec<String> = f64_part
        .match_indices("pub fn ")
        .filter_map(|(i, _)| {
            let rest = &f64_part[i + 7..];
            let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
            Some(rest[..end].to_string())
        })
        .collect();
    v.dedup();
    v
}

fn write_crate(dir: &Path, module: Option<&Path>, keep: &[String]) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    std::fs::create_dir_all(dir.join("src")).map_err(io)?;
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"kernels_under_test\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nlibm = \"0.2\"\nmodelc-runtime = {{ path = {:?} }}\n\n[workspace]\n",
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../runtime")
                .display()
                .to_string()
        ),
    )
    .map_err(io)?;
    let mut lib = String::from("#![no_std]\n");
    if let Some(m) = module {
        lib.push_str(&format!(
            "#[rustfmt::skip]\n#[allow(unused, clippy::all)]\npub mod m {{ include!({:?}); }}\n",
            m.display().to_string()
        ));
        let has_f32 = std::fs::read_to_string(m).is_ok_and(|s| s.contains("pub mod f32"));
        let precisions: &[&str] = if has_f32 { &["f64", "f32"] } else { &["f64"] };
        let ptrs: Vec<String> = keep
            .iter()
            .flat_map(|k| precisions.iter().map(move |p| format!("m::{p}::{k} as *const ()")))
            .collect();
        lib.push_str(&format!(
            "/// Takes the address of every kernel so each one is compiled.\n#[inline(never)]\npub fn keep() -> [*const (); {}] {{ [{}] }}\n",
            ptrs.len(),
            ptrs.join(", ")
        ));
    }
    std::fs::write(dir.join("src/lib.rs"), lib).map_err(io)?;
    Ok(())
}

/// `cargo build --release --offline` in `dir`; wall seconds.
fn build(dir: &Path) -> Result<f64, String> {
    let t = Instant::now();
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["build", "--release", "--offline", "-q"])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .map_err(|e| e.to_string())?;
    let s = t.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(format!(
            "build failed in {}:\n{}",
            dir.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(s)
}

fn rlib(dir: &Path) -> Option<PathBuf> {
    let deps = dir.join("target/release/deps");
    std::fs::read_dir(deps)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            let n = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            n.starts_with("libkernels_under_test") && n.ends_with(".rlib")
        })
}

/// Total text size of the rlib's object files (`size -t`), bytes.
fn text_size(rlib: &Path) -> Option<u64> {
    let out = Command::new("size").arg("-t").arg(rlib).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let total = text.lines().find(|l| l.contains("(TOTALS)"))?;
    total.split_whitespace().next()?.parse().ok()
}

fn measure(work: &Path, label: &str, module: &Path, keep: &[String]) -> Result<Value, String> {
    let dir = work.join(label);
    // warm: build libm and an empty crate first, so the timed build is ours only
    write_crate(&dir, None, &[])?;
    build(&dir)?;
    write_crate(&dir, Some(module), keep)?;
    let secs = build(&dir)?;
    let lib = rlib(&dir).ok_or("no rlib")?;
    let rlib_bytes = std::fs::metadata(&lib).map(|m| m.len()).ok();
    let text = text_size(&lib);
    let _ = std::fs::remove_dir_all(dir.join("target/release/deps"));
    Ok(json!({ "build_s": secs, "rlib_bytes": rlib_bytes, "text_bytes": text, "kernels": keep.len() }))
}

fn main() {
    let mut max_bytes: u64 = 6_000_000;
    let mut per_kernel = true;
    let mut only: Option<String> = None;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--max-bytes" => max_bytes = it.next().and_then(|s| s.parse().ok()).unwrap_or(max_bytes),
            "--no-per-kernel" => per_kernel = false,
            "--only" => only = it.next(),
            other => {
                eprintln!("usage: compilebench [--max-bytes N] [--no-per-kernel] [--only MODULE]   (unknown argument `{other}`)");
                std::process::exit(64);
            }
        }
    }
    let root = workspace_root();
    let mut modules: Vec<(String, PathBuf)> = ["barrett_bh282", "puma560", "chain7", "soft_cable_arm"]
        .iter()
        .map(|m| (m.to_string(), root.join("generated/src").join(format!("{m}.rs"))))
        .collect();
    let gen = results_dir().join("gen");
    let mut extra: Vec<(usize, String, PathBuf)> = std::fs::read_dir(&gen)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "rs"))
                .filter_map(|p| {
                    let stem = p.file_stem()?.to_string_lossy().into_owned();
                    let n: usize = stem.rsplit('_').next()?.parse().ok()?;
                    let order = if stem.starts_with("soft") { 1000 + n } else { n };
                    Some((order, stem, p))
                })
                .collect()
        })
        .unwrap_or_default();
    extra.sort();
    modules.extend(extra.into_iter().map(|(_, s, p)| (s, p)));
    let work = std::env::temp_dir().join(format!("modelc-compilebench-{}", std::process::id()));
    let mut results = Vec::new();
    for (label, path) in &modules {
        if only.as_ref().is_some_and(|o| o != label) {
            continue;
        }
        let Ok(src) = std::fs::read_to_string(path) else {
            eprintln!("[compilebench] {label}: {} missing, skipped", path.display());
            continue;
        };
        if src.len() as u64 > max_bytes {
            eprintln!("[compilebench] {label}: {} bytes > --max-bytes, skipped", src.len());
            results.push(json!({ "module": label, "source_bytes": src.len(), "skipped": "too large" }));
            continue;
        }
        let kernels = kernel_names(&src);
        eprintln!(
            "[compilebench] {label}: {} kernels, {} bytes of source",
            kernels.len(),
            src.len()
        );
        let mut v = match measure(&work, label, path, &kernels) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("[compilebench] {label}: {e}");
                json!({ "error": e })
            }
        };
        eprintln!("[compilebench]   {v}");
        v["module"] = json!(label);
        v["source_bytes"] = json!(src.len());
        if per_kernel && label == "chain7" {
            let base = measure(&work, "chain7_none", path, &[]).ok();
            let base_s = base.as_ref().and_then(|b| b["build_s"].as_f64()).unwrap_or(0.0);
            let mut per = Vec::new();
            for k in &kernels {
                let r = measure(&work, &format!("chain7_{k}"), path, std::slice::from_ref(k));
                let s = r.as_ref().ok().and_then(|r| r["build_s"].as_f64());
                eprintln!("[compilebench]   chain7 {k}: {s:?} s (front end alone {base_s:.2} s)");
                per.push(
                    json!({ "kernel": k, "build_s": s, "own_s": s.map(|s| (s - base_s).max(0.0)),
                                 "text_bytes": r.ok().and_then(|r| r["text_bytes"].as_u64()) }),
                );
            }
            v["front_end_s"] = json!(base_s);
            v["per_kernel"] = json!(per);
        }
        results.push(v);
    }
    let _ = std::fs::remove_dir_all(&work);
    let dir = results_dir();
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("compilebench.json");
    let doc = json!({ "results": results, "profile": "cargo build --release (opt-level 3, 16 codegen units)" });
    match std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap_or_default()) {
        Ok(()) => eprintln!("[compilebench] wrote {}", path.display()),
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            std::process::exit(3);
        }
    }
}
