//! Models described by their energies (`[lagrangian]`), checked against
//! references that share nothing with the symbolic path:
//!
//! * the double pendulum and the cart-pole against their equations of
//!   motion derived by hand here from `T` and `V` (comments show the
//!   steps), at seeded random states;
//! * the planar 2-link arm from its energies against the same arm from its
//!   DH chain and link inertias (`planar_2link.toml`): `D`, `C`, `G`, `tau`
//!   agree to 1e-12;
//! * energy: the double pendulum conserves `T + V` under RK4 of its
//!   generated forward dynamics, with a drift that shrinks like `h^4`; the
//!   damped pendulum and the elastic-joint arm lose energy at the rate
//!   `2R` of their Rayleigh functions (hand-written here);
//! * the Euler-Lagrange residual (formed from `T` directly) vanishes on the
//!   accelerations of the forward dynamics (formed from `M` and its
//!   Christoffel symbols);
//! * the listing of the cart-pole's `M`, `C`, `G` (insta snapshot).
//!
//! Parameters are those of the model files, repeated here.

use codegen::internal::listing;
use generated::{cart_pole, double_pendulum, elastic_joint_arm, pendulum, planar_2link, planar_2link_energies};
use std::path::Path;
use tests::sampling::Rng;

/// Entries of size ~1..50 computed in f64 by a handful of operations:
/// 1e-12 relative to `1 + |reference|` leaves a margin of ~100 ulp.
const TOL: f64 = 1e-12;

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got:e}, want {want:e}"
    );
}

fn close_vec(what: &str, got: &[f64], want: &[f64], tol: f64) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        close(&format!("{what}[{i}]"), *g, *w, tol);
    }
}

fn state(rng: &mut Rng) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let q = [rng.angle(), rng.angle()];
    let qd = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
    let qdd = [rng.range(-5.0, 5.0), rng.range(-5.0, 5.0)];
    (q, qd, qdd)
}

fn mat_vec(m: &[[f64; 2]; 2], v: &[f64; 2]) -> [f64; 2] {
    [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]]
}

mod dp {
    pub const M1: f64 = 1.0;
    pub const M2: f64 = 0.7;
    pub const L1: f64 = 0.5;
    pub const L2: f64 = 0.4;
    pub const G: f64 = 9.81;
}

/// Double pendulum, absolute angles from the downward vertical, point masses.
/// With `D = th1 - th2` and `k = m2 l1 l2`:
/// `dT/dth1_d = (m1+m2) l1^2 th1_d + k cos D th2_d`, whose time derivative is
/// `(m1+m2) l1^2 th1_dd + k cos D th2_dd - k sin D (th1_d - th2_d) th2_d`;
/// `dT/dth1 = -k sin D th1_d th2_d`. Their difference gives row 1 below
/// (the `th1_d th2_d` terms cancel, leaving `k sin D th2_d^2`); row 2 by
/// symmetry with `dT/dth2 = +k sin D th1_d th2_d`. `G = dV/dq`.
fn dp_reference(q: [f64; 2], qd: [f64; 2]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    use dp::*;
    let d = q[0] - q[1];
    let k = M2 * L1 * L2;
    let m = [[(M1 + M2) * L1 * L1, k * d.cos()], [k * d.cos(), M2 * L2 * L2]];
    let cqd = [k * d.sin() * qd[1] * qd[1], -k * d.sin() * qd[0] * qd[0]];
    let g = [(M1 + M2) * G * L1 * q[0].sin(), M2 * G * L2 * q[1].sin()];
    (m, cqd, g)
}

