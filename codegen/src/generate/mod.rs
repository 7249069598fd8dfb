//! The one entry point that turns model files into generated sources, used
//! by the `modelc` CLI, the tests and build scripts alike. Everything is
//! produced in memory first; the `files` layer then writes it, all or
//! nothing, touching only files whose content differs, so unchanged models
//! cause no rebuilds. The `Params` struct and the kernels' docs of a model
//! module are built in `module_items`, the crate root in `crate_root`.

use crate::derive::{derive, derive_with, DeriveError, Derived, Invalid, Limits};
use crate::emit::{listing, rust};
use crate::kernel::choice::Report;
use crate::kernel::{Arg, Kernel, KernelProgram};
use crate::sym::{CostModel, OpCount};
use model_dsl::Model;
use module_items::{op_doc, params_struct};
use quote::{format_ident, quote};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod crate_root;
mod module_items;

/// The generator version written into every `@generated` header.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// A file to write, relative to the output root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFile {
    /// The path, relative to the output root.
    pub path: PathBuf,
    /// The whole file.
    pub contents: String,
}

#[derive(Debug, thiserror::Error)]
/// Why a model could not be generated.
pub enum GenError {
    /// The model file is invalid (rendered diagnostics inside).
    #[error("{0}")]
    Model(#[from] model_dsl::Diagnostics),
    #[error("{file}: cannot derive: {source}")]
    /// The model is valid, but a derivation failed.
    Derive {
        /// Where (`file` or `file:line:col`).
        file: String,
        /// What failed.
        source: DeriveError,
    },
    /// The model cannot be written as Rust (e.g. a constant that is not
    /// finite in the target type), or, an internal error, the emitted code
    /// does not parse.
    #[error("{file}: {msg}")]
    Emit {
        /// The model file.
        file: String,
        /// What went wrong.
        msg: String,
    },
    #[error("{0}")]
    /// A file could not be read or written.
    Io(String),
    /// Two model files give the same module name.
    #[error("error: `{first}` and `{second}` both give the module `{module}`\n  = help: give the models different `name`s or generate them separately")]
    DuplicateModule {
        /// The module name.
        module: String,
        /// The file that gave it first.
        first: String,
        /// The file that gave it again.
        second: String,
    },
}

/// Statistics of one generated kernel.
#[derive(Clone, Debug)]
pub struct KernelStats {
    /// The kernel (function) name.
    pub name: String,
    /// Operations after CSE.
    pub ops: OpCount,
    /// Operations with no sharing at all.
    pub tree_ops: OpCount,
    /// The formulation choices behind the kernel's body.
    pub forms: Vec<Report>,
}

/// One model's generated module.
pub struct ModelOutput {
    /// The module name.
    pub module: String,
    /// The model's description.
    pub description: String,
    /// The Rust module file (no inner attributes; can be `include!`d).
    pub rust: String,
    /// The equation listing.
    pub listing: String,
    /// Per-kernel operation counts.
    pub stats: Vec<KernelStats>,
    /// Time spent deriving.
    pub derive_time: Duration,
    /// Time spent in all, emission included.
    pub total_time: Duration,
}

/// FNV-1a 64-bit hash of the model source, written into headers.
pub fn model_hash(src: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in src.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// `models/x.toml` style display path (parent folder and file name), so
/// headers do not depend on the working directory.
pub fn display_path(p: &Path) -> String {
    let file = p
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    match p.parent().and_then(|d| d.file_name()) {
        Some(d) => format!("{}/{file}", d.to_string_lossy()),
        None => file,
    }
}

/// Load a model file, with diagnostics naming `display_path`.
pub fn load(path: &Path) -> Result<(Model, String), GenError> {
    load_with(path, &model_dsl::Overrides::default())
}

/// [`load`] with settings that replace the file's own (a build script's
/// outputs and precisions), validated by the same passes.
pub fn load_with(path: &Path, ov: &model_dsl::Overrides) -> Result<(Model, String), GenError> {
    // a missing or unreadable file is an I/O error; a file that is not a
    // regular file, too large or not UTF-8 is a bad model (with its offset)
    std::fs::metadata(path).map_err(|e| GenError::Io(format!("{}: {e}", path.display())))?;
    let src = model_dsl::read_model_file(path)?;
    let model = load_text(&path.display().to_string(), &src, ov)?;
    Ok((model, src))
}

/// Load a model from its text with the code generator's checks
/// ([`crate::derive::model_checks`]: formulas that fold to infinity or
/// NaN, frames without closed-form IK), refused at their place in the file
/// (what `check`, the CLI's generators and build.rs all run, so they
/// refuse alike).
fn load_text(file: &str, src: &str, ov: &model_dsl::Overrides) -> Result<Model, GenError> {
    Ok(model_dsl::load_str_checked(
        file,
        src,
        ov,
        &crate::derive::model_checks,
    )?)
}

/// Derive a loaded model (for `eval`, `stats` and tests).
pub fn derive_model<'m>(model: &'m Model, file: &str) -> Result<Derived<'m>, GenError> {
    derive(model).map_err(|source| GenError::Derive {
        file: file.to_string(),
        source,
    })
}

