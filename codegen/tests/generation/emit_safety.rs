//! What a model file can do to the generated code: nothing but data.
//!
//! - Constants that are not finite in the target type (a folded overflow in
//!   `f64`, a value beyond the range of `f32`) are errors naming the file,
//!   the kernel and the precision, never a panic in the emitter.
//! - Text from the model (name, description, parameter docs, frame names,
//!   the file name) reaches the generated code only as escaped doc strings
//!   and comment lines: whatever it contains, the generated file parses to
//!   exactly the items the model asks for.

use codegen::internal::{generate_model, GenError};
use std::path::Path;

/// A one-link arm with the given DH `a`, mass and precisions, generating
/// only the energies.
fn link(a: &str, mass: &str, precisions: &str) -> String {
    format!(
        "[model]\nname = \"big\"\nunits = {{ length = \"m\", angle = \"rad\" }}\ngravity = [0, -9.81, 0]\n\
         precisions = {precisions}\n\n[joints]\nq1 = \"revolute\"\n\n[[chain]]\nname = \"arm\"\nparent = \"base\"\n\
         convention = \"standard\"\nrows = [\n  {{ frame = \"l1\", theta = \"q1\", d = 0, a = {a}, alpha = 0, tool = true, \
         inertia = {{ mass = {mass}, com = [-0.5, 0, 0], ixx = 0.01, iyy = 0.1, izz = 0.1 }} }},\n]\n\n\
         [outputs]\ndynamics = [\"energy\"]\n"
    )
}

fn emit_error(src: &str) -> String {
    match std::panic::catch_unwind(|| generate_model(Path::new("models/big.toml"), src)) {
        Err(_) => panic!("the generator panicked"),
        Ok(Ok(_)) => panic!("generated despite a non-finite constant"),
        Ok(Err(e @ GenError::Emit { .. })) => e.to_string(),
        Ok(Err(e)) => panic!("expected an emit error, got {e}"),
    }
}

#[test]
fn a_constant_that_overflows_f64_is_an_error() {
    let e = emit_error(&link("1e20", "1e308", "[\"f64\"]"));
    assert!(e.starts_with("models/big.toml: "), "{e}");
    assert!(
        e.contains("kernel `") && e.contains("(f64)") && e.contains("inf"),
        "{e}"
    );
}

#[test]
fn a_constant_beyond_the_range_of_f32_is_an_error() {
    // m a^2 = 1e40 is finite in f64, not in f32
    let src = link("1e20", "1", "[\"f32\"]");
    let e = emit_error(&src);
    assert!(
        e.contains("kernel `kinetic_energy` (f32)") && e.contains("outside the range of f32"),
        "{e}"
    );
    // the same model in f64 only is fine, with the value in exponent form
    let ok = generate_model(Path::new("big.toml"), &link("1e20", "1", "[\"f64\"]")).unwrap();
    assert!(
        ok.rust.contains("e40 * q1_d * q1_d") || ok.rust.contains("e39 * q1_d * q1_d"),
        "{}",
        ok.rust
    );
}

