//! The errors of the experiments: each names the file, instance or setting it is about.

use instances::Detection;
use std::num::ParseIntError;
use std::path::PathBuf;
use std::sync::Arc;

/// An error of the experiments library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A map file is not a libMultiRobotPlanning instance.
    #[error("{}: not an instance file: {source}", path.display())]
    NotAnInstance {
        /// The file.
        path: PathBuf,
        /// The YAML error.
        #[source]
        source: serde_yaml_ng::Error,
    },
    /// An obstacle of a map file is outside its grid.
    #[error("{}: obstacle ({x},{y}) is outside the grid", path.display())]
    ObstacleOutside {
        /// The map file.
        path: PathBuf,
        /// Its column.
        x: u32,
        /// Its row.
        y: u32,
    },
    /// A folder without `maps/` and `plans/`.
    #[error("{}: not a benchmark folder (needs maps/ and plans/)", .0.display())]
    NotABenchmark(PathBuf),
    /// The benchmark's `maps/` folder could not be listed.
    #[error("{}: cannot list the benchmark's maps: {source}", path.display())]
    ListMaps {
        /// The folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An instance or plan file breaks a rule (`instances`' error names file, line, robot).
    #[error(transparent)]
    Instances(#[from] instances::Error),
    /// A verification, synthesis or simulation failed on one instance.
    #[error("{instance} / {task}: {source}")]
    Job {
        /// The instance.
        instance: String,
        /// The job's task (a schedule or `announce`).
        task: String,
        /// What failed (one of the job's errors below).
        #[source]
        source: Box<Error>,
    },
    /// The error of loading an instance, shared by every job of the instance.
    #[error(transparent)]
    Shared(Arc<Error>),
    /// A job's schedule could not be built from its spec (the message of
    /// `Schedule::from_spec`).
    #[error("{0}")]
    Schedule(#[source] hola_core::error::ValueError),
    /// A job's one-thread pool could not be started.
    #[error("cannot start a worker thread: {0}")]
    Thread(#[source] rayon::ThreadPoolBuildError),
    /// The bold attacker's simulator refused the problem.
    #[error("bold attacker ({detection:?}): {source}")]
    Bold {
        /// The detection mode simulated.
        detection: Detection,
        /// The simulator's error.
        #[source]
        source: simulation::bold::BoldError,
    },
    /// A bold-ablation folder or file that is not what `docs/ablation/run.sh` writes.
    #[error("{}: {message}", path.display())]
    Ablation {
        /// The folder or file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The public code's bold attacker, replayed (`--bold-policy reference`), refused a
    /// problem or a scenario.
    #[error("bold attacker, reference policy ({detection:?}): {source}")]
    Reference {
        /// The detection mode simulated.
        detection: Detection,
        /// The replay's error.
        #[source]
        source: simulation::reference_bold::ReferenceError,
    },
    /// The bold attacker could not be simulated on one scenario.
    #[error("bold attacker ({detection:?}): attacker #{attacker}, forbidden cell ({},{}): {source}", cell.0, cell.1)]
    BoldScenario {
        /// The detection mode simulated.
        detection: Detection,
        /// The attacker.
        attacker: usize,
        /// The forbidden cell `(x, y)`.
        cell: (u32, u32),
        /// The simulator's error.
        #[source]
        source: simulation::bold::BoldError,
    },
    /// A verifier could not verify the scenarios of a schedule.
    #[error("{verifier}: {source}")]
    Verification {
        /// The verifier configuration.
        verifier: String,
        /// The verification's error.
        #[source]
        source: verifier::stealthy::VerifyError,
    },
    /// The announcement synthesis failed (an invalid problem or an engine's internal
    /// error).
    #[error("{verifier}: synthesis: {source}")]
    Synthesis {
        /// The verifier configuration.
        verifier: String,
        /// The engine's error.
        #[source]
        source: instances::EngineError,
    },
    /// Not a research question (`1`..`6` or `rq1`..`rq6`).
    #[error("unknown research question `{0}` (expected 1..6)")]
    UnknownRq(String),
    /// Not an engine of `verifier::EngineKind` (its message).
    #[error("{0}")]
    UnknownEngine(#[source] hola_core::error::ValueError),
    /// The `X` of a verifier's horizon `T+X` is not a non-negative integer: the verifier
    /// and the `X` as given, and the parse error.
    #[error("verifier `{0}`: `{1}` is not a non-negative integer")]
    HorizonExtra(String, String, #[source] ParseIntError),
    /// The `X` of a verifier's horizon `T+X` is above
    /// [`hola_core::limits::MAX_HORIZON`] (it would wrap around when added to `T`).
    #[error(
        "verifier `{0}`: `T+{1}` is above the largest supported horizon {max}",
        max = hola_core::limits::MAX_HORIZON
    )]
    HorizonTooLarge(String, usize),
    /// A verifier's horizon is neither `T` nor `T+X`.
    #[error("verifier `{0}`: the horizon must be `T` or `T+X` (e.g. paper@T+100)")]
    HorizonForm(String),
    /// A `--shard` without `/`.
    #[error("--shard `{0}`: expected i/n (1 ≤ i ≤ n)")]
    ShardForm(String),
    /// A number of a `--shard i/n` is not an integer: the shard and the part as given,
    /// and the parse error.
    #[error("--shard `{0}`: `{1}` is not an integer")]
    ShardNumber(String, String, #[source] ParseIntError),
    /// A `--shard i/n` with `i = 0`, `n = 0` or `i > n`.
    #[error("--shard `{0}`: need 1 ≤ i ≤ n (shards are numbered from 1)")]
    ShardRange(String),
    /// An empty grid of `k`, or a `k = 0` in it.
    #[error("the grid of k must be non-empty and every k at least 1 (--k 1,5,9)")]
    BadKGrid,
    /// No sensor model.
    #[error("no sensor model given")]
    NoSensor,
    /// No verifier configuration.
    #[error("no verifier given")]
    NoVerifier,
    /// No attacker or no forbidden cell per instance.
    #[error("at least one attacker and one forbidden cell per instance")]
    NoScenario,
    /// No research question.
    #[error("no research question selected")]
    NoRq,
    /// A plot could not be drawn.
    #[error("plot {}: {source}", path.display())]
    Plot {
        /// The output file.
        path: PathBuf,
        /// The drawing backend's error (its type depends on the backend).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// No TrueType font was found for the text of the plot.
    #[error("plot {}: no TrueType font found for the plots' text (install DejaVu Sans, or set HOLA_FONT=FILE.ttf)", .0.display())]
    NoFont(PathBuf),
}

/// The result type of this crate.
pub type Result<T> = std::result::Result<T, Error>;
