//! The cascaded controller: position and altitude (outer, slower) loops,
//! attitude (inner, fast) loop, allocation to rotor speeds.

use quad_control::allocation::{self, Allocation, ThrustTrade};
use quad_control::{
    Channel, Command, FlightController, Measurement, ModelParams, Real, Setpoint, Status, clip,
};

use crate::attitude;
use crate::config::{Config, ConfigError, ReferenceDerivative};
use crate::sliding::{AxisState, SlidingAxis};
use crate::tilt;

/// cφ cθ is floored at this value when the altitude law divides by it
/// (eq. (27)); beyond ≈ 84° of tilt the thrust is no longer raised.
pub const COS_TILT_FLOOR: f64 = 0.1;

/// In the position law u = m ẍ_cmd / U1 (eq. (28)), U1 is floored at this
/// fraction of the model's weight m g, so that a commanded free fall does
/// not turn a small horizontal demand into a maximum tilt.
pub const THRUST_GUARD_FRACTION: f64 = 0.1;

/// Body rates beyond this magnitude (rad/s) are clipped (and flagged as
/// `input_clamped`); position and velocity errors are clipped at
/// [`crate::sliding::ERROR_LIMIT`].
pub const BODY_RATE_LIMIT: f64 = 1.0e3;

/// Angle differences are clipped to this magnitude (rad) before wrapping.
const ANGLE_DIFF_LIMIT: f64 = 1.0e3;

/// The six loops' errors, sliding variables and Lyapunov values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loops<T> {
    /// Roll φ (rad, rad/s).
    pub roll: AxisState<T>,
    /// Pitch θ (rad, rad/s).
    pub pitch: AxisState<T>,
    /// Yaw ψ (rad, rad/s).
    pub yaw: AxisState<T>,
    /// Altitude z (m, m/s).
    pub z: AxisState<T>,
    /// Position x (m, m/s); zero in attitude mode.
    pub x: AxisState<T>,
    /// Position y (m, m/s); zero in attitude mode.
    pub y: AxisState<T>,
}

impl<T: Real> Loops<T> {
    /// Sliding variables `[s_φ, s_θ, s_ψ, s_z, s_x, s_y]` (rad/s, m/s).
    pub fn sliding(&self) -> [T; 6] {
        [
            self.roll.sliding,
            self.pitch.sliding,
            self.yaw.sliding,
            self.z.sliding,
            self.x.sliding,
            self.y.sliding,
        ]
    }
}

/// What one inner update produces: the common [`Command`] and the six
/// loops behind it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Output<T> {
    /// Rotor speed commands ω1..ω4, rad/s, within the model's limits.
    pub rotor_speed: [T; 4],
    /// `[U1 N, τφ N·m, τθ N·m, τψ N·m]` the rotor commands produce (eq. (8)),
    /// i.e. the demand after the allocation's limits.
    pub u: [T; 4],
    /// Attitude reference used `[φ_d, θ_d, ψ_d]`, rad.
    pub attitude_reference: [T; 3],
    /// The six loops (outer ones from the last outer update).
    pub loops: Loops<T>,
    /// Saturation and fault flags.
    pub status: Status,
}

impl<T: Copy> Output<T> {
    /// The part every flight controller produces.
    pub fn command(&self) -> Command<T> {
        Command {
            rotor_speed: self.rotor_speed,
            u: self.u,
            attitude_reference: self.attitude_reference,
            status: self.status,
        }
    }
}

/// The telemetry of the sliding-mode controller
/// ([`FlightController::telemetry`]): the sliding variables of its six loops,
/// in the order of [`Loops::sliding`].
pub const TELEMETRY: [Channel; 6] = [
    Channel::new("s_roll", "rad/s", "roll sliding variable"),
    Channel::new("s_pitch", "rad/s", "pitch sliding variable"),
    Channel::new("s_yaw", "rad/s", "yaw sliding variable"),
    Channel::new("s_z", "m/s", "altitude sliding variable"),
    Channel::new("s_x", "m/s", "x sliding variable"),
    Channel::new("s_y", "m/s", "y sliding variable"),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Off,
    Position,
    Attitude,
}

/// What the outer update leaves for the inner one.
#[derive(Clone, Copy, Debug)]
struct Demand<T> {
    mode: Mode,
    attitude: [T; 3],
    attitude_rate: [T; 3],
    attitude_acceleration: [T; 3],
    /// z̈_cmd, m/s²; the inner loop turns it into U1 at its own rate.
    vertical_acceleration: T,
    z: AxisState<T>,
    x: AxisState<T>,
    y: AxisState<T>,
    tilt_limited: bool,
    non_finite: bool,
    input_clamped: bool,
    invalid_time_step: bool,
}

