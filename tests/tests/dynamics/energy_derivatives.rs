//! Derivative kernels of models given by their energies, against central
//! differences of equations of motion derived by hand here:
//!
//! * the double pendulum (no inputs): `d Q/dq`, `d Q/dqd`, `d qdd/dq`,
//!   `d qdd/dqd`, `M^-1` and `dM/dt`;
//! * the cart-pole (a force input on the cart): `d qdd/dq`, `d qdd/dqd`;
//! * a pendulum pushed by a horizontal force at its tip, whose input map
//!   `B(q) = [l cos th]` depends on the configuration (derived in memory
//!   through the library), so that `d qdd/dq` must include `d(B u)/dq`.
//!
//! Central differences with step `h` have truncation error
//! `h^2/6 |f'''|` and round-off `eps |f| / h`; with `h = 1e-5` and
//! entries and third derivatives of order 1..100 both stay below 1e-8,
//! which bounds the comparison (relative to `1 + |reference|`).

use generated::{cart_pole, double_pendulum};
use tests::sampling::Rng;

const H: f64 = 1e-5;
const FD_TOL: f64 = 1e-7;

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got:e}, want {want:e}"
    );
}

/// Central difference of `f` along coordinate `k` of `x`.
fn diff<const N: usize>(f: &dyn Fn([f64; 2]) -> [f64; N], x: [f64; 2], k: usize) -> [f64; N] {
    let (mut p, mut m) = (x, x);
    p[k] += H;
    m[k] -= H;
    let (fp, fm) = (f(p), f(m));
    core::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * H))
}

fn solve2(m: [[f64; 2]; 2], b: [f64; 2]) -> [f64; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        (b[0] * m[1][1] - m[0][1] * b[1]) / det,
        (m[0][0] * b[1] - m[1][0] * b[0]) / det,
    ]
}

/// Double pendulum (absolute angles, point masses), as in the model file:
/// `T = 1/2 (m1+m2) l1^2 th1_d^2 + k cos(th1-th2) th1_d th2_d + 1/2 m2 l2^2 th2_d^2`
/// with `k = m2 l1 l2`; the Euler-Lagrange equations give
/// `M = [[(m1+m2) l1^2, k cos D], [k cos D, m2 l2^2]]` (`D = th1 - th2`),
/// `C qd = [k sin D th2_d^2, -k sin D th1_d^2]`,
/// `G = [(m1+m2) g l1 sin th1, m2 g l2 sin th2]`.
mod dp {
    const M1: f64 = 1.0;
    const M2: f64 = 0.7;
    const L1: f64 = 0.5;
    const L2: f64 = 0.4;
    const G: f64 = 9.81;

    pub fn mass(q: [f64; 2]) -> [[f64; 2]; 2] {
        let k = M2 * L1 * L2 * (q[0] - q[1]).cos();
        [[(M1 + M2) * L1 * L1, k], [k, M2 * L2 * L2]]
    }

    /// `C qd + G`.
    pub fn bias(q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
        let ks = M2 * L1 * L2 * (q[0] - q[1]).sin();
        [
            ks * qd[1] * qd[1] + (M1 + M2) * G * L1 * q[0].sin(),
            -ks * qd[0] * qd[0] + M2 * G * L2 * q[1].sin(),
        ]
    }

    pub fn tau(q: [f64; 2], qd: [f64; 2], qdd: [f64; 2]) -> [f64; 2] {
        let (m, b) = (mass(q), bias(q, qd));
        [
            m[0][0] * qdd[0] + m[0][1] * qdd[1] + b[0],
            m[1][0] * qdd[0] + m[1][1] * qdd[1] + b[1],
        ]
    }

    pub fn fd(q: [f64; 2], qd: [f64; 2], tau: [f64; 2]) -> [f64; 2] {
        let b = bias(q, qd);
        super::solve2(mass(q), [tau[0] - b[0], tau[1] - b[1]])
    }
}

#[test]
fn double_pendulum_derivatives_match_central_differences_of_its_closed_form() {
    use double_pendulum::f64 as k;
    let mut rng = Rng::new(71);
    for _ in 0..100 {
        let q = [rng.angle(), rng.angle()];
        let qd = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let qdd = [rng.range(-5.0, 5.0), rng.range(-5.0, 5.0)];
        let tau = [rng.range(-5.0, 5.0), rng.range(-5.0, 5.0)];
        let (id_q, id_qd) = (k::inverse_dynamics_dq(&q, &qd, &qdd), k::inverse_dynamics_dqd(&q, &qd));
        let (fd_q, fd_qd) = (
            k::forward_dynamics_dq(&q, &qd, &tau),
            k::forward_dynamics_dqd(&q, &qd, &tau),
        );
        let mdot = k::mass_matrix_dot(&q, &qd);
        for c in 0..2 {
            let want = diff(&|x| dp::tau(x, qd, qdd), q, c);
            let want_d = diff(&|x| dp::tau(q, x, qdd), qd, c);
            let fwant = diff(&|x| dp::fd(x, qd, tau), q, c);
            let fwant_d = diff(&|x| dp::fd(q, x, tau), qd, c);
            // dM/dt = sum_c dM/dq_c qd_c: the derivative along qd
            let flat = |x: [f64; 2]| {
                let m = dp::mass(x);
                [m[0][0], m[0][1], m[1][0], m[1][1]]
            };
            for r in 0..2 {
                close(&format!("dQ/dq[{r}][{c}]"), id_q[r][c], want[r], FD_TOL);
                close(&format!("dQ/dqd[{r}][{c}]"), id_qd[r][c], want_d[r], FD_TOL);
                close(&format!("dqdd/dq[{r}][{c}]"), fd_q[r][c], fwant[r], FD_TOL);
                close(&format!("dqdd/dqd[{r}][{c}]"), fd_qd[r][c], fwant_d[r], FD_TOL);
                let along: f64 = (0..2).map(|j| diff(&flat, q, j)[2 * r + c] * qd[j]).sum();
                close(&format!("dM/dt[{r}][{c}]"), mdot[r][c], along, FD_TOL);
            }
        }
        // M^-1 M = 1, with the hand-derived M
        let (minv, m) = (k::mass_matrix_inverse(&q), dp::mass(q));
        for (r, row) in minv.iter().enumerate() {
            for c in 0..2 {
                let p: f64 = row.iter().zip(&m).map(|(a, mj)| a * mj[c]).sum();
                close(&format!("(M^-1 M)[{r}][{c}]"), p, if r == c { 1.0 } else { 0.0 }, 1e-12);
            }
        }
    }
}

