//! One solver iteration does not touch the heap (issue 3 item 6), nor does a new measurement: a
//! counting global allocator proves it on the fixture problem (`common::fixture`) under every
//! release policy and both hierarchies.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use assist_tcc::solver::{Hierarchy, Release, SolverConfig};
use common::fixture::Fixture;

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
fn iterations_do_not_allocate() {
    // Every release policy (the immediate ones recompute the step within an iteration), under
    // both hierarchies.
    let policies = [Release::NextIteration, Release::AtOnce, Release::Afresh];
    let configs = Hierarchy::ALL.map(|h| policies.map(|p| (p, h))).concat();
    for (sample, (release, hierarchy)) in (0..2).flat_map(|s| configs.iter().map(move |&c| (s, c))) {
        let fixture = Fixture::sample(sample);
        let mut solver = fixture.solver(SolverConfig {
            release,
            hierarchy,
            ..SolverConfig::default()
        });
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
            "sample {sample} {release:?} {hierarchy:?}: no step was taken, the test would prove nothing"
        );
        assert!(
            release == Release::NextIteration || recomputed > 0,
            "sample {sample} {release:?} {hierarchy:?}: no step was recomputed, that path went untested"
        );
        assert_eq!(
            after - before,
            0,
            "sample {sample} {release:?} {hierarchy:?}: 40 iterations allocated {} times",
            after - before
        );
        // The measurement update path too.
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        solver.set_measurement(&fixture.sensed).unwrap();
        assert_eq!(
            ALLOCATIONS.load(Ordering::SeqCst) - before,
            0,
            "sample {sample} {release:?} {hierarchy:?}: set_measurement allocated"
        );
    }
}
