//! The Dryden filters against their closed forms: variances, correlation
//! times and exact discretisation; seeds, zero axes and configuration errors.

use super::*;

fn config(sigma: [f64; 3], length: f64, airspeed: f64) -> DrydenConfig {
    DrydenConfig {
        sigma: Vector3::new(sigma[0], sigma[1], sigma[2]),
        length_scale: Vector3::new(length, length, length),
        airspeed,
    }
}

/// `n` samples of each axis, one per step of `dt`.
fn series(config: &DrydenConfig, seed: u64, dt: f64, n: usize) -> [Vec<f64>; 3] {
    let mut dryden = Dryden::new(config, seed).unwrap();
    let mut out = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    for _ in 0..n {
        let v = dryden.velocity_array();
        for (axis, x) in out.iter_mut().zip(v) {
            axis.push(x);
        }
        dryden.step(dt);
    }
    out
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Sample autocorrelation of a zero-mean series. NOTE: products are
/// taken from every `stride`-th start sample only; with ≥ 20 samples per
/// correlation time this loses almost no information and keeps the debug
/// build fast.
struct Autocorrelation<'a> {
    x: &'a [f64],
    stride: usize,
    var: f64,
}

impl<'a> Autocorrelation<'a> {
    fn new(x: &'a [f64], stride: usize) -> Self {
        let var = Self::mean_product(x, 0, stride);
        Self { x, stride, var }
    }

    fn mean_product(x: &[f64], lag: usize, stride: usize) -> f64 {
        let (mut sum, mut count) = (0.0, 0usize);
        let mut i = 0;
        while i + lag < x.len() {
            sum += x[i] * x[i + lag];
            count += 1;
            i += stride;
        }
        sum / count as f64
    }

    /// At `lag` samples.
    fn at(&self, lag: usize) -> f64 {
        Self::mean_product(self.x, lag, self.stride) / self.var
    }

    /// The smallest lag (in samples, linearly interpolated) at which the
    /// autocorrelation falls to `target`, by bisection in `[0, max_lag]`
    /// where it decreases monotonically.
    fn crossing_lag(&self, target: f64, max_lag: usize) -> f64 {
        let (mut lo, mut hi) = (0usize, max_lag);
        let (mut r_lo, mut r_hi) = (1.0, self.at(hi));
        assert!(r_hi < target);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            let r = self.at(mid);
            if r > target {
                (lo, r_lo) = (mid, r);
            } else {
                (hi, r_hi) = (mid, r);
            }
        }
        lo as f64 + (r_lo - target) / (r_lo - r_hi)
    }
}

/// Exact autocorrelation of the second-order filter, `R(τ)/σ²`.
fn second_order_closed_form(tau_over_t: f64) -> f64 {
    (1.0 - 0.5 * tau_over_t) * (-tau_over_t).exp()
}

fn check_statistics(dt: f64, time_constant: f64, n: usize, seed: u64) {
    let sigma = [1.5, 1.0, 0.5];
    let airspeed = 5.0;
    let cfg = config(sigma, time_constant * airspeed, airspeed);
    let axes = series(&cfg, seed, dt, n);
    let lag_t = time_constant / dt;
    for (i, x) in axes.iter().enumerate() {
        let s = std_dev(x);
        let target = if i == 0 {
            (-1.0f64).exp()
        } else {
            second_order_closed_form(1.0)
        };
        let r = Autocorrelation::new(x, (lag_t / 20.0).max(1.0) as usize);
        let crossing = r.crossing_lag(target, (3.0 * lag_t) as usize) / lag_t;
        let r_half = r.at((0.5 * lag_t) as usize);
        let r_half_exact = if i == 0 {
            (-0.5f64).exp()
        } else {
            second_order_closed_form(0.5)
        };
        std::println!(
            "dt {dt} T {time_constant} axis {i}: σ̂/σ = {:.4}, crossing lag / T = {crossing:.4}, \
             R(T/2) = {r_half:.4} (exact {r_half_exact:.4})",
            s / sigma[i]
        );
        assert!((s / sigma[i] - 1.0).abs() < 0.1, "axis {i}: σ̂ = {s}");
        assert!(
            (crossing - 1.0).abs() < 0.1,
            "axis {i}: crossing {crossing}"
        );
    }
}

