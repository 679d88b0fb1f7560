//! The vehicle's surroundings: `[wind]` to quad-model's [`WindConfig`],
//! `[noise]` to its [`SensorConfig`], `[[disturbance]]` to the windows of
//! forces and torques.

use nalgebra::Vector3;
use quad_model::sensors::{Noise, SensorConfig};
use quad_model::wind::{DrydenConfig, Gust, Gusts, WindConfig, WindError};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{ChannelNoise, DisturbanceSpec, DrydenSpec, NoiseSpec, WindSpec};
use quad_sim::disturbance::Disturbance;

/// The strongest wind component accepted, m/s (mean, gust peak): beyond a
/// hurricane's 70 m/s; a wind of 1e308 overflowed the drag in one step.
pub const MAX_WIND: f64 = 100.0;
/// The largest Dryden standard deviation and 20 ft wind speed, m/s.
pub const MAX_TURBULENCE: f64 = 50.0;
/// The largest disturbance force component, N, and torque component, N·m.
pub const MAX_FORCE: f64 = 1e4;
/// See [`MAX_FORCE`].
pub const MAX_TORQUE: f64 = 1e3;

const WIND_RANGE: &str =
    "must be a finite speed within ±100 m/s (a hurricane's wind is about 70 m/s)";

/// The wind: mean, gusts, Dryden turbulence.
pub(super) fn wind(cx: &Context, w: &WindSpec) -> Result<WindConfig, ScenarioError> {
    let mean = cx.within3("wind.mean", w.mean, MAX_WIND, WIND_RANGE)?;
    let mut gusts = Gusts::EMPTY;
    for (i, g) in w.gust.iter().enumerate() {
        let key = |f: &str| format!("wind.gust[{i}].{f}");
        cx.finite(&key("start"), g.start)?;
        cx.positive(&key("duration"), g.duration)?;
        let peak = cx.within3(&key("peak"), g.peak, MAX_WIND, WIND_RANGE)?;
        gusts
            .push(Gust {
                start: g.start,
                duration: g.duration,
                peak,
            })
            .map_err(|e| wind_error(cx, &e))?;
    }
    let turbulence = match &w.dryden {
        None => None,
        Some(d) => Some(dryden(cx, d, &mean)?),
    };
    let config = WindConfig {
        mean,
        gusts,
        turbulence,
    };
    config.validate().map_err(|e| wind_error(cx, &e))?;
    Ok(config)
}

/// quad-model's refusal of the wind, under its TOML key: quad-model names
/// the fields of `WindConfig` (`mean.x`, `turbulence.sigma.z`,
/// `gusts[2].duration`), the scenario's `[wind]` tables mirror them
/// (`wind.mean[0]`, `wind.dryden.sigma[2]`, `wind.gust[2].duration`).
fn wind_error(cx: &Context, e: &WindError) -> ScenarioError {
    let vector = |f: &str| {
        f.replace(".x", "[0]")
            .replace(".y", "[1]")
            .replace(".z", "[2]")
    };
    let (key, value) = match e {
        WindError::NotFinite { field, value } | WindError::OutOfRange { field, value, .. } => {
            let field = field.replacen("turbulence.", "dryden.", 1);
            (format!("wind.{}", vector(&field)), value.to_string())
        }
        WindError::InvalidGust {
            index,
            field,
            value,
            ..
        } => (
            format!("wind.gust[{index}].{}", vector(field)),
            value.to_string(),
        ),
        WindError::TooManyGusts { .. } => ("wind.gust".to_string(), String::new()),
        _ => ("wind".to_string(), String::new()),
    };
    cx.invalid(key, value, e.to_string())
}

const TURBULENCE_RANGE: &str =
    "must be a finite speed from 0 to 50 m/s (MIL-F-8785C's severe turbulence is about 7 m/s)";

