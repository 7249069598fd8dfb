//! The layers of `codegen` are what `src/lib.rs` says they are: every
//! module a layer's files name (parsed with `syn`: `use` trees and their
//! groups, `crate::` and `super::` paths in code, macro bodies, intra-doc
//! links) is a layer its row of the table allows, every top-level module
//! has a row, and no source file is over 600 lines without saying why at
//! its top.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// `layer -> allowed imports`, from the table in the crate docs.
fn table() -> BTreeMap<String, BTreeSet<String>> {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let names = |cell: &str| -> Vec<String> {
        cell.split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 1)
            .map(|(_, s)| s.to_string())
            .collect()
    };
    let mut t = BTreeMap::new();
    for line in lib.lines().filter_map(|l| l.strip_prefix("//! |")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 3 || cells[0] == "layer" || cells[0].starts_with("---") {
            continue;
        }
        let layer = names(cells[0]);
        let allowed = if cells[2] == "all" {
            [
                "sym",
                "kernel",
                "mechanics",
                "derive",
                "emit",
                "generate",
                "files",
                "build_api",
            ]
            .map(String::from)
            .into()
        } else {
            names(cells[2]).into_iter().collect()
        };
        t.insert(layer[0].clone(), allowed);
    }
    t
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The layer a file belongs to: its top-level module.
fn layer_of(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let first = rel.components().next()?.as_os_str().to_string_lossy().into_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// Every `crate::<name>` in a text (doc comments: their intra-doc links).
fn text_paths(text: &str, out: &mut BTreeSet<String>) {
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let before_ok = i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric() && rest.as_bytes()[i - 1] != b'_';
        let name: String = after
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if before_ok && !name.is_empty() {
            out.insert(name);
        }
        rest = after;
    }
}

/// Collects the top-level modules a file's code names, resolving `crate::`
/// and `super::` (through the file's module path and its inline modules)
/// in `use` trees (with their groups), in paths of expressions, types and
/// patterns, in macro bodies (token by token) and in doc comments.
struct Uses {
    /// The module path of the item being visited (`["mechanics", "ldlt", "tests"]`).
    module: Vec<String>,
    found: BTreeSet<String>,
}

impl Uses {
    /// The top-level module a path names, given its segments.
    fn resolve(&mut self, segments: &[String]) {
        let Some(first) = segments.first() else { return };
        match first.as_str() {
            "crate" => {
                if let Some(s) = segments.get(1) {
                    self.found.insert(s.clone());
                }
            }
            "super" => {
                let ups = segments.iter().take_while(|s| *s == "super").count();
                if ups >= self.module.len() {
                    // climbed to the crate root: the next segment is a layer
                    if let Some(s) = segments.get(ups) {
                        self.found.insert(s.clone());
                    }
                } else if let Some(top) = self.module.first() {
                    self.found.insert(top.clone());
                }
            }
            _ => {}
        }
    }

    /// Every path a `use` tree spells, as segments.
    fn use_paths(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                Self::use_paths(&p.tree, prefix, out);
                prefix.pop();
            }
            syn::UseTree::Name(n) => out.push(prefix.iter().cloned().chain([n.ident.to_string()]).collect()),
            syn::UseTree::Rename(r) => out.push(prefix.iter().cloned().chain([r.ident.to_string()]).collect()),
            syn::UseTree::Glob(_) => out.push(prefix.clone()),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    Self::use_paths(t, prefix, out);
                }
            }
        }
    }

    /// `crate :: name` and `super :: ...` sequences in a macro's tokens.
    fn tokens(&mut self, ts: proc_macro2::TokenStream) {
        let mut words: Vec<String> = Vec::new();
        let flush = |me: &mut Uses, words: &mut Vec<String>| {
            me.resolve(words);
            words.clear();
        };
        let mut colons = 0;
        for t in ts {
            match t {
                proc_macro2::TokenTree::Ident(i) if words.is_empty() || colons == 2 => {
                    words.push(i.to_string());
                    colons = 0;
                }
                proc_macro2::TokenTree::Punct(p) if p.as_char() == ':' && !words.is_empty() => colons += 1,
                proc_macro2::TokenTree::Group(g) => {
                    flush(self, &mut words);
                    self.tokens(g.stream());
                }
                other => {
                    flush(self, &mut words);
                    if let proc_macro2::TokenTree::Ident(i) = other {
                        words.push(i.to_string());
                    }
                    colons = 0;
                }
            }
        }
        flush(self, &mut words);
    }
}

