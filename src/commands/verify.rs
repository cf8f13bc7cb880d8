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
use instances::certificate::{Certificate, CertifiedVerdict, FORMAT};
use instances::scenario::{Detection, Scenario, ScenarioDoc, ScheduleDoc};
use instances::{Cell, ForbiddenZone, Grid, ScheduleSpec, SensorModel};
use instances::{Outcome, ProblemView, UnknownReason};
use serde::Serialize;
use verifier::{
    Branch, CertifiedEngine, Decision, EngineKind, Problem, Verdict, Verifier, Witness,
};

/// Output formats.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A verdict table per attacker.
    Table,
    /// One JSON object per `(attacker, s)`, with timing.
    Jsonl,
}

/// The scenario inputs shared by `verify` and `announce`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ScenarioArgs {
    /// Scenario file (YAML or JSON; see `instances::scenario`).
    #[arg(long, conflicts_with_all = ["instance", "plan"])]
    pub scenario: Option<PathBuf>,
    /// Instance file (libMultiRobotPlanning YAML).
    #[arg(long, requires = "plan")]
    pub instance: Option<PathBuf>,
    /// Plan file (libMultiRobotPlanning YAML) for `--instance`.
    #[arg(long, requires = "instance")]
    pub plan: Option<PathBuf>,
    /// Announcement schedule: (p,k), kahead:K, kgrouped:K, robust or custom:FILE
    /// [default: (1,5)].
    #[arg(long)]
    pub schedule: Option<ScheduleSpec>,
    /// Forbidden cell `X,Y`, optionally with a window `X,Y@FROM-UNTIL` (either bound may be
    /// empty); repeatable.
    #[arg(long = "forbidden")]
    pub forbidden: Vec<String>,
    /// Sensor model: von-neumann, moore, manhattan:R, chebyshev:R [default: von-neumann].
    #[arg(long)]
    pub sensor: Option<SensorModel>,
    /// Horizon H (SEMANTICS §5) [default: the plan's makespan].
    #[arg(long)]
    pub horizon: Option<usize>,
}

/// Arguments of `hola verify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub input: ScenarioArgs,
    /// Attackers by robot name or index, comma separated [default: the scenario's, or all].
    #[arg(long, value_delimiter = ',')]
    pub attackers: Vec<String>,
    /// Decision times: `S` or `S..E` (E exclusive) [default: all, 0..min(T, H)].
    #[arg(long)]
    pub times: Option<String>,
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
    /// exact engine's continuation query (SAT, `exact::SatRefuter`); it finds the refuting
    /// continuation or proves the walk an attack (then `Attack`).
    #[arg(long)]
    pub sat_refuter: bool,
    /// Write one certificate per Secure (or Attack) decision into this folder
    /// (`cert-a<A>-s<S>.json`, the format `hola check-certificate` reads).
    #[arg(long)]
    pub certificate: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also write the resolved scenario (everything inline) to this file, for replay.
    #[arg(long)]
    pub save_scenario: Option<PathBuf>,
    /// Write the output here instead of standard output.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

/// Parses `X,Y` or `X,Y@FROM-UNTIL`.
pub(crate) fn parse_zone(s: &str) -> Result<ForbiddenZone> {
    let (xy, window) = match s.split_once('@') {
        Some((a, b)) => (a, Some(b)),
        None => (s, None),
    };
    let Some((x, y)) = xy.split_once(',') else {
        bail!("--forbidden `{s}`: expected X,Y or X,Y@FROM-UNTIL");
    };
    let num = |v: &str, what: &str| -> Result<i64> {
        v.trim()
            .parse::<i64>()
            .with_context(|| format!("--forbidden `{s}`: {what} `{v}` is not an integer"))
    };
    let (mut from, mut until) = (None, None);
    if let Some(w) = window {
        let Some((f, u)) = w.split_once('-') else {
            bail!("--forbidden `{s}`: window must be FROM-UNTIL");
        };
        let opt = |v: &str, what: &str| -> Result<Option<usize>> {
            if v.trim().is_empty() {
                Ok(None)
            } else {
                v.trim().parse::<usize>().map(Some).with_context(|| {
                    format!("--forbidden `{s}`: {what} `{v}` is not a non-negative integer")
                })
            }
        };
        from = opt(f, "FROM")?;
        until = opt(u, "UNTIL")?;
    }
    Ok(ForbiddenZone {
        x: num(x, "X")?,
        y: num(y, "Y")?,
        from,
        until,
    })
}

