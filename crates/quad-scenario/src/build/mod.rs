//! From the typed [`Scenario`] to a validated [`Plan`], one file per
//! section: every physically or logically invalid value is reported with
//! its TOML key, the value and what is allowed, at its line and column when
//! the scenario came from a file.

mod check;
mod criteria;
mod environment;
mod estimator;
mod initial;
mod mission;
mod output;
mod timing;
mod vehicle;

pub use check::Context;
pub use timing::{MAX_LOG_ROWS, MAX_PLANT_DT};

use std::sync::atomic::AtomicBool;

use quad_sim::evaluation::{Evaluation, EvaluationPlan};
use quad_sim::flight::{self, Flight};
use quad_sim::pass::PassCriteria;
use quad_sim::setup::Setup;
use quad_sim::{Log, SetupError, Termination, WorldConfig};

use super::error::ScenarioError;
use super::schema::Scenario;
use super::spans::Spans;
use crate::format::Formats;

/// A scenario turned into what the simulation, the evaluation and the
/// writers need.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The run itself.
    pub setup: Setup,
    /// What to write.
    pub output: OutputPlan,
    /// What must hold for the run to pass.
    pub pass: PassCriteria,
    /// The Python controller the scenario names (`controller.kind =
    /// "python"`), which flies instead of `setup.controller`: quad-py's
    /// front ends fly it, the `quad` binary refuses the scenario.
    pub python_controller: Option<crate::controller::PythonController>,
}

impl Plan {
    /// Which rows and axes the metrics and pass criteria cover: the
    /// mission's ([`quad_sim::metrics::Scope::of_mission`]).
    pub fn scope(&self) -> quad_sim::metrics::Scope {
        quad_sim::metrics::Scope::of_mission(self.setup.mission.iter(), &self.setup.mission_entries)
    }

    /// What the run's evaluation needs: the metrics window and the pass
    /// criteria.
    pub fn evaluation(&self) -> EvaluationPlan {
        EvaluationPlan {
            metrics_from: self.output.metrics_from,
            pass: self.pass.clone(),
            scope: self.scope(),
        }
    }

    /// Flies the plan, keeping its log ([`flight::fly`]).
    ///
    /// # Errors
    ///
    /// [`SetupError`] when the simulation cannot be built (a validated
    /// plan's can).
    pub fn fly(&self, progress: impl FnMut(f64)) -> Result<Flight, SetupError> {
        flight::fly(&self.setup, &self.evaluation(), progress)
    }

    /// [`Plan::fly`], but `None` when `stop` was set before the run ended
    /// ([`flight::fly_until`]).
    ///
    /// # Errors
    ///
    /// See [`Plan::fly`].
    pub fn fly_until(
        &self,
        progress: impl FnMut(f64),
        stop: &AtomicBool,
    ) -> Result<Option<Flight>, SetupError> {
        flight::fly_until(&self.setup, &self.evaluation(), progress, stop)
    }

    /// [`Plan::fly`], keeping the log only when `keep_log`
    /// ([`flight::fly_keeping`]): a run that writes neither `run.csv` nor
    /// `run.mcap` needs none, and its memory does not grow with its length.
    ///
    /// # Errors
    ///
    /// See [`Plan::fly`].
    pub fn fly_keeping(
        &self,
        keep_log: bool,
        progress: impl FnMut(f64),
    ) -> Result<Flight, SetupError> {
        let never = AtomicBool::new(false);
        let flight =
            flight::fly_keeping(&self.setup, &self.evaluation(), keep_log, progress, &never)?;
        Ok(flight.expect("`never` is never set"))
    }

    /// [`Plan::fly_keeping`] with `watcher` shown every row too
    /// ([`flight::fly_watched`]: the live view).
    ///
    /// # Errors
    ///
    /// See [`Plan::fly`].
    pub fn fly_watched(
        &self,
        keep_log: bool,
        watcher: &mut impl quad_sim::Recorder,
        progress: impl FnMut(f64),
    ) -> Result<Flight, SetupError> {
        let never = AtomicBool::new(false);
        let flight = flight::fly_watched(
            &self.setup,
            &self.evaluation(),
            keep_log,
            watcher,
            progress,
            &never,
        )?;
        Ok(flight.expect("`never` is never set"))
    }

