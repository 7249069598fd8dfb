//! Dynamics of the soft models at and near the straight configuration: at
//! bending angles 0, 1e-12, 1e-8 and 1e-4 the generated dynamics are
//! (1) finite, (2) agree with a high-precision reference, (3) equal the exact
//! straight limit and are continuous across it, and (4) forward dynamics
//! inverts inverse dynamics.
//!
//! Models: `soft_pneumatic_finger` (two delta sections, d = 1, 2 Gauss-Legendre
//! point masses each, no elongation, bending stiffness, gravity `-x`) and
//! `soft_hybrid_finger` (rigid revolute base, one delta section with d = 8 mm,
//! elongation and 3 Gauss-Legendre point masses, rigid knuckle and fingertip).
//!
//! Bending magnitudes: the bending angle `theta = kappa l = |Delta| / d` of each
//! section is exactly 0, 1e-12, 1e-8, 1e-4 and, for contrast, 0.3 and 1.0, in
//! random directions `phi`; for the pneumatic finger also mixed (one section at
//! `theta`, the other bent by 0.7 rad). For the hybrid finger `Delta = d theta`.
//!
//! # Reference (shares nothing with `codegen`)
//! Body poses from the reference kinematics of `tests/src/soft.rs`
//! ([`arc_reference`]: Taylor series for `|kappa s| <= 1/2`, so it keeps full
//! relative accuracy at 1e-12 and 1e-8 where the printed `(1 - cos)/kappa` form
//! returns 0; checked in [`reference_is_accurate_near_straight`]), point masses
//! `m w_i / 2` at the Gauss-Legendre nodes `s_i = l (1 + x_i) / 2`, and the
//! model's rigid bodies. Then, in scaled coordinates `q = S u` (`S = 1` for
//! angles and the pneumatic `Delta`s, `d` for the hybrid `Delta`s, `L0` for
//! `dl`; so `u` is bending angle in rad), with five-point central differences:
//! * `J_u` (point and angular Jacobians) from `p`, `R` at `u +- h, +- 2h`;
//!   `D_u = sum m J^T J + J_w^T R I R^T J_w`;
//! * `C_u qd = sum J^T (m a) + J_w^T (I_w wdot + w x I_w w)`, the Newton-Euler
//!   forces of the motion `q(t) = q + t qd` (so `qdd = 0`): `a = d^2 p/dt^2`
//!   and `R'' ` by the five-point second difference, `w = J_w qd`,
//!   `wdot = vee(R'' R^T)` (`d/dt (R' R^T) = R'' R^T + R' R'^T`, the last term
//!   symmetric);
//! * `G_u = grad V`, `V = -sum m g . p + 1/2 EI kappa^2 l + 1/2 k_e (l - L0)^2`
//!   ([`elastic_energy`]).
//!
//! # Error analysis (every tolerance below is computed from it)
//! Five-point stencils: first derivative, rounding `1.5 eps / h`, truncation
//! `h^4 M5 / 30`; second derivative, rounding `(64/12) eps / h^2`, truncation
//! `h^4 M6 / 90`. Rounding of the reference: positions (|p| <= 0.125 m, a few
//! 4x4 products and a 12-term series) `EPS_P = 3e-16 m` (about 10 ulp of 0.125),
//! rotation entries `EPS_R = 1e-15`, potential (|V| <= 0.5 J, under ten terms)
//! `EPS_V = 2e-15 J`. Derivative bounds along any scaled direction with
//! `|u_k| <= 1`: every factor of a chain (a section's rotation `exp([r]x)` with
//! `r = (-Delta_y, Delta_x, 0)/d` linear in `u`: `|R^(k)| <= (sqrt 2)^k`; its
//! arc `int_0^s R(sigma) e_z dsigma`: `<= (sqrt 2)^k s`; the base rotation:
//! `<= 1`; the length `l = L0 (1 + u_l)`, `l >= 50 mm`: rate `L0 / l <= 1.2`),
//! and by Leibniz a product of factors with rates `c_i` has k-th derivatives
//! within `(sum c_i)^k` times its size. The terms of a position are products of
//! at most: the base rotation, one arc and its length (hybrid, `1 + sqrt 2 + 1.2
//! = 3.6`), or a section's rotation and the next arc (pneumatic, `2 sqrt 2`); of
//! a rotation, the base rotation and a section's (`2.4`). So the k-th derivative
//! of a position is at most `5^k R_TOT` (`R_TOT = 0.125 m`, the longest chain)
//! and of a rotation entry `5^k`.
//! `V`: `|V^(5)| <= m_tot |g| 5^5 R_TOT + 15 J (hybrid elastic part along
//! u_l; the pneumatic elastic energy is quadratic) <= 250 J`.
//! The bounds on `J`, `a`, `w`, `wdot` are then carried through the products
//! entry by entry (`|x y - x' y'| <= |x| e_y + e_x |y| + e_x e_y`). The generated
//! values add their own rounding: below `GEN = 1e-13` of the sum of the
//! absolute values of the terms (kernels of a few thousand operations, each
//! output a sum of at most a few hundred rounded products).

use generated::soft_hybrid_finger as hyb;
use generated::soft_pneumatic_finger as pneu;
use model_dsl::{MassLumping, Model, Transform};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};
use tests::eval::{gravity_vector, local_inertia};
use tests::finite_diff::vee;
use tests::sampling::Rng;
use tests::soft::{arc_reference, arc_textbook, configuration, fk_soft_all, soft_damping};
use tests::soft_actuation::{elastic_energy, gauss_legendre};

// ---------------------------------------------------------------------------
// constants of the error analysis (see the module docs)

const EPS_P: f64 = 3e-16;
const EPS_R: f64 = 1e-15;
const EPS_V: f64 = 2e-15;
const R_TOT: f64 = 0.125;
const RATE: f64 = 5.0;
const M5V: f64 = 250.0;
const GEN: f64 = 1e-13;
/// Steps (scaled units): near the optimum `h^5 = 1.5 eps 30 / (4 M5)` etc.
const H_J: f64 = 3e-4;
const H_A: f64 = 2e-3;
const H_G: f64 = 6e-4;

/// The near-straight bending angles, plus two generic values for contrast.
const THETAS: [f64; 6] = [0.0, 1e-12, 1e-8, 1e-4, 0.3, 1.0];
/// The other section's bending in the mixed states.
const BENT: f64 = 0.7;

fn pos_bound(k: i32) -> f64 {
    RATE.powi(k) * R_TOT
}
fn rot_bound(k: i32) -> f64 {
    RATE.powi(k)
}
/// Bound on the 2-norm error of a five-point first derivative of a position (3-vector).
fn e_first_pos() -> f64 {
    3f64.sqrt() * (1.5 * EPS_P / H_J + H_J.powi(4) * pos_bound(5) / 30.0)
}
/// Bound on the 2-norm error of a five-point second derivative of a position.
fn e_second_pos() -> f64 {
    3f64.sqrt() * (64.0 / 12.0 * EPS_P / (H_A * H_A) + H_A.powi(4) * pos_bound(6) / 90.0)
}
/// Bound on the error of `w = vee(R' R^T)` (2-norm): each entry of `R'` within
/// `e`, each entry of `R' R^T` within `sqrt(3) e` (rows of `R` are unit), so the
/// vector within `3 e`; plus `R`'s own rounding, `EPS_R` per entry, times the
/// entries of `R'` (at most `rot_bound(1)`): `3 EPS_R rot_bound(1)`.
fn e_first_rot() -> f64 {
    let e = 1.5 * EPS_R / H_J + H_J.powi(4) * rot_bound(5) / 30.0;
    3.0 * e + 3.0 * EPS_R * rot_bound(1)
}
/// The same for `wdot = vee(R'' R^T)` with the five-point second difference.
fn e_second_rot() -> f64 {
    let e = 64.0 / 12.0 * EPS_R / (H_A * H_A) + H_A.powi(4) * rot_bound(6) / 90.0;
    3.0 * e + 3.0 * EPS_R * rot_bound(2)
}
fn e_gradient() -> f64 {
    1.5 * EPS_V / H_G + H_G.powi(4) * M5V / 30.0
}

