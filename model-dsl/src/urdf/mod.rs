//! URDF input: a URDF file read as a model (`modelc import`, a model
//! file's `urdf = "robot.urdf"`, a `.urdf` path given to the loader).
//!
//! The XML is parsed with roxmltree, which keeps the byte position of every
//! element and attribute, so that every problem of the URDF is a
//! diagnostic at its line and column, rendered like a model file's. (The
//! `urdf-rs` crate drops positions, so it is not used.) `read` turns the
//! XML into plain structs, `check` checks the tree and the inertias, and
//! `write` writes the robot as model-file text, which the ordinary loader
//! then reads: a URDF and the model file imported from it give the same
//! model, by construction. The written text is checked as a model file
//! before it is returned, and an error found there is reported at the
//! URDF element the text came from (the writer keeps the map), so every
//! diagnostic of an import is at a line and column of the URDF. A
//! document type declaration (`<!DOCTYPE`) is refused at its position.
//!
//! Xacro is out of scope: a file that still holds `xacro:` elements or
//! `${...}` / `$(...)` substitutions in attributes is an error saying so.

mod check;
mod read;
mod write;

use crate::diag::{self, Diag};
use crate::Diagnostics;

/// The part of the file name shown in comments of the written model (no
/// folders, so the text does not depend on where the file was read from).
fn short_name(file_name: &str) -> &str {
    file_name.rsplit(['/', '\\']).next().unwrap_or(file_name)
}

const XACRO_HINT: &str =
    "xacro is out of scope: expand the file first (`xacro robot.urdf.xacro > robot.urdf`) and give the plain URDF";

/// A `<xacro:...>` element in text that is not XML on its own (the
/// `xacro` prefix undeclared).
fn xacro_text(src: &str) -> Option<Diag> {
    let at = src.find("<xacro:")?;
    let end = src[at..].find([' ', '>', '/', '\n']).map(|e| at + e).unwrap_or(at + 7);
    Some(
        Diag::new(format!(
            "this is a xacro file: it holds `<{}>` elements",
            &src[at + 1..end]
        ))
        .at(at..end, "a xacro element")
        .help(XACRO_HINT),
    )
}

/// Xacro left in a parsed document: elements of the xacro namespace, or
/// `${...}` / `$(...)` substitutions in attribute values.
fn xacro(doc: &roxmltree::Document) -> Option<Diag> {
    for n in doc.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name();
        if tag.namespace().is_some_and(|ns| ns.contains("xacro")) {
            return Some(
                Diag::new(format!(
                    "this is a xacro file: it holds `<xacro:{}>` elements",
                    tag.name()
                ))
                .at(read::tag_span(&n), "a xacro element")
                .help(XACRO_HINT),
            );
        }
        for a in n.attributes() {
            if a.value().contains("${") || a.value().contains("$(") {
                return Some(
                    Diag::new(format!("`{}` holds the xacro substitution `{}`", a.name(), a.value()))
                        .at(a.range_value(), "a xacro substitution")
                        .help(XACRO_HINT),
                );
            }
        }
    }
    None
}

/// Deepest element nesting read: a URDF is four or five levels deep
/// (`robot`, `link`, `inertial`, `origin`); the XML parser recurses per
/// level, so a file of thousands of nested elements would overflow the
/// stack. Refused before parsing.
const MAX_DEPTH: usize = 64;

/// Where the element nesting first exceeds [`MAX_DEPTH`] (byte offset of
/// its `<`), by a scan of the tags: comments, processing instructions,
/// CDATA sections and declarations are skipped, quoted attribute values
/// may hold `>`, and `<x/>` does not nest. Malformed text is left to the
/// parser, whose error is better.
fn too_deep(src: &str) -> Option<usize> {
    let b = src.as_bytes();
    let (mut i, mut depth) = (0, 0usize);
    let skip_to = |from: usize, end: &str| src[from..].find(end).map(|k| from + k + end.len());
    while let Some(k) = src[i..].find('<') {
        let at = i + k;
        let rest = &src[at..];
        let next = if rest.starts_with("<!--") {
            skip_to(at, "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to(at, "]]>")
        } else if rest.starts_with("<?") {
            skip_to(at, "?>")
        } else if rest.starts_with("<!") {
            skip_to(at, ">")
        } else if rest.starts_with("</") {
            depth = depth.saturating_sub(1);
            skip_to(at, ">")
        } else {
            // a start tag: find its end outside quotes
            let mut j = at + 1;
            let mut quote = None;
            let mut end = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (Some(q), c) if c == q => quote = None,
                    (Some(_), _) => {}
                    (None, b'"') | (None, b'\'') => quote = Some(b[j]),
                    (None, b'>') => {
                        end = Some(j);
                        break;
                    }
                    _ => {}
                }
                j += 1;
            }
            match end {
                Some(e) => {
                    if b[e - 1] != b'/' {
                        depth += 1;
                        if depth > MAX_DEPTH {
                            return Some(at);
                        }
                    }
                    Some(e + 1)
                }
                None => None,
            }
        };
        match next {
            Some(n) => i = n,
            None => return None,
        }
    }
    None
}

