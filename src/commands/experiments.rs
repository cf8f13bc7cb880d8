//! `hola experiments`: the paper's experiments RQ1–RQ6 (§4 of `hola-paper.tex`) on a
//! benchmark folder, as jobs of the `experiments` library, one JSON Lines record per job in
//! `OUT/experiments.jsonl` through the shared writer [`crate::jsonl`]:
//! - resumable: a rerun skips the jobs already written (after truncating a partial last
//!   line); a rerun with other settings (verifiers, scenario counts, bold horizon, SAT
//!   refuter, hola version: every record carries them) is refused; SIGINT/SIGTERM exit 130
//!   with every written record whole;
//! - `--shard i/n` (1-based: `1/2` and `2/2` are the halves) takes every `n`-th job of the
//!   full job list; `hola merge` joins the parts into one `experiments.jsonl`;
//! - progress: a bar on a terminal, plain periodic lines otherwise (standard error).
//!
//! `hola report OUT` turns the records into tables and figures.

use std::collections::HashSet;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use engines::registry::EngineConfig;
use experiments::benchmark::Benchmark;
use experiments::config::{paper_k_grid, BoldChoice, Config, Rq, Shard, VerifierConfig};
use experiments::jobs::{job_list, JobKey};
use experiments::record::{Outcome, Record};
use instances::SensorModel;
use serde::{Deserialize, Serialize};
use simulation::reference_bold::{BoldPolicy, Switch, Switches};
use verifier::{CertifiedEngine, EngineKind};

use crate::jsonl::Settings;

/// The file of the records inside `--out`.
pub const RECORDS: &str = "experiments.jsonl";

/// Arguments of `hola experiments`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  \
    hola experiments --bench ../shared/benchmark --out runs/all\n  \
    hola experiments --bench ../shared/benchmark --out runs/quick --rq 4,5 --k 1,21,41 --instances 10\n  \
    hola experiments --bench ../shared/benchmark --out runs/p1 --shard 1/2   (and 2/2, then hola merge)\n  \
    hola report runs/all")]
#[command(mut_arg("sat_refuter", |a| a.help(
    "With the certified engine: when the exact engine's SAT continuation query is asked \
     (see `hola verify --sat-refuter`)")))]
#[command(mut_arg("fail_fast", |a| a.help(
    "Stop at the first job that fails; without it the failure is reported, the run goes \
     on, and it exits 1 at the end")))]
pub struct Args {
    /// Benchmark folder with `maps/`, `plans/` and optionally `instances.txt`.
    #[arg(long, default_value = "../shared/benchmark")]
    pub bench: PathBuf,
    /// Output folder; the records go to OUT/experiments.jsonl (appended; finished jobs are
    /// skipped on a rerun).
    #[arg(long)]
    pub out: PathBuf,
    /// Research questions to run, comma separated (1..6) [default: all].
    #[arg(long, value_delimiter = ',')]
    pub rq: Vec<Rq>,
    /// Only every n-th job starting at the i-th: `i/n`, 1 ≤ i ≤ n.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// Sensor model: von-neumann (the paper's text), moore (the paper's public code), or
    /// both (each its own set of jobs).
    #[arg(long, default_value = "von-neumann")]
    pub sensor: String,
    /// At most this many instances (in list order; instances.txt lists 10 per robot count
    /// in robot-count order, so take all 100 for every robot count).
    #[arg(long)]
    pub instances: Option<usize>,
    /// The grid of k for (1,k) and (k,k), comma separated [default: 1,5,9,…,41, SEMANTICS
    /// §7]. A reduced grid (e.g. 1,5) is for quick looks and tests.
    #[arg(long, value_delimiter = ',')]
    pub k: Vec<usize>,
    /// Verifier configurations, comma separated, as ENGINE@T or ENGINE@T+X (engines:
    /// certified, paper, paper-reach) [default: paper@T,paper@T+100,certified@T].
    #[arg(long, value_delimiter = ',')]
    pub verifiers: Vec<VerifierConfig>,
    #[command(flatten)]
    pub per_instance: super::batch::PerInstance,
    /// The bold attacker's horizon beyond the makespan: H = T + this.
    #[arg(long, default_value_t = 0, value_parser = super::horizon_arg)]
    pub bold_extra_horizon: usize,
    /// The bold attacker: `hola` (hola's own, rational) or `reference` (the paper's public
    /// code's attacker, replayed; docs/bold-attacker.md). A policy other than `hola` is
    /// recorded in the settings (`bold-policy`).
    #[arg(long, default_value = "hola")]
    pub bold_policy: BoldPolicy,
    /// With `--bold-policy reference`: switches to turn off, comma-separated (edge-wrap,
    /// removal-bug, first-neighbour, enter-observed-forbidden, dodge-switched-off,
    /// collision-checks, round-trip-shortcut, robust-rule, aggregation).
    #[arg(long, value_delimiter = ',')]
    pub bold_off: Vec<Switch>,
    // `--sat-refuter`, `--threads`, `--fail-fast` (two help texts reworded above).
    #[command(flatten)]
    pub run: super::batch::RunOptions,
}

