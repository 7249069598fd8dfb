//! Every output of the catalogue, asked for alone, derives exactly the
//! kernels its row names: the table the front end validates against and
//! the derivations cannot drift apart, and a new row without a derivation
//! fails here.

use model_dsl::catalogue::{Dynamics, FrameOutput, Need, Row};
use std::collections::BTreeSet;

fn shipped(file: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(file);
    std::fs::read_to_string(p).unwrap()
}

/// The function names of a row's `kernels`, with `<frame>` replaced.
fn named(row: &Row, energies: bool, frame: &str) -> BTreeSet<String> {
    let mut text = row.kernels.to_string();
    if energies && !row.with_energies.is_empty() {
        text = format!("{text}, {}", row.with_energies);
    }
    text.split("), ")
        .map(|k| k.split('(').next().unwrap().trim().replace("<frame>", frame))
        .collect()
}

/// The kernels derived for `file` with its `[outputs]` replaced by `table`.
fn derived(file: &str, table: &str) -> BTreeSet<String> {
    let ov = model_dsl::Overrides::new().outputs(table, "test");
    let m = model_dsl::load_str_with(file, &shipped(file), &ov)
        .unwrap_or_else(|e| panic!("{file} with `{table}`: {}", e.rendered));
    let d = super::derive(&m).unwrap_or_else(|e| panic!("{file} with `{table}`: {e}"));
    d.kernels.iter().map(|k| k.name.clone()).collect()
}

#[test]
fn each_dynamics_output_derives_the_kernels_its_row_names() {
    let mut wrong = Vec::new();
    for d in Dynamics::EVERY {
        let table = format!("dynamics = [\"{}\"]", d.name());
        // a rigid arm, and the same arm given by its energies
        for file in ["planar_2link.toml", "planar_2link_energies.toml"] {
            if file.contains("energies") && d.row().needs.contains(&Need::RigidOnly) {
                continue;
            }
            let (got, want) = (derived(file, &table), named(d.row(), file.contains("energies"), ""));
            if got != want {
                wrong.push(format!("{file}, {}: derived {got:?}, the row names {want:?}", d.name()));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn each_frame_output_derives_the_kernels_its_row_names() {
    let mut wrong = Vec::new();
    for k in FrameOutput::EVERY {
        // these three are checked by their own tests: a closed form and
        // tendons need other models, and the numeric IK is a function of
        // the run-time crate over `fk_` and `jacobian_`
        if matches!(
            k,
            FrameOutput::IkClosedForm | FrameOutput::IkNumeric | FrameOutput::Tensions
        ) {
            continue;
        }
        let table = format!("{} = [\"link2\"]", k.name());
        let (got, want) = (derived("planar_2link.toml", &table), named(k.row(), false, "link2"));
        if got != want {
            wrong.push(format!("{}: derived {got:?}, the row names {want:?}", k.name()));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