// ---------------------------------------------------------------------------
// helpers

fn load(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn arr(q: &DVector<f64>) -> [f64; 4] {
    core::array::from_fn(|i| q[i])
}
fn arr32(q: &DVector<f64>) -> [f32; 4] {
    core::array::from_fn(|i| q[i] as f32)
}
fn dmat(a: [[f64; 4]; 4]) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |r, c| a[r][c])
}
fn dvec(a: [f64; 4]) -> DVector<f64> {
    DVector::from_row_slice(&a)
}
fn translation(t: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}
fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

type StateFn<T> = fn(&[T; 4], &[T; 4]) -> [T; 4];
type StateMatFn<T> = fn(&[T; 4], &[T; 4]) -> [[T; 4]; 4];
type DynFn<T> = fn(&[T; 4], &[T; 4], &[T; 4]) -> [T; 4];

/// The generated kernels of one model and precision.
struct Kernels<T: 'static> {
    mass_matrix: fn(&[T; 4]) -> [[T; 4]; 4],
    gravity: fn(&[T; 4]) -> [T; 4],
    coriolis_vector: StateFn<T>,
    coriolis_matrix: StateMatFn<T>,
    christoffel: fn(&[T; 4]) -> [[T; 16]; 4],
    inverse_dynamics: DynFn<T>,
    forward_dynamics: DynFn<T>,
    kinetic_energy: fn(&[T; 4], &[T; 4]) -> T,
    potential_energy: fn(&[T; 4]) -> T,
}

macro_rules! kernels {
    ($m:path) => {{
        use $m as k;
        Kernels {
            mass_matrix: k::mass_matrix,
            gravity: k::gravity,
            coriolis_vector: k::coriolis_vector,
            coriolis_matrix: k::coriolis_matrix,
            christoffel: k::christoffel,
            inverse_dynamics: k::inverse_dynamics,
            forward_dynamics: k::forward_dynamics,
            kinetic_energy: k::kinetic_energy,
            potential_energy: k::potential_energy,
        }
    }};
}

/// One model under test: IR, scaled coordinates, kernels, and its states.
struct Case {
    name: &'static str,
    m: Model,
    scale: DVector<f64>,
    k64: Kernels<f64>,
    k32: Kernels<f32>,
}

fn pneumatic() -> Case {
    Case {
        name: "soft_pneumatic_finger",
        m: load("soft_pneumatic_finger"),
        scale: DVector::from_element(4, 1.0),
        k64: kernels!(pneu::f64),
        k32: kernels!(pneu::f32),
    }
}

/// Hybrid finger constants (from `models/soft_hybrid_finger.toml`, SI).
const H_D: f64 = 0.008;
const H_L0: f64 = 0.06;

fn hybrid() -> Case {
    Case {
        name: "soft_hybrid_finger",
        m: load("soft_hybrid_finger"),
        scale: DVector::from_vec(vec![1.0, H_D, H_D, H_L0]),
        k64: kernels!(hyb::f64),
        k32: kernels!(hyb::f32),
    }
}

/// Pneumatic state: section `i` bent by `t_i` rad towards `p_i` (d = 1: `Delta = theta (cos, sin)`).
fn pneu_q(t1: f64, p1: f64, t2: f64, p2: f64) -> DVector<f64> {
    DVector::from_vec(vec![t1 * p1.cos(), t1 * p1.sin(), t2 * p2.cos(), t2 * p2.sin()])
}

/// Hybrid state: base angle `q1`, bending `theta` towards `phi` (`Delta = d theta (cos, sin)`), elongation `dl`.
fn hyb_q(q1: f64, theta: f64, phi: f64, dl: f64) -> DVector<f64> {
    DVector::from_vec(vec![q1, H_D * theta * phi.cos(), H_D * theta * phi.sin(), dl])
}

/// A family of states `theta -> q(theta)` (the other coordinates and the directions fixed).
type Family = Box<dyn Fn(f64) -> DVector<f64>>;

/// The state families of a model: pneumatic `(theta, theta)`, `(theta, BENT)`,
/// `(BENT, theta)` in random directions; hybrid random base angle, direction
/// and elongation (one with `dl = 0`).
fn families(case: &Case, rng: &mut Rng) -> Vec<(String, Family)> {
    let mut out: Vec<(String, Family)> = Vec::new();
    if case.name == "soft_pneumatic_finger" {
        for rep in 0..3 {
            let (p1, p2) = (rng.angle(), rng.angle());
            out.push((format!("both#{rep}"), Box::new(move |t| pneu_q(t, p1, t, p2))));
            let (p1, p2) = (rng.angle(), rng.angle());
            out.push((format!("sec1#{rep}"), Box::new(move |t| pneu_q(t, p1, BENT, p2))));
            let (p1, p2) = (rng.angle(), rng.angle());
            out.push((format!("sec2#{rep}"), Box::new(move |t| pneu_q(BENT, p1, t, p2))));
        }
    } else {
        for rep in 0..6 {
            let (q1, phi) = (rng.range(-1.0, 1.0), rng.angle());
            let dl = if rep == 0 { 0.0 } else { rng.range(-0.01, 0.02) };
            out.push((format!("hyb#{rep}"), Box::new(move |t| hyb_q(q1, t, phi, dl))));
        }
    }
    out
}

/// Random scaled velocity `u` (|u_k| <= 1) and the velocity `qd = S u`.
fn velocity(case: &Case, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let u = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0));
    let qd = u.component_mul(&case.scale);
    (u, qd)
}

// ---------------------------------------------------------------------------
// the reference

/// One body: mass and inertia about its centre of mass in the body frame (zero for point masses).
#[derive(Clone, Copy)]
struct Body {
    mass: f64,
    inertia: Matrix3<f64>,
}

/// Bodies with their poses `(com position, rotation)` in the base frame: each
/// soft segment's `{ distributed = n }` point masses, then each frame's rigid body.
fn bodies(m: &Model, q: &DVector<f64>) -> Vec<(Body, Vector3<f64>, Matrix3<f64>)> {
    let all = fk_soft_all(m, q).expect("reference fk");
    let q_full = tests::full_joint_values(m, q).expect("joint values");
    let mut out = Vec::new();
    for (i, f) in m.frames.iter().enumerate() {
        let parent = f.parent.map_or(Matrix4::identity(), |p| all[p.0]);
        if let Transform::Soft(seg) = &f.transform {
            if let Some(mass) = &seg.mass {
                let MassLumping::Distributed(n) = seg.lumping else {
                    panic!("{}: this reference models `distributed` lumping only", f.name)
                };
                let mass = mass.eval_const(m);
                let (k, phi, l) = configuration(m, seg, &q_full);
                for (x, w) in gauss_legendre(n as usize) {
                    let t = parent * arc_reference(k, phi, l * (1.0 + x) / 2.0, seg.end_frame);
                    let body = Body {
                        mass: mass * w / 2.0,
                        inertia: Matrix3::zeros(),
                    };
                    out.push((body, translation(&t), rotation(&t)));
                }
            }
        }
        if let Some(inertia) = &f.inertia {
            let li = local_inertia(m, inertia);
            let r = rotation(&all[i]);
            let body = Body {
                mass: li.mass,
                inertia: li.inertia,
            };
            out.push((body, r * li.com + translation(&all[i]), r));
        }
    }
    out
}

