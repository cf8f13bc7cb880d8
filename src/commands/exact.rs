//! `hola exact`: the exact decision procedure (SEMANTICS §5, §6) per attacker and decision
//! time, with certificates and DRAT proofs.
//!
//! Inputs as `hola verify` (a scenario file, or instance + plan with schedule, forbidden,
//! sensor and horizon flags), plus `--detection`. Without inputs: a built-in small scenario
//! (a generated 5x5 map with 3 obstacles, 4 robots, seed 7, planned by the built-in
//! planner; `(1,2)` announcements; the first obstacle next to a free cell opened as the
//! forbidden cell), because exact is meant for small instances.
//!
//! **Engines** (`--engine`, issue 9):
//! - `staged` (default): the staged pipeline of `engines::staged` — the certified
//!   verifier's candidate search under `{x}` and its cheap single-robot witnesses decide what
//!   they can, and only a candidate walk that survives every witness goes to SAT, as the
//!   reduced continuation query of `exact::reduce` (`exact::SatRefuter`). The staging lives
//!   in the `cross-check` crate because it needs both `verifier` and `exact`, which do not
//!   depend on each other. `Secure` carries the continuations that the trusted checker
//!   accepted; `Attack` the walk (UNSAT of the continuation query), with a DRAT proof of the
//!   trusted CNF on `--proof` (the checker's own reduced continuation query,
//!   `checker::query`, which `check-certificate` rebuilds from the statement and the walk;
//!   a query above the memory limit or, the query being a relaxation, a satisfiable one
//!   gets no proof, with a warning on stderr). `--time-limit` bounds each `(a, s)`, checked before every round;
//!   `--query-time` bounds each SAT query, the building of its formula included.
//! - `sat`: the SAT-only refinement loop on the full encoding (`exact::decide`), as before.
//! - `sat-reduced`: the SAT-only loop on the reduced query (`exact::decide_reduced`).
//!
//! **Budgets** (issue 10, item 6). `--time-limit` is a deadline for each `(a, s)`,
//! building the encoding included; `--query-time` bounds each SAT call. `--max-memory`
//! (default: a quarter of the machine's memory, at most 4 GiB) bounds the whole run: every
//! worker thread's SAT encoding gets `1/threads` of it, and an encoding estimated above
//! that share is refused before it is built, as `Unknown` with the reason
//! (`exact::size`; `UnknownReason::MemoryLimit`, which names the flag).
//!
//! `--no-truncation`, `--no-relevance`, `--no-tight-domains` switch the reductions of
//! `exact::reduce` off (each is exact; they are there for comparisons).
//!
//! `--benchmark DIR` runs the sweep of `docs/exact-at-scale.md` instead (see
//! [`sweep`]).
//!
//! Exit code 0 when every selected `(a, s)` is `Secure`, 1 otherwise (an attack or an
//! unknown), 2 on bad input.

#[path = "exact_sweep.rs"]
pub mod sweep;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use exact::{Budget, Problem};
use hola_core::limits::MemoryLimit;
use instances::scenario::Scenario;
use instances::Decision;
use instances::Detection;
use instances::Outcome;
use instances::UnknownReason;
use instances::Verdict;
use rayon::prelude::*;
use serde::Serialize;

use super::scenario_args::{BuiltIn, Selection};
use super::verify::{Format, ScenarioArgs};

/// Arguments of `hola exact`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola exact\n  \
                        hola exact --instance map.yaml --plan plan.yaml --schedule '(1,1)' --forbidden 3,4 --attackers agent0\n  \
                        hola exact --format jsonl --certificate certs/\n  \
                        hola exact --benchmark ../shared/benchmark --robots 10 --sweep-schedule '(5,5)' -o sweep.jsonl --report sweep.md")]
