//! Grouping of the inertial parameters for the Newton-Euler passes: the
//! parameters of a body that no joint torque can tell apart from those of
//! its parent are moved into the parent, so that the pass runs on fewer
//! nonzero masses, first moments and inertias and gives the same torques
//! (Khalil and Kleinfinger, "Minimum operations and minimum parameters of
//! the dynamic models of tree structure robots", IEEE J. Robotics and
//! Automation 3(6), 1987; Khalil and Dombre, *Modeling, Identification and
//! Control of Robots*, 2002, ch. 9: the base inertial parameters and the
//! customised Newton-Euler model on them).
//!
//! For a body `j` on a revolute joint, write its parameters about a point
//! of the joint axis, in a frame whose `z` is the axis (the joint's
//! reference frame; see [`super::kinematics::Motion`]): mass `m`, first
//! moment `h`, inertia `J` about that point. Its part
//!
//! `S = (m, (0, 0, h_z), diag(J_yy, J_yy, 0))`
//!
//! is unchanged by a rotation about the axis, and `S` has no momentum for a
//! spin about it (`J_S z = 0`, `h_S x z = 0`): its kinetic energy is that of
//! `S` carried by the parent, and its centre of mass lies on the axis, so
//! its potential energy does not change with the joint either. The
//! Lagrangian, hence every joint force, is the same with `S` moved into the
//! parent (at the axis point's place there, whatever the joint angle) and
//! body `j` keeping only
//!
//! `(0, (h_x, h_y, 0), J - diag(J_yy, J_yy, 0))`:
//!
//! Khalil's rules `XXR_j = XX_j - YY_j` with `YY_j`, `MZ_j` and `M_j`
//! grouped into body `j - 1` (`XXR_{j-1} = XX_{j-1} + YY_j + 2 r_j MZ_j +
//! r_j^2 M_j` and so on, here by the general transfer of origin-form
//! parameters). Applied from the tip to the base, a body on a joint next
//! to the fixed base hands `S` to the base, where it does no work. The
//! grouped parameters are numbers (or expressions of runtime parameters)
//! formed at generation time; the massless body then carries no `m a`
//! term, and a first moment with a zero entry saves products in every
//! cross product it enters.

use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use super::rnea::OriginInertia;
use super::tree::{Body, Tree};
use crate::sym::{Ctx, Id};

/// `(m, m c, I_c + m (|c|^2 1 - c c^T))`.
pub(crate) fn origin_form(cx: &mut Ctx, b: &Body) -> OriginInertia {
    let h = linalg::scale3(cx, b.mass, &b.com);
    let t = transfer(cx, &b.com, b.mass);
    OriginInertia {
        m: b.mass,
        h,
        io: mat_add(cx, &b.inertia, &t),
    }
}

/// `m (|t|^2 1 - t t^T)`: the inertia about a point of a mass `m` at `t`.
fn transfer(cx: &mut Ctx, t: &Vec3, m: Id) -> Mat3 {
    let tt = linalg::dot(cx, t, t);
    let mut out = linalg::identity(cx);
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let mut v = cx.mul_expand(t[i], t[j]);
            v = cx.neg(v);
            if i == j {
                v = cx.add(tt, v);
            }
            *e = cx.mul_expand(m, v);
        }
    }
    out
}

fn mat_add(cx: &mut Ctx, a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = *a;
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = cx.add(a[i][j], b[i][j]);
        }
    }
    out
}

/// The parameters seen from a frame `A` with `x_A = Q x + t`:
/// `m' = m`, `h' = Q h + m t`,
/// `J' = Q J Q^T + m (|t|^2 1 - t t^T) + 2 (t . Q h) 1 - t (Q h)^T - (Q h) t^T`.
fn transform(cx: &mut Ctx, p: &OriginInertia, pose: &Pose) -> OriginInertia {
    let (q, t) = (&pose.r, &pose.p);
    let qh = linalg::mat_vec(cx, q, &p.h);
    let mt = linalg::scale3(cx, p.m, t);
    let h = linalg::add3(cx, &qh, &mt);
    let qj = linalg::mat_mul(cx, q, &p.io);
    let qt = linalg::transpose(q);
    let rot = linalg::mat_mul(cx, &qj, &qt);
    let mt2 = transfer(cx, t, p.m);
    let th = linalg::dot(cx, t, &qh);
    let two_th = {
        let two = cx.int(2);
        cx.mul_expand(two, th)
    };
    let mut io = mat_add(cx, &rot, &mt2);
    for (i, row) in io.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let a = cx.mul_expand(t[i], qh[j]);
            let b = cx.mul_expand(qh[i], t[j]);
            let mut v = cx.sub(*e, a);
            v = cx.sub(v, b);
            if i == j {
                v = cx.add(v, two_th);
            }
            *e = v;
        }
    }
    OriginInertia { m: p.m, h, io }
}

