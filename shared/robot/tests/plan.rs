//! Planning against the linear pour scene: 50 random reachable goals reach the target in the
//! simulator within 5 mm and 2° (full orientation when the glass is treated as asymmetric; axis
//! tilt when its heading is free, as configured), every executed state is collision-free and every
//! command within the limits; unreachable, off-table
//! and tilted goals are rejected with a reason.

mod common;

use assist_model::{forward_kinematics_with_base, Data, Pose};
use assist_robot::collision::{check_configuration, Moving, Obstacles};
use assist_robot::driver::{Driver, SimDriver};
use assist_robot::geometry::Capsule;
use assist_robot::sampling::sample_goals;
use assist_robot::trajectory::check_limits;
use assist_robot::{
    ArmCommand, Goal, MotionKind, Plan, Planner, PlannerConfig, PlannerData, PlanningScene, Rejection,
};
use assist_world::World;
use nalgebra::{Rotation3, Translation3, Vector3};

fn pose(x: f64, y: f64, yaw_rad: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_rad),
    )
}

#[test]
fn fifty_random_goals_reach_their_targets_in_full_orientation() {
    fifty_random_goals(false);
}

#[test]
fn fifty_random_goals_reach_their_targets_with_a_free_heading() {
    fifty_random_goals(true);
}

/// 50 sampled goals for the glass in the linear pour scene (the glass symmetric about its axis
/// or not): each is planned, its command within the limits, executed collision-free in the
/// simulator, and the glass ends within 5 mm and 2° of the target; some short moves are pushed.
fn fifty_random_goals(symmetric: bool) {
    let (world, planner, person) = common::linear_pour_with(|c| {
        c.symmetric_objects.retain(|o| symmetric || o != "glass");
    });
    assert_eq!(planner.shapes[1].symmetric, symmetric);
    let glass = world.object_index("glass").expect("glass");
    let bottle = world.object_index("bottle").expect("bottle");
    let cell = Cell {
        world: &world,
        planner: &planner,
        person: &person,
        glass,
    };
    let mut ws = PlannerData::new(&planner);
    // A goal is reachable if one arm's workspace on the table holds both poses.
    let goals = sample_goals(&planner, glass, &[world.objects[bottle].t_table_object], 50, 11);
    let mut pushes = 0;
    let mut worst = (0.0f64, 0.0f64);
    for (i, g) in goals.iter().enumerate() {
        let (current, target, arm) = (g.current, g.target, g.arm);
        let mut objects = world.object_poses();
        objects[glass] = current;
        let scene = PlanningScene {
            robot_q: &planner.robot.home_q,
            objects: &objects,
            person: &person,
            predicted_person: &[],
            busy: [false, false],
        };
        let goal = Goal {
            object: glass,
            target,
            preferred_arm: Some(arm),
        };
        let plan = planner
            .plan(&mut ws, &scene, &goal)
            .unwrap_or_else(|e| panic!("goal {i} ({current:?} → {target:?}): {e}"));
        if plan.kind == MotionKind::Push {
            pushes += 1;
        }
        let cmd = plan.command(i as u64 + 1, 512, 0.02);
        let lim = &planner.robot.arm(plan.arm).limits;
        check_limits(&cmd.points, lim, 1e-6).unwrap_or_else(|v| panic!("goal {i}: {v}"));

        let reached = execute_collision_free(&cell, i, &plan, cmd, &objects);
        let dp = (reached.translation.vector - target.translation.vector).norm();
        let da = planner
            .angle_error(&planner.shapes[glass], &reached, &target)
            .to_degrees();
        worst = (worst.0.max(dp), worst.1.max(da));
        assert!(
            dp <= 0.005 && da <= 2.0,
            "goal {i}: {:.1} mm, {da:.2}° off",
            dp * 1e3
        );
    }
    eprintln!(
        "50 goals reached ({pushes} pushes), worst error {:.2} mm, {:.3}°",
        worst.0 * 1e3,
        worst.1
    );
    // Half of the short moves are pushed with this seed; the rest need a grasp the push cannot have.
    assert!(
        pushes >= 3,
        "expected short moves to be pushed, got {pushes} pushes"
    );
}

/// The linear pour's cell as the goals see it: the world, its planner, the person's capsules and
/// the glass's object index.
struct Cell<'a> {
    world: &'a World,
    planner: &'a Planner,
    person: &'a [Capsule],
    glass: usize,
}

