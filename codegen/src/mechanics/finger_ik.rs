//! Closed-form inverse kinematics of a finger: recognising the structure
//! and reducing it to the constants of the closed form.
//!
//! A frame qualifies when the chain from the base to it has exactly three
//! revolute joints, each the `theta` of a DH row (`theta = ±q + offset`,
//! constant `a`, `alpha`, `d`), everything else fixed, and
//!
//! 1. the first joint's axis (the *spread*) is perpendicular to the second
//!    (`n = R1 e_z` has no component along the spread axis), and
//! 2. the second and third axes are parallel (`R2 e_z = s e_z`, `s = ±1`),
//!
//! which is a Barrett finger (and any planar two-link finger on a spread
//! joint). Writing the chain as `T(p) = M0 Rz(q1) M1 Rz(q2) M2 Rz(q3) m3`
//! (joint offsets folded into the constant transforms, `m3` the frame
//! origin in the third joint's frame), with `w = M0^-1 p`:
//!
//! - the two parallel joints move the origin in the plane `n . u = c` of
//!   the spread frame, `c = n . t1 + t2_z + s m3_z`; the in-plane
//!   coordinates are `rho = m . u` (`m = e_z x n`, horizontal) and
//!   `zeta = u_z`;
//! - spread: `|w_xy|^2 = c^2 + rho^2` gives `rho = ±sqrt(|w_xy|^2 - c^2)`
//!   (the spread branch) and `q1 = atan2(w_y, w_x) - phi_n - atan2(rho, c)`,
//!   `phi_n` the angle of `n`; `zeta = w_z`;
//! - planar two-link: with `X = rho - rho0`, `Y = zeta - zeta0` (`rho0 =
//!   m . t1`, `zeta0 = t1_z`), the law of cosines in the plane gives
//!   `D = (X^2 + Y^2 - L2^2 - L3^2) / (2 L2 L3) = cos(psi + gamma3 - tau2)`
//!   (`L2`, `tau2`: length and angle of `t2_xy`; `L3`, `gamma3`: of
//!   `(m3_x, s m3_y)`), so `psi = ±atan2(sqrt(1 - D^2), D) - gamma3 + tau2`
//!   (the elbow branch) and `q3 = s (psi - beta)`, `beta` the angle of
//!   `R2 e_x`;
//! - `q2 = phi_a + sigma atan2(Y, X) - angle(t2_xy + Rz(psi) (m3_x, s m3_y))`,
//!   where `a = R1^T m` (angle `phi_a`) and `b = R1^T e_z` span the plane in
//!   the second joint's frame and `sigma = (a x b)_z`.
//!
//! Every angle is an `atan2` (no quadrant is lost). The analysis is numeric
//! (f64, at the parameters' values), so geometry with runtime parameters
//! is refused. The derivation is in the spirit of Pieper's decomposition
//! (Pieper 1968; Craig, *Introduction to Robotics*, section 4.7).
//!
//! A chain of two parallel revolute joints (a finger without a spread
//! joint) is reduced by [`super::planar_ik`]; [`analyse`] walks the chain
//! once and returns either form as a [`ClosedFormIk`].

use crate::kernel::ik::{ClosedFormIk, FingerIk};
use model_dsl::{DhConvention, Expr, Frame, FrameId, Joint, JointId, JointKind, Param, Rotation, Transform};

/// Tolerance of the structure tests (cosines, unit-vector components).
const TOL: f64 = 1e-9;

