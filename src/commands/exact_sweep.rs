//! `hola exact --benchmark DIR`: the exact verdicts of the paper's experiment (SEMANTICS
//! §7) next to the paper's verifier and the certified verifier, as a resumable, shardable
//! sweep that writes JSON Lines as it goes, and the report `docs/exact-at-scale.md`.
//!
//! Scenarios: per instance (`instances.txt` order, or every map) and schedule (default
//! `(1,1)` and `(5,5)`), the first `--sweep-attackers` robots × the first
//! `--sweep-forbidden` obstacles in file order, each opened to the attacker as the single,
//! always-forbidden cell; `H = T`, co-observation, the sensor of `--sensor` (default
//! von Neumann). Per (instance, schedule, forbidden cell) the engines `paper`,
//! `paper-reach`, `certified` (default configuration, no refuter) and `exact-staged`
//! (`engines::staged`) decide every `(a, s)`, `s < min(T, H)`; one JSON line per
//! scenario (attacker × forbidden cell) is appended when its cell is done. A rerun with
//! the same output skips the (instance, schedule, cell) triples whose records are all there;
//! `--shard i/n` takes every `n`-th (instance, schedule) job.
//!
//! `--report FILE` writes the markdown report from every record of the output file (after
//! the sweep, or alone without `--benchmark`). `--sample-certificates K` with
//! `--certificate DIR` writes the certificate of about one in `K` final exact verdicts
//! (chosen by a hash of the key, so reruns pick the same ones) for `hola check-certificate`.

use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::hash::{Hash, Hasher};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use formats::lmrp::InstanceDoc;
use instances::Decision;
use instances::Engine;
use instances::Outcome;
use instances::ProblemView;
use instances::Schedule;
use instances::ScheduleSpec;
use instances::Verdict;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use engines::staged::{Stage, StagedEngine};

use super::super::batch::ScenarioId;

/// The sweep's arguments (flattened into `hola exact`).
#[derive(clap::Args, Debug, Default)]
pub struct SweepArgs {
    /// Run the benchmark sweep over this folder (`maps/`, `plans/`, `instances.txt`).
    #[arg(long)]
    pub benchmark: Option<PathBuf>,
    /// Schedules of the sweep, repeatable [default: kahead:1 and kgrouped:5].
    #[arg(long = "sweep-schedule")]
    pub sweep_schedules: Vec<ScheduleSpec>,
    /// Attackers per instance in the sweep: the first N robots.
    #[arg(long, default_value_t = 10)]
    pub sweep_attackers: usize,
    /// Forbidden cells per instance in the sweep: the first N obstacles in file order.
    #[arg(long, default_value_t = 10)]
    pub sweep_forbidden: usize,
    /// Only instances with these robot counts (comma separated) [default: all].
    #[arg(long, value_delimiter = ',')]
    pub robots: Vec<usize>,
    /// At most this many instances per robot count (in list order).
    #[arg(long)]
    pub per_count: Option<usize>,
    /// Only every n-th (instance, schedule) job starting at i: `i/n`, 0 ≤ i < n.
    #[arg(long)]
    pub shard: Option<String>,
    /// Write the markdown report (from every record of the output file) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// With `--certificate DIR`: write the certificate of about one in K final exact
    /// verdicts of the sweep.
    #[arg(long)]
    pub sample_certificates: Option<u64>,
    /// The command line to quote in the report [default: the one that ran].
    #[arg(long)]
    pub report_command: Option<String>,
}

/// Per-stage counters of one scenario's exact decisions.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct StageTimes {
    /// Decisions made by the stage.
    pub count: usize,
    /// Summed wall-clock milliseconds of those decisions (engine + checker).
    pub ms: f64,
    /// Largest single decision, ms.
    pub max_ms: f64,
    /// Milliseconds in the SAT refuter (stage `sat` only).
    pub sat_ms: f64,
}

/// One scenario (instance, schedule, attacker, forbidden cell), as written to the JSON
/// Lines file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Record {
    /// Instance, robots, schedule, attacker and the opened obstacle.
    #[serde(flatten)]
    pub id: ScenarioId,
    /// `H`.
    pub horizon: usize,
    /// `T`.
    pub makespan: usize,
    /// Per engine: one letter per decision time `s = 0, 1, …` (`S` secure, `A` attack,
    /// `U` unknown).
    pub verdicts: BTreeMap<String, String>,
    /// Per engine: milliseconds for this scenario's decisions.
    pub engine_ms: BTreeMap<String, f64>,
    /// Exact: one letter per decision time, the stage (`t` trivial, `p` plan, `w`
    /// witnesses, `s` sat).
    pub stages: String,
    /// Exact: per stage name, counters.
    pub stage_times: BTreeMap<String, StageTimes>,
    /// Exact: the `Unknown`s, `(s, reason)`.
    pub unknown: Vec<(usize, String)>,
    /// Exact: the attacks, `(s, walk)`.
    pub attacks: Vec<(usize, Vec<[u32; 2]>)>,
    /// Exact: SAT calls.
    pub sat_calls: usize,
    /// Exact: largest reduced formula (variables) of a decision.
    pub max_vars: usize,
    /// Sampled certificates of this scenario: written, accepted by the trusted checker
    /// (`checker::check`, the code of `hola check-certificate`).
    #[serde(default)]
    pub certificates: (usize, usize),
}

