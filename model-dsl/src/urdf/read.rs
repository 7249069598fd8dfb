//! Reading a URDF file: XML (roxmltree, which keeps the byte position of
//! every element and attribute) into the plain structs of [`Robot`], with
//! a diagnostic at the element or attribute of every problem found.
//!
//! Read: `<robot name>`, `<link name>` with `<inertial>` (`<origin>`,
//! `<mass>`, `<inertia>`), `<joint name type>` with `<origin>`,
//! `<parent>`, `<child>`, `<axis>`, `<limit>`, `<mimic>`, `<dynamics>`.
//! Everything else (`<visual>`, `<collision>` and their meshes,
//! `<material>`, `<transmission>`, `<gazebo>`, `<calibration>`,
//! `<safety_controller>`, unknown elements) is skipped without a message.

use crate::diag::Diag;
use roxmltree::{Attribute, Node};
use std::ops::Range;

/// What a URDF joint does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl Kind {
    pub(crate) fn word(self) -> &'static str {
        match self {
            Kind::Revolute => "revolute",
            Kind::Continuous => "continuous",
            Kind::Prismatic => "prismatic",
            Kind::Fixed => "fixed",
        }
    }
    /// Whether it rotates (revolute or continuous).
    pub(crate) fn rotates(self) -> bool {
        matches!(self, Kind::Revolute | Kind::Continuous)
    }
}

/// A name with the byte range of its text in the file.
#[derive(Clone, Debug)]
pub(crate) struct Named {
    pub text: String,
    pub span: Range<usize>,
}

/// `<origin xyz rpy>` (identity when absent).
#[derive(Clone, Debug, Default)]
pub(crate) struct Origin {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

/// `<inertial>` of a link.
#[derive(Clone, Debug)]
pub(crate) struct Inertial {
    pub origin: Origin,
    pub mass: f64,
    /// ixx, ixy, ixz, iyy, iyz, izz, as written (in the inertial frame).
    pub tensor: [f64; 6],
    /// The `<inertial>` element's start tag.
    pub span: Range<usize>,
}

/// `<link>`.
#[derive(Clone, Debug)]
pub(crate) struct Link {
    pub name: Named,
    pub inertial: Option<Inertial>,
    /// Line of the `<link>` element (for comments in the written model).
    pub line: usize,
}

/// `<limit>` of a joint (position limits only when both are given).
#[derive(Clone, Debug, Default)]
pub(crate) struct Limit {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// `<mimic joint multiplier offset>`.
#[derive(Clone, Debug)]
pub(crate) struct Mimic {
    pub joint: Named,
    pub multiplier: f64,
    pub offset: f64,
}

/// `<joint>`.
#[derive(Clone, Debug)]
pub(crate) struct Joint {
    pub name: Named,
    pub kind: Kind,
    pub origin: Origin,
    pub parent: Named,
    pub child: Named,
    /// Unit axis (normalised here; `[1, 0, 0]` when absent; unused when fixed).
    pub axis: [f64; 3],
    pub limit: Option<Limit>,
    pub mimic: Option<Mimic>,
    /// `<dynamics damping friction>`, as written.
    pub dynamics: Option<(Option<f64>, Option<f64>)>,
    /// Line of the `<joint>` element.
    pub line: usize,
}

/// A whole `<robot>`.
#[derive(Clone, Debug)]
pub(crate) struct Robot {
    pub name: Named,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

/// The start tag `<name` of an element (where its diagnostics point).
pub(crate) fn tag_span(n: &Node) -> Range<usize> {
    let s = n.range().start;
    let text = n.document().input_text();
    let end = text[s + 1..]
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .map_or(text.len(), |e| s + 1 + e);
    s..end
}

fn line_of(src: &str, at: usize) -> usize {
    src[..at.min(src.len())].matches('\n').count() + 1
}

fn attr<'a, 'input>(n: &Node<'a, 'input>, name: &str) -> Option<Attribute<'a, 'input>> {
    n.attributes().find(|a| a.name() == name && a.namespace().is_none())
}

/// Reads one element's parts, collecting diagnostics.
struct Reader<'e> {
    errors: &'e mut Vec<Diag>,
}

impl Reader<'_> {
    fn required<'a, 'i>(&mut self, n: &Node<'a, 'i>, name: &str, example: &str) -> Option<Attribute<'a, 'i>> {
        let a = attr(n, name);
        if a.is_none() {
            let tag = n.tag_name().name();
            self.errors.push(
                Diag::new(format!("`<{tag}>` has no `{name}` attribute"))
                    .at(tag_span(n), format!("`{name}` missing here"))
                    .help(format!("write e.g. `<{tag} {name}=\"{example}\" ...>`")),
            );
        }
        a
    }

