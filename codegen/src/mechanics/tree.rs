//! The kinematic tree the dynamics passes run over ([`Tree`]: the model's
//! frames plus virtual frames for bodies whose centre of mass moves in
//! their frame), the joint motion columns of each frame in its own
//! coordinates ([`columns`]), spatial vectors ([`Spatial`], Featherstone's
//! conventions: angular part first, at the frame origin) and the [`Binder`]
//! that holds a pass's intermediates in named symbols, stage by stage.
//! Shared by the Newton-Euler pass ([`super::rnea`]) and the
//! composite-rigid-body algorithm ([`super::crba`]).

use super::body::ExtraDynamics;
use super::kinematics::{Kinematics, Motion};
use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use crate::kernel::{bind_named, Stage};
use crate::sym::{Ctx, Id, Node, SymId};

/// Binds every non-trivial intermediate vector of the pass to a named
/// symbol, one stage per frame and direction, as a numeric Newton-Euler
/// code would hold them in variables: this keeps each quantity one
/// expression deep instead of re-expanding the whole chain into every
/// later one (which flattening sums would otherwise do).
pub(super) struct Binder {
    pub(super) prefix: String,
    pub(super) stages: Vec<Stage>,
    pub(super) current: Vec<(SymId, Id)>,
}

impl Binder {
    pub(super) fn bind(&mut self, cx: &mut Ctx, name: &str, e: Id) -> Id {
        let name = format!("{}{name}", self.prefix);
        bind_named(cx, &mut self.current, &name, e)
    }

    pub(super) fn bind_spatial(&mut self, cx: &mut Ctx, name: &str, v: &Spatial, ang: &str, lin: &str) -> Spatial {
        let mut out = *v;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            out.ang[i] = self.bind(cx, &format!("{name}_{ang}{axis}"), v.ang[i]);
        }
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            out.lin[i] = self.bind(cx, &format!("{name}_{lin}{axis}"), v.lin[i]);
        }
        out
    }

    /// Binds the entries of a rotation that are products of more than a sign
    /// and one factor (`cos(alpha) sin(theta)` with a numeric `cos(alpha)`, say)
    /// as `<frame>_r<row><col>`: every use is then one multiplication instead
    /// of a product re-formed in each of the five rotated vectors.
    pub(super) fn bind_rotation(&mut self, cx: &mut Ctx, frame: &str, r: &Mat3) -> Mat3 {
        let mut out = *r;
        for (i, row) in r.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                let compound = match cx.node(e) {
                    Node::Mul(f) => {
                        let signs = f
                            .iter()
                            .filter(|&&x| matches!(cx.node(x), Node::Num(n) if n.is_minus_one()))
                            .count();
                        f.len() > 1 + signs
                    }
                    Node::Add(_) => true,
                    _ => false,
                };
                if compound {
                    out[i][j] = self.bind(cx, &format!("{frame}_r{i}{j}"), e);
                }
            }
        }
        out
    }

    pub(super) fn close_stage(&mut self) {
        if !self.current.is_empty() {
            self.stages.push(Stage {
                bindings: std::mem::take(&mut self.current),
            });
        }
    }
}

/// A spatial vector: angular part, then linear part.
#[derive(Clone, Copy, Debug)]
pub(super) struct Spatial {
    pub(super) ang: Vec3,
    pub(super) lin: Vec3,
}

impl Spatial {
    pub(super) fn zero(cx: &mut Ctx) -> Spatial {
        let z = cx.zero();
        Spatial {
            ang: [z; 3],
            lin: [z; 3],
        }
    }

    pub(super) fn add(&self, cx: &mut Ctx, o: &Spatial) -> Spatial {
        Spatial {
            ang: linalg::add3(cx, &self.ang, &o.ang),
            lin: linalg::add3(cx, &self.lin, &o.lin),
        }
    }

    pub(super) fn scale(&self, cx: &mut Ctx, k: Id) -> Spatial {
        Spatial {
            ang: linalg::scale3(cx, k, &self.ang),
            lin: linalg::scale3(cx, k, &self.lin),
        }
    }

    pub(super) fn dot(&self, cx: &mut Ctx, o: &Spatial) -> Id {
        let a = linalg::dot(cx, &self.ang, &o.ang);
        let b = linalg::dot(cx, &self.lin, &o.lin);
        cx.add(a, b)
    }

    pub(super) fn is_zero(&self, cx: &Ctx) -> bool {
        self.ang.iter().chain(&self.lin).all(|&x| cx.is_zero(x))
    }
}