#[test]
fn double_pendulum_matches_its_closed_form() {
    use double_pendulum::f64 as k;
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let (q, qd, qdd) = state(&mut rng);
        let (m, cqd, g) = dp_reference(q, qd);
        let gm = k::mass_matrix(&q);
        for i in 0..2 {
            close_vec("M", &gm[i], &m[i], TOL);
        }
        close_vec("C qd", &k::coriolis_vector(&q, &qd), &cqd, TOL);
        close_vec("C(q, qd) qd", &mat_vec(&k::coriolis_matrix(&q, &qd), &qd), &cqd, TOL);
        close_vec("G", &k::gravity(&q), &g, TOL);
        let mq = mat_vec(&m, &qdd);
        let tau = [mq[0] + cqd[0] + g[0], mq[1] + cqd[1] + g[1]];
        close_vec("tau", &k::inverse_dynamics(&q, &qd, &qdd), &tau, TOL);
        // M is well conditioned here (det >= m1 m2 l1^2 l2^2 > 0): 1e-10
        close_vec("qdd", &k::forward_dynamics(&q, &qd, &tau), &qdd, 1e-10);
        close_vec(
            "residual",
            &k::euler_lagrange_residual(&q, &qd, &qdd, &tau),
            &[0.0; 2],
            TOL * 50.0,
        );
        // Mdot - 2C is skew: x^T (Mdot - 2C) x = 0, Mdot by central differences
        let h = 1e-6;
        let (mp, mm) = (
            k::mass_matrix(&[q[0] + h * qd[0], q[1] + h * qd[1]]),
            k::mass_matrix(&[q[0] - h * qd[0], q[1] - h * qd[1]]),
        );
        let c = k::coriolis_matrix(&q, &qd);
        let x = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let mut quad = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                let mdot = (mp[i][j] - mm[i][j]) / (2.0 * h);
                quad += x[i] * (mdot - 2.0 * c[i][j]) * x[j];
            }
        }
        // central difference: O(h^2) ~ 1e-12 truncation, ~1e-10 round-off
        assert!(quad.abs() < 1e-8, "x^T (Mdot - 2C) x = {quad}");
    }
}

#[test]
fn double_pendulum_in_f32_follows_f64() {
    let mut rng = Rng::new(12);
    for _ in 0..50 {
        let (q, qd, qdd) = state(&mut rng);
        let f = |v: [f64; 2]| v.map(|x| x as f32);
        let a = double_pendulum::f64::inverse_dynamics(&q, &qd, &qdd);
        let b = double_pendulum::f32::inverse_dynamics(&f(q), &f(qd), &f(qdd));
        // a few dozen f32 operations on values ~10: 1e-4 relative
        for i in 0..2 {
            close("tau f32", f64::from(b[i]), a[i], 1e-4);
        }
    }
}

mod cp {
    pub const MC: f64 = 1.0;
    pub const MP: f64 = 0.1;
    pub const L: f64 = 0.5;
    pub const G: f64 = 9.81;
}

/// Cart-pole (Tedrake, *Underactuated Robotics*, 3.2, with `th` from the
/// downward vertical): `dT/dx_d = (mc+mp) x_d + mp l cos th th_d`, so
/// `d/dt = (mc+mp) x_dd + mp l cos th th_dd - mp l sin th th_d^2`, and
/// `dT/dx = 0`; `dT/dth_d = mp l cos th x_d + mp l^2 th_d`, so
/// `d/dt = mp l cos th x_dd - mp l sin th x_d th_d + mp l^2 th_dd`, and
/// `dT/dth = -mp l sin th x_d th_d`: the `x_d th_d` terms cancel.
/// `V = -mp g l cos th`. The force `F` acts on `x`.
#[test]
fn cart_pole_matches_its_closed_form() {
    use cart_pole::f64 as k;
    use cp::*;
    let mut rng = Rng::new(21);
    for _ in 0..200 {
        let (mut q, qd, qdd) = state(&mut rng);
        q[0] = rng.range(-2.0, 2.0);
        let (s, c) = q[1].sin_cos();
        let m = [[MC + MP, MP * L * c], [MP * L * c, MP * L * L]];
        let cqd = [-MP * L * s * qd[1] * qd[1], 0.0];
        let g = [0.0, MP * G * L * s];
        let gm = k::mass_matrix(&q);
        for i in 0..2 {
            close_vec("M", &gm[i], &m[i], TOL);
        }
        close_vec("C qd", &k::coriolis_vector(&q, &qd), &cqd, TOL);
        close_vec("G", &k::gravity(&q), &g, TOL);
        assert_eq!(k::input_map(&q), [[1.0], [0.0]]);
        // the pole is free: with F on the cart only, qdd solves
        // M qdd + C qd + G = [F, 0]
        let f = rng.range(-10.0, 10.0);
        let acc = k::forward_dynamics(&q, &qd, &[f]);
        let lhs = mat_vec(&m, &acc);
        close_vec(
            "M qdd + C qd + G",
            &[lhs[0] + cqd[0] + g[0], lhs[1] + cqd[1] + g[1]],
            &[f, 0.0],
            1e-10,
        );
        let mq = mat_vec(&m, &qdd);
        close_vec(
            "Q",
            &k::inverse_dynamics(&q, &qd, &qdd),
            &[mq[0] + cqd[0] + g[0], mq[1] + cqd[1] + g[1]],
            TOL,
        );
        close_vec(
            "residual",
            &k::euler_lagrange_residual(&q, &qd, &acc, &[f]),
            &[0.0; 2],
            1e-10,
        );
    }
}