    fn name(&mut self, n: &Node, attr_name: &str, example: &str) -> Option<Named> {
        let a = self.required(n, attr_name, example)?;
        let text = a.value().to_string();
        if text.trim().is_empty() {
            self.errors.push(
                Diag::new(format!("`{attr_name}` is empty"))
                    .at(a.range_value(), "empty name")
                    .help("give every link and joint a non-empty, unique name"),
            );
            return None;
        }
        Some(Named {
            text,
            span: a.range_value(),
        })
    }

    /// One finite number.
    fn number(&mut self, a: &Attribute) -> Option<f64> {
        let v = a.value().trim();
        match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Some(x),
            Ok(_) => {
                self.errors.push(
                    Diag::new(format!("`{}` is not a finite number", a.name()))
                        .at(a.range_value(), format!("`{v}` here"))
                        .help("URDF values are finite decimal numbers such as `0.15` or `-1.2e-3`; NaN and infinity are not accepted"),
                );
                None
            }
            Err(_) => {
                self.errors.push(
                    Diag::new(format!("`{}` is not a number", a.name()))
                        .at(a.range_value(), format!("`{v}` here"))
                        .help("URDF values are decimal numbers such as `0.15` or `-1.2e-3` (expressions are xacro, which is not read: run xacro first)"),
                );
                None
            }
        }
    }

    fn opt_number(&mut self, n: &Node, name: &str) -> Option<Option<f64>> {
        match attr(n, name) {
            None => Some(None),
            Some(a) => self.number(&a).map(Some),
        }
    }

    /// Three finite numbers separated by spaces.
    fn vec3(&mut self, a: &Attribute) -> Option<[f64; 3]> {
        let parts: Vec<&str> = a.value().split_whitespace().collect();
        if parts.len() != 3 {
            self.errors.push(
                Diag::new(format!("`{}` needs three numbers, found {}", a.name(), parts.len()))
                    .at(a.range_value(), "here")
                    .help(format!("write e.g. `{}=\"0 0 0.1\"`", a.name())),
            );
            return None;
        }
        let mut out = [0.0; 3];
        for (o, p) in out.iter_mut().zip(&parts) {
            match p.parse::<f64>() {
                Ok(x) if x.is_finite() => *o = x,
                _ => {
                    self.errors.push(
                        Diag::new(format!("`{}` holds `{p}`, which is not a finite number", a.name()))
                            .at(a.range_value(), "here")
                            .help("write three decimal numbers separated by spaces; NaN and infinity are not accepted"),
                    );
                    return None;
                }
            }
        }
        Some(out)
    }

    fn origin(&mut self, parent: &Node) -> Option<Origin> {
        let mut o = Origin::default();
        let Some(n) = child(parent, "origin") else {
            return Some(o);
        };
        let mut ok = true;
        if let Some(a) = attr(&n, "xyz") {
            match self.vec3(&a) {
                Some(v) => o.xyz = v,
                None => ok = false,
            }
        }
        if let Some(a) = attr(&n, "rpy") {
            match self.vec3(&a) {
                Some(v) => o.rpy = v,
                None => ok = false,
            }
        }
        ok.then_some(o)
    }

