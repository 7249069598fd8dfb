//! Inverse dynamics by a symbolic recursive Newton-Euler pass in 3-vector
//! form (Luh, Walker and Paul, "On-line computational scheme for
//! mechanical manipulators", 1980; the method of the specialised
//! generators OpenSYMORO and ROBOTRAN), run once over the expression DAG;
//! and the mass matrix, gravity and momentum by such passes.
//!
//! Unlike a pass over spatial vectors, it carries no linear velocities and
//! forms no `V x* (I V)`: 25-40 % fewer operations on the shipped arms
//! and soft fingers. Intermediates are bound where a numeric code would
//! hold them in variables (rotation entries that are products, the
//! acceleration before it is rotated, body forces, `I w`, rotated forces),
//! so products are never distributed over the sums they multiply. In body
//! coordinates of frame `i` with parent `p` and local pose `(R, r)` (`r` in
//! the parent's coordinates):
//!
//! - angular velocity and acceleration: `w_i = R^T w_p + w_J`,
//!   `dw_i = R^T dw_p + S_w qdd + Sdot_w qd + w_i x w_J`, with
//!   `w_J = S_w qd` the joint's angular rate (the angular rows of the
//!   frame's motion columns);
//! - the classical acceleration of the frame origin, by the first of three
//!   forms that applies (each is the second time derivative of the origin's
//!   position, expressed in frame `i`):
//!   - `r` constant (modified DH, pose joints): `a_i = R^T (a_p + dw_p x r + w_p x (w_p x r))`;
//!   - `p* = R^T r` constant (standard DH: the origin is fixed to body
//!     `i` relative to the parent's origin): `a_i = R^T a_p + dw_i x p* + w_i x (w_i x p*)`;
//!   - otherwise (prismatic joints, soft segments, moving centres of mass):
//!     `a_i = R^T (a_p + dw_p x r + w_p x (w_p x r) + 2 w_p x dr + ddr)`
//!     with `dr`, `ddr` the time derivatives of `r(q)`;
//! - body force and moment about the origin:
//!   `F = m (a_i + dw_i x c + w_i x (w_i x c))`,
//!   `n = I_c dw_i + w_i x (I_c w_i) + c x F`;
//! - backward: `f_p += R f`, `n_p += R n + r x R f`, and
//!   `tau_k += S_k . (n, f)`.
//!
//! Each pass is built in several equal forms and the one with the fewest
//! operations after CSE is kept (the choice is per pass, by count):
//!
//! - rotations as one bound 3x3 matrix, or factor by factor: a DH row's
//!   `R = Rz(theta) Rx(alpha)` (standard) or `Rx(alpha) Rz(theta)`
//!   (modified) applied as two elementary rotations with the intermediate
//!   vector bound, 4 multiplications and 2 additions each, the constant
//!   `cos(alpha)`, `sin(alpha)` folded (Khalil and Dombre, *Modeling,
//!   Identification and Control of Robots*, 2002, ch. 9, the customised
//!   Newton-Euler model; Featherstone, *Rigid Body Dynamics Algorithms*,
//!   2008, on the cost of coordinate transforms that are products of axis
//!   rotations).
//!   With a constant first factor the offset is then taken in the frame
//!   between the factors, where the modified-DH `r = (a, 0, d)` has one
//!   zero: `a_i = F_1^T (F_0^T a_p + dw' x r' + w' x (w' x r'))` and
//!   `n_p += F_0 (F_1 n + r' x F_1 f)` with `w' = F_0^T w_p` (already
//!   bound on the way to `w_i`);
//! - `I w` bound or Euler's collected form (below);
//! - the bodies as given, or with their inertial parameters grouped into
//!   the parents ([`super::grouping`], Khalil and Kleinfinger 1987): the
//!   same torques from fewer nonzero masses, first moments and inertias;
//! - the tree as given, or ([`Tree::in_joint_frames`]) with each
//!   standard-DH body in its joint's frame, so that the recursion runs on
//!   the modified-DH frames of the same chain (Craig, *Introduction to
//!   Robotics*, 1986; the frames Khalil's customised Newton-Euler model
//!   uses), where the joint turns about the frame's `z` through its origin
//!   and grouping applies.
//!
//! Gravity enters as the base acceleration `a_0 = -g`. Couplings are in
//! the motions already (a coupled joint's column is scaled by its rate), so
//! the result is `E^T tau` in the independent coordinates. Rotor inertia and
//! friction are added by the caller. Bodies whose centre of mass moves in
//! their frame (soft segments' lumped masses) ride on virtual frames; see
//! [`Tree`].

