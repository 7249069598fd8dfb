//! The consistency of a URDF robot: unique names, joints that name
//! existing links, one parent per link, no closed loops, one root, mimic
//! joints that follow an existing joint of the same kind, names usable in
//! the model format (and distinct in generated code: joint coordinates
//! and their rates, link frames), and inertias that are physically valid.

use super::read::{Kind, Robot};
use crate::diag::Diag;
use crate::names;
use std::collections::HashMap;

/// The checked tree: the root link and, per link, its children's joints.
pub(crate) struct Tree {
    /// Index of the root link.
    pub root: usize,
    /// Link index -> indices of the joints whose parent it is (file order).
    pub children: Vec<Vec<usize>>,
    /// Link name -> index.
    pub link_index: HashMap<String, usize>,
    /// Joint index -> its coordinate name ([`coordinate_name`]; a fixed
    /// joint's own name).
    pub coords: Vec<String>,
    /// The frame name of a link called `base` that is not the root
    /// ([`renamed_base`]): `base` is the model's base frame.
    pub base_link: Option<String>,
}

/// The frame name of a URDF link called `base` that is not the root link
/// (the ROS-Industrial `base` of the UR arms, a fixed child of
/// `base_link`): `base` is the model format's fixed world frame, so the
/// link's frame is `urdf_base`, or `urdf_base_1`, `urdf_base_2`, ... when
/// a link or joint is already that name in generated code.
pub(crate) fn renamed_base(robot: &Robot) -> String {
    let taken: std::collections::HashSet<String> = robot
        .links
        .iter()
        .map(|l| names::frame_ident(&l.name.text))
        .chain(robot.joints.iter().map(|j| names::frame_ident(&j.name.text)))
        .collect();
    std::iter::once("urdf_base".to_string())
        .chain((1..).map(|k| format!("urdf_base_{k}")))
        .find(|n| !taken.contains(&names::frame_ident(n)))
        .expect("some suffix is free")
}

fn duplicates<'a>(what: &str, items: impl Iterator<Item = &'a super::read::Named>, errors: &mut Vec<Diag>) {
    let mut seen: HashMap<&str, &super::read::Named> = HashMap::new();
    for n in items {
        if let Some(first) = seen.get(n.text.as_str()) {
            errors.push(
                Diag::new(format!("two {what}s are called `{}`", n.text))
                    .at(n.span.clone(), "the second")
                    .also(first.span.clone(), "the first")
                    .help(format!("give every {what} a unique name")),
            );
        } else {
            seen.insert(&n.text, n);
        }
    }
}

