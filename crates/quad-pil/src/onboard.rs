//! The flight software of a PIL board: guidance and a flight controller in
//! `f32`, one [`Onboard::step`] per inner tick.
//!
//! The same code runs in the board image (firmware/pil, under the tick
//! timer's interrupt) and on the host (quad-sim's reference run of a
//! `--pil` flight), so the two differ only by the CPU and the math library.

use quad_control::Measurement;
use quad_guidance::{Guidance, Mission, Phase};

use crate::wire::{
    Configure, Down, Fault, MISSION_CAPACITY, Reply, Sensor, TELEMETRY_MAX, TickTiming, Up, VERSION,
};

/// A counter that times the updates (SysTick on a board).
pub trait Clock {
    /// The counter now.
    fn now(&mut self) -> u32;
    /// Counts from `start` to `end` (two values of [`now`](Clock::now)).
    fn since(&self, start: u32, end: u32) -> u32;
}

/// No counter: every time is 0 (the host's reference run).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoClock;

impl Clock for NoClock {
    fn now(&mut self) -> u32 {
        0
    }
    fn since(&self, _: u32, _: u32) -> u32 {
        0
    }
}

/// The controller a board flies: any of quad-controllers' list, one per
/// [`ControllerSetup`](crate::wire::ControllerSetup) variant.
///
/// NOTE: a value, not a `Box` (no heap on the board): the enum is as large
/// as the largest controller.
type Controller = quad_controllers::Controller<f32>;

/// A configuration being received: [`Down::Configure`], then the segments.
#[derive(Clone, Debug)]
pub struct Loader {
    configure: Configure,
    controller: Controller,
    mission: Mission<f32, MISSION_CAPACITY>,
}

impl Loader {
    /// Takes the configuration.
    ///
    /// # Errors
    ///
    /// [`Fault::Version`], [`Fault::Timing`], [`Fault::Controller`] (the
    /// controller refused its configuration), [`Fault::Segment`] (more
    /// segments than [`MISSION_CAPACITY`]).
    pub fn new(configure: &Configure) -> Result<Self, Fault> {
        if configure.version != VERSION {
            return Err(Fault::Version {
                board: VERSION,
                host: configure.version,
            });
        }
        let ok = |dt: f32| dt.is_finite() && dt > 0.0;
        if configure.outer_every == 0 || !ok(configure.inner_dt) || !ok(configure.outer_dt) {
            return Err(Fault::Timing);
        }
        if usize::from(configure.segments) > MISSION_CAPACITY {
            return Err(Fault::Segment {
                index: configure.segments,
            });
        }
        let controller = configure
            .controller
            .build()
            .map_err(|_| Fault::Controller)?;
        Ok(Self {
            configure: configure.clone(),
            controller,
            mission: Mission::new(),
        })
    }

    /// Takes the next segment.
    ///
    /// # Errors
    ///
    /// [`Fault::Segment`] when it is not the next one, [`Fault::Mission`]
    /// when the mission refuses it.
    pub fn push(&mut self, index: u16, segment: quad_guidance::Segment<f32>) -> Result<(), Fault> {
        if usize::from(index) != self.mission.len() || index >= self.configure.segments {
            return Err(Fault::Segment { index });
        }
        self.mission
            .push(segment)
            .map_err(|_| Fault::Mission { index })
    }

    /// The flight software, once every segment has come.
    ///
    /// # Errors
    ///
    /// [`Fault::Unexpected`] when segments are missing.
    pub fn finish(self) -> Result<Onboard, Fault> {
        if self.mission.len() != usize::from(self.configure.segments) {
            return Err(Fault::Unexpected);
        }
        Ok(Onboard {
            controller: self.controller,
            guidance: Guidance::new(self.mission),
            outer_every: self.configure.outer_every,
            inner_dt: self.configure.inner_dt,
            outer_dt: self.configure.outer_dt,
            next_tick: 0,
            phase: Phase::Idle,
        })
    }
}

/// Guidance and controller, stepped once per inner tick.
#[derive(Clone, Debug)]
pub struct Onboard {
    controller: Controller,
    guidance: Guidance<f32, MISSION_CAPACITY>,
    outer_every: u32,
    inner_dt: f32,
    outer_dt: f32,
    next_tick: u32,
    phase: Phase,
}

