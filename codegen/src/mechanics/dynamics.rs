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
//! - Inverse dynamics `tau = D qdd + C qd + G + F(qd)` with joint friction
//!   `F = viscous qd + coulomb sign(qd)` (`sign(0) = 0`), by whichever of a
//!   symbolic recursive Newton-Euler pass ([`super::rnea`]) and the
//!   Lagrangian terms costs fewer operations.
//! - Forward dynamics by an unrolled `L D L^T` factorisation of `D` in a
//!   second stage over opaque symbols for the entries of `D` (no pivoting,
//!   no general inverse).

use super::kinematics::Kinematics;
use super::linalg::{self, Mat3, Pose, Vec3};
use super::lower::Lowering;
use super::rnea;
use crate::derive::ArgSet;
use crate::emit::kernel::{Arg, Kernel, Shape, Stage};
use crate::sym::{Ctx, Id, SymId};
use std::cell::OnceCell;

pub struct Dynamics {
    pub n: usize,
    /// Mass matrix, full n x n (symmetric: `d[i][j] == d[j][i]` as handles).
    pub d: Vec<Vec<Id>>,
    pub gravity: Vec<Id>,
    pub potential: Id,
    /// Viscous friction coefficient per coordinate.
    pub viscous: Vec<Id>,
    /// Coulomb friction magnitude per coordinate.
    pub coulomb: Vec<Id>,
    /// Reflected rotor inertia per coordinate (already on the diagonal of `d`).
    pub rotor: Vec<Id>,
    /// Recursive Newton-Euler results (soft lumped masses on virtual frames, see [`rnea::Tree`]).
    pub rnea: RneaTerms,
    /// Whether `d` is small enough to differentiate (see [`SYMBOLIC_D_LIMIT`]).
    differentiable_d: bool,
    /// Shared by several kernels, so built once: dD/dq_k, the Lagrangian
    /// `C qd` and the chosen form of `D`.
    d_partials: OnceCell<Vec<Vec<Vec<Id>>>>,
    cqd_lagrangian: OnceCell<Vec<Id>>,
    d_chosen: OnceCell<Chosen>,
    staged_dd: OnceCell<(Vec<Stage>, Vec<Vec<Id>>)>,
}

/// `V = -sum_b m_b g . p_cb` (plus `extra` terms) over world poses bound
/// link by link.
fn staged_potential(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, extra: &ExtraDynamics) -> rnea::Staged {
    let (stages, world) = super::staged_kin::all_world(cx, low, kin);
    let g = low.vec3(cx, &low.model.gravity);
    let mut terms: Vec<Id> = extra.potential.clone();
    for b in &extra.bodies {
        let pc = match b.frame {
            Some(f) => world[f].point(cx, &b.com),
            None => b.com,
        };
        let gp = linalg::dot(cx, &g, &pc);
        let t = cx.mul(b.mass, gp);
        terms.push(cx.neg(t));
    }
    for (b, frame) in low.model.frames.iter().enumerate() {
        let Some(inertia) = &frame.inertia else { continue };
        let m = low.expr(cx, &inertia.mass);
        let c = low.vec3(cx, &inertia.com);
        let pc = world[b].point(cx, &c);
        let gp = linalg::dot(cx, &g, &pc);
        let t = cx.mul(m, gp);
        terms.push(cx.neg(t));
    }
    let v = cx.sum(&terms);
    rnea::Staged { stages, tau: vec![v] }
}

/// Above this many DAG nodes in the entries of the mass matrix, its symbolic
/// partial derivatives are not formed (they swell); the staged forms are
/// used instead.
pub const SYMBOLIC_D_LIMIT: usize = 2_000;

/// Operations after CSE of a staged computation.
fn staged_ops(cx: &Ctx, s: &rnea::Staged) -> usize {
    let k = Kernel {
        name: String::new(),
        summary: String::new(),
        doc: vec![],
        args: vec![],
        shape: Shape::Vector(s.tau.len()),
        label: String::new(),
        stages: s.stages.clone(),
        exprs: s.tau.clone(),
    };
    k.op_count(cx).total() as usize
}

/// A quantity computed by whichever of two formulations costs fewer
/// operations after CSE (decided per kernel by counting, never per model by
/// hand): a staged one (Newton-Euler passes, link-by-link products) and a
/// symbolic one (Lagrangian terms, expanded products).
#[derive(Clone)]
pub struct Chosen {
    pub value: rnea::Staged,
    /// Operation count of the staged form.
    pub newton_euler_ops: usize,
    /// Operation counts of the symbolic form; `usize::MAX` when not formed.
    pub lagrangian_ops: usize,
    /// How the two forms are named in docs.
    pub names: (&'static str, &'static str),
}

