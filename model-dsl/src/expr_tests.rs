//! Unit tests of the expression parser.
use super::*;

fn show(n: &Node) -> String {
    match n {
        Node::Num { value, unit: None, .. } => format!("{value}"),
        Node::Num {
            value, unit: Some(u), ..
        } => format!("{value}[{}]", u.name),
        Node::Ident { name, .. } => name.clone(),
        Node::Neg { inner, .. } => format!("(-{})", show(inner)),
        Node::Bin { op, lhs, rhs, .. } => {
            let o = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
            };
            format!("({} {o} {})", show(lhs), show(rhs))
        }
        Node::Pow { base, exp, .. } => format!("({}^{}/{})", show(base), exp.num, exp.den),
        Node::Call { func, args, .. } => {
            let a: Vec<String> = args.iter().map(show).collect();
            format!("{}({})", func.name(), a.join(", "))
        }
    }
}

fn p(s: &str) -> String {
    show(&parse(s).unwrap())
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(p("1 + 2 * 3"), "(1 + (2 * 3))");
    assert_eq!(p("1 - 2 - 3"), "((1 - 2) - 3)");
    assert_eq!(p("8 / 4 / 2"), "((8 / 4) / 2)");
    assert_eq!(p("(1 + 2) * 3"), "((1 + 2) * 3)");
    assert_eq!(p("-J41"), "(-J41)");
    assert_eq!(p("--x"), "(-(-x))");
    assert_eq!(p("+x"), "x");
    assert_eq!(p("2*-x"), "(2 * (-x))");
}

#[test]
fn units_and_literals() {
    assert_eq!(p("50 mm"), "50[mm]");
    assert_eq!(p("50mm"), "50[mm]");
    assert_eq!(p("J11/3 + 2 deg"), "((J11 / 3) + 2[deg])");
    assert_eq!(p("0.3 kg m^2"), "0.3[kg*m^2]");
    assert_eq!(p("1.5e-3 m"), "0.0015[m]");
    assert_eq!(p(".5"), "0.5");
    assert_eq!(p("5."), "5");
    assert_eq!(p("pi/2"), "(pi / 2)");
    assert_eq!(p("2*A1"), "(2 * A1)");
    assert_eq!(p("2 m * m"), "(2[m] * m)");
}

#[test]
fn powers_and_calls() {
    assert_eq!(p("x^2"), "(x^2/1)");
    assert_eq!(p("-x^2"), "(-(x^2/1))");
    assert_eq!(p("2*x ^ -1"), "(2 * (x^-1/1))");
    assert_eq!(p("x^(2/4)"), "(x^1/2)");
    assert_eq!(p("x^( -3 / 2 )"), "(x^-3/2)");
    assert_eq!(p("(a + b)^2"), "((a + b)^2/1)");
    assert_eq!(p("2 m^2"), "2[m^2]");
    assert_eq!(p("sin(th)*cos (th)"), "(sin(th) * cos(th))");
    assert_eq!(p("atan2(y, x + 1)"), "atan2(y, (x + 1))");
    assert_eq!(p("sqrt(x)^3"), "(sqrt(x)^3/1)");
    assert_eq!(parse("x^2 + 1").unwrap().span(), 0..7);
    if let Node::Bin { lhs, .. } = parse("x^2 + 1").unwrap() {
        assert_eq!(lhs.span(), 0..3);
    }
}

