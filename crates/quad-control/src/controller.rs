//! The seam between a flight controller and whatever runs it (quad-sim's
//! closed loop, a firmware image's timer interrupt, the Python bindings).

use crate::{Channel, Command, Measurement, ModelParams, Real, Setpoint};

/// A cascaded quadrotor flight controller: outer loops (position, altitude)
/// at one rate, inner loops (attitude, rates) and the rotor allocation at a
/// faster one.
///
/// The host calls [`update_outer`](FlightController::update_outer) with
/// guidance's set-point at the outer rate and
/// [`update_inner`](FlightController::update_inner) at the inner rate,
/// writing [`Command::rotor_speed`] to the motors. Frames, Euler order and
/// rotor numbering are those of ARCHITECTURE.md (world z up, Z-Y-X).
///
/// # Contract
///
/// Every implementation is `no_std`-compatible and heap-free, and its
/// updates never fail, never panic and never return NaN: for any input
/// (non-finite, huge, a bad time step) the command is finite and every rotor
/// speed lies within [`ModelParams::rotor_speed_min`] and
/// [`ModelParams::rotor_speed_max`] of [`model`](FlightController::model);
/// what went wrong is reported in [`Command::status`]. Configuration is
/// validated when the controller is built, not in the updates.
///
/// [`Setpoint::MotorsOff`] commands the minimum rotor speed and resets the
/// controller's internal state (integrators, filters), as
/// [`reset`](FlightController::reset) does.
///
/// # Telemetry
///
/// Beyond the common [`Command`], a controller exposes its own signals (the
/// sliding-mode controller's sliding variables, a PID's integrators) as
/// [`telemetry`](FlightController::telemetry): one value per channel of
/// [`telemetry_channels`](FlightController::telemetry_channels), at most
/// [`crate::telemetry::MAX_CHANNELS`], from the last update. Hosts log them
/// under the channels' names.
pub trait FlightController<T: Real> {
    /// Outer loops at their own, lower rate; `dt` is the outer period, s.
    /// Stores the demand for the following inner updates.
    fn update_outer(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T);

    /// Inner loops and the allocation; `dt` is the inner period, s.
    fn update_inner(&mut self, meas: &Measurement<T>, dt: T) -> Command<T>;

    /// Both loops at one rate: [`update_outer`](FlightController::update_outer)
    /// then [`update_inner`](FlightController::update_inner) with the same
    /// `dt` (s).
    fn update(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T) -> Command<T> {
        self.update_outer(meas, setpoint, dt);
        self.update_inner(meas, dt)
    }

    /// Back to the state after construction: motors off, integrators and
    /// filters cleared.
    fn reset(&mut self);

    /// The controller's model of the vehicle, whose rotor limits bound every
    /// command.
    fn model(&self) -> &ModelParams<T>;

    /// The names, units and meaning of the values of
    /// [`telemetry`](FlightController::telemetry), in order. The same for
    /// every instance of a controller type.
    fn telemetry_channels(&self) -> &'static [Channel];

    /// The controller's own signals after the last update, one per channel
    /// of [`telemetry_channels`](FlightController::telemetry_channels).
    fn telemetry(&self) -> &[T];

    /// Why the controller cannot go on, once it cannot: what went wrong, in
    /// words (for a controller outside this contract's reach, a Python
    /// object behind quad-py whose update raised or returned what is not a
    /// command, it names the controller and the simulated time). `None`
    /// (the default, and always for a controller that keeps the contract)
    /// while it can.
    ///
    /// A faulted controller still returns finite commands within the
    /// limits (it holds a safe one) until the host, which reads this now
    /// and then (quad-sim: every few thousand plant steps and at the end),
    /// ends the run with this message instead of its result.
    fn fault(&self) -> Option<&str> {
        None
    }
}
