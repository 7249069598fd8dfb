//! Closed-form inverse kinematics (`[outputs] ik_closed_form`): the
//! Barrett BH8-282 fingers (`models/barrett_bh282.toml`) and a general
//! test finger (`models/finger_3r_offset.toml`: standard DH, a mounting
//! rotation, the finger plane offset from the spread axis, a negated joint
//! angle, joints without limits).
//!
//! References: the generated forward kinematics (a symbolic derivation
//! sharing nothing with the IK's numeric structure analysis and template),
//! and the explicit product of finger 1's DH transforms written out in
//! `barrett_bh282_kinematics.rs`' style below for the thesis example.
//! Bounds: 1e-12 (rad and m) in f64 (the targets stay more than 1 cm from
//! the spread axis and the elbow is bent by at least 50 deg, so the
//! conditioning is below 100 and the rounding a few 1e-16); f32: 2e-4 rad.

use generated::barrett_bh282::{f32 as h32, f64 as h64};
use h64::{IkSolution, IkStatus};
use std::f64::consts::PI;
use tests::sampling::Rng;

const DEG: f64 = PI / 180.0;

/// q of the 7-joint model with finger `f`'s three joints (spread, inner, outer) set.
fn q7(f: usize, q: [f64; 3]) -> [f64; 7] {
    let mut out = [0.0; 7];
    out[0] = q[0];
    out[2 * f - 1] = q[1];
    out[2 * f] = q[2];
    out
}

fn tip(f: usize, q: [f64; 3]) -> [f64; 3] {
    let t = if f == 1 {
        h64::fk_f1_tip(&q7(1, q))
    } else {
        h64::fk_f2_tip(&q7(2, q))
    };
    [t[0][3], t[1][3], t[2][3]]
}

