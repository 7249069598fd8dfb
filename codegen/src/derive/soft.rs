//! Kernels of soft segments: the backbone shape `shape_<frame>`, cable
//! lengths, actuator Jacobians, damped-least-squares cable steps, the
//! three-cable inverse map and its Jacobians, pressure equilibria,
//! pressure forces and concentric-tube curvatures.

use super::ArgSet;
use crate::kernel::{Arg, Kernel, Shape, Stage, Staged};
use crate::mechanics::kinematics::Kinematics;
use crate::mechanics::linalg::Pose;
use crate::mechanics::lower::{frame_ident, Lowering};
use crate::mechanics::{dls, soft_actuation, soft_kinematics};
use crate::sym::{Ctx, Id, SymId};
use model_dsl::Transform;

/// For every soft frame listed in `fk`: its backbone shape `shape_<frame>(q, s)`
/// and, when it has cables, `cable_lengths_<frame>(q)`.
pub(crate) fn shape_and_actuation_kernels(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    set: &ArgSet,
    kernels: &mut Vec<Kernel>,
) {
    let model = low.model;
    for &f in &model.outputs.fk {
        let frame = &model.frames[f.0];
        let Transform::Soft(seg) = &frame.transform else {
            continue;
        };
        let fname = frame_ident(&frame.name);
        let s_sym = cx.internal_symbol("s_arc");
        let s = cx.sym_expr(s_sym);
        let piece = soft_kinematics::arc_pose(cx, low, seg, Some(s));
        let parent = match kin.parent[f.0] {
            Some(p) => kin.world[p],
            None => Pose::identity(cx),
        };
        let p = parent.point(cx, &piece.p);
        kernels.push(Kernel {
            name: format!("shape_{fname}"),
            summary: format!(
                "Backbone of soft segment {}: the point at arc length `s` from its base.",
                super::code_span(&frame.name)
            ),
            doc: vec![
                "`arc = [s]`: arc length (m) from the segment's base, `0 <= s <= l` with `l` the current length \
                 (constant curvature along the segment, so `s = l` is the frame origin of `fk`). Returns the \
                 position (m) in the base frame. Finite and smooth at zero curvature. Beyond the segment \
                 (`s < 0` or `s > l`) the same constant-curvature arc is continued: the result is the point the \
                 arc would reach, not part of the segment; clamp `s` to `[0, l]` to stay on it."
                    .into(),
                format!("`q`: {}", set.coord_doc),
            ],
            args: set.with_params(vec![
                set.q.clone(),
                Arg::Array {
                    name: "arc".into(),
                    doc: "arc length".into(),
                    syms: vec![s_sym],
                },
            ]),
            shape: Shape::Vector(3),
            label: format!("p_{fname}"),
            stages: vec![],
            exprs: p.to_vec(),
            forms: vec![],
        });
        if let Some(k) = pressure_config_kernel(cx, low, set, &frame.name, seg) {
            kernels.push(k);
        }
        if let Some(k) = tube_curvature_kernel(cx, low, set, &frame.name, seg) {
            kernels.push(k);
        }
        if seg.cables.is_empty() {
            continue;
        }
        if let Some(k) = cable_inverse_kernel(cx, low, set, &frame.name, seg) {
            kernels.extend(cable_inverse_jacobians(cx, low, set, &frame.name, seg, &k));
            kernels.push(k);
        }
        // a cable ending at this segment runs through every soft ancestor
        let path: Vec<(&str, &model_dsl::SoftSegment)> = kin
            .path(f.0)
            .into_iter()
            .filter_map(|k| match &model.frames[k].transform {
                Transform::Soft(sk) => Some((model.frames[k].name.as_str(), sk)),
                _ => None,
            })
            .collect();
        let names: Vec<String> = path.iter().map(|(n, _)| format!("`{n}`")).collect();
        let lens: Vec<Id> = seg
            .cables
            .iter()
            .map(|c| {
                let parts: Vec<Id> = path
                    .iter()
                    .map(|(_, sk)| soft_actuation::cable_length(cx, low, sk, c))
                    .collect();
                cx.sum(&parts)
            })
            .collect();
        let m = lens.len();
        let n = low.n();
        let rates: Vec<Id> = lens
            .iter()
            .flat_map(|&e| low.q.iter().map(move |&s| (e, s)))
            .map(|(e, s)| cx.diff(e, s))
            .collect();
        kernels.push(cable_step_kernel(cx, low, kin, set, f.0, &frame.name, &rates, m));
        kernels.push(Kernel {
            name: format!("cable_jacobian_{fname}"),
            summary: format!(
                "Actuator Jacobian of the {m} cables that end at soft segment {}: `dl_i/dq_k`.",
                super::code_span(&frame.name)
            ),
            doc: vec![
                format!(
                    "Returns `L` ({m} x {n}, row-major): row `i` is the gradient of cable `i`'s length (as in \
                     `cable_lengths_{fname}`) with respect to `q`; `l_dot = L q_dot`. Finite and smooth at zero \
                     curvature (the inverse map's Jacobian is not: `kappa = 0` is a branch point of it)."
                ),
                format!("`q`: {}", set.coord_doc),
            ],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Matrix(m, n),
            label: format!("L_{fname}"),
            stages: vec![],
            exprs: rates,
            forms: vec![],
        });
        kernels.push(Kernel {
            name: format!("cable_lengths_{fname}"),
            summary: format!(
                "Lengths of the {m} cables that end at soft segment {}, summed over the segments they run through.",
                super::code_span(&frame.name)
            ),
            doc: vec![
                format!(
                    "Returns the cable lengths (m), in the order the model file lists them. Each cable at angle \
                     `beta` and radius `r` runs through {} at the same `beta`, `r` (measured in each segment's base \
                     frame: cables routed parallel to the backbone, no twist). Per segment, continuous model \
                     `l_c = l - theta r cos(beta - phi)`; with `n` disks `l_c = 2 n (1/kappa - r cos(beta - phi)) \
                     sin(theta / 2n)` (chords between disks). Finite at zero curvature.",
                    names.join(", ")
                ),
                format!("`q`: {}", set.coord_doc),
            ],
            args: set.with_params(vec![set.q.clone()]),
            shape: Shape::Vector(m),
            label: format!("l_{fname}"),
            stages: vec![],
            exprs: lens,
            forms: vec![],
        });
    }
}

