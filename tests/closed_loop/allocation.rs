//! The per-step loop allocates nothing: once a simulation, its log and its
//! evaluator are built, flying a whole scenario (plant, sensors, wind,
//! guidance, the controller through the trait, the log row, the online
//! metrics and pass criteria) makes no heap allocation, counted by a global
//! allocator per thread. And a sweep's files are written in memory that
//! does not grow with its runs (the same allocator keeps the peak of the
//! bytes live).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use quad_scenario as scenario;
use quad_sim::{Evaluator, Log, Simulation};
use quad_sweep::journal::JournalError;
use quad_sweep::output::{self, RunSource, SweepSummary};
use quad_sweep::{Adjustments, RunEnd, RunMetrics, RunOutcome, RunResult, Sweep};

use crate::common::scenario_path;

/// The system allocator, counting the allocations of each thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    /// Bytes allocated and not yet freed by this thread, and their peak.
    static LIVE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn grow(bytes: i64) {
    LIVE.with(|l| {
        l.set(l.get() + bytes);
        PEAK.with(|p| p.set(p.get().max(l.get())));
    });
}

// SAFETY: forwards to the system allocator; the counter is a thread-local
// `Cell` with a const initialiser, which needs no allocation itself.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(layout.size() as i64);
        // SAFETY: as the caller guarantees for `GlobalAlloc::alloc`.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        grow(-(layout.size() as i64));
        // SAFETY: as the caller guarantees for `GlobalAlloc::dealloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(new_size as i64 - layout.size() as i64);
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
fn a_flights_log_grows_a_chunk_at_a_time_and_a_run_without_one_takes_flat_memory() {
    // Issue 28, item 10: a run reserved its whole log (and the metrics'
    // samples) up front, 500 B per row even when no file needed the rows.
    let peak_of = |duration: f64, keep_log: bool| {
        let sets = vec![
            format!("sim.duration={duration}"),
            "mission[1].duration=1e6".to_string(),
        ];
        let plan = scenario::plan_file(&scenario_path("starter"), &sets).unwrap();
        let live = LIVE.with(Cell::get);
        PEAK.with(|p| p.set(live));
        let before = allocations();
        let flight = plan.fly_keeping(keep_log, |_| {}).unwrap();
        let (peak, count) = (PEAK.with(Cell::get) - live, allocations() - before);
        assert!(flight.evaluation.metrics.is_ok());
        (peak, count, flight.log.len())
    };
    let (short, _, none) = peak_of(10.0, false);
    let (long, _, _) = peak_of(100.0, false);
    assert_eq!(none, 0, "no log kept");
    eprintln!("peak bytes without a log: {short} for 10 s, {long} for 100 s");
    assert!(long < short + (1 << 20), "{short} -> {long} bytes");
    assert!(long < 8 << 20, "{long} bytes");
    // With a log: one allocation per chunk of rows, and memory that of
    // the rows, not more.
    let (peak, count, rows) = peak_of(100.0, true);
    let chunks = rows.div_ceil(quad_sim::log::CHUNK_ROWS) as u64;
    assert!(
        count < chunks + 200,
        "{count} allocations for {chunks} chunks"
    );
    let width = Simulation::new(
        scenario::plan_file(&scenario_path("starter"), &[])
            .unwrap()
            .setup,
    )
    .unwrap()
    .layout()
    .width();
    let log_bytes = (chunks as usize * quad_sim::log::CHUNK_ROWS * width * 8) as i64;
    assert!(
        peak < log_bytes + (8 << 20),
        "{peak} bytes for a log of {log_bytes}"
    );
}

/// A sweep's runs made up on the fly from their index (none kept): the
/// journal of a sweep too large to hold, without flying it.
struct Synthetic<'a> {
    sweep: &'a Sweep,
    runs: usize,
}

impl Synthetic<'_> {
    fn run(&self, index: usize) -> RunResult {
        // A spread of errors with a heavy tail, some undefined, some runs
        // failed or diverged, so that every part of the summary works.
        let u =
            ((index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64;
        let mut values = vec![0.1 + u; RunMetrics::COLUMNS.len()];
        let undefined = index % values.len();
        values[undefined] = f64::NAN;
        values[0] = (8.0 * u).exp() * 1e-3;
        let end = match index % 1009 {
            0 => RunEnd::Diverged,
            1 => RunEnd::Invalid,
            _ => RunEnd::Completed,
        };
        RunResult {
            index,
            seed: index as u64 * 7,
            values: self.sweep.values(index),
            outcome: RunOutcome {
                end,
                message: format!("run {index}"),
                passed: end == RunEnd::Completed && u < 0.9,
                metrics: RunMetrics::from_values(&values).unwrap(),
            },
            overrides: vec![format!("sim.seed={}", index * 7)],
        }
    }
}

impl RunSource for Synthetic<'_> {
    fn for_each(&self, f: &mut dyn FnMut(&RunResult)) -> Result<(), JournalError> {
        for i in 0..self.runs {
            f(&self.run(i));
        }
        Ok(())
    }
}

