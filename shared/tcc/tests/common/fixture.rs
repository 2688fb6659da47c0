//! A small but realistic TCC problem built with tcc's own API, on the common scene
//! ([`super::scene`], table frame: origin at the table top's centre, z up, m): the standing person
//! picks the bottle with the right hand, puts it down beside the glass the robot has moved, then
//! picks the glass.
//!
//! Keyframes (a chain): 0 `sensed` (the measurement, constants), 1 `pick_bottle`, 2
//! `place_bottle`, 3 `pick_glass`. Unknowns: the human joints with a range in keyframes 1–3; the
//! bottle's and the glass's poses in keyframes 2 and 3, the glass's in the selection S (the
//! robot's intervention before keyframe 2). The robot is a constant. Rows ([`blocks`]):
//! - keyframes 1–3: both soles on the floor and flat, their position and heading those of the
//!   keyframe before (constancies, the first one to the measurement); the centre of pressure in
//!   the support box and the trunk behind the table's edge (intervals);
//! - 1: the right hand's grasp of the bottle (on its axis ±2 cm, palm across it, upright);
//! - 2: the bottle still held as in 1 (grasp point and relative orientation constant); the bottle
//!   and the glass upright on the table, inside its edges (intervals), 12 cm apart at least;
//! - 3: the right hand's grasp of the glass; neither object moved since 2 (pose constancies).
//!
//! The initial guess is the measurement in every keyframe: the hand far from the objects (up to
//! 0.7 m from the glass), so that the first iterations' primary steps are too long (rejected
//! trials); the solver converges within a hundred iterations (the glass brought to the table's
//! near edge, the bottle put down beside it).

use assist_ergonomics::objectives::ErgonomicObjective;
use assist_model::Pose;
use assist_tcc::cost::CostModel;
use assist_tcc::graph::KeyframeGraph;
use assist_tcc::layout::UnknownMask;
use assist_tcc::problem::Problem;
use assist_tcc::rows::RowBlock;
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;
use assist_world::World;
use nalgebra::{Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::blocks;

/// The keyframes, in order (a chain).
pub const KEYFRAMES: [&str; 4] = ["sensed", "pick_bottle", "place_bottle", "pick_glass"];
/// Index of the bottle in the scene's objects.
pub const BOTTLE: usize = 0;
/// Index of the glass in the scene's objects.
pub const GLASS: usize = 1;
/// Measured positions of the bottle and the glass on the table top (x, y in the table frame, m).
pub const OBJECTS_XY_M: [[f64; 2]; 2] = [[-0.42, -0.22], [-0.20, 0.22]];
/// Nominal pelvis position (x, y in the table frame, m), facing +x (the table).
pub const NOMINAL_BASE_XY_M: [f64; 2] = [-0.88, 0.0];
/// Iterations allowed to one solve in the tests.
pub const MAX_ITERATIONS: usize = 600;

/// A problem with its cost, initial guess and measurement.
pub struct Fixture {
    /// The problem.
    pub problem: Problem,
    /// The secondary cost (the sensed posture preferred).
    pub cost: CostModel,
    /// The initial guess: every keyframe the measurement.
    pub states: Vec<KeyframeState>,
    /// The measurement (keyframe 0): the neutral posture standing at the base pose, the robot at
    /// home, the objects where measured.
    pub sensed: KeyframeState,
}

/// The pelvis pose of sample `i` in the table frame: the nominal one (sample 0), or shifted by up to
/// ±4 cm in x and y and turned by up to ±10° about z, reproducibly.
pub fn base(sample: usize) -> Pose {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut offset = [0.0; 3];
    for _ in 0..sample {
        offset = [
            rng.random_range(-0.04..=0.04),
            rng.random_range(-0.04..=0.04),
            rng.random_range(-10f64..=10.0).to_radians(),
        ];
    }
    let [x, y] = NOMINAL_BASE_XY_M;
    Pose::from_parts(
        Translation3::new(x + offset[0], y + offset[1], 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), offset[2]),
    )
}

/// The common scene with the objects at their measured poses ([`OBJECTS_XY_M`], upright on the
/// table top) and the person's nominal base.
pub fn world() -> World {
    let mut world = super::scene();
    for (object, [x, y]) in world.objects.iter_mut().zip(OBJECTS_XY_M) {
        object.t_table_object = Pose::from_parts(Translation3::new(x, y, 0.0), Rotation3::identity());
    }
    world.t_table_pelvis = base(0);
    world
}