/// Parse and check a URDF; the robot and its tree, or every error found.
fn parse(file_name: &str, src: &str) -> Result<(read::Robot, check::Tree), Diagnostics> {
    if let Some(at) = too_deep(src) {
        let d = Diag::new(format!("elements are nested more than {MAX_DEPTH} levels deep"))
            .at(at..at + 1, format!("level {} starts here", MAX_DEPTH + 1))
            .help("a URDF is a few levels deep (`<robot>`, `<link>`, `<inertial>`, `<origin>`): check that every element is closed");
        return Err(diag::render(file_name, src, vec![d]));
    }
    let doc = match roxmltree::Document::parse(src) {
        Ok(d) => d,
        Err(_) if xacro_text(src).is_some() => {
            return Err(diag::render(file_name, src, xacro_text(src).into_iter().collect()));
        }
        Err(roxmltree::Error::DtdDetected) => {
            let at = doctype(src);
            let d = Diag::new("the file has a document type declaration (`<!DOCTYPE ...>`), which is not read")
                .at(at..(at + "<!DOCTYPE".len()).min(src.len()), "a DTD")
                .help("remove the `<!DOCTYPE ...>` declaration: a URDF needs none (DTDs and the entities they define are refused, so that no file expands to more text than it holds)");
            return Err(diag::render(file_name, src, vec![d]));
        }
        Err(e) => {
            let p = e.pos();
            let at = offset_of(src, p.row as usize, p.col as usize);
            let d = Diag::new(format!("this is not well-formed XML: {e}"))
                .at(at..at, "here")
                .help("a URDF file is XML: check the tag and the quotes around here");
            return Err(diag::render(file_name, src, vec![d]));
        }
    };
    if let Some(d) = xacro(&doc) {
        return Err(diag::render(file_name, src, vec![d]));
    }
    let mut errors = Vec::new();
    let robot = read::robot(src, &doc, &mut errors);
    let tree = robot.as_ref().and_then(|r| check::tree(r, &mut errors));
    match (robot, tree) {
        (Some(r), Some(t)) if errors.is_empty() => Ok((r, t)),
        _ => Err(diag::render(file_name, src, errors)),
    }
}

/// Byte offset of the `<!DOCTYPE` of a document (outside comments and
/// processing instructions; the start when there is none).
fn doctype(src: &str) -> usize {
    let mut i = 0;
    while let Some(k) = src[i..].find('<') {
        let at = i + k;
        let rest = &src[at..];
        let end = if rest.starts_with("<!--") {
            "-->"
        } else if rest.starts_with("<?") {
            "?>"
        } else if rest.starts_with("<!DOCTYPE") {
            return at;
        } else {
            ">"
        };
        match rest.find(end) {
            Some(e) => i = at + e + end.len(),
            None => break,
        }
    }
    0
}

/// Byte offset of a 1-based row and column (in characters).
fn offset_of(src: &str, row: usize, col: usize) -> usize {
    let mut at = 0;
    for (i, line) in src.split_inclusive('\n').enumerate() {
        if i + 1 == row {
            return at
                + line
                    .char_indices()
                    .nth(col.saturating_sub(1))
                    .map(|c| c.0)
                    .unwrap_or(line.len());
        }
        at += line.len();
    }
    src.len()
}

/// The model file (TOML text) of a URDF robot, as `modelc import` prints
/// it: `[model]` named after the robot, a frame per link and joint, and
/// `[outputs]` with FK and Jacobians of the leaf links and all dynamics
/// when the robot has inertial data. The text is checked as a model file
/// before it is returned, so what is returned loads; every error, also
/// one the model-file checks find in the written text (link names that
/// are one name in generated code, say), is a diagnostic at the line and
/// column of the URDF element it comes from (`file_name` names it).
pub fn import_str(file_name: &str, src: &str) -> Result<String, Diagnostics> {
    let src = src.strip_prefix(crate::BOM).unwrap_or(src);
    let (robot, tree) = parse(file_name, src)?;
    let out = write::full(&robot, &tree, short_name(file_name));
    match crate::check_text(file_name, &out.text) {
        Ok(_) => Ok(out.text),
        Err(d) => {
            let d = d.into_iter().map(|d| in_urdf(&out, 0, None, d)).collect();
            Err(diag::render(file_name, src, d))
        }
    }
}

