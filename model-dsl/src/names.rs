//! The naming policy: which names a model file may use, and how each
//! becomes a Rust identifier in generated code.
//!
//! Over 600 lines because it is the whole policy in one place: its rules
//! (below) and one function per rule, shared by the front end, which checks
//! the names, and the generator, which prints them.
//!
//! The front end checks every name against these rules when a model is
//! loaded, so the code generator can use the names without further
//! checks; the generator uses [`ident`] (and the lists here) for every
//! identifier it emits.
//!
//! # The rules
//!
//! **No control characters anywhere.** No name (model, joint, parameter,
//! frame, chain) may contain a control character ([`control_character`]:
//! Unicode category Cc, i.e. U+0000..U+001F and U+007F..U+009F, the line
//! and paragraph separators U+2028/U+2029 and the bidirectional-text
//! controls U+202A..U+202E, U+2066..U+2069). Free text (`description`,
//! a parameter's `doc`) may contain line feeds and tabs; CRLF line endings
//! become LF; any other control character is an error.
//!
//! **Model name → module.** The generated module is [`module_name`] of
//! the model's `name`: snake_case, where letters are lower-cased, a `_` goes
//! before an upper-case letter that follows a lower-case letter or digit,
//! and every run of other characters becomes one `_` (leading and trailing
//! ones are dropped): `"BarrettHand BH-282"` gives `barrett_hand_bh_282`.
//! The result must pass [`module_name_problem`]: not empty, not starting
//! with a digit, not a Rust keyword ([`KEYWORDS`]), not one of
//! [`RESERVED_MODULE_NAMES`] (`lib`, `main`, `std`, `core`, `alloc`, `f32`,
//! `f64`, `libm`, `modelc_runtime`), at most [`MAX_MODULE_NAME`] bytes.
//!
//! **Joints and parameters → identifiers.** A joint or parameter name is
//! an expression name (`[A-Za-z_][A-Za-z0-9_]*`, not `pi`); in generated
//! code it is [`ident`] of the name: lower-cased, runs of `_` collapsed to
//! one and `_` at the ends dropped (`J11` → `j11`, `_x` → `x`, `a__b` →
//! `a_b`), so every identifier is lint-clean snake_case. The name
//! lower-cased must not be a Rust keyword (`type`, `fn`, `Self`, ...) and
//! the name must not be only `_`; a name whose identifier would otherwise
//! be a keyword keeps one `_` behind it (`type_` → `type_`, `Self_` →
//! `self_`). The identifier must not be one of [`RESERVED_NAMES`], the
//! generator's argument and item names (`q`, `qd`, `qdd`, `tau`, `wrench`,
//! `p`, `arc`, `lengths`, `dp`, `lambda`, `pressure`, `tensions`, `force`,
//! `libm`, `u`; also `Q`, `_q`, `q_`). Joints and parameters share one
//! namespace: two of them must not have the same identifier (`J1`, `j1`;
//! `a_b`, `a__b`), and none may have the identifier of the velocity
//! `<joint>_d` or acceleration `<joint>_dd` of a joint ([`rate_ident`]:
//! `q1_d`, `Q1_DD`; the velocity of `type_` is `type_d`). This holds for
//! every parameter, runtime or not, since a build script may make any
//! parameter runtime. Every hint `check` prints for a rejected name
//! ([`rename_hint`]: `type` → `type_1`) is itself accepted.
//!
//! **Frames → function names.** A frame name is free text (no control
//! characters, not empty, not `base`); generated functions are named
//! `<kernel>_<frame_ident(frame)>` ([`frame_ident`]: `fk_link_2` for
//! `link.2`, `fk_tip` for `_tip`, `fk_glied_u3b1` for `Glied α`,
//! `fk_u673a_u5668` for `机器`). Two frames must not have the same
//! identifier (`a-b` and `a_b`, `Link2` and `link2`, `a  b` and `a b`).
//!
//! **Stability.** Names made of ASCII letters, digits and single inner
//! `_` (all shipped models) map as they always did; only names that used
//! to give identifiers with `__` runs, `_` at an end or non-ASCII letters
//! map differently.
//!
//! A name that breaks a rule is an error located at the name, with a hint;
//! names are never escaped or renamed silently beyond this mapping.

