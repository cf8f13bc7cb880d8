//! Progress: an `indicatif` bar on a terminal, plain periodic lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Progress of a run over `total` cases.
pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    total: u64,
    done: AtomicU64,
    findings: AtomicU64,
    last: Mutex<Instant>,
    start: Instant,
}

impl Progress {
    /// A progress display if `enabled` (a bar on a terminal, lines every 10 s otherwise).
    pub fn new(total: u64, enabled: bool) -> Progress {
        let tty = std::io::stderr().is_terminal();
        let bar = (enabled && tty).then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} cases {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        Progress {
            bar,
            plain: enabled && !tty,
            total,
            done: AtomicU64::new(0),
            findings: AtomicU64::new(0),
            last: Mutex::new(Instant::now()),
            start: Instant::now(),
        }
    }

    /// One case done with `findings` findings.
    pub fn tick(&self, findings: usize) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let f = self.findings.fetch_add(findings as u64, Ordering::Relaxed) + findings as u64;
        if let Some(b) = &self.bar {
            b.set_position(done);
            b.set_message(format!("{f} findings"));
        } else if self.plain {
            let mut last = self.last.lock().expect("progress");
            if last.elapsed() >= Duration::from_secs(10) {
                *last = Instant::now();
                eprintln!(
                    "progress: {done}/{} cases, {f} findings, {:.0} s",
                    self.total,
                    self.start.elapsed().as_secs_f64()
                );
            }
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
