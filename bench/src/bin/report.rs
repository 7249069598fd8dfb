//! Writes `BENCHMARKS.md` at the repository root from the three benchmarks.
//!
//! ```sh
//! cargo run -p bench --release --bin report -- --all   # run everything, then write
//! cargo run -p bench --release --bin report            # write from existing results
//! ```
//!
//! `--all` runs, in order, `cargo bench -p bench --bench kernels` (table 1,
//! criterion; results in `<target>/criterion/**/new/estimates.json`),
//! `genbench` (table 2) and `compilebench` (table 3), then writes the report.
//! The op counts and generation times of the shipped models are measured here
//! through the same library entry point as the CLI.

use bench::timing::{fmt_secs, growth_exponent, median};
use bench::{results_dir, target_dir, workspace_root};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Table-1 models: (criterion label, model file stem, dof, frame of fk/jacobian, kernel names of fk/jacobian).
const MODELS: [(&str, &str, usize, &str, &str, &str); 4] = [
    (
        "barrett_finger",
        "barrett_bh282",
        7,
        "f1_tip",
        "fk_f1_tip",
        "jacobian_f1_tip",
    ),
    ("puma560", "puma560", 6, "link6", "fk_link6", "jacobian_link6"),
    ("chain7", "chain7", 7, "tool", "fk_tool", "jacobian_tool"),
    (
        "soft_cable_arm",
        "soft_cable_arm",
        6,
        "seg3",
        "fk_seg3",
        "jacobian_seg3",
    ),
];
const KERNELS: [&str; 7] = [
    "fk",
    "jacobian",
    "mass_matrix",
    "coriolis_vector",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
];

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
}

/// criterion medians (ns) by (group, function), from `**/new/benchmark.json` + `estimates.json`.
fn criterion_medians(root: &Path) -> (BTreeMap<(String, String), f64>, Option<PathBuf>) {
    let mut out = BTreeMap::new();
    let mut newest: Option<(std::time::SystemTime, PathBuf)> = None;
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n == "new") {
                    let (Some(b), Some(est)) = (
                        read_json(&p.join("benchmark.json")),
                        read_json(&p.join("estimates.json")),
                    ) else {
                        continue;
                    };
                    let g = b["group_id"].as_str().unwrap_or("").to_string();
                    let f = b["function_id"].as_str().unwrap_or("").to_string();
                    if let Some(m) = est["median"]["point_estimate"].as_f64() {
                        out.insert((g, f), m);
                    }
                    let est_path = p.join("estimates.json");
                    if let Ok(t) = std::fs::metadata(&est_path).and_then(|m| m.modified()) {
                        if newest.as_ref().is_none_or(|(n, _)| t > *n) {
                            newest = Some((t, est_path));
                        }
                    }
                } else {
                    stack.push(p);
                }
            }
        }
    }
    (out, newest.map(|(_, p)| p))
}

fn sh(cmd: &str, args: &[&str]) -> String {
    Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default()
}

fn machine() -> String {
    let lscpu = sh("lscpu", &[]);
    let field = |k: &str| {
        lscpu
            .lines()
            .find(|l| l.trim_start().starts_with(k))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
            .unwrap_or_else(|| "?".into())
    };
    format!(
        "{} ({} CPU(s) online, {} thread(s) per core), {}",
        field("Model name"),
        field("CPU(s)"),
        field("Thread(s) per core"),
        sh("uname", &["-srm"])
    )
}

fn run(cmd: &mut Command, what: &str) -> bool {
    eprintln!("[report] running {what}");
    match cmd.status() {
        Ok(s) if s.success() => true,
        Ok(s) => {
            eprintln!("[report] {what} failed: {s}");
            false
        }
        Err(e) => {
            eprintln!("[report] {what}: {e}");
            false
        }
    }
}

fn fmt_ns(ns: f64) -> String {
    if ns >= 1e5 {
        format!("{:.0} us", ns / 1e3)
    } else if ns >= 1e4 {
        format!("{:.1} us", ns / 1e3)
    } else if ns >= 100.0 {
        format!("{ns:.0} ns")
    } else {
        format!("{ns:.1} ns")
    }
}

