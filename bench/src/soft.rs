//! Numeric baseline for serial piecewise-constant-curvature arms (the
//! `kappa_phi_l` parametrisation with fixed segment lengths): forward
//! kinematics and the geometric Jacobian, the way a user would write them
//! with nalgebra, from the arc geometry (Webster & Jones 2010):
//!
//! ```text
//! theta = kappa l,  R = Rz(phi) Ry(theta) [Rz(-phi) for the no-twist end frame],
//! p = [cos phi v, sin phi v, w],  v = (1 - cos theta)/kappa,  w = sin theta / kappa.
//! ```
//!
//! The Jacobian uses the analytic derivatives of one segment in its base
//! frame: `d/dkappa` turns about `Rz(phi) y` at rate `l` and moves the end
//! by `[cos phi v', sin phi v', w']`; `d/dphi` turns about `z` (minus `R z`
//! for the no-twist end frame) and moves it by `[-sin phi v, cos phi v, 0]`.
//! Near zero curvature (`|theta| < 1e-2`) `v, w, v', w'` come from their Taylor
//! series (the closed forms cancel catastrophically there).
//!
//! Shares nothing with the symbolic path; reads the model IR once.

use model_dsl::{Model, SoftEndFrame, SoftParametrisation, Transform};
use nalgebra::{Matrix3, Matrix4, RealField, SMatrix, Vector3};

use crate::numeric::Unsupported;

#[derive(Clone, Copy, Debug)]
struct Segment<T> {
    kappa: usize,
    phi: usize,
    length: T,
    no_twist: bool,
}

/// A chain of `S` PCC segments with `N` coordinates.
#[derive(Clone, Debug)]
pub struct SoftArm<T: RealField + Copy, const N: usize, const S: usize> {
    segs: [Segment<T>; S],
}

/// `(v, w, v', w')` of one segment: `v = (1 - cos kl)/k`, `w = sin(kl)/k` and their `k` derivatives.
#[inline(always)]
fn arc_functions<T: RealField + Copy>(kappa: T, l: T) -> (T, T, T, T, T, T) {
    let th = kappa * l;
    let (s, c) = th.sin_cos();
    let small: T = nalgebra::convert(1e-2);
    let k = |x: f64| -> T { nalgebra::convert(x) };
    if th.abs() < small {
        let t2 = th * th;
        let v = l * th * (k(0.5) - t2 * (k(1.0 / 24.0) - t2 * k(1.0 / 720.0)));
        let w = l * (T::one() - t2 * (k(1.0 / 6.0) - t2 * (k(1.0 / 120.0) - t2 * k(1.0 / 5040.0))));
        let dv = l * l * (k(0.5) - t2 * (k(1.0 / 8.0) - t2 * k(1.0 / 144.0)));
        let dw = l * l * th * (-k(1.0 / 3.0) + t2 * (k(1.0 / 30.0) - t2 * k(1.0 / 840.0)));
        (s, c, v, w, dv, dw)
    } else {
        let v = (T::one() - c) / kappa;
        let w = s / kappa;
        let dv = (l * s - v) / kappa;
        let dw = (l * c - w) / kappa;
        (s, c, v, w, dv, dw)
    }
}

