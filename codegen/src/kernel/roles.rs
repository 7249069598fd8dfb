//! The role of a stage: what its bound intermediates compute (a
//! Newton-Euler pass, the tangents along one coordinate, a factorisation,
//! ...), typed, for the sections of a [`super::program::KernelProgram`]
//! and the names table of the generated docs.
//!
//! The derivations in `mechanics` and `derive` name every intermediate
//! they bind with a prefix that says what it is (`id_` for the inverse
//! dynamics pass, `tq<k>_` for its tangent along `q[k]`, `ldl_` for the
//! solve, ...), because those names are what a reader of the generated
//! code sees. [`Role::of`] is the one place that reads them: back ends see
//! a [`Role`], never a prefix.

/// Which Newton-Euler pass a stage is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NePass {
    /// `id_`: `D qdd + C qd + G`.
    Full,
    /// `bi_`: the bias `C qd + G`.
    Bias,
    /// `cq_`: `C qd`.
    Coriolis,
    /// `g_`: `G`.
    Gravity,
    /// `p_`: the momentum `D qd`.
    Momentum,
}

/// What a stage's bound intermediates compute. The `String`s are the
/// decimal index the intermediate's name carries (`3` in `tq3_`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// `fk_`: frame poses, link by link.
    FramePoses,
    /// A Newton-Euler pass.
    Pass(NePass),
    /// `m<j>_`: the Newton-Euler pass for column `j` of `D`.
    MassColumn(String),
    /// `cr_`: the composite-rigid-body algorithm for `D`.
    Composite,
    /// `dt_`: time derivatives.
    TimeDerivatives,
    /// `ldl_`: the `LDL^T` factorisation and solve.
    Factorisation,
    /// `a_`: `J_v J_v^T + lambda^2 I`.
    DampedGram,
    /// `ten_`: the tension map.
    TensionMap,
    /// `dd<i>_`: forward-mode derivatives along `q[i]` (a tangent).
    Derivatives(String),
    /// `tq<k>_` (`rate`: `tv<k>_`): Newton-Euler tangents along `q[k]`
    /// (along `qd[k]`).
    Tangents {
        /// The coordinate's index.
        coord: String,
        /// Along the rate `qd[k]` rather than `q[k]`.
        rate: bool,
    },
    /// `rg_`: the regressor's Newton-Euler pass.
    RegressorPass,
    /// `y<j>_`: the regressor's column `j`.
    RegressorColumn(String),
    /// `he_`: frame velocities.
    FrameVelocities,
    /// `fd_qdd<i>`: the forward dynamics' `qdd`.
    ForwardQdd,
    /// `dq<j>_`: momentum derivatives along `q[j]` (a tangent).
    MomentumDerivatives(String),
    /// `ddot<k>_<j>`: the entries of `dD/dt`.
    MassRate,
    /// `dp<k>_dq<j>`: `d(D qd)/dq`, bound beside `dD/dt`.
    MomentumJacobian,
    /// `d<i>_<j>`, `b<i>`: the system the `LDL^T` solve works on.
    System,
    /// `jv_`, `lq_`: `J_v` and the actuator Jacobian `L`.
    Jacobians,
    /// `kappa_`, `phi_`, `len_`: a soft segment's configuration.
    SegmentConfiguration,
}

