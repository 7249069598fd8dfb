//! Schema errors: TOML syntax errors and serde errors (unknown key, missing
//! key, wrong type), turned into precise diagnostics.
//!
//! Serde reports only a message; the span we get is the one of the element
//! that failed (see [`crate::raw::Checked`]). The message names the key, so
//! the key (or its value) is searched for inside that element's text.

use crate::diag::Diag;
use crate::names::did_you_mean;
use crate::raw::*;

use std::ops::Range;

/// A TOML syntax error or an error of the top-level layout.
pub(crate) fn toml_error(e: &toml::de::Error, src: &str) -> Diag {
    let msg = e.message().trim().replace('\n', ": ");
    let span = e.span().unwrap_or(0..0);
    let span = if span.is_empty() && span.start < src.len() {
        span.start..span.start + 1
    } else {
        span
    };
    if msg.starts_with("unknown field") || msg.starts_with("invalid type") {
        return refine(e.message(), span, src, "the file (top level)");
    }
    let help = if msg.contains("string") {
        "strings are closed on the same line with the quote that opened them (`\"...\"` or `'...'`)"
    } else if msg.contains("duplicate key") {
        "each key and each [table] may appear once; list repeated tables with [[double brackets]]"
    } else {
        "see the format reference in model-dsl/README.md"
    };
    Diag::new(format!("TOML syntax error: {msg}"))
        .at(first_line(src, &span), "here")
        .help(help)
}

/// Report every [`Checked::Err`] of the file.
pub(crate) fn collect(raw: &RawFile, src: &str, out: &mut Vec<Diag>) {
    let mut check = |c_span: &Range<usize>, err: Option<&String>, ctx: &str| {
        if let Some(m) = err {
            out.push(refine(m, c_span.clone(), src, ctx));
        }
    };
    if let Some(m) = &raw.model {
        check(&m.span(), err_of(m.get_ref()), "[model]");
    }
    for (name, v) in raw.params.iter().flat_map(|e| &e.0) {
        let ctx = format!("parameter `{}`", name.get_ref());
        check(&v.span(), err_of(v.get_ref()), &ctx);
    }
    for (name, v) in raw.joints.iter().flat_map(|e| &e.0) {
        let ctx = format!("joint `{}`", name.get_ref());
        check(&v.span(), err_of(v.get_ref()), &ctx);
    }
    for (name, v) in raw.inertia.iter().flat_map(|e| &e.0) {
        let ctx = format!("the inertia of `{}`", name.get_ref());
        check(&v.span(), err_of(v.get_ref()), &ctx);
    }
    for c in raw.chain.iter().flatten() {
        match c.get_ref() {
            Checked::Err(m) => check(&c.span(), Some(m), "[[chain]]"),
            Checked::Ok(chain) => {
                for r in &chain.rows {
                    check(&r.span(), err_of(r.get_ref()), "a DH row");
                }
            }
        }
    }
    for f in raw.frame.iter().flatten() {
        check(&f.span(), err_of(f.get_ref()), "[[frame]]");
    }
    if let Some(o) = &raw.outputs {
        check(&o.span(), err_of(o.get_ref()), "[outputs]");
    }
    if let Some(l) = &raw.lagrangian {
        check(&l.span(), err_of(l.get_ref()), "[lagrangian]");
    }
    for t in raw.tendon.iter().flatten() {
        check(&t.span(), err_of(t.get_ref()), "[[tendon]]");
    }
}

fn err_of<T>(c: &Checked<T>) -> Option<&String> {
    match c {
        Checked::Err(m) => Some(m),
        Checked::Ok(_) => None,
    }
}

/// Serde's words for TOML's: sequence -> array, map -> table.
fn plain_words(s: &str) -> String {
    s.replace("a sequence", "an array")
        .replace("sequence", "array")
        .replace("a map", "a table")
        .replace("map", "table")
}

/// The names between backticks in a serde message.
fn ticked(s: &str) -> Vec<&str> {
    s.split('`').skip(1).step_by(2).collect()
}

fn first_line(src: &str, span: &Range<usize>) -> Range<usize> {
    let s = span.start.min(src.len());
    let e = span.end.min(src.len()).max(s);
    let text = src.get(s..e).unwrap_or("");
    let n = text.find('\n').unwrap_or(text.len());
    let trimmed = text[..n].trim_end();
    if trimmed.is_empty() {
        // At a line end: a zero-width marker, never a multi-line one.
        return s..s;
    }
    s..s + trimmed.len()
}

