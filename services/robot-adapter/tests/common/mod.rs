// Each test binary uses a part of the fixture.
#![allow(dead_code)]

//! The adapter's test fixture: the linear pour's cell with the simulated robot, the person
//! standing at the cell's nominal base (sensed at every step unless `posture` is `None`), and a
//! prediction of them.

use std::path::PathBuf;

use assist_model::Pose;
use assist_msgs::Prediction;
use assist_robot::driver::SimDriver;
use assist_robot::{Planner, PlannerConfig};
use assist_wire::{check_goals, check_prediction};
use assist_world::World;
use nalgebra::{Rotation3, Translation3, Vector3};
use robot_adapter::adapter::Adapter;

pub struct Fixture {
    pub adapter: Adapter<SimDriver>,
    pub prediction: Box<Prediction>,
    /// The person's sensed posture, sent at every step (none: the person is not sensed).
    pub posture: Option<Vec<f64>>,
    pub glass: usize,
    pub world: World,
    pub now_s: f64,
    pub log: Vec<String>,
}

pub fn fixture() -> Fixture {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let world = World::load_named(&cal, "linear_pour").unwrap();
    let cfg = PlannerConfig::from_file(cal.join("robot/adapter.toml")).unwrap();
    let planner = Planner::from_world(&world, cfg).unwrap();
    let sim = SimDriver::new(planner.robot.clone(), world.objects.len());
    let mut adapter = Adapter::new(planner, sim, world.object_names(), world.subject.model.clone());
    for (o, p) in world.object_poses().iter().enumerate() {
        adapter.observe_object(o, p);
    }
    // The person standing at the cell's nominal base.
    let standing = world.placed_posture(&world.t_table_pelvis, false).unwrap();
    let prediction =
        assist_test_support::posture_prediction(&assist_test_support::linear_pour_keyframes(), &standing);
    let glass = world.object_index("glass").unwrap();
    Fixture {
        adapter,
        posture: Some(standing[..world.subject.model.nq()].to_vec()),
        prediction,
        glass,
        world,
        now_s: 0.0,
        log: Vec::new(),
    }
}

pub fn pose(x: f64, y: f64, yaw_deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians()),
    )
}

impl Fixture {
    pub fn goals(&mut self, id: u64, target: &Pose, valid: bool) {
        let g = assist_test_support::glass_goal_msg(id, target, valid, id);
        check_prediction(&self.prediction, self.adapter.human_nq()).unwrap();
        self.adapter.on_prediction(&self.prediction);
        let goals = check_goals(&g, self.adapter.names()).unwrap();
        self.adapter.on_goals(goals, self.now_s, &mut self.log);
    }

    /// Steps 10 ms at a time for `seconds`, re-sending goal `resend` (the solver keeps publishing).
    pub fn run(&mut self, seconds: f64, resend: Option<(u64, Pose)>) {
        let end = self.now_s + seconds;
        while self.now_s < end {
            self.now_s += 0.01;
            if let Some((id, t)) = resend {
                self.goals(id, &t, true);
            }
            self.sense();
            let ev = self.adapter.step(self.now_s);
            self.log.extend(ev.log);
        }
    }

    /// The person sensed now (if sensed at all).
    pub fn sense(&mut self) {
        if let Some(q) = &self.posture {
            self.adapter.on_posture(q, self.now_s);
        }
    }

    pub fn glass_pose(&self) -> Option<Pose> {
        self.adapter
            .moved_objects()
            .into_iter()
            .find(|(o, _)| *o == self.glass)
            .map(|m| m.1)
    }
}
