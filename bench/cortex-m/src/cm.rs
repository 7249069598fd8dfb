//! Minimal bare-metal runtime for QEMU's MPS2 boards: vector table, reset
//! (FPU on, .bss zeroed; QEMU's ELF loader places .data), semihosting
//! output and exit, and stack painting.
use core::arch::{asm, global_asm};

global_asm!(
    ".section .vector_table,\"a\",%progbits",
    ".global __vectors",
    "__vectors:",
    ".word _stack_top",
    ".word cm_reset",
    ".rept 14",
    ".word cm_fault",
    ".endr",
    ".section .text.cm_reset,\"ax\",%progbits",
    ".global cm_reset",
    ".type cm_reset,%function",
    ".thumb_func",
    "cm_reset:",
    // CPACR: full access to CP10/CP11 (the FPU) before any FP instruction.
    "ldr r0, =0xE000ED88",
    "ldr r1, [r0]",
    "orr r1, r1, #0x00F00000",
    "str r1, [r0]",
    "dsb",
    "isb",
    "ldr r0, =__sbss",
    "ldr r1, =__ebss",
    "movs r2, #0",
    "1:",
    "cmp r0, r1",
    "bhs 2f",
    "str r2, [r0], #4",
    "b 1b",
    "2:",
    "bl harness_main",
    "b .",
    ".section .text.cm_fault,\"ax\",%progbits",
    ".global cm_fault",
    ".type cm_fault,%function",
    ".thumb_func",
    "cm_fault:",
    // SYS_EXIT with ADP_Stopped_RunTimeErrorUnknown.
    "movs r0, #0x18",
    "ldr r1, =0x20023",
    "bkpt #0xab",
    "b .",
);

fn semihost(op: usize, arg: usize) -> usize {
    let r;
    unsafe {
        asm!("bkpt #0xab", inout("r0") op => r, in("r1") arg, options(nostack));
    }
    r
}

/// SYS_WRITE0 of one string (copied into a NUL-terminated buffer).
fn write0(s: &str) {
    let mut buf = [0u8; 1100];
    let n = s.len().min(buf.len() - 1);
    buf[..n].copy_from_slice(&s.as_bytes()[..n]);
    semihost(0x04, buf.as_ptr() as usize);
}

fn exit(ok: bool) -> ! {
    // SYS_EXIT: ADP_Stopped_ApplicationExit (0x20026) or RunTimeErrorUnknown (0x20023).
    semihost(0x18, if ok { 0x20026 } else { 0x20023 });
    loop {}
}

struct Semihosting;
impl crate::Sink for Semihosting {
    fn put(&mut self, s: &str) {
        write0(s);
    }
}

#[no_mangle]
pub extern "C" fn harness_main() -> ! {
    crate::bench::run(&mut Semihosting);
    exit(true)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    write0("PANIC\n");
    exit(false)
}

const PAINT: usize = 4 * 1024;
const MARGIN: usize = 64;
const PATTERN: u32 = 0xC0FF_EE55;

/// Fills [sp - PAINT, sp - MARGIN) with a pattern; returns sp.
#[inline(always)]
pub fn paint() -> usize {
    let sp: usize;
    unsafe {
        asm!("mov {}, sp", out(reg) sp, options(nomem, nostack));
    }
    let mut p = sp - PAINT;
    while p < sp - MARGIN {
        unsafe { (p as *mut u32).write_volatile(PATTERN) };
        p += 4;
    }
    sp
}

/// Bytes below `top` written since `paint`: the deepest stack use of the call.
#[inline(always)]
pub fn used(top: usize) -> usize {
    let mut p = top - PAINT;
    while p < top - MARGIN && unsafe { (p as *const u32).read_volatile() } == PATTERN {
        p += 4;
    }
    top - p
}