/// `file:line:col` of what a derivation error is about: the definition of
/// the name an `Invalid::NameClash` names or of the coordinate at which a
/// mass matrix is singular (from the model's spans), or the `kinetic`
/// formula of a singular mass matrix given by energies; else `file` (also
/// for a URDF file, whose model's text is the one the importer wrote).
fn locate(file: &str, src: &str, model: &Model, e: &DeriveError) -> String {
    let span = match e {
        DeriveError::Invalid(Invalid::NameClash { name, .. }) => model.span_of(name),
        DeriveError::Singular(s) => s.kinetic.clone().or_else(|| model.span_of(&s.coordinate)),
        _ => None,
    };
    let urdf = Path::new(file)
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("urdf"));
    // spans index the text after a byte-order mark
    let text = src.strip_prefix('\u{feff}').unwrap_or(src);
    match span.and_then(|s| text.get(..s.start)) {
        Some(before) if !urdf => {
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
            format!("{file}:{line}:{col}")
        }
        _ => file.to_string(),
    }
}

/// The CLI's regenerate hint, written into the headers of `generated/`.
pub const CLI_REGENERATE: &str = "cargo run -p codegen --bin modelc -- generate models/";

/// How one model's module is written (everything that is not the model
/// itself). [`generate_loaded`] is the one per-model generation shared by the
/// CLI (`generated/`) and the build.rs API ([`crate::Config`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmitOptions {
    /// Pretty-print with `prettyplease` (after parsing the tokens with
    /// `syn`); `false` writes the raw token stream on one line (faster,
    /// unreadable, still `include!`-able).
    pub format: bool,
    /// The "Regenerate with:" line of the header.
    pub regenerate: String,
    /// What the crate root says it was generated from: the inputs as given
    /// (`models/` by default).
    pub inputs: Vec<String>,
    /// Extra header lines (e.g. the overrides a build script applied).
    pub header_notes: Vec<String>,
    /// The limits of the derivation.
    pub limits: Limits,
    /// The weights formulation choices and cost-lowering rewrites compare
    /// costs by; a model other than the default is named in the header.
    pub cost: CostModel,
    /// Print progress (model, part, elapsed) on stderr.
    pub progress: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            format: true,
            regenerate: CLI_REGENERATE.to_string(),
            inputs: vec!["models/".to_string()],
            header_notes: Vec::new(),
            limits: Limits::default(),
            cost: CostModel::default(),
            progress: false,
        }
    }
}

/// Generate one model's module from its source text, with the model's own
/// settings and the CLI's header (what `generated/` holds).
pub fn generate_model(path: &Path, src: &str) -> Result<ModelOutput, GenError> {
    let model = load_text(&path.display().to_string(), src, &model_dsl::Overrides::default())?;
    generate_loaded(&model, path, src, &EmitOptions::default())
}

