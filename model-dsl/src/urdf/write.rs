//! Writing a checked URDF robot as model-file text (TOML), with a comment
//! at every value saying where in the URDF it came from.
//!
//! Every link becomes a `[[frame]]` of the same name (so any link can be an
//! output), except a root link called `base`, which is the model's base
//! frame (a link `base` below the root is the frame `urdf_base`). A joint
//! becomes a `[joints.<name>]` table (revolute and continuous:
//! `revolute`; prismatic: `prismatic`; fixed: none) and the
//! frame of its child link. A moving joint whose origin rotates (`rpy` not
//! zero) adds a fixed frame named after the joint, its frame at rest
//! (`Trans(xyz) Rpy(rpy)`), under which the child link's frame turns or
//! slides. Every length and angle carries its unit (`"0.1 m"`,
//! `"1.5708 rad"`), so the text means the same in a file whose default
//! units are mm and degrees.
//!
//! Text from the URDF (names, the file name) is escaped wherever it is
//! written: TOML string escapes in values, `\u{..}` escapes of control,
//! line-breaking and bidirectional-text characters in comments, so that
//! no name can end a comment or start a line of its own. The written text
//! keeps a map from its byte ranges to the URDF element each came from
//! ([`Out::source`]), so that a problem the model-file checks find in it
//! is reported at the URDF's line and column.

use super::check::{is_empty, link_tensor, prefixed_name, rest_frame_name, Tree};
use super::read::{Joint, Kind, Link, Robot};
use crate::inertia::{check_tensor, TensorError};
use crate::names::is_control_char;
use std::fmt::Write;
use std::ops::Range;

/// Model-file text being written, with the URDF span each part came from.
pub(crate) struct Out {
    pub text: String,
    /// (start in `text`, URDF byte range) at every change of source, in
    /// order; the first starts at 0.
    map: Vec<(usize, Range<usize>)>,
    at: Range<usize>,
}

impl Out {
    fn new(at: Range<usize>) -> Out {
        Out {
            text: String::new(),
            map: Vec::new(),
            at,
        }
    }

    /// Text written from now on comes from the URDF range `at`.
    fn from(&mut self, at: &Range<usize>) {
        self.at = at.clone();
    }

    fn push_str(&mut self, s: &str) {
        let _ = self.write_str(s);
    }

    fn push(&mut self, c: char) {
        let _ = self.write_char(c);
    }

    /// The URDF byte range the written text at byte `at` came from.
    pub(crate) fn source(&self, at: usize) -> Range<usize> {
        let i = self.map.partition_point(|m| m.0 <= at);
        match self.map.get(i.saturating_sub(1)) {
            Some(m) => m.1.clone(),
            None => self.at.clone(),
        }
    }
}

impl Write for Out {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        if self.map.last().is_none_or(|m| m.1 != self.at) {
            let start = if self.map.is_empty() { 0 } else { self.text.len() };
            self.map.push((start, self.at.clone()));
        }
        self.text.push_str(s);
        Ok(())
    }
}

/// Text from the URDF as it is put in a comment: control, line-breaking
/// and bidirectional-text characters (line feed, CR, U+0085, U+2028, ...)
/// and backslashes written as escapes (`\n`, `\u{2028}`, `\\`), so the
/// comment stays one line that shows what the URDF holds.
pub(crate) fn shown(s: &str) -> String {
    // backslashes first, so that an escape in the comment is always one
    crate::names::shown(&s.replace('\\', "\\\\"), usize::MAX)
}

/// A number as the shortest text that reads back as the same `f64`.
fn num(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v:?}")
}

/// A TOML basic string: `"` and `\` escaped, and every control,
/// line-breaking or bidirectional-text character as an escape (`\n`,
/// `\t`, `\u2028`), so the value is one line of the file.
fn toml_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c if is_control_char(c) || c == '\u{feff}' => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn with_unit(v: f64, unit: &str) -> String {
    format!("\"{} {unit}\"", num(v))
}

fn vec3(v: [f64; 3], unit: &str) -> String {
    format!(
        "[{}, {}, {}]",
        with_unit(v[0], unit),
        with_unit(v[1], unit),
        with_unit(v[2], unit)
    )
}

