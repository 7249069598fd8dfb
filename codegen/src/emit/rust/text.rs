//! The one escaping path for text that comes from a model file: every
//! line of it goes through [`clean_line`] (via [`text_lines`] and
//! [`doc_attrs`]) before it reaches a doc attribute, a comment or a
//! listing.

use proc_macro2::TokenStream;
use quote::quote;

/// Whether `c` may not appear verbatim in a comment or doc line: control
/// characters (line breaks included), Unicode line and paragraph
/// separators, the byte-order mark and the bidirectional-text controls
/// (which `rustc` rejects in comments: they can make code read differently
/// from how it compiles).
fn is_unsafe_char(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{2028}' | '\u{2029}' | '\u{feff}' | '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}'
        )
}

/// One line of text made safe for a `//` comment, a doc line or a listing
/// line: every character that could end the line or change how it reads
/// (`is_unsafe_char`) is written as its escape (`\r`, `\u{202e}`); a tab
/// becomes a space. The single escaping path for model text on one line.
pub fn clean_line(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c == '\t' {
            out.push(' ');
        } else if is_unsafe_char(c) {
            match c {
                '\r' => out.push_str("\\r"),
                '\n' => out.push_str("\\n"),
                _ => out.extend(c.escape_unicode()),
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Text split into lines at `\n`, `\r\n` and `\r`, each line through
/// [`clean_line`] (trailing spaces removed). The single escaping path for
/// model text that may span lines.
pub fn text_lines(s: &str) -> Vec<String> {
    s.replace("\r\n", "\n")
        .split(['\n', '\r'])
        .map(|l| clean_line(l).trim_end().to_string())
        .collect()
}

/// `#[doc = "..."]` attributes (string literals built by `quote`) for
/// `paragraphs`, an empty doc line between two paragraphs; every line goes
/// through [`text_lines`] and starts with a space, so each prints as one
/// `/// ...` line.
pub fn doc_attrs(paragraphs: &[String]) -> TokenStream {
    let mut lines: Vec<String> = Vec::new();
    for (i, p) in paragraphs.iter().enumerate() {
        if i > 0 {
            lines.push(String::new());
        }
        lines.extend(
            text_lines(p)
                .into_iter()
                .map(|l| if l.is_empty() { l } else { format!(" {l}") }),
        );
    }
    let attrs = lines.iter().map(|l| quote!(#[doc = #l]));
    quote!(#(#attrs)*)
}

/// Model text made inert for rustdoc: Markdown reads it as the literal
/// text the user wrote, so a ```` ``` ```` fence is no doctest, `<script>`
/// no HTML, `[x]` no intra-doc link (`cargo doc -D warnings` stays quiet).
/// Line by line: leading spaces and tabs are dropped (they would form an
/// indented code block); a line that starts with `#`, `-`, `+` or `=`
/// (heading, list, setext underline) or with digits and `.` or `)` (ordered
/// list) has that character escaped; everywhere, `\`, `` ` ``, `*`, `[`,
/// `]`, `<`, `>`, `|` and `~` are backslash-escaped, `&` where it would
/// start an entity (`&amp;`), `:` in `://` (a bare URL), and `_` unless
/// it stands between two letters or digits (where it never emphasises:
/// `link_length` stays as it is). Text without these characters is
/// returned unchanged.
pub fn inert_markdown(text: &str) -> String {
    text.split('\n').map(inert_line).collect::<Vec<_>>().join("\n")
}

fn inert_line(line: &str) -> String {
    let line = line.trim_start_matches([' ', '\t']);
    let chars: Vec<char> = line.chars().collect();
    // the index of a character that would open a block at the line start
    let digits = chars.iter().take_while(|c| c.is_ascii_digit()).count();
    let block_at = match chars.first() {
        Some('#' | '-' | '+' | '=') => Some(0),
        Some(c) if c.is_ascii_digit() && matches!(chars.get(digits), Some('.' | ')')) => Some(digits),
        _ => None,
    };
    let mut out = String::with_capacity(line.len());
    for (i, &c) in chars.iter().enumerate() {
        let word = |k: Option<usize>| k.and_then(|k| chars.get(k)).is_some_and(|c| c.is_alphanumeric());
        let escape = match c {
            '\\' | '`' | '*' | '[' | ']' | '<' | '>' | '|' | '~' => true,
            // an entity (`&amp;`, `&#42;`) only
            '&' => chars.get(i + 1).is_some_and(|c| c.is_alphanumeric() || *c == '#'),
            // a bare URL (`https://...`), which rustdoc warns about
            ':' => chars.get(i + 1) == Some(&'/') && chars.get(i + 2) == Some(&'/'),
            '_' => !(word(i.checked_sub(1)) && word(Some(i + 1))),
            _ => block_at == Some(i),
        };
        if escape {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_text_is_escaped() {
        assert_eq!(clean_line("a\r pub fn x() {}"), "a\\r pub fn x() {}");
        assert_eq!(clean_line("x\u{202e}y\u{2028}"), "x\\u{202e}y\\u{2028}");
        assert_eq!(text_lines("a\r\nb\rc\nd */"), ["a", "b", "c", "d */"]);
        let t = doc_attrs(&["one\ntwo".into(), "three".into()]).to_string();
        assert_eq!(t.matches("# [doc").count(), 4, "{t}");
    }

    #[test]
    fn model_text_is_inert_markdown() {
        assert_eq!(
            inert_markdown("link length of the arm, 0.3 m"),
            "link length of the arm, 0.3 m"
        );
        assert_eq!(inert_markdown("upper_arm mass"), "upper_arm mass");
        assert_eq!(inert_markdown("_private_ *b* `c`"), "\\_private\\_ \\*b\\* \\`c\\`");
        assert_eq!(
            inert_markdown("```rust\npanic!()\n```"),
            "\\`\\`\\`rust\npanic!()\n\\`\\`\\`"
        );
        assert_eq!(
            inert_markdown("<script>[link] a|b ~x~ &amp; & b"),
            "\\<script\\>\\[link\\] a\\|b \\~x\\~ \\&amp; & b"
        );
        assert_eq!(
            inert_markdown("# h\n- l\n    code\n12. n\n=="),
            "\\# h\n\\- l\ncode\n12\\. n\n\\=="
        );
        assert_eq!(inert_markdown("a\\b"), "a\\\\b");
        assert_eq!(inert_markdown("see https://x.org, a: b"), "see https\\://x.org, a: b");
    }
}
