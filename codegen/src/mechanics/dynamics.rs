//! Rigid-body dynamics by the Euler-Lagrange equations
//! `D(q) qdd + C(q, qd) qd + G(q) = tau`.
//!
//! - Mass matrix `D = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b`, with the
//!   COM Jacobians of each body expressed in the body's own frame (so that
//!   `R I R^T` never appears and every column involves only the joints
//!   between the moving axis and the body, which keeps entries compact).
//!   Couplings are already substituted, so this is `E^T D E` in the
//!   independent coordinates. Reflected rotor inertia adds to the diagonal.
//! - Christoffel symbols `c_ijk = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k)`,
//!   Coriolis matrix `C_kj = sum_i c_ijk qd_i` (so `Ddot - 2C` is skew), and
//!   the vector `C qd = Ddot qd - 1/2 [qd^T (dD/dq_k) qd]_k`.
//! - Gravity `G = dV/dq` with `V = -sum_b m_b g . p_cb` (g the gravity
//!   acceleration vector of the model, e.g. `[0, 0, -9.81]`).
//! - Inverse dynamics `tau = D qdd + C qd + G + viscous qd`.
//! - Forward dynamics by an unrolled `L D L^T` factorisation of `D` in a
//!   second stage over opaque symbols for the entries of `D` (no pivoting,
//!   no general inverse).

use super::kinematics::Kinematics;
use super::linalg::{self, Pose, Vec3};
use super::lower::Lowering;
use crate::derive::ArgSet;
use crate::emit::kernel::{Arg, Kernel, Shape, Stage};
use crate::sym::{Ctx, Id, SymId};

pub struct Dynamics {
    pub n: usize,
    /// Mass matrix, full n x n (symmetric: `d[i][j] == d[j][i]` as handles).
    pub d: Vec<Vec<Id>>,
    pub gravity: Vec<Id>,
    pub potential: Id,
    /// Viscous friction coefficient per coordinate.
    pub viscous: Vec<Id>,
}

impl Dynamics {
    pub fn derive(cx: &mut Ctx, low: &Lowering, kin: &Kinematics) -> Dynamics {
        let model = low.model;
        let n = low.n();
        let z = cx.zero();
        let mut d = vec![vec![z; n]; n];
        let mut potential_terms = Vec::new();
        let g = low.vec3(cx, &model.gravity);
        for (b, frame) in model.frames.iter().enumerate() {
            let Some(inertia) = &frame.inertia else { continue };
            let m = low.expr(cx, &inertia.mass);
            let c = low.vec3(cx, &inertia.com);
            let mut ii = [[z; 3]; 3];
            for r in 0..3 {
                for s in 0..3 {
                    ii[r][s] = low.expr(cx, &inertia.inertia[r][s]);
                }
            }
            // relative transforms ^kT_b for every frame k on the path
            let path = kin.path(b);
            let mut rel: Vec<(usize, Pose)> = Vec::with_capacity(path.len());
            let mut cur = Pose::identity(cx);
            for &k in path.iter().rev() {
                rel.push((k, cur));
                cur = kin.local[k].compose(cx, &cur);
            }
            let mut jv: Vec<Vec3> = vec![[z; 3]; n];
            let mut jw: Vec<Vec3> = vec![[z; 3]; n];
            for (k, k_to_b) in &rel {
                for mo in &kin.motions[*k] {
                    let r_to_b = mo.ref_to_frame.compose(cx, k_to_b);
                    let (v, w) = if mo.revolute {
                        let pc = r_to_b.point(cx, &c);
                        let ax_pc = linalg::cross(cx, &mo.axis, &pc);
                        (
                            linalg::mat_t_vec(cx, &r_to_b.r, &ax_pc),
                            linalg::mat_t_vec(cx, &r_to_b.r, &mo.axis),
                        )
                    } else {
                        (linalg::mat_t_vec(cx, &r_to_b.r, &mo.axis), [z; 3])
                    };
                    jv[mo.coord] = linalg::add3(cx, &jv[mo.coord], &v);
                    jw[mo.coord] = linalg::add3(cx, &jw[mo.coord], &w);
                }
            }
            let iw: Vec<Vec3> = jw.iter().map(|w| linalg::mat_vec(cx, &ii, w)).collect();
            for i in 0..n {
                for j in i..n {
                    let vv = linalg::dot(cx, &jv[i], &jv[j]);
                    let lin = cx.mul_expand(m, vv);
                    let ang = linalg::dot(cx, &jw[i], &iw[j]);
                    let e = cx.sum(&[d[i][j], lin, ang]);
                    d[i][j] = e;
                }
            }
            // potential energy: -m g . p_c (world)
            let pc_world = kin.world[b].point(cx, &c);
            let gp = linalg::dot(cx, &g, &pc_world);
            let t = cx.mul_expand(m, gp);
            potential_terms.push(cx.neg(t));
        }
        let ind = model.independent_joints();
        let mut viscous = Vec::with_capacity(n);
        for (k, j) in ind.iter().enumerate() {
            let joint = &model.joints[j.0];
            if let Some(r) = &joint.rotor_inertia {
                let r = low.expr(cx, r);
                d[k][k] = cx.add(d[k][k], r);
            }
            viscous.push(match &joint.viscous {
                Some(v) => low.expr(cx, v),
                None => cx.zero(),
            });
        }
        for i in 0..n {
            for j in 0..i {
                d[i][j] = d[j][i];
            }
        }
        let potential = cx.sum(&potential_terms);
        let gravity = low.q.iter().map(|&s| cx.diff(potential, s)).collect();
        Dynamics {
            n,
            d,
            gravity,
            potential,
            viscous,
        }
    }

