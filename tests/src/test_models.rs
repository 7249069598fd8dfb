//! Models built directly as IR values, for the unit tests.

use model_dsl::{
    AngleUnit, DhConvention, Expr, FrameId, Inertia, Joint, JointId, JointKind, LengthUnit, Model, Outputs, Param,
    ParamId, Precision, Quantity, Rotation, Transform, Units,
};
use nalgebra::{Matrix3, Vector3};

use crate::transforms::{axis_angle, rpy};

pub use crate::sampling::Rng;

pub fn num(v: f64) -> Expr {
    Expr::Num(v)
}

pub fn jt(j: JointId) -> Expr {
    Expr::Joint(j)
}

pub fn add(a: Expr, b: Expr) -> Expr {
    Expr::Add(Box::new(a), Box::new(b))
}

pub fn sub(a: Expr, b: Expr) -> Expr {
    Expr::Sub(Box::new(a), Box::new(b))
}

pub fn mul(a: Expr, b: Expr) -> Expr {
    Expr::Mul(Box::new(a), Box::new(b))
}

pub fn div(a: Expr, b: Expr) -> Expr {
    Expr::Div(Box::new(a), Box::new(b))
}

/// `pi / k`, kept exact as in the IR.
pub fn pi_over(k: f64) -> Expr {
    div(Expr::Pi, num(k))
}

pub fn dh(convention: DhConvention, a: Expr, alpha: Expr, d: Expr, theta: Expr) -> Transform {
    Transform::Dh {
        convention,
        a,
        alpha,
        d,
        theta,
    }
}

pub fn pose(translation: [Expr; 3], rotation: Rotation) -> Transform {
    Transform::Pose { translation, rotation }
}

pub fn fixed_pose(t: [f64; 3], rotation: Rotation) -> Transform {
    pose([num(t[0]), num(t[1]), num(t[2])], rotation)
}

pub fn rotation_matrix(r: &Matrix3<f64>) -> Rotation {
    Rotation::Matrix([
        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
    ])
}

pub fn inertia(mass: f64, com: [f64; 3], tensor: &Matrix3<f64>) -> Inertia {
    Inertia {
        mass: num(mass),
        com: com.map(num),
        inertia: [0, 1, 2].map(|r| [0, 1, 2].map(|c| num(tensor[(r, c)]))),
    }
}

/// A physically valid body: a box of random size and mass, rotated at
/// random (full inertia tensor), its centre of mass somewhere near the frame.
pub fn random_inertia(rng: &mut Rng) -> Inertia {
    let m = rng.range(0.5, 3.0);
    let (a, b, c) = (rng.range(0.05, 0.4), rng.range(0.05, 0.4), rng.range(0.05, 0.4));
    let principal = Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (m / 12.0);
    let r = axis_angle(&rng.unit3(), rng.range(-3.0, 3.0));
    let com = [0, 1, 2].map(|_| rng.range(-0.2, 0.2));
    inertia(m, com, &(r * principal * r.transpose()))
}

/// Builds a [`Model`] frame by frame.
pub struct Builder {
    model: Model,
}

impl Builder {
    pub fn new(name: &str) -> Builder {
        Builder {
            model: Model {
                name: name.to_string(),
                module: name.to_string(),
                description: String::new(),
                path: String::new(),
                units: Units {
                    length: LengthUnit::M,
                    angle: AngleUnit::Rad,
                },
                params: Vec::new(),
                joints: Vec::new(),
                frames: Vec::new(),
                gravity: [num(0.0), num(0.0), num(-9.81)],
                outputs: Outputs::default(),
                precisions: vec![Precision::F64],
                trig: Default::default(),
                energies: None,
                tendons: Vec::new(),
                spans: Default::default(),
            },
        }
    }

    pub fn gravity(&mut self, g: [f64; 3]) {
        self.model.gravity = g.map(num);
    }

    pub fn param(&mut self, name: &str, value: f64) -> ParamId {
        self.model.params.push(Param {
            name: name.to_string(),
            value,
            quantity: Quantity::Length,
            runtime: false,
            doc: String::new(),
        });
        ParamId(self.model.params.len() - 1)
    }

    fn push_joint(&mut self, name: &str, kind: JointKind, coupling: Option<Expr>) -> JointId {
        self.model.joints.push(Joint {
            name: name.to_string(),
            kind,
            limits: None,
            coupling,
            viscous: None,
            coulomb: None,
            rotor_inertia: None,
            urdf_name: None,
        });
        JointId(self.model.joints.len() - 1)
    }

    pub fn joint(&mut self, name: &str, kind: JointKind) -> JointId {
        self.push_joint(name, kind, None)
    }

    pub fn coupled(&mut self, name: &str, kind: JointKind, expr: Expr) -> JointId {
        self.push_joint(name, kind, Some(expr))
    }

    /// Give a joint drive terms (rotor inertia, viscous, Coulomb).
    pub fn drive(&mut self, j: JointId, rotor: f64, viscous: f64, coulomb: f64) {
        let joint = &mut self.model.joints[j.0];
        joint.rotor_inertia = Some(num(rotor));
        joint.viscous = Some(num(viscous));
        joint.coulomb = Some(num(coulomb));
    }