    /// [`Plan::fly_watched`], but `None` when `stop` was set before the
    /// run ended (Python's `quadsim.run(..., live=True)`, which Ctrl-C
    /// stops).
    ///
    /// # Errors
    ///
    /// See [`Plan::fly`].
    pub fn fly_watched_until(
        &self,
        keep_log: bool,
        watcher: &mut impl quad_sim::Recorder,
        progress: impl FnMut(f64),
        stop: &AtomicBool,
    ) -> Result<Option<Flight>, SetupError> {
        flight::fly_watched(
            &self.setup,
            &self.evaluation(),
            keep_log,
            watcher,
            progress,
            stop,
        )
    }

    /// Flies the plan and evaluates it without keeping the log, as a sweep
    /// run does ([`flight::evaluate`]).
    ///
    /// # Errors
    ///
    /// See [`Plan::fly`].
    pub fn evaluate(&self) -> Result<Evaluation, SetupError> {
        flight::evaluate(&self.setup, &self.evaluation())
    }

    /// The flight of this plan that recorded `log` and ended with
    /// `termination`, evaluated again from its rows ([`flight::replay`]).
    pub fn replay(&self, log: Log, termination: Termination) -> Flight {
        flight::replay(&self.evaluation(), log, termination)
    }
}

/// Which files and columns to write.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPlan {
    /// The files to write (`[output]`'s flag of each format).
    pub formats: Formats,
    /// CSV columns: row indices of the run's layout (see
    /// [`quad_sim::channels`]), in order.
    pub columns: Vec<usize>,
    /// Start of the metrics window, s.
    pub metrics_from: f64,
    /// Log rows per message on the per-row MCAP topics (≥ 1).
    pub mcap_decimation: usize,
    /// Encoding of `run.mcap`'s messages.
    pub mcap_encoding: crate::format::McapEncoding,
}

/// Whether a plan needs a mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    /// A scenario to fly: an empty mission is refused.
    Mission,
    /// Some tables of a scenario (a vehicle, a controller, a world) that
    /// are used without a flight: no mission needed.
    Tables,
}

impl Scenario {
    /// Validates the scenario and builds the run. `origin` names it in
    /// errors.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Invalid`] naming the first invalid key.
    pub fn plan(&self, origin: &str) -> Result<Plan, ScenarioError> {
        self.plan_in(
            &Context {
                origin,
                spans: None,
            },
            Needs::Mission,
        )
    }

    /// [`Scenario::plan`], with the errors located in the file `spans`
    /// indexes; `needs` says whether an empty mission is refused.
    pub(crate) fn plan_located(
        &self,
        origin: &str,
        spans: &Spans,
        needs: Needs,
    ) -> Result<Plan, ScenarioError> {
        self.plan_in(
            &Context {
                origin,
                spans: Some(spans),
            },
            needs,
        )
    }

    fn plan_in(&self, cx: &Context, needs: Needs) -> Result<Plan, ScenarioError> {
        if self.name.trim().is_empty() {
            return Err(cx.invalid(
                "name",
                "\"\"",
                "must be a non-empty name (it names the output folder)",
            ));
        }
        if self.name.contains(['/', '\\']) || self.name == "." || self.name == ".." {
            return Err(cx.invalid(
                "name",
                format!("{:?}", self.name),
                "must not contain path separators",
            ));
        }
        // NOTE: a NUL cannot be in a path at all (`check` passed, `run`
        // failed to create the folder); other control characters make
        // folder names no shell lists plainly.
        if self.name.contains(char::is_control) {
            return Err(cx.invalid(
                "name",
                format!("{:?}", self.name),
                "must not contain control characters (NUL, newline, tab, ...): it names the output folder",
            ));
        }
        let timing = timing::timing(cx, &self.sim, &self.output)?;
        let plant = vehicle::vehicle(cx, &self.vehicle, timing.plant_dt)?;
        let controller = self.controller.config(cx, &plant)?;
        let initial = initial::initial_state(cx, &self.initial, &plant)?;
        let (mission, mission_entries) = mission::mission(cx, &self.mission)?;
        let wind = environment::wind(cx, &self.wind)?;
        let sensors = environment::sensors(cx, &self.noise)?;
        let estimator = estimator::estimator(cx, &self.estimator)?;
        let disturbances = environment::disturbances(cx, &self.disturbance)?;
        let limits = criteria::limits(cx, &self.limits)?;
        let pass = criteria::pass(cx, &self.pass)?;
        let scope = quad_sim::metrics::Scope::of_mission(mission.iter(), &mission_entries);
        criteria::check_applicable(cx, &pass, &scope)?;
        let output = output::output(cx, &self.output, &self.sim, &controller)?;
        // NOTE: last: any other mistake in the file is the more specific.
        if needs == Needs::Mission && self.mission.is_empty() {
            return Err(cx.invalid(
                "mission",
                "",
                "has no entries: a scenario to fly needs at least one [[mission]] segment \
                 (without one the vehicle sits where [initial] puts it for all of sim.duration); \
                 `quad init NAME --template hover` writes a scenario with one, \
                 docs/scenario-format.md lists the segment types",
            ));
        }
        let setup = Setup {
            name: self.name.clone(),
            seed: self.sim.seed,
            timing,
            plant,
            initial,
            controller,
            mission,
            mission_entries,
            world: WorldConfig { wind, disturbances },
            sensors,
            estimator,
            limits,
            stop_when_landed: self.sim.stop_when_landed,
        };
        Ok(Plan {
            setup,
            output,
            pass,
            python_controller: self.python_controller.clone(),
        })
    }
}