type Key = super::super::batch::ScenarioKey;

fn letter(v: Verdict) -> char {
    match v {
        Verdict::Secure => 'S',
        Verdict::Attack => 'A',
        Verdict::Unknown => 'U',
    }
}

/// Reads the records of a JSON Lines file (a truncated last line is skipped).
pub fn read_records(path: &Path) -> Result<Vec<Record>> {
    let f = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("{}: cannot read", path.display())),
    };
    let lines: Vec<String> = std::io::BufReader::new(f)
        .lines()
        .collect::<std::io::Result<_>>()
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let mut out = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match crate::jsonl::parse_record::<Record>(line) {
            Ok(r) => out.push(r),
            Err(_) if k + 1 == lines.len() => {
                eprintln!(
                    "{}:{}: skipping a truncated last line",
                    path.display(),
                    k + 1
                )
            }
            Err(e) => bail!(
                "{}:{}: not an exact sweep record: {e}",
                path.display(),
                k + 1
            ),
        }
    }
    Ok(out)
}

fn instance_names(folder: &Path) -> Result<Vec<String>> {
    Ok(experiments::benchmark::instance_names(folder)?)
}

fn obstacles_in_file_order(path: &Path, n: usize) -> Result<Vec<[u32; 2]>> {
    let text = hola_core::input::read_regular_text(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let doc: InstanceDoc = serde_yaml_ng::from_str(&text)
        .with_context(|| format!("{}: not an instance file", path.display()))?;
    Ok(doc.map.obstacles.iter().take(n).copied().collect())
}

fn robots_of(name: &str) -> Option<usize> {
    let k = name.find("agents")?;
    let rest = &name[k + 6..];
    rest.split('_').next()?.parse().ok()
}

struct Ctx<'a> {
    folder: &'a Path,
    args: &'a super::Args,
    done: &'a HashSet<Key>,
    staged: StagedEngine,
    writer: &'a Mutex<std::fs::File>,
    written: &'a AtomicUsize,
    sampled: &'a AtomicUsize,
}

fn sample_hit(key: &(String, String, [u32; 2], usize, usize), k: u64) -> bool {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    key.hash(&mut h);
    h.finish() % k.max(1) == 0
}

