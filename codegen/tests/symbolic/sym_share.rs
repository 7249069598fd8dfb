//! Binary sharing of n-ary products and sums and the factoring of sums
//! (`Ctx::share_pairs`): worked examples whose counts are derived by hand,
//! and a property test over random expressions that the rewritten programs
//! compute the same values with no more operations.

use codegen::sym::pairs::programs_count;
use codegen::sym::{Ctx, Id, SymId};
use proptest::prelude::*;

fn vals(cx: &Ctx, ids: &[Id], v: &[(&str, f64)]) -> Vec<f64> {
    let env = |s: SymId| {
        v.iter()
            .find(|(n, _)| *n == cx.sym_name(s))
            .map(|p| p.1)
            .unwrap_or(f64::NAN)
    };
    cx.eval_many(ids, &env)
}

fn parse_all(cx: &mut Ctx, src: &[&str]) -> Vec<Id> {
    src.iter().map(|s| cx.parse(s).unwrap()).collect()
}

const POINT: [(&str, f64); 6] = [("a", 0.3), ("b", -1.7), ("c", 2.1), ("d", 0.9), ("x", -0.4), ("y", 1.3)];

/// `a b c` and `a b d`: 2 + 2 multiplications as flat products; with `a b`
/// computed once, 1 + 1 + 1.
#[test]
fn shared_factor_pair_is_computed_once() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(* a b c)", "(* a b d)"])];
    assert_eq!(programs_count(&cx, &g).mul, 4);
    let s = cx.share_pairs(&g);
    assert_eq!(programs_count(&cx, &s).mul, 3);
    assert_eq!(programs_count(&cx, &s).total(), 3);
    // a*b*c = 0.3*(-1.7)*2.1, a*b*d = 0.3*(-1.7)*0.9
    let want = [0.3 * -1.7 * 2.1, 0.3 * -1.7 * 0.9];
    for (got, w) in vals(&cx, &s[0], &POINT).iter().zip(want) {
        assert!((got - w).abs() <= 1e-15, "{got} vs {w}");
    }
}

/// `a + b + c` and `a + b + d`: 2 + 2 additions; with `a + b` once, 3.
#[test]
fn shared_term_pair_is_computed_once() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(+ a b c)", "(+ a b d)"])];
    assert_eq!(programs_count(&cx, &g).add, 4);
    let s = cx.share_pairs(&g);
    assert_eq!(programs_count(&cx, &s).total(), 3);
    let want = [0.3 - 1.7 + 2.1, 0.3 - 1.7 + 0.9];
    for (got, w) in vals(&cx, &s[0], &POINT).iter().zip(want) {
        assert!((got - w).abs() <= 1e-15, "{got} vs {w}");
    }
}

/// `a x + a y - a b d`: 1 + 1 + 2 multiplications and 2 additions (6);
/// `a (x + y - b d)`: 2 multiplications and 2 additions (4).
#[test]
fn common_factor_of_a_sum_is_taken_out() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(+ (* a x) (* a y) (* -1 a b d))"])];
    assert_eq!(programs_count(&cx, &g).total(), 6);
    let s = cx.share_pairs(&g);
    assert_eq!(programs_count(&cx, &s).total(), 4);
    let want = 0.3 * (-0.4 + 1.3 - (-1.7 * 0.9));
    let got = vals(&cx, &s[0], &POINT)[0];
    assert!((got - want).abs() <= 1e-15, "{got} vs {want}");
}

/// `0.5 x - 0.5 y` (a coefficient is a factor by magnitude): 2
/// multiplications and a subtraction (3); `0.5 (x - y)`: 2.
#[test]
fn coefficient_is_taken_out_by_magnitude() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(+ (* 1/2 x) (* -1/2 y))"])];
    assert_eq!(programs_count(&cx, &g).total(), 3);
    let s = cx.share_pairs(&g);
    assert_eq!(programs_count(&cx, &s).total(), 2);
    let got = vals(&cx, &s[0], &POINT)[0];
    assert!((got - 0.5 * (-0.4 - 1.3)).abs() <= 1e-15);
}

/// A product used twice keeps its temporary: factoring `a x + a y` when
/// `a x` is also an output would not save anything, and no rewrite may
/// cost more than the original.
#[test]
fn no_rewrite_costs_more() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(+ (* a x) (* a y))", "(* a x)"])];
    let before = programs_count(&cx, &g).total();
    let s = cx.share_pairs(&g);
    assert!(programs_count(&cx, &s).total() <= before);
    let (got, want) = (vals(&cx, &s[0], &POINT), vals(&cx, &g[0], &POINT));
    assert_eq!(got, want);
}

