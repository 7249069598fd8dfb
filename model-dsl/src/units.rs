//! Units and dimensions.
//!
//! A [`Dim`] is a vector of exponents over length, mass, time and angle.
//! Angles are dimensionless in SI, so [`Dim::compatible`] ignores the angle
//! exponent (`pi/2` is a valid angle); the angle exponent is kept only to
//! word messages ("an angle") and to catch bare numbers added to angles.
//!
//! A unit is written after a number literal (`50 mm`, `0.3 kg*m^2`); the
//! table [`UNITS`] lists every accepted spelling. In a unit spelling `*`
//! also matches a space or nothing (`kg m^2`, `Nm`).

use crate::ir::{AngleUnit, Expr, LengthUnit, Quantity, Units};

/// Exponents of a physical dimension: m^l kg^m s^t rad^a.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dim {
    pub l: i8,
    pub m: i8,
    pub t: i8,
    pub a: i8,
}

const fn dim(l: i8, m: i8, t: i8, a: i8) -> Dim {
    Dim { l, m, t, a }
}

impl Dim {
    pub const NONE: Dim = dim(0, 0, 0, 0);
    pub const LENGTH: Dim = dim(1, 0, 0, 0);
    pub const ANGLE: Dim = dim(0, 0, 0, 1);
    pub const MASS: Dim = dim(0, 1, 0, 0);
    pub const INERTIA: Dim = dim(2, 1, 0, 0);
    pub const ACCELERATION: Dim = dim(1, 0, -2, 0);
    pub const CURVATURE: Dim = dim(-1, 0, 0, 0);
    pub const FORCE: Dim = dim(1, 1, -2, 0);
    pub const TORQUE: Dim = dim(2, 1, -2, 0);
    pub const ROT_STIFFNESS: Dim = dim(2, 1, -2, -1);
    pub const ROT_DAMPING: Dim = dim(2, 1, -1, -1);
    pub const LIN_STIFFNESS: Dim = dim(0, 1, -2, 0);
    pub const LIN_DAMPING: Dim = dim(0, 1, -1, 0);
    pub const BEND_STIFFNESS: Dim = dim(3, 1, -2, 0);
    pub const PRESSURE: Dim = dim(-1, 1, -2, 0);
    pub const SECOND_MOMENT: Dim = dim(4, 0, 0, 0);
    pub const AREA: Dim = dim(2, 0, 0, 0);

    pub fn mul(self, o: Dim) -> Dim {
        dim(self.l + o.l, self.m + o.m, self.t + o.t, self.a + o.a)
    }

    pub fn div(self, o: Dim) -> Dim {
        dim(self.l - o.l, self.m - o.m, self.t - o.t, self.a - o.a)
    }

    /// Same dimension up to angle (radians are dimensionless).
    pub fn compatible(self, o: Dim) -> bool {
        self.l == o.l && self.m == o.m && self.t == o.t
    }

    /// "a length", "an angle", ... for messages.
    pub fn describe(self) -> String {
        let named = [
            (Dim::NONE, "a plain number (no unit)"),
            (Dim::LENGTH, "a length"),
            (Dim::ANGLE, "an angle"),
            (Dim::MASS, "a mass"),
            (Dim::INERTIA, "a moment of inertia (kg m^2)"),
            (Dim::ACCELERATION, "an acceleration (m/s^2)"),
            (Dim::CURVATURE, "a curvature (1/m)"),
            (Dim::FORCE, "a force (N)"),
            (Dim::TORQUE, "a torque (N m)"),
            (Dim::ROT_STIFFNESS, "a rotational stiffness (N m/rad)"),
            (Dim::ROT_DAMPING, "a rotational damping (N m s/rad)"),
            (Dim::LIN_STIFFNESS, "a linear stiffness (N/m)"),
            (Dim::LIN_DAMPING, "a linear damping (N s/m)"),
            (Dim::BEND_STIFFNESS, "a bending stiffness (N m^2)"),
            (Dim::PRESSURE, "a pressure (Pa)"),
            (Dim::SECOND_MOMENT, "a second moment of area (m^4)"),
            (Dim::AREA, "an area (m^2)"),
        ];
        if let Some((_, n)) = named.iter().find(|(d, _)| *d == self) {
            return (*n).to_string();
        }
        let mut parts = Vec::new();
        for (e, s) in [(self.l, "m"), (self.m, "kg"), (self.t, "s"), (self.a, "rad")] {
            match e {
                0 => {}
                1 => parts.push(s.to_string()),
                _ => parts.push(format!("{s}^{e}")),
            }
        }
        format!("a quantity in {}", parts.join(" "))
    }
}

/// How a unit converts to SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Multiply by this factor.
    Factor(f64),
    /// Degrees: `v` becomes `v * pi / 180`, kept exact.
    Degree,
}

/// One accepted unit spelling.
#[derive(Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub dim: Dim,
    pub scale: Scale,
}

const fn u(name: &'static str, dim: Dim, f: f64) -> Unit {
    Unit {
        name,
        dim,
        scale: Scale::Factor(f),
    }
}

