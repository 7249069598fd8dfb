//! Unit tests of numeric fields.
use super::*;
use crate::ir::{LengthUnit, Units};
use crate::raw::Spanned;

fn ctx(src: &str) -> Ctx<'_> {
    Ctx::new(
        src,
        Units {
            length: LengthUnit::Mm,
            angle: AngleUnit::Deg,
        },
    )
}

/// The whole `src` is the TOML string literal of the field.
fn raw(src: &str) -> Num {
    let v: toml::Value = toml::from_str(&format!("x = {src}")).unwrap();
    let r = match &v["x"] {
        toml::Value::String(s) => RawNum::Str(s.clone()),
        toml::Value::Integer(i) => RawNum::Int(*i),
        toml::Value::Float(f) => RawNum::Float(*f),
        _ => RawNum::Wrong("other"),
    };
    Spanned::new(0..src.len(), r)
}

fn lower(src: &str, f: Field) -> Result<Expr, String> {
    let mut c = ctx(src);
    c.declare("J1", 0..0, "joint", Sym::Joint(JointId(0)));
    c.joint_dims.push(Some(Dim::ANGLE));
    c.joint_names.push("J1".into());
    c.declare("A1", 0..0, "parameter", Sym::Param(crate::ir::ParamId(0)));
    c.params.push(crate::ir::Param {
        name: "A1".into(),
        value: 0.05,
        quantity: crate::ir::Quantity::Length,
        runtime: false,
        doc: String::new(),
    });
    c.param_dims.push(Dim::LENGTH);
    match c.num(&raw(src), f) {
        Some(v) => Ok(v.expr),
        None => Err(c.diags[0].message.clone()),
    }
}

const LEN: Field = Field {
    name: "a",
    kind: FieldKind::Length,
    joints: false,
    consts_only: false,
};
const ANG: Field = Field {
    name: "theta",
    kind: FieldKind::Angle,
    joints: true,
    consts_only: false,
};

#[test]
fn defaults_and_units() {
    assert_eq!(lower("50", LEN), Ok(Expr::Num(0.05)));
    assert_eq!(lower("\"50\"", LEN), Ok(Expr::Num(0.05)));
    assert_eq!(lower("\"0.3 m\"", LEN), Ok(Expr::Num(0.3)));
    assert_eq!(lower("\"-90\"", ANG), Ok(crate::units::degrees(-90.0)));
    assert_eq!(lower("\"pi\"", ANG), Ok(Expr::Pi));
    assert_eq!(
        lower("\"2*A1\"", LEN),
        Ok(Expr::Mul(
            Box::new(Expr::Num(2.0)),
            Box::new(Expr::Param(crate::ir::ParamId(0)))
        ))
    );
}

#[test]
fn dimension_errors() {
    assert_eq!(
        lower("\"90 deg\"", LEN).unwrap_err(),
        "`a` expects a length, found an angle"
    );
    assert_eq!(
        lower("\"A1 + 90 deg\"", LEN).unwrap_err(),
        "cannot add a length and an angle"
    );
    assert_eq!(
        lower("\"A1 + 5\"", LEN).unwrap_err(),
        "cannot add a length and a plain number (no unit)"
    );
    assert!(lower("\"J1 + 90\"", ANG)
        .unwrap_err()
        .starts_with("number without a unit next to an angle"));
    assert!(lower("\"J1 + pi/2\"", ANG).is_ok());
    assert!(lower("\"J1/3 + 2 deg\"", ANG).is_ok());
}

#[test]
fn joints_and_affinity() {
    assert_eq!(lower("\"J1\"", LEN).unwrap_err(), "joint `J1` cannot be used in `a`");
    assert!(lower("\"J1*J1\"", ANG).unwrap_err().contains("affine"));
    assert!(lower("\"1/J1\"", ANG).unwrap_err().contains("affine"));
    assert_eq!(lower("\"J1/0\"", ANG).unwrap_err(), "division by zero in `theta`");
    assert_eq!(lower("\"J2\"", ANG).unwrap_err(), "unknown name `J2` in `theta`");
    assert!(lower("\"-J1\"", ANG).is_ok());
}
