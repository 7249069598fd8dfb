//! The `modelc` command line: exit codes, diagnostics, no half-written output.

use crate::common::Scratch;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn modelc() -> Command {
    // built by cargo for this test run
    let mut c = Command::new(env!("CARGO_BIN_EXE_modelc"));
    c.current_dir(root());
    c
}

fn tmpdir(name: &str) -> Scratch {
    Scratch::new("modelc-test", name)
}

#[test]
fn check_on_a_broken_model_exits_2_with_location_and_writes_nothing() {
    let dir = tmpdir("broken");
    let src = std::fs::read_to_string(root().join("models/planar_2link.toml")).unwrap();
    // break a parameter reference
    let broken = src.replacen("[model]", "[model]\nbogus_key = 1", 1);
    let model = dir.join("broken.toml");
    std::fs::write(&model, broken).unwrap();
    let out = modelc().arg("check").arg(&model).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.toml:"), "{err}");
    assert!(err.contains("bogus_key"), "{err}");
    // generate refuses too, and leaves the output folder untouched
    let gen_out = dir.join("out");
    let out = modelc()
        .args(["generate", "--out"])
        .arg(&gen_out)
        .arg(&model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!gen_out.exists(), "generate wrote output for a broken model");
}

/// Two small models (a rigid chain, a soft needle) given as files: the
/// whole `models/` directory is generated once per test run, by
/// `tests/tests/models/generated_crate.rs`, which also keeps `generated/` fresh.
const SMALL_MODELS: [&str; 2] = ["models/planar_2link.toml", "models/soft_needle_1.toml"];

#[test]
fn generate_twice_is_byte_identical_and_second_run_writes_nothing() {
    let dir = tmpdir("twice");
    let generate = |extra: &[&str]| {
        modelc()
            .args(["generate", "--out"])
            .arg(&dir)
            .args(extra)
            .args(SMALL_MODELS)
            .output()
            .unwrap()
    };
    let out1 = generate(&[]);
    assert!(out1.status.success(), "{}", String::from_utf8_lossy(&out1.stderr));
    assert!(
        String::from_utf8_lossy(&out1.stdout).contains("5 file(s) changed"),
        "lib.rs, a module and a listing per model: {}",
        String::from_utf8_lossy(&out1.stdout)
    );
    let first: Vec<(PathBuf, Vec<u8>)> = walk(&dir);
    assert_eq!(first.len(), 5, "{first:?}");
    let out2 = generate(&[]);
    assert!(out2.status.success());
    assert!(String::from_utf8_lossy(&out2.stdout).contains("0 file(s) changed"));
    assert!(
        first == walk(&dir),
        "the second run produced different bytes (nondeterminism)"
    );
    // a model's module and listing depend on that model only: the same
    // bytes as the committed crate's (lib.rs lists these two models only),
    // but for the header's regenerate line, which names the inputs given
    let regenerate_line_dropped = |b: &[u8]| -> Vec<u8> {
        let text = String::from_utf8_lossy(b);
        let kept: Vec<&str> = text
            .split('\n')
            .filter(|l| !l.starts_with("// Regenerate with: "))
            .collect();
        kept.join("\n").into_bytes()
    };
    for m in SMALL_MODELS {
        let stem = Path::new(m).file_stem().unwrap().to_str().unwrap();
        for rel in [format!("src/{stem}.rs"), format!("equations/{stem}.txt")] {
            let committed = std::fs::read(root().join("generated").join(&rel)).unwrap();
            let (_, bytes) = first
                .iter()
                .find(|(p, _)| p.strip_prefix(&dir).unwrap() == Path::new(&rel))
                .unwrap_or_else(|| panic!("{rel} not generated"));
            assert!(
                regenerate_line_dropped(&committed) == regenerate_line_dropped(bytes),
                "{rel} differs from the committed file (regenerate with `cargo run -p codegen --bin modelc -- generate models/`)"
            );
        }
    }
    // `--check`: 0 when fresh; 1 when a file is stale, naming it, and
    // without rewriting it
    let check = generate(&["--check"]);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let listing = dir.join("equations/planar_2link.txt");
    std::fs::write(&listing, "edited\n").unwrap();
    let check = generate(&["--check"]);
    assert_eq!(check.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&check.stderr);
    assert!(
        stderr.contains("stale: ") && stderr.contains("planar_2link.txt"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&listing).unwrap(), "edited\n");
}