fn run_job(ctx: &Ctx<'_>, job: &super::super::batch::Job) -> Result<()> {
    let args = ctx.args;
    let sw = &args.sweep;
    let map = ctx.folder.join("maps").join(format!("{}.yaml", job.name));
    let plan_path = ctx.folder.join("plans").join(format!("{}.yaml", job.name));
    let inst = formats::lmrp::load_instance(&map)?;
    let plan = super::super::load_plan(&plan_path, &inst)?;
    let g = &inst.grid;
    let obst = obstacles_in_file_order(&map, sw.sweep_forbidden)?;
    let attackers: Vec<usize> = (0..sw.sweep_attackers.min(plan.num_robots())).collect();
    let t = plan.makespan();
    let horizon = t.max(1);
    let sched =
        Schedule::from_spec(&job.schedule, &plan, horizon).map_err(|e| anyhow::anyhow!(e))?;
    let label = sched.label.clone();
    let sensor = args.input.sensor.unwrap_or_default();
    let paper = verifier::PaperEngine::new(verifier::PaperVariant::Paper);
    let reach = verifier::PaperEngine::new(verifier::PaperVariant::PaperReach);
    // `certified` as every command builds it (crate `engines`): SAT refuter `auto`, the
    // default memory limit split over the sweep's workers.
    let certified = engines::registry::EngineConfig::new(verifier::EngineKind::Certified)
        .with_workers(rayon::current_num_threads())
        .certified(plan.num_robots(), g.num_cells());
    for &[x, y] in &obst {
        let cell = g
            .cell(x as i64, y as i64)
            .with_context(|| format!("{}: obstacle ({x},{y}) outside the grid", map.display()))?;
        let missing = attackers.iter().any(|&a| {
            !ctx.done.contains(&(
                job.name.clone(),
                label.clone(),
                inst.agents[a].name.clone(),
                [x, y],
            ))
        });
        if !missing {
            continue;
        }
        let forbidden = instances::Forbidden::single(g, cell);
        let view = ProblemView {
            grid: g,
            plan: &plan,
            schedule: &sched,
            forbidden: &forbidden,
            sensor,
            horizon,
            detection: instances::Detection::CoObservation,
        };
        let times = view.decision_times();
        let nt = times.len();
        let mut verdicts: Vec<BTreeMap<String, String>> = vec![BTreeMap::new(); attackers.len()];
        let mut engine_ms: Vec<BTreeMap<String, f64>> = vec![BTreeMap::new(); attackers.len()];
        let baselines: [(&str, &dyn Engine); 3] = [
            ("paper", &paper),
            ("paper-reach", &reach),
            ("certified", &certified),
        ];
        for (name, e) in baselines {
            let session = e.prepare(view)?;
            let decisions = session.decide_all(&attackers, times.clone())?;
            for (k, chunk) in decisions.chunks(nt).enumerate() {
                verdicts[k].insert(
                    name.to_string(),
                    chunk.iter().map(|d| letter(d.verdict())).collect(),
                );
                let ns: u64 = chunk
                    .iter()
                    .map(|d| d.effort.engine_ns + d.effort.check_ns)
                    .sum();
                engine_ms[k].insert(name.to_string(), ns as f64 / 1e6);
            }
        }
        let session = ctx.staged.session(view)?;
        let staged = session.decide_all_staged(&attackers, times.clone())?;
        let problem = exact::Problem::from_view(&view)?;
        let mut text = String::new();
        for (k, chunk) in staged.chunks(nt).enumerate() {
            let a = attackers[k];
            let mut stages = String::new();
            let mut stage_times: BTreeMap<String, StageTimes> = BTreeMap::new();
            let mut unknown = Vec::new();
            let mut attacks = Vec::new();
            let (mut sat_calls, mut max_vars, mut total_ns) = (0, 0, 0u64);
            let mut certificates = (0, 0);
            for (d, st) in chunk {
                stages.push(match st.stage {
                    Stage::Trivial => 't',
                    Stage::Plan => 'p',
                    Stage::Witnesses => 'w',
                    Stage::Sat => 's',
                });
                let ns = d.effort.engine_ns + d.effort.check_ns;
                total_ns += ns;
                let e = stage_times.entry(st.stage.name().to_string()).or_default();
                e.count += 1;
                e.ms += ns as f64 / 1e6;
                e.max_ms = e.max_ms.max(ns as f64 / 1e6);
                e.sat_ms += st.sat_ns as f64 / 1e6;
                sat_calls += st.query.sat_calls;
                max_vars = max_vars.max(st.query.vars);
                match &d.outcome {
                    Outcome::Unknown { reason } => unknown.push((d.s, reason.to_string())),
                    Outcome::Attack { walk } => attacks.push((
                        d.s,
                        walk.iter()
                            .map(|&c| super::super::verify::xy(g, c))
                            .collect(),
                    )),
                    Outcome::Secure { .. } => {}
                }
                if let (Some(kk), Some(dir)) = (sw.sample_certificates, &args.certificate) {
                    let key = (job.name.clone(), label.clone(), [x, y], a, d.s);
                    if d.verdict() != Verdict::Unknown && sample_hit(&key, kk) {
                        let ok = write_sample(dir, &problem, &key, d)?;
                        certificates.0 += 1;
                        certificates.1 += usize::from(ok);
                        ctx.sampled.fetch_add(1, Ordering::Relaxed);
                    }
                }
            }
            verdicts[k].insert(
                "exact".into(),
                chunk.iter().map(|(d, _)| letter(d.verdict())).collect(),
            );
            engine_ms[k].insert("exact".into(), total_ns as f64 / 1e6);
            let rec = Record {
                id: ScenarioId {
                    instance: job.name.clone(),
                    robots: plan.num_robots(),
                    schedule: label.clone(),
                    attacker: inst.agents[a].name.clone(),
                    attacker_index: a,
                    forbidden: [x, y],
                },
                horizon,
                makespan: t,
                verdicts: std::mem::take(&mut verdicts[k]),
                engine_ms: std::mem::take(&mut engine_ms[k]),
                stages,
                stage_times,
                unknown,
                attacks,
                sat_calls,
                max_vars,
                certificates,
            };
            if ctx.done.contains(&rec.id.key()) {
                continue;
            }
            text.push_str(&serde_json::to_string(&rec)?);
            text.push('\n');
            ctx.written.fetch_add(1, Ordering::Relaxed);
        }
        let mut f = ctx.writer.lock().expect("writer lock");
        f.write_all(text.as_bytes()).and_then(|_| f.flush())?;
    }
    Ok(())
}