/// An angle of a pose: a multiple of pi/2 to within f64 rounding (how
/// URDF files write `pi/2`: `1.5707963267948966`) is written exactly
/// (`"pi/2"`), so that the symbolic engine folds its sine and cosine;
/// any other value as written (`"1.5708 rad"`).
fn angle(v: f64) -> String {
    let k = (v / std::f64::consts::FRAC_PI_2).round();
    if k == 0.0 || k.abs() > 8.0 || (v - k * std::f64::consts::FRAC_PI_2).abs() > 4.0 * f64::EPSILON * v.abs() {
        return with_unit(v, "rad");
    }
    let k = k as i64;
    let text = match (k % 2 == 0, k / 2, k) {
        (true, 1, _) => "pi".to_string(),
        (true, -1, _) => "-pi".to_string(),
        (true, h, _) => format!("{h}*pi"),
        (false, _, 1) => "pi/2".to_string(),
        (false, _, -1) => "-pi/2".to_string(),
        (false, _, k) => format!("{k}*pi/2"),
    };
    format!("\"{text}\"")
}

fn angles(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", angle(v[0]), angle(v[1]), angle(v[2]))
}

/// The comment for angles written exactly: their values in the URDF.
fn exact_note(v: [f64; 3]) -> String {
    if v.iter().all(|&x| angle(x).ends_with(" rad\"") || x == 0.0) {
        return String::new();
    }
    format!(" = {} {} {} in the URDF", num(v[0]), num(v[1]), num(v[2]))
}

fn nonzero(v: [f64; 3]) -> bool {
    v.iter().any(|&x| x != 0.0)
}

/// The frame name of the link called `name`: its name, but for a link
/// `base` that is not the root ([`Tree::base_link`], `urdf_base`).
fn link_frame<'a>(tree: &'a Tree, name: &'a str) -> &'a str {
    match &tree.base_link {
        Some(renamed) if name == "base" => renamed,
        _ => name,
    }
}

/// The frame name of a moving joint's rest frame: the joint's name, or
/// `<joint>_origin` when a link has that name.
fn joint_frame_name(tree: &Tree, j: &Joint) -> String {
    rest_frame_name(&j.name.text, |n| tree.link_index.contains_key(n))
}

/// The model text of a URDF robot's links and joints (no `[model]`, no
/// `[outputs]`); `file` names the URDF in the comments.
pub(crate) fn body(robot: &Robot, tree: &Tree, file: &str) -> Out {
    let mut out = Out::new(robot.name.span.clone());
    body_into(&mut out, robot, tree, file);
    out
}

fn body_into(out: &mut Out, robot: &Robot, tree: &Tree, file: &str) {
    let file = &shown(file);
    let root = &robot.links[tree.root];
    out.from(&root.name.span);
    let root_is_base = root.name.text == "base";
    if root_is_base {
        let _ = writeln!(
            out,
            "# Root link `base` ({file} line {}): the model's base frame.{}",
            root.line,
            if root.inertial.is_some() {
                " Its <inertial> does not move and is not used."
            } else {
                ""
            }
        );
    } else {
        let _ = writeln!(
            out,
            "# Root link `{}` ({file} line {}), fixed at the model's base frame.",
            shown(&root.name.text),
            root.line
        );
        let _ = writeln!(
            out,
            "[[frame]]\nname = {}\nparent = \"base\"",
            toml_str(&root.name.text)
        );
        inertia_line(out, root, file);
        if tree.children[tree.root].is_empty() {
            out.from(&root.name.span);
            out.push_str("tool = true\n");
        }
    }
    // depth first from the root, children in file order
    let mut stack: Vec<usize> = tree.children[tree.root].iter().rev().copied().collect();
    while let Some(ji) = stack.pop() {
        let j = &robot.joints[ji];
        let c = tree.link_index[&j.child.text];
        joint(out, robot, tree, ji, &robot.links[c], root_is_base, file);
        stack.extend(tree.children[c].iter().rev().copied());
    }
}