use super::factored::{all_constant, bind3, rotate, rotate_parts, rotate_t, rotate_t_parts, split_offset};
use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use super::tree::{columns, Binder, Column, Tree};
use crate::kernel::Staged;
use crate::sym::{Ctx, Id};

/// `dw x r + w x (w x r)`: the acceleration of a point at `r`, fixed in a
/// body turning with `w`, `dw`, relative to the body's origin.
fn point_acc(cx: &mut Ctx, w: &Vec3, dw: &Vec3, r: &Vec3) -> Vec3 {
    if r.iter().all(|&x| cx.is_zero(x)) {
        return *r;
    }
    let t = linalg::cross(cx, dw, r);
    let wr = linalg::cross(cx, w, r);
    let c = linalg::cross(cx, w, &wr);
    linalg::add3(cx, &t, &c)
}

/// The rigid-body part of the joint forces, `D qdd + C qd (+ G)`, for
/// symbolic `qd`, `qdd` (pass zeros to drop terms: `qdd = 0` and no gravity
/// give `C qd`). `prefix` names the bound intermediates (`<prefix><frame>_w`
/// and so on); passes with different inputs need different prefixes.
pub(crate) fn inverse_dynamics(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Staged {
    let forms = every_form(cx, low, tree, qd, qdd, with_gravity, prefix);
    cheapest(cx, forms)
}

fn cheapest(cx: &Ctx, forms: Vec<Staged>) -> Staged {
    let mut best: Option<(u64, Staged)> = None;
    for st in forms {
        // the weighted cost, as every formulation choice (the arena's `sym::CostModel`)
        let ops = st.op_count(cx).cost_in(cx);
        if best.as_ref().is_none_or(|(b, _)| ops < *b) {
            best = Some((ops, st));
        }
    }
    best.expect("at least one form").1
}

/// Every form of the pass [`inverse_dynamics`] chooses from: on the tree
/// as given and in the joints' frames, with the bodies as given and
/// grouped, each in the forms of [`forms_of_pass`].
pub(super) fn every_form(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Vec<Staged> {
    let reframed = tree.in_joint_frames(cx, low);
    let mut out = Vec::new();
    for t in std::iter::once(tree).chain(reframed.as_ref()) {
        let grouped = super::grouping::grouped(cx, low, t);
        for bodies in std::iter::once(None).chain(grouped.as_deref().map(Some)) {
            out.extend(forms_of_pass(cx, low, t, bodies, qd, qdd, with_gravity, prefix));
        }
    }
    out
}

/// A body's inertial parameters in the form `tau` is linear in: mass `m`,
/// first moment `h = m c` and inertia `I_o` about the frame origin, in the
/// frame's axes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OriginInertia {
    pub m: Id,
    pub h: Vec3,
    pub io: Mat3,
}

/// [`inverse_dynamics`] with the bodies of the frames given by `bodies`
/// (one entry per frame of `tree`, `None` for a massless one) in origin
/// form: `F = m a + dw x h + w x (w x h)`, `n = I_o dw + w x (I_o w) + h x a`
/// (the Newton-Euler equations about the frame origin, linear in
/// `(m, h, I_o)`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn inverse_dynamics_linear(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    bodies: &[Option<OriginInertia>],
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Staged {
    cheaper_pass(cx, low, tree, Some(bodies), qd, qdd, with_gravity, prefix)
}

/// The pass with `I w` bound (a numeric code's form; cheaper for full
/// inertia tensors) or not (then `w x (I w)` is a quadratic form in `w`
/// whose like terms collect: Euler's `(I_zz - I_yy) w_y w_z` for a
/// diagonal tensor), whichever has fewer operations after CSE.
#[allow(clippy::too_many_arguments)]
fn cheaper_pass(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    origin: Option<&[Option<OriginInertia>]>,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Staged {
    let forms = forms_of_pass(cx, low, tree, origin, qd, qdd, with_gravity, prefix);
    cheapest(cx, forms)
}

/// The pass with `I w` bound or not, and with the rotations factored or
/// not (when some local rotation has factors).
#[allow(clippy::too_many_arguments)]
fn forms_of_pass(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    origin: Option<&[Option<OriginInertia>]>,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Vec<Staged> {
    let mut out = Vec::new();
    for factor in [false, true] {
        if factor && tree.factors.iter().all(|f| f.len() < 2) {
            continue;
        }
        for bind_iw in [true, false] {
            let form = Form { bind_iw, factor };
            out.push(pass(cx, low, tree, origin, qd, qdd, with_gravity, prefix, form));
        }
    }
    out
}

/// Which of the equivalent forms a pass is built in.
#[derive(Clone, Copy)]
struct Form {
    /// `I w` bound (else Euler's collected quadratic form).
    bind_iw: bool,
    /// Rotations applied factor by factor (elementary rotations, each
    /// intermediate bound) instead of as one bound 3x3 matrix.
    factor: bool,
}

#[allow(clippy::too_many_arguments)]
fn pass(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    origin: Option<&[Option<OriginInertia>]>,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
    form: Form,
) -> Staged {
    let bind_iw = form.bind_iw;
    let factors = |f: usize| -> Vec<Mat3> {
        if form.factor {
            tree.factors[f].iter().map(|p| p.r).collect()
        } else {
            Vec::new()
        }
    };
    let has_body = |f: usize| match origin {
        Some(b) => b[f].is_some(),
        None => tree.body[f].is_some(),
    };
    let mut bx = Binder {
        prefix: prefix.to_string(),
        stages: Vec::new(),
        current: Vec::new(),
    };
    let names = &tree.names;
    let nf = tree.len();
    let n = low.n();
    let z3 = linalg::zero3(cx);
    let base_acc = if with_gravity {
        let g = low.vec3(cx, &low.model.gravity);
        g.map(|x| cx.neg(x))
    } else {
        z3
    };
    let mut loaded = vec![false; nf];
    for f in (0..nf).rev() {
        if has_body(f) {
            loaded[f] = true;
        }
        if loaded[f] {
            if let Some(p) = tree.parent[f] {
                loaded[p] = true;
            }
        }
    }
    let cols: Vec<Vec<Column>> = (0..nf)
        .map(|f| {
            if loaded[f] {
                columns(cx, low, tree, f, qd)
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut locals: Vec<Pose> = tree.local.clone();
    // `p* = R^T r` of the frames whose origin is fixed to their own body
    let mut fixed_in_child: Vec<Option<Vec3>> = vec![None; nf];
    // `F_0^T r` of the frames whose offset is formed between the factors
    let mut splits: Vec<Option<Vec3>> = vec![None; nf];
    let mut w = vec![z3; nf];
    let mut dw = vec![z3; nf];
    let mut acc = vec![z3; nf];
    for f in 0..nf {
        if !loaded[f] {
            continue;
        }
        let (wp, dwp, ap) = match tree.parent[f] {
            Some(p) => (w[p], dw[p], acc[p]),
            None => (z3, z3, base_acc),
        };
        let x0 = &tree.local[f];
        let fac = factors(f);
        let rot = if fac.len() < 2 {
            bx.bind_rotation(cx, &names[f], &x0.r)
        } else {
            x0.r
        };
        bx.close_stage();
        locals[f] = Pose { r: rot, p: x0.p };
        let x = &locals[f];
        let mut wj = z3;
        let mut dwj = z3;
        for col in &cols[f] {
            let t = linalg::scale3(cx, qd[col.coord], &col.s.ang);
            wj = linalg::add3(cx, &wj, &t);
            let t = linalg::scale3(cx, qdd[col.coord], &col.s.ang);
            dwj = linalg::add3(cx, &dwj, &t);
            let t = linalg::scale3(cx, qd[col.coord], &col.sdot.ang);
            dwj = linalg::add3(cx, &dwj, &t);
        }
        let split = if form.factor {
            split_offset(cx, low, &tree.factors[f], &x.p)
        } else {
            None
        };
        splits[f] = split;
        let wparts = rotate_t_parts(&mut bx, cx, &names[f], "wr", &x.r, &fac, &wp);
        let wpi = *wparts.last().expect("result");
        let wi = linalg::add3(cx, &wpi, &wj);
        let wi = bind3(&mut bx, cx, &names[f], "w", &wi);
        bx.close_stage();
        let dwparts = rotate_t_parts(&mut bx, cx, &names[f], "dwr", &x.r, &fac, &dwp);
        let dwpi = *dwparts.last().expect("result");
        let wxj = linalg::cross(cx, &wi, &wj);
        let dwi = linalg::add3(cx, &dwpi, &dwj);
        let dwi = linalg::add3(cx, &dwi, &wxj);
        let dwi = bind3(&mut bx, cx, &names[f], "dw", &dwi);
        bx.close_stage();
        let ai = if let Some(r1) = split {
            // in the frame between the factors: `F_1^T (F_0^T a_p + dw' x r1 + w' x (w' x r1))`
            let ap1 = linalg::mat_t_vec(cx, &fac[0], &ap);
            let ap1 = bind3(&mut bx, cx, &names[f], "ar1", &ap1);
            bx.close_stage();
            let pa = point_acc(cx, &wparts[1], &dwparts[1], &r1);
            let a = linalg::add3(cx, &ap1, &pa);
            let a = bind3(&mut bx, cx, &names[f], "u", &a);
            bx.close_stage();
            linalg::mat_t_vec(cx, &fac[1], &a)
        } else if all_constant(cx, low, &x.p) {
            let pa = point_acc(cx, &wp, &dwp, &x.p);
            let a = linalg::add3(cx, &ap, &pa);
            let a = bind3(&mut bx, cx, &names[f], "u", &a);
            bx.close_stage();
            rotate_t(&mut bx, cx, &names[f], "ur", &x.r, &fac, &a)
        } else {
            let pstar = linalg::mat_t_vec(cx, &x.r, &x.p);
            if all_constant(cx, low, &pstar) {
                fixed_in_child[f] = Some(pstar);
                let api = rotate_t(&mut bx, cx, &names[f], "ar", &x.r, &fac, &ap);
                let pa = point_acc(cx, &wi, &dwi, &pstar);
                linalg::add3(cx, &api, &pa)
            } else {
                let mut dr = z3;
                let mut ddr = z3;
                for (k, &s) in low.q.iter().enumerate() {
                    let dk = x.p.map(|e| cx.diff(e, s));
                    if dk.iter().all(|&e| cx.is_zero(e)) {
                        continue;
                    }
                    let t = linalg::scale3(cx, qd[k], &dk);
                    dr = linalg::add3(cx, &dr, &t);
                    let t = linalg::scale3(cx, qdd[k], &dk);
                    ddr = linalg::add3(cx, &ddr, &t);
                    for (l, &s2) in low.q.iter().enumerate() {
                        let dkl = dk.map(|e| cx.diff(e, s2));
                        if dkl.iter().all(|&e| cx.is_zero(e)) {
                            continue;
                        }
                        let k2 = cx.mul(qd[k], qd[l]);
                        let t = linalg::scale3(cx, k2, &dkl);
                        ddr = linalg::add3(cx, &ddr, &t);
                    }
                }
                let pa = point_acc(cx, &wp, &dwp, &x.p);
                let wdr = linalg::cross(cx, &wp, &dr);
                let two = cx.int(2);
                let cor = linalg::scale3(cx, two, &wdr);
                let a = linalg::add3(cx, &ap, &pa);
                let a = linalg::add3(cx, &a, &cor);
                let a = linalg::add3(cx, &a, &ddr);
                let a = bind3(&mut bx, cx, &names[f], "u", &a);
                bx.close_stage();
                rotate_t(&mut bx, cx, &names[f], "ur", &x.r, &fac, &a)
            }
        };
        let ai = bind3(&mut bx, cx, &names[f], "a", &ai);
        bx.close_stage();
        w[f] = wi;
        dw[f] = dwi;
        acc[f] = ai;
    }
    let mut force = vec![z3; nf];
    let mut moment = vec![z3; nf];
    let mut tau = vec![cx.zero(); n];
    for f in (0..nf).rev() {
        if !loaded[f] {
            continue;
        }
        if let Some(Some(b)) = origin.map(|o| o[f]) {
            let wh = linalg::cross(cx, &w[f], &b.h);
            let dwh = linalg::cross(cx, &dw[f], &b.h);
            let wwh = linalg::cross(cx, &w[f], &wh);
            let ma = linalg::scale3(cx, b.m, &acc[f]);
            let fb = linalg::add3(cx, &ma, &dwh);
            let fb = linalg::add3(cx, &fb, &wwh);
            let idw = linalg::mat_vec(cx, &b.io, &dw[f]);
            let iw = linalg::mat_vec(cx, &b.io, &w[f]);
            let iw = if bind_iw {
                bind3(&mut bx, cx, &names[f], "iw", &iw)
            } else {
                iw
            };
            bx.close_stage();
            let gyro = linalg::cross(cx, &w[f], &iw);
            let ha = linalg::cross(cx, &b.h, &acc[f]);
            let nb = linalg::add3(cx, &idw, &gyro);
            let nb = linalg::add3(cx, &nb, &ha);
            force[f] = linalg::add3(cx, &force[f], &fb);
            moment[f] = linalg::add3(cx, &moment[f], &nb);
        } else if let (None, Some(body)) = (origin, &tree.body[f]) {
            let ca = point_acc(cx, &w[f], &dw[f], &body.com);
            let ac = linalg::add3(cx, &acc[f], &ca);
            let fb = linalg::scale3(cx, body.mass, &ac);
            let fb = bind3(&mut bx, cx, &names[f], "fb", &fb);
            let idw = linalg::mat_vec(cx, &body.inertia, &dw[f]);
            let iw = linalg::mat_vec(cx, &body.inertia, &w[f]);
            let iw = if bind_iw {
                bind3(&mut bx, cx, &names[f], "iw", &iw)
            } else {
                iw
            };
            bx.close_stage();
            let gyro = linalg::cross(cx, &w[f], &iw);
            let cf = linalg::cross(cx, &body.com, &fb);
            let nb = linalg::add3(cx, &idw, &gyro);
            let nb = linalg::add3(cx, &nb, &cf);
            force[f] = linalg::add3(cx, &force[f], &fb);
            moment[f] = linalg::add3(cx, &moment[f], &nb);
        }
        let ff = bind3(&mut bx, cx, &names[f], "f", &force[f]);
        let nn = bind3(&mut bx, cx, &names[f], "n", &moment[f]);
        bx.close_stage();
        for col in &cols[f] {
            let a = linalg::dot(cx, &col.s.ang, &nn);
            let b = linalg::dot(cx, &col.s.lin, &ff);
            let t = cx.add(a, b);
            tau[col.coord] = cx.add(tau[col.coord], t);
        }
        if let Some(p) = tree.parent[f] {
            let x = &locals[f];
            let fac = factors(f);
            let fparts = rotate_parts(&mut bx, cx, &names[f], "fr", &x.r, &fac, &ff);
            let rf = *fparts.last().expect("result");
            let rf = bind3(&mut bx, cx, &names[f], "rf", &rf);
            bx.close_stage();
            let up = match &fixed_in_child[f] {
                // `R n + r x R f = R (n + p* x f)`: one rotation of a
                // vector with constant coefficients instead of a cross
                // product with the joint-dependent `r`
                Some(pstar) => {
                    let pf = linalg::cross(cx, pstar, &ff);
                    let m = linalg::add3(cx, &nn, &pf);
                    let m = bind3(&mut bx, cx, &names[f], "m", &m);
                    bx.close_stage();
                    rotate(&mut bx, cx, &names[f], "mr", &x.r, &fac, &m)
                }
                None if splits[f].is_some() => {
                    // `F_0 (F_1 n + r1 x F_1 f)`
                    let r1 = splits[f].expect("split");
                    let n1 = linalg::mat_vec(cx, &fac[1], &nn);
                    let pf = linalg::cross(cx, &r1, &fparts[1]);
                    let m = linalg::add3(cx, &n1, &pf);
                    let m = bind3(&mut bx, cx, &names[f], "m", &m);
                    bx.close_stage();
                    linalg::mat_vec(cx, &fac[0], &m)
                }
                None => {
                    let rn = rotate(&mut bx, cx, &names[f], "nr", &x.r, &fac, &nn);
                    let prf = linalg::cross(cx, &x.p, &rf);
                    linalg::add3(cx, &rn, &prf)
                }
            };
            force[p] = linalg::add3(cx, &force[p], &rf);
            moment[p] = linalg::add3(cx, &moment[p], &up);
        }
    }
    bx.close_stage();
    Staged {
        stages: bx.stages,
        values: tau,
    }
}

/// The mass matrix by Newton-Euler passes with `qd = 0`, no gravity and
/// `qdd = e_j` (column `j`; accelerations vanish, and fold away, inboard of
/// joint `j`). Only the upper triangle is read off each pass; `rotor` is
/// added on the diagonal. Row-major `n x n`, mirrored.
pub(crate) fn mass_matrix(cx: &mut Ctx, low: &Lowering, tree: &Tree, rotor: &[Id]) -> Staged {
    let n = low.n();
    let zeros = vec![cx.zero(); n];
    let mut stages = Vec::new();
    let mut d = vec![cx.zero(); n * n];
    for j in 0..n {
        let mut e = zeros.clone();
        e[j] = cx.one();
        let col = inverse_dynamics(cx, low, tree, &zeros, &e, false, &format!("m{j}_"));
        stages.extend(col.stages);
        for i in 0..=j {
            let v = if i == j {
                cx.add(col.values[i], rotor[i])
            } else {
                col.values[i]
            };
            d[i * n + j] = v;
            d[j * n + i] = v;
        }
    }
    Staged { stages, values: d }
}

/// The gravity vector `G(q)` by one Newton-Euler pass with `qd = qdd = 0`.
pub(crate) fn gravity(cx: &mut Ctx, low: &Lowering, tree: &Tree) -> Staged {
    let zeros = vec![cx.zero(); low.n()];
    inverse_dynamics(cx, low, tree, &zeros, &zeros, true, "g_")
}

/// Generalized momentum `p = D qd` (rigid bodies, no rotor) by one pass
/// with zero velocity and `qdd := qd`.
pub(crate) fn momentum(cx: &mut Ctx, low: &Lowering, tree: &Tree) -> Staged {
    let zeros = vec![cx.zero(); low.n()];
    let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
    inverse_dynamics(cx, low, tree, &zeros, &qd, false, "p_")
}
