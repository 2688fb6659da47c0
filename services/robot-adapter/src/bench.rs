//! `robot-adapter bench`: plan time per goal on random reachable goals of the scenario's first
//! intervened object, and the IK time per solve in the same run (its unit of work).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_robot::ik::{solve_ik, IkData};
use assist_robot::sampling::sample_goals;
use assist_robot::{Goal, MotionKind, Planner, PlannerConfig, PlannerData, PlanningScene};
use assist_stats::quantile_of;
use assist_world::World;
use serde::Serialize;

#[derive(Serialize)]
struct Report {
    scenario: String,
    object: String,
    goals: usize,
    planned: usize,
    pushes: usize,
    plan_ms_median: f64,
    plan_ms_p95: f64,
    plan_ms_max: f64,
    plan_ms_median_per_repeat: Vec<f64>,
    push_ms_median: f64,
    /// Median push plan time of each repeat (its own seed of goals), ms.
    push_ms_median_per_repeat: Vec<f64>,
    pick_and_place_ms_median: f64,
    /// Median pick-and-place plan time of each repeat, ms.
    pick_and_place_ms_median_per_repeat: Vec<f64>,
    candidates_median: usize,
    motion_s_median: f64,
    ik_us_median: f64,
    plan_in_ik_solves: f64,
    target_ms: f64,
}

