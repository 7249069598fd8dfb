//! Inverse dynamics by a symbolic recursive Newton-Euler pass (the method of
//! the specialised generators OpenSYMORO and ROBOTRAN), run once over the
//! expression DAG instead of numbers.
//!
//! Everything is in body coordinates, with spatial vectors at each frame's
//! origin (Featherstone's conventions): velocity `V = (w, v)`, acceleration
//! `A = (dw, dv)` (spatial, not classical), force `F = (n, f)` (moment about
//! the origin, force). For frame `i` with parent `p` and local pose
//! `(R, r)` of `i` in `p`:
//!
//! - `V_i = X V_p + S qd`, `A_i = X A_p + S qdd + Sdot qd + V_i x (S qd)`,
//!   with `X (w, v) = (R^T w, R^T (v + w x r))` and `S` the joint motion
//!   columns of the frame in its own coordinates;
//! - `F_i = I_i A_i + V_i x* (I_i V_i)` with the spatial inertia at the
//!   origin, `I (w, v) = (I_c w + c x h, h)`, `h = m (v + w x c)`;
//! - backward: `F_p += X^* F_i` with `X^* (n, f) = (R n + r x R f, R f)`,
//!   and `tau_k += S_k . F_i`.
//!
//! Gravity enters as a base acceleration `A_0 = (0, -g)`. Couplings are in
//! the motions already (a coupled joint's column is scaled by its rate), so
//! the result is `E^T tau` in the independent coordinates. Rotor inertia and
//! friction are added by the caller. Bodies whose centre of mass moves in
//! their frame (soft segments' lumped masses) ride on virtual frames; see
//! [`Tree`].

use super::dynamics::ExtraDynamics;
use super::kinematics::{Kinematics, Motion};
use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use crate::emit::kernel::Stage;
use crate::sym::{Ctx, Id, Node};

/// Binds every non-trivial intermediate vector of the pass to a named
/// symbol, one stage per frame and direction, as a numeric Newton-Euler
/// code would hold them in variables: this keeps each quantity one
/// expression deep instead of re-expanding the whole chain into every
/// later one (which flattening sums would otherwise do).
struct Binder {
    prefix: String,
    stages: Vec<Stage>,
    current: Vec<(crate::sym::SymId, Id)>,
}

/// Bind `e` to a new symbol `name` (pushed onto `bindings`) and return the
/// symbol, unless `e` is a number or a symbol already.
pub fn bind_named(cx: &mut Ctx, bindings: &mut Vec<(crate::sym::SymId, Id)>, name: &str, e: Id) -> Id {
    if matches!(cx.node(e), Node::Num(_) | Node::Sym(_)) {
        return e;
    }
    let s = cx.symbol(name);
    bindings.push((s, e));
    cx.sym_expr(s)
}

impl Binder {
    fn bind(&mut self, cx: &mut Ctx, name: &str, e: Id) -> Id {
        let name = format!("{}{name}", self.prefix);
        bind_named(cx, &mut self.current, &name, e)
    }

    fn bind_spatial(&mut self, cx: &mut Ctx, name: &str, v: &Spatial, ang: &str, lin: &str) -> Spatial {
        let mut out = *v;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            out.ang[i] = self.bind(cx, &format!("{name}_{ang}{axis}"), v.ang[i]);
        }
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            out.lin[i] = self.bind(cx, &format!("{name}_{lin}{axis}"), v.lin[i]);
        }
        out
    }

    fn close_stage(&mut self) {
        if !self.current.is_empty() {
            self.stages.push(Stage {
                bindings: std::mem::take(&mut self.current),
            });
        }
    }
}

/// A staged Newton-Euler result: the stages binding the per-frame
/// quantities, and the joint forces in terms of them.
#[derive(Clone, Debug)]
pub struct Staged {
    pub stages: Vec<Stage>,
    pub tau: Vec<Id>,
}

/// A spatial vector: angular part, then linear part.
#[derive(Clone, Copy, Debug)]
struct Spatial {
    ang: Vec3,
    lin: Vec3,
}

impl Spatial {
    fn zero(cx: &mut Ctx) -> Spatial {
        let z = cx.zero();
        Spatial {
            ang: [z; 3],
            lin: [z; 3],
        }
    }

    fn add(&self, cx: &mut Ctx, o: &Spatial) -> Spatial {
        Spatial {
            ang: linalg::add3(cx, &self.ang, &o.ang),
            lin: linalg::add3(cx, &self.lin, &o.lin),
        }
    }

