//! Piecewise-constant-curvature (PCC) soft segments: the arc transform,
//! its joint motions, backbone shape and cable lengths.
//!
//! # The arc transform
//!
//! A segment of arc length `L`, curvature `kappa` and bending-plane angle
//! `phi` bends by `theta = kappa L` about the axis `Rz(phi) e_y`. Webster &
//! Jones 2010 (seed 001's `T_0^4`, reached by its DH rows 1-4) is
//!
//! ```text
//! R_arc = Rz(phi) Ry(theta),   p = [cos phi (1 - cos theta)/kappa, sin phi (1 - cos theta)/kappa, sin theta/kappa]
//! ```
//!
//! and the no-twist end frame (seed 001's fifth DH row) is
//! `R_nt = Rz(phi) Ry(theta) Rz(-phi)`. With `X = theta cos phi`,
//! `Y = theta sin phi` (so `X^2 + Y^2 = theta^2`) and the two entire functions
//!
//! ```text
//! h(theta) = (1 - cos theta)/theta^2 = S0(theta/2)^2 / 2,    S0(theta) = sin theta / theta,
//! ```
//!
//! every entry is analytic at `kappa = 0` (no division by `kappa`, no clamping):
//!
//! ```text
//! R_nt = [[1 - X^2 h, -X Y h, X S0], [-X Y h, 1 - Y^2 h, Y S0], [-X S0, -Y S0, 1 - (X^2 + Y^2) h]]
//! p    = [X L h, Y L h, L S0]            ((1 - cos theta)/kappa = kappa L^2 h, sin theta / kappa = L S0)
//! ```
//!
//! The improved parametrisation of Della Santina, Bicchi & Rus 2020 uses
//! `Delta_x = d theta cos phi`, `Delta_y = d theta sin phi` (and an
//! elongation `delta_l`, `L = L0 + delta_l`): then `X = Delta_x / d`,
//! `Y = Delta_y / d` and the same formulas hold with
//! `theta = sqrt(Delta_x^2 + Delta_y^2) / d`; since `h` and `S0` are even,
//! they are analytic in `theta^2` and so in `(Delta_x, Delta_y)` (the square
//! root cancels from every derivative: `S_n'(x) = -x S_{n+1}(x)` multiplies
//! `x` with `dx/dq`, whose `1/sqrt` cancels). Only the no-twist frame is
//! offered there: `R_arc = R_nt Rz(phi)` needs `phi`, undefined at `Delta = 0`.
//!
//! # Joint motions
//!
//! The local transform `(R(q), p(q))` depends nonlinearly on the segment's
//! coordinates. For each coordinate `k` it contributes the frame velocity
//! `v = dp/dq_k` (parent coordinates; a "prismatic" motion whose reference is
//! the parent) and `omega = vee(R^T dR/dq_k)` (frame coordinates; a
//! "revolute" motion about the frame's own origin), which is what the
//! Jacobian and dynamics code consume for any joint.

use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use crate::sym::{Ctx, Id};
use model_dsl::{Cable, SoftEndFrame, SoftParametrisation, SoftSegment};

/// The current arc length `L(q)` of a segment.
pub fn arc_length(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment) -> Id {
    let l0 = low.expr(cx, &seg.length);
    match &seg.parametrisation {
        SoftParametrisation::KappaPhiL { length: Some(j), .. } => low.joint(*j),
        SoftParametrisation::KappaPhiL { length: None, .. } => l0,
        SoftParametrisation::Delta { dl: Some(j), .. } => {
            let dl = low.joint(*j);
            cx.add(l0, dl)
        }
        SoftParametrisation::Delta { dl: None, .. } => l0,
        SoftParametrisation::ConcentricTubes { length: Some(j), .. } => low.joint(*j),
        SoftParametrisation::ConcentricTubes { length: None, .. } => l0,
    }
}