/// `pressure_config_<frame>(pressure)`: the segment's equilibrium
/// configuration under its chamber pressures, without gravity or load
/// ([`soft_actuation::pressure_equilibrium`]).
fn pressure_config_kernel(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    name: &str,
    seg: &model_dsl::SoftSegment,
) -> Option<Kernel> {
    if seg.chambers.is_empty() {
        return None;
    }
    let fname = frame_ident(name);
    let name_doc = super::code_span(name);
    let syms: Vec<SymId> = (1..=seg.chambers.len())
        .map(|k| cx.internal_symbol(&format!("p_{fname}_{k}")))
        .collect();
    let p: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let out = soft_actuation::pressure_equilibrium(cx, low, seg, &p)?;
    let model = low.model;
    let (coords, what) = match &seg.parametrisation {
        model_dsl::SoftParametrisation::KappaPhiL { kappa, phi, length } => (
            std::iter::once(*kappa)
                .chain(std::iter::once(*phi))
                .chain(*length)
                .collect::<Vec<_>>(),
            "`kappa = |b| >= 0` (1/m), `phi = atan2(b_y, b_x)` (rad; meaningless at zero pressure, where \
             `kappa = 0` and atan2 of signed zeros gives 0 or +-pi)",
        ),
        model_dsl::SoftParametrisation::Delta { dx, dy, dl, .. } => (
            std::iter::once(*dx)
                .chain(std::iter::once(*dy))
                .chain(*dl)
                .collect::<Vec<_>>(),
            "`[dx, dy] = d L b` (analytic, exactly 0 at zero pressure)",
        ),
        model_dsl::SoftParametrisation::ConcentricTubes { .. } => return None,
    };
    let names: Vec<String> = coords
        .iter()
        .map(|j| super::code_span(&model.joints[j.0].name))
        .collect();
    let m = seg.chambers.len();
    let k = out.len();
    Some(Kernel {
        name: format!("pressure_config_{fname}"),
        summary: format!(
            "Equilibrium configuration of soft segment {name_doc} under the pressures of its {m} chamber(s), \
             without gravity or external load (Euler-Bernoulli `kappa = M / (E I)`, `M = Psi P`)."
        ),
        doc: vec![
            "`pressure`: gauge pressure (Pa) of each chamber, in file order. A chamber at angle `beta`, radius `r` \
             (its pressure centroid's distance from the backbone) and area `A` does the work `P A l_c` \
             (`l_c = L - r (X cos beta + Y sin beta)`, its centreline length), so the energy \
             `1/2 E I |b|^2 L (+ 1/2 k_e (L - L0)^2) - sum P A l_c` is stationary at the curvature vector \
             `b = -sum P A r (cos beta, sin beta) / (E I)`: the segment bends away from a pressurised chamber with \
             `kappa = Psi P / (E I)`, `Psi = A r`. With a length coordinate, \
             `k_e (L - L0) = sum P A + 1/2 E I |b|^2`. Each chamber is closed, so it loads only its own segment; \
             with gravity or load, solve `gravity(q) = pressure_forces(q, p)` from this starting point."
                .into(),
            format!("Returns {} ({what}).", names.join(", ")),
        ],
        args: set.with_params(vec![Arg::Array {
            name: "pressure".into(),
            doc: "chamber pressures".into(),
            syms,
        }]),
        shape: Shape::Vector(k),
        label: format!("q_{fname}"),
        stages: vec![],
        exprs: out,
        forms: vec![],
    })
}

