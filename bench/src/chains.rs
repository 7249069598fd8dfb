//! Random modified-DH chains with full inertias, as model-file text (for
//! the generator benchmarks: the "random 7-DoF modified-DH chain with full
//! inertias" reference case of the goals in `BENCHMARKS.md`, at other sizes).
//!
//! Each row has a random link length `a` in [0.02, 0.3] m, a twist of
//! +-90 deg perturbed by up to 12 deg (so no sine or cosine of a twist is
//! exactly 0 or 1, as in a real arm's calibrated table), a random offset `d`
//! and a random joint-angle offset. Each link gets a mass in [0.3, 4] kg, a
//! centre of mass off the axis and an inertia tensor `R diag(I1, I2, I3) R^T`
//! of a solid box with random sides and a random rotation `R` (so all
//! products of inertia are non-zero and the tensor is physically valid).

use crate::Rng;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// Which dynamics outputs the generator benchmark asks for.
pub const DYNAMICS: &str = r#"["mass_matrix", "coriolis", "gravity", "inverse_dynamics", "forward_dynamics"]"#;

fn inertia_box(rng: &mut Rng, m: f64) -> Matrix3<f64> {
    let (x, y, z) = (rng.range(0.05, 0.3), rng.range(0.05, 0.3), rng.range(0.05, 0.3));
    let d = Matrix3::from_diagonal(&Vector3::new(
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ));
    let axis = Unit::new_normalize(Vector3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(0.1, 1.0),
    ));
    let r = Rotation3::from_axis_angle(&axis, rng.range(0.0, std::f64::consts::PI));
    let i = r.matrix() * d * r.matrix().transpose();
    (i + i.transpose()) * 0.5
}

/// A random `n`-DoF modified-DH chain with full inertias. `dynamics` is the
/// value of `[outputs] dynamics` (e.g. [`DYNAMICS`] or `"\"all\""`).
pub fn random_chain(n: usize, seed: u64, dynamics: &str) -> String {
    let mut rng = Rng(seed ^ (n as u64).wrapping_mul(0x0100_0000_01b3));
    let mut s = String::new();
    s.push_str(&format!(
        "[model]\nname = \"random_chain_{n}\"\ndescription = \"random {n}-DoF modified-DH chain, full inertias (benchmark)\"\n\
         units = {{ length = \"m\", angle = \"deg\" }}\ngravity = [0, 0, -9.81]\n\n[joints]\n"
    ));
    for i in 1..=n {
        s.push_str(&format!("q{i} = {{ kind = \"revolute\", limits = [-170, 170] }}\n"));
    }
    s.push_str("\n[[chain]]\nname = \"arm\"\nparent = \"base\"\nconvention = \"modified\"\nrows = [\n");
    for i in 1..=n {
        let (a, alpha) = if i == 1 {
            (0.0, 0.0)
        } else {
            let sign = if i % 2 == 0 { -90.0 } else { 90.0 };
            (rng.range(0.02, 0.3), sign + rng.range(-12.0, 12.0))
        };
        let d = rng.range(-0.05, 0.25);
        let off = rng.range(-30.0, 30.0);
        s.push_str(&format!(
            "  {{ frame = \"link{i}\", a = {a:.4}, alpha = {alpha:.3}, d = {d:.4}, theta = \"q{i} + {off:.3} deg\" }},\n"
        ));
    }
    s.push_str(&format!(
        "  {{ frame = \"tool\", a = {:.4}, alpha = {:.3}, d = 0.08, theta = 0, tool = true }},\n]\n\n[inertia]\n",
        rng.range(0.02, 0.1),
        rng.range(-20.0, 20.0)
    ));
    for i in 1..=n {
        let m = rng.range(0.3, 4.0);
        let c = [rng.range(-0.08, 0.08), rng.range(-0.08, 0.08), rng.range(-0.08, 0.08)];
        let t = inertia_box(&mut rng, m);
        let row = |r: usize| format!("[{:.9e}, {:.9e}, {:.9e}]", t[(r, 0)], t[(r, 1)], t[(r, 2)]);
        s.push_str(&format!(
            "link{i} = {{ mass = {m:.4}, com = [{:.4}, {:.4}, {:.4}], inertia = [{}, {}, {}] }}\n",
            c[0],
            c[1],
            c[2],
            row(0),
            row(1),
            row(2)
        ));
    }
    s.push_str(&format!("\n[outputs]\ndynamics = {dynamics}\n"));
    s
}

/// A serial soft arm of `n` three-cable PCC segments in the `delta`
/// parametrisation (Della Santina et al. 2020, analytic at zero curvature;
/// two coordinates per segment), with mass (3-point distributed lumping),
/// bending stiffness and a tip body, as model-file text.
pub fn soft_arm(n: usize, dynamics: &str) -> String {
    let mut s = format!(
        "[model]\nname = \"soft_arm_{n}\"\ndescription = \"{n}-segment PCC arm (benchmark)\"\n\
         units = {{ length = \"mm\", angle = \"deg\" }}\ngravity = [0, 0, -9.81]\n\n[joints]\n"
    );
    for i in 1..=n {
        s.push_str(&format!(
            "dx{i} = {{ kind = \"generic\", limits = [-0.007, 0.007] }}\ndy{i} = {{ kind = \"generic\", limits = [-0.007, 0.007] }}\n"
        ));
    }
    s.push_str("\n[[chain]]\nname = \"arm\"\nparent = \"base\"\nrows = [\n");
    for i in 1..=n {
        let len = 60 + 7 * (i % 5);
        s.push_str(&format!(
            "  {{ frame = \"seg{i}\", soft = {{ parametrisation = \"delta\", dx = \"dx{i}\", dy = \"dy{i}\", radius = 8, \
             end_frame = \"no_twist\", length = {len}, cables = [{{ angle = 0, radius = 8 }}, {{ angle = 120, radius = 8 }}, \
             {{ angle = 240, radius = 8 }}], bending_stiffness = \"3.2e-3 N*m^2\", mass = \"20 g\", lumping = {{ distributed = 3 }} }} }},\n"
        ));
    }
    s.push_str(&format!(
        "]\n\n[[frame]]\nname = \"tip\"\nparent = \"seg{n}\"\ntranslation = [0, 0, 15]\ntool = true\n\
         inertia = {{ mass = \"5 g\", com = [0, 0, 0], ixx = 1e-8, iyy = 1e-8, izz = 1e-8 }}\n\n\
         [outputs]\ndynamics = {dynamics}\n"
    ));
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn random_chains_and_soft_arms_load() {
        for n in [2, 7] {
            let src = super::random_chain(n, 1, super::DYNAMICS);
            let m = model_dsl::load_str("random.toml", &src).unwrap_or_else(|d| panic!("{d}\n{src}"));
            assert_eq!(m.independent_joints().len(), n);
            assert!(
                m.outputs.asks(model_dsl::Dynamics::MassMatrix) && m.outputs.asks(model_dsl::Dynamics::ForwardDynamics)
            );
        }
        for n in [1, 3] {
            let src = super::soft_arm(n, r#"["mass_matrix", "gravity"]"#);
            let m = model_dsl::load_str("soft.toml", &src).unwrap_or_else(|d| panic!("{d}\n{src}"));
            assert_eq!(m.independent_joints().len(), 2 * n);
        }
    }
}
