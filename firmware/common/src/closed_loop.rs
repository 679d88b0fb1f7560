//! The closed-loop mission flown on the MCU and on the host: take-off from
//! the ground to 1 m, hover, a position step, landing with touchdown and
//! motor cut-off.
//!
//! The structure mirrors `quad-sim`'s runner (`crates/quad-sim/src/runner.rs`)
//! with its default timing and perfect sensors: the plant (f64, RK4) is
//! stepped every 1 ms with the rotor command held (zero-order hold); the
//! inner loop (attitude and allocation) runs every plant step (1 kHz); the
//! guidance and the outer loop (position and altitude) every 5 inner updates
//! (200 Hz). The measurement is the true state (Euler angles from the
//! quaternion) converted to `f32`; the controller and the guidance run in
//! `f32`, as on a flight controller. Calm air, no disturbance.

use nalgebra::Vector3;
use quad_control::{FlightController, Measurement, PositionReference, Setpoint};
use quad_guidance::{Guidance, Land, Mission, MissionError, Phase, Segment, TakeOff};
use quad_model::{Environment, ParamError, Params, Plant, State};
use quad_smc::{Config, ConfigError, Controller};

/// Plant (RK4) step, s (1 kHz).
pub const PLANT_DT: f64 = 0.001;
/// Inner-loop (attitude) period, s: every plant step.
pub const INNER_DT: f32 = 0.001;
/// Inner updates per outer (position, altitude, guidance) update: 200 Hz.
pub const OUTER_EVERY: u32 = 5;
/// Outer-loop period, s.
pub const OUTER_DT: f32 = 0.005;
/// The run is a failure if the mission has not landed after this many plant
/// steps (20 s).
pub const MAX_STEPS: u32 = 20_000;
/// Divergence: tilt beyond 80°, rad (quad-sim's default limit).
pub const MAX_TILT: f64 = 80.0 * core::f64::consts::PI / 180.0;
/// Divergence: distance to the position reference beyond this, m (quad-sim's
/// default limit).
pub const MAX_POSITION_ERROR: f64 = 50.0;

/// Take-off altitude, m.
pub const TAKE_OFF_ALTITUDE: f32 = 1.0;
/// Hover time after the take-off, s.
pub const HOVER_TIME: f32 = 1.0;
/// Target of the position step `[x, y, z]`, m; the landing is below it.
pub const STEP_TARGET: [f32; 3] = [1.0, 0.5, 1.0];
/// Time given to the position step, s.
pub const STEP_TIME: f32 = 4.0;

/// Segments of the mission; a small capacity keeps it small in RAM.
pub const MISSION_CAPACITY: usize = 4;

/// The mission: take-off to 1 m, hover 1 s, step to [`STEP_TARGET`] for
/// [`STEP_TIME`] s, land (default [`Land`]: touchdown then motors off).
pub fn mission() -> Result<Mission<f32, MISSION_CAPACITY>, MissionError> {
    let mut m = Mission::new();
    m.push(Segment::TakeOff(TakeOff::to(TAKE_OFF_ALTITUDE)))?;
    m.push(Segment::Hover {
        duration: HOVER_TIME,
    })?;
    m.push(Segment::PositionStep {
        position: STEP_TARGET,
        yaw: 0.0,
        duration: STEP_TIME,
    })?;
    m.push(Segment::Land(Land::default()))?;
    Ok(m)
}

/// The run could not be set up.
#[derive(Clone, Copy, Debug)]
pub enum SetupError {
    /// Plant parameters or initial state.
    Plant(ParamError),
    /// Controller configuration.
    Controller(ConfigError),
    /// Mission.
    Mission(MissionError),
}

/// Why a run was stopped as diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Divergence {
    /// A state component is NaN or infinite.
    NonFinite,
    /// Tilt beyond [`MAX_TILT`], rad.
    Flip {
        /// Tilt, rad.
        tilt: f64,
    },
    /// Distance to the reference beyond [`MAX_POSITION_ERROR`], m.
    Runaway {
        /// Distance, m.
        distance: f64,
    },
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// The mission completed with touchdown and motors off.
    Landed,
    /// [`MAX_STEPS`] passed without landing.
    TimedOut,
    /// The state diverged.
    Diverged(Divergence),
}

/// What a run produced: the numbers the firmware prints and the host check
/// compares.
#[derive(Clone, Copy, Debug)]
pub struct Report {
    /// How it ended.
    pub end: End,
    /// Plant steps taken (1 ms each).
    pub steps: u32,
    /// Time the guidance reported touchdown (motors off), s.
    pub touchdown_time: Option<f64>,
    /// The plant's state at the end.
    pub final_state: State,
    /// Distance from the final position to the landing point below
    /// [`STEP_TARGET`] (`[x, y, 0]`), m.
    pub final_position_error: f64,
    /// Largest distance to the position reference over the run, m.
    pub max_reference_error: f64,
    /// Largest tilt (angle of the body z axis from the vertical), rad.
    pub max_tilt: f64,
    /// Distance to [`STEP_TARGET`] when the position step ended, m.
    pub step_error: f64,
    /// The last rotor command, rad/s.
    pub final_command: [f32; 4],
    /// FNV-1a hash of the bits of the state after every plant step and of
    /// every rotor command: equal hashes mean bit-identical trajectories.
    pub trajectory_hash: u64,
}

