//! Table 1 of BENCHMARKS.md: generated kernels vs the numeric nalgebra
//! baseline ([`bench::numeric`], [`bench::soft`]), side by side in one run.
//!
//! `cargo bench -p bench --bench kernels` (then `cargo run -p bench --release
//! --bin report` to write BENCHMARKS.md). Criterion group
//! `<model>/<kernel>/<precision>` holds two functions, `generated` and
//! `nalgebra`; each call takes the next of 64 fixed random configurations
//! (inside the joint limits), passed through `black_box`.

use bench::numeric::NumericRobot;
use bench::soft::SoftArm;
use bench::{load_model, sample_q, sample_vec, Rng};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

const SET: usize = 64;

struct Inputs<T, const N: usize> {
    q: Vec<[T; N]>,
    qd: Vec<[T; N]>,
    qdd: Vec<[T; N]>,
    tau: Vec<[T; N]>,
}

fn inputs<const N: usize>(model: &model_dsl::Model) -> Inputs<f64, N> {
    let mut rng = Rng(0xbe9c_0000 + N as u64);
    let mut v = Inputs {
        q: vec![],
        qd: vec![],
        qdd: vec![],
        tau: vec![],
    };
    for _ in 0..SET {
        v.q.push(sample_q(model, &mut rng));
        v.qd.push(sample_vec(&mut rng, -2.0, 2.0));
        v.qdd.push(sample_vec(&mut rng, -2.0, 2.0));
        v.tau.push(sample_vec(&mut rng, -1.0, 1.0));
    }
    v
}

fn inputs32<const N: usize>(v: &Inputs<f64, N>) -> Inputs<f32, N> {
    let c = |x: &Vec<[f64; N]>| x.iter().map(bench::to_f32).collect();
    Inputs {
        q: c(&v.q),
        qd: c(&v.qd),
        qdd: c(&v.qdd),
        tau: c(&v.tau),
    }
}

/// Time `gen` and `num` (each a function of the sample index) in one group.
fn pair<R1, R2>(c: &mut Criterion, group: &str, mut gen: impl FnMut(usize) -> R1, mut num: impl FnMut(usize) -> R2) {
    let mut g = c.benchmark_group(group);
    let mut i = 0usize;
    g.bench_function("generated", |b| {
        b.iter(|| {
            i = (i + 1) % SET;
            black_box(gen(black_box(i)))
        })
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| {
            i = (i + 1) % SET;
            black_box(num(black_box(i)))
        })
    });
    g.finish();
}

macro_rules! rigid {
    ($fn_name:ident, $model:literal, $label:literal, $module:ident, $n:literal, $b:literal, $frame:literal, $fk:ident, $jac:ident) => {
        fn $fn_name(c: &mut Criterion) {
            let model = load_model($model).expect("model loads");
            let x64 = inputs::<$n>(&model);
            let x32 = inputs32(&x64);
            macro_rules! prec {
                ($t:ty, $x:expr, $g:path, $p:literal) => {{
                    use $g as g;
                    let x = $x;
                    let num = NumericRobot::<$t, $n, $b>::from_model(&model).expect("baseline supports the model");
                    let t = num.target($frame).expect("frame exists");
                    let name = |k: &str| format!("{}/{k}/{}", $label, $p);
                    pair(c, &name("fk"), |i| g::$fk(&x.q[i]), |i| num.fk(&t, &x.q[i]));
                    pair(
                        c,
                        &name("jacobian"),
                        |i| g::$jac(&x.q[i]),
                        |i| num.jacobian(&t, &x.q[i]),
                    );
                    pair(
                        c,
                        &name("mass_matrix"),
                        |i| g::mass_matrix(&x.q[i]),
                        |i| num.mass_matrix(&x.q[i]),
                    );
                    pair(
                        c,
                        &name("coriolis_vector"),
                        |i| g::coriolis_vector(&x.q[i], &x.qd[i]),
                        |i| num.coriolis_vector(&x.q[i], &x.qd[i]),
                    );
                    pair(
                        c,
                        &name("gravity"),
                        |i| g::gravity(&x.q[i]),
                        |i| num.gravity(&x.q[i]),
                    );
                    // the three above from one body, against the three
                    // baseline calls
                    pair(
                        c,
                        &name("mass_coriolis_gravity"),
                        |i| g::mass_coriolis_gravity(&x.q[i], &x.qd[i]),
                        |i| {
                            (
                                num.mass_matrix(&x.q[i]),
                                num.coriolis_vector(&x.q[i], &x.qd[i]),
                                num.gravity(&x.q[i]),
                            )
                        },
                    );
                    pair(
                        c,
                        &name("inverse_dynamics"),
                        |i| g::inverse_dynamics(&x.q[i], &x.qd[i], &x.qdd[i]),
                        |i| num.inverse_dynamics(&x.q[i], &x.qd[i], &x.qdd[i]),
                    );
                    pair(
                        c,
                        &name("forward_dynamics"),
                        |i| g::forward_dynamics(&x.q[i], &x.qd[i], &x.tau[i]),
                        |i| num.forward_dynamics(&x.q[i], &x.qd[i], &x.tau[i]),
                    );
                }};
            }
            prec!(f64, &x64, generated::$module::f64, "f64");
            prec!(f32, &x32, generated::$module::f32, "f32");
        }
    };
}

rigid!(
    barrett,
    "barrett_bh282",
    "barrett_finger",
    barrett_bh282,
    7,
    8,
    "f1_tip",
    fk_f1_tip,
    jacobian_f1_tip
);
rigid!(
    puma,
    "puma560",
    "puma560",
    puma560,
    6,
    6,
    "link6",
    fk_link6,
    jacobian_link6
);
rigid!(chain7, "chain7", "chain7", chain7, 7, 7, "tool", fk_tool, jacobian_tool);

fn soft_arm(c: &mut Criterion) {
    let model = load_model("soft_cable_arm").expect("model loads");
    let x64 = inputs::<6>(&model);
    let x32 = inputs32(&x64);
    {
        use generated::soft_cable_arm::f64 as g;
        let num = SoftArm::<f64, 6, 3>::from_model(&model).expect("baseline supports the model");
        pair(
            c,
            "soft_cable_arm/fk/f64",
            |i| g::fk_seg3(&x64.q[i]),
            |i| num.fk(&x64.q[i]),
        );
        pair(
            c,
            "soft_cable_arm/jacobian/f64",
            |i| g::jacobian_seg3(&x64.q[i]),
            |i| num.jacobian(&x64.q[i]),
        );
    }
    {
        use generated::soft_cable_arm::f32 as g;
        let num = SoftArm::<f32, 6, 3>::from_model(&model).expect("baseline supports the model");
        pair(
            c,
            "soft_cable_arm/fk/f32",
            |i| g::fk_seg3(&x32.q[i]),
            |i| num.fk(&x32.q[i]),
        );
        pair(
            c,
            "soft_cable_arm/jacobian/f32",
            |i| g::jacobian_seg3(&x32.q[i]),
            |i| num.jacobian(&x32.q[i]),
        );
    }
}

fn config() -> Criterion {
    // short runs: 52 groups x 2 functions; medians are what the report uses
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1200))
        .sample_size(40)
        .without_plots()
}

criterion_group! {
    name = kernels;
    config = config();
    targets = barrett, puma, chain7, soft_arm
}
criterion_main!(kernels);
