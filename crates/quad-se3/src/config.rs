//! Controller configuration: the controller's own model of the vehicle
//! (quad-control's [`ModelParams`]), the gains of Lee's law per unit mass
//! and inertia, the limits, the angular feed-forward, and their validation.
//! How the defaults were chosen: `docs/se3.md`.

use quad_control::{ModelParams, Real};

use crate::error::ConfigError;

/// Largest accepted gain (any unit): keeps every intermediate product finite
/// in f32.
pub const MAX_GAIN: f64 = 1.0e4;

/// Largest accepted [`Config::feedforward_time_constant`], s.
pub const MAX_TIME_CONSTANT: f64 = 1.0e3;

/// The gains of Lee's law, scaled as RotorPy's `SE3Control` scales them:
/// the position gains per unit mass (Lee's `k_x = m · position_*`,
/// `k_v = m · velocity_*`), the attitude gains per unit inertia about each
/// body axis (Lee's scalar `k_R`, `k_Ω` become `J · attitude_*`,
/// `J · rate_*`, one per axis). Each loop then behaves like
/// `ë = −k_p e − k_d ė` per unit mass or inertia: natural frequency
/// `√k_p` (rad/s), damping ratio `k_d / (2 √k_p)`.
///
/// Positive, finite, at most [`MAX_GAIN`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gains<T> {
    /// Horizontal (x, y) position gain `k_x / m`, 1/s² (default 7: 2.65
    /// rad/s, set so that the Fig. 5 step settles as the tuned SMC's,
    /// docs/comparison.md).
    pub position_xy: T,
    /// Vertical (z) position gain `k_x / m`, 1/s² (default 24: 4.9 rad/s,
    /// stiff enough to hold the altitude within 0.2 m through the 30 % mass
    /// error of scenarios/mass-uncertainty.toml, landing included).
    pub position_z: T,
    /// Horizontal velocity gain `k_v / m`, 1/s (default 4.8: damping 0.91).
    pub velocity_xy: T,
    /// Vertical velocity gain `k_v / m`, 1/s (default 8.8: damping 0.9).
    pub velocity_z: T,
    /// Roll and pitch attitude gain `k_R / Ixx`, `k_R / Iyy`, 1/s²
    /// (default 400: 20 rad/s).
    pub attitude_roll_pitch: T,
    /// Yaw attitude gain `k_R / Izz`, 1/s² (default 100: 10 rad/s).
    pub attitude_yaw: T,
    /// Roll and pitch angular-velocity gain `k_Ω / Ixx`, `k_Ω / Iyy`, 1/s
    /// (default 36: damping 0.9).
    pub rate_roll_pitch: T,
    /// Yaw angular-velocity gain `k_Ω / Izz`, 1/s (default 18: damping 0.9).
    pub rate_yaw: T,
    /// Horizontal integral gain `k_i / m` on ∫e_x dt, 1/s³, ≥ 0 (default
    /// 1; 0 is Lee et al. 2010's law, which has no integral). Not in Lee's
    /// 2010 paper: the integral of Goodarzi, Lee and Leok's "Geometric
    /// nonlinear PID control of a quadrotor UAV on SE(3)" (ECC 2013),
    /// which removes the offset a wrong model mass or a steady wind leaves.
    pub integral_xy: T,
    /// Vertical integral gain `k_i / m`, 1/s³, ≥ 0 (default 16).
    pub integral_z: T,
}

impl<T: Real> Gains<T> {
    /// The default tuning for the paper's vehicle (`docs/se3.md`): attitude
    /// 20 rad/s (roll, pitch) and 10 rad/s (yaw), position 2 rad/s (x, y) and
    /// 4 rad/s (z), every loop at damping ratio 0.9.
    pub fn tuned() -> Self {
        Self {
            position_xy: T::lit(7.0),
            position_z: T::lit(24.0),
            velocity_xy: T::lit(4.8),
            velocity_z: T::lit(8.8),
            attitude_roll_pitch: T::lit(400.0),
            attitude_yaw: T::lit(100.0),
            rate_roll_pitch: T::lit(36.0),
            rate_yaw: T::lit(18.0),
            integral_xy: T::lit(0.25),
            integral_z: T::lit(16.0),
        }
    }

