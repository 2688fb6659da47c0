//! The belief within a run: evidence from the sensed motion (the crate's documentation has the
//! model). [`BranchBelief`] is immutable (parameters, each branch's target positions),
//! [`BeliefData`] the state one run updates at the sensor rate without allocating.

use crate::params::BeliefParams;

/// The model: per branch, where its next keyframe puts the evidence frames (table frame, m).
#[derive(Debug, Clone)]
pub struct BranchBelief {
    params: BeliefParams,
    targets: Vec<Vec<f64>>,
}

/// One run's belief.
#[derive(Debug, Clone)]
pub struct BeliefData {
    log_prior: Vec<f64>,
    /// The evidence as the posterior uses it (clamped with the prior at `floor`).
    log_evidence: Vec<f64>,
    /// This run's evidence alone (clamped at `floor` relative to its own best), for
    /// [`Self::evidence_decides`]: a strong prior does not cap it.
    log_likelihood: Vec<f64>,
    /// The evidence of the current onset alone (reset when a motion begins), for
    /// [`Self::reach_excluded`].
    onset_likelihood: Vec<f64>,
    belief: Vec<f64>,
    smoothed: Vec<f64>,
    rest: Vec<f64>,
    /// Where the frames were when they last left a ball of half `onset_m` (the centre of the
    /// current still window).
    anchor: Vec<f64>,
    last_s: Option<f64>,
    onset_s: Option<f64>,
    /// Time the frames have stayed within half `onset_m` of `anchor`, s.
    still_s: f64,
}

impl BranchBelief {
    /// The model for branches whose next keyframes put the frames at `targets` (one vector of
    /// equal length per branch, ≥ 2 branches).
    pub fn new(params: BeliefParams, targets: Vec<Vec<f64>>) -> Result<Self, String> {
        params.check()?;
        if params.prune_below * targets.len() as f64 >= 1.0 {
            return Err(format!(
                "belief: prune_below = {} prunes every branch of {} at equal belief; it must be below {:.3}",
                params.prune_below,
                targets.len(),
                1.0 / targets.len() as f64
            ));
        }
        let n = targets.first().map_or(0, Vec::len);
        if targets.iter().flatten().any(|v| !v.is_finite()) {
            return Err("belief: a branch target that is not finite".into());
        }
        if targets.len() < 2 || n == 0 || targets.iter().any(|t| t.len() != n) {
            return Err(format!(
                "belief: {} branch targets of lengths {:?}; need ≥ 2 of one length",
                targets.len(),
                targets.iter().map(Vec::len).collect::<Vec<_>>()
            ));
        }
        Ok(Self { params, targets })
    }

    /// Branch `b`'s target replaced by `values` (the prediction moved); another length, or a
    /// value that is not finite, is refused.
    pub fn set_target(&mut self, b: usize, values: &[f64]) -> Result<(), String> {
        match self.targets.get_mut(b) {
            Some(t) if t.len() == values.len() && values.iter().all(|v| v.is_finite()) => {
                t.copy_from_slice(values);
                Ok(())
            }
            _ => Err(format!("belief: no target {b} of length {}", values.len())),
        }
    }

    /// Branches.
    pub fn branches(&self) -> usize {
        self.targets.len()
    }

    /// A run's state with the prior `prior` (one probability per branch, e.g.
    /// [`crate::BranchPrior::mean`]), before any observation.
    pub fn data(&self, prior: &[f64]) -> Result<BeliefData, String> {
        if prior.len() != self.branches() || prior.iter().any(|p| !(p.is_finite() && *p > 0.0)) {
            return Err(format!(
                "belief: prior {prior:?} for {} branches",
                self.branches()
            ));
        }
        let sum: f64 = prior.iter().sum();
        let n = self.targets[0].len();
        Ok(BeliefData {
            log_prior: prior.iter().map(|p| (p / sum).ln()).collect(),
            log_evidence: vec![0.0; self.branches()],
            log_likelihood: vec![0.0; self.branches()],
            onset_likelihood: vec![0.0; self.branches()],
            belief: prior.iter().map(|p| p / sum).collect(),
            smoothed: vec![0.0; n],
            rest: vec![0.0; n],
            anchor: vec![0.0; n],
            last_s: None,
            onset_s: None,
            still_s: 0.0,
        })
    }

