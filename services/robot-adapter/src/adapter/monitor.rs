//! Watching the person and the control loop: the latest sensed posture (no motion starts while the
//! person is unknown), the watchdog (a motion is aborted when a control cycle comes late or the
//! posture is older than the deadline), and speed and separation monitoring of the moving arm
//! against the sensed person at every control cycle ([`assist_robot::separation`]), with the arm's
//! speed measured: the fastest capsule end point's speed between cycles, over the speed scale it
//! moved at, is its speed at full scale (the configured `robot_speed_mps` bounds it until a motion
//! has been measured).
//!
//! Times are the adapter's clock (`now_s`, s since the daemon started); the posture's acquisition
//! time is converted to it by the caller.

use assist_model::{forward_kinematics_with_base, Data};
use assist_robot::collision::{arm_capsules, human_capsules, ARM_CAPSULES};
use assist_robot::driver::Driver;
use assist_robot::geometry::Capsule;
use assist_robot::separation::separation_m;
use assist_robot::Arm;
use nalgebra::Point3;

use super::Adapter;

/// The watchdog's default deadline, s.
pub const DEFAULT_DEADLINE_S: f64 = 0.2;
/// An arm held still for separation resumes once the separation exceeds `stop_m` by this, m
/// (about the synthetic recordings' 8 mm posture noise, with margin).
pub const RESUME_HYSTERESIS_M: f64 = 0.01;

/// The person as last sensed.
#[derive(Debug, Clone)]
pub(super) struct Person {
    /// Capsules of the posture, table frame.
    capsules: Vec<Capsule>,
    /// When the posture's frame was acquired, adapter clock, s.
    acquired_s: f64,
}

/// The monitor's state.
#[derive(Debug, Clone)]
pub(super) struct Monitor {
    pub(super) person: Option<Person>,
    /// Deadline of the control cycle and of the posture, s.
    pub(super) deadline_s: f64,
    /// The previous control cycle, s.
    last_cycle_s: Option<f64>,
    /// Since when the running motion is held still for separation, s.
    stopped_since_s: Option<f64>,
    /// Separation at the last cycle of a motion, m.
    pub(super) separation_m: Option<f64>,
    /// Smallest separation during motions, m.
    pub(super) separation_min_m: Option<f64>,
    pub(super) speed_scale: f64,
    /// The arm's speed at full scale now (measured), m/s.
    pub(super) full_speed_mps: Option<f64>,
    /// The capsules' end points at the previous cycle of the motion, and when.
    previous: Option<([Point3<f64>; 2 * ARM_CAPSULES], f64)>,
    pub(super) trips: u64,
    pub(super) stops: u64,
    robot_data: Data,
    person_data: Data,
}

impl Monitor {
    pub(super) fn new(robot_data: Data, person_data: Data) -> Self {
        Self {
            person: None,
            deadline_s: DEFAULT_DEADLINE_S,
            last_cycle_s: None,
            stopped_since_s: None,
            separation_m: None,
            separation_min_m: None,
            speed_scale: 1.0,
            full_speed_mps: None,
            previous: None,
            trips: 0,
            stops: 0,
            robot_data,
            person_data,
        }
    }
}

impl<D: Driver> Adapter<D> {
    /// Sets the watchdog's deadline for the control cycle and the person's posture, s.
    pub fn set_deadline(&mut self, deadline_s: f64) {
        self.monitor.deadline_s = deadline_s;
    }

    /// A sensed posture of the person (`q`, the human model's order, checked), acquired at
    /// `acquired_s` (adapter clock).
    pub fn on_posture(&mut self, q: &[f64], acquired_s: f64) {
        let mut capsules = self.monitor.person.take().map(|p| p.capsules).unwrap_or_default();
        capsules.clear();
        let cfg = &self.planner.config;
        human_capsules(
            &self.human,
            &mut self.monitor.person_data,
            q,
            |j| cfg.human_radius(j),
            &mut capsules,
        );
        self.monitor.person = Some(Person { capsules, acquired_s });
    }

    /// Why the person is unknown at `now_s` (no posture, one older than the deadline, no
    /// prediction), or `None` when known.
    pub fn person_unknown(&self, now_s: f64) -> Option<String> {
        let Some(p) = &self.monitor.person else {
            return Some("no posture of the person yet".into());
        };
        let age = now_s - p.acquired_s;
        if age > self.monitor.deadline_s {
            return Some(format!(
                "the person's posture is {:.0} ms old (deadline {:.0} ms)",
                age * 1e3,
                self.monitor.deadline_s * 1e3
            ));
        }
        if p.capsules.is_empty() {
            return Some("the person's posture has no segments".into());
        }
        self.prediction
            .is_none()
            .then(|| "no prediction of the person yet".into())
    }

