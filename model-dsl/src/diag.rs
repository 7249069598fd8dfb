//! Diagnostics: collected while loading, rendered with codespan-reporting
//! (no colour, ASCII art) into [`Diagnostics::rendered`].

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor::NoColor, Chars};
use std::ops::Range;

/// One error, located in the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// What is wrong, e.g. "unknown parameter `A4`".
    pub message: String,
    /// 1-based line and column (in characters) of the primary span.
    pub line: usize,
    /// See `line`.
    pub column: usize,
    /// Byte range of the primary span (`None`: no position) in the text
    /// as given to the loader: `load_str`'s source, `load_bytes`' bytes,
    /// the file's bytes for `load_file` (a byte-order mark included).
    /// Lines and columns count from after a byte-order mark.
    pub span: Option<Range<usize>>,
    /// Text under the marker, e.g. "not a parameter or joint".
    pub label: String,
    /// Further notes and hints (`help: ...`).
    pub notes: Vec<String>,
}

/// All errors found in one model file.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{rendered}")]
pub struct Diagnostics {
    /// The rendered report (no colour): `error: ...` blocks with file:line:col.
    pub rendered: String,
    /// Number of errors.
    pub count: usize,
    /// The individual errors, in source order.
    pub items: Vec<Diagnostic>,
}

/// An error under construction (crate-internal builder).
#[derive(Debug, Clone)]
pub(crate) struct Diag {
    pub message: String,
    /// (span, label, primary)
    pub labels: Vec<(Range<usize>, String, bool)>,
    pub notes: Vec<String>,
}

impl Diag {
    pub(crate) fn new(message: impl Into<String>) -> Diag {
        Diag {
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// The main position of the error.
    pub(crate) fn at(mut self, span: Range<usize>, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), true));
        self
    }

    /// A related position.
    pub(crate) fn also(mut self, span: Range<usize>, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), false));
        self
    }

    pub(crate) fn note(mut self, note: impl Into<String>) -> Diag {
        self.notes.push(note.into());
        self
    }

    pub(crate) fn help(mut self, help: impl Into<String>) -> Diag {
        self.notes.push(format!("help: {}", help.into()));
        self
    }

    pub(crate) fn help_opt(self, help: Option<String>) -> Diag {
        match help {
            Some(h) => self.help(h),
            None => self,
        }
    }

    fn primary_start(&self) -> usize {
        self.labels.iter().find(|l| l.2).map(|l| l.0.start).unwrap_or(0)
    }
}

/// Clamp a span into `src` and onto char boundaries.
fn clamp(src: &str, r: &Range<usize>) -> Range<usize> {
    let mut s = r.start.min(src.len());
    let mut e = r.end.min(src.len()).max(s);
    while !src.is_char_boundary(s) {
        s -= 1;
    }
    while !src.is_char_boundary(e) {
        e += 1;
    }
    s..e
}

/// 1-based line and column (in characters) of byte `at`.
pub(crate) fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, src[start..at].chars().count() + 1)
}

/// Longest name or value (in characters) quoted in a message.
const MAX_QUOTED: usize = 120;