/// Runs the bench and writes the reports.
pub fn run(
    calibration: &Path,
    scenario: &Path,
    config: &Path,
    object_name: &str,
    out: &Path,
    n: usize,
    repeats: usize,
) -> Result<()> {
    let world = World::load(scenario, calibration)?;
    let planner = Planner::from_world(&world, PlannerConfig::from_file(config)?)?;
    let object = world
        .object_index(object_name)
        .with_context(|| format!("{}: no object \"{object_name}\"", world.source_name))?;
    let others: Vec<_> = (0..world.objects.len())
        .filter(|&o| o != object)
        .map(|o| world.objects[o].t_table_object)
        .collect();
    // The person standing at the cell's nominal base (the subject's neutral posture).
    let person_q = world.placed_posture(&world.t_table_pelvis, false)?;
    let model = &world.subject.model;
    let mut person = Vec::new();
    assist_robot::collision::human_capsules(
        model,
        &mut assist_model::Data::new(model),
        &person_q,
        |j| planner.config.human_radius(j),
        &mut person,
    );
    let mut ws = PlannerData::new(&planner);
    let (mut all, mut push_ms, mut pick_ms, mut cands, mut motion_s) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut per_repeat, mut push_per_repeat, mut pick_per_repeat) = (Vec::new(), Vec::new(), Vec::new());
    let mut ik_targets = Vec::new();
    for r in 0..repeats {
        let mut this = Vec::new();
        let (pushes_before, picks_before) = (push_ms.len(), pick_ms.len());
        for g in sample_goals(&planner, object, &others, n, 100 + r as u64) {
            let mut objects = world.object_poses();
            objects[object] = g.current;
            let scene = PlanningScene {
                robot_q: &planner.robot.home_q,
                objects: &objects,
                person: &person,
                predicted_person: &[],
                busy: [false, false],
            };
            let goal = Goal {
                object,
                target: g.target,
                preferred_arm: Some(g.arm),
            };
            let t0 = Instant::now();
            let plan = planner.plan(&mut ws, &scene, &goal);
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            this.push(ms);
            if let Ok(p) = plan {
                all.push(ms);
                cands.push(p.candidates as f64);
                motion_s.push(p.trajectory.duration_s());
                match p.kind {
                    MotionKind::Push => push_ms.push(ms),
                    MotionKind::PickAndPlace => pick_ms.push(ms),
                }
                ik_targets.push((p.arm, p.t_table_object_final));
            }
        }
        per_repeat.push(quantile_of(&this, 0.5));
        push_per_repeat.push(quantile_of(&push_ms[pushes_before..], 0.5));
        pick_per_repeat.push(quantile_of(&pick_ms[picks_before..], 0.5));
    }
    // IK alone: the grasp pose of each planned goal's final object pose, from the working posture.
    let mut ik = IkData::new(&planner.robot);
    let mut ik_us = Vec::new();
    for (arm, t_object) in &ik_targets {
        let grasp = t_object * nalgebra::Point3::from(planner.shapes[object].grasp_m);
        let s = planner.shoulder(*arm);
        let yaw = (grasp.y - s.y).atan2(grasp.x - s.x);
        let target = assist_model::Pose::from_parts(
            nalgebra::Translation3::from(grasp.coords),
            assist_robot::plan::approach_rotation(yaw, 30f64.to_radians(), false),
        );
        let mut q = planner.robot.home_q.clone();
        planner.robot.set_axes(
            *arm,
            &{
                let mut a = planner.robot.axes(*arm, &q);
                a[..7].copy_from_slice(&planner.robot.work_posture);
                a
            },
            &mut q,
        );
        let t0 = Instant::now();
        let _ = solve_ik(
            &planner.robot,
            *arm,
            &mut ik,
            &target,
            &planner.robot.work_posture,
            &planner.ik,
            &mut q,
        );
        ik_us.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    let report = Report {
        scenario: scenario
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
        object: object_name.to_owned(),
        goals: n * repeats,
        planned: all.len(),
        pushes: push_ms.len(),
        plan_ms_median: quantile_of(&all, 0.5),
        plan_ms_p95: quantile_of(&all, 0.95),
        plan_ms_max: quantile_of(&all, 1.0),
        plan_ms_median_per_repeat: per_repeat,
        push_ms_median: quantile_of(&push_ms, 0.5),
        push_ms_median_per_repeat: push_per_repeat,
        pick_and_place_ms_median: quantile_of(&pick_ms, 0.5),
        pick_and_place_ms_median_per_repeat: pick_per_repeat,
        candidates_median: quantile_of(&cands, 0.5) as usize,
        motion_s_median: quantile_of(&motion_s, 0.5),
        ik_us_median: quantile_of(&ik_us, 0.5),
        plan_in_ik_solves: quantile_of(&all, 0.5) * 1e3 / quantile_of(&ik_us, 0.5),
        target_ms: 20.0,
    };
    std::fs::create_dir_all(out)?;
    std::fs::write(
        out.join("robot.json"),
        serde_json::to_string_pretty(&report)? + "\n",
    )?;
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ");
    let md = format!(
        "# Robot planning\n\nWritten by `robot-adapter bench` (`scripts/bench.sh`): {} random reachable goals \
         ({} seeds × {} goals, `assist_robot::sampling`: both poses in one arm's workspace on the table, every fifth a \
         short move without turning) for the {} of the `{}` scenario, the person standing at the cell's nominal base (the subject's neutral posture), \
         the robot at rest; one thread, this 2-core VM. Plan = goal checks, arm and motion choice, IK of every \
         waypoint, time parameterisation, limit and collision checks of the whole motion (every {} s). Target ≤ 20 ms per goal.\n\n\
         | goals | planned | pushes | plan ms median / p95 / max | push ms | pick-and-place ms | candidates (median) | motion s (median) |\n\
         |---|---|---|---|---|---|---|---|\n\
         | {} | {} | {} | {:.2} / {:.2} / {:.2} | {:.2} | {:.2} | {} | {:.1} |\n\n\
         Median plan time per repeat (ms): {}; pushes: {}; pick-and-place: {}. One IK solve (grasp pose from the working posture) takes {:.1} µs median in the \
         same run, so a median plan costs as much as {:.0} IK solves.\n",
        report.goals,
        repeats,
        n,
        report.object,
        report.scenario,
        planner.config.check_step_s,
        report.goals,
        report.planned,
        report.pushes,
        report.plan_ms_median,
        report.plan_ms_p95,
        report.plan_ms_max,
        report.push_ms_median,
        report.pick_and_place_ms_median,
        report.candidates_median,
        report.motion_s_median,
        list(&report.plan_ms_median_per_repeat),
        list(&report.push_ms_median_per_repeat),
        list(&report.pick_and_place_ms_median_per_repeat),
        report.ik_us_median,
        report.plan_in_ik_solves
    );
    std::fs::write(out.join("robot.md"), &md)?;
    print!("{md}");
    Ok(())
}
