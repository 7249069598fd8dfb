//! The file as written: serde structs over TOML, with spans.
//!
//! Every element that can fail on its own (a section, a parameter, a joint,
//! a chain, a DH row, a frame) is wrapped in [`Checked`], so one bad row
//! does not hide the errors of the others. Numeric fields are [`RawNum`],
//! which accepts any TOML value and leaves the type check to validation,
//! where the span of the offending value is known. Enumerated strings
//! (`kind`, `convention`, ...) are plain strings checked later, for the same
//! reason.

use serde::de::{self, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::marker::PhantomData;

pub(crate) use toml::Spanned;

/// `T`, or the message of the serde error that stopped it.
#[derive(Debug)]
pub(crate) enum Checked<T> {
    Ok(T),
    Err(String),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Checked<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match T::deserialize(d) {
            Ok(v) => Checked::Ok(v),
            Err(e) => Checked::Err(e.to_string()),
        })
    }
}

/// A table read as a list of entries in file order.
#[derive(Debug)]
pub(crate) struct Entries<V>(pub Vec<(Spanned<String>, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V2<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for V2<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = m.next_key::<Spanned<String>>()? {
                    v.push((k, m.next_value::<V>()?));
                }
                Ok(Entries(v))
            }
        }
        d.deserialize_map(V2(PhantomData))
    }
}

/// The key under which toml hands a date/time value to serde.
pub(crate) const DATETIME_KEY: &str = "$__toml_private_datetime";

/// Any TOML value in a numeric field.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RawNum {
    Int(i64),
    Float(f64),
    Str(String),
    /// Not a number or a string: the TOML type found (for the message).
    Wrong(&'static str),
}

