//! `Fleet::step` does not allocate: a counting allocator (this test
//! binary's) counts the allocations of this thread over steps of fleets of
//! every available kernel, with a partial last block.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::Vector3;
use quad_model::batch::{Fleet, Kernel, Precision};
use quad_model::{Environment, Params, State};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the count is a thread-local
// `Cell` with a const initialiser (no allocation, no reentrancy).
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        // SAFETY: the caller's contract is `System`'s.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

#[test]
fn a_fleet_step_does_not_allocate() {
    let p = Params::paper();
    let vehicles = vec![(p, State::at_rest(Vector3::new(0.0, 0.0, 1.0))); 21];
    let commands = vec![[p.hover_rotor_speed() * 1.01; 4]; 21];
    let envs = vec![Environment::CALM; 21];
    for kernel in Kernel::ALL.into_iter().filter(|k| k.is_available()) {
        for precision in [Precision::F64, Precision::F32] {
            let start = ALLOCATIONS.with(Cell::get);
            let mut fleet = Fleet::with_kernel(&vehicles, precision, kernel).unwrap();
            let before = ALLOCATIONS.with(Cell::get);
            assert!(before > start, "the counter counts (the fleet's blocks)");
            for _ in 0..100 {
                fleet.step(&commands, &envs, 0.001);
            }
            let after = ALLOCATIONS.with(Cell::get);
            assert_eq!(after, before, "{kernel} {precision:?}: allocations in step");
            assert!(fleet.state(20).position.z > 1.0);
        }
    }
}
