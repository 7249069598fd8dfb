//! What URDF import writes from hostile text: robot, link and joint names
//! and file names holding line breaks (LF, CR, VT, FF, U+0085, U+2028,
//! U+2029), quotes, backslashes and bidirectional-text controls. The
//! written model loads (`check` accepts it), and no line of it starts
//! with text from the input; a name the model cannot take is an error at
//! a line and column of the URDF.

use model_dsl::{import_str, load_str, read_model_file, Diagnostics};
use std::path::{Path, PathBuf};

/// Line breaks and bidirectional-text controls, as XML character references.
const BREAKS: [&str; 10] = [
    "&#10;",
    "&#13;",
    "&#13;&#10;",
    "&#11;",
    "&#12;",
    "&#x85;",
    "&#x2028;",
    "&#x2029;",
    "&#x202E;",
    "&#x2066;",
];

/// The text injected after a line break: a key the loader would act on.
const INJECTED: &str = "urdf = &quot;x&quot;";

fn urdf(robot: &str, link: &str, joint: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"{robot}\">\n  <link name=\"base\"/>\n  <link name=\"{link}\">\n    \
         <inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n  \
         </link>\n  <joint name=\"{joint}\" type=\"revolute\">\n    <origin rpy=\"0 0 0.5\"/>\n    \
         <parent link=\"base\"/><child link=\"{link}\"/>\n  </joint>\n</robot>\n"
    )
}

/// Every line (split at every character an editor or terminal may break
/// a line at) is empty, a comment, a table header or a key of the format.
fn assert_no_injected_line(text: &str) {
    let breaks = ['\n', '\r', '\u{b}', '\u{c}', '\u{85}', '\u{2028}', '\u{2029}'];
    for line in text.split(|c| breaks.contains(&c)) {
        let key = line.split(" = ").next().unwrap_or("");
        let ok = line.is_empty()
            || line.starts_with('#')
            || line.starts_with('[')
            || (line.contains(" = ") && !key.is_empty() && key.chars().all(|c| c.is_ascii_lowercase() || c == '_'));
        assert!(ok, "the line `{line:?}` starts with input text:\n{text}");
        assert!(!line.starts_with("urdf ="), "{text}");
    }
    for c in text.chars() {
        assert!(
            c == '\n'
                || !(c.is_control()
                    || matches!(c, '\u{2028}' | '\u{2029}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')),
            "U+{:04X} in the written text:\n{text}",
            c as u32
        );
    }
}

/// The written text loads as a model file.
fn assert_loads(text: &str) {
    assert_no_injected_line(text);
    load_str("imported.toml", text).unwrap_or_else(|e| panic!("{e}\n{text}"));
}

/// Every diagnostic is at a line and column of the URDF text.
fn assert_in_urdf(file: &str, src: &str, e: &Diagnostics) {
    let lines: Vec<&str> = src.split('\n').collect();
    for d in &e.items {
        assert!(d.span.is_some(), "{}", e.rendered);
        assert!(
            e.rendered.contains(&format!("--> {file}:{}:{}", d.line, d.column)),
            "{}",
            e.rendered
        );
        assert!(
            d.line <= lines.len() && d.column <= lines[d.line - 1].chars().count() + 1,
            "{}",
            e.rendered
        );
        assert!(d.notes.iter().any(|n| n.starts_with("help: ")), "{}", e.rendered);
    }
}

#[test]
fn a_robot_name_with_a_line_break_does_not_start_a_line() {
    for b in BREAKS {
        let src = urdf(&format!("arm{b}{INJECTED}"), "l1", "j1");
        let text = match import_str("arm.urdf", &src) {
            Ok(t) => t,
            Err(e) => {
                // VT and FF are not characters of XML 1.0
                assert!(e.rendered.contains("not well-formed XML"), "{b}: {e}");
                assert_in_urdf("arm.urdf", &src, &e);
                continue;
            }
        };
        assert_loads(&text);
        let m = load_str("arm.toml", &text).unwrap();
        assert_eq!(m.module, "arm_urdf_x", "{b}");
        // the comment shows the name, escaped
        assert!(text.contains("(robot `arm\\"), "{text}");
    }
}

#[test]
fn quotes_and_backslashes_in_names_are_escaped() {
    for name in [
        "a&quot;b",
        "a\\b",
        "a\\&quot;",
        "\\u0041",
        "a'b",
        "a`b",
        "&quot;&quot;&quot;x",
    ] {
        let src = urdf(&format!("r{name}"), &format!("l{name}"), &format!("j{name}"));
        match import_str("q.urdf", &src) {
            Ok(text) => assert_loads(&text),
            Err(e) => assert_in_urdf("q.urdf", &src, &e),
        }
    }
    let src = urdf("arm", "l&quot;1\\", "j1");
    let text = import_str("q.urdf", &src).unwrap();
    let m = load_str("q.toml", &text).unwrap();
    assert!(m.frames.iter().any(|f| f.name == "l\"1\\"), "{text}");
}

#[test]
fn a_line_break_in_a_link_or_joint_name_is_an_error_in_the_urdf() {
    for b in BREAKS {
        for (link, joint) in [
            (format!("l{b}{INJECTED}"), "j1".to_string()),
            ("l1".into(), format!("j{b}{INJECTED}")),
        ] {
            let src = urdf("arm", &link, &joint);
            match import_str("arm.urdf", &src) {
                Ok(text) => assert_loads(&text),
                Err(e) => assert_in_urdf("arm.urdf", &src, &e),
            }
        }
    }
}

/// A scratch folder, removed when dropped.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn a_file_name_with_a_line_break_does_not_start_a_line() {
    let dir = Scratch(std::env::temp_dir().join(format!("modelc-urdf-text-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&dir.0);
    std::fs::create_dir_all(&dir.0).unwrap();
    let src = urdf("arm", "l1", "j1");
    for name in [
        "a\nurdf = \"x\".urdf",
        "a\r\n[model]\rname = \"b\".urdf",
        "a\u{2028}urdf = \"x\".urdf",
        "a\u{85}b\u{b}c\u{c}d.urdf",
        "a\u{202E}lrdu.urdf",
        "a\"b`c.urdf",
        "a\tb\u{1b}[2J.urdf",
    ] {
        let path: &Path = &dir.0.join(name);
        if std::fs::write(path, &src).is_err() {
            continue; // a file system that refuses the name
        }
        let text = read_model_file(path).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_loads(&text);
        assert!(text.starts_with("# Imported from the URDF file `a"), "{text}");
        // the file name is where an error of the URDF is
        let bad = src.replace("revolute", "floating");
        std::fs::write(path, &bad).unwrap();
        let e = model_dsl::load_file(path).unwrap_err();
        assert_eq!(e.count, 1, "{}", e.rendered);
        assert_eq!((e.items[0].line, e.items[0].column), (7, 26), "{}", e.rendered);
        // shown on one line
        assert!(
            e.rendered
                .lines()
                .all(|l| !l.starts_with("urdf") && !l.starts_with("[model")),
            "{}",
            e.rendered
        );
    }
}