pub struct Args {
    #[command(flatten)]
    pub input: ScenarioArgs,
    /// Detection mode: co-observation (coobs) or localization-only (localization)
    /// [default: the scenario's].
    #[arg(long)]
    pub detection: Option<Detection>,
    #[command(flatten)]
    pub select: Selection,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write one certificate per final `(a, s)` verdict into this folder
    /// (`cert-a<A>-s<S>.json`).
    #[arg(long)]
    pub certificate: Option<PathBuf>,
    /// With `--certificate` (the default there; kept for scripts): write, for every attack,
    /// the trusted continuation query that `check-certificate` rebuilds (the checker's
    /// reduced CNF) and its DRAT proof beside the certificate (`cert-a<A>-s<S>.cnf` /
    /// `.drat`), so that `check-certificate` checks the attack completely (exit 0).
    #[arg(long, requires = "certificate")]
    pub proof: bool,
    /// With `--certificate`: write no DRAT proofs; `check-certificate` then checks each
    /// `Attack` only in part (the walk) and exits 3 on it.
    #[arg(long, requires = "certificate", conflicts_with = "proof")]
    pub no_proof: bool,
    /// Time limit of one SAT call, in seconds (then `Unknown`).
    #[arg(long, default_value_t = 30.0)]
    pub query_time: f64,
    /// Time limit of one `(a, s)` decision, in seconds (then `Unknown`).
    #[arg(long, default_value_t = 120.0)]
    pub time_limit: f64,
    /// Instead of per-`(a, s)` verdicts: the exact maximum announcement of the plan — the
    /// status of `(1, k)` for every `k ≤ H` and the largest horizon-limiting one, and the
    /// per-decision-time uniform horizons (`exact::announce`).
    #[arg(long, conflicts_with_all = ["certificate", "attackers", "times"])]
    pub max_announcement: bool,
    #[command(flatten)]
    pub workers: super::scenario_args::Threads,
    /// Write the output here instead of standard output (with `--benchmark`: the JSON
    /// Lines file of the sweep, appended and resumed).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Engine: `staged` (certified stages, then SAT on surviving candidates), `sat` (the
    /// SAT-only loop on the full encoding) or `sat-reduced` (the SAT-only loop on the
    /// reduced encoding).
    #[arg(long, value_enum, default_value = "staged")]
    pub engine: ExactEngine,
    /// Switch off reduction 1 of `exact::reduce` (time truncation).
    #[arg(long)]
    pub no_truncation: bool,
    /// Switch off reduction 2 of `exact::reduce` (robots that cannot matter stay on plan).
    #[arg(long)]
    pub no_relevance: bool,
    /// Switch off reduction 3 of `exact::reduce` (domains without constant robots' cells).
    #[arg(long)]
    pub no_tight_domains: bool,
    #[command(flatten)]
    pub sweep: sweep::SweepArgs,
}

/// The engines of `hola exact` (module docs).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExactEngine {
    /// Certified stages first, SAT only on surviving candidates.
    Staged,
    /// SAT-only refinement, full encoding.
    Sat,
    /// SAT-only refinement, reduced encoding.
    SatReduced,
}

impl ExactEngine {
    /// The engine's name in records.
    pub fn name(self) -> &'static str {
        match self {
            ExactEngine::Staged => "exact-staged",
            ExactEngine::Sat => "exact",
            ExactEngine::SatReduced => "exact-reduced",
        }
    }

    /// The label written into certificates.
    pub fn label(self) -> &'static str {
        match self {
            ExactEngine::Staged => STAGED_LABEL,
            ExactEngine::Sat => exact::cegar::ENGINE_LABEL,
            ExactEngine::SatReduced => "exact-reduced (cegar, reduced query, varisat 0.2.2)",
        }
    }
}

impl Args {
    /// The reductions selected by the `--no-*` flags.
    pub fn reductions(&self) -> exact::Reductions {
        exact::Reductions {
            truncation: !self.no_truncation,
            relevance: !self.no_relevance,
            tight_domains: !self.no_tight_domains,
        }
    }
}

/// The built-in small scenario (see the module docs), with the `(1,2)` schedule it is
/// built with.
pub fn default_builtin() -> Result<BuiltIn> {
    let (inst, plan) = planner::generate::random_instance_with_plan(5, 5, 3, 4, 7)?;
    BuiltIn::of(inst, plan, 2, "<built-in exact default>", |x, y| {
        format!(
            "built-in exact default: generated 5x5, 3 obstacles, 4 robots (seed 7), (1,2), forbidden cell ({x},{y})"
        )
    })
}

fn load(args: &Args) -> Result<(Scenario, String)> {
    let (mut sc, label) = args.input.load_or(default_builtin)?;
    if let Some(d) = args.detection {
        sc.detection = d;
    }
    Ok((sc, label))
}

#[derive(Serialize)]
struct Record<'a> {
    attacker: &'a str,
    attacker_index: usize,
    s: usize,
    verdict: Verdict,
    reason: Option<String>,
    walk: Option<Vec<[u32; 2]>>,
    end: Option<usize>,
    rounds: usize,
    sat_calls: usize,
    vars: usize,
    clauses: usize,
    seconds: f64,
    engine: &'static str,
    stage: &'static str,
    sat_seconds: f64,
    check_seconds: f64,
    certificate: Option<String>,
    schedule: &'a str,
    sensor: String,
    detection: String,
    horizon: usize,
}

/// The reason of an `Unknown`, naming which time limit of `budget` ran out when the
/// seconds tell them apart.
fn unknown_text(reason: &UnknownReason, budget: &Budget) -> String {
    if let UnknownReason::TimeLimit { seconds } = reason {
        let is = |d: Option<Duration>| d.map(|d| d.as_secs_f64()) == Some(*seconds);
        match (is(budget.query_time), is(budget.total_time)) {
            (true, false) => return format!("SAT time limit {seconds:.1} s per query reached"),
            (false, true) => return format!("time limit {seconds:.1} s per (a, s) reached"),
            _ => {}
        }
    }
    reason.to_string()
}

