//! Tests of the build.rs API.

use super::*;
use crate::generate;

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}

fn quiet() -> Config {
    Config::new().cargo_metadata(false)
}

fn one(cfg: &Config, model: &str) -> String {
    let files = cfg.generate(&[models().join(model)]).unwrap();
    assert_eq!(files.len(), 1);
    files.into_iter().next().unwrap().contents
}

fn pub_fns(src: &str) -> Vec<String> {
    src.lines()
        .filter_map(|l| l.trim_start().strip_prefix("pub fn "))
        .map(|l| l.split('(').next().unwrap_or("").to_string())
        .collect()
}

#[test]
fn default_config_matches_the_cli_module_except_the_header() {
    let path = models().join("planar_2link.toml");
    let cli = generate::generate_model(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
    let b = one(&quiet(), "planar_2link.toml");
    let strip = |s: &str| {
        s.lines()
            .skip_while(|l| l.starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&cli.rust), strip(&b));
    assert!(b.contains("// Regenerate with: cargo build (build.rs"));
    assert!(
        !b.lines().any(|l| l.trim_start().starts_with("#![")),
        "inner attribute in an include!d file"
    );
}

#[test]
fn precisions_override() {
    let s = one(&quiet().precisions(&[Precision::F32]), "planar_2link.toml");
    assert!(s.contains("pub mod f32"));
    assert!(!s.contains("pub mod f64"));
    assert!(s.contains("build.rs override: precisions = [f32]"));
    let s = one(
        &quiet().precisions(&[Precision::F64, Precision::F64]),
        "planar_2link.toml",
    );
    assert!(!s.contains("pub mod f32") && s.contains("pub mod f64"));
}

#[test]
fn outputs_override_generates_exactly_the_selection() {
    let cfg = quiet()
        .precisions(&[Precision::F64])
        .outputs(OutputSet::new().fk(&["link2"]).dynamics(&[Dynamics::Gravity]));
    let s = one(&cfg, "planar_2link.toml");
    assert_eq!(pub_fns(&s), ["fk_link2", "gravity"]);
    let cfg = quiet().precisions(&[Precision::F64]).outputs(
        OutputSet::new()
            .jacobian(&["link1"])
            .jacobian(&["link1"])
            .static_force(&["link2"]),
    );
    assert_eq!(
        pub_fns(&one(&cfg, "planar_2link.toml")),
        ["jacobian_link1", "static_force_link2"]
    );
}

#[test]
fn runtime_params_become_params_fields() {
    let base = one(&quiet().precisions(&[Precision::F64]), "planar_2link.toml");
    assert!(
        !base.contains("pub struct Params"),
        "planar_2link has no runtime params of its own"
    );
    let s = one(
        &quiet()
            .precisions(&[Precision::F64])
            .runtime_params(&["m2"])
            .runtime_params(&["L2", "m2"]),
        "planar_2link.toml",
    );
    assert!(s.contains("pub struct Params"));
    assert!(s.contains("pub m2: f64"), "{s}");
    assert!(s.contains("pub l2: f64"));
    assert!(s.contains("m2: 0.9"), "Default holds the file's value");
    // the kernels read the fields instead of folding the values: with m2
    // folded, gravity holds m2 g lc2 = 0.9 * 9.81 * 0.4 = 3.5316
    assert!(base.contains("3.5316"));
    let g = s
        .split("pub fn gravity(q: &[f64; 2], p: &Params)")
        .nth(1)
        .expect("gravity takes Params");
    let g = g.split("pub fn ").next().unwrap();
    assert!(g.contains("m2") && !g.contains("3.5316"), "{g}");
    assert!(s.contains("runtime parameters m2, L2"));
}

#[test]
fn module_name_renames_the_file_and_docs() {
    let files = quiet()
        .module_name("arm")
        .generate(&[models().join("planar_2link.toml")])
        .unwrap();
    assert_eq!(files[0].path, PathBuf::from("arm.rs"));
    assert!(files[0]
        .contents
        .contains("The kernels of `arm` (the model `planar_2link`) in `f64`"));
    let e = quiet()
        .module_name("arm")
        .generate(&[models().join("planar_2link.toml"), models().join("planar_3link.toml")])
        .unwrap_err();
    assert!(e.to_string().contains("needs exactly one model"), "{e}");
    let e = quiet()
        .module_name("fn")
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    assert!(e.to_string().contains("keyword"), "{e}");
    let e = quiet()
        .module_name("2x")
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    assert!(e.to_string().contains("starts with a digit"), "{e}");
}

/// `text` with each run of non-empty `///` lines joined into one line,
/// their texts trimmed and separated by one space.
fn paragraphs(text: &str) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut open = false;
    for line in text.lines() {
        let doc = line.trim_start().strip_prefix("///").map(str::trim);
        match doc {
            Some(d) if !d.is_empty() && open => {
                let last = out.last_mut().expect("an open paragraph");
                last.push(' ');
                last.push_str(d);
            }
            _ => out.push(line.to_string()),
        }
        open = doc.is_some_and(|d| !d.is_empty());
    }
    out.join("\n")
}

