//! The build.rs API: compile model files into `$OUT_DIR` from a build script.
//!
//! Modelled on `prost-build`, `bindgen` and `lalrpop`: a one-line entry,
//! [`compile_models`], and a [`Config`] builder for everything else.
//!
//! ```no_run
//! // build.rs
//! fn main() {
//!     if let Err(e) = codegen::compile_models(&["models/arm.toml"]) {
//!         eprintln!("{e}");
//!         std::process::exit(1);
//!     }
//! }
//! ```
//!
//! ```ignore
//! // src/lib.rs: one module per model file, named after the model
//! pub mod arm {
//!     include!(concat!(env!("OUT_DIR"), "/arm.rs"));
//! }
//! let g = arm::f32::gravity(&q);
//! ```
//!
//! What a build gets:
//!
//! - one `$OUT_DIR/<module>.rs` per model (the module name is the model's
//!   `name` in snake_case, or [`Config::module_name`]), holding `pub mod f64`
//!   and/or `pub mod f32` with the kernels. The file has no inner attributes
//!   (`#![...]`), so `include!` accepts it inside any module;
//! - a `cargo:rerun-if-changed=<path>` line for every model file read (and
//!   every folder given, so that new model files are noticed), and for the
//!   URDF file a model file names with `urdf = "robot.urdf"`: the only
//!   other file a model reads. A URDF path (`*.urdf`) is accepted like a
//!   model file: it is read as the model `modelc import` writes for it
//!   (FK and Jacobians of its leaf links, all dynamics; [`Config::outputs`]
//!   chooses others);
//! - files are written only when their content changed, so an unchanged
//!   model does not recompile the crate that includes it;
//! - on a bad model, an [`Error`] whose `Display` (and `Debug`) is exactly the
//!   CLI's rendered file:line:col diagnostics. Print it and exit non-zero as
//!   above (cargo shows the build script's stderr once, under `--- stderr`),
//!   or return it from `fn main() -> Result<(), codegen::Error>`, which
//!   prints `Error: ` and the same text. Nothing panics.
//!
//! The generated code needs `libm` and `modelc-runtime` at run time (both
//! `#![no_std]`): add them to `[dependencies]` and `codegen` to
//! `[build-dependencies]`. The `f32` kernels call the runtime's `trig`
//! (f32 sine and cosine without `f64`; [`Config::trig`] or the model's
//! `trig = "libm"` chooses `libm` or a module of yours instead), a model
//! that asks for `[outputs] ik_numeric` calls its `solve_pose`, and one
//! that asks for `ik_closed_form` returns its `IkSolution` types.
//!
//! There is deliberately no helper macro for the `include!`: a macro would
//! have to live in a crate the firmware depends on at run time, and
//! `codegen` (std, syn, ...) must stay a build-dependency only.
//!
//! The CLI (`modelc generate`, which writes the repository's `generated/`
//! crate) and this API share one per-model generation,
//! [`generate::generate_loaded`](crate::generate::generate_loaded).

// The examples are build scripts: their `fn main` is the point.
#![allow(clippy::needless_doctest_main)]

mod error;
mod outputs;
mod overrides;
#[cfg(test)]
mod tests;

use error::ConfigProblem;
pub use error::{Error, Problem, ProblemKind};
pub use outputs::{Dynamics, FrameOutput, OutputSet};

use crate::files;
use crate::generate::{self, EmitOptions, GeneratedFile};
use crate::{CostModel, Limits};
use model_dsl::Precision;
use std::panic::Location;
use std::path::{Path, PathBuf};

/// Compile model files (or folders of `*.toml` model files) into `$OUT_DIR`
/// with the default [`Config`]: the precisions and outputs the model files
/// ask for, formatted output, `cargo:rerun-if-changed` lines.
///
/// Returns the paths of the generated Rust files, in input order.
pub fn compile_models<P: AsRef<Path>>(models: &[P]) -> Result<Vec<PathBuf>, Error> {
    Config::new().compile(models)
}

