//! What the code generator refuses of a model the front end reads: a frame
//! listed in `ik_closed_form` whose chain has no closed form. The front
//! end only reads, so every file of `tests/corpus/refused/` loads in it
//! alone; the loader every command and build.rs use (`check`, `generate`,
//! `Config`) refuses it at its entry in the list, rendered like the front
//! end's own errors (snapshot `refused__<file stem>.snap`).

use codegen::internal as generate;
use std::path::PathBuf;

fn refused() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir("tests/corpus/refused")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 3, "{v:?}");
    v
}

#[test]
fn the_front_end_reads_them_and_the_generator_refuses_them_located() {
    for path in refused() {
        // relative to the crate root, so snapshots do not depend on where the repository is
        let shown = path.display().to_string();
        model_dsl::load_file(&path).unwrap_or_else(|e| panic!("{shown}: {}", e.rendered));
        let e = match generate::load(&path) {
            Ok(_) => panic!("{shown} loaded, expected errors"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(&format!("--> {shown}:")), "not located:\n{e}");
        assert!(e.contains("listed in `ik_closed_form`"), "{e}");
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(stem, e);
    }
}

/// The same frame asked for by build.rs is refused with the same message,
/// located in the override; without it the model generates.
#[test]
fn build_rs_refuses_the_same_frame() {
    let model = PathBuf::from("../models/planar_3link.toml");
    let cfg = || codegen::Config::new().cargo_metadata(false);
    let e = cfg()
        .outputs(codegen::OutputSet::new().ik_closed_form(&["ee"]))
        .generate(std::slice::from_ref(&model))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("error: frame `ee` has no closed-form finger inverse kinematics: "),
        "{e}"
    );
    assert!(e.contains("listed in `ik_closed_form`"), "{e}");
    let dir = std::env::temp_dir().join(format!("codegen-refused-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("planar_3link.toml");
    let text = std::fs::read_to_string(&model).unwrap();
    std::fs::write(
        &file,
        text.replace("[outputs]\n", "[outputs]\nik_closed_form = [\"ee\"]\n"),
    )
    .unwrap();
    let own = generate::load(&file).err().unwrap().to_string();
    let first = |s: &str| s.lines().next().unwrap_or_default().to_string();
    assert_eq!(first(&own), first(&e), "{own}\n{e}");
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(cfg().generate(std::slice::from_ref(&model)).is_ok());
}
