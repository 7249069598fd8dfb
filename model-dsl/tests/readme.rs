//! Every complete model (a ```toml block with a `[model]` table) in the
//! format reference loads, so the documentation stays true.

#[test]
fn readme_examples_load() {
    let text = include_str!("../README.md");
    let mut n = 0;
    let mut rest = text;
    while let Some(start) = rest.find("```toml\n") {
        let body = &rest[start + 8..];
        let end = body.find("```").expect("closed code block");
        let block = &body[..end];
        rest = &body[end + 3..];
        if !block.contains("[model]") {
            continue;
        }
        n += 1;
        if let Err(e) = model_dsl::load_str("README.md example", block) {
            panic!("README example {n} does not load:\n{block}\n{}", e.rendered);
        }
    }
    assert!(n >= 10, "found only {n} examples");
}

/// The format reference documents every output of the catalogue: each
/// per-frame key in an example table, each basic dynamics output in the
/// list of what `"all"` means, each by-name one in the table of them.
#[test]
fn the_format_reference_documents_every_output() {
    let text = include_str!("../README.md");
    for k in model_dsl::FrameOutput::EVERY {
        let written = text
            .lines()
            .any(|l| l.trim_start_matches("# ").starts_with(&format!("{} = [", k.name())));
        assert!(written, "no example of `{} = [...]`", k.name());
    }
    // the sentence that says what "all" is, and the table of the others
    let start = text
        .find("`dynamics` takes `\"all\"` or a list of")
        .expect("the `dynamics` sentence");
    let sentence = &text[start..start + text[start..].find("is these").expect("what \"all\" is")];
    let words = [
        "", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    let count = model_dsl::Dynamics::ALL.len();
    assert!(
        text[start..].contains(&format!("is these {}", words[count])),
        "the format reference does not say \"all\" is {count} outputs"
    );
    for d in model_dsl::Dynamics::EVERY {
        if d.in_all() {
            let shown = format!("`\"{}\"`", d.name());
            assert!(sentence.contains(&shown), "the `dynamics` sentence lacks {shown}");
        } else {
            let shown = format!("| `{}` |", d.name());
            assert!(text.contains(&shown), "the table of by-name outputs lacks {shown}");
        }
    }
}
