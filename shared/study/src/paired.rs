//! Paired statistics of the comparative study: per scenario, panel metric and other method, the
//! difference Coupled − other over the same samples (the same sensed state solved by both), its
//! mean with a 95 % percentile bootstrap interval, and a two-sided sign-flip permutation test of
//! "no difference" (exact over all 2ⁿ sign patterns up to n = 16, else 20 000 random ones). Every
//! metric is lower-is-better, so Coupled is **better** where the whole interval is below 0 and the
//! test rejects at 5 %, **worse** where the interval is above 0 and the test rejects, and shows **no
//! difference** otherwise (with 10 samples of a step-valued metric such as REBA the percentile
//! interval can exclude 0 where the exact test does not reject: both must agree). Seeded: the same
//! results give the same numbers.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::metrics::METRICS;
use crate::study::{paper_panels, SampleResult};
use assist_scenario::Method;

/// Bootstrap resamples of the mean difference.
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;
/// Random sign patterns of the permutation test above [`EXACT_UP_TO`] samples.
pub const PERMUTATIONS: usize = 20_000;
/// Largest sample count tested over every sign pattern.
pub const EXACT_UP_TO: usize = 16;

/// Coupled against one other method on one metric of one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// Scenario name.
    pub scenario: String,
    /// Metric name ([`METRICS`]).
    pub metric: &'static str,
    /// The other method's name.
    pub other: &'static str,
    /// Samples both methods have.
    pub n: usize,
    /// Mean of Coupled − other (the metric's unit).
    pub mean_difference: f64,
    /// 95 % bootstrap interval of the mean difference.
    pub ci95: [f64; 2],
    /// Two-sided p-value of the sign-flip permutation test.
    pub p_value: f64,
}

impl Paired {
    /// `better`, `worse` or `no difference`: the interval excludes 0 and p < 0.05.
    pub fn verdict(&self) -> &'static str {
        if self.p_value >= 0.05 {
            "no difference"
        } else if self.ci95[1] < 0.0 {
            "better"
        } else if self.ci95[0] > 0.0 {
            "worse"
        } else {
            "no difference"
        }
    }
}

/// The paired comparisons of `results` on the paper's panels of each scenario (`is_tree` picks
/// Fig. 6's), Coupled against each other method, seeded by `seed`.
pub fn paired_differences(
    results: &[SampleResult],
    is_tree: impl Fn(&str) -> bool,
    seed: u64,
) -> Vec<Paired> {
    let mut scenarios: Vec<&str> = results.iter().map(|r| r.scenario.as_str()).collect();
    scenarios.dedup();
    let mut out = Vec::new();
    for sc in scenarios {
        for metric in paper_panels(is_tree(sc)) {
            let m = METRICS
                .iter()
                .position(|x| *x == metric)
                .expect("a panel is a metric");
            for other in Method::ALL.iter().filter(|x| **x != Method::Coupled) {
                let value = |method: Method, sample: usize| {
                    results
                        .iter()
                        .find(|r| r.scenario == sc && r.method == method && r.sample == sample)
                        .map(|r| r.metrics.values()[m])
                };
                let d: Vec<f64> = results
                    .iter()
                    .filter(|r| r.scenario == sc && r.method == Method::Coupled)
                    .filter_map(|r| Some(r.metrics.values()[m] - value(*other, r.sample)?))
                    .collect();
                if d.is_empty() {
                    continue;
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                out.push(Paired {
                    scenario: sc.to_owned(),
                    metric,
                    other: other.name(),
                    n: d.len(),
                    mean_difference: mean(&d),
                    ci95: bootstrap_ci95(&d, &mut rng),
                    p_value: sign_flip_p(&d, &mut rng),
                });
            }
        }
    }
    out
}

fn mean(d: &[f64]) -> f64 {
    d.iter().sum::<f64>() / d.len() as f64
}

/// The 2.5 % and 97.5 % percentiles of the mean of `d` resampled with replacement.
fn bootstrap_ci95(d: &[f64], rng: &mut ChaCha8Rng) -> [f64; 2] {
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..d.len()).map(|_| d[rng.random_range(0..d.len())]).sum::<f64>() / d.len() as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (means.len() - 1) as f64).round() as usize).min(means.len() - 1)];
    [at(0.025), at(0.975)]
}

