//! The step of the solver on the fixture problem (`common::fixture`: a person picking a bottle,
//! putting it down and picking a glass the robot moved): the secondary step lies in the null space
//! of the active rows (at feasible, not yet optimal states), the analytic cost gradient matches
//! finite differences (the whole and each level apart), the paper's step (eq. 8) keeps the
//! equality rows' prediction while its c₁ term descends c₁, its A after P moves the rows that
//! the projection had kept, and the dense baseline of the normal equations computes the same step
//! as the sparse Cholesky.

mod common;

use assist_tcc::kinematics::KinematicsCache;
use assist_tcc::linalg::{NormalSolver, SparseRows};
use assist_tcc::problem::RowValues;
use assist_tcc::solver::{Hierarchy, SolverConfig, TccSolver};
use assist_tcc::state::{apply_step, KeyframeState};
use assist_tcc::step::{hierarchical_step, paper_step, select, RowRoom, StepWorkspace};
use assist_world::Body;
use common::fixture::{Fixture, GLASS, MAX_ITERATIONS};

/// The linearisation at a solver's current solution and the hierarchical step through it.
struct Linearised {
    /// Jacobian of the rows over the unknowns (row units per rad or m).
    jacobian: SparseRows,
    /// Row values; weights from the rows' activity alone (no row released).
    values: RowValues,
    /// Selected cost gradient `S ∇c` per unknown (cost per rad or m).
    gradient: Vec<f64>,
    /// `∇(w₁ c₁)` and `∇(w₂ c₂)` apart (cost per rad or m).
    levels: [Vec<f64>; 2],
    /// Diagonal of the metric W as the solver forms it: the layout's metric times the default
    /// metric floor, plus the cost's curvature.
    metric: Vec<f64>,
    /// The primary step Δx₁ and the projected secondary direction `P g` (rad, m).
    step: StepWorkspace,
}

/// Linearises `solver`'s problem and cost at its current states and takes the hierarchical step
/// at damping `lambda` (dimensionless, it scales W).
fn linearise(solver: &TccSolver, lambda: f64) -> Linearised {
    let (problem, states) = (solver.problem(), solver.states());
    let mut kin = KinematicsCache::new(&problem.world, states.len());
    kin.update(&problem.world, states).unwrap();
    let mut values = problem.row_values();
    let mut jacobian = problem.jacobian();
    let mut ws = problem.workspace();
    problem.evaluate(&kin, states, &mut values, Some(&mut jacobian), &mut ws);
    let mut cd = solver.cost().data(problem);
    let mut gradient = vec![0.0; problem.layout.n()];
    solver
        .cost()
        .evaluate(problem, &kin, states, &mut cd, Some(&mut gradient));
    let floor = SolverConfig::default().metric_floor;
    let metric: Vec<f64> = problem
        .layout
        .metric
        .iter()
        .zip(&cd.curvature)
        .map(|(m, c)| floor * m + c)
        .collect();
    let mut normal = NormalSolver::new(&jacobian).unwrap();
    let mut step = StepWorkspace::new(problem.layout.n(), problem.n_rows());
    hierarchical_step(
        &mut normal,
        &jacobian,
        &values.error,
        &values.weight,
        &metric,
        lambda,
        &gradient,
        &mut step,
    )
    .unwrap();
    Linearised {
        jacobian,
        values,
        gradient,
        levels: [cd.primary_gradient, cd.secondary_gradient],
        metric,
        step,
    }
}

/// The number of active rows (weight > 0) and the largest |J d| over them: how fast a motion along
/// `d` (per unknown, rad or m) changes them (row units).
fn active_rows_motion(lin: &Linearised, d: &[f64]) -> (usize, f64) {
    let mut jd = vec![0.0; lin.jacobian.nrows()];
    lin.jacobian.mul(d, &mut jd);
    let active = jd.iter().zip(&lin.values.weight).filter(|(_, &w)| w > 0.0);
    let worst = active.clone().fold(0.0f64, |m, (v, _)| m.max(v.abs()));
    (active.count(), worst)
}

