//! Reading URDF elements with roxmltree for the independent reference
//! models of this binary (`urdf_models`, `published_urdf`): nothing here
//! shares code with the importer.

use model_dsl::Expr;
use nalgebra::Matrix3;

pub fn el<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

pub fn vec3(s: Option<&str>) -> [f64; 3] {
    let v: Vec<f64> = s
        .unwrap_or("0 0 0")
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

pub fn num(v: f64) -> Expr {
    Expr::Num(v)
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`, from nalgebra's Euler angles.
pub fn rpy(r: [f64; 3]) -> Matrix3<f64> {
    *nalgebra::Rotation3::from_euler_angles(r[0], r[1], r[2]).matrix()
}