    /// The gains with their field paths (`gains.position_xy`, ...), in
    /// declaration order.
    fn named(&self) -> [(&'static str, T); 8] {
        [
            ("gains.position_xy", self.position_xy),
            ("gains.position_z", self.position_z),
            ("gains.velocity_xy", self.velocity_xy),
            ("gains.velocity_z", self.velocity_z),
            ("gains.attitude_roll_pitch", self.attitude_roll_pitch),
            ("gains.attitude_yaw", self.attitude_yaw),
            ("gains.rate_roll_pitch", self.rate_roll_pitch),
            ("gains.rate_yaw", self.rate_yaw),
        ]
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
    /// The controller's model of the vehicle (mass, inertia, rotor
    /// coefficients and limits); default [`ModelParams::paper`].
    pub model: ModelParams<T>,
    /// Gains of the position and attitude laws.
    pub gains: Gains<T>,
    /// Largest angle of the desired thrust `F_des` from vertical, rad, in
    /// (0, π/2) (default 30°, as quad-smc's tuned preset; not in Lee's
    /// paper). The horizontal part of `F_des` is scaled down to meet it; the
    /// vertical part keeps priority.
    pub tilt_max: T,
    /// Least vertical thrust the position and altitude laws command in
    /// flight, as a fraction of the model's hover thrust m g, in [0, 1)
    /// (default 0.2, as quad-smc; not in Lee's paper). Keeps room for the
    /// moments when a large downward error asks for free fall, and bounds
    /// the commanded sink at (1 − ratio) g.
    pub min_thrust_ratio: T,
    /// Where the desired angular velocity Ω_d and acceleration Ω̇_d come
    /// from. `true` (default), Lee's law: in the position mode Ω_d from the
    /// change of the desired attitude R_d between outer updates (filtered
    /// with [`feedforward_time_constant`](Config::feedforward_time_constant);
    /// Ω̇_d = 0), in the attitude mode Ω_d and Ω̇_d from the set-point's
    /// Euler-angle rates and accelerations. `false`: RotorPy's
    /// `SE3Control`, the body-rate reference `[0, 0, ψ̇_d]` compared with
    /// the measured body rates as it is, and no angular acceleration
    /// feed-forward.
    pub angular_feedforward: bool,
    /// Time constant of the first-order filter of the numerical Ω_d
    /// (position mode with `angular_feedforward`), s, in [0, 1e3] (default
    /// 0.05 s, ten outer periods at 200 Hz; 0 is the raw difference, which
    /// sensor noise makes unusable: `docs/se3.md`).
    pub feedforward_time_constant: T,
    /// Bound of each axis's integral term `k_i ∫e_x dt`, m/s² per unit
    /// mass, > 0 (default 3, about 0.3 g). The integral also stops growing
    /// while the thrust or tilt limit holds the demand (anti-windup).
    pub integral_limit: T,
}

impl<T: Real> Config<T> {
    /// The paper's vehicle ([`ModelParams::paper`]) with the default gains
    /// ([`Gains::tuned`]), a 30° tilt limit, a thrust floor of 0.2 m g and
    /// Lee's angular feed-forward filtered at 0.05 s.
    pub fn tuned() -> Self {
        Self {
            model: ModelParams::paper(),
            gains: Gains::tuned(),
            tilt_max: T::lit(30.0_f64.to_radians()),
            min_thrust_ratio: T::lit(0.2),
            angular_feedforward: true,
            feedforward_time_constant: T::lit(0.05),
            integral_limit: T::lit(3.0),
        }
    }

    /// Checks every field; the first offending one is named in the error
    /// (by its Rust path, e.g. `gains.attitude_yaw`, `model.mass`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.model.validate().map_err(ConfigError::Model)?;
        let w = self.model.rotor_speed_max;
        if !((w * w).is_finite() && self.model.max_thrust().is_finite()) {
            return Err(ConfigError::OutOfRange {
                field: "model.rotor_speed_max",
                value: w.to_f64_lossy(),
                range: "speeds whose square and thrust 4 b ω_max² are finite",
            });
        }
        for (field, value) in self.gains.named() {
            if !(value.is_finite() && value > T::zero()) {
                return Err(ConfigError::GainNotPositive {
                    field,
                    value: value.to_f64_lossy(),
                });
            }
            if value > T::lit(MAX_GAIN) {
                return Err(ConfigError::GainTooLarge {
                    field,
                    value: value.to_f64_lossy(),
                });
            }
        }
        for (field, value) in [
            ("gains.integral_xy", self.gains.integral_xy),
            ("gains.integral_z", self.gains.integral_z),
        ] {
            if !(value.is_finite() && value >= T::zero() && value <= T::lit(MAX_GAIN)) {
                return Err(ConfigError::OutOfRange {
                    field,
                    value: value.to_f64_lossy(),
                    range: "[0, 1e4] 1/s³",
                });
            }
        }
        let l = self.integral_limit;
        if !(l.is_finite() && l > T::zero() && l <= T::lit(MAX_GAIN)) {
            return Err(ConfigError::OutOfRange {
                field: "integral_limit",
                value: l.to_f64_lossy(),
                range: "(0, 1e4] m/s²",
            });
        }
        let t = self.tilt_max;
        if !(t.is_finite() && t > T::zero() && t < T::FRAC_PI_2()) {
            return Err(ConfigError::OutOfRange {
                field: "tilt_max",
                value: t.to_f64_lossy(),
                range: "(0, π/2) rad",
            });
        }
        let r = self.min_thrust_ratio;
        if !(r.is_finite() && r >= T::zero() && r < T::one()) {
            return Err(ConfigError::OutOfRange {
                field: "min_thrust_ratio",
                value: r.to_f64_lossy(),
                range: "[0, 1)",
            });
        }
        let tau = self.feedforward_time_constant;
        if !(tau.is_finite() && tau >= T::zero() && tau <= T::lit(MAX_TIME_CONSTANT)) {
            return Err(ConfigError::OutOfRange {
                field: "feedforward_time_constant",
                value: tau.to_f64_lossy(),
                range: "[0, 1e3] s",
            });
        }
        Ok(())
    }
}

impl<T: Real> Default for Config<T> {
    fn default() -> Self {
        Self::tuned()
    }
}