/// The Euclidean norm of a step over the unknowns (mixed units: rad and m).
fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Iterates `solver` until every row is within tolerance; panics if it does not get there.
fn iterate_to_feasibility(solver: &mut TccSolver) {
    for _ in 0..MAX_ITERATIONS {
        if solver.iterate().unwrap().max_error_ratio <= 1.0 {
            return;
        }
    }
    panic!("no feasible iterate: {:?}", solver.report());
}

#[test]
fn secondary_step_lies_in_the_null_space_of_the_active_rows() {
    for sample in 0..3 {
        // A feasible state that is not yet optimal (at the optimum P g vanishes): the first
        // iterate within tolerance.
        let fixture = Fixture::sample(sample);
        let mut solver = fixture.solver(SolverConfig::default());
        iterate_to_feasibility(&mut solver);
        let lin = linearise(&solver, 1e-12);
        let pg = &lin.step.projected_gradient;
        let (active, worst) = active_rows_motion(&lin, pg);
        // The direction unprojected, `W⁻¹ g`: what a projector that does nothing would give.
        let free: Vec<f64> = lin.gradient.iter().zip(&lin.metric).map(|(g, w)| g / w).collect();
        let (_, worst_free) = active_rows_motion(&lin, &free);
        let columns = &solver.problem().layout.columns;
        let glass = pg
            .iter()
            .zip(columns)
            .filter(|(_, c)| c.body == Body::Object(GLASS))
            .fold(0.0f64, |m, (v, _)| m.max(v.abs()));
        eprintln!(
            "sample {sample}: {active} active rows, |J Pg|∞ / |Pg| = {:.2e}, |J W⁻¹g|∞ / |W⁻¹g| = {:.2e}, \
             |Pg|∞ on the glass / |Pg| = {:.2e}",
            worst / norm(pg),
            worst_free / norm(&free),
            glass / norm(pg)
        );
        assert!(active > 0);
        assert!(
            worst <= 1e-6 * norm(pg),
            "sample {sample}: |J Pg|∞ = {worst:e} vs |Pg| = {:e}",
            norm(pg)
        );
        // The check discriminates: a projector that left the direction alone (or any that let it
        // move the active rows) would exceed the bound by orders of magnitude.
        assert!(
            worst_free > 1e-2 * norm(&free),
            "sample {sample}: the unprojected direction barely moves the active rows ({worst_free:e}), \
             the check above proves nothing"
        );
        // The assistance reaches the intervention: the glass moves with the secondary step.
        assert!(
            glass > 1e-3 * norm(pg),
            "sample {sample}: P g leaves the glass alone"
        );
    }
}

/// The paper's step (eq. 8) at a linearisation: the prediction term with and without c₁'s
/// reprojection into the rows' targets, and the secondary direction before and after A.
struct PaperStep {
    /// `J# (e + r)` and `J# e` (rad, m).
    with_c1: Vec<f64>,
    without_c1: Vec<f64>,
    /// `P ∇(w₂ c₂)` and `A P ∇(w₂ c₂)`.
    projected: Vec<f64>,
    selected: Vec<f64>,
}

fn paper(solver: &TccSolver, lin: &Linearised, lambda: f64) -> PaperStep {
    let problem = solver.problem();
    let (lo, hi) = problem.row_bounds();
    let room = RowRoom {
        y: &lin.values.y,
        lo: &lo,
        hi: &hi,
    };
    let mut normal = NormalSolver::new(&lin.jacobian).unwrap();
    let mut step = StepWorkspace::new(problem.layout.n(), problem.n_rows());
    let mut primary = |room: Option<&RowRoom>, step: &mut StepWorkspace| {
        let (e, w, m) = (&lin.values.error, &lin.values.weight, &lin.metric);
        let [g1, g2] = &lin.levels;
        paper_step(&mut normal, &lin.jacobian, e, room, w, m, lambda, g1, g2, step).unwrap();
        step.dx_primary.clone()
    };
    let without_c1 = primary(None, &mut step);
    let with_c1 = primary(Some(&room), &mut step);
    let projected = step.projected_gradient.clone();
    let mut selected = projected.clone();
    select(&mut selected, &problem.layout.selected);
    PaperStep {
        with_c1,
        without_c1,
        projected,
        selected,
    }
}