/// The coordinate name of the joint called `name` ([`Tree::coords`]).
fn coord<'a>(robot: &Robot, tree: &'a Tree, name: &str) -> &'a str {
    let i = robot
        .joints
        .iter()
        .position(|j| j.name.text == name)
        .expect("a checked joint");
    &tree.coords[i]
}

fn joint(out: &mut Out, robot: &Robot, tree: &Tree, ji: usize, link: &Link, root_is_base: bool, file: &str) {
    let j = &robot.joints[ji];
    let q = tree.coords[ji].as_str();
    let parent = if root_is_base && j.parent.text == "base" {
        "base".to_string()
    } else {
        link_frame(tree, &j.parent.text).to_string()
    };
    out.from(&j.name.span);
    let _ = writeln!(
        out,
        "\n# ---- joint `{}` ({}, {file} line {}): `{}` -> `{}` ----",
        shown(&j.name.text),
        j.kind.word(),
        j.line,
        shown(&j.parent.text),
        shown(&j.child.text)
    );
    if j.kind != Kind::Fixed {
        let _ = writeln!(out, "[joints.{q}]");
        if q != j.name.text {
            let _ = writeln!(
                out,
                "urdf_name = {}  # the coordinate is `{q}` in the model and in generated code",
                toml_str(&j.name.text)
            );
        }
        let (kind, unit, per_s, force) = if j.kind.rotates() {
            ("revolute", "rad", "rad/s", "N m")
        } else {
            ("prismatic", "m", "m/s", "N")
        };
        let _ = writeln!(out, "kind = \"{kind}\"");
        if let Some(l) = &j.limit {
            if let (Some(lo), Some(hi), true) = (l.lower, l.upper, j.kind != Kind::Continuous) {
                let _ = writeln!(
                    out,
                    "limits = [{}, {}]  # <limit lower upper>",
                    with_unit(lo, unit),
                    with_unit(hi, unit)
                );
            }
        }
        if let Some(m) = &j.mimic {
            let leader = coord(robot, tree, &m.joint.text);
            let mut e = if m.multiplier == 1.0 {
                leader.to_string()
            } else {
                format!("{}*{leader}", num(m.multiplier))
            };
            if m.offset != 0.0 {
                let sign = if m.offset < 0.0 { '-' } else { '+' };
                let _ = write!(e, " {sign} {} {unit}", num(m.offset.abs()));
            }
            out.from(&m.joint.span);
            let _ = writeln!(out, "coupling = {}  # <mimic joint multiplier offset>", toml_str(&e));
            out.from(&j.name.span);
        }
        if let Some(l) = &j.limit {
            let mut parts = Vec::new();
            if let Some(e) = l.effort {
                parts.push(format!("effort {} {force}", num(e)));
            }
            if let Some(v) = l.velocity {
                parts.push(format!("velocity {} {per_s}", num(v)));
            }
            if !parts.is_empty() {
                let _ = writeln!(
                    out,
                    "# <limit>: {} (documentation only: not used by the kernels)",
                    parts.join(", ")
                );
            }
        }
        if let Some((d, f)) = j.dynamics {
            let mut parts = Vec::new();
            if let Some(d) = d {
                parts.push(format!("damping {}", num(d)));
            }
            if let Some(f) = f {
                parts.push(format!("friction {}", num(f)));
            }
            if !parts.is_empty() {
                let _ = writeln!(
                    out,
                    "# <dynamics>: {} (not used: write `viscous` / `coulomb` here to model friction)",
                    parts.join(", ")
                );
            }
        }
        out.push('\n');
    }
    let o = &j.origin;
    let mut link_parent = parent;
    let mut xyz_in_link = o.xyz;
    if j.kind != Kind::Fixed && nonzero(o.rpy) {
        let name = joint_frame_name(tree, j);
        let _ = writeln!(
            out,
            "# the frame of joint `{}` at rest: <origin xyz rpy>",
            shown(&j.name.text)
        );
        let _ = writeln!(out, "[[frame]]\nname = {}", toml_str(&name));
        out.from(&j.parent.span);
        let _ = writeln!(out, "parent = {}", toml_str(&link_parent));
        out.from(&j.name.span);
        if nonzero(o.xyz) {
            let _ = writeln!(out, "translation = {}", vec3(o.xyz, "m"));
        }
        let _ = writeln!(out, "rpy = {}  # <origin rpy>{}\n", angles(o.rpy), exact_note(o.rpy));
        link_parent = name;
        xyz_in_link = [0.0; 3];
    }
    out.from(&link.name.span);
    let frame = link_frame(tree, &link.name.text);
    if frame != link.name.text {
        let _ = writeln!(
            out,
            "# link `base` is the frame `{frame}`: `base` is the model's fixed base frame (the root link's parent)"
        );
    }
    let _ = writeln!(out, "[[frame]]\nname = {}", toml_str(frame));
    out.from(
        if link_parent == link_frame(tree, &j.parent.text) || link_parent == "base" {
            &j.parent.span
        } else {
            &j.name.span
        },
    );
    let _ = writeln!(out, "parent = {}", toml_str(&link_parent));
    out.from(&j.name.span);
    match j.kind {
        Kind::Fixed => {
            if nonzero(o.xyz) {
                let _ = writeln!(out, "translation = {}  # <origin xyz>", vec3(o.xyz, "m"));
            }
            if nonzero(o.rpy) {
                let _ = writeln!(out, "rpy = {}  # <origin rpy>{}", angles(o.rpy), exact_note(o.rpy));
            }
            if let Some(m) = &j.mimic {
                out.from(&m.joint.span);
                let _ = writeln!(
                    out,
                    "# <mimic joint=\"{}\"> ignored: a fixed joint does not move",
                    shown(&m.joint.text)
                );
                out.from(&j.name.span);
            }
        }
        Kind::Revolute | Kind::Continuous => {
            if nonzero(xyz_in_link) {
                let _ = writeln!(out, "translation = {}  # <origin xyz>", vec3(xyz_in_link, "m"));
            }
            let a = j.axis;
            let _ = writeln!(
                out,
                "axis_angle = {{ axis = [{}, {}, {}], angle = {} }}  # <axis xyz>",
                num(a[0]),
                num(a[1]),
                num(a[2]),
                toml_str(q)
            );
        }
        Kind::Prismatic => {
            let parts: Vec<String> = (0..3)
                .map(|k| {
                    let (x, a) = (xyz_in_link[k], j.axis[k]);
                    let q = format!("{}*{q}", num(a));
                    match (x == 0.0, a == 0.0) {
                        (_, true) => with_unit(x, "m"),
                        (true, false) => toml_str(&q),
                        (false, false) => {
                            let sign = if x < 0.0 { '-' } else { '+' };
                            toml_str(&format!("{q} {sign} {} m", num(x.abs())))
                        }
                    }
                })
                .collect();
            let _ = writeln!(
                out,
                "translation = [{}]  # <origin xyz> + <axis xyz> times the joint",
                parts.join(", ")
            );
        }
    }
    inertia_line(out, link, file);
    if tree.children[tree.link_index[&link.name.text]].is_empty() {
        out.from(&link.name.span);
        out.push_str("tool = true\n");
    }
}