/// `tube_curvature_<frame>(q) -> [kappa_x, kappa_y, kappa, phi]` for a concentric-tube segment.
fn tube_curvature_kernel(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    name: &str,
    seg: &model_dsl::SoftSegment,
) -> Option<Kernel> {
    let (bx, by) = soft_actuation::tube_curvature(cx, low, seg)?;
    let bx2 = cx.powi(bx, 2);
    let by2 = cx.powi(by, 2);
    let b2 = cx.add(bx2, by2);
    let kappa = cx.sqrt(b2);
    let phi = cx.atan2(by, bx);
    let fname = frame_ident(name);
    let name_doc = super::code_span(name);
    Some(Kernel {
        name: format!("tube_curvature_{fname}"),
        summary: format!("Resulting curvature of the concentric tubes of segment {name_doc}."),
        doc: vec![
            "Tubes `i` of stiffness `k_i = E_i I_i`, precurvature `kappa_i` and angle `th_i` bent to one curvature \
             (no torsion: a tube's angle is the same all along the segment) settle at the minimiser of \
             `1/2 sum k_i |kappa - kappa_i u(th_i)|^2`: `kappa_x = sum k_i kappa_i cos th_i / sum k_i`, \
             `kappa_y = sum k_i kappa_i sin th_i / sum k_i`."
                .into(),
            "Returns `[kappa_x, kappa_y, kappa, phi]`: the curvature vector (1/m, segment base frame), its \
             magnitude `kappa >= 0` and the bending-plane angle `phi = atan2(kappa_y, kappa_x)` (rad; `asin(kappa_y / kappa_x)`, \
             as sometimes printed, loses the quadrant and is not even bounded). `phi` is \
             undefined where the tubes cancel (`kappa = 0`, atan2 returns 0 there); `fk`, `jacobian` and \
             `shape` use the curvature vector and are smooth there."
                .into(),
            format!("`q`: {}", set.coord_doc),
        ],
        args: set.with_params(vec![set.q.clone()]),
        shape: Shape::Vector(4),
        label: format!("kappa_{fname}"),
        stages: vec![],
        exprs: vec![bx, by, kappa, phi],
        forms: vec![],
    })
}

