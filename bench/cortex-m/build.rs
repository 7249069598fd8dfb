//! Copies the `pub mod f32` module of each benchmarked generated model into
//! `$OUT_DIR` twice: unchanged (`use modelc_runtime::trig;`, the fast
//! provider) and with that one line replaced by `use libm as trig;`.
//! Modules generated before that line existed (calling `libm::sincosf` and
//! friends by path) get it, and `trig::` paths, here.
use std::{env, fs, path::PathBuf};

const MODELS: [&str; 3] = ["puma560", "barrett_bh282", "chain7"];
const FAST: &str = "    use modelc_runtime::trig;";
const LIBM: &str = "    use libm as trig;";

fn main() {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let root = manifest.join("../..");
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    for m in MODELS {
        let path = root.join("generated/src").join(format!("{}.rs", m));
        println!("cargo:rerun-if-changed={}", path.display());
        let src = fs::read_to_string(&path).expect("read generated model");
        let lines: Vec<&str> = src.lines().collect();
        let start = lines
            .iter()
            .position(|l| *l == "pub mod f32 {")
            .expect("no `pub mod f32 {` line");
        let len = lines[start..]
            .iter()
            .position(|l| *l == "}")
            .expect("no closing `}` of `pub mod f32`");
        let mut body = lines[start..=start + len].join("\n");
        if !body.contains(FAST) {
            // Generated before the provider line existed: the kernels call
            // `libm::sinf` etc. by path. Route them through `trig` the way
            // the current generator prints them.
            for f in ["sincosf", "sinf", "cosf", "atan2f"] {
                body = body.replace(&format!("libm::{}(", f), &format!("trig::{}(", f));
            }
            body = body.replacen("pub mod f32 {", &format!("pub mod f32 {{\n{}", FAST), 1);
        }
        assert_eq!(body.matches(FAST).count(), 1, "{}: expected one `{}`", m, FAST.trim());
        let head = "#[allow(clippy::all, dead_code, unused)]\n";
        fs::write(out.join(format!("{}_fast.rs", m)), format!("{}{}\n", head, body)).unwrap();
        let libm = body.replacen(FAST, LIBM, 1);
        fs::write(out.join(format!("{}_libm.rs", m)), format!("{}{}\n", head, libm)).unwrap();
    }
}