/// The curvature vector `(kappa_x, kappa_y)` (1/m) of a concentric-tube
/// segment: the stiffness-weighted mean of the tubes' precurvatures, each
/// rotated by its tube's angle, `kappa_x = sum k_i kappa_i cos th_i / sum k_i`,
/// `kappa_y = sum k_i kappa_i sin th_i / sum k_i` (`k_i = E_i I_i`). It
/// minimises the bending energy `1/2 sum k_i |kappa - kappa_i u(th_i)|^2` per
/// unit length of tubes forced to one curvature; no torsion (a tube's angle
/// is the same all along the segment). `None` for other parametrisations.
pub fn tube_curvature(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment) -> Option<(Id, Id)> {
    let SoftParametrisation::ConcentricTubes { tubes, .. } = &seg.parametrisation else {
        return None;
    };
    Some(weighted_curvature(cx, low, tubes))
}

fn weighted_curvature(cx: &mut Ctx, low: &Lowering, tubes: &[model_dsl::Tube]) -> (Id, Id) {
    let ks: Vec<Id> = tubes.iter().map(|t| low.expr(cx, &t.stiffness)).collect();
    let total = cx.sum(&ks);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (t, &k) in tubes.iter().zip(&ks) {
        let kappa = low.expr(cx, &t.precurvature);
        let th = low.joint(t.rotation);
        let w = cx.div(k, total);
        let wk = cx.mul(w, kappa);
        let (c, sn) = (cx.cos(th), cx.sin(th));
        xs.push(cx.mul(wk, c));
        ys.push(cx.mul(wk, sn));
    }
    (cx.sum(&xs), cx.sum(&ys))
}

/// The elastic energy of a concentric-tube segment,
/// `1/2 L sum k_i |kappa - kappa_i u(th_i)|^2` at the equilibrium curvature
/// `kappa` of [`tube_curvature`]; by the envelope theorem its gradient in
/// the tube angles is the torque that holds them.
fn tube_energy(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment) -> Option<Id> {
    let (bx, by) = tube_curvature(cx, low, seg)?;
    let SoftParametrisation::ConcentricTubes { tubes, .. } = &seg.parametrisation else {
        return None;
    };
    let big_l = arc_length(cx, low, seg);
    let mut terms = Vec::new();
    for t in tubes {
        let k = low.expr(cx, &t.stiffness);
        let kappa = low.expr(cx, &t.precurvature);
        let th = low.joint(t.rotation);
        let (c, sn) = (cx.cos(th), cx.sin(th));
        let kc = cx.mul(kappa, c);
        let ks = cx.mul(kappa, sn);
        let ex = cx.sub(bx, kc);
        let ey = cx.sub(by, ks);
        let ex2 = cx.powi(ex, 2);
        let ey2 = cx.powi(ey, 2);
        let e2 = cx.add(ex2, ey2);
        terms.push(cx.mul(k, e2));
    }
    let sum = cx.sum(&terms);
    let half = cx.rat(1, 2);
    Some(cx.product(&[half, big_l, sum]))
}

/// The bending state of a segment (or of its first `s` metres).
pub struct Bend {
    /// `theta cos phi`, `theta sin phi` (rad).
    pub x: Id,
    pub y: Id,
    /// The argument handed to `S0` for `theta` (`theta` itself, or `sqrt(X^2+Y^2)`).
    pub theta: Id,
    /// The arc length of the piece, m.
    pub len: Id,
    /// `cos phi`, `sin phi` and `theta` when the parametrisation has them (kappa-phi-l).
    pub phi_cs: Option<(Id, Id)>,
}