/// `pressure_forces(q, pressure)`: the generalized forces of every pneumatic
/// chamber of the model, `tau = sum_k P_k A_k dl_k/dq`. `None` without chambers.
pub(crate) fn pressure_forces_kernel(cx: &mut Ctx, low: &Lowering, set: &ArgSet) -> Option<Kernel> {
    let model = low.model;
    let mut syms = Vec::new();
    let mut work = Vec::new();
    let mut names = Vec::new();
    for frame in &model.frames {
        let Transform::Soft(seg) = &frame.transform else {
            continue;
        };
        let fname = frame_ident(&frame.name);
        for (k, c) in seg.chambers.iter().enumerate() {
            let s = cx.internal_symbol(&format!("p_{fname}_{}", k + 1));
            syms.push(s);
            names.push(format!("{} chamber {}", super::code_span(&frame.name), k + 1));
            let p = cx.sym_expr(s);
            let a = low.expr(cx, &c.area);
            let len = soft_actuation::chamber_length(cx, low, seg, c);
            work.push(cx.product(&[p, a, len]));
        }
    }
    if syms.is_empty() {
        return None;
    }
    let w = cx.sum(&work);
    let tau: Vec<Id> = low.q.clone().into_iter().map(|q| cx.diff(w, q)).collect();
    let n = low.n();
    Some(Kernel {
        name: "pressure_forces".into(),
        summary: "Generalized forces of the pneumatic chambers: `tau = d/dq sum_k P_k A_k l_k(q)`.".into(),
        doc: vec![
            format!(
                "`pressure`: gauge pressures (Pa) of {}. Chamber `k` (area `A_k`, radius `r_k`, angle `beta_k`) has \
                 the volume `A_k l_k` with `l_k = L - r_k (X cos beta_k + Y sin beta_k)` its centreline length, so \
                 pressure does the virtual work `P_k A_k dl_k` and `tau = sum_k P_k A_k dl_k/dq` ({n} entries, N m or \
                 N per coordinate). The static equilibrium is `gravity(q) = pressure_forces(q, p)`; the dynamics is \
                 `D qdd + C qd + G = pressure_forces(q, p) + tau_other`.",
                names.join(", ")
            ),
            format!("`q`: {}", set.coord_doc),
        ],
        args: set.with_params(vec![
            set.q.clone(),
            Arg::Array {
                name: "pressure".into(),
                doc: "chamber pressures".into(),
                syms,
            },
        ]),
        shape: Shape::Vector(n),
        label: "tau_p".into(),
        stages: vec![],
        exprs: tau,
        forms: vec![],
    })
}

/// The three-cable inverse map (Jones & Walker 2006) for a `kappa_phi_l` segment with three
/// cables of equal radius `d` at `beta_1`, `beta_1 + 120 deg`, `beta_1 + 240 deg`
/// (continuous model), from this segment's own cable lengths:
/// `l = (l1 + l2 + l3)/3`,
/// `kappa = 2 sqrt(((l1 - l2)^2 + (l1 - l3)^2 + (l2 - l3)^2)/2) / (d (l1 + l2 + l3))`
/// (`l1^2 + l2^2 + l3^2 - l1 l2 - l1 l3 - l2 l3`, written as a sum
/// of squares so rounding cannot make it negative),
/// `phi = atan2(sqrt(3) (l2 + l3 - 2 l1), 3 (l2 - l3)) + beta_1 - 90 deg`
/// (the published formula assumes cable 1 at 90 deg; atan2 keeps the quadrant).
/// `None` when the segment does not have that layout.
fn cable_inverse_kernel(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    name: &str,
    seg: &model_dsl::SoftSegment,
) -> Option<Kernel> {
    if !soft_actuation::three_cable_layout(low.model, seg) {
        return None;
    }
    let syms: Vec<SymId> = (1..=3).map(|i| cx.internal_symbol(&format!("l{i}_cable"))).collect();
    let l: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let [kappa, phi, mean] = soft_actuation::three_cable_inverse(cx, low, seg, &l);
    let fname = frame_ident(name);
    let name_doc = super::code_span(name);
    Some(Kernel {
        name: format!("cable_inverse_{fname}"),
        summary: format!(
            "Configuration `[kappa, phi, l]` of soft segment {name_doc} from its three cable lengths (the inverse map of Jones & Walker 2006)."
        ),
        doc: vec![
            "`lengths`: this segment's own share of the three cable lengths (m), in file order (for a distal \
             segment subtract the proximal segments' shares first). Cables of equal radius `d` at `beta_1`, \
             `beta_1 + 120 deg`, `beta_1 + 240 deg`, continuous model: `l = (l1 + l2 + l3)/3`, \
             `kappa = 2 sqrt(((l1-l2)^2 + (l1-l3)^2 + (l2-l3)^2)/2) / (d (l1 + l2 + l3))`, \
             `phi = atan2(sqrt(3) (l2 + l3 - 2 l1), 3 (l2 - l3)) + beta_1 - 90 deg`."
                .into(),
            "Returns `kappa >= 0` (1/m), `phi` (rad; a bend with negative kappa comes back as `(-kappa, phi + pi)`) \
             and the arc length `l` (m). Straight (equal lengths): `kappa = 0`, `phi = beta_1 - 90 deg`."
                .into(),
        ],
        args: set.with_params(vec![Arg::Array {
            name: "lengths".into(),
            doc: "cable lengths".into(),
            syms,
        }]),
        shape: Shape::Vector(3),
        label: format!("c_{fname}"),
        stages: vec![],
        exprs: vec![kappa, phi, mean],
        forms: vec![],
    })
}