#[test]
fn raw_tokens_are_the_same_program() {
    let path = models().join("planar_2link.toml");
    let pretty = one(&quiet(), "planar_2link.toml");
    let raw = quiet().format(false).generate(&[path]).unwrap().remove(0).contents;
    assert_ne!(pretty, raw);
    let a: syn::File = syn::parse_file(&pretty).unwrap();
    let b: syn::File = syn::parse_file(&raw).unwrap();
    // the same syntax tree (compared in one printing, which also
    // normalises `///` and `#[doc = r"..."]`), the docs a paragraph per
    // line: the formatted file's are wrapped
    assert_eq!(
        paragraphs(&prettyplease::unparse(&a)),
        paragraphs(&prettyplease::unparse(&b))
    );
    assert!(!raw.contains("#!"));
}

#[test]
fn config_errors_name_the_build_rs_call_and_hint() {
    let e = quiet()
        .runtime_params(&["m22"])
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    let s = e.to_string();
    assert!(
        s.starts_with("error: unknown parameter `m22` in `Config::runtime_params`"),
        "{s}"
    );
    // the call site above, as file:line:col
    assert!(s.contains(&format!("--> {}:", file!())), "{s}");
    assert!(s.contains("help: did you mean `m2`?"), "{s}");
    assert_eq!(format!("{e:?}"), s, "Debug renders like Display");
    let e = quiet()
        .outputs(OutputSet::new().fk(&["lnik2"]))
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    // the front end's own message, placed in the set's table under the call site
    assert!(e.to_string().contains("unknown frame `lnik2` in `fk`"), "{e}");
    assert!(e.to_string().contains("did you mean `link2`?"), "{e}");
    assert!(
        e.to_string().contains(&format!("Config::outputs at {}:", file!())),
        "{e}"
    );
    let e = quiet()
        .outputs(OutputSet::new())
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    assert!(e.to_string().contains("selects nothing"), "{e}");
    let e = quiet()
        .precisions(&[])
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    assert!(e.to_string().contains("is empty"), "{e}");
}

