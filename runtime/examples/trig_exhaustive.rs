//! Every `f32` in `[-2 pi, 2 pi]` through `modelc_runtime::trig::{sinf,
//! cosf, sincosf}`, against the double-precision `sin` and `cos` of `std`
//! (far below 0.001 ulp of `f32` from the true values): the largest error in
//! `f32` ulps of the reference, where it occurs, and how many results are
//! not the reference rounded to `f32` (not correctly rounded, up to the
//! reference's own rounding). Then nanoseconds per call against `libm`.
//!
//! ```text
//! cargo run --release -p modelc-runtime --example trig_exhaustive [MAX [MIN]]
//! ```
//!
//! `MAX` (default `2 pi`) and `MIN` (default 0) change the range to every
//! `f32` `x` with `MIN <= |x| <= MAX`.

use modelc_runtime::trig::{cosf, sincosf, sinf};
use std::hint::black_box;
use std::time::Instant;

/// The ulp of `f32` at `v` (subnormal spacing below `2^-126`).
fn ulp32(v: f64) -> f64 {
    let e = ((v.abs().to_bits() >> 52) & 0x7ff) as i32 - 1023;
    2f64.powi(e.max(-126) - 23)
}

/// `|y - r|` in ulps of `f32` at `r`.
fn err(y: f32, r: f64) -> f64 {
    (f64::from(y) - r).abs() / ulp32(r)
}

#[derive(Clone, Copy, Default)]
struct Stats {
    max_sin: f64,
    at_sin: f32,
    max_cos: f64,
    at_cos: f32,
    wrong_sin: u64,
    wrong_cos: u64,
    mismatch: u64,
    count: u64,
}

impl Stats {
    fn merge(&mut self, o: &Stats) {
        if o.max_sin > self.max_sin {
            self.max_sin = o.max_sin;
            self.at_sin = o.at_sin;
        }
        if o.max_cos > self.max_cos {
            self.max_cos = o.max_cos;
            self.at_cos = o.at_cos;
        }
        self.wrong_sin += o.wrong_sin;
        self.wrong_cos += o.wrong_cos;
        self.mismatch += o.mismatch;
        self.count += o.count;
    }

    fn check(&mut self, x: f32) {
        let (s, c) = (sinf(x), cosf(x));
        let sc = sincosf(x);
        if sc.0.to_bits() != s.to_bits() || sc.1.to_bits() != c.to_bits() {
            self.mismatch += 1;
        }
        let xd = f64::from(x);
        let (rs, rc) = (xd.sin(), xd.cos());
        let (es, ec) = (err(s, rs), err(c, rc));
        if es > self.max_sin {
            self.max_sin = es;
            self.at_sin = x;
        }
        if ec > self.max_cos {
            self.max_cos = ec;
            self.at_cos = x;
        }
        if s != rs as f32 {
            self.wrong_sin += 1;
        }
        if c != rc as f32 {
            self.wrong_cos += 1;
        }
        self.count += 1;
    }
}

fn main() {
    let max: f32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("MAX must be an f32"))
        .unwrap_or(std::f32::consts::TAU);
    // Largest f32 not above max (positive values only; both signs checked).
    // Largest f32 not above max (the f32 nearest 2 pi is above 2 pi).
    let top = if max == std::f32::consts::TAU {
        max.to_bits() - 1
    } else {
        max.to_bits()
    };
    // Smallest magnitude checked (default 0).
    let bottom: u32 = std::env::args()
        .nth(2)
        .map(|a| a.parse::<f32>().expect("MIN must be an f32").to_bits())
        .unwrap_or(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()).min(2);
    let t_start = Instant::now();
    let span = u64::from(top) + 1 - u64::from(bottom);
    let chunk = span.div_ceil(threads as u64);
    let handles: Vec<_> = (0..threads as u64)
        .map(|i| {
            std::thread::spawn(move || {
                let mut st = Stats::default();
                let lo = u64::from(bottom) + i * chunk;
                let hi = (lo + chunk).min(u64::from(top) + 1);
                for b in lo..hi {
                    let x = f32::from_bits(b as u32);
                    st.check(x);
                    st.check(-x);
                }
                st
            })
        })
        .collect();
    let mut all = Stats::default();
    for h in handles {
        all.merge(&h.join().expect("worker panicked"));
    }
    let secs = t_start.elapsed().as_secs_f64();
    println!(
        "every f32 x with {:e} <= |x| <= {:e}: {} values ({threads} threads, {secs:.1} s)",
        f32::from_bits(bottom),
        f32::from_bits(top),
        all.count
    );
    println!(
        "sin: max {:.4} ulp at x = {:e} ({:#010x}); not correctly rounded: {} ({:.3} %)",
        all.max_sin,
        all.at_sin,
        all.at_sin.to_bits(),
        all.wrong_sin,
        100.0 * all.wrong_sin as f64 / all.count as f64
    );
    println!(
        "cos: max {:.4} ulp at x = {:e} ({:#010x}); not correctly rounded: {} ({:.3} %)",
        all.max_cos,
        all.at_cos,
        all.at_cos.to_bits(),
        all.wrong_cos,
        100.0 * all.wrong_cos as f64 / all.count as f64
    );
    println!("sincosf != (sinf, cosf): {}", all.mismatch);
    bench();
}

/// Nanoseconds per call, ours against `libm`, in interleaved rounds over
/// the same arguments in `[-2 pi, 2 pi]`: pseudo-random (the quadrant
/// changes unpredictably from call to call) and a slow sweep (as joint
/// angles in a control loop). The best of 9 rounds.
fn bench() {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let random: Vec<f32> = (0..4096)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            ((s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * std::f32::consts::TAU
        })
        .collect();
    let mut sweep = random.clone();
    sweep.sort_by(f32::total_cmp);
    for (label, xs) in [("random", &random), ("sweep", &sweep)] {
        let run = |f: &dyn Fn(f32) -> f32| -> f64 {
            let reps = 300;
            let t = Instant::now();
            let mut acc = 0.0f32;
            for _ in 0..reps {
                for &x in xs {
                    acc += f(black_box(x));
                }
            }
            black_box(acc);
            t.elapsed().as_secs_f64() * 1e9 / (reps * xs.len()) as f64
        };
        let names = ["sincosf", "libm::sincosf", "sinf", "libm::sinf", "cosf", "libm::cosf"];
        let mut best = [f64::INFINITY; 6];
        for _ in 0..9 {
            let fs: [&dyn Fn(f32) -> f32; 6] = [
                &|x| {
                    let (a, b) = sincosf(x);
                    a + b
                },
                &|x| {
                    let (a, b) = libm::sincosf(x);
                    a + b
                },
                &sinf,
                &libm::sinf,
                &cosf,
                &libm::cosf,
            ];
            for (b, f) in best.iter_mut().zip(fs.iter()) {
                *b = b.min(run(*f));
            }
        }
        for (pair, names) in best.chunks(2).zip(names.chunks(2)) {
            println!(
                "{label:>6} {:>8}: {:.2} ns/call, {:>14}: {:.2} ns/call (ratio {:.2})",
                names[0],
                pair[0],
                names[1],
                pair[1],
                pair[0] / pair[1]
            );
        }
    }
}
