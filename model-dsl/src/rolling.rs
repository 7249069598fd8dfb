//! Rolling contact joints: a `[[frame]]` with `rolling = { joint, radius,
//! cone_half_angle }`, lowered to ordinary pose frames driven by one
//! coordinate.
//!
//! Two equal cylinders of radius `R` (axes along x of the proximal frame,
//! line of centres along its z axis) rolling on each other without slip:
//! when the distal body has turned by `theta`, each cylinder has rolled
//! through `theta / 2`, so the distal frame (at the distal cylinder's
//! centre) is `Rx(theta/2) Tz(2R) Rx(theta/2)`, two coaxial hinges of
//! `theta / 2` each, `2R` apart. Its origin sits at `Rx(theta/2) [0, 0, 2R]`
//! (for `R = 6 mm`, `theta = 60 deg`: `[0, -6, 10.3923] mm`).
//!
//! Two equal cones of half-angle `alpha` with a common apex: the axes are
//! `2 alpha` apart (tilted about y) and every frame origin is at the
//! distance `R` from the contact line, so the distal frame is
//! `Rx(theta/2) Ry(alpha) Tz(2R) Ry(alpha) Rx(theta/2)`: rotation
//! `Rx(theta/2) Ry(2 alpha) Rx(theta/2)`, origin `Rx(theta/2) Ry(alpha) [0, 0, 2R]`.
//!
//! The file's frame becomes the last of two (cylinder) or three (cone)
//! frames; the ones before it are named `<frame> rolling` (the first hinge)
//! and `<frame> cone` (the fixed tilt).

use crate::ctx::Ctx;
use crate::diag::Diag;
use crate::ir::{Expr, Joint, JointId, JointKind, Rotation, Transform};
use crate::numeric::Field;
use crate::raw::{Name, Num, RawFrame, Spanned};
use crate::units::FieldKind;
use serde::Deserialize;

/// `rolling = { joint = "th1", radius = "6 mm", cone_half_angle = "10 deg" }`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table such as `rolling = { joint = \"th1\", radius = \"6 mm\" }`"
)]
pub(crate) struct RawRolling {
    pub joint: Name,
    pub radius: Num,
    pub cone_half_angle: Option<Num>,
}

/// Which of the frames a rolling joint lowers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    /// The first hinge, `Rx(theta/2)`, named `<frame> rolling`.
    First,
    /// Cones only: the fixed `Ry(alpha) Tz(2R) Ry(alpha)`, named `<frame> cone`.
    Tilt,
    /// The file's frame: `Tz(2R) Rx(theta/2)` (cylinders) or `Rx(theta/2)` (cones).
    Last,
}

/// The geometry of a lowered rolling joint (for tendon routing).
#[derive(Clone, Debug)]
pub(crate) struct RollingJoint {
    pub joint: JointId,
    /// The radius `R`, m.
    pub radius: Expr,
    /// The cone half-angle, rad (`Num(0)`: cylinders).
    pub cone_half_angle: Expr,
}

/// The frames a rolling `[[frame]]` becomes: `(part, name, parent)`, parents
/// first; the last is the file's own frame with the file's parent.
pub(crate) fn pieces(f: &RawFrame, r: &RawRolling) -> Vec<(Part, String, Option<String>)> {
    let name = f.name.get_ref();
    let first = format!("{name} rolling");
    let mut out = vec![(Part::First, first.clone(), None)];
    if r.cone_half_angle.is_some() {
        let tilt = format!("{name} cone");
        out.push((Part::Tilt, tilt.clone(), Some(first)));
        out.push((Part::Last, name.clone(), Some(tilt)));
    } else {
        out.push((Part::Last, name.clone(), Some(first)));
    }
    out
}

fn half(j: JointId) -> Expr {
    Expr::Mul(Box::new(Expr::Num(0.5)), Box::new(Expr::Joint(j)))
}

fn zero3() -> [Expr; 3] {
    [Expr::Num(0.0), Expr::Num(0.0), Expr::Num(0.0)]
}

