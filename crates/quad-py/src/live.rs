//! The live view from Python: `quadsim.run(..., live=True)` and the RL
//! envs' `render_mode="foxglove"` serve through quad-live (the CLI's `--live`
//! server: Foxglove's SDK, 127.0.0.1), with the CLI's defaults (port 8765,
//! real time, serving the last state until Ctrl-C).

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyString;
use quad_live::{Live, LiveError, Speed};

use crate::{args, errors, interrupt};

/// `port`, `speed` and `live_linger` of a live view.
pub(crate) struct LiveOptions {
    pub(crate) port: u16,
    pub(crate) speed: Speed,
    /// `None`: until Ctrl-C.
    pub(crate) linger: Option<Duration>,
}

impl LiveOptions {
    /// From the Python arguments (`None`: the CLI's default), each refused
    /// naming it: `port` 0 to 65535 (0: a free one), `speed` a factor from
    /// 0.001 to 1e6 or `"max"`, `live_linger` 0 to 86400 s or `None`.
    pub(crate) fn from_args(
        port: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        linger: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let port = match port {
            None => quad_live::DEFAULT_PORT,
            Some(p) => args::integer(p, "port", 0, 65_535)? as u16,
        };
        let speed = match speed {
            None => Speed::Factor(1.0),
            Some(s) if s.is_instance_of::<PyString>() => {
                let text: String = s.extract()?;
                if text != "max" {
                    return Err(errors::argument(format!(
                        "speed = {}: a factor from 0.001 to 1e6 (sim seconds per wall second) or \"max\"",
                        args::shown(s)
                    )));
                }
                Speed::Max
            }
            Some(s) => {
                let x = args::number(s, "speed")?;
                if !(1e-3..=1e6).contains(&x) {
                    return Err(errors::argument(format!(
                        "speed = {}: a factor from 0.001 to 1e6 (sim seconds per wall second) or \"max\"",
                        args::shown(s)
                    )));
                }
                Speed::Factor(x)
            }
        };
        let linger = match linger {
            None => None,
            Some(l) if l.is_none() => None,
            Some(l) => {
                let s = args::number(l, "live_linger")?;
                if !(0.0..=86_400.0).contains(&s) {
                    return Err(errors::argument(format!(
                        "live_linger = {}: seconds from 0 to 86400, or None (until Ctrl-C)",
                        args::shown(l)
                    )));
                }
                Some(Duration::from_secs_f64(s))
            }
        };
        Ok(Self {
            port,
            speed,
            linger,
        })
    }
}

/// Writes `text` to Python's `sys.stderr` (where a notebook shows it).
fn stderr(py: Python<'_>, text: &str) -> PyResult<()> {
    let err = py.import("sys")?.getattr("stderr")?;
    err.call_method1("write", (text,))?;
    err.call_method0("flush")?;
    Ok(())
}

/// Starts a live view named `name` of rows of `layout` and says where on
/// stderr, as `quad run --live` does.
///
/// # Errors
///
/// `OutputError` (an `OSError`) naming the port when it is taken.
pub(crate) fn start(
    py: Python<'_>,
    name: &str,
    layout: &quad_sim::channels::Layout,
    geometry: quad_live::Geometry,
    options: &LiveOptions,
) -> PyResult<Live> {
    let live =
        Live::start(name, layout, geometry, options.port, options.speed).map_err(|e| match e {
            LiveError::Bind { port, .. } => errors::output(format!(
                "{e}\nhelp (Python): pass another port=N (0 picks a free one); port was {port}"
            )),
            e => errors::output(e.to_string()),
        })?;
    stderr(
        py,
        &format!(
            "live: serving the run at {} (Foxglove: Open connection, Foxglove WebSocket; \
             layout docs/foxglove/quadsim-layout.json)\n",
            live.url()
        ),
    )?;
    Ok(live)
}

/// [`start`] for a run of `plan` whose rows have `layout`'s channels (the
/// scenario's controller's, or a Python controller's own).
pub(crate) fn start_for(
    py: Python<'_>,
    plan: &quad_scenario::Plan,
    layout: &quad_sim::channels::Layout,
    options: &LiveOptions,
) -> PyResult<Live> {
    let geometry = quad_live::Geometry::of(&plan.setup.plant);
    start(py, &plan.setup.name, layout, geometry, options)
}