/// Message text fit for one line: whatever is quoted between backticks
/// (names, values from the file) has its control characters escaped and
/// is cut after [`MAX_QUOTED`] characters.
fn tidy(s: &str) -> String {
    if !s.contains('`') {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    for (i, part) in s.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 {
            out.push_str(&crate::names::shown(part, MAX_QUOTED));
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Source lines longer than this (in characters) are shown as a window
/// around the marked column.
const MAX_LINE: usize = 300;
/// Characters shown before the marked column in a window.
const BEFORE: usize = 60;
/// Characters shown in a window.
const WINDOW: usize = 160;
const ELLIPSIS: &str = "...";

/// The source as shown in one report: lines longer than [`MAX_LINE`] are
/// cut to a window (with `...`) around the labels on them. Line numbers
/// stay; columns in the `file:line:col` header are those of the original
/// line.
struct Excerpt<'a> {
    name: &'a str,
    text: String,
    line_starts: Vec<usize>,
    /// Per line of `text`: characters of the original line left out before
    /// the window, minus the `...` put in their place.
    col_shift: Vec<isize>,
}

/// Byte offsets of line starts (as codespan counts lines).
fn line_starts(s: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(s.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte offset of the character `n` chars after (or before) byte `from`.
fn chars_after(s: &str, from: usize, n: usize) -> usize {
    s[from..]
        .char_indices()
        .nth(n)
        .map(|(i, _)| from + i)
        .unwrap_or(s.len())
}

fn chars_before(s: &str, from: usize, n: usize) -> usize {
    if n == 0 {
        return from;
    }
    s[..from].char_indices().rev().nth(n - 1).map(|(i, _)| i).unwrap_or(0)
}

impl<'a> Excerpt<'a> {
    /// The excerpt for `labels` (spans into `src`, clamped), with the
    /// labels mapped into it; `None` when no line needs cutting.
    fn new(
        name: &'a str,
        src: &str,
        labels: &[Range<usize>],
        primary: usize,
    ) -> Option<(Excerpt<'a>, Vec<Range<usize>>)> {
        let starts = line_starts(src);
        let line_end = |k: usize| -> usize {
            // Without the line feed (and a CR before it).
            let e = starts.get(k + 1).map(|s| s - 1).unwrap_or(src.len());
            if e > starts[k] && src.as_bytes()[e - 1] == b'\r' {
                e - 1
            } else {
                e
            }
        };
        let long: Vec<bool> = (0..starts.len())
            .map(|k| src[starts[k]..line_end(k)].chars().count() > MAX_LINE)
            .collect();
        if !long.iter().any(|l| *l) {
            return None;
        }
        let line_of = |at: usize| starts.partition_point(|&s| s <= at) - 1;
        let mut text = String::with_capacity(src.len().min(1 << 16));
        let mut new_starts = Vec::with_capacity(starts.len());
        let mut col_shift = Vec::with_capacity(starts.len());
        // Per line: (window start, window end, offset of the window in `text`).
        let mut windows: Vec<Option<(usize, usize, usize)>> = vec![None; starts.len()];
        for k in 0..starts.len() {
            new_starts.push(text.len());
            let (s, e) = (starts[k], line_end(k));
            let full_end = starts.get(k + 1).copied().unwrap_or(src.len());
            if !long[k] {
                text.push_str(&src[s..full_end]);
                col_shift.push(0);
                continue;
            }
            // Centre on the primary label if it is on this line, else on
            // the first label that is.
            let anchor = std::iter::once(primary)
                .chain(labels.iter().flat_map(|r| [r.start, r.end]))
                .find(|&a| a >= s && a <= e)
                .unwrap_or(s);
            let ws = chars_before(src, anchor, BEFORE).max(s);
            let we = chars_after(src, ws, WINDOW).min(e);
            let lead = if ws > s { ELLIPSIS } else { "" };
            text.push_str(lead);
            let at = text.len();
            text.push_str(&src[ws..we]);
            if we < e {
                text.push_str(ELLIPSIS);
            }
            text.push_str(&src[e..full_end]);
            windows[k] = Some((ws, we, at));
            col_shift.push(src[s..ws].chars().count() as isize - lead.chars().count() as isize);
        }
        let map = |x: usize| -> usize {
            let k = line_of(x.min(src.len()));
            match windows[k] {
                None => new_starts[k] + (x - starts[k]),
                Some((ws, we, at)) => {
                    if x <= ws {
                        at
                    } else if x >= we {
                        at + (we - ws)
                    } else {
                        at + (x - ws)
                    }
                }
            }
        };
        let mapped = labels
            .iter()
            .map(|r| {
                let (a, b) = (map(r.start), map(r.end));
                let a = floor_boundary(&text, a);
                a..floor_boundary(&text, b).max(a)
            })
            .collect();
        Some((
            Excerpt {
                name,
                text,
                line_starts: new_starts,
                col_shift,
            },
            mapped,
        ))
    }
}

impl<'f> codespan_reporting::files::Files<'f> for Excerpt<'_> {
    type FileId = ();
    type Name = &'f str;
    type Source = &'f str;

    fn name(&'f self, (): ()) -> Result<&'f str, codespan_reporting::files::Error> {
        Ok(self.name)
    }

    fn source(&'f self, (): ()) -> Result<&'f str, codespan_reporting::files::Error> {
        Ok(&self.text)
    }

    fn line_index(&'f self, (): (), byte_index: usize) -> Result<usize, codespan_reporting::files::Error> {
        Ok(self.line_starts.partition_point(|&s| s <= byte_index).saturating_sub(1))
    }

    fn line_range(&'f self, (): (), line_index: usize) -> Result<Range<usize>, codespan_reporting::files::Error> {
        let start = *self
            .line_starts
            .get(line_index)
            .ok_or(codespan_reporting::files::Error::LineTooLarge {
                given: line_index,
                max: self.line_starts.len() - 1,
            })?;
        let end = self.line_starts.get(line_index + 1).copied().unwrap_or(self.text.len());
        Ok(start..end)
    }

    fn column_number(
        &'f self,
        (): (),
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, codespan_reporting::files::Error> {
        let range = self.line_range((), line_index)?;
        let c = codespan_reporting::files::column_index(&self.text, range, byte_index) as isize;
        let shift = self.col_shift.get(line_index).copied().unwrap_or(0);
        Ok((c + shift).max(0) as usize + 1)
    }
}

/// Render the errors of one file (sorted by position) into [`Diagnostics`]
/// (control characters of the file name escaped).
pub(crate) fn render(file_name: &str, src: &str, mut diags: Vec<Diag>) -> Diagnostics {
    // a file name is shown on one line, like names quoted in messages
    let file_name = &crate::names::shown(file_name, usize::MAX);
    diags.sort_by_key(|d| d.primary_start());
    let file = SimpleFile::new(file_name, src);
    let config = term::Config {
        chars: Chars::ascii(),
        ..term::Config::default()
    };
    let mut out = NoColor::new(Vec::new());
    let mut items = Vec::new();
    for d in &diags {
        let spans: Vec<Range<usize>> = d.labels.iter().map(|l| clamp(src, &l.0)).collect();
        let primary = d.labels.iter().position(|l| l.2);
        let excerpt = Excerpt::new(file_name, src, &spans, primary.map(|p| spans[p].start).unwrap_or(0));
        let shown_spans = excerpt.as_ref().map(|e| e.1.clone()).unwrap_or_else(|| spans.clone());
        let labels: Vec<_> = d
            .labels
            .iter()
            .zip(shown_spans)
            .map(|((_, text, is_primary), r)| {
                let l = if *is_primary {
                    Label::primary((), r)
                } else {
                    Label::secondary((), r)
                };
                l.with_message(tidy(text))
            })
            .collect();
        let notes: Vec<String> = d.notes.iter().map(|n| tidy(n)).collect();
        let message = tidy(&d.message);
        let cs = CsDiagnostic::error()
            .with_message(message.clone())
            .with_labels(labels)
            .with_notes(notes.clone());
        let emitted = match &excerpt {
            Some((e, _)) => term::emit(&mut out, &config, e, &cs),
            None => term::emit(&mut out, &config, &file, &cs),
        };
        if emitted.is_err() {
            // Cannot happen with clamped spans; keep the message anyway.
            let _ = std::io::Write::write_all(&mut out, format!("error: {message}\n").as_bytes());
        }
        let span = primary.map(|p| spans[p].clone());
        let (line, column) = span.as_ref().map(|s| line_col(src, s.start)).unwrap_or((1, 1));
        items.push(Diagnostic {
            message,
            line,
            column,
            span,
            label: primary.map(|p| tidy(&d.labels[p].1)).unwrap_or_default(),
            notes,
        });
    }
    let mut rendered = String::from_utf8_lossy(&out.into_inner()).into_owned();
    let n = items.len();
    rendered.push_str(&format!(
        "error: could not load `{file_name}` due to {n} error{}\n",
        if n == 1 { "" } else { "s" }
    ));
    Diagnostics {
        rendered,
        count: n,
        items,
    }
}

/// Two reports as one (each keeps its own closing line).
pub(crate) fn join(mut a: Diagnostics, b: Diagnostics) -> Diagnostics {
    a.rendered.push_str(&b.rendered);
    a.count += b.count;
    a.items.extend(b.items);
    a
}

/// An error that a pass after loading (such as the code generator's
/// folding of formulas) found at a place in a model file's text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finding {
    /// What is wrong.
    pub message: String,
    /// Byte range of the place, in the text the model was loaded from.
    pub span: Range<usize>,
    /// Text under the marker.
    pub label: String,
    /// How to fix it.
    pub help: String,
    /// Notes shown before the help.
    pub notes: Vec<String>,
}

impl Finding {
    /// The diagnostic of a finding.
    pub(crate) fn diag(self) -> Diag {
        let mut d = Diag::new(self.message).at(self.span, self.label);
        for n in self.notes {
            d = d.note(n);
        }
        d.help(self.help)
    }
}

impl Diagnostics {
    /// Render findings against the file's text (`src`, as given to the
    /// loader), exactly like the loader's own errors. Their spans index the
    /// text as the model's spans do (after a byte-order mark).
    pub fn located(file_name: &str, src: &str, findings: Vec<Finding>) -> Diagnostics {
        let diags = findings.into_iter().map(Finding::diag).collect();
        match src.strip_prefix(crate::BOM) {
            Some(text) => render(file_name, text, diags).shifted(crate::BOM.len()),
            None => render(file_name, src, diags),
        }
    }

    /// Move every span `by` bytes later (the text they index had a prefix
    /// cut off, such as a byte-order mark).
    pub(crate) fn shifted(mut self, by: usize) -> Diagnostics {
        for d in &mut self.items {
            if let Some(s) = &mut d.span {
                *s = s.start + by..s.end + by;
            }
        }
        self
    }
}

/// A single error without source text (e.g. the file cannot be read).
pub(crate) fn plain(file_name: &str, message: String, help: &str) -> Diagnostics {
    let file_name = &crate::names::shown(file_name, usize::MAX);
    let message = tidy(&message);
    let help = format!("help: {help}");
    Diagnostics {
        rendered: format!(
            "error: {message}\n  --> {file_name}\n  = {help}\n\nerror: could not load `{file_name}` due to 1 error\n"
        ),
        count: 1,
        items: vec![Diagnostic {
            message,
            line: 1,
            column: 1,
            span: None,
            label: String::new(),
            notes: vec![help],
        }],
    }
}
