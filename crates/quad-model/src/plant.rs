//! The plant: validated parameters, the state, the clock, and the step.

use quad_lanes::Mask;

use crate::dynamics::{self, Model, StateDerivative, Wrench};
use crate::lanes::{LaneEnvironment, LaneState, PlantLane};
use crate::{Environment, ParamError, Params, State, ground, integrator, motor};

/// The simulated quadrotor: parameters, state and time, advanced by
/// [`Plant::step`] (one RK4 step, ground contact, motors).
///
/// ```
/// use quad_model::{Environment, Params, Plant, State};
/// use nalgebra::Vector3;
///
/// let params = Params::paper();
/// let mut plant = Plant::new(params, State::at_rest(Vector3::new(0.0, 0.0, 2.0)))?;
/// let hover = [params.hover_rotor_speed(); 4];
/// plant.step(&hover, &Environment::CALM, 0.001);
/// assert!(plant.state().position.z > 1.99);
/// # Ok::<(), quad_model::ParamError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Plant {
    params: Params,
    model: Model<f64>,
    state: State,
    initial: State,
    time: f64,
}

impl Plant {
    /// Validates `params` ([`Params::validate`]) and `initial_state` (every
    /// component finite, unit quaternion, z ≥ 0 m, rotor speeds within the
    /// limits, rad/s) and starts the clock at 0 s. The attitude is
    /// renormalised.
    pub fn new(params: Params, initial_state: State) -> Result<Self, ParamError> {
        params.validate()?;
        let state = checked_state(&params, initial_state)?;
        Ok(Self {
            params,
            model: Model::new(&params),
            state,
            initial: state,
            time: 0.0,
        })
    }

    /// Advances the plant by `dt` seconds with the rotor command
    /// `rotor_command` (rad/s, clamped to the rotor-speed limits) and the
    /// environment `env`, both held over the step (zero-order hold).
    ///
    /// Ideal motors (`motor_time_constant = 0`) take the clamped command at
    /// the start of the step; lagging motors are integrated with the body.
    /// A step that starts on the ground without net upward force rests
    /// (only the motors evolve); otherwise one RK4 step of
    /// [`dynamics::derivative`] follows, and a step that ends below z = 0 is
    /// a touchdown (see [`ground`]). A `dt` that is not positive and finite
    /// leaves the plant unchanged. Does not allocate and cannot fail.
    #[inline]
    pub fn step(&mut self, rotor_command: &[f64; 4], env: &Environment, dt: f64) {
        if self.model.aero {
            self.step_aero(rotor_command, env, dt);
            return;
        }
        self.step_as::<false>(rotor_command, env, dt);
    }

    /// [`Plant::step`] with the rotor aerodynamics: the same step, with
    /// their force in the ground contact's test and their RK4 stages.
    /// NOTE: a function of its own, never inlined, so that the step without
    /// them keeps its code (and its instruction count) but for one test of
    /// a precomputed flag.
    #[inline(never)]
    fn step_aero(&mut self, rotor_command: &[f64; 4], env: &Environment, dt: f64) {
        self.step_as::<true>(rotor_command, env, dt);
    }

    /// The step of the module's [`step`] with (`AERO`) or without the rotor
    /// aerodynamics, on the plant's own state in place.
    #[inline(always)]
    fn step_as<const AERO: bool>(&mut self, rotor_command: &[f64; 4], env: &Environment, dt: f64) {
        let state = LaneState::in_place(&mut self.state);
        let env = LaneEnvironment::in_place(env);
        if step::<f64, AERO>(&self.model, state, rotor_command, env, dt) {
            self.time += dt;
        }
    }

    /// Advances the plant by `dt_total` seconds in `n` equal steps of
    /// [`Plant::step`] with the same command (rad/s) and environment, e.g. to
    /// run the plant faster than the controller. `n = 0` does nothing.
    pub fn advance(
        &mut self,
        rotor_command: &[f64; 4],
        env: &Environment,
        dt_total: f64,
        n: usize,
    ) {
        if n == 0 {
            return;
        }
        let dt = dt_total / n as f64;
        for _ in 0..n {
            self.step(rotor_command, env, dt);
        }
    }

    /// The current state.
    #[inline]
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The parameters, as validated by [`Plant::new`].
    #[inline]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Simulated time since the start (or the last [`Plant::reset`]), s.
    #[inline]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Replaces the state (validated like the initial state of
    /// [`Plant::new`]); the clock runs on. On error the plant is unchanged.
    pub fn set_state(&mut self, state: State) -> Result<(), ParamError> {
        self.state = checked_state(&self.params, state)?;
        Ok(())
    }

    /// Returns to the initial state given to [`Plant::new`] and time 0 s.
    pub fn reset(&mut self) {
        self.state = self.initial;
        self.time = 0.0;
    }

    /// True when the vehicle touches the ground and is not moving away from
    /// it (z ≤ [`ground::GROUND_TOLERANCE`], vz ≤ 0); see [`ground::on_ground`].
    #[inline]
    pub fn on_ground(&self) -> bool {
        ground::on_ground(&self.state)
    }

    /// The rotor inputs u1 (N), u2, u3, u4 (N·m, body frame) of eq. (8) from
    /// the current (actual, lagged) rotor speeds, for logging. `u1` excludes
    /// the ground-effect gain; [`Plant::thrust`] includes it.
    #[inline]
    pub fn wrench(&self) -> Wrench {
        dynamics::rotor_wrench(&self.params, &self.state.rotor_speed)
    }

