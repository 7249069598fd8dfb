//! The 4-DoF rigid-link equivalent of a PCC segment (the DH rows of a
//! constant-curvature arc, Webster & Jones 2010;
//! `models/pcc_rigid_links.toml`, q = [q1 q2 d3 q4] = [phi, kappa l/2,
//! chord, q4]) against closed forms derived by hand (in the model file's
//! header) and against the independent references of `tests/src`, through
//! the compiled `generated::pcc_rigid_links::f64` kernels.
//!
//! Hand derivation (c_i = cos q_i, s_i = sin q_i, s24 = sin(q2 + q4), ...):
//! the chord direction is z2 = [c1 s2, s1 s2, c2]; link 3's centre of mass
//! is at (d3/2) z2, link 4's at d3 z2, both on the q4 axis z3 = z1 =
//! [-s1, c1, 0]. With g = 9.81 m/s^2 along -z:
//!
//! * `V = g (m3/2 + m4) d3 c2` (`P_e = m3 g P_3z + m4 g P_4z`,
//!   `P_3z = d3/2 c2`, `P_4z = d3 c2`);
//! * `G = dV/dq = g [0, -(m3 d3/2 + m4 d3) s2, (m3/2 + m4) c2, 0]`;
//! * `D`: with mu = m3/4 + m4 (link 3 moves at half the chord rate) and
//!   I3 = diag(ixx3, iyy3, izz3) in frame 2's axes, I4 = diag(ixx4, iyy4,
//!   izz4) in frame 4's axes (z0 is [-s2, 0, c2] in frame 2 and
//!   [-s24, 0, c24] in frame 4; z1 is the y axis of both):
//!   `D11 = mu d3^2 s2^2 + ixx3 s2^2 + izz3 c2^2 + ixx4 s24^2 + izz4 c24^2`,
//!   `D22 = mu d3^2 + iyy3 + iyy4`, `D33 = mu`, `D44 = D24 = iyy4`, all
//!   other entries 0 (the q1 motion is normal to the bending plane, the
//!   q2, d3 motions lie in it and are orthogonal to each other).
//!
//! Two slips are easy to make when writing these transforms out by hand, and
//! neither reaches G: an extra -1 in row 1, column 3 of `T_2^3`
//! (Rx(-pi/2) is [1 0 0; 0 0 1; 0 -1 0]), and a 0 where -sin(kappa l/2)
//! belongs in `T_0^2` (row 3, column 1). The closed-form arc transform
//! `T_0^4` is the product of rows 1-4 (without row 5): tested below.

use crate::common_dyn::{model, norm_inf, sample_q, Rng};
use generated::pcc_rigid_links::f64 as k;
use model_dsl::Model;
use nalgebra::{DMatrix, DVector, Matrix4};
use tests::Drive;

const SAMPLES: usize = 200;

/// The model's constants, read from the IR (not copied from the file).
struct Consts {
    g: f64,
    m3: f64,
    m4: f64,
    /// diag of link 3's tensor (frame `chord_mid`, axes of frame 2)
    i3: [f64; 3],
    /// diag of link 4's tensor (frame `link4`)
    i4: [f64; 3],
}

fn consts(m: &Model) -> Consts {
    let body = |name: &str| {
        let f = m.frame_by_name(name).unwrap();
        let i = m.frames[f.0].inertia.as_ref().unwrap();
        for r in 0..3 {
            // the derivation assumes the centre of mass at the frame origin and a diagonal tensor
            assert_eq!(i.com[r].eval_const(m), 0.0, "{name}: com");
            for c in 0..3 {
                if r != c {
                    assert_eq!(i.inertia[r][c].eval_const(m), 0.0, "{name}: off-diagonal inertia");
                }
            }
        }
        (i.mass.eval_const(m), [0, 1, 2].map(|d| i.inertia[d][d].eval_const(m)))
    };
    let (m3, i3) = body("chord_mid");
    let (m4, i4) = body("link4");
    let gravity: Vec<f64> = m.gravity.iter().map(|e| e.eval_const(m)).collect();
    assert_eq!((gravity[0], gravity[1]), (0.0, 0.0), "gravity along -z");
    // links 1 and 2 carry no mass (P_e = m1 g 0 + m2 g 0 + ...)
    for name in ["link1", "link2", "link3"] {
        let f = m.frame_by_name(name).unwrap();
        assert!(m.frames[f.0].inertia.is_none(), "{name} must be massless");
    }
    Consts {
        g: -gravity[2],
        m3,
        m4,
        i3,
        i4,
    }
}

