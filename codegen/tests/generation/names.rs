//! Names in generated code stand for one thing each. Symbols are interned
//! by name, and emitted temporaries are `t<digits>`: a joint called `t1`
//! used to be shadowed by temporary `t1` in the emitted Jacobian (wrong
//! numbers, no error), and a joint called like one of the generator's
//! intermediates or like another coordinate would silently be that symbol.

use codegen::internal::{generate_model, GenError};
use std::path::Path;

fn two_link(j1: &str, j2: &str) -> String {
    format!(
        "[model]\nname = \"two\"\nunits = {{ length = \"m\", angle = \"rad\" }}\ngravity = [-9.81, 0, 0]\n\n\
         [joints]\n{j1} = \"revolute\"\n{j2} = \"revolute\"\n\n[[chain]]\nname = \"arm\"\nparent = \"base\"\n\
         convention = \"standard\"\nrows = [\n  {{ frame = \"l1\", theta = \"{j1}\", d = 0, a = 1, alpha = 0, \
         inertia = {{ mass = 1, com = [-0.5, 0, 0], ixx = 0.01, iyy = 0.1, izz = 0.1 }} }},\n  \
         {{ frame = \"l2\", theta = \"{j2}\", d = 0, a = 1, alpha = 0, tool = true, inertia = {{ mass = 1, \
         com = [-0.5, 0, 0], ixx = 0.01, iyy = 0.1, izz = 0.1 }} }},\n]\n\n[outputs]\nfk = [\"l2\"]\n\
         jacobian = [\"l2\"]\ndynamics = \"all\"\n"
    )
}

/// Replace whole identifiers per `map`.
fn rename(text: &str, map: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(text.len());
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        let w = map
            .iter()
            .find(|(a, _)| *a == word.as_str())
            .map_or(word.as_str(), |(_, b)| b);
        out.push_str(w);
        word.clear();
    };
    for c in text.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// The code without comment and doc lines (they name the file and joints).
fn code(text: &str) -> String {
    text.lines()
        .filter(|l| {
            let t = l.trim_start();
            !t.starts_with("//") && !t.starts_with("#[doc")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn temporaries_avoid_joint_names() {
    let t = generate_model(Path::new("t.toml"), &two_link("t1", "t2")).unwrap();
    let q = generate_model(Path::new("q.toml"), &two_link("q1", "q2")).unwrap();
    // nothing but the argument destructuring binds a joint's name
    for j in ["t1", "t2"] {
        for pat in [format!("let {j} ="), format!("let ({j},"), format!(", {j}) =")] {
            assert!(!t.rust.contains(&pat), "`{pat}` in the emitted code");
        }
    }
    // and the two modules are the same code up to the names of joints and temporaries
    let mut map: Vec<(String, String)> = vec![("t1".into(), "q1".into()), ("t2".into(), "q2".into())];
    map.extend(["t1_d", "t1_dd", "t1_tau", "t2_d", "t2_dd", "t2_tau"].iter().map(|n| {
        let to = n.replacen('t', "q", 1);
        (n.to_string(), to)
    }));
    // sin/cos are named after their argument: `s_t1`, `c_t1_t2`
    for stem in ["t1", "t2", "t1_t2", "t2_t1"] {
        for f in ["s", "c"] {
            map.push((format!("{f}_{stem}"), format!("{f}_{}", stem.replace('t', "q"))));
        }
    }
    let width = |text: &str, stem: &str| -> Vec<String> {
        let mut v: Vec<String> = text
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| w.starts_with(stem) && w[stem.len()..].chars().all(|c| c.is_ascii_digit()))
            .filter(|w| w.len() > stem.len())
            .map(str::to_string)
            .collect();
        v.sort();
        v.dedup();
        v
    };
    for tmp in width(&t.rust, "tmp") {
        map.push((tmp.clone(), tmp.replacen("tmp", "t", 1)));
    }
    let pairs: Vec<(&str, &str)> = map.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let renamed = rename(&code(&t.rust), &pairs);
    // staged temporaries `s<k>_tmp<i>` -> `s<k>_t<i>`
    let renamed = renamed.replace("_tmp", "_t");
    // (line breaks and their trailing commas may differ: `tmp5` is longer than `t5`)
    let squeeze = |s: &str| {
        s.split_whitespace()
            .collect::<String>()
            .replace(",]", "]")
            .replace(",)", ")")
            .replace(",}", "}")
    };
    let (a, b) = (squeeze(&renamed), squeeze(&code(&q.rust)));
    if a != b {
        let at = a
            .bytes()
            .zip(b.bytes())
            .position(|(x, y)| x != y)
            .unwrap_or(a.len().min(b.len()));
        let lo = at.saturating_sub(80);
        panic!(
            "differ at {at}:\n{}\n{}",
            &a[lo..(at + 80).min(a.len())],
            &b[lo..(at + 80).min(b.len())]
        );
    }
    assert!(t.listing.contains("tmp"), "the listing names temporaries tmp<i> too");
}

/// A joint named like an intermediate (`b<i>` is the forward dynamics' bias
/// vector) is a different symbol from it: generation succeeds and the
/// intermediate takes another identifier (`b0_`). That the two namings
/// compute the same numbers is checked on compiled code in
/// `check_implies_compiles.rs`.
#[test]
fn a_joint_named_like_an_intermediate_is_its_own_symbol() {
    let out = generate_model(Path::new("m.toml"), &two_link("b0", "q2")).unwrap_or_else(|e| panic!("{e}"));
    let fd = out
        .rust
        .split("pub fn forward_dynamics")
        .nth(1)
        .expect("forward dynamics")
        .split("pub fn ")
        .next()
        .unwrap();
    assert!(fd.contains("let [b0, q2] = *q;"), "{fd}");
    assert!(fd.contains("let b0_ = "), "the bias entry is renamed:\n{fd}");
}

/// Names that fold together are rejected by the front end already, so
/// `check` and `generate` agree (the kernel validation behind it stays as a
/// second line of defence).
#[test]
fn names_that_fold_together_are_a_model_error() {
    let model_error = |src: &str| match generate_model(Path::new("m.toml"), src) {
        Err(e @ GenError::Model(_)) => e.to_string(),
        Err(e) => panic!("expected a model error, got {e}"),
        Ok(_) => panic!("generated despite the clash"),
    };
    let e = model_error(&two_link("J1", "j1"));
    assert!(e.contains("`J1`") && e.contains("`j1`") && e.contains("m.toml:"), "{e}");
    let e = model_error(&two_link("q1", "q1_d"));
    assert!(
        e.contains("`q1`") && e.contains("`q1_d`") && e.contains("m.toml:"),
        "{e}"
    );
}