/// A body of the pass: mass, centre of mass and inertia about it, in its frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Body {
    pub mass: Id,
    pub com: Vec3,
    pub inertia: Mat3,
}

/// The kinematic tree the pass runs over: the model's frames, then one
/// virtual frame per extra body (a soft segment's lumped mass, whose centre
/// `c(q)` moves in its frame `f`). A virtual frame is a child of `f` with
/// the local pose `(I, c(q))` and one prismatic-like column `dc/dq_k` per
/// coordinate it depends on (its `Sdot` from `d^2 c/dq dq`, as for any
/// `q`-dependent column), carrying the body at its origin; so Newton-Euler
/// accounts for the mass's own motion in `f`, Coriolis terms included.
/// Parents come before children.
pub(crate) struct Tree {
    pub local: Vec<Pose>,
    pub parent: Vec<Option<usize>>,
    pub motions: Vec<Vec<Motion>>,
    pub names: Vec<String>,
    pub body: Vec<Option<Body>>,
    /// The elementary factors of each local rotation (see
    /// [`Kinematics::factors`]; empty for virtual frames).
    pub factors: Vec<Vec<Pose>>,
}

impl Tree {
    pub(crate) fn new(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, extra: &ExtraDynamics) -> Tree {
        let model = low.model;
        let mut t = Tree {
            local: kin.local.clone(),
            parent: kin.parent.clone(),
            motions: kin.motions.clone(),
            names: low.frame_names(),
            factors: kin.factors.clone(),
            body: model
                .frames
                .iter()
                .map(|f| {
                    f.inertia.as_ref().map(|inertia| {
                        let z = cx.zero();
                        let mut ic = [[z; 3]; 3];
                        for (r, row) in ic.iter_mut().enumerate() {
                            for (c, e) in row.iter_mut().enumerate() {
                                *e = low.expr(cx, &inertia.inertia[r][c]);
                            }
                        }
                        Body {
                            mass: low.expr(cx, &inertia.mass),
                            com: low.vec3(cx, &inertia.com),
                            inertia: ic,
                        }
                    })
                })
                .collect(),
        };
        let mut count = vec![0usize; model.frames.len() + 1];
        for b in &extra.bodies {
            let local = Pose {
                r: linalg::identity(cx),
                p: b.com,
            };
            let ref_world = match b.frame {
                Some(f) => kin.world[f],
                None => Pose::identity(cx),
            };
            let motions = low
                .q
                .iter()
                .enumerate()
                .filter_map(|(k, &s)| {
                    let axis = b.com.map(|x| cx.diff(x, s));
                    (!axis.iter().all(|&x| cx.is_zero(x))).then_some(Motion {
                        coord: k,
                        revolute: false,
                        axis,
                        ref_world,
                        ref_to_frame: local,
                    })
                })
                .collect();
            let slot = b.frame.unwrap_or(model.frames.len());
            count[slot] += 1;
            let owner = b.frame.map_or("base", |f| t.names[f].as_str());
            // a name no frame (or earlier virtual frame) has: `<owner>_m<k>`,
            // else with more `m`s (a user frame may be called `p_m1`)
            let mut name = format!("{owner}_m{}", count[slot]);
            while t.names.contains(&name) {
                name = format!("{owner}_m{name}");
            }
            t.names.push(name);
            t.local.push(local);
            t.parent.push(b.frame);
            t.motions.push(motions);
            t.factors.push(Vec::new());
            t.body.push(Some(Body {
                mass: b.mass,
                com: [cx.zero(); 3],
                inertia: b.inertia,
            }));
        }
        t
    }

    pub(super) fn len(&self) -> usize {
        self.local.len()
    }

