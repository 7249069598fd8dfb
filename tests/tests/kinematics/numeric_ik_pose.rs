//! Full-pose numeric inverse kinematics (`modelc_runtime::ik::solve_pose`)
//! and its orientation error (`modelc_runtime::rotation::rotation_vector`).
//!
//! References: rotations built here from an axis and an angle by
//! Rodrigues' formula (so the rotation vector is known in closed form).
//! The solver's convergence on generated kernels, through the generated
//! `ik_<frame>`, is tested in `numeric_ik_generated.rs`; here its refusals
//! and an unreachable target.

use modelc_runtime::rotation::rotation_vector;
use modelc_runtime::{solve_pose, PoseOptions};
use std::f64::consts::PI;
use tests::sampling::Rng;

/// Rodrigues: `I + sin(t) [a]x + (1 - cos(t)) [a]x^2`.
fn rodrigues(a: [f64; 3], t: f64) -> [[f64; 3]; 3] {
    let (s, c) = t.sin_cos();
    let v = 1.0 - c;
    let [x, y, z] = a;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// `theta a` from `R = Rot(a, theta)` for angles across `[0, pi]`, with
/// the ends (1e-12 rad, `pi - 1e-9`, `pi` itself) sampled on purpose.
/// Bound: 1e-14 rad (the rounding of building `R`, about 1e-16, scaled by
/// the condition of reading the axis from the symmetric part, below 100).
#[test]
fn rotation_vector_matches_axis_angle() {
    let mut rng = Rng::new(42);
    let mut worst: f64 = 0.0;
    for k in 0..4000 {
        let a = rng.unit3();
        let a = [a[0], a[1], a[2]];
        let t = match k % 8 {
            0 => 1e-12 * rng.next(),
            1 => PI - 1e-9 * rng.next(),
            2 => PI,
            3 => 0.0,
            _ => rng.range(0.0, PI),
        };
        let w = rotation_vector(&rodrigues(a, t));
        let want = a.map(|x| x * t);
        let err = |w: &[f64; 3]| w.iter().zip(&want).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        let e = if t == PI {
            // at pi both signs are the same rotation
            err(&w).min(err(&w.map(|x| -x)))
        } else {
            err(&w)
        };
        assert!(e < 1e-14, "axis {a:?}, angle {t}: {w:?} vs {want:?} ({e})");
        worst = worst.max(e);
    }
    println!("rotation vector: worst error {worst:.2e} rad");
}

/// The PUMA 560's joint limits (rad; `models/puma560.toml`, in degrees there).
const DEG: f64 = PI / 180.0;
const PUMA_LO: [f64; 6] = [
    -160.0 * DEG,
    -45.0 * DEG,
    -225.0 * DEG,
    -110.0 * DEG,
    -100.0 * DEG,
    -266.0 * DEG,
];
const PUMA_HI: [f64; 6] = [
    160.0 * DEG,
    225.0 * DEG,
    45.0 * DEG,
    170.0 * DEG,
    100.0 * DEG,
    266.0 * DEG,
];

/// A target far out of reach: not converged, finite, within the limits.
#[test]
fn unreachable_pose_is_finite() {
    use generated::puma560::f64 as k;
    let mut target = k::fk_link6(&[0.1; 6]);
    target[0][3] = 10.0;
    let opts = PoseOptions {
        tolerance: 1e-9,
        angle_tolerance: 1e-9,
        position_weight: 1.0,
        orientation_weight: 0.1,
        damping: 1e-2,
        max_iterations: 100,
        restarts: 0,
        lower: PUMA_LO,
        upper: PUMA_HI,
    };
    let r = solve_pose(k::fk_link6, k::jacobian_link6, &target, &[0.0; 6], &opts);
    // without restarts it runs to the cap
    assert!(!r.converged && r.iterations == 100 && r.attempt == 0, "{r:?}");
    // with restarts: the attempts before the last end where they stall
    // (the error not halving in 20 steps), the last runs to the cap
    let r = solve_pose(
        k::fk_link6,
        k::jacobian_link6,
        &target,
        &[0.0; 6],
        &PoseOptions { restarts: 4, ..opts },
    );
    assert!(
        !r.converged && r.iterations >= 100 + 4 * 20 && r.iterations < 5 * 100,
        "{r:?}"
    );
    assert!(r.q.iter().all(|v| v.is_finite()) && r.position_residual.is_finite());
    assert!(r.position_residual > 9.0);
    // refused settings: q0 back, unconverged, no step
    for (d, wp, wo) in [
        (0.0, 1.0, 1.0),
        (f64::NAN, 1.0, 1.0),
        (1e-2, 0.0, 0.0),
        (1e-2, -1.0, 1.0),
    ] {
        let bad = PoseOptions {
            damping: d,
            position_weight: wp,
            orientation_weight: wo,
            ..opts
        };
        let r = solve_pose(k::fk_link6, k::jacobian_link6, &target, &[0.2; 6], &bad);
        assert!(!r.converged && r.iterations == 0 && r.q == [0.2; 6]);
    }
}