    fn inertial(&mut self, n: &Node) -> Option<Inertial> {
        let origin = self.origin(n);
        let Some(m) = child(n, "mass") else {
            self.errors.push(
                Diag::new("`<inertial>` has no `<mass>`")
                    .at(tag_span(n), "no mass in here")
                    .help("write e.g. `<mass value=\"1.2\"/>` (kg), or remove the `<inertial>` of a massless link"),
            );
            return None;
        };
        let mass = self.required(&m, "value", "1.2").and_then(|a| {
            let v = self.number(&a)?;
            if v < 0.0 {
                self.errors.push(
                    Diag::new("the mass is negative")
                        .at(a.range_value(), format!("{v} kg"))
                        .help("a mass is at least 0 kg"),
                );
                return None;
            }
            Some(v)
        });
        let Some(i) = child(n, "inertia") else {
            self.errors.push(
                Diag::new("`<inertial>` has no `<inertia>`")
                    .at(tag_span(n), "no inertia tensor in here")
                    .help("write e.g. `<inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/>` (kg m^2)"),
            );
            return None;
        };
        let mut tensor = [0.0; 6];
        let mut ok = true;
        for (k, key) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            match self.required(&i, key, "0").and_then(|a| self.number(&a)) {
                Some(v) => tensor[k] = v,
                None => ok = false,
            }
        }
        Some(Inertial {
            origin: origin?,
            mass: mass?,
            tensor: if ok { tensor } else { return None },
            span: tag_span(n),
        })
    }

    fn link(&mut self, src: &str, n: &Node) -> Option<Link> {
        let name = self.name(n, "name", "link1");
        let inertial = match child(n, "inertial") {
            Some(i) => Some(self.inertial(&i)?),
            None => None,
        };
        Some(Link {
            name: name?,
            inertial,
            line: line_of(src, n.range().start),
        })
    }

    fn joint(&mut self, src: &str, n: &Node) -> Option<Joint> {
        let name = self.name(n, "name", "joint1");
        let kind = self
            .required(n, "type", "revolute")
            .and_then(|a| self.kind(&a, name.as_ref()));
        let origin = self.origin(n);
        let link_ref = |r: &mut Self, tag: &str| -> Option<Named> {
            match child(n, tag) {
                Some(c) => r.name(&c, "link", "link1"),
                None => {
                    r.errors.push(
                        Diag::new(format!(
                            "joint `{}` has no `<{tag}>`",
                            name.as_ref().map(|x| x.text.as_str()).unwrap_or("?")
                        ))
                        .at(tag_span(n), format!("no `<{tag} link=\"...\"/>` in here"))
                        .help(format!("every joint names its {tag} link: `<{tag} link=\"link1\"/>`")),
                    );
                    None
                }
            }
        };
        let parent = link_ref(self, "parent");
        let child_link = link_ref(self, "child");
        let axis = self.axis(n, kind);
        let limit = match child(n, "limit") {
            Some(l) => Some(self.limit(&l)?),
            None => None,
        };
        let mimic = match child(n, "mimic") {
            Some(m) => Some(self.mimic(&m)?),
            None => None,
        };
        let dynamics = match child(n, "dynamics") {
            Some(d) => Some((self.opt_number(&d, "damping")?, self.opt_number(&d, "friction")?)),
            None => None,
        };
        Some(Joint {
            name: name?,
            kind: kind?,
            origin: origin?,
            parent: parent?,
            child: child_link?,
            axis: axis?,
            limit,
            mimic,
            dynamics,
            line: line_of(src, n.range().start),
        })
    }

    fn kind(&mut self, a: &Attribute, name: Option<&Named>) -> Option<Kind> {
        let joint = name.map(|x| x.text.as_str()).unwrap_or("?");
        let (msg, help) = match a.value() {
            "revolute" => return Some(Kind::Revolute),
            "continuous" => return Some(Kind::Continuous),
            "prismatic" => return Some(Kind::Prismatic),
            "fixed" => return Some(Kind::Fixed),
            "floating" => (
                format!("joint `{joint}` is `floating`: a floating base is not supported"),
                "model the robot from the floating joint's child link on: remove the joint (and the world link), so that the child becomes the root link".to_string(),
            ),
            "planar" => (
                format!("joint `{joint}` is `planar`: planar joints are not supported"),
                "write it as two prismatic joints and a revolute joint through two massless links".to_string(),
            ),
            other => (
                format!("joint `{joint}` has the unknown type `{other}`"),
                format!(
                    "URDF joint types read here: `revolute`, `continuous`, `prismatic`, `fixed`{}",
                    crate::names::did_you_mean(other, ["revolute", "continuous", "prismatic", "fixed"])
                        .map(|s| format!(" ({s})"))
                        .unwrap_or_default()
                ),
            ),
        };
        self.errors
            .push(Diag::new(msg).at(a.range_value(), "this joint type").help(help));
        None
    }

    fn axis(&mut self, n: &Node, kind: Option<Kind>) -> Option<[f64; 3]> {
        let Some(a) = child(n, "axis").and_then(|c| attr(&c, "xyz")) else {
            return Some([1.0, 0.0, 0.0]);
        };
        let v = self.vec3(&a)?;
        if kind == Some(Kind::Fixed) {
            return Some([1.0, 0.0, 0.0]);
        }
        // scaled by the largest component first, so that no finite non-zero
        // direction (1e200 or 1e-200 along an axis) over- or underflows
        let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let v = if big > 0.0 && big.is_finite() {
            v.map(|x| x / big)
        } else {
            v
        };
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if norm.is_nan() || norm <= 0.0 || norm.is_infinite() {
            self.errors.push(
                Diag::new("the joint axis is zero")
                    .at(a.range_value(), "no direction")
                    .help("give the axis of motion in the joint frame, e.g. `<axis xyz=\"0 0 1\"/>`"),
            );
            return None;
        }
        Some([v[0] / norm, v[1] / norm, v[2] / norm])
    }

    fn limit(&mut self, n: &Node) -> Option<Limit> {
        let l = Limit {
            lower: self.opt_number(n, "lower")?,
            upper: self.opt_number(n, "upper")?,
            effort: self.opt_number(n, "effort")?,
            velocity: self.opt_number(n, "velocity")?,
        };
        if let (Some(lo), Some(hi)) = (l.lower, l.upper) {
            if lo > hi {
                self.errors.push(
                    Diag::new(format!("the lower limit {lo} is above the upper limit {hi}"))
                        .at(tag_span(n), "this limit")
                        .help("write `lower` <= `upper`"),
                );
                return None;
            }
        }
        Some(l)
    }

    fn mimic(&mut self, n: &Node) -> Option<Mimic> {
        let joint = self.name(n, "joint", "joint1");
        let multiplier = self.opt_number(n, "multiplier")?.unwrap_or(1.0);
        let offset = self.opt_number(n, "offset")?.unwrap_or(0.0);
        Some(Mimic {
            joint: joint?,
            multiplier,
            offset,
        })
    }
}

