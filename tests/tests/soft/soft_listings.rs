//! What a reviewer reads in the soft models' kinematic equation listings:
//! the arc transform through `S0(x) = sin(x)/x` (so no division by the
//! curvature, and the straight arc is no special case) with exact rational
//! constants, and the needle's tip in its textbook closed form.
//!
//! The full listings are `generated/equations/*.txt`, committed and kept
//! fresh by `generated_crate.rs`; this file checks properties of them and a
//! few small expressions, not their bytes.

use codegen::internal as generate;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One `## kernel  (N ops: a add, b mul, c div, d trig, e sqrt[, f special])`
/// section of a listing: its name, its operation counts by kind, its lines.
struct Section<'a> {
    name: &'a str,
    ops: Vec<(&'a str, u64)>,
    body: Vec<&'a str>,
}

impl Section<'_> {
    fn count(&self, kind: &str) -> u64 {
        self.ops.iter().find(|o| o.0 == kind).map_or(0, |o| o.1)
    }
}

fn sections(listing: &str) -> Vec<Section<'_>> {
    let mut out: Vec<Section> = Vec::new();
    for line in listing.lines() {
        if let Some(head) = line.strip_prefix("## ") {
            let (name, counts) = head
                .split_once("  (")
                .unwrap_or_else(|| panic!("section header `{line}`"));
            let counts = counts.trim_end_matches(')');
            let (_, kinds) = counts.split_once(": ").unwrap_or_else(|| panic!("op counts `{line}`"));
            let ops = kinds
                .split(", ")
                .map(|c| {
                    let (n, kind) = c.split_once(' ').unwrap();
                    (kind, n.parse().unwrap_or_else(|_| panic!("count `{c}` in `{line}`")))
                })
                .collect();
            out.push(Section {
                name,
                ops,
                body: Vec::new(),
            });
        } else if let Some(s) = out.last_mut() {
            if !line.starts_with('#') && !line.is_empty() {
                s.body.push(line);
            }
        }
    }
    out
}

/// The soft models' forward kinematics, Jacobians and backbone shapes
/// (`fk_*`, `jacobian_*`, `shape_*`): exact rational constants only (in the
/// derived expressions; the listings print them as decimals), the
/// arc through the special functions, and, for fk and Jacobians, no
/// division at all (the shapes of elongating delta-parametrised segments
/// divide by their length `l + dl`, never by a curvature). Read from the
/// committed listings of every model with a soft segment.
#[test]
fn soft_kinematics_listings_are_exact_and_division_free() {
    let mut models = Vec::new();
    for path in generate::model_files_in(&root().join("models")).unwrap() {
        let m = model_dsl::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        if !m
            .frames
            .iter()
            .any(|f| matches!(f.transform, model_dsl::Transform::Soft(_)))
        {
            continue;
        }
        let file = root().join(format!("generated/equations/{}.txt", m.module));
        let listing = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let mut kinds = [0usize; 3];
        for s in sections(&listing) {
            let Some(kind) = ["fk_", "jacobian_", "shape_"]
                .iter()
                .position(|p| s.name.starts_with(p))
            else {
                continue;
            };
            kinds[kind] += 1;
            let what = format!("{}: {}", m.module, s.name);
            for line in &s.body {
                let rhs = line.split_once(" = ").map_or(*line, |x| x.1);
                assert!(!rhs.contains("/kappa") && !rhs.contains("/(kappa"), "{what}: `{line}`");
            }
            assert!(s.count("special") > 0, "{what}: the arc without S0/S1");
            if kind < 2 {
                assert_eq!(s.count("div"), 0, "{what}: divisions");
            }
        }
        // listings print constants as decimals, as the code does: exactness
        // is a property of the expressions, so read it off the derivation
        let d = generate::derive_model(&m, &path.display().to_string()).unwrap();
        for k in d
            .kernels
            .iter()
            .filter(|k| ["fk_", "jacobian_", "shape_"].iter().any(|p| k.name.starts_with(p)))
        {
            let mut todo: Vec<codegen::sym::Id> = k.exprs.clone();
            todo.extend(k.stages.iter().flat_map(|st| st.bindings.iter().map(|b| b.1)));
            let mut seen = std::collections::HashSet::new();
            while let Some(id) = todo.pop() {
                if !seen.insert(id) {
                    continue;
                }
                let node = d.cx.node(id);
                assert!(
                    !matches!(node, codegen::sym::Node::Num(codegen::sym::Num::Float(_))),
                    "{}: {}: an inexact constant {}",
                    m.module,
                    k.name,
                    d.cx.infix(id)
                );
                todo.extend_from_slice(node.children());
            }
        }
        // every soft model here asks for all three (a section header
        // format the parser missed would leave these at 0)
        assert!(
            kinds.iter().all(|&k| k > 0),
            "{}: fk, jacobian, shape sections {kinds:?}",
            m.module
        );
        models.push(m.module.clone());
    }
    for must in ["soft_needle_1", "soft_needle_2", "soft_cable_arm", "soft_hybrid_finger"] {
        assert!(
            models.iter().any(|m| m == must),
            "{must} not among the soft models {models:?}"
        );
    }
}

