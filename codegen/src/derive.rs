//! From a validated model to the list of kernels to generate: runs the
//! mechanics derivations and describes each requested output as a
//! [`Kernel`] (arguments, shape, expressions, documentation).

use crate::emit::kernel::{Arg, Kernel, Shape};
use crate::mechanics::dynamics::{Chosen, Dynamics};
use crate::mechanics::kinematics::{KinError, Kinematics};
use crate::mechanics::linalg::Pose;
use crate::mechanics::lower::{ident, Lowering};
use crate::mechanics::rnea::Staged;
use crate::mechanics::soft;
use crate::mechanics::staged_kin;
use crate::sym::{Ctx, Id, SymId};
use model_dsl::{JointKind, Model, Transform};

/// Everything derived for one model.
pub struct Derived<'m> {
    pub cx: Ctx,
    pub low: Lowering<'m>,
    pub kernels: Vec<Kernel>,
}

#[derive(Debug, thiserror::Error)]
pub enum DeriveError {
    #[error(transparent)]
    Kinematics(#[from] KinError),
    #[error("{0}")]
    Unsupported(String),
    /// A name of the model file stands for something the generator also
    /// names (a temporary, an intermediate or another coordinate).
    #[error("{message}")]
    NameClash {
        /// The joint or parameter name as written in the file.
        name: String,
        message: String,
    },
}

fn coord_unit(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "rad",
        JointKind::Prismatic => "m",
        JointKind::Curvature => "1/m",
        JointKind::Generic => "SI",
    }
}

pub struct ArgSet {
    pub q: Arg,
    pub qd: Arg,
    pub qdd: Arg,
    pub params: Option<Arg>,
    pub coord_doc: String,
}

fn arg_set(cx: &Ctx, low: &Lowering) -> ArgSet {
    let model = low.model;
    let ind = model.independent_joints();
    let n = ind.len();
    let coords: Vec<String> = ind
        .iter()
        .zip(&low.q_names)
        .map(|(j, name)| {
            format!(
                "`{name}` ({}, {})",
                model.joints[j.0].name,
                coord_unit(model.joints[j.0].kind)
            )
        })
        .collect();
    let coord_doc = format!("Generalized coordinates (n = {n}), in order: {}.", coords.join(", "));
    let fields: Vec<(String, SymId)> = low
        .param_syms
        .iter()
        .filter_map(|s| *s)
        .map(|s| (cx.sym_name(s).to_string(), s))
        .collect();
    ArgSet {
        q: Arg::Array {
            name: "q".into(),
            doc: "joint positions".into(),
            syms: low.q.clone(),
        },
        qd: Arg::Array {
            name: "qd".into(),
            doc: "joint velocities".into(),
            syms: low.qd.clone(),
        },
        qdd: Arg::Array {
            name: "qdd".into(),
            doc: "joint accelerations".into(),
            syms: low.qdd.clone(),
        },
        params: if fields.is_empty() {
            None
        } else {
            Some(Arg::Params { fields })
        },
        coord_doc,
    }
}

fn with_params(mut args: Vec<Arg>, set: &ArgSet) -> Vec<Arg> {
    if let Some(p) = &set.params {
        args.push(p.clone());
    }
    args
}

