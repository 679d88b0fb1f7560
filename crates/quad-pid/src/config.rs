//! Controller configuration: the controller's own model of the vehicle
//! (quad-control's [`ModelParams`]), the gains of the cascade, the limits,
//! and their validation. How each default was chosen: `docs/pid.md`.

use quad_control::{ModelParams, Real};

pub use crate::error::ConfigError;

/// Largest accepted gain (any unit): keeps every intermediate product finite
/// in f32.
pub const MAX_GAIN: f64 = 1.0e4;

/// Largest accepted speed, rate or time constant (m/s, rad/s, s): far beyond
/// any vehicle, small enough that their squares stay finite in f32.
pub const MAX_LIMIT: f64 = 1.0e4;

/// One PID axis: `out = p·e + i·∫e dt − d·ẏ` with `e = y_sp − y` and the
/// derivative `ẏ` of the *measured* signal (first-order filtered, see
/// [`Config::derivative_time_constant`]), the integral clamped to
/// `±integral_limit`. Units depend on the loop (see [`Gains`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pid<T> {
    /// Proportional gain, output per unit of error (> 0).
    pub p: T,
    /// Integral gain, output per unit of error and second (≥ 0; 0 switches
    /// the integrator off).
    pub i: T,
    /// Derivative gain on the measured signal, output per unit of the
    /// signal's rate (≥ 0).
    pub d: T,
    /// Bound of the integral term `i·∫e dt`, in the output's unit (≥ 0).
    pub integral_limit: T,
}

impl<T: Real> Pid<T> {
    /// An axis from `f64` literals: `(p, i, d, integral_limit)`.
    pub fn new(p: f64, i: f64, d: f64, integral_limit: f64) -> Self {
        Self {
            p: T::lit(p),
            i: T::lit(i),
            d: T::lit(d),
            integral_limit: T::lit(integral_limit),
        }
    }
}

/// Gains of the cascade, named after PX4's parameters (docs/pid.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gains<T> {
    /// Horizontal position P, 1/s: velocity set-point per metre of error
    /// (PX4 `MPC_XY_P`). Default 1.1 1/s (the tuned SMC's Fig. 5 settling, docs/comparison.md).
    pub position_xy: T,
    /// Vertical position P, 1/s (PX4 `MPC_Z_P`). Default 3.0 1/s.
    pub position_z: T,
    /// Horizontal velocity PID, acceleration per velocity error: `p` 1/s,
    /// `i` 1/s², `d` dimensionless (m/s² per m/s² of measured acceleration),
    /// `integral_limit` m/s² (PX4 `MPC_XY_VEL_P_ACC`, `_I_ACC`, `_D_ACC`).
    /// Default p 3.0, i 0.4, d 0, limit 3 m/s².
    pub velocity_xy: Pid<T>,
    /// Vertical velocity PID, same units (PX4 `MPC_Z_VEL_P_ACC`, `_I_ACC`,
    /// `_D_ACC`). Default p 8.0, i 8.0, d 0, limit 5 m/s² (with
    /// `position_z`, the smallest with which the 30 % mass error of
    /// `scenarios/mass-uncertainty.toml` passes, docs/comparison.md).
    pub velocity_z: Pid<T>,
    /// Roll attitude P, 1/s: body rate per radian of error (PX4
    /// `MC_ROLL_P`). Default 6.5 1/s.
    pub roll: T,
    /// Pitch attitude P, 1/s (PX4 `MC_PITCH_P`). Default 6.5 1/s.
    pub pitch: T,
    /// Yaw attitude P, 1/s (PX4 `MC_YAW_P`), ≥ 0. Its ratio to the mean of
    /// `roll` and `pitch` (at most 1) is the yaw weight of the reduced
    /// attitude law. Default 2.8 1/s.
    pub yaw: T,
    /// Roll-rate PID, angular acceleration per rate error (the torque is
    /// this times the model's inertia): `p` 1/s, `i` 1/s², `d` dimensionless
    /// (rad/s² per rad/s² of measured angular acceleration), `integral_limit`
    /// rad/s² (PX4 `MC_ROLLRATE_P`, `_I`, `_D`, `MC_RR_INT_LIM`, physical
    /// instead of normalised). Default p 25, i 20, d 0, limit 40 rad/s².
    pub roll_rate: Pid<T>,
    /// Pitch-rate PID, same units (PX4 `MC_PITCHRATE_*`, `MC_PR_INT_LIM`).
    /// Default p 25, i 20, d 0, limit 40 rad/s².
    pub pitch_rate: Pid<T>,
    /// Yaw-rate PID, same units (PX4 `MC_YAWRATE_*`, `MC_YR_INT_LIM`).
    /// Default p 12, i 3, d 0, limit 4 rad/s².
    pub yaw_rate: Pid<T>,
}

