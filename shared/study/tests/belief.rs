//! The branch belief's evaluation (issue 26) on the bundled trees: synthetic recordings through
//! the Kinect synthesizer and the retargeting identify the branch soon after the motion starts,
//! the hesitating person is followed back, and the prior's equal weights give the hedge back.

use std::path::PathBuf;

use assist_scenario::Scenario;
use assist_study::belief::{baselines, prior_sweep, run_prior, run_within, BeliefEvalConfig};

fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

#[test]
fn the_belief_finds_the_branch_within_half_a_second_and_follows_a_changed_mind() {
    let cal = calibration();
    let scn = Scenario::load_named(&cal, "tree_pour").unwrap();
    let config = BeliefEvalConfig::default();
    let base = baselines(&scn, &config).unwrap();
    let traces = run_within(&scn, &base, &config, &cal).unwrap();
    assert_eq!(traces.len(), 3);
    for t in &traces[..2] {
        let found = t.true_above_09_s.expect("the true branch found") - t.motion_start_s;
        assert!(
            found > 0.0 && found <= 0.5,
            "{}: {found} s after the motion began",
            t.label
        );
        assert_eq!(t.decided.map(|d| d.1), Some(t.truth), "{}", t.label);
        assert_eq!(t.changes.len(), 1, "{}: {:?}", t.label, t.changes);
    }
    let hesitating = &traces[2];
    // It first looks like the other branch, then the belief follows the person back.
    assert_eq!(hesitating.decided.map(|d| d.1), Some(1 - hesitating.truth));
    assert_eq!(hesitating.committed, Some(hesitating.truth));
    for t in &traces {
        assert_eq!(t.committed, Some(t.truth), "{}", t.label);
        let (h, d) = (base.hedged_cost[t.truth].c2, base.divergent_cost[t.truth].c2);
        assert!(d <= h + 1e-9, "{}: divergent {d} above hedged {h}", t.label);
        assert!(t.switch.is_some_and(|s| s.converged), "{}", t.label);
    }
}

#[test]
fn the_prior_starts_at_the_hedge_and_learns_the_preferred_branch() {
    let cal = calibration();
    let scn = Scenario::load_named(&cal, "tree_mug").unwrap();
    let config = BeliefEvalConfig {
        repetitions: 4,
        branch0_share: 1.0,
        ..Default::default()
    };
    let base = baselines(&scn, &config).unwrap();
    let reps = run_prior(&scn, &base, &config).unwrap();
    assert_eq!(reps[0].prior, vec![0.5, 0.5]);
    assert_eq!(
        reps[0].taken_with_prior().c2,
        base.hedged_cost[0].c2,
        "equal weights are the hedge"
    );
    let p: Vec<f64> = reps.iter().map(|r| r.prior[0]).collect();
    assert_eq!(p, vec![0.5, 2.0 / 3.0, 0.75, 0.8]);
    // Pruned to the likelier branch it is that branch's divergent optimum.
    assert_eq!(reps[1].if_pruned.c2, base.divergent_cost[0].c2);
    // A larger weight on the branch taken never costs it more: each weighted solve also starts
    // from the branches' divergent optima (without them the weight 0.75 cost the right branch
    // 2.054 against the hedge's 1.972).
    for w in reps.windows(2) {
        let (a, b) = (w[0].taken_with_prior().c2, w[1].taken_with_prior().c2);
        assert!(
            b <= a + 1e-9,
            "prior {:?}: c₂ {b} after {a} at {:?}",
            w[1].prior,
            w[0].prior
        );
    }
    assert!(reps[3].taken_with_prior().c2 < base.hedged_cost[0].c2);
    // The solution weighted by the true shares (1: always branch 0) closes at least what each
    // prior before did.
    let s = prior_sweep(&scn, &base, &config, &[1.0]).unwrap()[0];
    let gap = base.hedged_cost[0].c2 - base.divergent_cost[0].c2;
    for r in &reps {
        let closed = (base.hedged_cost[0].c2 - r.taken_with_prior().c2) / gap;
        assert!(
            s.true_shares >= closed - 1e-9,
            "{s:?} against {closed} at {:?}",
            r.prior
        );
    }
}

#[test]
fn the_prior_sweep_averages_the_person_s_branches() {
    let cal = calibration();
    let scn = Scenario::load_named(&cal, "tree_mug").unwrap();
    let config = BeliefEvalConfig {
        repetitions: 4,
        branch0_share: 0.7,
        seed: 5,
        ..Default::default()
    };
    let base = baselines(&scn, &config).unwrap();
    let reps = run_prior(&scn, &base, &config).unwrap();
    let s = prior_sweep(&scn, &base, &config, &[0.7]).unwrap()[0];
    // By hand: both branches of each repetition's solution, weighted 0.7 and 0.3.
    let (h, d) = (&base.hedged_cost, &base.divergent_cost);
    let share = [0.7, 0.3];
    let closed: f64 = reps
        .iter()
        .map(|r| {
            (0..2)
                .map(|b| share[b] * (h[b].c2 - r.with_prior[b].c2))
                .sum::<f64>()
        })
        .sum();
    let gap: f64 = (0..2).map(|b| share[b] * (h[b].c2 - d[b].c2)).sum::<f64>() * reps.len() as f64;
    assert!(
        (s.expected - closed / gap).abs() < 1e-12,
        "{s:?}: {}",
        closed / gap
    );
    let taken: f64 = reps.iter().map(|r| h[r.truth].c2 - r.taken_with_prior().c2).sum();
    let taken_gap: f64 = reps.iter().map(|r| h[r.truth].c2 - d[r.truth].c2).sum();
    assert!((s.realised - taken / taken_gap).abs() < 1e-12, "{s:?}");
    assert!(
        reps.iter().any(|r| r.truth == 1),
        "seed 5 draws the other branch too"
    );
}