    /// The watchdog's check of the control cycle at `now_s`, before the driver advances: the reason
    /// to abort the running motion, if any.
    pub(super) fn watchdog(&mut self, now_s: f64) -> Option<String> {
        let late = self.monitor.last_cycle_s.map(|t| now_s - t);
        self.monitor.last_cycle_s = Some(now_s);
        self.active?;
        if let Some(gap) = late.filter(|g| *g > self.monitor.deadline_s) {
            return Some(format!(
                "watchdog: the control cycle came {:.0} ms after the last (deadline {:.0} ms)",
                gap * 1e3,
                self.monitor.deadline_s * 1e3
            ));
        }
        match &self.monitor.person {
            Some(p) if now_s - p.acquired_s <= self.monitor.deadline_s => None,
            _ => Some(format!(
                "watchdog: {}",
                self.person_unknown(now_s).unwrap_or_default()
            )),
        }
    }

    /// Separation monitoring of the running motion of `arm` at `now_s`: sets the driver's speed
    /// scale; the reason to abort when the arm was held still for too long.
    pub(super) fn monitor_separation(&mut self, arm: Arm, now_s: f64) -> Option<String> {
        let person = self.monitor.person.as_ref()?;
        let robot = &self.planner.robot;
        let data = &mut self.monitor.robot_data;
        if forward_kinematics_with_base(
            &robot.model,
            data,
            &robot.t_table_robot,
            self.driver.joint_positions(),
        )
        .is_err()
        {
            self.driver.set_speed_scale(0.0);
            return Some("separation: the arm's kinematics failed".into());
        }
        let capsules = arm_capsules(robot, data, arm, &self.planner.config);
        let d = separation_m(&capsules, &person.capsules);
        // The arm's full speed from its setpoints: they follow the speed scale at once, a real
        // arm's measurement only after the controller's lag (the simulator: the same).
        let (measured, commanded) = (self.driver.joint_positions(), self.driver.commanded_positions());
        // The speed the setpoints moved at since the last cycle (a driver may apply a scale
        // change later than it was asked for).
        let applied_scale = self.driver.applied_speed_scale();
        let setpoint_capsules = if commanded == measured {
            capsules
        } else if forward_kinematics_with_base(&robot.model, data, &robot.t_table_robot, commanded).is_ok() {
            arm_capsules(robot, data, arm, &self.planner.config)
        } else {
            capsules
        };
        let age = now_s - person.acquired_s;
        let sep = &self.planner.config.separation;
        let m = &mut self.monitor;
        let full_speed = m
            .measure_speed(&setpoint_capsules, now_s, applied_scale)
            .unwrap_or(sep.robot_speed_mps);
        let mut scale = sep.speed_scale(d, age, full_speed);
        // Held still, the arm resumes only beyond a hysteresis band (a noisy posture near the stop
        // distance would start and stop it at every cycle).
        if m.stopped_since_s.is_some() && d <= sep.stop_m + RESUME_HYSTERESIS_M {
            scale = 0.0;
        }
        self.driver.set_speed_scale(scale);
        m.speed_scale = scale;
        m.separation_m = Some(d);
        m.separation_min_m = Some(m.separation_min_m.map_or(d, |x| x.min(d)));
        if scale > 0.0 {
            m.stopped_since_s = None;
            return None;
        }
        let since = *m.stopped_since_s.get_or_insert_with(|| {
            m.stops += 1;
            now_s
        });
        (now_s - since > sep.abort_after_s).then(|| {
            format!(
                "separation: held still for {:.1} s, the person {d:.3} m from the arm (protective distance {:.3} m)",
                now_s - since,
                sep.protective_distance_m(0.0, age)
            )
        })
    }

    /// The monitor after a motion ended: full speed for the next one, no separation reported.
    pub(super) fn motion_ended(&mut self) {
        self.driver.set_speed_scale(1.0);
        let m = &mut self.monitor;
        m.speed_scale = 1.0;
        m.separation_m = None;
        m.stopped_since_s = None;
        m.previous = None;
        m.full_speed_mps = None;
    }
}

impl Monitor {
    /// The arm's speed at full scale from its capsules' end points now (at `now_s`) and at the
    /// previous cycle, m/s: increases are taken at once, decreases decay by 20 % a cycle (a
    /// plan slows and speeds up again). `None` until measured.
    fn measure_speed(
        &mut self,
        capsules: &[Capsule; ARM_CAPSULES],
        now_s: f64,
        applied_scale: f64,
    ) -> Option<f64> {
        let points: [Point3<f64>; 2 * ARM_CAPSULES] = std::array::from_fn(|k| {
            if k % 2 == 0 {
                capsules[k / 2].a
            } else {
                capsules[k / 2].b
            }
        });
        if let Some((before, then)) = self.previous {
            let dt = now_s - then;
            // Held still (or nearly): the motion tells nothing about its full speed.
            if dt > 0.0 && applied_scale > 0.05 {
                let moved = points
                    .iter()
                    .zip(&before)
                    .map(|(p, q)| (p - q).norm())
                    .fold(0.0, f64::max);
                let v = moved / dt / applied_scale;
                self.full_speed_mps = Some(self.full_speed_mps.map_or(v, |old| v.max(0.8 * old)));
            }
        }
        self.previous = Some((points, now_s));
        self.full_speed_mps
    }
}
