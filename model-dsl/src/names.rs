//! Name helpers: "did you mean" suggestions and module-name derivation.

/// Edit distance with adjacent transpositions (optimal string alignment:
/// insert, delete, substitute, swap two neighbours; all cost 1), on chars.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, x) in d.iter_mut().enumerate().take(w) {
        *x = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

/// The closest candidate to `name`, if it is close enough to be a likely typo:
/// a case-insensitive match, or at most max(1, len/3) edits away.
pub fn suggest<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    let len = name.chars().count();
    // Some letters must survive: `b` is not a typo of `a`.
    let limit = (len / 3).max(1).min(len.saturating_sub(1));
    let lower = name.to_lowercase();
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| {
            let d = if c.to_lowercase() == lower {
                0
            } else {
                edit_distance(name, c)
            };
            (d, c)
        })
        .filter(|(d, _)| *d <= limit)
        // Ties go to the alphabetically first, so hints do not depend on
        // hash-map order.
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(b.1)))
        .map(|(_, c)| c.to_string())
}

/// `did you mean `x`?` text, or nothing.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    suggest(name, candidates).map(|s| format!("did you mean `{s}`?"))
}

/// Rust keywords (strict and reserved, 2021 edition) and crate names that
/// a generated module must not shadow.
const RESERVED: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
    "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box", "do",
    "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen", "union", "std",
    "core", "alloc",
];

/// Why a model name gives no usable module name.
#[derive(Debug, PartialEq, Eq)]
pub enum ModuleNameError {
    Empty,
    Keyword(String),
    StartsWithDigit(String),
}

/// Derive a snake_case Rust module name: `BarrettHand BH-282` ->
/// `barrett_hand_bh_282`. Letters are lower-cased, a `_` goes before an
/// upper-case letter that follows a lower-case letter or digit, and every
/// run of other characters becomes one `_`.
pub fn module_name(name: &str) -> Result<String, ModuleNameError> {
    let mut out = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if c.is_ascii_uppercase() && prev_lower && !out.ends_with('_') {
                out.push('_');
            }
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
            out.push(c.to_ascii_lowercase());
        } else {
            prev_lower = false;
            if !out.is_empty() && !out.ends_with('_') {
                out.push('_');
            }
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() {
        return Err(ModuleNameError::Empty);
    }
    if out.as_bytes()[0].is_ascii_digit() {
        return Err(ModuleNameError::StartsWithDigit(out));
    }
    if RESERVED.contains(&out.as_str()) {
        return Err(ModuleNameError::Keyword(out));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("J11", "J11"), 0);
        assert_eq!(edit_distance("Phi2", "Phi3"), 1);
        assert_eq!(edit_distance("bsae", "base"), 1);
        assert_eq!(edit_distance("alpah", "alpha"), 1);
    }

    #[test]
    fn suggestions() {
        let c = ["J11", "J12", "Phi2", "A1"];
        assert_eq!(suggest("J13", c), Some("J11".into()));
        assert_eq!(suggest("phi2", c), Some("Phi2".into()));
        assert_eq!(suggest("totally_else", c), None);
        assert_eq!(suggest("b", ["a", "d"]), None);
        assert_eq!(suggest("q3", ["q1", "q2"]), Some("q1".into()));
        assert_eq!(suggest("revolut", ["revolute", "prismatic"]), Some("revolute".into()));
    }

    #[test]
    fn modules() {
        assert_eq!(module_name("barrett_bh282").unwrap(), "barrett_bh282");
        assert_eq!(module_name("BarrettHand BH-282").unwrap(), "barrett_hand_bh_282");
        assert_eq!(module_name("PUMA 560").unwrap(), "puma_560");
        assert_eq!(module_name("--"), Err(ModuleNameError::Empty));
        assert_eq!(module_name("Self"), Err(ModuleNameError::Keyword("self".into())));
        assert!(matches!(module_name("3link"), Err(ModuleNameError::StartsWithDigit(_))));
    }
}