/// Check everything; `None` when an error was found.
pub(crate) fn tree(robot: &Robot, errors: &mut Vec<Diag>) -> Option<Tree> {
    let before = errors.len();
    duplicates("link", robot.links.iter().map(|l| &l.name), errors);
    duplicates("joint", robot.joints.iter().map(|j| &j.name), errors);
    if let Some(p) =
        names::module_name_problem(&names::module_name(&robot.name.text)).filter(|_| !prefixed_name(&robot.name.text))
    {
        errors.push(
            Diag::new(format!(
                "the robot name `{}` gives no usable module name: {p}",
                robot.name.text
            ))
            .at(robot.name.span.clone(), "this name")
            .help("rename the robot (e.g. `arm_7dof`), or import it and change `[model] name`"),
        );
    }
    let link_index: HashMap<String, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.text.clone(), i))
        .collect();
    let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.text.as_str()).collect();
    for l in &robot.links {
        if let Some((_, c)) = names::control_character(&l.name.text) {
            errors.push(
                Diag::new(format!(
                    "the link name holds the control character {}",
                    names::describe_char(c)
                ))
                .at(l.name.span.clone(), "this name")
                .help("link names become frame names in generated code: use printable characters"),
            );
        }
    }
    let coords = joint_names(robot, errors);
    frame_names(robot, errors);
    for j in &robot.joints {
        for (what, r) in [("parent", &j.parent), ("child", &j.child)] {
            if !link_index.contains_key(&r.text) {
                errors.push(
                    Diag::new(format!(
                        "joint `{}` names the {what} link `{}`, which does not exist",
                        j.name.text, r.text
                    ))
                    .at(r.span.clone(), "no link of this name")
                    .help_opt(names::did_you_mean(&r.text, link_names.iter().copied()))
                    .note(format!(
                        "every {what} of a joint is a `<link name=\"...\">` of the file"
                    )),
                );
            }
        }
    }
    if errors.len() > before {
        return None;
    }
    let n = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (ji, j) in robot.joints.iter().enumerate() {
        let c = link_index[&j.child.text];
        if let Some(first) = parent_joint[c] {
            errors.push(
                Diag::new(format!(
                    "link `{}` has two parents: it is the child of joints `{}` and `{}`",
                    j.child.text, robot.joints[first].name.text, j.name.text
                ))
                .at(j.child.span.clone(), "the second parent joint")
                .also(robot.joints[first].child.span.clone(), "the first")
                .help("a URDF is a tree (closed kinematic loops are not supported): every link is the child of at most one joint")
                .note("a parallel mechanism can be modelled as a tree of its independent joints with `coupling`s"),
            );
            continue;
        }
        parent_joint[c] = Some(ji);
        children[link_index[&j.parent.text]].push(ji);
    }
    // closed loops: walking up from a link comes back to it
    let mut reported = vec![false; robot.joints.len()];
    for start in 0..n {
        let mut seen = vec![false; n];
        let mut at = start;
        while let Some(ji) = parent_joint[at] {
            if seen[at] {
                if !reported[ji] {
                    let mut cycle = Vec::new();
                    let mut k = at;
                    loop {
                        let jk = parent_joint[k].expect("on the cycle");
                        reported[jk] = true;
                        cycle.push(robot.joints[jk].name.text.clone());
                        k = link_index[&robot.joints[jk].parent.text];
                        if k == at {
                            break;
                        }
                    }
                    let j = &robot.joints[ji];
                    errors.push(
                        Diag::new(format!("the joints {} form a closed loop", quoted(&cycle)))
                            .at(j.parent.span.clone(), "this parent closes the loop")
                            .help("a URDF is a tree: closed kinematic loops are not supported; cut the loop and couple the joints with `mimic` or `coupling`"),
                    );
                }
                break;
            }
            seen[at] = true;
            at = link_index[&robot.joints[ji].parent.text];
        }
    }
    if errors.len() > before {
        return None;
    }
    let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
    if roots.is_empty() {
        // only possible without links
        errors.push(
            Diag::new("the robot has no links")
                .at(robot.name.span.clone(), "this robot")
                .help("a URDF has links connected by joints: `<link name=\"base\"/>` ..."),
        );
        return None;
    }
    if roots.len() > 1 {
        let (a, b) = (&robot.links[roots[0]], &robot.links[roots[1]]);
        errors.push(
            Diag::new(format!(
                "the robot has {} root links (`{}` and `{}`{}): its links are not connected into one tree",
                roots.len(),
                a.name.text,
                b.name.text,
                if roots.len() > 2 { ", ..." } else { "" }
            ))
            .at(b.name.span.clone(), "not the child of any joint")
            .also(a.name.span.clone(), "the first root")
            .help("connect every link but one (the root) to a parent with a joint"),
        );
        return None;
    }
    let root = roots[0];
    let base_link = (robot.links[root].name.text != "base" && robot.links.iter().any(|l| l.name.text == "base"))
        .then(|| renamed_base(robot));
    if robot.joints.is_empty() {
        errors.push(
            Diag::new("the robot has no joints: there is nothing to model")
                .at(robot.name.span.clone(), "this robot")
                .help("add the joints connecting the links"),
        );
    }
    mimics(robot, errors);
    for l in &robot.links {
        if let Some(i) = &l.inertial {
            inertia(&l.name.text, i, errors);
        }
    }
    (errors.len() == before).then_some(Tree {
        root,
        children,
        coords,
        link_index,
        base_link,
    })
}