impl Role {
    /// The role of a stage whose first intermediate is called `name`;
    /// `None` for a name of no known kind.
    pub(crate) fn of(name: &str) -> Option<Role> {
        const FIXED: [(&str, Role); 11] = [
            ("fk_", Role::FramePoses),
            ("id_", Role::Pass(NePass::Full)),
            ("bi_", Role::Pass(NePass::Bias)),
            ("cq_", Role::Pass(NePass::Coriolis)),
            ("g_", Role::Pass(NePass::Gravity)),
            ("p_", Role::Pass(NePass::Momentum)),
            ("cr_", Role::Composite),
            ("dt_", Role::TimeDerivatives),
            ("ldl_", Role::Factorisation),
            ("a_", Role::DampedGram),
            ("ten_", Role::TensionMap),
        ];
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        // `<p><digits>_<rest>` -> digits
        let numbered = |p: &str| -> Option<String> {
            let (d, _) = name.strip_prefix(p)?.split_once('_')?;
            digits(d).then(|| d.to_string())
        };
        if let Some((_, role)) = FIXED.iter().find(|(p, _)| name.starts_with(p)) {
            return Some(role.clone());
        }
        if let Some(i) = numbered("dd") {
            return Some(Role::Derivatives(i));
        }
        if let Some(k) = numbered("tq") {
            return Some(Role::Tangents { coord: k, rate: false });
        }
        if let Some(k) = numbered("tv") {
            return Some(Role::Tangents { coord: k, rate: true });
        }
        if name.starts_with("rg_") {
            return Some(Role::RegressorPass);
        }
        if let Some(j) = numbered("y") {
            return Some(Role::RegressorColumn(j));
        }
        if name.starts_with("he_") {
            return Some(Role::FrameVelocities);
        }
        if name.strip_prefix("fd_qdd").is_some_and(digits) {
            return Some(Role::ForwardQdd);
        }
        if let Some(j) = numbered("dq") {
            return Some(Role::MomentumDerivatives(j));
        }
        let pair = |rest: Option<(&str, &str)>| rest.is_some_and(|(a, b)| digits(a) && digits(b));
        if pair(name.strip_prefix("ddot").and_then(|r| r.split_once('_'))) {
            return Some(Role::MassRate);
        }
        if pair(name.strip_prefix("dp").and_then(|r| r.split_once("_dq"))) {
            return Some(Role::MomentumJacobian);
        }
        if let Some(j) = numbered("m") {
            return Some(Role::MassColumn(j));
        }
        if pair(name.strip_prefix('d').and_then(|r| r.split_once('_'))) || name.strip_prefix('b').is_some_and(digits) {
            return Some(Role::System);
        }
        if name.starts_with("jv_") || name.starts_with("lq_") {
            return Some(Role::Jacobians);
        }
        if ["kappa_", "phi_", "len_"].iter().any(|p| name.starts_with(p)) {
            return Some(Role::SegmentConfiguration);
        }
        None
    }

    /// Whether the stage is a per-coordinate tangent section of a pass
    /// (what [`super::outline`] may move into a function of its own).
    pub(crate) fn is_tangent(&self) -> bool {
        matches!(
            self,
            Role::Derivatives(_) | Role::Tangents { .. } | Role::MomentumDerivatives(_)
        )
    }

    /// The prefix of a tangent section's names without its `_` (`tq3`),
    /// which names the function it is outlined into.
    pub(crate) fn tag(&self) -> Option<String> {
        match self {
            Role::Derivatives(i) => Some(format!("dd{i}")),
            Role::Tangents { coord, rate: false } => Some(format!("tq{coord}")),
            Role::Tangents { coord, rate: true } => Some(format!("tv{coord}")),
            Role::MomentumDerivatives(j) => Some(format!("dq{j}")),
            _ => None,
        }
    }

