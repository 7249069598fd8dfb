//! Rotations of the Newton-Euler passes applied factor by factor: a
//! local rotation that is a product of elementary rotations (a DH row's
//! `Rz(theta) Rx(alpha)` or `Rx(alpha) Rz(theta)`) turns a 3-vector with
//! 4 multiplications and 2 additions per factor, the intermediate bound,
//! instead of one 3x3 product with bound entries (Khalil and Dombre,
//! *Modeling, Identification and Control of Robots*, 2002, ch. 9).
//! Also the frame between the factors in which a constant offset is
//! sparsest. Used by [`super::rnea`].

use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use super::tree::Binder;
use crate::sym::Ctx;

/// Binds a 3-vector as `<frame>_<what>{x,y,z}`.
pub(super) fn bind3(bx: &mut Binder, cx: &mut Ctx, frame: &str, what: &str, v: &Vec3) -> Vec3 {
    let mut out = *v;
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        out[i] = bx.bind(cx, &format!("{frame}_{what}{axis}"), v[i]);
    }
    out
}

pub(super) fn all_constant(cx: &mut Ctx, low: &Lowering, v: &Vec3) -> bool {
    low.q.iter().all(|&s| {
        v.iter().all(|&x| {
            let d = cx.diff(x, s);
            cx.is_zero(d)
        })
    })
}

/// `R^T v`, or with `factors` (`R = F_0 F_1 ...`) `... F_1^T (F_0^T v)`
/// with each intermediate bound as `<frame>_<what><k>{x,y,z}`: the list
/// `v, F_0^T v, ...`, the result last (not bound).
pub(super) fn rotate_t_parts(
    bx: &mut Binder,
    cx: &mut Ctx,
    frame: &str,
    what: &str,
    r: &Mat3,
    factors: &[Mat3],
    v: &Vec3,
) -> Vec<Vec3> {
    apply_parts(bx, cx, (frame, what), r, factors, v, true)
}

pub(super) fn rotate_t(
    bx: &mut Binder,
    cx: &mut Ctx,
    frame: &str,
    what: &str,
    r: &Mat3,
    factors: &[Mat3],
    v: &Vec3,
) -> Vec3 {
    last(apply_parts(bx, cx, (frame, what), r, factors, v, true))
}

/// `R v`, or with `factors` `F_0 (F_1 (... v))`: the list `v, F_last v,
/// ...` as in [`rotate_t_parts`].
pub(super) fn rotate_parts(
    bx: &mut Binder,
    cx: &mut Ctx,
    frame: &str,
    what: &str,
    r: &Mat3,
    factors: &[Mat3],
    v: &Vec3,
) -> Vec<Vec3> {
    apply_parts(bx, cx, (frame, what), r, factors, v, false)
}

pub(super) fn rotate(
    bx: &mut Binder,
    cx: &mut Ctx,
    frame: &str,
    what: &str,
    r: &Mat3,
    factors: &[Mat3],
    v: &Vec3,
) -> Vec3 {
    last(apply_parts(bx, cx, (frame, what), r, factors, v, false))
}

fn last(parts: Vec<Vec3>) -> Vec3 {
    *parts.last().expect("at least the result")
}

/// `R^T v` factor by factor from the first (`transpose`), or `R v` from
/// the last factor, the intermediates bound (see [`rotate_t_parts`]).
fn apply_parts(
    bx: &mut Binder,
    cx: &mut Ctx,
    (frame, what): (&str, &str),
    r: &Mat3,
    factors: &[Mat3],
    v: &Vec3,
    transpose: bool,
) -> Vec<Vec3> {
    let turn = |cx: &mut Ctx, m: &Mat3, x: &Vec3| {
        if transpose {
            linalg::mat_t_vec(cx, m, x)
        } else {
            linalg::mat_vec(cx, m, x)
        }
    };
    if factors.len() < 2 {
        return vec![*v, turn(cx, r, v)];
    }
    let order: Vec<&Mat3> = if transpose {
        factors.iter().collect()
    } else {
        factors.iter().rev().collect()
    };
    let mut parts = vec![*v];
    let mut cur = *v;
    for (k, fk) in order.into_iter().enumerate() {
        if k > 0 {
            cur = bind3(bx, cx, frame, &format!("{what}{k}"), &cur);
            bx.close_stage();
            parts.push(cur);
        }
        cur = turn(cx, fk, &cur);
    }
    parts.push(cur);
    parts
}

fn nonzeros(cx: &Ctx, v: &Vec3) -> usize {
    v.iter().filter(|&&x| !cx.is_zero(x)).count()
}

/// For a local pose `(F_0, p_0) (F_1, p_1)` with `F_0` and the offset
/// `r = p_0 + F_0 p_1` constant: `r` in the frame between the factors,
/// `F_0^T r = F_0^T p_0 + p_1` (the modified-DH `(a, 0, d)`), if it has
/// fewer nonzero entries than `r`. The origin's acceleration and the moment
/// transfer `r x f` are then formed in that frame.
pub(super) fn split_offset(cx: &mut Ctx, low: &Lowering, factors: &[Pose], r: &Vec3) -> Option<Vec3> {
    if factors.len() != 2 || !all_constant(cx, low, r) {
        return None;
    }
    let f0 = factors[0].r;
    if !f0.iter().all(|row| all_constant(cx, low, row)) {
        return None;
    }
    let back = linalg::mat_t_vec(cx, &f0, &factors[0].p);
    let r1 = linalg::add3(cx, &back, &factors[1].p);
    (all_constant(cx, low, &r1) && nonzeros(cx, &r1) < nonzeros(cx, r)).then_some(r1)
}