/// Find `key` used as a key inside `span`: preceded by start, space, `{`,
/// `,` or `.`, followed by optional spaces and `=` or `.`.
pub(crate) fn find_key(src: &str, span: &Range<usize>, key: &str) -> Option<Range<usize>> {
    let s = span.start.min(src.len());
    let e = span.end.min(src.len()).max(s);
    let text = src.get(s..e)?;
    let bytes = text.as_bytes();
    for (i, _) in text.match_indices(key) {
        let before_ok = i == 0 || matches!(bytes[i - 1], b' ' | b'\t' | b'\n' | b'{' | b',' | b'.' | b'"' | b'\'');
        let mut j = i + key.len();
        if matches!(bytes.get(j), Some(b'"' | b'\'')) {
            j += 1;
        }
        while matches!(bytes.get(j), Some(b' ' | b'\t')) {
            j += 1;
        }
        if before_ok && matches!(bytes.get(j), Some(b'=' | b'.')) {
            return Some(s + i..s + i + key.len());
        }
    }
    None
}

/// The text of the value after `key =` (up to a `,`, `}` or line end at
/// bracket depth 0, strings skipped).
fn value_after(src: &str, key: &Range<usize>) -> Option<Range<usize>> {
    let b = src.as_bytes();
    let mut i = key.end;
    while i < b.len() && b[i] != b'=' && b[i] != b'\n' {
        i += 1;
    }
    if b.get(i) != Some(&b'=') {
        return None;
    }
    i += 1;
    while matches!(b.get(i), Some(b' ' | b'\t')) {
        i += 1;
    }
    let start = i;
    let mut depth = 0i32;
    let mut quote: Option<u8> = None;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) if c == b'\\' => i += 1,
            Some(_) => {}
            None => match c {
                b'"' | b'\'' => quote = Some(c),
                b'[' | b'{' => depth += 1,
                b']' | b'}' if depth == 0 => break,
                b']' | b'}' => depth -= 1,
                b',' | b'\n' | b'#' if depth == 0 => break,
                _ => {}
            },
        }
        i += 1;
    }
    let end = start + src.get(start..i.min(b.len()))?.trim_end().len();
    (end > start).then_some(start..end)
}

fn missing_hint(field: &str) -> Option<&'static str> {
    Some(match field {
        "name" => "name it with `name = \"...\"`",
        "parent" => "write `parent = \"base\"` to attach it to the world (base) frame",
        "frame" => "each row creates a frame: name it with `frame = \"...\"`",
        "kind" => "`kind` is one of \"revolute\", \"prismatic\", \"curvature\", \"generic\"",
        "rows" => "a chain lists its rows in `rows = [ { frame = \"...\", a = ..., alpha = ..., d = ..., theta = ... }, ... ]`",
        "value" => "a parameter table needs `value = ...`, e.g. `value = \"50 mm\"`",
        "mass" => "an inertia table needs `mass = ...` (kg)",
        "end_frame" => "say `end_frame = \"arc\"` or `end_frame = \"no_twist\"`",
        "parametrisation" => "say `parametrisation = \"kappa_phi_l\"` or `parametrisation = \"delta\"`",
        "length" => "a soft segment needs its rest `length`",
        "axis" => "`axis_angle = { axis = [0, 0, 1], angle = \"J1\" }`",
        "angle" => "`axis_angle = { axis = [0, 0, 1], angle = \"J1\" }`",
        _ => return None,
    })
}