fn potential(m: &Model, q: &DVector<f64>) -> f64 {
    let g = gravity_vector(m);
    let grav: f64 = bodies(m, q).iter().map(|(b, p, _)| -b.mass * g.dot(p)).sum();
    grav + elastic_energy(m, q)
}

/// Reference dynamics in scaled coordinates with entrywise error bounds, and
/// the magnitudes (sums of absolute values of the terms) for the generated rounding.
struct RefDyn {
    d: DMatrix<f64>,
    d_bound: DMatrix<f64>,
    d_mag: DMatrix<f64>,
    c: DVector<f64>,
    c_bound: DVector<f64>,
    c_mag: DVector<f64>,
    g: DVector<f64>,
    g_bound: DVector<f64>,
    g_mag: DVector<f64>,
}

/// Five-point first derivative from the values at `-2h, -h, h, 2h`.
fn d1<T>(f: [T; 4], h: f64) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let [m2, m1, p1, p2] = f;
    (m2 - p2 + (p1 - m1) * 8.0) * (1.0 / (12.0 * h))
}

/// Five-point second derivative from the values at `-2h, -h, 0, h, 2h`.
fn d2<T>(f: [T; 5], h: f64) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let [m2, m1, z, p1, p2] = f;
    ((m1 + p1) * 16.0 - (m2 + p2) - z * 30.0) * (1.0 / (12.0 * h * h))
}

fn reference(case: &Case, q: &DVector<f64>, u: &DVector<f64>) -> RefDyn {
    let m = &case.m;
    let n = 4;
    let b0 = bodies(m, q);
    let nb = b0.len();
    // Jacobians in scaled coordinates
    let mut jv = vec![DMatrix::<f64>::zeros(3, n); nb];
    let mut jw = vec![DMatrix::<f64>::zeros(3, n); nb];
    for k in 0..n {
        let at = |j: f64| {
            let mut qq = q.clone();
            qq[k] += j * H_J * case.scale[k];
            bodies(m, &qq)
        };
        let s = [at(-2.0), at(-1.0), at(1.0), at(2.0)];
        for i in 0..nb {
            let dp = d1([s[0][i].1, s[1][i].1, s[2][i].1, s[3][i].1], H_J);
            jv[i].set_column(k, &dp);
            let dr = d1([s[0][i].2, s[1][i].2, s[2][i].2, s[3][i].2], H_J);
            jw[i].set_column(k, &vee(&(dr * b0[i].2.transpose())));
        }
    }
    // accelerations of the motion q + t qd, qd = S u
    let qd = u.component_mul(&case.scale);
    let s: Vec<_> = [-2.0, -1.0, 0.0, 1.0, 2.0]
        .iter()
        .map(|&j| bodies(m, &(q + j * H_A * &qd)))
        .collect();
    let (ej, ew, ea) = (e_first_pos(), e_first_rot(), e_second_pos());
    let mut out = RefDyn {
        d: DMatrix::zeros(n, n),
        d_bound: DMatrix::zeros(n, n),
        d_mag: DMatrix::zeros(n, n),
        c: DVector::zeros(n),
        c_bound: DVector::zeros(n),
        c_mag: DVector::zeros(n),
        g: DVector::zeros(n),
        g_bound: DVector::from_element(n, e_gradient()),
        g_mag: DVector::zeros(n),
    };
    let g = gravity_vector(m);
    for i in 0..nb {
        let (body, _, r) = b0[i];
        let a = d2([s[0][i].1, s[1][i].1, s[2][i].1, s[3][i].1, s[4][i].1], H_A);
        let rdd = d2([s[0][i].2, s[1][i].2, s[2][i].2, s[3][i].2, s[4][i].2], H_A);
        let iw = r * body.inertia * r.transpose();
        let inorm = iw.norm(); // Frobenius >= spectral
        let w = &jw[i] * u;
        let w = Vector3::new(w[0], w[1], w[2]);
        let wd = vee(&(rdd * r.transpose()));
        let e_w = u.abs().sum() * ew; // error of w = J_w u
        let e_wd = e_second_rot();
        let force = body.mass * a;
        let e_force = body.mass * ea;
        let torque = iw * wd + w.cross(&(iw * w));
        let e_torque = inorm * (e_wd + 2.0 * w.norm() * e_w + e_w * e_w);
        for a_ in 0..n {
            let (ja, wa) = (jv[i].column(a_), jw[i].column(a_));
            for b_ in 0..n {
                let (jb, wb) = (jv[i].column(b_), jw[i].column(b_));
                out.d[(a_, b_)] += body.mass * ja.dot(&jb) + (wa.transpose() * iw * wb)[0];
                out.d_bound[(a_, b_)] += body.mass * (ja.norm() * ej + ej * jb.norm() + ej * ej)
                    + inorm * (wa.norm() * ew + ew * wb.norm() + ew * ew);
                out.d_mag[(a_, b_)] += body.mass * ja.norm() * jb.norm() + inorm * wa.norm() * wb.norm();
            }
            out.c[a_] += ja.dot(&force) + wa.dot(&torque);
            out.c_bound[a_] += ja.norm() * e_force
                + ej * force.norm()
                + ej * e_force
                + wa.norm() * e_torque
                + ew * torque.norm()
                + ew * e_torque;
            out.c_mag[a_] += ja.norm() * force.norm() + wa.norm() * torque.norm();
            out.g_mag[a_] += body.mass * g.norm() * ja.norm();
        }
    }
    for k in 0..n {
        let at = |j: f64| {
            let mut qq = q.clone();
            qq[k] += j * H_G * case.scale[k];
            potential(m, &qq)
        };
        out.g[k] = d1([at(-2.0), at(-1.0), at(1.0), at(2.0)], H_G);
        out.g_mag[k] += out.g[k].abs();
    }
    out
}

/// Generated D, G, C qd in scaled coordinates.
fn generated(case: &Case, q: &DVector<f64>, u: &DVector<f64>) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let s = &case.scale;
    let qd = u.component_mul(s);
    let sm = DMatrix::from_diagonal(s);
    let d = &sm * dmat((case.k64.mass_matrix)(&arr(q))) * &sm;
    let g = dvec((case.k64.gravity)(&arr(q))).component_mul(s);
    let c = dvec((case.k64.coriolis_vector)(&arr(q), &arr(&qd))).component_mul(s);
    (d, g, c)
}

/// Largest `|got - want| / (bound + GEN mag)` and largest `|got - want| / max mag`
/// (`mag`: the sums of absolute values of the terms, the natural scale where `want` itself vanishes).
fn ratio(got: &[f64], want: &[f64], bound: &[f64], mag: &[f64]) -> (f64, f64) {
    let scale = mag.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..got.len() {
        let err = (got[i] - want[i]).abs();
        worst.0 = worst.0.max(err / (bound[i] + GEN * mag[i]));
        worst.1 = worst.1.max(err / scale);
    }
    worst
}

