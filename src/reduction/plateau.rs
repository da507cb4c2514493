//! The propagation plateau of a resistance curve, and small statistics.
//!
//! ```text
//! m       = median of q over the propagation records
//! plateau = longest contiguous run of records with |q − m| ≤ band·m (first on ties)
//! spread  = max |q − mean| / mean over the plateau
//! ```
//!
//! The paper reports its G_Ic as a mean whose records lie "within ±10 % of the mean" (§5.1);
//! the band is 0.10 by default. The median, not the mean, centres the band so that the
//! initiation transient and a late rise do not drag it.

/// Statistics of a quantity over a set of points.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one point).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// max |v − mean| / |mean| (the "±" spread; 0 when the mean is 0).
    pub spread_rel: f64,
}

impl Stats {
    /// Statistics of `v`; `None` when empty.
    pub fn of(v: &[f64]) -> Option<Self> {
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = if v.len() > 1 {
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let dev = (max - mean).max(mean - min);
        let spread_rel = if mean != 0.0 { dev / mean.abs() } else { 0.0 };
        Some(Self {
            mean,
            std: var.sqrt(),
            min,
            max,
            spread_rel,
        })
    }
}

/// Median of `v` (mean of the two middle values for an even count); NaN when empty.
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The plateau rule of the module doc: (start, length) of the longest contiguous run of
/// `q` within ±band of its median (the first such run on ties; (0, 0) when none).
pub fn plateau_run(q: &[f64], band: f64) -> (usize, usize) {
    let m = median(q);
    let (mut best, mut cur_start, mut cur_len) = ((0, 0), 0, 0);
    for (k, v) in q.iter().enumerate() {
        if (v - m).abs() <= band * m.abs() {
            if cur_len == 0 {
                cur_start = k;
            }
            cur_len += 1;
            if cur_len > best.1 {
                best = (cur_start, cur_len);
            }
        } else {
            cur_len = 0;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plateau_rule_takes_the_longest_run_near_the_median() {
        let q = [0.2, 0.5, 0.51, 0.49, 0.9, 0.5, 0.5, 0.5, 0.52];
        assert_eq!(plateau_run(&q, 0.1), (5, 4));
        assert_eq!(median(&[3.0, 1.0, 2.0, 4.0]), 2.5);
        assert!(median(&[]).is_nan());
        assert!(Stats::of(&[]).is_none());
        let s = Stats::of(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!((s.mean, s.std, s.min, s.max, s.spread_rel), (2.0, 1.0, 1.0, 3.0, 0.5));
    }
}
