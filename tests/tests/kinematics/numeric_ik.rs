//! Numeric inverse kinematics (`modelc_runtime::ik::solve_position`, damped
//! least squares) on the generated kernels of a rigid arm (PUMA 560), a
//! Barrett finger (7 coordinates, 3 of which move the tip) and a soft
//! segment (a constant-curvature needle).
//!
//! Targets are the generated FK of random configurations within the
//! joint limits (so they are reachable); starts are independent random
//! configurations. Reference: the solution's own FK, recomputed here, must
//! be within the tolerance of the target, and the solution within the
//! limits. The convergence rate is printed; the asserted floor is what a
//! local method can promise from arbitrary starts (half), well below the
//! rates measured.

use model_dsl::Model;
use modelc_runtime::{solve_position, DlsOptions};
use tests::sampling::{sample_q, Rng};

fn model(file: &str) -> Model {
    model_dsl::load_file(std::path::Path::new(&format!(
        "{}/../models/{file}",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap()
}

fn limits<const N: usize>(m: &Model) -> ([f64; N], [f64; N]) {
    let ind = m.independent_joints();
    let mut lo = [f64::NEG_INFINITY; N];
    let mut hi = [f64::INFINITY; N];
    for (k, j) in ind.iter().enumerate() {
        if let Some((a, b)) = m.joints[j.0].limits {
            lo[k] = a;
            hi[k] = b;
        }
    }
    (lo, hi)
}

fn draw<const N: usize>(m: &Model, rng: &mut Rng) -> [f64; N] {
    let v = sample_q(m, rng);
    core::array::from_fn(|i| v[i])
}

/// Run `trials` solves; returns the convergence rate.
fn run<const N: usize>(
    name: &str,
    file: &str,
    fk: fn(&[f64; N]) -> [[f64; 4]; 4],
    jac: fn(&[f64; N]) -> [[f64; N]; 6],
    damping: f64,
    trials: usize,
) -> f64 {
    let m = model(file);
    let (lower, upper) = limits::<N>(&m);
    let opts = DlsOptions {
        tolerance: 1e-9,
        damping,
        max_iterations: 300,
        lower,
        upper,
    };
    let mut rng = Rng::new(5);
    let (mut ok, mut iters) = (0, 0);
    for _ in 0..trials {
        let t = fk(&draw::<N>(&m, &mut rng));
        let target = [t[0][3], t[1][3], t[2][3]];
        let q0 = draw::<N>(&m, &mut rng);
        let r = solve_position(fk, jac, &target, &q0, &opts);
        // the reported residual is the recomputed one
        let t = fk(&r.q);
        let e = ((t[0][3] - target[0]).powi(2) + (t[1][3] - target[1]).powi(2) + (t[2][3] - target[2]).powi(2)).sqrt();
        assert!(
            (e - r.residual).abs() <= 1e-15 + 1e-12 * e,
            "{name}: residual {} vs {e}",
            r.residual
        );
        assert!(r.iterations <= opts.max_iterations);
        for ((q, lo), hi) in r.q.iter().zip(&lower).zip(&upper) {
            assert!(q >= lo && q <= hi, "{name}: {q} outside [{lo}, {hi}]");
        }
        if r.converged {
            assert!(e <= opts.tolerance);
            ok += 1;
            iters += r.iterations;
        }
    }
    let rate = ok as f64 / trials as f64;
    println!(
        "{name}: converged {ok}/{trials} ({:.0}%) to 1e-9 m, mean {:.1} iterations (damping {damping} m, cap 300)",
        100.0 * rate,
        iters as f64 / ok.max(1) as f64
    );
    rate
}

#[test]
fn puma560_tool_position() {
    use generated::puma560::f64 as k;
    assert!(
        run::<6>(
            "puma560 link6",
            "puma560.toml",
            k::fk_link6,
            k::jacobian_link6,
            1e-2,
            300
        ) > 0.5
    );
}

#[test]
fn barrett_finger_tip() {
    use generated::barrett_bh282::f64 as k;
    assert!(
        run::<7>(
            "barrett_bh282 f1_tip",
            "barrett_bh282.toml",
            k::fk_f1_tip,
            k::jacobian_f1_tip,
            1e-3,
            300
        ) > 0.5
    );
}

#[test]
fn soft_needle_tip() {
    use generated::soft_needle_1::f64 as k;
    assert!(
        run::<2>(
            "soft_needle_1 needle",
            "soft_needle_1.toml",
            k::fk_needle,
            k::jacobian_needle,
            1e-3,
            300
        ) > 0.5
    );
}