    /// Takes the sensed positions `features` at time `t_s` (s, increasing) and returns the
    /// belief (one probability per branch). An observation out of order, at a time that is not a
    /// number, of another length or with a value that is not finite is ignored (the belief
    /// unchanged). Before the onset the rest position moves only to where the frames stay (within
    /// half `onset_m` for `rest_s`), so a reach faster than `onset_m / 2 / rest_s` (2 cm/s by
    /// default) is an onset however slow otherwise. The onset ends when the frames have stayed
    /// within half `onset_m` of the rest position for `rest_s` (a glitch, or a motion given up);
    /// the evidence stays. Frames that come to rest elsewhere (a reach completed, a posture
    /// shifted) keep the onset: the person may hold what they reached for. An observation whose
    /// likelihood is not finite (a position absurdly far) adds no evidence.
    pub fn observe<'d>(&self, data: &'d mut BeliefData, t_s: f64, features: &[f64]) -> &'d [f64] {
        let p = &self.params;
        let bad = !t_s.is_finite() || features.iter().any(|v| !v.is_finite());
        if bad || features.len() != data.smoothed.len() {
            return &data.belief;
        }
        let Some(last) = data.last_s else {
            data.smoothed.copy_from_slice(features);
            data.rest.copy_from_slice(features);
            data.anchor.copy_from_slice(features);
            data.last_s = Some(t_s);
            return &data.belief;
        };
        if t_s <= last {
            return &data.belief;
        }
        data.last_s = Some(t_s);
        let dt = (t_s - last).min(p.max_gap_s);
        let a = (dt / p.smoothing_s).min(1.0);
        data.smoothed
            .iter_mut()
            .zip(features)
            .for_each(|(s, f)| *s += a * (f - *s));
        if max_frame_distance(&data.smoothed, &data.anchor) < 0.5 * p.onset_m {
            data.still_s += dt;
        } else {
            data.anchor.copy_from_slice(&data.smoothed);
            data.still_s = 0.0;
        }
        let settled = data.still_s >= p.rest_s;
        let moved = max_frame_distance(&data.smoothed, &data.rest);
        if data.onset_s.is_some() && settled && moved < 0.5 * p.onset_m {
            data.onset_s = None;
        }
        if data.onset_s.is_none() {
            if moved > p.onset_m {
                data.onset_s = Some(t_s);
                data.onset_likelihood.fill(0.0);
            } else {
                if settled {
                    data.rest.copy_from_slice(&data.smoothed);
                }
                return &data.belief;
            }
        }
        let weight = dt / p.evidence_time_s;
        let ll = |target: &Vec<f64>| {
            weight * distance_to_segment_sq(&data.smoothed, &data.rest, target)
                / (2.0 * p.sigma_m * p.sigma_m)
        };
        if !self.targets.iter().all(|t| ll(t).is_finite()) {
            return &data.belief;
        }
        for (b, target) in self.targets.iter().enumerate() {
            let l = ll(target);
            data.log_evidence[b] -= l;
            data.log_likelihood[b] -= l;
            data.onset_likelihood[b] -= l;
        }
        normalise(data, p.floor.ln());
        &data.belief
    }
}

impl BeliefData {
    /// The current belief, one probability per branch.
    pub fn belief(&self) -> &[f64] {
        &self.belief
    }

    /// When the motion began (s), while it goes on.
    pub fn onset_s(&self) -> Option<f64> {
        self.onset_s
    }

    /// Branch `b`'s probability under this run's evidence alone (a uniform prior).
    pub fn evidence_probability(&self, b: usize) -> f64 {
        share(&self.log_likelihood, b)
    }

    /// Whether the evidence of the current motion alone (since its onset) puts branch `b` below
    /// `prune`: the person is not reaching for what `b` grasps first. False while no motion goes
    /// on, and false for a value that is not a number (fail closed).
    pub fn reach_excluded(&self, b: usize, prune: f64) -> bool {
        self.onset_s.is_some() && share(&self.onset_likelihood, b) < prune
    }

    /// The branch the evidence alone decides (every other below `prune` under a uniform prior),
    /// if any: a decision of the prior is no evidence of this run, and a prior however strong
    /// does not keep the evidence from deciding.
    pub fn evidence_decides(&self, prune: f64) -> Option<usize> {
        let mut decided = None;
        for b in 0..self.log_likelihood.len() {
            // A value that is not a number counts as not excluded (fail closed).
            let excluded = self.evidence_probability(b) < prune;
            if !excluded {
                if decided.is_some() {
                    return None;
                }
                decided = Some(b);
            }
        }
        decided
    }
}

