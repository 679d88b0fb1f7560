//! Controller configuration: the controller's own model of the vehicle
//! (quad-control's [`ModelParams`]), the sliding-mode gains, the switching
//! functions, and their validation. Derivations: `docs/control-law.md`.

use core::fmt;

use quad_control::allocation::ThrustTrade;
use quad_control::{ModelError, ModelParams, Real};

/// The tuned preset's [`Config::yaw_trade_lower`], fraction of m g.
pub const YAW_TRADE_LOWER: f64 = 0.2;
/// The tuned preset's [`Config::yaw_trade_raise`], fraction of m g.
pub const YAW_TRADE_RAISE: f64 = 0.05;
/// The tuned preset's [`Config::yaw_braking`], rad/s².
pub const YAW_BRAKING: f64 = 10.0;

/// The three gains of one sliding-mode loop (see `docs/control-law.md`).
///
/// The law for an error `e = x_d − x` is
/// `s = ẋ − ẋ_d − λ e` (eq. (21)) and `ṡ = e − κ s − η sw(s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxisGains<T> {
    /// Surface slope λ, 1/s: on the surface the error decays as exp(−λ t)
    /// (2 % settling ≈ 3.9/λ). Paper: k1, k3, k5, k7, k9, k11.
    pub slope: T,
    /// Linear reaching gain κ, 1/s. Paper: k2, k4, k6, k8, k10, k12.
    pub linear: T,
    /// Switching gain η, in the loop's acceleration unit (rad/s² or m/s²):
    /// the disturbance it can reject. Paper: the k_odd of the surface for
    /// attitude and position (eq. (24) multiplies sign(s2) by k1, (25) by k3
    /// and k5, (28) by k9 and k11), the k_even for altitude (eq. (27):
    /// `k8 sign(s7)`). Unused with [`Switching::SuperTwisting`].
    pub switching: T,
}

impl<T: Real> AxisGains<T> {
    /// Gains `(λ, κ, η)` from `f64` literals.
    pub fn new(slope: f64, linear: f64, switching: f64) -> Self {
        Self {
            slope: T::lit(slope),
            linear: T::lit(linear),
            switching: T::lit(switching),
        }
    }

    /// The paper's pair `(k_odd, k_even)` of an attitude or position loop,
    /// eqs. (24), (25), (28): λ = η = k_odd, κ = k_even.
    pub fn from_paper_pair(k_odd: f64, k_even: f64) -> Self {
        Self::new(k_odd, k_even, k_odd)
    }

    /// The paper's altitude pair `(k7, k8)`, eq. (27)
    /// `U1 = m / (cos φ cos θ) [g + k8 s7 + k7² e7 + k8 sign(s7)]`:
    /// λ = k7, κ = η = k8.
    pub fn from_paper_altitude_pair(k7: f64, k8: f64) -> Self {
        Self::new(k7, k8, k8)
    }
}

/// Gains of the six loops.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gains<T> {
    /// Roll φ (inner loop), k1/k2 in the paper.
    pub roll: AxisGains<T>,
    /// Pitch θ (inner loop), k3/k4.
    pub pitch: AxisGains<T>,
    /// Yaw ψ (inner loop), k5/k6.
    pub yaw: AxisGains<T>,
    /// Altitude z, k7/k8.
    pub z: AxisGains<T>,
    /// Position x (outer loop), k9/k10.
    pub x: AxisGains<T>,
    /// Position y (outer loop), k11/k12.
    pub y: AxisGains<T>,
}

impl<T: Real> Gains<T> {
    /// Table 2 of the paper, each pair mapped as its equation prints it:
    /// λ = η = k_odd, κ = k_even for attitude and position, λ = k7,
    /// κ = η = k8 for altitude.
    ///
    /// Meets the 0.5 s claim for attitude (λ = 10 → 0.39 s) but not for
    /// altitude (λ = 1 → 3.9 s), nor the 3 s claim for x, y (3.9 s).
    pub fn paper() -> Self {
        Self {
            roll: AxisGains::from_paper_pair(10.0, 20.0),
            pitch: AxisGains::from_paper_pair(10.0, 20.0),
            yaw: AxisGains::from_paper_pair(10.0, 20.0),
            z: AxisGains::from_paper_altitude_pair(1.0, 2.0),
            x: AxisGains::from_paper_pair(1.0, 1.2),
            y: AxisGains::from_paper_pair(1.0, 1.2),
        }
    }

