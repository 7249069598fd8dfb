//! The numeric baseline: kinematics and rigid-body dynamics the way a Rust
//! user would write them today with nalgebra, reasonably efficiently.
//!
//! Shares nothing with the symbolic path. The model IR is read once (through
//! [`model_dsl::load_file`] by the caller) and compiled into a list of
//! moving *nodes*, one per joint-driven frame, each with precomputed
//! constants; fixed frames (mounting offsets, tool frames, links with a
//! constant DH row) are folded into the constants of their neighbours and
//! their bodies merged (parallel-axis theorem) into the body of the node they
//! are rigidly attached to. Every node's transform from its parent node is
//! then
//!
//! ```text
//! T = Pre * Rz(theta)   (revolute)   or   Pre * Tz(d)   (prismatic)
//! ```
//!
//! with `Pre` a constant pose, `theta` (or `d`) `= scale * q[k] + offset`.
//! Standard DH `Rz(theta) Tz(d) Tx(a) Rx(alpha)` puts the joint first
//! (its `Tx(a) Rx(alpha)` moves into the next node's `Pre` and into the body
//! constants); modified DH `Rx(alpha) Tx(a) Rz(theta) Tz(d)` puts it last.
//! So every node frame has its joint axis along its own z axis, through its
//! own origin (Craig's setting), whatever the convention of the file.
//!
//! The kernels, all generic over `f32`/`f64` (`T: RealField + Copy`), with
//! fixed-size nalgebra types (`Matrix3`, `Vector3`, `SMatrix`) and no heap
//! allocation after setup (const generics `N` = coordinates, `B` = nodes):
//!
//! * [`NumericRobot::fk`]: compose the node transforms along the target's path;
//! * [`NumericRobot::jacobian`]: the same, then `[z x (p_tip - p_i); z]` columns;
//! * [`NumericRobot::rnea`]: recursive Newton-Euler in node coordinates
//!   (Craig, "Introduction to Robotics", sec. 6.5, with each body's first
//!   moment `h = m c` and inertia about the node origin, so a merged body
//!   needs no centre-of-mass division); gravity by the base-acceleration
//!   trick `a_0 = -g`;
//! * [`NumericRobot::mass_matrix`]: composite-rigid-body algorithm in node
//!   coordinates (composite `(m, h, I_O)` passed to the parent, then each
//!   unit-motion force `(K, L)` carried up the path);
//! * [`NumericRobot::forward_dynamics`]: CRBA + nalgebra's Cholesky solve of
//!   `D qdd = tau - rnea(q, qd, 0)`.
//!
//! Conventions match the generated kernels: `tau = D qdd + C qd + G +
//! drive`, the mass matrix includes the reflected rotor inertia, inverse
//! and forward dynamics include rotor inertia, viscous and Coulomb friction
//! (`sign(0) = 0`), `gravity` and `coriolis_vector` are rigid-body only.
//! `C qd` is computed as one RNEA pass with `qdd = 0` and gravity off, which
//! equals `rnea(q, qd, 0) - G` and costs one pass instead of two.
//!
//! Not covered (setup returns an error): pose (URDF-style) joints, couplings,
//! soft segments (see [`crate::soft`]), joints used non-affinely.
//!
//! [`NumericRobot::tree_joints`] and its siblings (in `numeric/tree.rs`)
//! hand the folded tree out as plain numbers, for exporting the model to
//! other libraries (`export_model`, used by `bench/baselines/`).

use model_dsl::{DhConvention, Expr, JointId, Model, Rotation, Transform};

mod tree;
use nalgebra::{Cholesky, Matrix3, Matrix4, RealField, SMatrix, SVector, Vector3};
pub use tree::{TreeDrive, TreeFrame, TreeJoint};

/// Why a model cannot be compiled into the numeric baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsupported(pub String);

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Unsupported {}

/// A rigid transform `x_parent = r x + p`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose64 {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

