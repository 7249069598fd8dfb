//! Angle addition in emitted programs (`Ctx::split_angle_sums`): the sine
//! and cosine of a sum are taken from those of its parts when the programs
//! compute the parts anyway, priced by the weighted cost model. Worked
//! examples with the call counts derived by hand, values against `std`'s
//! `sin`/`cos` of the sum, and a property test that the rewrite never
//! changes a value nor raises the cost.

use codegen::sym::pairs::programs_count;
use codegen::sym::{Ctx, Id, Node, SymId};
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

/// The arguments of the sines and cosines the programs compute.
fn trig_args(cx: &Ctx, g: &[Vec<Id>]) -> Vec<String> {
    let roots: Vec<Id> = g.iter().flatten().copied().collect();
    let mut out: Vec<String> = cx
        .reachable(&roots)
        .into_iter()
        .filter_map(|id| match cx.node(id) {
            Node::Sin(x) | Node::Cos(x) => Some(cx.infix(*x)),
            _ => None,
        })
        .collect();
    out.sort();
    out.dedup();
    out
}

fn close(got: &[f64], want: &[f64]) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 4.0 * f64::EPSILON * (1.0 + w.abs()), "{g} vs {w}");
    }
}

const X: f64 = 0.7;
const Y: f64 = -1.9;

/// `sin x`, `cos x`, `sin y`, `cos y` and `sin(x + y)`, `cos(x + y)`: three
/// `sincos` calls; after the split two, with 4 multiplications and 2
/// additions more and the addition `x + y` no longer formed.
#[test]
fn sum_of_two_computed_angles_is_split() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(
        &mut cx,
        &[
            "(* a (sin x) (cos y))",
            "(* b (cos x) (sin y))",
            "(* c (sin (+ x y)))",
            "(* d (cos (+ x y)))",
        ],
    )];
    let before = programs_count(&cx, &g);
    assert_eq!((before.trig, before.sincos), (6, 3));
    let s = cx.split_angle_sums(&g);
    let after = programs_count(&cx, &s);
    assert_eq!((after.trig, after.sincos), (4, 2), "{after}");
    assert_eq!(after.mul + after.add, before.mul + before.add + 6 - 1);
    assert!(after.cost() < before.cost());
    assert_eq!(trig_args(&cx, &s), ["x", "y"]);
    let p = [("a", 1.0), ("b", 1.0), ("c", 1.0), ("d", 1.0), ("x", X), ("y", Y)];
    let want = [X.sin() * Y.cos(), X.cos() * Y.sin(), (X + Y).sin(), (X + Y).cos()];
    close(&vals(&cx, &s[0], &p), &want);
}

/// A difference `x - y` is split with the sign of `y` carried.
#[test]
fn difference_of_two_computed_angles_is_split() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(
        &mut cx,
        &[
            "(sin x)",
            "(cos x)",
            "(sin y)",
            "(cos y)",
            "(sin (+ x (* -1 y)))",
            "(cos (+ x (* -1 y)))",
        ],
    )];
    let s = cx.split_angle_sums(&g);
    assert_eq!(trig_args(&cx, &s), ["x", "y"]);
    let p = [("x", X), ("y", Y)];
    let want = [X.sin(), X.cos(), Y.sin(), Y.cos(), (X - Y).sin(), (X - Y).cos()];
    close(&vals(&cx, &s[0], &p), &want);
}

/// A constant offset (a joint's zero offset, `x + pi/7`): the constant's
/// sine and cosine are numbers, so the call goes for 4 multiplications
/// and 2 additions.
#[test]
fn constant_offset_of_a_computed_angle_is_split() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(
        &mut cx,
        &["(sin x)", "(cos x)", "(sin (+ x (* 1/7 pi)))", "(cos (+ x (* 1/7 pi)))"],
    )];
    let s = cx.split_angle_sums(&g);
    assert_eq!(trig_args(&cx, &s), ["x"]);
    let k = std::f64::consts::PI / 7.0;
    let want = [X.sin(), X.cos(), (X + k).sin(), (X + k).cos()];
    close(&vals(&cx, &s[0], &[("x", X)]), &want);
}