    /// The section title of a stage of this role; `coords` names the
    /// coordinates (`q[2]` is `q3` for a PUMA, `q[2]` where none is given).
    pub(crate) fn title(&self, coords: &[&str]) -> String {
        let coord = |i: &str| {
            let named = i.parse::<usize>().ok().and_then(|i| coords.get(i));
            named.map_or_else(|| format!("q[{i}]"), |c| c.to_string())
        };
        match self {
            Role::FramePoses => "fk_: frame poses, link by link".into(),
            Role::Pass(NePass::Full) => "id_: Newton-Euler pass, D qdd + C qd + G".into(),
            Role::Pass(NePass::Bias) => "bi_: Newton-Euler pass, C qd + G".into(),
            Role::Pass(NePass::Coriolis) => "cq_: Newton-Euler pass, C qd".into(),
            Role::Pass(NePass::Gravity) => "g_: Newton-Euler pass, G".into(),
            Role::Pass(NePass::Momentum) => "p_: Newton-Euler pass, momentum D qd".into(),
            Role::MassColumn(j) => format!("m{j}_: Newton-Euler pass, column {j} of D"),
            Role::Composite => "cr_: composite-rigid-body algorithm, D".into(),
            Role::TimeDerivatives => "dt_: time derivatives".into(),
            Role::Factorisation => "ldl_: LDL^T factorisation and solve".into(),
            Role::DampedGram => "a_: J_v J_v^T + lambda^2 I".into(),
            Role::TensionMap => "ten_: tension map".into(),
            Role::Derivatives(i) => format!("dd{i}_: derivatives along {}", coord(i)),
            Role::Tangents { coord: k, rate: false } => format!("tq{k}_: Newton-Euler tangents along {}", coord(k)),
            Role::Tangents { coord: k, rate: true } => {
                format!("tv{k}_: Newton-Euler tangents along the rate of {}", coord(k))
            }
            Role::RegressorPass => "rg_: regressor pass".into(),
            Role::RegressorColumn(j) => format!("y{j}_: regressor column {j}"),
            Role::FrameVelocities => "he_: frame velocities".into(),
            Role::ForwardQdd => "fd_qdd: forward dynamics qdd".into(),
            Role::MomentumDerivatives(j) => format!("dq{j}_: momentum derivatives along {}", coord(j)),
            Role::MassRate | Role::MomentumJacobian => "ddot, dp_dq: dD/dt and d(D qd)/dq".into(),
            Role::System => "D and tau - C qd - G - F for the solve".into(),
            Role::Jacobians => "jv_, lq_: J_v and L".into(),
            Role::SegmentConfiguration => "segment configuration".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_each_kind_have_their_role_and_title() {
        let coords = ["q1", "q2"];
        let title = |name: &str| Role::of(name).map(|r| r.title(&coords));
        assert_eq!(Role::of("fk_link1_r01"), Some(Role::FramePoses));
        assert_eq!(Role::of("m1_base_fx"), Some(Role::MassColumn("1".into())));
        assert_eq!(Role::of("d0_1"), Some(Role::System));
        assert_eq!(Role::of("b1"), Some(Role::System));
        assert_eq!(Role::of("dp0_dq1"), Some(Role::MomentumJacobian));
        assert_eq!(Role::of("ddot0_1"), Some(Role::MassRate));
        assert_eq!(Role::of("kappa_seg"), Some(Role::SegmentConfiguration));
        assert_eq!(Role::of("fd_qdd2"), Some(Role::ForwardQdd));
        // the title names the coordinate, or its index where none is given
        assert_eq!(title("dd1_fk_link1_px").as_deref(), Some("dd1_: derivatives along q2"));
        assert_eq!(
            title("dq3_p_link_fx").as_deref(),
            Some("dq3_: momentum derivatives along q[3]")
        );
        assert_eq!(
            title("tv0_id_link_fx").as_deref(),
            Some("tv0_: Newton-Euler tangents along the rate of q1")
        );
        assert_eq!(Role::of("elbow"), None);
        assert_eq!(Role::of("dx_1"), None);
    }

    #[test]
    fn tangent_sections_are_those_along_one_coordinate() {
        for (name, tag) in [("tq3_a", "tq3"), ("tv0_a", "tv0"), ("dd12_a", "dd12"), ("dq1_a", "dq1")] {
            let r = Role::of(name).unwrap();
            assert!(r.is_tangent(), "{name}");
            assert_eq!(r.tag().as_deref(), Some(tag));
        }
        for name in ["dt_a", "id_a", "ldl_x0", "cr_link_m"] {
            let r = Role::of(name).unwrap();
            assert!(!r.is_tangent(), "{name}");
            assert_eq!(r.tag(), None);
        }
    }
}
