//! The solver daemon and a robot that rejects every target (the test plays the robot adapter on
//! RobotState): each converged target the robot lists as rejected stops being valid, the solver
//! solves again from its next start and publishes a different target, and once every start's
//! target has been rejected it publishes no valid goal and reports why (tree mug: its starts are
//! the mug's headings).

use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    text_of, Header, HumanPosture, InterventionGoal, InterventionGoals, ObjectPoses, Payload, RejectedGoal,
    RobotState,
};
use assist_scenario::{MethodConfig, Scenario};
use assist_test_support::{object_poses_msg, posture_msg, terminate, workspace_binary, Guarded, TestDomain};
use assist_wire::{pose_of, same_target};

/// The daemon's starts: the study's multistart headings.
const STARTS: usize = MethodConfig::DEFAULT_STARTS;

#[test]
fn each_rejected_target_sends_the_solver_to_its_next_start() {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let calibration = repo.join("calibration");
    let dom = TestDomain::new("rejx");
    let scn = Scenario::load_named(&calibration, "tree_mug").unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let mut solver = Guarded(
        Command::new(workspace_binary("tcc-solver"))
            .arg("--calibration")
            .arg(&calibration)
            .args(["run", "--scenario", "tree_mug"])
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .spawn()
            .unwrap(),
    );
    {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("rejecting-robot").unwrap();
        let objects = TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES).unwrap();
        let human = TopicPublisher::<HumanPosture>::new(&node, services::HUMAN_POSTURE).unwrap();
        let robot = TopicPublisher::<RobotState>::new(&node, services::ROBOT_STATE).unwrap();
        let goals = TopicSubscriber::<InterventionGoals>::new(&node, services::INTERVENTION_GOALS).unwrap();
        // Every valid target seen, each rejected from then on, and the round it was first sent in.
        let mut rejected: Vec<RejectedGoal> = Vec::new();
        let mut rejected_in: Vec<u32> = Vec::new();
        let start = Instant::now();
        let mut round = 0u32;
        let status = loop {
            round += 1;
            let msg = object_poses_msg(&scn.world, objects.next_seq(), None);
            objects.send(&msg).unwrap();
            let msg = posture_msg(&sensed.human_q, human.next_seq());
            human.send(&msg).unwrap();
            let valid = drain_valid_goals(&goals);
            reject_new_targets(&scn, valid, round, &mut rejected, &mut rejected_in);
            send_rejections(&robot, &rejected);
            let s = query_status(&node, daemons::TCC_SOLVER, Duration::from_millis(200)).unwrap();
            if let Some(s) = s.filter(|s| text_of(&s.last_error).contains("every start")) {
                break s;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the solver did not use up its starts: {} targets rejected, last error {:?}",
                rejected.len(),
                s.map(|s| text_of(&s.last_error))
            );
            std::thread::sleep(Duration::from_millis(50));
        };
        eprintln!("{}", text_of(&status.last_error));
        assert_eq!(status.start as usize, STARTS - 1, "the last start");
        assert_eq!(
            status.goals_valid, 0,
            "no valid goal once every start's target is rejected"
        );
        assert_eq!(status.degraded, 1);
        // Different starts found different targets (the mug's heading makes the cost multi-modal).
        let targets = rejected.iter().filter(|r| r.id == rejected[0].id).count();
        assert!(
            targets >= 2,
            "{targets} distinct targets of goal {}",
            rejected[0].id
        );
    }
    let exit = terminate(&mut solver.0, Duration::from_secs(10));
    assert!(exit.success(), "exit {exit}");
    dom.assert_no_leftovers();
}

/// Every valid goal on `goals` since the last drain, in order.
fn drain_valid_goals(goals: &TopicSubscriber<InterventionGoals>) -> Vec<InterventionGoal> {
    let mut valid = Vec::new();
    goals
        .drain(|g| {
            valid.extend(
                g.goals[..g.count as usize]
                    .iter()
                    .filter(|g| g.valid == 1)
                    .copied(),
            )
        })
        .unwrap();
    valid
}

/// Adds each goal of `valid` whose target is new to `rejected`, with `round` (the current round)
/// in `rejected_in`; a goal at an already rejected target may only come within 2 rounds of its
/// rejection, and there are no more targets than the starts times the scenario's interventions.
fn reject_new_targets(
    scn: &Scenario,
    valid: Vec<InterventionGoal>,
    round: u32,
    rejected: &mut Vec<RejectedGoal>,
    rejected_in: &mut Vec<u32>,
) {
    for g in valid {
        let target = pose_of(&g.target).unwrap();
        let known = rejected.iter().position(|r| {
            r.id == g.id && same_target(&pose_of(&r.target).unwrap(), &target, r.heading_free != 0)
        });
        // A target stays valid only until the solver has read its rejection: goals drained
        // in the round after the rejection was sent may predate it (rounds are ≥ 50 ms, the
        // solver reads a RobotState at its next iteration), later ones may not.
        if let Some(i) = known {
            assert!(
                round <= rejected_in[i] + 2,
                "goal {} still valid at the rejected target {:?}, {} rounds after its rejection",
                g.id,
                g.target.position_m,
                round - rejected_in[i]
            );
            continue;
        }
        assert!(
            rejected.len() < STARTS * scn.interventions.len(),
            "more targets than starts × goals"
        );
        eprintln!("goal {}: target {:?}, rejected", g.id, g.target.position_m);
        rejected.push(RejectedGoal {
            id: g.id,
            target: g.target,
            ..RejectedGoal::default()
        });
        rejected_in.push(round);
    }
}

/// Publishes a RobotState on `robot` that lists `rejected` as the rejected goals.
fn send_rejections(robot: &TopicPublisher<RobotState>, rejected: &[RejectedGoal]) {
    let mut st = RobotState::zeroed();
    st.header = Header::new(robot.next_seq(), assist_ipc::now_ns());
    st.rejected_goals[..rejected.len()].copy_from_slice(rejected);
    st.n_rejected_goals = rejected.len() as u32;
    robot.send(&st).unwrap();
}