/// Every unit the format accepts.
pub static UNITS: &[Unit] = &[
    u("m", Dim::LENGTH, 1.0),
    u("cm", Dim::LENGTH, 1e-2),
    u("mm", Dim::LENGTH, 1e-3),
    u("rad", Dim::ANGLE, 1.0),
    Unit {
        name: "deg",
        dim: Dim::ANGLE,
        scale: Scale::Degree,
    },
    u("kg", Dim::MASS, 1.0),
    u("g", Dim::MASS, 1e-3),
    u("kg*m^2", Dim::INERTIA, 1.0),
    u("kg*cm^2", Dim::INERTIA, 1e-4),
    u("kg*mm^2", Dim::INERTIA, 1e-6),
    u("g*cm^2", Dim::INERTIA, 1e-7),
    u("g*mm^2", Dim::INERTIA, 1e-9),
    u("m/s^2", Dim::ACCELERATION, 1.0),
    u("1/m", Dim::CURVATURE, 1.0),
    u("1/mm", Dim::CURVATURE, 1e3),
    u("N", Dim::FORCE, 1.0),
    u("N*m", Dim::TORQUE, 1.0),
    u("N*m/rad", Dim::ROT_STIFFNESS, 1.0),
    u("N*m*s/rad", Dim::ROT_DAMPING, 1.0),
    u("N/m", Dim::LIN_STIFFNESS, 1.0),
    u("N*s/m", Dim::LIN_DAMPING, 1.0),
    u("N*m^2", Dim::BEND_STIFFNESS, 1.0),
    u("Pa", Dim::PRESSURE, 1.0),
    u("kPa", Dim::PRESSURE, 1e3),
    u("MPa", Dim::PRESSURE, 1e6),
    u("GPa", Dim::PRESSURE, 1e9),
    u("m^4", Dim::SECOND_MOMENT, 1.0),
    u("mm^4", Dim::SECOND_MOMENT, 1e-12),
    u("m^2", Dim::AREA, 1.0),
    u("mm^2", Dim::AREA, 1e-6),
];

fn is_word_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c == b'^'
}

/// Length in bytes of the match of `spelling` at the start of `s`, if any.
fn match_spelling(spelling: &str, s: &str) -> Option<usize> {
    let sb = s.as_bytes();
    let mut i = 0;
    for &c in spelling.as_bytes() {
        if c == b'*' {
            while i < sb.len() && (sb[i] == b' ' || sb[i] == b'\t') {
                i += 1;
            }
            if i < sb.len() && sb[i] == b'*' {
                i += 1;
            }
            while i < sb.len() && (sb[i] == b' ' || sb[i] == b'\t') {
                i += 1;
            }
        } else if i < sb.len() && sb[i] == c {
            i += 1;
        } else {
            return None;
        }
    }
    if i < sb.len() && is_word_char(sb[i]) {
        return None;
    }
    Some(i)
}

/// The longest unit spelling at the start of `s` (no leading space):
/// returns the unit and the number of bytes it covers.
pub fn match_unit(s: &str) -> Option<(&'static Unit, usize)> {
    UNITS
        .iter()
        .filter_map(|u| match_spelling(u.name, s).map(|n| (u, n)))
        .max_by_key(|(_, n)| *n)
}

/// The quantity a numeric field holds; decides the expected dimension and
/// which default unit a bare number takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldKind {
    Length,
    Angle,
    Mass,
    Inertia,
    Acceleration,
    Dimensionless,
    Curvature,
    Force,
    Torque,
    RotDamping,
    LinStiffness,
    LinDamping,
    BendStiffness,
    Pressure,
    SecondMoment,
    Area,
    /// Anything goes (generic joints, soft damping).
    Any,
}

impl FieldKind {
    pub fn dim(self) -> Option<Dim> {
        Some(match self {
            FieldKind::Length => Dim::LENGTH,
            FieldKind::Angle => Dim::ANGLE,
            FieldKind::Mass => Dim::MASS,
            FieldKind::Inertia => Dim::INERTIA,
            FieldKind::Acceleration => Dim::ACCELERATION,
            FieldKind::Dimensionless => Dim::NONE,
            FieldKind::Curvature => Dim::CURVATURE,
            FieldKind::Force => Dim::FORCE,
            FieldKind::Torque => Dim::TORQUE,
            FieldKind::RotDamping => Dim::ROT_DAMPING,
            FieldKind::LinStiffness => Dim::LIN_STIFFNESS,
            FieldKind::LinDamping => Dim::LIN_DAMPING,
            FieldKind::BendStiffness => Dim::BEND_STIFFNESS,
            FieldKind::Pressure => Dim::PRESSURE,
            FieldKind::SecondMoment => Dim::SECOND_MOMENT,
            FieldKind::Area => Dim::AREA,
            FieldKind::Any => return None,
        })
    }