impl<T: Real> Gains<T> {
    /// The default tuning for the paper's vehicle with the inner loop at
    /// 1 kHz and the outer at 200 Hz: rate loops 25 rad/s (yaw 12 rad/s),
    /// attitude 6.5 1/s (PX4's defaults; critically damped with the rate
    /// loop), velocity 3 1/s horizontal and 8 1/s vertical, position
    /// 1.1 1/s horizontal and 3 1/s vertical, D terms off. Derivation and
    /// the closed-loop table generated from these values: docs/pid.md.
    ///
    /// The figures stated on the fields above, checked:
    ///
    /// ```
    /// let g = quad_pid::Gains::<f64>::tuned();
    /// assert_eq!((g.position_xy, g.position_z), (1.1, 3.0));
    /// assert_eq!((g.velocity_xy.p, g.velocity_xy.i, g.velocity_xy.integral_limit), (3.0, 0.4, 3.0));
    /// assert_eq!((g.velocity_z.p, g.velocity_z.i, g.velocity_z.integral_limit), (8.0, 8.0, 5.0));
    /// assert_eq!((g.roll, g.pitch, g.yaw), (6.5, 6.5, 2.8));
    /// assert_eq!((g.roll_rate.p, g.roll_rate.i, g.roll_rate.integral_limit), (25.0, 20.0, 40.0));
    /// assert_eq!((g.pitch_rate.p, g.pitch_rate.i, g.pitch_rate.integral_limit), (25.0, 20.0, 40.0));
    /// assert_eq!((g.yaw_rate.p, g.yaw_rate.i, g.yaw_rate.integral_limit), (12.0, 3.0, 4.0));
    /// ```
    pub fn tuned() -> Self {
        Self {
            position_xy: T::lit(1.1),
            position_z: T::lit(3.0),
            velocity_xy: Pid::new(3.0, 0.4, 0.0, 3.0),
            velocity_z: Pid::new(8.0, 8.0, 0.0, 5.0),
            roll: T::lit(6.5),
            pitch: T::lit(6.5),
            yaw: T::lit(2.8),
            roll_rate: Pid::new(25.0, 20.0, 0.0, 40.0),
            pitch_rate: Pid::new(25.0, 20.0, 0.0, 40.0),
            yaw_rate: Pid::new(12.0, 3.0, 0.0, 4.0),
        }
    }
}

impl<T: Real> Default for Gains<T> {
    fn default() -> Self {
        Self::tuned()
    }
}

/// Everything [`crate::Controller::new`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<T> {
    /// The controller's model of the vehicle (mass, inertia, rotor limits).
    pub model: ModelParams<T>,
    /// Gains of the cascade.
    pub gains: Gains<T>,
    /// Largest angle of the thrust vector from the vertical the position
    /// loop may ask for, rad, in (0, π/2) (PX4 `MPC_TILTMAX_AIR`; default
    /// 30°, as quad-smc's presets).
    pub tilt_max: T,
    /// Largest horizontal speed the position loop asks for, m/s (> 0; PX4
    /// `MPC_XY_VEL_MAX`; default 5 m/s, PX4's `MPC_XY_CRUISE`).
    pub max_horizontal_speed: T,
    /// Largest vertical speed, up or down, m/s (> 0; PX4 `MPC_Z_VEL_MAX_UP`,
    /// `_DN`; default 3 m/s).
    pub max_vertical_speed: T,
    /// Largest roll and pitch rate set-point, rad/s (> 0; PX4
    /// `MC_ROLLRATE_MAX`, `MC_PITCHRATE_MAX`; default 220°/s = 3.84 rad/s).
    pub max_roll_pitch_rate: T,
    /// Largest yaw rate set-point, rad/s (> 0; PX4 `MC_YAWRATE_MAX`;
    /// default 200°/s = 3.49 rad/s).
    pub max_yaw_rate: T,
    /// Least collective thrust in flight, as a fraction of the model's hover
    /// thrust m g, in [0, 1) (PX4 `MPC_THR_MIN`; default 0.2, as quad-smc):
    /// keeps room in the rotors for the roll and pitch torques while sinking.
    pub min_thrust_ratio: T,
    /// Time constant of the first-order low-pass filter of the D terms
    /// (measured acceleration and angular acceleration), s, ≥ 0 (0 is the raw
    /// finite difference; default 0.01 s, a 16 Hz corner).
    pub derivative_time_constant: T,
    /// Use the reference's velocity, acceleration and yaw rate (position
    /// mode), vertical rate and acceleration and Euler-angle rates (attitude
    /// mode) as feed-forward (true, the default), or ignore them (false).
    pub feedforward: bool,
}