/// FNV-1a, 64 bit, over 64-bit words.
#[derive(Clone, Copy, Debug)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn state(&mut self, s: &State) {
        for v in s
            .position
            .iter()
            .chain(s.velocity.iter())
            .chain(s.attitude.coords.iter())
            .chain(s.body_rate.iter())
            .chain(s.rotor_speed.iter())
        {
            self.word(v.to_bits());
        }
    }
}

/// The controller's measurement: the true state, Euler angles from the
/// quaternion (Z-Y-X), converted to `f32` (perfect sensors).
pub fn measure(s: &State) -> Measurement<f32> {
    let e = s.euler();
    let v = |x: &Vector3<f64>| [x.x as f32, x.y as f32, x.z as f32];
    Measurement {
        position: v(&s.position),
        velocity: v(&s.velocity),
        attitude: [e.roll as f32, e.pitch as f32, e.yaw as f32],
        body_rate: v(&s.body_rate),
    }
}

/// Flies the mission from rest on the ground at the origin with the paper's
/// vehicle (`Params::paper()`) and the sliding-mode controller,
/// `Config::<f32>::tuned()`.
pub fn run() -> Result<Report, SetupError> {
    let mut controller = Controller::new(Config::<f32>::tuned()).map_err(SetupError::Controller)?;
    fly(&mut controller)
}

/// Flies the mission with any flight controller, through quad-control's
/// `FlightController` trait (the seam quad-sim's closed loop uses too).
pub fn fly<C: FlightController<f32>>(controller: &mut C) -> Result<Report, SetupError> {
    let mut plant = Plant::new(Params::paper(), State::on_ground()).map_err(SetupError::Plant)?;
    let mut guidance = Guidance::new(mission().map_err(SetupError::Mission)?);

    let env = Environment::CALM;
    let mut command32: [f32; 4];
    let mut reference = [0.0_f64; 3];
    let mut hash = Fnv::new();
    let mut min_cos_tilt = 1.0_f64;
    let mut max_reference_error = 0.0_f64;
    let mut step_error = f64::NAN;
    let mut segment = Some(0);
    let mut landed = false;
    let mut end = End::TimedOut;
    let mut step: u32 = 0;
    let mut inner_tick: u32 = 0;
    let cos_max_tilt = libm::cos(MAX_TILT);

    loop {
        let t = f64::from(step) * PLANT_DT;
        // Control tick (every plant step): measure, guidance and outer loop
        // every OUTER_EVERY inner updates, inner loop and allocation.
        let meas = measure(plant.state());
        if inner_tick % OUTER_EVERY == 0 {
            let g = guidance.update(t as f32, &meas);
            let setpoint = g.setpoint;
            landed = g.complete && g.phase == Phase::Landed;
            // The position step just ended: how close did it get?
            if segment == Some(2) && g.segment != Some(2) {
                step_error = distance(&plant.state().position, &STEP_TARGET.map(f64::from));
            }
            segment = g.segment;
            if let Setpoint::Position(PositionReference { position, .. }) = &setpoint {
                reference = position.map(f64::from);
            }
            controller.update_outer(&meas, &setpoint, OUTER_DT);
        }
        let out = controller.update_inner(&meas, INNER_DT);
        command32 = out.rotor_speed;
        let command = command32.map(f64::from);
        for w in command32 {
            hash.word(u64::from(w.to_bits()));
        }
        inner_tick += 1;

        if landed {
            end = End::Landed;
            break;
        }
        if step >= MAX_STEPS {
            break;
        }
        plant.step(&command, &env, PLANT_DT);
        step += 1;

        let s = plant.state();
        hash.state(s);
        if !s.is_finite() {
            end = End::Diverged(Divergence::NonFinite);
            break;
        }
        // cos(tilt) is the z component of the body z axis in the world frame.
        let cos_tilt = (s.attitude * Vector3::z()).z;
        min_cos_tilt = min_cos_tilt.min(cos_tilt);
        if cos_tilt < cos_max_tilt {
            end = End::Diverged(Divergence::Flip {
                tilt: libm::acos(cos_tilt.clamp(-1.0, 1.0)),
            });
            break;
        }
        let distance = distance(&s.position, &reference);
        max_reference_error = max_reference_error.max(distance);
        if distance > MAX_POSITION_ERROR {
            end = End::Diverged(Divergence::Runaway { distance });
            break;
        }
    }
    let s = *plant.state();
    let landing_point = [f64::from(STEP_TARGET[0]), f64::from(STEP_TARGET[1]), 0.0];
    Ok(Report {
        end,
        steps: step,
        touchdown_time: (end == End::Landed).then(|| f64::from(step) * PLANT_DT),
        final_state: s,
        final_position_error: distance(&s.position, &landing_point),
        max_reference_error,
        max_tilt: libm::acos(min_cos_tilt.clamp(-1.0, 1.0)),
        step_error,
        final_command: command32,
        trajectory_hash: hash.0,
    })
}

fn distance(p: &Vector3<f64>, r: &[f64; 3]) -> f64 {
    let (dx, dy, dz) = (p.x - r[0], p.y - r[1], p.z - r[2]);
    libm::sqrt(dx * dx + dy * dy + dz * dz)
}
