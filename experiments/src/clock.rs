//! Wall-clock and CPU time of the parts of a job.
//!
//! The machine that runs the experiments is usually shared, so wall-clock times depend on
//! the load; the CPU time of the thread that ran a part does not (every part of a job runs
//! on one thread: the job pins the certified synthesis, which is parallel inside, to a
//! one-thread pool). CPU time comes from `/proc/thread-self/schedstat` (Linux); elsewhere
//! it is `None`.

use std::time::Instant;

/// CPU time of the calling thread in nanoseconds (`None` where the kernel does not say).
pub fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// A started measurement.
#[derive(Copy, Clone, Debug)]
pub struct Stopwatch {
    wall: Instant,
    cpu: Option<u64>,
}

impl Stopwatch {
    /// Starts now, on the calling thread.
    pub fn start() -> Stopwatch {
        Stopwatch {
            wall: Instant::now(),
            cpu: thread_cpu_ns(),
        }
    }

    /// Wall-clock milliseconds since the start.
    pub fn wall_ms(&self) -> f64 {
        self.wall.elapsed().as_secs_f64() * 1e3
    }

    /// CPU milliseconds of the calling thread since the start (call it on the starting
    /// thread).
    pub fn cpu_ms(&self) -> Option<f64> {
        let (a, b) = (self.cpu?, thread_cpu_ns()?);
        Some(b.saturating_sub(a) as f64 / 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work_and_not_with_sleep() {
        let Some(_) = thread_cpu_ns() else {
            eprintln!("skipped: no /proc/thread-self/schedstat here");
            return;
        };
        let w = Stopwatch::start();
        std::thread::sleep(std::time::Duration::from_millis(30));
        let slept = w.cpu_ms().unwrap();
        assert!(w.wall_ms() >= 30.0);
        assert!(slept < 20.0, "sleeping is not CPU time: {slept} ms");
        let w = Stopwatch::start();
        let mut x = 0u64;
        while w.wall_ms() < 40.0 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        assert!(w.cpu_ms().unwrap() > 0.0, "busy work is CPU time");
    }
}