    /// Gains that meet the paper's settling claims: attitude λ = 15
    /// (0.26 s on the surface), yaw λ = 14 (0.28 s), altitude λ = 10
    /// (0.39 s), x, y λ = 2.5 (1.6 s); the outer loop is 6 times slower than
    /// roll and pitch. Closed-loop figures in docs/reproduction.md.
    pub fn tuned() -> Self {
        Self {
            roll: AxisGains::new(15.0, 25.0, 10.0),
            pitch: AxisGains::new(15.0, 25.0, 10.0),
            yaw: AxisGains::new(14.0, 20.0, 10.0),
            z: AxisGains::new(10.0, 15.0, 2.0),
            x: AxisGains::new(2.5, 3.0, 0.5),
            y: AxisGains::new(2.5, 3.0, 0.5),
        }
    }
}

impl<T: Real> Default for Gains<T> {
    fn default() -> Self {
        Self::tuned()
    }
}

/// The switching (discontinuous) part of a sliding-mode loop.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Switching<T> {
    /// `sign(s)`, the paper's choice (with sign(0) = 0). Chatters at a
    /// finite loop rate.
    Sign,
    /// `sat(s / φ)`: linear inside the boundary layer |s| < φ.
    Saturation {
        /// Boundary-layer width φ, in the unit of s (rad/s or m/s), > 0.
        boundary_layer: T,
    },
    /// `tanh(s / φ)`: smooth.
    Tanh {
        /// Boundary-layer width φ, in the unit of s (rad/s or m/s), > 0.
        boundary_layer: T,
    },
    /// Super-twisting second-order sliding mode (attitude loops only):
    /// replaces `−η sw(s)` by `v = −α |s|^½ sign(s) + w`, `ẇ = −β sign(s)`.
    /// For a matched disturbance with |ḋ| ≤ L: β > L and
    /// α² ≥ 4 L (β + L) / (β − L) suffice (Levant 1993); α = 1.5 √L,
    /// β = 1.1 L is the usual practical choice.
    SuperTwisting {
        /// α, (unit of s)^½ / s, > 0.
        alpha: T,
        /// β, unit of s / s², > 0.
        beta: T,
    },
}

/// Switching function per loop.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LoopSwitching<T> {
    /// Roll, pitch and yaw.
    pub attitude: Switching<T>,
    /// Altitude (super-twisting not allowed).
    pub altitude: Switching<T>,
    /// x and y (super-twisting not allowed).
    pub position: Switching<T>,
}

impl<T: Real> LoopSwitching<T> {
    /// `sign` everywhere, as in the paper.
    pub fn paper() -> Self {
        Self {
            attitude: Switching::Sign,
            altitude: Switching::Sign,
            position: Switching::Sign,
        }
    }

    /// Saturation with boundary layers of 0.2 rad/s (attitude), 0.3 m/s
    /// (altitude) and 0.1 m/s (position): no chattering at 100 Hz..1 kHz
    /// loop rates; the altitude layer is wider because its sliding variable
    /// carries the velocity noise plus λ times the position noise.
    pub fn tuned() -> Self {
        Self {
            attitude: Switching::Saturation {
                boundary_layer: T::lit(0.2),
            },
            altitude: Switching::Saturation {
                boundary_layer: T::lit(0.3),
            },
            position: Switching::Saturation {
                boundary_layer: T::lit(0.1),
            },
        }
    }
}

/// Where the attitude loop takes φ̇_d, θ̇_d from in position mode (the
/// position loop gives φ_d, θ_d but not their derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ReferenceDerivative<T> {
    /// Zero, the paper's `ẋ_d = 0`. The reference accelerations are zero too.
    Zero,
    /// A first-order low-pass filtered finite difference of φ_d, θ_d at the
    /// outer-loop rate; the reference accelerations stay zero.
    Filtered {
        /// Filter time constant, s (≥ 0; 0 is the raw difference).
        time_constant: T,
    },
}

