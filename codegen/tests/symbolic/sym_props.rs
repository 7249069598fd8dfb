//! Property tests of the symbolic engine over random expression trees.

use codegen::sym::{Ctx, Id, OpCount, Program, SymId};
use proptest::prelude::*;

/// A random expression tree, independent of the engine.
#[derive(Clone, Debug)]
enum T {
    Var(usize),
    Int(i64),
    Add(Box<T>, Box<T>),
    Sub(Box<T>, Box<T>),
    Mul(Box<T>, Box<T>),
    Div(Box<T>, Box<T>),
    Pow(Box<T>, i32),
    Sin(Box<T>),
    Cos(Box<T>),
    Sinc(Box<T>),
}

const VARS: [&str; 3] = ["x", "y", "z"];

fn tree() -> impl Strategy<Value = T> {
    let leaf = prop_oneof![(0..3usize).prop_map(T::Var), (-3..4i64).prop_map(T::Int)];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Div(a.into(), b.into())),
            (inner.clone(), -2..4i32).prop_map(|(a, e)| T::Pow(a.into(), e)),
            inner.clone().prop_map(|a| T::Sin(a.into())),
            inner.clone().prop_map(|a| T::Cos(a.into())),
            inner.prop_map(|a| T::Sinc(a.into())),
        ]
    })
}

/// Direct evaluation of the unsimplified tree.
fn eval_tree(t: &T, v: &[f64; 3]) -> f64 {
    match t {
        T::Var(i) => v[*i],
        T::Int(k) => *k as f64,
        T::Add(a, b) => eval_tree(a, v) + eval_tree(b, v),
        T::Sub(a, b) => eval_tree(a, v) - eval_tree(b, v),
        T::Mul(a, b) => eval_tree(a, v) * eval_tree(b, v),
        T::Div(a, b) => eval_tree(a, v) / eval_tree(b, v),
        T::Pow(a, e) => eval_tree(a, v).powi(*e),
        T::Sin(a) => eval_tree(a, v).sin(),
        T::Cos(a) => eval_tree(a, v).cos(),
        T::Sinc(a) => {
            let x = eval_tree(a, v);
            if x == 0.0 {
                1.0
            } else {
                x.sin() / x
            }
        }
    }
}

fn build(cx: &mut Ctx, t: &T) -> Id {
    match t {
        T::Var(i) => cx.var(VARS[*i]),
        T::Int(k) => cx.int(*k),
        T::Add(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.add(a, b)
        }
        T::Sub(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.sub(a, b)
        }
        T::Mul(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.mul(a, b)
        }
        T::Div(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.div(a, b)
        }
        T::Pow(a, e) => {
            let a = build(cx, a);
            cx.powi(a, *e)
        }
        T::Sin(a) => {
            let a = build(cx, a);
            cx.sin(a)
        }
        T::Cos(a) => {
            let a = build(cx, a);
            cx.cos(a)
        }
        T::Sinc(a) => {
            let a = build(cx, a);
            cx.sinc(a)
        }
    }
}

fn env(cx: &Ctx, v: [f64; 3]) -> impl Fn(SymId) -> f64 + '_ {
    move |s| {
        VARS.iter()
            .position(|n| *n == cx.sym_name(s))
            .map(|i| v[i])
            .unwrap_or(f64::NAN)
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// (a) simplification preserves value.
    #[test]
    fn simplified_evaluates_like_unsimplified(t in tree(), v in point()) {
        let mut cx = Ctx::new();
        let e = build(&mut cx, &t);
        let want = eval_tree(&t, &v);
        let got = cx.eval_many(&[e], &env(&cx, v))[0];
        if want.is_finite() && got.is_finite() && want.abs() < 1e8 {
            prop_assert!(close(got, want, 1e-9), "{} : {got} vs {want}", cx.sexpr(e));
        }
    }

    /// (b) the symbolic derivative matches a central finite difference.
    #[test]
    fn derivative_matches_finite_difference(t in tree(), v in point(), k in 0..3usize) {
        let mut cx = Ctx::new();
        let e = build(&mut cx, &t);
        let s = cx.symbol(VARS[k]);
        let d = cx.diff(e, s);
        let got = cx.eval_many(&[d], &env(&cx, v))[0];
        let h = 1e-5;
        let (mut vp, mut vm) = (v, v);
        vp[k] += h;
        vm[k] -= h;
        let (fp, fm) = (eval_tree(&t, &vp), eval_tree(&t, &vm));
        let fd = (fp - fm) / (2.0 * h);
        let f0 = eval_tree(&t, &v);
        // only where the function is tame around the point
        let (vp2, vm2) = { let (mut a, mut b) = (v, v); a[k] += 2.0 * h; b[k] -= 2.0 * h; (a, b) };
        let fd2 = (eval_tree(&t, &vp2) - eval_tree(&t, &vm2)) / (4.0 * h);
        if got.is_finite() && fd.is_finite() && f0.is_finite() && f0.abs() < 1e3 && got.abs() < 1e3
            && close(fd, fd2, 1e-5) {
            prop_assert!(close(got, fd, 1e-5), "d/d{} {} = {} : {got} vs fd {fd}", VARS[k], cx.sexpr(e), cx.sexpr(d));
        }
    }

    /// (c) the CSE program computes exactly what the DAG computes.
    #[test]
    fn cse_program_matches_dag(ts in prop::collection::vec(tree(), 1..4), v in point()) {
        let mut cx = Ctx::new();
        let mut outs: Vec<Id> = ts.iter().map(|t| build(&mut cx, t)).collect();
        // derivatives share a lot with their functions: a good CSE workload
        let x = cx.symbol("x");
        let extra: Vec<Id> = outs.iter().map(|&o| cx.diff(o, x)).collect();
        outs.extend(extra);
        let p = Program::build(&cx, &outs);
        let e = env(&cx, v);
        let direct = cx.eval_many(&outs, &e);
        let prog = p.eval(&cx, &e);
        for (a, b) in direct.iter().zip(&prog) {
            prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || close(*a, *b, 1e-12), "{a} vs {b}");
        }
        let after = p.op_count(&cx).total();
        let before = OpCount::tree(&cx, &outs).total();
        prop_assert!(after <= before, "CSE made it worse: {after} > {before}");
    }

    /// (d) building twice gives the same handle and printed form.
    #[test]
    fn hash_consing_is_structural(t in tree()) {
        let mut cx = Ctx::new();
        let a = build(&mut cx, &t);
        let n = cx.len();
        let b = build(&mut cx, &t);
        prop_assert_eq!(a, b);
        prop_assert_eq!(cx.len(), n, "rebuilding created new nodes");
        let mut cx2 = Ctx::new();
        let c = build(&mut cx2, &t);
        prop_assert_eq!(cx.sexpr(a), cx2.sexpr(c));
    }
}
