#![doc = include_str!("../README.md")]
//!
//! # Crate layout
//!
//! - [`ir`]: the validated model IR the rest of the compiler consumes.
//! - [`catalogue`]: every output a model can ask for, in one table (name,
//!   kind, needs, kernels, doc), read by `outputs`, the IR and the compiler.
//! - [`names`]: the naming policy (which names a file may use, how they
//!   become Rust identifiers), shared with the code generator.
//! - `raw`: serde structs of the file as written (with spans).
//! - `schema`: TOML syntax and schema (unknown/missing key, wrong type) errors.
//! - `expr`, `units`, `numeric`: the expression language, units and
//!   dimension checks of numeric fields.
//! - [`formula`]: the span-carrying expression tree of energy expressions
//!   (and of any later quantity of the coordinates); `energies` validates
//!   the `[lagrangian]` section into it, `quadratic` checks its kinetic energy.
//! - `params`, `joints`, `frames`, `inertia`, `soft`, `outputs`: validation
//!   and lowering of each part of the file; `lower` runs them in order.
//! - `diag`: diagnostics, rendered with codespan-reporting.
//! - `urdf`: URDF input ([`import_str`], `.urdf` paths, the `urdf` key).
//! - `overrides`: a build script's settings in place of the file's keys
//!   ([`Overrides`]: outputs and precisions), read by the same passes.
//!
//! The front end only reads: it checks what the file says, not what can
//! be derived from it. Checks that need the mechanics (formulas that fold
//! to no finite value, frames without closed-form inverse kinematics) are
//! the code generator's, passed to [`load_str_checked`] as a [`Check`] and
//! reported like the loader's own errors.
//!
//! Entry points: [`load_file`], [`load_bytes`], [`load_str`], and
//! [`read_model_file`] for loaders that read files themselves;
//! [`import_str`] and [`model_dependencies`] for URDF input.
//!
//! May depend on: serde, toml, thiserror, codespan-reporting, roxmltree. Must not
//! depend on `codegen` (data flows one way: model-dsl -> sym -> mechanics -> emit).

pub mod catalogue;
pub mod formula;
pub mod ir;
pub mod names;
pub mod tendon_ir;
pub mod trig;

mod ctx;
mod diag;
mod energies;
mod expr;
mod frames;
mod inertia;
mod joints;
mod lower;
mod numeric;
mod outputs;
mod overrides;
mod params;
mod quadratic;
mod raw;
mod rolling;
mod schema;
mod soft;
mod tendons;
mod unit_parse;
mod units;
mod urdf;

pub use diag::{Diagnostic, Diagnostics, Finding};
pub use formula::{Energies, Exponent, Formula, FormulaNode, Func, Inputs};
pub use ir::*;
pub use overrides::Overrides;
pub use tendon_ir::{Routing, Tendon};
pub use trig::Trig;
pub use urdf::import_str;

use std::path::Path;

/// The UTF-8 byte-order mark some editors put at the start of a file.
const BOM: &str = "\u{feff}";

/// Largest model file read (bytes); models are a few kilobytes.
const MAX_FILE_BYTES: u64 = 64 << 20;

/// Load and validate a model file from disk: [`read_model_file`]'s checks
/// (a regular file, UTF-8), then [`load_bytes`]. Byte offsets in the
/// diagnostics index the file's bytes. A path ending in `.urdf` is a URDF
/// file, loaded as the model file [`import_str`] writes for it.
pub fn load_file(path: &Path) -> Result<Model, Diagnostics> {
    load_file_with(path, &Overrides::default())
}

/// [`load_file`] with settings that replace the file's own (see
/// [`load_str_with`]).
pub fn load_file_with(path: &Path, ov: &Overrides) -> Result<Model, Diagnostics> {
    let name = path.display().to_string();
    if is_urdf(path) {
        return load_str_with(&name, &read_model_file(path)?, ov);
    }
    let bytes = read_bytes(path)?;
    match std::str::from_utf8(&bytes) {
        Ok(src) => load_str_with(&name, src, ov),
        Err(e) => Err(utf8_error(&name, &bytes, e)),
    }
}

/// Read a model file's text, for callers that load it with [`load_str`]
/// themselves (the code generator's loader): the path must be a regular
/// file (a FIFO or device is refused without opening it for a blocking
/// read), at most 64 MiB, and valid UTF-8 (else a diagnostic at the first
/// invalid byte); a leading byte-order mark is removed, so offsets and
/// columns in later diagnostics are those an editor shows.
///
/// A path ending in `.urdf` is a URDF file: its text is the model file
/// [`import_str`] writes for it (URDF errors are diagnostics in the URDF).
pub fn read_model_file(path: &Path) -> Result<String, Diagnostics> {
    let name = path.display().to_string();
    if is_urdf(path) {
        return import_str(&name, &read_text(path)?);
    }
    read_text(path)
}