/// Everything [`crate::Controller::new`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<T> {
    /// The controller's model of the vehicle.
    pub model: ModelParams<T>,
    /// Gains of the six loops.
    pub gains: Gains<T>,
    /// Switching function per loop.
    pub switching: LoopSwitching<T>,
    /// Use the reference's velocities, accelerations and yaw rate/acceleration
    /// (true), or ignore every reference derivative as the paper does
    /// (false: `ẋ_d = ẍ_d = 0`).
    pub feedforward: bool,
    /// Derivative of the position loop's φ_d, θ_d (position mode only).
    pub attitude_reference_derivative: ReferenceDerivative<T>,
    /// Largest total tilt the position loop may ask for, rad, in (0, π/2)
    /// (30°, not in the paper).
    pub tilt_max: T,
    /// Least thrust the altitude loop commands in flight, as a fraction of
    /// the model's hover thrust m g, in [0, 1) (default 0.2; not in the
    /// paper). Near zero thrust the rotors have no room left for the roll and
    /// pitch torques, so a large downward altitude error would leave the
    /// attitude uncontrolled; the floor bounds the commanded sink at
    /// (1 − ratio) g while keeping the attitude authority.
    pub min_thrust_ratio: T,
    /// How far the allocation may lower the collective thrust below its
    /// demand to fit a yaw torque that does not fit, as a fraction of the
    /// model's hover thrust m g, in [0, 10] (not in the paper; 0: thrust before
    /// yaw). quad-control's `allocate_trading`, docs/control-law.md
    /// section 7. Keep `yaw_trade_lower · g` below the altitude loop's
    /// switching gain η_z, as for the raise.
    pub yaw_trade_lower: T,
    /// How far the allocation may raise the collective thrust above its
    /// demand for yaw, as a fraction of m g, in [0, 1 − `min_thrust_ratio`)
    /// (0: never raised). Keep `yaw_trade_raise · g` below the altitude
    /// loop's switching gain η_z: the extra thrust is then a matched
    /// disturbance the altitude loop rejects.
    pub yaw_trade_raise: T,
    /// Braking acceleration of the yaw loop's surface, rad/s², in [0, 1e4] (0: the
    /// paper's linear surface): the yaw loop never approaches its reference
    /// faster than it can stop at this deceleration (`SlidingAxis::with_braking`).
    pub yaw_braking: T,
}

impl<T: Real> Config<T> {
    /// The paper: Table 1 model, Table 2 gains, `sign` switching, no
    /// feed-forward, zero reference derivatives. Tilt limit 30°.
    pub fn paper() -> Self {
        Self {
            model: ModelParams::paper(),
            gains: Gains::paper(),
            switching: LoopSwitching::paper(),
            feedforward: false,
            attitude_reference_derivative: ReferenceDerivative::Zero,
            tilt_max: T::lit(30.0_f64.to_radians()),
            min_thrust_ratio: T::lit(0.2),
            yaw_trade_lower: T::zero(),
            yaw_trade_raise: T::zero(),
            yaw_braking: T::zero(),
        }
    }

    /// Table 1 model with the tuned gains, saturation switching and
    /// feed-forward of the reference's derivatives; φ̇_d, θ̇_d of the position
    /// loop are taken as zero, as in the paper (the filtered derivative
    /// amplifies measurement noise into a pitch bias: docs/control-law.md).
    /// Tilt limit 30°.
    pub fn tuned() -> Self {
        Self {
            model: ModelParams::paper(),
            gains: Gains::tuned(),
            switching: LoopSwitching::tuned(),
            feedforward: true,
            attitude_reference_derivative: ReferenceDerivative::Zero,
            tilt_max: T::lit(30.0_f64.to_radians()),
            min_thrust_ratio: T::lit(0.2),
            yaw_trade_lower: T::lit(YAW_TRADE_LOWER),
            yaw_trade_raise: T::lit(YAW_TRADE_RAISE),
            yaw_braking: T::lit(YAW_BRAKING),
        }
    }

    /// The allocation's [`ThrustTrade`] in N: the two ratios times m g.
    pub fn thrust_trade(&self) -> ThrustTrade<T> {
        let w = self.model.hover_thrust();
        ThrustTrade {
            lower: self.yaw_trade_lower * w,
            raise: self.yaw_trade_raise * w,
        }
    }