#[test]
fn eval_prints_json() {
    let out = modelc()
        .args([
            "eval",
            "models/barrett_bh282.toml",
            "--output",
            "fk_f1_tip",
            "--json",
            "--q",
        ])
        .arg("0.17453292519943295,0.3490658503988659,0.5235987755982988,0,0,0,0")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let x = v["value"][0][3].as_f64().unwrap();
    assert!((x * 1000.0 - 93.18852554685857).abs() < 1e-9, "{x}");
}

#[test]
fn bad_command_line_exits_64() {
    let out = modelc()
        .args(["eval", "models/barrett_bh282.toml", "--output", "no_such_output"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(64));
}

fn walk(d: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                v.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    v.sort();
    v
}

/// A hand check of a PCC segment (kappa = 10 1/m, phi = 30 deg,
/// arc length 0.1 m): tip at (0.039811, 0.022985, 0.084147) m, i.e.
/// `p = [cos phi (1 - cos kl)/k, sin phi (1 - cos kl)/k, sin(kl)/k]`,
/// evaluated here from that formula, through `--arg` for the arc length.
#[test]
fn eval_takes_named_array_arguments() {
    let out = modelc()
        .args([
            "eval",
            "models/soft_needle_1.toml",
            "--output",
            "shape_needle",
            "--json",
        ])
        .args(["--q", "10,0.5235987755982988", "--arg", "arc=0.1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (k, phi, l) = (10.0f64, 30f64.to_radians(), 0.1f64);
    let want = [
        phi.cos() * (1.0 - (k * l).cos()) / k,
        phi.sin() * (1.0 - (k * l).cos()) / k,
        (k * l).sin() / k,
    ];
    for (i, w) in want.iter().enumerate() {
        let got = v["value"][i].as_f64().unwrap();
        assert!((got - w).abs() < 1e-12, "p[{i}] = {got}, want {w}");
    }
    assert!((want[0] - 0.039811).abs() < 5e-7 && (want[2] - 0.084147).abs() < 5e-7);
    let bad = modelc()
        .args(["eval", "models/soft_needle_1.toml", "--output", "shape_needle"])
        .args(["--q", "10,0.5", "--arg", "arc=x"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(64));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--arg name=v1,v2"));
}

#[test]
fn import_prints_a_model_file_that_check_accepts() {
    let urdf = root().join("models/urdf/puma560.urdf");
    let out = modelc().arg("import").arg(&urdf).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let want = model_dsl::import_str(&urdf.display().to_string(), &std::fs::read_to_string(&urdf).unwrap()).unwrap();
    assert_eq!(text, want);
    assert!(text.contains("[joints.q2]") && text.contains("# ---- joint `q2` (revolute, puma560.urdf line"));
    let dir = tmpdir("import");
    let toml = dir.join("puma560.toml");
    std::fs::write(&toml, &text).unwrap();
    let check = modelc().arg("check").arg(&toml).output().unwrap();
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    // `check` takes the URDF itself too
    assert!(modelc().arg("check").arg(&urdf).output().unwrap().status.success());
}

#[test]
fn import_of_a_bad_urdf_exits_2_with_the_urdf_location() {
    let dir = tmpdir("import_bad");
    let urdf = dir.join("arm.urdf");
    std::fs::write(
        &urdf,
        "<robot name=\"arm\">\n  <link name=\"base\"/>\n  <link name=\"a\"/>\n  <joint name=\"j\" type=\"floating\">\n    <parent link=\"base\"/>\n    <child link=\"a\"/>\n  </joint>\n</robot>\n",
    )
    .unwrap();
    let out = modelc().arg("import").arg(&urdf).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("arm.urdf:4:25"), "{err}");
    assert!(err.contains("a floating base is not supported"), "{err}");
    assert!(out.stdout.is_empty());
    // a model file is not a URDF
    let toml = root().join("models/planar_2link.toml");
    assert_eq!(
        modelc().arg("import").arg(&toml).output().unwrap().status.code(),
        Some(64)
    );
    // a missing file and one that is not a regular file: exit 3, as for `check`
    let missing = dir.join("missing.urdf");
    let out = modelc().arg("import").arg(&missing).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        modelc().arg("check").arg(&missing).output().unwrap().status.code(),
        Some(3)
    );
    let out = modelc().arg("import").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    #[cfg(unix)]
    {
        let fifo = dir.join("pipe.urdf");
        if Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
            // refused without being opened: a blocking open would hang here
            let out = modelc().arg("import").arg(&fifo).output().unwrap();
            assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
        }
    }
}

#[test]
fn import_of_hostile_names_prints_text_that_check_accepts() {
    let dir = tmpdir("import_hostile");
    let robot = "<robot name=\"arm&#10;urdf = &quot;x&quot;&#x2028;[model]\">\n  <link name=\"base\"/>\n  <link name=\"l&quot;1\\\"/>\n  <joint name=\"j&quot;1\" type=\"revolute\">\n    <parent link=\"base\"/>\n    <child link=\"l&quot;1\\\"/>\n  </joint>\n</robot>\n";
    for name in ["arm.urdf", "a\nurdf = \"x\".urdf", "a\u{2028}[model]\r.urdf"] {
        let urdf = dir.join(name);
        if std::fs::write(&urdf, robot).is_err() {
            continue; // a file system that refuses the name
        }
        let out = modelc().arg("import").arg(&urdf).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        for line in text.split(['\n', '\r', '\u{2028}', '\u{2029}', '\u{85}']) {
            assert!(
                !line.starts_with("urdf =") && !line.starts_with("[model]x"),
                "{line:?} in\n{text}"
            );
        }
        assert_eq!(text.matches("[model]\n").count(), 1, "{text}");
        let toml = dir.join("imported.toml");
        std::fs::write(&toml, &text).unwrap();
        let check = modelc().arg("check").arg(&toml).output().unwrap();
        assert!(
            check.status.success(),
            "{}\n{text}",
            String::from_utf8_lossy(&check.stderr)
        );
        // an error of the file names it on one line
        std::fs::write(&urdf, robot.replace("revolute", "floating")).unwrap();
        let out = modelc().arg("import").arg(&urdf).output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(":4:32"), "{err}");
        assert!(err.lines().all(|l| !l.starts_with("urdf")), "{err}");
    }
    // a DOCTYPE is refused where it is
    let urdf = dir.join("dtd.urdf");
    std::fs::write(
        &urdf,
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot>\n<robot name=\"r\"/>\n",
    )
    .unwrap();
    let out = modelc().arg("import").arg(&urdf).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("dtd.urdf:2:1") && err.contains("help: remove the `<!DOCTYPE"),
        "{err}"
    );
}