#[test]
fn dryden_has_configured_sigma_and_correlation_time_at_1ms() {
    check_statistics(0.001, 0.05, 1_000_000, 8);
}

#[test]
fn dryden_has_configured_sigma_and_correlation_time_at_10ms() {
    check_statistics(0.01, 1.0, 1_000_000, 7);
}

/// The discrete model's exact autocovariance `C Φᵏ P Cᵀ` (P the
/// stationary covariance) equals the continuous closed form at every
/// lag, and P is stationary under the step: `Φ P Φᵀ + Q = P`.
#[test]
fn second_order_discretisation_is_exact() {
    let (dt, t) = (0.004, 0.7);
    let c = coefficients(&[t, t, t], dt);
    let p = [[1.0, 0.5], [0.5, 0.5]];
    let phi = [[c.phi[0], 0.0], [c.phi21[0], c.phi[0]]];
    let [l11, l21, l22] = c.chol[0];
    let q = [[l11 * l11, l11 * l21], [l11 * l21, l21 * l21 + l22 * l22]];
    let mul = |a: [[f64; 2]; 2], b: [[f64; 2]; 2]| {
        let mut r = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
            }
        }
        r
    };
    let phi_t = [[phi[0][0], phi[1][0]], [phi[0][1], phi[1][1]]];
    let stationary = mul(mul(phi, p), phi_t);
    for i in 0..2 {
        for j in 0..2 {
            assert!((stationary[i][j] + q[i][j] - p[i][j]).abs() < 1e-14);
        }
    }
    let out = [SQRT_3 / 2f64.sqrt(), (1.0 - SQRT_3) / 2f64.sqrt()];
    let mut phi_k_p = p;
    for k in 0..1000 {
        let r = (0..2)
            .map(|i| (0..2).map(|j| out[i] * phi_k_p[i][j] * out[j]).sum::<f64>())
            .sum::<f64>();
        let exact = second_order_closed_form(k as f64 * dt / t);
        assert!((r - exact).abs() < 1e-12, "lag {k}: {r} vs {exact}");
        phi_k_p = mul(phi, phi_k_p);
    }
    // First order: a^k = exp(-k dt / T) and a² + b² = 1.
    assert!((c.u_a * c.u_a + c.u_b * c.u_b - 1.0).abs() < 1e-15);
}

#[test]
fn gamma_p_series_and_direct_forms_agree() {
    for n in 1..=3 {
        for &x in &[1e-6, 1e-3, 0.1, 0.5, 0.999_999] {
            let mut term = 1.0;
            let mut sum = 0.0;
            for k in 0..n {
                if k > 0 {
                    term *= x / f64::from(k);
                }
                sum += term;
            }
            let direct = 1.0 - (-x).exp() * sum;
            let series = gamma_p(n, x);
            let tol = if x < 0.01 { 1e-6 } else { 1e-12 } * series.max(1e-300);
            assert!((direct - series).abs() <= tol.max(1e-16), "n {n} x {x}");
        }
    }
    assert!((gamma_p(3, 1e-3) / (1e-9 / 6.0) - 1.0).abs() < 1e-3);
}