#[test]
fn the_papers_step_keeps_the_equality_rows_and_its_selection_moves_the_rows() {
    for sample in 0..3 {
        let fixture = Fixture::sample(sample);
        let mut solver = fixture.solver(SolverConfig {
            hierarchy: Hierarchy::Paper,
            ..SolverConfig::default()
        });
        iterate_to_feasibility(&mut solver);
        let lin = linearise(&solver, 1e-12);
        let step = paper(&solver, &lin, 1e-12);
        // c₁'s part of the prediction term: what the reprojection adds.
        let c1_part: Vec<f64> = step
            .with_c1
            .iter()
            .zip(&step.without_c1)
            .map(|(a, b)| a - b)
            .collect();
        let (lo, hi) = solver.problem().row_bounds();
        let mut moved = vec![0.0; lin.jacobian.nrows()];
        lin.jacobian.mul(&c1_part, &mut moved);
        let equality_moved = (0..moved.len())
            .filter(|&r| lin.values.weight[r] > 0.0 && lo[r] == hi[r])
            .fold(0.0f64, |m, r| m.max(moved[r].abs()));
        let descent: f64 = c1_part.iter().zip(&lin.levels[0]).map(|(d, g)| d * g).sum();
        let (_, rows_by_projection) = active_rows_motion(&lin, &step.projected);
        let (_, rows_by_selection) = active_rows_motion(&lin, &step.selected);
        eprintln!(
            "sample {sample}: c₁'s part |d| = {:.2e}, |J d|∞ on equality rows / |d| = {:.2e}, ∇(w₁c₁)·d = {descent:.2e}; \
             |J P g|∞ / |P g| = {:.2e}, |J A P g|∞ / |A P g| = {:.2e}",
            norm(&c1_part),
            equality_moved / norm(&c1_part),
            rows_by_projection / norm(&step.projected),
            rows_by_selection / norm(&step.selected)
        );
        // The reprojection acts (some active interval row has room), descends c₁ and leaves every
        // equality row's prediction alone.
        assert!(
            norm(&c1_part) > 1e-9,
            "sample {sample}: c₁'s reprojection did nothing"
        );
        assert!(
            descent < 0.0,
            "sample {sample}: c₁'s part ascends c₁ ({descent:e})"
        );
        assert!(
            equality_moved <= 1e-6 * norm(&c1_part),
            "sample {sample}: {equality_moved:e}"
        );
        // P g alone lies in the null space; A after P does not (the bottle held in the hand is
        // not selected): the rows it moves are what the solver's second-order correction restores.
        assert!(rows_by_projection <= 1e-6 * norm(&step.projected));
        assert!(
            rows_by_selection > 1e-3 * norm(&step.selected),
            "sample {sample}: A P g keeps the rows ({rows_by_selection:e})"
        );
    }
}

/// `states` with the human joint `joint` of keyframe `kf` put 2 % of its range above its lower
/// limit (rad), inside the joint-limit barrier's band.
fn into_the_barrier(fixture: &Fixture, states: &mut [KeyframeState], kf: usize, joint: &str) {
    let model = &fixture.problem.world.subject.model;
    let j = model.joint_id(joint).unwrap();
    let limits = model.joints[j].limits;
    states[kf].human_q[j] = limits.lower + 0.02 * limits.range();
}

