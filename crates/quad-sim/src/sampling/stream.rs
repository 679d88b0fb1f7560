//! Deterministic seeds and samples: every run's seed and parameter values
//! are a pure function of the master seed and the run index, so the results
//! do not depend on the number of threads or the order runs finish in.

/// The splitmix64 finaliser (Steele, Lea, Flood 2014).
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of stream `stream` of run `index` under `master`.
fn derive(master: u64, index: u64, stream: u64) -> u64 {
    splitmix64(splitmix64(master) ^ splitmix64(index.wrapping_mul(2).wrapping_add(stream)))
}

/// The `sim.seed` of run `index`: 63 bits, so that it is a valid TOML
/// integer (`--set sim.seed=<n>`).
pub fn run_seed(master: u64, index: usize) -> u64 {
    derive(master, index as u64, 0) & (i64::MAX as u64)
}

/// A small splitmix64 generator: the random stream of one run.
#[derive(Clone, Debug)]
pub struct Stream {
    state: u64,
}

impl Stream {
    /// The parameter stream of run `index` under `master`.
    pub fn for_run(master: u64, index: usize) -> Self {
        Self {
            state: derive(master, index as u64, 1),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        splitmix64(self.state)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_distinct_and_valid_toml_integers() {
        let seeds: std::collections::HashSet<u64> = (0..1000).map(|i| run_seed(42, i)).collect();
        assert_eq!(seeds.len(), 1000);
        assert!(seeds.iter().all(|&s| s <= i64::MAX as u64));
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
    }

    #[test]
    fn normal_has_roughly_unit_moments() {
        let mut s = Stream::for_run(7, 3);
        let xs: Vec<f64> = (0..20000).map(|_| s.normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }
}
