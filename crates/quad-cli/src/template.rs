//! `quad init --template`: the starters a new user needs, each the
//! commented starter scenario (`scenarios/starter.toml`) with its own
//! mission, initial state, duration and pass criteria. `sweep` also writes
//! a sweep file over its scenario.

use clap::ValueEnum;

/// A starter of `quad init`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Template {
    /// Take off to 1 m, hover 3 s, land (the starter as it is)
    #[default]
    Hover,
    /// Take off, fly a tour of four waypoints, land
    Waypoints,
    /// Take off, fly two laps of a 1 m circle, land
    Trajectory,
    /// The paper's Fig. 5: a 2.5 m step of the position reference in hover
    Step,
    /// The step, and a Monte Carlo sweep over it (NAME-sweep.toml)
    Sweep,
}

/// Replaces one whole line of the starter (which must hold it once).
struct Edit(&'static str, &'static str);

/// What a template changes in the starter: its lines, and the mission
/// between the first `[[mission]]` and `[wind]`.
struct Changes {
    edits: &'static [Edit],
    mission: Option<&'static str>,
}

const MISSION_START: &str = "[[mission]]\ntype = \"takeoff\"";
const MISSION_END: &str = "[wind]\n";

const HEADING: &str = "# A starter scenario, written by `quad init`: take off to 1 m, hover, land.";
const DESCRIPTION: &str = "description = \"Take-off to 1 m, hover 3 s, land\"";
const DURATION: &str = "duration = 12.0         # s, length of the run (> 0); default 10";

const STEP: &[Edit] = &[
    Edit(
        HEADING,
        "# A starter scenario, written by `quad init --template step`: the paper's\n\
         # outer-loop experiment (Fig. 5), a 2.5 m step of the position reference.",
    ),
    Edit(
        DESCRIPTION,
        "description = \"Fig. 5: a step of the position reference from hover\"",
    ),
    Edit(
        DURATION,
        "duration = 10.0         # s, length of the run (> 0); default 10",
    ),
    Edit(
        "position = [0.0, 0.0, 0.0] # m, [x, y, z], world frame (z ≥ 0); default on the ground at the origin",
        "position = [0.0, 0.0, 2.0] # m, [x, y, z], world frame (z ≥ 0); default on the ground at the origin",
    ),
    Edit(
        "rotors = \"stopped\"         # \"stopped\" (default) or \"hover\" (all at sqrt(m g / 4 b))",
        "rotors = \"hover\"           # \"stopped\" (default) or \"hover\" (all at sqrt(m g / 4 b))",
    ),
    Edit(
        "metrics_from = 0.0      # s, start of the window the metrics cover; default 0",
        "metrics_from = 1.0      # s, start of the window the metrics cover: the step; default 0",
    ),
    Edit(
        "after = 0.0             # s; default 0",
        "after = 5.0             # s: 4 s after the step; default 0",
    ),
    Edit(
        "max_position_error = 0.3 # m, distance to the position reference",
        "max_position_error = 0.1 # m, distance to the position reference",
    ),
    Edit(
        "landed = true           # the mission must end landed",
        "landed = false          # the mission must end landed",
    ),
];

impl Template {
    fn changes(self) -> Changes {
        match self {
            Template::Hover => Changes {
                edits: &[],
                mission: None,
            },
            Template::Waypoints => Changes {
                edits: &[
                    Edit(
                        HEADING,
                        "# A starter scenario, written by `quad init --template waypoints`: take\n\
                         # off to 1 m, fly a tour of four waypoints, land.",
                    ),
                    Edit(
                        DESCRIPTION,
                        "description = \"Take-off, a tour of four waypoints, landing\"",
                    ),
                    Edit(
                        DURATION,
                        "duration = 40.0         # s, length of the run (> 0); default 10",
                    ),
                ],
                mission: Some(include_str!("templates/waypoints.toml")),
            },
            Template::Trajectory => Changes {
                edits: &[
                    Edit(
                        HEADING,
                        "# A starter scenario, written by `quad init --template trajectory`: take\n\
                         # off to 1.5 m, fly two laps of a 1 m circle, land.",
                    ),
                    Edit(
                        DESCRIPTION,
                        "description = \"Take-off, two laps of a circle, landing\"",
                    ),
                    Edit(
                        DURATION,
                        "duration = 40.0         # s, length of the run (> 0); default 10",
                    ),
                ],
                mission: Some(include_str!("templates/trajectory.toml")),
            },
            Template::Step | Template::Sweep => Changes {
                edits: STEP,
                mission: Some(include_str!("templates/step.toml")),
            },
        }
    }