#[test]
fn bad_model_gives_the_cli_diagnostics() {
    let dir = std::env::temp_dir().join(format!("codegen-build-api-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[model]\nname = \"x\"\n[joints]\nq1 = \"revolut\"\n").unwrap();
    let e = quiet().out_dir(&dir).compile(&[&bad]).unwrap_err();
    let cli = generate::load(&bad).unwrap_err().to_string();
    assert_eq!(e.to_string(), cli.trim_end());
    assert!(e.is_model_error());
    assert!(e.to_string().contains(&format!("{}:4:6", bad.display())), "{e}");
    assert!(!dir.join("x.rs").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A formula part that folds to infinity is refused by `check` (which
/// runs `generate::load`) and by build.rs alike, at its column, before any
/// derivation; fixed, the same model compiles.
#[test]
fn formulas_that_fold_to_inf_are_refused_alike_and_located() {
    let dir = std::env::temp_dir().join(format!("codegen-build-api-fold-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(models().join("cart_pole.toml")).unwrap();
    let bad = dir.join("fold.toml");
    let potential = "potential = \"-mp*g*l*cos(th)\"";
    assert!(src.contains(potential));
    std::fs::write(
        &bad,
        src.replace(potential, "potential = \"-mp*g*l*cos(th)*tan(pi/2)\""),
    )
    .unwrap();
    let e = quiet().out_dir(&dir).compile(&[&bad]).unwrap_err();
    let cli = generate::load(&bad).unwrap_err().to_string();
    assert_eq!(e.to_string(), cli.trim_end());
    assert!(e.is_model_error());
    let line = src.lines().position(|l| l.starts_with("potential")).unwrap() + 1;
    let at = format!(
        "{}:{line}:{}",
        bad.display(),
        "potential = \"-mp*g*l*cos(th)*".len() + 1
    );
    assert!(e.to_string().contains(&at), "{at} in {e}");
    assert!(e.to_string().contains("folds to inf"), "{e}");
    std::fs::write(&bad, &src).unwrap();
    assert!(quiet().generate(std::slice::from_ref(&bad)).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A mass matrix singular at every state: the kernels that invert it are
/// refused at the coordinate (rigid) or the `kinetic` entry (energies),
/// by build.rs and the CLI alike; the other dynamics kernels are generated.
#[test]
fn singular_mass_matrices_are_refused_located_only_where_inverted() {
    let dir = std::env::temp_dir().join(format!("codegen-build-api-singular-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wrist = "[model]\nname = \"wrist\"\n[joints]\nq1 = \"revolute\"\nq2 = \"revolute\"\nwrist = \"revolute\"\n\
                 [[chain]]\nparent = \"base\"\nconvention = \"standard\"\nrows = [\n\
                 { frame = \"link1\", a = 0.3, alpha = 0, d = 0, theta = \"q1\" },\n\
                 { frame = \"link2\", a = 0.2, alpha = 0, d = 0, theta = \"q2\" },\n\
                 { frame = \"hand\", a = 0, alpha = 0, d = 0, theta = \"wrist\", tool = true },\n]\n\
                 [inertia]\nlink1 = { mass = 1, com = [-0.15, 0, 0], ixx = 0.01, iyy = 0.01, izz = 0.01 }\n\
                 link2 = { mass = 1, com = [-0.1, 0, 0], ixx = 0.01, iyy = 0.01, izz = 0.01 }\n";
    let cart = std::fs::read_to_string(models().join("cart_pole.toml")).unwrap();
    let kinetic = cart.lines().find(|l| l.starts_with("kinetic")).unwrap();
    let rank_one = cart.replace(kinetic, "kinetic = \"0.5*mc*(x_d + l*th_d)^2\"");
    let kinetic_line = cart.lines().position(|l| l.starts_with("kinetic")).unwrap() + 1;
    let cases = [
        (
            "wrist",
            wrist.to_string(),
            "forward_dynamics",
            "wrist.toml:6:1",
            "`wrist` moves no mass",
        ),
        (
            "wrist_inv",
            wrist.to_string(),
            "mass_matrix_inverse",
            "wrist_inv.toml:6:1",
            "`wrist` moves no mass",
        ),
        (
            "rank_one",
            rank_one.clone(),
            "forward_dynamics",
            &format!("rank_one.toml:{kinetic_line}:12"),
            "velocity `th_d`",
        ),
    ];
    for (stem, src, output, at, why) in cases {
        let file = dir.join(format!("{stem}.toml"));
        // the model's own outputs replaced by the ones under test
        let src = src.split("[outputs]").next().unwrap();
        std::fs::write(
            &file,
            format!("{src}\n[outputs]\ndynamics = [\"mass_matrix\", \"{output}\"]\n"),
        )
        .unwrap();
        let e = quiet().generate(std::slice::from_ref(&file)).unwrap_err().to_string();
        assert!(
            e.contains(at) && e.contains(why) && e.contains(&format!("`{output}` needs the inverse")),
            "{e}"
        );
        let (m, text) = generate::load(&file).unwrap();
        let cli = generate::generate_loaded(&m, &file, &text, &Default::default())
            .err()
            .unwrap()
            .to_string();
        assert_eq!(e, cli.trim_end());
        // asked for alone, the mass matrix is generated
        std::fs::write(
            &file,
            format!("{src}\n[outputs]\ndynamics = [\"mass_matrix\", \"inverse_dynamics\"]\n"),
        )
        .unwrap();
        assert!(quiet().generate(std::slice::from_ref(&file)).is_ok(), "{stem}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compile_writes_only_changed_files() {
    let dir = std::env::temp_dir().join(format!("codegen-build-api-w-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = quiet().out_dir(&dir).precisions(&[Precision::F32]).equations(true);
    let paths = cfg.compile(&[models().join("planar_2link.toml")]).unwrap();
    assert_eq!(paths, [dir.join("planar_2link.rs")]);
    assert!(dir.join("planar_2link.equations.txt").exists());
    let t0 = std::fs::metadata(&paths[0]).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    cfg.compile(&[models().join("planar_2link.toml")]).unwrap();
    assert_eq!(
        std::fs::metadata(&paths[0]).unwrap().modified().unwrap(),
        t0,
        "rewritten"
    );
    // a folder expands to its model files, sorted
    let folder = dir.join("models");
    std::fs::create_dir_all(&folder).unwrap();
    for m in ["planar_3link.toml", "planar_2link.toml"] {
        std::fs::copy(models().join(m), folder.join(m)).unwrap();
    }
    let all = quiet().out_dir(&dir).compile(&[folder]).unwrap();
    assert_eq!(all, [dir.join("planar_2link.rs"), dir.join("planar_3link.rs")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_out_dir_is_a_clear_error() {
    // cargo sets `OUT_DIR` only for packages with a build script; codegen has none
    assert!(std::env::var_os("OUT_DIR").is_none());
    let e = quiet().compile(&[models().join("planar_2link.toml")]).unwrap_err();
    assert!(e.to_string().contains("`OUT_DIR` is not set"), "{e}");
}

#[test]
fn urdf_paths_compile_like_model_files() {
    let urdf = models().join("urdf/planar_2link.urdf");
    let files = quiet().generate(std::slice::from_ref(&urdf)).unwrap();
    assert_eq!(files[0].path, PathBuf::from("planar_2link_urdf.rs"));
    // the imported model's outputs: FK and Jacobian of the leaf link, dynamics
    let fns = pub_fns(&files[0].contents);
    assert!(
        fns.contains(&"fk_link2_tip".to_string()) && fns.contains(&"mass_matrix".to_string()),
        "{fns:?}"
    );
    // chosen outputs, as for a model file
    let cfg = quiet().outputs(OutputSet::new().fk(&["link1"]));
    let files = cfg.generate(&[urdf]).unwrap();
    let fns = pub_fns(&files[0].contents);
    assert!(fns.iter().all(|f| f == "fk_link1"), "{fns:?}");
    // a model file naming a URDF reads it, and lists it for cargo
    let keyed = models().join("urdf/planar_2link.toml");
    assert!(quiet().generate(std::slice::from_ref(&keyed)).is_ok());
    assert_eq!(
        model_dsl::model_dependencies(&keyed),
        [models().join("urdf/planar_2link.urdf")]
    );
    assert!(model_dsl::model_dependencies(&models().join("puma560.toml")).is_empty());
}

/// The front end's message for the same `[outputs]` table written into the
/// model file.
fn file_refusal(model: &str, table: &str) -> Vec<String> {
    let path = models().join(model);
    let mut doc: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    doc.insert("outputs".into(), toml::Value::Table(table.parse().unwrap()));
    let e = model_dsl::load_str(&path.display().to_string(), &toml::to_string(&doc).unwrap()).unwrap_err();
    e.items.iter().map(|d| d.message.clone()).collect()
}

/// Whether a build.rs error holds exactly these messages, once each.
fn same_messages(e: &Error, msgs: &[String]) -> bool {
    let s = e.to_string();
    !msgs.is_empty()
        && msgs.iter().all(|m| s.contains(&format!("error: {m}\n")))
        && s.lines()
            .filter(|l| l.starts_with("error: ") && !l.starts_with("error: could not load"))
            .count()
            == msgs.len()
}

#[test]
fn outputs_are_accepted_and_refused_as_the_model_file_would() {
    // an energy model's mass matrix: `[lagrangian] kinetic` is its inertial data
    let cfg = quiet()
        .precisions(&[Precision::F64])
        .outputs(OutputSet::new().dynamics(&[Dynamics::MassMatrix, Dynamics::ForwardDynamics]));
    assert_eq!(
        pub_fns(&one(&cfg, "planar_2link_energies.toml")),
        ["mass_matrix", "forward_dynamics"]
    );
    // a soft model may not ask for a regressor: refused with the file's message
    let set = OutputSet::new().dynamics(&[Dynamics::Regressor]);
    let e = quiet()
        .outputs(set.clone())
        .generate(&[models().join("soft_needle_1.toml")])
        .unwrap_err();
    let msgs = file_refusal("soft_needle_1.toml", &set.table());
    assert!(
        msgs.iter().any(|m| m.contains("`regressor` covers rigid bodies")),
        "{msgs:?}"
    );
    assert!(same_messages(&e, &msgs), "{e}\n{msgs:?}");
    assert_eq!(e.problems()[0].kind(), ProblemKind::Config);
    // a kinematic model's dynamics: the same refusal as the file's
    let set = OutputSet::new().dynamics(&[Dynamics::Gravity]);
    let e = quiet()
        .outputs(set.clone())
        .generate(&[models().join("finger_3r_offset.toml")])
        .unwrap_err();
    let msgs = file_refusal("finger_3r_offset.toml", &set.table());
    assert!(same_messages(&e, &msgs), "{e}\n{msgs:?}");
}

#[test]
fn ik_and_tension_outputs_are_not_dropped() {
    let cfg = quiet()
        .precisions(&[Precision::F64])
        .outputs(OutputSet::new().ik_numeric(&["link6"]));
    let fns = pub_fns(&one(&cfg, "puma560.toml"));
    assert_eq!(fns, ["fk_link6", "jacobian_link6", "ik_link6"], "{fns:?}");
    let cfg = quiet()
        .precisions(&[Precision::F64])
        .outputs(OutputSet::new().tensions(&["fingertip"]));
    let fns = pub_fns(&one(&cfg, "tendon_finger.toml"));
    assert!(fns.iter().any(|f| f == "tensions_fingertip"), "{fns:?}");
    let cfg = quiet()
        .precisions(&[Precision::F64])
        .outputs(OutputSet::new().ik_closed_form(&["f1_tip"]));
    let fns = pub_fns(&one(&cfg, "barrett_bh282.toml"));
    assert!(fns.iter().any(|f| f == "ik_f1_tip"), "{fns:?}");
}

#[test]
fn every_dynamics_output_has_the_model_format_name() {
    for d in Dynamics::EVERY {
        let set = OutputSet::new().dynamics(&[d]);
        let m = model_dsl::load_str_with(
            "puma560.toml",
            &std::fs::read_to_string(models().join("puma560.toml")).unwrap(),
            &model_dsl::Overrides::new().outputs(&set.table(), "test"),
        );
        assert!(
            m.is_ok(),
            "{d:?} ({}) is not a dynamics output of the model format",
            d.name()
        );
    }
}

#[test]
fn trig_provider_is_chosen_and_checked_like_the_model_file() {
    let one_f32 = |cfg: Config| one(&cfg.precisions(&[Precision::F32]), "planar_2link.toml");
    let fast = one_f32(quiet());
    assert!(
        fast.contains("use modelc_runtime::trig;"),
        "the default is the runtime's f32 trigonometry"
    );
    assert!(fast.contains("trig::sincosf(") && !fast.contains("libm::sincosf"));
    let libm = one_f32(quiet().trig("libm"));
    assert!(libm.contains("use libm as trig;") && libm.contains("build.rs override: trig = \"libm\""));
    let mine = one_f32(quiet().trig("crate::board::cordic"));
    assert!(mine.contains("use crate::board::cordic as trig;"));
    // f64 kernels keep libm whatever the provider
    let f64 = one(
        &quiet().precisions(&[Precision::F64]).trig("crate::board::cordic"),
        "planar_2link.toml",
    );
    assert!(!f64.contains("trig::") && !f64.contains("as trig;") && f64.contains("libm::sincos("));
    // refused with the model file's message
    let e = quiet()
        .trig("self::trig")
        .generate(&[models().join("planar_2link.toml")])
        .unwrap_err();
    let dir = std::env::temp_dir().join(format!("codegen-trig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("m.toml");
    let src = std::fs::read_to_string(models().join("planar_2link.toml")).unwrap();
    std::fs::write(&file, src.replace("[model]\n", "[model]\ntrig = \"self::trig\"\n")).unwrap();
    let f = model_dsl::load_file(&file).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.to_string().contains(&f.items[0].message), "{e}\n{f}");
    assert!(e.to_string().contains(&format!("--> {}:", file!())), "{e}");
}

#[test]
fn no_models_is_an_error_as_in_the_cli() {
    let none: [&str; 0] = [];
    let e = quiet().out_dir(std::env::temp_dir()).compile(&none).unwrap_err();
    assert!(e.to_string().contains("no model files given"), "{e}");
    let dir = std::env::temp_dir().join(format!("codegen-empty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = quiet().out_dir(&dir).compile(&[&dir]).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.to_string().contains("hold no model files"), "{e}");
}

/// `Config::precisions` is validated by the front end like the file's own
/// `precisions`: a constant beyond f32's range is accepted for f64 only and
/// refused, located at the constant, when f32 is asked for either way.
#[test]
fn precisions_are_accepted_and_refused_as_the_model_file_would() {
    let dir = std::env::temp_dir().join(format!("codegen-build-api-precisions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(models().join("planar_2link.toml")).unwrap();
    let g = src
        .lines()
        .find(|l| l.starts_with("gravity = "))
        .expect("gravity")
        .to_string();
    let huge = src
        .replace(&g, "gravity = [0, -1e39, 0]")
        .replace("[model]", "[model]\nprecisions = [\"f64\"]");
    let f64_only = dir.join("huge.toml");
    std::fs::write(&f64_only, &huge).unwrap();
    // as written (f64 only): accepted by the file and by build.rs
    if let Err(e) = generate::load(&f64_only) {
        panic!("{e}");
    }
    if let Err(e) = quiet().generate(std::slice::from_ref(&f64_only)) {
        panic!("{e}");
    }
    // asked for in f32 by build.rs: refused with the file's own message
    let e = quiet()
        .precisions(&[Precision::F32, Precision::F64])
        .generate(std::slice::from_ref(&f64_only))
        .unwrap_err();
    let both = dir.join("both.toml");
    std::fs::write(
        &both,
        huge.replace("precisions = [\"f64\"]", "precisions = [\"f32\", \"f64\"]"),
    )
    .unwrap();
    let file = model_dsl::load_file(&both).unwrap_err();
    assert!(
        file.items.iter().any(|d| d.message.contains("beyond the range of f32")),
        "{}",
        file.rendered
    );
    let msgs: Vec<String> = file.items.iter().map(|d| d.message.clone()).collect();
    assert!(same_messages(&e, &msgs), "{e}\n{msgs:?}");
    let line = huge.lines().position(|l| l == "gravity = [0, -1e39, 0]").unwrap() + 1;
    assert!(e.to_string().contains(&format!("huge.toml:{line}:15")), "{e}");
    // and the other way: a file asking for f32 is accepted when build.rs asks for f64 only
    assert!(model_dsl::load_file(&both).is_err());
    assert!(quiet().precisions(&[Precision::F64]).generate(&[both]).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}
