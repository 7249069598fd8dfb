//! The names table of a model module's docs: what each kind of local name
//! in the kernel bodies stands for (temporaries, `sin`/`cos` names, the
//! prefixes of bound intermediates such as `id_`, `cr_`, `ldl_`), and the
//! section comment each group of stages gets.

use super::names::temp_names;
use crate::kernel::names::{is_temporary_name, temp_base};
use crate::kernel::{Arg, Kernel};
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

/// The names table entry and the section comment of a bound intermediate,
/// from its name's prefix (as the derivations in `mechanics` and `derive`
/// build them); `None` for a name of no known kind. `coords` names the
/// coordinates in the section comments (`q[2]` is `q3` for a PUMA).
pub(super) fn name_group(name: &str, coords: &[&str]) -> Option<(&'static str, String)> {
    const FIXED: [(&str, &str, &str); 11] = [
        ("fk_", DOC_FK, "fk_: frame poses, link by link"),
        ("id_", DOC_ID, "id_: Newton-Euler pass, D qdd + C qd + G"),
        ("bi_", DOC_BI, "bi_: Newton-Euler pass, C qd + G"),
        ("cq_", DOC_CQ, "cq_: Newton-Euler pass, C qd"),
        ("g_", DOC_G, "g_: Newton-Euler pass, G"),
        ("p_", DOC_P, "p_: Newton-Euler pass, momentum D qd"),
        ("cr_", DOC_CR, "cr_: composite-rigid-body algorithm, D"),
        ("dt_", DOC_DT, "dt_: time derivatives"),
        ("ldl_", DOC_LDL, "ldl_: LDL^T factorisation and solve"),
        ("a_", DOC_A, "a_: J_v J_v^T + lambda^2 I"),
        ("ten_", DOC_TEN, "ten_: tension map"),
    ];
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    // `<p><digits>_<rest>` -> digits
    let numbered = |p: &str| -> Option<String> {
        let (d, _) = name.strip_prefix(p)?.split_once('_')?;
        digits(d).then(|| d.to_string())
    };
    for (p, doc, label) in FIXED {
        if name.starts_with(p) {
            return Some((doc, label.to_string()));
        }
    }
    let coord = |i: &str| {
        let named = i.parse::<usize>().ok().and_then(|i| coords.get(i));
        named.map_or_else(|| format!("q[{i}]"), |c| c.to_string())
    };
    if let Some(i) = numbered("dd") {
        return Some((DOC_DD, format!("dd{i}_: derivatives along {}", coord(&i))));
    }
    if let Some(k) = numbered("tq") {
        return Some((DOC_TQ, format!("tq{k}_: Newton-Euler tangents along {}", coord(&k))));
    }
    if let Some(k) = numbered("tv") {
        return Some((
            DOC_TQ,
            format!("tv{k}_: Newton-Euler tangents along the rate of {}", coord(&k)),
        ));
    }
    if name.starts_with("rg_") {
        return Some((DOC_RG, "rg_: regressor pass".into()));
    }
    if let Some(j) = numbered("y") {
        return Some((DOC_RG, format!("y{j}_: regressor column {j}")));
    }
    if name.starts_with("he_") {
        return Some((DOC_HE, "he_: frame velocities".into()));
    }
    if name.strip_prefix("fd_qdd").is_some_and(digits) {
        return Some((DOC_FDQDD, "fd_qdd: forward dynamics qdd".into()));
    }
    if let Some(j) = numbered("dq") {
        return Some((DOC_DQ, format!("dq{j}_: momentum derivatives along {}", coord(&j))));
    }
    if let Some((a, b)) = name.strip_prefix("ddot").and_then(|r| r.split_once('_')) {
        if digits(a) && digits(b) {
            return Some((DOC_DDOT, "ddot, dp_dq: dD/dt and d(D qd)/dq".into()));
        }
    }
    if let Some((a, b)) = name.strip_prefix("dp").and_then(|r| r.split_once("_dq")) {
        if digits(a) && digits(b) {
            // bound in the same stage as `ddot<k>_<j>`: the same section
            return Some((DOC_DPDQ, "ddot, dp_dq: dD/dt and d(D qd)/dq".into()));
        }
    }
    if let Some(j) = numbered("m") {
        return Some((DOC_M, format!("m{j}_: Newton-Euler pass, column {j} of D")));
    }
    let system = name
        .strip_prefix('d')
        .and_then(|r| r.split_once('_'))
        .is_some_and(|(a, b)| digits(a) && digits(b))
        || name.strip_prefix('b').is_some_and(digits);
    if system {
        return Some((DOC_SYS, "D and tau - C qd - G - F for the solve".into()));
    }
    if name.starts_with("jv_") || name.starts_with("lq_") {
        return Some((DOC_JV, "jv_, lq_: J_v and L".into()));
    }
    if ["kappa_", "phi_", "len_"].iter().any(|p| name.starts_with(p)) {
        return Some((DOC_CONF, "segment configuration".into()));
    }
    None
}

/// The doc lines of a model module's names table: what each kind of local
/// name in `kernels` stands for, only the kinds that occur, each once.
pub fn names_doc(cx: &Ctx, kernels: &[Kernel]) -> Vec<String> {
    let mut bases: Vec<&str> = Vec::new();
    let (mut plain, mut staged, mut trig, mut ne) = (false, false, false, false);
    let mut groups: Vec<&'static str> = Vec::new();
    let mut entries: Vec<String> = Vec::new();
    let mut rates: Vec<&str> = Vec::new();
    let mut other: Vec<String> = Vec::new();
    for k in kernels {
        let l = k.lower(cx);
        let base = temp_base(cx, k);
        let names = temp_names(cx, k, &l);
        let n = l.stages.len();
        for prog in &names {
            for t in prog {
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
                match name_group(name, &[]) {
                    Some((doc, _)) => {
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
    fn names_of_each_kind_have_their_entry_and_section() {
        let coords = ["q1", "q2"];
        let group = |name: &str| name_group(name, &coords);
        assert_eq!(group("fk_link1_r01").map(|g| g.0), Some(DOC_FK));
        assert_eq!(group("m1_base_fx").map(|g| g.0), Some(DOC_M));
        assert_eq!(group("d0_1").map(|g| g.0), Some(DOC_SYS));
        assert_eq!(group("b1").map(|g| g.0), Some(DOC_SYS));
        assert_eq!(group("dp0_dq1").map(|g| g.0), Some(DOC_DPDQ));
        assert_eq!(group("ddot0_1").map(|g| g.0), Some(DOC_DDOT));
        assert_eq!(group("kappa_seg").map(|g| g.0), Some(DOC_CONF));
        // the section comment names the coordinate
        assert_eq!(
            group("dd1_fk_link1_px").map(|g| g.1),
            Some("dd1_: derivatives along q2".into())
        );
        assert_eq!(
            name_group("dq3_p_link_fx", &coords).map(|g| g.1),
            Some("dq3_: momentum derivatives along q[3]".into())
        );
        assert_eq!(group("elbow"), None);
        assert_eq!(group("dx_1"), None);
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