impl<T: Real> Demand<T> {
    fn off() -> Self {
        Self {
            mode: Mode::Off,
            attitude: [T::zero(); 3],
            attitude_rate: [T::zero(); 3],
            attitude_acceleration: [T::zero(); 3],
            vertical_acceleration: T::zero(),
            z: AxisState::default(),
            x: AxisState::default(),
            y: AxisState::default(),
            tilt_limited: false,
            non_finite: false,
            input_clamped: false,
            invalid_time_step: false,
        }
    }
}

/// The cascaded sliding-mode controller (Fig. 2 of the paper).
///
/// Starts with the motors off until the first [`Controller::update_outer`]
/// (or [`Controller::update`]) with a flying set-point.
#[derive(Clone, Debug)]
pub struct Controller<T> {
    config: Config<T>,
    roll: SlidingAxis<T>,
    pitch: SlidingAxis<T>,
    yaw: SlidingAxis<T>,
    z: SlidingAxis<T>,
    x: SlidingAxis<T>,
    y: SlidingAxis<T>,
    demand: Demand<T>,
    /// Last rotor command, rad/s (its Ω_r feeds the gyroscopic compensation).
    rotor_speed: [T; 4],
    /// Previous position-loop φ_d, θ_d for the numerical derivative.
    tilt_previous: Option<[T; 2]>,
    /// Filtered φ̇_d, θ̇_d, rad/s.
    tilt_rate: [T; 2],
    /// sin(`config.tilt_max`), computed once.
    sin_tilt_max: T,
    /// The sliding variables of the last inner update ([`TELEMETRY`]).
    sliding: [T; 6],
    /// The allocation's yaw/thrust trade, N (from the configuration).
    trade: ThrustTrade<T>,
}

/// `a` (rad) wrapped into [−π, π]. Errors are almost always inside already,
/// and `round` is a libm call on a microcontroller, so it runs only outside.
fn wrap_angle<T: Real>(a: T) -> T {
    if a.abs() <= T::PI() {
        return a;
    }
    let two_pi = T::TAU();
    #[allow(clippy::disallowed_methods)] // rare: the error is outside [−π, π]
    let turns = (a / two_pi).round();
    a - two_pi * turns
}

fn angle_error<T: Real>(desired: T, actual: T) -> T {
    wrap_angle(clip(desired - actual, T::lit(ANGLE_DIFF_LIMIT)))
}

fn valid_dt<T: Real>(dt: T) -> bool {
    dt.is_finite() && dt > T::zero()
}

/// Clips the body rates; returns the measurement and whether it changed.
fn sanitize<T: Real>(meas: &Measurement<T>) -> (Measurement<T>, bool) {
    let lim = T::lit(BODY_RATE_LIMIT);
    let mut m = *meas;
    let mut clamped = false;
    for w in &mut m.body_rate {
        let c = clip(*w, lim);
        clamped |= c != *w;
        *w = c;
    }
    (m, clamped)
}