/// The attack walk of a decision, if it is one.
fn walk_of(d: &Decision) -> Option<&[instances::Cell]> {
    match &d.outcome {
        Outcome::Attack { walk } => Some(walk),
        _ => None,
    }
}

/// What one `(a, s)` decision of `hola exact` cost, whichever engine made it.
#[derive(Clone, Debug, Default)]
struct Row {
    vars: usize,
    clauses: usize,
    stage: &'static str,
    sat_ns: u64,
}

/// The label written into the certificates of the staged pipeline.
pub const STAGED_LABEL: &str = "exact-staged (certified stages + reduced SAT, varisat 0.2.2)";

/// Runs `hola exact`.
pub fn run(args: Args) -> Result<ExitCode> {
    if args.sweep.benchmark.is_some() || args.sweep.report.is_some() {
        return sweep::run(&args);
    }
    let (sc, label) = load(&args)?;
    let problem = Problem::from_view(&instances::ProblemView::from_scenario(&sc))?;
    let attackers = args.select.attackers(&sc)?;
    let times = args.select.times(sc.decision_times())?;
    let secs = |v: f64, what: &str| -> Result<Duration> {
        Duration::try_from_secs_f64(v)
            .with_context(|| format!("{what} `{v}` is not a duration in seconds"))
    };
    let memory = args.input.max_memory.unwrap_or_default();
    let mut budget = Budget {
        query_time: Some(secs(args.query_time, "--query-time")?),
        total_time: Some(secs(args.time_limit, "--time-limit")?),
        max_memory: Some(memory),
        ..Budget::default()
    };
    if args.max_announcement {
        // One decision at a time: the whole memory limit is its.
        return max_announcement(&problem, &label, &budget);
    }
    let pairs: Vec<(usize, usize)> = attackers
        .iter()
        .flat_map(|&a| times.iter().map(move |&s| (a, s)))
        .collect();
    let pool = args.workers.pool()?;
    // Every worker may hold one encoding: each gets its share of the limit.
    let workers = pool.current_num_threads().clamp(1, pairs.len().max(1)) as u64;
    budget.max_memory = Some(MemoryLimit(memory.0 / workers));
    let reductions = args.reductions();
    let engine_label = args.engine.label();
    let outcomes: Vec<(Decision, Row)> = match args.engine {
        ExactEngine::Staged => {
            let mut engine = engines::staged::StagedEngine::with(budget.query_time, reductions);
            engine.refuter.max_memory = budget.max_memory;
            engine.time_limit = budget.total_time;
            let session = engine.session(problem.view())?;
            pool.install(|| {
                pairs
                    .par_iter()
                    .map(|&(a, s)| {
                        let (d, st) = session.decide_staged(a, s)?;
                        Ok((
                            d,
                            Row {
                                vars: st.query.vars,
                                clauses: st.query.clauses,
                                stage: st.stage.name(),
                                sat_ns: st.sat_ns,
                            },
                        ))
                    })
                    .collect::<Result<Vec<_>, instances::EngineError>>()
            })?
        }
        ExactEngine::Sat | ExactEngine::SatReduced => pool.install(|| {
            pairs
                .par_iter()
                .map(|&(a, s)| {
                    let (d, vars, clauses) = if args.engine == ExactEngine::Sat {
                        let (d, st) = exact::decide_with_stats(&problem, a, s, &budget)?;
                        (d, st.vars, st.clauses)
                    } else {
                        let (d, st) = exact::decide_reduced(&problem, a, s, &budget, reductions)?;
                        (d, st.vars, st.clauses)
                    };
                    let sat_ns = d.effort.engine_ns;
                    let row = Row {
                        vars,
                        clauses,
                        stage: "sat",
                        sat_ns,
                    };
                    Ok((d, row))
                })
                .collect::<Result<Vec<_>, exact::ExactError>>()
        })?,
    };
    let mut cert_names = vec![None; outcomes.len()];
    if let Some(dir) = &args.certificate {
        super::certificate_dir(dir)?;
        for (k, (out, _)) in outcomes.iter().enumerate() {
            let stem = format!("cert-a{}-s{}", out.attacker, out.s);
            let mut proof = None;
            if let (true, Some(walk)) = (!args.no_proof, walk_of(out)) {
                proof = super::attack_proof::attack_proof(
                    dir,
                    &problem,
                    out.attacker,
                    out.s,
                    walk,
                    memory,
                )?;
            }
            if let Some(c) = exact::cegar::certificate_from(&problem, engine_label, out, proof) {
                let path = dir.join(format!("{stem}.json"));
                let text = serde_json::to_string_pretty(&c)?;
                super::write_file(&path, &text)?;
                cert_names[k] = Some(path.display().to_string());
            }
        }
    }
    let mut w: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(crate::output::create(p)?),
        None => Box::new(crate::output::stdout()),
    };
    let names = sc.names();
    let g = &sc.instance.grid;
    let xy = |c: instances::Cell| {
        let (x, y) = g.xy(c);
        [x, y]
    };
    if args.format == Format::Table {
        writeln!(w, "# {label}")?;
        writeln!(
            w,
            "# schedule {}, sensor {}, detection {}, H = {}, T = {}",
            sc.schedule.label,
            sc.sensor,
            sc.detection,
            sc.horizon,
            sc.plan.makespan()
        )?;
        writeln!(
            w,
            "{:<10} {:>3}  {:<8} {:<9} {:>6} {:>5} {:>7} {:>8} {:>9}  detail",
            "attacker", "s", "verdict", "stage", "rounds", "sat", "vars", "clauses", "ms"
        )?;
    }
    let mut all_secure = true;
    for (k, (out, sat)) in outcomes.iter().enumerate() {
        all_secure &= out.is_secure();
        let reason = match &out.outcome {
            Outcome::Unknown { reason } => Some(unknown_text(reason, &budget)),
            _ => None,
        };
        let walk = walk_of(out).map(|p| p.iter().map(|&c| xy(c)).collect::<Vec<_>>());
        let seconds = out.effort.engine_ns as f64 / 1e9;
        match args.format {
            Format::Jsonl => {
                let rec = Record {
                    attacker: names[out.attacker],
                    attacker_index: out.attacker,
                    s: out.s,
                    verdict: out.verdict(),
                    reason,
                    end: walk_of(out).map(|p| out.s + p.len() - 1),
                    walk,
                    rounds: out.effort.rounds,
                    sat_calls: out.effort.sat_calls,
                    vars: sat.vars,
                    clauses: sat.clauses,
                    seconds,
                    engine: args.engine.name(),
                    stage: sat.stage,
                    sat_seconds: sat.sat_ns as f64 / 1e9,
                    check_seconds: out.effort.check_ns as f64 / 1e9,
                    certificate: cert_names[k].clone(),
                    schedule: &sc.schedule.label,
                    sensor: sc.sensor.to_string(),
                    detection: sc.detection.to_string(),
                    horizon: sc.horizon,
                };
                writeln!(w, "{}", serde_json::to_string(&rec)?)?;
            }
            Format::Table => {
                let detail = match (&out.outcome, &walk, reason) {
                    (Outcome::Unknown { .. }, _, Some(r)) => r,
                    (Outcome::Attack { .. }, Some(p), _) => format!(
                        "walk {}",
                        p.iter()
                            .map(|[x, y]| format!("({x},{y})"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    ),
                    (Outcome::Secure { .. }, _, _) => {
                        format!("{} continuations", out.effort.continuations)
                    }
                    _ => String::new(),
                };
                writeln!(
                    w,
                    "{:<10} {:>3}  {:<8} {:<9} {:>6} {:>5} {:>7} {:>8} {:>9.2}  {detail}",
                    names[out.attacker],
                    out.s,
                    out.verdict().to_string(),
                    sat.stage,
                    out.effort.rounds,
                    out.effort.sat_calls,
                    sat.vars,
                    sat.clauses,
                    seconds * 1e3
                )?;
            }
        }
    }
    w.flush()?;
    Ok(if all_secure {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn max_announcement(problem: &Problem, label: &str, budget: &Budget) -> Result<ExitCode> {
    let (table, best) = exact::announce::uniform_k(problem, problem.horizon, budget)?;
    println!("# {label}");
    println!("# H = {}, T = {}", problem.horizon, problem.plan.makespan());
    println!("uniform (1,k):");
    for (k, st) in &table {
        println!("  k = {k:>2}: {st}");
    }
    match best {
        Some(k) => println!("largest horizon-limiting uniform k: {k}"),
        None => println!(
            "no uniform k in 1..={} is proved horizon-limiting",
            problem.horizon
        ),
    }
    let (cols, sched) = exact::announce::per_decision_time(problem, budget)?;
    println!("per decision time s, uniform column h(s):");
    for c in &cols {
        let secure: Vec<String> = c
            .tried
            .iter()
            .filter(|(_, st)| *st == exact::announce::Status::Secure)
            .map(|(h, _)| h.to_string())
            .collect();
        println!("  s = {:>2}: secure h in {{{}}}", c.s, secure.join(", "));
    }
    match &sched {
        Some(h) => println!("largest non-decreasing secure schedule h(s): {h:?}"),
        None => println!("no non-decreasing schedule of secure columns exists"),
    }
    Ok(if best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