#[test]
fn a_default_beyond_the_range_of_f32_is_an_error() {
    let src = link("1", "1", "[\"f32\"]").replace(
        "[joints]",
        "[params]\nk = { value = \"1e39 kg\", runtime = true }\n\n[joints]",
    );
    let src = src.replace("mass = 1,", "mass = \"k\",");
    // refused by the front end (so by `check` too), at the value
    match generate_model(Path::new("big.toml"), &src) {
        Err(e @ GenError::Model(_)) => {
            let e = e.to_string();
            let line = src.lines().position(|l| l.starts_with("k = ")).unwrap() + 1;
            assert!(e.contains("`k` is 1e39, beyond the range of f32"), "{e}");
            assert!(e.contains(&format!("big.toml:{line}:")), "{e}");
            assert!(e.contains("precisions = [\"f64\"]"), "{e}");
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("generated a default of 1e39 in f32"),
    }
}

/// The top-level items of a generated file and the public functions and
/// other items of each module, as `kind name` strings.
fn items(src: &str) -> Vec<String> {
    fn walk(items: &[syn::Item], path: &str, out: &mut Vec<String>) {
        for it in items {
            match it {
                syn::Item::Mod(m) => {
                    let p = format!("{path}{}::", m.ident);
                    out.push(format!("mod {p}"));
                    if let Some((_, inner)) = &m.content {
                        walk(inner, &p, out);
                    }
                }
                syn::Item::Fn(f) => out.push(format!("fn {path}{}", f.sig.ident)),
                syn::Item::Const(c) => out.push(format!("const {path}{}", c.ident)),
                syn::Item::Struct(s) => out.push(format!("struct {path}{}", s.ident)),
                syn::Item::Impl(_) => out.push(format!("impl {path}")),
                syn::Item::Use(_) => out.push(format!("use {path}")),
                other => out.push(format!("other {path}{}", quote::quote!(#other))),
            }
        }
    }
    let file = syn::parse_file(src).unwrap_or_else(|e| panic!("generated code does not parse: {e}\n{src}"));
    assert!(file.attrs.is_empty(), "inner attributes: {src}");
    let mut out = Vec::new();
    walk(&file.items, "", &mut out);
    out
}

#[test]
fn model_text_cannot_add_items() {
    let evil = r#"*/ pub fn injected() {} /* \" \\ "#;
    let clean = "[model]\nname = \"arm\"\ndescription = \"An arm\"\n\
         units = { length = \"m\", angle = \"rad\" }\ngravity = [0, -9.81, 0]\nprecisions = [\"f64\"]\n\n\
         [params]\nm1 = { value = \"1.5 kg\", runtime = true, doc = \"mass\" }\n\n\
         [joints]\nq1 = \"revolute\"\n\n[[chain]]\nname = \"arm\"\nparent = \"base\"\nconvention = \"standard\"\nrows = [\n  \
         { frame = \"tip\", theta = \"q1\", d = 0, a = 1, alpha = 0, tool = true, \
         inertia = { mass = \"m1\", com = [-0.5, 0, 0], ixx = 0.01, iyy = 0.1, izz = 0.1 } },\n]\n\n\
         [outputs]\nfk = [\"tip\"]\ndynamics = [\"gravity\"]\n";
    // the front end refuses control characters in names and text ...
    let with_cr = clean.replace("An arm", "An arm\\r pub fn injected_cr() {}");
    assert!(
        model_dsl::load_str("evil.toml", &with_cr).is_err(),
        "a CR in a description is accepted"
    );
    let with_lf = clean.replace("frame = \"tip\"", "frame = \"tip\\n pub fn injected_frame() {}\"");
    assert!(
        model_dsl::load_str("evil.toml", &with_lf).is_err(),
        "a LF in a frame name is accepted"
    );
    // ... and the emitter escapes whatever text reaches it anyway: the IR
    // is given the texts the front end would refuse
    let mut model = model_dsl::load_str("evil.toml", clean).unwrap_or_else(|e| panic!("{e}"));
    model.description =
        format!("An arm\r pub fn injected_cr() {{}}\n// line two\u{2028} pub fn injected_ls() {{}} {evil}");
    model.params[0].doc = format!("mass\n}}\npub fn injected_doc() {{}}\r\n#[doc = \"x\"] {evil}");
    model.frames[0].name = "tip\n pub fn injected_frame() {}".into();
    let src = clean;
    let path = Path::new("models/evil\r\n pub fn injected_path() {}.toml");
    let out = codegen::internal::generate_loaded(&model, path, src, &codegen::internal::EmitOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let got = items(&out.rust);
    let want = [
        "mod f64::",
        "const f64::N",
        "const f64::JOINT_NAMES",
        "struct f64::Params",
        "impl f64::",
        "fn f64::fk_tip_pub_fn_injected_frame",
        "fn f64::gravity",
    ];
    let mut fns: Vec<&str> = got.iter().map(String::as_str).collect();
    fns.sort_unstable();
    let mut want: Vec<&str> = want.to_vec();
    want.sort_unstable();
    assert_eq!(fns, want, "{}", out.rust);
    // no line of the header or of a comment became code, and no raw line break survived
    for l in out.rust.lines() {
        let t = l.trim_start();
        assert!(
            !t.starts_with("pub fn injected") && !t.starts_with("#[doc = \"x\"]"),
            "{l}"
        );
    }
    assert!(!out.rust.contains('\r') && !out.rust.contains('\u{2028}'));
    // the listing: one line per equation, the text on comment lines only
    for l in out.listing.lines() {
        assert!(l.is_empty() || l.starts_with('#') || l.contains(" = "), "{l}");
    }
    assert!(!out.listing.contains('\r'));
}

#[test]
fn model_text_cannot_add_items_to_the_crate_root() {
    let dir = std::env::temp_dir().join(format!("modelc-emit-safety-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("arm.toml");
    std::fs::write(
        &model,
        "[model]\nname = \"arm\"\ndescription = \"A \\\"quoted\\\" arm \\\\\\n pub fn injected() {} */\"\n\
         units = { length = \"m\", angle = \"rad\" }\ngravity = [0, -9.81, 0]\n\n[joints]\nq1 = \"revolute\"\n\n\
         [[chain]]\nname = \"arm\"\nparent = \"base\"\nconvention = \"standard\"\nrows = [\n  \
         { frame = \"tip\", theta = \"q1\", d = 0, a = 1, alpha = 0, tool = true },\n]\n\n[outputs]\nfk = [\"tip\"]\n",
    )
    .unwrap();
    let files = codegen::internal::generate_crate(&[model]).unwrap_or_else(|e| panic!("{}", e[0]));
    std::fs::remove_dir_all(&dir).ok();
    let lib = &files.iter().find(|f| f.path.ends_with("lib.rs")).unwrap().contents;
    let file = syn::parse_file(lib).unwrap_or_else(|e| panic!("{e}\n{lib}"));
    let names: Vec<String> = file
        .items
        .iter()
        .map(|it| match it {
            syn::Item::Mod(m) => format!("mod {}", m.ident),
            other => format!("other {}", quote::quote!(#other)),
        })
        .collect();
    assert_eq!(names, ["mod arm"], "{lib}");
    let syn::Item::Mod(m) = &file.items[0] else {
        unreachable!()
    };
    let doc = m.attrs.iter().find(|a| a.path().is_ident("doc")).unwrap();
    let syn::Meta::NameValue(nv) = &doc.meta else { panic!() };
    let syn::Expr::Lit(syn::ExprLit {
        lit: syn::Lit::Str(s), ..
    }) = &nv.value
    else {
        panic!()
    };
    // the text as a string literal, its Markdown escaped (`\\` for `\`)
    assert_eq!(s.value(), "A \"quoted\" arm \\\\");
}
