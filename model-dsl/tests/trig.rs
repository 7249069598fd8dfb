//! `[model] trig`: the f32 trigonometry provider is `"fast"`, `"libm"` or
//! an absolute module path that prints into generated code unchanged;
//! anything else is refused at the value.

use model_dsl::{load_str, trig::parse_trig, Trig};

fn model(trig: &str) -> String {
    format!(
        "[model]\nname = \"t\"\ntrig = {trig:?}\n\n[joints]\nq1 = \"revolute\"\n\n[[chain]]\nname = \"arm\"\nparent = \"base\"\nconvention = \"standard\"\nrows = [{{ frame = \"tip\", theta = \"q1\", d = 0, a = 1, alpha = 0 }}]\n\n[outputs]\nfk = [\"tip\"]\n"
    )
}

#[test]
fn providers_by_name_and_path() {
    assert_eq!(parse_trig("fast"), Ok(Trig::Fast));
    assert_eq!(parse_trig("libm"), Ok(Trig::Libm));
    for p in ["crate::board::trig", "my_dsp::trig", "crate::a1::b_2::c"] {
        assert_eq!(parse_trig(p), Ok(Trig::Path(p.into())), "{p}");
        assert_eq!(load_str("t.toml", &model(p)).unwrap().trig, Trig::Path(p.into()));
    }
    // the default
    let plain = model("fast").replace("trig = \"fast\"\n", "");
    assert_eq!(load_str("t.toml", &plain).unwrap().trig, Trig::Fast);
}

#[test]
fn anything_else_is_refused_at_the_value() {
    for bad in [
        "Fast",
        "cordic",
        "self::trig",
        "super::trig",
        "crate::fn::x",
        "a::crate",
        "::a::b",
        "a::b-c",
        "a::b::",
        "a::1b",
        "a::b; fn x() {}",
        "crate::trig\n",
        "a::b<f32>",
    ] {
        assert!(parse_trig(bad).is_err(), "{bad:?} accepted");
        let e = load_str("t.toml", &model(bad)).unwrap_err();
        assert_eq!(e.items.len(), 1, "{bad:?}: {e}");
        let d = &e.items[0];
        assert!(d.message.starts_with("`trig = "), "{bad:?}: {e}");
        assert_eq!(d.line, 3, "{bad:?}: {e}");
        assert!(e.rendered.contains("help: \"fast\""), "{e}");
    }
}