/// The actuator-space Jacobians of a three-cable segment, from its
/// inverse map `q_c = (kappa, phi, l) = f_spec^-1(l_1, l_2, l_3)`:
/// `cable_inverse_jacobian_<frame>` is `J_spec = dq_c/dl` (3 x 3), and
/// `cable_task_jacobian_<frame>` is `J = J_ind J_spec` (6 x 3), the twist of
/// the segment's end frame in its base frame per unit cable-length rate
/// (`J_ind`: the arc's geometric Jacobian with respect to `(kappa, phi, l)`,
/// linear rows then angular, base axes). Both are singular where the cable
/// lengths are equal (`kappa = 0` is a branch point of the inverse map).
fn cable_inverse_jacobians(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    name: &str,
    seg: &model_dsl::SoftSegment,
    inverse: &Kernel,
) -> Vec<Kernel> {
    let Some(Arg::Array { syms, .. }) = inverse.args.first() else {
        return vec![];
    };
    let syms = syms.clone();
    let fname = frame_ident(name);
    let name_doc = super::code_span(name);
    // J_spec
    let jspec: Vec<Id> = inverse
        .exprs
        .iter()
        .flat_map(|&e| syms.iter().map(move |&s| (e, s)))
        .map(|(e, s)| cx.diff(e, s))
        .collect();
    let args = || {
        set.with_params(vec![Arg::Array {
            name: "lengths".into(),
            doc: "cable lengths".into(),
            syms: syms.clone(),
        }])
    };
    let mut out = vec![Kernel {
        name: format!("cable_inverse_jacobian_{fname}"),
        summary: format!(
            "The actuator-space Jacobian `J_spec` of soft segment {name_doc}: `d(kappa, phi, l)/d(l1, l2, l3)`, the derivative of \
             `cable_inverse_{fname}`."
        ),
        doc: vec![
            "`lengths`: this segment's own share of its three cable lengths (m), in file order. Returns the 3 x 3 \
             matrix (row-major; rows `kappa` (1/m), `phi` (rad), `l` (m); columns the cables) with \
             `q_c_dot = J_spec l_dot`. Undefined where the three lengths are equal (`kappa = 0`: the inverse map \
             has a branch point there, `kappa = |...|`); near it the entries grow like `1/kappa`, as the map's do."
                .into(),
        ],
        args: args(),
        shape: Shape::Matrix(3, 3),
        label: format!("Js_{fname}"),
        stages: vec![],
        exprs: jspec.clone(),
        forms: vec![],
    }];
    // J_ind in the bound configuration (kappa_c, phi_c, l_c) of the inverse map
    let qc: Vec<SymId> = ["kappa", "phi", "len"]
        .iter()
        .map(|v| cx.internal_symbol(&format!("{v}_{fname}")))
        .collect();
    let mut stage = vec![];
    for (&s, &e) in qc.iter().zip(&inverse.exprs) {
        stage.push((s, e));
    }
    let Some(jind) = soft_actuation::arc_jacobian_kappa_phi_l(cx, low, seg, &qc) else {
        return out;
    };
    let mut exprs = Vec::with_capacity(18);
    for row in 0..6 {
        for col in 0..3 {
            let t: Vec<Id> = (0..3).map(|k| cx.mul(jind[k][row], jspec[k * 3 + col])).collect();
            exprs.push(cx.sum(&t));
        }
    }
    out.push(Kernel {
        name: format!("cable_task_jacobian_{fname}"),
        summary: format!(
            "The task Jacobian `J = J_ind J_spec` of soft segment {name_doc}: its end frame's twist per unit cable-length rate."
        ),
        doc: vec![
            "`lengths`: this segment's own share of its three cable lengths (m), in file order. Returns the 6 x 3 \
             matrix (row-major; rows: linear velocity (m/s), then angular velocity (rad/s), in the segment's base \
             axes; columns: the cables) of `[v; w] = J l_dot`, with `J_ind` the arc's Jacobian with respect to \
             `(kappa, phi, l)` taken at the configuration of `cable_inverse`. Undefined where the three lengths are \
             equal (`kappa = 0`), like `J_spec`; use `cable_step_<frame>` for control through straight \
             configurations."
                .into(),
        ],
        args: args(),
        shape: Shape::Matrix(6, 3),
        label: format!("Jt_{fname}"),
        stages: vec![Stage { bindings: stage }],
        exprs,
        forms: vec![],
    });
    out
}

