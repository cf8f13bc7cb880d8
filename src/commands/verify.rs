//! `hola verify`: a verifier engine on one scenario (SEMANTICS §5, §6), per attacker and
//! decision time, as a verdict table, JSON Lines, or explanations. The default engine is
//! the certified verifier (every `Secure` checked by the trusted checker); `--engine paper`
//! and `--engine paper-reach` run the paper's Alg. 1, whose verdicts are unchecked.
//!
//! Inputs: a scenario file (`--scenario`), or an instance and plan with schedule, forbidden
//! cells, sensor and horizon flags, or nothing: the built-in default scenario (the built-in
//! 32x32 warehouse instance with its plan, `(1,5)` announcements, one opened obstacle as the
//! forbidden cell). Flags given with `--scenario` override the file's entries.
//!
//! Exit code 0 when every selected attacker is `Secure` at every selected decision time, 1
//! otherwise, 2 on bad input.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use engines::registry::{EngineConfig, SatRefuterMode};
use instances::scenario::Scenario;
use instances::Cell;
use instances::Detection;
use instances::Grid;
use instances::Outcome;
use instances::ProblemView;
use instances::UnknownReason;
use serde::Serialize;
use verifier::{
    Branch, EngineKind, PaperDecision, PaperEngine, PaperVerdict, Problem, Round, Verifier, Witness,
};

// The scenario inputs and their helpers live in `scenario_args` (one loader for every
// command); re-exported here for the commands that name them through `verify`.
pub use super::scenario_args::ScenarioArgs;
pub(crate) use super::scenario_args::{default_forbidden_cell, pool, resolve_attackers, xy};

/// Output formats.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A verdict table per attacker.
    Table,
    /// One JSON object per `(attacker, s)`, with timing.
    Jsonl,
}

/// Arguments of `hola verify`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola verify\n  \
                        hola verify --instance map.yaml --plan plan.yaml --schedule '(1,5)' --forbidden 3,4 --attackers agent0\n  \
                        hola verify --scenario s.yaml --format jsonl --certificate certs/ --explain")]