#[test]
fn a_sweeps_files_take_memory_that_does_not_grow_with_its_runs() {
    let path = scenario_path("sweeps/robustness");
    let peak_of = |runs: usize| {
        let sweep = Sweep::load(
            &path,
            &Adjustments {
                runs: Some(runs),
                ..Adjustments::default()
            },
        )
        .unwrap();
        let source = Synthetic {
            sweep: &sweep,
            runs,
        };
        let dir = std::env::temp_dir().join(format!("quadsim-flat-{}-{runs}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (csv, json) = (dir.join("runs.csv"), dir.join("sweep.json"));
        let live = LIVE.with(Cell::get);
        PEAK.with(|p| p.set(live));
        let summary = SweepSummary::from_source(&sweep, &source).unwrap();
        output::write_set(&csv, &json, &sweep, &source, &summary).unwrap();
        let peak = PEAK.with(Cell::get) - live;
        assert_eq!(summary.runs, runs);
        // The same files as from the runs held in memory.
        let all: Vec<RunResult> = (0..runs).map(|i| source.run(i)).collect();
        assert_eq!(summary, SweepSummary::new(&sweep, &all));
        assert_eq!(
            std::fs::read_to_string(&csv).unwrap(),
            output::runs_csv(&sweep, &all)
        );
        std::fs::remove_dir_all(&dir).unwrap();
        (peak, (all.len() * std::mem::size_of::<RunResult>()) as i64)
    };
    let (small, _) = peak_of(20_000);
    let (large, held) = peak_of(200_000);
    eprintln!("peak bytes: {small} for 20,000 runs, {large} for 200,000; holding them: {held}");
    // Ten times the runs (past the percentiles' gather limit, so through
    // their histogram passes): the peak stays within a few megabytes (the
    // histograms, the gathered candidates, the write buffer), far below
    // what holding the runs would take.
    assert!(large < 8 << 20, "peak {large} bytes for 200,000 runs");
    assert!(large < small + (1 << 20), "{small} -> {large} bytes");
    assert!(
        large * 4 < held,
        "{large} bytes against {held} to hold the runs"
    );
}

#[test]
fn stepping_and_resetting_an_rl_env_allocates_nothing_in_a_calm_or_windy_world() {
    use quad_env::{ActionMode, Env, EnvConfig, OBS_DIM, Task};
    use quad_sim::sampling::Law;
    use std::sync::Arc;

    // A windy world: the full mission's Dryden wind, a gust and a push.
    let mut world = quad_scenario::plan_file(&scenario_path("full-mission"), &[])
        .unwrap()
        .setup
        .world;
    world
        .wind
        .gusts
        .push(quad_model::wind::Gust {
            start: 0.2,
            duration: 0.3,
            peak: nalgebra::Vector3::new(0.0, 2.0, 0.0),
        })
        .unwrap();
    world.disturbances.push(quad_sim::disturbance::Disturbance {
        start: 0.1,
        end: 0.4,
        force: nalgebra::Vector3::new(0.2, 0.0, 0.0),
        torque: nalgebra::Vector3::zeros(),
    });
    for (task, mode, windy) in [Task::Hover, Task::Track, Task::Recover]
        .into_iter()
        .flat_map(|t| {
            [
                ActionMode::RotorSpeeds,
                ActionMode::ThrustRates,
                ActionMode::AttitudeThrust,
            ]
            .map(|m| (t, m))
        })
        .flat_map(|(t, m)| [(t, m, false), (t, m, true)])
    {
        {
            let mut c = EnvConfig::new(task, mode);
            if windy {
                c.world = world.clone();
            }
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
            assert_eq!(
                during, 0,
                "{task:?} {mode:?} windy {windy}: {during} allocations"
            );
            assert!(ends > 0, "{task:?} {mode:?}: resets were exercised");
        }
    }
}
