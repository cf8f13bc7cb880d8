//! `hola stealthy`: the paper's "secure stealthy scenario" experiment (SEMANTICS §7) over a
//! benchmark folder.
//!
//! Per instance (`maps/NAME.yaml` + `plans/NAME.yaml`, names from `instances.txt` or every
//! map) and schedule: the first `--attackers` robots × the first `--forbidden` obstacles in
//! file order, each opened to the attacker as the single forbidden cell. A scenario is secure
//! iff the verifier answers `Secure` at every decision time `s < min(T, H)` (SEMANTICS §6).
//!
//! Output: JSON Lines, one record per scenario, appended per (instance, schedule) job as it
//! completes, through the shared writer [`crate::jsonl`]: a rerun with the same output file
//! skips the records already there (resume), after truncating a partial last line; a rerun
//! with other settings (sensor, engine, horizon, SAT refuter, hola version: every record
//! carries them) is refused; Ctrl-C (SIGINT/SIGTERM) exits 130 with every written record
//! whole. A job that fails (a missing or invalid plan) is reported and the sweep goes on
//! (exit 1 at the end; `--fail-fast` stops at once).
//! `--shard i/n` (0-based `i`) takes every `n`-th job, for job arrays; `hola merge` joins
//! the parts. Progress goes to standard error (a bar on a terminal, a line every 10 s
//! otherwise). At the end a summary table of secure-scenario
//! rates by robot count and schedule is printed, over this run's scenarios (the records of
//! the output file for this run's instances, schedules, attackers and forbidden cells) and
//! naming its settings.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use instances::Cell;
use instances::Schedule;
use instances::ScheduleSpec;
use instances::SensorModel;

use super::batch::ScenarioId;
use crate::jsonl::Settings;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use verifier::EngineKind;

/// Arguments of `hola stealthy`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  hola stealthy ../shared/benchmark --limit 2 -o s.jsonl\n  \
                        hola stealthy ../shared/benchmark --shard 0/4 -o part0.jsonl   (then hola merge)"
)]
pub struct Args {
    /// Benchmark folder with `maps/`, `plans/` and optionally `instances.txt`.
    pub folder: PathBuf,
    /// Schedules, repeatable: (p,k), kahead:K, kgrouped:K, robust.
    #[arg(long = "schedule", default_values = ["kahead:1", "kgrouped:5"])]
    pub schedules: Vec<ScheduleSpec>,
    /// JSON Lines output (appended; existing records are skipped).
    #[arg(long, short, default_value = "stealthy.jsonl")]
    pub output: PathBuf,
    #[command(flatten)]
    pub per_instance: super::batch::PerInstance,
    /// Sensor model.
    #[arg(long, default_value = "von-neumann")]
    pub sensor: SensorModel,
    /// Horizon H beyond the makespan: H = T + this (SEMANTICS §5 default: 0).
    #[arg(long, default_value_t = 0, value_parser = super::horizon_arg)]
    pub extra_horizon: usize,
    /// Only every n-th job starting at i: `i/n` with 0 ≤ i < n.
    #[arg(long)]
    pub shard: Option<String>,
    /// At most this many instances (in list order), e.g. for a quick look.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Verification engine: `certified` (every Secure checked by the trusted checker),
    /// `paper` (the paper's Alg. 1, unchecked, not sound on some inputs: docs/soundness.md)
    /// or `paper-reach` (`paper` plus a sound reachability shortcut, unchecked).
    #[arg(long, default_value = "certified")]
    pub engine: EngineKind,
    /// With the certified engine: the trusted checker of its certificates (as `hola verify
    /// --checker`); `both` runs the bitset and the reference checker on every certificate
    /// and stops with an internal error where they disagree (the differential check of the
    /// two on the whole sweep). Verdicts do not depend on it, so it is not in `settings`.
    #[arg(long, value_enum, default_value = "bitset")]
    pub checker: super::verify::CheckerArg,
    #[command(flatten)]
    pub run: super::batch::RunOptions,
}

/// One scenario's result, as written to the JSON Lines file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(crate) struct Record {
    #[serde(flatten)]
    pub id: ScenarioId,
    pub secure: bool,
    pub decisions: usize,
    pub first_unknown_s: Option<usize>,
    pub branch: Option<String>,
    pub u_star: Option<usize>,
    pub horizon: usize,
    pub makespan: usize,
    pub sensor: String,
    pub engine: String,
    pub elapsed_ms: f64,
    /// Every setting that changes a verdict, and the hola version (see [`settings_of`]).
    #[serde(default)]
    pub settings: Settings,
}

/// The settings of a run that change what its records say: a resume with other settings is
/// refused (see [`crate::jsonl`]).
pub(crate) fn settings_of(args: &Args) -> Settings {
    Settings::new()
        .with("sensor", args.sensor)
        .with("engine", args.engine)
        .with("sat-refuter", args.run.sat_refuter)
        .with("extra-horizon", args.extra_horizon)
}

impl Record {
    pub(crate) fn key(&self) -> Key {
        self.id.key()
    }
}

pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let Some((i, n)) = s.split_once('/') else {
        bail!("--shard `{s}`: expected i/n");
    };
    let i: usize = i
        .trim()
        .parse()
        .with_context(|| format!("--shard `{s}`: `{i}` is not an integer"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard `{s}`: `{n}` is not an integer"))?;
    if n == 0 || i >= n {
        bail!("--shard `{s}`: need 0 ≤ i < n");
    }
    Ok((i, n))
}

/// Reads the records of a `stealthy` JSON Lines file (see [`crate::jsonl::read_records`]).
pub(crate) fn read_records(path: &Path) -> Result<Vec<Record>> {
    crate::jsonl::read_records(path, "stealthy")
}

/// The summary table: secure-scenario rate by robot count (rows) and schedule (columns).
pub(crate) fn summary(records: &[Record]) -> String {
    let mut schedules: Vec<String> = Vec::new();
    let mut cells: BTreeMap<usize, BTreeMap<String, (usize, usize)>> = BTreeMap::new();
    for r in records {
        if !schedules.contains(&r.id.schedule) {
            schedules.push(r.id.schedule.clone());
        }
        let e = cells
            .entry(r.id.robots)
            .or_default()
            .entry(r.id.schedule.clone())
            .or_default();
        e.0 += r.secure as usize;
        e.1 += 1;
    }
    let w = schedules.iter().map(|s| s.len()).max().unwrap_or(8).max(16);
    let mut out = format!("{:>6}", "robots");
    for s in &schedules {
        out.push_str(&format!("  {s:>w$}"));
    }
    out.push('\n');
    for (robots, row) in &cells {
        out.push_str(&format!("{robots:>6}"));
        for s in &schedules {
            let cell = match row.get(s) {
                Some(&(ok, n)) => format!("{:.1}% ({ok}/{n})", 100.0 * ok as f64 / n as f64),
                None => "-".into(),
            };
            out.push_str(&format!("  {cell:>w$}"));
        }
        out.push('\n');
    }
    out.push_str("secure stealthy scenario rate: scenarios (attacker x forbidden cell) verified Secure at every decision time\n");
    out
}

/// The instance names of a benchmark folder: `instances.txt` (without blank and `#` lines)
/// if present, else the stems of `maps/*.yaml` ([`experiments::benchmark::Benchmark::names`]).
pub(crate) fn instance_names(folder: &Path) -> Result<Vec<String>> {
    Ok(experiments::benchmark::Benchmark::open(folder)?.names()?)
}

/// The first `n` obstacles of an instance file in file order (SEMANTICS §7,
/// [`experiments::benchmark::obstacles_in_file_order`]).
pub(crate) fn obstacles_in_file_order(path: &Path, n: usize) -> Result<Vec<[u32; 2]>> {
    let mut all = experiments::benchmark::obstacles_in_file_order(path)?;
    all.truncate(n);
    Ok(all)
}

/// The key of a record: (instance, schedule, attacker, forbidden cell).
pub(crate) type Key = super::batch::ScenarioKey;

fn run_job(
    bench: &experiments::benchmark::Benchmark,
    job: &super::batch::Job,
    args: &Args,
    done: &HashSet<Key>,
    expected: &Mutex<HashSet<Key>>,
) -> Result<Vec<Record>> {
    let loaded = bench.load(&job.name)?;
    let (inst, plan) = (&loaded.instance, &loaded.plan);
    let g = &inst.grid;
    let cells: Vec<Cell> = loaded.forbidden_cells(args.per_instance.forbidden).to_vec();
    let attackers = loaded.attackers(args.per_instance.attackers);
    let t = plan.makespan();
    let horizon = t.max(1) + args.extra_horizon;
    let sched =
        Schedule::from_spec(&job.schedule, plan, horizon).map_err(|e| anyhow::anyhow!(e))?;
    let label = sched.label.clone();
    let mut keys: Vec<Key> = Vec::with_capacity(cells.len() * attackers.len());
    for &c in &cells {
        for &a in &attackers {
            keys.push((
                job.name.clone(),
                label.clone(),
                inst.agents[a].name.clone(),
                super::scenario_args::xy(g, c),
            ));
        }
    }
    expected
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .extend(keys.iter().cloned());
    // Skip the whole job when every record is there.
    if keys.iter().all(|k| done.contains(k)) {
        return Ok(Vec::new());
    }
    let settings = settings_of(args);
    let engine;
    let how = match args.engine.paper_variant() {
        None => {
            engine = engines::registry::EngineConfig::new(args.engine)
                .with_sat_refuter(args.run.sat_refuter)
                .with_workers(rayon::current_num_threads())
                .with_checker(args.checker.kind())
                .build(plan.num_robots(), g.num_cells());
            experiments::stealthy::Verification::Engine(engine.as_ref())
        }
        Some(variant) => experiments::stealthy::Verification::Paper(variant),
    };
    let outs = experiments::stealthy::run_scenarios(
        &verifier::stealthy::Scenarios {
            grid: g,
            plan,
            schedule: &sched,
            forbidden_cells: &cells,
            attackers: &attackers,
            sensor: args.sensor,
            horizon,
        },
        how,
    )
    .with_context(|| format!("{}: cannot verify", job.name))?;
    Ok(outs
        .into_iter()
        .map(|o| Record {
            id: ScenarioId {
                instance: job.name.clone(),
                robots: plan.num_robots(),
                schedule: label.clone(),
                attacker: inst.agents[o.attacker].name.clone(),
                attacker_index: o.attacker,
                forbidden: super::scenario_args::xy(g, o.forbidden),
            },
            secure: o.secure,
            decisions: o.decisions,
            first_unknown_s: o.first_not_secure,
            branch: o.reason,
            u_star: o.u_star,
            horizon,
            makespan: t,
            sensor: args.sensor.to_string(),
            engine: args.engine.to_string(),
            elapsed_ms: o.elapsed_ns as f64 / 1e6,
            settings: settings.clone(),
        })
        .filter(|r| !done.contains(&r.key()))
        .collect())
}

/// Runs the experiment.
pub fn run(args: Args) -> Result<ExitCode> {
    let bench = experiments::benchmark::Benchmark::open(&args.folder)?;
    let mut names = bench.names()?;
    if let Some(l) = args.limit {
        names.truncate(l);
    }
    let (shard_i, shard_n) = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (0, 1),
    };
    let jobs = super::batch::jobs(&names, &args.schedules, (shard_i, shard_n));
    let settings = settings_of(&args);
    let (existing, writer) = crate::jsonl::open_for_resume(
        &args.output,
        "stealthy",
        |r: &Record| &r.settings,
        &settings,
    )?;
    writer.exit_on_interrupt();
    let done: HashSet<Key> = existing.iter().map(Record::key).collect();
    eprintln!(
        "stealthy: {} job(s) (instances x schedules{}), {} record(s) already in {}",
        jobs.len(),
        super::batch::shard_note((shard_i, shard_n)),
        existing.len(),
        args.output.display()
    );
    let expected: Mutex<HashSet<Key>> = Mutex::new(HashSet::new());
    let failures = super::batch::Failures::new(args.run.fail_fast);
    let start = Instant::now();
    // A bar on a terminal, a line every 10 s otherwise.
    let progress =
        cross_check::progress::Progress::counting(jobs.len() as u64, true, "jobs", "new records");
    let pool = args.run.workers.pool()?;
    let result: Result<()> = pool.install(|| {
        jobs.par_iter().try_for_each(|job| -> Result<()> {
            if crate::jsonl::interrupted() {
                return Ok(());
            }
            match run_job(&bench, job, &args, &done, &expected) {
                Ok(recs) => {
                    writer.append(&recs)?;
                    progress.tick(recs.len());
                }
                Err(e) => failures.on_error(
                    e.context(format!("{} / {}", job.name, job.schedule)),
                    |e| {
                        progress.tick(0);
                        eprintln!("stealthy: error: {e:#}");
                    },
                )?,
            }
            Ok(())
        })
    });
    progress.finish();
    result?;
    eprintln!(
        "stealthy: done in {:.2} s, {} new record(s){}",
        start.elapsed().as_secs_f64(),
        writer.written(),
        failures.note()
    );
    // The summary covers this run's scenarios (its instances, schedules, attackers and
    // forbidden cells), with this run's settings; other records of the file are left out.
    let expected = expected.into_inner().unwrap_or_else(|e| e.into_inner());
    let all: Vec<Record> = read_records(&args.output)?
        .into_iter()
        .filter(|r| expected.contains(&r.key()))
        .collect();
    println!(
        "settings: {settings}; {} of this run's {} scenario(s) in {}",
        all.len(),
        expected.len(),
        args.output.display()
    );
    print!("{}", summary(&all));
    Ok(failures.exit_code())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(instance: &str, robots: usize, schedule: &str, secure: bool) -> Record {
        Record {
            id: ScenarioId::for_test(instance, robots, schedule),
            secure,
            decisions: 3,
            first_unknown_s: (!secure).then_some(2),
            branch: None,
            u_star: None,
            horizon: 5,
            makespan: 5,
            sensor: "von-neumann".into(),
            engine: "paper".into(),
            elapsed_ms: 0.1,
            settings: Settings::new(),
        }
    }

    #[test]
    fn shard_parsing_rejects_bad_shards() {
        assert_eq!(parse_shard("1/3").unwrap(), (1, 3));
        assert!(parse_shard("3/3").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("x/2").is_err());
        assert!(parse_shard("2").is_err());
    }

    #[test]
    fn summary_counts_secure_rates_by_robots_and_schedule() {
        let rs = vec![
            rec("i1", 10, "(1,1)", true),
            rec("i2", 10, "(1,1)", false),
            rec("i3", 20, "(5,5)", true),
        ];
        let s = summary(&rs);
        assert!(s.contains("50.0% (1/2)"), "{s}");
        assert!(s.contains("100.0% (1/1)"), "{s}");
    }
}
