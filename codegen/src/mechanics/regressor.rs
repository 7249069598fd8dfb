//! Identification regressors: inverse dynamics is linear in the inertial
//! parameters, `tau = Y(q, qd, qdd) pi` (Atkeson, An and Hollerbach 1986;
//! Khalil and Dombre, *Modeling, Identification and Control of Robots*,
//! 2002, ch. 9), and in the drive parameters.
//!
//! - The standard parameters, per body with inertial data in frame order:
//!   `m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz` with the
//!   inertia about the frame origin in the frame's axes
//!   (`I_o = I_c + m (|c|^2 1 - c c^T)`); then per independent joint that
//!   has them, its rotor inertia, viscous and Coulomb coefficients (columns
//!   `qdd_k`, `qd_k`, `sign(qd_k)` in row `k`).
//! - `Y` column `j` is the tangent of a Newton-Euler pass in origin form
//!   ([`super::rnea::inverse_dynamics_linear`]) along parameter `j`.
//! - The base parameters: the columns of `Y` are not independent (a body
//!   turning about a fixed axis shows only some of its inertia; parameters of
//!   the first links combine with later ones). The regressor is evaluated at
//!   random states and stacked, `W`; a QR decomposition with column
//!   pivoting `W P = Q R` gives its rank `r`, the independent columns
//!   `Y_1` (the first `r` pivots, kept in their original order) and the
//!   regrouping `pi_b = pi_1 + K pi_2` with `K = R_11^-1 R_12` (Gautier
//!   1991, "Numerical calculation of the base inertial parameters of
//!   robots"), so that `tau = Y_1 pi_b`. Entries of `K` below `1e-10` of its
//!   largest are zero (they are rounding of exact zeros).

use super::dynamics::DynamicsTerms;
use super::lower::Lowering;
use super::rnea::{self, OriginInertia};
use super::tree::Tree;
use crate::kernel::{jvp, Staged};
use crate::sym::{Ctx, Id, SymId};
use std::collections::HashMap;

/// The standard-parameter regressor and the base-parameter reduction.
pub(crate) struct Regressor {
    /// `Y` (row-major `n x P`).
    pub y: Staged,
    /// The parameter symbols, in order (`pi_<frame>_m`, ...).
    pub params: Vec<SymId>,
    /// The parameter names for docs (`link1 m`, `link1 m c_x`, ...).
    pub names: Vec<String>,
    /// The model's value of each parameter.
    pub values: Vec<Id>,
    /// Indices of the base columns (increasing).
    pub base: Vec<usize>,
    /// `pi_b` in terms of the parameter symbols.
    pub regroup: Vec<Id>,
    /// The bodies in origin form, in the parameter symbols (per tree frame).
    pub bodies: Vec<Option<OriginInertia>>,
    /// The drive parameters: `(parameter index, coordinate, kind)`.
    pub drives: Vec<(usize, usize, Drive)>,
}

/// A drive parameter's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Drive {
    /// Rotor inertia (column `qdd_k`).
    Rotor,
    /// Viscous friction (column `qd_k`).
    Viscous,
    /// Coulomb friction (column `sign(qd_k)`).
    Coulomb,
}