fn thousands(n: u64) -> String {
    let digits: Vec<char> = n.to_string().chars().rev().collect();
    let groups: Vec<String> = digits.chunks(3).map(|c| c.iter().rev().collect()).collect();
    groups.into_iter().rev().collect::<Vec<_>>().join(",")
}

/// Op counts and generation time of a shipped model (library entry point, as the CLI).
struct ShippedStats {
    ops: BTreeMap<String, u64>,
    total_s: f64,
    derive_s: f64,
}

fn shipped(stem: &str) -> Option<ShippedStats> {
    let path = workspace_root().join("models").join(format!("{stem}.toml"));
    let src = std::fs::read_to_string(&path).ok()?;
    let mut totals = Vec::new();
    let mut derives = Vec::new();
    let mut ops = BTreeMap::new();
    for _ in 0..3 {
        let t = Instant::now();
        let out = codegen::internal::generate_model(&path, &src).ok()?;
        totals.push(t.elapsed().as_secs_f64());
        derives.push(out.derive_time.as_secs_f64());
        ops = out.stats.iter().map(|s| (s.name.clone(), s.ops.total())).collect();
    }
    Some(ShippedStats {
        ops,
        total_s: median(&totals),
        derive_s: median(&derives),
    })
}

/// The headings of `BENCHMARKS.md`'s sections written by scripts outside
/// this report, kept as they are when it rewrites the file (each from its
/// heading to the next `## ` heading or the end): `bench/robots/run.sh`
/// (published URDFs against Pinocchio) and `bench/cortex-m/run.sh` (QEMU).
const KEPT_SECTIONS: [&str; 2] = [
    "## Published robots: example-robot-data against Pinocchio",
    "## Microcontrollers (Cortex-M, QEMU)",
];

/// The sections of `old` that [`KEPT_SECTIONS`] names, in that order.
fn kept_sections(old: &str) -> Vec<&str> {
    KEPT_SECTIONS
        .iter()
        .filter_map(|h| {
            let at = old.find(h)?;
            let after = at + h.len();
            let end = old[after..].find("\n## ").map_or(old.len(), |i| after + i + 1);
            Some(&old[at..end])
        })
        .collect()
}

