//! The names table of a model module's docs: what each kind of local name
//! in the kernel bodies stands for (temporaries, `sin`/`cos` names, the
//! bound intermediates of each stage role, such as `id_`, `cr_`, `ldl_`).

use crate::kernel::names::{is_temporary_name, temp_base};
use crate::kernel::program::{KernelProgram, StmtKind};
use crate::kernel::roles::{NePass, Role};
use crate::kernel::Arg;
use crate::sym::Ctx;

/// Entries of the names table ([`names_doc`]), one per kind of name.
const DOC_TEMP: &str = "common subexpressions (CSE temporaries), in evaluation order";
const DOC_STAGE_TEMP: &str =
    "common subexpressions of a staged kernel's stage `k` (its stages that have such temporaries, \
     counted from 0): it computes its named intermediates stage by stage, each from the inputs and earlier stages, \
     and the outputs last";
const DOC_TRIG: &str = "`sin` and `cos` of `<x>`, a coordinate or other symbol (`s_q1 = sin(q1)`) or a sum of \
     symbols (`c_q2_q3 = cos(q2 + q3)`)";
const DOC_NE: &str = "Newton-Euler intermediates are per frame, in the frame's coordinates: `<frame>_r<i><j>` \
     entries of its rotation from its parent, `<frame>_w<x|y|z>` its angular velocity, `_dw*` its angular \
     acceleration, `_u*` the acceleration of its origin in the parent's axes and `_a*` the same in its own \
     (gravity enters as an acceleration of the base in passes with `G`), `_fb*` and `_iw*` its body's inertial \
     force and `I w`, `_f*` and `_n*` the force and the moment (about the origin) its parent exerts on it \
     through its joint, `_rf*` that force in the parent's axes and `_m*` the moment plus `p* x f`";
const DOC_FK: &str = "`fk_<frame>_r<i><j>`, `fk_<frame>_p<x|y|z>`: rotation entries and origin of `<frame>` in \
     the base frame, composed link by link";
const DOC_ID: &str = "`id_`: Newton-Euler pass for `D qdd + C qd + G`";
const DOC_BI: &str = "`bi_`: Newton-Euler pass for the bias `C qd + G` (`qdd = 0`)";
const DOC_CQ: &str = "`cq_`: Newton-Euler pass for `C qd` (`qdd = 0`, no gravity)";
const DOC_G: &str = "`g_`: Newton-Euler pass for `G` (`qd = qdd = 0`)";
const DOC_P: &str = "`p_`: Newton-Euler pass for the momentum `D qd` (zero velocity, `qdd = qd`, no gravity)";
const DOC_M: &str = "`m<j>_`: Newton-Euler pass for column `j` of `D` (`qd = 0`, `qdd = e_j`, no gravity)";
const DOC_CR: &str = "`cr_`: composite-rigid-body algorithm for `D`: `cr_<frame>_m`, `cr_<frame>_h<x|y|z>`, \
     `cr_<frame>_i<ab>` the mass, first moment `m c` and rotational inertia about the origin of the composite \
     body at `<frame>` (the frame and everything outboard of it); `cr_<frame>_<k>_n*`, `_f*` the force `I^c S` \
     of its `k`-th joint column, and `cr_<frame>_<k>_<ancestor>_n*`, `_f*` that force carried to an ancestor";
const DOC_DD: &str = "`dd<i>_<x>`: derivative of intermediate `<x>` along `q[i]` (forward mode); \
     `dd<i>_<k>_<j>` is `dD[k][j] / dq[i]`";
const DOC_DT: &str = "`dt_<x>`: time derivative of intermediate `<x>` (along `qd`)";
const DOC_DDOT: &str = "`ddot<k>_<j>`: the entries of `dD/dt`";
const DOC_DQ: &str = "`dq<j>_<x>`: derivative along `q[j]` of momentum-pass intermediate `<x>`";
const DOC_TQ: &str = "`tq<k>_<x>`, `tv<k>_<x>`: derivative of Newton-Euler intermediate `<x>` along `q[k]` \
     and along `qd[k]` (forward mode)";
const DOC_RG: &str = "`rg_`: Newton-Euler pass of the regressor, the bodies' parameters as symbols; `y<j>_<x>`: \
     its intermediate `<x>` per unit of standard parameter `j` (forward mode)";
const DOC_HE: &str = "`he_<frame>_w*`, `he_<frame>_v*`: angular velocity and origin velocity of `<frame>`, in \
     its own axes (the velocity pass of the energy regressor)";
const DOC_FDQDD: &str = "`fd_qdd<i>`: the forward dynamics' `qdd`, at which `d tau / d(q, qd)` is taken";
const DOC_DPDQ: &str = "`dp<k>_dq<j>`: `d(D qd)[k] / dq[j]`";
const DOC_SYS: &str = "`d<i>_<j>`, `b<i>`: the entries of `D` (upper triangle) and of `tau - C qd - G - F(qd)`, \
     the system the `LDL^T` solve works on";
