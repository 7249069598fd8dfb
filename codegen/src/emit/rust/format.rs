//! Formatting a file of emitted code, and its section comments.
//!
//! Bodies longer than [`SECTION_MIN_STATEMENTS`] statements get section
//! comments (`// inputs`, one per group of stages, `// outputs`).
//! `prettyplease` drops comments, so the comments are data: the function
//! emitter keeps their texts in a [`Comments`] table and writes a marker
//! statement holding only the text's number (`__modelc_section!(7);`,
//! [`Comments::mark`]), which is short whatever the text, so the formatter
//! never breaks it over lines; [`format_file`] replaces each marker line
//! by `// <text>` from the table at the marker's indentation, and
//! [`strip_sections`] removes the markers from output that is not
//! formatted. No section comment depends on line width or on what it
//! says (a coordinate name of any length, quotes or backslashes). The doc
//! comments of the formatted file are wrapped ([`super::wrap`]).

use super::text::clean_line;
use super::wrap::wrap_docs;
use proc_macro2::{Span, TokenStream, TokenTree};
use quote::{format_ident, quote};

/// Bodies with more statements than this get section comments.
pub const SECTION_MIN_STATEMENTS: usize = 12;

/// The marker statement of a section comment (see [`format_file`]).
const SECTION_MARK: &str = "__modelc_section";

/// The section comments of one file, by number: what the markers in its
/// tokens stand for.
#[derive(Clone, Debug, Default)]
pub struct Comments(Vec<String>);

impl Comments {
    /// A marker statement for a comment of `text` (one line, through
    /// [`clean_line`]), which [`format_file`] turns into `// <text>`.
    pub(super) fn mark(&mut self, text: &str) -> TokenStream {
        let m = format_ident!("{}", SECTION_MARK);
        let n = proc_macro2::Literal::usize_unsuffixed(self.0.len());
        self.0.push(clean_line(text));
        quote!(#m!(#n);)
    }
}

/// Remove section markers from tokens (for output that is not formatted).
pub fn strip_sections(tokens: TokenStream) -> TokenStream {
    let tts: Vec<TokenTree> = tokens.into_iter().collect();
    let mut out = TokenStream::new();
    let mut i = 0;
    while i < tts.len() {
        let is_mark = matches!(&tts[i], TokenTree::Ident(id) if id == SECTION_MARK)
            && matches!(tts.get(i + 1), Some(TokenTree::Punct(p)) if p.as_char() == '!')
            && matches!(tts.get(i + 2), Some(TokenTree::Group(_)))
            && matches!(tts.get(i + 3), Some(TokenTree::Punct(p)) if p.as_char() == ';');
        if is_mark {
            i += 4;
            continue;
        }
        match &tts[i] {
            TokenTree::Group(g) => {
                let mut ng = proc_macro2::Group::new(g.delimiter(), strip_sections(g.stream()));
                ng.set_span(g.span());
                out.extend([TokenTree::Group(ng)]);
            }
            t => out.extend([t.clone()]),
        }
        i += 1;
    }
    out
}

/// [`format_file`] of each of a file's top-level `items` in turn, joined:
/// the same text as the whole file's, with the memory of the largest item
/// (a syntax tree takes about 40 bytes per byte of the code it holds, and
/// the `f64` and `f32` modules of a 40-coordinate model's derivatives are
/// each about 60 MB of code).
pub fn format_items(items: Vec<TokenStream>, comments: &Comments) -> Result<String, syn::Error> {
    let mut out = String::new();
    for item in items {
        out.push_str(&format_file(item, comments)?);
    }
    Ok(out)
}

/// Parse and pretty-print a whole file's tokens, wrapping its doc comments
/// ([`wrap_docs`]) and turning section markers into comments: each marker statement prints as a line of its own
/// (`__modelc_section!(0);`), which becomes `// <comments' text 0>` at the
/// same indentation. The result is checked: no marker left, and it still
/// parses.
pub fn format_file(tokens: TokenStream, comments: &Comments) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(tokens)?;
    let text = prettyplease::unparse(&file);
    // a large model's syntax tree takes as much memory as the rest: gone
    // before the second parse
    drop(file);
    // doc comments wrapped at the doc width: comments only, the code and
    // its parse are unchanged
    let text = wrap_docs(&text);
    if !text.contains(SECTION_MARK) {
        return Ok(text);
    }
    let open = format!("{SECTION_MARK}!(");
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let t = line.trim_start();
        let comment = t
            .strip_prefix(open.as_str())
            .and_then(|r| r.strip_suffix(");"))
            .and_then(|n| n.parse::<usize>().ok())
            .and_then(|n| comments.0.get(n));
        match comment {
            Some(c) => {
                out.push_str(&line[..line.len() - t.len()]);
                out.push_str("// ");
                out.push_str(c);
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    drop(text);
    let fail = |msg: &str| syn::Error::new(Span::call_site(), msg);
    if out.contains(SECTION_MARK) {
        return Err(fail("a section marker was not turned into a comment"));
    }
    syn::parse_file(&out).map_err(|e| fail(&format!("the code with section comments does not parse: {e}")))?;
    Ok(out)
}