/// The default forbidden cell of the built-in scenario: the first obstacle (in cell order)
/// with a free 4-neighbour, opened to the attacker (as in SEMANTICS §7).
pub(crate) fn default_forbidden_cell(grid: &Grid) -> Option<Cell> {
    grid.blocked()
        .iter()
        .find(|&c| grid.neighbours4(c).any(|d| grid.is_free(d)))
}

fn absolute(p: &Path) -> Result<String> {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .context("cannot read the current folder")?
            .join(p)
    };
    Ok(abs.display().to_string())
}

impl ScenarioArgs {
    /// Resolves the scenario (see the module docs) and a label of its source.
    pub fn load(&self) -> Result<(Scenario, String)> {
        let zones: Vec<ForbiddenZone> = self
            .forbidden
            .iter()
            .map(|z| parse_zone(z))
            .collect::<Result<_>>()?;
        let cwd = std::env::current_dir().context("cannot read the current folder")?;
        let (mut doc, file, base, label) = if let Some(path) = &self.scenario {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("{}: cannot read", path.display()))?;
            let file = path.display().to_string();
            let doc = Scenario::parse_doc(&text, &file)?;
            let base = path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| cwd.clone());
            (doc, file.clone(), base, file)
        } else if let (Some(ip), Some(pp)) = (&self.instance, &self.plan) {
            let doc = ScenarioDoc {
                description: None,
                seed: None,
                instance: None,
                instance_file: Some(absolute(ip)?),
                plan: None,
                plan_file: Some(absolute(pp)?),
                schedule: ScheduleDoc::Spec(ScheduleSpec::PK { p: 1, k: 5 }),
                forbidden: Vec::new(),
                sensor: SensorModel::VonNeumann,
                horizon: None,
                detection: Detection::CoObservation,
                attackers: None,
            };
            let label = format!("{} + {}", ip.display(), pp.display());
            (doc, "<command line>".to_string(), cwd.clone(), label)
        } else {
            let (inst, plan) = instances::generate::default_instance_with_plan();
            let cell = default_forbidden_cell(&inst.grid)
                .context("the built-in instance has no obstacle next to a free cell")?;
            let (x, y) = inst.grid.xy(cell);
            let horizon = Scenario::default_horizon(&plan);
            let sched = instances::Schedule::pk(1, 5, plan.num_robots(), horizon);
            let forbidden = instances::Forbidden::single(&inst.grid, cell);
            let mut sc = Scenario::new(
                inst,
                plan,
                sched,
                forbidden,
                SensorModel::VonNeumann,
                horizon,
            )?;
            sc.description = Some(format!(
                "built-in default: 32x32 warehouse, 20 robots (seed {}), forbidden cell ({x},{y})",
                instances::generate::DEFAULT_SEED
            ));
            let mut doc = sc.to_doc();
            doc.schedule = ScheduleDoc::Spec(ScheduleSpec::PK { p: 1, k: 5 });
            let label = sc.description.clone().unwrap_or_default();
            (doc, "<built-in default>".to_string(), cwd.clone(), label)
        };
        if let Some(s) = &self.schedule {
            doc.schedule = ScheduleDoc::Spec(s.clone());
        }
        if !zones.is_empty() {
            doc.forbidden = zones;
        }
        if let Some(s) = self.sensor {
            doc.sensor = s;
        }
        if let Some(h) = self.horizon {
            doc.horizon = Some(h);
            // A table materialized from a named schedule (a saved scenario) is rebuilt from
            // its name, so that a longer horizon gets its decision times.
            if self.schedule.is_none() {
                if let ScheduleDoc::Table(t) = &doc.schedule {
                    let spec = t
                        .description
                        .as_deref()
                        .and_then(|d| d.parse::<ScheduleSpec>().ok());
                    if let Some(spec) = spec.filter(|s| !matches!(s, ScheduleSpec::Custom(_))) {
                        doc.schedule = ScheduleDoc::Spec(spec);
                    }
                }
            }
        }
        let sc = Scenario::from_doc(&doc, &file, &base)?;
        Ok((sc, label))
    }
}

