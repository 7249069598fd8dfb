// Generate the controller's kernels from the model file at build time.
fn main() {
    let result = codegen::Config::new()
        .precisions(&[codegen::Precision::F32])
        .outputs(
            codegen::OutputSet::new()
                .fk(&["link6"])
                .dynamics(&[codegen::Dynamics::Gravity, codegen::Dynamics::MassMatrix]),
        )
        .compile(&["../../models/puma560.toml"]);
    if let Err(e) = result {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