fn inertia_line(out: &mut Out, link: &Link, file: &str) {
    let Some(i) = &link.inertial else { return };
    out.from(&i.span);
    if is_empty(i) {
        let _ = writeln!(
            out,
            "# <inertial> of `{}`: mass and tensor 0, no body",
            shown(&link.name.text)
        );
        return;
    }
    let t = link_tensor(i);
    let rotated = nonzero(i.origin.rpy);
    let _ = writeln!(
        out,
        "# <inertial> of `{}` ({file} line {}): com = <origin xyz>; tensor {}",
        shown(&link.name.text),
        link.line,
        if rotated {
            format!(
                "R I R^T with R = Rpy({} {} {}) of <origin rpy> (URDF gives it in the inertial frame; here in the link frame)",
                num(i.origin.rpy[0]),
                num(i.origin.rpy[1]),
                num(i.origin.rpy[2])
            )
        } else {
            "as written (kg m^2)".to_string()
        }
    );
    let triangle = !matches!(check_tensor(&t, true), Err(TensorError::Triangle { .. }));
    if !triangle {
        let _ = writeln!(
            out,
            "# (the URDF's tensor violates the triangle inequality of principal moments; accepted as published)"
        );
    }
    let _ = writeln!(
        out,
        "inertia = {{ mass = {}, com = {}, ixx = {}, iyy = {}, izz = {}, ixy = {}, ixz = {}, iyz = {}{} }}",
        num(i.mass),
        vec3(i.origin.xyz, "m"),
        num(t[0][0]),
        num(t[1][1]),
        num(t[2][2]),
        num(t[0][1]),
        num(t[0][2]),
        num(t[1][2]),
        if triangle { "" } else { ", check_triangle = false" }
    );
}