    /// Checks every field; the first offending one is named in the error.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.model.validate().map_err(ConfigError::Model)?;
        let g = &self.gains;
        for (name, axis) in [
            ("roll", &g.roll),
            ("pitch", &g.pitch),
            ("yaw", &g.yaw),
            ("z", &g.z),
            ("x", &g.x),
            ("y", &g.y),
        ] {
            gain(name, "slope", axis.slope)?;
            gain(name, "linear", axis.linear)?;
            gain(name, "switching", axis.switching)?;
        }
        switching("switching.attitude", &self.switching.attitude, true)?;
        switching("switching.altitude", &self.switching.altitude, false)?;
        switching("switching.position", &self.switching.position, false)?;
        if let ReferenceDerivative::Filtered { time_constant } = self.attitude_reference_derivative
        {
            non_negative("attitude_reference_derivative.time_constant", time_constant)?;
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
        for (field, value, max, range) in [
            ("yaw_trade_lower", self.yaw_trade_lower, 10.0, "[0, 10]"),
            ("yaw_braking", self.yaw_braking, MAX_GAIN, "[0, 1e4] rad/s²"),
        ] {
            if !(value.is_finite() && value >= T::zero() && value <= T::lit(max)) {
                return Err(ConfigError::OutOfRange {
                    field,
                    value: value.to_f64_lossy(),
                    range,
                });
            }
        }
        let up = self.yaw_trade_raise;
        if !(up.is_finite() && up >= T::zero() && up < T::one() - r) {
            return Err(ConfigError::OutOfRange {
                field: "yaw_trade_raise",
                value: up.to_f64_lossy(),
                range: "[0, 1 − min_thrust_ratio)",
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

/// Largest accepted gain: keeps every intermediate product finite in f32.
pub const MAX_GAIN: f64 = 1.0e4;

/// Why a [`Config`] was rejected. Every variant names the field.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// A parameter that must be positive and finite is not.
    NotPositive {
        /// The field, e.g. `switching.attitude.boundary_layer`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter that must be non-negative and finite is not.
    Negative {
        /// The field, e.g. `attitude_reference_derivative.time_constant`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A gain is not positive (or not finite).
    GainNotPositive {
        /// The loop, e.g. `roll`.
        axis: &'static str,
        /// The gain, `slope`, `linear` or `switching`.
        gain: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A gain exceeds [`MAX_GAIN`].
    GainTooLarge {
        /// The loop, e.g. `roll`.
        axis: &'static str,
        /// The gain, `slope`, `linear` or `switching`.
        gain: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value outside its range.
    OutOfRange {
        /// The field, e.g. `tilt_max`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        range: &'static str,
    },
    /// The controller's model of the vehicle (`model.*`) is invalid.
    Model(ModelError),
    /// Super-twisting was chosen for a loop other than the attitude loop.
    SuperTwistingNotAllowed {
        /// The field, e.g. `switching.altitude`.
        field: &'static str,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NotPositive { field, value } => {
                write!(f, "`{field}` must be positive and finite, got {value}")
            }
            Self::Negative { field, value } => {
                write!(f, "`{field}` must be non-negative and finite, got {value}")
            }
            Self::GainNotPositive { axis, gain, value } => {
                write!(f, "gain `{axis}.{gain}` must be positive, got {value}")
            }
            Self::GainTooLarge { axis, gain, value } => {
                write!(
                    f,
                    "gain `{axis}.{gain}` must be at most {MAX_GAIN}, got {value}"
                )
            }
            Self::OutOfRange {
                field,
                value,
                range,
            } => write!(f, "`{field}` must be in {range}, got {value}"),
            Self::Model(e) => e.fmt(f),
            Self::SuperTwistingNotAllowed { field } => write!(
                f,
                "`{field}`: super-twisting is only available for the attitude loop"
            ),
        }
    }
}

impl core::error::Error for ConfigError {}

fn positive<T: Real>(field: &'static str, value: T) -> Result<(), ConfigError> {
    if value.is_finite() && value > T::zero() {
        Ok(())
    } else {
        Err(ConfigError::NotPositive {
            field,
            value: value.to_f64_lossy(),
        })
    }
}

fn non_negative<T: Real>(field: &'static str, value: T) -> Result<(), ConfigError> {
    if value.is_finite() && value >= T::zero() {
        Ok(())
    } else {
        Err(ConfigError::Negative {
            field,
            value: value.to_f64_lossy(),
        })
    }
}

fn gain<T: Real>(axis: &'static str, gain: &'static str, value: T) -> Result<(), ConfigError> {
    if !(value.is_finite() && value > T::zero()) {
        return Err(ConfigError::GainNotPositive {
            axis,
            gain,
            value: value.to_f64_lossy(),
        });
    }
    if value > T::lit(MAX_GAIN) {
        return Err(ConfigError::GainTooLarge {
            axis,
            gain,
            value: value.to_f64_lossy(),
        });
    }
    Ok(())
}

fn switching<T: Real>(
    field: &'static str,
    sw: &Switching<T>,
    super_twisting_allowed: bool,
) -> Result<(), ConfigError> {
    match *sw {
        Switching::Sign => Ok(()),
        Switching::Saturation { boundary_layer } | Switching::Tanh { boundary_layer } => {
            positive(field_boundary(field), boundary_layer)
        }
        Switching::SuperTwisting { alpha, beta } => {
            if !super_twisting_allowed {
                return Err(ConfigError::SuperTwistingNotAllowed { field });
            }
            positive("switching.attitude.alpha", alpha)?;
            positive("switching.attitude.beta", beta)?;
            if alpha > T::lit(MAX_GAIN) || beta > T::lit(MAX_GAIN) {
                return Err(ConfigError::OutOfRange {
                    field: "switching.attitude",
                    value: alpha.fmax(beta).to_f64_lossy(),
                    range: "alpha, beta ≤ 1e4",
                });
            }
            Ok(())
        }
    }
}

fn field_boundary(field: &'static str) -> &'static str {
    match field {
        "switching.attitude" => "switching.attitude.boundary_layer",
        "switching.altitude" => "switching.altitude.boundary_layer",
        _ => "switching.position.boundary_layer",
    }
}