// ---------------------------------------------------------------------------
// tests

/// The reference itself near zero curvature: the section-1 point masses of the
/// pneumatic finger (on the base, no composition) against the two-term
/// expansion `p_xy = s^2/(2L) Delta (1 - x^2/12)`, `p_z = s (1 - x^2/6)`,
/// `x = theta s / L` (omitted terms `x^4/360 <= 3e-19` of the value at
/// `theta <= 1e-4`): within `EPS_P` on each coordinate, and relatively within
/// `1e-15` on `p_x` (the bending part, of order `theta` only). The printed
/// `(1 - cos kappa s)/kappa` form is shown for contrast (it returns 0 at 1e-8).
#[test]
fn reference_is_accurate_near_straight() {
    let case = pneumatic();
    let mut rng = Rng(0x57a1_0001);
    let l1 = 0.063;
    let nodes = gauss_legendre(2);
    for &t in &THETAS[1..4] {
        let (mut worst, mut worst_printed) = (0.0f64, 0.0f64);
        for _ in 0..5 {
            let phi = rng.angle();
            let q = pneu_q(t, phi, 0.0, 0.0);
            let b = bodies(&case.m, &q);
            for (i, &(x, _)) in nodes.iter().enumerate() {
                let s = l1 * (1.0 + x) / 2.0;
                let xx = t * s / l1;
                let bend = s * s / (2.0 * l1) * (1.0 - xx * xx / 12.0);
                let want = Vector3::new(bend * q[0], bend * q[1], s * (1.0 - xx * xx / 6.0));
                let got = b[i].1;
                assert!((got - want).abs().max() <= EPS_P, "theta {t}: {got} vs {want}");
                if q[0].abs() > 0.1 * t {
                    let r = (got.x - want.x).abs() / want.x.abs();
                    assert!(r <= 1e-15, "theta {t}: relative {r:e}");
                    worst = worst.max(r);
                    let tb = arc_textbook(t / l1, phi, s, model_dsl::SoftEndFrame::NoTwist);
                    worst_printed = worst_printed.max((tb[(0, 3)] - want.x).abs() / want.x.abs());
                }
            }
        }
        eprintln!(
            "theta {t:e}: reference p_x relative error {worst:.1e} (bound 1e-15); printed form {worst_printed:.1e}"
        );
    }
}

/// Check 1: every dynamics output is finite in f64 and f32 at every state (the
/// near-straight bending angles, the generic ones, and 1e-30, whose squares underflow in f32).
#[test]
fn all_outputs_finite() {
    let mut rng = Rng(0x57a1_0002);
    for case in [pneumatic(), hybrid()] {
        let fams = families(&case, &mut rng);
        let mut count = 0;
        for (label, fam) in &fams {
            for &t in THETAS.iter().chain(&[1e-30]) {
                let q = fam(t);
                let (_, qd) = velocity(&case, &mut rng);
                let qdd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0)).component_mul(&case.scale);
                let tau = DVector::from_fn(4, |_, _| rng.range(-0.01, 0.01));
                let k = &case.k64;
                let (q, qd, qdd, tau) = (arr(&q), arr(&qd), arr(&qdd), arr(&tau));
                let mut v: Vec<f64> = Vec::new();
                v.extend((k.mass_matrix)(&q).as_flattened());
                v.extend((k.gravity)(&q));
                v.extend((k.coriolis_vector)(&q, &qd));
                v.extend((k.coriolis_matrix)(&q, &qd).as_flattened());
                v.extend((k.christoffel)(&q).as_flattened());
                v.extend((k.inverse_dynamics)(&q, &qd, &qdd));
                v.extend((k.forward_dynamics)(&q, &qd, &tau));
                v.push((k.kinetic_energy)(&q, &qd));
                v.push((k.potential_energy)(&q));
                assert!(
                    v.iter().all(|x| x.is_finite()),
                    "{} {label} theta {t}: f64 {v:?}",
                    case.name
                );
                let k = &case.k32;
                let f = |a: [f64; 4]| -> [f32; 4] { a.map(|x| x as f32) };
                let (q, qd, qdd, tau) = (f(q), f(qd), f(qdd), f(tau));
                let mut v: Vec<f32> = Vec::new();
                v.extend((k.mass_matrix)(&q).as_flattened());
                v.extend((k.gravity)(&q));
                v.extend((k.coriolis_vector)(&q, &qd));
                v.extend((k.coriolis_matrix)(&q, &qd).as_flattened());
                v.extend((k.christoffel)(&q).as_flattened());
                v.extend((k.inverse_dynamics)(&q, &qd, &qdd));
                v.extend((k.forward_dynamics)(&q, &qd, &tau));
                v.push((k.kinetic_energy)(&q, &qd));
                v.push((k.potential_energy)(&q));
                assert!(
                    v.iter().all(|x| x.is_finite()),
                    "{} {label} theta {t}: f32 {v:?}",
                    case.name
                );
                count += 1;
            }
        }
        eprintln!("{}: {count} states finite in f64 and f32", case.name);
    }
}

/// The Christoffel symbols are the ones of the Coriolis matrix, `C_kj =
/// sum_i c_ijk qd_i`, and symmetric in `i, j`, at every state of
/// [`all_outputs_finite`] (f64). `C` itself is tied to the reference by
/// `C qd` ([`dynamics_match_reference`]); the rigid models' symbols are
/// compared with differenced reference mass matrices in
/// `symbolic_vs_reference.rs`. Both sides are f64 evaluations of the same
/// symbolic quantity through different expressions (a few thousand
/// operations each): 1e-13 of the largest `sum_i |c_ijk qd_i|`, about 1000
/// ulp (measured: 2.5e-16); the symmetry likewise, relative.
#[test]
fn christoffel_symbols_contract_to_the_coriolis_matrix() {
    let mut rng = Rng(0x57a1_0003);
    for case in [pneumatic(), hybrid()] {
        for (label, fam) in &families(&case, &mut rng) {
            for &t in THETAS.iter().chain(&[1e-30]) {
                let q = arr(&fam(t));
                let qd = arr(&velocity(&case, &mut rng).1);
                let c = (case.k64.christoffel)(&q);
                let cm = (case.k64.coriolis_matrix)(&q, &qd);
                let terms = |k: usize, j: usize| (0..4).map(move |i| c[i][j * 4 + k] * qd[i]);
                let scale = (0..16)
                    .map(|kj| terms(kj / 4, kj % 4).map(f64::abs).sum::<f64>())
                    .fold(0.0, f64::max);
                for k in 0..4 {
                    for j in 0..4 {
                        let sum: f64 = terms(k, j).sum();
                        assert!(
                            (cm[k][j] - sum).abs() <= 1e-13 * scale,
                            "{} {label} theta {t}: C[{k}][{j}] = {} vs sum_i c_i{j}{k} qd_i = {sum}",
                            case.name,
                            cm[k][j]
                        );
                        for i in 0..4 {
                            let (a, b) = (c[i][j * 4 + k], c[j][i * 4 + k]);
                            assert!(
                                (a - b).abs() <= 1e-13 * a.abs().max(b.abs()),
                                "{} c_{i}{j}{k} {a} vs c_{j}{i}{k} {b}",
                                case.name
                            );
                        }
                    }
                }
            }
        }
    }
}

