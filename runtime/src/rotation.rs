//! The rotation vector of a rotation matrix (the matrix logarithm of
//! SO(3)), robust over the whole range of angles, for orientation errors.
//!
//! For `R = Rot(a, theta)` (unit axis `a`, `theta` in `[0, pi]`), Rodrigues'
//! formula `R = I + sin(theta) [a]x + (1 - cos(theta)) [a]x^2` gives
//!
//! ```text
//! cos(theta) = (tr R - 1) / 2,   v = vee(R - R^T) / 2 = sin(theta) a,
//! R + R^T = 2 cos(theta) I + 2 (1 - cos(theta)) a a^T
//! ```
//!
//! (Murray, Li & Sastry, *A Mathematical Introduction to Robotic
//! Manipulation*, section 2.2; Siciliano et al., *Robotics*, section
//! 2.5). The angle is `theta = atan2(|v|, cos(theta))`, accurate at both
//! ends (unlike `acos` near 0 and `asin` near pi/2). For `theta <= pi/2`
//! the result is `v theta / |v|` (`theta / |v| -> 1` as `v -> 0`, so it is
//! exactly `v` at the identity); beyond, `v` shrinks to zero at `pi` and
//! loses the axis, which is then read from the symmetric part (`a_i^2 =
//! (R_ii - cos) / (1 - cos)` for the largest, the others from the
//! off-diagonal sums), its sign from `v`.
//!
//! No indexing, no division by a value that can be zero, no panics.

use crate::real::Real;

/// The rotation vector `theta a` of `r` (row-major 3 x 3, assumed a
/// rotation), `theta` in `[0, pi]` (rad). At exactly `pi` either sign is a
/// valid answer.
pub fn rotation_vector<T: Real>(r: &[[T; 3]; 3]) -> [T; 3] {
    let [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]] = *r;
    let (one, half) = (T::ONE, T::from_f32(0.5));
    let v = [(r21 - r12) * half, (r02 - r20) * half, (r10 - r01) * half];
    let s = norm3(&v);
    let c = ((r00 + r11 + r22 - one) * half).clamp_to(-one, one);
    let theta = s.atan2(c);
    if c >= T::ZERO {
        let k = if s > T::ZERO { theta / s } else { one };
        return v.map(|x| x * k);
    }
    // theta > pi/2: 1 - c >= 1
    let d = one - c;
    let sq = [(r00 - c) / d, (r11 - c) / d, (r22 - c) / d];
    let (p01, p02, p12) = ((r01 + r10) * half / d, (r02 + r20) * half / d, (r12 + r21) * half / d);
    // the largest a_i^2 is at least 1/3
    let a = if sq[0] >= sq[1] && sq[0] >= sq[2] {
        let a0 = sq[0].clamp_to(T::ZERO, one).sqrt();
        [a0, p01 / a0, p02 / a0]
    } else if sq[1] >= sq[2] {
        let a1 = sq[1].clamp_to(T::ZERO, one).sqrt();
        [p01 / a1, a1, p12 / a1]
    } else {
        let a2 = sq[2].clamp_to(T::ZERO, one).sqrt();
        [p02 / a2, p12 / a2, a2]
    };
    // normalise (rounding) and take the sign of sin(theta) a = v
    let n = norm3(&a);
    let sign = if a[0] * v[0] + a[1] * v[1] + a[2] * v[2] < T::ZERO {
        -one
    } else {
        one
    };
    let k = if n > T::ZERO { sign * theta / n } else { T::ZERO };
    a.map(|x| x * k)
}

fn norm3<T: Real>(v: &[T; 3]) -> T {
    let [x, y, z] = *v;
    (x * x + y * y + z * z).sqrt()
}
