//! The Barrett hand in motor coordinates, both TorqueSwitch regimes
//! (`models/barrett_bh282_motors.toml`, coupled, and
//! `models/barrett_bh282_motors_broken.toml`, broken away), against the
//! 7-joint model `models/barrett_bh282.toml` (itself checked against the
//! nalgebra references elsewhere) through the coupling Jacobians written
//! out here from the drive's definition, and against each other at the
//! breakaway instant.
//!
//! The mixed file (`models/barrett_bh282_motors_mixed.toml`, each finger's
//! regime a runtime parameter `e_i`) is checked the same way for all eight
//! mixes, with `S` built per finger here.
//!
//! Motor coordinates `m = (m1, m2, m3, m4)` (flexion of fingers 1, 2, 3,
//! spread), joints `q = (J41, J11, J12, J21, J22, J31, J32)`:
//!
//! * coupled: `J41 = m4/Gs`, `Ji1 = mi/G`, `Ji2 = mi/(3G)`;
//! * broken away: `J41 = m4/Gs`, `Ji1 = ji1_break`, `Ji2 = mi/(3G)`.
//!
//! Both maps are affine with constant Jacobians `S_c`, `S_b`, so the
//! motor-side dynamics are `M = S^T D(q) S + diag(J_m)`, `c = S^T c(q, S m')`,
//! `g = S^T G(q)`, `tau = M m'' + c + g + b m'` and the fingertip Jacobians
//! `J_q(q) S`, with `D, c, G, J_q` of the 7-joint model.
//!
//! Bounds: every comparison is entrywise, relative to the largest entry of
//! the reference quantity: `|a - b| <= 1e-12 max|b|`. The two sides are
//! evaluated through different generated expression trees (the 7-joint
//! kernels with the chain rule done here in f64, and the motor-coordinate
//! kernels with the coupling substituted symbolically), so they differ by
//! rounding only: a few hundred f64 operations, ~1e-14 relative. The
//! link part of the motor-side inertia (`~1e-8 kg m^2`, the link inertias
//! divided by `G^2`) is compared without the rotor inertia (`2e-6 kg m^2`),
//! so the bound is relative to the part under test.

// finger and motor indices address several arrays at once (poses, Jacobians,
// columns of S)
#![allow(clippy::needless_range_loop)]

use generated::barrett_bh282::f64 as joint;
use generated::barrett_bh282_motors::f64 as coupled;
use generated::barrett_bh282_motors_broken::f64 as broken;
use generated::barrett_bh282_motors_mixed::f64 as mixed;
use nalgebra::{DMatrix, DVector};
use tests::sampling::Rng;

/// Flexion reduction `G` and spread reduction `Gs` (the models' assumed
/// drive constants), the outer ratio 3, the rotor inertia and viscous
/// friction of every motor.
const G: f64 = 125.0;
const GS: f64 = 125.0;
const N: f64 = 3.0;
const JM: f64 = 2e-6;
const B: f64 = 1e-5;

/// Random states per check.
const SAMPLES: usize = 200;

/// `dq/dm` (7 x 4) of the coupled regime (`coupled = true`) or the broken-away one.
fn s_matrix(coupled: bool) -> DMatrix<f64> {
    let inner = if coupled { 1.0 / G } else { 0.0 };
    let mut s = DMatrix::zeros(7, 4);
    s[(0, 3)] = 1.0 / GS;
    for f in 0..3 {
        s[(1 + 2 * f, f)] = inner;
        s[(2 + 2 * f, f)] = 1.0 / (N * G);
    }
    s
}

/// The joint angles of the coupled regime at motor angles `m`.
fn q_coupled(m: &[f64; 4]) -> [f64; 7] {
    [
        m[3] / GS,
        m[0] / G,
        m[0] / (N * G),
        m[1] / G,
        m[1] / (N * G),
        m[2] / G,
        m[2] / (N * G),
    ]
}

/// The joint angles of the broken-away regime (inner angles `brk`).
fn q_broken(m: &[f64; 4], brk: &[f64; 3]) -> [f64; 7] {
    [
        m[3] / GS,
        brk[0],
        m[0] / (N * G),
        brk[1],
        m[1] / (N * G),
        brk[2],
        m[2] / (N * G),
    ]
}

fn params(brk: &[f64; 3]) -> broken::Params {
    broken::Params {
        j11_break: brk[0],
        j21_break: brk[1],
        j31_break: brk[2],
    }
}

fn mat<const R: usize, const C: usize>(a: [[f64; C]; R]) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |r, c| a[r][c])
}

