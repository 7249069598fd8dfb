//! `--cost`: the command line's cost model. `stats` lists every candidate
//! form of every choice, the emitted one marked, under the weights given;
//! `generate` writes what those weights choose, names them in the header
//! and in its regenerate command; a weight that does not read is exit 64
//! with a message saying which, and nothing is written.

use crate::common::Scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn modelc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modelc"))
        .current_dir(root())
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The candidate lines `stats` prints under the choice of `kernel`, up to
/// the next choice.
fn candidates<'a>(stats: &'a str, kernel: &str) -> Vec<&'a str> {
    stats
        .lines()
        .skip_while(|l| !l.starts_with(&format!("  {kernel}: ")))
        .skip(1)
        .take_while(|l| l.starts_with("    "))
        .collect()
}

#[test]
fn stats_lists_every_candidate_and_the_cost_flag_changes_the_emitted_one() {
    let default = stdout(&modelc(&["stats", "models/planar_2link.toml", "--quiet"]));
    assert!(
        default.contains("cost model add=1, mul=1, div=4, sqrt=4, call=30, sincos=40, special=50"),
        "{default}"
    );
    // the five forms of the Coriolis matrix, one marked
    let c = candidates(&default, "coriolis_matrix");
    assert_eq!(c.len(), 5, "{default}");
    assert_eq!(c.iter().filter(|l| l.starts_with("    * ")).count(), 1, "{c:#?}");
    assert!(c.iter().all(|l| l.contains(" ops, cost ")), "{c:#?}");
    let g = candidates(&default, "gravity");
    assert_eq!(g.len(), 2, "{default}");
    assert!(g[1].starts_with("    * the Lagrangian terms: "), "{g:#?}");
    // with `sincos` nearly free, the Newton-Euler pass
    let cheap = stdout(&modelc(&[
        "stats",
        "models/planar_2link.toml",
        "--quiet",
        "--cost",
        "sincos=1",
    ]));
    assert!(cheap.contains("sincos=1, special=50"), "{cheap}");
    let g = candidates(&cheap, "gravity");
    assert!(
        g[0].starts_with("    * symbolic recursive Newton-Euler passes: "),
        "{g:#?}"
    );
}

#[test]
fn generate_with_a_cost_model_names_it_and_check_holds_it_to_it() {
    let out = Scratch::new("modelc-cost", "generate");
    let out_s = out.to_str().unwrap();
    let gen = |extra: &[&str]| {
        let mut args = vec!["generate", "--quiet", "--out", out_s];
        args.extend_from_slice(extra);
        args.push("models/planar_2link.toml");
        modelc(&args)
    };
    stdout(&gen(&["--cost", " sincos = 1 , div=4"]));
    let module = std::fs::read_to_string(out.join("src/planar_2link.rs")).unwrap();
    let head: Vec<&str> = module.lines().take(4).collect();
    assert_eq!(
        head[1],
        "// Regenerate with: cargo run -p codegen --bin modelc -- generate \
         --cost add=1,mul=1,div=4,sqrt=4,call=30,sincos=1,special=50 models/planar_2link.toml",
        "{head:#?}"
    );
    assert!(
        head[2].starts_with("// Cost model: add=1, mul=1, div=4, sqrt=4, call=30, sincos=1, special=50 (the default: "),
        "{head:#?}"
    );
    let docs = codegen::internal::rust::unwrap_docs(&module);
    assert!(docs.contains("Computed by symbolic recursive Newton-Euler passes (the Lagrangian terms would take"));
    // the same weights are up to date; the default would change the files
    let same = gen(&["--check", "--cost", "sincos=1"]);
    assert_eq!(same.status.code(), Some(0), "{}", String::from_utf8_lossy(&same.stderr));
    let other = gen(&["--check"]);
    assert_eq!(
        other.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&other.stderr)
    );
    assert!(String::from_utf8_lossy(&other.stderr).contains("stale: "));
}

#[test]
fn a_bad_cost_model_is_exit_64_saying_why_and_writes_nothing() {
    let out = Scratch::new("modelc-cost", "bad");
    let out_s = out.to_str().unwrap();
    for (weights, why) in [
        (
            "sincos=abc",
            "`sincos=abc`: a weight is a whole number from 0 to 1000000",
        ),
        ("call=-1", "`call=-1`: a weight is a whole number from 0 to 1000000"),
        (
            "div=1000001",
            "`div=1000001`: a weight is a whole number from 0 to 1000000",
        ),
        (
            "trig=3",
            "`trig` is not a weight of the cost model; the weights are `add`, `mul`, `div`, `sqrt`, `call`, \
             `sincos`, `special`",
        ),
        ("sincos", "`sincos` is not `name=weight` (e.g. `sincos=35`)"),
        ("mul=2,mul=3", "the weight `mul` is given twice"),
    ] {
        for cmd in [
            vec![
                "generate",
                "--out",
                out_s,
                "--cost",
                weights,
                "models/planar_2link.toml",
            ],
            vec!["stats", "models/planar_2link.toml", "--cost", weights],
        ] {
            let o = modelc(&cmd);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(64), "{cmd:?}: {err}");
            assert!(
                err.starts_with(&format!("error: --cost `{weights}`: {why}\n")),
                "{cmd:?}: {err}"
            );
            assert!(err.contains("= help: e.g. `--cost sincos=10,call=8,div=14`"), "{err}");
            assert!(o.stdout.is_empty(), "{cmd:?}");
        }
    }
    assert_eq!(std::fs::read_dir(&*out).unwrap().count(), 0, "nothing is written");
}
