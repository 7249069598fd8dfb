//! `modelc eval` takes only finite numbers and only the arguments the output
//! takes; anything else is a bad command line (exit 64) that says why.

use crate::common::Scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn eval(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modelc"))
        .current_dir(root())
        .arg("eval")
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const NEEDLE: [&str; 3] = ["models/soft_needle_1.toml", "--output", "shape_needle"];

fn needle(rest: &[&str]) -> Output {
    eval(&[&NEEDLE[..], rest].concat())
}

#[test]
fn an_unknown_arg_name_is_refused_listing_the_arguments() {
    let o = needle(&["--q", "10,0.5", "--arg", "arc=0.1", "--arg", "arcc=0.1"]);
    assert_eq!(o.status.code(), Some(64), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("`shape_needle` takes no `--arg arcc=...`"), "{e}");
    assert!(
        e.contains("--q (2 value(s))") && e.contains("--arg arc=... (1 value(s))"),
        "{e}"
    );
    assert!(o.stdout.is_empty(), "printed a value anyway");
}

#[test]
fn a_flag_the_output_does_not_take_is_refused() {
    let o = eval(&[
        "models/planar_2link.toml",
        "--output",
        "fk_link2",
        "--q",
        "1,0.5",
        "--qd",
        "1,2",
    ]);
    assert_eq!(o.status.code(), Some(64), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("`fk_link2` takes no `--qd`") && e.contains("--q (2 value(s))"),
        "{e}"
    );
}

#[test]
fn non_finite_values_are_refused() {
    for q in ["1e400,0.5", "inf,0.5", "-inf,0.5", "NaN,0.5", "10,-1e309"] {
        let o = needle(&["--q", q, "--arg", "arc=0.1"]);
        assert_eq!(o.status.code(), Some(64), "--q {q}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a finite number"), "--q {q}: {}", stderr(&o));
    }
    let o = needle(&["--q", "1e400,0.5", "--arg", "arc=0.1"]);
    assert!(
        stderr(&o).contains("1e400"),
        "the message shows the value: {}",
        stderr(&o)
    );
    for arc in ["arc=1e400", "arc=inf", "arc=nan"] {
        let o = needle(&["--q", "10,0.5", "--arg", arc]);
        assert_eq!(o.status.code(), Some(64), "--arg {arc}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("not a finite number") && e.contains(arc), "--arg {arc}: {e}");
    }
}

#[test]
fn an_argument_given_twice_is_refused() {
    let o = needle(&["--q", "10,0.5", "--arg", "arc=0.1", "--arg", "arc=0.2"]);
    assert_eq!(o.status.code(), Some(64), "{}", stderr(&o));
    assert!(stderr(&o).contains("`arc` is given twice"), "{}", stderr(&o));
    let o = needle(&["--q", "10,0.5", "--arg", "q=10,0.5", "--arg", "arc=0.1"]);
    assert_eq!(o.status.code(), Some(64), "{}", stderr(&o));
    assert!(stderr(&o).contains("`q` is given twice"), "{}", stderr(&o));
}

#[test]
fn valid_arguments_still_evaluate() {
    let a = needle(&["--q", "10,0.5", "--arg", "arc=0.1", "--json"]);
    assert!(a.status.success(), "{}", stderr(&a));
    // `--arg q=...` is the same as `--q`
    let b = needle(&["--arg", "q=10,0.5", "--arg", "arc=0.1", "--json"]);
    assert!(b.status.success(), "{}", stderr(&b));
    assert_eq!(a.stdout, b.stdout);
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert!(v["value"][2].as_f64().unwrap().is_finite());
}

#[test]
fn a_missing_argument_names_its_flag() {
    let o = needle(&["--q", "10,0.5"]);
    assert_eq!(o.status.code(), Some(64), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--arg arc=... with 1 comma-separated values, got 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_fifo_model_is_refused_without_blocking() {
    let dir = Scratch::new("modelc-eval", "fifo");
    let fifo = dir.join("pipe.toml");
    match Command::new("mkfifo").arg(&fifo).status() {
        Ok(s) if s.success() => {}
        _ => {
            eprintln!("skipped: mkfifo is not available");
            return;
        }
    }
    // a blocked open would hang: give up after a while
    let mut child = Command::new(env!("CARGO_BIN_EXE_modelc"))
        .arg("eval")
        .arg(&fifo)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("eval blocked on a FIFO");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("pipe.toml") && stderr(&o).contains("FIFO"),
        "{}",
        stderr(&o)
    );
}