impl<'de> Deserialize<'de> for RawNum {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawNum;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an expression string")
            }
            fn visit_bool<E>(self, _: bool) -> Result<RawNum, E> {
                Ok(RawNum::Wrong("a boolean"))
            }
            fn visit_i64<E>(self, v: i64) -> Result<RawNum, E> {
                Ok(RawNum::Int(v))
            }
            fn visit_u64<E>(self, v: u64) -> Result<RawNum, E> {
                Ok(RawNum::Float(v as f64))
            }
            fn visit_f64<E>(self, v: f64) -> Result<RawNum, E> {
                Ok(RawNum::Float(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<RawNum, E> {
                Ok(RawNum::Str(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<RawNum, A::Error> {
                while s.next_element::<IgnoredAny>()?.is_some() {}
                Ok(RawNum::Wrong("an array"))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<RawNum, A::Error> {
                // toml hands a date/time over as a table with one private key.
                let mut found = "a table";
                while let Some(k) = m.next_key::<String>()? {
                    if k == DATETIME_KEY {
                        found = "a date/time";
                    }
                    m.next_value::<IgnoredAny>()?;
                }
                Ok(RawNum::Wrong(found))
            }
        }
        d.deserialize_any(V)
    }
}

/// A short form (a value) or the full table form of an entry.
#[derive(Debug)]
pub(crate) enum Short<T> {
    Value(RawNum),
    Table(T),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Short<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Short<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a value or a table")
            }
            fn visit_bool<E>(self, _: bool) -> Result<Self::Value, E> {
                Ok(Short::Value(RawNum::Wrong("a boolean")))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Self::Value, E> {
                Ok(Short::Value(RawNum::Int(v)))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Self::Value, E> {
                Ok(Short::Value(RawNum::Float(v as f64)))
            }
            fn visit_f64<E>(self, v: f64) -> Result<Self::Value, E> {
                Ok(Short::Value(RawNum::Float(v)))
            }
            fn visit_str<E>(self, v: &str) -> Result<Self::Value, E> {
                Ok(Short::Value(RawNum::Str(v.to_string())))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Self::Value, A::Error> {
                while s.next_element::<IgnoredAny>()?.is_some() {}
                Ok(Short::Value(RawNum::Wrong("an array")))
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<Self::Value, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(m)).map(Short::Table)
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// `"all"` or a list of names.
#[derive(Debug)]
pub(crate) enum AllOrList {
    All(String),
    List(Vec<Spanned<String>>),
}

impl<'de> Deserialize<'de> for AllOrList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = AllOrList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"all\" or a list of names")
            }
            fn visit_str<E>(self, v: &str) -> Result<AllOrList, E> {
                Ok(AllOrList::All(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<AllOrList, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = s.next_element::<Spanned<String>>()? {
                    v.push(x);
                }
                Ok(AllOrList::List(v))
            }
        }
        d.deserialize_any(V)
    }
}

pub(crate) type Num = Spanned<RawNum>;
pub(crate) type Vec3 = Spanned<Vec<Num>>;
pub(crate) type Mat3 = Spanned<Vec<Spanned<Vec<Num>>>>;
pub(crate) type Name = Spanned<String>;
/// A row of expression strings (`input_map`).
pub(crate) type StrRow = Spanned<Vec<Spanned<String>>>;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFile {
    /// `urdf = "robot.urdf"`: the URDF whose links and joints the model adds.
    pub urdf: Option<Spanned<String>>,
    pub model: Option<Spanned<Checked<RawModel>>>,
    pub params: Option<Entries<Spanned<Checked<Short<RawParam>>>>>,
    pub joints: Option<Entries<Spanned<Checked<Short<RawJoint>>>>>,
    pub chain: Option<Vec<Spanned<Checked<RawChain>>>>,
    pub frame: Option<Vec<Spanned<Checked<RawFrame>>>>,
    /// Inertial data keyed by frame name (alternative to inline `inertia`).
    pub inertia: Option<Entries<Spanned<Checked<RawInertia>>>>,
    pub outputs: Option<Spanned<Checked<RawOutputs>>>,
    /// Tendons (`[[tendon]]`).
    pub tendon: Option<Vec<Spanned<Checked<crate::tendons::RawTendon>>>>,
    /// Energy expressions (`[lagrangian]`).
    pub lagrangian: Option<Spanned<Checked<RawLagrangian>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table (`[lagrangian]` with `kinetic`, `potential`, `dissipation`, `inputs`, `input_map`)"
)]
pub(crate) struct RawLagrangian {
    pub kinetic: Option<Spanned<String>>,
    pub potential: Option<Spanned<String>>,
    pub dissipation: Option<Spanned<String>>,
    pub inputs: Option<Spanned<Vec<Name>>>,
    pub input_map: Option<Spanned<Vec<StrRow>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table (`[model]` with `name = \"...\"`)")]
pub(crate) struct RawModel {
    pub name: Name,
    pub description: Option<Spanned<String>>,
    pub units: Option<RawUnits>,
    pub gravity: Option<Vec3>,
    pub precisions: Option<Spanned<Vec<Name>>>,
    /// The f32 kernels' sine, cosine and atan2: `"fast"`, `"libm"` or a
    /// Rust module path.
    pub trig: Option<Name>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `units = { length = \"mm\", angle = \"deg\" }`"
)]
pub(crate) struct RawUnits {
    pub length: Option<Name>,
    pub angle: Option<Name>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a value or a table such as `{ value = \"50 mm\", runtime = true }`"
)]
pub(crate) struct RawParam {
    pub value: Num,
    pub runtime: Option<bool>,
    pub doc: Option<Spanned<String>>,
    pub quantity: Option<Name>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a joint kind or a table such as `{ kind = \"revolute\", limits = [-90, 90] }`"
)]
pub(crate) struct RawJoint {
    pub kind: Name,
    pub limits: Option<Spanned<Vec<Num>>>,
    pub coupling: Option<Num>,
    pub viscous: Option<Num>,
    pub coulomb: Option<Num>,
    pub rotor_inertia: Option<Num>,
    pub urdf_name: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table (`[[chain]]` with `parent`, `convention` and `rows`)"
)]
pub(crate) struct RawChain {
    pub name: Option<Name>,
    pub parent: Name,
    pub convention: Option<Name>,
    pub rows: Vec<Spanned<Checked<RawRow>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ frame = \"link1\", a = 0, alpha = 0, d = 0, theta = \"q1\" }`"
)]
pub(crate) struct RawRow {
    pub frame: Name,
    pub a: Option<Num>,
    pub alpha: Option<Num>,
    pub d: Option<Num>,
    pub theta: Option<Num>,
    pub soft: Option<Spanned<RawSoft>>,
    pub inertia: Option<Spanned<RawInertia>>,
    pub tool: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table (`[[frame]]` with `name` and `parent`)")]
pub(crate) struct RawFrame {
    pub name: Name,
    pub parent: Name,
    pub translation: Option<Vec3>,
    pub rpy: Option<Vec3>,
    pub axis_angle: Option<Spanned<RawAxisAngle>>,
    pub matrix: Option<Mat3>,
    pub soft: Option<Spanned<RawSoft>>,
    pub rolling: Option<Spanned<crate::rolling::RawRolling>>,
    pub inertia: Option<Spanned<RawInertia>>,
    pub tool: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `axis_angle = { axis = [0, 0, 1], angle = \"q1\" }`"
)]
pub(crate) struct RawAxisAngle {
    pub axis: Vec3,
    pub angle: Num,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ mass = 1.2, com = [0, 0, 0], ixx = 1e-3, iyy = 1e-3, izz = 1e-3 }`"
)]
pub(crate) struct RawInertia {
    pub mass: Num,
    pub com: Option<Vec3>,
    pub inertia: Option<Mat3>,
    pub ixx: Option<Num>,
    pub iyy: Option<Num>,
    pub izz: Option<Num>,
    pub ixy: Option<Num>,
    pub ixz: Option<Num>,
    pub iyz: Option<Num>,
    pub check_triangle: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `soft = { parametrisation = \"kappa_phi_l\", kappa = \"k\", phi = \"phi\", end_frame = \"arc\", length = \"100 mm\" }`"
)]
pub(crate) struct RawSoft {
    pub parametrisation: Name,
    pub kappa: Option<Name>,
    pub phi: Option<Name>,
    pub arc_length: Option<Name>,
    pub dx: Option<Name>,
    pub dy: Option<Name>,
    pub dl: Option<Name>,
    pub radius: Option<Num>,
    pub end_frame: Name,
    pub length: Num,
    pub cables: Option<Vec<Spanned<RawCable>>>,
    pub disks: Option<Spanned<i64>>,
    pub bending_stiffness: Option<Num>,
    pub elongation_stiffness: Option<Num>,
    pub damping: Option<Num>,
    pub mass: Option<Num>,
    pub lumping: Option<Spanned<Short<RawLumping>>>,
    pub youngs_modulus: Option<Num>,
    pub second_moment: Option<Num>,
    pub chambers: Option<Vec<Spanned<RawChamber>>>,
    pub tubes: Option<Vec<Spanned<RawTube>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ angle = 0, radius = \"5 mm\", area = \"20 mm^2\" }`"
)]
pub(crate) struct RawChamber {
    pub angle: Num,
    pub radius: Num,
    pub area: Num,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ rotation = \"th1\", precurvature = \"10 1/m\", bending_stiffness = \"0.01 N*m^2\" }`"
)]
pub(crate) struct RawTube {
    pub rotation: Name,
    pub precurvature: Num,
    pub bending_stiffness: Option<Num>,
    pub youngs_modulus: Option<Num>,
    pub second_moment: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `{ angle = 90, radius = \"8 mm\" }`"
)]
pub(crate) struct RawCable {
    pub angle: Num,
    pub radius: Num,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "\"chord_midpoint\", \"arc_centroid\" or a table such as `{ distributed = 4 }`"
)]
pub(crate) struct RawLumping {
    pub distributed: Spanned<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table (`[outputs]`)")]
pub(crate) struct RawOutputs {
    pub fk: Option<Vec<Name>>,
    pub jacobian: Option<Vec<Name>>,
    pub static_force: Option<Vec<Name>>,
    pub jacobian_derivative: Option<Vec<Name>>,
    pub ik_closed_form: Option<Vec<Name>>,
    pub ik_numeric: Option<Vec<Name>>,
    pub tensions: Option<Vec<Name>>,
    pub dynamics: Option<Spanned<AllOrList>>,
}

impl RawOutputs {
    /// The frames written for a per-frame output (the catalogue's keys).
    pub(crate) fn frame_list(&self, kind: crate::catalogue::FrameOutput) -> &Option<Vec<Name>> {
        use crate::catalogue::FrameOutput as F;
        match kind {
            F::Fk => &self.fk,
            F::Jacobian => &self.jacobian,
            F::StaticForce => &self.static_force,
            F::JacobianDerivative => &self.jacobian_derivative,
            F::IkClosedForm => &self.ik_closed_form,
            F::IkNumeric => &self.ik_numeric,
            F::Tensions => &self.tensions,
        }
    }
}
