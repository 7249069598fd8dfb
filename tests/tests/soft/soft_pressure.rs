//! Pneumatic soft finger (`models/soft_pneumatic_finger.toml`: two
//! delta-parametrised PCC sections, `d = 1`, one chamber each, no
//! elongation, gravity along -x) against independent references
//! (`tests/src/soft_actuation.rs`, `tests/src/soft.rs`):
//!
//! * the planar Euler-Bernoulli posture (RK4 of its ODE, and its closed
//!   forms with the second section's `- sin theta_1`);
//! * the energy balance: elastic energy `1/2 EI kappa^2 l`, pressure work
//!   `sum P A l_k` with the chamber lengths measured along their paths,
//!   gravity of each section's mass lumped as the model says (the file
//!   now asks for `{ distributed = 2 }`: two Gauss-Legendre point masses per
//!   arc, nodes computed by the reference's own `gauss_legendre`);
//! * f32 against f64.
//!
//! Physical sign, derived and not taken from the generated code: the
//! chamber sits on the +x side of the backbone (the inextensible layer), so
//! pressure lengthens the +x side and the finger bends towards -x. In the
//! bending plane (`X` along the base tangent, `Y` towards the bend) our
//! `z = X`, our `x = -Y` (for a chamber at angle `beta`, `(x, y) = -Y (cos beta, sin beta)`).

use generated::soft_pneumatic_finger as pf;
use model_dsl::{Model, Transform};
use nalgebra::{DMatrix, DVector, Matrix4};
use tests::sampling::{sample_q, Rng};
use tests::soft::*;
use tests::soft_actuation::*;

fn model() -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/soft_pneumatic_finger.toml");
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn arr<const N: usize>(q: &DVector<f64>) -> [f64; N] {
    core::array::from_fn(|i| q[i])
}

fn vecn<const N: usize>(a: [f64; N]) -> DVector<f64> {
    DVector::from_column_slice(&a)
}