/// Generate the module of an already loaded (and possibly adjusted: outputs,
/// precisions, runtime parameters, module name) model. `src` is the model
/// file's text (hashed into the header); `path` names it in messages.
pub fn generate_loaded(model: &Model, path: &Path, src: &str, opts: &EmitOptions) -> Result<ModelOutput, GenError> {
    let start = Instant::now();
    let file = path.display().to_string();
    let t0 = Instant::now();
    let mut report = |part: &str| {
        if opts.progress {
            eprintln!("modelc: {}: {part} ({:.1?})", model.name, t0.elapsed());
        }
    };
    let d = derive_with(model, &opts.limits, &opts.cost, &mut report).map_err(|source| GenError::Derive {
        file: locate(&file, src, model, &source),
        source,
    })?;
    let derive_time = t0.elapsed();
    let shown = display_path(path);
    let emit_err = |e: rust::EmitError| GenError::Emit {
        file: file.clone(),
        msg: e.to_string(),
    };
    // closed-form finger IK: template functions, not kernels
    let iks = crate::derive::closed_form_iks(model).map_err(|msg| GenError::Emit {
        file: file.clone(),
        msg,
    })?;
    // numeric IK: the frames, how many coordinates move each, the limits
    let numeric_iks = rust::numeric_ik_frames(model, &d.cx, &d.kernels, d.low.n());
    let coordinate_limits = rust::coordinate_limits(model, d.low.n());
    let takes_params = d.low.param_syms.iter().any(Option::is_some);
    let mut precisions = model.precisions.clone();
    precisions.sort();
    precisions.dedup();
    // f64 first: it is the reference precision
    precisions.reverse();
    // every kernel lowered once, to the typed program both back ends print
    let programs: Vec<KernelProgram> = d.kernels.iter().map(|k| KernelProgram::new(&d.cx, k)).collect();
    // what the names in the kernel bodies mean, on the first precision module
    let names = rust::names_doc(&d.cx, &programs);
    let mut modules = Vec::new();
    let mut comments = rust::Comments::default();
    for (i, &float) in precisions.iter().enumerate() {
        let ty = rust::float_type(float);
        let modname = format_ident!("{}", rust::float_name(float));
        let params = params_struct(&d, float).map_err(emit_err)?;
        let n = proc_macro2::Literal::usize_unsuffixed(d.low.n());
        // the coordinates' names outside the model (a URDF's joint names), as string literals
        let joint_names = model
            .independent_joints()
            .into_iter()
            .map(|j| proc_macro2::Literal::string(model.joints[j.0].external_name()));
        let mut fns = proc_macro2::TokenStream::new();
        for p in &programs {
            fns.extend(
                rust::program_function(&d.cx, p, float, &op_doc(p.kernel, &d), &mut comments).map_err(emit_err)?,
            );
        }
        let ik_fns = rust::ik_module_items(model, &iks, float).map_err(emit_err)?;
        let numeric_ik_fns = rust::numeric_ik_items(&numeric_iks, &coordinate_limits, d.low.n(), takes_params, float)
            .map_err(emit_err)?;
        let of = if model.module == model.name {
            format!("`{}`", model.module)
        } else {
            format!(
                "`{}` (the model {})",
                model.module,
                crate::derive::code_span(&model.name)
            )
        };
        let mut doc = vec![
            format!("The kernels of {of} in `{ty}`:"),
            module_items::kernel_index(&d, model, rust::float_name(float)),
        ];
        if i == 0 {
            if !names.is_empty() {
                doc.push(names.join("\n"));
            }
        } else if !names.is_empty() {
            doc.push(format!(
                "The names in the kernel bodies are explained in the docs of the sibling module `{}`.",
                rust::float_name(precisions[0])
            ));
        }
        let doc = rust::doc_attrs(&doc);
        // the S_n helpers (soft segments) live in the model's private `special` module
        let special = rust::special_use(&d.cx, &d.kernels, float);
        let items = quote! {
            /// Number of generalized coordinates.
            pub const N: usize = #n;
            /// The coordinates' names in the order of `q`: the joint names of the model file, or the
            /// names a joint's `urdf_name` gives (a URDF's joint names, as in a ROS `joint_states`).
            pub const JOINT_NAMES: [&str; N] = [#(#joint_names),*];
            #params
            #fns
            #ik_fns
            #numeric_ik_fns
        };
        let provider = rust::trig_use(&model.trig, &items);
        modules.push(quote! {
            #doc
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
            pub mod #modname {
                #special
                #provider
                #items
            }
        });
    }
    let special = rust::special_module(&d.cx, &d.kernels, &precisions, &model.trig);
    // moved, not copied: a large model's tokens take hundreds of megabytes
    modules.push(special);
    let body = if opts.format {
        rust::format_items(modules, &comments).map_err(|e| GenError::Emit {
            file: file.clone(),
            msg: format!("internal error, emitted code does not parse: {e}"),
        })?
    } else {
        let mut tokens = proc_macro2::TokenStream::new();
        tokens.extend(modules);
        format!("{}\n", rust::strip_sections(tokens))
    };
    let coords: Vec<String> = d.low.q_names.clone();
    // every line of the header through the one escaping path for text
    let line = |s: &str| rust::clean_line(s);
    let first_line = |s: &str| rust::text_lines(s).into_iter().next().unwrap_or_default();
    let mut notes: String = opts.header_notes.iter().map(|l| format!("// {}\n", line(l))).collect();
    // the default is not named: the same inputs give the same bytes as before
    if opts.cost != CostModel::default() {
        notes.push_str(&format!("// {}\n", cost_note(&opts.cost)));
    }
    let header = format!(
        "// @generated by modelc {VERSION} from {} (model hash fnv1a64:{:016x}). Do not edit.\n\
         // Regenerate with: {}\n\
         {notes}\
         //\n\
         // Model: {} — {}\n\
         // Units: SI (m, rad, kg, s, N). Coordinates q = [{}].\n\n",
        line(&shown),
        model_hash(src),
        line(&opts.regenerate),
        line(&model.name),
        first_line(&model.description),
        line(&coords.join(", "))
    );
    let mut listing_text = String::new();
    listing::comment(
        &mut listing_text,
        "# ",
        &format!(
            "Equations of {} ({}), generated by modelc {VERSION}. Do not edit.",
            line(&model.name),
            line(&shown)
        ),
    );
    listing::comment(
        &mut listing_text,
        "# ",
        &format!(
            "Coordinates q = [{}]; velocities <q>_d, accelerations <q>_dd. Units SI.",
            coords.join(", ")
        ),
    );
    listing_text.push('\n');
    let mut stats = Vec::new();
    for p in &programs {
        let k = p.kernel;
        listing_text.push_str(&listing::program(&d.cx, p));
        listing_text.push('\n');
        stats.push(KernelStats {
            name: k.name.clone(),
            ops: k.op_count(&d.cx),
            tree_ops: k.tree_count(&d.cx),
            forms: k.forms.clone(),
        });
    }
    listing_text.push_str(&crate::emit::ik_listing::finger_iks(model, &iks));
    Ok(ModelOutput {
        module: model.module.clone(),
        description: model.description.clone(),
        rust: format!("{header}{body}"),
        listing: listing_text,
        stats,
        derive_time,
        total_time: start.elapsed(),
    })
}

