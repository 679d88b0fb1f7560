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
}

impl Scenario {
    /// Validates the scenario and builds the run. `origin` names it in
    /// errors.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Invalid`] naming the first invalid key.
    pub fn plan(&self, origin: &str) -> Result<Plan, ScenarioError> {
        self.plan_in(&Context {
            origin,
            spans: None,
        })
    }

    /// [`Scenario::plan`], with the errors located in the file `spans`
    /// indexes.
    pub(crate) fn plan_located(&self, origin: &str, spans: &Spans) -> Result<Plan, ScenarioError> {
        self.plan_in(&Context {
            origin,
            spans: Some(spans),
        })
    }

    fn plan_in(&self, cx: &Context) -> Result<Plan, ScenarioError> {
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
        let timing = timing::timing(cx, &self.sim, &self.output)?;
        let plant = vehicle::vehicle(cx, &self.vehicle)?;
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

    #[test]
    fn the_name_is_a_folder_name() {
        refused(&["name=\"\""], "name", "non-empty");
        refused(&["name=\"a/b\""], "name", "path separators");
        refused(&["name=\"..\""], "name", "path separators");
        accepted(&["name=\"a b\""]);
    }
}

#[cfg(test)]
#[path = "flight_tests.rs"]
mod flight_tests;