pub struct Args {
    #[command(flatten)]
    pub input: ScenarioArgs,
    #[command(flatten)]
    pub select: super::scenario_args::Selection,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Explain every selected decision (certified: the candidate walks and the witnesses
    /// that refuted them; paper engines: u*, Q, the deciding branch, conflicts).
    #[arg(long)]
    pub explain: bool,
    /// Verification engine: `certified` (every Secure checked by the trusted checker),
    /// `paper` (the paper's Alg. 1, unchecked, not sound on some inputs: docs/soundness.md)
    /// or `paper-reach` (`paper` plus a sound reachability shortcut, unchecked).
    #[arg(long, default_value = "certified")]
    pub engine: EngineKind,
    /// With the certified engine: when no cheap witness refutes a candidate walk, ask the
    /// exact engine's continuation query (SAT, `exact::SatRefuter`), which finds the
    /// refuting continuation or proves the walk an attack (then `Attack`). `auto`: on for
    /// problems of at most 200 robots and 4 096 cells (the benchmark's size, where it makes
    /// the engine both faster and as complete as the exact engine), off above.
    #[arg(long, value_enum, default_value = "auto")]
    pub sat_refuter: SatRefuterMode,
    /// With the certified engine: the trusted checker that accepts every certificate before
    /// its `Secure` is printed. `bitset` (cell sets per time step, the plan alone answered
    /// for every decision time at once) or `reference` (the original checker, one state at a
    /// time; slower). Both decide the same question (a differential test compares them).
    #[arg(long, value_enum, default_value = "bitset")]
    pub checker: CheckerArg,
    /// Write one certificate per Secure (or Attack) decision into this folder
    /// (`cert-a<A>-s<S>.json`, the format `hola check-certificate` reads); an Attack gets
    /// the DRAT proof of the checker's trusted continuation query beside it (`.cnf`,
    /// `.drat`), so that `check-certificate` checks it completely.
    #[arg(long)]
    pub certificate: Option<PathBuf>,
    #[command(flatten)]
    pub workers: super::scenario_args::Threads,
    /// Also write the resolved scenario (everything inline) to this file, for replay.
    #[arg(long)]
    pub save_scenario: Option<PathBuf>,
    /// Write the output here instead of standard output.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

#[derive(Serialize)]
struct Record<'a> {
    attacker: &'a str,
    attacker_index: usize,
    s: usize,
    verdict: instances::Verdict,
    /// Why `Unknown` (kebab-case reason), `None` otherwise.
    reason: Option<String>,
    /// Whether the trusted checker accepted this `Secure` (SEMANTICS §6).
    checked: bool,
    /// Continuations in the certificate (certified engine).
    continuations: usize,
    /// Refinement rounds (certified engine).
    rounds: usize,
    /// Alg. 1's branch (paper engines).
    #[serde(skip_serializing_if = "Option::is_none")]
    branch: Option<&'static str>,
    /// Alg. 1's first possible observation (paper engines).
    #[serde(skip_serializing_if = "Option::is_none")]
    u_star: Option<usize>,
    /// The walk no witness refuted (certified `Unknown`) or the attack walk.
    #[serde(skip_serializing_if = "Option::is_none")]
    walk: Option<Vec<[u32; 2]>>,
    elapsed_us: f64,
    check_us: f64,
    schedule: &'a str,
    engine: String,
    sensor: String,
    horizon: usize,
    detection: String,
}

fn fmt_cells(grid: &Grid, cells: impl IntoIterator<Item = Cell>, max: usize) -> String {
    let v: Vec<Cell> = cells.into_iter().collect();
    let mut s: Vec<String> = v.iter().take(max).map(|&c| grid.cell_text(c)).collect();
    if v.len() > max {
        s.push(format!("… {} more", v.len() - max));
    }
    format!("{{{}}}", s.join(", "))
}

fn walk_text(grid: &Grid, walk: &[Cell]) -> String {
    grid.walk_text(walk)
}

fn explain_paper(v: &Verifier<'_>, sc: &Scenario, a: usize, s: usize) -> Result<String> {
    let g = &sc.instance.grid;
    let t = v.trace(a, s)?;
    let d = &t.decision;
    let name = &sc.instance.agents[a].name;
    let (px, py) = g.xy(sc.plan.at(a, s));
    let mut out = format!(
        "{name} at s = {s} (at ({px},{py})): {}",
        match d.verdict {
            PaperVerdict::Secure => "Secure (unchecked)",
            PaperVerdict::Unknown => "Unknown",
        }
    );
    out.push_str(&format!(" [{}]\n", d.branch));
    match d.u_star {
        None => {
            if d.branch == Branch::PlanConflict {
                out.push_str("  a dead end on an announced cell: the plan violates SEMANTICS §1-§2 (e.g. it enters a forbidden cell).\n");
            } else if d.branch == Branch::ForbiddenUnreachable {
                out.push_str("  no walk of the attacker reaches a forbidden cell at a forbidden time by H.\n");
            } else {
                out.push_str(&format!(
                    "  no robot can possibly observe {name} at any time in ({s}, {}] (H): the algorithm has no observation to separate attacks with.\n",
                    sc.horizon
                ));
            }
        }
        Some(u) => {
            let o = u - s;
            out.push_str(&format!(
                "  first possible observation u* = {u}: the attacker's possible cells {}, the others' possible cells {} (observing {}).\n",
                t.attacker[o].count(),
                t.defenders[o].count(),
                t.observed[o].count()
            ));
            out.push_str(&format!(
                "  Q (where {name} may be seen at u*) = {}\n",
                fmt_cells(g, d.q_set.iter().copied(), 12)
            ));
            let b = t.reach_forbidden.as_ref().map(|b| b.count()).unwrap_or(0);
            let reach = t.reach.as_ref().map(|b| b.count()).unwrap_or(0);
            out.push_str(&format!(
                "  unobserved walks from ({px},{py}) over ({s}, {u}): {reach} cell(s) reachable at u*, {b} of them after a forbidden cell.\n"
            ));
            match d.witness {
                Some(w) => {
                    let (wx, wy) = g.xy(w);
                    out.push_str(&format!(
                        "  q = ({wx},{wy}) cannot be reached after a forbidden cell: Alg. 1 assumes some continuation observes {name} there at u*. Secure by the paper's argument, which is not sound on every input (docs/soundness.md).\n"
                    ));
                }
                None => out.push_str(
                    "  every q ∈ Q can be reached at u* by an unobserved walk that visited a forbidden cell: an attack is not excluded.\n",
                ),
            }
        }
    }
    if d.restarts > 0 {
        out.push_str(&format!(
            "  conflict set C: {} (cell, time) pair(s), {} restart(s).\n",
            d.conflicts, d.restarts
        ));
    }
    Ok(out)
}

/// What came with a decision besides it: the paper engines' Alg. 1 decision (branch, u*),
/// or the certified engine's refinement rounds when explained.
enum Detail {
    None,
    Paper(PaperDecision),
    Rounds(Vec<Round>),
}

fn explain_certified(sc: &Scenario, d: &instances::Decision, rounds: &[Round]) -> String {
    let (a, s) = (d.attacker, d.s);
    let g = &sc.instance.grid;
    let name = &sc.instance.agents[a].name;
    let (px, py) = g.xy(sc.plan.at(a, s));
    let mut out = format!("{name} at s = {s} (at ({px},{py})): ");
    match &d.outcome {
        Outcome::Secure { certificate } => {
            let n = certificate.as_ref().map_or(0, |c| c.len());
            out.push_str(&format!(
                "Secure, checked: {n} continuation(s) refute every walk (SEMANTICS §6)\n"
            ));
            if n == 0 {
                out.push_str(
                    "  no walk reaches a forbidden cell at a forbidden time by H at all.\n",
                );
            }
        }
        Outcome::Attack { walk } => {
            out.push_str(&format!("Attack: {}\n", walk_text(g, walk)));
        }
        Outcome::Unknown { reason } => out.push_str(&format!("Unknown ({reason})\n")),
    }
    for (k, r) in rounds.iter().enumerate() {
        out.push_str(&format!(
            "  round {}: candidate walk {} (t = {}..{})\n",
            k + 1,
            walk_text(g, &r.candidate),
            s,
            s + r.candidate.len() - 1
        ));
        match &r.witness {
            Some(Witness::Replanned { robot, t, cell }) => {
                let (cx, cy) = g.xy(*cell);
                let who = &sc.instance.agents[*robot].name;
                if *robot == a {
                    out.push_str(&format!(
                        "    killed by a continuation where {who}'s own unannounced path puts its expected position at ({cx},{cy}) at t = {t}, where the walk is not\n"
                    ));
                } else {
                    out.push_str(&format!(
                        "    killed by a continuation where {who}, replanned past its announced prefix, stands on ({cx},{cy}) at t = {t} and detects the walk\n"
                    ));
                }
            }
            Some(Witness::Refuter) => {
                out.push_str("    killed by a continuation from the exact continuation query\n")
            }
            None => out.push_str("    no witness found: the walk may be a real attack\n"),
        }
    }
    if rounds.is_empty() && d.is_secure() && d.effort.continuations > 0 {
        out.push_str("  the announced plan alone refutes every walk\n");
    }
    out
}

/// Writes the certificate of one decision into `dir` as `cert-a<A>-s<S>.json`, the format
/// `hola check-certificate` reads, with the DRAT proof files `proof` of an `Attack`;
/// returns its file name (`None` without evidence).
pub(crate) fn write_certificate(
    dir: &Path,
    view: &ProblemView<'_>,
    engine: &str,
    d: &instances::Decision,
    proof: Option<checker::ProofFiles>,
) -> Result<Option<String>> {
    let Some(cert) = view.certificate(engine, d, proof) else {
        return Ok(None);
    };
    let name = format!("cert-a{}-s{}.json", d.attacker, d.s);
    let path = dir.join(&name);
    std::fs::write(&path, serde_json::to_string_pretty(&cert)?)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(Some(name))
}

/// The trusted checker of the certified engine's certificates (`--checker`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckerArg {
    /// The bitset checker (`checker::bitset`): the default.
    Bitset,
    /// The reference checker (`checker::SecureChecker`): state by state,
    /// slower; for comparison.
    Reference,
    /// Both on every certificate; one accepting what the other rejects is an internal
    /// error (the differential check of the two checkers).
    Both,
}

