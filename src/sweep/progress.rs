//! Progress reporting: an indicatif bar on a terminal, plain periodic lines otherwise (batch
//! schedulers, CI), nothing when quiet.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How to report progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar if stderr is a terminal, plain lines otherwise.
    Auto,
    /// Plain lines every `interval`.
    Plain,
    /// Nothing.
    Quiet,
}

/// A progress reporter over a known number of jobs.
pub(crate) struct Progress {
    bar: Option<ProgressBar>,
    plain: Option<(Instant, Duration)>,
    start: Instant,
    done: u64,
    total: u64,
}

impl Progress {
    /// Starts reporting `total` jobs.
    pub fn new(mode: ProgressMode, total: u64) -> Self {
        let mode = match mode {
            ProgressMode::Auto if std::io::stderr().is_terminal() => None,
            ProgressMode::Auto | ProgressMode::Plain => Some(ProgressMode::Plain),
            ProgressMode::Quiet => Some(ProgressMode::Quiet),
        };
        let bar = mode.is_none().then(|| {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} jobs  {per_sec}  ETA {eta}")
                    .expect("valid template"),
            );
            b
        });
        let plain =
            (mode == Some(ProgressMode::Plain)).then(|| (Instant::now(), Duration::from_secs(10)));
        Progress {
            bar,
            plain,
            start: Instant::now(),
            done: 0,
            total,
        }
    }

    /// `n` more jobs are done.
    pub(crate) fn inc(&mut self, n: u64) {
        self.done += n;
        if let Some(b) = &self.bar {
            b.inc(n);
        }
        if let Some((last, every)) = &mut self.plain {
            if last.elapsed() >= *every {
                *last = Instant::now();
                let t = self.start.elapsed().as_secs_f64();
                let rate = self.done as f64 / t.max(1e-9);
                let eta = (self.total - self.done.min(self.total)) as f64 / rate.max(1e-9);
                eprintln!(
                    "gearsweep: {}/{} jobs ({:.1}%), {:.0} jobs/s, ETA {:.0} s",
                    self.done,
                    self.total,
                    100.0 * self.done as f64 / self.total.max(1) as f64,
                    rate,
                    eta
                );
            }
        }
    }

    /// Stops the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