impl<T: Real> Controller<T> {
    /// A controller for a validated configuration.
    pub fn new(config: Config<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        let g = &config.gains;
        let sw = &config.switching;
        let min = config.model.rotor_speed_min;
        Ok(Self {
            roll: SlidingAxis::new(g.roll, sw.attitude),
            pitch: SlidingAxis::new(g.pitch, sw.attitude),
            yaw: SlidingAxis::new(g.yaw, sw.attitude).with_braking(config.yaw_braking),
            z: SlidingAxis::new(g.z, sw.altitude),
            x: SlidingAxis::new(g.x, sw.position),
            y: SlidingAxis::new(g.y, sw.position),
            demand: Demand::off(),
            rotor_speed: [min; 4],
            tilt_previous: None,
            tilt_rate: [T::zero(); 2],
            sin_tilt_max: config.tilt_max.sincos().0,
            sliding: [T::zero(); 6],
            trade: config.thrust_trade(),
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config<T> {
        &self.config
    }

    /// The last rotor speed command ω1..ω4, rad/s.
    pub fn rotor_speed(&self) -> [T; 4] {
        self.rotor_speed
    }

    /// Back to the initial state: motors off, integrators and filters clear.
    pub fn reset(&mut self) {
        for axis in [
            &mut self.roll,
            &mut self.pitch,
            &mut self.yaw,
            &mut self.z,
            &mut self.x,
            &mut self.y,
        ] {
            axis.reset();
        }
        self.demand = Demand::off();
        self.rotor_speed = [self.config.model.rotor_speed_min; 4];
        self.tilt_previous = None;
        self.tilt_rate = [T::zero(); 2];
        self.sliding = [T::zero(); 6];
    }

    /// Outer loops (position eq. (28) with the eq. (15) inversion, and
    /// altitude eq. (27)) at their own, lower rate; `dt` is the outer period
    /// (s). Stores the attitude and vertical-acceleration demand for
    /// [`Controller::update_inner`]. Never fails: a non-finite measurement or
    /// set-point keeps the previous demand and is flagged.
    pub fn update_outer(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T) {
        let dt_ok = valid_dt(dt);
        if let Setpoint::MotorsOff = setpoint {
            self.reset();
            self.demand.invalid_time_step = !dt_ok;
            return;
        }
        if !(meas.is_finite() && setpoint.is_finite()) {
            self.demand.non_finite = true;
            self.demand.invalid_time_step = !dt_ok;
            return;
        }
        let (meas, clamped) = sanitize(meas);
        let ff = self.config.feedforward;
        let zero = T::zero();
        let m = self.config.model.mass;
        let g = self.config.model.gravity;
        let psi = meas.attitude[2];
        let trig = attitude::Trig::of(meas.attitude);
        let cos_tilt = (trig.c_phi * trig.c_theta).fmax(T::lit(COS_TILT_FLOOR));
        let p = meas.position;
        let v = meas.velocity;

        let mut d = Demand::off();
        d.input_clamped = clamped;
        d.invalid_time_step = !dt_ok;
        match setpoint {
            Setpoint::Position(r) => {
                let (vd, ad, yaw_rate, yaw_acc) = if ff {
                    (r.velocity, r.acceleration, r.yaw_rate, r.yaw_acceleration)
                } else {
                    ([zero; 3], [zero; 3], zero, zero)
                };
                d.x = self.x.update(r.position[0] - p[0], vd[0] - v[0], ad[0], dt);
                d.y = self.y.update(r.position[1] - p[1], vd[1] - v[1], ad[1], dt);
                d.z = self.z.update(r.position[2] - p[2], vd[2] - v[2], ad[2], dt);
                // eq. (27) for the thrust the position law divides by.
                let model = &self.config.model;
                let u1 = (m * (g + d.z.acceleration) / cos_tilt)
                    .fmax(model.min_thrust())
                    .fmin(model.max_thrust())
                    .fmax(T::lit(THRUST_GUARD_FRACTION) * m * g);
                // eq. (28): u = m ẍ_cmd / U1, then eq. (15) inverted at the
                // current yaw.
                let u_x = m * d.x.acceleration / u1;
                let u_y = m * d.y.acceleration / u1;
                let t = tilt::invert(u_x, u_y, psi.sincos(), self.sin_tilt_max);
                let rate = self.tilt_reference_rate([t.roll, t.pitch], dt);
                d.mode = Mode::Position;
                d.attitude = [t.roll, t.pitch, r.yaw];
                d.attitude_rate = [rate[0], rate[1], yaw_rate];
                d.attitude_acceleration = [zero, zero, yaw_acc];
                d.tilt_limited = t.limited;
            }
            Setpoint::Attitude(r) => {
                let (zd_rate, zd_acc, rate, acc) = if ff {
                    (
                        r.z_rate,
                        r.z_acceleration,
                        r.attitude_rate,
                        r.attitude_acceleration,
                    )
                } else {
                    (zero, zero, [zero; 3], [zero; 3])
                };
                d.z = self.z.update(r.z - p[2], zd_rate - v[2], zd_acc, dt);
                d.mode = Mode::Attitude;
                d.attitude = r.attitude;
                d.attitude_rate = rate;
                d.attitude_acceleration = acc;
                self.tilt_previous = None;
                self.tilt_rate = [zero; 2];
            }
            Setpoint::MotorsOff => {}
        }
        d.vertical_acceleration = d.z.acceleration;
        self.demand = d;
    }

    /// φ̇_d, θ̇_d of the position loop's output (see
    /// [`ReferenceDerivative`]); zero without feed-forward.
    fn tilt_reference_rate(&mut self, tilt: [T; 2], dt: T) -> [T; 2] {
        let tau = match self.config.attitude_reference_derivative {
            ReferenceDerivative::Filtered { time_constant } if self.config.feedforward => {
                time_constant
            }
            _ => return [T::zero(); 2],
        };
        if !valid_dt(dt) {
            return self.tilt_rate;
        }
        if let Some(prev) = self.tilt_previous {
            let alpha = dt / (tau + dt);
            let lim = T::lit(BODY_RATE_LIMIT);
            for ((rate, now), before) in self.tilt_rate.iter_mut().zip(tilt).zip(prev) {
                let raw = clip((now - before) / dt, lim);
                *rate = *rate + alpha * (raw - *rate);
            }
        }
        self.tilt_previous = Some(tilt);
        self.tilt_rate
    }

    /// Inner loop: attitude laws (eqs. (17)-(26)), the thrust of eq. (27)
    /// for the current tilt, and the allocation; `dt` is the inner period
    /// (s). Never fails and never returns NaN.
    pub fn update_inner(&mut self, meas: &Measurement<T>, dt: T) -> Output<T> {
        let d = self.demand;
        let model = self.config.model;
        let mut status = Status {
            tilt_limited: d.tilt_limited,
            non_finite_input: d.non_finite,
            input_clamped: d.input_clamped,
            invalid_time_step: d.invalid_time_step || !valid_dt(dt),
            ..Status::default()
        };
        let mut loops = Loops {
            z: d.z,
            x: d.x,
            y: d.y,
            ..Loops::default()
        };

        if d.mode == Mode::Off {
            let w = model.rotor_speed_min;
            self.rotor_speed = [w; 4];
            self.sliding = [T::zero(); 6];
            status.motors_off = true;
            return Output {
                rotor_speed: self.rotor_speed,
                u: allocation::wrench(&model, self.rotor_speed),
                attitude_reference: [T::zero(); 3],
                loops: Loops::default(),
                status,
            };
        }

        let mut thrust_floored = false;
        let u = if meas.is_finite() {
            let (meas, clamped) = sanitize(meas);
            status.input_clamped |= clamped;
            let att = meas.attitude;
            let trig = attitude::Trig::of(att);
            let (rate, singular) = attitude::euler_rates_at(&trig, meas.body_rate);
            status.attitude_singular = singular;

            // eqs. (17)-(26): one law per Euler angle, errors wrapped.
            let [ref_a, ref_r, ref_acc] = [d.attitude, d.attitude_rate, d.attitude_acceleration];
            let st = [
                self.roll.update(
                    angle_error(ref_a[0], att[0]),
                    ref_r[0] - rate[0],
                    ref_acc[0],
                    dt,
                ),
                self.pitch.update(
                    angle_error(ref_a[1], att[1]),
                    ref_r[1] - rate[1],
                    ref_acc[1],
                    dt,
                ),
                self.yaw.update(
                    angle_error(ref_a[2], att[2]),
                    ref_r[2] - rate[2],
                    ref_acc[2],
                    dt,
                ),
            ];
            [loops.roll, loops.pitch, loops.yaw] = st;
            // NOTE: from `st` and `d`, not `loops.sliding()`: read back
            // from `loops`, the values cost the x86 loop a stack round trip.
            self.sliding = [st[0], st[1], st[2], d.z, d.x, d.y].map(|a| a.sliding);
            let euler_acc = [st[0].acceleration, st[1].acceleration, st[2].acceleration];
            let body_acc = attitude::body_acceleration_at(&trig, rate, euler_acc);
            let omega_r = allocation::residual_rotor_speed(self.rotor_speed);
            let tau = attitude::torques(&model, meas.body_rate, body_acc, omega_r);
            let cos_tilt = (trig.c_phi * trig.c_theta).fmax(T::lit(COS_TILT_FLOOR));
            // eq. (27), z up: U1 = m (g + z̈_cmd) / (cφ cθ).
            let u1 = model.mass * (model.gravity + d.vertical_acceleration) / cos_tilt;
            let floor = self.config.min_thrust_ratio * model.hover_thrust();
            thrust_floored = u1 < floor;
            [u1.fmax(floor), tau[0], tau[1], tau[2]]
        } else {
            status.non_finite_input = true;
            self.sliding = loops.sliding();
            [model.hover_thrust(), T::zero(), T::zero(), T::zero()]
        };

        let a: Allocation<T> = allocation::allocate_trading(&model, u, self.trade);
        status.thrust_saturated = a.thrust_saturated || thrust_floored;
        status.rotor_saturated = a.rotor_saturated;
        status.roll_pitch_reduced = a.roll_pitch_reduced;
        status.yaw_reduced = a.yaw_reduced;
        self.rotor_speed = a.rotor_speed;
        Output {
            rotor_speed: a.rotor_speed,
            u: a.u,
            attitude_reference: d.attitude,
            loops,
            status,
        }
    }

    /// Both loops at one rate: [`Controller::update_outer`] then
    /// [`Controller::update_inner`] with the same `dt` (s).
    pub fn update(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T) -> Output<T> {
        self.update_outer(meas, setpoint, dt);
        self.update_inner(meas, dt)
    }
}

impl<T: Real> FlightController<T> for Controller<T> {
    fn update_outer(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T) {
        Controller::update_outer(self, meas, setpoint, dt);
    }

    fn update_inner(&mut self, meas: &Measurement<T>, dt: T) -> Command<T> {
        Controller::update_inner(self, meas, dt).command()
    }

    fn reset(&mut self) {
        Controller::reset(self);
    }

    fn model(&self) -> &ModelParams<T> {
        &self.config.model
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        &TELEMETRY
    }

    fn telemetry(&self) -> &[T] {
        &self.sliding
    }
}
