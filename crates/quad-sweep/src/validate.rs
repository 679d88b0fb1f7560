//! A sweep is checked when it is loaded: the base scenario with the fixed
//! overrides plans and builds, and so does each parameter's key (and the
//! boundary's key and options) with a representative value, so that no run
//! is refused for a key that cannot be set.

use super::{Sweep, SweepError};
use quad_scenario::{Document, KeyPath, ScenarioError};
use quad_sim::simulation::Simulation;

impl Sweep {
    /// Tries the base scenario (`base`, located in its file) with the fixed
    /// overrides, then with each key.
    pub(super) fn validate(&self, base: &Document) -> Result<(), SweepError> {
        let plan = base.plan()?;
        Simulation::new(plan.setup).map_err(|source| SweepError::Setup {
            origin: self.scenario_origin(),
            source,
        })?;
        let try_key = |field: String, key: &str, path: &KeyPath, value: f64| {
            let mut doc = base.clone();
            doc.set_value(path, toml::Value::Float(value))
                .and_then(|()| doc.plan())
                .map(drop)
                .map_err(|e| self.key_error(field, key, e))
        };
        for (i, p) in self.parameters.iter().enumerate() {
            try_key(
                format!("sweep.parameter[{i}].key"),
                &p.key,
                &p.path,
                p.law.representative(),
            )?;
        }
        if let Some(b) = &self.boundary {
            try_key("sweep.boundary.key".into(), &b.key, &b.path, b.from)?;
            for (i, (text, set)) in b.options.iter().zip(&b.option_sets).enumerate() {
                let mut doc = base.clone();
                doc.set(set)
                    .and_then(|()| doc.plan())
                    .map_err(|e| self.key_error(format!("sweep.boundary.options[{i}]"), text, e))?;
            }
        }
        Ok(())
    }

    fn key_error(&self, field: String, key: &str, source: ScenarioError) -> SweepError {
        SweepError::Key {
            origin: self.origin.clone(),
            field,
            key: key.to_string(),
            source: Box::new(source),
        }
    }
}
