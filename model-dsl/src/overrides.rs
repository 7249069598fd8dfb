//! Settings given in place of a model file's own, by a build script: the
//! `[outputs]` table and the precisions. An override takes the place of
//! the file's key: the file's own value of it is not read (so the model
//! is what the file would be with the override written into it).
//!
//! An override is text in the model format (the body of an `[outputs]`
//! table), read and validated by exactly the passes that read the file's
//! own table: the same schema, the same frame look-ups, the same rules of
//! what a model can be asked for (inertial data or `[lagrangian]`
//! energies for dynamics, rigid bodies for a regressor, tendons for tension
//! maps, a closed form for `ik_closed_form`, ...). So a build script
//! accepts and refuses what the model file would, with the same messages,
//! and nothing it asks for is dropped.
//!
//! The override's text is appended to the model's text (after one line
//! feed) for lowering, so every span indexes one text; errors whose place
//! is in the override are then rendered against the override's own text,
//! under the name of where it was given (e.g. `Config::outputs at
//! build.rs:12:5`), and the file's own errors against the file.

use crate::diag::{self, Diag, Diagnostics};
use crate::raw::{AllOrList, Checked, RawFile, RawOutputs, Spanned};
use serde::Deserialize;
use std::ops::Range;

/// Settings that replace a model file's own when it is loaded
/// ([`load_file_with`](crate::load_file_with),
/// [`load_str_with`](crate::load_str_with)). The default replaces nothing.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    outputs: Option<(String, String)>,
    precisions: Option<Vec<crate::ir::Precision>>,
}

impl Overrides {
    /// Nothing replaced.
    pub fn new() -> Self {
        Self::default()
    }

    /// Replace the model's `[outputs]` table by `table`, the body of an
    /// `[outputs]` table in the model format (`fk = ["tool"]` ... , without
    /// the header). `origin` names where it was given, in messages.
    pub fn outputs(mut self, table: &str, origin: &str) -> Self {
        self.outputs = Some((table.to_string(), origin.to_string()));
        self
    }

    /// Replace the model's `precisions` by `precisions` (each once, in the
    /// order f32, f64), before validation: the checks that depend on them
    /// (constants within f32's range) see these. An empty list is refused
    /// as the file's empty `precisions` is (`codegen::Config` refuses it
    /// first, at the build script's call).
    pub fn precisions(mut self, precisions: &[crate::ir::Precision]) -> Self {
        let mut v = precisions.to_vec();
        v.sort();
        v.dedup();
        self.precisions = Some(v);
        self
    }
}

/// Put the override's precisions in `raw` in place of the file's (an
/// override's list is never empty, so no error can point into it; they take
/// the place of the file's key, or of the `[model]` table without one).
pub(crate) fn apply_precisions(raw: &mut RawFile, ov: &Overrides) {
    let Some(list) = &ov.precisions else { return };
    let Some(model) = raw.model.as_mut() else { return };
    let at = model.span();
    if let Checked::Ok(m) = model.get_mut() {
        let at = m.precisions.as_ref().map_or(at.start..at.start, |p| p.span());
        let names = list
            .iter()
            .map(|p| Spanned::new(at.clone(), p.name().to_string()))
            .collect();
        m.precisions = Some(Spanned::new(at, names));
    }
}

/// The override's `[outputs]` table, alone in its text.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputsOnly {
    outputs: Option<Spanned<Checked<RawOutputs>>>,
}

/// A model's text with an override appended: what [`crate::lower`] reads.
pub(crate) struct Spliced {
    /// The model's text, a line feed, the override's text.
    pub text: String,
    /// Where the override's text starts in `text`.
    base: usize,
    /// The override's text (`[outputs]` and the table).
    own: String,
    origin: String,
}

/// Put the override's `[outputs]` in `raw` in place of the file's (spans
/// index the returned text). `None`: nothing to override.
pub(crate) fn splice(raw: &mut RawFile, text: &str, ov: &Overrides) -> Result<Option<Spliced>, Diagnostics> {
    let Some((table, origin)) = &ov.outputs else {
        return Ok(None);
    };
    let own = format!("[outputs]\n{table}\n");
    let parsed: OutputsOnly = match toml::from_str(&own) {
        Ok(p) => p,
        Err(e) => return Err(diag::render(origin, &own, vec![crate::schema::toml_error(&e, &own)])),
    };
    let Some(outputs) = parsed.outputs else {
        return Err(diag::render(
            origin,
            &own,
            vec![Diag::new("the override has no `[outputs]` table").at(0..own.len().min(1), "here")],
        ));
    };
    if let Checked::Err(m) = outputs.get_ref() {
        return Err(diag::render(
            origin,
            &own,
            vec![crate::schema::refine(m, outputs.span(), &own, "[outputs]")],
        ));
    }
    let base = text.len() + 1;
    raw.outputs = Some(shift_outputs(outputs, base));
    Ok(Some(Spliced {
        text: format!("{text}\n{own}"),
        base,
        own,
        origin: origin.clone(),
    }))
}

impl Spliced {
    /// Render errors of lowering `self.text`: those placed in the override
    /// against its own text and origin, the others against the file.
    pub(crate) fn render(&self, file_name: &str, diags: Vec<Diag>) -> Diagnostics {
        let (mine, file): (Vec<Diag>, Vec<Diag>) = diags
            .into_iter()
            .partition(|d| d.labels.iter().find(|l| l.2).is_some_and(|l| l.0.start >= self.base));
        let mine: Vec<Diag> = mine
            .into_iter()
            .map(|mut d| {
                d.labels.retain(|l| l.0.start >= self.base);
                for l in &mut d.labels {
                    l.0 = l.0.start - self.base..l.0.end - self.base;
                }
                d
            })
            .collect();
        match (mine.is_empty(), file.is_empty()) {
            (false, true) => diag::render(&self.origin, &self.own, mine),
            (true, _) => diag::render(file_name, &self.text, file),
            (false, false) => {
                let a = diag::render(&self.origin, &self.own, mine);
                let b = diag::render(file_name, &self.text, file);
                diag::join(a, b)
            }
        }
    }
}

fn shift(r: Range<usize>, by: usize) -> Range<usize> {
    r.start + by..r.end + by
}

fn shift_names(list: Option<Vec<Spanned<String>>>, by: usize) -> Option<Vec<Spanned<String>>> {
    list.map(|v| {
        v.into_iter()
            .map(|n| Spanned::new(shift(n.span(), by), n.into_inner()))
            .collect()
    })
}

fn shift_outputs(o: Spanned<Checked<RawOutputs>>, by: usize) -> Spanned<Checked<RawOutputs>> {
    let span = shift(o.span(), by);
    let inner = match o.into_inner() {
        Checked::Ok(r) => Checked::Ok(RawOutputs {
            fk: shift_names(r.fk, by),
            jacobian: shift_names(r.jacobian, by),
            static_force: shift_names(r.static_force, by),
            jacobian_derivative: shift_names(r.jacobian_derivative, by),
            ik_closed_form: shift_names(r.ik_closed_form, by),
            ik_numeric: shift_names(r.ik_numeric, by),
            tensions: shift_names(r.tensions, by),
            dynamics: r.dynamics.map(|d| {
                let s = shift(d.span(), by);
                let v = match d.into_inner() {
                    AllOrList::All(a) => AllOrList::All(a),
                    AllOrList::List(l) => AllOrList::List(shift_names(Some(l), by).unwrap_or_default()),
                };
                Spanned::new(s, v)
            }),
        }),
        Checked::Err(m) => Checked::Err(m),
    };
    Spanned::new(span, inner)
}