/// Splits chain: `2x + y = x + (x + y)`, with `x + y` itself split, as the
/// Lagrangian terms of two parallel joints have them.
#[test]
fn nested_sums_are_split_in_turn() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(
        &mut cx,
        &[
            "(sin x)",
            "(cos x)",
            "(sin y)",
            "(cos y)",
            "(cos (+ x y))",
            "(sin (+ (* 2 x) y))",
        ],
    )];
    let before = programs_count(&cx, &g);
    let s = cx.split_angle_sums(&g);
    assert_eq!(trig_args(&cx, &s), ["x", "y"]);
    assert!(programs_count(&cx, &s).cost() < before.cost());
    let want = [X.sin(), X.cos(), Y.sin(), Y.cos(), (X + Y).cos(), (2.0 * X + Y).sin()];
    close(&vals(&cx, &s[0], &[("x", X), ("y", Y)]), &want);
}

/// Nothing to take the parts from: `sin(x + y)` alone is one call, its
/// split would be two.
#[test]
fn sum_whose_parts_are_not_computed_stays() {
    let mut cx = Ctx::new();
    let g = vec![parse_all(&mut cx, &["(* a (sin (+ x y)))", "(* b (sin x))"])];
    let s = cx.split_angle_sums(&g);
    assert_eq!(s, g);
}

/// Across programs (stages): the parts computed in an earlier program
/// serve a sum in a later one.
#[test]
fn parts_from_an_earlier_program_are_used() {
    let mut cx = Ctx::new();
    let g = vec![
        parse_all(
            &mut cx,
            &["(* a (sin x))", "(* a (cos x))", "(* b (sin y))", "(* b (cos y))"],
        ),
        parse_all(&mut cx, &["(sin (+ x y))"]),
    ];
    let s = cx.split_angle_sums(&g);
    assert_eq!(trig_args(&cx, &s), ["x", "y"]);
    let p = [("a", 1.0), ("b", 1.0), ("x", X), ("y", Y)];
    close(&vals(&cx, &s[1], &p), &[(X + Y).sin()]);
}

proptest! {
    /// Random sums of multiples of three angles: the rewritten programs
    /// compute the same values (to rounding) at no higher cost.
    #[test]
    fn split_keeps_values_and_never_costs_more(
        terms in proptest::collection::vec((0i64..3, 0i64..3, -2i64..3, 0i64..4, any::<bool>()), 1..8),
        x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0,
    ) {
        let mut cx = Ctx::new();
        let mut src: Vec<String> = ["x", "y", "z"].iter().flat_map(|v| [format!("(sin {v})"), format!("(cos {v})")]).collect();
        src.truncate(4 + terms.len() % 3);
        let mut want: Vec<f64> = [x.sin(), x.cos(), y.sin(), y.cos(), z.sin(), z.cos()][..src.len()].to_vec();
        for &(a, b, c, k, s) in &terms {
            let arg = format!("(+ (* {a} x) (* {b} y) (* {c} z) (* {k}/5 pi))");
            let v = a as f64 * x + b as f64 * y + c as f64 * z + k as f64 / 5.0 * std::f64::consts::PI;
            src.push(if s { format!("(sin {arg})") } else { format!("(cos {arg})") });
            want.push(if s { v.sin() } else { v.cos() });
        }
        let refs: Vec<&str> = src.iter().map(|s| s.as_str()).collect();
        let g = vec![parse_all(&mut cx, &refs)];
        let s = cx.split_angle_sums(&g);
        prop_assert!(programs_count(&cx, &s).cost() <= programs_count(&cx, &g).cost());
        let got = vals(&cx, &s[0], &[("x", x), ("y", y), ("z", z)]);
        for (g, w) in got.iter().zip(&want) {
            // each split adds a few roundings of values bounded by 1, and
            // splits nest at most a few deep
            prop_assert!((g - w).abs() <= 1e-13, "{} vs {}", g, w);
        }
    }
}