/// Every row block, keyframe by keyframe (names `<keyframe>:<task>`).
pub fn rows(world: &World) -> Vec<RowBlock> {
    let mut out = Vec::new();
    for kf in 1..KEYFRAMES.len() {
        out.extend(blocks::stand(world, kf));
        out.extend(blocks::balanced_behind_the_table(world, kf));
    }
    out.extend(blocks::grasp(world, 1, BOTTLE));
    out.extend(blocks::held(world, 2, 1, BOTTLE));
    out.extend(blocks::on_table(world, 2, BOTTLE));
    out.extend(blocks::on_table(world, 2, GLASS));
    out.push(blocks::apart(world, 2, BOTTLE, GLASS, 0.12));
    out.extend(blocks::grasp(world, 3, GLASS));
    out.extend(blocks::unmoved(world, 3, 2, GLASS));
    out.extend(blocks::unmoved(world, 3, 2, BOTTLE));
    out
}

/// The unknowns: human joints with a range in keyframes ≥ 1, both objects in keyframes 2 and 3,
/// the glass selected there; no robot joint.
pub fn mask(world: &World) -> UnknownMask {
    let n = KEYFRAMES.len();
    let human = &world.subject.model;
    let moved = |k: usize| k >= 2;
    UnknownMask {
        human: (0..n)
            .map(|k| {
                human
                    .joints
                    .iter()
                    .map(|j| k > 0 && j.limits.lower < j.limits.upper)
                    .collect()
            })
            .collect(),
        robot: vec![false; n],
        objects: (0..n).map(|k| vec![moved(k); 2]).collect(),
        objects_selected: (0..n).map(|k| vec![false, moved(k)]).collect(),
    }
}

/// The cost of `shared/scenario`'s linear pour: motion 0.1, ergonomics 1, barrier 0.1, a full
/// bottle in the hand (0.52 kg) and the head's 5.2 kg; `sensed`'s posture preferred (the
/// profile's preferred joints override it); every keyframe but 0 weighted 1.
pub fn cost(world: &World, sensed: &KeyframeState) -> CostModel {
    let subject = &world.subject;
    let mut preferred = sensed.human_q.clone();
    for pj in &subject.profile.preferred_posture {
        let j = subject.model.joint_id(&pj.joint).unwrap();
        preferred[j] = subject.preferred_q[j];
    }
    let ergonomic = ErgonomicObjective::new(subject, 0.52, 5.2)
        .unwrap()
        .with_preferred_posture(&preferred);
    CostModel {
        w_motion: 0.1,
        w_ergonomic: 1.0,
        w_barrier: 0.1,
        ergonomic,
        keyframe_weight: (0..KEYFRAMES.len())
            .map(|k| if k == 0 { 0.0 } else { 1.0 })
            .collect(),
    }
}

/// The measurement with the person's pelvis at `base` (table frame): the subject's neutral posture
/// standing on the floor there, the robot at home, the objects at their measured poses.
pub fn sensed(world: &World, base: &Pose) -> KeyframeState {
    KeyframeState {
        human_q: world.placed_posture(base, false).unwrap(),
        robot_q: world.robot_home.clone(),
        objects: world.object_poses(),
    }
}

impl Fixture {
    /// The problem with the person's pelvis at `base` (table frame).
    pub fn new(base: &Pose) -> Self {
        let world = world();
        let sensed = sensed(&world, base);
        let graph = KeyframeGraph::linear(&KEYFRAMES).unwrap();
        let (blocks, mask) = (rows(&world), mask(&world));
        Self {
            cost: cost(&world, &sensed),
            states: vec![sensed.clone(); KEYFRAMES.len()],
            problem: Problem::new(world, graph, blocks, &mask),
            sensed,
        }
    }

    /// The problem of base sample `i` ([`base`]).
    pub fn sample(i: usize) -> Self {
        Self::new(&base(i))
    }

    /// A solver of this problem from the initial guess.
    pub fn solver(&self, config: SolverConfig) -> TccSolver {
        TccSolver::new(
            self.problem.clone(),
            self.cost.clone(),
            self.states.clone(),
            config,
        )
        .unwrap()
    }
}