fn vec<const K: usize>(a: [f64; K]) -> DVector<f64> {
    DVector::from_column_slice(&a)
}

/// Largest entrywise error relative to the largest entry of `reference`.
fn rel(a: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    let scale = reference.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    assert!(scale > 0.0, "reference is zero");
    (a - reference).iter().fold(0.0f64, |s, x| s.max(x.abs())) / scale
}

fn relv(a: &DVector<f64>, reference: &DVector<f64>) -> f64 {
    rel(
        &DMatrix::from_column_slice(a.len(), 1, a.as_slice()),
        &DMatrix::from_column_slice(reference.len(), 1, reference.as_slice()),
    )
}

const BOUND: f64 = 1e-12;

/// Motor angles over the motor ranges (inner joint 0..140 deg, spread
/// 0..180 deg), rates up to a third of the range per second.
fn sample(rng: &mut Rng) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let hi = [
        G * 140f64.to_radians(),
        G * 140f64.to_radians(),
        G * 140f64.to_radians(),
        GS * 180f64.to_radians(),
    ];
    let mut m = [0.0; 4];
    let mut md = [0.0; 4];
    let mut mdd = [0.0; 4];
    for k in 0..4 {
        m[k] = rng.range(0.0, hi[k]);
        md[k] = rng.range(-hi[k] / 3.0, hi[k] / 3.0);
        mdd[k] = rng.range(-hi[k] / 3.0, hi[k] / 3.0);
    }
    (m, md, mdd)
}

/// The motor-side quantities expected from the 7-joint kernels with `S`.
struct Reflected {
    links: DMatrix<f64>,
    c: DVector<f64>,
    g: DVector<f64>,
    tau: DVector<f64>,
    jac: [DMatrix<f64>; 3],
}

fn reflect(q: &[f64; 7], s: &DMatrix<f64>, md: &[f64; 4], mdd: &[f64; 4]) -> Reflected {
    let d = mat(joint::mass_matrix(q));
    let qd: [f64; 7] = (s * vec(*md)).as_slice().try_into().unwrap();
    let links = s.transpose() * &d * s;
    let c = s.transpose() * vec(joint::coriolis_vector(q, &qd));
    let g = s.transpose() * vec(joint::gravity(q));
    let m = &links + DMatrix::identity(4, 4) * JM;
    let tau = &m * vec(*mdd) + &c + &g + vec(*md) * B;
    let jac = [
        mat(joint::jacobian_f1_tip(q)) * s,
        mat(joint::jacobian_f2_tip(q)) * s,
        mat(joint::jacobian_f3_tip(q)) * s,
    ];
    Reflected { links, c, g, tau, jac }
}

/// What a model's kernels give at one state.
struct Kernels {
    m: DMatrix<f64>,
    c: DVector<f64>,
    g: DVector<f64>,
    tau: DVector<f64>,
    fk: [DMatrix<f64>; 3],
    jac: [DMatrix<f64>; 3],
    v: f64,
}

fn coupled_kernels(m: &[f64; 4], md: &[f64; 4], mdd: &[f64; 4]) -> Kernels {
    Kernels {
        m: mat(coupled::mass_matrix(m)),
        c: vec(coupled::coriolis_vector(m, md)),
        g: vec(coupled::gravity(m)),
        tau: vec(coupled::inverse_dynamics(m, md, mdd)),
        fk: [
            mat(coupled::fk_f1_tip(m)),
            mat(coupled::fk_f2_tip(m)),
            mat(coupled::fk_f3_tip(m)),
        ],
        jac: [
            mat(coupled::jacobian_f1_tip(m)),
            mat(coupled::jacobian_f2_tip(m)),
            mat(coupled::jacobian_f3_tip(m)),
        ],
        v: coupled::potential_energy(m),
    }
}

fn broken_kernels(m: &[f64; 4], md: &[f64; 4], mdd: &[f64; 4], brk: &[f64; 3]) -> Kernels {
    let p = params(brk);
    Kernels {
        m: mat(broken::mass_matrix(m, &p)),
        c: vec(broken::coriolis_vector(m, md, &p)),
        g: vec(broken::gravity(m, &p)),
        tau: vec(broken::inverse_dynamics(m, md, mdd, &p)),
        fk: [
            mat(broken::fk_f1_tip(m, &p)),
            mat(broken::fk_f2_tip(m, &p)),
            mat(broken::fk_f3_tip(m, &p)),
        ],
        jac: [
            mat(broken::jacobian_f1_tip(m, &p)),
            mat(broken::jacobian_f2_tip(m, &p)),
            mat(broken::jacobian_f3_tip(m, &p)),
        ],
        v: broken::potential_energy(m, &p),
    }
}