/// Executes `cmd` (of `plan`, goal number `i`) in the simulator with the objects at `objects`
/// (table frame), checking every executed state every 10 ms for collisions (with the glass
/// carried during the contact, standing otherwise) until the command finishes (within 60 s);
/// returns where the glass ended, table frame.
fn execute_collision_free(cell: &Cell, i: usize, plan: &Plan, cmd: ArmCommand, objects: &[Pose]) -> Pose {
    let (world, planner, glass) = (cell.world, cell.planner, cell.glass);
    let current = objects[glass];
    // Execute in the simulator; check every executed state for collisions.
    let mut sim = SimDriver::new(planner.robot.clone(), objects.len());
    for (o, p) in objects.iter().enumerate() {
        sim.observe_object(o, p);
    }
    sim.start(cmd, 0.0).expect("start");
    let others = Obstacles::new(
        objects
            .iter()
            .enumerate()
            .filter(|(o, _)| *o != glass)
            .map(|(o, p)| (world.objects[o].name.clone(), planner.shapes[o].cylinder(p)))
            .collect(),
        cell.person.to_vec(),
        Vec::new(),
    );
    let mut data = Data::new(&planner.robot.model);
    let mut t = 0.0;
    loop {
        t += 0.01;
        let st = sim.update(t);
        let q = sim.joint_positions().to_vec();
        forward_kinematics_with_base(&planner.robot.model, &mut data, &planner.robot.t_table_robot, &q)
            .unwrap();
        let held = t >= plan.contact.start_s && t <= plan.contact.end_s;
        let glass_now = sim.moved_objects().first().map_or(current, |m| m.1);
        let capsule = planner.shapes[glass].capsule(&glass_now);
        let standing = ("glass", planner.shapes[glass].cylinder(&glass_now));
        let moving = if held {
            Moving {
                carried: Some(&capsule),
                standing: None,
            }
        } else {
            Moving {
                carried: None,
                standing: Some(&standing),
            }
        };
        check_configuration(
            &planner.robot,
            &data,
            plan.arm,
            moving,
            &planner.table,
            &others,
            &relaxed(&planner.config),
        )
        .unwrap_or_else(|c| panic!("goal {i} at {t:.2} s: {} ({:.1} mm)", c.what, c.distance_m * 1e3));
        if st.finished.is_some() {
            break;
        }
        assert!(t < 60.0, "goal {i}: the command never finished");
    }
    sim.moved_objects().first().map(|m| m.1).expect("the glass moved")
}

/// `config` with the table, object, person and arm clearances 1 mm smaller.
fn relaxed(config: &PlannerConfig) -> PlannerConfig {
    // The planner checked at its own samples with the required clearance; between them and
    // with the simulator's interpolation, allow 1 mm.
    let mut relaxed = config.clone();
    for c in [
        &mut relaxed.clearance_table_m,
        &mut relaxed.clearance_objects_m,
        &mut relaxed.clearance_person_m,
        &mut relaxed.clearance_arms_m,
    ] {
        *c -= 0.001;
    }
    relaxed
}

#[test]
fn unreachable_off_table_and_tilted_goals_are_rejected() {
    let (world, mut planner, person) = common::linear_pour();
    let glass = world.object_index("glass").unwrap();
    let objects = world.object_poses();
    let scene = PlanningScene {
        robot_q: &planner.robot.home_q.clone(),
        objects: &objects,
        person: &person,
        predicted_person: &[],
        busy: [false, false],
    };
    let mut ws = PlannerData::new(&planner);
    let goal = |target| Goal {
        object: glass,
        target,
        preferred_arm: None,
    };
    let off = planner.plan(&mut ws, &scene, &goal(pose(0.75, 0.0, 0.0)));
    assert!(matches!(off, Err(Rejection::OffTable(_))), "{off:?}");
    let mut lifted = pose(0.0, 0.1, 0.0);
    lifted.translation.vector.z = 0.05;
    assert!(matches!(
        planner.plan(&mut ws, &scene, &goal(lifted)),
        Err(Rejection::OffTable(_))
    ));
    let mut tilted = pose(0.0, 0.1, 0.0);
    tilted.rotation = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.2);
    assert!(matches!(
        planner.plan(&mut ws, &scene, &goal(tilted)),
        Err(Rejection::NotUpright(_))
    ));
    let here = objects[glass];
    assert_eq!(
        planner.plan(&mut ws, &scene, &goal(here)),
        Err(Rejection::AlreadyThere)
    );
    // The far edge of the table with the robot moved 0.5 m back: no arm reaches.
    planner.robot.t_table_robot.translation.vector.y += 0.5;
    let planner = assist_robot::Planner::new(
        planner.robot.clone(),
        planner.config.clone(),
        planner.shapes.clone(),
        planner.table,
    );
    let mut ws = PlannerData::new(&planner);
    let far = planner.plan(&mut ws, &scene, &goal(pose(0.3, -0.3, 0.0)));
    match far {
        Err(Rejection::OutOfReach(why)) => assert!(why.contains("reach"), "{why}"),
        other => panic!("expected out of reach, got {other:?}"),
    }
    // Both arms busy.
    let busy = PlanningScene {
        busy: [true, true],
        ..scene
    };
    match planner.plan(&mut ws, &busy, &goal(pose(-0.2, 0.1, 0.0))) {
        Err(Rejection::OutOfReach(why)) => assert!(why.contains("busy"), "{why}"),
        other => panic!("expected busy arms, got {other:?}"),
    }
}