/// The transform of one part. Only [`Part::Last`] reports errors (every
/// part reads the same fields) and records the joint in `cx.rolling`.
pub(crate) fn transform(
    cx: &mut Ctx,
    f: &RawFrame,
    r: &Spanned<RawRolling>,
    part: Part,
    joints: &[Joint],
) -> Option<Transform> {
    let before = cx.diags.len();
    let geo = geometry(cx, f, r, joints);
    if part != Part::Last {
        cx.diags.truncate(before);
    }
    let (g, alpha) = geo?;
    let ex = Rotation::AxisAngle {
        axis: [1.0, 0.0, 0.0],
        angle: half(g.joint),
    };
    let two_r = Expr::Mul(Box::new(Expr::Num(2.0)), Box::new(g.radius.clone()));
    let t = match part {
        Part::First => Transform::Pose {
            translation: zero3(),
            rotation: ex,
        },
        Part::Tilt => {
            let r2 = cx.eval(&two_r);
            Transform::Pose {
                translation: [Expr::Num(r2 * alpha.sin()), Expr::Num(0.0), Expr::Num(r2 * alpha.cos())],
                rotation: Rotation::Rpy {
                    roll: Expr::Num(0.0),
                    pitch: Expr::Mul(Box::new(Expr::Num(2.0)), Box::new(g.cone_half_angle.clone())),
                    yaw: Expr::Num(0.0),
                },
            }
        }
        Part::Last if r.get_ref().cone_half_angle.is_some() => Transform::Pose {
            translation: zero3(),
            rotation: ex,
        },
        Part::Last => Transform::Pose {
            translation: [Expr::Num(0.0), Expr::Num(0.0), two_r],
            rotation: ex,
        },
    };
    if part == Part::Last {
        cx.rolling.push(g);
    }
    Some(t)
}

/// Check the fields; the joint's geometry and the half-angle in rad.
fn geometry(cx: &mut Ctx, f: &RawFrame, r: &Spanned<RawRolling>, joints: &[Joint]) -> Option<(RollingJoint, f64)> {
    let name = f.name.get_ref();
    let pose_keys: Vec<&str> = [
        ("translation", f.translation.is_some()),
        ("rpy", f.rpy.is_some()),
        ("axis_angle", f.axis_angle.is_some()),
        ("matrix", f.matrix.is_some()),
        ("soft", f.soft.is_some()),
    ]
    .iter()
    .filter(|x| x.1)
    .map(|x| x.0)
    .collect();
    if !pose_keys.is_empty() {
        cx.push(
            Diag::new(format!("frame `{name}` is a rolling contact joint and a pose at once"))
                .at(r.span(), "rolling contact joint")
                .help(format!(
                    "remove {} (the rolling joint places the frame; put a fixed offset in a separate [[frame]])",
                    pose_keys.join(", ")
                )),
        );
        return None;
    }
    let rr = r.get_ref();
    let radius = cx.constant(&rr.radius, Field::new("radius", FieldKind::Length));
    let alpha = match &rr.cone_half_angle {
        Some(a) => cx.constant(a, Field::new("cone_half_angle", FieldKind::Angle)),
        None => None,
    };
    let joint = rolling_joint(cx, &rr.joint, joints);
    let (rv, rx) = radius?;
    if rx <= 0.0 {
        cx.push(
            Diag::new(format!("the radius of rolling contact joint `{name}` must be positive"))
                .at(rv.span, format!("evaluates to {rx} m"))
                .help("`radius` is the radius R of the two rolling surfaces (their centres are 2R apart), e.g. `radius = \"6 mm\"`"),
        );
        return None;
    }
    let (alpha_expr, ax) = match (&rr.cone_half_angle, alpha) {
        (None, _) => (Expr::Num(0.0), 0.0),
        (Some(_), None) => return None,
        (Some(_), Some((av, ax))) => {
            if !(ax > 0.0 && ax < std::f64::consts::FRAC_PI_2) {
                cx.push(
                    Diag::new(format!(
                        "the cone half-angle of rolling contact joint `{name}` is out of range"
                    ))
                    .at(av.span, format!("evaluates to {ax} rad"))
                    .help("a cone half-angle lies strictly between 0 and 90 deg; leave the key out for cylinders"),
                );
                return None;
            }
            (av.expr, ax)
        }
    };
    Some((
        RollingJoint {
            joint: joint?,
            radius: rv.expr,
            cone_half_angle: alpha_expr,
        },
        ax,
    ))
}

/// The joint a rolling element names: it must exist and be revolute.
pub(crate) fn rolling_joint(cx: &mut Ctx, name: &Name, joints: &[Joint]) -> Option<JointId> {
    let j = crate::tendons::joint_named(cx, name)?;
    let kind = joints.get(j.0).map(|x| x.kind)?;
    if kind != JointKind::Revolute {
        let what = crate::joints::kind_name(kind);
        cx.push(
            Diag::new(format!("rolling contact joint `{}` is declared {what}", name.get_ref()))
                .at(name.span(), format!("a {what} joint"))
                .note("a rolling contact joint turns: its coordinate is the angle theta between the two bodies")
                .help(format!("declare it `{} = \"revolute\"` in [joints]", name.get_ref())),
        );
        return None;
    }
    Some(j)
}
