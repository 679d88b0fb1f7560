//! A quadsim run served live to Foxglove over its WebSocket protocol, by
//! Foxglove's own SDK (the `foxglove` crate's server): the vehicle's pose
//! on `/tf`, its scene (body, arms, rotor discs shaded by speed, the thrust
//! and the wind as arrows) on `/quadsim/vehicle`, the reference and the
//! paths, and every channel on `/quadsim/state`, the topics and message
//! paths of the MCAP file (docs/live-view.md).
//!
//! The closed loop only hands its rows to a [`LiveRecorder`], which copies
//! them into chunks sent to a player thread; the player paces them
//! ([`Speed`]) and logs them on the SDK's channels, whose server queues
//! each client's messages and drops the oldest when a client falls behind.
//! Nothing a viewer does reaches the run: the run's rows, files and
//! verdict are those of a run without the view.
//!
//! [`replay`] serves a recorded `run.mcap` the same way, message by
//! message.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use foxglove::{Context, WebSocketServerHandle};
use quad_sim::Recorder;
use quad_sim::channels::{Layout, T};

pub mod channels;
mod replay;

pub use channels::{SCENE, TOPICS};
pub use quad_output::mcap::scene::{self, Geometry};
pub use replay::{ReplayError, replay};

/// The port the live view listens on unless told otherwise (Foxglove's
/// default for a WebSocket connection).
pub const DEFAULT_PORT: u16 = 8765;

/// How fast rows are sent: `Factor(1.0)` is real time (a row at `t` is
/// sent `t` seconds of wall time after the first), `Factor(10.0)` ten
/// times faster; `Max` as fast as they come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// Sim seconds per wall second (> 0).
    Factor(f64),
    /// No pacing.
    Max,
}

/// The live view could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LiveError {
    /// The port is taken (another `quad --live`, a Foxglove bridge).
    #[error(
        "cannot serve the live view on 127.0.0.1:{port}: {source}\n\
         help: choose another port with --port N (0 picks a free one)"
    )]
    Bind {
        /// The port asked for.
        port: u16,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Anything else the SDK refused.
    #[error("live view: {0}")]
    Sdk(#[from] foxglove::FoxgloveError),
}

/// Rows per chunk the recorder sends the player.
const CHUNK_ROWS: usize = 32;

/// A live view being served.
pub struct Live {
    server: Option<WebSocketServerHandle>,
    port: u16,
    sender: Option<Sender<Vec<f64>>>,
    player: Option<JoinHandle<channels::Channels>>,
    width: usize,
    context: Arc<Context>,
    /// Set to stop the player before its last row (a Ctrl-C in Python).
    cancel: Arc<AtomicBool>,
}

/// Starts the SDK's WebSocket server on 127.0.0.1:`port` (0: a free
/// one), named `name`.
fn serve(
    context: &Arc<Context>,
    name: &str,
    port: u16,
) -> Result<WebSocketServerHandle, LiveError> {
    context
        .websocket_server()
        .name(format!("quadsim: {name}"))
        .bind("127.0.0.1", port)
        .start_blocking()
        .map_err(|e| match e {
            foxglove::FoxgloveError::Bind(source) => LiveError::Bind { port, source },
            e => LiveError::Sdk(e),
        })
}

impl Live {
    /// Serves a run named `name` whose rows have `layout`, its vehicle
    /// drawn with `geometry`, sent at `speed`.
    ///
    /// # Errors
    ///
    /// [`LiveError::Bind`] when the port is taken.
    pub fn start(
        name: &str,
        layout: &Layout,
        geometry: Geometry,
        port: u16,
        speed: Speed,
    ) -> Result<Self, LiveError> {
        let context = Context::new();
        let server = serve(&context, name, port)?;
        let port = server.port();
        let mut channels = channels::Channels::new(&context, layout, geometry)?;
        let (sender, rows) = channel::<Vec<f64>>();
        let width = layout.width();
        let cancel = Arc::new(AtomicBool::new(false));
        let cancelled = Arc::clone(&cancel);
        let player = std::thread::Builder::new()
            .name("quad-live".into())
            .spawn(move || {
                play(&rows, width, speed, &mut channels, &cancelled);
                channels
            })
            .map_err(|e| LiveError::Sdk(foxglove::FoxgloveError::IoError(e)))?;
        Ok(Self {
            server: Some(server),
            port,
            sender: Some(sender),
            player: Some(player),
            width,
            context,
            cancel,
        })
    }

    /// The port served.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The address a viewer connects to: `ws://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("ws://127.0.0.1:{}", self.port)
    }

    /// Connected viewers now.
    pub fn viewers(&self) -> usize {
        self.server
            .as_ref()
            .map_or(0, WebSocketServerHandle::client_count)
    }

    /// The recorder to hand the closed loop (as a watcher: quad-sim's
    /// `flight::fly_watched`); its rows go to the player when it is
    /// dropped at the latest.
    pub fn recorder(&self) -> LiveRecorder {
        LiveRecorder {
            sender: self.sender.clone(),
            width: self.width,
            chunk: Vec::with_capacity(self.width * CHUNK_ROWS),
        }
    }

    /// Waits until every row recorded has been sent (at the view's speed),
    /// then keeps serving the run's last state (its last row and whole
    /// paths, sent again every second, for a viewer that connects late)
    /// for `linger`, or until the process ends when `None`.
    pub fn finish(self, linger: Option<Duration>) {
        self.finish_until(linger, &AtomicBool::new(false));
    }

    /// [`Live::finish`], which ends within about 10 ms once `stop` is set
    /// (the rows not sent yet are dropped): Python's Ctrl-C.
    pub fn finish_until(mut self, linger: Option<Duration>, stop: &AtomicBool) {
        self.sender = None;
        let Some(player) = self.player.take() else {
            return;
        };
        while !player.is_finished() {
            if stop.load(Ordering::Relaxed) {
                self.cancel.store(true, Ordering::Relaxed);
                break;
            }
            std::thread::sleep(TICK);
        }
        let Ok(mut channels) = player.join() else {
            return;
        };
        let deadline = linger.map(|d| Instant::now() + d);
        let mut next = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            if now >= next {
                channels.publish_last();
                next = now + Duration::from_secs(1);
            }
            let wait = match deadline {
                Some(end) if now >= end => break,
                Some(end) => (end - now).min(TICK),
                None => TICK,
            };
            std::thread::sleep(wait);
        }
    }
}