/// Check 2: D, G and C qd against the reference (module docs) at every state (all
/// bending angles, every family), each entry within its propagated
/// finite-difference bound plus `GEN` of its magnitude (the bounds are 1e-10 to
/// 1e-7 of the magnitudes; printed). Also: `D` exactly symmetric and positive
/// definite (Cholesky); `T = 1/2 u^T D_u u` within `1/2 |u|^T (D bound) |u|` of
/// the reference's; `V` within `EPS_V + GEN |V|` of the reference potential.
#[test]
fn dynamics_match_reference() {
    let mut rng = Rng(0x57a1_0003);
    for case in [pneumatic(), hybrid()] {
        let fams = families(&case, &mut rng);
        for &t in &THETAS {
            let mut worst = [(0.0f64, 0.0f64); 3];
            let mut worst_bound = [0.0f64; 3];
            for (label, fam) in &fams {
                let q = fam(t);
                let (u, qd) = velocity(&case, &mut rng);
                let r = reference(&case, &q, &u);
                let (d, g, c) = generated(&case, &q, &u);
                let checks = [
                    (
                        d.as_slice(),
                        r.d.as_slice(),
                        r.d_bound.as_slice(),
                        r.d_mag.as_slice(),
                        "D",
                    ),
                    (
                        g.as_slice(),
                        r.g.as_slice(),
                        r.g_bound.as_slice(),
                        r.g_mag.as_slice(),
                        "G",
                    ),
                    (
                        c.as_slice(),
                        r.c.as_slice(),
                        r.c_bound.as_slice(),
                        r.c_mag.as_slice(),
                        "C qd",
                    ),
                ];
                for (i, (got, want, bound, mag, what)) in checks.iter().enumerate() {
                    let (rb, rel) = ratio(got, want, bound, mag);
                    assert!(
                        rb <= 1.0,
                        "{} {label} theta {t}: {what} off by {rb:.2} bounds\n got {got:?}\nwant {want:?}\nbound {bound:?}",
                        case.name
                    );
                    worst[i] = (worst[i].0.max(rb), worst[i].1.max(rel));
                    let scale = mag.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
                    let bmax = bound
                        .iter()
                        .zip(mag.iter())
                        .fold(0.0f64, |a, (b, m)| a.max(b + GEN * m));
                    worst_bound[i] = worst_bound[i].max(bmax / scale);
                }
                let dq = dmat((case.k64.mass_matrix)(&arr(&q)));
                assert_eq!(dq, dq.transpose(), "D not symmetric");
                assert!(nalgebra::Cholesky::new(dq.clone()).is_some(), "D not SPD at {q}");
                // energies: T relative to D's bound (T = 1/2 u^T D_u u)
                let tk = (case.k64.kinetic_energy)(&arr(&q), &arr(&qd));
                let tr = 0.5 * (u.transpose() * &r.d * &u)[0];
                let tb = 0.5 * (u.abs().transpose() * (&r.d_bound + GEN * &r.d_mag) * u.abs())[0];
                assert!(
                    (tk - tr).abs() <= tb,
                    "{} {label} theta {t}: T {tk} vs {tr} (bound {tb:e})",
                    case.name
                );
                // V: the reference potential's rounding EPS_V plus GEN of the terms
                let vk = (case.k64.potential_energy)(&arr(&q));
                let vr = potential(&case.m, &q);
                assert!(
                    (vk - vr).abs() <= EPS_V + GEN * vr.abs(),
                    "{} V {vk} vs {vr}",
                    case.name
                );
            }
            eprintln!(
                "{} theta {t:e}: max error/bound D {:.2e} G {:.2e} Cqd {:.2e}; error/magnitude D {:.1e} G {:.1e} Cqd {:.1e} \
                 (bounds up to {:.1e} {:.1e} {:.1e} of the magnitude)",
                case.name,
                worst[0].0,
                worst[1].0,
                worst[2].0,
                worst[0].1,
                worst[1].1,
                worst[2].1,
                worst_bound[0],
                worst_bound[1],
                worst_bound[2]
            );
        }
    }
}

/// Pneumatic finger at `Delta = 0` by hand. A point at arc `s` of a straight
/// section of length `L` (d = 1) moves, to first order in `Delta`, by
/// `s^2/(2L) (Delta_x, Delta_y, 0)` (`(1 - cos(theta s/L))/(theta/L) = theta s^2/(2L) + O(theta^3)`)
/// and the section's end frame turns by the rotation vector `(-Delta_y, Delta_x, 0)`
/// (`Rz(phi) Ry(theta) Rz(-phi)`, the rotation by `theta` about `(-sin phi, cos phi, 0)`).
/// So a section-1 point has `J = s^2/(2 L1) [e_x, e_y, 0, 0]`, and a
/// section-2 point at `s` has `J = [(L1/2 + s) e_x, (L1/2 + s) e_y, s^2/(2 L2) e_x, s^2/(2 L2) e_y]`
/// (`e_y x (s e_z) = s e_x`, `-e_x x (s e_z) = s e_y`). With gravity `-9.81 e_x`,
/// `G = 9.81 sum m J^T e_x` (the elastic gradient `EI Delta / L` vanishes);
/// with 2 Gauss-Legendre points (exact for these quadratics)
/// `G_dx1 = 9.81 (m1 L1/6 + m2 (L1 + L2)/2)`, `G_dx2 = 9.81 m2 L2/6`, `G_dy = 0`.
/// And `C qd = 0`: at the straight configuration every point's acceleration of
/// the motion `q + t qd` is along `e_z` (`d^2/dt^2` of `s sinc(theta s/L)`, the
/// centripetal `[w]x^2 (s e_z) = -|w|^2 s e_z` and the Coriolis `2 w x p2'` of two
/// vectors in the x-y plane), while every `J` column is in the x-y plane.
fn pneumatic_straight_by_hand() -> (DMatrix<f64>, DVector<f64>) {
    // masses and lengths as in models/soft_pneumatic_finger.toml
    let (m1, m2, l1, l2, g) = (0.04467, 0.01564, 0.063, 0.056, 9.81);
    let a = 1.0 / 3f64.sqrt();
    let mut d = DMatrix::zeros(4, 4);
    let mut gv = DVector::<f64>::zeros(4);
    for x in [-a, a] {
        // section 1
        let s = l1 * (1.0 + x) / 2.0;
        let j = s * s / (2.0 * l1);
        let mass = m1 / 2.0;
        d[(0, 0)] += mass * j * j;
        d[(1, 1)] += mass * j * j;
        gv[0] += g * mass * j;
        // section 2
        let s = l2 * (1.0 + x) / 2.0;
        let (j1, j2) = (l1 / 2.0 + s, s * s / (2.0 * l2));
        let mass = m2 / 2.0;
        for (i1, i2) in [(0, 2), (1, 3)] {
            d[(i1, i1)] += mass * j1 * j1;
            d[(i1, i2)] += mass * j1 * j2;
            d[(i2, i1)] += mass * j1 * j2;
            d[(i2, i2)] += mass * j2 * j2;
        }
        gv[0] += g * mass * j1;
        gv[2] += g * mass * j2;
    }
    let closed: [f64; 4] = [g * (m1 * l1 / 6.0 + m2 * (l1 + l2) / 2.0), 0.0, g * m2 * l2 / 6.0, 0.0];
    for i in 0..4 {
        assert!(
            (gv[i] - closed[i]).abs() <= 1e-15 * closed[0],
            "quadrature vs closed form {i}"
        );
    }
    (d, gv)
}

