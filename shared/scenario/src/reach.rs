//! The rows of a robot intervention: the arm reaches the object's new pose.

use assist_model::human::profile::Hand;
use assist_tcc::graph::KeyframeId;
use assist_tcc::site::Site;
use nalgebra::Vector3;

use crate::error::ScenarioError;
use crate::tasks::{cosine, position, Out, Sites, Task, COSINE_TOLERANCE, LENGTH_TOLERANCE_M, XYZ};

/// Rows of a robot intervention at keyframe `kf`: the arm's TCP at the object's grasp frame, with a
/// horizontal approach and closing direction (a side grasp).
pub fn robot_reach(
    sites: &Sites,
    kf: KeyframeId,
    kf_name: &str,
    object: usize,
    arm: Hand,
) -> Result<Vec<Task>, ScenarioError> {
    let ctx = format!(
        "intervention on \"{}\" before \"{kf_name}\"",
        sites.world.objects[object].name
    );
    let mut out = Out {
        kf,
        task: "robot_reach",
        name: kf_name,
        tasks: Vec::new(),
    };
    let tcp = sites.robot_tcp(arm, &ctx)?;
    let target = sites
        .object_frame(object, "grasp", &ctx)
        .or_else(|_| sites.object_frame(object, "power_grasp", &ctx))?;
    let (w, ez, ey) = (Site::World, Vector3::z(), Vector3::y());
    let s10 = 10f64.to_radians().sin();
    let name = &sites.world.objects[object].name;
    out.push(
        &format!("robot_reach_{name}"),
        position(tcp, target, w, XYZ),
        vec![0.0; 3],
        vec![0.0; 3],
        LENGTH_TOLERANCE_M,
        vec![object],
    )?;
    out.push(
        &format!("robot_approach_level_{name}"),
        cosine(tcp, ez, w, ez),
        vec![-s10],
        vec![s10],
        COSINE_TOLERANCE,
        vec![],
    )?;
    out.push(
        &format!("robot_fingers_level_{name}"),
        cosine(tcp, ey, w, ez),
        vec![-s10],
        vec![s10],
        COSINE_TOLERANCE,
        vec![],
    )?;
    Ok(out.tasks)
}
