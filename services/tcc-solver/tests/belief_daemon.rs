//! The solver daemon follows the person's branch (issue 26): on `tree_pour` the glass goal waits
//! while the person rests, the belief decides the branch soon after a reach with the right hand
//! begins, the tree is pruned and the right pour's goal becomes valid; the decided branch is
//! counted in the subject's prior when the daemon stops. On `tree_mug` the mug goal is valid at
//! rest and withdrawn once the person reaches for the mug; a prior that prunes releases nothing,
//! and a habitual branch is still decided by the evidence. Each test in its own iceoryx2 domain
//! and state folder.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{
    query_status, Domain, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV, STATE_DIR_ENV,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{DaemonStatus, HumanPosture, InterventionGoals, ObjectPoses, Prediction};
use assist_scenario::{Method, MethodConfig, Scenario};
use assist_test_support::{object_poses_msg, posture_msg, terminate, Guarded, TestDomain};

fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

/// The sensors of the test: the scenario's objects and a posture per call, and the daemon's goals.
struct Sensors {
    objects: TopicPublisher<ObjectPoses>,
    human: TopicPublisher<HumanPosture>,
    goals: TopicSubscriber<InterventionGoals>,
    newest: Option<InterventionGoals>,
}

impl Sensors {
    fn new(node: &iceoryx2::prelude::Node<assist_ipc::Ipc>) -> Self {
        Self {
            objects: TopicPublisher::new(node, services::OBJECT_POSES).unwrap(),
            human: TopicPublisher::new(node, services::HUMAN_POSTURE).unwrap(),
            goals: TopicSubscriber::new(node, services::INTERVENTION_GOALS).unwrap(),
            newest: None,
        }
    }

    /// One frame: the objects, the posture `q`, the goals that came; ~30 Hz.
    fn frame(&mut self, scn: &Scenario, q: &[f64]) {
        self.objects
            .send(&object_poses_msg(&scn.world, self.objects.next_seq(), None))
            .unwrap();
        self.human.send(&posture_msg(q, self.human.next_seq())).unwrap();
        // Until the next frame is due, woken by each goal the solver publishes.
        let next_frame = Instant::now() + Duration::from_millis(33);
        let newest = &mut self.newest;
        loop {
            let left = next_frame.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            self.goals.wait_drain(left, |g| *newest = Some(*g)).unwrap();
        }
    }

    /// A reach from `rest` to `reach` over 1.5 s, then held, until the one goal left is valid
    /// (4 s at most), `each_frame` called after every frame: how long after the reach began.
    fn reach_until_valid(
        &mut self,
        scn: &Scenario,
        (rest, reach): (&[f64], &[f64]),
        mut each_frame: impl FnMut(),
    ) -> Option<Duration> {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(4) {
            let share = (t0.elapsed().as_secs_f64() / 1.5).min(1.0);
            self.frame(scn, &lerp(rest, reach, share));
            each_frame();
            if self.newest.is_some_and(|g| g.count == 1 && g.goals[0].valid == 1) {
                return Some(t0.elapsed());
            }
        }
        None
    }

    /// Frames with the posture `rest` until the first goal is valid (20 s at most): whether it
    /// became valid.
    fn rest_until_valid(&mut self, scn: &Scenario, rest: &[f64]) -> bool {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(20) {
            self.frame(scn, rest);
            if self.newest.is_some_and(|g| g.count > 0 && g.goals[0].valid == 1) {
                return true;
            }
        }
        false
    }

    /// Frames with the posture `q` for `secs` seconds.
    fn hold(&mut self, scn: &Scenario, q: &[f64], secs: u64) {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(secs) {
            self.frame(scn, q);
        }
    }
}

/// One test's daemon on its scenario, in its own iceoryx2 domain, with its state (and the
/// branch prior) in the test's folder.
struct Run {
    dom: TestDomain,
    daemon: Guarded,
    domain: Domain,
}