/// The header line naming a cost model other than the default, e.g.
/// "Cost model: add=1, mul=1, div=4, sqrt=4, call=30, sincos=1, special=50
/// (the default: ...)".
pub fn cost_note(cost: &CostModel) -> String {
    format!("Cost model: {cost} (the default: {}).", CostModel::default())
}

/// The one per-model loop of the CLI, the tests and the build.rs API:
/// read each model file, load it, let `adjust` apply overrides to the
/// model (given its path and text) and say how to emit it, refuse two models giving one module, and
/// generate. Every model is tried and every problem reported; `E` is the
/// caller's error type (problems of `adjust` are already of it).
pub fn generate_each<E: From<GenError>>(
    paths: &[PathBuf],
    adjust: impl FnMut(&mut Model, &Path, &str) -> Result<EmitOptions, Vec<E>>,
) -> Result<Vec<ModelOutput>, Vec<E>> {
    generate_each_loading(paths, |p| load(p).map_err(|e| vec![e.into()]), adjust)
}

/// [`generate_each`] with the caller's `load` (the build.rs API loads with
/// its overrides, and says whose problem a refusal is).
pub fn generate_each_loading<E: From<GenError>>(
    paths: &[PathBuf],
    mut load: impl FnMut(&Path) -> Result<(Model, String), Vec<E>>,
    mut adjust: impl FnMut(&mut Model, &Path, &str) -> Result<EmitOptions, Vec<E>>,
) -> Result<Vec<ModelOutput>, Vec<E>> {
    let mut outs = Vec::new();
    let mut errors: Vec<E> = Vec::new();
    let mut modules: Vec<(String, PathBuf)> = Vec::new();
    for path in paths {
        let (mut model, src) = match load(path) {
            Ok(x) => x,
            Err(mut e) => {
                errors.append(&mut e);
                continue;
            }
        };
        let opts = match adjust(&mut model, path, &src) {
            Ok(o) => o,
            Err(mut e) => {
                errors.append(&mut e);
                continue;
            }
        };
        if let Some((_, first)) = modules.iter().find(|(m, _)| *m == model.module) {
            errors.push(
                GenError::DuplicateModule {
                    module: model.module.clone(),
                    first: first.display().to_string(),
                    second: path.display().to_string(),
                }
                .into(),
            );
            continue;
        }
        modules.push((model.module.clone(), path.clone()));
        match generate_loaded(&model, path, &src, &opts) {
            Ok(o) => outs.push(o),
            Err(e) => errors.push(e.into()),
        }
    }
    if errors.is_empty() {
        Ok(outs)
    } else {
        Err(errors)
    }
}