    fn scale(&self, cx: &mut Ctx, k: Id) -> Spatial {
        Spatial {
            ang: linalg::scale3(cx, k, &self.ang),
            lin: linalg::scale3(cx, k, &self.lin),
        }
    }

    fn dot(&self, cx: &mut Ctx, o: &Spatial) -> Id {
        let a = linalg::dot(cx, &self.ang, &o.ang);
        let b = linalg::dot(cx, &self.lin, &o.lin);
        cx.add(a, b)
    }

    /// Motion cross product `self x m`.
    fn cross_motion(&self, cx: &mut Ctx, m: &Spatial) -> Spatial {
        let ang = linalg::cross(cx, &self.ang, &m.ang);
        let a = linalg::cross(cx, &self.ang, &m.lin);
        let b = linalg::cross(cx, &self.lin, &m.ang);
        Spatial {
            ang,
            lin: linalg::add3(cx, &a, &b),
        }
    }

    /// Force cross product `self x* f`.
    fn cross_force(&self, cx: &mut Ctx, f: &Spatial) -> Spatial {
        let a = linalg::cross(cx, &self.ang, &f.ang);
        let b = linalg::cross(cx, &self.lin, &f.lin);
        Spatial {
            ang: linalg::add3(cx, &a, &b),
            lin: linalg::cross(cx, &self.ang, &f.lin),
        }
    }

    fn is_zero(&self, cx: &Ctx) -> bool {
        self.ang.iter().chain(&self.lin).all(|&x| cx.is_zero(x))
    }
}

/// A body of the pass: mass, centre of mass and inertia about it, in its frame.
#[derive(Clone, Copy, Debug)]
pub struct Body {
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
pub struct Tree {
    pub local: Vec<Pose>,
    pub parent: Vec<Option<usize>>,
    pub motions: Vec<Vec<Motion>>,
    pub names: Vec<String>,
    pub body: Vec<Option<Body>>,
}

impl Tree {
    pub fn new(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, extra: &ExtraDynamics) -> Tree {
        let model = low.model;
        let mut t = Tree {
            local: kin.local.clone(),
            parent: kin.parent.clone(),
            motions: kin.motions.clone(),
            names: low.frame_names(),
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
            t.body.push(Some(Body {
                mass: b.mass,
                com: [cx.zero(); 3],
                inertia: b.inertia,
            }));
        }
        t
    }