const DYNAMICS_NAMES: (&str, &str) = ("symbolic recursive Newton-Euler passes", "the Lagrangian terms");
const CRBA_NAME: &str = "the symbolic composite-rigid-body algorithm";
const TANGENT_NAME: &str = "forward-mode tangents of the staged mass matrix (and momentum)";

impl Chosen {
    pub fn only_ne(cx: &Ctx, ne: rnea::Staged) -> Chosen {
        Chosen {
            newton_euler_ops: staged_ops(cx, &ne),
            lagrangian_ops: usize::MAX,
            value: ne,
            names: DYNAMICS_NAMES,
        }
    }

    pub fn cheaper(cx: &Ctx, ne: rnea::Staged, lag: rnea::Staged) -> Chosen {
        let (a, b) = (staged_ops(cx, &ne), staged_ops(cx, &lag));
        Chosen {
            value: if a < b { ne } else { lag },
            newton_euler_ops: a,
            lagrangian_ops: b,
            names: DYNAMICS_NAMES,
        }
    }

    /// Rename the two forms for the docs: (staged, symbolic).
    pub fn named(mut self, staged: &'static str, symbolic: &'static str) -> Chosen {
        self.names = (staged, symbolic);
        self
    }

    /// A doc paragraph naming the formulation used and both counts.
    pub fn doc(&self, what: &str) -> String {
        let (st, sy) = self.names;
        let a = self.newton_euler_ops;
        if self.lagrangian_ops == usize::MAX {
            format!(
                "{what} by {st} ({a} ops for this part; {sy} were not formed, the symbolic mass matrix being too large to differentiate)."
            )
        } else if a < self.lagrangian_ops {
            format!(
                "{what} by {st} ({a} ops for this part; {sy} would take {}).",
                self.lagrangian_ops
            )
        } else {
            format!(
                "{what} from {sy} ({} ops for this part; {st} would take {a}).",
                self.lagrangian_ops
            )
        }
    }
}

/// The rigid-body joint forces by the symbolic Newton-Euler pass.
pub struct RneaTerms {
    /// `D qdd + C qd + G` without rotor inertia and friction.
    pub tau: rnea::Staged,
    /// `C qd`.
    pub cqd: rnea::Staged,
    /// `C qd + G`.
    pub bias: rnea::Staged,
    /// `D` (row-major, rotor inertia included).
    pub d: rnea::Staged,
    /// Whether `d` is the composite-rigid-body form (else Newton-Euler columns).
    pub d_crba: bool,
    /// `G`.
    pub gravity: rnea::Staged,
    /// `p = D qd` without rotor inertia.
    pub momentum: rnea::Staged,
    /// `V` with the world poses bound link by link.
    pub potential: rnea::Staged,
}

/// A body that is not the rigid inertia of a model frame: lumped masses of
/// soft segments. Its centre of mass may move in its frame (depend on `q`).
#[derive(Clone, Debug)]
pub struct ExtraBody {
    /// The frame the body is expressed in (index into `Model::frames`;
    /// `None`: the base frame).
    pub frame: Option<usize>,
    pub mass: Id,
    /// Centre of mass in the frame's coordinates; may depend on `q`.
    pub com: Vec3,
    /// Inertia about the centre of mass, in the frame's axes.
    pub inertia: Mat3,
}

/// Contributions to the dynamics beyond the model frames' rigid inertia.
#[derive(Clone, Debug, Default)]
pub struct ExtraDynamics {
    pub bodies: Vec<ExtraBody>,
    /// Additional potential energy terms (elastic energy, J); `G` includes them.
    pub potential: Vec<Id>,
    /// Additional viscous damping `(coordinate, coefficient)`, added to the joint's viscous term.
    pub damping: Vec<(usize, Id)>,
}

impl Dynamics {
    pub fn derive(cx: &mut Ctx, low: &Lowering, kin: &Kinematics) -> Dynamics {
        Self::derive_with(cx, low, kin, &ExtraDynamics::default())
    }

    /// The rigid bodies of the model frames, then `extra.bodies`.
    fn bodies(cx: &mut Ctx, low: &Lowering, extra: &ExtraDynamics) -> Vec<ExtraBody> {
        let z = cx.zero();
        let mut out = Vec::new();
        for (b, frame) in low.model.frames.iter().enumerate() {
            let Some(inertia) = &frame.inertia else { continue };
            let mass = low.expr(cx, &inertia.mass);
            let com = low.vec3(cx, &inertia.com);
            let mut ii = [[z; 3]; 3];
            for r in 0..3 {
                for s in 0..3 {
                    ii[r][s] = low.expr(cx, &inertia.inertia[r][s]);
                }
            }
            out.push(ExtraBody {
                frame: Some(b),
                mass,
                com,
                inertia: ii,
            });
        }
        out.extend(extra.bodies.iter().cloned());
        out
    }