/// A Rust identifier for a name from a model file, always lint-clean
/// snake_case (no upper-case letters, no `__`, no leading `_`):
///
/// * ASCII letters and digits are kept, letters lower-cased;
/// * every other letter or digit (`char::is_alphanumeric`) becomes its own
///   piece `u<hex>`, its code point in lower-case hex (`α` → `u3b1`, `机` →
///   `u673a`), so `Glied α` and `Glied β` stay apart;
/// * every run of anything else (`_`, `-`, `.`, `/`, spaces, other
///   symbols) separates pieces, which are joined by one `_`; nothing is
///   left at the ends;
/// * `q` goes in front when the result is empty or starts with a digit;
/// * a `_` goes behind when the result is a Rust keyword ([`KEYWORDS`]).
///
/// `J11` → `j11`, `link.2` → `link_2`, `_tip` → `tip`, `a  b` → `a_b`,
/// `link (2)` → `link_2`, `2nd` → `q2nd`, `Glied α` → `glied_u3b1`,
/// `type_` → `type_`, `Self_` → `self_`.
///
/// This is the mangling of the code generator. Names of ASCII letters,
/// digits and single inner `_` map as they always did (lower-cased), so
/// generated code for such models does not change; only names that used to
/// give identifiers with `__` runs or `_` at an end map differently. Names
/// that are joined to other pieces (`<joint>_d`, `<kernel>_<frame>`) are
/// joined with [`join`], which never makes a `__`.
pub fn ident(name: &str) -> String {
    let mut s = String::new();
    let mut sep = false;
    let piece = |s: &mut String, sep: &mut bool, text: &str| {
        if *sep && !s.is_empty() {
            s.push('_');
        }
        *sep = false;
        s.push_str(text);
    };
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            let mut b = [0u8; 4];
            piece(&mut s, &mut sep, c.to_ascii_lowercase().encode_utf8(&mut b));
        } else if c.is_alphanumeric() {
            sep = true;
            piece(&mut s, &mut sep, &format!("u{:x}", c as u32));
            sep = true;
        } else {
            sep = true;
        }
    }
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, 'q');
    }
    if is_keyword(&s) {
        s.push('_');
    }
    s
}

/// The piece of generated function names that stands for a frame
/// (`fk_<frame>`): [`ident`] without the `_` behind a keyword, since it
/// always follows a kernel's name (`type` → `type`, `fk_type`). Never
/// ends with `_`.
pub fn frame_ident(name: &str) -> String {
    let mut s = ident(name);
    if s.ends_with('_') {
        s.pop();
    }
    s
}

/// Join identifier pieces with `_`, never making a `__`: a piece's
/// trailing `_` (a keyword's escape, `type_`) is the separator.
/// `join(&["type_", "d"])` → `type_d`, `join(&["fk", "tip"])` → `fk_tip`.
/// The last piece keeps its trailing `_`.
pub fn join(pieces: &[&str]) -> String {
    let n = pieces.len();
    pieces
        .iter()
        .enumerate()
        .map(|(i, p)| if i + 1 < n { p.trim_end_matches('_') } else { p })
        .collect::<Vec<_>>()
        .join("_")
}

/// The identifier of the velocity (`rate` = `"d"`) or acceleration
/// (`"dd"`) of a coordinate with identifier `id`: `q1_d`, `type_dd`.
pub fn rate_ident(id: &str, rate: &str) -> String {
    join(&[id, rate])
}

/// Rust's strict keywords (all editions, including the 2018 `async`,
/// `await`, `dyn`).
pub const STRICT_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self",
    "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while",
];

/// Rust's reserved keywords (including the 2018 `try` and the 2024 `gen`).
pub const RESERVED_KEYWORDS: &[&str] = &[
    "abstract", "become", "box", "do", "final", "gen", "macro", "override", "priv", "try", "typeof", "unsized",
    "virtual", "yield",
];