fn main() {
    let all = std::env::args().any(|a| a == "--all");
    let root = workspace_root();
    let started = sh("date", &["-u", "+%Y-%m-%d %H:%M UTC"]);
    if all {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        run(
            Command::new(&cargo)
                .args(["bench", "-p", "bench", "--bench", "kernels"])
                .current_dir(&root),
            "cargo bench -p bench --bench kernels",
        );
        for bin in ["genbench", "compilebench"] {
            run(
                Command::new(&cargo)
                    .args(["run", "-q", "-p", "bench", "--release", "--bin", bin])
                    .current_dir(&root),
                &format!("cargo run -p bench --release --bin {bin}"),
            );
        }
    }
    let mut md = String::new();
    let w = &mut md;
    let rustc = sh("rustc", &["-V"]);
    let _ = writeln!(w, "# Benchmarks\n");
    let _ = writeln!(
        w,
        "Written by `cargo run -p bench --release --bin report -- --all` (which runs `cargo bench -p bench --bench kernels`, \
         `genbench` and `compilebench`, then writes this file; without `--all` it rewrites it from the stored results). \
         The code is in `bench/`.\n"
    );
    let _ = writeln!(w, "- Machine: {}", machine());
    let _ = writeln!(w, "- Date: {started}");
    let _ = writeln!(
        w,
        "- Compiler: {rustc}, `--release` (opt-level 3), no `target-cpu` flags"
    );
    let (crit, newest_estimate) = criterion_medians(&target_dir().join("criterion"));
    let stamp = |p: &Path| {
        let s = sh("date", &["-u", "-r", &p.display().to_string(), "+%Y-%m-%d %H:%M UTC"]);
        if s.is_empty() {
            "not run".to_string()
        } else {
            s
        }
    };
    let _ = writeln!(
        w,
        "- Results taken: table 1 {}, table 2 {}, table 3 {} (each with the generator as it was in the workspace then)",
        newest_estimate.as_deref().map_or("not run".to_string(), stamp),
        stamp(&results_dir().join("genbench.json")),
        stamp(&results_dir().join("compilebench.json"))
    );
    let _ = writeln!(
        w,
        "- Numbers are medians of one run on a small shared VM (2 vCPUs, no CPU pinning): expect noise of tens of \
         percent on single figures between runs. Ratios come from one run, side by side.\n"
    );

    // ---------------- table 1 ----------------
    let _ = writeln!(w, "## 1. Generated kernels vs a numeric nalgebra implementation\n");
    let _ = writeln!(
        w,
        "ns per call (criterion median; each call takes the next of 64 fixed random configurations inside the joint \
         limits, through `black_box`). *nalgebra* is `bench/src/numeric.rs` (rigid) and `bench/src/soft.rs` (PCC): \
         what a Rust user would write today — fixed-size `Matrix3`/`Vector3`/`SMatrix` per link, link constants \
         precomputed from the model IR once, one allocation-free pass per kernel, generic over f32/f64: FK and \
         Jacobian by composing link transforms, `G = RNEA(q, 0, 0)`, `C qd = RNEA(q, qd, 0) - G` (one pass with \
         gravity off), inverse dynamics by RNEA, `D` by CRBA, forward dynamics by CRBA + RNEA bias + nalgebra's \
         Cholesky solve. A unit test (`cargo test -p bench`) checks it against the generated kernels to \
         1e-9 of each output's scale (f64) at 200 random states per model, so both sides compute the same thing \
         (rotor inertia and friction included where the generated kernels include them). *ratio* = nalgebra / \
         generated (> 1: generated is faster).\n"
    );
    let _ = writeln!(
        w,
        "Models: the Barrett hand (`barrett_bh282`; FK and Jacobian of finger 1's tip `f1_tip`, dynamics of the \
         whole 7-coordinate hand), the PUMA 560, `chain7` (synthetic 7-DoF modified-DH chain with full inertias, \
         `models/chain7.toml`) and the soft arm `soft_cable_arm` (3 PCC segments, 6 coordinates; FK and Jacobian \
         of the tip only — the baseline has no soft dynamics).\n"
    );
    let mut ratios: Vec<(String, f64)> = Vec::new();
    let mut missing = 0;
    for prec in ["f64", "f32"] {
        let _ = writeln!(w, "### {prec}\n");
        let _ = writeln!(w, "| model | kernel | generated | nalgebra | ratio |");
        let _ = writeln!(w, "|---|---|---:|---:|---:|");
        for (label, _, _, _, _, _) in MODELS {
            for k in KERNELS {
                let g = format!("{label}/{k}/{prec}");
                let (Some(a), Some(b)) = (
                    crit.get(&(g.clone(), "generated".into())),
                    crit.get(&(g.clone(), "nalgebra".into())),
                ) else {
                    if label != "soft_cable_arm" || matches!(k, "fk" | "jacobian") {
                        missing += 1;
                    }
                    continue;
                };
                let r = b / a;
                ratios.push((format!("{label} {k} {prec}"), r));
                let _ = writeln!(w, "| {label} | {k} | {} | {} | {r:.1}x |", fmt_ns(*a), fmt_ns(*b));
            }
        }
        let _ = writeln!(w);
    }
    if missing > 0 {
        let _ = writeln!(
            w,
            "({missing} measurements missing: run `cargo bench -p bench --bench kernels` before the report.)\n"
        );
    }

    // op counts of the shipped models
    let _ = writeln!(
        w,
        "### Op counts of the benchmarked kernels (after CSE, from the generator)\n"
    );
    let _ = writeln!(
        w,
        "Adds + muls + divs + trig + sqrt, as documented on each generated function. *C* is the full Coriolis \
         matrix (not benchmarked: the baseline would use `C qd`). Generation time: the library entry point the \
         CLI uses (derive + CSE + emit + format), median of 3, all outputs of the model file.\n"
    );
    let _ = writeln!(
        w,
        "| model | FK | Jacobian | D | C qd | C | G | inverse dyn. | forward dyn. | generation (derive) |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (label, stem, _, _, fk, jac) in MODELS {
        let Some(s) = shipped(stem) else {
            let _ = writeln!(w, "| {label} | (generation failed) |||||||||");
            continue;
        };
        let o = |k: &str| s.ops.get(k).map_or("—".to_string(), |v| thousands(*v));
        let _ = writeln!(
            w,
            "| {label} | {} | {} | {} | {} | {} | {} | {} | {} | {} ({}) |",
            o(fk),
            o(jac),
            o("mass_matrix"),
            o("coriolis_vector"),
            o("coriolis_matrix"),
            o("gravity"),
            o("inverse_dynamics"),
            o("forward_dynamics"),
            fmt_secs(s.total_s),
            fmt_secs(s.derive_s)
        );
    }
    let _ = writeln!(w);

    // ---------------- table 2 ----------------
    let gen = read_json(&results_dir().join("genbench.json"));
    let _ = writeln!(w, "## 2. Generator cost and growth\n");
    let _ = writeln!(
        w,
        "`cargo run -p bench --release --bin genbench`: random modified-DH chains with full inertias (twists +-90 deg \
         perturbed by up to 12 deg, random lengths, offsets and joint-angle offsets, rotated box inertias; \
         `bench/src/chains.rs`, fixed seed) and delta-parametrised PCC soft arms (2 coordinates per segment, 3-point \
         mass lumping, bending stiffness, tip body), generated in memory through `codegen::internal::generate_model` \
         (the CLI's entry point) with `dynamics = {}`, one fresh child process per size. *time* is the median \
         wall time of derivation + CSE + emission + formatting (5 runs up to 4 DoF, 3 at 7, 1 above; *derive* is \
         the symbolic part alone); *peak* is the child's `VmHWM`. Ops are after CSE. A size that exceeds {} s per run or {} MB of memory is \
         killed; a rigid chain is then rerun kernel by kernel to show where the time goes, and larger soft arms are \
         not attempted.\n",
        gen.as_ref()
            .and_then(|g| g["dynamics"].as_str().map(str::to_string))
            .unwrap_or_else(|| bench::chains::DYNAMICS.to_string()),
        gen.as_ref().and_then(|g| g["timeout_s"].as_f64()).unwrap_or(0.0),
        gen.as_ref().and_then(|g| g["max_rss_mb"].as_u64()).unwrap_or(0)
    );
    let mut chain_time: Vec<(f64, f64)> = Vec::new();
    let mut chain_ops: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    let mut t7 = None;
    let mut t30: Option<Result<f64, String>> = None;
    let mut ops7 = None;
    let mut soft_time: Vec<(f64, f64)> = Vec::new();
    let op_names = [
        "mass_matrix",
        "coriolis_vector",
        "coriolis_matrix",
        "gravity",
        "inverse_dynamics",
        "forward_dynamics",
    ];
    match &gen {
        None => {
            let _ = writeln!(w, "(no results: run `genbench` first)\n");
        }
        Some(g) => {
            for kind in ["chain", "soft"] {
                let _ = writeln!(
                    w,
                    "### {}\n",
                    if kind == "chain" {
                        "Random rigid chains"
                    } else {
                        "Soft arms (PCC segments)"
                    }
                );
                let unit = if kind == "chain" { "DoF" } else { "segments (coords)" };
                let _ = writeln!(
                    w,
                    "| {unit} | time | derive | peak | D | C qd | C | G | inverse dyn. | forward dyn. | source |"
                );
                let _ = writeln!(w, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
                for r in g["results"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter(|r| r["kind"] == kind)
                {
                    let n = r["n"].as_u64().unwrap_or(0) as usize;
                    let size = if kind == "chain" {
                        n.to_string()
                    } else {
                        format!("{n} ({})", 2 * n)
                    };
                    if let Some(e) = r["error"].as_str() {
                        let _ = writeln!(w, "| {size} | failed: {} ||||||||||", e.lines().next().unwrap_or(""));
                        continue;
                    }
                    if let Some(e) = r["skipped"].as_str() {
                        let _ = writeln!(w, "| {size} | not run: {e} ||||||||||");
                        continue;
                    }
                    if let Some(per) = r["per_kernel"].as_array() {
                        let timeout = r["timeout_s"].as_f64().unwrap_or(0.0);
                        let max_mb = g["max_rss_mb"].as_u64().unwrap_or(0);
                        let parts: Vec<String> = per
                            .iter()
                            .map(|p| {
                                let k = p["kernel"].as_str().unwrap_or("?");
                                match p["total_s"].as_f64() {
                                    Some(s) => {
                                        let ops: u64 = p["ops"]
                                            .as_object()
                                            .map_or(0, |o| o.values().filter_map(|v| v["ops"].as_u64()).sum());
                                        format!("{k} {} ({} ops)", fmt_secs(s), thousands(ops))
                                    }
                                    None if p["killed"] == "memory" => format!("{k} > {max_mb} MB"),
                                    None => format!("{k} > {timeout:.0} s"),
                                }
                            })
                            .collect();
                        let detail = if parts.is_empty() {
                            String::new()
                        } else {
                            format!("per kernel alone: {}", parts.join("; "))
                        };
                        let limit = if r["killed"] == "memory" {
                            format!("> {max_mb} MB memory (killed)")
                        } else {
                            format!("> {timeout:.0} s (killed)")
                        };
                        let _ = writeln!(w, "| {size} | {limit} | | | {detail} |||||||");
                        if kind == "chain" && n == 30 {
                            t30 = Some(Err(parts.join("; ")));
                        }
                        continue;
                    }
                    let total = r["total_s"].as_f64().unwrap_or(0.0);
                    let derive = r["derive_s"].as_f64().unwrap_or(0.0);
                    let o = |k: &str| r["ops"][k]["ops"].as_u64();
                    let cell = |k: &str| o(k).map_or("—".into(), thousands);
                    let _ = writeln!(
                        w,
                        "| {size} | {} | {} | {} MB | {} | {} | {} | {} | {} | {} | {:.1} MB |",
                        fmt_secs(total),
                        fmt_secs(derive),
                        r["peak_rss_kb"].as_u64().map_or(0, |k| k / 1024),
                        cell("mass_matrix"),
                        cell("coriolis_vector"),
                        cell("coriolis_matrix"),
                        cell("gravity"),
                        cell("inverse_dynamics"),
                        cell("forward_dynamics"),
                        r["source_bytes"].as_f64().unwrap_or(0.0) / 1e6
                    );
                    let dof = if kind == "chain" { n } else { 2 * n } as f64;
                    if kind == "chain" {
                        chain_time.push((dof, total));
                        for k in op_names {
                            if let Some(v) = o(k) {
                                chain_ops.entry(k).or_default().push((dof, v as f64));
                            }
                        }
                        if n == 7 {
                            t7 = Some(total);
                            ops7 = Some((
                                o("mass_matrix").unwrap_or(0),
                                o("coriolis_matrix").unwrap_or(0),
                                o("gravity").unwrap_or(0),
                            ));
                        }
                        if n == 30 {
                            t30 = Some(Ok(total));
                        }
                    } else {
                        soft_time.push((dof, total));
                    }
                }
                let _ = writeln!(w);
            }
            let _ = writeln!(
                w,
                "### Growth (least-squares fit of log y = log c + k log n over the sizes that finished)\n"
            );
            let _ = writeln!(
                w,
                "| quantity | exponent k (all sizes) | k (three largest sizes) | local exponents between successive sizes |"
            );
            let _ = writeln!(w, "|---|---:|---:|---|");
            let mut row = |name: &str, pts: &[(f64, f64)]| {
                let k = growth_exponent(pts).map_or("—".into(), |(k, _)| format!("{k:.2}"));
                let tail = &pts[pts.len().saturating_sub(3)..];
                let k3 = growth_exponent(tail).map_or("—".into(), |(k, _)| format!("{k:.2}"));
                let local: Vec<String> = pts
                    .windows(2)
                    .map(|p| {
                        let e = (p[1].1 / p[0].1).ln() / (p[1].0 / p[0].0).ln();
                        format!("{:.0}->{:.0}: {e:.2}", p[0].0, p[1].0)
                    })
                    .collect();
                let _ = writeln!(w, "| {name} | {k} | {k3} | {} |", local.join(", "));
            };
            row("chain generation time", &chain_time);
            for (k, pts) in &chain_ops {
                row(&format!("chain ops of {k}"), pts);
            }
            row("soft-arm generation time (n = coordinates)", &soft_time);
            let _ = writeln!(w);
        }
    }

    // ---------------- table 3 ----------------
    let comp = read_json(&results_dir().join("compilebench.json"));
    let _ = writeln!(w, "## 3. Compile cost of the generated code\n");
    let _ = writeln!(
        w,
        "`cargo run -p bench --release --bin compilebench`: each module in a throwaway `#![no_std]` crate (only \
         dependency `libm`, built beforehand), with a `#[inline(never)] pub fn keep()` that takes the address of \
         every kernel in both precisions so that each is really compiled (they are `#[inline]`). *build* is the \
         wall time of `cargo build --release` of that crate; *text* the machine code in its `.rlib` (`size -t`).\n"
    );
    let mut slowest_fn: Option<(String, f64)> = None;
    let slowest_module: Option<(String, f64)> = comp.as_ref().and_then(|c| {
        c["results"]
            .as_array()?
            .iter()
            .filter_map(|r| Some((r["module"].as_str()?.to_string(), r["build_s"].as_f64()?)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    });
    match &comp {
        None => {
            let _ = writeln!(w, "(no results: run `compilebench` first)\n");
        }
        Some(c) => {
            let _ = writeln!(
                w,
                "| module | kernels (x2 precisions) | source | build | .rlib | text |"
            );
            let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|");
            for r in c["results"].as_array().into_iter().flatten() {
                let m = r["module"].as_str().unwrap_or("?");
                let src = r["source_bytes"].as_f64().unwrap_or(0.0) / 1e6;
                if r.get("skipped").is_some() {
                    let _ = writeln!(w, "| {m} | | {src:.2} MB | skipped (too large) | | |");
                    continue;
                }
                if let Some(e) = r["error"].as_str() {
                    let _ = writeln!(
                        w,
                        "| {m} | | {src:.2} MB | failed: {} | | |",
                        e.lines().next().unwrap_or("")
                    );
                    continue;
                }
                let _ = writeln!(
                    w,
                    "| {m} | {} | {src:.2} MB | {} | {:.2} MB | {:.2} MB |",
                    r["kernels"],
                    fmt_secs(r["build_s"].as_f64().unwrap_or(0.0)),
                    r["rlib_bytes"].as_f64().unwrap_or(0.0) / 1e6,
                    r["text_bytes"].as_f64().unwrap_or(0.0) / 1e6
                );
            }
            let _ = writeln!(w);
            for r in c["results"].as_array().into_iter().flatten() {
                let Some(per) = r["per_kernel"].as_array() else {
                    continue;
                };
                let _ = writeln!(
                    w,
                    "Per function, `{}` (f64 only; one crate per kernel; *own* = build minus the {} build with no kernel \
                     kept, i.e. without parsing and type-checking the module; a negative difference, which is noise, shows as 0):\n",
                    r["module"].as_str().unwrap_or("?"),
                    fmt_secs(r["front_end_s"].as_f64().unwrap_or(0.0))
                );
                let _ = writeln!(w, "| kernel | build | own | text |");
                let _ = writeln!(w, "|---|---:|---:|---:|");
                for p in per {
                    let k = p["kernel"].as_str().unwrap_or("?");
                    let own = p["own_s"].as_f64().unwrap_or(0.0);
                    if slowest_fn.as_ref().is_none_or(|(_, s)| own > *s) {
                        slowest_fn = Some((k.to_string(), own));
                    }
                    let _ = writeln!(
                        w,
                        "| {k} | {} | {} | {:.0} kB |",
                        fmt_secs(p["build_s"].as_f64().unwrap_or(0.0)),
                        fmt_secs(own),
                        p["text_bytes"].as_f64().unwrap_or(0.0) / 1e3
                    );
                }
                let _ = writeln!(w);
            }
        }
    }

    // ---------------- baselines (stored results of bench/baselines/run.sh) ----------------
    w.push_str(&bench::baselines::section(&root));

    // ---------------- goals ----------------
    let _ = writeln!(w, "## Goals\n");
    let _ = writeln!(w, "| goal | status | figures |");
    let _ = writeln!(w, "|---|---|---|");
    if ratios.is_empty() {
        let _ = writeln!(
            w,
            "| generated >= 10x faster than numeric, every kernel up to 7 DoF | not measured | |"
        );
    } else {
        let meets: Vec<String> = ratios
            .iter()
            .filter(|(_, r)| *r >= 10.0)
            .map(|(k, r)| format!("{k} {r:.1}x"))
            .collect();
        let mut sorted = ratios.clone();
        sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst: Vec<String> = sorted.iter().take(5).map(|(k, r)| format!("{k} {r:.2}x")).collect();
        let median_ratio = median(&ratios.iter().map(|(_, r)| *r).collect::<Vec<_>>());
        let _ = writeln!(
            w,
            "| generated >= 10x faster than numeric, every kernel up to 7 DoF | {} | {} of {} kernel/precision pairs reach 10x ({}); median ratio {median_ratio:.1}x; slowest: {} |",
            if meets.len() == ratios.len() { "met" } else { "**missed**" },
            meets.len(),
            ratios.len(),
            if meets.is_empty() { "none".to_string() } else { meets.join(", ") },
            worst.join(", ")
        );
    }
    match t7 {
        Some(t) => {
            let _ = writeln!(
                w,
                "| 7-DoF chain, full dynamics generated in < 1 s (release) | {} | {} (random chain, outputs as table 2) |",
                if t < 1.0 { "met" } else { "**missed**" },
                fmt_secs(t)
            );
        }
        None => {
            let _ = writeln!(w, "| 7-DoF chain generated in < 1 s | not measured | |");
        }
    }
    match &t30 {
        Some(Ok(t)) => {
            let _ = writeln!(
                w,
                "| 30-DoF chain generated in < 60 s | {} | {} |",
                if *t < 60.0 { "met" } else { "**missed**" },
                fmt_secs(*t)
            );
        }
        Some(Err(parts)) => {
            let _ = writeln!(
                w,
                "| 30-DoF chain generated in < 60 s | **missed** | timed out; per kernel alone: {parts} |"
            );
        }
        None => {
            let _ = writeln!(w, "| 30-DoF chain generated in < 60 s | not measured | |");
        }
    }
    {
        let fits: Vec<String> = chain_ops
            .iter()
            .filter_map(|(k, p)| growth_exponent(p).map(|(e, _)| format!("{k} n^{e:.2}")))
            .collect();
        let tfit = growth_exponent(&chain_time).map(|(e, _)| e);
        // polynomial: the local exponent of the total op count does not keep growing with n
        let total_pts: Vec<(f64, f64)> = {
            let mut m: BTreeMap<u64, f64> = BTreeMap::new();
            for p in chain_ops.values() {
                for (n, v) in p {
                    *m.entry(*n as u64).or_default() += v;
                }
            }
            m.into_iter().map(|(n, v)| (n as f64, v)).collect()
        };
        let local: Vec<f64> = total_pts
            .windows(2)
            .map(|p| (p[1].1 / p[0].1).ln() / (p[1].0 / p[0].0).ln())
            .collect();
        let status = if local.len() < 2 {
            "not enough sizes"
        } else if local[local.len() - 1] <= local[local.len() - 2] + 0.5 {
            // polynomial: the local exponent d log(ops) / d log(n) settles (for exponential
            // growth it keeps rising in proportion to n)
            "met"
        } else {
            "**missed**"
        };
        let _ = writeln!(
            w,
            "| op counts grow polynomially (exponent stated; met when the local exponent of the total op count rises by at most 0.5 between the last two size pairs) | {status} | {}; total ops local exponents {}; generation time n^{} |",
            if fits.is_empty() { "—".to_string() } else { fits.join(", ") },
            local.iter().map(|e| format!("{e:.2}")).collect::<Vec<_>>().join(", "),
            tfit.map_or("—".into(), |e| format!("{e:.2}"))
        );
    }
    if let Some((k, s)) = &slowest_fn {
        let _ = writeln!(
            w,
            "| generated functions compile in seconds | {} | slowest single function of chain7 (the only model timed per function): `{k}`, {} of its own; slowest whole module: {} |",
            if *s < 10.0 { "met for chain7" } else { "**missed**" },
            fmt_secs(*s),
            slowest_module.as_ref().map_or("—".to_string(), |(m, t)| format!("`{m}` {}", fmt_secs(*t)))
        );
    }
    if let Some((d, c, g)) = ops7 {
        let sum = d + c + g;
        let _ = writeln!(
            w,
            "| 7-DoF M + C + G ops at most half of SymPy's 29,420 | {} | {} ops (D {} + C {} + G {}) |",
            if sum * 2 <= 29_420 { "met" } else { "**missed**" },
            thousands(sum),
            thousands(d),
            thousands(c),
            thousands(g)
        );
    }
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "### Reference figures for SymPy and CasADi (quoted, not measured by us)\n"
    );
    let _ = writeln!(
        w,
        "For M (full n x n), C (full, Christoffel) and G together, \"measured on this kind of machine\" as the goals \
         state them:\n\n\
         | model | SymPy 1.14 derive + cse | SymPy ops after CSE | CasADi SX ops (cse) | CasADi C at -O3 per call |\n\
         |---|---:|---:|---:|---:|\n\
         | Barrett finger 1 (3 DoF) | 0.9 s | 767 | 1,192 | 125 ns |\n\
         | PUMA 560 | 10.5 s | 6,390 | 8,717 | 1,900 ns |\n\
         | random 7-DoF modified-DH chain, full inertias | 458 s | 29,420 | 17,997 | 4,400 ns |\n\n\
         Our comparable figures: the D + C + G op counts of table 2 (random chains) and of the op-count table above \
         (shipped models; note our Barrett model is the whole 7-coordinate hand, not finger 1 alone), and the \
         generation times of table 2. We did not run SymPy or CasADi.\n"
    );
    let out = root.join("BENCHMARKS.md");
    // the published-robots and microcontroller sections are written by
    // scripts outside this report: keep them as they are
    let old = std::fs::read_to_string(&out).unwrap_or_default();
    for kept in kept_sections(&old) {
        if !md.ends_with("\n\n") {
            md.push('\n');
        }
        md.push_str(kept);
        if !md.ends_with('\n') {
            md.push('\n');
        }
    }
    match std::fs::write(&out, md) {
        Ok(()) => eprintln!("[report] wrote {}", out.display()),
        Err(e) => {
            eprintln!("error: {}: {e}", out.display());
            std::process::exit(3);
        }
    }
}

#[cfg(test)]
mod tests {
    /// Both sections written outside the report are kept, whole, in order,
    /// wherever they stand in the old file.
    #[test]
    fn kept_sections_are_taken_whole() {
        let old = format!(
            "# B\n\n## 1. T\n\nt\n\n{}\n\nx\n| a |\n\n## Goals\n\ng\n\n{}\n\nm\n",
            super::KEPT_SECTIONS[0],
            super::KEPT_SECTIONS[1]
        );
        let kept = super::kept_sections(&old);
        assert_eq!(
            kept,
            [
                format!("{}\n\nx\n| a |\n\n", super::KEPT_SECTIONS[0]),
                format!("{}\n\nm\n", super::KEPT_SECTIONS[1])
            ]
        );
        assert!(super::kept_sections("# B\n").is_empty());
    }
}