/// The same arm from two descriptions that share only its parameters: the
/// DH chain with link inertias (COM Jacobians / Newton-Euler) and the
/// energies written out by hand in `planar_2link_energies.toml`.
#[test]
fn planar_2link_from_energies_equals_the_dh_model() {
    use planar_2link::f64 as dh;
    use planar_2link_energies::f64 as en;
    let mut rng = Rng::new(31);
    for _ in 0..200 {
        let (q, qd, qdd) = state(&mut rng);
        let (a, b) = (dh::mass_matrix(&q), en::mass_matrix(&q));
        for i in 0..2 {
            close_vec("D", &b[i], &a[i], TOL);
        }
        let (a, b) = (dh::coriolis_matrix(&q, &qd), en::coriolis_matrix(&q, &qd));
        for i in 0..2 {
            close_vec("C", &b[i], &a[i], TOL);
        }
        let (a, b) = (dh::christoffel(&q), en::christoffel(&q));
        for i in 0..2 {
            close_vec("c_ijk", &b[i], &a[i], TOL);
        }
        close_vec(
            "C qd",
            &en::coriolis_vector(&q, &qd),
            &dh::coriolis_vector(&q, &qd),
            TOL,
        );
        close_vec("G", &en::gravity(&q), &dh::gravity(&q), TOL);
        close_vec(
            "tau",
            &en::inverse_dynamics(&q, &qd, &qdd),
            &dh::inverse_dynamics(&q, &qd, &qdd),
            TOL,
        );
        let tau = dh::inverse_dynamics(&q, &qd, &qdd);
        close_vec(
            "qdd",
            &en::forward_dynamics(&q, &qd, &tau),
            &dh::forward_dynamics(&q, &qd, &tau),
            1e-10,
        );
        close("T", en::kinetic_energy(&q, &qd), dh::kinetic_energy(&q, &qd), TOL);
        close("V", en::potential_energy(&q), dh::potential_energy(&q), TOL);
    }
}

/// One classic RK4 step of `x' = f(x)` for `x = [q, qd]`.
fn rk4(f: &dyn Fn([f64; 4]) -> [f64; 4], x: [f64; 4], h: f64) -> [f64; 4] {
    let add = |a: [f64; 4], b: [f64; 4], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3]];
    let k1 = f(x);
    let k2 = f(add(x, k1, h / 2.0));
    let k3 = f(add(x, k2, h / 2.0));
    let k4 = f(add(x, k3, h));
    let mut out = x;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Largest `|E(t) - E(0)|` over 2 s of RK4 with step `h`, `tau = 0`.
fn double_pendulum_drift(x0: [f64; 4], h: f64) -> f64 {
    use double_pendulum::f64 as k;
    let f = |x: [f64; 4]| {
        let a = k::forward_dynamics(&[x[0], x[1]], &[x[2], x[3]], &[0.0; 2]);
        [x[2], x[3], a[0], a[1]]
    };
    let e = |x: [f64; 4]| k::kinetic_energy(&[x[0], x[1]], &[x[2], x[3]]) + k::potential_energy(&[x[0], x[1]]);
    let e0 = e(x0);
    let mut x = x0;
    let mut worst: f64 = 0.0;
    for _ in 0..(2.0 / h).round() as usize {
        x = rk4(&f, x, h);
        worst = worst.max((e(x) - e0).abs());
    }
    worst
}

