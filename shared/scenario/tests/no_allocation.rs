//! One solver iteration does not touch the heap (issue 3 item 6): a counting global allocator
//! proves it on the linear and the tree scenario.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use assist_scenario::BuildOptions;
use assist_tcc::solver::{SolverConfig, TccSolver};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn iterations_do_not_allocate() {
    for name in ["linear_pour", "tree_mug"] {
        let scn = common::load(name);
        let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
        let built = scn.build(&sensed, BuildOptions::default()).unwrap();
        let mut solver =
            TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
        solver.iterate().unwrap();
        let mut accepted = 0;
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..40 {
            accepted += usize::from(solver.iterate().unwrap().accepted);
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(
            accepted > 0,
            "{name}: no step was taken, the test would prove nothing"
        );
        assert_eq!(
            after - before,
            0,
            "{name}: 40 iterations allocated {} times",
            after - before
        );
        // The measurement update path too.
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        solver.set_measurement(&sensed).unwrap();
        assert_eq!(
            ALLOCATIONS.load(Ordering::SeqCst) - before,
            0,
            "{name}: set_measurement allocated"
        );
    }
}
