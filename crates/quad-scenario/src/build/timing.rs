//! `[sim]` (and `output.decimation`) to the run's [`Timing`]: the plant
//! step, the loop rates as whole divisors, a log that fits in memory.

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{OutputSpec, Sim};
use quad_sim::setup::Timing;

/// Most rows a run that writes its log (`run.csv` or `run.mcap`) may log
/// (about 3.9 GB of f64 for the sliding-mode controller's rows). A run that
/// writes neither keeps no log and has no such bound.
pub const MAX_LOG_ROWS: f64 = 1e7;

pub use quad_sim::setup::MAX_PLANT_DT;

/// Validates `[sim]` and the log decimation.
pub(super) fn timing(cx: &Context, s: &Sim, output: &OutputSpec) -> Result<Timing, ScenarioError> {
    let duration = cx.positive("sim.duration", s.duration)?;
    let dt = cx.positive("sim.plant_dt", s.plant_dt)?;
    if dt > MAX_PLANT_DT {
        return Err(cx.invalid(
            "sim.plant_dt",
            dt,
            "must be at most 0.05 s (20 Hz): RK4 on the attitude dynamics needs small steps",
        ));
    }
    if duration / dt > 1e9 {
        return Err(cx.invalid(
            "sim.duration",
            duration,
            "gives more than 1e9 plant steps; shorten it or raise sim.plant_dt",
        ));
    }
    /// Most steps between two updates of a loop (plant steps per inner
    /// update, inner updates per outer one).
    const MAX_STEPS_PER_UPDATE: f64 = 1e6;
    let plant_rate = 1.0 / dt;
    let inner = cx.positive("sim.inner_rate", s.inner_rate)?;
    let outer = cx.positive("sim.outer_rate", s.outer_rate)?;
    let divides = |key: &str,
                   rate: f64,
                   base: f64,
                   base_name: &str|
     -> Result<u32, ScenarioError> {
        let ratio = base / rate;
        let n = ratio.round();
        // NOTE: n is a step count: at most MAX_STEPS_PER_UPDATE, so that it
        // fits (a rate of 1e-300 Hz would give n = 1e303).
        if !(1.0..=MAX_STEPS_PER_UPDATE).contains(&n) || (ratio - n).abs() > 1e-6 * ratio {
            return Err(cx.invalid(
                key,
                format!("{rate} Hz"),
                format!(
                    "must divide the {base_name} ({base} Hz): {base}/n Hz for a whole n from 1 to 1e6, e.g. {}, {}, {}",
                    base,
                    base / 2.0,
                    base / 5.0
                ),
            ));
        }
        Ok(n as u32)
    };
    let inner_every = divides(
        "sim.inner_rate",
        inner,
        plant_rate,
        "plant rate 1/sim.plant_dt",
    )?;
    let outer_every = divides(
        "sim.outer_rate",
        outer,
        plant_rate / f64::from(inner_every),
        "inner rate sim.inner_rate",
    )?;
    if output.decimation == 0 {
        return Err(cx.invalid(
            "output.decimation",
            0,
            "must be at least 1 (log every n-th plant step)",
        ));
    }
    // NOTE: at least two logged rows (t = 0 and one more), or there is
    // nothing to compute metrics over.
    let decimation = f64::from(output.decimation);
    let rows = duration / (dt * decimation);
    if rows > MAX_LOG_ROWS && (output.csv || output.mcap) {
        return Err(cx.invalid(
            "sim.duration",
            format!("{duration} s"),
            format!(
                "logs {rows:.3e} rows of at least {} bytes; at most {MAX_LOG_ROWS:e} fit the log of run.csv and run.mcap: raise output.decimation, or write neither (output.csv = false, output.mcap = false, or `quad run --format summary`: no log is kept)",
                8 * quad_sim::channels::CORE_COUNT
            ),
        ));
    }
    if (duration / dt).round() < decimation {
        return Err(cx.invalid(
            "sim.duration",
            duration,
            format!(
                "must be at least one logged step, sim.plant_dt x output.decimation = {} s",
                dt * decimation
            ),
        ));
    }
    if s.seed > i64::MAX as u64 {
        return Err(cx.invalid(
            "sim.seed",
            s.seed,
            format!("must be at most {} (a TOML integer)", i64::MAX),
        ));
    }
    Ok(Timing {
        duration,
        plant_dt: dt,
        inner_every,
        outer_every,
        log_every: output.decimation,
    })
}

#[cfg(test)]
mod tests {
    //! Every refusal of `[sim]` and `output.decimation` names its key.

    use super::super::testing::{accepted, refused};

    #[test]
    fn step_sizes_and_durations_are_bounded() {
        for (set, key, says) in [
            ("sim.duration=0", "sim.duration", "positive"),
            ("sim.duration=-1", "sim.duration", "positive"),
            ("sim.plant_dt=0", "sim.plant_dt", "positive"),
            ("sim.plant_dt=0.1", "sim.plant_dt", "at most 0.05 s"),
            (
                "sim.duration=2e6",
                "sim.duration",
                "more than 1e9 plant steps",
            ),
            ("sim.duration=2e4", "sim.duration", "fit the log"),
            (
                "sim.duration=0.0004",
                "sim.duration",
                "at least one logged step",
            ),
            ("output.decimation=0", "output.decimation", "at least 1"),
        ] {
            refused(&[set], key, says);
        }
        accepted(&["sim.duration=2e4", "output.decimation=10"]);
        // Issue 28, item 10: a run that writes no log keeps none.
        accepted(&["sim.duration=2e4", "output.csv=false", "output.mcap=false"]);
        refused(
            &["sim.duration=2e4", "output.csv=false"],
            "sim.duration",
            "--format summary",
        );
    }

    #[test]
    fn loop_rates_must_divide_the_faster_rate() {
        refused(&["sim.inner_rate=0"], "sim.inner_rate", "positive");
        refused(&["sim.outer_rate=-5"], "sim.outer_rate", "positive");
        // Positive but too small to count updates by (n = 1e303).
        refused(
            &["sim.outer_rate=1e-300"],
            "sim.outer_rate",
            "from 1 to 1e6",
        );
        refused(
            &["sim.inner_rate=300"],
            "sim.inner_rate",
            "must divide the plant rate",
        );
        refused(
            &["sim.outer_rate=300"],
            "sim.outer_rate",
            "must divide the inner rate",
        );
        refused(
            &["sim.inner_rate=2000"],
            "sim.inner_rate",
            "must divide the plant rate",
        );
        accepted(&["sim.inner_rate=500", "sim.outer_rate=100"]);
    }

    #[test]
    fn the_seed_is_a_toml_integer() {
        // u64::MAX cannot be written in TOML at all (see the parse tests);
        // built in code, it is refused here.
        let mut scenario = super::super::testing::scenario();
        scenario.sim.seed = u64::MAX;
        let e = scenario.plan("s.toml").unwrap_err();
        assert_eq!(e.key(), Some("sim.seed"), "{e}");
        accepted(&["sim.seed=9223372036854775807"]);
    }
}
