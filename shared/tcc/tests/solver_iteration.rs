//! The iteration of the solver on the fixture problem (`common::fixture`: a person picking a
//! bottle, putting it down and picking a glass the robot moved): a new measurement warm-starts from
//! the last solution, a failing primary step raises the damping after two trials, and bad input (a
//! NaN measurement, a cost that turns NaN) is reported, not iterated on.

mod common;

use assist_model::Pose;
use assist_tcc::solver::{SolverConfig, SolverError};
use common::fixture::{base, Fixture, MAX_ITERATIONS};
use nalgebra::{Rotation3, Translation3, Vector3};

#[test]
fn a_new_measurement_warm_starts_from_the_last_solution() {
    // The next skeleton frame: the person has shifted by 1 cm and turned by 1° (in the pelvis
    // frame).
    let nudge = Pose::from_parts(
        Translation3::new(0.01, -0.005, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), 1f64.to_radians()),
    );
    for sample in 0..3 {
        let (before, after) = (Fixture::sample(sample), Fixture::new(&(base(sample) * nudge)));
        let mut warm = before.solver(SolverConfig::default());
        assert!(warm.solve(MAX_ITERATIONS).unwrap().converged);
        // The person moved slightly: the same problem with the new keyframe 0.
        warm.set_measurement(&after.sensed).unwrap();
        assert_eq!(warm.states()[0], after.sensed);
        let rw = warm.solve(MAX_ITERATIONS).unwrap();
        let rc = after
            .solver(SolverConfig::default())
            .solve(MAX_ITERATIONS)
            .unwrap();
        eprintln!(
            "sample {sample}, after a new measurement: warm {} iterations, cold {}",
            rw.iteration, rc.iteration
        );
        assert!(rw.converged && rw.max_error_ratio <= 1.0, "{rw:?}");
        assert!(
            rw.iteration < rc.iteration,
            "sample {sample}: warm {} vs cold {}",
            rw.iteration,
            rc.iteration
        );
    }
}

#[test]
fn a_failing_primary_step_raises_the_damping_after_two_trials() {
    // While rows are violated, a trial is judged on φ, which the secondary step does not change to
    // first order: once the first trial fails, the primary step alone is tried, and if it fails
    // too the iteration is rejected (λ × 10) without trying shorter secondary steps (which cost
    // 4 more evaluations per rejection and, on long chains, made the trials grow with keyframes).
    let (mut rejected, mut iterations) = (0, 0);
    let configs = [
        SolverConfig::default(),
        SolverConfig {
            max_backtracks: 0,
            ..SolverConfig::default()
        },
    ];
    for (config, sample) in configs.into_iter().flat_map(|c| (0..3).map(move |s| (c, s))) {
        let mut solver = Fixture::sample(sample).solver(config);
        for _ in 0..MAX_ITERATIONS {
            let before = solver.report();
            let r = solver.iterate().unwrap();
            iterations += 1;
            if before.max_error_ratio > 1.0 && !r.accepted {
                rejected += 1;
                assert_eq!(r.trials, 2, "iteration {}: {r:?}", r.iteration);
                assert!(
                    (r.lambda - 10.0 * before.lambda).abs() <= 1e-9 * r.lambda,
                    "λ {} → {}",
                    before.lambda,
                    r.lambda
                );
            }
            assert!(r.trials <= config.max_backtracks + 3, "{r:?}");
            if r.converged || r.stalled {
                break;
            }
        }
    }
    eprintln!("{rejected} of {iterations} iterations rejected while rows were violated, each after 2 trials");
    assert!(
        rejected > 0,
        "no rejection while infeasible: the check above was never exercised"
    );
}

#[test]
fn a_nan_measurement_is_rejected_and_a_diverging_solve_reports_it() {
    let fixture = Fixture::sample(0);
    let mut solver = fixture.solver(SolverConfig::default());
    let mut bad = fixture.sensed.clone();
    bad.human_q[7] = f64::NAN;
    let err = solver.set_measurement(&bad).unwrap_err();
    assert!(matches!(err, SolverError::InvalidMeasurement(_)), "{err}");
    assert!(err.to_string().contains("NaN"), "{err}");
    // The rejected measurement left the solver as it was: it still iterates.
    assert!(solver.states()[0].human_q.iter().all(|q| q.is_finite()));
    solver.iterate().unwrap();
    // A cost that turns NaN (here a NaN weight) is reported as a divergence, not returned.
    let mut diverging = Fixture::sample(0);
    diverging.cost.w_ergonomic = f64::NAN;
    let err = diverging.solver(SolverConfig::default()).iterate().unwrap_err();
    assert!(matches!(err, SolverError::Diverged(_)), "{err}");
}