/// Sends the rest of the rows at the view's pace and serves the last
/// state for the linger time (`None`: until Ctrl-C), off the GIL. Ctrl-C
/// ends the view: the run is over, so it is not an error (the CLI exits
/// with the run's code then).
pub(crate) fn finish(py: Python<'_>, live: Live, linger: Option<Duration>) -> PyResult<()> {
    let until = match linger {
        Some(d) => format!("for {} s", d.as_secs_f64()),
        None => "until Ctrl-C".into(),
    };
    stderr(
        py,
        &format!(
            "live: the run is over; its rows are sent at the view's pace, then its last state \
             is served at {} {until}\n",
            live.url()
        ),
    )?;
    let done = interrupt::interruptible(
        py,
        |stop: &AtomicBool| live.finish_until(linger, stop),
        |_| Ok(()),
    );
    match done {
        Ok(()) => Ok(()),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => Ok(()),
        Err(e) => Err(e),
    }
}

/// The live view of an RL env (`render_mode="foxglove"`): every step's
/// state as a row of quad-sim's core channels (no controller telemetry),
/// its time running on over the episodes so that the view's pace holds.
pub(crate) struct EnvView {
    live: Live,
    recorder: quad_live::LiveRecorder,
    row: [f64; ch::CORE_COUNT],
    t: f64,
}

use quad_sim::channels as ch;

impl EnvView {
    /// Serves `env`'s episodes with `options`.
    pub(crate) fn start(
        py: Python<'_>,
        env: &quad_env::Env,
        options: &LiveOptions,
    ) -> PyResult<Self> {
        let layout = ch::Layout::new(&[]);
        let geometry = quad_live::Geometry::of(env.params());
        let name = format!("{} env", env.config().task.name());
        let live = start(py, &name, &layout, geometry, options)?;
        let recorder = live.recorder();
        Ok(Self {
            live,
            recorder,
            row: [f64::NAN; ch::CORE_COUNT],
            t: 0.0,
        })
    }

    /// The address served.
    pub(crate) fn url(&self) -> String {
        self.live.url()
    }

    /// Sends `env`'s state, `dt` s after the last one sent.
    pub(crate) fn record(&mut self, env: &quad_env::Env, dt: f64) {
        use quad_sim::Recorder;
        self.t += dt;
        let s = env.state();
        let p = env.params();
        let (roll, pitch, yaw) = s.attitude.euler_angles();
        let (reference, _) = env.reference();
        let wind = env.wind();
        let r = &mut self.row;
        r[ch::T] = self.t;
        r[ch::X..=ch::Z].copy_from_slice(s.position.as_slice());
        r[ch::VX..=ch::VZ].copy_from_slice(s.velocity.as_slice());
        r[ch::ROLL] = roll;
        r[ch::PITCH] = pitch;
        r[ch::YAW] = yaw;
        r[ch::P..=ch::R].copy_from_slice(s.body_rate.as_slice());
        r[ch::X_REF..=ch::Z_REF].copy_from_slice(reference.as_slice());
        r[ch::ROLL_REF] = 0.0;
        r[ch::PITCH_REF] = 0.0;
        r[ch::YAW_REF] = 0.0;
        r[ch::U1] = p.thrust_coefficient * s.rotor_speed.iter().map(|w| w * w).sum::<f64>();
        r[ch::W1..=ch::W4].copy_from_slice(&s.rotor_speed);
        r[ch::WIND_X..=ch::WIND_Z].copy_from_slice(wind.as_slice());
        self.recorder.record(&self.row);
    }

    /// Sends the rest at the view's pace, then serves the last state for
    /// `linger` (`None`: until Ctrl-C); Ctrl-C ends it.
    pub(crate) fn finish(self, py: Python<'_>, linger: Option<Duration>) -> PyResult<()> {
        drop(self.recorder);
        finish(py, self.live, linger)
    }
}
