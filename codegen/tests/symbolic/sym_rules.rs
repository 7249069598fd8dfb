//! Simplification rules, one case per rule, written as `input => printed form`.

use codegen::sym::Ctx;

fn check(cases: &[(&str, &str)]) {
    for (input, expected) in cases {
        let mut cx = Ctx::new();
        let e = cx.parse(input).unwrap();
        let want = cx.parse(expected).unwrap();
        assert_eq!(
            cx.sexpr(e),
            cx.sexpr(want),
            "{input} => {} (expected {expected})",
            cx.sexpr(e)
        );
        assert_eq!(e, want, "{input}: same printed form but different handles");
    }
}

fn check_printed(cases: &[(&str, &str)]) {
    for (input, expected) in cases {
        let mut cx = Ctx::new();
        let e = cx.parse(input).unwrap();
        assert_eq!(cx.sexpr(e), *expected, "{input}");
    }
}

#[test]
fn constant_folding() {
    check_printed(&[
        ("(+ 1 2)", "3"),
        ("(* 2 3 1/6)", "1"),
        ("(/ 1 3)", "1/3"),
        ("(+ 1/3 1/3 1/3)", "1"),
        ("(^ 2/3 -2)", "9/4"),
        ("(sqrt 9/4)", "3/2"),
        ("(- 5)", "-5"),
        ("(+ 0.1 0.2)", "3/10"),
        ("(+ (sin 1) 0)", "0.8414709848078965"),
    ]);
}

#[test]
fn neutral_and_absorbing_elements() {
    check(&[
        ("(+ x 0)", "x"),
        ("(* x 1)", "x"),
        ("(* x 0)", "0"),
        ("(^ x 1)", "x"),
        ("(^ x 0)", "1"),
        ("(* (+ x y) 0)", "0"),
    ]);
}

#[test]
fn flattening_and_ordering() {
    check(&[
        ("(+ x (+ y z))", "(+ (+ x y) z)"),
        ("(+ y x)", "(+ x y)"),
        ("(* y (* x z))", "(* x y z)"),
        ("(* b a)", "(* a b)"),
    ]);
}

#[test]
fn like_terms_and_factors() {
    check(&[
        ("(+ x x)", "(* 2 x)"),
        ("(+ (* 2 x) (* 3 x))", "(* 5 x)"),
        ("(- x x)", "0"),
        ("(* x x)", "(^ x 2)"),
        ("(* x (^ x 2))", "(^ x 3)"),
        ("(/ x x)", "1"),
        ("(* (^ x 2) (^ x -2))", "1"),
        ("(^ (^ x 2) 3)", "(^ x 6)"),
        ("(^ (* 2 x) 2)", "(* 4 (^ x 2))"),
        ("(+ (* 2 (+ x y)) (* 3 (+ x y)))", "(+ (* 5 x) (* 5 y))"),
        ("(+ z (* 2 (+ x y)))", "(+ z (* 2 x) (* 2 y))"),
        ("(* (sqrt x) (sqrt x))", "x"),
    ]);
}

#[test]
fn nothing_is_expanded() {
    check_printed(&[("(* (+ a b) (+ c d))", "(* (+ a b) (+ c d))")]);
    let mut cx = Ctx::new();
    let e = cx.parse("(^ (+ a b) 2)").unwrap();
    assert_eq!(cx.sexpr(e), "(^ (+ a b) 2)");
}

#[test]
fn trig_parity() {
    check(&[
        ("(sin (- x))", "(- (sin x))"),
        ("(cos (- x))", "(cos x)"),
        ("(+ (sin (- x y)) (sin (- y x)))", "0"),
        ("(- (cos (- x y)) (cos (- y x)))", "0"),
    ]);
}

#[test]
fn trig_at_multiples_of_half_pi_is_exact() {
    check_printed(&[
        ("(sin pi)", "0"),
        ("(cos pi)", "-1"),
        ("(sin (/ pi 2))", "1"),
        ("(cos (/ pi 2))", "0"),
        ("(sin (* -1/2 pi))", "-1"),
        ("(cos (* 3/2 pi))", "0"),
        ("(sin (* 7 pi))", "0"),
        ("(cos 0)", "1"),
    ]);
    check(&[
        ("(sin (+ x (/ pi 2)))", "(cos x)"),
        ("(cos (+ x (/ pi 2)))", "(- (sin x))"),
        ("(sin (+ x pi))", "(- (sin x))"),
        ("(cos (- x pi))", "(- (cos x))"),
        ("(sin (- (* 3/2 pi) x))", "(- (cos x))"),
    ]);
}

#[test]
fn pythagorean_identity_in_sums() {
    check(&[
        ("(+ (^ (sin x) 2) (^ (cos x) 2))", "1"),
        ("(+ (* a (^ (sin x) 2)) (* a (^ (cos x) 2)))", "a"),
        (
            "(+ (* 3 a b (^ (sin x) 2)) (* 3 a b (^ (cos x) 2)) c)",
            "(+ (* 3 a b) c)",
        ),
        ("(+ (^ (sin (+ x y)) 2) (^ (cos (+ x y)) 2) 1)", "2"),
    ]);
    // different coefficients are left alone
    check_printed(&[(
        "(+ (* 2 (^ (sin x) 2)) (^ (cos x) 2))",
        "(+ (* 2 (^ (sin x) 2)) (^ (cos x) 2))",
    )]);
}

#[test]
fn angle_addition_pairs() {
    check(&[
        ("(+ (* (sin x) (sin y)) (* (cos x) (cos y)))", "(cos (- x y))"),
        ("(- (* (cos x) (cos y)) (* (sin x) (sin y)))", "(cos (+ x y))"),
        ("(+ (* (sin x) (cos y)) (* (cos x) (sin y)))", "(sin (+ x y))"),
        ("(- (* (sin x) (cos y)) (* (cos x) (sin y)))", "(sin (- x y))"),
        // the planar-arm cross term: sin(q1) sin(q1+q2) + cos(q1) cos(q1+q2) = cos(q2)
        (
            "(* 2 l (+ (* (sin a) (sin (+ a b))) (* (cos a) (cos (+ a b)))))",
            "(* 2 l (cos b))",
        ),
    ]);
}