/// Whether the model of a robot is named `robot_<name>`: when the robot's
/// name gives no usable module name (`2dof_planar` starts with a digit,
/// `type` is a keyword, `main` a binary's root) and the prefixed one does.
pub(crate) fn prefixed_name(robot: &str) -> bool {
    names::module_name_problem(&names::module_name(robot)).is_some()
        && names::module_name_problem(&names::module_name(&format!("robot_{robot}"))).is_none()
}

fn quoted(v: &[String]) -> String {
    v.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
}

/// The coordinate name of a movable URDF joint: the joint's name when it
/// is already a joint name the model format accepts (`shoulder_pan_joint`,
/// `Actuator1`), else its [`names::ident`] (`joint_0.0` → `joint_0_0`,
/// `arm/joint.2` → `arm_joint_2`, `2nd` → `q2nd`, `type` → `type_`).
/// Fixed joints never become coordinates; their names are free text.
pub(crate) fn coordinate_name(name: &str) -> String {
    if names::identifier_problem(name).is_none() && name != "pi" && names::symbol_problem(name).is_none() {
        name.to_string()
    } else {
        names::ident(name)
    }
}

/// Joint names: no control characters in any (they reach comments of the
/// written model); every movable joint's [`coordinate_name`] usable in
/// generated code and unique there (by identifier, including the
/// velocities `<q>_d` and accelerations `<q>_dd`). Returns the coordinate
/// name of every joint (a fixed joint's is its name, unused).
fn joint_names(robot: &Robot, errors: &mut Vec<Diag>) -> Vec<String> {
    let mut coords = Vec::new();
    // identifier -> (joint, what it is of the joint)
    let mut taken: HashMap<String, (usize, &str)> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        let t = &j.name.text;
        if let Some((_, c)) = names::control_character(t) {
            errors.push(
                Diag::new(format!(
                    "the joint name holds the control character {}",
                    names::describe_char(c)
                ))
                .at(j.name.span.clone(), "this name")
                .help("use printable characters"),
            );
            coords.push(t.clone());
            continue;
        }
        if j.kind == Kind::Fixed {
            coords.push(t.clone());
            continue;
        }
        let c = coordinate_name(t);
        coords.push(c.clone());
        let why = if t.is_empty() {
            Some("it is empty")
        } else if c == "pi" {
            Some("`pi` is the constant")
        } else {
            names::symbol_problem(&c)
        };
        if let Some(why) = why {
            errors.push(
                Diag::new(format!("the joint name `{t}` cannot be a coordinate name: {why}"))
                    .at(
                        j.name.span.clone(),
                        if c != *t {
                            format!("coordinate `{c}`")
                        } else {
                            "this name".into()
                        },
                    )
                    .help(format!(
                        "rename the joint in the URDF (e.g. `{}`)",
                        names::rename_hint(&c)
                    )),
            );
            continue;
        }
        let id = names::ident(&c);
        let forms = [
            (id.clone(), "coordinate"),
            (names::rate_ident(&id, "d"), "velocity"),
            (names::rate_ident(&id, "dd"), "acceleration"),
        ];
        let mut clash = None;
        for (form, what) in &forms {
            if let Some(&(other, other_what)) = taken.get(form) {
                clash = Some((form.clone(), *what, other, other_what));
                break;
            }
        }
        if let Some((form, what, other, other_what)) = clash {
            let o = &robot.joints[other];
            if o.name.text == *t {
                // a duplicate name, reported as such
                continue;
            }
            let how = if (what, other_what) == ("coordinate", "coordinate") {
                String::new()
            } else {
                format!(" (the {other_what} of the one, the {what} of the other)")
            };
            errors.push(
                Diag::new(format!(
                    "joints `{}` and `{t}` are both `{form}` in generated code{how}",
                    o.name.text
                ))
                .at(j.name.span.clone(), format!("`{form}` in generated code"))
                .also(o.name.span.clone(), format!("also `{form}`"))
                .note("a movable joint's coordinate name is its name with ASCII letters lower-cased and every run of other characters as one `_` (`joint_0.0` is `joint_0_0`); velocities are `<q>_d`, accelerations `<q>_dd`")
                .help("rename one of the joints in the URDF"),
            );
            continue;
        }
        for (form, what) in forms {
            taken.insert(form, (ji, what));
        }
    }
    coords
}

