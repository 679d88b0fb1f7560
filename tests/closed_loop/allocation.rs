//! The per-step loop allocates nothing: once a simulation, its log and its
//! evaluator are built, flying a whole scenario (plant, sensors, wind,
//! guidance, the controller through the trait, the log row, the online
//! metrics and pass criteria) makes no heap allocation, counted by a global
//! allocator per thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use quad_sim::{Evaluator, Log, Simulation, scenario};

use crate::common::scenario_path;

/// The system allocator, counting the allocations of each thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a thread-local
// `Cell` with a const initialiser, which needs no allocation itself.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as the caller guarantees for `GlobalAlloc::alloc`.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as the caller guarantees for `GlobalAlloc::dealloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as the caller guarantees for `GlobalAlloc::realloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn flying_a_scenario_allocates_nothing_after_setup() {
    for (name, overrides) in [
        ("full-mission", vec![]),
        ("fig6-outer-loop-disturbed", vec![]),
        // A run that diverges, with the metrics window after its end.
        (
            "fig5-outer-loop",
            vec![
                "limits.max_position_error=0.5".to_string(),
                "output.metrics_from=5.0".to_string(),
            ],
        ),
    ] {
        let plan = scenario::plan_file(&scenario_path(name), &overrides).unwrap();
        let mut simulation = Simulation::new(plan.setup.clone()).unwrap();
        let rows = simulation.max_rows();
        let mut recorder = (
            Log::with_capacity(simulation.layout(), rows),
            Evaluator::with_capacity(&plan.evaluation(), rows),
        );
        let before = allocations();
        let termination = simulation.run(&mut recorder, |_| {});
        let during = allocations() - before;
        assert_eq!(
            during, 0,
            "{name}: {during} allocations while flying ({termination})"
        );
        assert!(recorder.0.len() > 1000, "{name}: {} rows", recorder.0.len());
    }
}

#[test]
fn stepping_and_resetting_an_rl_env_allocates_nothing() {
    use quad_sim::env::{ActionMode, Env, EnvConfig, OBS_DIM, Task};
    use quad_sim::sweep::Law;
    use std::sync::Arc;

    for task in [Task::Hover, Task::Track, Task::Recover] {
        for mode in [
            ActionMode::RotorSpeeds,
            ActionMode::ThrustRates,
            ActionMode::AttitudeThrust,
        ] {
            let mut c = EnvConfig::new(task, mode);
            c.max_episode_steps = 50;
            c.randomization.mass = Some(Law::Uniform {
                low: 0.8,
                high: 1.2,
            });
            c.randomization.wind_speed = Some(Law::Normal {
                mean: 2.0,
                std: 0.5,
            });
            c.noise.velocity = quad_model::sensors::Noise::isotropic(0.05);
            let mut env = Env::new(Arc::new(c), 4).unwrap();
            let mut obs = [0.0f32; OBS_DIM];
            let before = allocations();
            let mut ends = 0;
            for k in 0..300 {
                let a = (k as f64 * 0.1).sin();
                let s = env.step(&[a, -a, 0.5 * a, 0.1], &mut obs);
                if s.terminated || s.truncated {
                    env.reset(None, &mut obs);
                    ends += 1;
                }
            }
            let during = allocations() - before;
            assert_eq!(during, 0, "{task:?} {mode:?}: {during} allocations");
            assert!(ends > 0, "{task:?} {mode:?}: resets were exercised");
        }
    }
}