/// G in closed form, as derived by hand.
fn closed_form_gravity(c: &Consts, q: &[f64]) -> [f64; 4] {
    let (q2, d3) = (q[1], q[2]);
    [
        0.0,
        c.g * (-c.m3 * d3 / 2.0 * q2.sin() - c.m4 * d3 * q2.sin()),
        c.g * (c.m3 / 2.0 * q2.cos() + c.m4 * q2.cos()),
        0.0,
    ]
}

fn hand_mass_matrix(c: &Consts, q: &[f64]) -> DMatrix<f64> {
    let (q2, d3, q4) = (q[1], q[2], q[3]);
    let mu = c.m3 / 4.0 + c.m4;
    let (s2, c2) = q2.sin_cos();
    let (s24, c24) = (q2 + q4).sin_cos();
    let [ixx3, iyy3, izz3] = c.i3;
    let [ixx4, iyy4, izz4] = c.i4;
    let mut d = DMatrix::zeros(4, 4);
    d[(0, 0)] = mu * d3 * d3 * s2 * s2 + ixx3 * s2 * s2 + izz3 * c2 * c2 + ixx4 * s24 * s24 + izz4 * c24 * c24;
    d[(1, 1)] = mu * d3 * d3 + iyy3 + iyy4;
    d[(2, 2)] = mu;
    d[(3, 3)] = iyy4;
    d[(1, 3)] = iyy4;
    d[(3, 1)] = iyy4;
    d
}

fn samples(m: &Model) -> Vec<(DVector<f64>, DVector<f64>, DVector<f64>)> {
    let mut rng = Rng(0x5eed_0001_3cc0_3e8b);
    (0..SAMPLES)
        .map(|_| {
            (
                sample_q(m, &mut rng),
                rng.vector(4, -2.0, 2.0),
                rng.vector(4, -2.0, 2.0),
            )
        })
        .collect()
}

fn arr(v: &DVector<f64>) -> [f64; 4] {
    [v[0], v[1], v[2], v[3]]
}

fn mat(m: [[f64; 4]; 4]) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |r, c| m[r][c])
}

#[test]
fn gravity_and_potential_match_the_closed_form() {
    // Tolerance 1e-12 relative to g (m3/2 + m4) max(d3, 1 m)-scale: the same
    // few products evaluated in another order.
    let m = model("pcc_rigid_links");
    let c = consts(&m);
    let scale = c.g * (c.m3 / 2.0 + c.m4);
    let mut worst = 0.0f64;
    for (q, _, _) in samples(&m) {
        let got = k::gravity(&arr(&q));
        let want = closed_form_gravity(&c, q.as_slice());
        for i in 0..4 {
            let err = (got[i] - want[i]).abs() / scale;
            assert!(
                err <= 1e-12,
                "G[{i}] = {} vs closed form {} at q = {:?}",
                got[i],
                want[i],
                q.as_slice()
            );
            worst = worst.max(err);
        }
        let v = k::potential_energy(&arr(&q));
        let v_closed = c.m3 * c.g * (q[2] / 2.0 * q[1].cos()) + c.m4 * c.g * (q[2] * q[1].cos());
        assert!(
            (v - v_closed).abs() <= 1e-12 * scale,
            "V = {v} vs closed form {v_closed} at q = {:?}",
            q.as_slice()
        );
    }
    eprintln!("pcc_rigid_links G vs closed form: max err / (g (m3/2 + m4)) = {worst:.3e}");
}

#[test]
fn mass_matrix_matches_the_hand_derivation() {
    // Tolerance 1e-12 relative to the largest entry of D.
    let m = model("pcc_rigid_links");
    let c = consts(&m);
    let mut worst = 0.0f64;
    for (q, _, _) in samples(&m) {
        let got = mat(k::mass_matrix(&arr(&q)));
        let want = hand_mass_matrix(&c, q.as_slice());
        let err = (&got - &want).amax() / want.amax();
        assert!(
            err <= 1e-12,
            "D at q = {:?}:\ngenerated {got}\nhand {want}",
            q.as_slice()
        );
        worst = worst.max(err);
    }
    eprintln!("pcc_rigid_links D vs hand derivation: max rel err {worst:.3e}");
}

