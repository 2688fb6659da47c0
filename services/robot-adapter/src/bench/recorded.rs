//! The goals the system really sends: every distinct valid goal of a recording (an MCAP file of a
//! live run, or one written by `tcc-solver goals` for a scenario), planned by a fresh adapter in the
//! world the recording showed when the goal arrived (the newest object poses and prediction
//! before it, the robot at rest), exactly as the daemon plans it.

use std::path::Path;

use anyhow::{Context, Result};
use assist_model::Pose;
use assist_msgs::{services, Payload, Prediction, SCHEMA_VERSION};
use assist_record::json::{intervention_goals_from, object_poses_from, prediction_from};
use assist_robot::driver::SimDriver;
use assist_robot::Planner;
use assist_wire::{check_goals, check_object_poses, check_prediction, same_target, CheckedGoal};
use assist_world::World;
use serde::Serialize;

use crate::adapter::Adapter;

/// One distinct goal of a recording and its plan.
#[derive(Debug, Clone, Serialize)]
pub struct RecordedGoal {
    /// The recording's file name.
    pub recording: String,
    /// The solver's goal id.
    pub id: u64,
    /// The object moved.
    pub object: String,
    /// The target, `t_table_object` position, m.
    pub target_m: [f64; 3],
    /// Plan time, ms.
    pub plan_ms: f64,
    /// A command started (false: rejected or already there, see `outcome`).
    pub planned: bool,
    /// The adapter's log line of the plan (the motion, or why not).
    pub outcome: String,
}

/// What the recording showed so far.
struct Seen {
    objects: Vec<Option<Pose>>,
    prediction: Option<Box<Prediction>>,
    /// Goals planned already: id and target.
    planned: Vec<(u64, Pose, bool)>,
}

/// Plans every distinct valid goal of the recording `path` (at most `max_goals`) in `world` with
/// `planner`.
pub fn plan_recorded(
    world: &World,
    planner: &Planner,
    path: &Path,
    max_goals: usize,
) -> Result<Vec<RecordedGoal>> {
    let names = world.object_names();
    let nq = world.subject.model.nq();
    let file = path
        .file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let mut seen = Seen {
        objects: vec![None; names.len()],
        prediction: None,
        planned: Vec::new(),
    };
    let mut out = Vec::new();
    for r in assist_record::read_messages(path)? {
        let what = || format!("{}: {} at {} ns", path.display(), r.topic, r.log_time_ns);
        match r.topic.as_str() {
            services::OBJECT_POSES => {
                let mut m = object_poses_from(&r.message).with_context(what)?;
                m.header_mut().schema_version = SCHEMA_VERSION;
                for (o, p) in check_object_poses(&m, &names)
                    .map_err(|e| anyhow::anyhow!("{}: {}", what(), e.message))?
                {
                    seen.objects[o] = Some(p);
                }
            }
            services::PREDICTION => {
                let mut m = prediction_from(&r.message).with_context(what)?;
                m.header.schema_version = SCHEMA_VERSION;
                check_prediction(&m, nq).map_err(|e| anyhow::anyhow!("{}: {}", what(), e.message))?;
                seen.prediction = Some(m);
            }
            services::INTERVENTION_GOALS => {
                let mut m = intervention_goals_from(&r.message).with_context(what)?;
                m.header.schema_version = SCHEMA_VERSION;
                let goals =
                    check_goals(&m, &names).map_err(|e| anyhow::anyhow!("{}: {}", what(), e.message))?;
                for g in goals.into_iter().filter(|g| g.valid) {
                    if out.len() < max_goals {
                        if let Some(p) = plan_new(world, planner, &mut seen, g, &names) {
                            out.push(RecordedGoal {
                                recording: file.clone(),
                                ..p
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Plans goal `g` unless a goal of the same id and target was planned already, or the recording has
/// shown no prediction yet.
fn plan_new(
    world: &World,
    planner: &Planner,
    seen: &mut Seen,
    g: CheckedGoal,
    names: &[String],
) -> Option<RecordedGoal> {
    let symmetric = planner.shapes[g.object].symmetric;
    if seen
        .planned
        .iter()
        .any(|(id, t, _)| *id == g.id && same_target(t, &g.target, symmetric))
    {
        return None;
    }
    let prediction = seen.prediction.as_ref()?;
    seen.planned.push((g.id, g.target, symmetric));
    let sim = SimDriver::new(planner.robot.clone(), names.len());
    let mut adapter = Adapter::new(planner.clone(), sim, names.to_vec(), world.subject.model.clone());
    for (o, p) in seen.objects.iter().enumerate() {
        if let Some(p) = p {
            adapter.observe_object(o, p);
        }
    }
    adapter.on_prediction(prediction);
    // The person as the solver last saw them (its keyframe 0 is the sensed posture).
    let nq = adapter.human_nq();
    adapter.on_posture(&prediction.keyframes[0].human_q[..nq], 0.0);
    let (id, object, target) = (g.id, names[g.object].clone(), g.target.translation.vector);
    let mut log = Vec::new();
    adapter.on_goals(vec![g], 0.0, &mut log);
    let ev = adapter.step(0.0);
    let status = adapter.status();
    Some(RecordedGoal {
        recording: String::new(),
        id,
        object,
        target_m: [target.x, target.y, target.z],
        plan_ms: status.plan_ms_max,
        planned: ev.started.is_some(),
        outcome: ev.log.into_iter().chain(log).collect::<Vec<_>>().join("; "),
    })
}