fn fk_joint(q: &[f64; 7]) -> [DMatrix<f64>; 3] {
    [
        mat(joint::fk_f1_tip(q)),
        mat(joint::fk_f2_tip(q)),
        mat(joint::fk_f3_tip(q)),
    ]
}

/// Checks one model's kernels against the reflection of the 7-joint model;
/// returns the worst relative error.
fn check_against_joint_space(k: &Kernels, q: &[f64; 7], s: &DMatrix<f64>, md: &[f64; 4], mdd: &[f64; 4]) -> f64 {
    let r = reflect(q, s, md, mdd);
    let links = &k.m - DMatrix::identity(4, 4) * JM;
    let mut worst = 0.0f64;
    for (what, e) in [
        ("M - diag(J_m) vs S^T D S", rel(&links, &r.links)),
        ("c vs S^T c(q, S m')", relv(&k.c, &r.c)),
        ("g vs S^T G", relv(&k.g, &r.g)),
        ("tau vs M m'' + c + g + b m'", relv(&k.tau, &r.tau)),
    ] {
        assert!(e <= BOUND, "{what}: relative error {e:e} at q = {q:?}");
        worst = worst.max(e);
    }
    // the rotor inertia is on the diagonal, J_m exactly (to rounding of the sum)
    for i in 0..4 {
        let e = (k.m[(i, i)] - r.links[(i, i)] - JM).abs() / JM;
        assert!(e <= BOUND, "rotor inertia on m{}: relative error {e:e}", i + 1);
    }
    let fk = fk_joint(q);
    for f in 0..3 {
        let e = rel(&k.fk[f], &fk[f]);
        assert!(e <= BOUND, "fk of finger {} tip: relative error {e:e}", f + 1);
        let e = rel(&k.jac[f], &r.jac[f]);
        assert!(
            e <= BOUND,
            "Jacobian of finger {} tip vs J_q S: relative error {e:e}",
            f + 1
        );
        worst = worst.max(e);
    }
    worst
}

/// (b) The coupled model is the 7-joint model reflected through `S_c`, and
/// the broken-away one through `S_b`, over the motor ranges.
#[test]
fn motor_coordinates_reflect_the_joint_space_model() {
    let mut rng = Rng::new(0x6d6f_746f_7273_0001);
    let (sc, sb) = (s_matrix(true), s_matrix(false));
    let (mut wc, mut wb) = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let (m, md, mdd) = sample(&mut rng);
        wc = wc.max(check_against_joint_space(
            &coupled_kernels(&m, &md, &mdd),
            &q_coupled(&m),
            &sc,
            &md,
            &mdd,
        ));
        let brk = [
            rng.range(0.0, 140f64.to_radians()),
            rng.range(0.0, 140f64.to_radians()),
            rng.range(0.0, 140f64.to_radians()),
        ];
        wb = wb.max(check_against_joint_space(
            &broken_kernels(&m, &md, &mdd, &brk),
            &q_broken(&m, &brk),
            &sb,
            &md,
            &mdd,
        ));
    }
    println!("worst relative error vs the 7-joint model: coupled {wc:e}, broken away {wb:e} (bound {BOUND:e})");
}

