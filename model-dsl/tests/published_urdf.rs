//! URDFs as robots are published (the `example-robot-data` package, run
//! through `bench/robots/run.sh`): what used to be refused there and is a
//! valid URDF imports unedited.
//!
//! - A link called `base` below the root (the ROS-Industrial `base` of the
//!   UR arms, a fixed child of `base_link`) is the frame `urdf_base`
//!   (`base` is the model's base frame); `urdf_base_1` when a link is
//!   already called `urdf_base`.
//! - A robot name that gives no module name (`2dof_planar`, the double
//!   pendulums) is the model `robot_<name>`.
//! - A `<mimic>` in a fixed joint (Talos's grippers, whose joints were
//!   fixed for the reduced models but keep their mimic tags) is ignored: a
//!   fixed joint does not move. A movable joint that mimics a fixed one is
//!   still an error.

use model_dsl::{import_str, load_file, load_str, Model};
use std::path::Path;

fn import(name: &str, urdf: &str) -> (String, Model) {
    let text = import_str(name, urdf).unwrap_or_else(|e| panic!("{e}"));
    let model = load_str("imported.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    (text, model)
}

fn parent_name(m: &Model, frame: &str) -> Option<String> {
    let f = &m.frames[m.frame_by_name(frame).unwrap_or_else(|| panic!("no frame `{frame}`")).0];
    f.parent.map(|p| m.frames[p.0].name.clone())
}

/// The UR arms' tree: `world` -> `base_link` -> (`shoulder_link` ..., and
/// the fixed `base` with the REP-199 rotation).
const UR_LIKE: &str = r#"<?xml version="1.0"?>
<robot name="ur_like">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <inertial><mass value="4"/><origin xyz="0 0 0"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.089"/>
    <axis xyz="0 0 1"/>
    <limit effort="150" lower="-6.28" upper="6.28" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <inertial><mass value="3.7"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.007"/></inertial>
  </link>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin rpy="0 0 3.141592653589793" xyz="0 0 0"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
  <link name="base"/>
  LINK
</robot>
"#;

#[test]
fn a_link_called_base_below_the_root_is_the_frame_urdf_base() {
    let (text, m) = import("ur_like.urdf", &UR_LIKE.replace("LINK", ""));
    assert_eq!(parent_name(&m, "urdf_base").as_deref(), Some("base_link"));
    assert!(text.contains("# link `base` is the frame `urdf_base`"), "{text}");
    assert!(text.contains("fk = [\"shoulder_link\", \"urdf_base\"]"), "{text}");
    assert_eq!(m.independent_joints().len(), 1);
    // the corpus file that used to be refused
    let m = load_file(Path::new(
        "tests/corpus_urdf/accepted/link_called_base_below_the_root.urdf",
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(parent_name(&m, "urdf_base").as_deref(), Some("world"));
    // a link already called `urdf_base`: the next free name
    let (text, m) = import(
        "ur_like.urdf",
        &UR_LIKE.replace(
            "LINK",
            r#"<link name="urdf_base"/><joint name="tag" type="fixed"><parent link="shoulder_link"/><child link="urdf_base"/></joint>"#,
        ),
    );
    assert_eq!(parent_name(&m, "urdf_base_1").as_deref(), Some("base_link"));
    assert_eq!(parent_name(&m, "urdf_base").as_deref(), Some("shoulder_link"));
    assert!(text.contains("fk = [\"urdf_base_1\", \"urdf_base\"]"), "{text}");
}

#[test]
fn a_robot_name_that_gives_no_module_name_is_prefixed() {
    let m = load_file(Path::new("tests/corpus_urdf/accepted/robot_name_gives_no_module.urdf"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.name, "robot_7dof arm");
    assert_eq!(m.module, "robot_7dof_arm");
    let urdf = UR_LIKE.replace("LINK", "").replace("ur_like", "2dof_planar");
    let (text, m) = import("double_pendulum.urdf", &urdf);
    assert_eq!(m.module, "robot_2dof_planar");
    assert!(
        text.contains("name = \"robot_2dof_planar\"  # the robot `2dof_planar`: its name alone gives no module name (it starts with a digit)"),
        "{text}"
    );
    // a name the prefix does not mend stays an error
    let long = "x".repeat(140);
    let e = import_str("long.urdf", &UR_LIKE.replace("LINK", "").replace("ur_like", &long)).unwrap_err();
    assert!(e.rendered.contains("gives no usable module name"), "{}", e.rendered);
}

const GRIPPER: &str = r#"<?xml version="1.0"?>
<robot name="gripper">
  <link name="palm"/>
  <joint name="gripper_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <link name="finger">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="inner_joint" type="KIND">
    <parent link="palm"/>
    <child link="inner"/>
    <origin xyz="0 0.02 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="0.5" effort="1" velocity="1"/>
    <mimic joint="LEADER" multiplier="-1.0" offset="0.0"/>
  </joint>
  <link name="inner">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
</robot>
"#;

#[test]
fn a_mimic_in_a_fixed_joint_is_ignored() {
    let urdf = GRIPPER.replace("KIND", "fixed").replace("LEADER", "gripper_joint");
    let (text, m) = import("gripper.urdf", &urdf);
    assert_eq!(m.joints.len(), 1);
    assert_eq!(m.independent_joints().len(), 1);
    assert!(
        text.contains("# <mimic joint=\"gripper_joint\"> ignored: a fixed joint does not move"),
        "{text}"
    );
    assert!(m.outputs.asks(model_dsl::Dynamics::MassMatrix));
    // ignored whatever it names
    let urdf = GRIPPER.replace("KIND", "fixed").replace("LEADER", "no_such_joint");
    import("gripper.urdf", &urdf);
    // the movable version is a coupling, as before
    let urdf = GRIPPER.replace("KIND", "revolute").replace("LEADER", "gripper_joint");
    let (_, m) = import("gripper.urdf", &urdf);
    assert_eq!((m.joints.len(), m.independent_joints().len()), (2, 1));
}

#[test]
fn a_movable_joint_that_mimics_a_fixed_joint_is_an_error() {
    let urdf = GRIPPER
        .replace("KIND", "revolute")
        .replace("LEADER", "fixed_one")
        .replace(
            "</robot>",
            r#"<link name="tag"/><joint name="fixed_one" type="fixed"><parent link="finger"/><child link="tag"/></joint></robot>"#,
        );
    let e = import_str("gripper.urdf", &urdf).unwrap_err();
    assert!(
        e.rendered
            .contains("joint `inner_joint` cannot mimic `fixed_one`: a fixed joint is not mimicked"),
        "{}",
        e.rendered
    );
    assert!(e.rendered.contains("--> gripper.urdf:"), "{}", e.rendered);
}
