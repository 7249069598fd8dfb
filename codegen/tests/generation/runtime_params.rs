//! Runtime parameters reach every kernel whose expressions use them, the
//! actuation kernels included (`pressure_config_<f>` takes only pressures,
//! `cable_inverse*_<f>` only lengths, besides `p: &Params`). Before, such a
//! kernel kept an unbound symbol and generation panicked in the emitter.

use codegen::internal::generate_model;
use std::path::Path;

#[test]
fn actuation_kernels_take_params_when_they_use_them() {
    let src = "[model]\nname = \"rtp\"\nunits = { length = \"m\", angle = \"deg\" }\n\n[params]\nEI = { value = \"0.01 N*m^2\", runtime = true }\n\
               D = { value = \"10 mm\", runtime = true }\n\n[joints]\ndx = \"generic\"\ndy = \"generic\"\n\
               k = \"curvature\"\nf = \"revolute\"\n\n[[frame]]\nname = \"s1\"\nparent = \"base\"\n\
               soft = { parametrisation = \"delta\", dx = \"dx\", dy = \"dy\", end_frame = \"no_twist\", length = 0.1, \
               bending_stiffness = \"EI\", mass = 0.01, chambers = [{ angle = 0.3, radius = 0.008, area = \"20 mm^2\" }] }\n\n\
               [[frame]]\nname = \"s2\"\nparent = \"s1\"\nsoft = { parametrisation = \"kappa_phi_l\", kappa = \"k\", \
               phi = \"f\", end_frame = \"no_twist\", length = 0.05, cables = [{ angle = 0, radius = \"D\" }, \
               { angle = 120, radius = \"D\" }, { angle = 240, radius = \"D\" }] }\n\n\
               [outputs]\nfk = [\"s1\", \"s2\"]\ndynamics = [\"gravity\"]\n";
    let out = generate_model(Path::new("rtp.toml"), src).unwrap_or_else(|e| panic!("{e}"));
    for name in [
        "pressure_config_s1",
        "cable_inverse_s2",
        "cable_inverse_jacobian_s2",
        "cable_task_jacobian_s2",
    ] {
        let at = out
            .rust
            .find(&format!("pub fn {name}("))
            .unwrap_or_else(|| panic!("no {name}"));
        let sig = &out.rust[at..at + out.rust[at..].find('{').unwrap()];
        assert!(
            sig.contains("p: &Params"),
            "{name} must take the runtime parameters: {sig}"
        );
    }
}