/// A value given in build.rs, with the call site that gave it (for messages).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Given<T> {
    pub(crate) value: T,
    pub(crate) at: &'static Location<'static>,
}

/// Options of a build-script compilation. Start from [`Config::new`] (the
/// model files' own settings), change what you need, then
/// [`compile`](Config::compile).
///
/// ```no_run
/// use codegen::{Config, Dynamics, OutputSet, Precision};
/// // build.rs
/// fn main() {
///     let r = Config::new()
///         .precisions(&[Precision::F32])
///         .outputs(OutputSet::new().fk(&["link6"]).dynamics(&[Dynamics::Gravity]))
///         .runtime_params(&["d4"])
///         .module_name("arm")
///         .compile(&["../models/puma560.toml"]);
///     if let Err(e) = r {
///         eprintln!("{e}");
///         std::process::exit(1);
///     }
/// }
/// ```
#[derive(Clone, Debug)]
pub struct Config {
    out_dir: Option<PathBuf>,
    precisions: Option<Given<Vec<Precision>>>,
    outputs: Option<Given<OutputSet>>,
    runtime: Vec<Given<String>>,
    format: bool,
    module_name: Option<Given<String>>,
    trig: Option<Given<String>>,
    cargo_metadata: bool,
    equations: bool,
    limits: Limits,
    cost: CostModel,
}

impl Default for Config {
    fn default() -> Self {
        Self::new()
    }
}

impl Config {
    /// The model files' own precisions, outputs and parameters; output into
    /// `$OUT_DIR`; formatted; `cargo:` lines on.
    pub fn new() -> Self {
        Config {
            out_dir: None,
            precisions: None,
            outputs: None,
            runtime: Vec::new(),
            format: true,
            module_name: None,
            trig: None,
            cargo_metadata: true,
            equations: false,
            limits: Limits::default(),
            cost: CostModel::default(),
        }
    }

    /// Write into `dir` instead of `$OUT_DIR` (created if missing).
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Generate these precisions (`pub mod f32` / `pub mod f64`) instead of
    /// the model's `precisions`. An empty list is an error.
    #[track_caller]
    pub fn precisions(mut self, precisions: &[Precision]) -> Self {
        self.precisions = Some(Given {
            value: precisions.to_vec(),
            at: Location::caller(),
        });
        self
    }

    /// Generate exactly these outputs instead of the model's `[outputs]`.
    /// The set is read as that table by the model file's own front end
    /// ([`OutputSet::table`], [`model_dsl::Overrides`]): what the file
    /// would refuse is refused with the same message, placed in the set's
    /// table under this call's `file:line:col`.
    #[track_caller]
    pub fn outputs(mut self, outputs: OutputSet) -> Self {
        self.outputs = Some(Given {
            value: outputs,
            at: Location::caller(),
        });
        self
    }

    /// Make these parameters runtime: fields of the generated `Params`
    /// struct (whose `Default` holds the model file's values) passed to
    /// every kernel, instead of constants folded into the code. Parameters
    /// the file already marks `runtime = true` stay runtime. May be called
    /// several times; every name must be a parameter of every model compiled.
    #[track_caller]
    pub fn runtime_params(mut self, names: &[&str]) -> Self {
        let at = Location::caller();
        self.runtime.extend(names.iter().map(|n| Given {
            value: n.to_string(),
            at,
        }));
        self
    }

    /// Pretty-print the output (default `true`); `false` writes the raw token
    /// stream (faster for very large models, unreadable).
    pub fn format(mut self, on: bool) -> Self {
        self.format = on;
        self
    }

    /// Name the module (and the file `<name>.rs`) instead of the model's
    /// snake_case name. Only valid when compiling a single model.
    #[track_caller]
    pub fn module_name(mut self, name: &str) -> Self {
        self.module_name = Some(Given {
            value: name.to_string(),
            at: Location::caller(),
        });
        self
    }

