//! Rates with their 95% Wilson score intervals, for every table of the workspace that
//! reports a proportion (cross-check gap rates, the experiments' secure-scenario, attack
//! success and detection-miss rates).

/// The 95% Wilson score interval of `k` successes in `n` trials, as `(low, high)` in
/// `[0, 1]` (`(0, 1)` for `n = 0`).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denom = 1.0 + z2 / n_f;
    let centre = p + z2 / (2.0 * n_f);
    let half = z * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt();
    (
        ((centre - half) / denom).max(0.0),
        ((centre + half) / denom).min(1.0),
    )
}

/// `k/n = p% [lo%, hi%]` (`-` for `n = 0`).
pub fn rate(k: usize, n: usize) -> String {
    if n == 0 {
        return "-".into();
    }
    let (lo, hi) = wilson(k, n);
    format!(
        "{k}/{n} = {:.1}% [{:.1}, {:.1}]",
        100.0 * k as f64 / n as f64,
        100.0 * lo,
        100.0 * hi
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // 10 of 100: [0.0552, 0.1744] (standard tables).
        let (lo, hi) = wilson(10, 100);
        assert!((lo - 0.0552).abs() < 5e-4, "{lo}");
        assert!((hi - 0.1744).abs() < 5e-4, "{hi}");
        // 0 of 20: [0, 0.161].
        let (lo, hi) = wilson(0, 20);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 5e-4, "{hi}");
        assert_eq!(wilson(0, 0), (0.0, 1.0));
        assert_eq!(rate(0, 0), "-");
        assert!(rate(10, 100).starts_with("10/100 = 10.0% [5.5, 17.4]"));
    }
}
