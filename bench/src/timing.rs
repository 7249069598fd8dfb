//! Simple measurement helpers: medians, a median-of-N timer and the
//! log-log least-squares growth fit.

use std::time::{Duration, Instant};

/// The median of a non-empty sample (mean of the middle two for even sizes); 0 for an empty one.
pub fn median(xs: &[f64]) -> f64 {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Run `f` `runs` times; the median wall time in seconds and the last result.
pub fn median_time<R>(runs: usize, mut f: impl FnMut() -> R) -> (f64, Option<R>) {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let r = f();
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (median(&times), last)
}

/// Least-squares fit of `log y = log c + k log x`; returns `(k, c)`.
/// Points with non-positive coordinates are skipped; `None` with fewer than two points.
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if sxx == 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let k = sxy / sxx;
    Some((k, (my - k * mx).exp()))
}

/// Format a duration in seconds with a sensible unit.
pub fn fmt_secs(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{:.0} us", s * 1e6)
    }
}

/// Duration as seconds.
pub fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&[]), 0.0);
    }

    #[test]
    fn growth_exponent_recovers_a_power_law() {
        // y = 3 x^2.5 exactly: the fit must return k = 2.5, c = 3 (to rounding)
        let pts: Vec<(f64, f64)> = [2.0f64, 4.0, 7.0, 12.0]
            .iter()
            .map(|&x| (x, 3.0 * x.powf(2.5)))
            .collect();
        let (k, c) = growth_exponent(&pts).unwrap();
        assert!((k - 2.5).abs() < 1e-12, "{k}");
        assert!((c - 3.0).abs() < 1e-10, "{c}");
        assert!(growth_exponent(&[(1.0, 1.0)]).is_none());
    }
}