const DOC_LDL: &str = "`ldl_`: the `LDL^T` solve: `ldl_d<j>` the pivots and `ldl_r<j>` their reciprocals, \
     `ldl_l<i>_<j>` the entries of the unit lower triangle `L`, `ldl_y<i>` the solution of `L y = b` and \
     `ldl_x<i>` of `L^T x = diag(ldl_r) y` (`x = qdd`); kernels that solve for several right-hand sides name \
     them `ldl_y<tag><i>`, `ldl_x<tag><i>` with the tag `q<k>_` or `v<k>_` (column `k` of `-d tau / dq` or \
     `-d tau / dqd`) or `e<k>_` (column `k` of the identity)";
const DOC_JV: &str = "`jv_<r>_<c>`, `lq_<r>_<c>`: the entries of the position Jacobian `J_v` of the frame \
     origin and of the actuator Jacobian `L = dl/dq`";
const DOC_TEN: &str = "`ten_`: the tension map: `ten_a_<k>_<i>` the entries of `A = -L^T`, `ten_b_<k>` of \
     `J_v^T F`, `ten_n_<i>` the null vector of `A` (signed maximal minors), `ten_m_<r><c>` of `A A^T`, `ten_d` its \
     determinant `|n|^2`, `ten_regular` and `ten_singular` the rank guard and its complement, `ten_y_<r>` \
     `(A A^T)^-1 J_v^T F`, `ten_k` the null vector's scale, `ten_t0_<i>` the minimum-norm tensions, `ten_nu_<i>` \
     the unit null vector, `ten_margin`, `ten_closed`, `ten_open2` the force-closure test; `ten_det` is `det A` \
     (square case)";
const DOC_A: &str = "`a_<r><c>`: the entries of `J_v J_v^T + lambda^2 I`";
const DOC_CONF: &str = "`kappa_<segment>`, `phi_<segment>`, `len_<segment>`: the segment's curvature, bending \
     plane and length from the inverse map";

/// The names table entry of a stage role.
fn doc(role: &Role) -> &'static str {
    match role {
        Role::FramePoses => DOC_FK,
        Role::Pass(NePass::Full) => DOC_ID,
        Role::Pass(NePass::Bias) => DOC_BI,
        Role::Pass(NePass::Coriolis) => DOC_CQ,
        Role::Pass(NePass::Gravity) => DOC_G,
        Role::Pass(NePass::Momentum) => DOC_P,
        Role::MassColumn(_) => DOC_M,
        Role::Composite => DOC_CR,
        Role::TimeDerivatives => DOC_DT,
        Role::Factorisation => DOC_LDL,
        Role::DampedGram => DOC_A,
        Role::TensionMap => DOC_TEN,
        Role::Derivatives(_) => DOC_DD,
        Role::Tangents { .. } => DOC_TQ,
        Role::RegressorPass | Role::RegressorColumn(_) => DOC_RG,
        Role::FrameVelocities => DOC_HE,
        Role::ForwardQdd => DOC_FDQDD,
        Role::MomentumDerivatives(_) => DOC_DQ,
        Role::MassRate => DOC_DDOT,
        Role::MomentumJacobian => DOC_DPDQ,
        Role::System => DOC_SYS,
        Role::Jacobians => DOC_JV,
        Role::SegmentConfiguration => DOC_CONF,
    }
}