/// The whole model file of a URDF robot: `[model]`, the body, and
/// `[outputs]` (FK and Jacobians of the leaf links, all dynamics when the
/// robot has inertial data).
pub(crate) fn full(robot: &Robot, tree: &Tree, file: &str) -> Out {
    let mut out = Out::new(robot.name.span.clone());
    let _ = writeln!(
        out,
        "# Imported from the URDF file `{}` (robot `{}`) by `modelc import`.\n\
         # Every URDF link is a frame of the same name; the comments say where each\n\
         # value came from. Extend this file like any model (frames, tools, outputs),\n\
         # or keep the URDF as the source of truth with `urdf = {}`.\n",
        shown(file),
        shown(&robot.name.text),
        toml_str(file)
    );
    let _ = writeln!(
        out,
        "[model]\nname = {}{}\nunits = {{ length = \"m\", angle = \"rad\" }}\ngravity = [0, 0, -9.81]  # URDF has no gravity: -z, as in ROS (REP 103)\n",
        toml_str(&model_name(&robot.name.text)),
        if prefixed_name(&robot.name.text) {
            format!(
                "  # the robot `{}`: its name alone gives no module name ({})",
                shown(&robot.name.text),
                crate::names::module_name_problem(&crate::names::module_name(&robot.name.text)).unwrap_or("")
            )
        } else {
            String::new()
        }
    );
    body_into(&mut out, robot, tree, file);
    out.from(&robot.name.span);
    let leaves: Vec<&Link> = robot
        .links
        .iter()
        .enumerate()
        .filter(|(i, l)| tree.children[*i].is_empty() && !(*i == tree.root && l.name.text == "base"))
        .map(|(_, l)| l)
        .collect();
    let moving = robot.joints.iter().any(|j| j.kind != Kind::Fixed && j.mimic.is_none());
    let bodies = robot
        .links
        .iter()
        .enumerate()
        .any(|(i, l)| i != tree.root && l.inertial.as_ref().is_some_and(|x| !is_empty(x)));
    out.push_str("\n[outputs]\n");
    list(&mut out, "fk", &leaves, tree, &robot.name.span);
    if moving {
        list(&mut out, "jacobian", &leaves, tree, &robot.name.span);
        if bodies {
            out.push_str("dynamics = \"all\"\n");
        }
    }
    out
}

/// `key = ["link", ...]`, each name mapped to its link's name in the URDF.
fn list(out: &mut Out, key: &str, links: &[&Link], tree: &Tree, robot: &Range<usize>) {
    let _ = write!(out, "{key} = [");
    for (k, l) in links.iter().enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        out.from(&l.name.span);
        out.push_str(&toml_str(link_frame(tree, &l.name.text)));
        out.from(robot);
    }
    out.push_str("]\n");
}

/// The model name of a robot: its name with every control, line-breaking
/// or bidirectional-text character as a space (a model name is one line
/// of plain text; the module name is the same either way), prefixed with
/// `robot_` when the name alone gives no module name ([`prefixed_name`]:
/// `2dof_planar` -> `robot_2dof_planar`).
fn model_name(robot: &str) -> String {
    let name: String = robot
        .chars()
        .map(|c| if is_control_char(c) || c == '\u{feff}' { ' ' } else { c })
        .collect();
    if prefixed_name(robot) {
        format!("robot_{name}")
    } else {
        name
    }
}