/// `modelc outputs` lists every `[outputs]` key and `dynamics` name, and
/// every name it lists is one a model file accepts.
#[test]
fn outputs_lists_the_catalogue_a_model_file_accepts() {
    let out = modelc().arg("outputs").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    // the names, by section: per frame first, then the whole-model ones
    let (per_frame, whole) = text.split_once("\nWhole model").expect("two sections");
    let names = |section: &str| -> Vec<String> {
        section
            .lines()
            .filter_map(|l| l.strip_prefix("  "))
            .filter(|l| !l.starts_with(' '))
            .filter_map(|l| l.split_whitespace().next())
            .map(str::to_string)
            .collect()
    };
    let (keys, dynamics) = (names(per_frame), names(whole));
    assert_eq!(keys.len(), model_dsl::FrameOutput::EVERY.len(), "{text}");
    assert_eq!(dynamics.len(), model_dsl::Dynamics::EVERY.len(), "{text}");
    let src = std::fs::read_to_string(root().join("models/planar_2link.toml")).unwrap();
    let base = &src[..src.find("[outputs]").unwrap()];
    let mut tables: Vec<String> = dynamics.iter().map(|d| format!("dynamics = [\"{d}\"]")).collect();
    // the frame keys this arm can have (no closed form, no tendons, ...)
    for k in &keys {
        if ["fk", "jacobian", "static_force", "jacobian_derivative", "ik_numeric"].contains(&k.as_str()) {
            tables.push(format!("{k} = [\"link2\"]"));
        }
    }
    assert_eq!(tables.len(), dynamics.len() + 5, "{text}");
    for t in &tables {
        let m = model_dsl::load_str("planar_2link.toml", &format!("{base}[outputs]\n{t}\n"));
        assert!(
            m.is_ok(),
            "`{t}`, listed by `modelc outputs`, is refused:\n{}",
            m.unwrap_err().rendered
        );
    }
}
