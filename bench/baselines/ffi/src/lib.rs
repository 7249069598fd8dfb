//! `extern "C"` wrappers of the committed generated kernels of `puma560`,
//! `chain7` and `barrett_finger` (the modules are included from
//! `generated/src/` as they are, so this library times exactly the shipped
//! code) and of the kernels run.sh generates from published URDFs into
//! `bench/baselines/build/urdf/gen/` (the modules and their wrappers are
//! listed in `bench/baselines/build/urdf_ffi.rs`, which run.sh writes), for
//! the C++ harness of `bench/baselines/`.
//!
//! Every wrapper has the same C signature,
//!
//! ```c
//! void <model>_<f64|f32>_<kernel>(const T *q, const T *qd, const T *x, T *out);
//! ```
//!
//! with `q`, `qd`, `x` arrays of `n` entries (`x` is `qdd` for inverse
//! dynamics and its `d/dq`, `tau` for forward dynamics and its
//! derivatives; inputs a kernel does not take are ignored but must point to
//! `n` readable entries) and `out` the kernel's result, row-major: `n` for
//! vectors, `n x n` for matrices, `4 x 4` for forward kinematics, `6 x n`
//! for the Jacobian (linear rows first, base frame). `mcg` writes `M`, then
//! `C` (the Christoffel-consistent Coriolis matrix), then `G` of
//! `mass_coriolis_matrix_gravity`: `2 n^2 + n` entries; `mcqg` writes `M`, `C qd`, `G` of `mass_coriolis_gravity`
//! (`n^2 + 2 n`), and `inverse_dynamics_dq_dqd`, `forward_dynamics_dq_dqd`
//! the two partials, `d/dq` then `d/dqd` (`2 n^2`). The caller owns all
//! memory; pointers must be valid and aligned (the references below state
//! it).

#[path = "../../../../generated/src/puma560.rs"]
#[allow(missing_docs, dead_code, clippy::all)]
mod puma560;

#[path = "../../../../generated/src/chain7.rs"]
#[allow(missing_docs, dead_code, clippy::all)]
mod chain7;

#[path = "../../../../generated/src/barrett_finger.rs"]
#[allow(missing_docs, dead_code, clippy::all)]
mod barrett_finger;

/// `M`, `C`, `G` laid out one after the other, as the C side reads them.
#[repr(C)]
pub struct Mcg<T, const N: usize> {
    m: [[T; N]; N],
    c: [[T; N]; N],
    g: [T; N],
}

/// `M`, `C qd`, `G` laid out one after the other, as the C side reads them.
#[repr(C)]
pub struct Mcqg<T, const N: usize> {
    m: [[T; N]; N],
    cqd: [T; N],
    g: [T; N],
}

/// The two partials `d/dq`, `d/dqd` one after the other.
#[repr(C)]
pub struct Partials<T, const N: usize> {
    dq: [[T; N]; N],
    dqd: [[T; N]; N],
}