impl Pose64 {
    fn identity() -> Self {
        Pose64 {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }
    fn then(&self, o: &Pose64) -> Pose64 {
        Pose64 {
            r: self.r * o.r,
            p: self.p + self.r * o.p,
        }
    }
    fn rot_x(a: f64) -> Pose64 {
        let (s, c) = a.sin_cos();
        Pose64 {
            r: Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            p: Vector3::zeros(),
        }
    }
    fn rot_y(a: f64) -> Pose64 {
        let (s, c) = a.sin_cos();
        Pose64 {
            r: Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            p: Vector3::zeros(),
        }
    }
    fn rot_z(a: f64) -> Pose64 {
        let (s, c) = a.sin_cos();
        Pose64 {
            r: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            p: Vector3::zeros(),
        }
    }
    fn trans(x: f64, y: f64, z: f64) -> Pose64 {
        Pose64 {
            r: Matrix3::identity(),
            p: Vector3::new(x, y, z),
        }
    }
}

/// Rigid-body data in some frame: mass, first moment `h = m c`, inertia
/// about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Body64 {
    m: f64,
    h: Vector3<f64>,
    io: Matrix3<f64>,
}

impl Body64 {
    fn zero() -> Self {
        Body64 {
            m: 0.0,
            h: Vector3::zeros(),
            io: Matrix3::zeros(),
        }
    }
}

/// `m (|p|^2 E - p p^T)`: the point-mass inertia of `m` at `p` about the origin.
fn shift(m: f64, p: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * m
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Revolute,
    Prismatic,
}

/// One moving frame after folding (see the module docs).
#[derive(Clone, Copy, Debug)]
struct Node<T: RealField + Copy> {
    /// Parent node (`None`: the base).
    parent: Option<usize>,
    kind: Kind,
    /// Index into `q`.
    k: usize,
    scale: T,
    offset: T,
    pre_r: Matrix3<T>,
    pre_p: Vector3<T>,
    /// Body rigidly attached to the node frame: mass, first moment, inertia about the node origin.
    m: T,
    h: Vector3<T>,
    io: Matrix3<T>,
}

/// Where a frame of the model sits: rigidly attached to a node (or the base)
/// at a constant pose.
#[derive(Clone, Debug)]
struct Anchor {
    node: Option<usize>,
    off: Pose64,
}

/// A frame prepared for [`NumericRobot::fk`] / [`NumericRobot::jacobian`]:
/// the nodes from the base to the frame's node, then a constant offset.
#[derive(Clone, Debug)]
pub struct Target<T: RealField + Copy> {
    path: Vec<usize>,
    off_r: Matrix3<T>,
    off_p: Vector3<T>,
}

/// The numeric baseline for one model with `N` coordinates and `B` moving nodes.
#[derive(Clone, Debug)]
pub struct NumericRobot<T: RealField + Copy, const N: usize, const B: usize> {
    nodes: [Node<T>; B],
    /// `-g`, the base acceleration of the gravity trick.
    neg_g: Vector3<T>,
    rotor: [T; N],
    viscous: [T; N],
    coulomb: [T; N],
    anchors: Vec<Anchor>,
    names: Vec<String>,
}

fn cast<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

fn cast_m<T: RealField + Copy>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(cast)
}

fn cast_v<T: RealField + Copy>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(cast)
}

/// `expr = offset + coeff * q_full[joint]`, exactly (IR joint uses are affine).
fn affine_in_one_joint(model: &Model, expr: &Expr, what: &str) -> Result<(Option<(JointId, f64)>, f64), Unsupported> {
    let offset = expr.eval(model, &|_| 0.0);
    let mut found = None;
    for j in 0..model.joints.len() {
        let v = expr.eval(model, &|i| if i.0 == j { 1.0 } else { 0.0 }) - offset;
        if v != 0.0 {
            if found.is_some() {
                return Err(Unsupported(format!("{what} depends on several joints")));
            }
            found = Some((JointId(j), v));
        }
    }
    Ok((found, offset))
}

/// The `(r, p)` of a fixed pose frame.
fn fixed_pose(model: &Model, translation: &[Expr; 3], rotation: &Rotation) -> Pose64 {
    let c = |e: &Expr| e.eval_const(model);
    let t = Pose64::trans(c(&translation[0]), c(&translation[1]), c(&translation[2]));
    let r = match rotation {
        Rotation::Identity => Pose64::identity(),
        Rotation::Rpy { roll, pitch, yaw } => Pose64::rot_z(c(yaw))
            .then(&Pose64::rot_y(c(pitch)))
            .then(&Pose64::rot_x(c(roll))),
        Rotation::AxisAngle { axis, angle } => {
            let u = nalgebra::Unit::new_normalize(Vector3::new(axis[0], axis[1], axis[2]));
            Pose64 {
                r: *nalgebra::Rotation3::from_axis_angle(&u, c(angle)).matrix(),
                p: Vector3::zeros(),
            }
        }
        Rotation::Matrix(m) => Pose64 {
            r: Matrix3::from_fn(|i, j| m[i][j]),
            p: Vector3::zeros(),
        },
    };
    t.then(&r)
}