    /// The `f32` kernels' trigonometry provider instead of the model's
    /// `[model] trig`, spelled as in the model file and checked by the same
    /// rule: `"fast"` (`modelc_runtime::trig`, f32 and integer arithmetic
    /// only: the default), `"libm"`, or the absolute path of a module of
    /// yours offering `sinf`, `cosf`, `sincosf` and `atan2f` with the
    /// signatures of `modelc_runtime::trig` (a CMSIS-DSP or CORDIC
    /// wrapper), e.g. `"crate::board::trig"`.
    #[track_caller]
    pub fn trig(mut self, provider: &str) -> Self {
        self.trig = Some(Given {
            value: provider.to_string(),
            at: Location::caller(),
        });
        self
    }

    /// Print `cargo:rerun-if-changed` lines (default `true`; turn off when
    /// not running inside a build script).
    pub fn cargo_metadata(mut self, on: bool) -> Self {
        self.cargo_metadata = on;
        self
    }

    /// Bound each model's derivation ([`Limits`]: node budgets, a time
    /// limit); a model past a limit is an error naming the kernel and the
    /// limit, with the outputs that stay cheap.
    pub fn limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// Weigh operations by `cost` wherever the generator compares costs:
    /// which of a quantity's equal forms is emitted, and the rewrites kept
    /// only when they lower the cost (shared factor and term pairs, angle
    /// sums, common factors). The default ([`CostModel::default`]: a lone
    /// `sin`, `cos` or `atan2` call 30 additions, a `sincos` 40, a division
    /// or square root 4, a special function 50, an addition or
    /// multiplication 1) gives the code `modelc generate` gives; another
    /// model is named in each generated file's header. Every form computes
    /// the same values: only the operations differ.
    ///
    /// ```no_run
    /// use codegen::{Config, CostModel};
    /// // a target whose trigonometry is cheap (a CORDIC unit) and division dear
    /// let cost = CostModel { call: 8, sincos: 10, div: 14, ..CostModel::default() };
    /// // or from the command line's text: "call=8, sincos=10, div=14".parse().unwrap()
    /// Config::new().cost_model(cost).compile(&["models/arm.toml"]).unwrap();
    /// ```
    pub fn cost_model(mut self, cost: CostModel) -> Self {
        self.cost = cost;
        self
    }

    /// Also write each model's equation listing to `<module>.equations.txt`
    /// (default `false`).
    pub fn equations(mut self, on: bool) -> Self {
        self.equations = on;
        self
    }

