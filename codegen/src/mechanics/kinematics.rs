//! Forward kinematics and Jacobians of a kinematic tree.
//!
//! Every frame's transform from its parent is built from its DH row (in
//! its stated convention) or pose. Each joint motion a frame introduces is
//! recorded with the *reference frame* it acts in: a frame in which the
//! motion's axis is fixed and which the motion itself does not move
//! (standard DH: the parent after `Rz(theta) Tz(d)`; modified DH and pose
//! joints: the frame itself). Jacobians are assembled from these motions
//! by the z-axis/cross-product construction; the dynamics uses the same
//! motions in body-local coordinates.

use super::limits::LimitHit;
use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use crate::sym::{Ctx, Id};
use model_dsl::{DhConvention, FrameId, Rotation, Transform};

/// One joint motion: rotation about (or translation along) `axis` of the
/// reference frame, per unit rate of independent coordinate `coord`.
#[derive(Clone, Debug)]
pub(crate) struct Motion {
    pub coord: usize,
    pub revolute: bool,
    /// Axis in reference-frame coordinates, scaled by d(joint)/d(q_coord).
    pub axis: Vec3,
    /// The reference frame in the base frame.
    pub ref_world: Pose,
    /// The frame itself as seen from the reference frame.
    pub ref_to_frame: Pose,
}

/// Kinematics of every frame of a model.
pub(crate) struct Kinematics {
    pub local: Vec<Pose>,
    pub world: Vec<Pose>,
    pub parent: Vec<Option<usize>>,
    /// Motions introduced by each frame's own transform.
    pub motions: Vec<Vec<Motion>>,
    /// Each local pose as the product of the elementary screw motions it
    /// was built from, `local = P_0 P_1 ...` (a DH row: `(Rz(theta), d z)
    /// (Rx(alpha), a x)` standard, `(Rx(alpha), a x) (Rz(theta), d z)`
    /// modified); empty for other transforms. A vector is rotated by the
    /// factors one after the other at 4 multiplications and 2 additions each.
    pub factors: Vec<Vec<Pose>>,
}

fn rotation(cx: &mut Ctx, low: &Lowering, rot: &Rotation) -> Mat3 {
    match rot {
        Rotation::Identity => linalg::identity(cx),
        Rotation::Rpy { roll, pitch, yaw } => {
            let (r, p, y) = (low.expr(cx, roll), low.expr(cx, pitch), low.expr(cx, yaw));
            let (cr, sr) = (cx.cos(r), cx.sin(r));
            let (cp, sp) = (cx.cos(p), cx.sin(p));
            let (cy, sy) = (cx.cos(y), cx.sin(y));
            let rz = linalg::rot_z(cx, cy, sy);
            let ry = linalg::rot_y(cx, cp, sp);
            let rx = linalg::rot_x(cx, cr, sr);
            let zy = linalg::mat_mul(cx, &rz, &ry);
            linalg::mat_mul(cx, &zy, &rx)
        }
        Rotation::AxisAngle { axis, angle } => {
            let th = low.expr(cx, angle);
            axis_angle(cx, axis, th)
        }
        Rotation::Matrix(m) => {
            let mut out = linalg::identity(cx);
            for i in 0..3 {
                for j in 0..3 {
                    out[i][j] = cx.num(crate::sym::Num::from_input(m[i][j]));
                }
            }
            out
        }
    }
}

/// Rodrigues: `R = I cos t + sin t [k]x + (1 - cos t) k k^T` for a unit axis.
fn axis_angle(cx: &mut Ctx, axis: &[f64; 3], th: Id) -> Mat3 {
    let k: Vec<Id> = axis.iter().map(|&a| cx.num(crate::sym::Num::from_input(a))).collect();
    let (c, s) = (cx.cos(th), cx.sin(th));
    let one = cx.one();
    let omc = cx.sub(one, c);
    let mut r = linalg::identity(cx);
    for i in 0..3 {
        for j in 0..3 {
            let kk = cx.mul(k[i], k[j]);
            let a = cx.mul_expand(omc, kk);
            let diag = if i == j { c } else { cx.zero() };
            // [k]x entry (i, j)
            let skew = match (i, j) {
                (0, 1) => cx.neg(k[2]),
                (0, 2) => k[1],
                (1, 0) => k[2],
                (1, 2) => cx.neg(k[0]),
                (2, 0) => cx.neg(k[1]),
                (2, 1) => k[0],
                _ => cx.zero(),
            };
            let b = cx.mul(s, skew);
            r[i][j] = cx.sum(&[diag, b, a]);
        }
    }
    r
}

impl Kinematics {
    #[cfg(test)]
    pub(crate) fn derive(cx: &mut Ctx, low: &Lowering) -> Kinematics {
        match Kinematics::derive_within(cx, low, &|_, _| Ok(())) {
            Ok(kin) => kin,
            Err(never) => unreachable!("{never:?}"),
        }
    }