/// The frames the written model has (every link, and the frame at rest of
/// every moving joint whose origin rotates, named as [`rest_frame_name`]
/// says) are distinct in generated code: no two are the same identifier
/// (`Link` and `link`, `arm 1` and `arm_1`).
fn frame_names(robot: &Robot, errors: &mut Vec<Diag>) {
    let links: std::collections::HashSet<&str> = robot.links.iter().map(|l| l.name.text.as_str()).collect();
    // a link `base` is the base frame (the root) or the frame `urdf_base`
    // (any other link): in both cases no frame `base`
    let mut frames: Vec<(String, &super::read::Named, bool)> = robot
        .links
        .iter()
        .map(|l| {
            let name = if l.name.text == "base" {
                renamed_base(robot)
            } else {
                l.name.text.clone()
            };
            (name, &l.name, true)
        })
        .collect();
    for j in &robot.joints {
        if j.kind != Kind::Fixed && j.origin.rpy.iter().any(|&x| x != 0.0) {
            frames.push((rest_frame_name(&j.name.text, |n| links.contains(n)), &j.name, false));
        }
    }
    let mut taken: HashMap<String, usize> = HashMap::new();
    for (i, (name, at, is_link)) in frames.iter().enumerate() {
        if names::control_character(name).is_some() {
            continue;
        }
        let id = names::frame_ident(name);
        let Some(&k) = taken.get(&id) else {
            taken.insert(id, i);
            continue;
        };
        let (other, other_at, other_is_link) = &frames[k];
        if name == other && is_link == other_is_link {
            // two links or two joints of one name, reported as such
            continue;
        }
        let what = |frame: &str, n: &super::read::Named, link: bool| match (link, frame == n.text) {
            (true, _) => format!("link `{frame}`"),
            (false, true) => format!("the frame at rest of joint `{frame}`"),
            (false, false) => format!("the frame at rest of joint `{}` (`{frame}`)", n.text),
        };
        let (a, b) = (what(other, other_at, *other_is_link), what(name, at, *is_link));
        errors.push(
            Diag::new(if name == other {
                format!("{a} and {b} are both the frame `{name}`")
            } else {
                format!("{a} and {b} are both `{id}` in generated code")
            })
            .at(at.span.clone(), format!("`{id}` in function names"))
            .also(other_at.span.clone(), format!("also `{id}`"))
            .note(format!(
                "every link is a frame of the model, and so is the frame at rest of a moving joint whose origin rotates; generated functions are named after frames with ASCII letters lower-cased, other letters and digits as `u<hex>` and every run of other characters as one `_` (`fk_{id}`, `jacobian_{id}`, ...)"
            ))
            .help(format!(
                "rename one of the {} in the URDF",
                if *is_link && *other_is_link { "links" } else { "links or joints" }
            )),
        );
    }
}

/// The frame name of a moving joint's frame at rest: the joint's name, or
/// `<joint>_origin` when a link has that name.
pub(crate) fn rest_frame_name(joint: &str, is_link: impl Fn(&str) -> bool) -> String {
    if is_link(joint) {
        format!("{joint}_origin")
    } else {
        joint.to_string()
    }
}