/// Bend of the piece `[0, s]` of the segment (`s = None`: the whole segment).
pub fn bend(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, s: Option<Id>) -> Bend {
    let big_l = arc_length(cx, low, seg);
    match &seg.parametrisation {
        SoftParametrisation::KappaPhiL { kappa, phi, .. } => {
            let (k, f) = (low.joint(*kappa), low.joint(*phi));
            let len = s.unwrap_or(big_l);
            let theta = cx.mul(k, len);
            let (c, sn) = (cx.cos(f), cx.sin(f));
            Bend {
                x: cx.mul(theta, c),
                y: cx.mul(theta, sn),
                theta,
                len,
                phi_cs: Some((c, sn)),
            }
        }
        SoftParametrisation::ConcentricTubes { tubes, .. } => {
            let (bx, by) = weighted_curvature(cx, low, tubes);
            let len = s.unwrap_or(big_l);
            let x = cx.mul(bx, len);
            let y = cx.mul(by, len);
            let x2 = cx.powi(x, 2);
            let y2 = cx.powi(y, 2);
            let u = cx.add(x2, y2);
            Bend {
                x,
                y,
                theta: cx.sqrt(u),
                len,
                phi_cs: None,
            }
        }
        SoftParametrisation::Delta { dx, dy, radius, .. } => {
            let (dx, dy) = (low.joint(*dx), low.joint(*dy));
            let d = low.expr(cx, radius);
            // fraction of the arc: s / L
            let frac = match s {
                Some(s) => cx.div(s, big_l),
                None => cx.one(),
            };
            let scale = cx.div(frac, d);
            let x = cx.mul(dx, scale);
            let y = cx.mul(dy, scale);
            let dx2 = cx.powi(dx, 2);
            let dy2 = cx.powi(dy, 2);
            let u = cx.add(dx2, dy2);
            let r = cx.sqrt(u);
            let theta = cx.mul(r, scale);
            Bend {
                x,
                y,
                theta,
                len: s.unwrap_or(big_l),
                phi_cs: None,
            }
        }
    }
}

/// `h(theta) = (1 - cos theta) / theta^2 = S0(theta/2)^2 / 2` and `S0(theta)`.
fn h_and_s0(cx: &mut Ctx, theta: Id) -> (Id, Id) {
    let half = cx.rat(1, 2);
    let ht = cx.mul(half, theta);
    let s0h = cx.sphj(0, ht);
    let sq = cx.powi(s0h, 2);
    (cx.mul(half, sq), cx.sphj(0, theta))
}

/// The pose of the end of the piece `[0, s]` in the segment's base frame.
pub fn arc_pose(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, s: Option<Id>) -> Pose {
    let b = bend(cx, low, seg, s);
    let (h, s0) = h_and_s0(cx, b.theta);
    let one = cx.one();
    let xh = cx.mul(b.x, h);
    let yh = cx.mul(b.y, h);
    let p = [cx.mul(xh, b.len), cx.mul(yh, b.len), cx.mul(s0, b.len)];
    let xs = cx.mul(b.x, s0);
    let ys = cx.mul(b.y, s0);
    let r: Mat3 = match (seg.end_frame, b.phi_cs) {
        (SoftEndFrame::Arc, Some((c, sn))) => {
            // Rz(phi) Ry(theta)
            let (ct, st) = (cx.cos(b.theta), cx.sin(b.theta));
            let z = cx.zero();
            let nsn = cx.neg(sn);
            let nst = cx.neg(st);
            [
                [cx.mul(c, ct), nsn, cx.mul(c, st)],
                [cx.mul(sn, ct), c, cx.mul(sn, st)],
                [nst, z, ct],
            ]
        }
        _ => {
            // Rz(phi) Ry(theta) Rz(-phi) in X, Y (the loader rejects `arc` with `delta`)
            let xxh = cx.mul(b.x, xh);
            let xyh = cx.mul(b.y, xh);
            let yyh = cx.mul(b.y, yh);
            let r00 = cx.sub(one, xxh);
            let r11 = cx.sub(one, yyh);
            let t2h = cx.add(xxh, yyh);
            let r22 = cx.sub(one, t2h);
            let nxyh = cx.neg(xyh);
            let nxs = cx.neg(xs);
            let nys = cx.neg(ys);
            [[r00, nxyh, xs], [nxyh, r11, ys], [nxs, nys, r22]]
        }
    };
    Pose { r, p }
}