/// Derive every output the model asks for.
pub fn derive(model: &Model) -> Result<Derived<'_>, DeriveError> {
    let mut cx = Ctx::new();
    let low = Lowering::new(&mut cx, model);
    let kin = Kinematics::derive(&mut cx, &low)?;
    let set = arg_set(&cx, &low);
    let n = low.n();
    let mut kernels = Vec::new();
    let outs = &model.outputs;
    // expanded products let trigonometric pairs cancel (axis-aligned twists);
    // for general twists and soft segments they swell with every link, the
    // link-by-link staged forms do not: each kernel takes the cheaper
    for &f in &outs.fk {
        let fname = &model.frames[f.0].name;
        let t = kin.transform(&mut cx, f);
        let staged = staged_kin::transform(&mut cx, &low, &kin, f.0);
        let (how, stages, exprs) = cheaper(&cx, t.iter().flatten().copied().collect(), staged);
        kernels.push(Kernel {
            name: format!("fk_{}", ident(fname)),
            summary: format!("Forward kinematics of frame `{fname}`: its pose in the base frame."),
            doc: vec![
                "Returns the 4x4 homogeneous transform `T` (row-major, `T[row][col]`): rotation in `T[0..3][0..3]`, \
                 position (m) in `T[0..3][3]`, last row `[0, 0, 0, 1]`."
                    .into(),
                how,
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(vec![set.q.clone()], &set),
            shape: Shape::Matrix(4, 4),
            label: format!("T_{}", ident(fname)),
            stages,
            exprs,
        });
    }
    for &f in &outs.jacobian {
        let fname = &model.frames[f.0].name;
        let j = kin.geometric_jacobian(&mut cx, n, f);
        let staged = staged_kin::geometric_jacobian(&mut cx, &low, &kin, n, f.0);
        let (how, stages, exprs) = cheaper(&cx, j.iter().flatten().copied().collect(), staged);
        kernels.push(Kernel {
            name: format!("jacobian_{}", ident(fname)),
            summary: format!("Geometric Jacobian of frame `{fname}`'s origin, in the base frame."),
            doc: vec![
                format!(
                    "Returns `J` (6 x {n}, row-major): rows 0..3 map joint rates to the linear velocity of the \
                     frame origin (m/s), rows 3..6 to the angular velocity of the frame (rad/s), both in base-frame \
                     coordinates; column `k` belongs to `q[k]`."
                ),
                how,
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(vec![set.q.clone()], &set),
            shape: Shape::Matrix(6, n),
            label: format!("J_{}", ident(fname)),
            stages,
            exprs,
        });
    }
    for &f in &outs.static_force {
        let fname = &model.frames[f.0].name;
        let j = kin.geometric_jacobian(&mut cx, n, f);
        let staged = staged_kin::geometric_jacobian(&mut cx, &low, &kin, n, f.0);
        let (how, stages, jflat) = cheaper(&cx, j.iter().flatten().copied().collect(), staged);
        let j: Vec<&[Id]> = jflat.chunks(n.max(1)).collect();
        let w: Vec<SymId> = ["fx", "fy", "fz", "mx", "my", "mz"]
            .iter()
            .map(|s| cx.symbol(&format!("w_{s}")))
            .collect();
        let wid: Vec<Id> = w.iter().map(|&s| cx.sym_expr(s)).collect();
        let tau: Vec<Id> = (0..n)
            .map(|c| {
                let terms: Vec<Id> = (0..6).map(|r| cx.mul(j[r][c], wid[r])).collect();
                cx.sum(&terms)
            })
            .collect();
        kernels.push(Kernel {
            name: format!("static_force_{}", ident(fname)),
            summary: format!("Joint torques that balance a wrench applied at frame `{fname}`: `tau = J^T F`."),
            doc: vec![
                "`wrench` = `[fx, fy, fz, mx, my, mz]`: force (N) at the frame origin and moment (N m), both in \
                 base-frame coordinates. Returns `tau` (N m for revolute, N for prismatic coordinates)."
                    .into(),
                how,
                format!("`q`: {}", set.coord_doc),
            ],
            args: with_params(
                vec![
                    set.q.clone(),
                    Arg::Array {
                        name: "wrench".into(),
                        doc: "wrench".into(),
                        syms: w,
                    },
                ],
                &set,
            ),
            shape: Shape::Vector(n),
            label: format!("tau_{}", ident(fname)),
            stages,
            exprs: tau,
        });
    }
    soft_kernels(&mut cx, &low, &kin, &set, &mut kernels);
    let wants_dynamics = outs.mass_matrix
        || outs.coriolis
        || outs.christoffel
        || outs.gravity
        || outs.inverse_dynamics
        || outs.forward_dynamics
        || outs.energy;
    if wants_dynamics {
        let extra = soft::extra_dynamics(&mut cx, &low, &kin);
        let dynamics = Dynamics::derive_with(&mut cx, &low, &kin, &extra);
        dynamics.kernels(&mut cx, &low, &set, &mut kernels);
    }
    if !kernels.is_empty() {
        if let Some(k) = pressure_forces_kernel(&mut cx, &low, &set) {
            kernels.push(k);
        }
    }
    check_names(&cx, &low, &kernels)?;
    Ok(Derived { cx, low, kernels })
}

/// Every name in generated code stands for one thing. Symbols are interned
/// by name, so a joint called `b0` would *be* the bias entry the forward
/// dynamics binds under that name, and two joints `J1`, `j1` would be one
/// coordinate `j1`; both would compute silently wrong numbers. So: each
/// file name (coordinates with their `_d`, `_dd` forms, runtime
/// parameters) must have a symbol of its own, and within each kernel no
/// argument symbol may repeat or be bound by a stage. (Temporaries never
/// clash: their base name avoids the kernel's symbols, see
/// [`crate::emit::kernel::temp_base`].)
fn check_names(cx: &Ctx, low: &Lowering, kernels: &[Kernel]) -> Result<(), DeriveError> {
    let model = low.model;
    let ind = model.independent_joints();
    let mut owner: std::collections::BTreeMap<SymId, (String, String)> = std::collections::BTreeMap::new();
    let mut claim = |s: SymId, name: &str, what: String| -> Result<(), DeriveError> {
        if let Some((other, what_other)) = owner.get(&s) {
            let why = if ident(name) == ident(other) {
                "names are lower-cased and non-identifier characters become `_`"
            } else {
                "velocities are named `<joint>_d`, accelerations `<joint>_dd`"
            };
            return Err(DeriveError::NameClash {
                name: name.to_string(),
                message: format!(
                    "{what} and {what_other} are both `{}` in generated code ({why}); rename one of `{name}` \
                     and `{other}`",
                    cx.sym_name(s)
                ),
            });
        }
        owner.insert(s, (name.to_string(), what));
        Ok(())
    };
    for (k, j) in ind.iter().enumerate() {
        let name = &model.joints[j.0].name;
        claim(low.q[k], name, format!("joint `{name}`"))?;
        claim(low.qd[k], name, format!("the velocity of joint `{name}`"))?;
        claim(low.qdd[k], name, format!("the acceleration of joint `{name}`"))?;
    }
    for (p, s) in model.params.iter().zip(&low.param_syms) {
        if let Some(s) = s {
            claim(*s, &p.name, format!("runtime parameter `{}`", p.name))?;
        }
    }
    // a file name (or, failing that, the symbol itself) clashing in kernel `k`
    let clash = |s: SymId, role: String| {
        let (name, what) = owner
            .get(&s)
            .cloned()
            .unwrap_or_else(|| (cx.sym_name(s).to_string(), format!("`{}`", cx.sym_name(s))));
        DeriveError::NameClash {
            name,
            message: format!("{what} has the name `{}` {role}; rename it", cx.sym_name(s)),
        }
    };
    for k in kernels {
        let mut args = std::collections::BTreeSet::new();
        for a in &k.args {
            let syms: Vec<SymId> = match a {
                Arg::Array { syms, .. } => syms.clone(),
                Arg::Params { fields } => fields.iter().map(|f| f.1).collect(),
            };
            for s in syms {
                if !args.insert(s) {
                    return Err(clash(
                        s,
                        format!("that `{}` also gives one of its other arguments", k.name),
                    ));
                }
            }
        }
        // every binding is new, and every free symbol is an argument or bound by an earlier stage
        let mut known = args.clone();
        let free_ok = |cx: &Ctx, known: &std::collections::BTreeSet<SymId>, e: &[Id]| -> Result<(), DeriveError> {
            match cx.free_symbols(e).into_iter().find(|s| !known.contains(s)) {
                Some(s) => Err(DeriveError::Unsupported(format!(
                    "internal error: `{}` depends on `{}`, which is neither an argument nor computed; please report \
                     this model",
                    k.name,
                    cx.sym_name(s)
                ))),
                None => Ok(()),
            }
        };
        for st in &k.stages {
            let es: Vec<Id> = st.bindings.iter().map(|b| b.1).collect();
            free_ok(cx, &known, &es)?;
            for &(s, _) in &st.bindings {
                if !known.insert(s) {
                    return Err(clash(s, format!("of an intermediate that `{}` computes", k.name)));
                }
            }
        }
        free_ok(cx, &known, &k.exprs)?;
    }
    Ok(())
}

impl ArgSet {
    pub fn with_params(&self, args: Vec<Arg>) -> Vec<Arg> {
        with_params(args, self)
    }
}

/// For every soft frame listed in `fk`: its backbone shape `shape_<frame>(q, s)`
/// and, when it has cables, `cable_lengths_<frame>(q)`.
fn soft_kernels(cx: &mut Ctx, low: &Lowering, kin: &Kinematics, set: &ArgSet, kernels: &mut Vec<Kernel>) {
    let model = low.model;
    for &f in &model.outputs.fk {
        let frame = &model.frames[f.0];
        let Transform::Soft(seg) = &frame.transform else {
            continue;
        };
        let fname = ident(&frame.name);
        let s_sym = cx.symbol("s_arc");
        let s = cx.sym_expr(s_sym);
        let piece = soft::arc_pose(cx, low, seg, Some(s));
        let parent = match kin.parent[f.0] {
            Some(p) => kin.world[p],
            None => Pose::identity(cx),
        };
        let p = parent.point(cx, &piece.p);
        kernels.push(Kernel {
            name: format!("shape_{fname}"),
            summary: format!(
                "Backbone of soft segment `{}`: the point at arc length `s` from its base.",
                frame.name
            ),
            doc: vec![
                "`arc = [s]`: arc length (m) from the segment's base, `0 <= s <= l` with `l` the current length \
                 (constant curvature along the segment, so `s = l` is the frame origin of `fk`). Returns the \
                 position (m) in the base frame. Finite and smooth at zero curvature."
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
                let parts: Vec<Id> = path.iter().map(|(_, sk)| soft::cable_length(cx, low, sk, c)).collect();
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
                "Actuator Jacobian of the {m} cables that end at soft segment `{}`: `dl_i/dq_k`.",
                frame.name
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
        });
        kernels.push(Kernel {
            name: format!("cable_lengths_{fname}"),
            summary: format!(
                "Lengths of the {m} cables that end at soft segment `{}`, summed over the segments they run through.",
                frame.name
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
        });
    }
}

/// `pressure_config_<frame>(pressure)`: the segment's equilibrium
/// configuration under its chamber pressures, without gravity or load
/// ([`soft::pressure_equilibrium`]).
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
    let fname = ident(name);
    let syms: Vec<SymId> = (1..=seg.chambers.len())
        .map(|k| cx.symbol(&format!("p_{fname}_{k}")))
        .collect();
    let p: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let out = soft::pressure_equilibrium(cx, low, seg, &p)?;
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
    let names: Vec<String> = coords.iter().map(|j| format!("`{}`", model.joints[j.0].name)).collect();
    let m = seg.chambers.len();
    let k = out.len();
    Some(Kernel {
        name: format!("pressure_config_{fname}"),
        summary: format!(
            "Equilibrium configuration of soft segment `{name}` under the pressures of its {m} chamber(s), \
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
    let (bx, by) = soft::tube_curvature(cx, low, seg)?;
    let bx2 = cx.powi(bx, 2);
    let by2 = cx.powi(by, 2);
    let b2 = cx.add(bx2, by2);
    let kappa = cx.sqrt(b2);
    let phi = cx.atan2(by, bx);
    let fname = ident(name);
    Some(Kernel {
        name: format!("tube_curvature_{fname}"),
        summary: format!("Resulting curvature of the concentric tubes of segment `{name}`."),
        doc: vec![
            "Tubes `i` of stiffness `k_i = E_i I_i`, precurvature `kappa_i` and angle `th_i` bent to one curvature \
             (no torsion: a tube's angle is the same all along the segment) settle at the minimiser of \
             `1/2 sum k_i |kappa - kappa_i u(th_i)|^2`: `kappa_x = sum k_i kappa_i cos th_i / sum k_i`, \
             `kappa_y = sum k_i kappa_i sin th_i / sum k_i`."
                .into(),
            "Returns `[kappa_x, kappa_y, kappa, phi]`: the curvature vector (1/m, segment base frame), its \
             magnitude `kappa >= 0` and the bending-plane angle `phi = atan2(kappa_y, kappa_x)` (rad; seed 001 \
             prints `asin(kappa_y / kappa_x)`, which loses the quadrant and is not even bounded). `phi` is \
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
    })
}

/// `pressure_forces(q, pressure)`: the generalized forces of every pneumatic
/// chamber of the model, `tau = sum_k P_k A_k dl_k/dq`. `None` without chambers.
fn pressure_forces_kernel(cx: &mut Ctx, low: &Lowering, set: &ArgSet) -> Option<Kernel> {
    let model = low.model;
    let mut syms = Vec::new();
    let mut work = Vec::new();
    let mut names = Vec::new();
    for frame in &model.frames {
        let Transform::Soft(seg) = &frame.transform else {
            continue;
        };
        let fname = ident(&frame.name);
        for (k, c) in seg.chambers.iter().enumerate() {
            let s = cx.symbol(&format!("p_{fname}_{}", k + 1));
            syms.push(s);
            names.push(format!("`{}` chamber {}", frame.name, k + 1));
            let p = cx.sym_expr(s);
            let a = low.expr(cx, &c.area);
            let len = soft::chamber_length(cx, low, seg, c);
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
    })
}

/// Seed 001's three-cable inverse map for a `kappa_phi_l` segment with three
/// cables of equal radius `d` at `beta_1`, `beta_1 + 120 deg`, `beta_1 + 240 deg`
/// (continuous model), from this segment's own cable lengths:
/// `l = (l1 + l2 + l3)/3`,
/// `kappa = 2 sqrt(((l1 - l2)^2 + (l1 - l3)^2 + (l2 - l3)^2)/2) / (d (l1 + l2 + l3))`
/// (the seed's `l1^2 + l2^2 + l3^2 - l1 l2 - l1 l3 - l2 l3`, written as a sum
/// of squares so rounding cannot make it negative),
/// `phi = atan2(sqrt(3) (l2 + l3 - 2 l1), 3 (l2 - l3)) + beta_1 - 90 deg`
/// (the seed's formula assumes cable 1 at 90 deg; atan2 keeps the quadrant).
/// `None` when the segment does not have that layout.
fn cable_inverse_kernel(
    cx: &mut Ctx,
    low: &Lowering,
    set: &ArgSet,
    name: &str,
    seg: &model_dsl::SoftSegment,
) -> Option<Kernel> {
    let model = low.model;
    if !matches!(seg.parametrisation, model_dsl::SoftParametrisation::KappaPhiL { .. })
        || seg.cables.len() != 3
        || seg.disks.is_some()
    {
        return None;
    }
    let betas: Vec<f64> = seg.cables.iter().map(|c| c.angle.eval_const(model)).collect();
    let radii: Vec<f64> = seg.cables.iter().map(|c| c.radius.eval_const(model)).collect();
    let tau = std::f64::consts::TAU;
    let spaced = (1..3).all(|i| {
        let d = (betas[i] - betas[0] - i as f64 * tau / 3.0).rem_euclid(tau);
        d.min(tau - d) < 1e-9
    });
    if !spaced || (radii[1] - radii[0]).abs() > 1e-12 * radii[0] || (radii[2] - radii[0]).abs() > 1e-12 * radii[0] {
        return None;
    }
    let syms: Vec<SymId> = (1..=3).map(|i| cx.symbol(&format!("l{i}_cable"))).collect();
    let l: Vec<Id> = syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let d = low.expr(cx, &seg.cables[0].radius);
    let beta1 = low.expr(cx, &seg.cables[0].angle);
    let sum = cx.sum(&l);
    let third = cx.rat(1, 3);
    let mean = cx.mul(third, sum);
    let sq = |cx: &mut Ctx, a: Id, b: Id| {
        let diff = cx.sub(a, b);
        cx.powi(diff, 2)
    };
    let s12 = sq(cx, l[0], l[1]);
    let s13 = sq(cx, l[0], l[2]);
    let s23 = sq(cx, l[1], l[2]);
    let ss = cx.sum(&[s12, s13, s23]);
    let half = cx.rat(1, 2);
    let inner = cx.mul(half, ss);
    let root = cx.sqrt(inner);
    let two = cx.int(2);
    let num = cx.mul(two, root);
    let den = cx.mul(d, sum);
    let kappa = cx.div(num, den);
    let three = cx.int(3);
    let r3 = cx.sqrt(three);
    let two_l1 = cx.mul(two, l[0]);
    let a = cx.sum(&[l[1], l[2]]);
    let a = cx.sub(a, two_l1);
    let y = cx.mul(r3, a);
    let b = cx.sub(l[1], l[2]);
    let x = cx.mul(three, b);
    let at = cx.atan2(y, x);
    let pi = cx.pi();
    let quarter = cx.rat(-1, 2);
    let off = cx.mul(quarter, pi);
    let phi = cx.sum(&[at, beta1, off]);
    let fname = ident(name);
    Some(Kernel {
        name: format!("cable_inverse_{fname}"),
        summary: format!(
            "Configuration `[kappa, phi, l]` of soft segment `{name}` from its three cable lengths (seed 001's inverse map)."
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
    })
}

/// Seed 001's actuator-space Jacobians of a three-cable segment, from its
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
    let model_dsl::SoftParametrisation::KappaPhiL { kappa, phi, .. } = &seg.parametrisation else {
        return vec![];
    };
    let Some(Arg::Array { syms, .. }) = inverse.args.first() else {
        return vec![];
    };
    let syms = syms.clone();
    let fname = ident(name);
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
            "Seed 001's `J_spec` of soft segment `{name}`: `d(kappa, phi, l)/d(l1, l2, l3)`, the derivative of \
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
    }];
    // J_ind in the bound configuration (kappa_c, phi_c, l_c) of the inverse map
    let qc: Vec<SymId> = ["kappa", "phi", "len"]
        .iter()
        .map(|v| cx.symbol(&format!("{v}_{fname}")))
        .collect();
    let mut stage = vec![];
    for (&s, &e) in qc.iter().zip(&inverse.exprs) {
        stage.push((s, e));
    }
    let qce: Vec<Id> = qc.iter().map(|&s| cx.sym_expr(s)).collect();
    let pose = soft::arc_pose(cx, low, seg, Some(qce[2]));
    let mut map = std::collections::HashMap::new();
    let model = low.model;
    let ind = model.independent_joints();
    for (j, target) in [(*kappa, qce[0]), (*phi, qce[1])] {
        if let Some(k) = ind.iter().position(|&i| i == j) {
            map.insert(low.q[k], target);
        }
    }
    let r: Vec<Id> = pose.r.iter().flatten().copied().collect();
    let mut entries = pose.p.to_vec();
    entries.extend(r);
    let mut memo = std::collections::HashMap::new();
    let e = cx.subst_many(&entries, &map, &mut memo);
    let (p, rr) = (&e[0..3], &e[3..12]);
    let rm: [[Id; 3]; 3] = [[rr[0], rr[1], rr[2]], [rr[3], rr[4], rr[5]], [rr[6], rr[7], rr[8]]];
    // columns of J_ind: dp/dx and R vee(R^T dR/dx) = vee(dR/dx R^T)
    let mut jind = [[cx.zero(); 6]; 3];
    for (c, &x) in qc.iter().enumerate() {
        let dp: Vec<Id> = p.iter().map(|&v| cx.diff(v, x)).collect();
        let dr: [[Id; 3]; 3] = rm.map(|row| row.map(|v| cx.diff(v, x)));
        let w = crate::mechanics::linalg::mat_mul(cx, &dr, &crate::mechanics::linalg::transpose(&rm));
        jind[c] = [dp[0], dp[1], dp[2], w[2][1], w[0][2], w[1][0]];
    }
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
            "Seed 001's `J = J_ind J_spec` of soft segment `{name}`: its end frame's twist per unit cable-length rate."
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
        stages: vec![crate::emit::kernel::Stage { bindings: stage }],
        exprs,
    });
    out
}

/// The expanded form of a kernel's outputs, or the staged one (world poses
/// bound link by link, [`staged_kin`]) when `allow_staged` and it needs fewer
/// operations after CSE.
fn cheaper(cx: &Ctx, exprs: Vec<Id>, staged: Staged) -> (String, Vec<crate::emit::kernel::Stage>, Vec<Id>) {
    let expanded = Staged {
        stages: vec![],
        tau: exprs,
    };
    let c = Chosen::cheaper(cx, staged, expanded)
        .named("link-by-link products of the frame transforms", "the expanded products");
    let how = c.doc("Computed");
    (how, c.value.stages, c.value.tau)
}

/// Seed 001's inverse step `Delta l = J^+ Delta p` for the cables ending at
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
    let fname = ident(name);
    let j = kin.geometric_jacobian(cx, n, model_dsl::FrameId(f));
    let staged = staged_kin::geometric_jacobian(cx, low, kin, n, f);
    let (_, mut stages, exprs) = cheaper(cx, j.iter().flatten().copied().collect(), staged);
    // stage: J_v (3 x n) and L (m x n) entries
    let mut bind = Vec::new();
    let mut jv = vec![vec![cx.zero(); n]; 3];
    for r in 0..3 {
        for c in 0..n {
            let sym = cx.symbol(&format!("jv_{r}_{c}"));
            bind.push((sym, exprs[r * n + c]));
            jv[r][c] = cx.sym_expr(sym);
        }
    }
    let mut lq = vec![vec![cx.zero(); n]; m];
    for r in 0..m {
        for c in 0..n {
            let sym = cx.symbol(&format!("lq_{r}_{c}"));
            bind.push((sym, rates[r * n + c]));
            lq[r][c] = cx.sym_expr(sym);
        }
    }
    stages.push(crate::emit::kernel::Stage { bindings: bind });
    let dp_syms: Vec<SymId> = ["x", "y", "z"].iter().map(|a| cx.symbol(&format!("dp_{a}"))).collect();
    let dp: Vec<Id> = dp_syms.iter().map(|&s| cx.sym_expr(s)).collect();
    let lam_sym = cx.symbol("lambda_dls");
    let lam = cx.sym_expr(lam_sym);
    let lam2 = cx.powi(lam, 2);
    // stage: A = J_v J_v^T + lambda^2 I (symmetric)
    let mut bind = Vec::new();
    let mut a = [[cx.zero(); 3]; 3];
    for r in 0..3 {
        for c in r..3 {
            let mut terms: Vec<Id> = (0..n).map(|k| cx.mul(jv[r][k], jv[c][k])).collect();
            if r == c {
                terms.push(lam2);
            }
            let e = cx.sum(&terms);
            let sym = cx.symbol(&format!("a_{r}{c}"));
            bind.push((sym, e));
            a[r][c] = cx.sym_expr(sym);
            a[c][r] = a[r][c];
        }
    }
    stages.push(crate::emit::kernel::Stage { bindings: bind });
    // y = A^-1 dp = adj(A) dp / det A
    let cof = |cx: &mut Ctx, r: usize, c: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
        let x = cx.mul(a[r1][c1], a[r2][c2]);
        let y = cx.mul(a[r1][c2], a[r2][c1]);
        cx.sub(x, y)
    };
    let mut adj = [[cx.zero(); 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            adj[c][r] = cof(cx, r, c);
        }
    }
    let det_terms: Vec<Id> = (0..3).map(|c| cx.mul(a[0][c], adj[c][0])).collect();
    let det = cx.sum(&det_terms);
    let inv_det = cx.powi(det, -1);
    let y: Vec<Id> = (0..3)
        .map(|r| {
            let t: Vec<Id> = (0..3).map(|c| cx.mul(adj[r][c], dp[c])).collect();
            let s = cx.sum(&t);
            cx.mul(s, inv_det)
        })
        .collect();
    let dq: Vec<Id> = (0..n)
        .map(|k| {
            let t: Vec<Id> = (0..3).map(|r| cx.mul(jv[r][k], y[r])).collect();
            cx.sum(&t)
        })
        .collect();
    let dl: Vec<Id> = (0..m)
        .map(|i| {
            let t: Vec<Id> = (0..n).map(|k| cx.mul(lq[i][k], dq[k])).collect();
            cx.sum(&t)
        })
        .collect();
    Kernel {
        name: format!("cable_step_{fname}"),
        summary: format!(
            "Damped-least-squares cable step for soft segment `{name}`: the cable length changes that move its \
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
                 `L = cable_jacobian_{fname}(q)` (seed 001's `Delta l = J^+ Delta p`, taken in the coordinates)."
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
    }
}