impl<T: Real> Config<T> {
    /// Table 1 model ([`ModelParams::paper`]) with [`Gains::tuned`] and the
    /// limits documented on each field.
    pub fn tuned() -> Self {
        Self {
            model: ModelParams::paper(),
            gains: Gains::tuned(),
            tilt_max: T::lit(30.0_f64.to_radians()),
            max_horizontal_speed: T::lit(5.0),
            max_vertical_speed: T::lit(3.0),
            max_roll_pitch_rate: T::lit(220.0_f64.to_radians()),
            max_yaw_rate: T::lit(200.0_f64.to_radians()),
            min_thrust_ratio: T::lit(0.2),
            derivative_time_constant: T::lit(0.01),
            feedforward: true,
        }
    }

    /// Checks every field; the first offending one is named in the error by
    /// its Rust path (`gains.roll_rate.p`, `model.mass`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.model.validate().map_err(ConfigError::Model)?;
        let g = &self.gains;
        gain("gains.position_xy", g.position_xy, true)?;
        gain("gains.position_z", g.position_z, true)?;
        pid(
            [
                "gains.velocity_xy.p",
                "gains.velocity_xy.i",
                "gains.velocity_xy.d",
                "gains.velocity_xy.integral_limit",
            ],
            &g.velocity_xy,
        )?;
        pid(
            [
                "gains.velocity_z.p",
                "gains.velocity_z.i",
                "gains.velocity_z.d",
                "gains.velocity_z.integral_limit",
            ],
            &g.velocity_z,
        )?;
        gain("gains.roll", g.roll, true)?;
        gain("gains.pitch", g.pitch, true)?;
        gain("gains.yaw", g.yaw, false)?;
        pid(
            [
                "gains.roll_rate.p",
                "gains.roll_rate.i",
                "gains.roll_rate.d",
                "gains.roll_rate.integral_limit",
            ],
            &g.roll_rate,
        )?;
        pid(
            [
                "gains.pitch_rate.p",
                "gains.pitch_rate.i",
                "gains.pitch_rate.d",
                "gains.pitch_rate.integral_limit",
            ],
            &g.pitch_rate,
        )?;
        pid(
            [
                "gains.yaw_rate.p",
                "gains.yaw_rate.i",
                "gains.yaw_rate.d",
                "gains.yaw_rate.integral_limit",
            ],
            &g.yaw_rate,
        )?;
        let t = self.tilt_max;
        if !(t.is_finite() && t > T::zero() && t < T::FRAC_PI_2()) {
            return Err(ConfigError::OutOfRange {
                field: "tilt_max",
                value: t.to_f64_lossy(),
                range: "(0, π/2) rad",
            });
        }
        limit("max_horizontal_speed", self.max_horizontal_speed, true)?;
        limit("max_vertical_speed", self.max_vertical_speed, true)?;
        limit("max_roll_pitch_rate", self.max_roll_pitch_rate, true)?;
        limit("max_yaw_rate", self.max_yaw_rate, true)?;
        let r = self.min_thrust_ratio;
        if !(r.is_finite() && r >= T::zero() && r < T::one()) {
            return Err(ConfigError::OutOfRange {
                field: "min_thrust_ratio",
                value: r.to_f64_lossy(),
                range: "[0, 1)",
            });
        }
        limit(
            "derivative_time_constant",
            self.derivative_time_constant,
            false,
        )?;
        Ok(())
    }
}

impl<T: Real> Default for Config<T> {
    fn default() -> Self {
        Self::tuned()
    }
}

/// `value` finite and > 0 (`positive`) or ≥ 0, and at most `max`.
fn bounded<T: Real>(
    field: &'static str,
    value: T,
    positive: bool,
    max: f64,
) -> Result<(), ConfigError> {
    let v = value.to_f64_lossy();
    if positive && !(value.is_finite() && value > T::zero()) {
        return Err(ConfigError::NotPositive { field, value: v });
    }
    if !(value.is_finite() && value >= T::zero()) {
        return Err(ConfigError::Negative { field, value: v });
    }
    if value > T::lit(max) {
        return Err(ConfigError::TooLarge {
            field,
            value: v,
            max,
        });
    }
    Ok(())
}

fn gain<T: Real>(field: &'static str, value: T, positive: bool) -> Result<(), ConfigError> {
    bounded(field, value, positive, MAX_GAIN)
}

fn limit<T: Real>(field: &'static str, value: T, positive: bool) -> Result<(), ConfigError> {
    bounded(field, value, positive, MAX_LIMIT)
}

/// `p` > 0, `i`, `d` ≥ 0 (all ≤ [`MAX_GAIN`]), `integral_limit` ≥ 0
/// (≤ [`MAX_GAIN`] too: an acceleration no vehicle reaches).
fn pid<T: Real>(fields: [&'static str; 4], pid: &Pid<T>) -> Result<(), ConfigError> {
    gain(fields[0], pid.p, true)?;
    gain(fields[1], pid.i, false)?;
    gain(fields[2], pid.d, false)?;
    gain(fields[3], pid.integral_limit, false)
}