/// Motions of a soft frame: per coordinate, `(dp/dq_k, vee(R^T dR/dq_k))`
/// (either may be all zeros), the body rates written in closed form.
///
/// In the delta and concentric-tube parametrisations (no-twist frame only,
/// which the loader enforces) `R = exp([rho]x)` with `rho = (-Y, X, 0)`, and
/// the body rate is the right Jacobian of SO(3) applied to `rho'`. In the
/// kappa-phi-l parametrisation the rotation is a product of
/// elementary rotations and the body rates are written directly
/// (`R^T dR = C^T B^T [a]x B C + C^T [b]x C + [c]x` for `R = A B C`):
/// arc frame `Rz(phi) Ry(theta)`: `omega = phi' (-sin theta, 0, cos theta) + theta' (0, 1, 0)`;
/// no-twist frame `Rz(phi) Ry(theta) Rz(-phi)`:
/// `omega = phi' (-sin theta cos phi, -sin theta sin phi, cos theta - 1) + theta' (-sin phi, cos phi, 0)`,
/// with `sin theta cos phi = X S0`, `sin theta sin phi = Y S0`, `cos theta - 1 = -(X^2 + Y^2) h`.
pub fn local_rates(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, local: &Pose) -> Vec<(Vec3, Vec3)> {
    let b = bend(cx, low, seg, None);
    let (h, s0) = h_and_s0(cx, b.theta);
    let phi_joint = match &seg.parametrisation {
        SoftParametrisation::KappaPhiL { phi, .. } => Some(low.joint(*phi)),
        SoftParametrisation::Delta { .. } | SoftParametrisation::ConcentricTubes { .. } => None,
    };
    low.q
        .iter()
        .map(|&s| {
            let dp = [cx.diff(local.p[0], s), cx.diff(local.p[1], s), cx.diff(local.p[2], s)];
            if let (Some(phi), Some((c, sn))) = (phi_joint, b.phi_cs) {
                let dphi = cx.diff(phi, s);
                let dth = cx.diff(b.theta, s);
                let z = cx.zero();
                let (wphi, wth): (Vec3, Vec3) = match seg.end_frame {
                    SoftEndFrame::Arc => {
                        let st = cx.sin(b.theta);
                        let ct = cx.cos(b.theta);
                        let one = cx.one();
                        ([cx.neg(st), z, ct], [z, one, z])
                    }
                    SoftEndFrame::NoTwist => {
                        let xs = cx.mul(b.x, s0);
                        let ys = cx.mul(b.y, s0);
                        let xh = cx.mul(b.x, h);
                        let yh = cx.mul(b.y, h);
                        let xxh = cx.mul(b.x, xh);
                        let yyh = cx.mul(b.y, yh);
                        let t2h = cx.add(xxh, yyh);
                        ([cx.neg(xs), cx.neg(ys), cx.neg(t2h)], [cx.neg(sn), c, z])
                    }
                };
                let a = linalg::scale3(cx, dphi, &wphi);
                let bb = linalg::scale3(cx, dth, &wth);
                return (dp, linalg::add3(cx, &a, &bb));
            }
            // R_nt = exp([rho]x) with the rotation vector rho = theta (-sin phi, cos phi, 0)
            // = (-Y, X, 0); its body rate is the right Jacobian of SO(3) applied to
            // rho': omega = rho' - h rho x rho' + G rho x (rho x rho'), with
            // h = (1 - cos theta)/theta^2 and G = (theta - sin theta)/theta^3 = h - S1,
            // both entire in theta^2 (so finite and exact at zero bending).
            let z = cx.zero();
            let rho = [cx.neg(b.y), b.x, z];
            let dx = cx.diff(b.x, s);
            let dy = cx.diff(b.y, s);
            let rk = [cx.neg(dy), dx, z];
            let s1 = cx.sphj(1, b.theta);
            let g = cx.sub(h, s1);
            let c1 = linalg::cross(cx, &rho, &rk);
            let c2 = linalg::cross(cx, &rho, &c1);
            let a = linalg::scale3(cx, h, &c1);
            let bb = linalg::scale3(cx, g, &c2);
            let t = linalg::sub3(cx, &rk, &a);
            (dp, linalg::add3(cx, &t, &bb))
        })
        .collect()
}

