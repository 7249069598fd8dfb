//! Textbook forms of the planar 2-link arm's dynamics (Spong, Hutchinson &
//! Vidyasagar, *Robot Modeling and Control*, sec. 7.4.1), as the derivation
//! prints them: `D`, `G` and the Christoffel symbols entry by entry.
//!
//! The full listings of every model are `generated/equations/*.txt`,
//! committed and kept fresh by `generated_crate.rs`: a changed derivation
//! shows up there as a reviewable diff. These tests pin what a reader of
//! those listings should find: `D_11 = A cos q2 + B` with the textbook
//! coefficients, no `sin^2 + cos^2` left over, and each entry term by term
//! when the parameters stay symbolic.

use codegen::internal as generate;
use codegen::internal::listing;
use model_dsl::Model;
use std::path::Path;

fn load(file: &str) -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models").join(file);
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The listing of one kernel of a derived model.
fn kernel_listing(d: &codegen::internal::Derived, name: &str) -> String {
    listing::kernel(&d.cx, kernel(d, name))
}

fn kernel<'d>(d: &'d codegen::internal::Derived, name: &str) -> &'d codegen::internal::Kernel {
    d.kernels
        .iter()
        .find(|k| k.name == name)
        .unwrap_or_else(|| panic!("no kernel `{name}`"))
}

