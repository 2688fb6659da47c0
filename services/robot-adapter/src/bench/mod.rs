//! `robot-adapter bench`: plan time per goal on random reachable goals of the scenario's first
//! intervened object, and the IK time per solve in the same run (its unit of work); beside them
//! the goals the system really sends ([`recorded`]).

pub mod recorded;
pub mod ros2;

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::{forward_kinematics_with_base, Data, Pose};
use assist_robot::collision::{check_configuration, Moving, Obstacles};
use assist_robot::geometry::Capsule;
use assist_robot::ik::{solve_ik, IkData};
use assist_robot::sampling::sample_goals;
use assist_robot::trajectory::Axes;
use assist_robot::{Arm, Goal, MotionKind, Planner, PlannerConfig, PlannerData, PlanningScene};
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
    /// One collision check of an arm configuration (`assist_robot::collision::check_configuration`:
    /// the arm's capsules against the table, the other objects, the person and the other arm;
    /// forward kinematics not included), median over configurations along the planned motions, µs.
    collision_check_us_median: f64,
    /// The checks of each planned motion itself (its duration over the check step), median.
    collision_checks_per_motion_median: f64,
    target_ms: f64,
    /// The real goals (`--recording`): every distinct valid goal of each recording, planned.
    recorded_goals: Vec<recorded::RecordedGoal>,
    /// Plan time of the recorded goals, median / p95 / max, ms (NaN without recordings).
    recorded_plan_ms_median: f64,
    recorded_plan_ms_p95: f64,
    recorded_plan_ms_max: f64,
}

/// The planning part of the run: times per goal (ms) and what the planned goals leave for the IK
/// timing.
#[derive(Default)]
struct Planned {
    /// Plan time of every planned goal, ms.
    all: Vec<f64>,
    /// Plan time of every planned push, ms.
    push_ms: Vec<f64>,
    /// Plan time of every planned pick-and-place, ms.
    pick_ms: Vec<f64>,
    /// Candidates the planner tried per planned goal.
    cands: Vec<f64>,
    /// Duration of each planned motion, s.
    motion_s: Vec<f64>,
    /// Median plan time of each repeat over all its goals (planned or not), ms.
    per_repeat: Vec<f64>,
    /// Median push plan time of each repeat, ms.
    push_per_repeat: Vec<f64>,
    /// Median pick-and-place plan time of each repeat, ms.
    pick_per_repeat: Vec<f64>,
    /// Arm and final object pose (table frame) of each planned goal.
    ik_targets: Vec<(Arm, Pose)>,
    /// Arm configurations along each planned motion (up to 5 per motion), for the collision check
    /// timing: the arm and its axes.
    configurations: Vec<(Arm, Axes)>,
}

/// What `robot-adapter bench` plans.
pub struct BenchOptions<'a> {
    /// The object of the random goals.
    pub object: &'a str,
    /// Random goals per repeat.
    pub goals: usize,
    /// Repeats (different seeds).
    pub repeats: usize,
    /// Recordings whose goals are planned beside the random ones.
    pub recordings: &'a [std::path::PathBuf],
}

/// Distinct goals planned per recording, at most.
const MAX_RECORDED_GOALS: usize = 50;

