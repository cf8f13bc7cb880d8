//! The bounded fuzz run of every reader (see the `hola-fuzz` crate docs), and the replay of
//! every input that once broke a property (`fuzz/regressions/<target>/`).
//!
//! `HOLA_FUZZ_SECONDS` (default 20) is the time of the whole run, shared by the targets;
//! `HOLA_FUZZ_SEED` fixes the seed (default: from the clock, printed for a replay). A failing
//! input is written to `target/fuzz-failures/<target>-<n>.txt` and named in the failure.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use hola_fuzz::{corpus, mutate, Target, Verdict, TARGETS};
use planner::rng::Rng;

/// The memory budget of the whole test process: an allocation that would go above it fails
/// (and the process aborts, naming the size): no input may allocate beyond it.
const BUDGET: usize = 1 << 30;

/// The time one input may take (a debug build on a loaded machine included).
const PER_INPUT: Duration = Duration::from_secs(10);

/// The largest mutated input, in bytes.
const MAX_LEN: usize = 256 << 10;

struct Budgeted;

static IN_USE: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to `System` with the same layout; the counter only
// decides whether to forward an allocation.
unsafe impl GlobalAlloc for Budgeted {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size() > BUDGET {
            IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: `ptr` was allocated by `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Budgeted = Budgeted;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Runs `target` on `input` in a worker thread: the verdict, or a message for a panic, a
/// broken property or an input that took longer than [`PER_INPUT`].
fn judge(target: Target, input: &str) -> Result<Verdict, String> {
    let (tx, rx) = mpsc::channel();
    let text = input.to_string();
    std::thread::Builder::new()
        .name(format!("fuzz-{}", target.name()))
        .spawn(move || {
            let r = std::panic::catch_unwind(|| target.run(&text));
            let _ = tx.send(r);
        })
        .expect("a worker thread");
    match rx.recv_timeout(PER_INPUT) {
        Ok(Ok(Ok(v))) => Ok(v),
        Ok(Ok(Err(f))) => Err(f.to_string()),
        Ok(Err(p)) => Err(format!(
            "panic: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
        Err(_) => Err(format!("hang: more than {PER_INPUT:?}")),
    }
}

/// Saves a failing input and returns where.
fn save_failure(target: Target, n: usize, input: &str) -> PathBuf {
    let dir = root().join("../target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join(format!("{}-{n}.txt", target.name()));
    let _ = std::fs::write(&p, input);
    p
}

#[test]
fn every_seed_of_the_corpus_is_accepted() {
    for t in TARGETS {
        let seeds = corpus(&root().join("corpus"), t).expect("the corpus folder");
        assert!(!seeds.is_empty(), "no seed for {}", t.name());
        for (name, text) in seeds {
            assert_eq!(judge(t, &text), Ok(Verdict::Accepted), "{name}");
        }
    }
}

#[test]
fn regressions_break_no_property() {
    for t in TARGETS {
        let Ok(cases) = corpus(&root().join("regressions"), t) else {
            continue;
        };
        for (name, text) in cases {
            if let Err(e) = judge(t, &text) {
                panic!("{name}: {e}");
            }
        }
    }
}

#[test]
fn mutated_inputs_break_no_property() {
    let seconds: f64 = std::env::var("HOLA_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20.0);
    let seed: u64 = std::env::var("HOLA_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_nanos() as u64)
        });
    eprintln!("fuzz: seed {seed} (HOLA_FUZZ_SEED), {seconds} s (HOLA_FUZZ_SECONDS)");
    let per_target = Duration::from_secs_f64(seconds / TARGETS.len() as f64);
    let mut rng = Rng::new(seed);
    let mut failures = Vec::new();
    for t in TARGETS {
        let seeds = corpus(&root().join("corpus"), t).expect("the corpus folder");
        let start = Instant::now();
        let (mut runs, mut accepted) = (0usize, 0usize);
        while start.elapsed() < per_target {
            let (_, seed_text) = rng.choose(&seeds).expect("a seed");
            let input = mutate(seed_text, &mut rng, MAX_LEN);
            runs += 1;
            match judge(t, &input) {
                Ok(Verdict::Accepted) => accepted += 1,
                Ok(Verdict::Refused) => {}
                Err(e) => {
                    let p = save_failure(t, failures.len(), &input);
                    failures.push(format!("{}: {e} (input: {})", t.name(), p.display()));
                    if e.starts_with("hang") {
                        // The worker is stuck: stop here.
                        panic!("{}", failures.join("\n"));
                    }
                }
            }
        }
        eprintln!("fuzz: {}: {runs} inputs, {accepted} accepted", t.name());
    }
    assert!(failures.is_empty(), "seed {seed}:\n{}", failures.join("\n"));
}