#[cfg(test)]
pub(crate) mod testing {
    //! Helpers of the validation tests beside each section: a small valid
    //! scenario, planned with overrides (the `--set` path), refused or
    //! accepted.

    use super::*;
    use crate::parse;

    /// A take-off, a hover and a landing, 6 s.
    pub const BASE: &str = "name = \"base\"\n[sim]\nduration = 6.0\n\
                            [[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n\
                            [[mission]]\ntype = \"hover\"\nduration = 2.0\n\
                            [[mission]]\ntype = \"land\"\n";

    /// [`BASE`], typed.
    pub fn scenario() -> Scenario {
        parse(BASE, "s.toml", &[]).unwrap()
    }

    /// [`BASE`] with `sets`, planned.
    pub fn plan(sets: &[&str]) -> Plan {
        try_plan(sets).unwrap_or_else(|e| panic!("{sets:?}: {e}"))
    }

    fn try_plan(sets: &[&str]) -> Result<Plan, ScenarioError> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        parse(BASE, "s.toml", &sets)?.plan("s.toml")
    }

    /// [`BASE`] with `sets` is accepted.
    pub fn accepted(sets: &[&str]) {
        plan(sets);
    }

    /// [`BASE`] with `sets` is refused for `key`, saying `says`; returns the
    /// error.
    pub fn refused(sets: &[&str], key: &str, says: &str) -> ScenarioError {
        let e = match try_plan(sets) {
            Ok(_) => panic!("{sets:?} was accepted"),
            Err(e) => e,
        };
        assert_eq!(e.key(), Some(key), "{sets:?}: {e}");
        assert!(
            e.to_string().contains(says),
            "{sets:?}: `{says}` not in: {e}"
        );
        e
    }

    /// A scenario whose mission is the one segment `segment` (TOML keys).
    fn one_segment(segment: &str) -> String {
        format!("name = \"m\"\n[[mission]]\n{segment}\n")
    }

    /// The guidance mission of the one segment `segment`.
    pub fn plan_mission(segment: &str) -> quad_sim::setup::RunMission {
        let text = one_segment(segment);
        parse(&text, "m.toml", &[])
            .and_then(|s| s.plan("m.toml"))
            .unwrap_or_else(|e| panic!("{segment}: {e}"))
            .setup
            .mission
    }

    /// The one segment `segment` is refused (by the schema or the
    /// validation) for `key`, saying `says`.
    pub fn refused_mission(segment: &str, key: &str, says: &str) -> ScenarioError {
        let text = one_segment(segment);
        let e = match parse(&text, "m.toml", &[]).and_then(|s| s.plan("m.toml")) {
            Ok(_) => panic!("{segment} was accepted"),
            Err(e) => e,
        };
        assert_eq!(e.key(), Some(key), "{segment}: {e}");
        assert!(
            e.to_string().contains(says),
            "{segment}: `{says}` not in: {e}"
        );
        e
    }
}

#[cfg(test)]
mod tests {
    //! The scenario's name names a folder.

    use super::testing::{accepted, refused};

