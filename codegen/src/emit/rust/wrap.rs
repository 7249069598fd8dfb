//! Wrapping the doc comments of a formatted file at [`DOC_WIDTH`]
//! columns: the emitter writes each paragraph of a doc as one line, and
//! [`wrap_docs`] breaks the long ones at spaces, the way a careful author
//! would. Only prose is broken, never inside a code span, a link, an
//! escape or before a word that would start a Markdown block on a line of
//! its own (a list marker, a heading, a quote, a table cell, a fence, an
//! ordered-list number); headings, table rows, code blocks (fenced or
//! indented), quotes and HTML lines are kept as they are. What cannot be
//! broken (a line without a break point, a code span longer than the
//! width) runs past the width. A list item's continuation lines are
//! indented to its text (clippy's `doc_lazy_continuation`). The result
//! depends on the text only: deterministic. [`unwrap_docs`] joins the
//! lines back, for checks that read a paragraph at a time.

/// The width a wrapped doc line keeps within, in characters, its
/// indentation and `/// ` or `//! ` included.
pub const DOC_WIDTH: usize = 100;

/// `text` (a formatted file) with every doc-comment line (`///` or `//!`,
/// any indentation) longer than [`DOC_WIDTH`] broken into lines of at most
/// that width where it can be. Other lines are unchanged.
pub fn wrap_docs(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 16);
    // the fence (```` ``` ```` or `~~~`) of the code block a doc is in, by
    // doc block (a non-doc line ends it)
    let mut fence: Option<String> = None;
    for line in text.split_inclusive('\n') {
        let (body, nl) = match line.strip_suffix('\n') {
            Some(b) => (b, "\n"),
            None => (line, ""),
        };
        let Some((prefix, content)) = doc_parts(body) else {
            fence = None;
            out.push_str(line);
            continue;
        };
        let t = content.trim_start();
        if let Some(f) = &fence {
            if t.starts_with(f.as_str()) {
                fence = None;
            }
            out.push_str(line);
            continue;
        }
        if t.starts_with("```") || t.starts_with("~~~") {
            fence = Some(t[..3].to_string());
            out.push_str(line);
            continue;
        }
        if body.chars().count() <= DOC_WIDTH || kept_whole(content) {
            out.push_str(line);
            continue;
        }
        let lead = content.len() - t.len();
        let hang = lead + list_marker(t).unwrap_or(0);
        let first = format!("{prefix}{}", &content[..lead]);
        let rest = format!("{prefix}{}", " ".repeat(hang));
        for (i, piece) in wrap(t, first.chars().count(), rest.chars().count()).iter().enumerate() {
            out.push_str(if i == 0 { &first } else { &rest });
            out.push_str(piece);
            out.push('\n');
        }
        if nl.is_empty() {
            out.pop();
        }
    }
    out
}

/// `text` with every doc line that [`wrap_docs`] could have broken off
/// the doc line before it joined back to it (a space between): what a
/// check reads to see each paragraph and list item of the docs as one
/// line, as the emitter wrote it. A line continues the one before when
/// both are doc lines of the same indentation and kind, neither is empty,
/// the earlier is not one [`wrap_docs`] keeps whole nor in a code block,
/// and the later does not start a list item or another block.
pub fn unwrap_docs(text: &str) -> String {
    let mut out: Vec<String> = Vec::new();
    // whether the last line written may take a continuation, and its prefix
    let mut open: Option<String> = None;
    let mut fence: Option<String> = None;
    for line in text.lines() {
        let Some((prefix, content)) = doc_parts(line) else {
            open = None;
            fence = None;
            out.push(line.to_string());
            continue;
        };
        let t = content.trim_start();
        if let Some(f) = &fence {
            if t.starts_with(f.as_str()) {
                fence = None;
            }
            open = None;
            out.push(line.to_string());
            continue;
        }
        if t.starts_with("```") || t.starts_with("~~~") {
            fence = Some(t[..3].to_string());
            open = None;
            out.push(line.to_string());
            continue;
        }
        let continues = open.as_deref() == Some(prefix)
            && !t.is_empty()
            && list_marker(t).is_none()
            && !starts_block(t)
            && !kept_whole(t);
        match out.last_mut() {
            Some(last) if continues => {
                last.push(' ');
                last.push_str(t);
            }
            _ => out.push(line.to_string()),
        }
        // a joined line keeps the paragraph open (a list item's text may
        // be indented as deep as a code block)
        let takes_more = continues || (!t.is_empty() && !kept_whole(content));
        open = takes_more.then(|| prefix.to_string());
    }
    let mut joined = out.join("\n");
    if text.ends_with('\n') {
        joined.push('\n');
    }
    joined
}

