//! Closed-form inverse kinematics of a two-joint (planar) finger: Barrett
//! BH8-282 finger 3 (`models/barrett_bh282.toml`, `ik_f3_tip`), which has
//! no spread joint, only its two parallel joints J31 and J32.
//!
//! References: the generated forward kinematics `fk_f3_tip` (a symbolic
//! derivation sharing nothing with the IK's numeric structure analysis and
//! template), and the finger's geometry read off its DH rows: the first
//! axis is the palm's y axis through (-A1, 0, 0), so the plane of motion is
//! y = 0 and the reach is the annulus |L1 - L2| <= hypot(x + A1, z) <= L1 +
//! L2 around that axis, L1 = A2 = 70 mm, L2 = hypot(A3, D3) = hypot(50 mm,
//! 9.5 mm).
//!
//! Bounds: 1e-12 (rad and m) in f64: over the joint ranges the elbow is bent
//! by 60 to 106 deg (J32 + Phi3 + atan(D3 / A3)), so the conditioning is
//! below 2 and the rounding a few 1e-16; random in-plane targets come
//! within 1e-4 of the annulus' rims, where the angle's conditioning is
//! 1/sin(elbow) < 1e3, and are held to FK∘IK 1e-12 m (the tip error is
//! first order in the angle error times sin(elbow)). f32: 2e-4 rad.

use generated::barrett_bh282::{f32 as h32, f64 as h64};
use h64::IkStatus;
use std::f64::consts::PI;
use tests::sampling::Rng;

const DEG: f64 = PI / 180.0;
const A1: f64 = 0.05;
const L1: f64 = 0.07;

fn l2() -> f64 {
    0.05_f64.hypot(0.0095)
}

/// q of the 7-joint model with finger 3's joints (J31, J32) set.
fn q7(q: [f64; 2]) -> [f64; 7] {
    [0.0, 0.0, 0.0, 0.0, 0.0, q[0], q[1]]
}