fn inf(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Per section, from the model IR: `(E I, L, [(beta, r, A)])`.
struct Section {
    ei: f64,
    l: f64,
    chambers: Vec<ChamberRef>,
}

fn sections(m: &Model) -> Vec<Section> {
    let ch = chambers(m);
    soft_segments(m)
        .into_iter()
        .map(|(f, seg)| Section {
            ei: bending_stiffness(m, seg).expect("E I"),
            l: seg.length.eval_const(m),
            chambers: ch.iter().copied().filter(|c| c.frame == f).collect(),
        })
        .collect()
}

/// The reference equilibrium `[dx, dy]` of a section without gravity,
/// from the Euler-Bernoulli moment balance `EI b = -sum P A r (cos beta, sin beta)`
/// (each chamber's end-wall force `P A` at distance `r` from the neutral axis)
/// and `d = 1`: `[dx, dy] = L b`.
fn reference_config(sec: &Section, pressures: &[f64]) -> [f64; 2] {
    let (mut mx, mut my) = (0.0, 0.0);
    for (c, p) in sec.chambers.iter().zip(pressures) {
        mx += p * c.area * c.r * c.beta.cos();
        my += p * c.area * c.r * c.beta.sin();
    }
    [-sec.l * mx / sec.ei, -sec.l * my / sec.ei]
}

/// The generated equilibrium of both sections, as one `q`.
fn generated_config(p: [f64; 2]) -> [f64; 4] {
    let a = pf::f64::pressure_config_sec1(&[p[0]]);
    let b = pf::f64::pressure_config_sec2(&[p[1]]);
    [a[0], a[1], b[0], b[1]]
}

/// Pressure pairs `(P1, P2)` (Pa) of the posture and equilibrium tests.
const PRESSURES: [[f64; 2]; 9] = [
    [0.0, 0.0],
    [1e3, 1e3],
    [1e4, 1e4],
    [5e4, 5e4],
    [5e4, 1e4],
    [1e3, 5e4],
    [5e4, 0.0],
    [0.0, 5e4],
    [-2e4, 3e4],
];

/// RK4 steps per section: the local error of RK4 on `X' = cos(theta_0 + c s)`
/// is `~ h^5 c^4 / 2880`, so over `L` the global error is
/// `~ L h^4 c^4 / 2880`; with `h = L / 4000` and `c L <= 1.4` that is
/// below 1e-20 m, far under the rounding of the 4000-term sums (~1e-17 m).
const RK4_STEPS: usize = 4000;

/// The planar Euler-Bernoulli posture against the generated backbone. The
/// moment `M_i = Psi_i P_i` with `Psi = A r` (the model's chamber data;
/// `model_values_match_the_finger_geometry` ties them to the commonly
/// written `a^2 (a/2 + (t + e) r_s)/r_s`) over the model's `E I`; each section
/// loaded only by its own chamber. Compared at `s = 0, L/4, ..., L` of each
/// section. Tolerance 1e-15 m on positions of order 0.1 m: the reference
/// (RK4 error < 1e-20 m, rounding of its sums ~1e-17 m) and the closed form
/// (a few ulp) are far more accurate than that; the generated kernel's
/// rounding is a few ulp of 0.1 m (1.4e-17 m) per operation over ~100
/// operations. The pressure configuration itself: 1e-15 relative (one product).
#[test]
fn planar_posture_matches_euler_bernoulli() {
    let m = model();
    let secs = sections(&m);
    assert_eq!(secs.len(), 2);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for p in PRESSURES {
        let q = generated_config(p);
        for (i, sec) in secs.iter().enumerate() {
            let want = reference_config(sec, &p[i..=i]);
            for k in 0..2 {
                let got = q[2 * i + k];
                assert!(
                    (got - want[k]).abs() <= 1e-15 * want[k].abs(),
                    "P = {p:?}: section {} config {k}: {got} vs {want:?}",
                    i + 1
                );
                worst.0 = worst.0.max((got - want[k]).abs() / want[k].abs().max(1e-300));
            }
        }
        // both chambers at beta = 0: planar, bending towards -x
        assert!(secs.iter().all(|s| s.chambers.len() == 1 && s.chambers[0].beta == 0.0));
        let eb: Vec<EbSection> = secs
            .iter()
            .zip(p)
            .map(|(s, pi)| EbSection {
                m_over_ei: pi * s.chambers[0].area * s.chambers[0].r / s.ei,
                l: s.l,
            })
            .collect();
        let mut start = 0.0;
        for (i, sec) in secs.iter().enumerate() {
            for j in 0..=4 {
                let s_loc = sec.l * j as f64 / 4.0;
                let got = if i == 0 {
                    pf::f64::shape_sec1(&q, &[s_loc])
                } else {
                    pf::f64::shape_sec2(&q, &[s_loc])
                };
                let (x, y, _) = planar_eb_rk4(&eb, start + s_loc, RK4_STEPS);
                let want = [-y, 0.0, x];
                for k in 0..3 {
                    let e = (got[k] - want[k]).abs();
                    worst.1 = worst.1.max(e);
                    assert!(
                        e <= 1e-15,
                        "P = {p:?}, section {} s = {s_loc}: {got:?} vs RK4 {want:?}",
                        i + 1
                    );
                }
                let (xc, yc, _) = planar_eb_closed_form(&eb, start + s_loc);
                for (k, w) in [-yc, 0.0, xc].iter().enumerate() {
                    let e = (got[k] - w).abs();
                    worst.2 = worst.2.max(e);
                    assert!(
                        e <= 1e-15,
                        "P = {p:?}, section {} s = {s_loc}: {got:?} vs closed form",
                        i + 1
                    );
                }
            }
            start += sec.l;
        }
    }
    eprintln!(
        "planar posture: config rel {:.2e}, vs RK4 {:.2e} m, vs closed form {:.2e} m (bound 1e-15)",
        worst.0, worst.1, worst.2
    );
}

/// Two easy mistakes, shown to matter at 50 kPa (by more than 1 mm, far
/// above the 1e-15 m agreement above): a second-section `X` without
/// `- sin theta_1`, and a section-1 moment `M_1 + M_2` (a closed chamber's
/// pressure is self-equilibrated and does not load the sections below it).
#[test]
fn common_mistakes_would_be_visible() {
    let m = model();
    let secs = sections(&m);
    let p = [5e4, 5e4];
    let q = generated_config(p);
    let c: Vec<f64> = secs
        .iter()
        .zip(p)
        .map(|(s, pi)| pi * s.chambers[0].area * s.chambers[0].r / s.ei)
        .collect();
    let (l1, l2) = (secs[0].l, secs[1].l);
    let th1 = c[0] * l1;
    let tip = pf::f64::shape_sec2(&q, &[l2]);
    let x1 = th1.sin() / c[0];
    let wrong_x2 = (c[1] * l2 + th1).sin() / c[1] + x1; // no "- sin theta_1"
    assert!((tip[2] - wrong_x2).abs() > 1e-3, "{} vs {wrong_x2}", tip[2]);
    // summed moments: section 1 would bend by (M1 + M2) L1 / EI1
    let summed = -(c[0] + p[1] * secs[1].chambers[0].area * secs[1].chambers[0].r / secs[0].ei) * l1;
    assert!((q[0] - summed).abs() > 0.1 * q[0].abs(), "{} vs {summed}", q[0]);
}

/// The model file's chamber, stiffness and mass data against the finger's
/// geometry (m): `Psi = a^2 (a/2 + (t + e) r_s)/r_s` with `a = sqrt(b h)`,
/// `r_s = sqrt(b/h)` must equal `A r` (1e-12 relative: exact decimal data),
/// with `A = b h` and `r = h/2 + t + e`, the chamber's height above the
/// neutral (inextensible bottom) layer; `I` is the second moment about that
/// same layer, `B H^3/3 - b ((t+e+h)^3 - (t+e)^3)/3`, derived here (not a
/// parallel-axis `I + S d^2` about `d = (h + t)/2`, which is about another
/// line), printed to 0.01 mm^4 (rounding at most 3.4e-3 mm^4 here, below
/// 1e-7 relative); `E = 0.36 MPa`; masses `rho S L` (`S = B H - b h`)
/// printed to 0.01 g (5.4e-4 relative covers half of it).
#[test]
fn model_values_match_the_finger_geometry() {
    let m = model();
    let secs = sections(&m);
    let (t, rho, e_mod) = (3e-3, 1140.0, 0.36e6);
    // (L, e, h, B, H); H2 = 25 mm, the least height that holds the chamber
    // (t + e + h + e = 25 mm; 20 mm cannot)
    let geo: [(f64, f64, f64, f64, f64); 2] =
        [(63e-3, 3e-3, 17e-3, 40e-3, 30e-3), (56e-3, 2.5e-3, 17e-3, 20e-3, 25e-3)];
    let segs = soft_segments(&m);
    for (i, &(l, e, h, bb, hh)) in geo.iter().enumerate() {
        let b = bb - 2.0 * e;
        let a = (b * h).sqrt();
        let rs = (b / h).sqrt();
        let psi = a * a * (0.5 * a + (t + e) * rs) / rs;
        let c = secs[i].chambers[0];
        assert!(
            (c.area * c.r - psi).abs() <= 1e-12 * psi,
            "section {}: {} vs {psi}",
            i + 1,
            c.area * c.r
        );
        // the chamber's end wall b x h, its centroid h/2 + t + e above the
        // neutral axis (the inextensible bottom layer)
        assert!((c.area - b * h).abs() <= 1e-15 && (c.r - (h / 2.0 + t + e)).abs() <= 1e-15);
        // second moment about that same axis: the outer rectangle minus the
        // chamber from t + e to t + e + h (int y^2 dA)
        let (y0, y1) = (t + e, t + e + h);
        let inertia = bb * hh.powi(3) / 3.0 - b * (y1.powi(3) - y0.powi(3)) / 3.0;
        assert!(
            (secs[i].ei - e_mod * inertia).abs() <= 1e-7 * e_mod * inertia,
            "section {} EI {} vs {}",
            i + 1,
            secs[i].ei,
            e_mod * inertia
        );
        let s = bb * hh - b * h;
        assert!((secs[i].l - l).abs() <= 1e-15);
        let mass = segs[i].1.mass.as_ref().unwrap().eval_const(&m);
        assert!(
            (mass - rho * s * l).abs() <= 5.4e-4 * mass,
            "section {} mass {mass}",
            i + 1
        );
    }
}

/// Zero pressure gives the straight finger exactly (`dx = dy = 0`, backbone
/// on the z axis); a tiny pressure (1e-6 Pa, curvatures ~1e-13 1/m) gives
/// finite values that continue the linear response: the lateral deflection
/// agrees with the reference to 1e-13 relative (the small-curvature branch of
/// the kernels is a truncated series accurate to a few ulp, so the deflection,
/// a product of `q` and such series, is too; the reference `-int sin theta`
/// is accurate relatively), the axial position to 1e-16 m.
#[test]
fn zero_and_tiny_pressures() {
    let m = model();
    let secs = sections(&m);
    let q0 = generated_config([0.0, 0.0]);
    assert!(q0.iter().all(|&v| v == 0.0), "{q0:?}");
    for j in 0..=8 {
        let s = secs[0].l * j as f64 / 8.0;
        assert_eq!(pf::f64::shape_sec1(&q0, &[s]), [0.0, 0.0, s]);
        let s2 = secs[1].l * j as f64 / 8.0;
        let p = pf::f64::shape_sec2(&q0, &[s2]);
        assert_eq!([p[0], p[1]], [0.0, 0.0]);
        // `L1 + s2` rounded once or twice: 2 ulp of 0.12 m
        assert!((p[2] - (secs[0].l + s2)).abs() <= f64::EPSILON * 0.12, "{p:?}");
    }
    let t = pf::f64::fk_sec2(&q0);
    let mut want = Matrix4::identity();
    want[(2, 3)] = secs[0].l + secs[1].l;
    assert!((Matrix4::from_fn(|r, c| t[r][c]) - want).abs().max() <= 1e-17);
    let mut worst = 0.0f64;
    for p in [[1e-6, 1e-6], [1e-6, 0.0], [0.0, -1e-6], [1e-3, 2e-6]] {
        let q = generated_config(p);
        assert!(q.iter().all(|v| v.is_finite()));
        let eb: Vec<EbSection> = secs
            .iter()
            .zip(p)
            .map(|(s, pi)| EbSection {
                m_over_ei: pi * s.chambers[0].area * s.chambers[0].r / s.ei,
                l: s.l,
            })
            .collect();
        let mut start = 0.0;
        for (i, sec) in secs.iter().enumerate() {
            for j in 1..=4 {
                let s_loc = sec.l * j as f64 / 4.0;
                let got = if i == 0 {
                    pf::f64::shape_sec1(&q, &[s_loc])
                } else {
                    pf::f64::shape_sec2(&q, &[s_loc])
                };
                assert!(got.iter().all(|v| v.is_finite()));
                let (x, y, _) = planar_eb_rk4(&eb, start + s_loc, RK4_STEPS);
                if y != 0.0 {
                    let rel = (got[0] + y).abs() / y.abs();
                    worst = worst.max(rel);
                    assert!(rel <= 1e-13, "P = {p:?}: x {} vs {}", got[0], -y);
                } else {
                    assert_eq!(got[0], 0.0);
                }
                assert_eq!(got[1], 0.0);
                assert!((got[2] - x).abs() <= 1e-16, "P = {p:?}: z {} vs {x}", got[2]);
            }
            start += sec.l;
        }
    }
    eprintln!("tiny pressures: lateral deflection rel error {worst:.2e} (bound 1e-13)");
}

/// Generated FK, backbone and tip Jacobian against the reference kinematics
/// (`fk_soft`, `arc_reference`, central differences with h = 1e-6) at
/// random states and at the pressure configurations. Positions 1e-15 m,
/// rotations 1e-15 (a few ulp of the ~100-operation kernels); Jacobian 1e-8
/// relative to max |J| (FD rounding 1e-17 / 1e-6 = 1e-11 m, truncation
/// `h^2 |p'''| / 6 ~ 1e-14`).
#[test]
fn kinematics_match_reference() {
    let m = model();
    let mut rng = Rng(0x9e0);
    let f1 = m.frame_by_name("sec1").unwrap();
    let f2 = m.frame_by_name("sec2").unwrap();
    let Transform::Soft(seg2) = &m.frames[f2.0].transform else {
        panic!()
    };
    let mut qs: Vec<DVector<f64>> = PRESSURES.iter().map(|p| vecn(generated_config(*p))).collect();
    qs.extend((0..30).map(|_| sample_q(&m, &mut rng)));
    let (mut e_fk, mut e_j) = (0.0f64, 0.0f64);
    for q in &qs {
        let a = arr::<4>(q);
        for (f, t) in [(f1, pf::f64::fk_sec1(&a)), (f2, pf::f64::fk_sec2(&a))] {
            let want = fk_soft(&m, q, f).unwrap();
            let e = (Matrix4::from_fn(|r, c| t[r][c]) - want).abs().max();
            e_fk = e_fk.max(e);
            assert!(e <= 1e-15, "fk {f:?} at {q}: {e:e}");
        }
        let q_full = tests::full_joint_values(&m, q).unwrap();
        let (k, phi, _) = configuration(&m, seg2, &q_full);
        let base = fk_soft(&m, q, f1).unwrap();
        let l2 = seg2.length.eval_const(&m);
        for j in 0..=4 {
            let s = l2 * j as f64 / 4.0;
            let p = base * arc_reference(k, phi, s, seg2.end_frame);
            let got = pf::f64::shape_sec2(&a, &[s]);
            for i in 0..3 {
                assert!((got[i] - p[(i, 3)]).abs() <= 1e-15, "shape at {q}, s = {s}");
            }
        }
        let jg = pf::f64::jacobian_sec2(&a);
        let jg = DMatrix::from_fn(6, 4, |r, c| jg[r][c]);
        let jr = fd_jacobian_soft(&m, q, f2, 1e-6);
        let e = (&jg - &jr).abs().max() / jr.abs().max();
        e_j = e_j.max(e);
        assert!(e <= 1e-8, "jacobian at {q}: {e:e}\n{jg}\n{jr}");
    }
    eprintln!("kinematics: fk {e_fk:.2e} (bound 1e-15), jacobian rel {e_j:.2e} (bound 1e-8)");
}

/// FD step for gradients of the gravity energy: `V_g ~ 0.03 J` with
/// rounding ~1e-18 J (a few point masses, no long sums) gives noise
/// ~1e-18 / 1e-5 = 1e-13 N m; truncation `h^2 |V'''| / 6 ~ 1e-12`.
const H_GRAV: f64 = 1e-5;

/// FD step for gradients involving the measured pressure work: the chamber
/// lengths carry ~1e-17 m rounding (compensated sums of 3000 chords) times
/// `P A <= 29 N`, so noise ~3e-16 J / 2e-4 ~ 1e-12 N m; the work is linear
/// in `q` (up to the O(m^-4) polyline residue), so truncation is negligible.
const H_WORK: f64 = 1e-4;

/// The equilibrium `q*` of `pressure_config` (no gravity): the generated
/// `gravity(q*)` (gravity plus elastic gradient) minus the independent pure
/// gravity gradient (FD of `gravity_energy`) equals `pressure_forces(q*, P)`,
/// and the independent total energy `elastic - W` is stationary at `q*`
/// (FD of the measured work). Tolerance 1e-9 of the scale
/// `max(|pressure_forces|, |gravity|, 1e-6 N m)` for both (FD noise above:
/// 1e-12 N m against scales of 1e-3 to 0.4 N m). And the generated
/// `potential_energy` equals `gravity_energy + elastic_energy` to 1e-15
/// relative (plus 1e-18 J).
#[test]
fn equilibrium_balances_elastic_and_pressure_forces() {
    let m = model();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for p in PRESSURES {
        let qs = vecn(generated_config(p));
        let g = vecn(pf::f64::gravity(&arr(&qs)));
        let gg = tests::finite_diff::fd_gradient(&qs, H_GRAV, |q| Ok(gravity_energy(&m, q))).unwrap();
        let tau = vecn(pf::f64::pressure_forces(&arr(&qs), &p));
        let scale = inf(&tau).max(inf(&g)).max(1e-6);
        let e = inf(&(&g - &gg - &tau)) / scale;
        worst.0 = worst.0.max(e);
        assert!(e <= 1e-9, "P = {p:?}: G - G_grav = {} vs tau_p = {tau}", &g - &gg);
        let total = |q: &DVector<f64>| Ok(elastic_energy(&m, q) - pressure_work(&m, q, &p));
        let grad = tests::finite_diff::fd_gradient(&qs, H_WORK, total).unwrap();
        let e = inf(&grad) / scale;
        worst.1 = worst.1.max(e);
        assert!(e <= 1e-9, "P = {p:?}: grad(V_el - W) at q* = {grad}");
    }
    let mut rng = Rng(0xe4e);
    for i in 0..30 {
        let q = if i == 0 {
            DVector::zeros(4)
        } else {
            sample_q(&m, &mut rng)
        };
        let v = pf::f64::potential_energy(&arr(&q));
        let want = gravity_energy(&m, &q) + elastic_energy(&m, &q);
        let e = (v - want).abs() / want.abs().max(1e-3);
        worst.2 = worst.2.max(e);
        assert!(
            (v - want).abs() <= 1e-15 * want.abs() + 1e-18,
            "V at {q}: {v} vs {want}"
        );
    }
    eprintln!(
        "equilibrium: G - G_grav - tau {:.2e}, grad(V_el - W) {:.2e} (bounds 1e-9 of scale); V rel {:.2e} (bound 1e-15)",
        worst.0, worst.1, worst.2
    );
}

/// With gravity, the static equilibrium `gravity(q) = pressure_forces(q, P)`
/// (solved by Newton's method on the generated kernels, FD Jacobian, from
/// `pressure_config`) is a stationary point of the independent total
/// potential `V_g + V_el - W`: its FD gradient there (steps [`H_GRAV`] for
/// `V_g + V_el`, [`H_WORK`] for `W`) is below 1e-9 of the balanced forces'
/// scale `max(|tau_p|, |dV_g/dq|)` (FD noise ~1e-12 N m against scales of
/// 5e-3 to 0.4 N m). The finger sags towards -x
/// compared with the gravity-free posture (gravity along -x).
#[test]
fn equilibrium_with_gravity_is_stationary_for_the_reference_energy() {
    let m = model();
    let mut worst = 0.0f64;
    for p in [[1e4, 1e4], [5e4, 1e4], [-2e4, 3e4], [0.0, 0.0]] {
        let mut q = vecn(generated_config(p));
        let q_free = q.clone();
        let resid = |q: &DVector<f64>| vecn(pf::f64::gravity(&arr(q))) - vecn(pf::f64::pressure_forces(&arr(q), &p));
        for _ in 0..30 {
            let r = resid(&q);
            let jac = tests::finite_diff::fd_jacobian(&q, 1e-7, |q| Ok(resid(q))).unwrap();
            let dq = jac.lu().solve(&r).unwrap();
            q -= &dq;
            if inf(&dq) < 1e-14 {
                break;
            }
        }
        assert!(inf(&resid(&q)) < 1e-13, "Newton did not converge at P = {p:?}");
        let fd =
            |h: f64, f: &dyn Fn(&DVector<f64>) -> f64| tests::finite_diff::fd_gradient(&q, h, |q| Ok(f(q))).unwrap();
        // gravity and elastic parts with the gravity step, the measured work with its own
        let grad_g = fd(H_GRAV, &|q| gravity_energy(&m, q));
        let grad = &grad_g + fd(H_GRAV, &|q| elastic_energy(&m, q)) - fd(H_WORK, &|q| pressure_work(&m, q, &p));
        // the forces that balance: gravity's (never zero here) and the pressure's
        let scale = inf(&vecn(pf::f64::pressure_forces(&arr(&q), &p))).max(inf(&grad_g));
        let e = inf(&grad) / scale;
        worst = worst.max(e);
        assert!(e <= 1e-9, "P = {p:?}: grad V_total = {grad} at {q}");
        let tip = pf::f64::shape_sec2(&arr(&q), &[0.056]);
        let tip_free = pf::f64::shape_sec2(&arr(&q_free), &[0.056]);
        assert!(
            tip[0] < tip_free[0],
            "gravity along -x must lower the tip: {tip:?} vs {tip_free:?}"
        );
    }
    eprintln!("equilibrium with gravity: grad V_total {worst:.2e} of scale (bound 1e-9)");
}

/// `pressure_forces(q, P)` against central differences (step [`H_WORK`]) of
/// the measured pressure work, at random states and pressures
/// (-50..100 kPa), at `q = 0` and at `q = 1e-8`. Tolerance 1e-9 relative to
/// `max |tau|` (FD noise ~1e-12 N m against |tau| ~ 0.01 to 0.8 N m).
#[test]
fn pressure_forces_are_the_work_gradient() {
    let m = model();
    let mut rng = Rng(0x9a5);
    let mut worst = 0.0f64;
    for i in 0..25 {
        let q = match i {
            0 => DVector::zeros(4),
            1 => DVector::from_element(4, 1e-8),
            2 => DVector::from_vec(vec![1e-8, -1e-8, 0.0, 1e-8]),
            _ => sample_q(&m, &mut rng),
        };
        let p = [rng.range(-5e4, 1e5), rng.range(-5e4, 1e5)];
        let tau = vecn(pf::f64::pressure_forces(&arr(&q), &p));
        let want = tests::finite_diff::fd_gradient(&q, H_WORK, |q| Ok(pressure_work(&m, q, &p))).unwrap();
        let e = inf(&(&tau - &want)) / inf(&want);
        worst = worst.max(e);
        assert!(e <= 1e-9, "at q = {q}, P = {p:?}: {tau} vs {want}");
    }
    eprintln!("pressure forces vs dW/dq: rel {worst:.2e} (bound 1e-9)");
}

/// f32 kernels against the f64 kernels evaluated at the same (f32-rounded)
/// inputs, relative to the largest entry of each output: 2e-6, i.e. ~17
/// f32 unit roundoffs (6e-8), for kernels of up to ~100 operations with no
/// catastrophic cancellation at these states (measured maxima are reported).
#[test]
fn f32_agrees_with_f64() {
    let m = model();
    let mut rng = Rng(0xf32);
    let mut worst = 0.0f64;
    let mut check = |name: &str, a: &[f32], b: &[f64]| {
        let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let e = a
            .iter()
            .zip(b)
            .map(|(x, y)| (*x as f64 - y).abs())
            .fold(0.0f64, f64::max)
            / scale.max(1e-30);
        worst = worst.max(e);
        assert!(e <= 2e-6, "{name}: {a:?} vs {b:?} ({e:e})");
    };
    for i in 0..40 {
        let p32 = [rng.range(-5e4, 1e5) as f32, rng.range(-5e4, 1e5) as f32];
        let p64 = [p32[0] as f64, p32[1] as f64];
        check(
            "pressure_config_sec1",
            &pf::f32::pressure_config_sec1(&[p32[0]]),
            &pf::f64::pressure_config_sec1(&[p64[0]]),
        );
        check(
            "pressure_config_sec2",
            &pf::f32::pressure_config_sec2(&[p32[1]]),
            &pf::f64::pressure_config_sec2(&[p64[1]]),
        );
        let q32: [f32; 4] = if let Some(p) = PRESSURES.get(i) {
            let c = generated_config(*p);
            core::array::from_fn(|k| c[k] as f32)
        } else {
            let q = sample_q(&m, &mut rng);
            core::array::from_fn(|k| q[k] as f32)
        };
        let q64: [f64; 4] = core::array::from_fn(|k| q32[k] as f64);
        check(
            "pressure_forces",
            &pf::f32::pressure_forces(&q32, &p32),
            &pf::f64::pressure_forces(&q64, &p64),
        );
        check("gravity", &pf::f32::gravity(&q32), &pf::f64::gravity(&q64));
        check(
            "potential_energy",
            &[pf::f32::potential_energy(&q32)],
            &[pf::f64::potential_energy(&q64)],
        );
        for s in [0.0f32, 0.02, 0.056] {
            check(
                "shape_sec2",
                &pf::f32::shape_sec2(&q32, &[s]),
                &pf::f64::shape_sec2(&q64, &[s as f64]),
            );
        }
        check(
            "shape_sec1",
            &pf::f32::shape_sec1(&q32, &[0.063]),
            &pf::f64::shape_sec1(&q64, &[0.063f32 as f64]),
        );
        let (a, b) = (pf::f32::fk_sec2(&q32), pf::f64::fk_sec2(&q64));
        check("fk_sec2", a.as_flattened(), b.as_flattened());
    }
    eprintln!("f32 vs f64: max rel {worst:.2e} (bound 2e-6)");
}

/// The elongation branch and the `kappa_phi_l` branch of `pressure_config`
/// (the finger has neither): a `kappa_phi_l` segment with `arc_length` and a
/// `delta` segment with `dl` on top of it, each with two chambers at
/// different angles, elongation and bending stiffness, no gravity. At the
/// generated equilibrium, the independent total energy `elastic - W` (chamber
/// lengths measured as polylines of the offset curves) is stationary in all
/// six coordinates. Central differences with step 1e-7 of an energy of
/// ~0.1 J measured smooth to ~1e-17 J carry ~1e-10 J/unit of noise, against
/// forces of ~1e-2 to 1: bound 1e-7 of the largest pressure force
/// `|dW/dq|`. Kernels are evaluated from their derivation (`derive_model`):
/// this model is not in `models/`.
#[test]
fn pressure_config_with_elongation_is_the_energy_stationary_point() {
    let src = "[model]\nname = \"pe\"\nunits = { length = \"mm\", angle = \"deg\" }\ngravity = [0, 0, 0]\n\n\
               [joints]\nk1 = \"curvature\"\nf1 = \"revolute\"\nl1 = \"prismatic\"\ndx = \"generic\"\n\
               dy = \"generic\"\ndl = \"prismatic\"\n\n\
               [[frame]]\nname = \"a\"\nparent = \"base\"\nsoft = { parametrisation = \"kappa_phi_l\", kappa = \"k1\", \
               phi = \"f1\", arc_length = \"l1\", end_frame = \"no_twist\", length = 60, bending_stiffness = \
               \"0.01 N*m^2\", elongation_stiffness = \"300 N/m\", chambers = [{ angle = 0, radius = 10, area = \
               \"100 mm^2\" }, { angle = 120, radius = 12, area = \"80 mm^2\" }] }\n\n\
               [[frame]]\nname = \"b\"\nparent = \"a\"\nsoft = { parametrisation = \"delta\", dx = \"dx\", dy = \
               \"dy\", dl = \"dl\", radius = 8, end_frame = \"no_twist\", length = 50, bending_stiffness = \
               \"0.005 N*m^2\", elongation_stiffness = \"200 N/m\", chambers = [{ angle = 200, radius = 9, area = \
               \"60 mm^2\" }, { angle = 300, radius = 7, area = \"50 mm^2\" }] }\n\n\
               [outputs]\nfk = [\"a\", \"b\"]\ndynamics = [\"gravity\"]\n";
    let m = model_dsl::load_str("pe.toml", src).unwrap_or_else(|e| panic!("{e}"));
    let d = codegen::internal::derive_model(&m, "pe.toml").unwrap();
    let kernel = |name: &str| {
        d.kernels
            .iter()
            .find(|k| k.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let (ka, kb) = (kernel("pressure_config_a"), kernel("pressure_config_b"));
    let arg_syms = |k: &codegen::internal::Kernel| match &k.args[0] {
        codegen::internal::Arg::Array { syms, .. } => syms.clone(),
        _ => panic!("pressure argument first"),
    };
    let (sa, sb) = (arg_syms(ka), arg_syms(kb));
    let mut rng = Rng(0x7e55);
    let mut worst = 0.0f64;
    for i in 0..12 {
        let p: [f64; 4] = if i == 0 {
            [0.0; 4]
        } else {
            core::array::from_fn(|_| rng.range(0.0, 30e3))
        };
        let env_a = |s| sa.iter().position(|&x| x == s).map_or(f64::NAN, |k| p[k]);
        let env_b = |s| sb.iter().position(|&x| x == s).map_or(f64::NAN, |k| p[2 + k]);
        let qa = ka.eval(&d.cx, &env_a);
        let qb = kb.eval(&d.cx, &env_b);
        assert!(qa.iter().chain(&qb).all(|v| v.is_finite()), "{qa:?} {qb:?}");
        assert!(qa[0] >= 0.0, "kappa = |b| >= 0");
        let q = DVector::from_vec(vec![qa[0], qa[1], qa[2], qb[0], qb[1], qb[2]]);
        // at zero pressure the segments rest straight at their rest lengths
        if i == 0 {
            assert_eq!([qa[0], qa[2], qb[0], qb[1], qb[2]], [0.0, 0.06, 0.0, 0.0, 0.0]);
            continue;
        }
        let energy = |q: &DVector<f64>| elastic_energy(&m, q) - pressure_work(&m, q, &p);
        let h = 1e-7;
        let mut grad = [0.0; 6];
        let mut force = 0.0f64;
        for c in 0..6 {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += h;
            qm[c] -= h;
            grad[c] = (energy(&qp) - energy(&qm)) / (2.0 * h);
            let dw = (pressure_work(&m, &qp, &p) - pressure_work(&m, &qm, &p)) / (2.0 * h);
            force = force.max(dw.abs());
        }
        let g = grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(g <= 1e-7 * force, "P = {p:?}: grad {grad:?}, force scale {force}");
        worst = worst.max(g / force);
        // and the segments stretched: k_e (l - L0) = sum P A + 1/2 EI kappa^2 > 0
        assert!(qa[2] > 0.06 && qb[2] > 0.0, "{qa:?} {qb:?}");
    }
    println!("pressure_config (kappa_phi_l + arc_length, delta + dl): |grad E| / |dW/dq| <= {worst:.2e} (bound 1e-7)");
}