impl Run {
    /// Starts the daemon on `scenario`; `prior`, if given, is written first as the subject's
    /// prior file for it.
    fn start(name: &str, scenario: &str, prior: Option<&str>) -> Self {
        let dom = TestDomain::new(name);
        if let Some(text) = prior {
            let file = prior_file_of(&dom, scenario);
            std::fs::create_dir_all(file.parent().unwrap()).unwrap();
            std::fs::write(&file, text).unwrap();
        }
        let daemon = Guarded(
            Command::new(env!("CARGO_BIN_EXE_tcc-solver"))
                .arg("--calibration")
                .arg(calibration())
                .args(["run", "--scenario", scenario])
                .env(PREFIX_ENV, &dom.prefix)
                .env(ROOT_ENV, dom.root_str())
                .env(STATE_DIR_ENV, dom.root.join("state"))
                .spawn()
                .expect("start tcc-solver run"),
        );
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        Self { dom, daemon, domain }
    }

    /// The daemon's status, asked for until it answers (10 s at most).
    fn status(&self) -> DaemonStatus {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            let node = self.domain.node("belief-status").unwrap();
            if let Some(st) = query_status(&node, daemons::TCC_SOLVER, Duration::from_millis(500)).unwrap() {
                return st;
            }
        }
        panic!("the daemon does not answer its status");
    }

    /// Stops the daemon (it must exit cleanly) and checks nothing is left behind; returns the
    /// test's folder for the files the daemon wrote.
    fn stop(mut self) -> TestDomain {
        assert!(terminate(&mut self.daemon.0, Duration::from_secs(10)).success());
        assert!(self.dom.leftovers().is_empty());
        self.dom
    }
}

/// The subject's prior file for `tree_pour` in the test's state folder.
fn prior_file(dom: &TestDomain) -> PathBuf {
    prior_file_of(dom, "tree_pour")
}

/// The subject's (`wheelchair`) prior file for `scenario` in the test's state folder.
fn prior_file_of(dom: &TestDomain, scenario: &str) -> PathBuf {
    dom.root.join(format!("state/belief/wheelchair.{scenario}.toml"))
}

/// The hedged prediction's rest posture and branch `b`'s first keyframe posture.
fn rest_and_reach(scn: &Scenario, b: usize) -> (Vec<f64>, Vec<f64>) {
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let tree = scn
        .solve_method(&sensed, Method::Coupled, &MethodConfig::default())
        .unwrap();
    let root = scn.branching().unwrap().roots[b];
    (
        tree.solver.states()[0].human_q.clone(),
        tree.solver.states()[root].human_q.clone(),
    )
}

fn lerp(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
}