/// A doc line's prefix (indentation, `///` or `//!` and the space after
/// it) and its text; `None` for any other line (`////` is a comment).
fn doc_parts(line: &str) -> Option<(&str, &str)> {
    let t = line.trim_start_matches(' ');
    let indent = line.len() - t.len();
    let rest = t.strip_prefix("///").or_else(|| t.strip_prefix("//!"))?;
    if rest.starts_with('/') {
        return None;
    }
    let text = rest.strip_prefix(' ')?;
    let at = indent + 3 + 1;
    Some((&line[..at], text))
}

/// Whether a doc line is kept as it is, whatever its length: a heading, a
/// table row, a quote, an HTML line or an indented code block.
fn kept_whole(content: &str) -> bool {
    let t = content.trim_start();
    content.len() - t.len() >= 4 || t.starts_with(['#', '|', '>', '<'])
}

/// The width of a list item's marker and the spaces after it (`- `,
/// `* `, `+ `, `12. `, `3) `): where its continuation lines start.
fn list_marker(t: &str) -> Option<usize> {
    let b = t.as_bytes();
    let digits = b.iter().take_while(|c| c.is_ascii_digit()).count();
    let marker = match b.first()? {
        b'-' | b'*' | b'+' => 1,
        _ if (1..=9).contains(&digits) && matches!(b.get(digits), Some(b'.' | b')')) => digits + 1,
        _ => return None,
    };
    let spaces = b[marker..].iter().take_while(|&&c| c == b' ').count();
    ((1..=4).contains(&spaces) && marker + spaces < b.len()).then_some(marker + spaces)
}

/// Whether a line that starts with `word` would start a Markdown block
/// rather than continue a paragraph: a heading (`#`), a quote (`>`), a
/// table cell (`|`), an HTML tag (`<`), a list item (`-`, `+`, `*` or
/// `12.`, `3)` before a space or the end), a thematic break or setext
/// underline (`--`, `**`, `__`, `==`), a fence (```` ``` ````, `~~~`).
fn starts_block(word: &str) -> bool {
    let b = word.as_bytes();
    let after = |i: usize| b.get(i).is_none_or(|&c| c == b' ');
    let digits = b.iter().take_while(|c| c.is_ascii_digit()).count();
    match b.first() {
        Some(b'#' | b'>' | b'|' | b'<') => true,
        Some(&c @ (b'-' | b'+' | b'*' | b'=' | b'_')) => after(1) || b.get(1) == Some(&c),
        Some(b'`' | b'~') => b.len() >= 3 && b[1] == b[0] && b[2] == b[0],
        Some(_) => digits > 0 && matches!(b.get(digits), Some(b'.' | b')')) && after(digits + 1),
        None => false,
    }
}

/// The byte offsets of the spaces in `t` at which a line may break: outside
/// code spans (a run of backticks to the next run of the same length),
/// outside links (`[...]` with its matching bracket, and a `(...)` right
/// after it), not after a backslash, not beside another space, and not
/// before a word that would start a block ([`starts_block`]).
fn break_points(t: &str) -> Vec<usize> {
    let b = t.as_bytes();
    // matching brackets of links: an unmatched one is literal text
    let mut close_of = vec![usize::MAX; b.len()];
    let mut stack = Vec::new();
    let mut code: Option<usize> = None;
    let mut i = 0;
    // code spans first: brackets inside them do not count
    let mut in_code = vec![false; b.len()];
    while i < b.len() {
        match b[i] {
            b'\\' if code.is_none() => i += 2,
            b'`' => {
                let run = b[i..].iter().take_while(|&&c| c == b'`').count();
                match code {
                    Some(n) if n == run => code = None,
                    Some(_) => {}
                    None if closes(&b[i + run..], run) => code = Some(run),
                    None => {}
                }
                in_code[i..i + run].fill(true);
                i += run;
            }
            _ => {
                if code.is_some() {
                    in_code[i] = true;
                }
                i += 1;
            }
        }
    }
    let mut i = 0;
    while i < b.len() {
        if in_code[i] {
            i += 1;
            continue;
        }
        match b[i] {
            b'\\' => i += 1,
            b'[' => stack.push(i),
            b']' => {
                if let Some(o) = stack.pop() {
                    close_of[o] = i;
                }
            }
            _ => {}
        }
        i += 1;
    }
    // the bytes inside links (brackets and a following `(...)`)
    let mut in_link = vec![false; b.len()];
    for o in 0..b.len() {
        let c = close_of[o];
        if c == usize::MAX {
            continue;
        }
        let mut end = c;
        if b.get(c + 1) == Some(&b'(') {
            let mut depth = 0;
            for (k, &ch) in b.iter().enumerate().skip(c + 1) {
                match ch {
                    b'(' => depth += 1,
                    b')' => {
                        depth -= 1;
                        if depth == 0 {
                            end = k;
                            break;
                        }
                    }
                    _ => {}
                }
            }
        }
        in_link[o..=end].fill(true);
    }
    (1..b.len().saturating_sub(1))
        .filter(|&i| {
            b[i] == b' '
                && !in_code[i]
                && !in_link[i]
                && b[i - 1] != b' '
                && b[i - 1] != b'\\'
                && b[i + 1] != b' '
                && !starts_block(&t[i + 1..])
        })
        .collect()
}