/// The first child element called `tag` in the URDF's own namespace (its
/// parent's: `<x:origin>` of a foreign namespace is not an origin).
pub(crate) fn child<'a, 'i>(n: &Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag && c.tag_name().namespace() == n.tag_name().namespace())
}

/// Read the `<robot>` of a parsed document.
pub(crate) fn robot(src: &str, doc: &roxmltree::Document, errors: &mut Vec<Diag>) -> Option<Robot> {
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        errors.push(
            Diag::new(format!(
                "the root element is `<{}>`, not `<robot>`",
                root.tag_name().name()
            ))
            .at(tag_span(&root), "expected `<robot name=\"...\">`")
            .help("give a URDF file: its root element is `<robot name=\"my_robot\">`"),
        );
        return None;
    }
    let mut r = Reader { errors };
    let name = r.name(&root, "name", "my_robot");
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let mut ok = true;
    // elements of a foreign XML namespace (`<x:link>`, tools' extensions)
    // are not the URDF's: skipped like other unknown elements
    let own = root.tag_name().namespace();
    for n in root
        .children()
        .filter(|c| c.is_element() && c.tag_name().namespace() == own)
    {
        match n.tag_name().name() {
            "link" => match r.link(src, &n) {
                Some(l) => links.push(l),
                None => ok = false,
            },
            "joint" => match r.joint(src, &n) {
                Some(j) => joints.push(j),
                None => ok = false,
            },
            _ => {}
        }
    }
    let name = name?;
    ok.then_some(Robot { name, links, joints })
}
