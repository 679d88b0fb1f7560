//! Helpers shared by the controller tests.

use quad_control::{Measurement, Real};
use quad_smc::{Config, Controller};

/// Level, at rest, at `position`.
pub fn at_rest<T: Real>(position: [f64; 3]) -> Measurement<T> {
    Measurement {
        position: position.map(T::lit),
        ..Measurement::default()
    }
}

pub fn controller<T: Real>(config: Config<T>) -> Controller<T> {
    Controller::new(config).expect("valid config")
}

pub fn f<T: Real>(x: T) -> f64 {
    x.to_f64_lossy()
}