/// Resolves attacker names / indices.
pub(crate) fn resolve_attackers(sc: &Scenario, given: &[String]) -> Result<Vec<usize>> {
    if given.is_empty() {
        return Ok(sc.attackers.clone());
    }
    let mut out = Vec::new();
    for g in given {
        let g = g.trim();
        let i = match sc.instance.agent_index(g) {
            Some(i) => i,
            None => match g.parse::<usize>() {
                Ok(i) if i < sc.instance.agents.len() => i,
                _ => bail!(
                    "--attackers: `{g}` is neither a robot name nor a robot index (0..{})",
                    sc.instance.agents.len()
                ),
            },
        };
        if !out.contains(&i) {
            out.push(i);
        }
    }
    Ok(out)
}

/// Parses `--times`: `S` or `S..E` (E exclusive) within `all`; every time in `all` when absent.
pub(crate) fn parse_times(spec: Option<&str>, all: std::ops::Range<usize>) -> Result<Vec<usize>> {
    let Some(t) = spec else {
        return Ok(all.collect());
    };
    let num = |v: &str| -> Result<usize> {
        v.trim()
            .parse::<usize>()
            .with_context(|| format!("--times `{t}`: `{v}` is not a non-negative integer"))
    };
    let (a, b) = match t.split_once("..") {
        Some((a, b)) => (num(a)?, num(b)?),
        None => {
            let a = num(t)?;
            (a, a + 1)
        }
    };
    if a >= b || b > all.end {
        bail!(
            "--times `{t}`: decision times must lie in 0..{} (min(T, H))",
            all.end
        );
    }
    Ok((a..b).collect())
}

/// Builds a thread pool with `threads` workers (all cores by default).
pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n.max(1));
    }
    b.build().context("cannot start worker threads")
}

pub(crate) fn xy(grid: &Grid, c: Cell) -> [u32; 2] {
    let (x, y) = grid.xy(c);
    [x, y]
}

pub(crate) fn branch_name(b: Branch) -> &'static str {
    match b {
        Branch::SeparatingObservation => "separating-observation",
        Branch::AttackNotExcluded => "attack-not-excluded",
        Branch::NoObservationByHorizon => "no-observation-by-horizon",
        Branch::PlanConflict => "plan-conflict",
        Branch::ForbiddenUnreachable => "forbidden-unreachable",
    }
}

#[derive(Serialize)]
struct Record<'a> {
    attacker: &'a str,
    attacker_index: usize,
    s: usize,
    verdict: &'static str,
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
    let mut s: Vec<String> = v
        .iter()
        .take(max)
        .map(|&c| {
            let (x, y) = grid.xy(c);
            format!("({x},{y})")
        })
        .collect();
    if v.len() > max {
        s.push(format!("… {} more", v.len() - max));
    }
    format!("{{{}}}", s.join(", "))
}

