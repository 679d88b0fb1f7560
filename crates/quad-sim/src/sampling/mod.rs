//! Deterministic sampling, below both the sweeps and the RL envs: the
//! seeds and random streams of a run ([`stream`]: a pure function of a
//! master seed and an index) and the laws a value is drawn from ([`Law`]).

pub mod stream;

pub use stream::{Stream, run_seed, splitmix64};

/// How a parameter's values are chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    /// Uniform in `[low, high]`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Gaussian.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (≥ 0).
        std: f64,
    },
    /// Log-uniform in `[low, high]`, `0 < low`.
    LogUniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Every listed value.
    Grid(Vec<f64>),
}

impl Law {
    /// A value the scenario is checked with at load time.
    pub fn representative(&self) -> f64 {
        match self {
            Law::Uniform { low, high } => 0.5 * (low + high),
            Law::Normal { mean, .. } => *mean,
            Law::LogUniform { low, high } => (low * high).sqrt(),
            Law::Grid(v) => v[0],
        }
    }

    /// A draw from `stream` (not for grids, whose values are enumerated).
    pub fn draw(&self, stream: &mut Stream) -> f64 {
        match *self {
            Law::Uniform { low, high } => (low + stream.unit() * (high - low)).clamp(low, high),
            Law::Normal { mean, std } => mean + std * stream.normal(),
            Law::LogUniform { low, high } => {
                let (a, b) = (low.ln(), high.ln());
                (a + stream.unit() * (b - a)).exp().clamp(low, high)
            }
            Law::Grid(_) => unreachable!("grid values are not drawn"),
        }
    }
}