type Mat = [[f64; 4]; 4];

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn eye() -> Mat {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

fn rot(axis: usize, a: f64) -> Mat {
    let (s, c) = a.sin_cos();
    let mut m = eye();
    let (i, j) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    m[i][i] = c;
    m[j][j] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m
}

fn trans(x: f64, y: f64, z: f64) -> Mat {
    let mut m = eye();
    m[0][3] = x;
    m[1][3] = y;
    m[2][3] = z;
    m
}

/// Rounding of the products (`sin(pi/2)` and friends): entries within
/// 1e-15 of an integer are snapped to it, so listings read `0` and `1`.
fn snap(m: &mut Mat) {
    for v in m.iter_mut().flatten() {
        if (*v - v.round()).abs() < 1e-15 {
            *v = v.round() + 0.0;
        }
    }
}

/// Evaluate a joint-free expression; `Err` names a joint or a runtime
/// parameter that makes it non-constant.
fn constant(e: &Expr, params: &[Param], joints: &[Joint]) -> Result<f64, String> {
    let rec = |x: &Expr| constant(x, params, joints);
    Ok(match e {
        Expr::Num(v) => *v,
        Expr::Pi => core::f64::consts::PI,
        Expr::Param(p) => {
            let p = &params[p.0];
            if p.runtime {
                return Err(format!("the runtime parameter `{}`", p.name));
            }
            p.value
        }
        Expr::Joint(j) => return Err(format!("the joint `{}`", joints[j.0].name)),
        Expr::Neg(a) => -rec(a)?,
        Expr::Add(a, b) => rec(a)? + rec(b)?,
        Expr::Sub(a, b) => rec(a)? - rec(b)?,
        Expr::Mul(a, b) => rec(a)? * rec(b)?,
        Expr::Div(a, b) => rec(a)? / rec(b)?,
    })
}

/// The joints an expression mentions.
fn joints_of(e: &Expr, out: &mut Vec<JointId>) {
    match e {
        Expr::Joint(j) => {
            if !out.contains(j) {
                out.push(*j)
            }
        }
        Expr::Num(_) | Expr::Pi | Expr::Param(_) => {}
        Expr::Neg(a) => joints_of(a, out),
        Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
            joints_of(a, out);
            joints_of(b, out)
        }
    }
}

/// `theta = k q + offset` with `q` an independent revolute joint and
/// `k = ±1`: `(q, k, offset)`.
fn affine_theta(theta: &Expr, params: &[Param], joints: &[Joint]) -> Result<(JointId, f64, f64), String> {
    let mut js = Vec::new();
    joints_of(theta, &mut js);
    let [j] = js[..] else {
        return Err("a row's `theta` must mention exactly one joint".into());
    };
    let joint = &joints[j.0];
    if joint.kind != JointKind::Revolute || joint.coupling.is_some() {
        return Err(format!("joint `{}` is not an independent revolute joint", joint.name));
    }
    let at = |v: f64| eval_at(theta, params, j, v);
    let (off, k) = (at(0.0)?, at(1.0)? - at(0.0)?);
    if (k.abs() - 1.0).abs() > TOL || (at(2.0)? - off - 2.0 * k).abs() > TOL {
        return Err(format!("the angle of joint `{}` is not `±{0} + offset`", joint.name));
    }
    Ok((j, k.signum(), off))
}

fn eval_at(e: &Expr, params: &[Param], j: JointId, v: f64) -> Result<f64, String> {
    let rec = |x: &Expr| eval_at(x, params, j, v);
    Ok(match e {
        Expr::Joint(k) if *k == j => v,
        Expr::Neg(a) => -rec(a)?,
        Expr::Add(a, b) => rec(a)? + rec(b)?,
        Expr::Sub(a, b) => rec(a)? - rec(b)?,
        Expr::Mul(a, b) => rec(a)? * rec(b)?,
        Expr::Div(a, b) => rec(a)? / rec(b)?,
        other => constant(other, params, &[])?,
    })
}

/// A fixed frame's transform.
fn fixed(t: &Transform, params: &[Param], joints: &[Joint]) -> Result<Mat, String> {
    let k = |e: &Expr| constant(e, params, joints);
    match t {
        Transform::Dh {
            convention,
            a,
            alpha,
            d,
            theta,
        } => {
            let (a, al, d, th) = (k(a)?, k(alpha)?, k(d)?, k(theta)?);
            Ok(match convention {
                DhConvention::Modified => mul(
                    &mul(&rot(0, al), &trans(a, 0.0, 0.0)),
                    &mul(&rot(2, th), &trans(0.0, 0.0, d)),
                ),
                DhConvention::Standard => mul(
                    &mul(&rot(2, th), &trans(0.0, 0.0, d)),
                    &mul(&trans(a, 0.0, 0.0), &rot(0, al)),
                ),
            })
        }
        Transform::Pose { translation, rotation } => {
            let tr = trans(k(&translation[0])?, k(&translation[1])?, k(&translation[2])?);
            let r = match rotation {
                Rotation::Identity => eye(),
                Rotation::Rpy { roll, pitch, yaw } => {
                    mul(&mul(&rot(2, k(yaw)?), &rot(1, k(pitch)?)), &rot(0, k(roll)?))
                }
                Rotation::AxisAngle { axis, angle } => {
                    let (s, c) = k(angle)?.sin_cos();
                    let [x, y, z] = *axis;
                    let v = 1.0 - c;
                    let mut m = eye();
                    m[0][..3].copy_from_slice(&[c + x * x * v, x * y * v - z * s, x * z * v + y * s]);
                    m[1][..3].copy_from_slice(&[y * x * v + z * s, c + y * y * v, y * z * v - x * s]);
                    m[2][..3].copy_from_slice(&[z * x * v - y * s, z * y * v + x * s, c + z * z * v]);
                    m
                }
                Rotation::Matrix(r) => {
                    let mut m = eye();
                    for i in 0..3 {
                        m[i][..3].copy_from_slice(&r[i]);
                    }
                    m
                }
            };
            Ok(mul(&tr, &r))
        }
        Transform::Soft(_) => Err("a soft segment".into()),
    }
}