impl CheckerArg {
    /// The certified engine's checker of this choice.
    pub fn kind(self) -> verifier::CheckerKind {
        match self {
            CheckerArg::Bitset => verifier::CheckerKind::Bitset,
            CheckerArg::Reference => verifier::CheckerKind::Reference,
            CheckerArg::Both => verifier::CheckerKind::Both,
        }
    }
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    let (sc, label) = args.input.load()?;
    let paper = args.engine.paper_variant();
    if paper.is_some() && sc.detection != Detection::CoObservation {
        bail!(
            "the paper's verifier decides co-observation detection (SEMANTICS §4); the scenario asks for {} (use --engine certified)",
            sc.detection
        );
    }
    let attackers = args.select.attackers(&sc)?;
    if let Some(p) = &args.save_scenario {
        // The saved scenario records the attackers selected here, so that it replays the
        // same decisions.
        let mut saved = sc.clone();
        saved.attackers = attackers.clone();
        saved.save(p)?;
    }
    let view = ProblemView::from_scenario(&sc);
    let times = args.select.times(view.decision_times())?;
    let pool = args.workers.pool()?;
    // Every worker may hold one SAT formula: each gets its share of the memory limit.
    let memory = args.input.max_memory.unwrap_or_default();
    let workers = pool.current_num_threads();
    let config = EngineConfig::new(args.engine)
        .with_sat_refuter(args.sat_refuter)
        .with_memory(memory)
        .with_workers(workers)
        .with_checker(args.checker.kind());
    let engine = config.build(view.robots(), view.grid.num_cells());
    let start = Instant::now();
    let range = match (times.first(), times.last()) {
        (Some(&a), Some(&b)) => a..b + 1,
        _ => 0..0,
    };
    // Every pair is decided once, by the engine of `config`; the records, the table and the
    // explanations all show those decisions (the paper engines' branch and u*, the certified
    // engine's rounds when explained, come with them).
    let paper_v = match paper {
        Some(e) => Some(Verifier::new(Problem::from_scenario(&sc), e)?),
        None => None,
    };
    let (decisions, details): (Vec<instances::Decision>, Vec<Detail>) = match &paper_v {
        Some(v) => {
            let ts: Vec<usize> = range.clone().collect();
            let mut alg = pool.install(|| v.decide_many(&attackers, &ts))?;
            let rank = |a: usize| attackers.iter().position(|&b| b == a).unwrap_or(usize::MAX);
            alg.sort_by_key(|d| (rank(d.attacker), d.s));
            alg.into_iter()
                .map(|d| (PaperEngine::decision_of(&d), Detail::Paper(d)))
                .unzip()
        }
        None if args.explain => {
            let certified = config.certified(view.robots(), view.grid.num_cells());
            let pairs: Vec<(usize, usize)> = attackers
                .iter()
                .flat_map(|&a| range.clone().map(move |s| (a, s)))
                .collect();
            let explained: Vec<(instances::Decision, Vec<Round>)> = pool.install(|| {
                use rayon::prelude::*;
                pairs
                    .par_iter()
                    .map(|&(a, s)| certified.explain(view, a, s))
                    .collect::<std::result::Result<_, _>>()
            })?;
            explained
                .into_iter()
                .map(|(d, rounds)| (d, Detail::Rounds(rounds)))
                .unzip()
        }
        None => {
            let session = engine.prepare(view)?;
            let ds = pool.install(|| session.decide_all(&attackers, range))?;
            let n = ds.len();
            (ds, (0..n).map(|_| Detail::None).collect())
        }
    };
    let wall = start.elapsed();
    if paper.is_some() {
        eprintln!(
            "hola verify: engine {}: {}",
            args.engine,
            verifier::UNCHECKED_NOTE
        );
    }
    let (mut written, mut unproved) = (0usize, 0usize);
    if let Some(dir) = &args.certificate {
        super::certificate_dir(dir)?;
        // Every Attack gets the DRAT proof of the checker's trusted reduced query
        // (`checker::query`), so that check-certificate checks it completely (issue 20).
        let mut problem = None;
        for d in &decisions {
            let mut proof = None;
            if let Outcome::Attack { walk } = &d.outcome {
                let p = match &problem {
                    Some(p) => p,
                    None => problem.insert(exact::Problem::from_view(&view)?),
                };
                proof = super::attack_proof::attack_proof(dir, p, d.attacker, d.s, walk, memory)?;
            }
            let attack_without_proof =
                matches!(d.outcome, Outcome::Attack { .. }) && proof.is_none();
            if write_certificate(dir, &view, &engine.name(), d, proof)?.is_some() {
                written += 1;
                unproved += usize::from(attack_without_proof);
            }
        }
        if args.format == Format::Jsonl {
            eprintln!(
                "hola verify: {}",
                super::certificate_note(dir, written, unproved)
            );
        }
    }
    let mut out: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(crate::output::create(p)?),
        None => Box::new(crate::output::stdout()),
    };
    let g = &sc.instance.grid;
    let all_secure = decisions.iter().all(|d| d.is_secure());
    let checked = engine.guarantee() != instances::Guarantee::Unchecked;
    match args.format {
        Format::Jsonl => {
            for (d, detail) in decisions.iter().zip(&details) {
                let pd = match detail {
                    Detail::Paper(p) => Some(p),
                    _ => None,
                };
                let walk = match &d.outcome {
                    Outcome::Attack { walk }
                    | Outcome::Unknown {
                        reason: UnknownReason::CandidateSurvives { walk, .. },
                    } => Some(walk.iter().map(|&c| xy(g, c)).collect()),
                    _ => None,
                };
                let r = Record {
                    attacker: &sc.instance.agents[d.attacker].name,
                    attacker_index: d.attacker,
                    s: d.s,
                    verdict: d.verdict(),
                    reason: match &d.outcome {
                        Outcome::Unknown { reason } => Some(reason.kind().to_string()),
                        _ => None,
                    },
                    checked: checked && d.is_secure(),
                    continuations: d.effort.continuations,
                    rounds: d.effort.rounds,
                    branch: pd.as_ref().map(|p| p.branch.name()),
                    u_star: pd.as_ref().and_then(|p| p.u_star),
                    walk,
                    elapsed_us: d.effort.engine_ns as f64 / 1000.0,
                    check_us: d.effort.check_ns as f64 / 1000.0,
                    schedule: &sc.schedule.label,
                    engine: args.engine.to_string(),
                    sensor: sc.sensor.to_string(),
                    horizon: sc.horizon,
                    detection: sc.detection.to_string(),
                };
                writeln!(out, "{}", serde_json::to_string(&r)?)?;
            }
        }
        Format::Table => {
            let zones: Vec<String> = sc
                .forbidden
                .to_zones(g)
                .iter()
                .map(ToString::to_string)
                .collect();
            writeln!(out, "scenario: {label}")?;
            writeln!(
                out,
                "schedule {}, sensor {}, H = {}, T = {}, detection {}, engine {} ({}), forbidden {}",
                sc.schedule.label,
                sc.sensor,
                sc.horizon,
                sc.plan.makespan(),
                sc.detection,
                args.engine,
                engine.guarantee(),
                if zones.is_empty() {
                    "none".to_string()
                } else {
                    zones.join(" ")
                }
            )?;
            if paper.is_some() {
                writeln!(out, "note: {}", verifier::UNCHECKED_NOTE)?;
            }
            let name_w = attackers
                .iter()
                .map(|&a| sc.instance.agents[a].name.len())
                .max()
                .unwrap_or(5)
                .max(5);
            writeln!(
                out,
                "{:<name_w$}  {:>9}  {:>6}  {:>6}  {:>7}  {:>9}  first not secure",
                "robot", "decisions", "secure", "attack", "unknown", "certified"
            )?;
            let mut certified = 0;
            for &a in &attackers {
                let ds: Vec<&instances::Decision> =
                    decisions.iter().filter(|d| d.attacker == a).collect();
                let secure = ds.iter().filter(|d| d.is_secure()).count();
                let attack = ds
                    .iter()
                    .filter(|d| matches!(d.outcome, Outcome::Attack { .. }))
                    .count();
                let first = ds.iter().find(|d| !d.is_secure());
                let ok = first.is_none() && !ds.is_empty();
                certified += ok as usize;
                let first = match first {
                    None => "-".to_string(),
                    Some(d) => match &d.outcome {
                        Outcome::Unknown { reason } => {
                            let extra = match reason {
                                UnknownReason::AttackNotExcluded { u_star } => {
                                    format!(", u*={u_star}")
                                }
                                _ => String::new(),
                            };
                            format!("s={} ({}{extra})", d.s, reason.kind())
                        }
                        Outcome::Attack { .. } => format!("s={} (attack)", d.s),
                        Outcome::Secure { .. } => unreachable!("filtered"),
                    },
                };
                writeln!(
                    out,
                    "{:<name_w$}  {:>9}  {:>6}  {:>6}  {:>7}  {:>9}  {first}",
                    sc.instance.agents[a].name,
                    ds.len(),
                    secure,
                    attack,
                    ds.len() - secure - attack,
                    if ok { "yes" } else { "no" }
                )?;
            }
            let whole = times.len() == view.decision_times().len();
            writeln!(
                out,
                "{} {certified}/{} attackers (Secure at every {}decision time; SEMANTICS §6)",
                if whole {
                    "certified:"
                } else {
                    "secure at the selected times:"
                },
                attackers.len(),
                if whole { "" } else { "selected " }
            )?;
            let n = decisions.len().max(1);
            let check_ms: f64 = decisions
                .iter()
                .map(|d| d.effort.check_ns as f64 / 1e6)
                .sum();
            writeln!(
                out,
                "{} decisions in {:.1} ms ({:.1} µs each, {} thread(s)){}",
                decisions.len(),
                wall.as_secs_f64() * 1e3,
                wall.as_secs_f64() * 1e6 / n as f64,
                pool.current_num_threads(),
                if checked {
                    format!("; trusted checker {check_ms:.1} ms of it")
                } else {
                    String::new()
                }
            )?;
            if let Some(dir) = &args.certificate {
                writeln!(out, "{}", super::certificate_note(dir, written, unproved))?;
            }
        }
    }
    if args.explain {
        for (d, detail) in decisions.iter().zip(&details) {
            let text = match (&paper_v, detail) {
                (Some(v), _) => explain_paper(v, &sc, d.attacker, d.s)?,
                (None, Detail::Rounds(rounds)) => explain_certified(&sc, d, rounds),
                (None, _) => unreachable!("explained decisions carry their rounds"),
            };
            write!(out, "{text}")?;
        }
    }
    out.flush()?;
    Ok(if all_secure {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