impl<'a> syn::visit::Visit<'a> for Uses {
    fn visit_item_mod(&mut self, m: &'a syn::ItemMod) {
        self.module.push(m.ident.to_string());
        syn::visit::visit_item_mod(self, m);
        self.module.pop();
    }

    fn visit_item_use(&mut self, u: &'a syn::ItemUse) {
        let mut paths = Vec::new();
        Self::use_paths(&u.tree, &mut Vec::new(), &mut paths);
        for p in paths {
            self.resolve(&p);
        }
    }

    fn visit_path(&mut self, p: &'a syn::Path) {
        let segments: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.resolve(&segments);
        syn::visit::visit_path(self, p);
    }

    fn visit_macro(&mut self, m: &'a syn::Macro) {
        self.tokens(m.tokens.clone());
        syn::visit::visit_macro(self, m);
    }

    fn visit_attribute(&mut self, a: &'a syn::Attribute) {
        if let syn::Meta::NameValue(nv) = &a.meta {
            if nv.path.is_ident("doc") {
                if let syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s), ..
                }) = &nv.value
                {
                    text_paths(&s.value(), &mut self.found);
                }
            }
        }
        syn::visit::visit_attribute(self, a);
    }
}

/// The module path of a source file (`mechanics/dynamics/coriolis.rs` ->
/// `["mechanics", "dynamics", "coriolis"]`; `mod.rs` is its folder).
fn module_path(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.strip_suffix(".rs").unwrap_or(&last);
    if stem != "mod" && stem != "lib" && stem != "main" {
        parts.push(stem.to_string());
    }
    parts
}

/// The top-level modules the code of a file (at module path `module`) names.
fn crate_paths_in(module: Vec<String>, text: &str) -> BTreeSet<String> {
    let file = syn::parse_file(text).unwrap_or_else(|e| panic!("does not parse: {e}"));
    let mut v = Uses {
        module,
        found: BTreeSet::new(),
    };
    syn::visit::Visit::visit_file(&mut v, &file);
    v.found
}

#[test]
fn imports_follow_the_layer_table() {
    let table = table();
    assert!(table.len() >= 7, "layer table not found in lib.rs: {table:?}");
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for f in &files {
        let Some(layer) = layer_of(f) else { continue };
        seen.insert(layer.clone());
        let Some(allowed) = table.get(&layer) else {
            problems.push(format!(
                "{}: module `{layer}` has no row in the layer table",
                f.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        for used in crate_paths_in(module_path(f), &text) {
            if used != layer && !allowed.contains(&used) && table.contains_key(&used) {
                problems.push(format!(
                    "{}: `{layer}` uses `crate::{used}`, which its row does not allow",
                    f.display()
                ));
            }
        }
    }
    for layer in table.keys() {
        assert!(
            seen.contains(layer),
            "the table names `{layer}`, which is not a module of src/"
        );
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_checker_sees_a_violation() {
    // controls for the scanner itself: each way of naming another module
    let at = |module: &[&str], text: &str| crate_paths_in(module.iter().map(|s| s.to_string()).collect(), text);
    let want = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    assert_eq!(at(&["mechanics", "ldlt"], "use crate::emit::rust;"), want(&["emit"]));
    assert_eq!(
        at(&["mechanics", "ldlt"], "use crate::{derive::x, sym::Ctx};"),
        want(&["derive", "sym"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "use crate::{self as c, derive};"),
        want(&["self", "derive"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "fn f() { crate::derive::g(); }"),
        want(&["derive"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "fn f() -> crate::kernel::Stage { todo!() }"),
        want(&["kernel"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "use super::super::derive::x;"),
        want(&["derive"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "use super::lower::Lowering;"),
        want(&["mechanics"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "mod t { use super::super::super::emit; }"),
        want(&["emit"])
    );
    assert_eq!(
        at(
            &["mechanics", "ldlt"],
            "fn f() { let _ = format!(\"{}\", crate::emit::X); }"
        ),
        want(&["emit"])
    );
    assert_eq!(
        at(&["mechanics", "ldlt"], "/// see [`crate::kernel::Kernel`]\nfn f() {}"),
        want(&["kernel"])
    );
    assert_eq!(at(&["mechanics", "ldlt"], "fn f() { mycrate::sym::x(); }"), want(&[]));
}

#[test]
fn no_long_source_file_without_a_reason() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    rust_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-dsl/src"),
        &mut files,
    );
    let mut long = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines = text.lines().count();
        let reason = text.lines().take(30).any(|l| l.contains("Over 600 lines because"));
        if lines > 600 && !reason {
            long.push(format!("{}: {lines} lines", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "split these, or say at the top why not (\"Over 600 lines because ...\"):\n{}",
        long.join("\n")
    );
}