/// Turn a serde message about the element at `span` into a diagnostic.
pub(crate) fn refine(msg: &str, span: Range<usize>, src: &str, ctx: &str) -> Diag {
    let mut lines = msg.trim().lines();
    let head = lines.next().unwrap_or("").trim().to_string();
    let path: Option<String> = lines
        .map(str::trim)
        .find_map(|l| l.strip_prefix("in `").map(|p| p.trim_end_matches('`').to_string()));
    let names = ticked(&head);
    if names.first() == Some(&DATETIME_KEY) {
        // A date/time where a table was expected.
        let (key, at) = match find_datetime(src, &span) {
            Some((k, v)) => (Some(k), v),
            None => (None, first_line(src, &span)),
        };
        let what = match key {
            Some(k) => format!("`{k}` in {ctx}"),
            None => ctx.to_string(),
        };
        return Diag::new(format!("{what} cannot be a date/time"))
            .at(at, "a date/time")
            .help(DATETIME_HELP);
    }
    if head.starts_with("unknown field") {
        let key = names.first().copied().unwrap_or("");
        let expected: Vec<&str> = names.iter().skip(1).copied().collect();
        let at = find_key(src, &span, key).unwrap_or_else(|| first_line(src, &span));
        return Diag::new(format!("unknown key `{key}` in {ctx}"))
            .at(at, "unknown key")
            .help_opt(did_you_mean(key, expected.iter().copied()))
            .note(format!(
                "expected one of: {}",
                expected.iter().map(|e| format!("`{e}`")).collect::<Vec<_>>().join(", ")
            ));
    }
    if head.starts_with("missing field") {
        let key = names.first().copied().unwrap_or("");
        let parent = path
            .as_deref()
            .and_then(|p| p.rsplit('.').next())
            .and_then(|p| find_key(src, &span, p));
        let at = match parent {
            Some(k) => value_after(src, &k).unwrap_or(k),
            None => first_line(src, &span),
        };
        return Diag::new(format!("missing key `{key}` in {ctx}"))
            .at(at, format!("this table has no `{key}`"))
            .help_opt(missing_hint(key).map(str::to_string));
    }
    // A wrong type (or another value error): point at the value of the key
    // named in the path, if there is one.
    let at = path
        .as_deref()
        .and_then(|p| p.rsplit('.').next())
        .map(|p| p.split('[').next().unwrap_or(p))
        .and_then(|k| find_key(src, &span, k))
        .map(|k| value_after(src, &k).unwrap_or(k))
        .unwrap_or_else(|| first_line(src, &span));
    let head = plain_words(&head);
    let (message, label) = if let Some(rest) = head.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        let datetime = src.get(at.clone()).is_some_and(looks_like_datetime);
        let found = if datetime { "a date/time" } else { found };
        let key = path.as_deref().unwrap_or("value");
        // The label stays short: "expected a table", the message has the example.
        let short = expected.split(" such as ").next().unwrap_or(expected);
        let short = short.split(" (`").next().unwrap_or(short);
        (
            format!("wrong type for `{key}` in {ctx}: expected {expected}, found {found}"),
            format!("expected {short}"),
        )
    } else {
        (format!("{head} in {ctx}"), "here".to_string())
    };
    let d = Diag::new(message).at(at.clone(), label);
    if src.get(at).is_some_and(looks_like_datetime) {
        return d.help(DATETIME_HELP);
    }
    d
}

const DATETIME_HELP: &str = "no value of a model file is a date/time; if this is text, quote it (`\"1979-05-27\"`)";

/// Whether a value as written is a TOML date/time (`1979-05-27`,
/// `07:32:00`, `1979-05-27T07:32:00Z`).
fn looks_like_datetime(text: &str) -> bool {
    let b = text.as_bytes();
    let d = |i: usize| b.get(i).is_some_and(u8::is_ascii_digit);
    (d(0) && d(1) && d(2) && d(3) && b.get(4) == Some(&b'-') && d(5) && d(6) && b.get(7) == Some(&b'-'))
        || (d(0) && d(1) && b.get(2) == Some(&b':') && d(3) && d(4))
}

/// The first `key = <date/time>` inside `span` (the key and the value's
/// span), or the span itself when it is a date/time.
fn find_datetime(src: &str, span: &Range<usize>) -> Option<(String, Range<usize>)> {
    let s = span.start.min(src.len());
    let e = span.end.min(src.len()).max(s);
    let text = src.get(s..e)?;
    if looks_like_datetime(text.trim()) {
        return None;
    }
    let b = text.as_bytes();
    let mut quote: Option<u8> = None;
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) if c == b'\\' => i += 1,
            Some(_) => {}
            None if c == b'"' || c == b'\'' => quote = Some(c),
            None if c == b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            None if c == b'=' => {
                let mut k = i;
                while k > 0 && matches!(b[k - 1], b' ' | b'\t') {
                    k -= 1;
                }
                let ke = k;
                while k > 0 && (b[k - 1].is_ascii_alphanumeric() || matches!(b[k - 1], b'_' | b'-' | b'"' | b'\'')) {
                    k -= 1;
                }
                let key_span = s + k..s + ke;
                if let Some(v) = value_after(src, &key_span) {
                    if looks_like_datetime(&src[v.clone()]) {
                        let key = src[key_span].trim_matches(|c| c == '"' || c == '\'').to_string();
                        return Some((key, v));
                    }
                }
            }
            None => {}
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_found() {
        let src = "[model]\nname = 'x'\nnam = 2\n";
        assert_eq!(find_key(src, &(0..src.len()), "nam"), Some(19..22));
        let src = "rows = [{ frame = 'a', zz = 2 }]";
        let k = find_key(src, &(0..src.len()), "zz").unwrap();
        assert_eq!(&src[k.clone()], "zz");
        assert_eq!(&src[value_after(src, &k).unwrap()], "2");
        let src = "x = { a = [1, 2], b = 3 }";
        let k = find_key(src, &(0..src.len()), "a").unwrap();
        assert_eq!(&src[value_after(src, &k).unwrap()], "[1, 2]");
    }
}