#[test]
fn the_glass_waits_for_the_hand_and_the_decided_branch_is_counted() {
    let scn = Scenario::load_named(&calibration(), "tree_pour").unwrap();
    let (rest, reach) = rest_and_reach(&scn, 0);
    let run = Run::start("belief_pour", "tree_pour", None);
    {
        let node = run.domain.node("belief-test").unwrap();
        let mut s = Sensors::new(&node);
        let predictions = TopicSubscriber::<Prediction>::new(&node, services::PREDICTION).unwrap();
        // At rest for 3 s: goals for both pours, none valid (the hand is not known).
        s.hold(&scn, &rest, 3);
        let g = s.newest.expect("goals while resting");
        assert_eq!(g.count, 2, "a glass goal per pour");
        assert!(
            g.goals[..2].iter().all(|g| g.valid == 0),
            "a goal valid before the hand is known"
        );
        let st = run.status();
        assert_eq!(
            (st.belief.n_branches, st.belief.onset, st.belief.decided),
            (2, 0, u32::MAX)
        );
        assert!((st.belief.belief[0] - 0.5).abs() < 1e-9);
        // The right hand reaches for the bottle over 1.5 s, then holds there; on the way the
        // solve is re-weighted (both branches kept, the weights in use moved) before the prune.
        let mut reweighted = false;
        let after = s
            .reach_until_valid(&scn, (&rest, &reach), || {
                let b = run.status().belief;
                reweighted |= b.pruned == 0 && (0.6..0.99).contains(&b.weights[0]);
            })
            .expect("no valid goal after the reach began");
        assert!(reweighted, "no re-weighting seen before the prune");
        let g = s.newest.unwrap();
        assert_eq!(g.goals[0].before_keyframe.as_str(), Some("pour_right"));
        let k = scn.graph.id("pour_right").unwrap() as u64;
        assert_eq!(
            g.goals[0].id & 0xffff,
            k,
            "the goal id counts the file's keyframes"
        );
        let st = run.status();
        eprintln!(
            "valid {:.2} s after the reach began; belief {:?}",
            after.as_secs_f64(),
            &st.belief.belief[..2]
        );
        assert_eq!((st.belief.decided, st.belief.pruned), (0, 1));
        assert!(st.belief.belief[0] > 0.9);
        // The prediction is the right branch alone, certain.
        let mut newest: Option<Box<Prediction>> = None;
        for _ in 0..60 {
            if newest.as_ref().is_some_and(|p| p.n_keyframes == 3) {
                break;
            }
            s.frame(&scn, &reach);
            predictions.drain(|p| newest = Some(Box::new(*p))).unwrap();
        }
        let p = newest.expect("no prediction after the decision");
        let weights: Vec<f64> = p.keyframes[..p.n_keyframes as usize]
            .iter()
            .map(|k| k.weight)
            .collect();
        assert_eq!(weights, [0.0, 1.0, 1.0]);
        assert_eq!(p.keyframes[2].name.as_str(), Some("pour_right"));
    }
    let dom = run.stop();
    let prior = std::fs::read_to_string(prior_file(&dom)).expect("the prior saved");
    assert!(prior.contains("taken = [1, 0]"), "{prior}");
}

#[test]
fn the_mug_is_not_moved_once_the_person_reaches_for_it() {
    let scn = Scenario::load_named(&calibration(), "tree_mug").unwrap();
    let (rest, reach) = rest_and_reach(&scn, 1);
    let run = Run::start("belief_mug", "tree_mug", None);
    {
        let node = run.domain.node("belief-test").unwrap();
        let mut s = Sensors::new(&node);
        // At rest: the hedged mug goal becomes valid (the robot acts before the person chooses).
        assert!(
            s.rest_until_valid(&scn, &rest),
            "no valid mug goal at rest within 20 s"
        );
        // The left hand starts towards the mug: from the onset on, no goal is valid.
        let t1 = Instant::now();
        while t1.elapsed() < Duration::from_secs(1) {
            s.frame(
                &scn,
                &lerp(&rest, &reach, (t1.elapsed().as_secs_f64() / 1.5).min(1.0)),
            );
        }
        let st = run.status();
        assert_eq!(st.belief.onset, 1, "no motion onset seen");
        let g = s.newest.unwrap();
        assert!(
            g.goals[..g.count as usize].iter().all(|g| g.valid == 0),
            "a mug goal stays valid while the person reaches for the mug"
        );
    }
    run.stop();
}

#[test]
fn a_prior_that_weights_the_branches_serves_the_mug_goal_with_its_weights() {
    let scn = Scenario::load_named(&calibration(), "tree_mug").unwrap();
    let (rest, _) = rest_and_reach(&scn, 0);
    let prior = "branches = [\"power_right\", \"power_left\"]\ntaken = [3, 0]\n";
    let run = Run::start("belief_weights", "tree_mug", Some(prior));
    {
        let node = run.domain.node("belief-test").unwrap();
        let mut s = Sensors::new(&node);
        // The prior's weights (4/5, 1/5) reach the solve (through the load's weighted start and
        // the first change) and the mug goal is served at rest; which start won is checked in
        // `shared/scenario/tests/branches.rs`, not here.
        assert!(
            s.rest_until_valid(&scn, &rest),
            "no valid mug goal at rest within 20 s"
        );
        let st = run.status();
        assert_eq!((st.belief.pruned, st.belief.onset), (0, 0));
        assert!(
            (st.belief.weights[0] - 0.8).abs() < 1e-9 && (st.belief.weights[1] - 0.2).abs() < 1e-9,
            "weights in use {:?}",
            &st.belief.weights[..2]
        );
        assert_eq!(st.errors, 0, "{}", assist_msgs::text_of(&st.last_error));
    }
    run.stop();
}

