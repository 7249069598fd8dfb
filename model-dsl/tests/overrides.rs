//! An `[outputs]` override (what a build script's `Config::outputs`
//! gives) is accepted or refused exactly as the same table written into
//! the model file: for every shipped model and every output key alone,
//! the file with its `[outputs]` replaced and the file loaded with the
//! override give the same outputs, or the same error messages.

use model_dsl::{load_file, load_str, load_str_with, Overrides};
use std::path::{Path, PathBuf};

fn shipped() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut v = Vec::new();
    for dir in [root.clone(), root.join("urdf")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

const FRAME_KEYS: [&str; 7] = [
    "fk",
    "jacobian",
    "static_force",
    "jacobian_derivative",
    "ik_closed_form",
    "ik_numeric",
    "tensions",
];

const DYNAMICS: [&str; 17] = [
    "all",
    "mass_matrix",
    "coriolis",
    "christoffel",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "energy",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "mass_matrix_inverse",
    "mass_matrix_derivative",
    "regressor",
    "mass_coriolis_gravity",
    "mass_coriolis_matrix_gravity",
    "inverse_dynamics_dq_dqd",
    "forward_dynamics_dq_dqd",
];

/// The model file's text with its `[outputs]` table replaced by `table`.
fn rewritten(src: &str, table: &str) -> String {
    let mut doc: toml::Table = src.parse().unwrap();
    let outputs: toml::Table = table.parse().unwrap();
    doc.insert("outputs".into(), toml::Value::Table(outputs));
    toml::to_string(&doc).unwrap()
}

/// The outputs with frames by name.
fn by_name(m: &model_dsl::Model) -> (Vec<Vec<String>>, model_dsl::Outputs) {
    let o = &m.outputs;
    let names = |l: &[model_dsl::FrameId]| -> Vec<String> { l.iter().map(|f| m.frames[f.0].name.clone()).collect() };
    let lists = [
        &o.fk,
        &o.jacobian,
        &o.static_force,
        &o.jacobian_derivative,
        &o.ik_closed_form,
        &o.ik_numeric,
        &o.tensions,
    ]
    .iter()
    .map(|l| names(l))
    .collect();
    let mut flags = o.clone();
    for l in [
        &mut flags.fk,
        &mut flags.jacobian,
        &mut flags.static_force,
        &mut flags.jacobian_derivative,
        &mut flags.ik_closed_form,
        &mut flags.ik_numeric,
        &mut flags.tensions,
    ] {
        l.clear();
    }
    (lists, flags)
}

fn messages(e: &model_dsl::Diagnostics) -> Vec<String> {
    let mut m: Vec<String> = e.items.iter().map(|d| d.message.clone()).collect();
    m.sort();
    m
}

#[test]
fn an_override_is_accepted_and_refused_like_the_same_table_in_the_file() {
    let models = shipped();
    assert!(models.len() >= 20, "{models:?}");
    let (mut accepted, mut refused) = (0, 0);
    for path in &models {
        if path.to_string_lossy().contains("broken") {
            continue;
        }
        let name = path.display().to_string();
        let src = std::fs::read_to_string(path).unwrap();
        let model = load_file(path).unwrap_or_else(|e| panic!("{e}"));
        let frames: Vec<String> = model.frames.iter().map(|f| format!("{:?}", f.name)).collect();
        let mut tables: Vec<String> = FRAME_KEYS
            .iter()
            .map(|k| format!("{k} = [{}]", frames.join(", ")))
            .collect();
        tables.extend(DYNAMICS.iter().map(|d| format!("dynamics = [{d:?}]")));
        tables.push("fk = [\"no such frame\"]".into());
        tables.push("dynamics = \"every\"".into());
        for table in &tables {
            let in_file = load_str(&name, &rewritten(&src, table));
            let ov = Overrides::new().outputs(table, "Config::outputs at build.rs:3:10");
            let by_override = load_str_with(&name, &src, &ov);
            match (&in_file, &by_override) {
                (Ok(a), Ok(b)) => {
                    // frame ids depend on the order of the rewritten file's tables: compare names
                    assert_eq!(by_name(a), by_name(b), "{name}: {table}");
                    accepted += 1;
                }
                (Err(a), Err(b)) => {
                    assert_eq!(messages(a), messages(b), "{name}: {table}");
                    // placed in the override's own text, under its origin
                    assert!(
                        b.rendered.contains("Config::outputs at build.rs:3:10"),
                        "{name}: {table}:\n{}",
                        b.rendered
                    );
                    refused += 1;
                }
                _ => panic!(
                    "{name}: `{table}`: the file {} but the override {}",
                    if in_file.is_ok() { "is accepted" } else { "is refused" },
                    if by_override.is_ok() {
                        "is accepted"
                    } else {
                        "is refused"
                    },
                ),
            }
        }
    }
    // both outcomes occur often: the comparison is not vacuous
    assert!(
        accepted > 100 && refused > 100,
        "{accepted} accepted, {refused} refused"
    );
}

#[test]
fn an_override_with_a_wrong_key_or_syntax_is_refused_at_its_own_text() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/planar_2link.toml");
    let src = std::fs::read_to_string(&path).unwrap();
    let name = path.display().to_string();
    let e = load_str_with(&name, &src, &Overrides::new().outputs("fkk = [\"link2\"]", "here:1:1")).unwrap_err();
    assert!(e.rendered.contains("fkk"), "{}", e.rendered);
    assert!(e.rendered.contains("here:1:1"), "{}", e.rendered);
    let e = load_str_with(&name, &src, &Overrides::new().outputs("fk = [\"link2\"", "here:1:1")).unwrap_err();
    assert!(e.rendered.contains("TOML syntax error"), "{}", e.rendered);
    // the model's own table is replaced, not merged
    let m = load_str_with(&name, &src, &Overrides::new().outputs("fk = [\"link1\"]", "here:1:1")).unwrap();
    assert_eq!(m.outputs.fk.len(), 1);
    assert!(!m.outputs.asks(model_dsl::Dynamics::Gravity) && m.outputs.jacobian.is_empty());
}

/// The lists above cover the whole catalogue of outputs, so a new output is
/// also checked here.
#[test]
fn the_lists_cover_the_catalogue() {
    let frames: Vec<&str> = model_dsl::FrameOutput::EVERY.iter().map(|k| k.name()).collect();
    assert_eq!(frames, FRAME_KEYS);
    let dynamics: Vec<&str> = model_dsl::Dynamics::EVERY.iter().map(|d| d.name()).collect();
    assert_eq!(dynamics, DYNAMICS[1..]);
}