/// Every keyword that cannot be an identifier: [`STRICT_KEYWORDS`] and
/// [`RESERVED_KEYWORDS`].
pub const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self",
    "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become",
    "box", "do", "final", "gen", "macro", "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// Names a generated module must not take: the crate root file (`lib`),
/// crates and primitive types the generated code refers to by path.
pub const RESERVED_MODULE_NAMES: &[&str] = &[
    "lib",
    "main",
    "std",
    "core",
    "alloc",
    "f32",
    "f64",
    "libm",
    "modelc_runtime",
];

/// Longest module name (bytes): the generated files are `<module>.rs` and
/// `<module>.equations.txt`, written through temporary names a few dozen
/// bytes longer, and a file name has at most 255 bytes on common file
/// systems.
pub const MAX_MODULE_NAME: usize = 128;

/// Identifiers the generator uses for kernel arguments and items
/// (`fk_x(q)`, `forward_dynamics(q, qd, tau)`, `static_force_x(q, wrench)`,
/// `p: &Params`, `shape_x(q, arc)`, `cable_inverse_x(lengths)`,
/// `cable_step_x(q, dp, lambda)`, `pressure_forces(q, pressure)`, the
/// `libm` crate). No joint or parameter may have one of these as its
/// [`ident`].
pub const RESERVED_NAMES: &[&str] = &[
    "q", "qd", "qdd", "tau", "wrench", "p", "arc", "lengths", "dp", "lambda", "pressure", "libm", "tensions", "force",
    "u",
];

/// Whether `s` is a Rust keyword ([`KEYWORDS`]).
pub fn is_keyword(s: &str) -> bool {
    KEYWORDS.contains(&s)
}

/// Why `name`, taken literally, cannot be a Rust identifier (`None`: it
/// can). Identifiers here are ASCII: a letter or `_`, then letters, digits
/// and `_`; not `_` alone, not a keyword.
pub fn identifier_problem(name: &str) -> Option<&'static str> {
    let Some(first) = name.chars().next() else {
        return Some("it is empty");
    };
    if first.is_ascii_digit() {
        return Some("it starts with a digit");
    }
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Some("only ASCII letters, digits and `_` are allowed");
    }
    if name == "_" {
        return Some("`_` alone is not an identifier");
    }
    if is_keyword(name) {
        return Some("it is a Rust keyword");
    }
    None
}

/// Why `name`, taken literally, cannot be the name of a generated module
/// (`None`: it can): [`identifier_problem`], or one of
/// [`RESERVED_MODULE_NAMES`].
pub fn module_name_problem(name: &str) -> Option<&'static str> {
    if let Some(p) = identifier_problem(name) {
        return Some(p);
    }
    if RESERVED_MODULE_NAMES.contains(&name) {
        return Some("it is the crate root (`lib`), a binary's root (`main`, which cargo would build as a program) or a crate or primitive type the generated code refers to (`std`, `core`, `alloc`, `f32`, `f64`, `libm`, `modelc_runtime`)");
    }
    if name.len() > MAX_MODULE_NAME {
        return Some(
            "it is longer than 128 bytes (the generated file names must fit the file system's 255-byte limit)",
        );
    }
    None
}

/// Why a joint or parameter name cannot be used in generated code
/// (`None`: it can). Assumes `name` is already a valid expression name
/// (`[A-Za-z_][A-Za-z0-9_]*`). The name, lower-cased, must not be a Rust
/// keyword (`type`, `Fn`, `Self`; `type_` is fine, its identifier is
/// `type_`) or `_` alone, and its [`ident`] must not be one of
/// [`RESERVED_NAMES`] (`q`, but also `Q`, `_q` and `q_`).
pub fn symbol_problem(name: &str) -> Option<&'static str> {
    if name.chars().all(|c| c == '_') {
        return Some("it has no letter or digit");
    }
    if is_keyword(&name.to_ascii_lowercase()) {
        return Some("it is a Rust keyword");
    }
    if RESERVED_NAMES.contains(&ident(name).as_str()) {
        return Some("the generated functions use this name (for an argument or item)");
    }
    None
}

