//! `hola verify`: the paper's Alg. 1 on one scenario (SEMANTICS §5, §6), per attacker and
//! decision time, as a verdict table, JSON Lines, or explanations.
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
use instances::scenario::{Detection, Scenario, ScenarioDoc, ScheduleDoc};
use instances::{Cell, ForbiddenZone, Grid, ScheduleSpec, SensorModel};
use serde::Serialize;
use verifier::{Branch, Decision, Engine, Problem, Verdict, Verifier};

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
    /// Explain every selected decision (u*, Q, the deciding branch, conflicts).
    #[arg(long)]
    pub explain: bool,
    /// Verification engine: `paper-reach` (the paper's Alg. 1 plus a sound reachability
    /// shortcut, see `verifier::Engine`) or `paper` (exactly the paper's Alg. 1).
    #[arg(long, default_value = "paper-reach")]
    pub engine: Engine,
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
    branch: &'static str,
    u_star: Option<usize>,
    q: Vec<[u32; 2]>,
    witness: Option<[u32; 2]>,
    forbidden_reachable: bool,
    restarts: u32,
    conflicts: u32,
    elapsed_us: f64,
    schedule: &'a str,
    engine: String,
    sensor: String,
    horizon: usize,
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

fn explain(v: &Verifier<'_>, sc: &Scenario, a: usize, s: usize) -> Result<String> {
    let g = &sc.instance.grid;
    let t = v.trace(a, s)?;
    let d = &t.decision;
    let name = &sc.instance.agents[a].name;
    let (px, py) = g.xy(sc.plan.at(a, s));
    let mut out = format!(
        "{name} at s = {s} (at ({px},{py})): {}",
        match d.verdict {
            Verdict::Secure => "Secure",
            Verdict::Unknown => "Unknown",
        }
    );
    out.push_str(&format!(" [{}]\n", branch_name(d.branch)));
    match d.u_star {
        None => {
            if d.branch == Branch::PlanConflict {
                out.push_str("  a dead end on an announced cell: the plan violates SEMANTICS §1-§2 (e.g. it enters a forbidden cell).\n");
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
                        "  q = ({wx},{wy}) cannot be reached after a forbidden cell: some continuation observes {name} there at u* and every forbidden deviation is detected before or at u*. Secure (this (a, s) alone covers attacks that reach a forbidden cell by u*; SEMANTICS §6).\n"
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

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    let (sc, label) = args.input.load()?;
    if sc.detection != Detection::CoObservation {
        bail!(
            "the verifier decides co-observation detection (SEMANTICS §4); the scenario asks for {}",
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
    let p = Problem::from_scenario(&sc);
    let v = Verifier::new(p, args.engine)?;
    let times = parse_times(args.times.as_deref(), v.decision_times())?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let decisions: Vec<Decision> = pool.install(|| v.decide_many(&attackers, &times))?;
    let wall = start.elapsed();
    let mut out: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("{}: cannot write", p.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let g = &sc.instance.grid;
    let all_secure = decisions.iter().all(Decision::is_secure);
    match args.format {
        Format::Jsonl => {
            for d in &decisions {
                let r = Record {
                    attacker: &sc.instance.agents[d.attacker].name,
                    attacker_index: d.attacker,
                    s: d.s,
                    verdict: if d.is_secure() { "secure" } else { "unknown" },
                    branch: branch_name(d.branch),
                    u_star: d.u_star,
                    q: d.q_set.iter().map(|&c| xy(g, c)).collect(),
                    witness: d.witness.map(|c| xy(g, c)),
                    forbidden_reachable: d.forbidden_reachable,
                    restarts: d.restarts,
                    conflicts: d.conflicts,
                    elapsed_us: d.elapsed_ns as f64 / 1000.0,
                    schedule: &sc.schedule.label,
                    engine: args.engine.to_string(),
                    sensor: sc.sensor.to_string(),
                    horizon: sc.horizon,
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
                "schedule {}, sensor {}, H = {}, T = {}, engine {}, forbidden {}",
                sc.schedule.label,
                sc.sensor,
                sc.horizon,
                sc.plan.makespan(),
                args.engine,
                if zones.is_empty() {
                    "none".to_string()
                } else {
                    zones.join(" ")
                }
            )?;
            let name_w = attackers
                .iter()
                .map(|&a| sc.instance.agents[a].name.len())
                .max()
                .unwrap_or(5)
                .max(5);
            writeln!(
                out,
                "{:<name_w$}  {:>9}  {:>6}  {:>7}  {:>9}  first unknown",
                "robot", "decisions", "secure", "unknown", "certified"
            )?;
            let mut certified = 0;
            for &a in &attackers {
                let ds: Vec<&Decision> = decisions.iter().filter(|d| d.attacker == a).collect();
                let secure = ds.iter().filter(|d| d.is_secure()).count();
                let first = ds.iter().find(|d| !d.is_secure());
                let ok = first.is_none() && !ds.is_empty();
                certified += ok as usize;
                let first = match first {
                    None => "-".to_string(),
                    Some(d) => format!(
                        "s={} ({}{})",
                        d.s,
                        branch_name(d.branch),
                        d.u_star.map(|u| format!(", u*={u}")).unwrap_or_default()
                    ),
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
            let whole = times.len() == v.decision_times().len();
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
            writeln!(
                out,
                "{} decisions in {:.1} ms ({:.1} µs each, {} thread(s))",
                decisions.len(),
                wall.as_secs_f64() * 1e3,
                wall.as_secs_f64() * 1e6 / n as f64,
                pool.current_num_threads()
            )?;
        }
    }
    if args.explain {
        for d in &decisions {
            write!(out, "{}", explain(&v, &sc, d.attacker, d.s)?)?;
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
