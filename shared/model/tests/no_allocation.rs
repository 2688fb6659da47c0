//! The per-call algorithms do not touch the heap (a counting global allocator proves it).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use assist_model::{
    add_wrench_torques, center_of_mass, center_of_mass_jacobian, forward_kinematics, frame_jacobian,
    gravity_torques, update_frame_placements, Data, Wrench,
};
use nalgebra::{Matrix3xX, Vector3};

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
fn kinematics_and_statics_do_not_allocate() {
    let model = common::human();
    let mut data = Data::new(&model);
    let qs = common::random_qs(&model, 8, 5);
    let mut jac = data.jacobian_scratch.clone();
    let mut jcom = Matrix3xX::zeros(model.nq());
    let mut tau = vec![0.0; model.nq()];
    let hand = model.frame_id("r_power_grasp").unwrap();
    let load = Wrench::force(Vector3::new(0.0, 0.0, -9.81));
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for q in &qs {
        forward_kinematics(&model, &mut data, q).unwrap();
        update_frame_placements(&model, &mut data);
        frame_jacobian(&model, &data, hand, &mut jac);
        center_of_mass(&model, &mut data);
        center_of_mass_jacobian(&model, &data, &mut jcom);
        gravity_torques(&model, &data, &mut tau);
        add_wrench_torques(&model, &data, hand, &load, &mut tau);
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::SeqCst) - before,
        0,
        "the per-call path allocated"
    );
}
