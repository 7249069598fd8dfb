//! # model-dsl: the front end of the robot-model compiler
//!
//! Reads a model file (TOML), checks it and produces the validated model IR
//! ([`ir::Model`]) that the rest of the compiler consumes. Errors are values
//! ([`Diagnostics`]) carrying file, line, column, the offending source line
//! and a hint; nothing here panics on any input.
//!
//! May depend on: serde, toml, thiserror, codespan-reporting. Must not
//! depend on `codegen` (data flows one way: model-dsl -> sym -> mechanics -> emit).

pub mod ir;

pub use ir::*;

use std::path::Path;

/// All errors found in one model file.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{rendered}")]
pub struct Diagnostics {
    /// The rendered report (no colour): `error: ...` blocks with file:line:col.
    pub rendered: String,
    /// Number of errors.
    pub count: usize,
}

/// Load and validate a model file from disk.
pub fn load_file(path: &Path) -> Result<Model, Diagnostics> {
    let name = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(src) => load_str(&name, &src),
        Err(e) => Err(Diagnostics {
            rendered: format!("error: cannot read model file `{name}`: {e}\n"),
            count: 1,
        }),
    }
}

/// Load and validate a model from source text; `file_name` is used in messages.
pub fn load_str(file_name: &str, _src: &str) -> Result<Model, Diagnostics> {
    Err(Diagnostics {
        rendered: format!("error: {file_name}: parser not implemented yet\n"),
        count: 1,
    })
}