    /// dD/dq_k for every k.
    fn d_partials(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Vec<Id>>> {
        let n = self.n;
        (0..n)
            .map(|k| {
                let s = low.q[k];
                let mut m = vec![vec![cx.zero(); n]; n];
                for i in 0..n {
                    for j in i..n {
                        m[i][j] = cx.diff(self.d[i][j], s);
                        m[j][i] = m[i][j];
                    }
                }
                m
            })
            .collect()
    }

    /// Christoffel symbols `c[i][j][k]`.
    pub fn christoffel(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Vec<Id>>> {
        let n = self.n;
        let dd = self.d_partials(cx, low);
        let half = cx.rat(1, 2);
        let mut c = vec![vec![vec![cx.zero(); n]; n]; n];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let a = cx.add(dd[i][k][j], dd[j][k][i]);
                    let s = cx.sub(a, dd[k][i][j]);
                    c[i][j][k] = cx.mul(half, s);
                }
            }
        }
        c
    }

    /// Coriolis matrix `C[k][j] = sum_i c_ijk qd_i`.
    pub fn coriolis_matrix(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Id>> {
        let n = self.n;
        let ch = self.christoffel(cx, low);
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        (0..n)
            .map(|k| {
                (0..n)
                    .map(|j| {
                        let t: Vec<Id> = (0..n).map(|i| cx.mul(ch[i][j][k], qd[i])).collect();
                        cx.sum(&t)
                    })
                    .collect()
            })
            .collect()
    }

    /// `C(q, qd) qd = Ddot qd - 1/2 [qd^T (dD/dq_k) qd]_k`, without forming C.
    pub fn coriolis_vector(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Id> {
        let n = self.n;
        let dd = self.d_partials(cx, low);
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        // Ddot = sum_i dD/dq_i qd_i
        let mut ddot = vec![vec![cx.zero(); n]; n];
        for r in 0..n {
            for s in r..n {
                let t: Vec<Id> = (0..n).map(|i| cx.mul(dd[i][r][s], qd[i])).collect();
                ddot[r][s] = cx.sum(&t);
                ddot[s][r] = ddot[r][s];
            }
        }
        let half = cx.rat(-1, 2);
        (0..n)
            .map(|k| {
                let mut terms = Vec::new();
                for j in 0..n {
                    terms.push(cx.mul(ddot[k][j], qd[j]));
                }
                // quadratic form qd^T (dD/dq_k) qd using symmetry
                let mut quad = Vec::new();
                for i in 0..n {
                    quad.push(cx.product(&[dd[k][i][i], qd[i], qd[i]]));
                    for j in i + 1..n {
                        let two = cx.int(2);
                        quad.push(cx.product(&[two, dd[k][i][j], qd[i], qd[j]]));
                    }
                }
                let q = cx.sum(&quad);
                terms.push(cx.mul(half, q));
                cx.sum(&terms)
            })
            .collect()
    }

    pub fn kinetic_energy(&self, cx: &mut Ctx, low: &Lowering) -> Id {
        let n = self.n;
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let mut terms = Vec::new();
        let half = cx.rat(1, 2);
        for i in 0..n {
            terms.push(cx.product(&[half, self.d[i][i], qd[i], qd[i]]));
            for j in i + 1..n {
                terms.push(cx.product(&[self.d[i][j], qd[i], qd[j]]));
            }
        }
        cx.sum(&terms)
    }

    /// `D qdd + C qd + G + viscous qd`.
    pub fn inverse_dynamics(&self, cx: &mut Ctx, low: &Lowering, cqd: &[Id]) -> Vec<Id> {
        let n = self.n;
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        (0..n)
            .map(|i| {
                let mut t: Vec<Id> = (0..n).map(|j| cx.mul(self.d[i][j], qdd[j])).collect();
                t.push(cqd[i]);
                t.push(self.gravity[i]);
                t.push(cx.mul(self.viscous[i], qd[i]));
                cx.sum(&t)
            })
            .collect()
    }

    /// Forward dynamics as a staged kernel body: the first stage binds the
    /// upper triangle of D and `b = tau - C qd - G - viscous qd` to symbols;
    /// every quantity of the `L D L^T` solve is then one small stage of its
    /// own over those symbols (so nothing is re-expanded), with one
    /// reciprocal per pivot.
    pub fn forward_dynamics(&self, cx: &mut Ctx, low: &Lowering, cqd: &[Id], tau: &[SymId]) -> (Vec<Stage>, Vec<Id>) {
        let n = self.n;
        let mut stages = Vec::new();
        let mut first = Vec::new();
        let mut dsym = vec![vec![cx.zero(); n]; n];
        for i in 0..n {
            for j in i..n {
                let s = cx.symbol(&format!("d{i}_{j}"));
                first.push((s, self.d[i][j]));
                dsym[i][j] = cx.sym_expr(s);
                dsym[j][i] = dsym[i][j];
            }
        }
        let mut b = Vec::with_capacity(n);
        for i in 0..n {
            let s = cx.symbol(&format!("b{i}"));
            let t = cx.sym_expr(tau[i]);
            let qd = cx.sym_expr(low.qd[i]);
            let fr = cx.mul(self.viscous[i], qd);
            let rest = cx.sum(&[cqd[i], self.gravity[i], fr]);
            let e = cx.sub(t, rest);
            first.push((s, e));
            b.push(cx.sym_expr(s));
        }
        stages.push(Stage { bindings: first });
        let bind = |cx: &mut Ctx, stages: &mut Vec<Stage>, name: String, e: Id| -> Id {
            let s = cx.symbol(&name);
            stages.push(Stage { bindings: vec![(s, e)] });
            cx.sym_expr(s)
        };
        let mut l = vec![vec![cx.zero(); n]; n];
        let mut dg = vec![cx.zero(); n];
        let mut rdg = vec![cx.zero(); n];
        for j in 0..n {
            let mut t = vec![dsym[j][j]];
            for k in 0..j {
                let p = cx.product(&[l[j][k], l[j][k], dg[k]]);
                t.push(cx.neg(p));
            }
            let e = cx.sum(&t);
            dg[j] = bind(cx, &mut stages, format!("ldl_d{j}"), e);
            let one = cx.one();
            let r = cx.div(one, dg[j]);
            rdg[j] = bind(cx, &mut stages, format!("ldl_r{j}"), r);
            for i in j + 1..n {
                let mut t = vec![dsym[i][j]];
                for k in 0..j {
                    let p = cx.product(&[l[i][k], l[j][k], dg[k]]);
                    t.push(cx.neg(p));
                }
                let s = cx.sum(&t);
                let e = cx.mul(s, rdg[j]);
                l[i][j] = if cx.is_zero(e) {
                    e
                } else {
                    bind(cx, &mut stages, format!("ldl_l{i}_{j}"), e)
                };
            }
        }
        // L y = b, z = y / D, L^T x = z
        let mut y = vec![cx.zero(); n];
        for i in 0..n {
            let mut t = vec![b[i]];
            for k in 0..i {
                let p = cx.mul(l[i][k], y[k]);
                t.push(cx.neg(p));
            }
            let e = cx.sum(&t);
            y[i] = bind(cx, &mut stages, format!("ldl_y{i}"), e);
        }
        let mut x = vec![cx.zero(); n];
        for i in (0..n).rev() {
            let mut t = vec![cx.mul(y[i], rdg[i])];
            for k in i + 1..n {
                let p = cx.mul(l[k][i], x[k]);
                t.push(cx.neg(p));
            }
            let e = cx.sum(&t);
            x[i] = if i == 0 {
                e
            } else {
                bind(cx, &mut stages, format!("ldl_x{i}"), e)
            };
        }
        (stages, x)
    }

    /// Append the dynamics kernels the model asks for.
    pub fn kernels(&self, cx: &mut Ctx, low: &Lowering, set: &ArgSet, out: &mut Vec<Kernel>) {
        let o = &low.model.outputs;
        let n = self.n;
        let q_doc = format!("`q`: {}", set.coord_doc);
        let units = "Torques/forces in N m (revolute) or N (prismatic); velocities in rad/s or m/s.".to_string();
        if o.mass_matrix {
            out.push(Kernel {
                name: "mass_matrix".into(),
                summary: "Joint-space mass matrix `D(q)` (symmetric positive definite).".into(),
                doc: vec![
                    format!("Returns `D` ({n} x {n}); each entry of the upper triangle is computed once and mirrored. Units kg m^2 / kg m / kg."),
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Matrix(n, n),
                label: "D".into(),
                stages: vec![],
                exprs: self.d.iter().flatten().copied().collect(),
            });
        }
        if o.gravity {
            out.push(Kernel {
                name: "gravity".into(),
                summary: "Gravity vector `G(q) = dV/dq`.".into(),
                doc: vec![units.clone(), q_doc.clone()],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Vector(n),
                label: "G".into(),
                stages: vec![],
                exprs: self.gravity.clone(),
            });
        }
        let needs_cqd = o.coriolis || o.inverse_dynamics || o.forward_dynamics;
        let cqd = if needs_cqd {
            self.coriolis_vector(cx, low)
        } else {
            vec![]
        };
        if o.coriolis {
            out.push(Kernel {
                name: "coriolis_vector".into(),
                summary: "Coriolis and centrifugal torques `C(q, qd) qd`.".into(),
                doc: vec![units.clone(), q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Vector(n),
                label: "Cqd".into(),
                stages: vec![],
                exprs: cqd.clone(),
            });
            let c = self.coriolis_matrix(cx, low);
            out.push(Kernel {
                name: "coriolis_matrix".into(),
                summary: "Coriolis matrix `C(q, qd)` from the Christoffel symbols (`Ddot - 2C` is skew-symmetric)."
                    .into(),
                doc: vec![
                    format!("Returns `C` ({n} x {n}), `C[k][j] = sum_i c_ijk qd_i`."),
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Matrix(n, n),
                label: "C".into(),
                stages: vec![],
                exprs: c.iter().flatten().copied().collect(),
            });
        }
        if o.christoffel {
            let ch = self.christoffel(cx, low);
            out.push(Kernel {
                name: "christoffel".into(),
                summary: "Christoffel symbols of the first kind `c_ijk`.".into(),
                doc: vec![
                    format!("Returns `c` ({n} x {n}{n}) with `c[i][j * {n} + k] = c_ijk`."),
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Matrix(n, n * n),
                label: "c".into(),
                stages: vec![],
                exprs: ch.iter().flat_map(|a| a.iter().flatten().copied()).collect(),
            });
        }
        if o.inverse_dynamics {
            let tau = self.inverse_dynamics(cx, low, &cqd);
            out.push(Kernel {
                name: "inverse_dynamics".into(),
                summary: "Inverse dynamics `tau = D(q) qdd + C(q, qd) qd + G(q) + viscous qd`.".into(),
                doc: vec![units.clone(), q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone(), set.qdd.clone()]),
                shape: Shape::Vector(n),
                label: "tau".into(),
                stages: vec![],
                exprs: tau,
            });
        }
        if o.forward_dynamics {
            let tau_syms: Vec<SymId> = low.q_names.iter().map(|q| cx.symbol(&format!("{q}_tau"))).collect();
            let (stages, x) = self.forward_dynamics(cx, low, &cqd, &tau_syms);
            out.push(Kernel {
                name: "forward_dynamics".into(),
                summary: "Forward dynamics `qdd = D^-1 (tau - C qd - G - viscous qd)` by an unrolled LDL^T solve."
                    .into(),
                doc: vec![units.clone(), q_doc.clone()],
                args: set.with_params(vec![
                    set.q.clone(),
                    set.qd.clone(),
                    Arg::Array {
                        name: "tau".into(),
                        doc: "joint torques".into(),
                        syms: tau_syms,
                    },
                ]),
                shape: Shape::Vector(n),
                label: "qdd".into(),
                stages,
                exprs: x,
            });
        }
        if o.energy {
            let t = self.kinetic_energy(cx, low);
            out.push(Kernel {
                name: "kinetic_energy".into(),
                summary: "Kinetic energy `T = 1/2 qd^T D(q) qd` (J).".into(),
                doc: vec![q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Scalar,
                label: "T".into(),
                stages: vec![],
                exprs: vec![t],
            });
            out.push(Kernel {
                name: "potential_energy".into(),
                summary: "Gravitational potential energy `V = -sum m g . p_c` (J).".into(),
                doc: vec![q_doc],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Scalar,
                label: "V".into(),
                stages: vec![],
                exprs: vec![self.potential],
            });
        }
    }
}
