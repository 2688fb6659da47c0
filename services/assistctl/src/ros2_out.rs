//! `assistctl ros2-out`: HumanPosture, InterventionGoals and Prediction of the domain, out to ROS 2
//! ([`assist_ros2::outputs`]). One listener per topic (`topics::listen`, each on its own WaitSet),
//! their messages handed to the thread that owns the ROS 2 node.

use std::path::Path;
use std::sync::mpsc;

use anyhow::{Context, Result};
use assist_ipc::Domain;
use assist_msgs::services::{HUMAN_POSTURE, INTERVENTION_GOALS, PREDICTION};
use assist_ros2::outputs::{Outputs, OutputsConfig, PoseXyzw};
use serde_json::Value;

use crate::topics::{self, Listen};
use crate::view::SceneSource;

/// What was published, per topic.
#[derive(Debug, Default)]
pub struct Published {
    /// JointState, PoseArray, MarkerArray messages.
    pub counts: [u64; 3],
    /// Messages that could not be converted or sent (the first reason kept).
    pub failed: u64,
    /// The first failure.
    pub first_failure: Option<String>,
}

fn pose_of(v: &Value) -> Option<PoseXyzw> {
    let f = |key: &str, n: usize| -> Option<Vec<f64>> {
        let a: Vec<f64> = v.get(key)?.as_array()?.iter().filter_map(Value::as_f64).collect();
        (a.len() == n).then_some(a)
    };
    let (p, q) = (f("position_m", 3)?, f("quaternion_xyzw", 4)?);
    Some(([p[0], p[1], p[2]], [q[0], q[1], q[2], q[3]]))
}

fn stamp(v: &Value) -> u64 {
    v["header"]["stamp_ns"].as_u64().unwrap_or(0)
}

/// Converts message `v` of `topic` and publishes it.
fn forward(out: &Outputs, names: &[String], topic: &str, v: &Value) -> Result<usize> {
    match topic {
        HUMAN_POSTURE => {
            let q: Vec<f64> = v["q"]
                .as_array()
                .context("no q")?
                .iter()
                .filter_map(Value::as_f64)
                .collect();
            out.posture(names, &q, stamp(v)).map(|()| 0)
        }
        INTERVENTION_GOALS => {
            let valid = v["goals"]
                .as_array()
                .context("no goals")?
                .iter()
                .filter(|g| g["valid"] == true);
            let targets: Vec<PoseXyzw> = valid.filter_map(|g| pose_of(&g["target"])).collect();
            out.goals(&targets, stamp(v)).map(|()| 1)
        }
        _ => {
            let keyframes: Vec<(String, Vec<PoseXyzw>)> = v["keyframes"]
                .as_array()
                .context("no keyframes")?
                .iter()
                .map(|k| {
                    let objects = k["objects"]
                        .as_array()
                        .map_or(Vec::new(), |a| a.iter().filter_map(pose_of).collect());
                    (k["name"].as_str().unwrap_or("?").to_owned(), objects)
                })
                .collect();
            out.prediction(&keyframes, stamp(v)).map(|()| 2)
        }
    }
}

/// Forwards until `seconds` are over (or SIGINT/SIGTERM ends the listeners), as configured in
/// `config`; the person's joint names are the human model's of `scene`.
pub fn run(scene: &SceneSource, config: &Path, seconds: Option<f64>) -> Result<Published> {
    let model = scene.load()?;
    let names: Vec<String> = model.human.joints.iter().map(|j| j.name.clone()).collect();
    let out = Outputs::open(&OutputsConfig::from_file(config)?)?;
    let (tx, rx) = mpsc::channel::<(&'static str, Value)>();
    let mut listeners = Vec::new();
    for topic in [HUMAN_POSTURE, INTERVENTION_GOALS, PREDICTION] {
        let tx = tx.clone();
        listeners.push(std::thread::spawn(move || -> Result<()> {
            let domain = Domain::from_env()?;
            topics::listen(&domain, topic, Listen { seconds, count: None }, &mut |_, v| {
                let _ = tx.send((topic, v));
            })
        }));
    }
    drop(tx);
    let mut published = Published::default();
    for (topic, v) in rx {
        match forward(&out, &names, topic, &v) {
            Ok(k) => published.counts[k] += 1,
            Err(e) => {
                published.failed += 1;
                published
                    .first_failure
                    .get_or_insert_with(|| format!("{topic}: {e:#}"));
            }
        }
    }
    for l in listeners {
        l.join().map_err(|_| anyhow::anyhow!("a listener panicked"))??;
    }
    Ok(published)
}