/// A close alternative for a rejected joint or parameter name, for hints:
/// its [`ident`] (without a keyword's `_`) with `_1` (`_2`, ...) appended,
/// the first that [`symbol_problem`] accepts (`type` → `type_1`, `libm` →
/// `libm_1`, `_` → `q_1`).
pub fn rename_hint(name: &str) -> String {
    let id = ident(name);
    let base = id.trim_end_matches('_');
    (1..)
        .map(|k| format!("{base}_{k}"))
        .find(|n| symbol_problem(n).is_none() && identifier_problem(n).is_none())
        .expect("some suffix works")
}

/// Derive a snake_case Rust module name from a model name:
/// `BarrettHand BH-282` → `barrett_hand_bh_282`. Letters are lower-cased,
/// a `_` goes before an upper-case letter that follows a lower-case letter
/// or digit, and every run of other characters becomes one `_` (none at
/// the ends). The result may be empty or otherwise unusable: check it with
/// [`module_name_problem`].
pub fn module_name(name: &str) -> String {
    let mut out = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if c.is_ascii_uppercase() && prev_lower && !out.ends_with('_') {
                out.push('_');
            }
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
            out.push(c.to_ascii_lowercase());
        } else {
            prev_lower = false;
            if !out.is_empty() && !out.ends_with('_') {
                out.push('_');
            }
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    out
}

/// The first control character in `s`, if any: Unicode category Cc
/// (U+0000..U+001F, U+007F..U+009F), U+2028/U+2029 (line and paragraph
/// separators) and the bidirectional-text controls U+202A..U+202E,
/// U+2066..U+2069 (which rustc rejects in literals and doc comments).
/// Returns the byte offset and the character.
pub fn control_character(s: &str) -> Option<(usize, char)> {
    s.char_indices().find(|&(_, c)| is_control_char(c))
}

/// Whether `c` is a control character in the sense of [`control_character`].
pub fn is_control_char(c: char) -> bool {
    c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
}

/// How a character is named in messages: `U+000A (line feed)`.
pub(crate) fn describe_char(c: char) -> String {
    let what = match c {
        '\0' => " (NUL)",
        '\n' => " (line feed)",
        '\r' => " (carriage return)",
        '\t' => " (tab)",
        '\u{1b}' => " (escape)",
        '\u{7f}' => " (delete)",
        '\u{2028}' => " (line separator)",
        '\u{2029}' => " (paragraph separator)",
        '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' => " (bidirectional-text control)",
        _ => "",
    };
    format!("U+{:04X}{what}", c as u32)
}

/// `s` made fit for a one-line message: control, line-breaking and
/// bidirectional-text characters ([`is_control_char`]) and a byte-order
/// mark escaped (`\n`, `\u{1b}`, `\u{2028}`) and, past `max` characters,
/// cut with `...`.
pub fn shown(s: &str, max: usize) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push_str("...");
            break;
        }
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\0' => out.push_str("\\0"),
            c if is_control_char(c) || c == '\u{feff}' => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    out
}

/// Edit distance with adjacent transpositions (optimal string alignment:
/// insert, delete, substitute, swap two neighbours; all cost 1), on chars.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, x) in d.iter_mut().enumerate().take(w) {
        *x = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

/// Longest name [`suggest`] compares (longer ones are no typos of a name).
const SUGGEST_MAX_CHARS: usize = 256;

