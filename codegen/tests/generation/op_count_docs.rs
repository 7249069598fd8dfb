//! The operation count in every generated kernel's docs is the count of
//! the code below it. Each committed function with an "Operation count
//! after CSE" sentence (one paragraph of its docs, which the emitter may
//! wrap over several lines) states its count there and nowhere else: no
//! second such sentence, no formulation sentence of the whole kernel
//! ("Computed by ...") with a count "for this part". The function is
//! parsed (syn) and its arithmetic counted from the tokens (with the
//! private functions of its module it calls, the tangent sections of a
//! large kernel), independently of the symbolic engine's counter.
//!
//! Counted as the docs define them: binary `+`/`-` are additions, `*`
//! multiplications, `/` divisions; `sin`, `cos`, `atan2` one trig each and
//! `sincos` two (in one call); `sqrt`; the guarded `sphj<n>` helpers,
//! `exp`, `log`, `fabs` and the `if`/`else if` chain of `sign` are special
//! functions; a unary minus on anything but a literal is a
//! negation (a negative literal is a constant).

use std::path::Path;
use syn::visit::{self, Visit};

#[derive(Default, Debug, PartialEq, Eq, Clone, Copy)]
struct Counted {
    add: u64,
    mul: u64,
    div: u64,
    trig: u64,
    calls: u64,
    sqrt: u64,
    special: u64,
    neg: u64,
}

impl<'ast> Visit<'ast> for Counted {
    fn visit_expr_binary(&mut self, e: &'ast syn::ExprBinary) {
        match e.op {
            syn::BinOp::Add(_) | syn::BinOp::Sub(_) => self.add += 1,
            syn::BinOp::Mul(_) => self.mul += 1,
            syn::BinOp::Div(_) => self.div += 1,
            _ => {}
        }
        visit::visit_expr_binary(self, e);
    }

    fn visit_expr_unary(&mut self, e: &'ast syn::ExprUnary) {
        if matches!(e.op, syn::UnOp::Neg(_)) && !matches!(*e.expr, syn::Expr::Lit(_)) {
            self.neg += 1;
        }
        visit::visit_expr_unary(self, e);
    }

    /// `sign x`: `if x > 0 { 1 } else if x < 0 { -1 } else { 0 }`, one chain.
    fn visit_expr_if(&mut self, e: &'ast syn::ExprIf) {
        let chain = matches!(&e.else_branch, Some((_, b)) if matches!(**b, syn::Expr::If(_)));
        if chain {
            self.special += 1;
            // the inner `if` of the chain is part of this one
            if let Some((_, b)) = &e.else_branch {
                if let syn::Expr::If(inner) = &**b {
                    self.visit_expr(&inner.cond);
                    self.visit_block(&inner.then_branch);
                    if let Some((_, last)) = &inner.else_branch {
                        self.visit_expr(last);
                    }
                }
            }
            self.visit_expr(&e.cond);
            self.visit_block(&e.then_branch);
            return;
        }
        visit::visit_expr_if(self, e);
    }

    fn visit_expr_call(&mut self, e: &'ast syn::ExprCall) {
        if let syn::Expr::Path(p) = &*e.func {
            let name = p.path.segments.last().map(|s| s.ident.to_string()).unwrap_or_default();
            match name.trim_end_matches('f') {
                "sin" | "cos" | "atan2" => {
                    self.trig += 1;
                    self.calls += 1;
                }
                "sinco" | "sincos" => {
                    self.trig += 2;
                    self.calls += 1;
                }
                "sqrt" | "sqrtf" => self.sqrt += 1,
                "exp" | "log" | "fabs" => self.special += 1,
                n if n.starts_with("sphj") => self.special += 1,
                _ => {}
            }
        }
        visit::visit_expr_call(self, e);
    }
}