/// Random sums of products of random factors, in two successive programs
/// (the second may use the first's temporaries).
fn term() -> impl Strategy<Value = (i64, Vec<usize>)> {
    (-3..4i64, prop::collection::vec(0..6usize, 1..4))
}

fn expr() -> impl Strategy<Value = Vec<(i64, Vec<usize>)>> {
    prop::collection::vec(term(), 1..6)
}

fn build(cx: &mut Ctx, e: &[(i64, Vec<usize>)]) -> Id {
    let names = ["a", "b", "c", "d", "x", "y"];
    let mut terms = Vec::new();
    for (k, fs) in e {
        let mut f: Vec<Id> = fs.iter().map(|&i| cx.var(names[i])).collect();
        f.push(cx.int(*k));
        // a sine among the factors, so costly nodes are in the mix
        if fs.len() == 3 {
            let s = cx.sin(f[0]);
            f.push(s);
        }
        terms.push(cx.product(&f));
    }
    cx.sum(&terms)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The rewritten programs compute the original values with no more
    /// operations. Regrouping changes the order of floating-point
    /// operations, so values agree to rounding: every value is a sum of at
    /// most 5 terms, each a coefficient of magnitude <= 3 times at most 3
    /// factors of magnitude <= 2.1 (and a sine), so |value| < 140 and the
    /// rounding differences are a few ulp of that (~1e-13); the bound is
    /// 1e-12.
    #[test]
    fn shared_programs_compute_the_same(es in prop::collection::vec(expr(), 2..6), split in 1..5usize) {
        let mut cx = Ctx::new();
        let ids: Vec<Id> = es.iter().map(|e| build(&mut cx, e)).collect();
        let k = split.min(ids.len() - 1);
        let g = vec![ids[..k].to_vec(), ids[k..].to_vec()];
        let before = programs_count(&cx, &g).total();
        let s = cx.share_pairs(&g);
        prop_assert!(programs_count(&cx, &s).total() <= before);
        for (go, gs) in g.iter().zip(&s) {
            let (want, got) = (vals(&cx, go, &POINT), vals(&cx, gs, &POINT));
            for (w, v) in want.iter().zip(&got) {
                prop_assert!((w - v).abs() <= 1e-12, "{w} vs {v}");
            }
        }
    }
}

/// `cos(x + y) a` in one stage and `sin(x + y) b` in a later one: the later
/// sine is computed with the cosine by one `sincos` call in the first
/// stage, and `x + y` gets a name there (1 add, 2 mul, 2 trig in 1 call),
/// instead of two calls and the sum twice.
#[test]
fn sine_and_cosine_in_different_stages_share_one_call() {
    use codegen::sym::Program;
    let mut cx = Ctx::new();
    let g = vec![
        parse_all(&mut cx, &["(* a (cos (+ x y)))"]),
        parse_all(&mut cx, &["(* b (sin (+ x y)))"]),
    ];
    let c = programs_count(&cx, &g);
    assert_eq!((c.add, c.mul, c.trig, c.sincos, c.calls()), (1, 2, 2, 1, 1), "{c:?}");
    let progs = Program::build_chain(&cx, &g);
    assert_eq!(progs[0].sincos.len(), 1);
    assert_eq!(progs[1].temps.len(), 0, "the second stage computes no trigonometry");
    let mut built = progs[0].op_count(&cx);
    built += progs[1].op_count(&cx);
    assert_eq!(built, c, "what is counted is what is built");
    // one stage alone keeps its lone call
    let one = programs_count(&cx, &g[1..]);
    assert_eq!((one.trig, one.sincos, one.calls()), (1, 0, 1));
}

/// Past the deadline [`Ctx::set_stop`] sets, sharing stops and leaves the
/// programs as they were (the derivation setting it then fails); without
/// one, the same programs are shared.
#[test]
fn sharing_past_the_deadline_leaves_the_programs() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(* a b c)", "(* a b d)"])];
    cx.set_stop(Some(std::time::Instant::now()), None);
    std::thread::sleep(std::time::Duration::from_millis(2));
    assert!(cx.past_stop());
    assert_eq!(cx.share_pairs(&g), g);
    let mut fresh = Ctx::new();
    let g = vec![parse_all(&mut fresh, &["(* a b c)", "(* a b d)"])];
    fresh.set_stop(None, Some(1_000_000));
    assert!(!fresh.past_stop());
    let s = fresh.share_pairs(&g);
    assert_eq!(programs_count(&fresh, &s).mul, 3);
}
