//! The Coriolis matrix `C(q, qd)` of the Christoffel symbols in its equal
//! forms, of which the cheapest after CSE is emitted: summed Christoffel
//! symbols and `1/2 (Ddot + A)` from the symbolic `dD/dq`
//! ([`super::lagrange`]); `1/2 (Ddot + J_p - J_p^T)` by tangents of the
//! staged mass matrix and momentum; the split form over the staged, bound
//! `dD/dq`; and `1/2 d(C qd)/dqd` by tangents of the Newton-Euler Coriolis
//! pass along the rates. The last holds because the Christoffel symbols
//! of the first kind (Spong, Hutchinson and Vidyasagar, *Robot Modeling
//! and Control*, 2006, sec. 7.3) are symmetric in their two rate indices,
//! so `C qd` is a quadratic form in `qd` whose Jacobian is `2 C`.

use super::DynamicsTerms;
use crate::kernel::choice::DYNAMICS_FORMS;
use crate::kernel::{bind_named, jvp, Choice, Stage, Staged};
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, Id};

const SPLIT_NAME: &str = "`1/2 (Ddot + A)`, `A_kj = sum_i (dD_ki/dq_j - dD_ji/dq_k) qd_i`, over the forward-mode \
                          tangents `dD/dq_i` of the staged mass matrix";

const MOMENTUM_NAME: &str =
    "`1/2 (Ddot + J_p - J_p^T)`, forward-mode tangents of the staged mass matrix and momentum `p = D qd`";

const RATE_TANGENT_NAME: &str =
    "`1/2 d(C qd)/dqd`, forward-mode tangents of the Newton-Euler Coriolis pass along each rate";

impl DynamicsTerms {
    /// `C = 1/2 (Ddot + A)` over the staged, bound `dD/dq_i`: upper
    /// triangles of the symmetric `Ddot_kj = sum_i dD_kj/dq_i qd_i` and the
    /// skew `A_kj = sum_i (dD_ki/dq_j - dD_ji/dq_k) qd_i`.
    pub(super) fn coriolis_matrix_staged_split(&self, cx: &mut Ctx, low: &Lowering) -> Staged {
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
        Staged { stages, values: c }
    }

    /// Coriolis matrix `C[k][j] = sum_i c_ijk qd_i` (row-major, staged), in
    /// whichever of its equal forms costs less after CSE ([`cheaper`]): summed
    /// Christoffel symbols, `1/2 (Ddot + A)` from dD/dq
    /// (`Lagrangian::coriolis_matrix_split`), or `1/2 (Ddot + J_p - J_p^T)`
    /// by forward-mode differentiation of the staged mass matrix and
    /// momentum `p = D qd` ([`Self::coriolis_matrix_tangent`]), or the split
    /// form over the staged, bound `dD/dq` ([`Self::coriolis_matrix_staged_split`]),
    /// or `1/2 d(C qd)/dqd` ([`Self::coriolis_matrix_rate_tangent`]).
    /// Differentiating `D` symbolically is skipped when its expressions are
    /// large (more than `Limits::differentiate_mass_matrix_nodes` DAG
    /// nodes), where it only swells.
    pub(crate) fn coriolis_matrix(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        // the staged forms: tangents of D and p, the split over bound dD/dq,
        // and tangents of the Coriolis pass along the rates
        let t = (self.coriolis_matrix_tangent(cx, low), MOMENTUM_NAME);
        let s = (self.coriolis_matrix_staged_split(cx, low), SPLIT_NAME);
        let v = (self.coriolis_matrix_rate_tangent(cx, low), RATE_TANGENT_NAME);
        let ts = cheaper(cx, s, t);
        let (staged, name) = cheaper(cx, v, ts);
        if !self.lagrangian.differentiable {
            return Choice::staged_only_because(cx, staged, self.why_not()).named(name, DYNAMICS_FORMS.1);
        }
        let plain = |m: Vec<Vec<Id>>| Staged::plain(m.into_iter().flatten().collect());
        let a = (plain(self.lagrangian.coriolis_matrix_christoffel(cx, low)), "");
        let b = (plain(self.lagrangian.coriolis_matrix_split(cx, low)), "");
        let (lag, _) = cheaper(cx, b, a);
        Choice::cheaper(cx, staged, lag).named(name, DYNAMICS_FORMS.1)
    }