/// One line of `experiments.jsonl`: the library's record and the run's settings.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(crate) struct Line {
    #[serde(flatten)]
    pub record: Record,
    /// Every setting that changes what a record says, and the hola version.
    pub settings: Settings,
}

/// Reads the records of an experiments JSON Lines file.
pub(crate) fn read_lines(path: &std::path::Path) -> Result<Vec<Line>> {
    crate::jsonl::read_records(path, "experiments")
}

/// Whether a JSON Lines file holds experiments records (its first record has `outcome`).
pub(crate) fn is_experiments_file(path: &std::path::Path) -> Result<bool> {
    use std::io::BufRead;
    let f =
        std::fs::File::open(path).with_context(|| format!("{}: cannot read", path.display()))?;
    for line in std::io::BufReader::new(f).lines() {
        let line = line.with_context(|| format!("{}: cannot read", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        let v: serde_json::Value = serde_json::from_str(&line)
            .with_context(|| format!("{}:1: not a JSON record", path.display()))?;
        return Ok(v.get("outcome").is_some());
    }
    Ok(false)
}

fn sensors(s: &str) -> Result<Vec<SensorModel>> {
    if s.trim() == "both" {
        return Ok(vec![SensorModel::VonNeumann, SensorModel::Moore]);
    }
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<SensorModel>()
                .map_err(|e| anyhow::anyhow!("--sensor `{x}`: {e}"))
        })
        .collect()
}

/// The library's configuration of these arguments.
fn config_of(args: &Args) -> Result<Config> {
    if !args.bold_off.is_empty() && args.bold_policy != BoldPolicy::Reference {
        bail!("--bold-off needs --bold-policy reference");
    }
    let mut c = Config {
        bold: BoldChoice {
            policy: args.bold_policy,
            switches: Switches::reference().without(&args.bold_off),
        },
        sensors: sensors(&args.sensor)?,
        attackers: args.per_instance.attackers,
        forbidden: args.per_instance.forbidden,
        bold_extra_horizon: args.bold_extra_horizon,
        sat_refuter: args.run.sat_refuter.to_string(),
        ..Config::default()
    };
    if !args.rq.is_empty() {
        c.rqs = args.rq.iter().copied().collect();
    }
    c.ks = if args.k.is_empty() {
        paper_k_grid()
    } else {
        args.k.clone()
    };
    if !args.verifiers.is_empty() {
        c.verifiers = args.verifiers.clone();
    }
    c.check()?;
    Ok(c)
}

fn settings_of(c: &Config) -> Settings {
    let mut s = Settings::new();
    for (k, v) in c.semantic_settings() {
        s = s.with(k, v);
    }
    s
}

/// Adds where the time of `records` went to `parts`, per part of a job: CPU seconds
/// (wall-clock where the CPU time is unknown), summed over jobs.
fn time_split(parts: &mut Vec<(String, f64)>, records: &[&Record]) {
    let mut add = |name: String, ms: f64| match parts.iter_mut().find(|(n, _)| *n == name) {
        Some((_, t)) => *t += ms / 1e3,
        None => parts.push((name, ms / 1e3)),
    };
    for r in records {
        let kind = if r.task.starts_with("(1,") {
            "(1,k)"
        } else if r.task == "robust" {
            "robust"
        } else if r.task == "announce" {
            "announce"
        } else {
            "(k,k)"
        };
        match &r.outcome {
            Outcome::Schedule(s) => {
                for v in &s.verifiers {
                    add(
                        format!("{kind} jobs: verify {}", v.verifier),
                        v.cpu_ms.unwrap_or(v.elapsed_ms),
                    );
                }
                for b in &s.bold {
                    add(
                        format!("{kind} jobs: bold attacker"),
                        b.cpu_ms.unwrap_or(b.elapsed_ms),
                    );
                }
            }
            Outcome::Announce(a) => {
                for s in &a.syntheses {
                    let ms: f64 = s
                        .zones
                        .iter()
                        .map(|z| z.cpu_ms.unwrap_or(z.elapsed_ms))
                        .sum();
                    add(format!("announce jobs: synthesize {}", s.verifier), ms);
                    let b: f64 = s
                        .zones
                        .iter()
                        .map(|z| z.bold.cpu_ms.unwrap_or(z.bold.elapsed_ms))
                        .sum();
                    add("announce jobs: bold attacker".into(), b);
                }
                for b in &a.full_plan {
                    add(
                        "announce jobs: bold attacker".into(),
                        b.cpu_ms.unwrap_or(b.elapsed_ms),
                    );
                }
            }
        }
    }
}