impl<T: RealField + Copy, const N: usize, const S: usize> SoftArm<T, N, S> {
    /// Compile a model made only of a serial chain of `kappa_phi_l` segments with fixed lengths.
    pub fn from_model(model: &Model) -> Result<Self, Unsupported> {
        let ind = model.independent_joints();
        if ind.len() != N || model.frames.len() != S {
            return Err(Unsupported(format!(
                "model has {} coordinates and {} frames, expected {N} and {S}",
                ind.len(),
                model.frames.len()
            )));
        }
        let mut segs = Vec::new();
        for (i, f) in model.frames.iter().enumerate() {
            // frame i must hang off frame i - 1 (the base for i == 0)
            let serial = match (i, f.parent) {
                (0, None) => true,
                (i, Some(p)) => p.0 + 1 == i,
                _ => false,
            };
            if !serial {
                return Err(Unsupported(format!("frame `{}` is not in a serial chain", f.name)));
            }
            let Transform::Soft(seg) = &f.transform else {
                return Err(Unsupported(format!("frame `{}` is not a soft segment", f.name)));
            };
            let SoftParametrisation::KappaPhiL {
                kappa,
                phi,
                length: None,
            } = &seg.parametrisation
            else {
                return Err(Unsupported(format!(
                    "segment `{}`: only kappa_phi_l with a fixed length is supported",
                    f.name
                )));
            };
            let pos = |j| {
                ind.iter()
                    .position(|&x| x == j)
                    .ok_or_else(|| Unsupported("coupled soft joint".into()))
            };
            segs.push(Segment {
                kappa: pos(*kappa)?,
                phi: pos(*phi)?,
                length: nalgebra::convert(seg.length.eval_const(model)),
                no_twist: seg.end_frame == SoftEndFrame::NoTwist,
            });
        }
        let segs: [Segment<T>; S] = segs.try_into().map_err(|_| Unsupported("segment count".into()))?;
        Ok(SoftArm { segs })
    }

    /// Rotation of a segment `Rz(phi) Ry(theta) [Rz(-phi)]` from precomputed sines and cosines.
    #[inline(always)]
    fn rotation(no_twist: bool, sp: T, cp: T, st: T, ct: T) -> Matrix3<T> {
        let z = T::zero();
        let rz = Matrix3::new(cp, -sp, z, sp, cp, z, z, z, T::one());
        let ry = Matrix3::new(ct, z, st, z, T::one(), z, -st, z, ct);
        let r = rz * ry;
        if no_twist {
            r * rz.transpose()
        } else {
            r
        }
    }

    /// Pose of the end of segment `S - 1` (the tip) in the base frame.
    pub fn fk(&self, q: &[T; N]) -> Matrix4<T> {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        for sg in &self.segs {
            let (sp, cp) = q[sg.phi].sin_cos();
            let (st, ct, v, w, _, _) = arc_functions(q[sg.kappa], sg.length);
            p += r * Vector3::new(cp * v, sp * v, w);
            r *= Self::rotation(sg.no_twist, sp, cp, st, ct);
        }
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
        m
    }

    /// Geometric Jacobian of the tip (6 x N, linear then angular, base frame).
    pub fn jacobian(&self, q: &[T; N]) -> SMatrix<T, 6, N> {
        // per segment: base rotation, end position, local derivative columns
        let mut base_r = [Matrix3::identity(); S];
        let mut end_p = [Vector3::zeros(); S];
        let mut dk = [(Vector3::zeros(), Vector3::zeros()); S];
        let mut dphi = [(Vector3::zeros(), Vector3::zeros()); S];
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        for (i, sg) in self.segs.iter().enumerate() {
            let (sp, cp) = q[sg.phi].sin_cos();
            let (st, ct, v, w, dv, dw) = arc_functions(q[sg.kappa], sg.length);
            let z = T::zero();
            dk[i] = (
                Vector3::new(cp * dv, sp * dv, dw),
                Vector3::new(-sp * sg.length, cp * sg.length, z),
            );
            let rz_ry_z = Vector3::new(cp * st, sp * st, ct);
            let w_phi = if sg.no_twist {
                Vector3::new(-rz_ry_z.x, -rz_ry_z.y, T::one() - rz_ry_z.z)
            } else {
                Vector3::new(z, z, T::one())
            };
            dphi[i] = (Vector3::new(-sp * v, cp * v, z), w_phi);
            base_r[i] = r;
            p += r * Vector3::new(cp * v, sp * v, w);
            r *= Self::rotation(sg.no_twist, sp, cp, st, ct);
            end_p[i] = p;
        }
        let tip = p;
        let mut j = SMatrix::<T, 6, N>::zeros();
        for (i, sg) in self.segs.iter().enumerate() {
            for (k, (dp, dw)) in [(sg.kappa, dk[i]), (sg.phi, dphi[i])] {
                let omega = base_r[i] * dw;
                let lin = base_r[i] * dp + omega.cross(&(tip - end_p[i]));
                for row in 0..3 {
                    j[(row, k)] += lin[row];
                    j[(row + 3, k)] += omega[row];
                }
            }
        }
        j
    }
}