impl Onboard {
    /// Ticks flown.
    pub fn ticks(&self) -> u32 {
        self.next_tick
    }

    /// One inner tick on `sensor`: guidance and the outer update every
    /// `outer_every` ticks (tick 0 first), the inner update every tick.
    /// `clock` times the parts ([`Reply::timing`]; `total` is left 0 for
    /// the caller, who sees the whole tick).
    ///
    /// # Errors
    ///
    /// [`Fault::Tick`] when the frame is not the next tick (a frame was
    /// lost, repeated or is late), [`Fault::Schedule`] when the host's
    /// outer flag disagrees: the tick is not flown.
    pub fn step(&mut self, sensor: &Sensor, clock: &mut impl Clock) -> Result<Reply, Fault> {
        if sensor.tick != self.next_tick {
            return Err(Fault::Tick {
                expected: self.next_tick,
                got: sensor.tick,
            });
        }
        let outer = sensor.tick % self.outer_every == 0;
        if sensor.is_outer() != outer {
            return Err(Fault::Schedule { tick: sensor.tick });
        }
        let meas: Measurement<f32> = sensor.measurement;
        let controller = self.controller.as_dyn();
        let t0 = clock.now();
        if let Some(time) = sensor.outer_time {
            let g = self.guidance.update(time, &meas);
            self.phase = g.phase;
            controller.update_outer(&meas, &g.setpoint, self.outer_dt);
        }
        let t1 = clock.now();
        let command = controller.update_inner(&meas, self.inner_dt);
        let t2 = clock.now();
        let values = controller.telemetry();
        let n = values.len().min(TELEMETRY_MAX);
        // NOTE: cannot fail: at most TELEMETRY_MAX values.
        let telemetry = heapless::Vec::from_slice(&values[..n]).unwrap_or_default();
        self.next_tick += 1;
        // NOTE: the status has 10 flags: its bits fit a u16.
        let status = command.status.bits() as u16;
        Ok(Reply {
            tick: sensor.tick,
            rotor_speed: command.rotor_speed,
            u: command.u,
            attitude_reference: command.attitude_reference,
            status,
            telemetry,
            phase: self.phase as u8,
            timing: TickTiming {
                outer: if outer { clock.since(t0, t1) } else { 0 },
                inner: clock.since(t1, t2),
                total: 0,
            },
        })
    }
}

/// The board's side of a session, message by message: what a board image
/// runs between its link and its tick interrupt.
#[derive(Clone, Debug, Default)]
pub enum Session {
    /// Waiting for [`Down::Configure`].
    #[default]
    Idle,
    /// Receiving the mission.
    Loading(Loader),
    /// Flying: one sensor frame per tick.
    Flying(Onboard),
    /// Finished or faulted: every message is refused.
    Over,
}

impl Session {
    /// The answer to `message`; `clock` times a tick. A fault ends the
    /// session.
    pub fn handle(&mut self, message: &Down, clock: &mut impl Clock) -> Up {
        match self.answer(message, clock) {
            Ok(up) => up,
            Err(fault) => {
                *self = Self::Over;
                Up::Fault(fault)
            }
        }
    }

    /// Whether sensor frames are expected (the tick timer should run).
    pub fn is_flying(&self) -> bool {
        matches!(self, Self::Flying(_))
    }

    /// The inner-loop period while flying, s.
    pub fn inner_dt(&self) -> Option<f32> {
        match self {
            Self::Flying(onboard) => Some(onboard.inner_dt),
            _ => None,
        }
    }