/// Whether a path names a URDF file (`*.urdf`, any case).
fn is_urdf(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// The files a model file reads besides itself, for build scripts'
/// `cargo:rerun-if-changed`: the URDF named by its `urdf` key (resolved
/// against the model file's folder), if it has one. A file that cannot be
/// read or parsed has none (loading it reports the error).
pub fn model_dependencies(path: &Path) -> Vec<std::path::PathBuf> {
    if is_urdf(path) {
        return Vec::new();
    }
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(table) = text.parse::<toml::Table>() else {
        return Vec::new();
    };
    match table.get("urdf").and_then(|v| v.as_str()) {
        Some(u) => vec![urdf_path(&path.display().to_string(), u)],
        None => Vec::new(),
    }
}

/// The URDF named by a model file's `urdf` key: relative to the folder of
/// the model file (as named to the loader).
fn urdf_path(model_file: &str, urdf: &str) -> std::path::PathBuf {
    let u = Path::new(urdf);
    match Path::new(model_file).parent() {
        Some(dir) if u.is_relative() => dir.join(u),
        _ => u.to_path_buf(),
    }
}

/// A UTF-8 text file without its byte-order mark.
fn read_text(path: &Path) -> Result<String, Diagnostics> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    match String::from_utf8(bytes) {
        Ok(mut s) => {
            if s.starts_with(BOM) {
                s.drain(..BOM.len());
            }
            Ok(s)
        }
        Err(e) => Err(utf8_error(&name, e.as_bytes(), e.utf8_error())),
    }
}

/// `O_NONBLOCK` where its value is known: opening a FIFO for reading then
/// returns at once instead of waiting for a writer.
#[cfg(unix)]
fn nonblocking(o: &mut std::fs::OpenOptions) {
    use std::os::unix::fs::OpenOptionsExt;
    #[cfg(any(
        target_os = "macos",
        target_os = "ios",
        target_os = "freebsd",
        target_os = "netbsd",
        target_os = "openbsd",
        target_os = "dragonfly"
    ))]
    o.custom_flags(0x0004);
    #[cfg(all(
        any(target_os = "linux", target_os = "android"),
        any(
            target_arch = "x86",
            target_arch = "x86_64",
            target_arch = "arm",
            target_arch = "aarch64",
            target_arch = "riscv32",
            target_arch = "riscv64",
            target_arch = "powerpc",
            target_arch = "powerpc64",
            target_arch = "s390x",
            target_arch = "loongarch64"
        )
    ))]
    o.custom_flags(0o4000);
    let _ = o;
}

#[cfg(not(unix))]
fn nonblocking(_: &mut std::fs::OpenOptions) {}

