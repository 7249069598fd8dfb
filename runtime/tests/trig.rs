//! `modelc_runtime::trig` against the double-precision `sin` and `cos` of
//! `std` (accurate to far below 0.001 ulp of `f32`): errors measured in
//! `f32` ulps of the reference value, on deterministic pseudo-random
//! samples (xorshift) in `[-2 pi, 2 pi]`, up to `1e6` rad and up to
//! `f32::MAX`, and on special and hard values (the closest `f32` to
//! multiples of `pi/2`, the worst cases of range reduction). Also that
//! `sincosf` is `(sinf, cosf)` bit for bit and that the source never
//! computes in double precision.

use modelc_runtime::trig::{atan2f, cosf, sincosf, sinf};
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

/// The bound asserted everywhere (ulp): the exhaustive run over every
/// finite `f32` measures at most 0.788 ulp (see the module documentation).
const BOUND: f64 = 0.8;

/// The ulp of `f32` at `v` (subnormal spacing below `2^-126`).
fn ulp32(v: f64) -> f64 {
    let e = ((v.abs().to_bits() >> 52) & 0x7ff) as i32 - 1023;
    2f64.powi(e.max(-126) - 23)
}

/// `|y - r|` in ulps of `f32` at `r`.
fn err(y: f32, r: f64) -> f64 {
    (f64::from(y) - r).abs() / ulp32(r)
}

struct Xorshift(u64);

impl Xorshift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// Uniform in `[-1, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Worst errors of sin and cos over `xs`, asserting the bound, the
/// `sincosf` identity and `sin^2 + cos^2 ~ 1` on the way.
fn check(xs: impl Iterator<Item = f32>) -> (f64, f64) {
    let (mut ms, mut mc) = (0.0f64, 0.0f64);
    for x in xs {
        let (s, c) = (sinf(x), cosf(x));
        let (s2, c2) = sincosf(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (s2.to_bits(), c2.to_bits()),
            "sincosf({x:e}) != (sinf, cosf)"
        );
        let xd = f64::from(x);
        let (es, ec) = (err(s, xd.sin()), err(c, xd.cos()));
        assert!(es <= BOUND, "sinf({x:e} = {:#010x}) = {s:e}: {es} ulp", x.to_bits());
        assert!(ec <= BOUND, "cosf({x:e} = {:#010x}) = {c:e}: {ec} ulp", x.to_bits());
        let n = f64::from(s) * f64::from(s) + f64::from(c) * f64::from(c);
        assert!((n - 1.0).abs() < 3e-7, "sin^2 + cos^2 at {x:e}: {n}");
        ms = ms.max(es);
        mc = mc.max(ec);
    }
    (ms, mc)
}

#[test]
fn sampled_two_pi() {
    let mut g = Xorshift(0x2545_f491_4f6c_dd1d);
    let tau = std::f64::consts::TAU;
    let (ms, mc) = check((0..1_000_000).map(|_| (g.unit() * tau) as f32));
    println!("[-2 pi, 2 pi], 1e6 samples: sin {ms:.4} ulp, cos {mc:.4} ulp");
}

#[test]
fn sampled_small_magnitudes() {
    // Uniform in the exponent: every binade from 2^-30 to 2^3.
    let mut g = Xorshift(0x9e37_79b9_7f4a_7c15);
    let (ms, mc) = check((0..200_000).map(|_| {
        let e = (g.next() % 34) as i32 - 30;
        (g.unit() * 2f64.powi(e)) as f32
    }));
    println!("2^-30 .. 2^3 by binade: sin {ms:.4} ulp, cos {mc:.4} ulp");
}

#[test]
fn sampled_up_to_a_million() {
    let mut g = Xorshift(0xdead_beef_cafe_f00d);
    let (ms, mc) = check((0..200_000).map(|_| (g.unit() * 1e6) as f32));
    println!("[-1e6, 1e6], 2e5 samples: sin {ms:.4} ulp, cos {mc:.4} ulp");
}

#[test]
fn sampled_whole_range() {
    // Random finite bit patterns: uniform in the exponent up to f32::MAX.
    let mut g = Xorshift(0x0123_4567_89ab_cdef);
    let xs = (0..100_000)
        .map(|_| f32::from_bits(g.next() as u32))
        .filter(|x| x.is_finite());
    let (ms, mc) = check(xs);
    println!("all finite bit patterns, 1e5 samples: sin {ms:.4} ulp, cos {mc:.4} ulp");
}

