//! One solver iteration does not touch the heap on the compiled scenarios (the robot's joints and
//! the reach rows among the unknowns, a tree, the cane), nor does a new measurement: a counting
//! global allocator proves it on the linear and the tree scenario under every release policy, and on
//! the linear pour with a weak leg (the static effort's stance term). The solver's own version on a
//! hand-built problem is `shared/tcc/tests/no_allocation.rs`.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{Release, SolverConfig, TccSolver};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwards the caller's layout to the system allocator unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout (the caller's contract).
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn iterations_on_compiled_scenarios_do_not_allocate() {
    // Every release policy: the immediate ones recompute the step within an iteration.
    let policies = [Release::NextIteration, Release::AtOnce, Release::Afresh];
    let weak = "subjects/weak_left_leg_cane.toml";
    for ((name, subject), release) in [
        ("linear_pour", None),
        ("tree_mug", None),
        ("linear_pour", Some(weak)),
    ]
    .into_iter()
    .flat_map(|n| policies.map(|p| (n, p)))
    {
        let mut scn = common::load(name);
        if let Some(subject) = subject {
            let mut spec = scn.spec.clone();
            spec.world.subject = subject.to_owned();
            scn = Scenario::from_spec(spec, subject, &common::calibration()).unwrap();
            assert!(scn.world.subject.profile.weak_joint.len() == 2);
        }
        let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
        let built = scn.build(&sensed, BuildOptions::default()).unwrap();
        let config = SolverConfig {
            release,
            ..SolverConfig::default()
        };
        let mut solver = TccSolver::new(built.problem, built.cost, built.states, config).unwrap();
        solver.iterate().unwrap();
        let mut accepted = 0;
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut recomputed = 0;
        for _ in 0..40 {
            let r = solver.iterate().unwrap();
            accepted += usize::from(r.accepted);
            recomputed += usize::from(r.factorizations > 1);
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(
            accepted > 0,
            "{name} {release:?}: no step was taken, the test would prove nothing"
        );
        assert!(
            release == Release::NextIteration || recomputed > 0,
            "{name} {release:?}: no step was recomputed, that path went untested"
        );
        assert_eq!(
            after - before,
            0,
            "{name} {release:?}: 40 iterations allocated {} times",
            after - before
        );
        // The measurement update path too.
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        solver.set_measurement(&sensed).unwrap();
        assert_eq!(
            ALLOCATIONS.load(Ordering::SeqCst) - before,
            0,
            "{name} {release:?}: set_measurement allocated"
        );
    }
}