#[test]
fn end_frame_matches_the_arc_transform() {
    // With the PCC constraint q = [phi, kl/2, (2/k) sin(kl/2), kl/2] the end
    // frame (rows 1-4) is the closed-form arc transform T_0^4 (Webster & Jones 2010):
    //   [c kl c phi, -s phi, s kl c phi, c phi (1 - c kl)/k]
    //   [c kl s phi,  c phi, s kl s phi, s phi (1 - c kl)/k]
    //   [-s kl,       0,     c kl,       s kl / k          ]
    // Tolerance 1e-12 (entries are O(1), positions O(0.1 m)).
    let mut rng = Rng(0x0123_4567_89ab_cdef);
    for _ in 0..SAMPLES {
        let phi = rng.range(-3.0, 3.0);
        let kappa = rng.range(0.5, 20.0) * if rng.next() < 0.5 { -1.0 } else { 1.0 };
        let l = rng.range(0.02, 0.12);
        let th = kappa * l;
        let q = [phi, th / 2.0, 2.0 / kappa * (th / 2.0).sin(), th / 2.0];
        let t = k::fk_link4(&q);
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = th.sin_cos();
        #[rustfmt::skip]
        let want = Matrix4::new(
            ct * cp, -sp, st * cp, cp * (1.0 - ct) / kappa,
            ct * sp, cp, st * sp, sp * (1.0 - ct) / kappa,
            -st, 0.0, ct, st / kappa,
            0.0, 0.0, 0.0, 1.0,
        );
        for r in 0..4 {
            for c in 0..4 {
                assert!(
                    (t[r][c] - want[(r, c)]).abs() <= 1e-12,
                    "T[{r}][{c}] = {} vs arc {} at phi = {phi}, kappa = {kappa}, l = {l}",
                    t[r][c],
                    want[(r, c)]
                );
            }
        }
    }
}

#[test]
fn kernels_match_the_independent_reference() {
    // The compiled kernels against tests/src (CRBA, RNEA, energies from COM
    // Jacobians), 1e-10 relative to max(|reference|_inf, 1e-3 of the model's
    // torque scale g (m3/2 + m4) 1 m) (inf norm): the same tolerance as
    // symbolic_vs_reference.rs, which checks the symbolic path of this model.
    let m = model("pcc_rigid_links");
    let c = consts(&m);
    let floor = 1e-3 * c.g * (c.m3 / 2.0 + c.m4);
    let check = |what: &str, got: &[f64], want: &[f64], q: &DVector<f64>| {
        let want = DVector::from_column_slice(want);
        let err = norm_inf(&(DVector::from_column_slice(got) - &want)) / norm_inf(&want).max(floor);
        assert!(
            err <= 1e-10,
            "{what} at q = {:?}: {got:?} vs reference {:?}",
            q.as_slice(),
            want.as_slice()
        );
        err
    };
    let mut worst = 0.0f64;
    for (q, qd, qdd) in samples(&m) {
        let (aq, aqd, aqdd) = (arr(&q), arr(&qd), arr(&qdd));
        let d = mat(k::mass_matrix(&aq));
        let crba = tests::crba(&m, &q, Drive::Included).unwrap();
        let by_jac = tests::mass_matrix_by_jacobians(&m, &q, Drive::Included).unwrap();
        let errs = [
            check("D vs CRBA", d.as_slice(), crba.as_slice(), &q),
            check("D vs Jacobians", d.as_slice(), by_jac.as_slice(), &q),
            check("G", &k::gravity(&aq), tests::gravity(&m, &q).unwrap().as_slice(), &q),
            check(
                "C qd",
                &k::coriolis_vector(&aq, &aqd),
                tests::coriolis_vector(&m, &q, &qd).unwrap().as_slice(),
                &q,
            ),
            check(
                "C(q, qd) qd",
                (mat(k::coriolis_matrix(&aq, &aqd)) * &qd).as_slice(),
                tests::coriolis_vector(&m, &q, &qd).unwrap().as_slice(),
                &q,
            ),
            check(
                "tau",
                &k::inverse_dynamics(&aq, &aqd, &aqdd),
                tests::rnea(&m, &q, &qd, &qdd, true, Drive::Included)
                    .unwrap()
                    .as_slice(),
                &q,
            ),
            check(
                "T",
                &[k::kinetic_energy(&aq, &aqd)],
                &[tests::kinetic_energy(&m, &q, &qd).unwrap()],
                &q,
            ),
            check(
                "V",
                &[k::potential_energy(&aq)],
                &[tests::potential_energy(&m, &q).unwrap()],
                &q,
            ),
        ];
        // forward dynamics: qdd back from the reference torque, 1e-10 relative to ||qdd||_inf
        let tau = tests::rnea(&m, &q, &qd, &qdd, true, Drive::Included).unwrap();
        let fd = k::forward_dynamics(&aq, &aqd, &arr(&tau));
        let err_fd = norm_inf(&(DVector::from_column_slice(&fd) - &qdd)) / norm_inf(&qdd);
        assert!(
            err_fd <= 1e-10,
            "FD at q = {:?}: {fd:?} vs {:?}",
            q.as_slice(),
            qdd.as_slice()
        );
        worst = errs.iter().copied().fold(worst.max(err_fd), f64::max);
    }
    eprintln!("pcc_rigid_links kernels vs tests/src reference: max rel err {worst:.3e}");
}