fn write_sample(
    dir: &Path,
    problem: &exact::Problem,
    key: &(String, String, [u32; 2], usize, usize),
    d: &Decision,
) -> Result<bool> {
    let (name, label, [x, y], a, s) = key;
    let sched: String = label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let stem = format!("{name}-{sched}-f{x}_{y}-a{a}-s{s}");
    let Some(c) = exact::cegar::certificate_from(problem, super::STAGED_LABEL, d, None) else {
        bail!("{stem}: a final verdict without a certificate");
    };
    let text = serde_json::to_string(&c)?;
    super::super::write_file(&dir.join(format!("{stem}.json")), &text)?;
    // Read back and check as `hola check-certificate` does.
    let back: checker::Certificate = serde_json::from_str(&text)?;
    let ok = checker::check(&back, dir, None).is_ok();
    if !ok {
        eprintln!("exact sweep: certificate {stem} REJECTED");
    }
    Ok(ok)
}

/// Runs the sweep and/or the report (module docs).
pub fn run(args: &super::Args) -> Result<ExitCode> {
    let sw = &args.sweep;
    let Some(output) = args.output.clone() else {
        bail!("--benchmark and --report need --output FILE.jsonl (the sweep's records)");
    };
    let start = Instant::now();
    let command = sw.report_command.clone().unwrap_or_else(|| {
        // The program as `hola`, not the local path it was started from, so that the
        // report names a command that anyone can run.
        std::iter::once("hola".to_string())
            .chain(std::env::args().skip(1))
            .map(|a| {
                if a.contains(' ') || a.contains('(') {
                    format!("'{a}'")
                } else {
                    a
                }
            })
            .collect::<Vec<_>>()
            .join(" ")
    });
    if let Some(folder) = &sw.benchmark {
        let cpu0 = process_cpu_seconds();
        let (jobs, new) = sweep(folder, &output, args)?;
        let run = Run {
            command,
            wall_s: start.elapsed().as_secs_f64(),
            cpu_s: match (cpu0, process_cpu_seconds()) {
                (Some(a), Some(b)) => Some(b - a),
                _ => None,
            },
            threads: args.workers.threads,
            jobs,
            new_records: new,
        };
        let path = runs_path(&output);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("{}: cannot write", path.display()))?;
        writeln!(f, "{}", serde_json::to_string(&run)?)?;
    }
    if let Some(report) = &sw.report {
        let records = read_records(&output)?;
        let runs = read_runs(&runs_path(&output));
        let text = render_report(&records, &runs, &output);
        super::super::write_file(report, &text)?;
        eprintln!("exact sweep: report written to {}", report.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// One invocation of the sweep, logged beside the records (`<output>.runs.jsonl`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Run {
    /// The command line.
    pub command: String,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// CPU seconds of the process (user + system), where the platform tells.
    pub cpu_s: Option<f64>,
    /// `--threads`.
    pub threads: Option<usize>,
    /// Jobs (instance × schedule) of the invocation.
    pub jobs: usize,
    /// Records it added.
    pub new_records: usize,
}

fn runs_path(output: &Path) -> PathBuf {
    let mut s = output.as_os_str().to_owned();
    s.push(".runs.jsonl");
    PathBuf::from(s)
}

fn read_runs(path: &Path) -> Vec<Run> {
    std::fs::read_to_string(path)
        .map(|t| {
            t.lines()
                .filter_map(|l| serde_json::from_str(l).ok())
                .collect()
        })
        .unwrap_or_default()
}

/// User + system CPU seconds of this process (Linux `/proc/self/stat`, 100 ticks/s).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn sweep(folder: &Path, output: &Path, args: &super::Args) -> Result<(usize, usize)> {
    let sw = &args.sweep;
    if !folder.join("maps").is_dir() || !folder.join("plans").is_dir() {
        bail!(
            "{}: not a benchmark folder (needs maps/ and plans/)",
            folder.display()
        );
    }
    let mut names = instance_names(folder)?;
    if !sw.robots.is_empty() {
        names.retain(|n| robots_of(n).is_some_and(|r| sw.robots.contains(&r)));
    }
    if let Some(k) = sw.per_count {
        let mut seen: BTreeMap<Option<usize>, usize> = BTreeMap::new();
        names.retain(|n| {
            let c = seen.entry(robots_of(n)).or_default();
            *c += 1;
            *c <= k
        });
    }
    let schedules: Vec<ScheduleSpec> = if sw.sweep_schedules.is_empty() {
        vec![
            ScheduleSpec::PK { p: 1, k: 1 },
            ScheduleSpec::PK { p: 5, k: 5 },
        ]
    } else {
        sw.sweep_schedules.clone()
    };
    let (si, sn) = match &sw.shard {
        Some(s) => super::super::stealthy::parse_shard(s)?,
        None => (0, 1),
    };
    let jobs = super::super::batch::jobs(&names, &schedules, (si, sn));
    let existing = read_records(output)?;
    let done: HashSet<Key> = existing.iter().map(|r| r.id.key()).collect();
    eprintln!(
        "exact sweep: {} job(s) (instance x schedule{}), {} record(s) already in {}",
        jobs.len(),
        super::super::batch::shard_note((si, sn)),
        existing.len(),
        output.display()
    );
    let needs_newline = std::fs::read(output)
        .map(|b| b.last().is_some_and(|&c| c != b'\n'))
        .unwrap_or(false);
    if let Some(dir) = output.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(output)
        .with_context(|| format!("{}: cannot write", output.display()))?;
    if needs_newline {
        writeln!(file)?;
    }
    let writer = Mutex::new(file);
    let written = AtomicUsize::new(0);
    let sampled = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let query_time = Duration::try_from_secs_f64(args.query_time)
        .with_context(|| format!("--query-time `{}`", args.query_time))?;
    let ctx = Ctx {
        folder,
        args,
        done: &done,
        staged: StagedEngine::with(Some(query_time), args.reductions()),
        writer: &writer,
        written: &written,
        sampled: &sampled,
    };
    let start = Instant::now();
    let pool = args.workers.pool()?;
    pool.install(|| {
        jobs.par_iter().try_for_each(|job| -> Result<()> {
            run_job(&ctx, job).with_context(|| format!("{} {:?}", job.name, job.schedule))?;
            let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
            eprintln!(
                "exact sweep: {k}/{} jobs, {} new record(s), {:.1} s",
                jobs.len(),
                written.load(Ordering::Relaxed),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        })
    })?;
    eprintln!(
        "exact sweep: done in {:.1} s, {} new record(s), {} certificate(s) sampled",
        start.elapsed().as_secs_f64(),
        written.load(Ordering::Relaxed),
        sampled.load(Ordering::Relaxed)
    );
    Ok((jobs.len(), written.load(Ordering::Relaxed)))
}

const ENGINES: [&str; 3] = ["paper", "paper-reach", "certified"];

/// The command of the full experiment, quoted in the report.
pub const FULL_COMMAND: &str = "hola exact --benchmark ../shared/benchmark -o target/exact-at-scale/records.jsonl \\\n    --certificate target/exact-at-scale/certificates --sample-certificates 700 \\\n    --report docs/exact-at-scale.md --threads 2";

/// A markdown table's header row and alignment row.
fn table_head(out: &mut String, header: &str, align: &str) {
    let _ = writeln!(out, "{header}\n{align}");
}

/// The records grouped by (schedule, robot count), in the order of `schedules` and
/// `counts`; groups without records are kept only with `keep_empty`.
fn groups<'r>(
    records: &'r [Record],
    schedules: &'r [String],
    counts: &[usize],
    keep_empty: bool,
) -> Vec<(&'r String, usize, Vec<&'r Record>)> {
    let mut out = Vec::new();
    for sched in schedules {
        for &c in counts {
            let rs: Vec<&Record> = records
                .iter()
                .filter(|r| r.id.robots == c && &r.id.schedule == sched)
                .collect();
            if keep_empty || !rs.is_empty() {
                out.push((sched, c, rs));
            }
        }
    }
    out
}

