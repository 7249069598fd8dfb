//! The shipped model files of `models/`, for the integration tests: one
//! loaded by its module name, and the names of those whose outputs ask for
//! a kernel (so a test can require that it covers every model asking for
//! what it checks). Reads the files through `model_dsl` only.

use model_dsl::{Model, Outputs};
use std::path::PathBuf;

/// The folder of the shipped models.
pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// The shipped model `models/<module>.toml`, loaded and validated; panics
/// (these are tests) with the diagnostic when it does not load.
pub fn model(module: &str) -> Model {
    let p = models_dir().join(format!("{module}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The module names, sorted, of the shipped models whose outputs satisfy
/// `asks`.
pub fn asking(asks: impl Fn(&Outputs) -> bool) -> Vec<String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(models_dir())
        .expect("the models folder")
        .map(|e| e.expect("a folder entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut names: Vec<String> = files
        .iter()
        .map(|p| model_dsl::load_file(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .filter(|m| asks(&m.outputs))
        .map(|m| m.module)
        .collect();
    names.sort();
    names
}