/// The length of cable `c` routed through segment `seg` (this segment's
/// share only): continuous `l_c = L - theta r cos(beta - phi) = L - r (X cos beta + Y sin beta)`;
/// with `n` disks each gap is a chord, `l_c = 2 n rho sin(theta / 2n)` with
/// `rho = 1/kappa - r cos(beta - phi)` the cable's radius of curvature, i.e.
/// `l_c = S0(theta / 2n) (L - r (X cos beta + Y sin beta))`.
pub fn cable_length(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, c: &Cable) -> Id {
    let (cont, b) = offset_length(cx, low, seg, &c.angle, &c.radius);
    match seg.disks {
        None => cont,
        Some(n) => {
            let k = cx.rat(1, 2 * n as i64);
            let arg = cx.mul(k, b.theta);
            let f = cx.sphj(0, arg);
            cx.mul(f, cont)
        }
    }
}

/// The centreline length of pneumatic chamber `c` along its segment,
/// `l_k = L - r (X cos beta + Y sin beta)` (the curve at distance `r` from
/// the backbone at angle `beta` in the no-twist frames, like a continuous
/// cable). The chamber's volume is `A l_k`, so pressure `P` does the work
/// `P A l_k` and its generalized force is `P A dl_k/dq`.
pub fn chamber_length(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, c: &model_dsl::Chamber) -> Id {
    offset_length(cx, low, seg, &c.angle, &c.radius).0
}

/// The length `L - r (X cos beta + Y sin beta)` of the curve at distance `r`
/// from the backbone at angle `beta` (in the no-twist frames), and the bend.
fn offset_length(
    cx: &mut Ctx,
    low: &Lowering,
    seg: &SoftSegment,
    angle: &model_dsl::Expr,
    radius: &model_dsl::Expr,
) -> (Id, Bend) {
    let b = bend(cx, low, seg, None);
    let beta = low.expr(cx, angle);
    let r = low.expr(cx, radius);
    let (cb, sb) = (cx.cos(beta), cx.sin(beta));
    let xc = cx.mul(b.x, cb);
    let ys = cx.mul(b.y, sb);
    let proj = cx.add(xc, ys);
    let off = cx.mul(r, proj);
    (cx.sub(b.len, off), b)
}

