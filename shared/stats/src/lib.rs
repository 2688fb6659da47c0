//! Order statistics of measured values (timings, latencies, errors), defined once for the whole
//! workspace: every status, benchmark and report quotes its medians and percentiles through
//! [`quantile`].
//!
//! **The definition.** The `q`-quantile of `n` sorted values `v₀ ≤ … ≤ vₙ₋₁` is interpolated
//! linearly between the two values around the fractional rank `h = (n − 1) q`:
//! `v⌊h⌋ + (h − ⌊h⌋)(v⌈h⌉ − v⌊h⌋)` (Hyndman & Fan's type 7, numpy's default). The median of an
//! even count is the mean of the middle two; `q = 0` is the minimum, `q = 1` the maximum. No values
//! have no quantile: [`quantile`] returns `None`, and each caller says what it shows instead (a
//! status field 0, a report NaN).
//!
//! - [`quantile`] on sorted values, [`quantile_of`] on unsorted ones (NaN for none);
//! - [`Spread`]: median, minimum and maximum of repeated figures (runs of a benchmark);
//! - [`Window`]: the last values of a timing, for the percentiles a daemon's status reports;
//! - [`progress_bar`]: how far a count or a duration has come, for the tools' progress lines.

use std::collections::VecDeque;

/// `fraction` (clamped to 0..=1; NaN counts as 0) as a 20-character bar: `[#####...............]`.
pub fn progress_bar(fraction: f64) -> String {
    let filled = (20.0 * fraction.clamp(0.0, 1.0)) as usize;
    format!("[{}{}]", "#".repeat(filled), ".".repeat(20 - filled))
}

use serde::Serialize;

/// The `q`-quantile (`q` clamped to 0..=1) of `sorted` (ascending), interpolated linearly between
/// neighbouring ranks (see the crate documentation); `None` if there are no values.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// [`quantile`] of unsorted `values` (a sorted copy is made; NaNs sort last), NaN if there are
/// none: the convention of the benchmarks' and reports' tables.
pub fn quantile_of(values: &[f64], q: f64) -> f64 {
    quantile(&sorted(values), q).unwrap_or(f64::NAN)
}

/// A sorted copy of `values` (total order: NaNs last).
pub fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// Median, minimum and maximum of repeated figures (e.g. one per benchmark run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// The median ([`quantile`] 0.5).
    pub median: f64,
    /// The smallest.
    pub min: f64,
    /// The largest.
    pub max: f64,
}

impl Spread {
    /// The spread of `values`; NaN in every field if there are none.
    pub fn of(values: &[f64]) -> Self {
        let s = sorted(values);
        let at = |q| quantile(&s, q).unwrap_or(f64::NAN);
        Self {
            median: at(0.5),
            min: at(0.0),
            max: at(1.0),
        }
    }
}

/// The last `capacity` values of a timing (ms), for the percentiles a daemon's status reports.
#[derive(Debug, Clone)]
pub struct Window {
    values: VecDeque<f64>,
    capacity: usize,
}

impl Window {
    /// A window of `capacity` values.
    pub fn new(capacity: usize) -> Self {
        Self {
            values: VecDeque::with_capacity(capacity + 1),
            capacity,
        }
    }

    /// Adds a value, dropping the oldest beyond the capacity.
    pub fn push(&mut self, v: f64) {
        self.values.push_back(v);
        while self.values.len() > self.capacity {
            self.values.pop_front();
        }
    }

    /// The newest value.
    pub fn last(&self) -> Option<f64> {
        self.values.back().copied()
    }

    /// Quantiles `qs` of the window's values ([`quantile`]); 0 each while the window is empty (a
    /// status field has no "none": its count says whether there was anything).
    pub fn percentiles<const N: usize>(&self, qs: [f64; N]) -> [f64; N] {
        let v: Vec<f64> = self.values.iter().copied().collect();
        let s = sorted(&v);
        qs.map(|q| quantile(&s, q).unwrap_or(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_ranks() {
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[4.0], 0.99), Some(4.0));
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5), "the mean of the middle two");
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        assert_eq!(quantile(&v, 2.0), Some(4.0), "q is clamped");
        // h = 3 × 0.9 = 2.7: 3 + 0.7 × (4 − 3).
        assert!((quantile(&v, 0.9).unwrap() - 3.7).abs() < 1e-12);
        assert_eq!(quantile_of(&[3.0, 1.0, 2.0], 0.5), 2.0);
        assert!(quantile_of(&[], 0.5).is_nan());
    }

    #[test]
    fn spreads_and_windows() {
        let s = Spread::of(&[5.0, 1.0, 3.0]);
        assert_eq!((s.median, s.min, s.max), (3.0, 1.0, 5.0));
        assert!(Spread::of(&[]).median.is_nan());
        let mut w = Window::new(3);
        assert_eq!(w.percentiles([0.5]), [0.0]);
        for v in [9.0, 1.0, 2.0, 3.0] {
            w.push(v);
        }
        assert_eq!(
            w.percentiles([0.0, 0.5, 1.0]),
            [1.0, 2.0, 3.0],
            "the oldest value left the window"
        );
        assert_eq!(w.last(), Some(3.0));
    }
}

#[cfg(test)]
mod progress_tests {
    #[test]
    fn the_bar_fills_in_twentieths_and_clamps() {
        assert_eq!(super::progress_bar(0.0), format!("[{}]", ".".repeat(20)));
        assert_eq!(
            super::progress_bar(0.5),
            format!("[{}{}]", "#".repeat(10), ".".repeat(10))
        );
        assert_eq!(super::progress_bar(2.0), format!("[{}]", "#".repeat(20)));
        assert_eq!(super::progress_bar(f64::NAN), format!("[{}]", ".".repeat(20)));
    }
}