fn ik(f: usize, p: [f64; 3]) -> [IkSolution; 4] {
    if f == 1 {
        h64::ik_f1_tip(&p)
    } else {
        h64::ik_f2_tip(&p)
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

/// The distance of a tip from finger `f`'s spread axis (the palm's z axis
/// through the finger's base at y = -+25 mm).
fn from_spread_axis(f: usize, p: [f64; 3]) -> f64 {
    let y0 = if f == 1 { -0.025 } else { 0.025 };
    p[0].hypot(p[1] - y0)
}

/// IK∘FK and FK∘IK over the joint ranges (spread 0..180 deg, inner
/// 0..140 deg, outer 0..45 deg), 2000 points per finger.
#[test]
fn round_trips_over_the_joint_ranges() {
    let mut rng = Rng::new(2024);
    let mut worst_q: f64 = 0.0;
    let mut worst_p: f64 = 0.0;
    let mut tested = 0;
    for f in [1, 2] {
        for _ in 0..2000 {
            let q = [
                rng.range(0.0, PI),
                rng.range(0.0, 140.0 * DEG),
                rng.range(0.0, 45.0 * DEG),
            ];
            let p = tip(f, q);
            if from_spread_axis(f, p) < 0.01 {
                continue;
            }
            tested += 1;
            let sols = ik(f, p);
            // IK∘FK: one solution is q, and it is in range
            let best = sols
                .iter()
                .filter(|s| s.status != IkStatus::Unreachable)
                .map(|s| (s, s.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("a reachable target has solutions");
            assert!(
                best.1 < 1e-12,
                "finger {f}, q {q:?}: nearest solution {:?} off by {}",
                best.0,
                best.1
            );
            assert_eq!(best.0.status, IkStatus::Ok, "finger {f}, q {q:?}");
            worst_q = worst_q.max(best.1);
            // FK∘IK: every solution reaches the target (the other spread
            // branch can be out of the fingers' reach: Unreachable)
            for s in sols.iter().filter(|s| s.status != IkStatus::Unreachable) {
                let e = dist(tip(f, s.q), p);
                assert!(e < 1e-12, "finger {f}, q {q:?}: solution {s:?} misses by {e} m");
                worst_p = worst_p.max(e);
                assert!(s.q.iter().all(|v| v.is_finite()));
            }
        }
    }
    println!("closed-form IK round trips: {tested} targets, worst joint error {worst_q:.2e} rad, worst tip error {worst_p:.2e} m");
    assert!(tested > 3000);
}

/// The f32 kernel against the f64 one: same solutions to f32 rounding.
#[test]
fn f32_agrees_with_f64() {
    let mut rng = Rng::new(7);
    for _ in 0..500 {
        let q = [
            rng.range(0.0, PI),
            rng.range(0.0, 140.0 * DEG),
            rng.range(0.0, 45.0 * DEG),
        ];
        let p = tip(1, q);
        if from_spread_axis(1, p) < 0.01 {
            continue;
        }
        let s64 = h64::ik_f1_tip(&p);
        let s32 = h32::ik_f1_tip(&p.map(|v| v as f32));
        for (a, b) in s64.iter().zip(&s32) {
            for (x, y) in a.q.iter().zip(&b.q) {
                // equal up to wrapping by 2 pi
                let d = (x - f64::from(*y)).rem_euclid(2.0 * PI);
                assert!(d.min(2.0 * PI - d) < 2e-4, "{a:?} vs {b:?}");
            }
        }
    }
}

/// Out of reach, not finite, or outside the limits: a status, never NaN.
#[test]
fn unreachable_and_outside_limits() {
    for p in [
        [1.0, 0.0, 0.0],
        [0.0, -0.025, 0.5],
        [f64::NAN, 0.0, 0.0],
        [f64::INFINITY, 0.0, 0.1],
    ] {
        for s in h64::ik_f1_tip(&p) {
            assert_eq!(s.status, IkStatus::Unreachable, "{p:?}: {s:?}");
            assert_eq!(s.q, [0.0; 3]);
        }
    }
    // a configuration past the spread and outer limits
    let q = [-30.0 * DEG, 20.0 * DEG, 60.0 * DEG];
    let sols = h64::ik_f1_tip(&tip(1, q));
    let hit = sols
        .iter()
        .find(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-12))
        .expect("q among the solutions");
    assert_eq!(hit.status, IkStatus::OutsideLimits);
}

/// Singular targets: on the spread axis (any spread angle) and with the
/// outer link straight in line with the inner (elbow cosine 1): finite
/// solutions that reach the target, flagged `Singular` or, where the
/// Barrett ranges exclude them, `OutsideLimits`.
#[test]
fn singular_targets() {
    // on finger 1's spread axis, 80 mm below the palm in the DH frame
    let p = [0.0, -0.025, -0.08];
    let sols = h64::ik_f1_tip(&p);
    for s in &sols {
        assert!(
            matches!(s.status, IkStatus::Singular | IkStatus::OutsideLimits),
            "{s:?}"
        );
        assert!(dist(tip(1, s.q), p) < 1e-12, "{s:?}");
    }
    // any spread angle reaches it: the middle of the spread range is returned
    assert!(sols.iter().all(|s| (s.q[0] - PI / 2.0).abs() < 1e-15), "{sols:?}");
    // elbow straight: outer angle -Phi3 - gamma3 puts the tip in line with the
    // inner link (outside the 0..45 deg range, so OutsideLimits)
    let gamma3 = (0.0095_f64).atan2(0.05);
    let q = [0.5, 0.7, -50.0 * DEG - gamma3];
    let sols = h64::ik_f1_tip(&tip(1, q));
    let hit = sols
        .iter()
        .find(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6))
        .expect("q");
    assert_eq!(hit.status, IkStatus::OutsideLimits);
}

/// The thesis's worked example of finger 1's inverse kinematics: from its
/// printed forward kinematics at (J41, J11, J12) = (10, 20, 30) deg (rotation
/// entries P21 = 0.037466, P23 = 0.169558, P12 = sin J41 = 0.173648, P34 =
/// 73.5153 mm) its formula `ab = tan^-1(-P23 / P21)`, `a = sin^-1((P34 -
/// A3 P23 / S4 + D3 P21 / S4) / A2)`, `J12 = ab - a - Phi3` comes back as
/// about -150 deg (the thesis prints 152 deg), not 30 deg: `tan^-1` of the
/// quotient loses the quadrant (the true `ab` is 102.46 deg, tan^-1 gives
/// -77.54 deg). With the thesis's own `S_ab = P23 / S4`, `C_ab = -P21 /
/// S4`, `ab = atan2(S_ab, C_ab)` gives 30 deg to the printed digits. The
/// generated IK (position only, `atan2` throughout) recovers the
/// configuration exactly.
#[test]
fn thesis_worked_example_quadrant() {
    let (p12, p21, p23, p34): (f64, f64, f64, f64) = (0.173648, 0.037466, 0.169558, 73.5153);
    let (a2, a3, d3): (f64, f64, f64) = (70.0, 50.0, 9.5);
    let (phi2, phi3) = (2.46 * DEG, 50.0 * DEG);
    let s4 = p12;
    let a = ((p34 - a3 * p23 / s4 + d3 * p21 / s4) / a2).asin();
    // the inner joint is right either way: J11 = a - Phi2 = 20 deg
    assert!(((a - phi2) / DEG - 20.0).abs() < 0.01, "J11 {}", (a - phi2) / DEG);
    let thesis = ((-p23 / p21).atan() - a - phi3) / DEG;
    assert!((thesis + 150.0).abs() < 0.1, "the tan^-1 form gives {thesis} deg");
    assert!((thesis - 30.0).abs() > 100.0);
    let fixed = ((p23 / s4).atan2(-p21 / s4) - a - phi3) / DEG;
    assert!((fixed - 30.0).abs() < 0.01, "the atan2 form gives {fixed} deg");
    // the generated closed form, on the model's own forward kinematics
    let q = [10.0 * DEG, 20.0 * DEG, 30.0 * DEG];
    let sols = h64::ik_f1_tip(&tip(1, q));
    let hit = sols
        .iter()
        .find(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-12));
    assert!(matches!(hit, Some(s) if s.status == IkStatus::Ok), "{sols:?}");
}

/// The general finger over all angles (unlimited spread and outer joints:
/// -3..3 rad; inner -0.15..2.05 rad, inside its limits): IK∘FK recovers q
/// up to 2 pi, FK∘IK reaches the target. Bound 1e-11 rad: without joint
/// limits the samples come within 1e-3 of the elbow's straight and folded
/// configurations, where the elbow angle's conditioning is 1/sin(elbow),
/// up to about 1e3 times the 1e-15 rounding.
#[test]
fn general_finger_round_trips() {
    use generated::finger_3r_offset::f64 as g;
    let mut rng = Rng::new(11);
    let (mut worst_q, mut worst_p, mut n) = (0.0_f64, 0.0_f64, 0);
    let wrap = |d: f64| {
        let d = d.rem_euclid(2.0 * PI);
        d.min(2.0 * PI - d)
    };
    for _ in 0..5000 {
        let q = [rng.range(-3.0, 3.0), rng.range(-0.15, 2.05), rng.range(-3.0, 3.0)];
        let t = g::fk_distal(&q);
        let p = [t[0][3], t[1][3], t[2][3]];
        let sols = g::ik_distal(&p);
        let best = sols
            .iter()
            .filter(|s| s.status != g::IkStatus::Unreachable)
            .map(|s| s.q.iter().zip(&q).map(|(a, b)| wrap(a - b)).fold(0.0, f64::max))
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-11, "q {q:?}: nearest solution off by {best}: {sols:?}");
        worst_q = worst_q.max(best);
        for s in sols.iter().filter(|s| s.status != g::IkStatus::Unreachable) {
            let t = g::fk_distal(&s.q);
            let e = dist([t[0][3], t[1][3], t[2][3]], p);
            assert!(e < 1e-12, "{s:?} misses {p:?} by {e}");
            worst_p = worst_p.max(e);
            n += 1;
        }
    }
    println!("general finger: {n} solutions, worst joint error {worst_q:.2e} rad, worst tip error {worst_p:.2e} m");
}

/// The general finger with its outer link straight in line with the inner
/// one (outer angle 0 in its standard DH rows): both elbow branches give
/// the configuration, flagged `Singular` (no limit excludes it there).
#[test]
fn straight_elbow_is_singular() {
    use generated::finger_3r_offset::f64 as g;
    let q = [0.3, 0.5, 0.0];
    let t = g::fk_distal(&q);
    let sols = g::ik_distal(&[t[0][3], t[1][3], t[2][3]]);
    let near: Vec<_> = sols
        .iter()
        .filter(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7))
        .collect();
    // elbow + and elbow - of the matching spread branch; 1e-7 rad: at a
    // straight elbow the angle is atan2(sqrt(1 - d^2), d) with `1 - d^2` a
    // rounding error (1e-16), i.e. about 1e-8 rad
    assert_eq!(near.len(), 2, "{sols:?}");
    assert!(near.iter().all(|s| s.status == g::IkStatus::Singular), "{near:?}");
}
