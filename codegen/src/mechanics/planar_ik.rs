//! Closed-form inverse kinematics of a planar two-joint finger: the
//! constants of the closed form, from a chain [`super::finger_ik`] has
//! already walked and split into constant transforms around its joints.
//!
//! A frame qualifies when the chain from the base to it has exactly two
//! revolute joints, each the `theta` of a DH row (`theta = ±q + offset`,
//! constant `a`, `alpha`, `d`), everything else fixed, and the two axes
//! parallel (`R1 e_z = s e_z`, `s = ±1`): a Barrett finger without a
//! spread joint, or any planar two-link arm. Writing the chain as
//! `T(p) = M0 Rz(q1) M1 Rz(q2) m2` (joint offsets folded into the constant
//! transforms, `m2` the frame origin in the second joint's frame), with
//! `w = M0^-1 p` the target in the first joint's frame:
//!
//! - `R1 = Rz(beta) diag(1, s, s)` (`beta` the angle of `R1 e_x`), so
//!   `R1 Rz(q2) m2 = Rz(psi) (m2_x, s m2_y, s m2_z)` with `psi = beta + s q2`;
//!   the origin moves in the plane `w_z = c`, `c = t1_z + s m2_z` (`t1` the
//!   translation of `M1`), and `w_z - c` is the target's signed distance
//!   from that plane along the first axis;
//! - in the plane, `w_xy = Rz(q1) (t1_xy + Rz(psi) m)`, `m = (m2_x, s m2_y)`:
//!   a two-link arm of lengths `L1 = |t1_xy|`, `L2 = |m|`, whose reachable
//!   set is the annulus `|L1 - L2| <= |w_xy| <= L1 + L2`;
//! - the law of cosines, `|w_xy|^2 = L1^2 + L2^2 + 2 L1 L2 cos(psi + gamma -
//!   tau1)` (`tau1`, `gamma` the angles of `t1_xy` and `m`), gives
//!   `D = (|w_xy|^2 - L1^2 - L2^2) / (2 L1 L2)` and
//!   `psi = ±atan2(sqrt(1 - D^2), D) + tau1 - gamma` (the elbow branch),
//!   `q2 = s (psi - beta)`;
//! - `q1 = atan2(w_y, w_x) - atan2(t1_y + (Rz(psi) m)_y, t1_x + (Rz(psi) m)_x)`.
//!
//! Every angle is an `atan2`. This is the textbook planar two-link solution
//! (Craig, *Introduction to Robotics*, section 4.6, the algebraic and
//! geometric solutions of the planar three-link arm's first two joints;
//! Siciliano et al., *Robotics: Modelling, Planning and Control*, section
//! 2.12.1), here for general DH geometry.
//!
//! May import: `model-dsl`'s IR and `kernel::ik` (and is called by the
//! chain walk of [`super::finger_ik`]).

use crate::kernel::ik::PlanarIk;
use model_dsl::{FrameId, JointId};

/// Tolerance of the structure tests (cosines, relative lengths).
const TOL: f64 = 1e-9;

/// The constants from the chain's constant transforms `segs = [M0, M1,
/// m2-frame]` (4x4, rounding already snapped) and its joints `(id, k)`.
/// `Err` says, in a sentence, why it does not qualify.
pub(crate) fn reduce(
    frame: FrameId,
    segs: &[[[f64; 4]; 4]],
    js: &[(JointId, f64)],
    limits: [Option<(f64, f64)>; 2],
) -> Result<PlanarIk, String> {
    let (m0, g1, g2) = (&segs[0], &segs[1], &segs[2]);
    let s = g1[2][2];
    if (s.abs() - 1.0).abs() > TOL {
        return Err(format!("the two joints' axes are not parallel (cosine {s:.3e})"));
    }
    let s = s.signum();
    let t1 = [g1[0][3], g1[1][3]];
    let m2 = [g2[0][3], s * g2[1][3]];
    let c = g1[2][3] + s * g2[2][3];
    let (l1, l2) = (t1[0].hypot(t1[1]), m2[0].hypot(m2[1]));
    let scale = (l1 + l2).max(1.0);
    if l1 < TOL * scale || l2 < TOL * scale {
        return Err("a link between the parallel joints (or to the frame) has no length in their plane".into());
    }
    let zero = |x: f64| if x.abs() < 1e-15 { 0.0 } else { x };
    Ok(PlanarIk {
        frame,
        joints: [js[0].0, js[1].0],
        signs: [js[0].1, js[1].1],
        r0: [
            [m0[0][0], m0[0][1], m0[0][2]],
            [m0[1][0], m0[1][1], m0[1][2]],
            [m0[2][0], m0[2][1], m0[2][2]],
        ],
        t0: [m0[0][3], m0[1][3], m0[2][3]],
        c: zero(c),
        t1,
        m2,
        beta: g1[1][0].atan2(g1[0][0]),
        s,
        limits,
    })
}