/// The frames and joints of a URDF robot as model-file text, without
/// `[model]` and `[outputs]`: what a model file's `urdf = "..."` adds
/// (with the map from the text to the URDF, for [`in_urdf`]).
pub(crate) fn body_str(file_name: &str, src: &str) -> Result<write::Out, Diagnostics> {
    let src = src.strip_prefix(crate::BOM).unwrap_or(src);
    let (robot, tree) = parse(file_name, src)?;
    Ok(write::body(&robot, &tree, short_name(file_name)))
}

pub(crate) use write::{shown as comment_text, Out};

/// Said of an error found in the model text written for a URDF.
const WRITTEN: &str = "found in the model written for the URDF: every link is a `[[frame]]` of its name, every movable joint a `[joints.<name>]` table";

/// A diagnostic of text holding the written model `out` from byte
/// `offset` on (all its labels there), moved to the URDF: each label at
/// the URDF element its text came from; `context`: a note said after
/// [`WRITTEN`].
pub(crate) fn in_urdf(out: &Out, offset: usize, context: Option<String>, mut d: Diag) -> Diag {
    let mut labels: Vec<(std::ops::Range<usize>, String, bool)> = Vec::new();
    for (span, text, primary) in std::mem::take(&mut d.labels) {
        let at = out.source(span.start.saturating_sub(offset));
        match labels.iter_mut().find(|l| l.0 == at) {
            Some(l) if primary => *l = (at, text, true),
            Some(_) => {}
            None => labels.push((at, text, primary)),
        }
    }
    d.labels = labels;
    let mut notes = vec![WRITTEN.to_string()];
    notes.extend(context);
    notes.append(&mut d.notes);
    d.notes = notes;
    d
}

/// A diagnostic of a model file whose text is followed by a URDF's
/// written model (from byte `offset` on): labels in the URDF's part
/// become notes at the URDF's line and column (`urdf` = (name, text)).
pub(crate) fn in_model_file(out: &Out, offset: usize, urdf: (&str, &str), mut d: Diag) -> Diag {
    let (name, text) = urdf;
    let mut kept = Vec::new();
    let mut notes = Vec::new();
    for (span, label, primary) in std::mem::take(&mut d.labels) {
        if span.start >= offset && span.start <= offset + out.text.len() {
            let at = out.source(span.start - offset);
            let (l, c) = diag::line_col(text, at.start.min(text.len()));
            notes.push(format!(
                "in the URDF at {}:{l}:{c}: {label}",
                crate::names::shown(name, usize::MAX)
            ));
        } else {
            kept.push((span, label, primary));
        }
    }
    if !kept.iter().any(|l| l.2) {
        if let Some(l) = kept.first_mut() {
            l.2 = true;
        }
    }
    d.labels = kept;
    notes.append(&mut d.notes);
    d.notes = notes;
    d
}

#[cfg(test)]
mod tests {
    /// Every part of the written text maps into the URDF, and the name of
    /// every written frame to the URDF name it is (a link's, or the
    /// joint's for a frame at rest).
    #[test]
    fn the_written_text_maps_to_the_urdf_names() {
        for src in [
            include_str!("../../tests/corpus_urdf/accepted/tree_with_mimic.urdf"),
            include_str!("../../tests/corpus_urdf/accepted/point_mass_and_residue.urdf"),
        ] {
            let (robot, tree) = super::parse("a.urdf", src).unwrap_or_else(|e| panic!("{e}"));
            let out = super::write::full(&robot, &tree, "a.urdf");
            let mut names = 0;
            let mut at = 0;
            for line in out.text.split_inclusive('\n') {
                for k in [0, line.len() / 2, line.len() - 1] {
                    let r = out.source(at + k);
                    assert!(r.start <= r.end && r.end <= src.len(), "{line}");
                }
                if let Some(v) = line.strip_prefix("name = \"") {
                    let name = v.trim_end().trim_end_matches('"');
                    let r = out.source(at + "name = \"".len());
                    let urdf_name = &src[r.clone()];
                    assert!(
                        name == urdf_name || name == format!("{urdf_name}_origin"),
                        "{name} vs {urdf_name}"
                    );
                    names += 1;
                }
                at += line.len();
            }
            assert!(names >= robot.links.len() - 1, "{names}");
        }
    }
}