/// The closest candidate to `name`, if it is close enough to be a likely
/// typo: a case-insensitive match, or at most max(1, len/3) edits away
/// (never all of `name`'s letters: `b` is not a typo of `a`). Ties go to
/// the alphabetically first candidate.
pub fn suggest<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    let len = name.chars().count();
    if len > SUGGEST_MAX_CHARS {
        return None;
    }
    // Some letters must survive: `b` is not a typo of `a`.
    let limit = (len / 3).max(1).min(len.saturating_sub(1));
    let lower = name.to_lowercase();
    candidates
        .into_iter()
        .filter(|c| *c != name && c.chars().count() <= SUGGEST_MAX_CHARS)
        .map(|c| {
            let d = if c.to_lowercase() == lower {
                0
            } else {
                edit_distance(name, c)
            };
            (d, c)
        })
        .filter(|(d, _)| *d <= limit)
        // Ties go to the alphabetically first, so hints do not depend on
        // hash-map order.
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(b.1)))
        .map(|(_, c)| c.to_string())
}

/// "did you mean `x`?" for the closest candidate ([`suggest`]), or nothing.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    suggest(name, candidates).map(|s| format!("did you mean `{s}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("J11", "J11"), 0);
        assert_eq!(edit_distance("Phi2", "Phi3"), 1);
        assert_eq!(edit_distance("bsae", "base"), 1);
        assert_eq!(edit_distance("alpah", "alpha"), 1);
    }

    #[test]
    fn suggestions() {
        let c = ["J11", "J12", "Phi2", "A1"];
        assert_eq!(suggest("J13", c), Some("J11".into()));
        assert_eq!(suggest("phi2", c), Some("Phi2".into()));
        assert_eq!(suggest("totally_else", c), None);
        assert_eq!(suggest("b", ["a", "d"]), None);
        assert_eq!(suggest("q3", ["q1", "q2"]), Some("q1".into()));
        assert_eq!(suggest("revolut", ["revolute", "prismatic"]), Some("revolute".into()));
        assert_eq!(did_you_mean("bsae", ["base"]), Some("did you mean `base`?".into()));
        assert_eq!(suggest(&"x".repeat(10_000), ["x"]), None);
    }

    #[test]
    fn idents() {
        assert_eq!(ident("J11"), "j11");
        assert_eq!(ident("link.2"), "link_2");
        assert_eq!(ident("Joint-1"), "joint_1");
        assert_eq!(ident("2nd"), "q2nd");
        assert_eq!(ident(""), "q");
        assert_eq!(ident("Glied α"), "glied_u3b1");
        assert_eq!(ident("Glied β"), "glied_u3b2");
        assert_eq!(ident("Self"), "self_");
        assert_eq!(ident("Self_"), "self_");
        assert_eq!(ident("type_"), "type_");
        assert_eq!(ident("_tip"), "tip");
        assert_eq!(ident("link (2)"), "link_2");
        assert_eq!(ident("a  b"), "a_b");
        assert_eq!(ident("a__b_"), "a_b");
        assert_eq!(ident("机器人"), "u673a_u5668_u4eba");
        assert_eq!(ident("αb"), "u3b1_b");
        assert_eq!(ident("tip\u{200f}"), "tip");
        assert_eq!(ident("__"), "q");
        assert_eq!(ident("2 nd"), "q2_nd");
        assert_eq!(frame_ident("type"), "type");
        assert_eq!(rate_ident("type_", "d"), "type_d");
        assert_eq!(rate_ident("q1", "dd"), "q1_dd");
        assert_eq!(join(&["fk", "tip"]), "fk_tip");
        assert_eq!(join(&["s", "type_", "q2"]), "s_type_q2");
        assert_eq!(join(&["c", "q2", "type_"]), "c_q2_type_");
    }

    #[test]
    fn modules() {
        assert_eq!(module_name("barrett_bh282"), "barrett_bh282");
        assert_eq!(module_name("BarrettHand BH-282"), "barrett_hand_bh_282");
        assert_eq!(module_name("PUMA 560"), "puma_560");
        assert_eq!(module_name("--"), "");
        assert_eq!(module_name("Self"), "self");
        assert_eq!(module_name("x\npub fn f()"), "x_pub_fn_f");
        assert_eq!(module_name_problem(""), Some("it is empty"));
        assert_eq!(module_name_problem("self"), Some("it is a Rust keyword"));
        assert_eq!(module_name_problem("3link"), Some("it starts with a digit"));
        assert!(module_name_problem("lib").is_some());
        assert!(module_name_problem("f64").is_some());
        assert!(module_name_problem("gen").is_some());
        assert_eq!(module_name_problem("arm"), None);
        assert_eq!(module_name_problem("_arm"), None);
        assert!(module_name_problem("_").is_some());
        assert!(module_name_problem("a-b").is_some());
    }

    #[test]
    fn symbols() {
        for bad in [
            "type", "Type", "FN", "Self", "self", "_", "qd", "Tau", "P", "lambda", "libm", "gen", "async",
        ] {
            assert!(symbol_problem(bad).is_some(), "{bad}");
        }
        for good in [
            "type_", "J1", "q1", "qd2", "p1", "_x", "union", "tau_1", "kappa", "pi_2", "Self_", "fn_", "_type",
        ] {
            assert_eq!(symbol_problem(good), None, "{good}");
        }
        for bad in ["q_", "_q", "Q", "libm_", "__", "p__"] {
            assert!(symbol_problem(bad).is_some(), "{bad}");
        }
        assert_eq!(rename_hint("type"), "type_1");
        assert_eq!(rename_hint("libm"), "libm_1");
        assert_eq!(rename_hint("_"), "q_1");
        assert_eq!(rename_hint("Self"), "self_1");
        // every hint is accepted, and lint-clean snake_case
        for bad in [
            "type", "Type", "FN", "Self", "self", "_", "__", "qd", "Tau", "P", "lambda", "libm", "libm_", "gen", "q1_d",
        ] {
            let h = rename_hint(bad);
            assert_eq!(symbol_problem(&h), None, "{bad} -> {h}");
            assert!(lint_clean(&ident(&h)), "{bad} -> {h}");
        }
    }

    /// rustc's `non_snake_case` test: no upper case, no `__` once the
    /// ends' `_` are trimmed.
    fn lint_clean(id: &str) -> bool {
        let t = id.trim_matches('_');
        !t.contains("__") && !t.chars().any(char::is_uppercase) && !id.is_empty()
    }

    #[test]
    fn idents_are_lint_clean() {
        let names = [
            "_tip",
            "type_",
            "Glied α",
            "link (2)",
            "a  b",
            "机器人手",
            "tip\u{200f}",
            "fn_",
            "libm_",
            "__",
            "x__y__",
            "_",
            "-",
            "2nd",
            "ÄÖü",
            "🤖 arm",
            "a.b/c-d e",
        ];
        for n in names {
            let id = ident(n);
            assert!(lint_clean(&id), "{n} -> {id}");
            assert!(
                id.is_ascii() && !id.starts_with('_') && identifier_problem(&id).is_none(),
                "{n} -> {id}"
            );
            for k in ["fk", "jacobian"] {
                let f = join(&[k, &frame_ident(n)]);
                assert!(lint_clean(&f) && !f.ends_with('_'), "{n} -> {f}");
            }
            let d = rate_ident(&id, "d");
            assert!(lint_clean(&d), "{n} -> {d}");
        }
    }

    #[test]
    fn keyword_lists_agree() {
        let mut all: Vec<&str> = STRICT_KEYWORDS.iter().chain(RESERVED_KEYWORDS).copied().collect();
        let mut k = KEYWORDS.to_vec();
        all.sort_unstable();
        k.sort_unstable();
        assert_eq!(all, k);
        for r in RESERVED_NAMES {
            assert_eq!(ident(r), *r, "reserved names are identifiers already");
        }
    }

    #[test]
    fn controls() {
        assert_eq!(control_character("ab\ncd"), Some((2, '\n')));
        assert_eq!(control_character("a\u{202e}b"), Some((1, '\u{202e}')));
        assert_eq!(control_character("Glied α, 机器人 🤖"), None);
        assert_eq!(shown("a\nb\u{1b}", 10), "a\\nb\\u{1b}");
        assert_eq!(shown("abcdef", 3), "abc...");
        assert_eq!(describe_char('\0'), "U+0000 (NUL)");
    }
}