    fn len(&self) -> usize {
        self.local.len()
    }
}

/// One joint motion column of a frame, in the frame's coordinates.
struct Column {
    coord: usize,
    s: Spatial,
    /// `sum_k dS/dq_k qd_k` (zero unless the column depends on `q`).
    sdot: Spatial,
}

fn columns(cx: &mut Ctx, low: &Lowering, tree: &Tree, f: usize, qd: &[Id]) -> Vec<Column> {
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

/// The rigid-body part of the joint forces, `D qdd + C qd (+ G)`, for
/// symbolic `qd`, `qdd` (pass zeros to drop terms: `qdd = 0` and no gravity
/// give `C qd`). `prefix` names the bound intermediates (`<prefix><frame>_w`
/// and so on); passes with different inputs need different prefixes.
pub fn inverse_dynamics(
    cx: &mut Ctx,
    low: &Lowering,
    tree: &Tree,
    qd: &[Id],
    qdd: &[Id],
    with_gravity: bool,
    prefix: &str,
) -> Staged {
    let mut bx = Binder {
        prefix: prefix.to_string(),
        stages: Vec::new(),
        current: Vec::new(),
    };
    let names = &tree.names;
    let model = low.model;
    let nf = tree.len();
    let n = low.n();
    let zero_s = Spatial::zero(cx);
    let g = low.vec3(cx, &model.gravity);
    let base_acc = if with_gravity {
        Spatial {
            ang: zero_s.ang,
            lin: [cx.neg(g[0]), cx.neg(g[1]), cx.neg(g[2])],
        }
    } else {
        zero_s
    };
    // which frames carry mass themselves or below them
    let mut loaded = vec![false; nf];
    for f in (0..nf).rev() {
        if tree.body[f].is_some() {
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
    let locals: &[Pose] = &tree.local;
    let mut vel = vec![zero_s; nf];
    let mut acc = vec![zero_s; nf];
    for f in 0..nf {
        let c = &cols[f];
        if loaded[f] {
            let (vp, ap) = match tree.parent[f] {
                Some(p) => (vel[p], acc[p]),
                None => (zero_s, base_acc),
            };
            let x = &locals[f];
            let xform = |cx: &mut Ctx, m: &Spatial| -> Spatial {
                let wr = linalg::cross(cx, &m.ang, &x.p);
                let l = linalg::add3(cx, &m.lin, &wr);
                Spatial {
                    ang: linalg::mat_t_vec(cx, &x.r, &m.ang),
                    lin: linalg::mat_t_vec(cx, &x.r, &l),
                }
            };
            let mut v = xform(cx, &vp);
            let mut a = xform(cx, &ap);
            let mut vj = zero_s;
            for col in c {
                let t = col.s.scale(cx, qd[col.coord]);
                vj = vj.add(cx, &t);
                let t = col.s.scale(cx, qdd[col.coord]);
                a = a.add(cx, &t);
                let t = col.sdot.scale(cx, qd[col.coord]);
                a = a.add(cx, &t);
            }
            v = v.add(cx, &vj);
            let v = bx.bind_spatial(cx, &names[f], &v, "w", "v");
            // bindings of one stage may not refer to each other
            bx.close_stage();
            let vxj = v.cross_motion(cx, &vj);
            a = a.add(cx, &vxj);
            let a = bx.bind_spatial(cx, &names[f], &a, "dw", "dv");
            bx.close_stage();
            vel[f] = v;
            acc[f] = a;
        }
    }
    // forces, leaves first (children come after parents in frame order)
    let mut force = vec![zero_s; nf];
    let mut tau = vec![cx.zero(); n];
    for f in (0..nf).rev() {
        if !loaded[f] {
            continue;
        }
        if let Some(body) = &tree.body[f] {
            let (m, c, ic) = (body.mass, body.com, body.inertia);
            let apply = |cx: &mut Ctx, mo: &Spatial| -> Spatial {
                let wc = linalg::cross(cx, &mo.ang, &c);
                let vc = linalg::add3(cx, &mo.lin, &wc);
                let h = linalg::scale3(cx, m, &vc);
                let iw = linalg::mat_vec(cx, &ic, &mo.ang);
                let ch = linalg::cross(cx, &c, &h);
                Spatial {
                    ang: linalg::add3(cx, &iw, &ch),
                    lin: h,
                }
            };
            let ia = apply(cx, &acc[f]);
            let iv = apply(cx, &vel[f]);
            let bias = vel[f].cross_force(cx, &iv);
            let own = ia.add(cx, &bias);
            force[f] = force[f].add(cx, &own);
        }
        let ff = bx.bind_spatial(cx, &names[f], &force[f], "n", "f");
        bx.close_stage();
        for col in &cols[f] {
            let t = col.s.dot(cx, &ff);
            tau[col.coord] = cx.add(tau[col.coord], t);
        }
        if let Some(p) = tree.parent[f] {
            let x = &locals[f];
            let rf = linalg::mat_vec(cx, &x.r, &ff.lin);
            let rn = linalg::mat_vec(cx, &x.r, &ff.ang);
            let prf = linalg::cross(cx, &x.p, &rf);
            let up = Spatial {
                ang: linalg::add3(cx, &rn, &prf),
                lin: rf,
            };
            force[p] = force[p].add(cx, &up);
        }
    }
    bx.close_stage();
    Staged { stages: bx.stages, tau }
}

/// The mass matrix by Newton-Euler passes with `qd = 0`, no gravity and
/// `qdd = e_j` (column `j`; accelerations vanish, and fold away, inboard of
/// joint `j`). Only the upper triangle is read off each pass; `rotor` is
/// added on the diagonal. Row-major `n x n`, mirrored.
pub fn mass_matrix(cx: &mut Ctx, low: &Lowering, tree: &Tree, rotor: &[Id]) -> Staged {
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
                cx.add(col.tau[i], rotor[i])
            } else {
                col.tau[i]
            };
            d[i * n + j] = v;
            d[j * n + i] = v;
        }
    }
    Staged { stages, tau: d }
}

/// The mass matrix by the composite-rigid-body algorithm (Walker & Orin;
/// Featherstone's CRBA), staged like the Newton-Euler pass.
///
/// Spatial inertias are held as `(m, h, I_o)`: mass, first moment `h = m c`
/// and rotational inertia about the frame origin
/// `I_o = I_c + m (|c|^2 1 - c c^T)`, in frame coordinates. A child's
/// composite inertia moves into its parent (child pose `(R, r)`) as
/// `h' = R h + m r`,
/// `I_o' = R I_o R^T + (2 r.(R h) + m |r|^2) 1 - ((R h) r^T + r (R h)^T + m r r^T)`,
/// each bound once per frame. For each column `S` of frame `i` the force
/// `F = I^c_i S` (`n = I_o w + h x v`, `f = m v - h x w`) gives `D` entries
/// `S_b . F` with the columns of frame `i`, and then, carried to the root by
/// `X^* (n, f) = (R n + r x R f, R f)`, with the columns of every ancestor.
pub fn crba(cx: &mut Ctx, low: &Lowering, tree: &Tree, rotor: &[Id]) -> Staged {
    let n = low.n();
    let nf = tree.len();
    let mut bx = Binder {
        prefix: "cr_".into(),
        stages: Vec::new(),
        current: Vec::new(),
    };
    let zeros = vec![cx.zero(); n];
    let z = cx.zero();
    // composite inertias, leaves first
    let mut comp: Vec<Option<(Id, Vec3, Mat3)>> = vec![None; nf];
    for f in (0..nf).rev() {
        if let Some(b) = &tree.body[f] {
            let cc = linalg::dot(cx, &b.com, &b.com);
            let mcc = cx.mul(b.mass, cc);
            let h = linalg::scale3(cx, b.mass, &b.com);
            let mut io = b.inertia;
            for r in 0..3 {
                for c in 0..3 {
                    let outer = cx.mul(h[r], b.com[c]);
                    let diag = if r == c { mcc } else { z };
                    let t = cx.sub(diag, outer);
                    io[r][c] = cx.add(io[r][c], t);
                }
            }
            comp[f] = Some(add_inertia(cx, comp[f], (b.mass, h, io)));
        }
        let Some((m, h, io)) = comp[f] else { continue };
        // bind this frame's composite inertia (upper triangle of I_o)
        let name = &tree.names[f];
        let m = bx.bind(cx, &format!("{name}_m"), m);
        let mut hb = h;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            hb[i] = bx.bind(cx, &format!("{name}_h{axis}"), h[i]);
        }
        let mut ib = io;
        let ax = ["x", "y", "z"];
        for r in 0..3 {
            for c in r..3 {
                let v = bx.bind(cx, &format!("{name}_i{}{}", ax[r], ax[c]), io[r][c]);
                ib[r][c] = v;
                ib[c][r] = v;
            }
        }
        bx.close_stage();
        comp[f] = Some((m, hb, ib));
        if let Some(p) = tree.parent[f] {
            let x = &tree.local[f];
            let rh = linalg::mat_vec(cx, &x.r, &hb);
            let mr = linalg::scale3(cx, m, &x.p);
            let h_up = linalg::add3(cx, &rh, &mr);
            let rt = linalg::transpose(&x.r);
            let ri = linalg::mat_mul(cx, &x.r, &ib);
            let rir = linalg::mat_mul(cx, &ri, &rt);
            let rrh = linalg::dot(cx, &x.p, &rh);
            let two = cx.int(2);
            let t1 = cx.mul(two, rrh);
            let rr = linalg::dot(cx, &x.p, &x.p);
            let mrr = cx.mul(m, rr);
            let diag = cx.add(t1, mrr);
            let mut i_up = rir;
            for r in 0..3 {
                for c in 0..3 {
                    let a = cx.mul(rh[r], x.p[c]);
                    let b2 = cx.mul(x.p[r], rh[c]);
                    let mp = cx.mul(mr[r], x.p[c]);
                    let off = cx.sum(&[a, b2, mp]);
                    let d = if r == c { diag } else { z };
                    let t = cx.sub(d, off);
                    i_up[r][c] = cx.add(i_up[r][c], t);
                }
            }
            comp[p] = Some(add_inertia(cx, comp[p], (m, h_up, i_up)));
        }
    }
    let cols: Vec<Vec<Column>> = (0..nf)
        .map(|f| {
            if comp[f].is_some() {
                columns(cx, low, tree, f, &zeros)
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut d = vec![vec![Vec::<Id>::new(); n]; n];
    for f in 0..nf {
        let Some((m, h, io)) = comp[f] else { continue };
        for (ci, col) in cols[f].iter().enumerate() {
            // F = I^c S
            let iw = linalg::mat_vec(cx, &io, &col.s.ang);
            let hv = linalg::cross(cx, &h, &col.s.lin);
            let mv = linalg::scale3(cx, m, &col.s.lin);
            let hw = linalg::cross(cx, &h, &col.s.ang);
            let mut force = Spatial {
                ang: linalg::add3(cx, &iw, &hv),
                lin: linalg::sub3(cx, &mv, &hw),
            };
            if force.is_zero(cx) {
                continue;
            }
            let tag = format!("{}_{ci}", tree.names[f]);
            force = bx.bind_spatial(cx, &tag, &force, "n", "f");
            bx.close_stage();
            for other in &cols[f] {
                let v = other.s.dot(cx, &force);
                d[col.coord][other.coord].push(v);
            }
            let mut at = f;
            while let Some(p) = tree.parent[at] {
                let x = &tree.local[at];
                let rf = linalg::mat_vec(cx, &x.r, &force.lin);
                let rn = linalg::mat_vec(cx, &x.r, &force.ang);
                let prf = linalg::cross(cx, &x.p, &rf);
                let up = Spatial {
                    ang: linalg::add3(cx, &rn, &prf),
                    lin: rf,
                };
                at = p;
                if cols[p].is_empty() && tree.parent[p].is_none() {
                    break;
                }
                force = bx.bind_spatial(cx, &format!("{tag}_{}", tree.names[p]), &up, "n", "f");
                bx.close_stage();
                for other in &cols[p] {
                    let v = other.s.dot(cx, &force);
                    d[col.coord][other.coord].push(v);
                    d[other.coord][col.coord].push(v);
                }
            }
        }
    }
    bx.close_stage();
    let mut out = vec![cx.zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let mut v = cx.sum(&d[i][j]);
            if i == j {
                v = cx.add(v, rotor[i]);
            }
            out[i * n + j] = v;
            out[j * n + i] = v;
        }
    }
    Staged {
        stages: bx.stages,
        tau: out,
    }
}

/// `(m, h, I_o)` of two bodies in one frame: the sum of each part.
fn add_inertia(cx: &mut Ctx, acc: Option<(Id, Vec3, Mat3)>, b: (Id, Vec3, Mat3)) -> (Id, Vec3, Mat3) {
    let Some((m0, h0, i0)) = acc else { return b };
    let mut ii = i0;
    for (r, row) in ii.iter_mut().enumerate() {
        for (c, e) in row.iter_mut().enumerate() {
            *e = cx.add(i0[r][c], b.2[r][c]);
        }
    }
    (cx.add(m0, b.0), linalg::add3(cx, &h0, &b.1), ii)
}

/// The gravity vector `G(q)` by one Newton-Euler pass with `qd = qdd = 0`.
pub fn gravity(cx: &mut Ctx, low: &Lowering, tree: &Tree) -> Staged {
    let zeros = vec![cx.zero(); low.n()];
    inverse_dynamics(cx, low, tree, &zeros, &zeros, true, "g_")
}

/// Forward-mode derivative of a staged computation along a direction in
/// the input symbols (`seeds`: symbol and its tangent), through the bound
/// intermediates by the chain rule. Returns only the tangent stages (to be
/// placed after the stages of `base`) and the tangents of `base.tau`;
/// tangent intermediates are named `<prefix><name>`.
pub fn jvp(cx: &mut Ctx, base: &Staged, seeds: &[(crate::sym::SymId, Id)], prefix: &str) -> Staged {
    let mut tangent: std::collections::HashMap<crate::sym::SymId, Id> = std::collections::HashMap::new();
    let derive = |cx: &mut Ctx, tangent: &std::collections::HashMap<crate::sym::SymId, Id>, e: Id| -> Id {
        let mut terms = Vec::new();
        for &(s, t) in seeds {
            let d = cx.diff(e, s);
            if !cx.is_zero(d) {
                terms.push(cx.mul(d, t));
            }
        }
        for s in cx.free_symbols(&[e]) {
            if let Some(&t) = tangent.get(&s) {
                if !cx.is_zero(t) {
                    let d = cx.diff(e, s);
                    terms.push(cx.mul(d, t));
                }
            }
        }
        cx.sum(&terms)
    };
    let mut stages = Vec::new();
    for st in &base.stages {
        let mut bindings = Vec::new();
        for &(s, e) in &st.bindings {
            let de = derive(cx, &tangent, e);
            let name = format!("{prefix}{}", cx.sym_name(s));
            let de = bind_named(cx, &mut bindings, &name, de);
            tangent.insert(s, de);
        }
        if !bindings.is_empty() {
            stages.push(Stage { bindings });
        }
    }
    let tau = base.tau.iter().map(|&e| derive(cx, &tangent, e)).collect();
    Staged { stages, tau }
}

/// Generalized momentum `p = D qd` (rigid bodies, no rotor) by one pass
/// with zero velocity and `qdd := qd`.
pub fn momentum(cx: &mut Ctx, low: &Lowering, tree: &Tree) -> Staged {
    let zeros = vec![cx.zero(); low.n()];
    let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
    inverse_dynamics(cx, low, tree, &zeros, &qd, false, "p_")
}