/// Two-sided p of "the differences are symmetric about 0": the share of sign patterns whose mean
/// is at least as far from 0 as the observed one (the observed pattern included).
fn sign_flip_p(d: &[f64], rng: &mut ChaCha8Rng) -> f64 {
    let observed = mean(d).abs() - 1e-12;
    let flipped_mean = |signs: u64| {
        d.iter()
            .enumerate()
            .map(|(i, x)| if (signs >> i) & 1 == 1 { -x } else { *x })
            .sum::<f64>()
            .abs()
            / d.len() as f64
    };
    if d.len() <= EXACT_UP_TO {
        let patterns = 1u64 << d.len();
        let extreme = (0..patterns).filter(|&s| flipped_mean(s) >= observed).count();
        extreme as f64 / patterns as f64
    } else {
        let extreme = (0..PERMUTATIONS)
            .filter(|_| {
                let m: f64 = d.iter().map(|x| if rng.random_bool(0.5) { -x } else { *x }).sum();
                (m / d.len() as f64).abs() >= observed
            })
            .count();
        (extreme + 1) as f64 / (PERMUTATIONS + 1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clear shift is found with a small p and an interval that excludes 0; differences
    /// symmetric about 0 give p = 1 and an interval around 0; the exact test of n identical
    /// positive differences has p = 2 / 2ⁿ.
    #[test]
    fn the_tests_find_a_shift_and_no_shift() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let shifted: Vec<f64> = (0..10).map(|i| -1.0 - 0.1 * i as f64).collect();
        let ci = bootstrap_ci95(&shifted, &mut rng);
        assert!(ci[1] < 0.0 && ci[0] > -2.0, "{ci:?}");
        assert!((sign_flip_p(&shifted, &mut rng) - 2.0 / 1024.0).abs() < 1e-12);
        let symmetric = [-1.0, 1.0, -2.0, 2.0, -0.5, 0.5];
        assert_eq!(sign_flip_p(&symmetric, &mut rng), 1.0);
        let ci = bootstrap_ci95(&symmetric, &mut rng);
        assert!(ci[0] < 0.0 && ci[1] > 0.0, "{ci:?}");
        let many: Vec<f64> = (0..30).map(|i| if i % 2 == 0 { 0.1 } else { -0.1 }).collect();
        assert!(sign_flip_p(&many, &mut rng) > 0.5);
        let many_shifted: Vec<f64> = (0..30).map(|i| 1.0 + 0.01 * i as f64).collect();
        assert!(sign_flip_p(&many_shifted, &mut rng) < 1e-3);
    }

    /// Coupled one lower than First on every sample's REBA − 1 is better there; equal to None
    /// everywhere is no difference; the tree's panels leave static effort out.
    #[test]
    fn comparisons_pair_the_samples_of_each_method() {
        use crate::metrics::Metrics;
        let result = |method: Method, sample: usize, reba: f64| SampleResult {
            scenario: "s".into(),
            method,
            sample,
            metrics: Metrics {
                reba_minus_1: reba,
                ..Metrics::default()
            },
            c2: 0.0,
            cost: 0.0,
            feasible: true,
            iterations: 1,
            start: String::new(),
        };
        let mut results = Vec::new();
        for i in 0..8 {
            let base = 1.0 + 0.3 * i as f64;
            results.push(result(Method::Coupled, i, base));
            results.push(result(Method::First, i, base + 1.0));
            results.push(result(Method::NoIntervention, i, base));
            results.push(result(Method::Average, i, base - 0.5 + (i % 2) as f64));
        }
        let linear = paired_differences(&results, |_| false, 3);
        let find = |metric: &str, other: &str| {
            linear
                .iter()
                .find(|p| p.metric == metric && p.other == other)
                .unwrap()
                .clone()
        };
        let first = find("reba_minus_1", "first");
        assert_eq!((first.n, first.verdict()), (8, "better"));
        assert!((first.mean_difference + 1.0).abs() < 1e-12 && first.p_value < 0.01);
        assert_eq!(find("reba_minus_1", "none").verdict(), "no difference");
        assert_eq!(linear.len(), 9);
        let tree = paired_differences(&results, |_| true, 3);
        assert!(tree.iter().all(|p| p.metric != "static_effort_nm2"));
        assert!(tree.iter().any(|p| p.metric == "joint_limit_violation_rad"));
    }
}
