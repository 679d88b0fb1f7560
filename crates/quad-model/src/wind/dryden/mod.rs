//! Dryden turbulence, MIL-F-8785C / MIL-HDBK-1797 form, sampled exactly.
//!
//! # Filters
//!
//! With `T = L / V` (s), unit white noise in and velocity (m/s) out:
//!
//! ```text
//! H_u(s)   = σ_u sqrt(2 L_u / (π V)) / (1 + T_u s)
//! H_v,w(s) = σ   sqrt(L / (π V)) (1 + √3 T s) / (1 + T s)²
//! ```
//!
//! whose outputs have variance σ² and autocorrelations
//!
//! ```text
//! R_u(τ)   / σ_u² = exp(-τ / T)
//! R_v,w(τ) / σ²   = (1 - τ / (2T)) exp(-τ / T)
//! ```
//!
//! # Axes
//!
//! NOTE: the u filter is applied along world x, v along world y and w along
//! world z. The standard defines u along the flight direction, but a hovering
//! quadrotor has none; the direction of the mean wind would be the
//! alternative. Vertical (w) is world z either way.
//!
//! # Discretisation
//!
//! Both filters are written as linear stochastic differential equations in
//! time measured in units of `T`, and each step of length `dt` is taken with
//! the *exact* transition of that equation (the state transition `Φ = e^{Ah}`
//! and the integrated noise covariance `Q = ∫₀ʰ e^{As} B Bᵀ e^{Aᵀs} ds`,
//! `h = dt / T`). The sampled series therefore has the continuous
//! autocorrelation above at every lag that is a multiple of `dt`, and the
//! variance σ², for any `dt` (not only in the limit `dt → 0`).
//!
//! - u: a unit-variance Ornstein-Uhlenbeck process, the exact AR(1)
//!   `x ← a x + sqrt(1 - a²) n` with `a = exp(-h)`.
//! - v, w: the partial fractions `(1 + √3 s)/(1 + s)² = √3/(1 + s) +
//!   (1 - √3)/(1 + s)²` give two states: `x1` the same unit OU process and
//!   `x2` that process low-passed once more by `1/(1 + s)`. The output is
//!   `σ/√2 · (√3 x1 + (1 - √3) x2)`. Stationary covariance
//!   `P = [[1, ½], [½, ½]]`, so the output variance is
//!   `σ²/2 · (3 + √3(1 - √3) + (1 - √3)²/2) = σ²`. With `B = [√2, 0]ᵀ`,
//!   `Φ = e^{-h} [[1, 0], [h, 1]]` and `Q = [[P₁, P₂/2], [P₂/2, P₃/2]]`,
//!   where `Pₙ = P(n, 2h)` is the regularised lower incomplete gamma
//!   function (evaluated by its series for small `h` to avoid cancellation).
//!   The noise enters through the Cholesky factor of `Q`.
//!
//! The generator starts from a draw of the stationary distribution, so the
//! series is stationary from its first sample.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use nalgebra::Vector3;

use super::{WindError, check_finite, check_positive, rng_for};

/// Lowest airspeed, m/s, that [`DrydenConfig::hover_airspeed`] returns: a
/// hovering vehicle has no airspeed of its own, so the mean wind speed is
/// used, floored here so that `T = L / V` stays finite.
pub const MIN_HOVER_AIRSPEED: f64 = 1.0;

/// One foot, m.
const FOOT: f64 = 0.3048;

/// Configuration of the Dryden turbulence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenConfig {
    /// Standard deviations `[σ_u, σ_v, σ_w]` along world x, y, z, m/s, each
    /// ≥ 0 (0 switches that axis off). Light low-altitude turbulence: about
    /// 0.5 to 1.5 m/s horizontally, a third of that vertically.
    pub sigma: Vector3<f64>,
    /// Length scales `[L_u, L_v, L_w]` along world x, y, z, m, each > 0.
    /// Low altitude: from a few metres (L_w = h) to 300 m.
    pub length_scale: Vector3<f64>,
    /// Airspeed V that converts the length scales to time constants
    /// `T = L / V`, m/s, > 0. For a hovering vehicle use the mean wind speed,
    /// floored at [`MIN_HOVER_AIRSPEED`] ([`DrydenConfig::hover_airspeed`]).
    pub airspeed: f64,
}

impl DrydenConfig {
    /// Turbulence off: σ = 0 on every axis (length scales 100 m, airspeed
    /// 1 m/s, both irrelevant).
    pub const OFF: Self = Self {
        sigma: Vector3::new(0.0, 0.0, 0.0),
        length_scale: Vector3::new(100.0, 100.0, 100.0),
        airspeed: 1.0,
    };