fn pct(k: usize, n: usize) -> String {
    if n == 0 {
        "-".into()
    } else {
        format!("{:.1}% ({k}/{n})", 100.0 * k as f64 / n as f64)
    }
}

/// The markdown report of `records` (module docs).
pub fn render_report(records: &[Record], runs: &[Run], output: &Path) -> String {
    use cross_check::stats::rate;
    let mut out = String::new();
    let schedules: Vec<String> = {
        let mut v: Vec<String> = Vec::new();
        for r in records {
            if !v.contains(&r.id.schedule) {
                v.push(r.id.schedule.clone());
            }
        }
        v
    };
    let counts: Vec<usize> = {
        let mut v: Vec<usize> = records.iter().map(|r| r.id.robots).collect();
        v.sort();
        v.dedup();
        v
    };
    let instances: HashSet<&str> = records.iter().map(|r| r.id.instance.as_str()).collect();
    let decisions: usize = records.iter().map(|r| r.stages.len()).sum();
    let _ = writeln!(out, "# Exact verdicts at the paper's scale\n");
    let _ = writeln!(
        out,
        "Generated by `hola exact --benchmark … --report …` (issue 9; `src/commands/exact_sweep.rs`) from \
         `{}`: {} scenario record(s) over {} instance(s), {} decisions `(a, s)`. Do not edit by hand: rerun the command.\n",
        output.display(),
        records.len(),
        instances.len(),
        decisions
    );
    let _ = writeln!(
        out,
        "The sweep invocations that wrote these records (`{}`; a resumed or sharded run has several):\n",
        runs_path(output).display()
    );
    table_head(
        &mut out,
        "| command | wall s | CPU s | jobs | new records |",
        "|---|---:|---:|---:|---:|",
    );
    for r in runs {
        let _ = writeln!(
            out,
            "| `{}` | {:.1} | {} | {} | {} |",
            r.command,
            r.wall_s,
            r.cpu_s.map_or("-".into(), |c| format!("{c:.1}")),
            r.jobs,
            r.new_records
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Setup (SEMANTICS §7): 32x32 benchmark instances with their ECBS plans; per instance the first 10 robots as \
         attackers × the first 10 obstacles in file order, each opened as the single always-forbidden cell; `H = T`; \
         co-observation, von Neumann sensor. A scenario is *secure stealthy* for an engine iff it answers `Secure` at \
         every decision time `s < T` of the attacker (SEMANTICS §6). `exact` is the staged pipeline `exact-staged` \
         (`engines::staged`): the certified engine's candidate search and cheap witnesses, then the reduced SAT \
         continuation query (`exact::reduce`) on surviving candidates only; its `Secure` and `Attack` are final and \
         certified (SEMANTICS §6). `paper` is the paper's Alg. 1, `paper-reach` it with the reachability shortcut, \
         `certified` the certified verifier without a SAT stage.\n"
    );
    let _ = writeln!(out, "## Coverage\n");
    table_head(
        &mut out,
        "| schedule | robots | instances | scenarios | decisions (a, s) |",
        "|---|---:|---:|---:|---:|",
    );
    for (sched, c, rs) in groups(records, &schedules, &counts, true) {
        let inst: HashSet<&str> = rs.iter().map(|r| r.id.instance.as_str()).collect();
        let dec: usize = rs.iter().map(|r| r.stages.len()).sum();
        let _ = writeln!(
            out,
            "| {sched} | {c} | {} | {} | {dec} |",
            inst.len(),
            rs.len()
        );
    }
    let full = 100 * 100 * 2;
    let _ = writeln!(
        out,
        "\n{} of the {full} scenarios of the full experiment (100 instances × 100 scenarios × 2 schedules). \
         The full run, resumable (rerun the same command after an interruption) and shardable \
         (`--shard i/n` per machine, then concatenate the JSON Lines files and rerun with `--report` only):\n\n```\n{FULL_COMMAND}\n```\n",
        records.len()
    );
    let (cw, ca): (usize, usize) = records.iter().fold((0, 0), |(w, a), r| {
        (w + r.certificates.0, a + r.certificates.1)
    });
    if cw > 0 {
        let _ = writeln!(
            out,
            "Certificates: {cw} exact verdicts sampled (one in `--sample-certificates` by a hash of \
             the key), written to `--certificate DIR` and checked by the trusted checker \
             (`checker::check`, the code of `hola check-certificate`): {ca} accepted, \
             {} rejected. The sweep writes no DRAT proofs, so its Attack certificates are accepted \
             *partially*: the checker verifies the walk (on `G_a`, through the forbidden cell, \
             undetected under the plan) and leaves the claim that no continuation detects it \
             unchecked. `hola exact --certificate DIR --proof` attaches to every Attack a DRAT proof \
             of the checker's own reduced continuation query (`checker::query`), which \
             `hola check-certificate` verifies completely: see \
             [drat-at-scale.md](drat-at-scale.md) for the rule, its soundness proof and the sizes. \
             To check the sweep's certificates again one file at a time with the command itself: \
             `for f in target/exact-at-scale/certificates/*.json; do hola check-certificate \
             --allow-unchecked \"$f\" > /dev/null || echo \"FAIL $f\"; done` (no output: all \
             accepted); `tests/cli/exact_at_scale.rs` does the same on a small sweep.\n",
            cw - ca
        );
    }
    // Table 1: secure-stealthy rates.
    let _ = writeln!(out, "## Secure stealthy scenario rate per robot count\n");
    for sched in &schedules {
        let _ = writeln!(out, "### Schedule {sched}\n");
        let header =
            "| robots | scenarios | exact (decided) | exact unknown | paper | paper-reach | certified |";
        table_head(&mut out, header, "|---:|---:|---:|---:|---:|---:|---:|");
        let rows: Vec<Option<usize>> = counts.iter().map(|&c| Some(c)).chain([None]).collect();
        for row in rows {
            let rs: Vec<&Record> = records
                .iter()
                .filter(|r| row.is_none_or(|c| r.id.robots == c) && &r.id.schedule == sched)
                .collect();
            if rs.is_empty() {
                continue;
            }
            let c = row.map_or("all".to_string(), |c| c.to_string());
            let n = rs.len();
            let secure = |e: &str| {
                rs.iter()
                    .filter(|r| {
                        r.verdicts
                            .get(e)
                            .is_some_and(|v| v.chars().all(|x| x == 'S'))
                    })
                    .count()
            };
            let exact_unknown = rs
                .iter()
                .filter(|r| r.verdicts["exact"].contains('U'))
                .count();
            let _ = writeln!(
                out,
                "| {c} | {n} | {} | {exact_unknown} | {} | {} | {} |",
                pct(secure("exact"), n),
                pct(secure("paper"), n),
                pct(secure("paper-reach"), n),
                pct(secure("certified"), n),
            );
        }
        let _ = writeln!(out);
    }
    // Table 2: incompleteness gap.
    let _ = writeln!(out, "## Incompleteness gap (95% Wilson intervals)\n");
    let _ = writeln!(
        out,
        "Per `(a, s)`: among the decisions that exact proves `Secure`, the share where the engine does not answer \
         `Secure`. Per scenario: among the scenarios exact proves secure stealthy, the share the engine does not.\n"
    );
    table_head(
        &mut out,
        "| schedule | robots | engine | gap per (a, s) | gap per scenario |",
        "|---|---:|---|---|---|",
    );
    for (sched, c, rs) in groups(records, &schedules, &counts, false) {
        for e in ENGINES {
            let (mut k1, mut n1, mut k2, mut n2) = (0, 0, 0, 0);
            for r in &rs {
                let ex: Vec<char> = r.verdicts["exact"].chars().collect();
                let en: Vec<char> = r.verdicts[e].chars().collect();
                for (x, y) in ex.iter().zip(&en) {
                    if *x == 'S' {
                        n1 += 1;
                        k1 += usize::from(*y != 'S');
                    }
                }
                if ex.iter().all(|&x| x == 'S') {
                    n2 += 1;
                    k2 += usize::from(!en.iter().all(|&y| y == 'S'));
                }
            }
            let _ = writeln!(
                out,
                "| {sched} | {c} | {e} | {} | {} |",
                rate(k1, n1),
                rate(k2, n2)
            );
        }
    }
    let _ = writeln!(out);
    // Table 3: sound-claiming engines certifying an attack.
    let _ = writeln!(
        out,
        "## Scenarios where an engine that claims soundness certified an attack\n"
    );
    let _ = writeln!(
        out,
        "A *soundness violation* (SEMANTICS §6): the engine answers `Secure` at every `s < T` of the attacker while \
         exact proves an attack at some `(a, s)`. Per-`(a, s)` disagreements (engine `Secure`, exact `Attack` at that `s`) \
         inside a scenario the engine does not certify as a whole are counted separately, as data.\n"
    );
    table_head(
        &mut out,
        "| engine | soundness violations (scenarios) | per-(a, s) Secure vs exact Attack |",
        "|---|---:|---:|",
    );
    let mut listed: Vec<String> = Vec::new();
    for e in ENGINES {
        let (mut viol, mut per) = (0, 0);
        for r in records {
            let ex: Vec<char> = r.verdicts["exact"].chars().collect();
            let en: Vec<char> = r.verdicts[e].chars().collect();
            let disagreements = ex
                .iter()
                .zip(&en)
                .filter(|(x, y)| **x == 'A' && **y == 'S')
                .count();
            if en.iter().all(|&y| y == 'S') && ex.contains(&'A') {
                viol += 1;
                if listed.len() < 50 {
                    listed.push(format!(
                        "- `{e}`: {} {} attacker {} forbidden ({},{}): exact attacks at s = {:?}",
                        r.id.instance,
                        r.id.schedule,
                        r.id.attacker,
                        r.id.forbidden[0],
                        r.id.forbidden[1],
                        r.attacks.iter().map(|(s, _)| *s).collect::<Vec<_>>()
                    ));
                }
            } else {
                per += disagreements;
            }
        }
        let _ = writeln!(out, "| {e} | {viol} | {per} |");
    }
    let _ = writeln!(out);
    if listed.is_empty() {
        let _ = writeln!(out, "No soundness violation in these records.\n");
    } else {
        let _ = writeln!(out, "The violations (at most 50 listed):\n");
        for l in &listed {
            let _ = writeln!(out, "{l}");
        }
        let _ = writeln!(out);
    }
    let attacks: usize = records.iter().map(|r| r.attacks.len()).sum();
    let attack_scen = records.iter().filter(|r| !r.attacks.is_empty()).count();
    let _ = writeln!(
        out,
        "Exact attacks: {attacks} decisions `(a, s)` in {attack_scen} scenario(s).\n"
    );
    // Table 4: time per (a, s) by stage.
    let _ = writeln!(out, "## Exact: time per (a, s) by stage\n");
    let _ = writeln!(
        out,
        "Stages of `exact-staged` (`engines::staged`): `trivial` (forbidden cell out of reach), `plan` (no candidate \
         walk under `x`), `witnesses` (cheap single-robot witnesses refute every candidate), `sat` (the reduced SAT query \
         was asked). Wall-clock per decision (engine + trusted checker), on the sweep's threads.\n"
    );
    table_head(
        &mut out,
        "| schedule | robots | stage | decisions | share | mean ms | max ms | SAT ms total |",
        "|---|---:|---|---:|---:|---:|---:|---:|",
    );
    for (sched, c, rs) in groups(records, &schedules, &counts, false) {
        let total: usize = rs.iter().map(|r| r.stages.len()).sum();
        for st in Stage::ALL {
            let mut agg = StageTimes::default();
            for r in &rs {
                if let Some(x) = r.stage_times.get(st.name()) {
                    agg.count += x.count;
                    agg.ms += x.ms;
                    agg.max_ms = agg.max_ms.max(x.max_ms);
                    agg.sat_ms += x.sat_ms;
                }
            }
            if agg.count == 0 {
                continue;
            }
            let _ = writeln!(
                out,
                "| {sched} | {c} | {} | {} | {:.1}% | {:.3} | {:.1} | {:.1} |",
                st.name(),
                agg.count,
                100.0 * agg.count as f64 / total.max(1) as f64,
                agg.ms / agg.count as f64,
                agg.max_ms,
                agg.sat_ms
            );
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Engine time per scenario (ms, summed over its decisions), mean:\n"
    );
    table_head(
        &mut out,
        "| schedule | robots | paper | paper-reach | certified | exact |",
        "|---|---:|---:|---:|---:|---:|",
    );
    for (sched, c, rs) in groups(records, &schedules, &counts, false) {
        let mean = |e: &str| {
            rs.iter()
                .map(|r| r.engine_ms.get(e).copied().unwrap_or(0.0))
                .sum::<f64>()
                / rs.len() as f64
        };
        let _ = writeln!(
            out,
            "| {sched} | {c} | {:.2} | {:.2} | {:.2} | {:.2} |",
            mean("paper"),
            mean("paper-reach"),
            mean("certified"),
            mean("exact")
        );
    }
    let _ = writeln!(out);
    // Unknowns.
    let unknowns: Vec<String> = records
        .iter()
        .flat_map(|r| {
            r.unknown.iter().map(move |(s, why)| {
                format!(
                    "- {} {} attacker {} forbidden ({},{}) s = {s}: {why}",
                    r.id.instance,
                    r.id.schedule,
                    r.id.attacker,
                    r.id.forbidden[0],
                    r.id.forbidden[1]
                )
            })
        })
        .collect();
    let _ = writeln!(out, "## Exact `Unknown`s\n");
    if unknowns.is_empty() {
        let _ = writeln!(out, "None: every `(a, s)` of these records is decided.\n");
    } else {
        let _ = writeln!(out, "{} left (at most 100 listed):\n", unknowns.len());
        for u in unknowns.iter().take(100) {
            let _ = writeln!(out, "{u}");
        }
        let _ = writeln!(out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(instance: &str, robots: usize, exact: &str, paper: &str) -> Record {
        let mut verdicts = BTreeMap::new();
        verdicts.insert("exact".to_string(), exact.to_string());
        for e in ENGINES {
            verdicts.insert(e.to_string(), paper.to_string());
        }
        Record {
            id: ScenarioId::for_test(instance, robots, "(1,1)"),
            horizon: exact.len(),
            makespan: exact.len(),
            verdicts,
            engine_ms: BTreeMap::new(),
            stages: "p".repeat(exact.len()),
            stage_times: BTreeMap::new(),
            unknown: Vec::new(),
            attacks: exact
                .char_indices()
                .filter(|(_, c)| *c == 'A')
                .map(|(s, _)| (s, Vec::new()))
                .collect(),
            sat_calls: 0,
            max_vars: 0,
            certificates: (0, 0),
        }
    }

    #[test]
    fn robot_counts_come_from_instance_names() {
        assert_eq!(robots_of("map_32by32_obst204_agents10_ex17"), Some(10));
        assert_eq!(robots_of("map_32by32_obst204_agents100_ex0"), Some(100));
        assert_eq!(robots_of("other"), None);
    }

    #[test]
    fn report_counts_rates_gaps_and_soundness_violations() {
        let rs = vec![
            rec("i1", 10, "SSS", "SSS"),
            rec("i2", 10, "SSS", "SUS"),
            // Every engine Secure everywhere, exact attack at s = 1: a violation.
            rec("i3", 10, "SAS", "SSS"),
        ];
        let text = render_report(&rs, &[], Path::new("x"));
        assert!(
            text.contains("| 10 | 3 | 66.7% (2/3) | 0 | 66.7% (2/3)"),
            "{text}"
        );
        // Gap per (a, s): 1 of the 8 exact-Secure decisions is not Secure for `paper`.
        assert!(text.contains("1/8 = 12.5%"), "{text}");
        assert!(text.contains("| paper | 1 | 0 |"), "{text}");
        assert!(text.contains("i3 (1,1) attacker agent0"), "{text}");
    }

    #[test]
    fn records_resume_across_a_truncated_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.jsonl");
        let a = serde_json::to_string(&rec("i1", 10, "SS", "SS")).unwrap();
        std::fs::write(&p, format!("{a}\n{}", &a[..a.len() / 2])).unwrap();
        let got = read_records(&p).unwrap();
        assert_eq!(got, vec![rec("i1", 10, "SS", "SS")]);
    }
}