    /// The same tree with every standard-DH body expressed in its joint's
    /// reference frame (the parent after `Rz(theta) Tz(d)`, whose `z` is
    /// the joint axis) instead of the DH frame `Rx(alpha) Tx(a)` further:
    /// the modified-DH frames of the same chain (Craig 1986; Khalil and
    /// Kleinfinger 1986). The joint's motion is then about the frame's own
    /// `z` at its origin, the local poses are `(Rx(alpha_p), a_p x)
    /// (Rz(theta), d z)` with constant offsets, and the bodies move by the
    /// constant transform. `None` when no frame changes or the tree has
    /// virtual frames.
    pub(super) fn in_joint_frames(&self, cx: &mut Ctx, low: &Lowering) -> Option<Tree> {
        if self.factors.len() != self.len() || self.len() != low.model.frames.len() {
            return None;
        }
        let nf = self.len();
        let constant = |cx: &mut Ctx, p: &Pose| {
            let xs: Vec<Id> = p.r.iter().flatten().chain(p.p.iter()).copied().collect();
            low.q.iter().all(|&s| {
                xs.iter().all(|&x| {
                    let d = cx.diff(x, s);
                    cx.is_zero(d)
                })
            })
        };
        // `T_f`: the DH frame seen from the reference frame, where it moves
        let shift: Vec<Option<Pose>> = (0..nf)
            .map(|f| {
                let fac = &self.factors[f];
                let mo = &self.motions[f];
                let standard = fac.len() == 2
                    && !mo.is_empty()
                    && mo.iter().all(|m| m.ref_to_frame == fac[1])
                    && constant(cx, &fac[1]);
                standard.then(|| fac[1])
            })
            .collect();
        if shift.iter().all(Option::is_none) || self.body.len() != nf {
            return None;
        }
        let mut t = Tree {
            local: self.local.clone(),
            parent: self.parent.clone(),
            motions: self.motions.clone(),
            names: self.names.clone(),
            body: self.body.clone(),
            factors: self.factors.clone(),
        };
        for f in 0..nf {
            let before = self.parent[f].and_then(|p| shift[p]);
            // a motion given in the parent's coordinates would need them rotated too
            let ident = Pose::identity(cx);
            if before.is_some() && shift[f].is_none() && self.motions[f].iter().any(|m| m.ref_to_frame != ident) {
                return None;
            }
            // `local' = T_p local T_f^-1`: `T_f^-1` takes off the second factor
            let mut fac: Vec<Pose> = match shift[f] {
                Some(_) => vec![self.factors[f][0]],
                None => self.factors[f].clone(),
            };
            let core = match shift[f] {
                Some(_) => self.factors[f][0],
                None => self.local[f],
            };
            t.local[f] = match before {
                Some(tp) => {
                    if !fac.is_empty() {
                        fac.insert(0, tp);
                    }
                    tp.compose(cx, &core)
                }
                None => core,
            };
            t.factors[f] = if fac.len() >= 2 { fac } else { Vec::new() };
            if let Some(tf) = shift[f] {
                let ident = Pose::identity(cx);
                for m in &mut t.motions[f] {
                    m.ref_to_frame = ident;
                }
                if let Some(b) = &self.body[f] {
                    let com = tf.point(cx, &b.com);
                    let ri = linalg::mat_mul(cx, &tf.r, &b.inertia);
                    let rt = linalg::transpose(&tf.r);
                    t.body[f] = Some(Body {
                        mass: b.mass,
                        com,
                        inertia: linalg::mat_mul(cx, &ri, &rt),
                    });
                }
            }
        }
        Some(t)
    }
}

/// One joint motion column of a frame, in the frame's coordinates.
pub(super) struct Column {
    pub(super) coord: usize,
    pub(super) s: Spatial,
    /// `sum_k dS/dq_k qd_k` (zero unless the column depends on `q`).
    pub(super) sdot: Spatial,
}

pub(super) fn columns(cx: &mut Ctx, low: &Lowering, tree: &Tree, f: usize, qd: &[Id]) -> Vec<Column> {
    let z = cx.zero();
    let mut out = Vec::new();
    for mo in &tree.motions[f] {
        let r = &mo.ref_to_frame;
        let s = if mo.revolute {
            let lin = linalg::cross(cx, &mo.axis, &r.p);
            Spatial {
                ang: linalg::mat_t_vec(cx, &r.r, &mo.axis),
                lin: linalg::mat_t_vec(cx, &r.r, &lin),
            }
        } else {
            Spatial {
                ang: [z; 3],
                lin: linalg::mat_t_vec(cx, &r.r, &mo.axis),
            }
        };
        let mut sdot = Spatial::zero(cx);
        for (k, &sym) in low.q.iter().enumerate() {
            let ds = Spatial {
                ang: s.ang.map(|x| cx.diff(x, sym)),
                lin: s.lin.map(|x| cx.diff(x, sym)),
            };
            if !ds.is_zero(cx) {
                let t = ds.scale(cx, qd[k]);
                sdot = sdot.add(cx, &t);
            }
        }
        out.push(Column {
            coord: mo.coord,
            s,
            sdot,
        });
    }
    out
}