    pub fn frame(
        &mut self,
        name: &str,
        parent: Option<FrameId>,
        transform: Transform,
        inertia: Option<Inertia>,
    ) -> FrameId {
        self.model.frames.push(model_dsl::Frame {
            name: name.to_string(),
            parent,
            transform,
            inertia,
            tool: false,
        });
        FrameId(self.model.frames.len() - 1)
    }

    pub fn tool(&mut self, name: &str, parent: FrameId, transform: Transform) -> FrameId {
        let id = self.frame(name, Some(parent), transform, None);
        self.model.frames[id.0].tool = true;
        id
    }

    pub fn build(self) -> Model {
        self.model
    }
}

/// Parameters of the textbook planar two-link arm (Spong, Hutchinson,
/// Vidyasagar, sec. 7.3): link lengths, distances of the centres of mass
/// from the joints, masses and inertias about the z axis.
#[derive(Clone, Copy, Debug)]
pub struct TwoLink {
    pub l1: f64,
    pub l2: f64,
    pub lc1: f64,
    pub lc2: f64,
    pub m1: f64,
    pub m2: f64,
    pub i1: f64,
    pub i2: f64,
    pub g: f64,
}

pub const TWO_LINK: TwoLink = TwoLink {
    l1: 0.7,
    l2: 0.5,
    lc1: 0.3,
    lc2: 0.22,
    m1: 2.3,
    m2: 1.4,
    i1: 0.11,
    i2: 0.045,
    g: 9.81,
};

/// The planar two-link arm in standard DH, moving in the base x-y plane
/// with gravity along -y. Frame i sits at the far end of link i, so the
/// centre of mass is at `(lc_i - l_i, 0, 0)` in it. The x and y moments of
/// inertia are set too (they must not matter).
pub fn planar_two_link(p: &TwoLink) -> Model {
    let mut b = Builder::new("two_link");
    b.gravity([0.0, -p.g, 0.0]);
    let q1 = b.joint("q1", JointKind::Revolute);
    let q2 = b.joint("q2", JointKind::Revolute);
    let std = DhConvention::Standard;
    let body = |m: f64, l: f64, lc: f64, izz: f64| {
        inertia(
            m,
            [lc - l, 0.0, 0.0],
            &Matrix3::from_diagonal(&Vector3::new(0.7 * izz, 0.4 * izz, izz)),
        )
    };
    let link1 = b.frame(
        "link1",
        None,
        dh(std, num(p.l1), num(0.0), num(0.0), jt(q1)),
        Some(body(p.m1, p.l1, p.lc1, p.i1)),
    );
    b.frame(
        "link2",
        Some(link1),
        dh(std, num(p.l2), num(0.0), num(0.0), jt(q2)),
        Some(body(p.m2, p.l2, p.lc2, p.i2)),
    );
    b.build()
}

/// A random serial chain of `n` DH links with full inertia tensors: a fixed
/// mounting pose, joint 2 prismatic (in `d`), the others revolute with
/// offsets in `theta`, one length given as a parameter, a fixed tool frame,
/// and gravity off the axes.
pub fn random_chain(rng: &mut Rng, convention: DhConvention, n: usize) -> Model {
    let mut b = Builder::new("random_chain");
    b.gravity([0.8, -1.3, -9.6]);
    let a_param = b.param("a1", rng.range(0.1, 0.4));
    let mount_rot = rpy(0.2, -0.3, 0.9);
    let mut parent = b.frame(
        "mount",
        None,
        fixed_pose([0.1, -0.2, 0.3], rotation_matrix(&mount_rot)),
        None,
    );
    for i in 0..n {
        let kind = if i == 2 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let j = b.joint(&format!("q{i}"), kind);
        let a = if i == 1 {
            Expr::Param(a_param)
        } else {
            num(rng.range(-0.3, 0.3))
        };
        let alpha = num(rng.range(-3.0, 3.0));
        let (d, theta) = if kind == JointKind::Prismatic {
            (add(jt(j), num(rng.range(0.0, 0.2))), num(rng.range(-3.0, 3.0)))
        } else {
            (num(rng.range(-0.3, 0.3)), add(jt(j), num(rng.range(-1.0, 1.0))))
        };
        let body = random_inertia(rng);
        parent = b.frame(
            &format!("link{i}"),
            Some(parent),
            dh(convention, a, alpha, d, theta),
            Some(body),
        );
    }
    b.tool(
        "tool",
        parent,
        fixed_pose(
            [0.05, 0.02, 0.12],
            Rotation::Rpy {
                roll: num(0.3),
                pitch: num(-0.2),
                yaw: pi_over(4.0),
            },
        ),
    );
    b.build()
}