/// A joint row split around its rotation: `(before, joint, k, after)` with
/// the row `= before Rz(k q) after`.
fn joint_row(t: &Transform, params: &[Param], joints: &[Joint]) -> Result<(Mat, JointId, f64, Mat), String> {
    let Transform::Dh {
        convention,
        a,
        alpha,
        d,
        theta,
    } = t
    else {
        return Err("a joint that is not the `theta` of a DH row".into());
    };
    let kc = |e: &Expr| constant(e, params, joints).map_err(|why| format!("`a`, `alpha` or `d` depends on {why}"));
    let (a, al, d) = (kc(a)?, kc(alpha)?, kc(d)?);
    let (j, k, off) = affine_theta(theta, params, joints)?;
    Ok(match convention {
        DhConvention::Modified => (
            mul(&mul(&rot(0, al), &trans(a, 0.0, 0.0)), &rot(2, off)),
            j,
            k,
            trans(0.0, 0.0, d),
        ),
        DhConvention::Standard => (
            rot(2, off),
            j,
            k,
            mul(&mul(&trans(0.0, 0.0, d), &trans(a, 0.0, 0.0)), &rot(0, al)),
        ),
    })
}

fn angle(x: f64, y: f64) -> f64 {
    y.atan2(x)
}

/// Recognise frame `f`'s chain (see the module docs and
/// [`super::planar_ik`]). `Err` says, in a sentence, why it does not
/// qualify.
pub(crate) fn analyse(
    frames: &[Frame],
    joints: &[Joint],
    params: &[Param],
    f: FrameId,
) -> Result<ClosedFormIk, String> {
    let mut path = Vec::new();
    let mut at = Some(f);
    while let Some(id) = at {
        path.push(id);
        at = frames[id.0].parent;
    }
    path.reverse();
    // segments[i] between joint i and joint i + 1
    let mut segs: Vec<Mat> = vec![eye()];
    let mut js: Vec<(JointId, f64)> = Vec::new();
    for id in &path {
        let fr = &frames[id.0];
        let last = segs.len() - 1;
        match fixed(&fr.transform, params, joints) {
            Ok(m) => segs[last] = mul(&segs[last], &m),
            Err(why) if why.starts_with("the joint") => {
                let (before, j, k, after) =
                    joint_row(&fr.transform, params, joints).map_err(|e| format!("frame `{}`: {e}", fr.name))?;
                segs[last] = mul(&segs[last], &before);
                segs.push(after);
                js.push((j, k));
            }
            Err(why) => return Err(format!("frame `{}` on the way depends on {why}", fr.name)),
        }
    }
    if js.len() == 2 && js[0].0 == js[1].0 {
        return Err("one joint drives both of the chain's rows".into());
    }
    if js.len() == 2 {
        for s in segs.iter_mut() {
            snap(s);
        }
        let lim = |j: JointId| joints[j.0].limits;
        let limits = [lim(js[0].0), lim(js[1].0)];
        return super::planar_ik::reduce(f, &segs, &js, limits).map(ClosedFormIk::Planar);
    }
    if js.len() != 3 {
        let names: Vec<String> = js.iter().map(|(j, _)| format!("`{}`", joints[j.0].name)).collect();
        return Err(format!(
            "the chain from the base has {} joint{} ({}), not two (parallel) or three (spread, inner, outer)",
            js.len(),
            if js.len() == 1 { "" } else { "s" },
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ));
    }
    if js[0].0 == js[1].0 || js[1].0 == js[2].0 || js[0].0 == js[2].0 {
        return Err("one joint drives two of the chain's rows".into());
    }
    for s in segs.iter_mut() {
        snap(s);
    }
    let (m0, g1, g2, g3) = (&segs[0], &segs[1], &segs[2], &segs[3]);
    // axis 2 in the spread frame: n = R1 e_z, horizontal
    let n = [g1[0][2], g1[1][2], g1[2][2]];
    if n[2].abs() > TOL {
        return Err(format!(
            "the second joint's axis is not perpendicular to the first (cosine {:.3e})",
            n[2]
        ));
    }
    // axes 2 and 3 parallel: R2 e_z = s e_z
    let s = g2[2][2];
    if (s.abs() - 1.0).abs() > TOL {
        return Err(format!(
            "the second and third joints' axes are not parallel (cosine {:.3e})",
            s
        ));
    }
    let s = s.signum();
    let m = [-n[1], n[0], 0.0];
    // a = R1^T m, b = R1^T e_z (both horizontal in the second joint's frame)
    let col = |v: &[f64; 3], i: usize| (0..3).map(|r| g1[r][i] * v[r]).sum::<f64>();
    let a = [col(&m, 0), col(&m, 1)];
    let b = [col(&[0.0, 0.0, 1.0], 0), col(&[0.0, 0.0, 1.0], 1)];
    let sigma = (a[0] * b[1] - a[1] * b[0]).signum();
    let t1 = [g1[0][3], g1[1][3], g1[2][3]];
    let t2 = [g2[0][3], g2[1][3]];
    let m3 = [g3[0][3], s * g3[1][3]];
    let c = n[0] * t1[0] + n[1] * t1[1] + g2[2][3] + s * g3[2][3];
    let (l2, l3) = (t2[0].hypot(t2[1]), m3[0].hypot(m3[1]));
    let scale = l2 + l3;
    if l2 < TOL * scale.max(1.0) || l3 < TOL * scale.max(1.0) {
        return Err("a link between the parallel joints (or to the frame) has no length in their plane".into());
    }
    let lim = |j: JointId| joints[j.0].limits;
    let zero = |x: f64| if x.abs() < 1e-15 { 0.0 } else { x };
    Ok(ClosedFormIk::Spread(FingerIk {
        frame: f,
        joints: [js[0].0, js[1].0, js[2].0],
        signs: [js[0].1, js[1].1, js[2].1],
        r0: [
            [m0[0][0], m0[0][1], m0[0][2]],
            [m0[1][0], m0[1][1], m0[1][2]],
            [m0[2][0], m0[2][1], m0[2][2]],
        ],
        t0: [m0[0][3], m0[1][3], m0[2][3]],
        phi_n: angle(n[0], n[1]),
        c: zero(c),
        rho0: zero(m[0] * t1[0] + m[1] * t1[1]),
        zeta0: zero(t1[2]),
        phi_a: angle(a[0], a[1]),
        sigma,
        t2,
        m3,
        beta: angle(g2[0][0], g2[1][0]),
        s,
        limits: [lim(js[0].0), lim(js[1].0), lim(js[2].0)],
    }))
}

/// Every frame of `[outputs] ik_closed_form` without a closed form, with
/// why, at its entry in the list.
pub(crate) fn findings(model: &model_dsl::Model) -> Vec<model_dsl::Finding> {
    let mut out = Vec::new();
    for &f in &model.outputs.ik_closed_form {
        if let Err(why) = analyse(&model.frames, &model.joints, &model.params, f) {
            let Some(span) = model.output_span(model_dsl::catalogue::FrameOutput::IkClosedForm, f) else {
                continue;
            };
            out.push(model_dsl::Finding {
                message: format!(
                    "frame `{}` has no closed-form finger inverse kinematics: {why}",
                    model.frames[f.0].name
                ),
                span,
                label: "listed in `ik_closed_form`".into(),
                notes: vec![
                    "closed-form IK needs a chain of revolute DH joints: two parallel joints (a planar two-link \
                     finger), or a spread joint whose axis is perpendicular to the next, then two parallel joints"
                        .into(),
                ],
                help: "list only such frames in `ik_closed_form`".into(),
            });
        }
    }
    out
}