#[test]
fn cost_gradient_matches_finite_differences() {
    let fixture = Fixture::sample(0);
    // A state away from the sensed one, so that the motion and posture terms act, with one joint in
    // the barrier's band.
    let mut solver = fixture.solver(SolverConfig::default());
    for _ in 0..15 {
        solver.iterate().unwrap();
    }
    let (problem, cost) = (solver.problem(), solver.cost());
    let mut states = solver.states().to_vec();
    into_the_barrier(&fixture, &mut states, 2, "r_wrist_deviation");
    let mut kin = KinematicsCache::new(&problem.world, states.len());
    let mut cd = cost.data(problem);
    let n = problem.layout.n();
    let mut g = vec![0.0; n];
    kin.update(&problem.world, &states).unwrap();
    let c = cost.evaluate(problem, &kin, &states, &mut cd, Some(&mut g));
    let mut unbarred = cost.clone();
    unbarred.w_barrier = 0.0;
    let c_unbarred = unbarred.evaluate(problem, &kin, &states, &mut unbarred.data(problem), None);
    assert!(c.motion > c_unbarred.motion && c.ergonomic > 0.0, "{c:?}");
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for col in 0..n {
        let mut value = |s: f64| {
            let mut st = states.clone();
            let mut dx = vec![0.0; n];
            dx[col] = s;
            apply_step(&mut st, &problem.layout, &dx);
            kin.update(&problem.world, &st).unwrap();
            let v = cost.evaluate(problem, &kin, &st, &mut cd, None);
            [v.total, cost.w_motion * v.motion, cost.w_ergonomic * v.ergonomic]
        };
        let (up, down) = (value(h), value(-h));
        // The whole (selected) gradient, then each level apart: c₂'s over every human column.
        let selected = problem.layout.selected[col];
        let analytic = [g[col], cd.primary_gradient[col], cd.secondary_gradient[col]];
        for (level, a) in analytic.into_iter().enumerate() {
            let fd = (up[level] - down[level]) / (2.0 * h);
            // The whole gradient leaves c₂ out on unselected columns (S).
            let fd = if level == 0 && !selected {
                (up[1] - down[1]) / (2.0 * h)
            } else {
                fd
            };
            let err = (fd - a).abs() / (1.0 + fd.abs());
            worst = worst.max(err);
            assert!(
                err < 1e-5,
                "column {col} ({:?}), level {level}: analytic {a} vs FD {fd}",
                problem.layout.columns[col],
            );
        }
    }
    eprintln!("cost gradient: worst relative error {worst:.1e} over {n} columns");
}

/// The largest difference between two solutions' joints (rad, m) and object poses (positions in
/// m, rotation matrix entries).
fn largest_difference(a: &[KeyframeState], b: &[KeyframeState]) -> f64 {
    let mut worst: f64 = 0.0;
    for (a, b) in a.iter().zip(b) {
        let joints = a
            .human_q
            .iter()
            .zip(&b.human_q)
            .chain(a.robot_q.iter().zip(&b.robot_q));
        for (x, y) in joints {
            worst = worst.max((x - y).abs());
        }
        for (p, q) in a.objects.iter().zip(&b.objects) {
            worst = worst.max((p.translation.vector - q.translation.vector).amax());
            worst = worst.max((p.rotation.matrix() - q.rotation.matrix()).amax());
        }
    }
    worst
}

#[test]
fn the_dense_baseline_computes_the_same_step() {
    // One iteration from the same state: the same linearisation, so the same step up to the
    // rounding of two factorisations (later iterates diverge slowly: at λ = 1e-6 the damped normal
    // matrix is badly conditioned and rounding differences grow). The state: the tenth iterate from
    // the initial guess, past the first iterations' rejected trials, so that the step is taken.
    let mut fixture = Fixture::sample(0);
    let mut reference = fixture.solver(SolverConfig::default());
    for _ in 0..10 {
        reference.iterate().unwrap();
    }
    fixture.states = reference.states().to_vec();
    let mut solvers = Vec::new();
    for dense in [false, true] {
        let mut s = fixture.solver(SolverConfig {
            dense,
            ..SolverConfig::default()
        });
        assert!(s.iterate().unwrap().accepted, "dense {dense}: {:?}", s.report());
        solvers.push(s);
    }
    let (sp, de) = (&solvers[0], &solvers[1]);
    let moved = largest_difference(sp.states(), &fixture.states);
    let worst = largest_difference(sp.states(), de.states());
    eprintln!("the step moved the solution by {moved:.2e}, the two differ by {worst:.2e}");
    assert!(moved > 1e-3, "the step moved the solution by {moved} only");
    assert!(worst < 1e-8, "sparse and dense steps differ by {worst}");
    let (rs, rd) = (sp.report(), de.report());
    assert!(
        (rs.cost.total - rd.cost.total).abs() <= 1e-9 * rs.cost.total,
        "{rs:?} vs {rd:?}"
    );
}
