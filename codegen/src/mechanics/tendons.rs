//! Tendon lengths and motor positions of tendon-driven joints.
//!
//! A tendon's length is the sum of its routing elements' lengths:
//!
//! * a pulley of radius `r` coaxial with joint `q`: `l = sign r q`;
//! * a pin joint with holes at distances `a`, `b` from the axis, at the
//!   angle `beta0 + sign q` to each other (law of cosines):
//!   `l = sqrt(a^2 + b^2 - 2 a b cos(beta0 + sign q))`;
//! * a rolling contact joint of radius `R` and cone half-angle `alpha`
//!   (0: cylinders), straight from the hole `u` of the proximal body to the
//!   hole `v` of the distal body: `l = |-u + Rx(theta/2) Ry(alpha) [0, 0, 2R]
//!   + Rx(theta/2) Ry(2 alpha) Rx(theta/2) v|`, the distal frame's pose from
//!   the two-hinge construction of the joint (each body rolls through
//!   `theta / 2`).
//!
//! The motor winds the tendon on a spool of radius `r_s`; winding in is
//! positive, so the motor angle is `p = offset + (l(0) - l(q)) / r_s`.

use super::linalg::{self, Vec3};
use super::lower::Lowering;
use crate::sym::{Ctx, Id};
use model_dsl::{Routing, Tendon};
use std::collections::HashMap;

fn rx(cx: &mut Ctx, a: Id, v: Vec3) -> Vec3 {
    let (c, s) = (cx.cos(a), cx.sin(a));
    let y1 = cx.mul(c, v[1]);
    let y2 = cx.mul(s, v[2]);
    let z1 = cx.mul(s, v[1]);
    let z2 = cx.mul(c, v[2]);
    [v[0], cx.sub(y1, y2), cx.add(z1, z2)]
}

fn ry(cx: &mut Ctx, a: Id, v: Vec3) -> Vec3 {
    let (c, s) = (cx.cos(a), cx.sin(a));
    let x1 = cx.mul(c, v[0]);
    let x2 = cx.mul(s, v[2]);
    let z1 = cx.mul(s, v[0]);
    let z2 = cx.mul(c, v[2]);
    [cx.add(x1, x2), v[1], cx.sub(z2, z1)]
}

/// The length of one routing element at joint value `q`.
fn element(cx: &mut Ctx, low: &Lowering, e: &Routing, q: Id) -> Id {
    match e {
        Routing::Pulley { radius, sign, .. } => {
            let r = low.expr(cx, radius);
            let rq = cx.mul(r, q);
            if *sign < 0.0 {
                cx.neg(rq)
            } else {
                rq
            }
        }
        Routing::Pin { a, b, beta0, sign, .. } => {
            let (a, b, b0) = (low.expr(cx, a), low.expr(cx, b), low.expr(cx, beta0));
            let sq = if *sign < 0.0 { cx.neg(q) } else { q };
            let ang = cx.add(b0, sq);
            let c = cx.cos(ang);
            let (a2, b2) = (cx.powi(a, 2), cx.powi(b, 2));
            let ab = cx.product(&[a, b, c]);
            let m2ab = cx.scale(crate::sym::Num::int(-2), ab);
            let sum = cx.sum(&[a2, b2, m2ab]);
            cx.sqrt(sum)
        }
        Routing::Rolling {
            radius,
            cone_half_angle,
            from,
            to,
            ..
        } => {
            let r = low.expr(cx, radius);
            let alpha = low.expr(cx, cone_half_angle);
            let two_alpha = cx.scale(crate::sym::Num::int(2), alpha);
            let half = cx.scale(crate::sym::Num::rat(1, 2), q);
            let (u, v) = (low.vec3(cx, from), low.vec3(cx, to));
            let z = cx.zero();
            let two_r = cx.scale(crate::sym::Num::int(2), r);
            let c = ry(cx, alpha, [z, z, two_r]);
            let c = rx(cx, half, c);
            let w = rx(cx, half, v);
            let w = ry(cx, two_alpha, w);
            let w = rx(cx, half, w);
            let d: Vec3 = std::array::from_fn(|k| {
                let s = cx.add(c[k], w[k]);
                cx.sub(s, u[k])
            });
            let dd = linalg::dot(cx, &d, &d);
            cx.sqrt(dd)
        }
        Routing::Length { formula } => super::energies::formula(cx, low, formula),
    }
}

/// The length `l(q)` of a tendon, m.
pub(crate) fn length(cx: &mut Ctx, low: &Lowering, t: &Tendon) -> Id {
    let parts: Vec<Id> = t
        .route
        .iter()
        .map(|e| {
            // a length expression lowers its coordinates itself
            let q = e.joint().map_or_else(|| cx.zero(), |j| low.joint(j));
            element(cx, low, e, q)
        })
        .collect();
    cx.sum(&parts)
}

/// The motor angle `p(q) = offset + (l(0) - l(q)) / r_s`, rad, given `l(q)`.
pub(crate) fn motor_position(cx: &mut Ctx, low: &Lowering, t: &Tendon, l: Id) -> Id {
    let zero = cx.zero();
    let map: HashMap<_, _> = low.q.iter().map(|&s| (s, zero)).collect();
    let l0 = cx.subst(l, &map);
    let off = low.expr(cx, &t.offset);
    let rs = low.expr(cx, &t.spool_radius);
    let dl = cx.sub(l0, l);
    let inv = cx.powi(rs, -1);
    let turn = cx.mul(dl, inv);
    cx.add(off, turn)
}