    /// The MIL-F-8785C low-altitude model (MIL-HDBK-1797 §B.2), from
    /// `wind_speed_20ft`, the mean wind speed 20 ft (6.1 m) above ground, m/s
    /// (≥ 0; 7.7 m/s is "light", 15.4 "moderate", 23.1 "severe"),
    /// `altitude` above ground, m, and `airspeed` V, m/s (> 0):
    ///
    /// ```text
    /// σ_w = 0.1 W20,  σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4
    /// L_w = h,        L_u = L_v = h / (0.177 + 0.000823 h)^1.2
    /// ```
    ///
    /// with h and the length scales in feet. NOTE: h is clamped to
    /// [10 ft, 1000 ft] ([3.05 m, 304.8 m]): below 10 ft the length scales
    /// vanish, and 1000 ft is the top of the low-altitude model (where it
    /// gives σ_u = σ_w and L = 1000 ft on every axis).
    pub fn low_altitude(
        wind_speed_20ft: f64,
        altitude: f64,
        airspeed: f64,
    ) -> Result<Self, WindError> {
        check_finite("wind_speed_20ft", wind_speed_20ft)?;
        if wind_speed_20ft < 0.0 {
            return Err(WindError::OutOfRange {
                field: "wind_speed_20ft",
                value: wind_speed_20ft,
                rule: "non-negative",
            });
        }
        check_finite("altitude", altitude)?;
        check_positive("airspeed", airspeed)?;
        let h_ft = (altitude / FOOT).clamp(10.0, 1000.0);
        let k = 0.177 + 0.000823 * h_ft;
        let sigma_w = 0.1 * wind_speed_20ft;
        let sigma_uv = sigma_w / libm::pow(k, 0.4);
        let l_w = h_ft * FOOT;
        let l_uv = h_ft / libm::pow(k, 1.2) * FOOT;
        let config = Self {
            sigma: Vector3::new(sigma_uv, sigma_uv, sigma_w),
            length_scale: Vector3::new(l_uv, l_uv, l_w),
            airspeed,
        };
        config.validate()?;
        Ok(config)
    }

    /// The airspeed to use for a hovering vehicle: the mean wind speed
    /// `|mean_wind|` (world frame, m/s), floored at [`MIN_HOVER_AIRSPEED`].
    pub fn hover_airspeed(mean_wind: &Vector3<f64>) -> f64 {
        let speed = mean_wind.norm();
        if speed.is_finite() && speed > MIN_HOVER_AIRSPEED {
            speed
        } else {
            MIN_HOVER_AIRSPEED
        }
    }

    /// Time constants `T = L / V` along world x, y, z, s.
    pub fn time_constant(&self) -> Vector3<f64> {
        self.length_scale / self.airspeed
    }

    /// Checks that every value is finite, σ ≥ 0, L > 0 and V > 0. Errors name
    /// the field as `turbulence.<field>.<axis>`.
    pub fn validate(&self) -> Result<(), WindError> {
        const SIGMA: [&str; 3] = [
            "turbulence.sigma.x",
            "turbulence.sigma.y",
            "turbulence.sigma.z",
        ];
        const LENGTH: [&str; 3] = [
            "turbulence.length_scale.x",
            "turbulence.length_scale.y",
            "turbulence.length_scale.z",
        ];
        for i in 0..3 {
            check_finite(SIGMA[i], self.sigma[i])?;
            if self.sigma[i] < 0.0 {
                return Err(WindError::OutOfRange {
                    field: SIGMA[i],
                    value: self.sigma[i],
                    rule: "non-negative",
                });
            }
            check_positive(LENGTH[i], self.length_scale[i])?;
        }
        check_positive("turbulence.airspeed", self.airspeed)?;
        // T = L / V must stay finite and positive.
        for (field, length) in LENGTH.into_iter().zip(self.length_scale.iter()) {
            check_positive(field, length / self.airspeed)?;
        }
        Ok(())
    }
}

impl Default for DrydenConfig {
    /// [`DrydenConfig::OFF`].
    fn default() -> Self {
        Self::OFF
    }
}

/// Step coefficients for one step length `dt`, per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coefficients {
    /// The `dt` they were computed for, s (NaN before the first step).
    dt: f64,
    /// u: `a = exp(-h)`.
    u_a: f64,
    /// u: `sqrt(1 - a²)`.
    u_b: f64,
    /// v, w: `exp(-h)` (diagonal of Φ) and `h exp(-h)` (Φ₂₁).
    phi: [f64; 2],
    phi21: [f64; 2],
    /// v, w: Cholesky factor `[l11, l21, l22]` of Q.
    chol: [[f64; 3]; 2],
}

impl Coefficients {
    const UNSET: Self = Self {
        dt: f64::NAN,
        u_a: 0.0,
        u_b: 0.0,
        phi: [0.0; 2],
        phi21: [0.0; 2],
        chol: [[0.0; 3]; 2],
    };
}

/// Dryden turbulence generator: three independent shaping filters driven by
/// a seeded ChaCha8 stream. Allocates nothing.
#[derive(Clone, Debug)]
pub struct Dryden {
    /// Output scale: `σ_u` for u, `σ/√2` for v and w, m/s.
    scale: [f64; 3],
    /// Time constants `T = L / V`, s.
    time_constant: [f64; 3],
    /// u state (unit variance).
    u: f64,
    /// v, w states `[x1, x2]` (stationary covariance `[[1, ½], [½, ½]]`).
    vw: [[f64; 2]; 2],
    coefficients: Coefficients,
    rng: ChaCha8Rng,
}