impl<T: RealField + Copy, const N: usize, const B: usize> NumericRobot<T, N, B> {
    /// Compile the model. Fails (no panic) when the model has features the
    /// baseline does not cover or when `N`/`B` do not match the model
    /// ([`node_count`] gives `B`).
    pub fn from_model(model: &Model) -> Result<Self, Unsupported> {
        let independent = model.independent_joints();
        if independent.len() != model.joints.len() {
            return Err(Unsupported(
                "couplings are not supported by the numeric baseline".into(),
            ));
        }
        if independent.len() != N {
            return Err(Unsupported(format!(
                "model has {} coordinates, N = {N}",
                independent.len()
            )));
        }
        let q_index = |j: JointId| independent.iter().position(|&i| i == j);
        struct Raw {
            parent: Option<usize>,
            kind: Kind,
            k: usize,
            scale: f64,
            offset: f64,
            pre: Pose64,
            body: Body64,
        }
        let mut raw: Vec<Raw> = Vec::new();
        let mut anchors: Vec<Anchor> = Vec::with_capacity(model.frames.len());
        for frame in &model.frames {
            let base = match frame.parent {
                Some(p) => anchors[p.0].clone(),
                None => Anchor {
                    node: None,
                    off: Pose64::identity(),
                },
            };
            let name = &frame.name;
            let anchor = match &frame.transform {
                Transform::Dh {
                    convention,
                    a,
                    alpha,
                    d,
                    theta,
                } => {
                    let a = a.eval_const(model);
                    let alpha = alpha.eval_const(model);
                    let (th_j, th0) = affine_in_one_joint(model, theta, &format!("theta of `{name}`"))?;
                    let (d_j, d0) = affine_in_one_joint(model, d, &format!("d of `{name}`"))?;
                    let joint = match (th_j, d_j) {
                        (Some(_), Some(_)) => {
                            return Err(Unsupported(format!("frame `{name}` moves both theta and d")));
                        }
                        (Some((j, s)), None) => Some((Kind::Revolute, j, s, th0)),
                        (None, Some((j, s))) => Some((Kind::Prismatic, j, s, d0)),
                        (None, None) => None,
                    };
                    let tail = Pose64::trans(a, 0.0, 0.0).then(&Pose64::rot_x(alpha));
                    let head = Pose64::rot_x(alpha).then(&Pose64::trans(a, 0.0, 0.0));
                    match joint {
                        None => {
                            let local = match convention {
                                DhConvention::Standard => {
                                    Pose64::rot_z(th0).then(&Pose64::trans(0.0, 0.0, d0)).then(&tail)
                                }
                                DhConvention::Modified => {
                                    head.then(&Pose64::rot_z(th0)).then(&Pose64::trans(0.0, 0.0, d0))
                                }
                            };
                            Anchor {
                                node: base.node,
                                off: base.off.then(&local),
                            }
                        }
                        Some((kind, j, scale, offset)) => {
                            // the constant part of the joint step (Rz and Tz commute)
                            let fixed_part = match kind {
                                Kind::Revolute => Pose64::trans(0.0, 0.0, d0),
                                Kind::Prismatic => Pose64::rot_z(th0),
                            };
                            let (pre, after) = match convention {
                                DhConvention::Standard => (base.off.then(&fixed_part), tail),
                                DhConvention::Modified => (base.off.then(&head).then(&fixed_part), Pose64::identity()),
                            };
                            let k = q_index(j)
                                .ok_or_else(|| Unsupported(format!("frame `{name}` uses a dependent joint")))?;
                            raw.push(Raw {
                                parent: base.node,
                                kind,
                                k,
                                scale,
                                offset,
                                pre,
                                body: Body64::zero(),
                            });
                            Anchor {
                                node: Some(raw.len() - 1),
                                off: after,
                            }
                        }
                    }
                }
                Transform::Pose { translation, rotation } => {
                    let moves = translation.iter().any(Expr::mentions_joint)
                        || matches!(rotation, Rotation::AxisAngle { angle, .. } if angle.mentions_joint());
                    if moves {
                        return Err(Unsupported(format!(
                            "frame `{name}`: pose joints are not supported by the numeric baseline"
                        )));
                    }
                    Anchor {
                        node: base.node,
                        off: base.off.then(&fixed_pose(model, translation, rotation)),
                    }
                }
                Transform::Soft(_) => {
                    return Err(Unsupported(format!("frame `{name}` is a soft segment")));
                }
            };
            if let (Some(inertia), Some(node)) = (&frame.inertia, anchor.node) {
                let c = |e: &Expr| e.eval_const(model);
                let m = c(&inertia.mass);
                let com = Vector3::new(c(&inertia.com[0]), c(&inertia.com[1]), c(&inertia.com[2]));
                let ic = Matrix3::from_fn(|i, j| c(&inertia.inertia[i][j]));
                let com_n = anchor.off.r * com + anchor.off.p;
                let ic_n = anchor.off.r * ic * anchor.off.r.transpose();
                let b = &mut raw[node].body;
                b.m += m;
                b.h += com_n * m;
                b.io += ic_n + shift(m, &com_n);
            }
            anchors.push(anchor);
        }
        if raw.len() != B {
            return Err(Unsupported(format!("model has {} moving nodes, B = {B}", raw.len())));
        }
        let nodes_vec: Vec<Node<T>> = raw
            .iter()
            .map(|r| Node {
                parent: r.parent,
                kind: r.kind,
                k: r.k,
                scale: cast(r.scale),
                offset: cast(r.offset),
                pre_r: cast_m(&r.pre.r),
                pre_p: cast_v(&r.pre.p),
                m: cast(r.body.m),
                h: cast_v(&r.body.h),
                io: cast_m(&r.body.io),
            })
            .collect();
        let nodes: [Node<T>; B] = nodes_vec
            .try_into()
            .map_err(|_| Unsupported("node count mismatch".into()))?;
        let drive = |f: fn(&model_dsl::Joint) -> &Option<Expr>| -> [T; N] {
            core::array::from_fn(|k| {
                let joint = &model.joints[independent[k].0];
                f(joint).as_ref().map_or(T::zero(), |e| cast(e.eval_const(model)))
            })
        };
        let g = |i: usize| cast::<T>(-model.gravity[i].eval_const(model));
        Ok(NumericRobot {
            nodes,
            neg_g: Vector3::new(g(0), g(1), g(2)),
            rotor: drive(|j| &j.rotor_inertia),
            viscous: drive(|j| &j.viscous),
            coulomb: drive(|j| &j.coulomb),
            anchors,
            names: model.frames.iter().map(|f| f.name.clone()).collect(),
        })
    }

