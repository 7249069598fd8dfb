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
    pub column: usize,
    /// Byte range of the primary span in the source (`None`: no position).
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
    pub fn new(message: impl Into<String>) -> Diag {
        Diag {
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// The main position of the error.
    pub fn at(mut self, span: Range<usize>, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), true));
        self
    }

    /// A related position.
    pub fn also(mut self, span: Range<usize>, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), false));
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Diag {
        self.notes.push(note.into());
        self
    }

    pub fn help(mut self, help: impl Into<String>) -> Diag {
        self.notes.push(format!("help: {}", help.into()));
        self
    }

    pub fn help_opt(self, help: Option<String>) -> Diag {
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

fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, src[start..at].chars().count() + 1)
}

/// Render the errors of one file (sorted by position) into [`Diagnostics`].
pub(crate) fn render(file_name: &str, src: &str, mut diags: Vec<Diag>) -> Diagnostics {
    diags.sort_by_key(|d| d.primary_start());
    let file = SimpleFile::new(file_name, src);
    let config = term::Config {
        chars: Chars::ascii(),
        ..term::Config::default()
    };
    let mut out = NoColor::new(Vec::new());
    let mut items = Vec::new();
    for d in &diags {
        let labels: Vec<_> = d
            .labels
            .iter()
            .map(|(r, text, primary)| {
                let r = clamp(src, r);
                let l = if *primary {
                    Label::primary((), r)
                } else {
                    Label::secondary((), r)
                };
                l.with_message(text.clone())
            })
            .collect();
        let cs = CsDiagnostic::error()
            .with_message(d.message.clone())
            .with_labels(labels)
            .with_notes(d.notes.clone());
        if term::emit(&mut out, &config, &file, &cs).is_err() {
            // Cannot happen with clamped spans; keep the message anyway.
            let _ = std::io::Write::write_all(&mut out, format!("error: {}\n", d.message).as_bytes());
        }
        let primary = d.labels.iter().find(|l| l.2);
        let span = primary.map(|l| clamp(src, &l.0));
        let (line, column) = span.as_ref().map(|s| line_col(src, s.start)).unwrap_or((1, 1));
        items.push(Diagnostic {
            message: d.message.clone(),
            line,
            column,
            span,
            label: primary.map(|l| l.1.clone()).unwrap_or_default(),
            notes: d.notes.clone(),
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

/// A single error without source text (e.g. the file cannot be read).
pub(crate) fn plain(file_name: &str, message: String) -> Diagnostics {
    Diagnostics {
        rendered: format!("error: {message}\n  --> {file_name}\n"),
        count: 1,
        items: vec![Diagnostic {
            message,
            line: 1,
            column: 1,
            span: None,
            label: String::new(),
            notes: Vec::new(),
        }],
    }
}