    /// Issue 28, item 9: each of these overflowed the state in one step
    /// (NaN rows, then a run stopped as diverged); they are refused up
    /// front, by TOML key, saying the range. Extreme values of their class
    /// (the other vectors of the state, wind and forces, the vehicle's
    /// parameters) alike.
    #[test]
    fn inputs_that_overflow_the_state_in_one_step_are_refused_with_their_range() {
        let gust = |peak: &str| {
            format!("wind.gust=[{{ start = 1.0, duration = 0.5, peak = [{peak}, 0.0, 0.0] }}]")
        };
        let force = |f: &str, t: &str| {
            format!("disturbance=[{{ start = 0.5, end = 1.0, force = {f}, torque = {t} }}]")
        };
        let dryden = |sigma: &str, length: &str| {
            format!("wind.dryden={{ sigma = {sigma}, length_scale = {length} }}")
        };
        let cases: Vec<(String, &str, &str)> = vec![
            (
                "wind.mean=[1e308, 1e308, 1e308]".into(),
                "wind.mean[0]",
                "±100 m/s",
            ),
            (
                "wind.mean=[0.0, 0.0, -101.0]".into(),
                "wind.mean[2]",
                "±100 m/s",
            ),
            (gust("1e308"), "wind.gust[0].peak[0]", "±100 m/s"),
            (
                force("[1e308, 0.0, 0.0]", "[0.0, 0.0, 0.0]"),
                "disturbance[0].force[0]",
                "±1e4 N",
            ),
            (
                force("[0.0, 0.0, 0.0]", "[0.0, -1e308, 0.0]"),
                "disturbance[0].torque[1]",
                "±1e3 N·m",
            ),
            (
                "initial.velocity=[1e308, 1e308, 1e308]".into(),
                "initial.velocity[0]",
                "±100 m/s",
            ),
            (
                "initial.body_rate=[0.0, 0.0, 1e308]".into(),
                "initial.body_rate[2]",
                "±100 rad/s",
            ),
            (
                "initial.position=[1e308, 0.0, 1.0]".into(),
                "initial.position[0]",
                "±1e6 m",
            ),
            (
                "vehicle.air_density=1e308".into(),
                "vehicle.air_density",
                "to 100 kg/m³",
            ),
            (
                "vehicle.drag_area=1e30".into(),
                "vehicle.drag_area",
                "to 100 m²",
            ),
            (
                "vehicle.mass=1e-308".into(),
                "vehicle.mass",
                "from 0.001 kg",
            ),
            (
                "vehicle.ground_effect_max_gain=1e30".into(),
                "vehicle.ground_effect_max_gain",
                "from 1 to 10",
            ),
            (
                "vehicle.motor_time_constant=1e-308".into(),
                "vehicle.motor_time_constant",
                "from 1e-4 s",
            ),
            // Sane for the model, but faster than the plant step.
            (
                "vehicle.motor_time_constant=2e-4".into(),
                "vehicle.motor_time_constant",
                "half of sim.plant_dt, 0.0005 s",
            ),
            (
                dryden("[1e308, 1.0, 1.0]", "[200.0, 200.0, 50.0]"),
                "wind.dryden.sigma[0]",
                "0 to 50 m/s",
            ),
            (
                dryden("[1.0, 1.0, 1.0]", "[200.0, 1e-308, 50.0]"),
                "wind.dryden.length_scale[1]",
                "0.1 m to 1e5 m",
            ),
            (
                "wind.dryden={ wind_speed_20ft = 1e308, altitude = 10.0 }".into(),
                "wind.dryden.wind_speed_20ft",
                "0 to 50 m/s",
            ),
        ];
        for (set, key, range) in &cases {
            let e = refused(&[set], key, range);
            // Short numbers, not 309 digits.
            assert!(!e.to_string().contains("00000000000000000000"), "{e}");
        }
        accepted(&[
            "wind.mean=[100.0, -100.0, 5.0]",
            "initial.velocity=[10.0, 0.0, -2.0]",
            "vehicle.motor_time_constant=0.02",
            "vehicle.air_density=0.9",
            &force("[5.0, 0.0, 0.0]", "[0.0, 0.1, 0.0]"),
            &dryden("[1.0, 1.0, 0.5]", "[200.0, 200.0, 50.0]"),
        ]);
    }

    #[test]
    fn the_name_is_a_folder_name() {
        refused(&["name=\"\""], "name", "non-empty");
        refused(&["name=\"a/b\""], "name", "path separators");
        refused(&["name=\"..\""], "name", "path separators");
        // Issue 28, item 17: `check` passed it, `run` failed.
        refused(&["name=\"x\\u0000y\""], "name", "control characters");
        refused(&["name=\"a\\nb\""], "name", "control characters");
        accepted(&["name=\"a b\""]);
    }
}

#[cfg(test)]
#[path = "flight_tests.rs"]
mod flight_tests;