    /// Every template, in the order `--list` prints them.
    pub const ALL: [Template; 5] = [
        Template::Hover,
        Template::Waypoints,
        Template::Trajectory,
        Template::Step,
        Template::Sweep,
    ];

    /// The template's name, as `--template` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Template::Hover => "hover",
            Template::Waypoints => "waypoints",
            Template::Trajectory => "trajectory",
            Template::Step => "step",
            Template::Sweep => "sweep",
        }
    }

    /// The one-line summary `quad init --list` prints.
    pub fn about(self) -> String {
        self.to_possible_value()
            .and_then(|v| v.get_help().map(ToString::to_string))
            .unwrap_or_default()
    }

    /// `starter` (the starter scenario, its name and controller set) with
    /// this template's changes.
    ///
    /// # Panics
    ///
    /// When a change's line is not in the starter once (a test checks
    /// every template).
    pub fn apply(self, starter: &str) -> String {
        let changes = self.changes();
        let mut text = starter.to_string();
        for Edit(from, to) in changes.edits {
            assert_eq!(
                text.lines().filter(|l| l == from).count(),
                1,
                "the starter has the line {from:?} once"
            );
            text = text.replacen(from, to, 1);
        }
        if let Some(mission) = changes.mission {
            let start = text.find(MISSION_START).expect("the starter's mission");
            let end = text.find(MISSION_END).expect("the starter's [wind]");
            text = format!("{}{mission}{}", &text[..start], &text[end..]);
        }
        text
    }

    /// The sweep file of `--template sweep` over the scenario file
    /// `scenario` (its file name, beside the sweep file), named `name`.
    pub fn sweep(self, name: &str, scenario: &str) -> Option<String> {
        (self == Template::Sweep).then(|| {
            let quote = |s: &str| toml::Value::String(s.to_string()).to_string();
            include_str!("templates/sweep.toml")
                .replacen("name = \"NAME\"", &format!("name = {}", quote(name)), 1)
                .replacen(
                    "scenario = \"SCENARIO\"",
                    &format!("scenario = {}", quote(scenario)),
                    1,
                )
                .replace("SCENARIO", scenario)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quad_sim::controller::ControllerKind;

    #[test]
    fn every_template_plans_for_every_controller_and_names_itself() {
        for template in Template::ALL {
            assert_eq!(
                template.to_possible_value().unwrap().get_name(),
                template.name()
            );
            assert!(!template.about().is_empty());
            for kind in ControllerKind::ALL {
                let text = template.apply(&crate::init::starter_for("x", kind));
                let plan = quad_scenario::Document::parse(&text, "x.toml")
                    .and_then(|d| d.plan())
                    .unwrap_or_else(|e| panic!("{} {kind}: {e}", template.name()));
                assert_eq!(plan.setup.controller.kind(), kind);
                // Each template has its own mission (but the starter's own).
                if template != Template::Hover {
                    assert_ne!(text, crate::init::starter_for("x", kind));
                }
            }
        }
    }

    #[test]
    fn the_sweep_template_names_its_scenario() {
        let text = Template::Sweep.sweep("x-sweep", "x.toml").unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(table["sweep"]["scenario"].as_str(), Some("x.toml"));
        assert_eq!(table["sweep"]["name"].as_str(), Some("x-sweep"));
        assert!(Template::Step.sweep("x", "x.toml").is_none());
    }
}