/// Cart-pole, as in the model file: `M = [[mc+mp, mp l cos th], [mp l cos th,
/// mp l^2]]`, `C qd = [-mp l sin th th_d^2, 0]`, `G = [0, mp g l sin th]`,
/// the force `F` on the cart.
#[test]
fn cart_pole_forward_dynamics_derivatives_match_its_closed_form() {
    use cart_pole::f64 as k;
    const MC: f64 = 1.0;
    const MP: f64 = 0.1;
    const L: f64 = 0.5;
    const G: f64 = 9.81;
    let fd = |q: [f64; 2], qd: [f64; 2], f: f64| {
        let (s, c) = q[1].sin_cos();
        let m = [[MC + MP, MP * L * c], [MP * L * c, MP * L * L]];
        solve2(m, [f + MP * L * s * qd[1] * qd[1], -MP * G * L * s])
    };
    let mut rng = Rng::new(72);
    for _ in 0..100 {
        let q = [rng.range(-2.0, 2.0), rng.angle()];
        let qd = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let f = rng.range(-10.0, 10.0);
        let (dq, dqd) = (
            k::forward_dynamics_dq(&q, &qd, &[f]),
            k::forward_dynamics_dqd(&q, &qd, &[f]),
        );
        for c in 0..2 {
            let (w, wd) = (diff(&|x| fd(x, qd, f), q, c), diff(&|x| fd(q, x, f), qd, c));
            for r in 0..2 {
                close(&format!("dqdd/dq[{r}][{c}]"), dq[r][c], w[r], FD_TOL);
                close(&format!("dqdd/dqd[{r}][{c}]"), dqd[r][c], wd[r], FD_TOL);
            }
        }
    }
}

/// A pendulum (point mass `m` on a rod `l`, angle `th` from the downward
/// vertical, viscous damping `b`) pushed by a horizontal force `F` at its
/// tip: the force's virtual work `F l cos(th) dth` gives the input map
/// `B(q) = [l cos th]`, so
/// `th_dd = (F l cos th - m g l sin th - b th_d) / (m l^2)` and
/// `d th_dd / d th = (-F l sin th - m g l cos th) / (m l^2)`: the first term
/// is `d(B u)/dq`, which `-M^-1 dQ/dq` alone would miss.
#[test]
fn a_configuration_dependent_input_map_enters_the_forward_dynamics_derivative() {
    let src = r#"
[model]
name = "pushed_pendulum"

[params]
m = "0.8 kg"
l = "0.6 m"
g = "9.81 m/s^2"
b = "0.05 N*m*s/rad"

[joints]
th = "revolute"

[lagrangian]
kinetic = "0.5*m*l^2*th_d^2"
potential = "-m*g*l*cos(th)"
dissipation = "0.5*b*th_d^2"
inputs = ["F"]
input_map = [["l*cos(th)"]]

[outputs]
dynamics = ["forward_dynamics", "forward_dynamics_derivatives"]
"#;
    let model = model_dsl::load_str("pushed_pendulum.toml", src).unwrap_or_else(|e| panic!("{}", e.rendered));
    let d = codegen::internal::derive(&model).expect("derives");
    let kernel = |name: &str| d.kernels.iter().find(|k| k.name == name).expect("kernel");
    let (m, l, g, b) = (0.8, 0.6, 9.81, 0.05);
    let mut rng = Rng::new(73);
    for _ in 0..50 {
        let (th, thd, f) = (rng.angle(), rng.range(-3.0, 3.0), rng.range(-5.0, 5.0));
        let param = |name: &str| {
            let i = model.params.iter().position(|p| p.name == name).unwrap();
            (d.low.param_syms[i], model.params[i].value)
        };
        let names = ["m", "l", "g", "b"].map(param);
        let u = match &kernel("forward_dynamics_dq").args.last() {
            Some(codegen::internal::Arg::Array { syms, .. }) => syms[0],
            other => panic!("the force argument: {other:?}"),
        };
        let env = |s: codegen::sym::SymId| {
            if s == d.low.q[0] {
                th
            } else if s == d.low.qd[0] {
                thd
            } else if s == u {
                f
            } else {
                names.iter().find(|(p, _)| *p == Some(s)).map_or(f64::NAN, |x| x.1)
            }
        };
        let acc = (f * l * th.cos() - m * g * l * th.sin() - b * thd) / (m * l * l);
        close("qdd", kernel("forward_dynamics").eval(&d.cx, &env)[0], acc, 1e-12);
        let want = (-f * l * th.sin() - m * g * l * th.cos()) / (m * l * l);
        close(
            "dqdd/dq",
            kernel("forward_dynamics_dq").eval(&d.cx, &env)[0],
            want,
            1e-12,
        );
        let want_d = -b / (m * l * l);
        close(
            "dqdd/dqd",
            kernel("forward_dynamics_dqd").eval(&d.cx, &env)[0],
            want_d,
            1e-12,
        );
    }
}