/// Runs the bench and writes the reports.
pub fn run(
    calibration: &Path,
    scenario: &Path,
    config: &Path,
    out: &Path,
    opts: &BenchOptions,
) -> Result<()> {
    let (object_name, n, repeats) = (opts.object, opts.goals, opts.repeats);
    let world = World::load(scenario, calibration)?;
    let planner = Planner::from_world(&world, PlannerConfig::from_file(config)?)?;
    let object = world
        .object_index(object_name)
        .with_context(|| format!("{}: no object \"{object_name}\"", world.source_name))?;
    let person = standing_person(&world, &planner)?;
    let Planned {
        all,
        push_ms,
        pick_ms,
        cands,
        motion_s,
        per_repeat,
        push_per_repeat,
        pick_per_repeat,
        ik_targets,
        configurations,
    } = plan_goals(&world, &planner, object, &person, n, repeats);
    let ik_us = time_ik(&planner, object, &ik_targets);
    let check_us = time_collision_checks(&world, &planner, object, &person, &configurations);
    let checks_per_motion: Vec<f64> = motion_s.iter().map(|s| s / planner.config.check_step_s).collect();
    let mut recorded_goals = Vec::new();
    for r in opts.recordings {
        recorded_goals.extend(recorded::plan_recorded(&world, &planner, r, MAX_RECORDED_GOALS)?);
    }
    let recorded_ms: Vec<f64> = recorded_goals.iter().map(|g| g.plan_ms).collect();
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
        collision_check_us_median: quantile_of(&check_us, 0.5),
        collision_checks_per_motion_median: quantile_of(&checks_per_motion, 0.5),
        target_ms: 20.0,
        recorded_plan_ms_median: quantile_of(&recorded_ms, 0.5),
        recorded_plan_ms_p95: quantile_of(&recorded_ms, 0.95),
        recorded_plan_ms_max: quantile_of(&recorded_ms, 1.0),
        recorded_goals,
    };
    std::fs::create_dir_all(out)?;
    std::fs::write(
        out.join("robot.json"),
        serde_json::to_string_pretty(&report)? + "\n",
    )?;
    let md = markdown(&report, repeats, n, planner.config.check_step_s);
    std::fs::write(out.join("robot.md"), &md)?;
    print!("{md}");
    Ok(())
}

/// The capsules (table frame) of the person standing at the cell's nominal base in the subject's
/// neutral posture.
fn standing_person(world: &World, planner: &Planner) -> Result<Vec<Capsule>> {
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
    Ok(person)
}

