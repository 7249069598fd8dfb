//! The README's "Using modelc from build.rs" steps work as written.
//!
//! A throwaway crate outside the workspace is made of exactly the README's
//! `Cargo.toml` lines (with the `path` pointing at this checkout), its
//! `build.rs`, its `src/lib.rs` and its kernel calls (in a `main`), plus
//! `models/arm.toml`: a copy of `models/planar_2link.toml` renamed `arm`.
//! It is built and run, and the two kernel values are checked against the
//! planar arm's closed forms. Then the model is broken: the build must fail
//! with the CLI's file:line:col diagnostic, printed once, and no panic; and
//! fixed again: the build script must rerun (rerun-if-changed) and succeed.
//! Finally, the README's `Config` example must be the firmware's `build.rs`.

mod nested;

use nested::cargo;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn readme_section() -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme
        .find("## Using modelc from build.rs")
        .expect("README has the build.rs section");
    let rest = &readme[start..];
    let end = rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3);
    rest[..end].to_string()
}

/// The fenced blocks of `text` whose info string is `lang`, in order.
fn blocks(text: &str, lang: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for line in text.lines() {
        match &mut cur {
            None if line == format!("```{lang}") => cur = Some(String::new()),
            Some(b) if line == "```" => {
                out.push(std::mem::take(b));
                cur = None;
            }
            Some(b) => {
                b.push_str(line);
                b.push('\n');
            }
            None => {}
        }
    }
    out
}

#[test]
fn readme_build_rs_steps_work_as_written() {
    let section = readme_section();
    let toml = blocks(&section, "toml");
    let no_run = blocks(&section, "rust,no_run");
    let ignore = blocks(&section, "rust,ignore");
    assert_eq!(
        (toml.len(), no_run.len(), ignore.len()),
        (1, 2, 2),
        "README blocks changed"
    );
    let codegen_line = "codegen = { path = \"../modelc/codegen\" }";
    assert!(toml[0].contains(codegen_line), "{}", toml[0]);
    // generation runs inside the build script: the README must keep telling
    // users to optimise it (cargo builds build scripts at opt-level 0)
    for profile in ["[profile.dev.build-override]", "[profile.release.build-override]"] {
        let at = toml[0]
            .find(profile)
            .unwrap_or_else(|| panic!("README lost `{profile}`"));
        assert!(
            toml[0][at..].lines().nth(1) == Some("opt-level = 3"),
            "`{profile}` must set opt-level = 3:\n{}",
            toml[0]
        );
    }
    let runtime_line = "modelc-runtime = { path = \"../modelc/runtime\" }";
    assert!(toml[0].contains(runtime_line), "{}", toml[0]);
    let deps = toml[0]
        .replace(
            codegen_line,
            &format!(
                "codegen = {{ path = {:?} }}",
                root().join("codegen").display().to_string()
            ),
        )
        .replace(
            runtime_line,
            &format!(
                "modelc-runtime = {{ path = {:?} }}",
                root().join("runtime").display().to_string()
            ),
        );

    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("readme-crate");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::create_dir_all(dir.join("models")).unwrap();
    let write = |p: &str, s: &str| nested::write_if_changed(&dir.join(p), s);
    write(
        "Cargo.toml",
        &format!("[package]\nname = \"arm-user\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n[workspace]\n\n{deps}"),
    );
    write("build.rs", &no_run[0]);
    write("src/lib.rs", &ignore[0]);
    let call = &ignore[1];
    write(
        "src/main.rs",
        &format!(
            "use arm_user::arm;\n\nfn main() {{\n{call}    println!(\"{{}} {{}} {{}} {{}}\", t[0][3], t[1][3], g[0], g[1]);\n}}\n"
        ),
    );
    let planar = std::fs::read_to_string(root().join("models/planar_2link.toml")).unwrap();
    assert!(planar.contains("name = \"planar_2link\""));
    let good = planar.replace("name = \"planar_2link\"", "name = \"arm\"");
    write("models/arm.toml", &good);
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();

    let out = cargo(&dir, &["run", "--quiet"]);
    assert!(
        out.status.success(),
        "README crate failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let vals: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    // Closed forms of models/planar_2link.toml (L1 = 1, L2 = 0.8, lc1 = 0.5,
    // lc2 = 0.4, m1 = 1.2, m2 = 0.9, gravity 9.81 along -y) at the README's
    // q = [0.3, -0.2]: x = L1 c1 + L2 c12, y = L1 s1 + L2 s12,
    // G1 = (m1 lc1 + m2 L1) g c1 + m2 lc2 g c12, G2 = m2 lc2 g c12.
    let (q1, q2, g) = (0.3f64, -0.2f64, 9.81);
    let want = [
        q1.cos() + 0.8 * (q1 + q2).cos(),
        q1.sin() + 0.8 * (q1 + q2).sin(),
        (1.2 * 0.5 + 0.9 * 1.0) * g * q1.cos() + 0.9 * 0.4 * g * (q1 + q2).cos(),
        0.9 * 0.4 * g * (q1 + q2).cos(),
    ];
    assert_eq!(vals.len(), 4);
    for (v, w) in vals.iter().zip(want) {
        // f32 kernels: a few ulps of values of order 1-20
        assert!((v - w).abs() <= 1e-5 * w.abs().max(1.0), "{v} vs {w}");
    }

    // the build script told cargo to watch the model
    let outputs: Vec<String> = std::fs::read_dir(nested::target_dir().join("debug/build"))
        .unwrap()
        .filter_map(|e| std::fs::read_to_string(e.unwrap().path().join("output")).ok())
        .collect();
    assert!(
        outputs
            .iter()
            .any(|o| o.lines().any(|l| l == "cargo:rerun-if-changed=models/arm.toml")),
        "{outputs:?}"
    );

    // a broken model fails the build with the CLI's diagnostic, once
    write(
        "models/arm.toml",
        &good.replace("q2 = \"revolute\"", "q2 = \"revolut\""),
    );
    let out = cargo(&dir, &["build"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "broken model built");
    let bad_path = Path::new("models/arm.toml");
    let cli = codegen::internal::load(&dir.join(bad_path)).unwrap_err().to_string();
    let headline = cli.lines().next().unwrap();
    assert_eq!(headline, "error: unknown joint kind `revolut`");
    assert_eq!(stderr.matches(headline).count(), 1, "{stderr}");
    let line = planar.lines().position(|l| l.starts_with("q2 = ")).unwrap() + 1;
    assert!(stderr.contains(&format!("--> models/arm.toml:{line}:6")), "{stderr}");
    assert!(stderr.contains("= help: did you mean `revolute`?"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    // fixed again: rerun-if-changed reruns the build script, which succeeds
    write("models/arm.toml", &good);
    let out = cargo(&dir, &["build"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn readme_config_example_is_the_firmware_build_rs() {
    let section = readme_section();
    let marker = "<!-- examples/firmware/build.rs -->\n```rust,no_run\n";
    let at = section.find(marker).expect("marker before the Config example") + marker.len();
    let block = &section[at..at + section[at..].find("```").unwrap()];
    let build_rs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("build.rs")).unwrap();
    assert_eq!(block, build_rs);
    // and the firmware includes its kernels the way step 3 says
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    assert!(lib.contains("    include!(concat!(env!(\"OUT_DIR\"), \"/puma560.rs\"));\n"));
    assert!(section.contains("    include!(concat!(env!(\"OUT_DIR\"), \"/arm.rs\"));\n"));
}
