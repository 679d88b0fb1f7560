//! The progress bar of `quad run`: on stderr, only when stderr is a terminal,
//! not with `--quiet`, and only for a run that takes longer than about a
//! second (it appears once the projected run time exceeds that).

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Projected run time above which the bar is shown.
const SHOW_ABOVE: Duration = Duration::from_secs(1);
/// Time before the projection is trusted.
const WARM_UP: Duration = Duration::from_millis(150);
/// Resolution of the bar.
const TICKS: u64 = 1000;

/// A progress bar that starts itself when the run turns out to be long.
pub struct Progress {
    enabled: bool,
    start: Instant,
    duration: f64,
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar for a run of `duration` s of sim time; `quiet` disables it, and
    /// so does a stderr that is not a terminal.
    pub fn new(quiet: bool, duration: f64) -> Self {
        let enabled = !quiet && std::io::stderr().is_terminal();
        Self {
            enabled,
            start: Instant::now(),
            duration,
            bar: None,
        }
    }

    /// Reports the fraction of the run done, in [0, 1].
    pub fn update(&mut self, fraction: f64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() {
            let elapsed = self.start.elapsed();
            if elapsed < WARM_UP || fraction <= 0.0 || fraction >= 1.0 {
                return;
            }
            if elapsed.as_secs_f64() / fraction < SHOW_ABOVE.as_secs_f64() {
                return;
            }
            let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr());
            let style =
                ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {msg} (eta {eta})")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> ");
            bar.set_style(style);
            bar.set_prefix("simulating");
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position((fraction.clamp(0.0, 1.0) * TICKS as f64) as u64);
            bar.set_message(format!(
                "t = {:.1} / {} s",
                fraction * self.duration,
                self.duration
            ));
        }
    }

    /// Removes the bar.
    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}