    /// The total rotor thrust along `+z_b` now, ground-effect gain included, N.
    #[inline]
    pub fn thrust(&self) -> f64 {
        self.wrench().u1 * dynamics::ground_effect_gain(&self.params, self.state.position.z)
    }

    /// The state derivative now for the given command (rad/s) and
    /// environment: [`dynamics::derivative`] with this plant's parameters.
    #[inline]
    pub fn derivative(&self, rotor_command: &[f64; 4], env: &Environment) -> StateDerivative {
        dynamics::derivative(&self.params, &self.state, rotor_command, env)
    }
}

/// One plant step over lanes: [`Plant::step`] for one vehicle (`L = f64`)
/// or for a block of vehicles side by side, with the block's model, rotor
/// commands (rad/s, clamped here), environments and the step `dt` (s, one
/// for the block). `AERO` must be [`Model::has_aerodynamics`]. Returns
/// false, leaving `state` unchanged, when `dt` is not positive and finite.
///
/// Per lane: ideal motors take the clamped command; a lane that starts on
/// the ground without net upward force rests (only the motors evolve,
/// [`motor`]); the others take one RK4 step, and a lane that ends below
/// z = 0 touches down ([`ground`]). Resting and touchdown are rare paths:
/// a block computes them when some lane is in them, and a block that rests
/// whole skips the RK4 step.
#[inline(always)]
pub fn step<L: PlantLane, const AERO: bool>(
    model: &Model<L>,
    state: &mut LaneState<L>,
    rotor_command: &[L; 4],
    env: &LaneEnvironment<L>,
    dt: L::Scalar,
) -> bool {
    if !(dt > <L::Scalar as quad_lanes::Real>::lit(0.0)
        && quad_lanes::Real::to_f64_lossy(dt).is_finite())
    {
        return false;
    }
    let dt = L::splat(dt);
    let command = motor::clamp_command_lanes(model, rotor_command);
    let ideal = model.tau.le(L::zero());
    if ideal.any() {
        for (w, c) in state.rotor_speed.iter_mut().zip(command) {
            *w = L::select(ideal, c, *w);
        }
    }
    let on_ground = ground::on_ground_lanes(state);
    let resting = if on_ground.any() {
        on_ground
            & model
                .vertical_force_at_rest::<AERO>(state, env)
                .le(L::zero())
    } else {
        on_ground
    };
    if resting.all() {
        ground::settle(state, resting);
        motor::lag_step(model, &mut state.rotor_speed, &command, dt);
        return true;
    }
    // NOTE: the resting lanes' step is taken from a copy before the RK4
    // step overwrites the state, and the RK4 step's result is stored into
    // the state at once: a result kept in a local of its own would be
    // copied (136 bytes in f64, a `memcpy` call) to reach the state.
    let rest = if resting.any() {
        let mut rest = *state;
        ground::settle(&mut rest, resting);
        motor::lag_step(model, &mut rest.rotor_speed, &command, dt);
        Some(rest)
    } else {
        None
    };
    *state = integrator::rk4_step_model::<L, AERO>(model, state, &command, env, dt);
    let below = state.position.z.lt(L::zero());
    if below.any() {
        ground::settle(state, below);
    }
    if let Some(rest) = rest {
        *state = LaneState::select(resting, &rest, state);
    }
    true
}

fn checked_state(params: &Params, mut state: State) -> Result<State, ParamError> {
    let invalid = |field, value, rule| ParamError::InvalidState { field, value, rule };
    let v3 = |name: [&'static str; 3], v: &nalgebra::Vector3<f64>| {
        for (field, value) in name.into_iter().zip(v.iter().copied()) {
            if !value.is_finite() {
                return Err(invalid(field, value, "finite"));
            }
        }
        Ok(())
    };
    v3(["position.x", "position.y", "position.z"], &state.position)?;
    v3(["velocity.x", "velocity.y", "velocity.z"], &state.velocity)?;
    v3(
        ["body_rate.x", "body_rate.y", "body_rate.z"],
        &state.body_rate,
    )?;
    let q = state.attitude.quaternion();
    for (field, value) in ["attitude.i", "attitude.j", "attitude.k", "attitude.w"]
        .into_iter()
        .zip(q.coords.iter().copied())
    {
        if !value.is_finite() {
            return Err(invalid(field, value, "finite"));
        }
    }
    let norm = q.norm();
    if libm::fabs(norm - 1.0) > 1e-6 {
        return Err(invalid(
            "attitude",
            norm,
            "a unit quaternion (norm 1 within 1e-6)",
        ));
    }
    if state.position.z < 0.0 {
        return Err(invalid(
            "position.z",
            state.position.z,
            "at least 0 (above the ground)",
        ));
    }
    const ROTORS: [&str; 4] = [
        "rotor_speed[0]",
        "rotor_speed[1]",
        "rotor_speed[2]",
        "rotor_speed[3]",
    ];
    for (field, value) in ROTORS.into_iter().zip(state.rotor_speed) {
        if !value.is_finite() {
            return Err(invalid(field, value, "finite"));
        }
        if value < params.rotor_speed_min || value > params.rotor_speed_max {
            return Err(invalid(
                field,
                value,
                "within [rotor_speed_min, rotor_speed_max]",
            ));
        }
    }
    state.attitude = nalgebra::UnitQuaternion::new_normalize(*state.attitude.quaternion());
    Ok(state)
}