/// Posterior ∝ prior × evidence, each branch at least `ln_floor` (log) below the best; the
/// evidence keeps the clamp.
fn normalise(data: &mut BeliefData, ln_floor: f64) {
    let best = data
        .log_prior
        .iter()
        .zip(&data.log_evidence)
        .map(|(p, e)| p + e)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for ((p, e), b) in data
        .log_prior
        .iter()
        .zip(&mut data.log_evidence)
        .zip(&mut data.belief)
    {
        let rel = (*p + *e - best).max(ln_floor);
        *e = rel - p;
        *b = rel.exp();
        sum += *b;
    }
    data.belief.iter_mut().for_each(|b| *b /= sum);
    floor_relative(&mut data.log_likelihood, ln_floor);
    floor_relative(&mut data.onset_likelihood, ln_floor);
}

/// `log` shifted so that its best is 0, each entry at least `ln_floor`.
fn floor_relative(log: &mut [f64], ln_floor: f64) {
    let best = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for l in log {
        *l = (*l - best).max(ln_floor);
    }
}

/// Entry `b`'s share of the probabilities whose logs are `log` (0 for no such entry).
fn share(log: &[f64], b: usize) -> f64 {
    let best = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = log.iter().map(|e| (e - best).exp()).sum();
    log.get(b).map_or(0.0, |e| (e - best).exp() / sum)
}