/// RK4 is fourth order: its energy error over a fixed time is `O(h^4)`,
/// about `t w (w h)^4 E` for motion at frequency `w`. From 1 rad released
/// at rest, `w` is a few times `sqrt(g/l) ~ 5 rad/s`; with `h = 2 ms` the
/// bound `t w^5 h^4 E` with `w = 20 rad/s` is `1e-4 E` and the drift must
/// also shrink at least 8-fold (16 for exact fourth order) when `h` halves,
/// which a wrong force (a non-conservative term) would not do.
#[test]
fn double_pendulum_conserves_energy_under_rk4() {
    use dp::*;
    let x0 = [1.0, -0.5, 0.0, 0.0];
    let scale = (M1 + M2) * G * L1 + M2 * G * L2;
    let w: f64 = 20.0;
    for (h, next) in [(2e-3, 1e-3), (1e-3, 5e-4)] {
        let (a, b) = (double_pendulum_drift(x0, h), double_pendulum_drift(x0, next));
        let bound = 2.0 * w.powi(5) * h.powi(4) * scale;
        println!(
            "h = {h}: drift {a:.3e} J (bound {bound:.1e}), at h/2 {b:.3e} J, ratio {:.1}",
            a / b
        );
        assert!(a < bound, "drift {a} over the RK4 bound {bound} at h = {h}");
        assert!(a / b > 8.0, "drift {a} -> {b} when h halves: not fourth order");
    }
}

/// Energy loss of a damped model over 2 s of RK4 (h = 1 ms) agrees with
/// the dissipated work `int 2R dt` integrated alongside, and at every step
/// `dE/dt` (central difference of the generated `T + V` along the motion)
/// equals `-2R`.
fn check_dissipation(
    fd: &dyn Fn([f64; 2], [f64; 2]) -> [f64; 2],
    energy: &dyn Fn([f64; 2], [f64; 2]) -> f64,
    rayleigh: &dyn Fn([f64; 2]) -> f64,
    x0: [f64; 4],
) {
    let h = 1e-3;
    let f = |x: [f64; 4]| {
        let a = fd([x[0], x[1]], [x[2], x[3]]);
        [x[2], x[3], a[0], a[1]]
    };
    let e = |x: [f64; 4]| energy([x[0], x[1]], [x[2], x[3]]);
    let (e0, mut x, mut work) = (e(x0), x0, 0.0);
    for _ in 0..2000 {
        // dE/dt = d/ds E(q + s qd, qd + s qdd) at s = 0
        let xd = f(x);
        let s = 1e-6;
        let shifted = |sg: f64| {
            [
                x[0] + sg * xd[0],
                x[1] + sg * xd[1],
                x[2] + sg * xd[2],
                x[3] + sg * xd[3],
            ]
        };
        let de = (e(shifted(s)) - e(shifted(-s))) / (2.0 * s);
        let r2 = 2.0 * rayleigh([x[2], x[3]]);
        // O(s^2) truncation and ~1e-16 E / s round-off: 1e-7 absolute
        assert!((de + r2).abs() < 1e-7 * (1.0 + r2), "dE/dt = {de}, -2R = {}", -r2);
        // Simpson on the step for the dissipated work
        let xn = rk4(&f, x, h);
        let xm = rk4(&f, x, h / 2.0);
        work += h / 6.0 * (r2 + 4.0 * 2.0 * rayleigh([xm[2], xm[3]]) + 2.0 * rayleigh([xn[2], xn[3]]));
        x = xn;
    }
    let loss = e0 - e(x);
    println!("energy lost {loss:.6e} J, dissipated work {work:.6e} J");
    assert!(loss > 0.0, "a damped system gains energy");
    // RK4 and Simpson errors O(h^4) over 2 s: 1e-6 of the loss
    assert!((loss - work).abs() < 1e-6 * loss, "lost {loss}, dissipated {work}");
}