    /// Compile the model files (or folders of them) and write the results
    /// into the output directory, touching only files whose content
    /// changed. Returns the paths of the Rust files, in input order. All
    /// models are checked and all errors reported; nothing is written if
    /// any model fails.
    pub fn compile<P: AsRef<Path>>(&self, models: &[P]) -> Result<Vec<PathBuf>, Error> {
        let inputs: Vec<PathBuf> = models.iter().map(|p| p.as_ref().to_path_buf()).collect();
        if self.cargo_metadata {
            // before anything can fail: a fixed model must trigger a rerun
            for i in &inputs {
                println!("cargo:rerun-if-changed={}", i.display());
            }
        }
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => match std::env::var_os("OUT_DIR") {
                Some(d) => PathBuf::from(d),
                None => {
                    return Err(Error::one(Problem::from(ConfigProblem {
                        message: "`OUT_DIR` is not set".into(),
                        at: None,
                        notes: vec![
                            "help: `compile_models` is meant to run from a build script (cargo sets `OUT_DIR`); \
                             elsewhere use `Config::new().out_dir(..)`"
                                .into(),
                        ],
                    })))
                }
            },
        };
        let files = self.generate_files(&inputs, self.cargo_metadata)?;
        files::write_if_changed(&out_dir, &files).map_err(|e| Error::one(e.into()))?;
        Ok(files
            .iter()
            .filter(|f| f.path.extension().is_some_and(|x| x == "rs"))
            .map(|f| out_dir.join(&f.path))
            .collect())
    }

    /// Generate in memory: the files [`compile`](Config::compile) would write
    /// (paths relative to the output directory). Prints nothing.
    pub fn generate(&self, models: &[PathBuf]) -> Result<Vec<GeneratedFile>, Error> {
        self.generate_files(models, false)
    }

    fn generate_files(&self, models: &[PathBuf], cargo_metadata: bool) -> Result<Vec<GeneratedFile>, Error> {
        let mut problems = Vec::new();
        let files = match files::expand_inputs(models) {
            Ok(f) => f,
            Err(e) => return Err(Error::one(e.into())),
        };
        // as the CLI: nothing to compile is a mistake, not an empty success
        if files.is_empty() {
            return Err(Error::one(Problem::from(ConfigProblem {
                message: if models.is_empty() {
                    "no model files given".into()
                } else {
                    "the folders given hold no model files (`*.toml`)".into()
                },
                at: None,
                notes: vec![
                    "help: pass the paths of model files (`*.toml`, `*.urdf`) or of folders holding them".into(),
                ],
            })));
        }
        if cargo_metadata {
            // the model files of folders given (the folders themselves are already listed)
            for f in files.iter().filter(|f| !models.contains(f)) {
                println!("cargo:rerun-if-changed={}", f.display());
            }
            // the URDF files that model files name with `urdf = "..."`
            for f in &files {
                for d in model_dsl::model_dependencies(f) {
                    println!("cargo:rerun-if-changed={}", d.display());
                }
            }
        }
        if let Some(m) = &self.module_name {
            if files.len() != 1 {
                problems.push(Problem::from(ConfigProblem {
                    message: format!(
                        "`Config::module_name(\"{}\")` needs exactly one model, but {} were given",
                        m.value,
                        files.len()
                    ),
                    at: Some(m.at),
                    notes: vec!["help: compile each model with its own `Config`".into()],
                }));
            } else if let Some(why) = model_dsl::names::module_name_problem(&m.value) {
                problems.push(Problem::from(ConfigProblem {
                    message: format!("`{}` cannot be a module name: {why}", m.value),
                    at: Some(m.at),
                    notes: vec!["help: use a snake_case Rust identifier such as `arm`".into()],
                }));
            }
        }
        if let Some(p) = &self.precisions {
            if p.value.is_empty() {
                problems.push(Problem::from(ConfigProblem {
                    message: "`Config::precisions` is empty: nothing would be generated".into(),
                    at: Some(p.at),
                    notes: vec!["help: pass `&[Precision::F32]`, `&[Precision::F64]` or both".into()],
                }));
            }
        }
        if let Some(o) = &self.outputs {
            if o.value.is_empty() {
                problems.push(Problem::from(ConfigProblem {
                    message: "`Config::outputs` selects nothing: no kernel would be generated".into(),
                    at: Some(o.at),
                    notes: vec!["help: e.g. `OutputSet::new().fk(&[\"tool\"]).dynamics(&[Dynamics::Gravity])`".into()],
                }));
            }
        }
        if !problems.is_empty() {
            return Err(Error { problems });
        }
        let ov = overrides::front_end(self);
        // a refusal the file alone does not give is the override's
        let load = |p: &Path| match generate::load_with(p, &ov) {
            Ok(x) => Ok(x),
            Err(e) if ov != model_dsl::Overrides::new() && generate::load(p).is_ok() => {
                Err(vec![Problem::config_text(e.to_string().trim_end())])
            }
            Err(e) => Err(vec![Problem::from(e)]),
        };
        let outs = generate::generate_each_loading(&files, load, |model, path, _| {
            Ok(EmitOptions {
                format: self.format,
                regenerate: "cargo build (build.rs calls codegen::compile_models / codegen::Config)".into(),
                header_notes: overrides::apply(self, model, path)?,
                limits: self.limits.clone(),
                cost: self.cost,
                progress: false,
                ..EmitOptions::default()
            })
        })
        .map_err(|problems| Error { problems })?;
        let mut out = Vec::new();
        for o in outs {
            out.push(GeneratedFile {
                path: PathBuf::from(format!("{}.rs", o.module)),
                contents: o.rust,
            });
            if self.equations {
                out.push(GeneratedFile {
                    path: PathBuf::from(format!("{}.equations.txt", o.module)),
                    contents: o.listing,
                });
            }
        }
        Ok(out)
    }
}