/// The largest distance between corresponding frames (x y z triples) of `a` and `b`, m.
fn max_frame_distance(a: &[f64], b: &[f64]) -> f64 {
    a.chunks_exact(3)
        .zip(b.chunks_exact(3))
        .map(|(x, y)| {
            x.iter()
                .zip(y)
                .map(|(u, v)| (u - v) * (u - v))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

/// Squared distance from `x` to the segment `from`–`to`, m².
fn distance_to_segment_sq(x: &[f64], from: &[f64], to: &[f64]) -> f64 {
    let (mut vd, mut dd) = (0.0, 0.0);
    for ((xi, fi), ti) in x.iter().zip(from).zip(to) {
        vd += (xi - fi) * (ti - fi);
        dd += (ti - fi) * (ti - fi);
    }
    let s = if dd > 0.0 { (vd / dd).clamp(0.0, 1.0) } else { 0.0 };
    x.iter()
        .zip(from)
        .zip(to)
        .map(|((xi, fi), ti)| {
            let e = xi - (fi + s * (ti - fi));
            e * e
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two branches: the right hand (first triple) moves 0.3 m forward, or the left one does.
    fn model() -> BranchBelief {
        let rest = [0.0, -0.2, 0.0, 0.0, 0.2, 0.0];
        let mut right = rest.to_vec();
        right[0] = 0.3;
        let mut left = rest.to_vec();
        left[3] = 0.3;
        BranchBelief::new(BeliefParams::default(), vec![right, left]).unwrap()
    }

    /// The hand `h` (0 right, 1 left) at fraction `s` of its way, plus `wobble` m sideways.
    fn at(h: usize, s: f64, wobble: f64) -> Vec<f64> {
        let mut f = vec![0.0, -0.2, 0.0, 0.0, 0.2, 0.0];
        f[3 * h] = 0.3 * s;
        f[3 * h + 1] += wobble;
        f
    }

    #[test]
    fn resting_gives_no_evidence_and_the_prior_stays() {
        let m = model();
        let mut d = m.data(&[0.7, 0.3]).unwrap();
        for i in 0..90 {
            let wobble = 0.01 * ((i as f64) * 1.3).sin();
            m.observe(&mut d, i as f64 / 30.0, &at(0, 0.0, wobble));
        }
        assert!(d.onset_s().is_none());
        assert!((d.belief()[0] - 0.7).abs() < 1e-12);
    }

    #[test]
    fn a_reach_identifies_its_branch_soon_after_onset() {
        let m = model();
        for truth in 0..2 {
            let mut d = m.data(&[0.5, 0.5]).unwrap();
            let mut decided = None;
            for i in 0..60 {
                let t = i as f64 / 30.0;
                // Rest for 0.5 s, then 1.5 s to the target.
                let s = ((t - 0.5) / 1.5).clamp(0.0, 1.0);
                let b = m.observe(&mut d, t, &at(truth, s, 0.0))[truth];
                if decided.is_none() && b > 0.9 {
                    decided = Some(t);
                }
            }
            let onset = d.onset_s().expect("an onset");
            let after = decided.expect("decided") - onset;
            assert!(
                (0.0..0.5).contains(&after),
                "branch {truth}: {after} s after onset"
            );
            assert!(d.belief()[truth] > 0.98);
        }
    }

    #[test]
    fn a_changed_mind_is_followed() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        let mut t = 0.0;
        let mut step = |h: usize, s: f64, d: &mut BeliefData| {
            t += 1.0 / 30.0;
            m.observe(d, t, &at(h, s, 0.0))[0]
        };
        step(0, 0.0, &mut d);
        // Half way with the right hand, back to rest, then all the way with the left.
        for i in 0..=20 {
            step(0, 0.5 * i as f64 / 20.0, &mut d);
        }
        assert!(d.belief()[0] > 0.9);
        for i in (0..=20).rev() {
            step(0, 0.5 * i as f64 / 20.0, &mut d);
        }
        for i in 0..=30 {
            step(1, i as f64 / 30.0, &mut d);
        }
        assert!(d.belief()[1] > 0.9, "{:?}", d.belief());
        // Never below the floor relative to the best.
        assert!(d.belief()[0] >= 0.0099);
    }

    #[test]
    fn a_glitch_ends_its_onset_and_the_evidence_alone_decides() {
        let m = model();
        let mut d = m.data(&[0.95, 0.05]).unwrap();
        m.observe(&mut d, 0.0, &at(0, 0.0, 0.0));
        assert_eq!(
            d.evidence_decides(0.1),
            None,
            "no evidence yet, whatever the prior"
        );
        // One frame 6 cm off, then rest again: the onset ends after rest_s.
        m.observe(&mut d, 0.2, &at(1, 0.2, 0.0));
        assert!(d.onset_s().is_some());
        for i in 2..12 {
            m.observe(&mut d, 0.2 * i as f64, &at(0, 0.0, 0.0));
        }
        assert!(d.onset_s().is_none(), "a glitch latched the onset");
        // A reach with the left hand: the evidence decides it, against the prior.
        for i in 0..15 {
            m.observe(&mut d, 3.0 + i as f64 / 30.0, &at(1, i as f64 / 15.0 * 0.6, 0.0));
        }
        assert_eq!(d.evidence_decides(0.1), Some(1));
    }

    #[test]
    fn a_slow_reach_is_an_onset() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        // 3 cm/s with the right hand (the rest position must not follow it).
        for i in 0..=300 {
            let t = i as f64 / 30.0;
            m.observe(&mut d, t, &at(0, (0.03 * t / 0.3).min(1.0), 0.0));
        }
        assert!(d.onset_s().is_some_and(|t| t < 2.0), "{:?}", d.onset_s());
        assert_eq!(d.evidence_decides(0.1), Some(0));
    }

    #[test]
    fn a_strong_prior_does_not_keep_the_evidence_from_deciding() {
        let m = model();
        // Eleven runs of the right-hand branch before (Dirichlet mean 12/13).
        for truth in 0..2 {
            let mut d = m.data(&[12.0, 1.0]).unwrap();
            for i in 0..60 {
                let t = i as f64 / 30.0;
                let s = ((t - 0.5) / 1.5).clamp(0.0, 1.0);
                m.observe(&mut d, t, &at(truth, s, 0.0));
            }
            assert_eq!(d.evidence_decides(0.1), Some(truth));
            assert!(d.evidence_probability(1 - truth) < 0.02);
            assert!(d.belief()[truth] > 0.9, "{:?}", d.belief());
        }
    }

    #[test]
    fn the_rest_moves_to_a_new_still_posture_and_a_held_reach_keeps_its_onset() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        // At rest for 1.5 s, then both hands 3 cm further left (under onset_m), held for 2 s:
        // the new rest is where they are.
        for i in 0..45 {
            m.observe(&mut d, i as f64 / 30.0, &at(0, 0.0, 0.0));
        }
        let mut shifted = at(0, 0.0, 0.0);
        shifted[1] += 0.03;
        shifted[4] += 0.03;
        for i in 45..105 {
            m.observe(&mut d, i as f64 / 30.0, &shifted);
        }
        assert!(d.onset_s().is_none());
        assert!(max_frame_distance(&d.rest, &shifted) < 1e-9, "{:?}", d.rest);
        // A reach to the target, then held there for 3 s: the onset stays.
        for i in 105..285 {
            let t = i as f64 / 30.0;
            let mut f = at(0, ((t - 3.5) / 1.0).clamp(0.0, 1.0), 0.0);
            f[1] += 0.03;
            f[4] += 0.03;
            m.observe(&mut d, t, &f);
        }
        assert!(
            d.onset_s().is_some(),
            "the onset ended while the hand holds the reach"
        );
    }

    #[test]
    fn hands_back_near_the_rest_end_the_onset_and_add_no_evidence() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        for i in 0..30 {
            m.observe(&mut d, i as f64 / 30.0, &at(0, 0.0, 0.0));
        }
        // Half way with the right hand, then back to 1 cm from the rest, towards branch 0.
        for i in 30..60 {
            let s = 0.5 * (i - 30) as f64 / 30.0;
            m.observe(&mut d, i as f64 / 30.0, &at(0, s, 0.0));
        }
        assert!(d.onset_s().is_some());
        for i in 60..90 {
            let s = 0.5 - (0.5 - 0.033) * (i - 60) as f64 / 30.0;
            m.observe(&mut d, i as f64 / 30.0, &at(0, s, 0.0));
        }
        for i in 90..150 {
            m.observe(&mut d, i as f64 / 30.0, &at(0, 0.033, 0.0));
        }
        assert!(d.onset_s().is_none(), "back near the rest, the onset goes on");
        let before = d.belief().to_vec();
        for i in 150..450 {
            m.observe(&mut d, i as f64 / 30.0, &at(0, 0.033, 0.0));
        }
        assert_eq!(d.belief(), &before[..], "evidence added at rest");
    }

    #[test]
    fn a_new_reach_protects_every_branch_until_its_own_evidence_excludes_one() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        let mut t = 0.0;
        let mut at_t = |f: Vec<f64>, d: &mut BeliefData| {
            t += 1.0 / 30.0;
            m.observe(d, t, &f);
        };
        for _ in 0..30 {
            at_t(at(0, 0.0, 0.0), &mut d);
        }
        // A whole reach with the right hand decides branch 0; back to rest, long enough to end it.
        for i in 0..=30 {
            at_t(at(0, i as f64 / 30.0, 0.0), &mut d);
        }
        assert_eq!(d.evidence_decides(0.1), Some(0));
        for i in (0..=30).rev() {
            at_t(at(0, i as f64 / 30.0, 0.0), &mut d);
        }
        for _ in 0..45 {
            at_t(at(0, 0.0, 0.0), &mut d);
        }
        assert!(d.onset_s().is_none());
        assert!(!d.reach_excluded(1, 0.1), "no motion, nothing excluded");
        // The left hand starts: from its onset on, branch 1 (the run's evidence still at the
        // floor for it) is not excluded.
        let mut first = None;
        for i in 0..=20 {
            at_t(at(1, 0.5 * i as f64 / 20.0, 0.0), &mut d);
            if d.onset_s().is_some() && first.is_none() {
                first = Some(i);
                assert!(
                    d.evidence_probability(1) < 0.1,
                    "the run's evidence moved already"
                );
                assert!(
                    !d.reach_excluded(1, 0.1),
                    "the new reach's branch excluded at its onset"
                );
            }
        }
        assert!(first.is_some());
        assert!(
            d.reach_excluded(0, 0.1),
            "the right hand's branch not excluded by the left reach"
        );
    }

    #[test]
    fn an_absurd_position_adds_no_evidence() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        m.observe(&mut d, 0.0, &at(0, 0.0, 0.0));
        let mut far = at(0, 0.0, 0.0);
        far[0] = 1e200;
        for i in 1..10 {
            m.observe(&mut d, 0.1 * i as f64, &far);
        }
        assert!(d.belief().iter().all(|b| b.is_finite()));
        assert!((d.evidence_probability(0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_observations_are_ignored_and_bad_models_refused() {
        let m = model();
        let mut d = m.data(&[0.5, 0.5]).unwrap();
        m.observe(&mut d, 0.0, &at(0, 0.0, 0.0));
        let before = d.clone();
        m.observe(&mut d, 0.1, &[f64::NAN; 6]);
        m.observe(&mut d, 0.1, &[0.0; 3]);
        m.observe(&mut d, -1.0, &at(0, 1.0, 0.0));
        m.observe(&mut d, f64::NAN, &at(0, 1.0, 0.0));
        assert_eq!(d.smoothed, before.smoothed);
        assert_eq!(d.last_s, before.last_s);
        assert!(m.data(&[0.5]).is_err());
        assert!(m.data(&[1.0, 0.0]).is_err());
        assert!(BranchBelief::new(BeliefParams::default(), vec![vec![0.0; 6]]).is_err());
        assert!(BranchBelief::new(BeliefParams::default(), vec![vec![f64::NAN; 6]; 2]).is_err());
        let mut m = m;
        assert!(m.set_target(0, &[f64::INFINITY; 6]).is_err());
        let bad = BeliefParams {
            sigma_m: 0.0,
            ..Default::default()
        };
        assert!(BranchBelief::new(bad, vec![vec![0.0; 6]; 2])
            .unwrap_err()
            .contains("sigma_m"));
        let prunes_all = BeliefParams {
            prune_below: 0.4,
            ..Default::default()
        };
        let three = BranchBelief::new(prunes_all, vec![vec![0.0; 6]; 3]);
        assert!(three.unwrap_err().contains("0.333"));
    }
}