/// Hybrid finger at `Delta = 0` by hand, any `q1`, `dl` (`l = L0 + dl`). In the
/// axes `B = Rz(q1)`: the knuckle frame (standard DH `Rz(q1) Tx(a) Rx(90 deg)`,
/// `a = 30 mm`) has axes `x_k = e_x`, `y_k = e_z`, `z_k = -e_y`; a segment point at
/// `s = f l` is at `a e_x + s z_k` with columns `d/dq1 = e_z x p = (s, a, 0)`,
/// `d/dDx = s^2/(2 l d) x_k`, `d/dDy = s^2/(2 l d) y_k`, `d/ddl = f z_k`; the
/// tip (15 mm beyond the end, `t`) `(l + t, a, 0)`, `(l/2 + t)/d x_k`,
/// `(l/2 + t)/d y_k`, `z_k`, its angular columns `e_z`, `y_k / d`, `-x_k / d`, 0
/// (isotropic 1e-8 kg m^2); the knuckle's centre `(a - 15 mm) e_x` moves by
/// `(0, 15 mm, 0) q1d`, turning about `y_k` (7.5e-7 kg m^2). Gravity `-9.81 e_z`
/// (= `y_k`): only `Dy` lifts anything, so
/// `G = (0, 0, 9.81 (sum m_i s_i^2/(2 l d) + m_tip (l/2 + t)/d), k_e dl)`
/// (the bending energy `EI |Delta|^2/(2 d^2 l)` and its slopes vanish at Delta = 0).
fn hybrid_straight_by_hand(dl: f64) -> (DMatrix<f64>, DVector<f64>) {
    let (a, d, t, g) = (0.03, H_D, 0.015, 9.81);
    let (m_soft, m_tip, i_tip, m_kn, c_kn, iyy_kn, ke) = (0.020, 0.005, 1e-8, 0.010, 0.015, 7.5e-7, 200.0);
    let l = H_L0 + dl;
    let c = 1.0 / (2.0 * l * d);
    let r = (3.0f64 / 5.0).sqrt();
    let mut dm = DMatrix::zeros(4, 4);
    let mut gv = DVector::zeros(4);
    let mut add = |mass: f64, cols: [Vector3<f64>; 4]| {
        for i in 0..4 {
            for j in 0..4 {
                dm[(i, j)] += mass * cols[i].dot(&cols[j]);
            }
        }
    };
    for (x, w) in [(-r, 5.0 / 9.0), (0.0, 8.0 / 9.0), (r, 5.0 / 9.0)] {
        let f = (1.0 + x) / 2.0;
        let s = f * l;
        let mass = m_soft * w / 2.0;
        add(
            mass,
            [
                Vector3::new(s, a, 0.0),
                Vector3::new(c * s * s, 0.0, 0.0),
                Vector3::new(0.0, 0.0, c * s * s),
                Vector3::new(0.0, -f, 0.0),
            ],
        );
        gv[2] += g * mass * c * s * s;
    }
    let e = (l / 2.0 + t) / d;
    add(
        m_tip,
        [
            Vector3::new(l + t, a, 0.0),
            Vector3::new(e, 0.0, 0.0),
            Vector3::new(0.0, 0.0, e),
            Vector3::new(0.0, -1.0, 0.0),
        ],
    );
    add(
        i_tip,
        [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 0.0, 1.0 / d),
            Vector3::new(-1.0 / d, 0.0, 0.0),
            Vector3::zeros(),
        ],
    );
    dm[(0, 0)] += m_kn * c_kn * c_kn + iyy_kn;
    gv[2] += g * m_tip * e;
    gv[3] = ke * dl;
    let closed = g * (m_soft * l / (6.0 * d) + m_tip * e);
    assert!((gv[2] - closed).abs() <= 1e-15 * closed, "quadrature vs closed form");
    (dm, gv)
}

/// Check 3 (limits): the values at `Delta = 0` equal the straight-rod limits by hand
/// (`pneumatic_straight_by_hand`, `hybrid_straight_by_hand`), in scaled
/// coordinates: the hand formulas are sums of a few exact products (relative
/// error ~1e-15), the generated values carry `GEN` of their magnitude, so
/// `|got - hand| <= 2 GEN max|hand|` (D, G), and for the pneumatic `C qd`,
/// whose exact value is 0, `<= GEN` of the reference's term magnitude
/// `sum |J| |m a|`. The reference agrees with the hand values within its bounds
/// too (a check of the derivation by an independent route).
#[test]
fn straight_limits_by_hand() {
    let mut rng = Rng(0x57a1_0004);
    let cases = [pneumatic(), hybrid()];
    for (ci, case) in cases.iter().enumerate() {
        for rep in 0..5 {
            let (q, (dh, gh)) = if ci == 0 {
                (DVector::zeros(4), pneumatic_straight_by_hand())
            } else {
                let dl = if rep == 0 { 0.0 } else { rng.range(-0.01, 0.02) };
                (hyb_q(rng.range(-1.0, 1.0), 0.0, 0.0, dl), hybrid_straight_by_hand(dl))
            };
            let sm = DMatrix::from_diagonal(&case.scale);
            let (dh, gh) = (&sm * dh * &sm, gh.component_mul(&case.scale));
            let (u, _) = velocity(case, &mut rng);
            let (d, g, c) = generated(case, &q, &u);
            let r = reference(case, &q, &u);
            let (dmax, gmax) = (dh.abs().max(), gh.abs().max());
            let (ed, eg) = ((&d - &dh).abs().max(), (&g - &gh).abs().max());
            eprintln!(
                "{} at Delta = 0: |D - hand| {:.1e} of max |D| {dmax:.2e}; |G - hand| {:.1e} of max |G| {gmax:.2e}; \
                 max |C qd| {:.1e} of magnitude {:.1e}",
                case.name,
                ed / dmax,
                eg / gmax,
                c.abs().max(),
                r.c_mag.max()
            );
            assert!(ed <= 2.0 * GEN * dmax, "{}: D\n{d}\nhand\n{dh}", case.name);
            assert!(eg <= 2.0 * GEN * gmax, "{}: G {g} hand {gh}", case.name);
            if ci == 0 {
                for i in 0..4 {
                    assert!(c[i].abs() <= GEN * r.c_mag[i], "C qd at straight: {c} ({})", r.c_mag);
                }
            }
            // the reference reproduces the hand values within its own bounds
            for i in 0..16 {
                assert!(
                    (r.d[i] - dh[i]).abs() <= r.d_bound[i],
                    "reference D vs hand: {}\n{dh}",
                    r.d
                );
            }
            for i in 0..4 {
                assert!(
                    (r.g[i] - gh[i]).abs() <= r.g_bound[i],
                    "reference G vs hand: {} {gh}",
                    r.g
                );
            }
        }
    }
}

