//! The closed loop: plant, sensors, guidance and a flight controller (any
//! `FlightController<f64>`) stepped at fixed rates, each logged row handed
//! to a [`Recorder`]. The per-step loop allocates nothing, does no I/O and
//! formats no strings.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector3;
use quad_control::{Command, Estimator, Measurement, Setpoint};
use quad_guidance::{Guidance, Phase};
use quad_model::sensors::{Measured, SensorError, Sensors};
use quad_model::wind::WindError;
use quad_model::{Environment, Euler, ParamError, Plant};

use crate::channels::{self as ch, Layout, MAX_WIDTH};
use crate::controller::DynController;
use crate::record::Recorder;
use crate::setup::{MISSION_CAPACITY, Setup};
use crate::termination::{Divergence, Termination};
use crate::world::World;

/// A run could not be set up, or its controller faulted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SetupError {
    /// The plant's parameters or initial state.
    #[error("vehicle: {0}")]
    Plant(#[from] ParamError),
    /// The controller's configuration.
    #[error("controller: {0}")]
    Controller(Box<dyn std::error::Error + Send + Sync>),
    /// The wind.
    #[error("wind: {0}")]
    Wind(#[from] WindError),
    /// The sensors.
    #[error("noise: {0}")]
    Sensors(#[from] SensorError),
    /// The controller reported a fault
    /// ([`FlightController::fault`](quad_control::FlightController::fault)):
    /// the run ended without a result.
    #[error("{0}")]
    Fault(ControllerFault),
}

/// A run ended by its controller's fault: the controller's own words
/// (which name it, the simulated time and what was wrong).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ControllerFault {
    /// What went wrong, as
    /// [`FlightController::fault`](quad_control::FlightController::fault)
    /// said it.
    pub message: String,
}

/// A closed-loop simulation, ready to step.
pub struct Simulation {
    setup: Setup,
    plant: Plant,
    controller: DynController,
    guidance: Guidance<f64, MISSION_CAPACITY>,
    world: World,
    sensors: Sensors,
    /// Between the sensors and the controller, if the scenario has one.
    estimator: Option<Estimator<f64>>,
    layout: Layout,
    step: u64,
    steps: u64,
    inner_tick: u64,
    // Held between controller ticks (zero-order hold).
    command: Command<f64>,
    setpoint: Setpoint<f64>,
    reference_position: [f64; 3],
    measured: Measured,
    phase: Phase,
    /// The `[[mission]]` entry of the active guidance segment (the last
    /// one once the mission is over), as the `segment` channel logs it.
    entry: Option<usize>,
    landed: bool,
    /// The wind and disturbances of the current step.
    environment: Environment,
    cos_max_tilt: f64,
    /// The row being recorded: every channel of the layout is written each
    /// time, so it is kept rather than zeroed per row.
    row: [f64; MAX_WIDTH],
}

/// How often [`Simulation::run_until`] reads its stop flag, in plant steps
/// (about 2 ms of computation at 500 ns a step).
pub const STOP_CHECK_STEPS: u64 = 4096;

impl Simulation {
    /// Builds the plant, controller, guidance, wind and sensors of `setup`.
    ///
    /// # Errors
    ///
    /// [`SetupError`] naming the part that refused its configuration (a
    /// validated scenario's setup builds).
    pub fn new(setup: Setup) -> Result<Self, SetupError> {
        let controller = crate::controller::build(&setup.controller)
            .map_err(|e| SetupError::Controller(Box::new(e)))?;
        Self::with_controller(setup, controller)
    }

    /// [`Simulation::new`] with another controller than the setup's own (a
    /// processor-in-the-loop board behind quad-pil-host); the setup's
    /// controller configuration is not built.
    ///
    /// # Errors
    ///
    /// See [`Simulation::new`].
    pub fn with_controller(setup: Setup, controller: DynController) -> Result<Self, SetupError> {
        let plant = Plant::new(setup.plant, setup.initial)?;
        let layout = Layout::new(controller.telemetry_channels());
        let guidance = Guidance::new(setup.mission);
        let world = World::new(&setup.world, setup.seed)?;
        let sensors = Sensors::new(&setup.sensors, setup.seed)?;
        let steps = setup.timing.steps();
        let initial = setup.initial;
        Ok(Self {
            plant,
            controller,
            guidance,
            world,
            sensors,
            estimator: setup.estimator.map(Estimator::new),
            layout,
            step: 0,
            steps,
            inner_tick: 0,
            command: Command::default(),
            setpoint: Setpoint::MotorsOff,
            reference_position: [initial.position.x, initial.position.y, initial.position.z],
            measured: Measured {
                position: initial.position,
                velocity: initial.velocity,
                attitude: Vector3::zeros(),
                body_rate: initial.body_rate,
            },
            phase: Phase::Idle,
            entry: None,
            landed: false,
            environment: Environment::CALM,
            cos_max_tilt: setup.limits.max_tilt.cos(),
            row: [0.0; MAX_WIDTH],
            setup,
        })
    }

    /// The setup this simulation runs.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// The channels of the rows this simulation records.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Most rows a whole run records (every `log_every`-th step, the last
    /// and a divergence row): the capacity a log needs.
    pub fn max_rows(&self) -> usize {
        (self.steps / u64::from(self.setup.timing.log_every) + 2) as usize
    }

    /// The plant (true state, parameters).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.setup.timing.plant_dt
    }

    /// Fraction of the run done, in [0, 1].
    pub fn progress(&self) -> f64 {
        if self.steps == 0 {
            1.0
        } else {
            self.step as f64 / self.steps as f64
        }
    }

    /// Runs to the end, handing every logged row to `recorder`, and returns
    /// why it stopped; calls `progress` with the fraction done about a
    /// hundred times along the way.
    ///
    /// A controller that faults ([`Simulation::fault`]) is flown to the end
    /// on the safe command it holds; the caller reads the fault.
    pub fn run(&mut self, recorder: &mut impl Recorder, progress: impl FnMut(f64)) -> Termination {
        let never = AtomicBool::new(false);
        if let Some(termination) = self.run_until(recorder, progress, &never) {
            return termination;
        }
        loop {
            if let Some(termination) = self.step(recorder) {
                return termination;
            }
        }
    }

    /// [`Simulation::run`], but stops early, returning `None`, once `stop`
    /// is set (by another thread: a Ctrl-C handler) or the controller has
    /// faulted ([`Simulation::fault`]). Both are read every
    /// [`STOP_CHECK_STEPS`] steps (a few milliseconds of computation), so a
    /// run stops that soon after, and the fault once more at the end.
    pub fn run_until(
        &mut self,
        recorder: &mut impl Recorder,
        mut progress: impl FnMut(f64),
        stop: &AtomicBool,
    ) -> Option<Termination> {
        let every = (self.steps / 100).max(1);
        loop {
            if let Some(termination) = self.step(recorder) {
                if self.faulted() {
                    return None;
                }
                progress(1.0);
                return Some(termination);
            }
            if self.step % every == 0 {
                progress(self.progress());
            }
            // NOTE: the fault is read here, with the stop flag, not after
            // every update: the built-in controllers never fault, and a
            // virtual call per tick would cost their loop; a faulted
            // controller holds a safe command meanwhile.
            if self.step % STOP_CHECK_STEPS == 0 && self.stopped(stop) {
                return None;
            }
        }
    }

    /// Whether `stop` is set or the controller has faulted: out of line, so
    /// that the loop around [`Simulation::step`] is the one it was without
    /// the fault (callgrind: the same instructions per step).
    #[cold]
    #[inline(never)]
    fn stopped(&self, stop: &AtomicBool) -> bool {
        stop.load(Ordering::Relaxed) || self.faulted()
    }

    #[cold]
    #[inline(never)]
    fn faulted(&self) -> bool {
        self.controller.fault().is_some()
    }

    /// The controller's fault
    /// ([`FlightController::fault`](quad_control::FlightController::fault)),
    /// once it has one.
    pub fn fault(&self) -> Option<ControllerFault> {
        self.controller.fault().map(|message| ControllerFault {
            message: message.to_owned(),
        })
    }

    /// Advances one plant step (running the controller on its ticks),
    /// handing the step's row to `recorder` when it is logged. Returns why
    /// the run stopped once it has.
    ///
    /// A row with a non-finite value is never handed over: a state that
    /// overflows in one step (a wind or a force of 1e308) ends the run as
    /// diverged (non-finite) without that row, so no log, file or metric
    /// holds a NaN or an infinity.
    pub fn step(&mut self, recorder: &mut impl Recorder) -> Option<Termination> {
        let (logged, finished) = self.before_plant();
        if logged {
            if !self.sources_finite() {
                return Some(Termination::Diverged {
                    time: self.time(),
                    divergence: Divergence::NonFinite,
                });
            }
            recorder.record(self.row());
        }
        if finished.is_some() {
            return finished;
        }
        let diverged = self.plant_step();
        if diverged.is_some() && self.row().iter().all(|v| v.is_finite()) {
            recorder.record(self.row());
        }
        diverged
    }

    /// Whether what a row takes from outside the checked state is finite:
    /// the wind and the measurement, which a turbulence or a noise of 1e308
    /// overflows while the state is still finite. The rest of a logged row
    /// is finite with them: the state is checked after every plant step
    /// (the row of a state that is not is the divergence row, checked
    /// whole), and the controller's and the guidance's outputs are finite
    /// for finite inputs (the `FlightController` contract).
    // NOTE: these 15 values rather than the whole row (about 50): the check
    // runs on every logged step, and the whole row's scan cost 10 % of
    // `quad run`'s instructions under callgrind (examples/profile fly).
    #[inline]
    fn sources_finite(&self) -> bool {
        let m = &self.measured;
        [
            &self.environment.wind,
            &m.position,
            &m.velocity,
            &m.attitude,
            &m.body_rate,
        ]
        .iter()
        .all(|v| v.x.is_finite() && v.y.is_finite() && v.z.is_finite())
    }

    // NOTE: `step` is generic over the recorder and instantiated once per
    // recorder type (the CLI has two, the benchmarks three); the physics
    // lives in these two non-generic halves, kept out of line so that there
    // is one copy of the plant, the sensors and the controller, inlined into
    // each other (with a copy per instantiation, LLVM stopped inlining
    // `Plant::step`: 11 % more instructions per step under callgrind).

    /// The part of a step before the plant moves: the controller on its
    /// tick, the world (wind and disturbances) over the step, and the row at the step's time when it is logged
    /// (left in `self.row`). Returns whether a row was built, and the
    /// termination when the run ends at this step.
    #[inline(never)]
    fn before_plant(&mut self) -> (bool, Option<Termination>) {
        let timing = self.setup.timing;
        let t = self.time();
        let control_tick = self.step % u64::from(timing.inner_every) == 0;
        let log_tick = self.step % u64::from(timing.log_every) == 0;
        // The quaternion's Euler angles cost two atan2 and an asin: extract
        // them once for the sensors and the log.
        let euler = if control_tick || log_tick {
            self.plant.state().euler()
        } else {
            Euler::default()
        };
        if control_tick {
            self.control(t, &euler);
        }
        self.environment = self
            .world
            .sample(t, &self.plant.state().position, timing.plant_dt);
        let finished = if self.step >= self.steps {
            Some(Termination::Completed)
        } else if self.landed && self.setup.stop_when_landed {
            Some(Termination::Landed)
        } else {
            None
        };
        if log_tick {
            self.build_row(t, &euler);
        } else if finished.is_some() {
            // The last row is always logged, whatever the decimation.
            let euler = self.plant.state().euler();
            self.build_row(t, &euler);
        }
        (log_tick || finished.is_some(), finished)
    }

    /// The plant's step under the held command and world, and the
    /// divergence check after it; a diverged run's last row is left in
    /// `self.row`.
    #[inline(never)]
    fn plant_step(&mut self) -> Option<Termination> {
        let dt = self.setup.timing.plant_dt;
        self.plant
            .step(&self.command.rotor_speed, &self.environment, dt);
        self.step += 1;
        let divergence = self.check()?;
        let time = self.time();
        let euler = self.plant.state().euler();
        self.build_row(time, &euler);
        Some(Termination::Diverged { time, divergence })
    }

    /// The row last built.
    fn row(&self) -> &[f64] {
        &self.row[..self.layout.width()]
    }

    /// One controller tick: measure, guidance and outer loop on their ticks,
    /// inner loop and allocation.
    fn control(&mut self, t: f64, euler: &Euler) {
        let timing = self.setup.timing;
        self.measured = self.sensors.measure_with_euler(self.plant.state(), euler);
        let mut meas = to_measurement(&self.measured);
        if let Some(estimator) = &mut self.estimator {
            meas = estimator.update(&meas, timing.inner_dt());
        }
        if self.inner_tick % u64::from(timing.outer_every) == 0 {
            let g = self.guidance.update(t, &meas);
            self.setpoint = g.setpoint;
            self.phase = g.phase;
            // Mapped here, at the outer rate, not on every logged row.
            self.entry = g
                .segment
                .and_then(|s| self.setup.mission_entries.get(s).copied())
                .or(self.entry);
            self.landed = g.complete && g.phase == Phase::Landed;
            match &self.setpoint {
                Setpoint::Position(r) => self.reference_position = r.position,
                Setpoint::Attitude(r) => self.reference_position[2] = r.z,
                Setpoint::MotorsOff => {}
            }
            self.controller
                .update_outer(&meas, &self.setpoint, timing.outer_dt());
        }
        self.command = self.controller.update_inner(&meas, timing.inner_dt());
        self.inner_tick += 1;
    }

    /// Checks the state after a step against the divergence limits.
    fn check(&self) -> Option<Divergence> {
        let s = self.plant.state();
        if !s.is_finite() {
            return Some(Divergence::NonFinite);
        }
        let limits = &self.setup.limits;
        // cos(tilt) is the z component of the body z axis in the world frame.
        let cos_tilt = (s.attitude * Vector3::z()).z;
        if cos_tilt < self.cos_max_tilt {
            return Some(Divergence::Flip {
                tilt: cos_tilt.clamp(-1.0, 1.0).acos(),
            });
        }
        let r = self.reference_position;
        let distance = (s.position - Vector3::new(r[0], r[1], r[2])).norm();
        if distance > limits.max_position_error {
            return Some(Divergence::Runaway { distance });
        }
        let speed = s.velocity.norm();
        if speed > limits.max_speed {
            return Some(Divergence::Overspeed { speed });
        }
        let rate = s.body_rate.norm();
        if rate > limits.max_body_rate {
            return Some(Divergence::Spin { rate });
        }
        None
    }

    /// Builds the row of time `t` (s), Euler angles `e`, in `self.row`.
    fn build_row(&mut self, t: f64, e: &Euler) {
        let s = self.plant.state();
        let c = &self.command;
        let m = &self.measured;
        let row = &mut self.row;
        row[ch::T] = t;
        row[ch::X..=ch::Z].copy_from_slice(s.position.as_slice());
        row[ch::VX..=ch::VZ].copy_from_slice(s.velocity.as_slice());
        row[ch::ROLL] = e.roll;
        row[ch::PITCH] = e.pitch;
        row[ch::YAW] = e.yaw;
        row[ch::P..=ch::R].copy_from_slice(s.body_rate.as_slice());
        row[ch::X_REF..=ch::Z_REF].copy_from_slice(&self.reference_position);
        row[ch::ROLL_REF..=ch::YAW_REF].copy_from_slice(&c.attitude_reference);
        row[ch::U1..=ch::U4].copy_from_slice(&c.u);
        row[ch::W1_CMD..=ch::W4_CMD].copy_from_slice(&c.rotor_speed);
        row[ch::W1..=ch::W4].copy_from_slice(&s.rotor_speed);
        row[ch::WIND_X..=ch::WIND_Z].copy_from_slice(self.environment.wind.as_slice());
        row[ch::X_MEAS..=ch::Z_MEAS].copy_from_slice(m.position.as_slice());
        row[ch::ROLL_MEAS..=ch::YAW_MEAS].copy_from_slice(m.attitude.as_slice());
        row[ch::STATUS] = f64::from(c.status.bits());
        row[ch::PHASE] = self.phase as u8 as f64;
        row[ch::SEGMENT] = self.entry.map_or(-1.0, |e| e as f64);
        let width = self.layout.width();
        let telemetry = self.controller.telemetry();
        let n = telemetry.len().min(width - ch::CORE_COUNT);
        row[ch::CORE_COUNT..ch::CORE_COUNT + n].copy_from_slice(&telemetry[..n]);
        // A controller that reports fewer values than it declared channels
        // logs zeros for the rest.
        row[ch::CORE_COUNT + n..width].fill(0.0);
    }
}

fn to_measurement(m: &Measured) -> Measurement<f64> {
    Measurement {
        position: m.position.into(),
        velocity: m.velocity.into(),
        attitude: m.attitude.into(),
        body_rate: m.body_rate.into(),
    }
}
