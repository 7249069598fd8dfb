//! Cortex-M harness for modelc's generated f32 kernels (see README.md).
//!
//! The same source builds for the host (std, prints to stdout) and for
//! `thumbv7em-none-eabihf` / `thumbv8m.main-none-eabihf` (no_std, prints
//! through semihosting under QEMU). Every benchmarked kernel sits in its own
//! `#[no_mangle] #[inline(never)]` wrapper `run_<model>_<kernel>_<provider>`,
//! so the instruction count of one call is the count from the wrapper's first
//! instruction to its return, and its code size is the wrapper's symbol plus
//! what it calls.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

#[cfg(target_os = "none")]
mod cm;

macro_rules! kernels {
    ($name:ident, $file:literal) => {
        mod $name {
            include!(concat!(env!("OUT_DIR"), "/", $file));
        }
    };
}
kernels!(puma560_fast, "puma560_fast.rs");
kernels!(puma560_libm, "puma560_libm.rs");
kernels!(barrett_bh282_fast, "barrett_bh282_fast.rs");
kernels!(barrett_bh282_libm, "barrett_bh282_libm.rs");
kernels!(chain7_fast, "chain7_fast.rs");
kernels!(chain7_libm, "chain7_libm.rs");

mod bench;

/// Where the report lines go: stdout on the host, semihosting on the target.
pub trait Sink {
    fn put(&mut self, s: &str);
}

#[cfg(not(target_os = "none"))]
struct Stdout;
#[cfg(not(target_os = "none"))]
impl Sink for Stdout {
    fn put(&mut self, s: &str) {
        print!("{}", s);
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    bench::run(&mut Stdout);
}
