//! The section of `BENCHMARKS.md` on the optional Pinocchio and CasADi
//! baselines (`bench/baselines/`): the one command, what it installs, and
//! the results of its last run, copied from `bench/baselines/RESULTS.md`
//! (which `bench/baselines/run.sh` writes; nothing here runs it), and
//! [`splice`], with which `run.sh` refreshes that section of `BENCHMARKS.md`
//! alone (the `baselines_section` binary) without rewriting the others.

use std::path::Path;

/// Where `run.sh` writes its results, relative to the workspace root.
pub const RESULTS: &str = "bench/baselines/RESULTS.md";

/// The Markdown section, ending with a blank line.
pub fn section(root: &Path) -> String {
    let mut s = String::from(
        "## 4. Baselines: Pinocchio and CasADi (optional, not in CI)\n\n\
         `bash bench/baselines/run.sh` (with `--native`, a second run with `-march=native` and \
         `-C target-cpu=native`) installs what is missing into a venv under `bench/baselines/build/` — \
         `pip install pin==4.1.0 casadi==3.8.2 example-robot-data==6.0.0 cmeel-urdfdom-headers==3.0.0` \
         (Pinocchio's wheel ships its C++ headers, Boost and its URDF parser; CasADi its code generator, C++ \
         headers and library; `example-robot-data` the published URDFs) — and Debian's `libeigen3-dev` when no \
         Eigen headers are found. For the shipped models it exports each model's joint tree \
         (`cargo run -p bench --bin export_model -- models/<model>.toml`), traces it in CasADi and generates C; \
         for four published arms (Panda, Kinova Jaco 2, UR5, xArm7) it imports the package's URDF unedited \
         (`modelc import`), generates their kernels into `bench/baselines/build/`, and traces Pinocchio's own \
         algorithms on the model Pinocchio's URDF parser builds from the same file in CasADi (C++, \
         `bench/baselines/trace_urdf.cpp`). It builds one C++ harness with Pinocchio (from the exported tree, or \
         from the URDF with `pinocchio::urdf::buildModel`), the CasADi C and the generated kernels (a Rust static \
         library, `bench/baselines/ffi/`, outside the workspace), checks every competitor's values against the \
         generated kernels, times them interleaved and writes \
         [`bench/baselines/RESULTS.md`](bench/baselines/RESULTS.md). \
         `report` copies that file here (without its title); run the script to refresh it.\n\n",
    );
    match std::fs::read_to_string(root.join(RESULTS)) {
        Ok(text) => {
            let body: Vec<&str> = text.lines().skip_while(|l| !l.starts_with("# ")).skip(1).collect();
            s.push_str(body.join("\n").trim());
            s.push_str("\n\n");
        }
        Err(_) => s.push_str("Not run yet.\n\n"),
    }
    s
}

/// The heading that opens the section in `BENCHMARKS.md`.
const HEADING: &str = "## 4. Baselines: Pinocchio and CasADi";

/// `md` with its baselines section (from its heading to the next `## `
/// heading, or the end) replaced by `section`; `None` when `md` has no
/// such heading.
pub fn splice(md: &str, section: &str) -> Option<String> {
    let start = md.find(HEADING)?;
    let after = start + HEADING.len();
    let end = md[after..].find("\n## ").map_or(md.len(), |i| after + i + 1);
    Some(format!("{}{section}{}", &md[..start], &md[end..]))
}

#[cfg(test)]
mod tests {
    /// The committed `BENCHMARKS.md` carries the section as `report` would
    /// write it from the committed results file.
    #[test]
    fn benchmarks_md_has_the_current_baselines_section() {
        let root = crate::workspace_root();
        let md = std::fs::read_to_string(root.join("BENCHMARKS.md")).unwrap_or_default();
        let section = super::section(&root);
        assert!(
            md.contains(&section),
            "BENCHMARKS.md lacks the baselines section of {} (regenerate with `cargo run -p bench --release --bin report`)",
            super::RESULTS
        );
    }

    /// Splicing replaces exactly the section, up to the next heading.
    #[test]
    fn splice_replaces_only_the_section() {
        let md = format!(
            "# T\n\n## 3. X\n\nx\n\n{} (old)\n\nold\n\n## Goals\n\ng\n",
            super::HEADING
        );
        let new = format!("{} (new)\n\nnew\n\n", super::HEADING);
        let got = super::splice(&md, &new).unwrap();
        assert_eq!(got, format!("# T\n\n## 3. X\n\nx\n\n{new}## Goals\n\ng\n"));
        assert_eq!(super::splice("# T\n", &new), None);
        let last = format!("# T\n\n{} (old)\n\nold\n", super::HEADING);
        assert_eq!(super::splice(&last, &new).unwrap(), format!("# T\n\n{new}"));
    }
}