fn mimics(robot: &Robot, errors: &mut Vec<Diag>) {
    let by_name: HashMap<&str, usize> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.text.as_str(), i))
        .collect();
    for (ji, j) in robot.joints.iter().enumerate() {
        let Some(m) = &j.mimic else { continue };
        if j.kind == Kind::Fixed {
            // a fixed joint does not move: its <mimic> (left in published
            // files whose joints were fixed to reduce a model, as in
            // Talos's grippers) says nothing; the import ignores it
            continue;
        }
        let Some(&ti) = by_name.get(m.joint.text.as_str()) else {
            errors.push(
                Diag::new(format!(
                    "joint `{}` mimics `{}`, which does not exist",
                    j.name.text, m.joint.text
                ))
                .at(m.joint.span.clone(), "no joint of this name")
                .help_opt(names::did_you_mean(
                    &m.joint.text,
                    robot.joints.iter().map(|j| j.name.text.as_str()),
                )),
            );
            continue;
        };
        let t = &robot.joints[ti];
        let problem = if ti == ji {
            Some("a joint cannot mimic itself".to_string())
        } else if t.kind == Kind::Fixed {
            Some("a fixed joint is not mimicked (it has no coordinate to follow)".to_string())
        } else if j.kind.rotates() != t.kind.rotates() {
            Some(format!(
                "`{}` is {} and `{}` is {}: a mimic joint follows a joint of its own kind here",
                j.name.text,
                j.kind.word(),
                t.name.text,
                t.kind.word()
            ))
        } else {
            // a loop of mimics
            let mut k = ti;
            let mut steps = 0;
            while let Some(next) = robot.joints[k]
                .mimic
                .as_ref()
                .and_then(|m| by_name.get(m.joint.text.as_str()))
            {
                k = *next;
                steps += 1;
                if k == ji {
                    break;
                }
                if steps > robot.joints.len() {
                    break;
                }
            }
            (k == ji).then(|| "the mimic joints form a loop (each follows the next)".to_string())
        };
        if let Some(p) = problem {
            errors.push(
                Diag::new(format!("joint `{}` cannot mimic `{}`: {p}", j.name.text, t.name.text))
                    .at(m.joint.span.clone(), "this mimic")
                    .help("a mimic joint follows one independent (or mimic) joint of the same kind, without loops"),
            );
        }
    }
}

/// The rotation matrix of URDF roll-pitch-yaw angles: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub(crate) fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The tensor of an `<inertial>` in the link frame: `R I R^T` with `R` the
/// rotation of the inertial's origin (URDF gives the tensor in the
/// inertial frame).
pub(crate) fn link_tensor(i: &super::read::Inertial) -> [[f64; 3]; 3] {
    let [ixx, ixy, ixz, iyy, iyz, izz] = i.tensor;
    let t = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    if i.origin.rpy == [0.0; 3] {
        return t;
    }
    let r = rpy_matrix(i.origin.rpy);
    let mut rt = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            rt[a][b] = (0..3).map(|k| r[a][k] * t[k][b]).sum();
        }
    }
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = (0..3).map(|k| rt[a][k] * r[b][k]).sum();
        }
    }
    // exactly symmetric
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let m = 0.5 * (out[a][b] + out[b][a]);
        out[a][b] = m;
        out[b][a] = m;
    }
    out
}

/// Whether a link's inertial is no body at all (zero mass and tensor):
/// URDF's way of writing a massless link.
pub(crate) fn is_empty(i: &super::read::Inertial) -> bool {
    i.mass == 0.0 && i.tensor.iter().all(|&x| x == 0.0)
}

fn inertia(link: &str, i: &super::read::Inertial, errors: &mut Vec<Diag>) {
    if is_empty(i) {
        return;
    }
    let [ixx, ixy, ixz, iyy, iyz, izz] = i.tensor;
    let t = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    // the model format's rule: positive semi-definite within its tolerance
    // (point masses and rounding residue are physical); the triangle
    // inequality is left to the written model (`check_triangle = false`
    // where the published tensor violates it)
    if let Err(crate::inertia::TensorError::NotPsd { eigenvalues: e }) = crate::inertia::check_tensor(&t, false) {
        errors.push(
            Diag::new(format!("the inertia tensor of link `{link}` is not positive semi-definite"))
                .at(i.span.clone(), format!("principal moments {:.6e}, {:.6e}, {:.6e} kg m^2", e[0], e[1], e[2]))
                .help("no principal moment of a body is negative: check the signs of the products of inertia (URDF's `ixy` is -∫xy dm) and the units (kg m^2)")
                .note(format!(
                    "accepted: moments down to -(1e-6 of their sum + {:e} kg m^2), so point masses and rounding residue pass",
                    crate::inertia::ABS_TOL
                )),
        );
    }
}