fn dryden(
    cx: &Context,
    d: &DrydenSpec,
    mean: &Vector3<f64>,
) -> Result<DrydenConfig, ScenarioError> {
    let airspeed = match d.airspeed {
        Some(v) => {
            cx.positive("wind.dryden.airspeed", v)?;
            cx.within(
                "wind.dryden.airspeed",
                v,
                1e3,
                "must be a positive speed of at most 1000 m/s",
            )?
        }
        None => DrydenConfig::hover_airspeed(mean),
    };
    let explicit = d.sigma.is_some() || d.length_scale.is_some();
    let model = d.wind_speed_20ft.is_some() || d.altitude.is_some();
    match (explicit, model) {
        (true, true) => Err(cx.invalid(
            "wind.dryden",
            "both forms",
            "give either sigma and length_scale, or wind_speed_20ft and altitude (MIL-F-8785C), not both",
        )),
        (true, false) => {
            let sigma = d.sigma.ok_or_else(|| {
                cx.missing("wind.dryden.sigma", "is required with length_scale: [σx, σy, σz] in m/s")
            })?;
            let length = d.length_scale.ok_or_else(|| {
                cx.missing("wind.dryden.length_scale", "is required with sigma: [Lx, Ly, Lz] in m")
            })?;
            for i in 0..3 {
                let sigma_key = format!("wind.dryden.sigma[{i}]");
                cx.non_negative(&sigma_key, sigma[i])?;
                cx.within(&sigma_key, sigma[i], MAX_TURBULENCE, TURBULENCE_RANGE)?;
                let length_key = format!("wind.dryden.length_scale[{i}]");
                cx.positive(&length_key, length[i])?;
                if !(0.1..=1e5).contains(&length[i]) {
                    return Err(cx.invalid(length_key, length[i], "must be from 0.1 m to 1e5 m (MIL-F-8785C gives 1.75 m to 533 m)"));
                }
            }
            Ok(DrydenConfig {
                sigma: Vector3::from(sigma),
                length_scale: Vector3::from(length),
                airspeed,
            })
        }
        (false, true) => {
            let w20 = d.wind_speed_20ft.ok_or_else(|| {
                cx.missing("wind.dryden.wind_speed_20ft", "is required with altitude (m/s, ≥ 0)")
            })?;
            let h = d.altitude.ok_or_else(|| {
                cx.missing("wind.dryden.altitude", "is required with wind_speed_20ft (m)")
            })?;
            cx.non_negative("wind.dryden.wind_speed_20ft", w20)?;
            cx.within("wind.dryden.wind_speed_20ft", w20, MAX_TURBULENCE, TURBULENCE_RANGE)?;
            cx.within("wind.dryden.altitude", h, 1e5, "must be a finite height within ±1e5 m")?;
            DrydenConfig::low_altitude(w20, h, airspeed).map_err(|e| match e {
                WindError::NotFinite { field, .. } | WindError::OutOfRange { field, .. }
                    if !field.contains('.') =>
                {
                    cx.invalid(format!("wind.dryden.{field}"), "", e.to_string())
                }
                e => wind_error(cx, &e),
            })
        }
        (false, false) => Err(cx.invalid(
            "wind.dryden",
            "{}",
            "needs sigma and length_scale, or wind_speed_20ft and altitude (MIL-F-8785C low-altitude model)",
        )),
    }
}

/// Sensor noise and bias, per channel.
pub(super) fn sensors(cx: &Context, n: &NoiseSpec) -> Result<SensorConfig, ScenarioError> {
    // NOTE: a noise of 1e308 made the measurement overflow in one step;
    // each channel's bound is far beyond any sensor's error.
    let channel = |name: &str, c: &ChannelNoise, limit: f64, unit: &str| {
        let allowed = format!("must be a finite number within ±{limit} {unit}");
        let sigma = cx.within3(&format!("noise.{name}.sigma"), c.sigma, limit, &allowed)?;
        for (i, s) in c.sigma.iter().enumerate() {
            cx.non_negative(&format!("noise.{name}.sigma[{i}]"), *s)?;
        }
        Ok::<_, ScenarioError>(Noise {
            sigma,
            bias: cx.within3(&format!("noise.{name}.bias"), c.bias, limit, &allowed)?,
        })
    };
    Ok(SensorConfig {
        position: channel("position", &n.position, 100.0, "m")?,
        velocity: channel("velocity", &n.velocity, 100.0, "m/s")?,
        attitude: channel("attitude", &n.attitude, 10.0, "rad")?,
        body_rate: channel("body_rate", &n.body_rate, 100.0, "rad/s")?,
    })
}