    /// [`Kinematics::derive`], asking `check` after every frame (with what
    /// was derived) whether to go on: the expanded transforms of a long
    /// chain with general twists grow with every link.
    pub(crate) fn derive_within(
        cx: &mut Ctx,
        low: &Lowering,
        check: &dyn Fn(&Ctx, &str) -> Result<(), LimitHit>,
    ) -> Result<Kinematics, LimitHit> {
        let model = low.model;
        let nf = model.frames.len();
        let mut kin = Kinematics {
            local: Vec::with_capacity(nf),
            world: Vec::with_capacity(nf),
            parent: model.frames.iter().map(|f| f.parent.map(|p| p.0)).collect(),
            motions: Vec::with_capacity(nf),
            factors: Vec::with_capacity(nf),
        };
        let qs: Vec<Id> = low.q.iter().map(|&s| cx.sym_expr(s)).collect();
        for (fi, frame) in model.frames.iter().enumerate() {
            let parent_world = match kin.parent[fi] {
                Some(p) => kin.world[p],
                None => Pose::identity(cx),
            };
            let mut motions = Vec::new();
            let mut factors = Vec::new();
            let local = match &frame.transform {
                Transform::Dh {
                    convention,
                    a,
                    alpha,
                    d,
                    theta,
                } => {
                    let (a, al, d, th) = (
                        low.expr(cx, a),
                        low.expr(cx, alpha),
                        low.expr(cx, d),
                        low.expr(cx, theta),
                    );
                    let (ct, st) = (cx.cos(th), cx.sin(th));
                    let (ca, sa) = (cx.cos(al), cx.sin(al));
                    let z = cx.zero();
                    let rz = linalg::rot_z(cx, ct, st);
                    let rx = linalg::rot_x(cx, ca, sa);
                    let (local, ref_world, ref_to_frame) = match convention {
                        DhConvention::Standard => {
                            let pre = Pose { r: rz, p: [z, z, d] };
                            let post = Pose { r: rx, p: [a, z, z] };
                            let local = pre.compose(cx, &post);
                            let rw = parent_world.compose(cx, &pre);
                            factors = vec![pre, post];
                            (local, rw, post)
                        }
                        DhConvention::Modified => {
                            let first = Pose { r: rx, p: [a, z, z] };
                            let second = Pose { r: rz, p: [z, z, d] };
                            let local = first.compose(cx, &second);
                            let rw = parent_world.compose(cx, &local);
                            factors = vec![first, second];
                            (local, rw, Pose::identity(cx))
                        }
                    };
                    for k in 0..qs.len() {
                        let s = low.q[k];
                        for (val, revolute) in [(th, true), (d, false)] {
                            let rate = cx.diff(val, s);
                            if !cx.is_zero(rate) {
                                let z0 = cx.zero();
                                motions.push(Motion {
                                    coord: k,
                                    revolute,
                                    axis: [z0, z0, rate],
                                    ref_world,
                                    ref_to_frame,
                                });
                            }
                        }
                    }
                    local
                }
                Transform::Pose {
                    translation,
                    rotation: rot,
                } => {
                    let t = low.vec3(cx, translation);
                    let r = rotation(cx, low, rot);
                    let local = Pose { r, p: t };
                    let world = parent_world.compose(cx, &local);
                    for k in 0..qs.len() {
                        let s = low.q[k];
                        if let Rotation::AxisAngle { axis, angle } = rot {
                            let th = low.expr(cx, angle);
                            let rate = cx.diff(th, s);
                            if !cx.is_zero(rate) {
                                let ax: Vec<Id> =
                                    axis.iter().map(|&v| cx.num(crate::sym::Num::from_input(v))).collect();
                                let axis = [cx.mul(ax[0], rate), cx.mul(ax[1], rate), cx.mul(ax[2], rate)];
                                let ident = Pose::identity(cx);
                                motions.push(Motion {
                                    coord: k,
                                    revolute: true,
                                    axis,
                                    ref_world: world,
                                    ref_to_frame: ident,
                                });
                            }
                        }
                        let dt = [cx.diff(t[0], s), cx.diff(t[1], s), cx.diff(t[2], s)];
                        if dt.iter().any(|&x| !cx.is_zero(x)) {
                            motions.push(Motion {
                                coord: k,
                                revolute: false,
                                axis: dt,
                                ref_world: parent_world,
                                ref_to_frame: local,
                            });
                        }
                    }
                    local
                }
                Transform::Soft(seg) => {
                    // nonlinear in q: a translation rate in the parent and an
                    // angular rate about the frame's own origin per coordinate
                    let local = super::soft_kinematics::arc_pose(cx, low, seg, None);
                    let world = parent_world.compose(cx, &local);
                    for (k, (dp, w)) in super::soft_kinematics::local_rates(cx, low, seg, &local)
                        .into_iter()
                        .enumerate()
                    {
                        if w.iter().any(|&x| !cx.is_zero(x)) {
                            let ident = Pose::identity(cx);
                            motions.push(Motion {
                                coord: k,
                                revolute: true,
                                axis: w,
                                ref_world: world,
                                ref_to_frame: ident,
                            });
                        }
                        if dp.iter().any(|&x| !cx.is_zero(x)) {
                            motions.push(Motion {
                                coord: k,
                                revolute: false,
                                axis: dp,
                                ref_world: parent_world,
                                ref_to_frame: local,
                            });
                        }
                    }
                    local
                }
            };
            let world = parent_world.compose(cx, &local);
            kin.local.push(local);
            kin.world.push(world);
            kin.motions.push(motions);
            kin.factors.push(factors);
            check(cx, &format!("the kinematics of frame `{}`", frame.name))?;
        }
        Ok(kin)
    }