fn walk_text(grid: &Grid, walk: &[Cell]) -> String {
    walk.iter()
        .map(|&c| {
            let (x, y) = grid.xy(c);
            format!("({x},{y})")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A short kebab-case name of an `Unknown` reason, for tables and records.
pub(crate) fn reason_name(r: &UnknownReason) -> &'static str {
    match r {
        UnknownReason::AttackNotExcluded { .. } => "attack-not-excluded",
        UnknownReason::NoObservationByHorizon => "no-observation-by-horizon",
        UnknownReason::PlanConflict => "plan-conflict",
        UnknownReason::CandidateSurvives { .. } => "candidate-survives",
        UnknownReason::RoundLimit { .. } => "round-limit",
        UnknownReason::TimeLimit { .. } => "time-limit",
        UnknownReason::TooLarge { .. } => "too-large",
    }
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
            Verdict::Secure => "Secure (unchecked)",
            Verdict::Unknown => "Unknown",
        }
    );
    out.push_str(&format!(" [{}]\n", branch_name(d.branch)));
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
                "  first possible observation u* = {u}: X^a has {} cell(s), the others' possible cells {} (observing {}).\n",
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

fn explain_certified(view: ProblemView<'_>, sc: &Scenario, a: usize, s: usize) -> Result<String> {
    let g = &sc.instance.grid;
    let (d, rounds) = CertifiedEngine::default().explain(view, a, s)?;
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
    Ok(out)
}

/// Writes the certificate of one decision into `dir` as `cert-a<A>-s<S>.json`, the format
/// `hola check-certificate` reads; returns its file name (`None` without evidence).
pub(crate) fn write_certificate(
    dir: &Path,
    view: &ProblemView<'_>,
    engine: &str,
    d: &instances::Decision,
) -> Result<Option<String>> {
    let g = view.grid;
    let verdict = match &d.outcome {
        Outcome::Secure {
            certificate: Some(c),
        } => CertifiedVerdict::Secure {
            continuations: c
                .continuations(view.plan, view.horizon)
                .iter()
                .map(|y| {
                    y.iter()
                        .map(|p| p.iter().map(|&c| xy(g, c)).collect())
                        .collect()
                })
                .collect(),
        },
        Outcome::Attack { walk } => CertifiedVerdict::Attack {
            walk: walk.iter().map(|&c| xy(g, c)).collect(),
            end: d.s + walk.len() - 1,
            proof: None,
        },
        _ => return Ok(None),
    };
    let cert = Certificate {
        format: FORMAT.into(),
        engine: engine.into(),
        statement: view.statement(d.attacker, d.s),
        verdict,
    };
    let name = format!("cert-a{}-s{}.json", d.attacker, d.s);
    let path = dir.join(&name);
    std::fs::write(&path, serde_json::to_string_pretty(&cert)?)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(Some(name))
}

/// The engine of `kind`; the certified one with the exact engine's SAT refuter when
/// `sat_refuter` is set.
pub(crate) fn engine_of(kind: EngineKind, sat_refuter: bool) -> Box<dyn instances::Engine> {
    if kind == EngineKind::Certified && sat_refuter {
        Box::new(CertifiedEngine {
            refuter: Some(std::sync::Arc::new(exact::SatRefuter::default())),
            ..CertifiedEngine::default()
        })
    } else {
        kind.build()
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
    let attackers = resolve_attackers(&sc, &args.attackers)?;
    if let Some(p) = &args.save_scenario {
        // The saved scenario records the attackers selected here, so that it replays the
        // same decisions.
        let mut saved = sc.clone();
        saved.attackers = attackers.clone();
        saved.save(p)?;
    }
    let view = ProblemView::from_scenario(&sc);
    let engine = engine_of(args.engine, args.sat_refuter);
    let times = parse_times(args.times.as_deref(), view.decision_times())?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let session = engine.prepare(view)?;
    let range = match (times.first(), times.last()) {
        (Some(&a), Some(&b)) => a..b + 1,
        _ => 0..0,
    };
    let decisions: Vec<instances::Decision> =
        pool.install(|| session.decide_all(&attackers, range))?;
    let wall = start.elapsed();
    let paper_v = match paper {
        Some(e) => Some(Verifier::new(Problem::from_scenario(&sc), e)?),
        None => None,
    };
    let paper_d = |a: usize, s: usize| -> Option<Decision> {
        paper_v.as_ref().and_then(|v| v.decide(a, s).ok())
    };
    if paper.is_some() {
        eprintln!(
            "hola verify: engine {}: {}",
            args.engine,
            verifier::UNCHECKED_NOTE
        );
    }
    let mut written = 0usize;
    if let Some(dir) = &args.certificate {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
        for d in &decisions {
            if write_certificate(dir, &view, &engine.name(), d)?.is_some() {
                written += 1;
            }
        }
    }
    let mut out: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("{}: cannot write", p.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let g = &sc.instance.grid;
    let all_secure = decisions.iter().all(|d| d.is_secure());
    let checked = engine.guarantee() != instances::Guarantee::Unchecked;
    match args.format {
        Format::Jsonl => {
            for d in &decisions {
                let pd = paper_d(d.attacker, d.s);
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
                    verdict: match d.verdict() {
                        instances::Verdict::Secure => "secure",
                        instances::Verdict::Attack => "attack",
                        instances::Verdict::Unknown => "unknown",
                    },
                    reason: match &d.outcome {
                        Outcome::Unknown { reason } => Some(reason_name(reason).to_string()),
                        _ => None,
                    },
                    checked: checked && d.is_secure(),
                    continuations: d.effort.continuations,
                    rounds: d.effort.rounds,
                    branch: pd.as_ref().map(|p| branch_name(p.branch)),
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
                .map(|z| match (z.from, z.until) {
                    (None, None) => format!("({},{})", z.x, z.y),
                    (f, u) => format!(
                        "({},{})@{}-{}",
                        z.x,
                        z.y,
                        f.map(|v| v.to_string()).unwrap_or_default(),
                        u.map(|v| v.to_string()).unwrap_or_default()
                    ),
                })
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
                "{:<name_w$}  {:>9}  {:>6}  {:>7}  {:>9}  first not secure",
                "robot", "decisions", "secure", "unknown", "certified"
            )?;
            let mut certified = 0;
            for &a in &attackers {
                let ds: Vec<&instances::Decision> =
                    decisions.iter().filter(|d| d.attacker == a).collect();
                let secure = ds.iter().filter(|d| d.is_secure()).count();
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
                            format!("s={} ({}{extra})", d.s, reason_name(reason))
                        }
                        Outcome::Attack { .. } => format!("s={} (attack)", d.s),
                        Outcome::Secure { .. } => unreachable!("filtered"),
                    },
                };
                writeln!(
                    out,
                    "{:<name_w$}  {:>9}  {:>6}  {:>7}  {:>9}  {first}",
                    sc.instance.agents[a].name,
                    ds.len(),
                    secure,
                    ds.len() - secure,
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
                writeln!(out, "{written} certificate(s) written to {}", dir.display())?;
            }
        }
    }
    if args.explain {
        for d in &decisions {
            let text = match &paper_v {
                Some(v) => explain_paper(v, &sc, d.attacker, d.s)?,
                None => explain_certified(view, &sc, d.attacker, d.s)?,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zones_parse_with_and_without_windows() {
        let z = parse_zone("3,4").unwrap();
        assert_eq!((z.x, z.y, z.from, z.until), (3, 4, None, None));
        let z = parse_zone("3,4@2-9").unwrap();
        assert_eq!((z.from, z.until), (Some(2), Some(9)));
        let z = parse_zone("3,4@5-").unwrap();
        assert_eq!((z.from, z.until), (Some(5), None));
        assert!(parse_zone("3").is_err());
        assert!(parse_zone("3,x").is_err());
        assert!(parse_zone("3,4@5").is_err());
    }

    #[test]
    fn times_parse_single_and_ranges() {
        assert_eq!(parse_times(Some("2"), 0..5).unwrap(), vec![2]);
        assert_eq!(parse_times(Some("1..3"), 0..5).unwrap(), vec![1, 2]);
        assert_eq!(parse_times(None, 0..3).unwrap(), vec![0, 1, 2]);
        assert!(parse_times(Some("4..9"), 0..5).is_err());
        assert!(parse_times(Some("3..3"), 0..5).is_err());
    }
}
