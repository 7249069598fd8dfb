//! The wrappers and the driver: 4 fixed input states (integer LCG, exact in
//! f32 on every target), each kernel called once per state; outputs printed
//! as bit patterns (`R` lines), stack depth per call on the target (`S`).
use crate::Sink;
use core::fmt::Write;

macro_rules! wrap1 {
    ($name:ident, $f:path, $n:literal, $out:ty) => {
        #[no_mangle]
        #[inline(never)]
        pub extern "C" fn $name(q: &[f32; $n], out: &mut $out) {
            *out = $f(q);
        }
    };
}
macro_rules! wrap3 {
    ($name:ident, $f:path, $n:literal) => {
        #[no_mangle]
        #[inline(never)]
        pub extern "C" fn $name(a: &[f32; $n], b: &[f32; $n], c: &[f32; $n], out: &mut [f32; $n]) {
            *out = $f(a, b, c);
        }
    };
}

wrap1!(run_puma560_fk_link6_fast, crate::puma560_fast::f32::fk_link6, 6, [[f32; 4]; 4]);
wrap1!(run_puma560_fk_link6_libm, crate::puma560_libm::f32::fk_link6, 6, [[f32; 4]; 4]);
wrap1!(run_puma560_mass_matrix_fast, crate::puma560_fast::f32::mass_matrix, 6, [[f32; 6]; 6]);
wrap1!(run_puma560_mass_matrix_libm, crate::puma560_libm::f32::mass_matrix, 6, [[f32; 6]; 6]);
wrap3!(run_puma560_inverse_dynamics_fast, crate::puma560_fast::f32::inverse_dynamics, 6);
wrap3!(run_puma560_inverse_dynamics_libm, crate::puma560_libm::f32::inverse_dynamics, 6);
wrap3!(run_puma560_forward_dynamics_fast, crate::puma560_fast::f32::forward_dynamics, 6);
wrap3!(run_puma560_forward_dynamics_libm, crate::puma560_libm::f32::forward_dynamics, 6);
wrap1!(run_barrett_bh282_fk_f1_tip_fast, crate::barrett_bh282_fast::f32::fk_f1_tip, 7, [[f32; 4]; 4]);
wrap1!(run_barrett_bh282_fk_f1_tip_libm, crate::barrett_bh282_libm::f32::fk_f1_tip, 7, [[f32; 4]; 4]);
wrap3!(run_barrett_bh282_inverse_dynamics_fast, crate::barrett_bh282_fast::f32::inverse_dynamics, 7);
wrap3!(run_barrett_bh282_inverse_dynamics_libm, crate::barrett_bh282_libm::f32::inverse_dynamics, 7);
wrap3!(run_chain7_inverse_dynamics_fast, crate::chain7_fast::f32::inverse_dynamics, 7);
wrap3!(run_chain7_inverse_dynamics_libm, crate::chain7_libm::f32::inverse_dynamics, 7);

pub const STATES: u32 = 4;

struct Lcg(u32);
impl Lcg {
    /// Uniform in [-scale, scale] on a grid of scale/1000 (exact: integer / 1000 in f32).
    fn next(&mut self, scale: f32) -> f32 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let k = ((self.0 >> 8) % 2001) as i32 - 1000;
        k as f32 / 1000.0 * scale
    }
    fn arr<const N: usize>(&mut self, scale: f32) -> [f32; N] {
        let mut a = [0.0; N];
        for x in a.iter_mut() {
            *x = self.next(scale);
        }
        a
    }
}

/// Formats one line into a fixed buffer (no allocation) and hands it to the sink.
struct Line {
    buf: [u8; 1024],
    len: usize,
}
impl Line {
    fn new() -> Self {
        Line { buf: [0; 1024], len: 0 }
    }
}
impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let b = s.as_bytes();
        let end = self.len + b.len();
        if end > self.buf.len() {
            return Err(core::fmt::Error);
        }
        self.buf[self.len..end].copy_from_slice(b);
        self.len = end;
        Ok(())
    }
}

fn emit<'a>(sink: &mut dyn Sink, kernel: &str, provider: &str, state: u32, vals: impl Iterator<Item = &'a f32>) {
    let mut l = Line::new();
    let _ = write!(l, "R {} {} {}", kernel, provider, state);
    for v in vals {
        let _ = write!(l, " {:08x}", v.to_bits());
    }
    let _ = l.write_str("\n");
    sink.put(core::str::from_utf8(&l.buf[..l.len]).unwrap_or("R utf8-error\n"));
}

