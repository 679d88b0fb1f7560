//! An RL env's world is the closed loop's: a scenario's `[wind]` (mean,
//! gusts, Dryden turbulence) and `[[disturbance]]` tables, given to an env,
//! blow the same wind, plant step by plant step and bit for bit, as a
//! `quad run` of that scenario with the env's turbulence seed.

use std::sync::Arc;

use quad_env::{ActionMode, Env, EnvConfig, OBS_DIM, Task};
use quad_scenario::Document;

/// A scenario of `seed` at a 1 kHz plant, logging every step, in a gusty,
/// turbulent wind with one push.
fn scenario(seed: u64) -> String {
    format!(
        r#"
name = "env-world"
[sim]
duration = 2.0
plant_dt = 0.001
inner_rate = 1000.0
outer_rate = 200.0
seed = {seed}
[initial]
position = [0.0, 0.0, 2.0]
[[mission]]
type = "hover"
duration = 2.0
[wind]
mean = [1.0, -0.5, 0.0]
[[wind.gust]]
start = 0.4
duration = 0.5
peak = [0.0, 3.0, 0.5]
[wind.dryden]
wind_speed_20ft = 4.0
altitude = 2.0
[[disturbance]]
start = 1.0
end = 1.3
force = [0.3, 0.0, -0.2]
torque = [0.0, 0.01, 0.0]
"#
    )
}

#[test]
fn an_env_flies_a_scenarios_wind_through_the_closed_loops_world() {
    // The env's world: the scenario's tables, as its setup holds them.
    let tables = Document::parse(&scenario(0), "env-world")
        .and_then(|d| d.plan())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut config = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    config.dt = 0.001; // one plant step per env step, at the scenario's rate
    config.substeps = 1;
    config.max_episode_steps = 5000;
    config.spread.position = 0.0;
    config.world = tables.setup.world.clone();
    let mut env = Env::new(Arc::new(config), 3).unwrap();
    let seed = env.world().expect("a windy world").seed();

    // The scenario run with the env's turbulence seed.
    let plan = Document::parse(&scenario(seed), "env-world")
        .and_then(|d| d.plan())
        .unwrap_or_else(|e| panic!("{e}"));
    let flight = plan.fly(|_| {}).unwrap();
    let log = &flight.log;
    let [wx, wy, wz] = ["wind_x", "wind_y", "wind_z"].map(|c| log.column_by_name(c).unwrap());
    let logged: Vec<[f64; 3]> = (0..wx.len()).map(|k| [wx[k], wy[k], wz[k]]).collect();
    let steps = 1900; // every row but the last (which has no step after it)
    assert!(log.len() > steps, "{} rows", log.len());

    let hover = env.hover_action();
    let mut obs = [0.0f32; OBS_DIM];
    let (mut varied, mut pushed) = (0.0f64, 0);
    for (k, run) in logged.iter().enumerate().take(steps) {
        let s = env.step(&hover, &mut obs);
        assert!(!s.terminated, "step {k}: {:?}", s.outcome);
        // Env step k is plant step k, which starts at the log's row k.
        let w = env.wind();
        for axis in 0..3 {
            assert_eq!(
                w[axis].to_bits(),
                run[axis].to_bits(),
                "step {k} (t = {} s), axis {axis}: env {} vs run {}",
                k as f64 * 0.001,
                w[axis],
                run[axis]
            );
        }
        varied = varied.max((w.x - 1.0).abs());
        let e = env.environment();
        let t = k as f64 * 0.001;
        if (1.0..1.3).contains(&t) {
            assert_eq!(e.force, nalgebra::Vector3::new(0.3, 0.0, -0.2), "t = {t}");
            pushed += 1;
        } else {
            assert_eq!(e.force, nalgebra::Vector3::zeros(), "t = {t}");
        }
    }
    // The comparison is not vacuous: the turbulence moves the wind, and the
    // push acts over its window (300 plant steps, give or take the edge).
    assert!(varied > 0.05, "turbulence moved the wind by {varied} m/s");
    assert!((299..=301).contains(&pushed), "{pushed} pushed steps");
}