/// `soft_needle_1` (one PCC arc of length L = 80 mm = 2/25 m, coordinates
/// kappa1, phi1): its tip position is the textbook `p = [cos(phi) (1 -
/// cos(kappa L))/kappa, sin(phi) (1 - cos(kappa L))/kappa, sin(kappa
/// L)/kappa]`, written through `1 - cos x = x^2/2 S0(x/2)^2` and `sin x = x
/// S0(x)`: `p = [kappa L^2/2 S0(kappa L/2)^2 cos(phi), ... sin(phi), L
/// S0(kappa L)]` with `L^2/2 = 2/625`, and its shape at arc length `s` is
/// the same with `s` for `L`.
#[test]
fn needle_tip_and_shape_are_the_textbook_arc() {
    let path = Path::new("models/soft_needle_1.toml");
    let m = model_dsl::load_file(&root().join(path)).unwrap_or_else(|e| panic!("{e}"));
    let mut d = generate::derive_model(&m, &path.display().to_string()).unwrap();
    let mut exprs = |name: &str| -> Vec<String> {
        let k = d
            .kernels
            .iter()
            .find(|k| k.name == name)
            .unwrap_or_else(|| panic!("no kernel `{name}`"));
        let roots = k.exprs.clone();
        // the kernels' products are regrouped for emission (shared factor
        // pairs); rebuilding through the simplifying constructors gives the
        // canonical flat form compared here
        roots
            .iter()
            .map(|&e| {
                let flat = d.cx.subst(e, &std::collections::HashMap::new());
                factors(&d.cx.infix(flat))
            })
            .collect()
    };
    let fk = exprs("fk_needle");
    let translation = [&fk[3], &fk[7], &fk[11]];
    let want = [
        "0.0032*kappa1*cos(phi1)*S0(0.04*kappa1)^2",
        "0.0032*kappa1*sin(phi1)*S0(0.04*kappa1)^2",
        "0.08*S0(0.08*kappa1)",
    ]
    .map(factors);
    assert_eq!(translation, [&want[0], &want[1], &want[2]], "needle tip");
    // the bottom row of a homogeneous transform
    assert_eq!(fk[12..], ["0", "0", "0", "1"].map(factors));
    let shape = exprs("shape_needle");
    let want = [
        "kappa1*cos(phi1)*S0(kappa1*s_arc/2)^2*s_arc^2/2",
        "kappa1*sin(phi1)*S0(kappa1*s_arc/2)^2*s_arc^2/2",
        "s_arc*S0(kappa1*s_arc)",
    ]
    .map(factors);
    assert_eq!(shape, want, "needle backbone");
}

/// A printed product with its top-level factors sorted (the printer's order
/// of commutative factors is not the point; a trailing `/n` stays on its
/// factor).
fn factors(product: &str) -> String {
    let mut f = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in product.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            '*' if depth == 0 => {
                f.push(&product[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    f.push(&product[start..]);
    f.sort();
    f.join("*")
}
