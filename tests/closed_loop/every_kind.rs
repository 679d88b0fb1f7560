//! Every controller kind flies every shipped scenario and passes its
//! criteria (docs/comparison.md's tuning rule makes the baselines meet
//! them), with the scenario's own `[controller.model]` kept.

use crate::common::scenario_path;
use quad_scenario as scenario;

#[test]
fn every_shipped_scenario_passes_with_every_controller_kind() {
    let dir = scenario_path("x").parent().unwrap().to_path_buf();
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml")
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for kind in ["smc", "pid", "se3"] {
        for name in &names {
            let sets = vec![format!("controller.kind=\"{kind}\"")];
            let plan =
                scenario::plan_file(&scenario_path(name), &sets).unwrap_or_else(|e| panic!("{e}"));
            let e = plan.fly(|_| {}).unwrap().evaluation;
            assert!(
                e.passed,
                "{name} with {kind}: {} {:?}",
                e.termination, e.failures
            );
        }
    }
}