/// Plans `repeats` seeds × `n` random reachable goals of `object` (the other objects where the
/// scenario puts them, the robot at rest, `person` standing by) and times each plan.
fn plan_goals(
    world: &World,
    planner: &Planner,
    object: usize,
    person: &[Capsule],
    n: usize,
    repeats: usize,
) -> Planned {
    let others: Vec<_> = (0..world.objects.len())
        .filter(|&o| o != object)
        .map(|o| world.objects[o].t_table_object)
        .collect();
    let mut ws = PlannerData::new(planner);
    let mut p = Planned::default();
    for r in 0..repeats {
        let mut this = Vec::new();
        let (pushes_before, picks_before) = (p.push_ms.len(), p.pick_ms.len());
        for g in sample_goals(planner, object, &others, n, 100 + r as u64) {
            let mut objects = world.object_poses();
            objects[object] = g.current;
            let scene = PlanningScene {
                robot_q: &planner.robot.home_q,
                objects: &objects,
                person,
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
            if let Ok(plan) = plan {
                p.all.push(ms);
                p.cands.push(plan.candidates as f64);
                p.motion_s.push(plan.trajectory.duration_s());
                match plan.kind {
                    MotionKind::Push => p.push_ms.push(ms),
                    MotionKind::PickAndPlace => p.pick_ms.push(ms),
                }
                p.ik_targets.push((plan.arm, plan.t_table_object_final));
                let samples = plan.trajectory.samples(5, 0.0);
                p.configurations
                    .extend(samples.into_iter().map(|(_, axes, _)| (plan.arm, axes)));
            }
        }
        p.per_repeat.push(quantile_of(&this, 0.5));
        p.push_per_repeat
            .push(quantile_of(&p.push_ms[pushes_before..], 0.5));
        p.pick_per_repeat
            .push(quantile_of(&p.pick_ms[picks_before..], 0.5));
    }
    p
}

/// Times one collision check, µs each (the median of 20 repetitions per configuration): the arm
/// at each of `configurations` (the rest of the robot at home, the objects at their initial
/// poses, `person` standing) against everything `check_configuration` checks.
fn time_collision_checks(
    world: &World,
    planner: &Planner,
    object: usize,
    person: &[Capsule],
    configurations: &[(Arm, Axes)],
) -> Vec<f64> {
    let obstacles = Obstacles::new(
        (0..world.objects.len())
            .filter(|&o| o != object)
            .map(|o| {
                (
                    world.objects[o].name.clone(),
                    planner.shapes[o].cylinder(&world.objects[o].t_table_object),
                )
            })
            .collect(),
        person.to_vec(),
        Vec::new(),
    );
    let robot = &planner.robot;
    let mut data = Data::new(&robot.model);
    let mut q = robot.home_q.clone();
    let mut check_us = Vec::new();
    for (arm, axes) in configurations {
        robot.set_axes(*arm, axes, &mut q);
        if forward_kinematics_with_base(&robot.model, &mut data, &robot.t_table_robot, &q).is_err() {
            continue;
        }
        let reps: Vec<f64> = (0..20)
            .map(|_| {
                let t0 = Instant::now();
                let moving = Moving {
                    carried: None,
                    standing: None,
                };
                let _ = check_configuration(
                    robot,
                    &data,
                    *arm,
                    moving,
                    &planner.table,
                    &obstacles,
                    &planner.config,
                );
                t0.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        check_us.push(quantile_of(&reps, 0.5));
    }
    check_us
}

/// Times IK alone, µs per solve: the grasp pose of each planned goal's final object pose (`targets`,
/// table frame), from the working posture.
fn time_ik(planner: &Planner, object: usize, targets: &[(Arm, Pose)]) -> Vec<f64> {
    let mut ik = IkData::new(&planner.robot);
    let mut ik_us = Vec::new();
    for (arm, t_object) in targets {
        let grasp = t_object * nalgebra::Point3::from(planner.shapes[object].grasp_m);
        let s = planner.shoulder(*arm);
        let yaw = (grasp.y - s.y).atan2(grasp.x - s.x);
        let target = Pose::from_parts(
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
    ik_us
}

/// `robot.md`: the report of `repeats` seeds × `n` goals, motions checked every `check_step_s`, s.
fn markdown(report: &Report, repeats: usize, n: usize, check_step_s: f64) -> String {
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ");
    format!(
        "# Robot planning\n\nWritten by `robot-adapter bench` (`scripts/bench.sh`): {} random reachable goals \
         ({} seeds × {} goals, `assist_robot::sampling`: both poses in one arm's workspace on the table, every fifth a \
         short move without turning) for the {} of the `{}` scenario, the person standing at the cell's nominal base (the subject's neutral posture), \
         the robot at rest; one thread, this 2-core VM. Plan = goal checks, arm and motion choice, IK of every \
         waypoint, time parameterisation, limit and collision checks of the whole motion (every {} s). Target ≤ 20 ms per goal.\n\n\
         | goals | planned | pushes | plan ms median / p95 / max | push ms | pick-and-place ms | candidates (median) | motion s (median) |\n\
         |---|---|---|---|---|---|---|---|\n\
         | {} | {} | {} | {:.2} / {:.2} / {:.2} | {:.2} | {:.2} | {} | {:.1} |\n\n\
         Median plan time per repeat (ms): {}; pushes: {}; pick-and-place: {}. One IK solve (grasp pose from the working posture) takes {:.1} µs median in the \
         same run, so a median plan costs as much as {:.0} IK solves. One collision check of an arm configuration (its capsules against the table, \
         the other objects, the standing person and the other arm; forward kinematics not included) takes {:.2} µs median over configurations \
         along the planned motions: checking a median motion ({:.0} checks) costs {:.2} ms.\n",
        report.goals,
        repeats,
        n,
        report.object,
        report.scenario,
        check_step_s,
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
        report.plan_in_ik_solves,
        report.collision_check_us_median,
        report.collision_checks_per_motion_median,
        report.collision_check_us_median * report.collision_checks_per_motion_median * 1e-3
    )
}