#[test]
fn damped_pendulum_loses_energy_at_twice_its_rayleigh_function() {
    use pendulum::f64 as k;
    let b = 0.02; // N m s/rad, R = 1/2 b th_d^2
                  // one coordinate: padded to the two-coordinate helper with a frozen second one
    check_dissipation(
        &|q, qd| [k::forward_dynamics(&[q[0]], &[qd[0]], &[0.0])[0], 0.0],
        &|q, qd| k::kinetic_energy(&[q[0]], &[qd[0]]) + k::potential_energy(&[q[0]]),
        &|qd| 0.5 * b * qd[0] * qd[0],
        [1.2, 0.0, 0.5, 0.0],
    );
}

#[test]
fn elastic_joint_arm_loses_energy_at_twice_its_rayleigh_function() {
    use elastic_joint_arm::f64 as k;
    let (bm, bs) = (0.01, 0.05);
    check_dissipation(
        &|q, qd| k::forward_dynamics(&q, &qd, &[0.0]),
        &|q, qd| k::kinetic_energy(&q, &qd) + k::potential_energy(&q),
        &|qd| 0.5 * bm * qd[1] * qd[1] + 0.5 * bs * (qd[0] - qd[1]).powi(2),
        [0.8, -0.3, 0.0, 2.0],
    );
    // its generated Rayleigh function is the one written in the file
    let mut rng = Rng::new(41);
    for _ in 0..20 {
        let (q, qd, _) = state(&mut rng);
        let want = 0.5 * bm * qd[1] * qd[1] + 0.5 * bs * (qd[0] - qd[1]).powi(2);
        close("R", k::dissipation_function(&q, &qd), want, TOL);
    }
}

#[test]
fn cart_pole_listing_of_m_c_g() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cart_pole.toml");
    let model = model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}", e.rendered));
    let d = codegen::internal::derive(&model).expect("derives");
    let text: Vec<String> = ["mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity"]
        .iter()
        .map(|name| {
            let k = d.kernels.iter().find(|k| k.name == *name).expect("kernel");
            listing::kernel(&d.cx, k)
        })
        .collect();
    insta::assert_snapshot!(text.join("\n"));
}

/// A DH model with energy terms: the planar 2-link arm plus a shoulder
/// flexure `k1 (1 - cos q1)`, an elbow spring `k2/2 (q2 - q20)^2` and the
/// Rayleigh function `b1/2 q1_d^2 + b2/2 q2_d^2`, against the plain DH arm
/// plus those terms' forces written out here.
#[test]
fn energy_terms_add_to_a_dh_model() {
    use generated::planar_2link_elastic::f64 as hy;
    use planar_2link::f64 as dh;
    let (k1, k2, q20, b1, b2) = (4.0, 6.0, 30f64.to_radians(), 0.2, 0.1);
    let mut rng = Rng::new(51);
    for _ in 0..200 {
        let (q, qd, qdd) = state(&mut rng);
        let spring = [k1 * q[0].sin(), k2 * (q[1] - q20)];
        let damper = [b1 * qd[0], b2 * qd[1]];
        let (a, b) = (dh::mass_matrix(&q), hy::mass_matrix(&q));
        for i in 0..2 {
            close_vec("D", &b[i], &a[i], TOL);
        }
        close_vec(
            "C qd",
            &hy::coriolis_vector(&q, &qd),
            &dh::coriolis_vector(&q, &qd),
            TOL,
        );
        let g = dh::gravity(&q);
        close_vec("G", &hy::gravity(&q), &[g[0] + spring[0], g[1] + spring[1]], TOL);
        let t = dh::inverse_dynamics(&q, &qd, &qdd);
        let want = [t[0] + spring[0] + damper[0], t[1] + spring[1] + damper[1]];
        close_vec("tau", &hy::inverse_dynamics(&q, &qd, &qdd), &want, TOL);
        close_vec("qdd", &hy::forward_dynamics(&q, &qd, &want), &qdd, 1e-10);
        let v = dh::potential_energy(&q) + k1 * (1.0 - q[0].cos()) + 0.5 * k2 * (q[1] - q20).powi(2);
        close("V", hy::potential_energy(&q), v, TOL);
    }
}