/// The numbers of a doc line `Operation count after CSE: N (a add, b mul,
/// c div, d trig[ in k calls], e sqrt[, f special])[, and g negations].`
fn documented(line: &str) -> (u64, Counted) {
    let num = |key: &str| -> u64 {
        let words: Vec<&str> = line.split(|c: char| " ,().".contains(c)).collect();
        words
            .windows(2)
            .find(|w| w[1] == key)
            .and_then(|w| w[0].parse().ok())
            .unwrap_or(0)
    };
    let total: u64 = line
        .split("CSE: ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("a total");
    let trig = num("trig");
    let calls = if line.contains(" trig in ") {
        num("calls").max(num("call"))
    } else {
        trig
    };
    let neg = num("negations").max(num("negation"));
    let c = Counted {
        add: num("add"),
        mul: num("mul"),
        div: num("div"),
        trig,
        calls,
        sqrt: num("sqrt"),
        special: num("special"),
        neg,
    };
    (total, c)
}

/// The paragraphs of a doc comment: its lines between empty lines, each
/// paragraph's lines joined by a space (the emitter wraps long lines).
fn doc_paragraphs(attrs: &[syn::Attribute]) -> Vec<String> {
    let mut paragraphs: Vec<String> = Vec::new();
    let mut open = false;
    for line in doc_lines(attrs) {
        let line = line.trim();
        if line.is_empty() {
            open = false;
        } else if open {
            let p = paragraphs.last_mut().expect("an open paragraph");
            p.push(' ');
            p.push_str(line);
        } else {
            paragraphs.push(line.to_string());
            open = true;
        }
    }
    paragraphs
}

/// The sentences of `text` that state a count "for this part" and whose
/// part is the whole kernel ("Computed by ...", "Computed from ..."): such
/// a sentence would state the kernel's count a second time.
fn whole_kernel_part_counts(text: &str) -> Vec<String> {
    text.match_indices(" for this part")
        .map(|(at, _)| {
            let start = text[..at].rfind(". ").map_or(0, |i| i + 2);
            text[start..at].to_string()
        })
        .filter(|s| s.starts_with("Computed "))
        .collect()
}

fn doc_lines(attrs: &[syn::Attribute]) -> Vec<String> {
    attrs
        .iter()
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) if nv.path.is_ident("doc") => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s), ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// The names of the functions a block calls by a bare name.
#[derive(Default)]
struct Calls(Vec<String>);

impl<'ast> Visit<'ast> for Calls {
    fn visit_expr_call(&mut self, e: &'ast syn::ExprCall) {
        if let syn::Expr::Path(p) = &*e.func {
            if let Some(id) = p.path.get_ident() {
                self.0.push(id.to_string());
            }
        }
        visit::visit_expr_call(self, e);
    }
}

/// The count of a kernel's body plus those of the private functions of its
/// module it calls (a large kernel's tangent sections, one function each).
fn count_with_helpers(f: &syn::ItemFn, helpers: &[&syn::ItemFn]) -> Counted {
    let mut got = Counted::default();
    got.visit_block(&f.block);
    let mut calls = Calls::default();
    calls.visit_block(&f.block);
    for name in calls.0 {
        if let Some(h) = helpers.iter().find(|h| h.sig.ident == name) {
            got.visit_block(&h.block);
        }
    }
    got
}

fn check_items(items: &[syn::Item], file: &str, checked: &mut usize) {
    let helpers: Vec<&syn::ItemFn> = items
        .iter()
        .filter_map(|it| match it {
            syn::Item::Fn(f) if !matches!(f.vis, syn::Visibility::Public(_)) => Some(f),
            _ => None,
        })
        .collect();
    for item in items {
        match item {
            syn::Item::Mod(m) => {
                if let Some((_, inner)) = &m.content {
                    check_items(inner, file, checked);
                }
            }
            syn::Item::Fn(f) => {
                let paragraphs = doc_paragraphs(&f.attrs);
                let Some(line) = paragraphs
                    .iter()
                    .find(|l| l.contains("Operation count after CSE"))
                    .cloned()
                else {
                    continue;
                };
                let name = &f.sig.ident;
                // the count is stated once: one sentence, nowhere else
                let all = paragraphs.join(" ");
                assert_eq!(
                    all.matches("Operation count").count(),
                    1,
                    "{file}: `{name}`: the operation count is stated more than once"
                );
                assert_eq!(
                    whole_kernel_part_counts(&all),
                    Vec::<String>::new(),
                    "{file}: `{name}`: a formulation sentence restates the kernel's count"
                );
                let (total, want) = documented(&line);
                let got = count_with_helpers(f, &helpers);
                assert_eq!(
                    got, want,
                    "{file}: `{name}`: the code does not have the documented count `{line}`"
                );
                assert_eq!(
                    total,
                    want.add + want.mul + want.div + want.trig + want.sqrt + want.special,
                    "{file}: `{name}`: the total is not the sum of its parts"
                );
                *checked += 1;
            }
            _ => {}
        }
    }
}

#[test]
fn documented_counts_are_the_counts_of_the_generated_code() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/src");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("generated/src")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    let mut checked = 0;
    for p in &files {
        let src = std::fs::read_to_string(p).expect("read");
        let file = syn::parse_file(&src).expect("generated code parses");
        check_items(&file.items, &p.display().to_string(), &mut checked);
    }
    // every model has kernels with counts, in f64 and f32
    assert!(checked > 500, "only {checked} kernels checked");
}