const NAMES: [&str; 10] = [
    "m", "m c_x", "m c_y", "m c_z", "I_xx", "I_xy", "I_xz", "I_yy", "I_yz", "I_zz",
];
const TAGS: [&str; 10] = ["m", "hx", "hy", "hz", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"];

/// A deterministic generator for the sampled states (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Values of `st` with `env` for the inputs, stage by stage.
fn eval_staged(cx: &Ctx, st: &Staged, env: &HashMap<SymId, f64>) -> Vec<f64> {
    let mut vals = env.clone();
    for stage in &st.stages {
        let roots: Vec<Id> = stage.bindings.iter().map(|b| b.1).collect();
        let v = cx.eval_many(&roots, &|s| vals.get(&s).copied().unwrap_or(f64::NAN));
        for (b, x) in stage.bindings.iter().zip(v) {
            vals.insert(b.0, x);
        }
    }
    cx.eval_many(&st.values, &|s| vals.get(&s).copied().unwrap_or(f64::NAN))
}

impl Regressor {
    /// The regressor of the frames' rigid bodies and the joints' drive
    /// terms; `tree` must have no virtual frames (no soft lumped masses).
    pub(crate) fn derive(cx: &mut Ctx, low: &Lowering, tree: &Tree, dy: &DynamicsTerms) -> Regressor {
        let model = low.model;
        let n = low.n();
        let nf = tree.len();
        let mut params = Vec::new();
        let mut names = Vec::new();
        let mut values = Vec::new();
        let mut bodies: Vec<Option<OriginInertia>> = vec![None; nf];
        for (f, frame) in model.frames.iter().enumerate() {
            let Some(inertia) = &frame.inertia else { continue };
            let syms: Vec<SymId> = TAGS
                .iter()
                .map(|t| cx.internal_symbol(&format!("pi_{}_{t}", tree.names[f])))
                .collect();
            let e: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
            bodies[f] = Some(OriginInertia {
                m: e[0],
                h: [e[1], e[2], e[3]],
                io: [[e[4], e[5], e[6]], [e[5], e[7], e[8]], [e[6], e[8], e[9]]],
            });
            // the model's values: m, m c, I_c + m (|c|^2 1 - c c^T)
            let m = low.expr(cx, &inertia.mass);
            let c = low.vec3(cx, &inertia.com);
            let cc = super::linalg::dot(cx, &c, &c);
            let io = |cx: &mut Ctx, r: usize, k: usize| {
                let ic = low.expr(cx, &inertia.inertia[r][k]);
                let outer = cx.mul(c[r], c[k]);
                let par = if r == k { cx.sub(cc, outer) } else { cx.neg(outer) };
                let mp = cx.mul(m, par);
                cx.add(ic, mp)
            };
            let mut v = vec![m];
            for &ci in &c {
                v.push(cx.mul(m, ci));
            }
            for (r, k) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)] {
                v.push(io(cx, r, k));
            }
            for (i, s) in syms.into_iter().enumerate() {
                params.push(s);
                names.push(format!("{} {}", frame.name, NAMES[i]));
                values.push(v[i]);
            }
        }
        let qd: Vec<Id> = low.qd.iter().map(|&s| cx.sym_expr(s)).collect();
        let qdd: Vec<Id> = low.qdd.iter().map(|&s| cx.sym_expr(s)).collect();
        let base = rnea::inverse_dynamics_linear(cx, low, tree, &bodies, &qd, &qdd, true, "rg_");
        let one = cx.one();
        let mut stages = base.stages.clone();
        let mut cols: Vec<Vec<Id>> = Vec::new();
        for (j, &p) in params.iter().enumerate() {
            let t = jvp(cx, &base, &[(p, one)], &format!("y{j}_"));
            stages.extend(t.stages);
            cols.push(t.values);
        }
        // drive parameters: one column each, non-zero in its joint's row
        let ind = model.independent_joints();
        let mut drives = Vec::new();
        for (k, j) in ind.iter().enumerate() {
            let joint = &model.joints[j.0];
            let sign = cx.sign(qd[k]);
            for (what, tag, coef, x, kind) in [
                ("rotor inertia", "rotor", dy.rotor[k], qdd[k], Drive::Rotor),
                ("viscous friction", "viscous", dy.viscous[k], qd[k], Drive::Viscous),
                ("Coulomb friction", "coulomb", dy.coulomb[k], sign, Drive::Coulomb),
            ] {
                if cx.is_zero(coef) {
                    continue;
                }
                drives.push((params.len(), k, kind));
                let s = cx.internal_symbol(&model_dsl::names::join(&["pi", &low.q_names[k], tag]));
                let mut col = vec![cx.zero(); n];
                col[k] = x;
                cols.push(col);
                params.push(s);
                names.push(format!("{} {what}", joint.name));
                values.push(coef);
            }
        }
        let np = params.len();
        let mut y = vec![cx.zero(); n * np];
        for (j, col) in cols.iter().enumerate() {
            for i in 0..n {
                y[i * np + j] = col[i];
            }
        }
        // the pass itself (in the parameter symbols) is not needed, only its tangents
        let y = Staged { stages, values: y }.pruned(cx);
        let (base, regroup) = base_parameters(cx, low, &y, &params);
        Regressor {
            y,
            params,
            names,
            values,
            base,
            regroup,
            bodies,
            drives,
        }
    }
}

