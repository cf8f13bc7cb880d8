//! The scenario inputs shared by `verify`, `exact`, `announce` and `render`, with their one
//! loader ([`ScenarioArgs::load`]) and the small helpers every analysis command uses
//! (attacker names, `--times`, thread pools).
//!
//! Inputs: a scenario file (`--scenario`), or an instance (with or without a plan: without
//! one the built-in planner plans it, and the label says so), or nothing: the built-in
//! default scenario. Flags given with `--scenario` override the file's entries. The horizon
//! is bounded ([`instances::limits`]): a run whose state would exceed `--max-memory` is
//! refused up front.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use instances::limits::{check_horizon, MemoryLimit, MAX_HORIZON};
use instances::scenario::{Detection, Scenario, ScenarioDoc, ScheduleDoc};
use instances::{Cell, ForbiddenZone, Grid, ScheduleSpec, SensorModel};

/// The scenario inputs shared by `verify` and `announce`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ScenarioArgs {
    /// Scenario file (YAML or JSON; see `instances::scenario`).
    #[arg(long, conflicts_with_all = ["instance", "plan"])]
    pub scenario: Option<PathBuf>,
    /// Instance file (libMultiRobotPlanning YAML); without `--plan` the built-in planner
    /// plans it (`hola plan` writes that plan).
    #[arg(long)]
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
    /// Horizon H (SEMANTICS §5) [default: the plan's makespan]; at most 1048576.
    #[arg(long)]
    pub horizon: Option<usize>,
    /// Memory limit (e.g. 512M, 2G): a horizon whose per-step state would need more is
    /// refused up front. Default: a quarter of the machine's memory, at most 4 GiB.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<MemoryLimit>,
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
        } else if let Some(ip) = &self.instance {
            let inst = instances::formats::lmrp::load_instance(ip)?;
            let (plan, plan_file, planned) = match &self.plan {
                Some(pp) => {
                    // Validated here so that an invalid plan is a finding (exit 1).
                    super::load_plan(pp, &inst)?;
                    (None, Some(absolute(pp)?), String::new())
                }
                None => {
                    let cfg = instances::planner::PlannerConfig::default();
                    let p = instances::planner::plan(&inst, &cfg).map_err(|e| {
                        super::Finding::new(format!(
                            "{}: no plan given, and planning failed: {e}",
                            ip.display()
                        ))
                    })?;
                    eprintln!(
                        "{}: no plan given: planned by the built-in planner (makespan {})",
                        ip.display(),
                        p.makespan()
                    );
                    let doc = instances::formats::lmrp::plan_to_doc(&inst, &p);
                    (Some(doc), None, " + built-in planner".to_string())
                }
            };
            let doc = ScenarioDoc {
                description: None,
                seed: None,
                instance: None,
                instance_file: Some(absolute(ip)?),
                plan,
                plan_file,
                schedule: ScheduleDoc::Spec(ScheduleSpec::PK { p: 1, k: 5 }),
                forbidden: Vec::new(),
                sensor: SensorModel::VonNeumann,
                horizon: None,
                detection: Detection::CoObservation,
                attackers: None,
            };
            let label = match &self.plan {
                Some(pp) => format!("{} + {}", ip.display(), pp.display()),
                None => format!("{}{planned}", ip.display()),
            };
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
            if h > MAX_HORIZON {
                bail!(
                    "--horizon {h}: above the largest supported horizon {MAX_HORIZON} \
                     (the work grows with the horizon)"
                );
            }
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
        check_horizon(
            "the verification state",
            sc.instance.agents.len(),
            sc.instance.grid.num_cells(),
            sc.horizon,
            self.max_memory.unwrap_or_default(),
        )?;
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