    pub fn derive_with(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, extra: &ExtraDynamics) -> Dynamics {
        let model = low.model;
        let n = low.n();
        let z = cx.zero();
        let mut d = vec![vec![z; n]; n];
        let mut potential_terms = Vec::new();
        let g = low.vec3(cx, &model.gravity);
        for body in Self::bodies(cx, low, extra) {
            let (m, c, ii) = (body.mass, body.com, body.inertia);
            // relative transforms ^kT_b for every frame k on the path
            let path = body.frame.map(|b| kin.path(b)).unwrap_or_default();
            let mut rel: Vec<(usize, Pose)> = Vec::with_capacity(path.len());
            let mut cur = Pose::identity(cx);
            for &k in path.iter().rev() {
                rel.push((k, cur));
                cur = kin.local[k].compose(cx, &cur);
            }
            // a centre of mass that moves in its frame adds its own rate
            let mut jv: Vec<Vec3> = low
                .q
                .iter()
                .map(|&s| [cx.diff(c[0], s), cx.diff(c[1], s), cx.diff(c[2], s)])
                .collect();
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
            let pc_world = match body.frame {
                Some(b) => kin.world[b].point(cx, &c),
                None => c,
            };
            let gp = linalg::dot(cx, &g, &pc_world);
            let t = cx.mul_expand(m, gp);
            potential_terms.push(cx.neg(t));
        }
        potential_terms.extend(extra.potential.iter().copied());
        let ind = model.independent_joints();
        let mut viscous = Vec::with_capacity(n);
        let mut coulomb = Vec::with_capacity(n);
        let mut rotor = Vec::with_capacity(n);
        for (k, j) in ind.iter().enumerate() {
            let joint = &model.joints[j.0];
            rotor.push(match &joint.rotor_inertia {
                Some(r) => {
                    let r = low.expr(cx, r);
                    d[k][k] = cx.add(d[k][k], r);
                    r
                }
                None => cx.zero(),
            });
            coulomb.push(match &joint.coulomb {
                Some(c) => low.expr(cx, c),
                None => cx.zero(),
            });
            viscous.push(match &joint.viscous {
                Some(v) => low.expr(cx, v),
                None => cx.zero(),
            });
        }
        for &(k, c) in &extra.damping {
            viscous[k] = cx.add(viscous[k], c);
        }
        for i in 0..n {
            for j in 0..i {
                d[i][j] = d[j][i];
            }
        }
        let potential = cx.sum(&potential_terms);
        let gravity = low.q.iter().map(|&s| cx.diff(potential, s)).collect();
        let tree = rnea::Tree::new(cx, low, kin, extra);
        let rnea = {
            let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
            let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
            let zeros = vec![cx.zero(); n];
            // Newton-Euler sees the bodies only: add the gradient of the
            // elastic potential (soft segments) to every term that holds G
            let elastic = cx.sum(&extra.potential);
            let elastic_grad: Vec<Id> = low.q.iter().map(|&s| cx.diff(elastic, s)).collect();
            let with_elastic = |cx: &mut Ctx, mut st: rnea::Staged| {
                for (t, &e) in st.tau.iter_mut().zip(&elastic_grad) {
                    *t = cx.add(*t, e);
                }
                st
            };
            let tau = rnea::inverse_dynamics(cx, low, &tree, &qd, &qdd, true, "id_");
            let bias = rnea::inverse_dynamics(cx, low, &tree, &qd, &zeros, true, "bi_");
            let grav = rnea::gravity(cx, low, &tree);
            // D: the cheaper of two staged forms, Newton-Euler columns and CRBA
            let cols = rnea::mass_matrix(cx, low, &tree, &rotor);
            let crba = rnea::crba(cx, low, &tree, &rotor);
            let d_crba = staged_ops(cx, &crba) < staged_ops(cx, &cols);
            let d_staged = if d_crba { crba } else { cols };
            RneaTerms {
                tau: with_elastic(cx, tau),
                cqd: rnea::inverse_dynamics(cx, low, &tree, &qd, &zeros, false, "cq_"),
                bias: with_elastic(cx, bias),
                d: d_staged,
                d_crba,
                gravity: with_elastic(cx, grav),
                momentum: rnea::momentum(cx, low, &tree),
                potential: staged_potential(cx, low, kin, extra),
            }
        };
        let flat: Vec<Id> = d.iter().flatten().copied().collect();
        Dynamics {
            n,
            differentiable_d: cx.dag_size(&flat) <= SYMBOLIC_D_LIMIT,
            d,
            gravity,
            potential,
            viscous,
            coulomb,
            rotor,
            rnea,
            d_partials: OnceCell::new(),
            cqd_lagrangian: OnceCell::new(),
            d_chosen: OnceCell::new(),
            staged_dd: OnceCell::new(),
        }
    }