/// The listing's right-hand side of `label`, with the temporaries it names
/// written out in parentheses (one level: enough for the short D_11).
fn resolved(listing: &str, label: &str) -> String {
    let defs: Vec<(&str, &str)> = listing
        .lines()
        .filter_map(|l| l.split_once(" = "))
        .filter(|(n, _)| n.starts_with('t') || n.starts_with('s') || n.starts_with("c_"))
        .collect();
    let rhs = listing
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{label} = ")))
        .unwrap_or_else(|| panic!("no `{label}` in\n{listing}"));
    rhs.split(' ')
        .map(|tok| {
            // tokens are terms like `0.72*c_q2`; replace whole temporary names
            tok.split_inclusive(['*', '/'])
                .map(|f| {
                    let (name, op) = f.strip_suffix(['*', '/']).map_or((f, ""), |n| (n, &f[n.len()..]));
                    match defs.iter().find(|d| d.0 == name) {
                        Some((_, e)) => format!("({e}){op}"),
                        None => f.to_string(),
                    }
                })
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The value of a product/quotient of decimal numbers, `18*2/25`.
fn numeric_factor(s: &str) -> Option<f64> {
    let mut v = 1.0;
    let mut op = '*';
    let mut num = String::new();
    for ch in s.chars().chain(std::iter::once('*')) {
        if ch == '*' || ch == '/' {
            let x: f64 = num.parse().ok()?;
            v = if op == '*' { v * x } else { v / x };
            num.clear();
            op = ch;
        } else {
            num.push(ch);
        }
    }
    Some(v)
}

fn param(m: &Model, name: &str) -> f64 {
    m.params
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no parameter {name}"))
        .value
}

#[test]
fn planar_2link_mass_matrix_has_the_textbook_form() {
    // Textbook (Spong, Hutchinson & Vidyasagar, sec. 7.4.1):
    //   D_11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2,
    // i.e. A cos(q2) + B with A = 2 m2 l1 lc2, B = m1 lc1^2 + m2 (l1^2 +
    // lc2^2) + I1 + I2. Built from models/planar_2link.toml as shipped.
    let m = load("planar_2link.toml");
    let d = generate::derive_model(&m, "models/planar_2link.toml").unwrap();
    let text = kernel_listing(&d, "mass_matrix");
    let d11 = resolved(&text, "D[0][0]");
    assert!(!d11.contains("sin"), "no sin^2 + cos^2 left over: {d11}");
    // exactly two terms: (number) * cos(q2) * (number) and a number
    let terms: Vec<&str> = d11.split(" + ").collect();
    assert_eq!(terms.len(), 2, "D_11 = {d11}: not A cos(q2) + B");
    let trig: Vec<&&str> = terms.iter().filter(|t| t.contains("cos(q2)")).collect();
    assert_eq!(trig.len(), 1, "D_11 = {d11}: one cos(q2) term");
    let coeff = trig[0].replace("(cos(q2))", "1").replace("cos(q2)", "1");
    let a = numeric_factor(&coeff).unwrap_or_else(|| panic!("D_11 = {d11}: cos(q2) coefficient"));
    let constant = terms.iter().find(|t| !t.contains("cos")).unwrap();
    let b = numeric_factor(constant).unwrap_or_else(|| panic!("D_11 = {d11}: constant term"));
    let (m1, m2) = (param(&m, "m1"), param(&m, "m2"));
    let (l1, lc1, lc2) = (param(&m, "L1"), param(&m, "lc1"), param(&m, "lc2"));
    let (i1, i2) = (param(&m, "I1"), param(&m, "I2"));
    let a_book = 2.0 * m2 * l1 * lc2;
    let b_book = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + i1 + i2;
    assert!(
        (a - a_book).abs() <= 1e-12 * a_book,
        "D_11 = {d11}: cos coefficient {a} vs {a_book}"
    );
    assert!(
        (b - b_book).abs() <= 1e-12 * b_book,
        "D_11 = {d11}: constant {b} vs {b_book}"
    );
    eprintln!("planar_2link D_11 = {d11} (textbook: {a_book} cos(q2) + {b_book})");
}

/// `e` printed in the engine's canonical form: a kernel's sums and
/// products are regrouped for emission (factor and term pairs they share
/// computed once: `(i2 + m2*lc2^2)` inside `D_11`, `D_12` and `D_22`), and
/// rebuilding through the simplifying constructors flattens them again and
/// [`expand`] distributes the factors taken out, so the comparison with the
/// book is term by term.
fn canonical(cx: &mut codegen::sym::Ctx, e: codegen::sym::Id) -> String {
    let flat = cx.subst(e, &std::collections::HashMap::new());
    let expanded = expand(cx, flat);
    cx.infix(expanded)
}

/// Products distributed over sums (common factors taken out for emission,
/// `(m1*lc1 + l1*m2)*g*cos(q1)`, put back), through the engine's
/// expanding product.
fn expand(cx: &mut codegen::sym::Ctx, e: codegen::sym::Id) -> codegen::sym::Id {
    use codegen::sym::Node;
    match cx.node(e).clone() {
        Node::Add(ch) => {
            let t: Vec<_> = ch.iter().map(|&c| expand(cx, c)).collect();
            cx.sum(&t)
        }
        Node::Mul(ch) => ch.iter().fold(cx.one(), |acc, &c| {
            let c = expand(cx, c);
            cx.mul_expand(acc, c)
        }),
        _ => e,
    }
}

/// `s` split at the top-level (outside parentheses) occurrences of `sep`.
fn split_top<'a>(s: &'a str, sep: &str) -> Vec<&'a str> {
    let (mut out, mut depth, mut start, mut i) = (Vec::new(), 0i32, 0, 0);
    while i < s.len() {
        match s.as_bytes()[i] {
            b'(' => depth += 1,
            b')' => depth -= 1,
            _ if depth == 0 && s[i..].starts_with(sep) => {
                out.push(&s[start..i]);
                i += sep.len();
                start = i;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out.push(&s[start..]);
    out
}

/// A printed sum as a sorted list of terms, each with its top-level
/// factors sorted (the printer's order of commutative terms and factors is
/// not the point here; a trailing `/n` stays on its factor).
fn terms(sum: &str) -> Vec<String> {
    if sum == "0" {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (k, plus) in split_top(sum, " + ").into_iter().enumerate() {
        for (j, t) in split_top(plus, " - ").into_iter().enumerate() {
            let negative = j > 0 || (k == 0 && j == 0 && t.starts_with('-'));
            let t = t.strip_prefix('-').unwrap_or(t);
            let mut f = split_top(t, "*");
            f.sort();
            out.push(format!("{}{}", if negative { "-" } else { "" }, f.join("*")));
        }
    }
    out.sort();
    out
}

#[test]
fn planar_2link_dynamics_are_textbook_with_symbolic_parameters() {
    // The same file with every parameter kept symbolic (runtime), so that
    // each entry can be compared with the book term by term. Parameter
    // names print as lower-case identifiers (l1 = L1, i1 = I1). With
    // h = -m2 l1 lc2 sin q2 (the book's eq. 7.87 ff., c_ijk with C_kj =
    // sum_i c_ijk qd_i):
    //   D_11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2
    //   D_12 = D_21 = m2 (lc2^2 + l1 lc2 cos q2) + I2,  D_22 = m2 lc2^2 + I2
    //   c_121 = c_211 = c_221 = h,  c_112 = -h,  the other four 0
    //   G_1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2)
    //   G_2 = m2 lc2 g cos(q1 + q2)   (g = 9.81 = 981/100, along -y)
    let mut m = load("planar_2link.toml");
    for p in &mut m.params {
        p.runtime = true;
    }
    let mut d = generate::derive_model(&m, "models/planar_2link.toml").unwrap();
    let mut entries = |name: &str| -> Vec<Vec<String>> {
        let exprs = kernel(&d, name).exprs.clone();
        exprs.iter().map(|&e| terms(&canonical(&mut d.cx, e))).collect()
    };
    let want = |ts: &[&str]| -> Vec<String> { terms(&ts.join(" + ")) };

    let dm = entries("mass_matrix");
    let d12 = want(&["i2", "m2*lc2^2", "l1*lc2*m2*cos(q2)"]);
    assert_eq!(
        dm,
        vec![
            want(&["m1*lc1^2", "m2*l1^2", "m2*lc2^2", "2*l1*lc2*m2*cos(q2)", "i1", "i2"]),
            d12.clone(),
            d12,
            want(&["i2", "m2*lc2^2"]),
        ],
        "D (row-major)"
    );

    // c[i][j * 2 + k] = c_ijk (0-based in the code, 1-based in the book)
    let h = want(&["-l1*lc2*m2*sin(q2)"]);
    let minus_h = want(&["l1*lc2*m2*sin(q2)"]);
    let zero: Vec<String> = Vec::new();
    let c = entries("christoffel");
    assert_eq!(
        c,
        vec![
            zero.clone(), // c_111
            minus_h,      // c_112
            h.clone(),    // c_121
            zero.clone(), // c_122
            h.clone(),    // c_211
            zero.clone(), // c_212
            h,            // c_221
            zero,         // c_222
        ],
        "Christoffel symbols"
    );

    let g = entries("gravity");
    let g2 = want(&["9.81*cos(q1 + q2)*m2*lc2"]);
    assert_eq!(
        g,
        vec![
            want(&["9.81*cos(q1)*m1*lc1", "9.81*l1*cos(q1)*m2", "9.81*cos(q1 + q2)*m2*lc2"]),
            g2
        ],
        "G"
    );
    for k in ["mass_matrix", "christoffel", "gravity"] {
        eprintln!("planar_2link {k}:\n{}", kernel_listing(&d, k));
    }
}