/// The wrappers of the basic dynamics set and one frame's FK and Jacobian.
macro_rules! basic {
    ($m:ident, $p:ident, $n:literal, $fk:ident, $jac:ident) => {
        pub mod $p {
            use crate::$m::$p as k;
            type T = $p;
            const N: usize = $n;
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_mass_matrix")]
            pub extern "C" fn mass_matrix(q: &[T; N], _qd: &[T; N], _x: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::mass_matrix(q);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_coriolis_matrix")]
            pub extern "C" fn coriolis_matrix(q: &[T; N], qd: &[T; N], _x: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::coriolis_matrix(q, qd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_coriolis_vector")]
            pub extern "C" fn coriolis_vector(q: &[T; N], qd: &[T; N], _x: &[T; N], out: &mut [T; N]) {
                *out = k::coriolis_vector(q, qd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_gravity")]
            pub extern "C" fn gravity(q: &[T; N], _qd: &[T; N], _x: &[T; N], out: &mut [T; N]) {
                *out = k::gravity(q);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_mcg")]
            pub extern "C" fn mcg(q: &[T; N], qd: &[T; N], _x: &[T; N], out: &mut crate::Mcg<T, N>) {
                (out.m, out.c, out.g) = k::mass_coriolis_matrix_gravity(q, qd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_mcqg")]
            pub extern "C" fn mcqg(q: &[T; N], qd: &[T; N], _x: &[T; N], out: &mut crate::Mcqg<T, N>) {
                (out.m, out.cqd, out.g) = k::mass_coriolis_gravity(q, qd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_inverse_dynamics")]
            pub extern "C" fn inverse_dynamics(q: &[T; N], qd: &[T; N], qdd: &[T; N], out: &mut [T; N]) {
                *out = k::inverse_dynamics(q, qd, qdd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_forward_dynamics")]
            pub extern "C" fn forward_dynamics(q: &[T; N], qd: &[T; N], tau: &[T; N], out: &mut [T; N]) {
                *out = k::forward_dynamics(q, qd, tau);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_fk")]
            pub extern "C" fn fk(q: &[T; N], _qd: &[T; N], _x: &[T; N], out: &mut [[T; 4]; 4]) {
                *out = k::$fk(q);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_jacobian")]
            pub extern "C" fn jacobian(q: &[T; N], _qd: &[T; N], _x: &[T; N], out: &mut [[T; N]; 6]) {
                *out = k::$jac(q);
            }
        }
    };
}

/// The wrappers of the derivative kernels.
macro_rules! derivatives {
    ($m:ident, $p:ident, $n:literal) => {
        pub mod $p {
            use crate::$m::$p as k;
            type T = $p;
            const N: usize = $n;
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_inverse_dynamics_dq")]
            pub extern "C" fn inverse_dynamics_dq(q: &[T; N], qd: &[T; N], qdd: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::inverse_dynamics_dq(q, qd, qdd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_inverse_dynamics_dqd")]
            pub extern "C" fn inverse_dynamics_dqd(q: &[T; N], qd: &[T; N], _x: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::inverse_dynamics_dqd(q, qd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_forward_dynamics_dq")]
            pub extern "C" fn forward_dynamics_dq(q: &[T; N], qd: &[T; N], tau: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::forward_dynamics_dq(q, qd, tau);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_forward_dynamics_dqd")]
            pub extern "C" fn forward_dynamics_dqd(q: &[T; N], qd: &[T; N], tau: &[T; N], out: &mut [[T; N]; N]) {
                *out = k::forward_dynamics_dqd(q, qd, tau);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_inverse_dynamics_dq_dqd")]
            pub extern "C" fn inverse_dynamics_dq_dqd(
                q: &[T; N],
                qd: &[T; N],
                qdd: &[T; N],
                out: &mut crate::Partials<T, N>,
            ) {
                (out.dq, out.dqd) = k::inverse_dynamics_dq_dqd(q, qd, qdd);
            }
            #[export_name = concat!(stringify!($m), "_", stringify!($p), "_forward_dynamics_dq_dqd")]
            pub extern "C" fn forward_dynamics_dq_dqd(
                q: &[T; N],
                qd: &[T; N],
                tau: &[T; N],
                out: &mut crate::Partials<T, N>,
            ) {
                (out.dq, out.dqd) = k::forward_dynamics_dq_dqd(q, qd, tau);
            }
        }
    };
}

/// `puma560` (6 coordinates; frame `link6`).
pub mod puma560_ffi {
    basic!(puma560, f64, 6, fk_link6, jacobian_link6);
    basic!(puma560, f32, 6, fk_link6, jacobian_link6);
    /// Derivative kernels of `puma560`.
    pub mod derivatives {
        derivatives!(puma560, f64, 6);
        derivatives!(puma560, f32, 6);
    }
}

/// `chain7` (7 coordinates; frame `tool`).
pub mod chain7_ffi {
    basic!(chain7, f64, 7, fk_tool, jacobian_tool);
    basic!(chain7, f32, 7, fk_tool, jacobian_tool);
    /// Derivative kernels of `chain7`.
    pub mod derivatives {
        derivatives!(chain7, f64, 7);
        derivatives!(chain7, f32, 7);
    }
}

/// `barrett_finger` (finger 3 of the Barrett hand, 2 coordinates; frame `f3_tip`).
pub mod barrett_finger_ffi {
    basic!(barrett_finger, f64, 2, fk_f3_tip, jacobian_f3_tip);
    basic!(barrett_finger, f32, 2, fk_f3_tip, jacobian_f3_tip);
    /// Derivative kernels of `barrett_finger`.
    pub mod derivatives {
        derivatives!(barrett_finger, f64, 2);
        derivatives!(barrett_finger, f32, 2);
    }
}

// The URDF-derived models: modules and wrappers written by run.sh
// (`urdf_models.py glue`), with the macros above.
include!("../../build/urdf_ffi.rs");