/// Generate the whole `generated/` crate contents (paths relative to the
/// crate root): `src/lib.rs`, one `src/<model>.rs` per model and
/// `equations/<model>.txt`. All models are checked; all errors are reported.
pub fn generate_crate(models: &[PathBuf]) -> Result<Vec<GeneratedFile>, Vec<GenError>> {
    generate_crate_with(models, &EmitOptions::default())
}

/// [`generate_crate`] with `opts` (limits, progress) for every model.
pub fn generate_crate_with(models: &[PathBuf], opts: &EmitOptions) -> Result<Vec<GeneratedFile>, Vec<GenError>> {
    let outs = generate_each(models, |_, _, _| Ok(opts.clone()))?;
    let mut files = vec![GeneratedFile {
        path: PathBuf::from("src/lib.rs"),
        contents: crate_root::lib_rs(&outs, opts),
    }];
    for o in &outs {
        files.push(GeneratedFile {
            path: PathBuf::from(format!("src/{}.rs", o.module)),
            contents: o.rust.clone(),
        });
        files.push(GeneratedFile {
            path: PathBuf::from(format!("equations/{}.txt", o.module)),
            contents: o.listing.clone(),
        });
    }
    Ok(files)
}

/// Arguments of a kernel by name, for numeric evaluation.
pub fn kernel_args(k: &Kernel) -> Vec<(String, usize)> {
    k.args
        .iter()
        .filter_map(|a| match a {
            Arg::Array { name, syms, .. } => Some((name.clone(), syms.len())),
            Arg::Params { .. } => None,
        })
        .collect()
}