    /// Prepare a frame (by name) for [`Self::fk`] and [`Self::jacobian`].
    pub fn target(&self, frame: &str) -> Result<Target<T>, Unsupported> {
        let i = self
            .names
            .iter()
            .position(|n| n == frame)
            .ok_or_else(|| Unsupported(format!("no frame `{frame}`")))?;
        let a = &self.anchors[i];
        let mut path = Vec::new();
        let mut at = a.node;
        while let Some(n) = at {
            path.push(n);
            at = self.nodes[n].parent;
        }
        path.reverse();
        Ok(Target {
            path,
            off_r: cast_m(&a.off.r),
            off_p: cast_v(&a.off.p),
        })
    }

    /// The transform of node `i` in its parent node's frame at `q`.
    #[inline(always)]
    fn local(&self, i: usize, q: &[T; N]) -> (Matrix3<T>, Vector3<T>) {
        let n = &self.nodes[i];
        let x = n.scale * q[n.k] + n.offset;
        match n.kind {
            Kind::Revolute => {
                let (s, c) = x.sin_cos();
                let c0 = n.pre_r.column(0);
                let c1 = n.pre_r.column(1);
                let r = Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, n.pre_r.column(2).into_owned()]);
                (r, n.pre_p)
            }
            Kind::Prismatic => (n.pre_r, n.pre_p + n.pre_r.column(2) * x),
        }
    }

    /// Forward kinematics: the 4x4 pose of the target frame in the base frame.
    pub fn fk(&self, t: &Target<T>, q: &[T; N]) -> Matrix4<T> {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        for &i in &t.path {
            let (rl, pl) = self.local(i, q);
            p += r * pl;
            r *= rl;
        }
        p += r * t.off_p;
        r *= t.off_r;
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
        m
    }

    /// Geometric Jacobian (6 x N: linear velocity of the frame origin, then
    /// angular velocity, base frame).
    pub fn jacobian(&self, t: &Target<T>, q: &[T; N]) -> SMatrix<T, 6, N> {
        let mut axes = [Vector3::zeros(); B];
        let mut origins = [Vector3::zeros(); B];
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        for (s, &i) in t.path.iter().enumerate() {
            let (rl, pl) = self.local(i, q);
            p += r * pl;
            r *= rl;
            axes[s] = r.column(2).into_owned();
            origins[s] = p;
        }
        let tip = p + r * t.off_p;
        let mut j = SMatrix::<T, 6, N>::zeros();
        for (s, &i) in t.path.iter().enumerate() {
            let n = &self.nodes[i];
            let z = axes[s] * n.scale;
            match n.kind {
                Kind::Revolute => {
                    let v = z.cross(&(tip - origins[s]));
                    for row in 0..3 {
                        j[(row, n.k)] += v[row];
                        j[(row + 3, n.k)] += z[row];
                    }
                }
                Kind::Prismatic => {
                    for row in 0..3 {
                        j[(row, n.k)] += z[row];
                    }
                }
            }
        }
        j
    }

    /// Recursive Newton-Euler: rigid-body torques at `(q, qd, qdd)`, with
    /// gravity when `gravity`, plus the drive terms when `drive`.
    pub fn rnea(&self, q: &[T; N], qd: &[T; N], qdd: &[T; N], gravity: bool, drive: bool) -> [T; N] {
        let zero = Vector3::zeros();
        let mut rot = [Matrix3::zeros(); B];
        let mut pos = [zero; B];
        let mut w = [zero; B];
        let mut dw = [zero; B];
        let mut dv = [zero; B];
        let mut f = [zero; B];
        let mut nm = [zero; B];
        let a0 = if gravity { self.neg_g } else { zero };
        for i in 0..B {
            let node = &self.nodes[i];
            let (r, p) = self.local(i, q);
            let (wp, dwp, dvp) = match node.parent {
                Some(pi) => (w[pi], dw[pi], dv[pi]),
                None => (zero, zero, a0),
            };
            let rt = r.transpose();
            let rate = node.scale * qd[node.k];
            let accel = node.scale * qdd[node.k];
            let win = rt * wp;
            let dwin = rt * dwp;
            let mut dvi = rt * (dwp.cross(&p) + wp.cross(&wp.cross(&p)) + dvp);
            let (wi, dwi) = match node.kind {
                Kind::Revolute => {
                    let mut wi = win;
                    wi.z += rate;
                    let mut dwi = dwin + Vector3::new(win.y * rate, -win.x * rate, T::zero());
                    dwi.z += accel;
                    (wi, dwi)
                }
                Kind::Prismatic => {
                    // 2 w x (z d') + z d''
                    dvi += Vector3::new(win.y * rate, -win.x * rate, T::zero()) * (T::one() + T::one());
                    dvi.z += accel;
                    (win, dwin)
                }
            };
            let h = node.h;
            f[i] = dvi * node.m + dwi.cross(&h) + wi.cross(&wi.cross(&h));
            nm[i] = node.io * dwi + wi.cross(&(node.io * wi)) + h.cross(&dvi);
            rot[i] = r;
            pos[i] = p;
            w[i] = wi;
            dw[i] = dwi;
            dv[i] = dvi;
        }
        let mut tau = [T::zero(); N];
        for i in (0..B).rev() {
            let node = &self.nodes[i];
            let t = match node.kind {
                Kind::Revolute => nm[i].z,
                Kind::Prismatic => f[i].z,
            };
            tau[node.k] += node.scale * t;
            if let Some(pi) = node.parent {
                let fr = rot[i] * f[i];
                f[pi] += fr;
                nm[pi] += rot[i] * nm[i] + pos[i].cross(&fr);
            }
        }
        if drive {
            for k in 0..N {
                let s = if qd[k] > T::zero() {
                    T::one()
                } else if qd[k] < T::zero() {
                    -T::one()
                } else {
                    T::zero()
                };
                tau[k] += self.rotor[k] * qdd[k] + self.viscous[k] * qd[k] + self.coulomb[k] * s;
            }
        }
        tau
    }

    /// Inverse dynamics `D qdd + C qd + G + drive terms`.
    pub fn inverse_dynamics(&self, q: &[T; N], qd: &[T; N], qdd: &[T; N]) -> [T; N] {
        self.rnea(q, qd, qdd, true, true)
    }

    /// `G(q) = rnea(q, 0, 0)`.
    pub fn gravity(&self, q: &[T; N]) -> [T; N] {
        let z = [T::zero(); N];
        self.rnea(q, &z, &z, true, false)
    }

    /// `C(q, qd) qd = rnea(q, qd, 0) - G`, as one pass with gravity off.
    pub fn coriolis_vector(&self, q: &[T; N], qd: &[T; N]) -> [T; N] {
        self.rnea(q, qd, &[T::zero(); N], false, false)
    }

    /// Mass matrix `D(q)` (with rotor inertia) by the composite-rigid-body algorithm.
    pub fn mass_matrix(&self, q: &[T; N]) -> SMatrix<T, N, N> {
        let mut rot = [Matrix3::zeros(); B];
        let mut pos = [Vector3::zeros(); B];
        let mut m = [T::zero(); B];
        let mut h = [Vector3::zeros(); B];
        let mut io = [Matrix3::zeros(); B];
        for i in 0..B {
            let (r, p) = self.local(i, q);
            rot[i] = r;
            pos[i] = p;
            m[i] = self.nodes[i].m;
            h[i] = self.nodes[i].h;
            io[i] = self.nodes[i].io;
        }
        // composite bodies, leaves first, expressed in each node's frame
        for i in (0..B).rev() {
            if let Some(pi) = self.nodes[i].parent {
                let (r, p) = (rot[i], pos[i]);
                let hr = r * h[i];
                let two = T::one() + T::one();
                let cross_terms = Matrix3::identity() * (two * hr.dot(&p)) - hr * p.transpose() - p * hr.transpose();
                let shifted = r * io[i] * r.transpose()
                    + (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * m[i]
                    + cross_terms;
                m[pi] += m[i];
                h[pi] += hr + p * m[i];
                io[pi] += shifted;
            }
        }
        let mut d = SMatrix::<T, N, N>::zeros();
        for j in 0..B {
            let nj = &self.nodes[j];
            let (mut kk, mut ll) = match nj.kind {
                // unit rotation about z: L = z x h, K = I_O z
                Kind::Revolute => (io[j].column(2).into_owned(), Vector3::new(-h[j].y, h[j].x, T::zero())),
                // unit slide along z: L = m z, K = h x z
                Kind::Prismatic => (
                    Vector3::new(h[j].y, -h[j].x, T::zero()),
                    Vector3::new(T::zero(), T::zero(), m[j]),
                ),
            };
            let pick = |kind: Kind, k: &Vector3<T>, l: &Vector3<T>| match kind {
                Kind::Revolute => k.z,
                Kind::Prismatic => l.z,
            };
            d[(nj.k, nj.k)] += nj.scale * nj.scale * pick(nj.kind, &kk, &ll);
            let mut i = j;
            while let Some(pi) = self.nodes[i].parent {
                let lr = rot[i] * ll;
                kk = rot[i] * kk + pos[i].cross(&lr);
                ll = lr;
                i = pi;
                let ni = &self.nodes[i];
                let v = ni.scale * nj.scale * pick(ni.kind, &kk, &ll);
                d[(ni.k, nj.k)] += v;
                d[(nj.k, ni.k)] += v;
            }
        }
        for k in 0..N {
            d[(k, k)] += self.rotor[k];
        }
        d
    }

    /// Forward dynamics `qdd = D^-1 (tau - rnea(q, qd, 0) - friction)` by
    /// CRBA and a Cholesky solve; `None` if `D` is not positive definite.
    pub fn forward_dynamics(&self, q: &[T; N], qd: &[T; N], tau: &[T; N]) -> Option<[T; N]> {
        let d = self.mass_matrix(q);
        let bias = self.rnea(q, qd, &[T::zero(); N], true, true);
        let rhs = SVector::<T, N>::from_fn(|k, _| tau[k] - bias[k]);
        let chol = Cholesky::new(d)?;
        let x = chol.solve(&rhs);
        Some(core::array::from_fn(|k| x[k]))
    }
}

/// The number of moving nodes of a model (the `B` of [`NumericRobot`]).
pub fn node_count(model: &Model) -> usize {
    model
        .frames
        .iter()
        .filter(|f| match &f.transform {
            Transform::Dh { theta, d, .. } => theta.mentions_joint() || d.mentions_joint(),
            Transform::Pose { translation, rotation } => {
                translation.iter().any(Expr::mentions_joint)
                    || matches!(rotation, Rotation::AxisAngle { angle, .. } if angle.mentions_joint())
            }
            Transform::Soft(_) => true,
        })
        .count()
}