/// Crude bounds on the k-th derivative (1 <= k <= 3) of D_u, G_u, C_u along the
/// bending of the states (scaled units), from the bounds `5^n R_TOT` on any
/// n-th (mixed) derivative of a position along directions with components
/// `<= 1` (module docs), by Leibniz: `D = sum m J^T J`:
/// `m_tot 2^k 5^(k+2) R_TOT^2` (+ the same with the rotation bounds times the
/// rigid inertias, below 1e-6 kg m^2); `G`: `m_tot |g| 5^(k+1) R_TOT` plus the
/// elastic part (along the bending the elastic energy is quadratic: its gradient's
/// slope `EI / l <= 0.8 N m`, higher derivatives 0; 5 N m covers it); `C qd = sum J^T m a`:
/// `m_tot 2^k 5^(k+3) R_TOT^2`, taken 4 times larger (+ the rigid inertias' share).
/// `m_tot <= 0.055 kg` for both models.
fn derivative_bounds(k: i32) -> [f64; 3] {
    let (m_tot, g) = (0.055, 9.81);
    let two = 2f64.powi(k);
    [
        m_tot * two * RATE.powi(k + 2) * R_TOT * R_TOT + 1e-6 * two * RATE.powi(k + 2),
        m_tot * g * RATE.powi(k + 1) * R_TOT + 5.0,
        4.0 * m_tot * two * RATE.powi(k + 3) * R_TOT * R_TOT + 4e-6 * two * RATE.powi(k + 3),
    ]
}

/// Check 3 (continuity): continuity (and smoothness) across the straight configuration: along
/// each family `theta -> q(theta)` with `u` fixed, for `delta` = 1e-12 and 1e-8,
/// `X(delta) - X(0) = delta X'(0) + delta^2 X''/2` with `X'(0)` estimated by
/// `(X(h) - X(-h))/(2h)`, `h = 1e-4` (truncation `h^2 X'''/6`), so
/// `|X(delta) - X(0) - delta (X(h) - X(-h))/(2h)|` is at most
/// `delta^2 M2/2 + delta h^2 M3/6 + (2 + delta/h) GEN mag` with `M2`, `M3` from [`derivative_bounds`]. This
/// catches a jump, a kink (`|Delta|` terms: the symmetric difference cancels
/// them) or an inaccurate branch near 0 far below the O(1e-8) changes allowed.
/// The slope itself is within its bound `M1` (so `|X(1e-8) - X(0)|` is at most
/// `1e-8 M1` plus the above: a change of O(1e-8); the plain differences `|X(1e-8) - X(0)| / mag`
/// are printed). With [`straight_limits_by_hand`] (X(0) within 2e-13 of the hand
/// limit) and [`dynamics_match_reference`] at `theta = 1e-4` (which pins the
/// slope to ~1e-6 of the magnitude, i.e. `delta` times that), this fixes the
/// values at 1e-12 and 1e-8 to about 1e-13 of their magnitudes.
#[test]
fn continuous_across_straight() {
    let mut rng = Rng(0x57a1_0005);
    let h = 1e-4;
    for case in [pneumatic(), hybrid()] {
        let fams = families(&case, &mut rng);
        let (m1, m2, m3) = (derivative_bounds(1), derivative_bounds(2), derivative_bounds(3));
        let mut worst = [0.0f64; 3];
        let mut plain = [0.0f64; 3];
        for (label, fam) in &fams {
            let (u, _) = velocity(&case, &mut rng);
            let x = |t: f64| {
                let (d, g, c) = generated(&case, &fam(t), &u);
                [d.as_slice().to_vec(), g.as_slice().to_vec(), c.as_slice().to_vec()]
            };
            let r = reference(&case, &fam(0.0), &u);
            let mags = [r.d_mag.max(), r.g_mag.max(), r.c_mag.max()];
            let (x0, xp, xm) = (x(0.0), x(h), x(-h));
            for delta in [1e-12, 1e-8] {
                let xd = x(delta);
                for w in 0..3 {
                    let bound =
                        delta * delta * m2[w] / 2.0 + delta * h * h * m3[w] / 6.0 + (2.0 + delta / h) * GEN * mags[w];
                    for i in 0..x0[w].len() {
                        let slope = (xp[w][i] - xm[w][i]) / (2.0 * h);
                        assert!(
                            slope.abs() <= m1[w],
                            "{} {label} [{w}][{i}]: slope {slope} above its bound {}",
                            case.name,
                            m1[w]
                        );
                        let e = (xd[w][i] - x0[w][i] - delta * slope).abs();
                        assert!(
                            e <= bound,
                            "{} {label} [{w}][{i}] delta {delta}: X(0) {} X(delta) {} slope {slope} (error {e:e} > {bound:e})",
                            case.name,
                            x0[w][i],
                            xd[w][i]
                        );
                        worst[w] = worst[w].max(e / bound);
                        if delta == 1e-8 {
                            plain[w] = plain[w].max((xd[w][i] - x0[w][i]).abs() / mags[w]);
                        }
                    }
                }
            }
        }
        eprintln!(
            "{}: first-order continuity error/bound D {:.1e} G {:.1e} Cqd {:.1e}; |X(1e-8) - X(0)|/mag D {:.1e} G {:.1e} Cqd {:.1e}",
            case.name, worst[0], worst[1], worst[2], plain[0], plain[1], plain[2]
        );
    }
}