impl Dryden {
    /// A generator for `config` (validated here), seeded with `seed`; it draws
    /// from stream [`super::RNG_STREAM`] of `ChaCha8Rng::seed_from_u64(seed)`,
    /// so it is independent of the sensor noise made with the same seed. The
    /// initial state is a draw from the stationary distribution.
    pub fn new(config: &DrydenConfig, seed: u64) -> Result<Self, WindError> {
        config.validate()?;
        let t = config.time_constant();
        let mut rng = rng_for(seed);
        let u = normal(&mut rng);
        let mut vw = [[0.0; 2]; 2];
        for state in &mut vw {
            // Cholesky factor of P = [[1, ½], [½, ½]] is [[1, 0], [½, ½]].
            let n1 = normal(&mut rng);
            let n2 = normal(&mut rng);
            *state = [n1, 0.5 * n1 + 0.5 * n2];
        }
        let s = core::f64::consts::FRAC_1_SQRT_2;
        Ok(Self {
            scale: [config.sigma.x, config.sigma.y * s, config.sigma.z * s],
            time_constant: [t.x, t.y, t.z],
            u,
            vw,
            coefficients: Coefficients::UNSET,
            rng,
        })
    }

    /// The current turbulence velocity along world x, y, z, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        let [u, v, w] = self.velocity_array();
        Vector3::new(u, v, w)
    }

    fn velocity_array(&self) -> [f64; 3] {
        let mix = |x: &[f64; 2]| SQRT_3 * x[0] + (1.0 - SQRT_3) * x[1];
        [
            self.scale[0] * self.u,
            self.scale[1] * mix(&self.vw[0]),
            self.scale[2] * mix(&self.vw[1]),
        ]
    }

    /// Advances the filters by `dt`, s. Draws five normal variates per call
    /// whatever the configuration (so the stream stays aligned). A `dt` that
    /// is not finite and positive leaves the state unchanged. The step
    /// coefficients are cached and recomputed only when `dt` changes.
    pub fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        if self.coefficients.dt != dt {
            self.coefficients = coefficients(&self.time_constant, dt);
        }
        let c = &self.coefficients;
        let n = normal(&mut self.rng);
        self.u = c.u_a * self.u + c.u_b * n;
        for (i, x) in self.vw.iter_mut().enumerate() {
            let n1 = normal(&mut self.rng);
            let n2 = normal(&mut self.rng);
            let [l11, l21, l22] = c.chol[i];
            let x1 = c.phi[i] * x[0] + l11 * n1;
            let x2 = c.phi21[i] * x[0] + c.phi[i] * x[1] + l21 * n1 + l22 * n2;
            *x = [x1, x2];
        }
    }
}

const SQRT_3: f64 = 1.732_050_807_568_877_2;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

fn coefficients(time_constant: &[f64; 3], dt: f64) -> Coefficients {
    let mut c = Coefficients::UNSET;
    c.dt = dt;
    let h = dt / time_constant[0];
    c.u_a = libm::exp(-h);
    c.u_b = libm::sqrt(gamma_p(1, 2.0 * h));
    for i in 0..2 {
        let h = dt / time_constant[i + 1];
        let e = libm::exp(-h);
        c.phi[i] = e;
        c.phi21[i] = h * e;
        let q11 = gamma_p(1, 2.0 * h);
        let q21 = 0.5 * gamma_p(2, 2.0 * h);
        let q22 = 0.5 * gamma_p(3, 2.0 * h);
        let l11 = libm::sqrt(q11);
        let l21 = if l11 > 0.0 { q21 / l11 } else { 0.0 };
        let l22 = libm::sqrt((q22 - l21 * l21).max(0.0));
        c.chol[i] = [l11, l21, l22];
    }
    c
}

/// Regularised lower incomplete gamma function `P(n, x)` for a positive
/// integer `n` and `x ≥ 0`: `1 - e^{-x} Σ_{k<n} x^k/k!`. For `x < 1` it is
/// summed as `e^{-x} Σ_{k≥n} x^k/k!`, which loses nothing to cancellation
/// (`P(3, x) ≈ x³/6` for small x).
fn gamma_p(n: u32, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x < 1.0 {
        // First term x^n / n!.
        let mut term = 1.0;
        for k in 1..=n {
            term *= x / f64::from(k);
        }
        let mut sum = 0.0;
        let mut k = n;
        while term > sum * 1e-18 {
            sum += term;
            k += 1;
            term *= x / f64::from(k);
        }
        libm::exp(-x) * sum
    } else {
        let mut term = 1.0;
        let mut sum = 0.0;
        for k in 0..n {
            if k > 0 {
                term *= x / f64::from(k);
            }
            sum += term;
        }
        1.0 - libm::exp(-x) * sum
    }
}

#[cfg(test)]
mod tests;
