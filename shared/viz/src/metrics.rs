//! The numbers a viewer plots beside the 3-D scene (JSON topics):
//! - `/view/ergonomics`, per drawn prediction: the REBA score of each predicted keyframe (the
//!   study's scoring: the scenario's seat, the cane arm supported), their maximum and mean, the
//!   prediction's c₂ and its largest constraint error ratio;
//! - `/view/latency`, per goals message: the age of the measurements it used when it arrived
//!   (camera frame → goal, Kinect frame → goal), ms.

use anyhow::Result;
use assist_ergonomics::reba::RebaConfig;
use assist_ergonomics::reba_angles::reba_score;
use assist_model::{center_of_mass, forward_kinematics, update_frame_placements};
use assist_msgs::{InterventionGoals, Prediction};
use serde_json::{json, Value};

use crate::scene::{SceneData, SceneModel};

/// JSON schema of `/view/ergonomics`.
pub const ERGONOMICS_SCHEMA: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"assist.view.Ergonomics","type":"object","required":["stamp_ns","keyframes","reba","reba_max","reba_mean","c2","max_error_ratio"],"properties":{"stamp_ns":{"type":"integer","description":"the prediction's stamp, ns since the Unix epoch"},"keyframes":{"type":"array","items":{"type":"string"},"description":"keyframe names"},"reba":{"type":"array","items":{"type":"integer"},"description":"REBA score (1-15) of each keyframe"},"reba_max":{"type":"integer","description":"largest REBA score over the keyframes"},"reba_mean":{"type":"number","description":"mean REBA score over the keyframes"},"c2":{"type":["number","null"],"description":"the prediction's weighted ergonomic cost c2 (dimensionless)"},"max_error_ratio":{"type":["number","null"],"description":"largest constraint error relative to its tolerance (<= 1: met)"}}}"#;

/// JSON schema of `/view/latency`.
pub const LATENCY_SCHEMA: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"assist.view.Latency","type":"object","required":["objects_age_ms","posture_age_ms"],"properties":{"objects_age_ms":{"type":["number","null"],"description":"age of the camera frame the goals used when they arrived, ms"},"posture_age_ms":{"type":["number","null"],"description":"age of the Kinect frame the goals used when they arrived, ms"}}}"#;

/// The ergonomics of a (checked) prediction.
pub fn ergonomics(model: &SceneModel, data: &mut SceneData, msg: &Prediction) -> Result<Value> {
    let human = &model.human;
    let mut names = Vec::new();
    let mut scores = Vec::new();
    for kf in &msg.keyframes[..msg.n_keyframes as usize] {
        forward_kinematics(human, &mut data.human, &kf.human_q[..human.nq()])?;
        update_frame_placements(human, &mut data.human);
        center_of_mass(human, &mut data.human);
        let r = reba_score(human, &data.human, &model.posture, &RebaConfig::default())?;
        names.push(kf.name.as_str().unwrap_or("?").to_owned());
        scores.push(r.reba);
    }
    let max = scores.iter().copied().max().unwrap_or(0);
    let mean = scores.iter().map(|&s| f64::from(s)).sum::<f64>() / scores.len().max(1) as f64;
    Ok(json!({
        "stamp_ns": msg.header.stamp_ns,
        "keyframes": names,
        "reba": scores,
        "reba_max": max,
        "reba_mean": mean,
        "c2": msg.c2,
        "max_error_ratio": msg.max_error_ratio,
    }))
}

/// The age of a goals message's inputs at `log_ns`.
pub fn latency(msg: &InterventionGoals, log_ns: u64) -> Value {
    let age = |stamp: u64| (stamp > 0).then(|| log_ns.saturating_sub(stamp) as f64 * 1e-6);
    json!({
        "objects_age_ms": age(msg.inputs.objects_stamp_ns),
        "posture_age_ms": age(msg.inputs.posture_stamp_ns),
    })
}