/// Whether `b` holds a run of exactly `run` backticks (a code span's end).
fn closes(b: &[u8], run: usize) -> bool {
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'`' {
            let r = b[i..].iter().take_while(|&&c| c == b'`').count();
            if r == run {
                return true;
            }
            i += r;
        } else {
            i += 1;
        }
    }
    false
}

/// `t` in pieces, the first to follow `first` columns of prefix, the rest
/// `rest`: greedily as many words as fit in [`DOC_WIDTH`], broken at
/// [`break_points`] only; a piece with no break point short enough runs on
/// to the first one after it.
fn wrap(t: &str, first: usize, rest: usize) -> Vec<&str> {
    let points = break_points(t);
    // the column (in characters) of each byte offset
    let cols: Vec<usize> = {
        let mut v = vec![0; t.len() + 1];
        let mut col = 0;
        for (i, ch) in t.char_indices() {
            v[i..i + ch.len_utf8()].fill(col);
            col += 1;
        }
        v[t.len()] = col;
        v
    };
    let mut pieces = Vec::new();
    let mut start = 0;
    let mut k = 0;
    loop {
        let room = DOC_WIDTH.saturating_sub(if pieces.is_empty() { first } else { rest });
        if cols[t.len()] - cols[start] <= room {
            pieces.push(&t[start..]);
            return pieces;
        }
        // the last break point that fits, else the first one after
        let mut fit = None;
        while k < points.len() && cols[points[k]] - cols[start] <= room {
            fit = Some(points[k]);
            k += 1;
        }
        let at = match fit.or_else(|| points.get(k).copied()) {
            Some(at) => at,
            None => {
                pieces.push(&t[start..]);
                return pieces;
            }
        };
        if fit.is_none() {
            k += 1;
        }
        pieces.push(&t[start..at]);
        start = at + 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn long(words: usize) -> String {
        (0..words).map(|i| format!("w{i}")).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn prose_is_wrapped_at_the_width() {
        let text = format!("    /// {}\nfn f() {{}}\n", long(60));
        let out = wrap_docs(&text);
        let docs: Vec<&str> = out.lines().filter(|l| l.contains("///")).collect();
        assert!(docs.len() > 2, "{out}");
        assert!(
            docs.iter()
                .all(|l| l.chars().count() <= DOC_WIDTH && l.starts_with("    /// w")),
            "{out}"
        );
        let joined: Vec<&str> = docs.iter().map(|l| &l[8..]).collect();
        assert_eq!(joined.join(" "), long(60));
        assert!(out.ends_with("fn f() {}\n"));
        assert_eq!(unwrap_docs(&out), text);
        // short lines, other lines and a second pass are unchanged
        assert_eq!(wrap_docs(&out), out);
        assert_eq!(wrap_docs("/// short\n// a comment\n"), "/// short\n// a comment\n");
    }

    #[test]
    fn code_spans_links_and_blocks_are_never_broken() {
        let span = format!("`{}`", long(40));
        let text = format!("/// {} {span} [`a b`](c::d) {}\n", long(20), long(20));
        let out = wrap_docs(&text);
        assert!(out.lines().any(|l| l.contains(&span)), "{out}");
        assert!(out.contains("[`a b`](c::d)"), "{out}");
        // headings, tables, fenced blocks and indented code stay whole
        for kept in [
            format!("/// # {}\n", long(40)),
            format!("/// | {} |\n", long(40)),
            format!("/// ```text\n/// {}\n/// ```\n", long(40)),
            format!("///     {}\n", long(40)),
        ] {
            assert_eq!(wrap_docs(&kept), kept);
        }
        // no line starts with what would make a list or a heading of it
        let text = format!("/// {} - x + y # z 1. w {}\n", long(25), long(25));
        let out = wrap_docs(&text);
        for l in out.lines() {
            assert!(!l[4..].starts_with(['-', '+', '#', '1']), "{out}");
        }
        // an unbreakable line stays as it is
        let one = format!("/// {}\n", "x".repeat(200));
        assert_eq!(wrap_docs(&one), one);
    }

    #[test]
    fn list_items_continue_at_their_text() {
        let text = format!("/// - {}\n/// 12. {}\n", long(40), long(60));
        let out = wrap_docs(&text);
        let lines: Vec<&str> = out.lines().collect();
        assert!(lines[0].starts_with("/// - w0"), "{out}");
        assert!(lines[1].starts_with("///   w"), "{out}");
        let n = lines.iter().position(|l| l.starts_with("/// 12.")).unwrap();
        assert!(lines[n + 1].starts_with("///     w"), "{out}");
        assert_eq!(unwrap_docs(&out), text);
    }
}