/// The base columns and the regrouped parameters (see the module docs).
fn base_parameters(cx: &mut Ctx, low: &Lowering, y: &Staged, params: &[SymId]) -> (Vec<usize>, Vec<Id>) {
    let n = low.n();
    let np = params.len();
    let states = (2 * np).div_ceil(n.max(1)) + 8;
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut w = nalgebra::DMatrix::<f64>::zeros(states * n, np);
    let joints = low.model.independent_joints();
    for s in 0..states {
        let mut env: HashMap<SymId, f64> = HashMap::new();
        for (k, j) in joints.iter().enumerate() {
            let (lo, hi) = low.model.joints[j.0]
                .limits
                .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            env.insert(low.q[k], lo + (hi - lo) * rng.next());
            env.insert(low.qd[k], 2.0 * rng.next() - 1.0);
            env.insert(low.qdd[k], 2.0 * rng.next() - 1.0);
        }
        for (p, s) in low.model.params.iter().zip(&low.param_syms) {
            if let Some(s) = s {
                env.insert(*s, p.value);
            }
        }
        let v = eval_staged(cx, y, &env);
        for i in 0..n {
            for j in 0..np {
                w[(s * n + i, j)] = v[i * np + j];
            }
        }
    }
    let qr = w.col_piv_qr();
    let r = qr.r();
    let perm = qr.p();
    let mut order: Vec<usize> = (0..np).collect();
    // the column order of W P: apply the permutation to the identity's columns
    let mut ident = nalgebra::DMatrix::<f64>::identity(np, np);
    perm.permute_columns(&mut ident);
    for (c, o) in order.iter_mut().enumerate() {
        *o = (0..np).find(|&i| ident[(i, c)] == 1.0).unwrap_or(c);
    }
    let diag_max = (0..np.min(r.nrows())).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let rank = (0..np.min(r.nrows()))
        .take_while(|&i| r[(i, i)].abs() > 1e-9 * diag_max.max(1e-300))
        .count();
    let r11 = r.view((0, 0), (rank, rank)).into_owned();
    let r12 = r.view((0, rank), (rank, np - rank)).into_owned();
    let k = r11
        .solve_upper_triangular(&r12)
        .unwrap_or_else(|| nalgebra::DMatrix::zeros(rank, np - rank));
    let kmax = k.amax();
    // base columns in original order, each with its regrouping
    let mut base: Vec<(usize, usize)> = (0..rank).map(|i| (order[i], i)).collect();
    base.sort_unstable();
    let pis: Vec<Id> = params.iter().map(|&s| cx.sym_expr(s)).collect();
    let regroup = base
        .iter()
        .map(|&(col, i)| {
            let mut terms = vec![pis[col]];
            for jj in 0..np - rank {
                let kv = k[(i, jj)];
                if kv.abs() > 1e-10 * kmax {
                    let c = cx.num(crate::sym::Num::from_input(kv));
                    terms.push(cx.mul(c, pis[order[rank + jj]]));
                }
            }
            cx.sum(&terms)
        })
        .collect();
    (base.into_iter().map(|b| b.0).collect(), regroup)
}