/// Runs the experiments.
pub fn run(args: Args) -> Result<ExitCode> {
    let config = config_of(&args)?;
    let bench = Benchmark::open(&args.bench)?;
    let mut names = bench.names()?;
    if let Some(n) = args.instances {
        names.truncate(n);
    }
    if names.is_empty() {
        bail!("{}: no instances", args.bench.display());
    }
    let shard = args.shard.unwrap_or(Shard::ALL);
    let jobs = job_list(&names, &config, shard);
    let settings = settings_of(&config);
    let path = args.out.join(RECORDS);
    let (existing, writer) =
        crate::jsonl::open_for_resume(&path, "experiments", |l: &Line| &l.settings, &settings)?;
    writer.exit_on_interrupt();
    let done: HashSet<JobKey> = existing.iter().map(|l| l.record.key()).collect();
    let todo = jobs.iter().filter(|j| !done.contains(&j.key())).count();
    eprintln!(
        "experiments: {} job(s) ({} instance(s), sensors {}, RQ {}, k in {:?}{}), {} already in {}; settings: {settings}",
        jobs.len(),
        names.len(),
        config
            .sensors
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(","),
        config
            .rqs
            .iter()
            .map(|r| r.number().to_string())
            .collect::<Vec<_>>()
            .join(","),
        config.ks,
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", shard {shard}")
        },
        jobs.len() - todo,
        path.display()
    );
    // `certified` as every command builds it (crate `engines`), the memory limit split over
    // the workers.
    let engine_config = EngineConfig::new(EngineKind::Certified)
        .with_sat_refuter(args.run.sat_refuter)
        .with_workers(args.run.workers.count());
    let certified = move |robots: usize, cells: usize| -> CertifiedEngine {
        engine_config.certified(robots, cells)
    };
    let progress = cross_check::progress::Progress::counting(todo as u64, true, "jobs", "failed");
    let failures = super::batch::Failures::new(args.run.fail_fast);
    let split: Mutex<Vec<(String, f64)>> = Mutex::new(Vec::new());
    let start = Instant::now();
    let result: Result<()> = {
        experiments::run::run_jobs(
            experiments::run::Experiment {
                bench: &bench,
                config: &config,
                certified: &certified,
            },
            &jobs,
            &done,
            args.run.workers.count(),
            &crate::jsonl::interrupted,
            &|job, res| -> Result<()> {
                match res {
                    Ok(record) => {
                        time_split(
                            &mut split.lock().unwrap_or_else(|e| e.into_inner()),
                            &[&record],
                        );
                        writer.append(&[Line {
                            record,
                            settings: settings.clone(),
                        }])?;
                    }
                    Err(e) => {
                        return failures.on_error(anyhow::Error::new(e), |e| {
                            eprintln!("experiments: error: {}: {e}", job.key());
                            progress.tick(1);
                        })
                    }
                }
                progress.tick(0);
                Ok(())
            },
        )
    };
    progress.finish();
    result?;
    let split = split.into_inner().unwrap_or_else(|e| e.into_inner());
    eprintln!(
        "experiments: done in {:.1} s wall-clock, {} new record(s) in {}{}",
        start.elapsed().as_secs_f64(),
        writer.written(),
        path.display(),
        failures.note()
    );
    // SAFETY: getrusage writes into the struct it is given.
    let usage = unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        (libc::getrusage(libc::RUSAGE_SELF, &mut u) == 0).then_some(u)
    };
    if let Some(u) = usage {
        let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
        eprintln!(
            "experiments: process CPU time {:.1} s user + {:.1} s system",
            secs(u.ru_utime),
            secs(u.ru_stime)
        );
    }
    if !split.is_empty() {
        println!("time of this run's jobs by part (CPU seconds, summed over jobs):");
        for (name, s) in split {
            println!("  {name:<48} {s:>9.1}");
        }
    }
    println!(
        "records: {}; write the tables and figures with: hola report {}",
        path.display(),
        args.out.display()
    );
    Ok(failures.exit_code())
}