    fn answer(&mut self, message: &Down, clock: &mut impl Clock) -> Result<Up, Fault> {
        match (core::mem::take(self), message) {
            (Self::Idle, Down::Configure(c)) => {
                *self = Self::Loading(Loader::new(c)?);
                Ok(Up::Ack { index: u16::MAX })
            }
            (Self::Loading(mut loader), Down::Segment { index, segment }) => {
                loader.push(*index, *segment)?;
                *self = Self::Loading(loader);
                Ok(Up::Ack { index: *index })
            }
            (Self::Loading(loader), Down::Start) => {
                *self = Self::Flying(loader.finish()?);
                Ok(Up::Started)
            }
            (Self::Flying(mut onboard), Down::Sensor(s)) => {
                let reply = onboard.step(s, clock)?;
                *self = Self::Flying(onboard);
                Ok(Up::Reply(reply))
            }
            (Self::Flying(onboard), Down::Finish { ticks }) if *ticks == onboard.ticks() => {
                *self = Self::Over;
                Ok(Up::Finished { ticks: *ticks })
            }
            _ => Err(Fault::Unexpected),
        }
    }
}

#[cfg(test)]
mod tests {
    //! A session with each controller a board flies: it is built from its
    //! setup, and its replies carry its own telemetry.

    use super::*;
    use crate::wire::{ControllerSetup, Sensor};
    use quad_control::Measurement;

    fn configure(controller: ControllerSetup) -> Down {
        Down::Configure(Configure {
            version: VERSION,
            controller,
            segments: 1,
            outer_every: 5,
            inner_dt: 0.001,
            outer_dt: 0.005,
        })
    }

    fn hover() -> Measurement<f32> {
        Measurement {
            position: [0.0, 0.0, 1.0],
            ..Measurement::default()
        }
    }

    /// Configures a session with `controller` and flies `ticks` ticks at
    /// hover; the last reply.
    fn fly(controller: ControllerSetup, ticks: u32) -> Reply {
        let mut session = Session::default();
        let clock = &mut NoClock;
        let ack = session.handle(&configure(controller), clock);
        assert_eq!(ack, Up::Ack { index: u16::MAX });
        let segment = quad_guidance::Segment::Hover { duration: 1.0 };
        let ack = session.handle(&Down::Segment { index: 0, segment }, clock);
        assert_eq!(ack, Up::Ack { index: 0 });
        assert_eq!(session.handle(&Down::Start, clock), Up::Started);
        let mut last = None;
        for tick in 0..ticks {
            let sensor = Sensor {
                tick,
                outer_time: (tick % 5 == 0).then_some(tick as f32 * 0.001),
                measurement: hover(),
            };
            match session.handle(&Down::Sensor(sensor), clock) {
                Up::Reply(r) => last = Some(r),
                other => panic!("tick {tick}: {other:?}"),
            }
        }
        last.expect("at least one tick")
    }

    #[test]
    fn each_controller_flies_and_replies_with_its_own_telemetry() {
        let cases = [
            (
                ControllerSetup::Smc(quad_smc::Config::tuned()),
                quad_smc::TELEMETRY.len(),
            ),
            (
                ControllerSetup::Pid(quad_pid::Config::tuned()),
                quad_pid::TELEMETRY.len(),
            ),
            (
                ControllerSetup::Se3(quad_se3::Config::tuned()),
                quad_se3::TELEMETRY.len(),
            ),
        ];
        for (setup, channels) in cases {
            let name = match setup {
                ControllerSetup::Smc(_) => "smc",
                ControllerSetup::Pid(_) => "pid",
                ControllerSetup::Se3(_) => "se3",
            };
            let reply = fly(setup, 20);
            assert_eq!(reply.telemetry.len(), channels, "{name}");
            assert!(channels <= TELEMETRY_MAX, "{name}");
            // At hover on the reference, the thrust holds the weight of
            // the model (0.65 kg, Table 1) within a few per cent.
            let weight = 0.65 * 9.81;
            assert!(
                (reply.u[0] - weight).abs() < 0.05 * weight,
                "{name}: thrust {} N",
                reply.u[0]
            );
            assert!(reply.rotor_speed.iter().all(|w| w.is_finite() && *w > 0.0));
        }
    }

    #[test]
    fn a_configuration_the_controller_refuses_is_a_fault() {
        let mut pid = quad_pid::Config::<f32>::tuned();
        pid.min_thrust_ratio = 1.0;
        let mut session = Session::default();
        let up = session.handle(&configure(ControllerSetup::Pid(pid)), &mut NoClock);
        assert_eq!(up, Up::Fault(Fault::Controller));
        assert!(matches!(session, Session::Over));
    }
}