/// The equilibrium configuration of a pressurised segment without gravity
/// or external load, in the segment's own coordinates (`[kappa, phi]` or
/// `[dx, dy]`, then the length coordinate when it has one), as functions of
/// the chamber pressures `p` (Pa, one per chamber).
///
/// The energy `1/2 EI |b|^2 L + 1/2 k_e (L - L0)^2 - sum_k P_k A_k l_k` is
/// stationary at the curvature vector `b = -sum_k P_k A_k r_k u(beta_k) / EI`
/// (Euler-Bernoulli `kappa = M / EI` with `M = Psi P`, `Psi = A r`) and, when
/// the length is a coordinate, `k_e (L - L0) = sum_k P_k A_k + 1/2 EI |b|^2`.
/// For `kappa_phi_l`, `kappa = |b| >= 0` and `phi = atan2(b_y, b_x)`
/// (meaningless at zero pressure, where `kappa = 0`: atan2 of signed zeros
/// gives 0 or +-pi); for `delta`, `[dx, dy] = d L b`.
pub fn pressure_equilibrium(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment, p: &[Id]) -> Option<Vec<Id>> {
    let ei = low.expr(cx, seg.bending_stiffness.as_ref()?);
    let (mut mx, mut my, mut force) = (Vec::new(), Vec::new(), Vec::new());
    for (c, &pk) in seg.chambers.iter().zip(p) {
        let beta = low.expr(cx, &c.angle);
        let r = low.expr(cx, &c.radius);
        let a = low.expr(cx, &c.area);
        let f = cx.mul(pk, a);
        let m = cx.mul(f, r);
        let (cb, sb) = (cx.cos(beta), cx.sin(beta));
        mx.push(cx.mul(m, cb));
        my.push(cx.mul(m, sb));
        force.push(f);
    }
    let m1 = cx.int(-1);
    let minus = cx.div(m1, ei);
    let sx = cx.sum(&mx);
    let sy = cx.sum(&my);
    let bx = cx.mul(minus, sx);
    let by = cx.mul(minus, sy);
    let l0 = low.expr(cx, &seg.length);
    let elongates = matches!(
        seg.parametrisation,
        SoftParametrisation::KappaPhiL { length: Some(_), .. } | SoftParametrisation::Delta { dl: Some(_), .. }
    );
    let (big_l, stretch) = if elongates {
        let ke = low.expr(cx, seg.elongation_stiffness.as_ref()?);
        let bx2 = cx.powi(bx, 2);
        let by2 = cx.powi(by, 2);
        let b2 = cx.add(bx2, by2);
        let half = cx.rat(1, 2);
        let bend_term = cx.product(&[half, ei, b2]);
        let fsum = cx.sum(&force);
        let num = cx.add(fsum, bend_term);
        let dl = cx.div(num, ke);
        (cx.add(l0, dl), Some(dl))
    } else {
        (l0, None)
    };
    Some(match &seg.parametrisation {
        SoftParametrisation::KappaPhiL { .. } => {
            let bx2 = cx.powi(bx, 2);
            let by2 = cx.powi(by, 2);
            let b2 = cx.add(bx2, by2);
            let mut out = vec![cx.sqrt(b2), cx.atan2(by, bx)];
            out.extend(stretch.map(|_| big_l));
            out
        }
        SoftParametrisation::Delta { radius, .. } => {
            let d = low.expr(cx, radius);
            let dlen = cx.mul(d, big_l);
            let mut out = vec![cx.mul(dlen, bx), cx.mul(dlen, by)];
            out.extend(stretch);
            out
        }
        SoftParametrisation::ConcentricTubes { .. } => return None,
    })
}

/// The centroid of the backbone arc in the segment's base frame,
/// `(1/L) int_0^L p(s) ds = [L X G, L Y G, L h]` with `G(theta) = (1 - S0(theta))/theta^2`.
/// `G` is entire, and `G = h - S1`: from `theta^2 S1 = S0 - cos theta` and
/// `1 - cos theta = theta^2 h`, `1 - S0 = theta^2 (h - S1)`.
pub fn arc_centroid(cx: &mut Ctx, low: &Lowering, seg: &SoftSegment) -> Vec3 {
    let b = bend(cx, low, seg, None);
    let (h, _) = h_and_s0(cx, b.theta);
    let s1 = cx.sphj(1, b.theta);
    let g = cx.sub(h, s1);
    [
        cx.product(&[b.len, b.x, g]),
        cx.product(&[b.len, b.y, g]),
        cx.mul(b.len, h),
    ]
}

/// Gauss-Legendre nodes and weights on `[-1, 1]` (Newton on `P_n`, to rounding).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Chebyshev-like initial guess, descending nodes
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pnm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pnm1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-17 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out.reverse();
    out
}