    /// dD/dq_k for every k.
    fn d_partials(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Vec<Id>>> {
        if let Some(p) = self.d_partials.get() {
            return p.clone();
        }
        let n = self.n;
        let p: Vec<Vec<Vec<Id>>> = (0..n)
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
            .collect();
        self.d_partials.get_or_init(|| p).clone()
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

    /// Christoffel symbols `c[i][j * n + k]`, the cheaper of differentiating
    /// the symbolic `D` and forward-mode tangents of the staged `D` along each
    /// `q_i` (`dD/dq_i` bound once, then three terms per symbol).
    pub fn christoffel_chosen(&self, cx: &mut Ctx, low: &Lowering) -> Chosen {
        let n = self.n;
        let staged = {
            let (stages, dd) = self.staged_partials(cx, low);
            let half = cx.rat(1, 2);
            let mut c = Vec::with_capacity(n * n * n);
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let a = cx.add(dd[i][k * n + j], dd[j][k * n + i]);
                        let s = cx.sub(a, dd[k][i * n + j]);
                        c.push(cx.mul(half, s));
                    }
                }
            }
            rnea::Staged { stages, tau: c }
        };
        let chosen = if self.differentiable_d() {
            let ch = self.christoffel(cx, low);
            let lag = rnea::Staged {
                stages: vec![],
                tau: ch.iter().flat_map(|a| a.iter().flatten().copied()).collect(),
            };
            Chosen::cheaper(cx, staged, lag)
        } else {
            Chosen::only_ne(cx, staged)
        };
        chosen.named(TANGENT_NAME, DYNAMICS_NAMES.1)
    }

    /// `dD/dq_i` by forward-mode tangents of the chosen staged `D`, each
    /// bound: `(stages, dd)` with `dd[i][k * n + j] = dD_kj/dq_i`. Built once.
    fn staged_partials(&self, cx: &mut Ctx, low: &Lowering) -> (Vec<Stage>, Vec<Vec<Id>>) {
        if let Some(p) = self.staged_dd.get() {
            return p.clone();
        }
        let n = self.n;
        let dm = self.mass_matrix_chosen(cx).value;
        let mut stages = dm.stages.clone();
        let one = cx.one();
        let mut dd = Vec::with_capacity(n);
        for i in 0..n {
            let t = rnea::jvp(cx, &dm, &[(low.q[i], one)], &format!("dd{i}_"));
            stages.extend(t.stages);
            let mut bindings = Vec::new();
            let mut m = t.tau.clone();
            for k in 0..n {
                for j in k..n {
                    let v = rnea::bind_named(cx, &mut bindings, &format!("dd{i}_{k}_{j}"), t.tau[k * n + j]);
                    m[k * n + j] = v;
                    m[j * n + k] = v;
                }
            }
            stages.push(Stage { bindings });
            dd.push(m);
        }
        self.staged_dd.get_or_init(|| (stages, dd)).clone()
    }

    /// `C = 1/2 (Ddot + A)` over the staged, bound `dD/dq_i`: upper
    /// triangles of the symmetric `Ddot_kj = sum_i dD_kj/dq_i qd_i` and the
    /// skew `A_kj = sum_i (dD_ki/dq_j - dD_ji/dq_k) qd_i`.
    fn coriolis_matrix_staged_split(&self, cx: &mut Ctx, low: &Lowering) -> rnea::Staged {
        let (stages, dd) = self.staged_partials(cx, low);
        let n = self.n;
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let half = cx.rat(1, 2);
        let mut c = vec![cx.zero(); n * n];
        for k in 0..n {
            for j in k..n {
                let t: Vec<Id> = (0..n).map(|i| cx.mul(dd[i][k * n + j], qd[i])).collect();
                let ddot = cx.sum(&t);
                if j == k {
                    c[k * n + k] = cx.mul(half, ddot);
                    continue;
                }
                let t: Vec<Id> = (0..n)
                    .map(|i| {
                        let a = cx.sub(dd[j][k * n + i], dd[k][j * n + i]);
                        cx.mul(a, qd[i])
                    })
                    .collect();
                let a = cx.sum(&t);
                let p = cx.add(ddot, a);
                let m = cx.sub(ddot, a);
                c[k * n + j] = cx.mul(half, p);
                c[j * n + k] = cx.mul(half, m);
            }
        }
        rnea::Staged { stages, tau: c }
    }

    /// Coriolis matrix `C[k][j] = sum_i c_ijk qd_i` (row-major, staged), in
    /// whichever of its equal forms costs fewer operations after CSE: summed
    /// Christoffel symbols, `1/2 (Ddot + A)` from dD/dq
    /// ([`Self::coriolis_matrix_split`]), or `1/2 (Ddot + J_p - J_p^T)`
    /// by forward-mode differentiation of the staged mass matrix and
    /// momentum `p = D qd` ([`Self::coriolis_matrix_tangent`]), or the split
    /// form over the staged, bound `dD/dq` ([`Self::coriolis_matrix_staged_split`]).
    /// Differentiating `D` symbolically is skipped when its expressions are
    /// large (more than [`SYMBOLIC_D_LIMIT`] DAG nodes), where it only swells.
    pub fn coriolis_matrix(&self, cx: &mut Ctx, low: &Lowering) -> Chosen {
        let count = |cx: &Ctx, s: &rnea::Staged| staged_ops(cx, s);
        // the two staged forms: tangents of D and p, or the split over bound dD/dq
        let t = self.coriolis_matrix_tangent(cx, low);
        let s = self.coriolis_matrix_staged_split(cx, low);
        let staged = if count(cx, &s) < count(cx, &t) { s } else { t };
        if !self.differentiable_d() {
            return Chosen::only_ne(cx, staged).named(TANGENT_NAME, DYNAMICS_NAMES.1);
        }
        let plain = |m: Vec<Vec<Id>>| rnea::Staged {
            stages: vec![],
            tau: m.into_iter().flatten().collect(),
        };
        let a = plain(self.coriolis_matrix_christoffel(cx, low));
        let b = plain(self.coriolis_matrix_split(cx, low));
        let lag = if count(cx, &b) < count(cx, &a) { b } else { a };
        Chosen::cheaper(cx, staged, lag).named(TANGENT_NAME, DYNAMICS_NAMES.1)
    }

    /// `C = 1/2 (Ddot + J_p - J_p^T)` with `p = D qd`, `J_p = dp/dq` at
    /// fixed `qd` (the same matrix as the Christoffel sum: `Ddot_kj =
    /// sum_i dD_kj/dq_i qd_i`, `(J_p - J_p^T)_kj = sum_i (dD_ki/dq_j -
    /// dD_ji/dq_k) qd_i`), by forward-mode differentiation of the staged
    /// mass matrix and Newton-Euler momentum.
    pub fn coriolis_matrix_tangent(&self, cx: &mut Ctx, low: &Lowering) -> rnea::Staged {
        let r = &self.rnea;
        let n = self.n;
        let dm = self.mass_matrix_chosen(cx).value;
        let seeds: Vec<(SymId, Id)> = (0..n).map(|i| (low.q[i], cx.sym_expr(low.qd[i]))).collect();
        let ddot = rnea::jvp(cx, &dm, &seeds, "dt_");
        let mut stages = dm.stages.clone();
        stages.extend(ddot.stages);
        stages.extend(r.momentum.stages.iter().cloned());
        let one = cx.one();
        let mut jp = Vec::with_capacity(n);
        for j in 0..n {
            let t = rnea::jvp(cx, &r.momentum, &[(low.q[j], one)], &format!("dq{j}_"));
            stages.extend(t.stages);
            jp.push(t.tau); // jp[j][k] = dp_k/dq_j
        }
        // bind the tangents, so that each C entry is three terms, not the
        // flattened union of three long sums
        let mut bindings = Vec::new();
        let mut bind = |cx: &mut Ctx, name: String, e: Id| -> Id { rnea::bind_named(cx, &mut bindings, &name, e) };
        let mut dd = vec![cx.zero(); n * n];
        for k in 0..n {
            for j in k..n {
                dd[k * n + j] = bind(cx, format!("ddot{k}_{j}"), ddot.tau[k * n + j]);
                dd[j * n + k] = dd[k * n + j];
            }
        }
        for (j, col) in jp.iter_mut().enumerate() {
            for (k, e) in col.iter_mut().enumerate() {
                *e = bind(cx, format!("dp{k}_dq{j}"), *e);
            }
        }
        stages.push(Stage { bindings });
        let half = cx.rat(1, 2);
        let mut c = vec![cx.zero(); n * n];
        for k in 0..n {
            for j in 0..n {
                let a = cx.sub(jp[j][k], jp[k][j]);
                let s = cx.add(dd[k * n + j], a);
                c[k * n + j] = cx.mul(half, s);
            }
        }
        rnea::Staged { stages, tau: c }
    }

    /// `C[k][j] = sum_i c_ijk qd_i` summed from the Christoffel symbols.
    pub fn coriolis_matrix_christoffel(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Id>> {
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

    /// The same matrix as `1/2 (Ddot + A)`.
    pub fn coriolis_matrix_split(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Vec<Id>> {
        // sum_i c_ijk qd_i = 1/2 (Ddot_kj + A_kj) with
        // A_kj = sum_i (dD_ki/dq_j - dD_ji/dq_k) qd_i skew-symmetric, so only
        // the upper triangles of the symmetric Ddot and the skew A are formed
        // (and Ddot - 2C = -A is skew by construction).
        let n = self.n;
        let dd = self.d_partials(cx, low);
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let half = cx.rat(1, 2);
        let z = cx.zero();
        let mut c = vec![vec![z; n]; n];
        for k in 0..n {
            for j in k..n {
                let t: Vec<Id> = (0..n).map(|i| cx.mul(dd[i][k][j], qd[i])).collect();
                let ddot = cx.sum(&t);
                if j == k {
                    c[k][k] = cx.mul(half, ddot);
                    continue;
                }
                let t: Vec<Id> = (0..n)
                    .map(|i| {
                        let a = cx.sub(dd[j][k][i], dd[k][j][i]);
                        cx.mul(a, qd[i])
                    })
                    .collect();
                let a = cx.sum(&t);
                let p = cx.add(ddot, a);
                let m = cx.sub(ddot, a);
                c[k][j] = cx.mul(half, p);
                c[j][k] = cx.mul(half, m);
            }
        }
        c
    }

    /// `C(q, qd) qd = Ddot qd - 1/2 [qd^T (dD/dq_k) qd]_k`, without forming C.
    pub fn coriolis_vector_lagrangian(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Id> {
        if let Some(c) = self.cqd_lagrangian.get() {
            return c.clone();
        }
        let c = self.coriolis_vector_lagrangian_uncached(cx, low);
        self.cqd_lagrangian.get_or_init(|| c).clone()
    }

    fn coriolis_vector_lagrangian_uncached(&self, cx: &mut Ctx, low: &Lowering) -> Vec<Id> {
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

    /// Joint friction of coordinate `i`: `viscous qd + coulomb sign(qd)`.
    pub fn friction(&self, cx: &mut Ctx, low: &Lowering, i: usize) -> Id {
        let qd = cx.sym_expr(low.qd[i]);
        let v = cx.mul(self.viscous[i], qd);
        let sg = cx.sign(qd);
        let c = cx.mul(self.coulomb[i], sg);
        cx.add(v, c)
    }

    /// `D qdd + C qd + G + viscous qd` from the Lagrangian terms (for
    /// comparison with the Newton-Euler path, and for models it does not cover).
    pub fn inverse_dynamics_lagrangian(&self, cx: &mut Ctx, low: &Lowering, cqd: &[Id]) -> Vec<Id> {
        let n = self.n;
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        (0..n)
            .map(|i| {
                let mut t: Vec<Id> = (0..n).map(|j| cx.mul(self.d[i][j], qdd[j])).collect();
                t.push(cqd[i]);
                t.push(self.gravity[i]);
                t.push(self.friction(cx, low, i));
                cx.sum(&t)
            })
            .collect()
    }

    /// `tau = D qdd + C qd + G + viscous qd`: the cheaper of the
    /// Newton-Euler pass (plus rotor inertia and friction) and the Lagrangian
    /// form, with the choice and both operation counts.
    pub fn inverse_dynamics(&self, cx: &mut Ctx, low: &Lowering) -> Chosen {
        let lagrangian = |cx: &mut Ctx| {
            let cqd = self.coriolis_vector_lagrangian(cx, low);
            rnea::Staged {
                stages: vec![],
                tau: self.inverse_dynamics_lagrangian(cx, low, &cqd),
            }
        };
        let r = &self.rnea;
        let tau = (0..self.n)
            .map(|i| {
                let qdd = cx.sym_expr(low.qdd[i]);
                let rot = cx.mul(self.rotor[i], qdd);
                let fr = self.friction(cx, low, i);
                cx.sum(&[r.tau.tau[i], rot, fr])
            })
            .collect();
        let ne = rnea::Staged {
            stages: r.tau.stages.clone(),
            tau,
        };
        if !self.differentiable_d() {
            return Chosen::only_ne(cx, ne);
        }
        let lag = lagrangian(cx);
        Chosen::cheaper(cx, ne, lag)
    }

    /// Whether the symbolic mass matrix is small enough to differentiate
    /// (see [`SYMBOLIC_D_LIMIT`]).
    fn differentiable_d(&self) -> bool {
        self.differentiable_d
    }

    /// `C(q, qd) qd`: the cheaper of the Newton-Euler pass (`qdd = 0`, no
    /// gravity) and `Ddot qd - 1/2 qd^T dD/dq qd`.
    pub fn coriolis_vector(&self, cx: &mut Ctx, low: &Lowering) -> Chosen {
        if !self.differentiable_d() {
            return Chosen::only_ne(cx, self.rnea.cqd.clone());
        }
        let lag = rnea::Staged {
            stages: vec![],
            tau: self.coriolis_vector_lagrangian(cx, low),
        };
        Chosen::cheaper(cx, self.rnea.cqd.clone(), lag)
    }

    /// `D` (row-major), the cheaper of the COM-Jacobian form and
    /// Newton-Euler columns.
    pub fn mass_matrix_chosen(&self, cx: &mut Ctx) -> Chosen {
        if let Some(c) = self.d_chosen.get() {
            return c.clone();
        }
        let lag = rnea::Staged {
            stages: vec![],
            tau: self.d.iter().flatten().copied().collect(),
        };
        let c = Chosen::cheaper(cx, self.rnea.d.clone(), lag);
        let c = if self.rnea.d_crba {
            c.named(CRBA_NAME, DYNAMICS_NAMES.1)
        } else {
            c
        };
        self.d_chosen.get_or_init(|| c).clone()
    }

    /// `G`, the cheaper of `dV/dq` and a Newton-Euler pass.
    pub fn gravity_chosen(&self, cx: &mut Ctx) -> Chosen {
        let lag = rnea::Staged {
            stages: vec![],
            tau: self.gravity.clone(),
        };
        Chosen::cheaper(cx, self.rnea.gravity.clone(), lag)
    }

    /// `C qd + G`, the cheaper way.
    fn bias(&self, cx: &mut Ctx, low: &Lowering) -> Chosen {
        if !self.differentiable_d() {
            return Chosen::only_ne(cx, self.rnea.bias.clone());
        }
        let c = self.coriolis_vector_lagrangian(cx, low);
        let lag = rnea::Staged {
            stages: vec![],
            tau: (0..self.n).map(|i| cx.add(c[i], self.gravity[i])).collect(),
        };
        Chosen::cheaper(cx, self.rnea.bias.clone(), lag)
    }

    /// Forward dynamics as a staged kernel body: the first stage binds the
    /// upper triangle of D and `b = tau - C qd - G - viscous qd` to symbols;
    /// every quantity of the `L D L^T` solve is then one small stage of its
    /// own over those symbols (so nothing is re-expanded), with one
    /// reciprocal per pivot.
    pub fn forward_dynamics(&self, cx: &mut Ctx, low: &Lowering, tau: &[SymId]) -> (Vec<Stage>, Vec<Id>, String) {
        let n = self.n;
        let chosen = self.bias(cx, low);
        let how = chosen.doc("The bias `C qd + G` is computed");
        let rnea::Staged { stages, tau: bias } = chosen.value;
        let mut stages = stages;
        let dchosen = self.mass_matrix_chosen(cx);
        let how = format!("{how} {}", dchosen.doc("`D` is computed"));
        let rnea::Staged {
            stages: dstages,
            tau: dflat,
        } = dchosen.value;
        stages.extend(dstages);
        let mut first = Vec::new();
        let mut dsym = vec![vec![cx.zero(); n]; n];
        for i in 0..n {
            for j in i..n {
                let s = cx.symbol(&format!("d{i}_{j}"));
                first.push((s, dflat[i * n + j]));
                dsym[i][j] = cx.sym_expr(s);
                dsym[j][i] = dsym[i][j];
            }
        }
        let mut b = Vec::with_capacity(n);
        for i in 0..n {
            let s = cx.symbol(&format!("b{i}"));
            let t = cx.sym_expr(tau[i]);
            let fr = self.friction(cx, low, i);
            let rest = cx.add(bias[i], fr);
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
        (stages, x, how)
    }

    /// Append the dynamics kernels the model asks for.
    pub fn kernels(&self, cx: &mut Ctx, low: &Lowering, set: &ArgSet, out: &mut Vec<Kernel>) {
        let o = &low.model.outputs;
        let n = self.n;
        let q_doc = format!("`q`: {}", set.coord_doc);
        let units = "Torques/forces in N m (revolute) or N (prismatic); velocities in rad/s or m/s.".to_string();
        if o.mass_matrix {
            let chosen = self.mass_matrix_chosen(cx);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau: dm } = chosen.value;
            out.push(Kernel {
                name: "mass_matrix".into(),
                summary: "Joint-space mass matrix `D(q)` (symmetric positive definite).".into(),
                doc: vec![
                    format!("Returns `D` ({n} x {n}); each entry of the upper triangle is computed once and mirrored. Units kg m^2 / kg m / kg."),
                    how,
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Matrix(n, n),
                label: "D".into(),
                stages,
                exprs: dm,
            });
        }
        if o.gravity {
            let chosen = self.gravity_chosen(cx);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau: gv } = chosen.value;
            out.push(Kernel {
                name: "gravity".into(),
                summary: "Gravity vector `G(q) = dV/dq`.".into(),
                doc: vec![units.clone(), how, q_doc.clone()],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Vector(n),
                label: "G".into(),
                stages,
                exprs: gv,
            });
        }
        if o.coriolis {
            let chosen = self.coriolis_vector(cx, low);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau: cqd } = chosen.value;
            out.push(Kernel {
                name: "coriolis_vector".into(),
                summary: "Coriolis and centrifugal torques `C(q, qd) qd`.".into(),
                doc: vec![units.clone(), how, q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Vector(n),
                label: "Cqd".into(),
                stages,
                exprs: cqd,
            });
            let chosen = self.coriolis_matrix(cx, low);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau: c } = chosen.value;
            out.push(Kernel {
                name: "coriolis_matrix".into(),
                summary: "Coriolis matrix `C(q, qd)` from the Christoffel symbols (`Ddot - 2C` is skew-symmetric)."
                    .into(),
                doc: vec![
                    format!("Returns `C` ({n} x {n}), `C[k][j] = sum_i c_ijk qd_i`."),
                    how,
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Matrix(n, n),
                label: "C".into(),
                stages,
                exprs: c,
            });
        }
        if o.christoffel {
            let chosen = self.christoffel_chosen(cx, low);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau } = chosen.value;
            out.push(Kernel {
                name: "christoffel".into(),
                summary: "Christoffel symbols of the first kind `c_ijk`.".into(),
                doc: vec![
                    format!("Returns `c` ({n} x {}) with `c[i][j * {n} + k] = c_ijk`.", n * n),
                    how,
                    q_doc.clone(),
                ],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Matrix(n, n * n),
                label: "c".into(),
                stages,
                exprs: tau,
            });
        }
        if o.inverse_dynamics {
            let chosen = self.inverse_dynamics(cx, low);
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau } = chosen.value;
            out.push(Kernel {
                name: "inverse_dynamics".into(),
                summary: "Inverse dynamics `tau = D(q) qdd + C(q, qd) qd + G(q) + F(qd)`, with joint friction `F = viscous qd + coulomb sign(qd)`.".into(),
                doc: vec![units.clone(), how, q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone(), set.qdd.clone()]),
                shape: Shape::Vector(n),
                label: "tau".into(),
                stages,
                exprs: tau,
            });
        }
        if o.forward_dynamics {
            let tau_syms: Vec<SymId> = low.q_names.iter().map(|q| cx.symbol(&format!("{q}_tau"))).collect();
            let (stages, x, how) = self.forward_dynamics(cx, low, &tau_syms);
            out.push(Kernel {
                name: "forward_dynamics".into(),
                summary: "Forward dynamics `qdd = D^-1 (tau - C qd - G - F(qd))` (friction `F = viscous qd + coulomb sign(qd)`) by an unrolled LDL^T solve."
                    .into(),
                doc: vec![units.clone(), how, q_doc.clone()],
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
            let lag = rnea::Staged {
                stages: vec![],
                tau: vec![self.kinetic_energy(cx, low)],
            };
            // T = 1/2 qd . (p + rotor qd)
            let half = cx.rat(1, 2);
            let t: Vec<Id> = (0..n)
                .map(|i| {
                    let qd = cx.sym_expr(low.qd[i]);
                    let rq = cx.mul(self.rotor[i], qd);
                    let pi = cx.add(self.rnea.momentum.tau[i], rq);
                    cx.product(&[half, qd, pi])
                })
                .collect();
            let ne = rnea::Staged {
                stages: self.rnea.momentum.stages.clone(),
                tau: vec![cx.sum(&t)],
            };
            let chosen =
                Chosen::cheaper(cx, ne, lag).named("a Newton-Euler momentum pass, `1/2 qd . p`", "`1/2 qd^T D qd`");
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau } = chosen.value;
            out.push(Kernel {
                name: "kinetic_energy".into(),
                summary: "Kinetic energy `T = 1/2 qd^T D(q) qd` (J).".into(),
                doc: vec![how, q_doc.clone()],
                args: set.with_params(vec![set.q.clone(), set.qd.clone()]),
                shape: Shape::Scalar,
                label: "T".into(),
                stages,
                exprs: tau,
            });
            let lag = rnea::Staged {
                stages: vec![],
                tau: vec![self.potential],
            };
            let chosen = Chosen::cheaper(cx, self.rnea.potential.clone(), lag)
                .named("world poses bound link by link", "expanded world positions");
            let how = chosen.doc("Computed");
            let rnea::Staged { stages, tau } = chosen.value;
            out.push(Kernel {
                name: "potential_energy".into(),
                summary: "Potential energy `V = -sum m g . p_c` (J), plus elastic energy of soft segments.".into(),
                doc: vec![how, q_doc],
                args: set.with_params(vec![set.q.clone()]),
                shape: Shape::Scalar,
                label: "V".into(),
                stages,
                exprs: tau,
            });
        }
    }
}