/// (a) At the breakaway instant (inner angles at breakaway = the coupled
/// inner angles `mi/G`), both regimes give the same joint angles (fingertip
/// poses), the same potential energy, and motor-side dynamics that are the
/// reflections of one and the same joint-space `D(q)`, `c`, `G(q)` through
/// their own `S`. The motor-side mass matrix and gravity of the flexion
/// motors change at that instant (the inner link stops following the
/// motor: `S` loses its `1/G` entries); the quantities that do not involve
/// a flexion motor's inner column — the spread motor's inertia `M44`, its
/// gravity `g4`, and its torque with the flexion motors at rest — agree.
#[test]
fn regimes_agree_at_the_breakaway_instant() {
    let mut rng = Rng::new(0x6d6f_746f_7273_0002);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let (m, mut md, mut mdd) = sample(&mut rng);
        let brk = [m[0] / G, m[1] / G, m[2] / G];
        // the joint angles are continuous
        let (qc, qb) = (q_coupled(&m), q_broken(&m, &brk));
        assert_eq!(qc, qb);
        let c = coupled_kernels(&m, &md, &mdd);
        let b = broken_kernels(&m, &md, &mdd, &brk);
        for f in 0..3 {
            let e = rel(&b.fk[f], &c.fk[f]);
            assert!(e <= BOUND, "fingertip {} pose differs at breakaway: {e:e}", f + 1);
            worst = worst.max(e);
        }
        let e = (b.v - c.v).abs() / c.v.abs().max(1e-3);
        assert!(e <= BOUND, "potential energy differs at breakaway: {e:e}");
        // both are reflections of the same joint-space dynamics at this q
        worst = worst.max(check_against_joint_space(&c, &qc, &s_matrix(true), &md, &mdd));
        worst = worst.max(check_against_joint_space(&b, &qb, &s_matrix(false), &md, &mdd));
        // the spread motor's own inertia and gravity agree
        let e = (b.m[(3, 3)] - c.m[(3, 3)]).abs() / c.m[(3, 3)];
        assert!(e <= BOUND, "M44 differs at breakaway: {e:e}");
        let e = (b.g[3] - c.g[3]).abs() / c.g.amax().max(f64::MIN_POSITIVE);
        assert!(e <= BOUND, "g4 differs at breakaway: {e:e}");
        // with the flexion motors at rest, the spread torque agrees
        for k in 0..3 {
            md[k] = 0.0;
            mdd[k] = 0.0;
        }
        let c = coupled_kernels(&m, &md, &mdd);
        let b = broken_kernels(&m, &md, &mdd, &brk);
        let e = (b.tau[3] - c.tau[3]).abs() / c.tau.amax();
        assert!(e <= BOUND, "spread torque differs at breakaway: {e:e}");
        worst = worst.max(e);
    }
    // and the flexion motors' inertia does change: the inner link's share,
    // (D11 + 2 D12 / 3) / G^2 for finger 1, leaves the motor (the check
    // above would not notice a broken model equal to the coupled one)
    let m = [G, 2.0 * G, 0.5 * G, GS];
    let brk = [1.0, 2.0, 0.5];
    let (c, b) = (
        coupled_kernels(&m, &[0.0; 4], &[0.0; 4]),
        broken_kernels(&m, &[0.0; 4], &[0.0; 4], &brk),
    );
    let d = joint::mass_matrix(&q_coupled(&m));
    let share = (d[1][1] + 2.0 * d[1][2] / N) / (G * G);
    let e = ((c.m[(0, 0)] - b.m[(0, 0)]) - share).abs() / share;
    assert!(e <= 1e-9, "inner link share of finger 1's motor inertia: {e:e}");
    println!("worst relative difference of the regimes at breakaway: {worst:e} (bound {BOUND:e})");
}

/// (c) After breakaway, turning a flexion motor turns only its finger's outer
/// joint: the fingertip follows the 7-joint model with that finger's inner
/// joint held and its outer joint at `mi/(3G)`; the other fingertips do not
/// move; the motor's Jacobian column is the outer joint's column over `3G`.
#[test]
fn after_breakaway_a_motor_moves_only_its_outer_joint() {
    let mut rng = Rng::new(0x6d6f_746f_7273_0003);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let (m, _, _) = sample(&mut rng);
        let brk = [m[0] / G, m[1] / G, m[2] / G];
        let p = params(&brk);
        let before = [
            mat(broken::fk_f1_tip(&m, &p)),
            mat(broken::fk_f2_tip(&m, &p)),
            mat(broken::fk_f3_tip(&m, &p)),
        ];
        for f in 0..3 {
            let mut m2 = m;
            m2[f] += rng.range(0.0, 20f64.to_radians()) * G; // up to 20 deg of inner-joint travel
            let after = [
                mat(broken::fk_f1_tip(&m2, &p)),
                mat(broken::fk_f2_tip(&m2, &p)),
                mat(broken::fk_f3_tip(&m2, &p)),
            ];
            // the reference: inner joints held, outer joint of finger f at m2[f]/(3G)
            let mut q = q_coupled(&m);
            q[2 + 2 * f] = m2[f] / (N * G);
            let reference = fk_joint(&q);
            for g in 0..3 {
                let e = rel(&after[g], &reference[g]);
                assert!(e <= BOUND, "finger {} tip after moving motor {}: {e:e}", g + 1, f + 1);
                worst = worst.max(e);
                if g != f {
                    assert_eq!(after[g], before[g], "motor {} moved finger {}", f + 1, g + 1);
                }
            }
            // the tip moved (the motor did something) by the outer joint's rotation
            assert!(
                rel(&after[f], &before[f]) > 1e-6,
                "motor {} did not move its fingertip",
                f + 1
            );
        }
        // Jacobian columns of the flexion motors: the outer joint's column / (3G)
        let q = q_broken(&m, &brk);
        let jq = [
            mat(joint::jacobian_f1_tip(&q)),
            mat(joint::jacobian_f2_tip(&q)),
            mat(joint::jacobian_f3_tip(&q)),
        ];
        let jm = [
            mat(broken::jacobian_f1_tip(&m, &p)),
            mat(broken::jacobian_f2_tip(&m, &p)),
            mat(broken::jacobian_f3_tip(&m, &p)),
        ];
        for f in 0..3 {
            let expected = jq[f].column(2 + 2 * f) / (N * G);
            let got = jm[f].column(f).into_owned();
            let e = relv(&got, &expected.into_owned());
            assert!(e <= BOUND, "finger {} flexion column: {e:e}", f + 1);
        }
    }
    println!("worst relative error of the broken-away fingertips: {worst:e} (bound {BOUND:e})");
}