/// Check 4: forward dynamics inverts inverse dynamics at every state: `qdd` random
/// (scaled, `|u_dd| <= 1`), `tau = ID(q, qd, qdd)`, `back = FD(q, qd, tau)`.
/// Error analysis: ID rounds `tau` within `GEN mag` (`mag`: the sum of the
/// absolute values of `D qdd`, `C qd`, `G`, `c qd`), FD evaluates `tau - C qd -
/// G - c qd` within as much and solves; so the torque-space residual
/// `D_u (u_back - u_dd)` is within `2 GEN mag_u` (conditioning-free, asserted),
/// and the forward error `|u_back - u_dd|` within
/// `1e-10 |u_dd| + |D_u^-1|_2 2 GEN |mag_u|_2` (asserted). The first term is
/// a 1e-10 relative target; the second is unavoidable where the elastic torque dwarfs
/// the inertial one (pneumatic, a section bent 0.7 rad: `EI theta / L ~ 0.55 N m`
/// against `|D qdd| ~ 4e-5 N m`, `|D_u^-1| ~ 2e6`: one ulp of `tau`, 1.1e-16 * 0.55,
/// alone moves `qdd` by ~1.2e-10). The printed f64 LU solve of the same
/// equations (generated D, C qd, G) shows that level is intrinsic, not the kernel's.
/// And `ID = D qdd + C qd + G + c qd` (viscous damping `c` of the segments on
/// their deformation coordinates, from the IR by `soft_damping`) within
/// `10 GEN mag` (four kernels, each within GEN).
#[test]
fn forward_inverts_inverse() {
    let mut rng = Rng(0x57a1_0006);
    for case in [pneumatic(), hybrid()] {
        let damping = soft_damping(&case.m);
        let fams = families(&case, &mut rng);
        let (mut worst_fd, mut worst_lu, mut worst_res, mut worst_id, mut worst_ulp) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let (mut worst_inner, mut n_inner) = (0.0f64, 0);
        let sm = DMatrix::from_diagonal(&case.scale);
        for (label, fam) in &fams {
            for &t in &THETAS {
                let q = fam(t);
                let (_, qd) = velocity(&case, &mut rng);
                let udd = DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0));
                let qdd = udd.component_mul(&case.scale);
                let k = &case.k64;
                let tau = (k.inverse_dynamics)(&arr(&q), &arr(&qd), &arr(&qdd));
                let back = dvec((k.forward_dynamics)(&arr(&q), &arr(&qd), &tau));
                let ub = back.component_div(&case.scale);
                // the terms of the equations of motion
                let d = dmat((k.mass_matrix)(&arr(&q)));
                let c = dvec((k.coriolis_vector)(&arr(&q), &arr(&qd)));
                let g = dvec((k.gravity)(&arr(&q)));
                let damp = damping.component_mul(&qd);
                let mag = d.abs() * qdd.abs() + c.abs() + g.abs() + damp.abs();
                let mag_u = mag.component_mul(&case.scale);
                let du = &sm * &d * &sm;
                let dinv = du.clone().try_inverse().expect("D invertible");
                let dinv_norm = dinv.norm(); // Frobenius >= spectral
                                             // torque-space residual
                let res = &du * (&ub - &udd);
                for i in 0..4 {
                    assert!(
                        res[i].abs() <= 2.0 * GEN * mag_u.max(),
                        "{} {label} theta {t}: residual {res} (mag {mag_u})",
                        case.name
                    );
                }
                worst_res = worst_res.max(res.abs().max() / mag_u.max());
                // forward error
                let e = (&ub - &udd).abs().max() / udd.abs().max();
                let cond_term = dinv_norm * 2.0 * GEN * mag_u.norm() / udd.abs().max();
                assert!(
                    e <= 1e-10 + cond_term,
                    "{} {label} theta {t}: FD(ID(qdd)) {back} vs {qdd} ({e:e}, conditioning term {cond_term:e})",
                    case.name
                );
                worst_fd = worst_fd.max(e);
                worst_ulp = worst_ulp.max(dinv_norm * f64::EPSILON / 2.0 * mag_u.norm() / udd.abs().max());
                if e > 1e-10 {
                    n_inner += 1;
                }
                worst_inner = worst_inner.max(e);
                // the same equations solved by LU in f64
                let rhs = dvec(tau) - &c - &g - &damp;
                let lu = d.clone().lu().solve(&rhs).expect("LU");
                worst_lu = worst_lu.max((lu - &qdd).component_div(&case.scale).abs().max() / udd.abs().max());
                // inverse dynamics = D qdd + C qd + G + c qd
                let want = &d * &qdd + &c + &g + &damp;
                for i in 0..4 {
                    let e = (tau[i] - want[i]).abs();
                    worst_id = worst_id.max(e / mag[i].max(1e-300));
                    assert!(
                        e <= 10.0 * GEN * mag[i],
                        "{} {label} theta {t}: ID {tau:?} vs {want}",
                        case.name
                    );
                }
            }
        }
        eprintln!(
            "{}: FD(ID) forward error {worst_fd:.1e} ({n_inner} states above 1e-10, max {worst_inner:.1e}); LU of the same \
             equations {worst_lu:.1e}; one-ulp-of-tau estimate |D_u^-1| eps/2 |mag_u| up to {worst_ulp:.1e}; torque residual \
             {worst_res:.1e} of mag (bound {:.0e}); ID vs D qdd + C qd + G + c qd {worst_id:.1e} (bound {:.0e})",
            case.name,
            2.0 * GEN,
            10.0 * GEN
        );
    }
}

/// f32 kernels against f64 at the same (f32-representable) states, so that
/// only the kernels' arithmetic differs: D, G, C qd, ID within
/// `GEN32 = 2^29 GEN = 5.4e-5` of their magnitudes (the f64 rounding analysis
/// scaled by the ratio of the unit roundoffs), and FD through its torque-space
/// residual `ID64(FD32(tau)) - tau` within `2 GEN32 mag`.
#[test]
fn f32_agrees_with_f64() {
    let gen32 = GEN * 2f64.powi(29);
    let mut rng = Rng(0x57a1_0007);
    for case in [pneumatic(), hybrid()] {
        let fams = families(&case, &mut rng);
        let s = &case.scale;
        let k = &case.k32;
        let f32q = |v: &DVector<f64>| v.map(|x| x as f32 as f64);
        for &t in &THETAS {
            let mut worst = [0.0f64; 5];
            for (label, fam) in &fams {
                let q = f32q(&fam(t));
                let (u, _) = velocity(&case, &mut rng);
                let qd = f32q(&u.component_mul(s));
                let u = qd.component_div(s);
                let r = reference(&case, &q, &u);
                let (d, g, c) = generated(&case, &q, &u);
                let sm = DMatrix::from_diagonal(s);
                let (qf, qdf) = (arr32(&q), arr32(&qd));
                let d32 = &sm * DMatrix::from_fn(4, 4, |i, j| (k.mass_matrix)(&qf)[i][j] as f64) * &sm;
                let g32 = DVector::from_fn(4, |i, _| (k.gravity)(&qf)[i] as f64).component_mul(s);
                let c32 = DVector::from_fn(4, |i, _| (k.coriolis_vector)(&qf, &qdf)[i] as f64).component_mul(s);
                let errs = [
                    (&d32 - &d).abs().max() / r.d_mag.max(),
                    (&g32 - &g).abs().max() / r.g_mag.max(),
                    (&c32 - &c).abs().max() / r.c_mag.max(),
                ];
                // inverse and forward dynamics
                let qdd = f32q(&DVector::from_fn(4, |_, _| rng.range(-1.0, 1.0)).component_mul(s));
                let tau64 = dvec((case.k64.inverse_dynamics)(&arr(&q), &arr(&qd), &arr(&qdd)));
                let tau32 = DVector::from_fn(4, |i, _| (k.inverse_dynamics)(&qf, &qdf, &arr32(&qdd))[i] as f64);
                let d64 = dmat((case.k64.mass_matrix)(&arr(&q)));
                let mag = (d64.abs() * qdd.abs()
                    + dvec((case.k64.coriolis_vector)(&arr(&q), &arr(&qd))).abs()
                    + dvec((case.k64.gravity)(&arr(&q))).abs())
                .component_mul(s);
                let e_id = (&tau32 - &tau64).component_mul(s).abs().max() / mag.max();
                let tau = f32q(&tau64);
                let a32 = DVector::from_fn(4, |i, _| (k.forward_dynamics)(&qf, &qdf, &arr32(&tau))[i] as f64);
                let back = dvec((case.k64.inverse_dynamics)(&arr(&q), &arr(&qd), &arr(&a32)));
                let e_fd = (&back - &tau).component_mul(s).abs().max() / mag.max();
                for (i, e) in errs.iter().chain(&[e_id]).enumerate() {
                    assert!(
                        *e <= gen32,
                        "{} {label} theta {t}: f32 quantity {i} off by {e:e} of its magnitude",
                        case.name
                    );
                }
                assert!(
                    e_fd <= 2.0 * gen32,
                    "{} {label} theta {t}: f32 FD residual {e_fd:e}",
                    case.name
                );
                for (w, e) in worst.iter_mut().zip(errs.iter().chain(&[e_id, e_fd])) {
                    *w = w.max(*e);
                }
            }
            eprintln!(
                "{} theta {t:e}: f32 vs f64 (of magnitude) D {:.1e} G {:.1e} Cqd {:.1e} ID {:.1e}, FD residual {:.1e} \
                 (bounds {gen32:.1e}, {:.1e})",
                case.name,
                worst[0],
                worst[1],
                worst[2],
                worst[3],
                worst[4],
                2.0 * gen32
            );
        }
    }
}