#[test]
fn a_corrupt_prior_is_reported_and_left_alone() {
    const CORRUPT: &str = "taken = \"three\"\n";
    let run = Run::start("belief_prior", "tree_pour", Some(CORRUPT));
    let st = run.status();
    let last = assist_msgs::text_of(&st.last_error);
    assert!(
        last.contains("branch prior") && last.contains("wheelchair.tree_pour.toml"),
        "{last}"
    );
    assert!(st.errors >= 1);
    assert_eq!(
        (st.belief.n_branches, st.belief.taken_before[0]),
        (2, 0),
        "the belief runs from no run"
    );
    let dom = run.stop();
    assert_eq!(
        std::fs::read_to_string(prior_file(&dom)).unwrap(),
        CORRUPT,
        "the file was touched"
    );
}

#[test]
fn a_prior_that_prunes_a_branch_releases_nothing_before_the_motion() {
    let scn = Scenario::load_named(&calibration(), "tree_pour").unwrap();
    let (rest, _) = rest_and_reach(&scn, 0);
    let biased = "branches = [\"pick_right\", \"pick_left\"]\ntaken = [9, 0]\n";
    let run = Run::start("belief_biased", "tree_pour", Some(biased));
    {
        let node = run.domain.node("belief-test").unwrap();
        let mut s = Sensors::new(&node);
        s.hold(&scn, &rest, 3);
        let st = run.status();
        // The prior (10/11 against 1/11, below prune_below) is applied: the left branch pruned.
        assert_eq!((st.belief.pruned, st.belief.decided, st.belief.onset), (1, 0, 0));
        assert_eq!(&st.belief.weights[..2], &[1.0, 0.0]);
        let g = s.newest.expect("goals");
        assert_eq!(g.count, 1);
        assert_eq!(g.goals[0].valid, 0, "the prior alone released the glass goal");
    }
    let dom = run.stop();
    let prior = std::fs::read_to_string(prior_file(&dom)).unwrap();
    assert!(
        prior.contains("taken = [9, 0]"),
        "a run without motion was counted: {prior}"
    );
}

#[test]
fn a_habitual_branch_is_still_decided_by_the_evidence() {
    let scn = Scenario::load_named(&calibration(), "tree_pour").unwrap();
    let (rest, reach) = rest_and_reach(&scn, 0);
    // Eleven runs of the right-hand branch before: the prior (12/13) prunes the left one.
    let habitual = "branches = [\"pick_right\", \"pick_left\"]\ntaken = [11, 0]\n";
    let run = Run::start("belief_habit", "tree_pour", Some(habitual));
    {
        let node = run.domain.node("belief-test").unwrap();
        let mut s = Sensors::new(&node);
        s.hold(&scn, &rest, 2);
        assert_eq!(s.newest.expect("goals").goals[0].valid, 0);
        let after = s
            .reach_until_valid(&scn, (&rest, &reach), || ())
            .expect("the evidence never decided the habitual branch");
        eprintln!("valid {:.2} s after the reach began", after.as_secs_f64());
        assert_eq!(
            s.newest.unwrap().goals[0].before_keyframe.as_str(),
            Some("pour_right")
        );
    }
    let dom = run.stop();
    let prior = std::fs::read_to_string(prior_file(&dom)).unwrap();
    assert!(prior.contains("taken = [12, 0]"), "{prior}");
}