    /// Name of the unit a bare number in this field is read in.
    pub fn default_unit(self, units: Units) -> &'static str {
        match self {
            FieldKind::Length => match units.length {
                LengthUnit::M => "m",
                LengthUnit::Mm => "mm",
            },
            FieldKind::Angle => match units.angle {
                AngleUnit::Rad => "rad",
                AngleUnit::Deg => "deg",
            },
            FieldKind::Mass => "kg",
            FieldKind::Inertia => "kg*m^2",
            FieldKind::Acceleration => "m/s^2",
            FieldKind::Curvature => "1/m",
            FieldKind::Force => "N",
            FieldKind::Torque => "N*m",
            FieldKind::RotDamping => "N*m*s/rad",
            FieldKind::LinStiffness => "N/m",
            FieldKind::LinDamping => "N*s/m",
            FieldKind::BendStiffness => "N*m^2",
            FieldKind::Pressure => "Pa",
            FieldKind::SecondMoment => "m^4",
            FieldKind::Area => "m^2",
            FieldKind::Dimensionless | FieldKind::Any => "",
        }
    }
}

/// `v` in `unit`, converted to an SI expression (degrees stay exact).
pub fn scaled(v: f64, unit: &Unit) -> Expr {
    match unit.scale {
        Scale::Factor(f) => Expr::Num(v * f),
        Scale::Degree => degrees(v),
    }
}

/// `v` degrees as `Num(v) * Pi / Num(180)` (zero stays `Num(0)`).
pub fn degrees(v: f64) -> Expr {
    if v == 0.0 {
        return Expr::Num(0.0);
    }
    Expr::Div(
        Box::new(Expr::Mul(Box::new(Expr::Num(v)), Box::new(Expr::Pi))),
        Box::new(Expr::Num(180.0)),
    )
}

/// A bare number in a field of `kind`, in the file's default unit.
pub fn default_scaled(v: f64, kind: FieldKind, units: Units) -> Expr {
    match UNITS.iter().find(|u| u.name == kind.default_unit(units)) {
        Some(unit) => scaled(v, unit),
        None => Expr::Num(v),
    }
}

/// The parameter quantity for a dimension (`None`: unknown).
pub fn quantity_of(d: Option<Dim>) -> Quantity {
    match d {
        Some(Dim::LENGTH) => Quantity::Length,
        Some(Dim::ANGLE) => Quantity::Angle,
        Some(Dim::MASS) => Quantity::Mass,
        Some(Dim::INERTIA) => Quantity::Inertia,
        Some(Dim::ROT_STIFFNESS) => Quantity::Stiffness,
        Some(Dim::ROT_DAMPING) => Quantity::Damping,
        Some(Dim::PRESSURE) => Quantity::Pressure,
        Some(Dim::NONE) => Quantity::Dimensionless,
        _ => Quantity::Other,
    }
}

/// The field kind a declared parameter quantity stands for.
pub fn quantity_kind(q: Quantity) -> FieldKind {
    match q {
        Quantity::Length => FieldKind::Length,
        Quantity::Angle => FieldKind::Angle,
        Quantity::Mass => FieldKind::Mass,
        Quantity::Inertia => FieldKind::Inertia,
        Quantity::Stiffness => FieldKind::Torque,
        Quantity::Damping => FieldKind::RotDamping,
        Quantity::Pressure => FieldKind::Pressure,
        Quantity::Dimensionless => FieldKind::Dimensionless,
        Quantity::Other => FieldKind::Any,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_match_and_spacing() {
        assert_eq!(match_unit("mm").unwrap().0.name, "mm");
        assert_eq!(match_unit("m").unwrap().0.name, "m");
        assert_eq!(match_unit("kg m^2").unwrap().0.name, "kg*m^2");
        assert_eq!(match_unit("kg*m^2 + x").unwrap().1, 6);
        assert_eq!(match_unit("kg * A1").unwrap().0.name, "kg");
        assert_eq!(match_unit("Nm").unwrap().0.name, "N*m");
        assert!(match_unit("mmm").is_none());
        assert!(match_unit("meter").is_none());
    }

    #[test]
    fn compatibility_ignores_angle() {
        assert!(Dim::ANGLE.compatible(Dim::NONE));
        assert!(!Dim::ANGLE.compatible(Dim::LENGTH));
        assert_eq!(Dim::MASS.mul(Dim::LENGTH).mul(Dim::LENGTH), Dim::INERTIA);
        assert_eq!(Dim::LENGTH.div(Dim::LENGTH), Dim::NONE);
    }

    #[test]
    fn degrees_stay_exact() {
        let e = scaled(90.0, match_unit("deg").unwrap().0);
        assert_eq!(
            e,
            Expr::Div(
                Box::new(Expr::Mul(Box::new(Expr::Num(90.0)), Box::new(Expr::Pi))),
                Box::new(Expr::Num(180.0))
            )
        );
        let u = Units {
            length: LengthUnit::Mm,
            angle: AngleUnit::Deg,
        };
        assert_eq!(default_scaled(50.0, FieldKind::Length, u), Expr::Num(0.05));
        assert_eq!(default_scaled(2.0, FieldKind::Mass, u), Expr::Num(2.0));
    }
}