#[cfg(target_os = "none")]
fn stack_line(sink: &mut dyn Sink, kernel: &str, provider: &str, state: u32, bytes: usize) {
    let mut l = Line::new();
    let _ = writeln!(l, "S {} {} {} {}", kernel, provider, state, bytes);
    sink.put(core::str::from_utf8(&l.buf[..l.len]).unwrap_or("S utf8-error\n"));
}

/// Calls `$call` between painting the stack below the current stack pointer
/// and scanning it (target only), then prints the outputs.
macro_rules! measure {
    ($sink:ident, $kernel:literal, $provider:literal, $state:ident, $out:ident, $flat:expr, $call:expr) => {{
        #[cfg(target_os = "none")]
        let top = crate::cm::paint();
        $call;
        #[cfg(target_os = "none")]
        {
            let used = crate::cm::used(top);
            stack_line($sink, $kernel, $provider, $state, used);
        }
        emit($sink, $kernel, $provider, $state, $flat(&$out));
    }};
}

fn flat4(m: &[[f32; 4]; 4]) -> impl Iterator<Item = &f32> {
    m.iter().flat_map(|r| r.iter())
}
fn flat6(m: &[[f32; 6]; 6]) -> impl Iterator<Item = &f32> {
    m.iter().flat_map(|r| r.iter())
}
fn flat<const N: usize>(v: &[f32; N]) -> impl Iterator<Item = &f32> {
    v.iter()
}

pub fn run(sink: &mut dyn Sink) {
    sink.put("BEGIN\n");
    let mut rng = Lcg(0x6d6f_6465);
    for s in 0..STATES {
        let q6: [f32; 6] = rng.arr(1.5);
        let qd6: [f32; 6] = rng.arr(1.0);
        let a6: [f32; 6] = rng.arr(2.0);
        let q7: [f32; 7] = rng.arr(1.5);
        let qd7: [f32; 7] = rng.arr(1.0);
        let a7: [f32; 7] = rng.arr(2.0);

        let mut t = [[0.0f32; 4]; 4];
        measure!(sink, "puma560.fk_link6", "fast", s, t, flat4, run_puma560_fk_link6_fast(&q6, &mut t));
        measure!(sink, "puma560.fk_link6", "libm", s, t, flat4, run_puma560_fk_link6_libm(&q6, &mut t));
        let mut m = [[0.0f32; 6]; 6];
        measure!(sink, "puma560.mass_matrix", "fast", s, m, flat6, run_puma560_mass_matrix_fast(&q6, &mut m));
        measure!(sink, "puma560.mass_matrix", "libm", s, m, flat6, run_puma560_mass_matrix_libm(&q6, &mut m));
        let mut v6 = [0.0f32; 6];
        measure!(sink, "puma560.inverse_dynamics", "fast", s, v6, flat, run_puma560_inverse_dynamics_fast(&q6, &qd6, &a6, &mut v6));
        measure!(sink, "puma560.inverse_dynamics", "libm", s, v6, flat, run_puma560_inverse_dynamics_libm(&q6, &qd6, &a6, &mut v6));
        measure!(sink, "puma560.forward_dynamics", "fast", s, v6, flat, run_puma560_forward_dynamics_fast(&q6, &qd6, &a6, &mut v6));
        measure!(sink, "puma560.forward_dynamics", "libm", s, v6, flat, run_puma560_forward_dynamics_libm(&q6, &qd6, &a6, &mut v6));
        measure!(sink, "barrett_bh282.fk_f1_tip", "fast", s, t, flat4, run_barrett_bh282_fk_f1_tip_fast(&q7, &mut t));
        measure!(sink, "barrett_bh282.fk_f1_tip", "libm", s, t, flat4, run_barrett_bh282_fk_f1_tip_libm(&q7, &mut t));
        let mut v7 = [0.0f32; 7];
        measure!(sink, "barrett_bh282.inverse_dynamics", "fast", s, v7, flat, run_barrett_bh282_inverse_dynamics_fast(&q7, &qd7, &a7, &mut v7));
        measure!(sink, "barrett_bh282.inverse_dynamics", "libm", s, v7, flat, run_barrett_bh282_inverse_dynamics_libm(&q7, &qd7, &a7, &mut v7));
        measure!(sink, "chain7.inverse_dynamics", "fast", s, v7, flat, run_chain7_inverse_dynamics_fast(&q7, &qd7, &a7, &mut v7));
        measure!(sink, "chain7.inverse_dynamics", "libm", s, v7, flat, run_chain7_inverse_dynamics_libm(&q7, &qd7, &a7, &mut v7));
    }
    sink.put("END\n");
}