fn tip(q: [f64; 2]) -> [f64; 3] {
    let t = h64::fk_f3_tip(&q7(q));
    [t[0][3], t[1][3], t[2][3]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

fn max_diff(a: &[f64; 2], b: &[f64; 2]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// IK∘FK over the joint ranges (J31 0..140 deg, J32 0..45 deg): one of the
/// two solutions is q, `Ok`; FK∘IK: both reach the target; the tip is in
/// the plane.
#[test]
fn round_trips_over_the_joint_ranges() {
    let mut rng = Rng::new(303);
    let (mut worst_q, mut worst_p) = (0.0_f64, 0.0_f64);
    for _ in 0..3000 {
        let q = [rng.range(0.0, 140.0 * DEG), rng.range(0.0, 45.0 * DEG)];
        let p = tip(q);
        let r = h64::ik_f3_tip(&p, 1e-9);
        assert!(r.off_plane.abs() < 1e-15, "q {q:?}: off the plane by {}", r.off_plane);
        let best = r
            .solutions
            .iter()
            .map(|s| (s, max_diff(&s.q, &q)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(best.1 < 1e-12, "q {q:?}: nearest {:?} off by {}", best.0, best.1);
        assert_eq!(best.0.status, IkStatus::Ok, "q {q:?}");
        worst_q = worst_q.max(best.1);
        for s in &r.solutions {
            assert_ne!(s.status, IkStatus::Unreachable, "q {q:?}: {s:?}");
            let e = dist(tip(s.q), p);
            assert!(e < 1e-12, "q {q:?}: {s:?} misses by {e} m");
            worst_p = worst_p.max(e);
        }
    }
    println!("planar IK round trips: worst joint error {worst_q:.2e} rad, worst tip error {worst_p:.2e} m");
}

/// FK∘IK at random targets of the whole annulus (not made by FK): both
/// solutions reach the target, whatever their status (most are outside
/// the Barrett joint ranges).
#[test]
fn random_targets_in_the_annulus() {
    let mut rng = Rng::new(77);
    let (lo, hi) = ((L1 - l2()).abs(), L1 + l2());
    let mut worst: f64 = 0.0;
    let mut ok = 0;
    for _ in 0..3000 {
        let r = rng.range(lo + 1e-4, hi - 1e-4);
        let a = rng.angle();
        let p = [-A1 + r * a.cos(), 0.0, r * a.sin()];
        let out = h64::ik_f3_tip(&p, 1e-9);
        for s in &out.solutions {
            assert!(
                matches!(s.status, IkStatus::Ok | IkStatus::OutsideLimits),
                "{p:?}: {s:?}"
            );
            ok += usize::from(s.status == IkStatus::Ok);
            let e = dist(tip(s.q), p);
            assert!(e < 1e-12, "{p:?}: {s:?} misses by {e} m");
            worst = worst.max(e);
        }
        // the two elbow branches are distinct away from the rims
        assert!(max_diff(&out.solutions[0].q, &out.solutions[1].q) > 1e-3, "{out:?}");
    }
    println!("planar IK, random annulus targets: worst tip error {worst:.2e} m, {ok} solutions within the limits");
    assert!(ok > 0);
}

/// Too far, too near, not finite: `Unreachable` with zero angles; off the
/// plane: the projection's solution, `OffPlane` beyond the tolerance.
#[test]
fn unreachable_and_off_plane_targets() {
    let (lo, hi) = ((L1 - l2()).abs(), L1 + l2());
    for r in [hi + 1e-6, hi * 2.0, lo - 1e-6, 0.0] {
        let p = [-A1 + r * 0.6, 0.0, r * 0.8];
        let out = h64::ik_f3_tip(&p, 1e-9);
        for s in &out.solutions {
            assert_eq!(s.status, IkStatus::Unreachable, "r {r}: {s:?}");
            assert_eq!(s.q, [0.0; 2]);
        }
    }
    for p in [
        [f64::NAN, 0.0, 0.0],
        [0.0, f64::INFINITY, 0.1],
        [0.0, 0.0, f64::NEG_INFINITY],
    ] {
        let out = h64::ik_f3_tip(&p, 1e-9);
        assert_eq!(out.off_plane, 0.0, "{p:?}");
        assert!(out
            .solutions
            .iter()
            .all(|s| s.status == IkStatus::Unreachable && s.q == [0.0; 2]));
    }
    // 1 mm off the plane (along +y, the first joint's axis)
    let q = [60.0 * DEG, 20.0 * DEG];
    let p = tip(q);
    let in_plane = h64::ik_f3_tip(&p, 1e-9);
    let off = [p[0], p[1] + 1e-3, p[2]];
    let strict = h64::ik_f3_tip(&off, 1e-4);
    assert!((strict.off_plane - 1e-3).abs() < 1e-15, "{}", strict.off_plane);
    let loose = h64::ik_f3_tip(&off, 2e-3);
    for k in 0..2 {
        assert_eq!(strict.solutions[k].status, IkStatus::OffPlane);
        assert_eq!(loose.solutions[k].status, in_plane.solutions[k].status);
        for s in [&strict.solutions[k], &loose.solutions[k]] {
            assert!(max_diff(&s.q, &in_plane.solutions[k].q) < 1e-15, "{s:?}");
        }
    }
    // a NaN tolerance counts as exceeded
    let nan_tol = h64::ik_f3_tip(&p, f64::NAN);
    assert!(nan_tol.solutions.iter().all(|s| s.status == IkStatus::OffPlane));
    // past the outer joint's limit
    let q = [60.0 * DEG, 60.0 * DEG];
    let out = h64::ik_f3_tip(&tip(q), 1e-9);
    let hit = out.solutions.iter().find(|s| max_diff(&s.q, &q) < 1e-12).expect("q");
    assert_eq!(hit.status, IkStatus::OutsideLimits);
}

/// The stretched finger (outer link in line with the inner one, J32 =
/// -Phi3 - atan(D3 / A3), outside the 0..45 deg range): both elbow branches
/// are finite, coincide and reach the target; a target exactly at full
/// reach also solves.
#[test]
fn stretched_finger_is_finite() {
    let gamma = 0.0095_f64.atan2(0.05);
    let q = [0.7, -50.0 * DEG - gamma];
    let p = tip(q);
    // the tip is at full reach from the first axis
    assert!((p[0] + A1).hypot(p[2]) - (L1 + l2()) > -1e-15);
    let out = h64::ik_f3_tip(&p, 1e-9);
    for s in &out.solutions {
        assert!(s.q.iter().all(|v| v.is_finite()), "{s:?}");
        assert_eq!(s.status, IkStatus::OutsideLimits, "{s:?}");
        // at a straight elbow the bend is atan2(sqrt(1 - d^2), d) with
        // 1 - d^2 a rounding error (1e-16): about 1e-8 rad
        assert!(max_diff(&s.q, &q) < 1e-7, "{s:?} vs {q:?}");
        assert!(dist(tip(s.q), p) < 1e-12, "{s:?}");
    }
}

/// The f32 function against the f64 one: same solutions to f32 rounding.
#[test]
fn f32_agrees_with_f64() {
    let mut rng = Rng::new(5);
    for _ in 0..500 {
        let q = [rng.range(0.0, 140.0 * DEG), rng.range(0.0, 45.0 * DEG)];
        let p = tip(q);
        let a = h64::ik_f3_tip(&p, 1e-9);
        let b = h32::ik_f3_tip(&p.map(|v| v as f32), 1e-4);
        for (x, y) in a.solutions.iter().zip(&b.solutions) {
            assert_ne!(y.status, h32::IkStatus::Unreachable, "{y:?}");
            for (u, v) in x.q.iter().zip(&y.q) {
                // equal up to wrapping by 2 pi
                let d = (u - f64::from(*v)).rem_euclid(2.0 * PI);
                assert!(d.min(2.0 * PI - d) < 2e-4, "{x:?} vs {y:?}");
            }
        }
    }
}
