//! Rewrites section 4 of `BENCHMARKS.md` (the Pinocchio and CasADi
//! baselines) from `bench/baselines/RESULTS.md`, leaving the other sections
//! as they are; `bench/baselines/run.sh` calls it after a run. The whole
//! file, with the same section, is what `report` writes.
//!
//! ```sh
//! cargo run -p bench --bin baselines_section
//! ```

fn main() {
    let root = bench::workspace_root();
    let path = root.join("BENCHMARKS.md");
    let md = match std::fs::read_to_string(&path) {
        Ok(md) => md,
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
    };
    let Some(new) = bench::baselines::splice(&md, &bench::baselines::section(&root)) else {
        eprintln!(
            "{}: no baselines section (write the file with `report` first)",
            path.display()
        );
        std::process::exit(1);
    };
    if new != md {
        if let Err(e) = std::fs::write(&path, new) {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
    }
}
