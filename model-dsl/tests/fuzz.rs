//! Fuzz-style property test: mutated versions of every shipped model file
//! (rigid, energy, tendon and soft models) and of every shipped URDF never
//! make the loader or the importer panic, and every error they report is
//! well formed.

use proptest::prelude::*;
use std::path::PathBuf;

fn models() -> &'static [(String, String)] {
    static MODELS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    MODELS.get_or_init(read_models)
}

fn read_models() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// Snippets that tend to reach interesting paths.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e999",
    "\"\"",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "#",
    "\"pi/0\"",
    "\"(((1\"",
    "\"J41*J41\"",
    "\"90 deg\"",
    "\"50 mm\"",
    "\"50 mmm\"",
    "\"base\"",
    "\"f1_tip\"",
    "true",
    "[[frame]]\nname = \"x\"\nparent = \"x\"\n",
    "coupling = \"J11\"",
    "\u{e9}",
    "\u{1F916}",
    "\\",
    "\"\\u0041\"",
    "1.5e-3",
    "---",
    "[model]",
    "9999999999999999999999",
    "check_triangle = false",
    "\"-\"",
    "\"J11/0\"",
    "\"1 m^\"",
    "\"-9810 mm/s^2\"",
    "\"2 N*mm/deg\"",
    "\"1e308 km\"",
    "1979-05-27T07:32:00Z",
    "\"a\\nb\"",
    "\"\\u0000\"",
    "\u{202e}",
    "\u{feff}",
    "type",
    "Self",
    "qd",
    "[1e308, 1e308, 0]",
    // energies, input maps and tendon lengths
    "\"log(0)\"",
    "\"sqrt(-1)\"",
    "\"(th - th)^-1\"",
    "\"0x10\"",
    "\"x_d^2\"",
    "\"0.5*m*(x_d + l*th_d)^2\"",
    "\"exp(1000)\"",
    "{ length = \"th1\" }",
    "1e39",
    "\"1e39 kg\"",
    "[[tendon]]\nname = \"\"\n",
    // URDF text
    "<link name=\"x\"/>",
    "<joint name=\"j\" type=\"revolute\"><parent link=\"x\"/><child link=\"x\"/></joint>",
    "<!DOCTYPE r>",
    "&#10;",
    "<axis xyz=\"1e200 0 0\"/>",
    "<mass value=\"-1\"/>",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Overwrite one byte (position and value, scaled to the text).
    Byte(usize, u8),
    /// Cut the text at a position.
    Truncate(usize),
    /// Delete a line.
    DeleteLine(usize),
    /// Duplicate a line.
    DuplicateLine(usize),
    /// Swap two whitespace-separated words.
    SwapWords(usize, usize),
    /// Insert a token at a position.
    Insert(usize, usize),
    /// Replace the value after an `=` by a token.
    ReplaceValue(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Byte(p, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapWords(a, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(p, t)| Mutation::Insert(p, t)),
        (any::<usize>(), any::<usize>()).prop_map(|(p, t)| Mutation::ReplaceValue(p, t)),
    ]
}

fn apply(src: &str, m: &Mutation) -> String {
    let n = src.len().max(1);
    match m {
        Mutation::Byte(p, b) => {
            let mut bytes = src.as_bytes().to_vec();
            if !bytes.is_empty() {
                let i = p % bytes.len();
                // Mostly printable ASCII, sometimes anything.
                bytes[i] = if b % 4 == 0 { *b } else { 32 + b % 95 };
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Mutation::Truncate(p) => String::from_utf8_lossy(&src.as_bytes()[..p % n]).into_owned(),
        Mutation::DeleteLine(i) | Mutation::DuplicateLine(i) => {
            let mut lines: Vec<&str> = src.lines().collect();
            if lines.is_empty() {
                return String::new();
            }
            let k = i % lines.len();
            if matches!(m, Mutation::DeleteLine(_)) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.join("\n")
        }
        Mutation::SwapWords(a, b) => {
            let mut words: Vec<&str> = src.split(' ').collect();
            let len = words.len();
            words.swap(a % len, b % len);
            words.join(" ")
        }
        Mutation::Insert(p, t) => {
            let mut i = p % n;
            while !src.is_char_boundary(i) {
                i -= 1;
            }
            format!("{}{}{}", &src[..i], TOKENS[t % TOKENS.len()], &src[i..])
        }
        Mutation::ReplaceValue(p, t) => {
            let eqs: Vec<usize> = src.match_indices('=').map(|(i, _)| i).collect();
            if eqs.is_empty() {
                return src.to_string();
            }
            let start = eqs[p % eqs.len()] + 1;
            let rest = &src[start..];
            let end = start + rest.find([',', '\n', '}']).unwrap_or(rest.len());
            format!("{} {}{}", &src[..start], TOKENS[t % TOKENS.len()], &src[end..])
        }
    }
}

fn check(name: &str, src: &str) {
    match model_dsl::load_str(name, src) {
        Ok(m) => {
            // A model that loads is consistent: parents come first.
            for (i, f) in m.frames.iter().enumerate() {
                if let Some(p) = f.parent {
                    assert!(p.0 < i, "frame {} before its parent", f.name);
                }
            }
        }
        Err(e) => {
            assert!(e.count >= 1);
            assert_eq!(e.count, e.items.len());
            assert!(e.rendered.contains("error"));
            for d in &e.items {
                if let Some(s) = &d.span {
                    assert!(s.start <= s.end && s.end <= src.len(), "span {s:?} out of bounds");
                }
                assert!(d.line >= 1 && d.column >= 1);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_models_never_panic(muts in prop::collection::vec(mutation(), 1..4)) {
        for (name, src) in models() {
            let mut s = src.clone();
            for m in &muts {
                s = apply(&s, m);
            }
            check(name, &s);
        }
    }
}

fn urdfs() -> &'static [(String, String)] {
    static URDFS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    URDFS.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/urdf");
        let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
            .map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap()))
            .collect();
        v.sort();
        v
    })
}

/// A mutated URDF imports or is refused with well-formed, in-bounds
/// errors; what it imports to loads as a model file or is refused alike.
fn check_urdf(name: &str, src: &str) {
    match model_dsl::import_str(name, src) {
        Ok(toml) => check(name, &toml),
        Err(e) => {
            assert!(e.count >= 1 && e.count == e.items.len());
            for d in &e.items {
                if let Some(s) = &d.span {
                    assert!(s.start <= s.end && s.end <= src.len(), "span {s:?} out of bounds");
                }
                assert!(d.line >= 1 && d.column >= 1);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_urdfs_never_panic(muts in prop::collection::vec(mutation(), 1..4)) {
        for (name, src) in urdfs() {
            let mut s = src.clone();
            for m in &muts {
                s = apply(&s, m);
            }
            check_urdf(name, &s);
        }
    }
}

#[test]
fn every_truncation_and_line_deletion() {
    for (name, src) in models() {
        for i in (0..src.len()).step_by(7) {
            check(name, &String::from_utf8_lossy(&src.as_bytes()[..i]));
        }
        let lines: Vec<&str> = src.lines().collect();
        for k in 0..lines.len() {
            let mut l = lines.clone();
            l.remove(k);
            check(name, &l.join("\n"));
        }
    }
}