/// The soft segments' contributions to the dynamics (augmented-rigid, lumped
/// masses; see the module docs of [`super::dynamics`]):
///
/// * mass `m` as point masses on the backbone, expressed in the segment's
///   parent frame or the model's base (so their positions `p(s)` are the
///   arc points, `q`-dependent): `chord_midpoint` one mass at `p(L)/2`;
///   `arc_centroid` one mass at the arc's centroid ([`arc_centroid`]);
///   `{ distributed = N }` N masses `m w_i / 2` at `s_i = L (1 + x_i)/2`
///   (Gauss-Legendre nodes `x_i`, weights `w_i`; exact for the arc's mean of
///   polynomials of degree < 2N, converging spectrally for the smooth arc);
/// * bending energy `1/2 k_b kappa^2 L` (a rod of bending stiffness `k_b = E I`
///   at constant curvature; in the delta parametrisation
///   `kappa^2 L = (Delta_x^2 + Delta_y^2) / (d^2 L)`), elongation energy
///   `1/2 k_e (L - L0)^2`;
/// * `damping` as a viscous coefficient on the segment's deformation
///   coordinates (`kappa` and `arc_length`, or `dx`, `dy`, `dl`; not on `phi`).
pub fn extra_dynamics(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &super::kinematics::Kinematics,
) -> super::dynamics::ExtraDynamics {
    use super::dynamics::{ExtraBody, ExtraDynamics};
    use model_dsl::{MassLumping, Transform};
    let model = low.model;
    let ind = model.independent_joints();
    let coord = |j: model_dsl::JointId| ind.iter().position(|&i| i == j);
    let mut extra = ExtraDynamics::default();
    for (fi, frame) in model.frames.iter().enumerate() {
        let Transform::Soft(seg) = &frame.transform else {
            continue;
        };
        let big_l = arc_length(cx, low, seg);
        if let Some(m) = &seg.mass {
            let m = low.expr(cx, m);
            let points: Vec<(Id, Vec3)> = match seg.lumping {
                MassLumping::ChordMidpoint => {
                    let end = arc_pose(cx, low, seg, None);
                    let h = cx.rat(1, 2);
                    vec![(m, linalg::scale3(cx, h, &end.p))]
                }
                MassLumping::Distributed(n) => gauss_legendre(n as usize)
                    .into_iter()
                    .map(|(x, w)| {
                        let frac = cx.float((1.0 + x) / 2.0);
                        let s = cx.mul(frac, big_l);
                        let p = arc_pose(cx, low, seg, Some(s)).p;
                        let wm = cx.float(w / 2.0);
                        (cx.mul(wm, m), p)
                    })
                    .collect(),
                MassLumping::ArcCentroid => vec![(m, arc_centroid(cx, low, seg))],
            };
            let z = cx.zero();
            for (mass, p) in points {
                // arc points are in the segment's base frame: its parent
                // frame, or the model's base
                extra.bodies.push(ExtraBody {
                    frame: kin.parent[fi],
                    mass,
                    com: p,
                    inertia: [[z; 3]; 3],
                });
            }
        }
        let half = cx.rat(1, 2);
        if let Some(kb) = &seg.bending_stiffness {
            let kb = low.expr(cx, kb);
            let k2l = match &seg.parametrisation {
                SoftParametrisation::KappaPhiL { kappa, .. } => {
                    let k = low.joint(*kappa);
                    let k2 = cx.powi(k, 2);
                    cx.mul(k2, big_l)
                }
                // the loader rejects a segment-level stiffness here: tubes carry their own
                SoftParametrisation::ConcentricTubes { .. } => cx.zero(),
                SoftParametrisation::Delta { dx, dy, radius, .. } => {
                    let (x, y) = (low.joint(*dx), low.joint(*dy));
                    let d = low.expr(cx, radius);
                    let x2 = cx.powi(x, 2);
                    let y2 = cx.powi(y, 2);
                    let u = cx.add(x2, y2);
                    let d2 = cx.powi(d, 2);
                    let den = cx.mul(d2, big_l);
                    cx.div(u, den)
                }
            };
            extra.potential.push(cx.product(&[half, kb, k2l]));
        }
        if let Some(v) = tube_energy(cx, low, seg) {
            extra.potential.push(v);
        }
        if let Some(ke) = &seg.elongation_stiffness {
            let ke = low.expr(cx, ke);
            let l0 = low.expr(cx, &seg.length);
            let dl = cx.sub(big_l, l0);
            let dl2 = cx.powi(dl, 2);
            extra.potential.push(cx.product(&[half, ke, dl2]));
        }
        if let Some(c) = &seg.damping {
            let c = low.expr(cx, c);
            let coords: Vec<Option<model_dsl::JointId>> = match &seg.parametrisation {
                SoftParametrisation::KappaPhiL { kappa, length, .. } => vec![Some(*kappa), *length],
                SoftParametrisation::Delta { dx, dy, dl, .. } => vec![Some(*dx), Some(*dy), *dl],
                SoftParametrisation::ConcentricTubes { length, .. } => vec![*length],
            };
            for j in coords.into_iter().flatten() {
                if let Some(k) = coord(j) {
                    extra.damping.push((k, c));
                }
            }
        }
    }
    extra
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::kinematics::Kinematics;

    #[test]
    fn gauss_legendre_is_exact_to_degree_2n_minus_1() {
        for n in 1..8usize {
            let gl = gauss_legendre(n);
            for k in 0..2 * n {
                let got: f64 = gl.iter().map(|(x, w)| w * x.powi(k as i32)).sum();
                let want = if k % 2 == 0 { 2.0 / (k as f64 + 1.0) } else { 0.0 };
                assert!((got - want).abs() < 1e-14, "n={n} k={k}: {got}");
            }
        }
    }

    /// `R^T dR/dq` is skew for every coordinate (numerically, at random
    /// points and at zero bending), and the recorded angular rate is its vee.
    #[test]
    fn body_rates_are_skew_parts() {
        for (param, end) in [
            (
                "parametrisation = \"delta\", dx = \"a\", dy = \"b\", dl = \"c\", radius = \"8 mm\"",
                "no_twist",
            ),
            (
                "parametrisation = \"kappa_phi_l\", kappa = \"a\", phi = \"b\", arc_length = \"c\"",
                "no_twist",
            ),
            (
                "parametrisation = \"kappa_phi_l\", kappa = \"a\", phi = \"b\", arc_length = \"c\"",
                "arc",
            ),
        ] {
            let kind = if param.contains("delta") {
                "generic"
            } else {
                "curvature"
            };
            let phi_kind = if param.contains("delta") { "generic" } else { "revolute" };
            let src = format!(
                "[model]\nname = \"t\"\n[joints]\na = \"{kind}\"\nb = \"{phi_kind}\"\nc = \"prismatic\"\n[[frame]]\n\
                 name = \"s\"\nparent = \"base\"\nsoft = {{ {param}, end_frame = \"{end}\", length = 0.1 }}\n"
            );
            let model = model_dsl::load_str("t.toml", &src).unwrap();
            let mut cx = Ctx::new();
            let low = Lowering::new(&mut cx, &model);
            let kin = Kinematics::derive(&mut cx, &low).unwrap();
            let local = kin.local[0];
            let model_dsl::Transform::Soft(seg) = &model.frames[0].transform else {
                panic!()
            };
            let rates = local_rates(&mut cx, &low, seg, &local);
            for point in [
                [0.0, 0.0, 0.1],
                [0.003, -0.002, 0.12],
                [7.0, 0.4, 0.09],
                [1e-9, 1e-9, 0.1],
            ] {
                let env = |s: crate::sym::SymId| low.q.iter().position(|&q| q == s).map_or(f64::NAN, |i| point[i]);
                for (k, (_, w)) in rates.iter().enumerate() {
                    let mut ids: Vec<Id> = Vec::new();
                    for r in 0..3 {
                        for c in 0..3 {
                            ids.push(local.r[r][c]);
                        }
                    }
                    let dr: Vec<Id> = ids.iter().map(|&e| cx.diff(e, low.q[k])).collect();
                    let mut all = ids.clone();
                    all.extend(dr);
                    all.extend(w.iter().copied());
                    let v = cx.eval_many(&all, &env);
                    let (r, d, wv) = (&v[0..9], &v[9..18], &v[18..21]);
                    // W = R^T dR
                    let wm = |i: usize, j: usize| (0..3).map(|m| r[m * 3 + i] * d[m * 3 + j]).sum::<f64>();
                    for i in 0..3 {
                        for j in 0..3 {
                            assert!((wm(i, j) + wm(j, i)).abs() < 1e-12, "{param} {end} k={k} {point:?}");
                        }
                    }
                    let vee = [wm(2, 1), wm(0, 2), wm(1, 0)];
                    for i in 0..3 {
                        assert!((vee[i] - wv[i]).abs() < 1e-12, "{param} {end} k={k}: {vee:?} {wv:?}");
                    }
                }
            }
        }
    }
}