/// The doc lines of a model module's names table: what each kind of local
/// name in `kernels` stands for, only the kinds that occur, each once.
pub(crate) fn names_doc(cx: &Ctx, programs: &[KernelProgram]) -> Vec<String> {
    let mut bases: Vec<&str> = Vec::new();
    let (mut plain, mut staged, mut trig, mut ne) = (false, false, false, false);
    let mut groups: Vec<&'static str> = Vec::new();
    let mut entries: Vec<String> = Vec::new();
    let mut rates: Vec<&str> = Vec::new();
    let mut other: Vec<String> = Vec::new();
    for prog in programs {
        let (k, l) = (prog.kernel, &prog.lowered);
        let base = temp_base(cx, k);
        let n = l.stages.len();
        for st in &prog.stmts {
            if !matches!(st.kind, StmtKind::Temp { .. } | StmtKind::SinCos { .. }) {
                continue;
            }
            for t in st.defs.iter().map(|&v| &prog.vars[v]) {
                if is_temporary_name(t, base) {
                    if n == 0 {
                        plain = true;
                    } else {
                        staged = true;
                    }
                    if !bases.contains(&base) {
                        bases.push(base);
                    }
                } else {
                    trig = true;
                }
            }
        }
        for (bindings, _) in &l.stages {
            for &b in bindings {
                let name = cx.sym_name(b);
                match Role::of(name).as_ref().map(doc) {
                    Some(doc) => {
                        ne |= [DOC_ID, DOC_BI, DOC_CQ, DOC_G, DOC_P, DOC_M, DOC_RG].contains(&doc);
                        if !groups.contains(&doc) {
                            groups.push(doc);
                        }
                    }
                    None => {
                        if !other.iter().any(|o| o == name) {
                            other.push(name.to_string());
                        }
                    }
                }
            }
        }
        for a in &k.args {
            let Arg::Array { name, syms, .. } = a else { continue };
            if name == "q" {
                continue;
            }
            if let Some(&r) = ["qd", "qdd", "tau"].iter().find(|r| **r == name) {
                if !rates.contains(&r) {
                    rates.push(r);
                }
                continue;
            }
            let list: Vec<String> = syms.iter().map(|&s| format!("`{}`", cx.sym_name(s))).collect();
            let e = match list.as_slice() {
                [one] => format!("{one}: the entry of `{name}`"),
                _ => format!("{}: the entries of `{name}`", list.join(", ")),
            };
            if !entries.contains(&e) {
                entries.push(e);
            }
        }
    }
    let mut out = vec!["Names in the kernel bodies:".to_string(), String::new()];
    let others: Vec<&str> = bases.iter().copied().filter(|&b| b != "t").collect();
    if plain {
        out.push(format!("- `t<k>`: {DOC_TEMP}."));
    }
    if staged {
        out.push(format!("- `s<k>_t<j>`: {DOC_STAGE_TEMP}."));
    }
    if !others.is_empty() {
        out.push(format!(
            "- `{}` in place of `t` in the names above: in kernels where a name of the model has the form `t<k>`.",
            others.join("`, `")
        ));
    }
    if trig {
        out.push(format!("- `s_<x>`, `c_<x>`: {DOC_TRIG}."));
    }
    if !rates.is_empty() {
        rates.sort_by_key(|r| ["qd", "qdd", "tau"].iter().position(|x| x == r));
        let suffix = |r: &str| match r {
            "qd" => "`<q>_d`",
            "qdd" => "`<q>_dd`",
            _ => "`<q>_tau`",
        };
        let names: Vec<&str> = rates.iter().map(|r| suffix(r)).collect();
        let args: Vec<String> = rates.iter().map(|r| format!("`{r}`")).collect();
        out.push(format!(
            "- {}: the {} of {} for coordinate `<q>`.",
            names.join(", "),
            if rates.len() == 1 { "entry" } else { "entries" },
            args.join(", ")
        ));
    }
    out.extend(entries.iter().map(|e| format!("- {e}.")));
    // in the order of the derivations: kinematics, Newton-Euler passes, CRBA, derivatives, solve
    const ORDER: [&str; 22] = [
        DOC_FK, DOC_NE, DOC_ID, DOC_BI, DOC_CQ, DOC_G, DOC_P, DOC_M, DOC_CR, DOC_DD, DOC_DT, DOC_DDOT, DOC_DQ,
        DOC_DPDQ, DOC_SYS, DOC_LDL, DOC_FDQDD, DOC_TQ, DOC_RG, DOC_JV, DOC_A, DOC_CONF,
    ];
    if ne {
        groups.push(DOC_NE);
    }
    groups.sort_by_key(|g| ORDER.iter().position(|o| o == g));
    out.extend(groups.iter().map(|g| format!("- {g}.")));
    if !other.is_empty() {
        let list: Vec<String> = other.iter().take(8).map(|o| format!("`{o}`")).collect();
        let more = if other.len() > 8 { ", ..." } else { "" };
        out.push(format!("- {}{more}: other named intermediates.", list.join(", ")));
    }
    if out.len() == 2 {
        return Vec::new();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_role_has_its_entry() {
        for (name, entry) in [
            ("fk_link1_r01", DOC_FK),
            ("m1_base_fx", DOC_M),
            ("d0_1", DOC_SYS),
            ("b1", DOC_SYS),
            ("dp0_dq1", DOC_DPDQ),
            ("ddot0_1", DOC_DDOT),
            ("kappa_seg", DOC_CONF),
            ("y3_link_fx", DOC_RG),
            ("tv1_id_link_fx", DOC_TQ),
        ] {
            assert_eq!(Role::of(name).as_ref().map(doc), Some(entry), "{name}");
        }
    }

    /// Every bound intermediate of the models has a known kind: the names
    /// table of no module of the committed generated crate (which
    /// `modelc generate --check models/` keeps up to date) lists "other
    /// named intermediates". (Deriving the models here would need the
    /// `derive` layer, which `emit` may not use.)
    #[test]
    fn every_bound_intermediate_of_the_models_has_a_known_kind() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/src");
        let mut tables = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let path = e.unwrap().path();
            // each entry of the table on one line, as emitted (the docs are wrapped)
            let text = super::super::unwrap_docs(&std::fs::read_to_string(&path).unwrap());
            tables += text.matches("/// Names in the kernel bodies:").count();
            let other = text.lines().find(|l| l.ends_with(": other named intermediates."));
            assert!(
                other.is_none(),
                "{}: {}",
                path.display(),
                other.unwrap_or_default().trim()
            );
        }
        assert!(tables > 0, "no names table under {}", dir.display());
    }
}