#[test]
fn near_multiples_of_half_pi() {
    // The f32 nearest k pi/2 and its neighbours, across the Cody-Waite range
    // and beyond, where the reduced argument is smallest.
    let mut xs = Vec::new();
    for k in 1..4000i64 {
        let v = (k as f64 * std::f64::consts::FRAC_PI_2) as f32;
        for d in -2i32..=2 {
            let b = (v.to_bits() as i32 + d) as u32;
            xs.push(f32::from_bits(b));
            xs.push(-f32::from_bits(b));
        }
    }
    for k in 1..200i64 {
        let v = (k as f64 * 1e5 * std::f64::consts::FRAC_PI_2) as f32;
        xs.push(v);
        xs.push(-v);
    }
    let (ms, mc) = check(xs.into_iter());
    println!("near k pi/2: sin {ms:.4} ulp, cos {mc:.4} ulp");
}

#[test]
fn hard_and_special_values() {
    let hard = [
        252.898_2f32, // closest f32 to a multiple of pi/2 below 2048 (k = 161)
        4.712_389,    // 3 pi/2
        105_414_350.0,
        16_367_173.0 * 2f32.powi(72),
        f32::from_bits(0x50a3_e87f), // closest f32 to a multiple of pi/2 above 2048
        1.7e38,
        f32::MAX,
        -f32::MAX,
        2048.0,
        f32::from_bits(0x44ff_ffff), // just below 2048
        -2048.0,
        FRAC_PI_4,
        f32::from_bits(FRAC_PI_4.to_bits() + 1),
        f32::from_bits(FRAC_PI_4.to_bits() - 1),
        1e-5,
        2f32.powi(-12),
        2f32.powi(-12) * 0.999_999_9,
        f32::MIN_POSITIVE,
        1.0e22,
        8_388_608.0,
        16_777_216.0,
        PI,
        FRAC_PI_2,
        TAU,
    ];
    let (ms, mc) = check(hard.iter().flat_map(|&x| [x, -x]));
    println!("hard values: sin {ms:.4} ulp, cos {mc:.4} ulp");

    // Zeros and subnormals: sin x = x bit for bit, cos x = 1.
    for x in [0.0f32, -0.0, 1e-45, -1e-45, 1e-40, -1e-40, 1.1e-38, -1.1e-38] {
        assert_eq!(sinf(x).to_bits(), x.to_bits(), "sinf({x:e})");
        assert_eq!(cosf(x), 1.0, "cosf({x:e})");
        assert_eq!(sincosf(x).0.to_bits(), x.to_bits());
    }
    // NaN and infinities.
    for x in [f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert!(sinf(x).is_nan() && cosf(x).is_nan());
        let (s, c) = sincosf(x);
        assert!(s.is_nan() && c.is_nan());
    }
}

#[test]
fn odd_and_even() {
    let mut g = Xorshift(0x5555_aaaa_3333_cccc);
    for _ in 0..100_000 {
        let x = f32::from_bits(g.next() as u32 & 0x7fff_ffff);
        if !x.is_finite() {
            continue;
        }
        assert_eq!(sinf(-x).to_bits(), (-sinf(x)).to_bits(), "sin odd at {x:e}");
        assert_eq!(cosf(-x).to_bits(), cosf(x).to_bits(), "cos even at {x:e}");
    }
}

#[test]
fn atan2f_is_libm() {
    let mut g = Xorshift(0x1357_9bdf_2468_ace0);
    for _ in 0..10_000 {
        let (y, x) = ((g.unit() * 10.0) as f32, (g.unit() * 10.0) as f32);
        assert_eq!(atan2f(y, x).to_bits(), libm::atan2f(y, x).to_bits());
        let r = f64::from(y).atan2(f64::from(x));
        assert!(err(atan2f(y, x), r) <= 2.0, "atan2f({y}, {x})");
    }
}

#[test]
fn source_never_uses_double_precision() {
    // Every file under src/ whose name starts with "trig" (a module file or
    // a directory of submodules). The word is spelled in two pieces so that
    // this file may hold the check itself.
    let word = ["f", "64"].concat();
    let mut stack = vec![std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/src"))];
    let mut all = String::new();
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("read src") {
            let path = entry.expect("dir entry").path();
            let top = path.parent() == Some(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/src")));
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if top && !name.starts_with("trig") {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else {
                let src = std::fs::read_to_string(&path).expect("read source");
                assert!(!src.contains(&word), "{} mentions {word}", path.display());
                all.push_str(&src);
            }
        }
    }
    assert!(!all.is_empty(), "no trig source found");
    for sig in [
        "pub fn sinf(x: f32) -> f32",
        "pub fn cosf(x: f32) -> f32",
        "pub fn sincosf(x: f32) -> (f32, f32)",
        "pub fn atan2f(y: f32, x: f32) -> f32",
    ] {
        assert!(all.contains(sig), "missing {sig}");
    }
}
