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
use crate::kernel::{bind_named, jvp, Candidate, Choice, Stage, Staged};
use crate::mechanics::lower::Lowering;
use crate::sym::{Ctx, Id};

const SPLIT_NAME: &str = "`1/2 (Ddot + A)`, `A_kj = sum_i (dD_ki/dq_j - dD_ji/dq_k) qd_i`, over the forward-mode \
                          tangents `dD/dq_i` of the staged mass matrix";

const MOMENTUM_NAME: &str =
    "`1/2 (Ddot + J_p - J_p^T)`, forward-mode tangents of the staged mass matrix and momentum `p = D qd`";

const RATE_TANGENT_NAME: &str =
    "`1/2 d(C qd)/dqd`, forward-mode tangents of the Newton-Euler Coriolis pass along each rate";

const LAGRANGIAN_SPLIT_NAME: &str = "`1/2 (Ddot + A)` over `dD/dq` of the Lagrangian mass matrix";

const CHRISTOFFEL_NAME: &str = "the summed Christoffel symbols of the Lagrangian mass matrix";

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
    /// whichever of its five equal forms costs least ([`Choice::among`]),
    /// listed so (a tie goes to the later): the split form over the staged,
    /// bound `dD/dq` ([`Self::coriolis_matrix_staged_split`]), `1/2 (Ddot +
    /// J_p - J_p^T)` by forward-mode differentiation of the staged mass
    /// matrix and momentum `p = D qd` ([`Self::coriolis_matrix_tangent`]),
    /// `1/2 (Ddot + A)` from the symbolic `dD/dq`
    /// (`Lagrangian::coriolis_matrix_split`), summed Christoffel symbols,
    /// and `1/2 d(C qd)/dqd` ([`Self::coriolis_matrix_rate_tangent`]).
    /// Differentiating `D` symbolically is skipped when its expressions are
    /// large (more than `Limits::differentiate_mass_matrix_nodes` DAG
    /// nodes), where it only swells: the two symbolic forms are then
    /// reported as not formed.
    pub(crate) fn coriolis_matrix(&self, cx: &mut Ctx, low: &Lowering) -> Choice {
        let t = self.coriolis_matrix_tangent(cx, low);
        let s = self.coriolis_matrix_staged_split(cx, low);
        let v = self.coriolis_matrix_rate_tangent(cx, low);
        let mut forms = vec![Candidate::staged(SPLIT_NAME, s), Candidate::staged(MOMENTUM_NAME, t)];
        if self.lagrangian.differentiable {
            let plain = |m: Vec<Vec<Id>>| Staged::plain(m.into_iter().flatten().collect());
            let a = plain(self.lagrangian.coriolis_matrix_christoffel(cx, low));
            let b = plain(self.lagrangian.coriolis_matrix_split(cx, low));
            forms.push(Candidate::symbolic(LAGRANGIAN_SPLIT_NAME, b));
            forms.push(Candidate::symbolic(CHRISTOFFEL_NAME, a));
        } else {
            let why = self.why_not();
            forms.push(Candidate::symbolic_not_formed(LAGRANGIAN_SPLIT_NAME, why));
            forms.push(Candidate::symbolic_not_formed(CHRISTOFFEL_NAME, why));
        }
        forms.push(Candidate::staged(RATE_TANGENT_NAME, v));
        Choice::among(cx, forms)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::kinematics::Kinematics;
    use crate::mechanics::limits::{Budget, Limits};

    /// Every one of the five forms is reported, by its own name and with
    /// its own count as emitted, and the emitted one is the cheapest, for
    /// each shipped arm.
    #[test]
    fn every_form_is_reported_with_its_own_count() {
        use crate::kernel::choice::Count;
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
            let names: Vec<&str> = choice.forms.iter().map(|f| f.name).collect();
            assert_eq!(
                names,
                [
                    SPLIT_NAME,
                    MOMENTUM_NAME,
                    LAGRANGIAN_SPLIT_NAME,
                    CHRISTOFFEL_NAME,
                    RATE_TANGENT_NAME
                ],
                "{file}"
            );
            let plain = |m: Vec<Vec<Id>>| Staged::plain(m.into_iter().flatten().collect());
            let lagrangian = dy.lagrangian.differentiable;
            let built = [
                Some(dy.coriolis_matrix_staged_split(&mut cx, &low)),
                Some(dy.coriolis_matrix_tangent(&mut cx, &low)),
                lagrangian.then(|| plain(dy.lagrangian.coriolis_matrix_split(&mut cx, &low))),
                lagrangian.then(|| plain(dy.lagrangian.coriolis_matrix_christoffel(&mut cx, &low))),
                Some(dy.coriolis_matrix_rate_tangent(&mut cx, &low)),
            ];
            for (form, st) in choice.forms.iter().zip(&built) {
                match (form.count, st) {
                    (Count::Emitted(c), Some(st)) => {
                        assert_eq!(st.shared_op_count(&mut cx), c, "{file}: {}", form.name)
                    }
                    (Count::Unshared(c), Some(st)) => assert_eq!(st.op_count(&cx), c, "{file}: {}", form.name),
                    (Count::NotFormed(_), None) => {}
                    (count, _) => panic!("{file}: {}: {count:?}", form.name),
                }
            }
            // chain7's Lagrangian mass matrix is too large to differentiate
            assert_eq!(lagrangian, file != "chain7.toml");
            let emitted = built[choice.emitted].as_ref().expect("a formed form");
            let least = choice.forms.iter().filter_map(|f| f.ops()).map(|c| c.cost()).min();
            assert_eq!(choice.used().ops().map(|c| c.cost()), least, "{file}");
            assert_eq!(choice.value.values, emitted.values, "{file}");
        }
    }
}