/// The disturbance windows, each with a positive length.
pub(super) fn disturbances(
    cx: &Context,
    list: &[DisturbanceSpec],
) -> Result<Vec<Disturbance>, ScenarioError> {
    list.iter()
        .enumerate()
        .map(|(i, d)| {
            let key = |f: &str| format!("disturbance[{i}].{f}");
            cx.finite(&key("start"), d.start)?;
            cx.finite(&key("end"), d.end)?;
            if d.end <= d.start {
                return Err(cx.invalid(
                    key("end"),
                    d.end,
                    format!("must be after disturbance[{i}].start = {} s", d.start),
                ));
            }
            Ok(Disturbance {
                start: d.start,
                end: d.end,
                force: cx.within3(
                    &key("force"),
                    d.force,
                    MAX_FORCE,
                    "must be a finite force within ±1e4 N per axis",
                )?,
                torque: cx.within3(
                    &key("torque"),
                    d.torque,
                    MAX_TORQUE,
                    "must be a finite torque within ±1e3 N·m per axis",
                )?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! Wind, noise and disturbances are refused by key.

    use super::super::testing::{accepted, refused};

    #[test]
    fn wind_mean_and_gusts() {
        refused(&["wind.mean=[nan, 0.0, 0.0]"], "wind.mean[0]", "finite");
        let gust = "wind.gust=[{ start = 1.0, duration = 0.5, peak = [1.0, 0.0, 0.0] }]";
        accepted(&[gust]);
        refused(
            &["wind.gust=[{ start = inf, duration = 0.5, peak = [1.0, 0.0, 0.0] }]"],
            "wind.gust[0].start",
            "finite",
        );
        refused(
            &["wind.gust=[{ start = 1.0, duration = 0.0, peak = [1.0, 0.0, 0.0] }]"],
            "wind.gust[0].duration",
            "positive",
        );
        refused(
            &["wind.gust=[{ start = 1.0, duration = 1.0, peak = [1.0, nan, 0.0] }]"],
            "wind.gust[0].peak[1]",
            "finite",
        );
    }

    #[test]
    fn too_many_gusts_are_refused_by_key() {
        let gust = "{ start = 1.0, duration = 0.5, peak = [1.0, 0.0, 0.0] }";
        let many = [gust; quad_model::wind::MAX_GUSTS + 1].join(", ");
        refused(&[&format!("wind.gust=[{many}]")], "wind.gust", "at most");
    }

    #[test]
    fn dryden_takes_one_of_its_two_forms() {
        accepted(&["wind.dryden={ sigma = [1.0, 1.0, 0.5], length_scale = [200.0, 200.0, 50.0] }"]);
        accepted(&["wind.dryden={ wind_speed_20ft = 5.0, altitude = 10.0 }"]);
        for (set, key, says) in [
            (
                "wind.dryden={}",
                "wind.dryden",
                "needs sigma and length_scale",
            ),
            (
                "wind.dryden={ sigma = [1.0, 1.0, 1.0], wind_speed_20ft = 5.0 }",
                "wind.dryden",
                "not both",
            ),
            (
                "wind.dryden={ sigma = [1.0, 1.0, 1.0] }",
                "wind.dryden.length_scale",
                "required",
            ),
            (
                "wind.dryden={ length_scale = [1.0, 1.0, 1.0] }",
                "wind.dryden.sigma",
                "required",
            ),
            (
                "wind.dryden={ altitude = 10.0 }",
                "wind.dryden.wind_speed_20ft",
                "required",
            ),
            (
                "wind.dryden={ wind_speed_20ft = 5.0 }",
                "wind.dryden.altitude",
                "required",
            ),
            (
                "wind.dryden={ sigma = [1.0, -1.0, 1.0], length_scale = [1.0, 1.0, 1.0] }",
                "wind.dryden.sigma[1]",
                "≥ 0",
            ),
            (
                "wind.dryden={ sigma = [1.0, 1.0, 1.0], length_scale = [1.0, 1.0, 0.0] }",
                "wind.dryden.length_scale[2]",
                "positive",
            ),
            (
                "wind.dryden={ wind_speed_20ft = -5.0, altitude = 10.0 }",
                "wind.dryden.wind_speed_20ft",
                "≥ 0",
            ),
            (
                "wind.dryden={ wind_speed_20ft = 5.0, altitude = nan }",
                "wind.dryden.altitude",
                "finite",
            ),
            (
                "wind.dryden={ wind_speed_20ft = 5.0, altitude = 10.0, airspeed = 0.0 }",
                "wind.dryden.airspeed",
                "positive",
            ),
        ] {
            refused(&[set], key, says);
        }
    }

    #[test]
    fn noise_is_finite_and_its_sigma_not_negative() {
        refused(
            &["noise.position.sigma=[0.01, -0.01, 0.01]"],
            "noise.position.sigma[1]",
            "≥ 0",
        );
        refused(
            &["noise.attitude.sigma=[nan, 0.0, 0.0]"],
            "noise.attitude.sigma[0]",
            "finite",
        );
        refused(
            &["noise.body_rate.bias=[0.0, 0.0, inf]"],
            "noise.body_rate.bias[2]",
            "finite",
        );
        accepted(&["noise.velocity={ sigma = [0.1, 0.1, 0.1], bias = [0.0, 0.0, 0.01] }"]);
    }

    #[test]
    fn disturbance_windows_end_after_they_start() {
        let d = |s: &str| format!("disturbance=[{{ {s} }}]");
        accepted(&[&d("start = 1.0, end = 2.0, force = [1.0, 0.0, 0.0]")]);
        refused(
            &[&d("start = 2.0, end = 1.0")],
            "disturbance[0].end",
            "after disturbance[0].start",
        );
        refused(
            &[&d("start = nan, end = 1.0")],
            "disturbance[0].start",
            "finite",
        );
        refused(
            &[&d("start = 0.0, end = inf")],
            "disturbance[0].end",
            "finite",
        );
        refused(
            &[&d("start = 0.0, end = 1.0, torque = [0.0, nan, 0.0]")],
            "disturbance[0].torque[1]",
            "finite",
        );
    }
}
