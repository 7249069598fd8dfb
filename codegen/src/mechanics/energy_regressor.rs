//! The energy regressor: the total energy is linear in the same standard
//! parameters as the dynamic regressor, `H(q, qd) = T + V = Y_e(q, qd) pi`
//! (Gautier and Khalil 1988, "On the identification of the inertial
//! parameters of robots"; Khalil and Dombre, *Modeling, Identification and
//! Control of Robots*, 2002, 9.4 and 12.6).
//!
//! For a body with mass `m`, first moment `h = m c` and inertia `I_o` about
//! its frame origin, origin velocity `v` and angular velocity `w` (both in
//! the frame's axes), world pose `(R, p)` and gravity `g`:
//! `T = 1/2 m v.v + h.(v x w) + 1/2 w^T I_o w` and `V = -g.(m p + R h)`.
//! `w` and `v` come from one velocity pass over the tree, the recursion of
//! the Newton-Euler pass ([`super::rnea`]) without accelerations:
//! `w_i = R_i^T w_p + sum_k S_k qd_k`, `v_i = R_i^T (v_p + w_p x r_i + dr_i/dt)`.
//! A rotor inertia `J_k` adds `1/2 J_k qd_k^2`; friction stores no energy
//! (its columns are zero).
//!
//! Only differences of `H` are identifiable from motion: with the dynamic
//! base parameters, `H = Y_e,b pi_b + const`, the constant not depending on
//! the state (a dependency among the columns of `Y` is one among those of
//! `Y_e` up to a constant, since a Lagrangian whose Euler-Lagrange equations
//! vanish identically has no kinetic part and a constant potential).

use super::kinematics::Kinematics;
use super::linalg::{self, Vec3};
use super::lower::Lowering;
use super::regressor::{Drive, Regressor};
use super::staged_kin;
use super::tree::{columns, Binder, Tree};
use crate::kernel::Staged;
use crate::sym::{Ctx, Id, Num};

/// Angular and origin velocity of every frame of `tree`, in its own axes,
/// bound per frame (`he_<frame>_w*`, `he_<frame>_v*`).
fn velocities(cx: &mut Ctx, low: &Lowering, tree: &Tree, bx: &mut Binder) -> Vec<(Vec3, Vec3)> {
    let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
    let z3 = linalg::zero3(cx);
    let mut out: Vec<(Vec3, Vec3)> = Vec::with_capacity(tree.len());
    for f in 0..tree.len() {
        let (wp, vp) = tree.parent[f].map_or((z3, z3), |p| out[p]);
        let x = &tree.local[f];
        let mut w = linalg::mat_t_vec(cx, &x.r, &wp);
        for col in columns(cx, low, tree, f, &qd) {
            let t = linalg::scale3(cx, qd[col.coord], &col.s.ang);
            w = linalg::add3(cx, &w, &t);
        }
        let mut v = linalg::cross(cx, &wp, &x.p);
        v = linalg::add3(cx, &vp, &v);
        for (k, &s) in low.q.iter().enumerate() {
            let dr = x.p.map(|e| cx.diff(e, s));
            let t = linalg::scale3(cx, qd[k], &dr);
            v = linalg::add3(cx, &v, &t);
        }
        let v = linalg::mat_t_vec(cx, &x.r, &v);
        let name = &tree.names[f];
        let mut bound = (z3, z3);
        for i in 0..3 {
            let axis = ["x", "y", "z"][i];
            bound.0[i] = bx.bind(cx, &format!("{name}_w{axis}"), w[i]);
            bound.1[i] = bx.bind(cx, &format!("{name}_v{axis}"), v[i]);
        }
        bx.close_stage();
        out.push(bound);
    }
    out
}

/// `Y_e` (one row, the columns of [`Regressor::params`]), staged.
pub(crate) fn energy_regressor(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, tree: &Tree, r: &Regressor) -> Staged {
    let mut bx = Binder {
        prefix: "he_".into(),
        stages: Vec::new(),
        current: Vec::new(),
    };
    let vel = velocities(cx, low, tree, &mut bx);
    let (pose_stages, world) = staged_kin::all_world(cx, low, kin);
    let mut stages = bx.stages;
    stages.extend(pose_stages);
    let half = cx.num(Num::rat(1, 2));
    let g = low.vec3(cx, &low.model.gravity);
    let mut values = vec![cx.zero(); r.params.len()];
    let mut j = 0;
    for (f, body) in r.bodies.iter().enumerate() {
        if body.is_none() {
            continue;
        }
        let (w, v) = vel[f];
        let pose = &world[f];
        // m: 1/2 v.v - g.p
        let vv = linalg::dot(cx, &v, &v);
        let t = cx.mul(half, vv);
        let gp = linalg::dot(cx, &g, &pose.p);
        values[j] = cx.sub(t, gp);
        // h: v x w - R^T g
        let vw = linalg::cross(cx, &v, &w);
        let rg = linalg::mat_t_vec(cx, &pose.r, &g);
        for i in 0..3 {
            values[j + 1 + i] = cx.sub(vw[i], rg[i]);
        }
        // I_o (upper triangle, row by row): 1/2 w_a^2 on the diagonal, w_a w_b off it
        for (k, (a, b)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].into_iter().enumerate() {
            let p = cx.mul(w[a], w[b]);
            values[j + 4 + k] = if a == b { cx.mul(half, p) } else { p };
        }
        j += 10;
    }
    let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
    for &(p, k, kind) in &r.drives {
        if kind == Drive::Rotor {
            let sq = cx.mul(qd[k], qd[k]);
            values[p] = cx.mul(half, sq);
        }
    }
    Staged { stages, values }.pruned(cx)
}