    /// `C = 1/2 d(C qd)/dqd` by forward-mode tangents of the Newton-Euler
    /// Coriolis pass along each rate (a seed of `1/2` instead of halving the
    /// results costs more: it turns the tangents' unit factors into
    /// multiplications). It is the same matrix as the
    /// Christoffel sum: `(C qd)_k = sum_ij c_ijk qd_i qd_j` with the
    /// Christoffel symbols symmetric in `i, j`, so `d(C qd)_k/dqd_j =
    /// 2 sum_i c_ijk qd_i = 2 C[k][j]`.
    fn coriolis_matrix_rate_tangent(&self, cx: &mut Ctx, low: &Lowering) -> Staged {
        let n = self.n;
        let base = &self.rnea.cqd;
        let half = cx.rat(1, 2);
        let one = cx.one();
        let mut stages = base.stages.clone();
        let mut c = vec![cx.zero(); n * n];
        for j in 0..n {
            // the tangents `d tau / dqd` takes too, under the same names
            let t = jvp(cx, base, &[(low.qd[j], one)], &format!("tv{j}_"));
            stages.extend(t.stages);
            for k in 0..n {
                c[k * n + j] = cx.mul(half, t.values[k]);
            }
        }
        Staged { stages, values: c }
    }

    /// `C = 1/2 (Ddot + J_p - J_p^T)` with `p = D qd`, `J_p = dp/dq` at
    /// fixed `qd` (the same matrix as the Christoffel sum: `Ddot_kj =
    /// sum_i dD_kj/dq_i qd_i`, `(J_p - J_p^T)_kj = sum_i (dD_ki/dq_j -
    /// dD_ji/dq_k) qd_i`), by forward-mode differentiation of the staged
    /// mass matrix and Newton-Euler momentum.
    pub(crate) fn coriolis_matrix_tangent(&self, cx: &mut Ctx, low: &Lowering) -> Staged {
        let r = &self.rnea;
        let n = self.n;
        let ddot = self.mass_matrix_dot_staged(cx, low);
        let mut stages = ddot.stages;
        stages.extend(r.momentum.stages.iter().cloned());
        let one = cx.one();
        let mut jp = Vec::with_capacity(n);
        for j in 0..n {
            let t = jvp(cx, &r.momentum, &[(low.q[j], one)], &format!("dq{j}_"));
            stages.extend(t.stages);
            jp.push(t.values); // jp[j][k] = dp_k/dq_j
        }
        // bind the tangents, so that each C entry is three terms, not the
        // flattened union of three long sums
        let mut bindings = Vec::new();
        let mut bind = |cx: &mut Ctx, name: String, e: Id| -> Id { bind_named(cx, &mut bindings, &name, e) };
        let mut dd = vec![cx.zero(); n * n];
        for k in 0..n {
            for j in k..n {
                dd[k * n + j] = bind(cx, format!("ddot{k}_{j}"), ddot.values[k * n + j]);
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
        Staged { stages, values: c }
    }
}

/// The cheaper of equal forms, `b` on a tie: by the weighted cost after
/// CSE, or, where the two are within [`NEAR`] of each other, by the cost as
/// emitted (pairs shared, angle sums split, values numbered;
/// [`Staged::shared_op_count`], several times dearer to compute, so it
/// decides only close calls).
fn cheaper(cx: &mut Ctx, a: (Staged, &'static str), b: (Staged, &'static str)) -> (Staged, &'static str) {
    let (ca, cb) = (a.0.op_count(cx).cost() as f64, b.0.op_count(cx).cost() as f64);
    let a_wins = if (ca - cb).abs() > NEAR * ca.min(cb) {
        ca < cb
    } else {
        a.0.shared_op_count(cx).cost() < b.0.shared_op_count(cx).cost()
    };
    if a_wins {
        a
    } else {
        b
    }
}

/// How close (relative cost after CSE) two forms must be for the count as
/// emitted to decide between them.
const NEAR: f64 = 0.25;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::kinematics::Kinematics;
    use crate::mechanics::limits::{Budget, Limits};

    /// The form the docs name is the form whose count they state, for each
    /// shipped arm (the three staged forms have distinct names).
    #[test]
    fn the_named_staged_form_is_the_counted_one() {
        for file in ["puma560.toml", "chain7.toml", "planar_2link.toml"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../models")
                .join(file);
            let model = model_dsl::load_file(&path).unwrap();
            let mut cx = Ctx::new();
            let low = Lowering::new(&mut cx, &model);
            let kin = Kinematics::derive(&mut cx, &low);
            let extra = crate::mechanics::soft_dynamics::extra_dynamics(&mut cx, &low, &kin);
            let dy = DynamicsTerms::derive(&mut cx, &low, &kin, &extra, &Budget::new(&Limits::default())).unwrap();
            let choice = dy.coriolis_matrix(&mut cx, &low);
            let forms = [
                (dy.coriolis_matrix_tangent(&mut cx, &low), MOMENTUM_NAME),
                (dy.coriolis_matrix_staged_split(&mut cx, &low), SPLIT_NAME),
                (dy.coriolis_matrix_rate_tangent(&mut cx, &low), RATE_TANGENT_NAME),
            ];
            let named = forms
                .iter()
                .find(|(_, name)| *name == choice.names.0)
                .expect("a staged form's name");
            assert_eq!(
                named.0.shared_op_count(&mut cx),
                choice.staged_ops,
                "{file}: {}",
                choice.names.0
            );
        }
    }
}