    /// The frames from the root to `f`, `f` last.
    pub(crate) fn path(&self, f: usize) -> Vec<usize> {
        let mut p = vec![f];
        let mut cur = f;
        while let Some(par) = self.parent[cur] {
            p.push(par);
            cur = par;
        }
        p.reverse();
        p
    }

    /// 4x4 homogeneous transform of frame `f` in the base frame (row-major).
    pub(crate) fn transform(&self, cx: &mut Ctx, f: FrameId) -> [[Id; 4]; 4] {
        let w = &self.world[f.0];
        let (z, o) = (cx.zero(), cx.one());
        let mut t = [[z; 4]; 4];
        for i in 0..3 {
            t[i][..3].copy_from_slice(&w.r[i]);
            t[i][3] = w.p[i];
        }
        t[3][3] = o;
        t
    }

    /// Geometric Jacobian (6 x n: linear velocity rows, then angular, base
    /// frame) of the point `point_world` rigidly attached to frame `f`,
    /// by the z-axis/cross-product construction.
    pub(crate) fn geometric_jacobian_of_point(
        &self,
        cx: &mut Ctx,
        n: usize,
        f: usize,
        point_world: &Vec3,
    ) -> Vec<[Id; 6]> {
        let z = cx.zero();
        let mut cols = vec![[z; 6]; n];
        for k in self.path(f) {
            for m in &self.motions[k] {
                let axis_w = linalg::mat_vec(cx, &m.ref_world.r, &m.axis);
                let (lin, ang) = if m.revolute {
                    let lever = linalg::sub3(cx, point_world, &m.ref_world.p);
                    (linalg::cross(cx, &axis_w, &lever), axis_w)
                } else {
                    (axis_w, [z, z, z])
                };
                let col = &mut cols[m.coord];
                for i in 0..3 {
                    col[i] = cx.add(col[i], lin[i]);
                    col[i + 3] = cx.add(col[i + 3], ang[i]);
                }
            }
        }
        cols
    }

    /// Geometric Jacobian of frame `f`'s origin, as 6 rows of n entries.
    pub(crate) fn geometric_jacobian(&self, cx: &mut Ctx, n: usize, f: FrameId) -> Vec<Vec<Id>> {
        let p = self.world[f.0].p;
        let cols = self.geometric_jacobian_of_point(cx, n, f.0, &p);
        (0..6).map(|i| cols.iter().map(|c| c[i]).collect()).collect()
    }

    /// Analytic position Jacobian (3 x n): the symbolic derivative of the
    /// frame origin's position.
    #[cfg(test)]
    pub(crate) fn position_jacobian(&self, cx: &mut Ctx, low: &Lowering, f: FrameId) -> Vec<Vec<Id>> {
        let p = self.world[f.0].p;
        (0..3)
            .map(|i| low.q.iter().map(|&s| cx.diff(p[i], s)).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_and_analytic_position_jacobians_agree() {
        use crate::mechanics::lower::Lowering;
        use crate::sym::Ctx;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/planar_2link.toml");
        let model = model_dsl::load_file(&path).unwrap();
        let mut cx = Ctx::new();
        let low = Lowering::new(&mut cx, &model);
        let kin = Kinematics::derive(&mut cx, &low);
        let f = model.frame_by_name("link2").unwrap();
        let geo = kin.geometric_jacobian(&mut cx, 2, f);
        let ana = kin.position_jacobian(&mut cx, &low, f);
        let vals: Vec<(String, f64)> = model.params.iter().map(|p| (p.name.to_lowercase(), p.value)).collect();
        for (a, b) in [(0.3, -1.1), (2.0, 0.4), (-2.5, 3.0)] {
            let mut env: Vec<(&str, f64)> = vals.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            env.push(("q1", a));
            env.push(("q2", b));
            for r in 0..3 {
                for c in 0..2 {
                    let g = cx.eval_named(geo[r][c], &env);
                    let h = cx.eval_named(ana[r][c], &env);
                    assert!((g - h).abs() < 1e-13, "J[{r}][{c}]: {g} vs {h}");
                }
            }
        }
    }
}
