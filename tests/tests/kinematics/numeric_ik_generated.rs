//! The generated numeric inverse kinematics (`[outputs] ik_numeric`):
//! `ik_<frame>` of the PUMA 560's tool frame (full pose), the actuated
//! Barrett hand's finger 1 tip (two coordinates move it: position only by
//! default) and the soft needle's tip (a constant-curvature segment: two
//! coordinates, position only by default), each with its module's `IK_<FRAME>_OPTIONS`
//! (the model file's joint limits baked in).
//!
//! Targets are the generated FK of random configurations within the
//! limits (so they are in the reachable pose set); starts are independent
//! random configurations. Reference: the solution's own FK recomputed
//! here, its position error and orientation angle (by `acos` of the trace)
//! within the tolerances of the options, the solution within the limits.
//! Convergence rates and mean iterations are printed (`--nocapture`); each
//! floor asserted is below the rate measured on these seeds, as stated at
//! each test.

use std::f64::consts::PI;
use tests::sampling::Rng;

fn angle_between(t: &[[f64; 4]; 4], target: &[[f64; 4]; 4]) -> f64 {
    let tr: f64 = (0..3)
        .map(|i| (0..3).map(|k| target[i][k] * t[i][k]).sum::<f64>())
        .sum();
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

fn position_error(t: &[[f64; 4]; 4], target: &[[f64; 4]; 4]) -> f64 {
    (0..3).map(|i| (t[i][3] - target[i][3]).powi(2)).sum::<f64>().sqrt()
}

/// A coordinate within `[lo, hi]` (unlimited sides: within pi of 0).
fn draw<const N: usize>(rng: &mut Rng, lo: &[f64; N], hi: &[f64; N]) -> [f64; N] {
    core::array::from_fn(|i| rng.range(lo[i].max(-PI), hi[i].min(PI)))
}

type Ik<const N: usize> =
    fn(&[[f64; 4]; 4], &[f64; N], &modelc_runtime::PoseOptions<f64, N>) -> modelc_runtime::PoseResult<f64, N>;

/// `(rate, mean iterations of the converged)`.
fn run<const N: usize>(
    name: &str,
    fk: fn(&[f64; N]) -> [[f64; 4]; 4],
    ik: Ik<N>,
    opts: &modelc_runtime::PoseOptions<f64, N>,
    trials: usize,
) -> (f64, f64) {
    let mut rng = Rng::new(21);
    let (mut ok, mut iters) = (0, 0);
    for _ in 0..trials {
        let target = fk(&draw(&mut rng, &opts.lower, &opts.upper));
        let q0 = draw(&mut rng, &opts.lower, &opts.upper);
        let r = ik(&target, &q0, opts);
        let t = fk(&r.q);
        let (ep, eo) = (position_error(&t, &target), angle_between(&t, &target));
        assert!((ep - r.position_residual).abs() <= 1e-15 + 1e-12 * ep, "{name}");
        // acos near 0 is accurate to about sqrt(2 * 1e-16) = 1.5e-8 rad
        assert!(
            (eo - r.orientation_residual).abs() <= 3e-8,
            "{name}: {eo} vs {}",
            r.orientation_residual
        );
        assert!(r
            .q
            .iter()
            .zip(&opts.lower)
            .zip(&opts.upper)
            .all(|((q, l), h)| q >= l && q <= h));
        assert!(r.q.iter().all(|v| v.is_finite()));
        if r.converged {
            assert!(ep <= opts.tolerance, "{name}: {ep}");
            if opts.orientation_weight > 0.0 {
                assert!(r.orientation_residual <= opts.angle_tolerance, "{name}");
            }
            ok += 1;
            iters += r.iterations;
        }
    }
    let rate = ok as f64 / trials as f64;
    let mean = iters as f64 / ok.max(1) as f64;
    println!(
        "{name}: generated ik converged {ok}/{trials} ({:.0}%), mean {mean:.1} iterations (tolerance {:e} m / {:e} rad, orientation weight {} m/rad, damping {} m, cap {})",
        100.0 * rate,
        opts.tolerance,
        opts.angle_tolerance,
        opts.orientation_weight,
        opts.damping,
        opts.max_iterations
    );
    (rate, mean)
}

#[test]
fn puma560_tool_pose() {
    use generated::puma560::f64 as k;
    // measured: 297/300 (99%), mean 42.5 iterations over all attempts.
    // Several of the eight arm/elbow/wrist branches are outside the
    // limits, and a start near the wrong branch stalls against a limit:
    // without restarts (`restarts: 0`) 168/300 (56%) converge, mean 12.0.
    let (rate, mean) = run::<6>("puma560 link6", k::fk_link6, k::ik_link6, &k::IK_LINK6_OPTIONS, 300);
    assert!(rate > 0.97 && mean < 80.0);
    let once = modelc_runtime::PoseOptions {
        restarts: 0,
        ..k::IK_LINK6_OPTIONS
    };
    let (rate, mean) = run::<6>("puma560 link6, no restarts", k::fk_link6, k::ik_link6, &once, 300);
    assert!(rate > 0.45 && rate < 0.7 && mean < 30.0);
}

#[test]
fn barrett_actuated_finger_tip_position() {
    use generated::barrett_bh282_actuated::f64 as k;
    assert_eq!(k::IK_F1_TIP_OPTIONS.orientation_weight, 0.0);
    // measured: 300/300, mean 9.9 iterations (without restarts 269/300,
    // 90%, mean 6.8)
    let (rate, mean) = run::<4>(
        "barrett_bh282_actuated f1_tip",
        k::fk_f1_tip,
        k::ik_f1_tip,
        &k::IK_F1_TIP_OPTIONS,
        300,
    );
    assert!(rate > 0.97 && mean < 30.0);
}

/// Two coordinates (curvature and bending plane) move the needle's tip:
/// its reachable positions are a surface and its orientation follows
/// them, so the default solves the position (orientation weight 0) of
/// targets on that surface.
#[test]
fn soft_needle_tip_position() {
    use generated::soft_needle_1::f64 as k;
    assert_eq!(k::IK_NEEDLE_OPTIONS.orientation_weight, 0.0);
    // measured: 299/300, mean 7.9 iterations
    let (rate, mean) = run::<2>(
        "soft_needle_1 needle",
        k::fk_needle,
        k::ik_needle,
        &k::IK_NEEDLE_OPTIONS,
        300,
    );
    assert!(rate > 0.9 && mean < 30.0);
}

/// Out of reach: not converged after the cap, finite, within the limits.
#[test]
fn unreachable_target() {
    use generated::puma560::f64 as k;
    let mut target = k::fk_link6(&[0.1; 6]);
    target[0][3] = 5.0;
    let opts = k::IK_LINK6_OPTIONS;
    let r = k::ik_link6(&target, &[0.0; 6], &opts);
    // every restart ran: the first ones stalled, the last ran to the cap
    let cap = opts.max_iterations;
    assert!(opts.restarts > 0, "{opts:?}");
    assert!(!r.converged && r.iterations >= cap + opts.restarts * 20, "{r:?}");
    assert!(r.iterations <= (opts.restarts + 1) * cap, "{r:?}");
    assert!(r.q.iter().all(|v| v.is_finite()) && r.position_residual.is_finite() && r.orientation_residual.is_finite());
    assert!(r.position_residual > 4.0, "{r:?}");
}

/// A NaN in the start (an unset or failed encoder reading) starts from the
/// middle of that joint's limits: the result is finite, within the limits,
/// and still reaches a reachable target.
#[test]
fn nan_start_is_replaced_within_the_limits() {
    use generated::puma560::f64 as k;
    let opts = k::IK_LINK6_OPTIONS;
    let qt = [0.3, 0.8, -0.4, 0.2, 0.5, 0.1];
    let target = k::fk_link6(&qt);
    let mut q0 = [0.25, 0.75, -0.35, 0.15, 0.45, 0.05];
    q0[3] = f64::NAN;
    let r = k::ik_link6(&target, &q0, &opts);
    assert!(r.q.iter().all(|v| v.is_finite()), "{r:?}");
    for i in 0..6 {
        assert!(opts.lower[i] <= r.q[i] && r.q[i] <= opts.upper[i], "{r:?}");
    }
    assert!(
        r.position_residual.is_finite() && r.orientation_residual.is_finite(),
        "{r:?}"
    );
    // all NaN: still finite and within the limits
    let r = k::ik_link6(&target, &[f64::NAN; 6], &opts);
    assert!(r.q.iter().all(|v| v.is_finite()), "{r:?}");
}

/// f32: the PUMA's f32 module, to its options' 1e-4 m and 1e-4 rad.
#[test]
fn f32_tool_pose() {
    use generated::puma560::f32 as k;
    let opts = k::IK_LINK6_OPTIONS;
    let mut rng = Rng::new(8);
    let (mut ok, trials) = (0, 200);
    for _ in 0..trials {
        let lo = opts.lower.map(f64::from);
        let hi = opts.upper.map(f64::from);
        let qt = draw(&mut rng, &lo, &hi).map(|v| v as f32);
        let q0 = draw(&mut rng, &lo, &hi).map(|v| v as f32);
        let target = k::fk_link6(&qt);
        let r = k::ik_link6(&target, &q0, &opts);
        assert!(r.q.iter().all(|v| v.is_finite()));
        if r.converged {
            let t = k::fk_link6(&r.q);
            let e = (0..3).map(|i| (t[i][3] - target[i][3]).powi(2)).sum::<f32>().sqrt();
            assert!(e <= 1e-4);
            ok += 1;
        }
    }
    println!("puma560 link6 f32: generated ik converged {ok}/{trials}");
    // measured: 199/200 (without restarts 112/200, 56%, as in f64)
    assert!(ok * 100 > 95 * trials);
}