/// The inverse step `Delta l = J^+ Delta p` for the cables ending at
/// soft frame `f`, as a damped-least-squares step in the coordinates:
/// `Delta q = J_v^T (J_v J_v^T + lambda^2 I)^-1 Delta p` (`J_v`: the 3 x n
/// position Jacobian of the frame origin), `Delta l = L Delta q` (`L`: the
/// actuator Jacobian `dl/dq`). Staged: `J_v` and `L` entries, then the 3 x 3
/// matrix `A = J_v J_v^T + lambda^2 I`, then `A^-1 Delta p` by the adjugate.
#[allow(clippy::too_many_arguments)]
fn cable_step_kernel(
    cx: &mut Ctx,
    low: &Lowering,
    kin: &Kinematics,
    set: &ArgSet,
    f: usize,
    name: &str,
    rates: &[Id],
    m: usize,
) -> Kernel {
    let n = low.n();
    let fname = frame_ident(name);
    let name_doc = super::code_span(name);
    let (
        _,
        Staged {
            mut stages,
            values: exprs,
        },
    ) = super::kinematics::jacobian(cx, low, kin, model_dsl::FrameId(f));
    let dls::Step {
        dp: dp_syms,
        lambda: lam_sym,
        dl,
    } = dls::step(cx, &mut stages, &exprs, rates, n, m);
    Kernel {
        name: format!("cable_step_{fname}"),
        summary: format!(
            "Damped-least-squares cable step for soft segment {name_doc}: the cable length changes that move its \
             frame origin by `dp`."
        ),
        doc: vec![
            "`dp`: desired displacement of the frame origin (m, base frame); `lambda = [lambda]`: damping \
             (m; `lambda > 0` keeps the step bounded near singular configurations, `lambda = 0` is the plain \
             pseudo-inverse and divides by zero where the position Jacobian loses rank)."
                .into(),
            format!(
                "Returns `Delta l` ({m} cable length changes, m): `Delta q = J^T (J J^T + lambda^2 I)^-1 dp` with \
                 `J` the 3 x {n} position Jacobian of the frame origin, then `Delta l = L Delta q` with \
                 `L = cable_jacobian_{fname}(q)` (the pseudo-inverse step `Delta l = J^+ Delta p`, taken in the coordinates)."
            ),
            format!("`q`: {}", set.coord_doc),
        ],
        args: set.with_params(vec![
            set.q.clone(),
            Arg::Array {
                name: "dp".into(),
                doc: "displacement".into(),
                syms: dp_syms,
            },
            Arg::Array {
                name: "lambda".into(),
                doc: "damping".into(),
                syms: vec![lam_sym],
            },
        ]),
        shape: Shape::Vector(m),
        label: format!("dl_{fname}"),
        stages,
        exprs: dl,
        forms: vec![],
    }
}