#[test]
fn same_seed_gives_identical_series_and_other_seed_differs() {
    let cfg = config([1.0, 1.0, 1.0], 10.0, 5.0);
    let a = series(&cfg, 42, 0.005, 2000);
    let b = series(&cfg, 42, 0.005, 2000);
    let c = series(&cfg, 43, 0.005, 2000);
    for i in 0..3 {
        assert!(
            a[i].iter()
                .zip(&b[i])
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
        assert!(a[i].iter().zip(&c[i]).any(|(x, y)| x != y));
    }
}

#[test]
fn zero_sigma_axis_is_still_and_leaves_other_axes_unchanged() {
    let on = config([1.0, 1.0, 1.0], 10.0, 5.0);
    let off = config([1.0, 0.0, 1.0], 10.0, 5.0);
    let a = series(&on, 3, 0.002, 500);
    let b = series(&off, 3, 0.002, 500);
    assert!(b[1].iter().all(|&v| v == 0.0));
    assert_eq!(a[0], b[0]);
    assert_eq!(a[2], b[2]);
}

#[test]
fn low_altitude_model_matches_mil_f_8785c() {
    // At h = 1000 ft the model gives σ_u = σ_w and L = 1000 ft.
    let c = DrydenConfig::low_altitude(10.0, 1000.0 * FOOT, 10.0).unwrap();
    assert!((c.sigma.z - 1.0).abs() < 1e-12);
    assert!((c.sigma.x - 1.0).abs() < 1e-12);
    assert!((c.length_scale.x - 1000.0 * FOOT).abs() < 1e-9);
    assert!((c.length_scale.z - 1000.0 * FOOT).abs() < 1e-9);
    // At h = 100 ft: k = 0.2593, σ_u = σ_w / k^0.4, L_u = 100 / k^1.2 ft.
    let c = DrydenConfig::low_altitude(10.0, 100.0 * FOOT, 10.0).unwrap();
    let k: f64 = 0.177 + 0.0823;
    assert!((c.sigma.x - 1.0 / k.powf(0.4)).abs() < 1e-12);
    assert!((c.sigma.x - 1.716).abs() < 1e-3);
    assert!((c.length_scale.y / FOOT - 100.0 / k.powf(1.2)).abs() < 1e-9);
    assert!((c.length_scale.z / FOOT - 100.0).abs() < 1e-9);
    // Below 10 ft the altitude is clamped.
    let low = DrydenConfig::low_altitude(10.0, 0.0, 10.0).unwrap();
    assert!((low.length_scale.z - 10.0 * FOOT).abs() < 1e-12);
}

#[test]
fn config_errors_name_the_field() {
    let mut c = config([1.0, 1.0, 1.0], 10.0, 5.0);
    c.sigma.y = -1.0;
    let e = c.validate().unwrap_err();
    assert!(matches!(
        e,
        WindError::OutOfRange {
            field: "turbulence.sigma.y",
            ..
        }
    ));
    assert!(std::format!("{e}").contains("turbulence.sigma.y"));
    let mut c = config([1.0, 1.0, 1.0], 10.0, 5.0);
    c.length_scale.z = 0.0;
    assert!(matches!(
        c.validate(),
        Err(WindError::OutOfRange {
            field: "turbulence.length_scale.z",
            ..
        })
    ));
    let mut c = config([1.0, 1.0, 1.0], 10.0, 5.0);
    c.airspeed = f64::NAN;
    assert!(matches!(
        c.validate(),
        Err(WindError::NotFinite {
            field: "turbulence.airspeed",
            ..
        })
    ));
    assert!(matches!(
        DrydenConfig::low_altitude(-1.0, 10.0, 5.0),
        Err(WindError::OutOfRange {
            field: "wind_speed_20ft",
            ..
        })
    ));
    assert!(matches!(
        DrydenConfig::low_altitude(5.0, 10.0, 0.0),
        Err(WindError::OutOfRange {
            field: "airspeed",
            ..
        })
    ));
}

#[test]
fn hover_airspeed_is_mean_wind_speed_floored() {
    assert_eq!(
        DrydenConfig::hover_airspeed(&Vector3::new(3.0, 4.0, 0.0)),
        5.0
    );
    assert_eq!(
        DrydenConfig::hover_airspeed(&Vector3::zeros()),
        MIN_HOVER_AIRSPEED
    );
}
