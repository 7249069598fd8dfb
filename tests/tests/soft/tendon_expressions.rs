//! A tendon routed by `length` expressions (the routing element for
//! anything the pulley, pin and rolling elements do not describe), against
//! the same lengths written out in the test: `tendon_lengths` to 1e-15 m,
//! and `motor_jacobian` (`d p / d q = -(d l / d q) / r_spool`) against
//! central differences of those closed forms (step 1e-6 rad: truncation
//! `h^2 |l'''| / 6` below 1e-14 m, rounding `eps |l| / h` below 1e-11 m;
//! divided by the 6 mm spool, bound 1e-8).

use codegen::internal as generate;
use codegen::internal::{Arg, Kernel};
use tests::sampling::Rng;

const MODEL: &str = r#"
[model]
name = "tendon_expr"
units = { length = "mm", angle = "rad" }

[joints]
th1 = { kind = "revolute", limits = [-1, 1.5] }
th2 = { kind = "revolute", limits = [-1, 1.5] }

[[frame]]
name = "link1"
parent = "base"
axis_angle = { axis = [1, 0, 0], angle = "th1" }

[[frame]]
name = "link2"
parent = "link1"
translation = [0, 0, 40]
axis_angle = { axis = [1, 0, 0], angle = "th2" }

[[frame]]
name = "tip"
parent = "link2"
translation = [0, 0, 30]
tool = true

[[tendon]]
name = "flexor"
spool = { radius = 6 }
route = [
  { pulley = "th1", radius = 5, sign = -1 },
  { length = "-4 mm * th2 - 0.5 mm * sin(th1 + th2)^2" },
]

[[tendon]]
name = "extensor"
spool = { radius = 6, offset = 0.1 }
route = [
  { length = "sqrt((10 mm)^2 + (3 mm)^2 - 2 * 10 mm * 3 mm * cos(th2 + 1.2))" },
]

[outputs]
fk = ["tip"]
"#;

fn eval(cx: &codegen::sym::Ctx, k: &Kernel, q: &[f64; 2]) -> Vec<f64> {
    let mut env = Vec::new();
    for a in &k.args {
        if let Arg::Array { name, syms, .. } = a {
            assert_eq!(name, "q");
            env.extend(syms.iter().copied().zip(q.iter().copied()));
        }
    }
    k.eval(cx, &|s| env.iter().find(|e| e.0 == s).map(|e| e.1).unwrap_or(f64::NAN))
}

/// The two tendons' lengths, m, as the file describes them.
fn lengths(q: &[f64; 2]) -> [f64; 2] {
    let (t1, t2) = (q[0], q[1]);
    let flexor = -0.005 * t1 - 0.004 * t2 - 0.0005 * (t1 + t2).sin().powi(2);
    let (a, b) = (0.010f64, 0.003f64);
    let extensor = (a * a + b * b - 2.0 * a * b * (t2 + 1.2).cos()).sqrt();
    [flexor, extensor]
}

#[test]
fn length_expressions_give_the_written_lengths_and_their_jacobian() {
    let model = model_dsl::load_str("tendon_expr.toml", MODEL).unwrap();
    let d = generate::derive_model(&model, "tendon_expr.toml").unwrap();
    let find = |name: &str| d.kernels.iter().find(|k| k.name == name).unwrap();
    let spool = 0.006;
    let mut rng = Rng::new(0x7E);
    for _ in 0..200 {
        let q = [rng.range(-1.0, 1.5), rng.range(-1.0, 1.5)];
        let got = eval(&d.cx, find("tendon_lengths"), &q);
        let want = lengths(&q);
        for t in 0..2 {
            assert!(
                (got[t] - want[t]).abs() < 1e-15,
                "tendon {t}: {} vs {}",
                got[t],
                want[t]
            );
        }
        let jm = eval(&d.cx, find("motor_jacobian"), &q);
        let h = 1e-6;
        for k in 0..2 {
            let (mut p, mut m) = (q, q);
            p[k] += h;
            m[k] -= h;
            let (lp, lm) = (lengths(&p), lengths(&m));
            for t in 0..2 {
                let fd = -(lp[t] - lm[t]) / (2.0 * h) / spool;
                assert!(
                    (jm[t * 2 + k] - fd).abs() < 1e-8,
                    "J_m[{t}][{k}] = {} vs {fd}",
                    jm[t * 2 + k]
                );
            }
        }
    }
}