/// A branching tree with URDF-style pose joints, a prismatic pose joint, a
/// coupled joint (listed between independent ones), a rotation driven by
/// two joints, a rigid payload on a joint-less frame, a nearly massless body
/// and tool frames.
pub fn branching_tree(rng: &mut Rng) -> Model {
    let mut b = Builder::new("tree");
    b.gravity([0.0, 0.0, -9.81]);
    let j0 = b.joint("j0", JointKind::Revolute);
    let j1 = b.joint("j1", JointKind::Revolute);
    let j3 = b.joint("j3", JointKind::Revolute);
    let jc = b.coupled(
        "jc",
        JointKind::Revolute,
        add(num(0.3), sub(mul(num(2.0), jt(j1)), div(jt(j3), num(2.0)))),
    );
    let j2 = b.joint("j2", JointKind::Prismatic);
    let j4 = b.joint("j4", JointKind::Prismatic);
    let j5 = b.joint("j5", JointKind::Revolute);
    let std = DhConvention::Standard;
    let md = DhConvention::Modified;

    let torso = b.frame(
        "torso",
        None,
        pose(
            [num(0.1), num(-0.05), num(0.3)],
            Rotation::AxisAngle {
                axis: [0.0, 0.6, 0.8],
                angle: add(jt(j0), num(0.2)),
            },
        ),
        Some(random_inertia(rng)),
    );
    let a1 = b.frame(
        "arm_a1",
        Some(torso),
        dh(std, num(0.3), num(0.4), num(0.05), jt(j1)),
        Some(random_inertia(rng)),
    );
    let a2 = b.frame(
        "arm_a2",
        Some(a1),
        dh(std, num(0.25), num(-1.0), add(jt(j2), num(0.1)), num(0.3)),
        Some(random_inertia(rng)),
    );
    b.frame(
        "payload_a",
        Some(a2),
        fixed_pose([0.0, 0.1, 0.05], Rotation::Identity),
        Some(random_inertia(rng)),
    );
    let b1 = b.frame(
        "arm_b1",
        Some(torso),
        dh(md, num(0.2), pi_over(2.0), num(0.1), jt(jc)),
        Some(random_inertia(rng)),
    );
    let b2 = b.frame(
        "arm_b2",
        Some(b1),
        pose(
            [num(0.1), mul(num(0.5), jt(j4)), num(0.2)],
            Rotation::Rpy {
                roll: num(0.4),
                pitch: num(0.1),
                yaw: num(-0.6),
            },
        ),
        Some(random_inertia(rng)),
    );
    let tiny = inertia(1e-9, [0.0, 0.0, 0.01], &(Matrix3::identity() * 1e-12));
    let b3 = b.frame(
        "arm_b3",
        Some(b2),
        pose(
            [num(0.0), num(0.0), num(0.15)],
            Rotation::AxisAngle {
                axis: [2.0 / 7.0, 6.0 / 7.0, -3.0 / 7.0],
                angle: sub(jt(j5), mul(num(0.5), jt(j3))),
            },
        ),
        Some(tiny),
    );
    let b4 = b.frame(
        "arm_b4",
        Some(b3),
        dh(md, num(0.12), num(-0.5), num(0.0), add(jt(j3), pi_over(6.0))),
        Some(random_inertia(rng)),
    );
    b.tool(
        "tool_b",
        b4,
        fixed_pose([0.03, 0.0, 0.08], rotation_matrix(&rpy(1.0, 0.5, -0.2))),
    );
    b.tool("tool_a", a2, fixed_pose([0.1, 0.0, 0.0], Rotation::Identity));
    b.build()
}

/// The PUMA 560 in standard DH, with the dynamic parameters of Corke's
/// Robotics Toolbox (Armstrong et al. 1986; link 1 has no mass but an
/// inertia about its joint axis) and drive terms.
pub fn puma560() -> Model {
    let mut b = Builder::new("puma560");
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0];
    let d = [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0];
    let alpha_sign = [1.0, 0.0, -1.0, 1.0, -1.0, 0.0];
    let mass = [0.0, 17.4, 4.8, 0.82, 0.34, 0.09];
    let com = [
        [0.0, 0.0, 0.0],
        [-0.3638, 0.006, 0.2275],
        [-0.0203, -0.0141, 0.070],
        [0.0, 0.019, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.032],
    ];
    let moments = [
        [0.0, 0.35, 0.0],
        [0.13, 0.524, 0.539],
        [0.066, 0.086, 0.0125],
        [1.8e-3, 1.3e-3, 1.8e-3],
        [0.3e-3, 0.4e-3, 0.3e-3],
        [0.15e-3, 0.15e-3, 0.04e-3],
    ];
    let rotor = [0.784, 2.325, 0.577, 1.156, 1.035, 1.176];
    let mut parent = None;
    for i in 0..6 {
        let j = b.joint(&format!("q{}", i + 1), JointKind::Revolute);
        b.drive(j, rotor[i], 0.5 + 0.1 * i as f64, 0.3 - 0.04 * i as f64);
        let alpha = mul(num(alpha_sign[i]), pi_over(2.0));
        let body = inertia(mass[i], com[i], &Matrix3::from_diagonal(&Vector3::from(moments[i])));
        parent = Some(b.frame(
            &format!("link{}", i + 1),
            parent,
            dh(DhConvention::Standard, num(a[i]), alpha, num(d[i]), jt(j)),
            Some(body),
        ));
    }
    b.build()
}
