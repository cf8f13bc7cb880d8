//! Progress: an `indicatif` bar on a terminal, plain periodic lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Progress of a run over `total` items (cases, jobs, …).
pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    unit: &'static str,
    what: &'static str,
    total: u64,
    done: AtomicU64,
    findings: AtomicU64,
    last: Mutex<Instant>,
    start: Instant,
}

impl Progress {
    /// A progress display of cases and their findings if `enabled` (a bar on a terminal,
    /// lines every 10 s otherwise).
    pub fn new(total: u64, enabled: bool) -> Progress {
        Progress::counting(total, enabled, "cases", "findings")
    }

    /// A progress display of `total` items named `unit` (`"jobs"`), with a running count of
    /// `what` (`"findings"`, `"records"`) given to [`Progress::tick`].
    pub fn counting(total: u64, enabled: bool, unit: &'static str, what: &'static str) -> Progress {
        let tty = std::io::stderr().is_terminal();
        let bar = (enabled && tty).then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(&format!(
                    "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} (eta {{eta}}) {{msg}}"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        Progress {
            bar,
            plain: enabled && !tty,
            unit,
            what,
            total,
            done: AtomicU64::new(0),
            findings: AtomicU64::new(0),
            last: Mutex::new(Instant::now()),
            start: Instant::now(),
        }
    }

    /// One item done, adding `findings` to the running count.
    pub fn tick(&self, findings: usize) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let f = self.findings.fetch_add(findings as u64, Ordering::Relaxed) + findings as u64;
        if let Some(b) = &self.bar {
            b.set_position(done);
            b.set_message(format!("{f} {}", self.what));
        } else if self.plain {
            let mut last = self.last.lock().expect("progress");
            if last.elapsed() >= Duration::from_secs(10) {
                *last = Instant::now();
                let el = self.start.elapsed().as_secs_f64();
                let left = el / done as f64 * self.total.saturating_sub(done) as f64;
                eprintln!(
                    "progress: {done}/{} {}, {f} {}, {el:.0} s elapsed, ~{left:.0} s left",
                    self.total, self.unit, self.what,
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