/// The bytes of a regular file (checked before and after opening).
fn read_bytes(path: &Path) -> Result<Vec<u8>, Diagnostics> {
    use std::io::Read;
    let name = path.display().to_string();
    let cannot = |e: std::io::Error| {
        diag::plain(
            &name,
            format!("cannot read model file `{name}`: {e}"),
            "check the path; model files are TOML text files (`*.toml`)",
        )
    };
    let not_regular = || {
        diag::plain(
            &name,
            format!("`{name}` is not a regular file"),
            "give the path of a model file (a directory, FIFO or device cannot be read as one)",
        )
    };
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    nonblocking(&mut options);
    let mut file = options.open(path).map_err(cannot)?;
    // The path may have been replaced between the two calls.
    let meta = file.metadata().map_err(cannot)?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(diag::plain(
            &name,
            format!("model file `{name}` is too large ({} bytes)", meta.len()),
            "a model file is at most 64 MiB",
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.by_ref()
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(diag::plain(
            &name,
            format!("model file `{name}` is too large"),
            "a model file is at most 64 MiB",
        ));
    }
    Ok(bytes)
}

/// Load and validate a model from the bytes of a file; `file_name` is used
/// in messages. Text that is not UTF-8 is an error located at the first
/// invalid byte (line, column and byte offset); otherwise as [`load_str`].
pub fn load_bytes(file_name: &str, bytes: &[u8]) -> Result<Model, Diagnostics> {
    match std::str::from_utf8(bytes) {
        Ok(src) => load_str(file_name, src),
        Err(e) => Err(utf8_error(file_name, bytes, e)),
    }
}

/// The diagnostic for bytes that are not UTF-8, shown in the text decoded
/// with replacement characters.
fn utf8_error(file_name: &str, bytes: &[u8], e: std::str::Utf8Error) -> Diagnostics {
    let bom = if bytes.starts_with(BOM.as_bytes()) {
        BOM.len()
    } else {
        0
    };
    let at = e.valid_up_to();
    let bad_len = e.error_len().unwrap_or(bytes.len() - at).max(1);
    let bad: Vec<String> = bytes[at..(at + bad_len).min(bytes.len())]
        .iter()
        .map(|b| format!("0x{b:02X}"))
        .collect();
    let text = String::from_utf8_lossy(&bytes[bom..]);
    let here = at - bom;
    // The replacement character stands for the invalid bytes.
    let d = diag::Diag::new(format!("the file is not valid UTF-8 (at byte offset {at})"))
        .at(
            here..here + '\u{fffd}'.len_utf8(),
            format!("byte{} {} here", if bad.len() == 1 { "" } else { "s" }, bad.join(" ")),
        )
        .help("save the model file as UTF-8 (this looks like another encoding, e.g. Latin-1 or UTF-16)");
    let mut out = diag::render(file_name, &text, vec![d]);
    out.items[0].span = Some(at..at + bad_len);
    out
}

/// Load and validate a model from source text; `file_name` is used in messages.
///
/// A leading byte-order mark is ignored (columns count from the character
/// after it; byte offsets still index `src`). Stages: TOML syntax (stops
/// at the first error), schema (every unknown key, missing key and wrong
/// type of the file), then validation (every remaining error). A later
/// stage runs only when the earlier ones found nothing, so one mistake is
/// not reported twice.
pub fn load_str(file_name: &str, src: &str) -> Result<Model, Diagnostics> {
    load_str_with(file_name, src, &Overrides::default())
}

/// [`load_str`] with settings that replace the file's own ([`Overrides`]:
/// a build script's `[outputs]` and precisions), validated by the same passes as the
/// file's; errors in an override are rendered against its own text.
pub fn load_str_with(file_name: &str, src: &str, ov: &Overrides) -> Result<Model, Diagnostics> {
    load_str_checked(file_name, src, ov, &|_| Vec::new())
}

/// A check that a later pass runs on a loaded model (the code generator's
/// folding of formulas, its closed-form IK analysis): what it finds is
/// reported as the loader's own errors are, at their place in the file or
/// in a build script's override.
pub type Check<'a> = &'a dyn Fn(&Model) -> Vec<Finding>;

/// [`load_str_with`], then `check` on the loaded model: its findings are
/// the load's errors (rendered as the loader's own), so every caller that
/// loads with the same check accepts and refuses the same files.
pub fn load_str_checked(file_name: &str, src: &str, ov: &Overrides, check: Check) -> Result<Model, Diagnostics> {
    match src.strip_prefix(BOM) {
        Some(text) => load_text(file_name, text, ov, check).map_err(|d| d.shifted(BOM.len())),
        None => load_text(file_name, src, ov, check),
    }
}

/// The model, unless `check` finds something in it.
fn checked(model: Model, check: Check) -> Result<Model, Vec<diag::Diag>> {
    let found = check(&model);
    if found.is_empty() {
        Ok(model)
    } else {
        Err(found.into_iter().map(Finding::diag).collect())
    }
}

/// Lower a parsed, schema-checked file, with an override spliced in.
fn lower_with(
    file_name: &str,
    text: &str,
    mut raw: raw::RawFile,
    ov: &Overrides,
    check: Check,
) -> Result<Model, Diagnostics> {
    overrides::apply_precisions(&mut raw, ov);
    match overrides::splice(&mut raw, text, ov)? {
        None => lower::lower(file_name, text, &raw)
            .and_then(|m| checked(m, check))
            .map_err(|d| diag::render(file_name, text, d)),
        Some(s) => lower::lower(file_name, &s.text, &raw)
            .and_then(|m| checked(m, check))
            .map_err(|d| s.render(file_name, d)),
    }
}

fn load_text(file_name: &str, src: &str, ov: &Overrides, check: Check) -> Result<Model, Diagnostics> {
    if src.trim().is_empty() {
        let d = diag::Diag::new("the model file is empty")
            .at(0..0, "nothing here")
            .help("a model needs at least\n[model]\nname = \"my_robot\"\nand one [[chain]] or [[frame]]; see model-dsl/README.md");
        return Err(diag::render(file_name, src, vec![d]));
    }
    let raw: raw::RawFile = match toml::from_str(src) {
        Ok(r) => r,
        Err(e) => return Err(diag::render(file_name, src, vec![schema::toml_error(&e, src)])),
    };
    if let Some(u) = &raw.urdf {
        return load_with_urdf(file_name, src, u, ov, check);
    }
    let mut errors = Vec::new();
    schema::collect(&raw, src, &mut errors);
    if !errors.is_empty() {
        return Err(diag::render(file_name, src, errors));
    }
    lower_with(file_name, src, raw, ov, check)
}

/// A model file with `urdf = "robot.urdf"`: the file's text followed by
/// the URDF's frames and joints as [`import_str`] writes them, loaded as
/// one model file. Errors in the URDF are diagnostics in the URDF.
fn load_with_urdf(
    file_name: &str,
    src: &str,
    u: &raw::Spanned<String>,
    ov: &Overrides,
    check: Check,
) -> Result<Model, Diagnostics> {
    let path = urdf_path(file_name, u.get_ref());
    let shown = path.display().to_string();
    let urdf_src = match read_text(&path) {
        Ok(t) => t,
        Err(e) => {
            let d = diag::Diag::new(format!("cannot read the URDF file `{shown}`"))
                .at(u.span(), "named here")
                .note(
                    e.rendered
                        .lines()
                        .next()
                        .unwrap_or("")
                        .trim_start_matches("error: ")
                        .replace("model file ", ""),
                )
                .help("the path is relative to the folder of this model file");
            return Err(diag::render(file_name, src, vec![d]));
        }
    };
    let body = urdf::body_str(&shown, &urdf_src)?;
    let combined = format!(
        "{src}\n\n# ---- from the URDF file `{}` ----\n{}",
        urdf::comment_text(&shown),
        body.text
    );
    let start = combined.len() - body.text.len();
    let context = format!(
        "the model file `{file_name}` names this URDF (`urdf = ...`): its links and joints are read after the model file's own text"
    );
    // errors wholly in the URDF's part are rendered in the URDF, the
    // others in the model file (with notes on where their labels in the
    // URDF are)
    let split = |d: Vec<diag::Diag>, render: &dyn Fn(Vec<diag::Diag>) -> Diagnostics| {
        let (theirs, mine): (Vec<_>, Vec<_>) = d.into_iter().partition(|d| {
            !d.labels.is_empty()
                && d.labels
                    .iter()
                    .all(|l| l.0.start >= start && l.0.start <= combined.len())
        });
        let mine: Vec<_> = mine
            .into_iter()
            .map(|d| urdf::in_model_file(&body, start, (&shown, &urdf_src), d))
            .collect();
        let theirs: Vec<_> = theirs
            .into_iter()
            .map(|d| urdf::in_urdf(&body, start, Some(context.clone()), d))
            .collect();
        match (mine.is_empty(), theirs.is_empty()) {
            (false, true) => render(mine),
            (true, false) => diag::render(&shown, &urdf_src, theirs),
            _ => diag::join(render(mine), diag::render(&shown, &urdf_src, theirs)),
        }
    };
    let raw: raw::RawFile = match toml::from_str(&combined) {
        Ok(r) => r,
        Err(e) => {
            let d = vec![schema::toml_error(&e, &combined)];
            return Err(split(d, &|d| diag::render(file_name, &combined, d)));
        }
    };
    let mut errors = Vec::new();
    schema::collect(&raw, &combined, &mut errors);
    if !errors.is_empty() {
        return Err(split(errors, &|d| diag::render(file_name, &combined, d)));
    }
    let mut raw = raw;
    overrides::apply_precisions(&mut raw, ov);
    let spliced = overrides::splice(&mut raw, &combined, ov)?;
    let text = spliced.as_ref().map_or(combined.as_str(), |s| s.text.as_str());
    let render = |d| {
        split(d, &|d| match &spliced {
            Some(s) => s.render(file_name, d),
            None => diag::render(file_name, &combined, d),
        })
    };
    let mut model = lower::lower(file_name, text, &raw).map_err(render)?;
    // the URDF's items are located in the URDF, not by the text it was read as
    model.spans.before(start);
    checked(model, check).map_err(render)
}

/// Model-file text (no byte-order mark, no override) checked as
/// [`load_str`] checks it, with the errors not rendered: the URDF
/// importer's check of the text it writes.
pub(crate) fn check_text(file_name: &str, src: &str) -> Result<Model, Vec<diag::Diag>> {
    let raw: raw::RawFile = toml::from_str(src).map_err(|e| vec![schema::toml_error(&e, src)])?;
    let mut errors = Vec::new();
    schema::collect(&raw, src, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    lower::lower(file_name, src, &raw)
}