#[test]
fn power_and_call_errors() {
    assert_eq!(parse("x^0.5").unwrap_err().message, "malformed exponent");
    assert_eq!(parse("x^y").unwrap_err().span, 2..3);
    assert_eq!(parse("x^(1/0)").unwrap_err().message, "exponent divides by zero");
    assert_eq!(parse("x^(1/2").unwrap_err().message, "malformed exponent");
    assert_eq!(parse("x^").unwrap_err().message, "malformed exponent");
    assert_eq!(parse("x^99999").unwrap_err().message, "exponent too large");
    let e = parse("2*son(x)").unwrap_err();
    assert_eq!(e.message, "unknown function `son`");
    assert_eq!(e.span, 2..5);
    assert!(e.help.unwrap().starts_with("did you mean `sin`?"));
    let e = parse("atan2(x)").unwrap_err();
    assert_eq!(e.message, "`atan2` takes 2 arguments, found 1");
    assert_eq!(e.span, 0..8);
    assert_eq!(
        parse("sin(x, y)").unwrap_err().message,
        "`sin` takes 1 argument, found 2"
    );
    assert_eq!(parse("sin(x").unwrap_err().message, "unclosed `(`");
    assert!(parse("sin(x y)")
        .unwrap_err()
        .message
        .starts_with("expected `,` or `)`"));
    assert!(parse("sin()").is_err());
    assert!(parse(&"sin(".repeat(10_000)).is_err());
}

#[test]
fn spans() {
    let n = parse("J11 + Phi2").unwrap();
    assert_eq!(n.span(), 0..10);
    if let Node::Bin { rhs, .. } = n {
        assert_eq!(rhs.span(), 6..10);
    } else {
        panic!("not a sum");
    }
    assert_eq!(parse("  -90 deg").unwrap().span(), 2..9);
}

#[test]
fn bare_literals() {
    assert_eq!(parse("-90").unwrap().bare_literal(), Some(-90.0));
    assert_eq!(parse("90 deg").unwrap().bare_literal(), None);
    assert_eq!(parse("1 + 2").unwrap().bare_literal(), None);
}

#[test]
fn errors() {
    let e = parse("50 mmm").unwrap_err();
    assert_eq!(e.message, "unknown unit `mmm`");
    assert_eq!(e.span, 3..6);
    assert!(e.help.unwrap().contains("did you mean `mm`?"));
    assert_eq!(parse("").unwrap_err().message, "empty expression");
    assert_eq!(parse("1 +").unwrap_err().message, "unexpected end of expression");
    assert_eq!(parse("(1 + 2").unwrap_err().message, "unclosed `(`");
    assert_eq!(parse("1 + 2)").unwrap_err().message, "unmatched `)`");
    assert_eq!(parse("x y").unwrap_err().span, 2..3);
    assert_eq!(parse("1 $ 2").unwrap_err().message, "expected an operator, found `$`");
    assert_eq!(parse("1e999").unwrap_err().label, "not a finite number");
    assert_eq!(parse("é").unwrap_err().span, 0..2);
    assert!(parse("2 A1").unwrap_err().help.unwrap().contains("`2*A1`"));
    assert!(parse("50 mmm")
        .unwrap_err()
        .help
        .unwrap()
        .starts_with("did you mean `mm`?"));
    let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
    assert_eq!(parse(&deep).unwrap_err().message, "expression nested too deeply");
    assert!(parse(&"-".repeat(10_000)).is_err());
    assert_eq!(parse(&"1+".repeat(1000)).unwrap_err().message, "expression too long");
}

#[test]
fn radix_literals_are_refused_with_their_decimal_value() {
    for (src, message, span, value) in [
        ("0x10*k", "hexadecimal numbers are not supported: `0x10`", 0..4, "16"),
        ("2 * 0B101", "binary numbers are not supported: `0B101`", 4..9, "5"),
        ("0o17 + 1", "octal numbers are not supported: `0o17`", 0..4, "15"),
    ] {
        let e = parse(src).unwrap_err();
        assert_eq!(e.message, message, "{src}");
        assert_eq!(e.span, span, "{src}");
        assert_eq!(e.help, Some(format!("write numbers in decimal: `{value}`")), "{src}");
    }
    // a zero before a name or a unit is still a number
    assert_eq!(p("0*x"), "(0 * x)");
    assert_eq!(p("0.5 mm"), "0.5[mm]");
}

#[test]
fn parentheses_belong_to_the_span_of_what_they_enclose() {
    let n = parse("a/(b - c)").unwrap();
    assert_eq!(n.span(), 0..9);
    let Node::Bin { rhs, .. } = n else { panic!() };
    assert_eq!(rhs.span(), 2..9);
}
