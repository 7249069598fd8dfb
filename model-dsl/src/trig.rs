//! `[model] trig`: where the `f32` kernels' `sinf`, `cosf`, `sincosf` and
//! `atan2f` come from, and the rule a provider's name follows (shared by
//! the model file and build.rs `Config::trig`).

use crate::names::STRICT_KEYWORDS;

/// The provider of the `f32` kernels' trigonometry (`[model] trig`):
/// `sinf`, `cosf`, `sincosf` and `atan2f` with the signatures of
/// `modelc_runtime::trig`. `f64` kernels always use `libm`.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Trig {
    /// `modelc_runtime::trig`: f32 and integer arithmetic only (the
    /// default).
    #[default]
    Fast,
    /// `libm`'s routines (their sine and cosine compute in `f64`).
    Libm,
    /// A module of the user's, by its Rust path as seen from the generated
    /// module (e.g. `crate::board::trig`), offering the same four functions.
    Path(String),
}

impl Trig {
    /// The model format's spelling: `"fast"`, `"libm"` or the path.
    pub fn name(&self) -> &str {
        match self {
            Trig::Fast => "fast",
            Trig::Libm => "libm",
            Trig::Path(p) => p,
        }
    }
}

/// The message of a `trig` value [`parse_trig`] refuses (`why`: its answer).
pub fn trig_message(value: &str, why: &str) -> String {
    format!("`trig = {value:?}` is not a trigonometry provider: {why}")
}

/// The hint for a refused `trig` value.
pub const TRIG_HELP: &str = "\"fast\" (modelc_runtime::trig, the default), \"libm\", or the path of a module of yours with `sinf`, `cosf`, `sincosf` and `atan2f`, such as \"crate::board::trig\"";

/// Read a `[model] trig` value: `"fast"`, `"libm"`, or an absolute Rust
/// module path (`crate::board::trig`, `my_dsp::trig`: `::`-separated ASCII
/// identifiers, no keyword except a leading `crate`; at most 16 segments of
/// at most 64 characters), so that it can be printed into generated code
/// as it is and means the same in every generated module. Returns why it
/// is not one.
pub fn parse_trig(s: &str) -> Result<Trig, String> {
    match s {
        "fast" => return Ok(Trig::Fast),
        "libm" => return Ok(Trig::Libm),
        _ => {}
    }
    if !s.contains("::") {
        return Err("a module path has at least two segments joined by `::`".into());
    }
    let segs: Vec<&str> = s.split("::").collect();
    if segs.len() > 16 {
        return Err("a module path has at most 16 segments".into());
    }
    for (i, seg) in segs.iter().enumerate() {
        let ok_chars = !seg.is_empty()
            && seg.len() <= 64
            && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !seg.starts_with(|c: char| c.is_ascii_digit());
        if !ok_chars {
            return Err(format!("segment `{seg}` is not an ASCII identifier"));
        }
        if *seg == "crate" && i == 0 {
            continue;
        }
        if matches!(*seg, "self" | "super") {
            return Err(format!(
                "`{seg}` would mean different modules in the generated modules; start the path with `crate::` or a crate's name"
            ));
        }
        if STRICT_KEYWORDS.contains(seg) || *seg == "_" {
            return Err(format!("segment `{seg}` is a Rust keyword"));
        }
    }
    Ok(Trig::Path(s.to_string()))
}