/// `dq/dm` with finger `f` engaged when `engaged[f]`.
fn s_mixed(engaged: [bool; 3]) -> DMatrix<f64> {
    let mut s = s_matrix(false);
    for f in 0..3 {
        if engaged[f] {
            s[(1 + 2 * f, f)] = 1.0 / G;
        }
    }
    s
}

fn mixed_kernels(m: &[f64; 4], md: &[f64; 4], mdd: &[f64; 4], brk: &[f64; 3], engaged: [bool; 3]) -> Kernels {
    let e = engaged.map(|x| if x { 1.0 } else { 0.0 });
    let p = mixed::Params {
        j11_break: brk[0],
        j21_break: brk[1],
        j31_break: brk[2],
        e1: e[0],
        e2: e[1],
        e3: e[2],
    };
    Kernels {
        m: mat(mixed::mass_matrix(m, &p)),
        c: vec(mixed::coriolis_vector(m, md, &p)),
        g: vec(mixed::gravity(m, &p)),
        tau: vec(mixed::inverse_dynamics(m, md, mdd, &p)),
        fk: [
            mat(mixed::fk_f1_tip(m, &p)),
            mat(mixed::fk_f2_tip(m, &p)),
            mat(mixed::fk_f3_tip(m, &p)),
        ],
        jac: [
            mat(mixed::jacobian_f1_tip(m, &p)),
            mat(mixed::jacobian_f2_tip(m, &p)),
            mat(mixed::jacobian_f3_tip(m, &p)),
        ],
        v: mixed::potential_energy(m, &p),
    }
}

/// (d) Every mix of engaged and broken-away fingers: the mixed file's
/// kernels are the 7-joint model reflected through that mix's `S` (finger
/// `i`'s inner joint at `mi/G` when engaged, at its breakaway angle
/// otherwise); with every finger engaged, or every finger broken away, they
/// equal the single-regime files' kernels (to the same bound: the same
/// quantities through differently built expression trees).
#[test]
fn each_mix_of_regimes_reflects_the_joint_space_model() {
    let mut rng = Rng::new(0x6d6f_746f_7273_0004);
    let mut worst = 0.0f64;
    for mix in 0..8u32 {
        let engaged = [mix & 1 != 0, mix & 2 != 0, mix & 4 != 0];
        let s = s_mixed(engaged);
        for _ in 0..SAMPLES / 8 {
            let (m, md, mdd) = sample(&mut rng);
            let brk = [
                rng.range(0.0, 140f64.to_radians()),
                rng.range(0.0, 140f64.to_radians()),
                rng.range(0.0, 140f64.to_radians()),
            ];
            let mut q = q_broken(&m, &brk);
            for f in 0..3 {
                if engaged[f] {
                    q[1 + 2 * f] = m[f] / G;
                }
            }
            let k = mixed_kernels(&m, &md, &mdd, &brk, engaged);
            worst = worst.max(check_against_joint_space(&k, &q, &s, &md, &mdd));
            let single = match mix {
                7 => Some(coupled_kernels(&m, &md, &mdd)),
                0 => Some(broken_kernels(&m, &md, &mdd, &brk)),
                _ => None,
            };
            if let Some(o) = single {
                for (what, e) in [
                    ("M", rel(&k.m, &o.m)),
                    ("c", relv(&k.c, &o.c)),
                    ("g", relv(&k.g, &o.g)),
                    ("tau", relv(&k.tau, &o.tau)),
                ] {
                    assert!(
                        e <= BOUND,
                        "mix {engaged:?}, {what} against the single-regime file: {e:e}"
                    );
                }
                assert!((k.v - o.v).abs() <= BOUND * o.v.abs().max(1.0), "potential energy");
            }
        }
    }
    println!(
        "worst relative error of the mixed file vs the 7-joint model over the 8 mixes: {worst:e} (bound {BOUND:e})"
    );
}