/// Every function and power of the expression language, lowered into the
/// engine and derived (`codegen/tests/corpus/valid/energy_functions.toml`),
/// against the front end's own numeric value of the formulas (`Formula::eval`,
/// which shares no code with the symbolic path): `G = dV/dq` by central
/// differences, and `M` by polarisation of `T`, exact for a quadratic form:
/// `M_ii = 2 T(e_i)`, `M_ij = T(e_i + e_j) - T(e_i) - T(e_j)`.
#[test]
fn functions_and_powers_lower_to_their_values() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../codegen/tests/corpus/valid/energy_functions.toml");
    let model = model_dsl::load_file(&p).unwrap_or_else(|e| panic!("{}", e.rendered));
    let d = codegen::internal::derive(&model).expect("derives");
    let en = model.energies.as_ref().expect("energies");
    let (t, v) = (en.kinetic.as_ref().unwrap(), en.potential.as_ref().unwrap());
    let ind_v = model.independent_joints();
    let ind = ind_v.as_slice();
    let kernel = |name: &str| d.kernels.iter().find(|k| k.name == name).expect("kernel");
    let m_param = model.params.iter().position(|p| p.name == "m").unwrap();
    let mut rng = Rng::new(61);
    for _ in 0..50 {
        let q = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let env = |s: codegen::sym::SymId| {
            if let Some(k) = d.low.q.iter().position(|&x| x == s) {
                q[k]
            } else if d.low.param_syms[m_param] == Some(s) {
                model.params[m_param].value
            } else {
                f64::NAN
            }
        };
        let at = |dq: [f64; 2]| {
            move |j: model_dsl::JointId| {
                let k = ind.iter().position(|&i| i == j).unwrap();
                q[k] + dq[k]
            }
        };
        let zero = |_: model_dsl::JointId| 0.0;
        let h = 1e-5;
        let g = kernel("gravity").eval(&d.cx, &env);
        for k in 0..2 {
            let mut e = [0.0; 2];
            e[k] = h;
            let vp = v.eval(&model, &at(e), &zero);
            e[k] = -h;
            let vm = v.eval(&model, &at(e), &zero);
            // O(h^2 V''') ~ 1e-10 truncation, 1e-16 V / h ~ 1e-11 round-off
            close(&format!("G[{k}]"), g[k], (vp - vm) / (2.0 * h), 1e-8);
        }
        let m = kernel("mass_matrix").eval(&d.cx, &env);
        let tq = |a: f64, b: f64| {
            let rate = move |j: model_dsl::JointId| if ind[0] == j { a } else { b };
            t.eval(&model, &at([0.0; 2]), &rate)
        };
        let want = [
            2.0 * tq(1.0, 0.0),
            tq(1.0, 1.0) - tq(1.0, 0.0) - tq(0.0, 1.0),
            tq(1.0, 1.0) - tq(1.0, 0.0) - tq(0.0, 1.0),
            2.0 * tq(0.0, 1.0),
        ];
        close_vec("M", &m, &want, TOL);
    }
}

/// Through the build.rs API: a Lagrangian model with a runtime parameter,
/// f32 only, compiles into a module with the energy model's kernels.
#[test]
fn build_api_compiles_a_lagrangian_model() {
    let dir = std::env::temp_dir().join(format!("modelc_lagrangian_build_{}", std::process::id()));
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cart_pole.toml");
    let files = codegen::Config::new()
        .out_dir(&dir)
        .precisions(&[codegen::Precision::F32])
        .runtime_params(&["mp"])
        .cargo_metadata(false)
        .compile(&[model])
        .unwrap_or_else(|e| panic!("{e}"));
    let text: String = files.iter().map(|f| std::fs::read_to_string(f).unwrap()).collect();
    for want in [
        "pub fn forward_dynamics(",
        "u: &[f32; 1],",
        "pub fn euler_lagrange_residual(",
        "pub fn input_map(",
        "pub mp: f32",
    ] {
        assert!(text.contains(want), "no `{want}` in the generated module");
    }
    assert!(!text.contains("f64"), "f32 only");
    std::fs::remove_dir_all(&dir).ok();
}
