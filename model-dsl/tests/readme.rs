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