/// How often a finishing view checks its stop flag.
const TICK: Duration = Duration::from_millis(10);

impl Drop for Live {
    fn drop(&mut self) {
        self.sender = None;
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
        let _ = &self.context;
    }
}

/// The closed loop's side of a live view: copies each row into a chunk,
/// sent to the player every 32 rows (one allocation per
/// chunk; no I/O, no formatting) and when dropped.
pub struct LiveRecorder {
    sender: Option<Sender<Vec<f64>>>,
    width: usize,
    chunk: Vec<f64>,
}

impl LiveRecorder {
    fn flush(&mut self) {
        if self.chunk.is_empty() {
            return;
        }
        let full = std::mem::replace(&mut self.chunk, Vec::with_capacity(self.width * CHUNK_ROWS));
        if let Some(sender) = &self.sender
            && sender.send(full).is_err()
        {
            // The player is gone (it never fails by itself): drop the rows.
            self.sender = None;
        }
    }
}

impl Recorder for LiveRecorder {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.chunk.extend_from_slice(&row[..self.width]);
        if self.chunk.len() >= self.width * CHUNK_ROWS {
            self.flush();
        }
    }
}

impl Drop for LiveRecorder {
    fn drop(&mut self) {
        self.flush();
    }
}

/// Sends the rows of `chunks` on `channels`, paced at `speed`, until the
/// recorders are dropped.
fn play(
    chunks: &Receiver<Vec<f64>>,
    width: usize,
    speed: Speed,
    channels: &mut channels::Channels,
    cancel: &AtomicBool,
) {
    let mut pace = Pace::new(speed);
    let mut last_path = None;
    for chunk in chunks {
        for row in chunk.chunks_exact(width) {
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            pace.wait_for(row[T]);
            channels.publish(row, &mut last_path);
        }
    }
    channels.finish_paths();
}

/// Wall-clock pacing of sim times.
struct Pace {
    speed: Speed,
    start: Option<(Instant, f64)>,
}

impl Pace {
    fn new(speed: Speed) -> Self {
        Self { speed, start: None }
    }

    /// Sleeps until sim time `t` is due.
    fn wait_for(&mut self, t: f64) {
        let Speed::Factor(factor) = self.speed else {
            return;
        };
        let (start, t0) = *self.start.get_or_insert((Instant::now(), t));
        let due = (t - t0) / factor;
        if !(due.is_finite() && due > 0.0) {
            return;
        }
        let due = start + Duration::from_secs_f64(due.min(86_400.0));
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quad_sim::channels::CORE_COUNT;

    fn geometry() -> Geometry {
        Geometry {
            arm_length: 0.23,
            rotor_speed_max: 400.0,
            thrust_max: 20.0,
        }
    }

    #[test]
    fn a_port_in_use_is_a_bind_error_naming_it() {
        let layout = Layout::new(&[]);
        let first = Live::start("a", &layout, geometry(), 0, Speed::Max).unwrap();
        let port = first.port();
        let Err(e) = Live::start("b", &layout, geometry(), port, Speed::Max) else {
            panic!("the second server bound port {port} too");
        };
        assert!(
            matches!(e, LiveError::Bind { port: p, .. } if p == port),
            "{e}"
        );
        assert!(e.to_string().contains(&format!("127.0.0.1:{port}")), "{e}");
    }

    #[test]
    fn every_recorded_row_is_played_and_the_view_ends_without_viewers() {
        let layout = Layout::new(&[]);
        let live = Live::start("rows", &layout, geometry(), 0, Speed::Factor(1000.0)).unwrap();
        {
            let mut recorder = live.recorder();
            for k in 0..1000 {
                let mut row = [0.0; CORE_COUNT];
                row[T] = k as f64 * 1e-3;
                recorder.record(&row);
            }
        }
        let start = Instant::now();
        // 1 s of sim time at 1000x, then no lingering.
        live.finish(Some(Duration::ZERO));
        assert!(start.elapsed() < Duration::from_secs(5));
    }

    #[test]
    fn a_stop_ends_a_real_time_view_and_its_lingering_at_once() {
        let layout = Layout::new(&[]);
        let live = Live::start("stop", &layout, geometry(), 0, Speed::Factor(1.0)).unwrap();
        {
            let mut recorder = live.recorder();
            for k in 0..10_000 {
                let mut row = [0.0; CORE_COUNT];
                row[T] = k as f64 * 1e-3;
                recorder.record(&row);
            }
        }
        let stop = AtomicBool::new(false);
        let start = Instant::now();
        std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(Duration::from_millis(200));
                stop.store(true, Ordering::Relaxed);
            });
            // 10 s of sim time at real time, then until stopped.
            live.finish_until(None, &stop);
        });
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "{:?}",
            start.elapsed()
        );
    }
}