fn add(cx: &mut Ctx, a: &OriginInertia, b: &OriginInertia) -> OriginInertia {
    OriginInertia {
        m: cx.add(a.m, b.m),
        h: linalg::add3(cx, &a.h, &b.h),
        io: mat_add(cx, &a.io, &b.io),
    }
}

fn is_zero(cx: &Ctx, p: &OriginInertia) -> bool {
    cx.is_zero(p.m) && p.h.iter().chain(p.io.iter().flatten()).all(|&x| cx.is_zero(x))
}

fn constant(cx: &mut Ctx, low: &Lowering, xs: &[Id]) -> bool {
    low.q.iter().all(|&s| {
        xs.iter().all(|&x| {
            let d = cx.diff(x, s);
            cx.is_zero(d)
        })
    })
}

fn pose_entries(p: &Pose) -> Vec<Id> {
    p.r.iter().flatten().chain(p.p.iter()).copied().collect()
}

/// For a frame on one revolute DH joint about the `z` axis of its
/// reference frame: `(frame seen from the reference frame, the reference
/// frame in the parent at a fixed joint angle)`. The second is exact for
/// parameters unchanged by rotations about that axis.
fn joint_frames(cx: &mut Ctx, low: &Lowering, tree: &Tree, f: usize) -> Option<(Pose, Pose)> {
    let [mo] = tree.motions[f].as_slice() else { return None };
    let fac = tree.factors.get(f)?;
    if !mo.revolute || fac.len() != 2 || !cx.is_zero(mo.axis[0]) || !cx.is_zero(mo.axis[1]) {
        return None;
    }
    let rtf = mo.ref_to_frame;
    if !constant(cx, low, &pose_entries(&rtf)) || !constant(cx, low, &[mo.axis[2]]) {
        return None;
    }
    let r0 = fac[0].r.iter().flatten().copied().collect::<Vec<_>>();
    let r1 = fac[1].r.iter().flatten().copied().collect::<Vec<_>>();
    let (c0, c1) = (constant(cx, low, &r0), constant(cx, low, &r1));
    let ident = linalg::identity(cx);
    let parent_side = if !c0 && c1 && rtf == fac[1] && constant(cx, low, &fac[0].p) {
        // standard DH: the reference frame is the parent after `Rz(theta) Tz(d)`
        Pose { r: ident, p: fac[0].p }
    } else if c0 && !c1 && rtf == Pose::identity(cx) && constant(cx, low, &tree.local[f].p) {
        // modified DH: the reference frame is the frame itself, `Rx(alpha) Rz(theta)` from the parent
        Pose {
            r: fac[0].r,
            p: tree.local[f].p,
        }
    } else {
        return None;
    };
    Some((rtf, parent_side))
}

/// The inverse pose `x -> R^T (x - p)`.
fn inverse(cx: &mut Ctx, p: &Pose) -> Pose {
    let rt = linalg::transpose(&p.r);
    let back = linalg::mat_vec(cx, &rt, &p.p);
    Pose {
        r: rt,
        p: back.map(|x| cx.neg(x)),
    }
}

/// The bodies of `tree` with their parameters grouped (see the module
/// doc), in origin form, one entry per frame (`None`: nothing left); `None`
/// if no body is grouped.
pub(crate) fn grouped(cx: &mut Ctx, low: &Lowering, tree: &Tree) -> Option<Vec<Option<OriginInertia>>> {
    let nf = tree.len();
    let mut params: Vec<Option<OriginInertia>> = tree.body.iter().map(|b| b.map(|b| origin_form(cx, &b))).collect();
    let mut any = false;
    for f in (0..nf).rev() {
        let Some(p) = params[f] else { continue };
        let Some((rtf, parent_side)) = joint_frames(cx, low, tree, f) else {
            continue;
        };
        let in_ref = transform(cx, &p, &rtf);
        let z = cx.zero();
        let yy = in_ref.io[1][1];
        let sym = OriginInertia {
            m: in_ref.m,
            h: [z, z, in_ref.h[2]],
            io: [[yy, z, z], [z, yy, z], [z, z, z]],
        };
        if is_zero(cx, &sym) {
            continue;
        }
        let mut rest = in_ref;
        rest.m = z;
        rest.h[2] = z;
        rest.io[0][0] = cx.sub(rest.io[0][0], yy);
        rest.io[1][1] = z;
        let back = inverse(cx, &rtf);
        let rest = transform(cx, &rest, &back);
        params[f] = (!is_zero(cx, &rest)).then_some(rest);
        if let Some(par) = tree.parent[f] {
            let moved = transform(cx, &sym, &parent_side);
            params[par] = Some(match params[par] {
                Some(q) => add(cx, &q, &moved),
                None => moved,
            });
        }
        any = true;
    }
    any.then_some(params)
}
