//! The scenario inputs shared by `verify`, `exact`, `announce` and `render`, with their one
//! loader ([`ScenarioArgs::load`]) and the small helpers every analysis command uses
//! (attacker names, `--times`, thread pools).
//!
//! Inputs: a scenario file (`--scenario`), or an instance (with or without a plan: without
//! one the built-in planner plans it, and the label says so), or nothing: the built-in
//! default scenario (or the command's own built-in scenario, [`ScenarioArgs::load_or`]).
//! Flags given with `--scenario` override the file's entries, and the built-in scenario's
//! too. The horizon is bounded ([`hola_core::limits`]): a run whose state would exceed
//! `--max-memory` is refused up front.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use hola_core::limits::{check_horizon, MemoryLimit, MAX_HORIZON};
use instances::scenario::{Scenario, ScenarioDoc, ScheduleDoc};
use instances::Cell;
use instances::Detection;
use instances::ForbiddenZone;
use instances::Grid;
use instances::ScheduleSpec;
use instances::SensorModel;

/// A command's built-in scenario, used when no input file is given: its parts, which reach
/// [`Scenario::assemble`] directly (no document round trip) and are checked there once.
pub struct BuiltIn {
    /// The instance.
    pub instance: instances::Instance,
    /// Its plan, valid for it (SEMANTICS §2; checked by [`BuiltIn::of`]).
    pub plan: instances::Plan,
    /// The named schedule, built for the run's horizon.
    pub schedule: ScheduleSpec,
    /// The forbidden zone.
    pub forbidden: ForbiddenZone,
    /// The description (the run's label).
    pub description: String,
    /// How errors about it name it, e.g. `<built-in default>`.
    pub source: &'static str,
}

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
    #[arg(long = "forbidden", value_name = "X,Y[@FROM-UNTIL]")]
    pub forbidden: Vec<ForbiddenZone>,
    /// Sensor model: von-neumann, moore, manhattan:R, chebyshev:R [default: von-neumann].
    #[arg(long)]
    pub sensor: Option<SensorModel>,
    /// Horizon H (SEMANTICS §5) [default: the plan's makespan]; at most 1048576.
    #[arg(long, value_parser = super::horizon_arg)]
    pub horizon: Option<usize>,
    /// Memory limit (e.g. 512M, 2G): a horizon whose per-step state would need more is
    /// refused up front, and so is a SAT encoding (`hola exact`, the SAT refuter) estimated
    /// above it. Default: a quarter of the machine's memory, at most 4 GiB.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<MemoryLimit>,
}

/// The default forbidden cell of the built-in scenario: the first obstacle (in cell order)
/// with a free 4-neighbour, opened to the attacker (as in SEMANTICS §7).
pub(crate) fn default_forbidden_cell(grid: &Grid) -> Option<Cell> {
    grid.blocked()
        .iter()
        .find(|&c| grid.neighbours4(c).any(|d| grid.is_free(d)))
}

impl BuiltIn {
    /// A built-in scenario of `inst` and its `plan`: `(1,k)` announcements over `H = T`, the
    /// von Neumann sensor, and the first obstacle next to a free cell
    /// ([`default_forbidden_cell`]) opened as the forbidden cell; `describe` gets that
    /// cell's `(x, y)` and gives the description (the run's label).
    pub(crate) fn of(
        inst: instances::Instance,
        plan: instances::Plan,
        k: usize,
        source: &'static str,
        describe: impl FnOnce(u32, u32) -> String,
    ) -> Result<BuiltIn> {
        let cell = default_forbidden_cell(&inst.grid)
            .with_context(|| format!("{source}: no obstacle next to a free cell"))?;
        let (x, y) = inst.grid.xy(cell);
        let bad = hola_core::validate::validate_plan(&inst, &plan);
        if !bad.is_empty() {
            bail!(
                "internal error: {}",
                hola_core::validate::validation_error(source, &bad)
            );
        }
        Ok(BuiltIn {
            instance: inst,
            plan,
            schedule: ScheduleSpec::PK { p: 1, k },
            forbidden: ForbiddenZone {
                x: x as i64,
                y: y as i64,
                from: None,
                until: None,
            },
            description: describe(x, y),
            source,
        })
    }
}

/// The built-in default scenario of `verify`, `announce` and `render`: the built-in 32x32
/// warehouse instance with its plan, `(1,5)` announcements, and the first obstacle next to
/// a free cell opened as the forbidden cell.
pub(crate) fn default_builtin() -> Result<BuiltIn> {
    let (inst, plan) = planner::generate::default_instance_with_plan();
    BuiltIn::of(inst, plan, 5, "<built-in default>", |x, y| {
        format!(
            "built-in default: 32x32 warehouse, 20 robots (seed {}), forbidden cell ({x},{y})",
            planner::generate::DEFAULT_SEED
        )
    })
}

/// The entries of a scenario built on the command line or in code, besides its instance
/// and plan: `schedule`, `forbidden`, the description, and the defaults of a scenario file
/// for the rest (von Neumann sensor, `H = T`, co-observation detection, every robot an
/// attacker).
fn entries(
    description: Option<String>,
    schedule: ScheduleSpec,
    forbidden: Vec<ForbiddenZone>,
) -> ScenarioDoc {
    ScenarioDoc {
        description,
        seed: None,
        instance: None,
        instance_file: None,
        plan: None,
        plan_file: None,
        schedule: ScheduleDoc::Spec(schedule),
        forbidden,
        sensor: SensorModel::VonNeumann,
        horizon: None,
        detection: Detection::CoObservation,
        attackers: None,
    }
}

impl ScenarioArgs {
    /// Resolves the scenario (see the module docs) and a label of its source; without an
    /// input file, the built-in default ([`default_builtin`]).
    pub fn load(&self) -> Result<(Scenario, String)> {
        self.load_or(default_builtin)
    }

    /// [`ScenarioArgs::load`] with another built-in scenario for runs without an input file
    /// (the flags override its entries as they override a file's).
    pub fn load_or(&self, builtin: impl FnOnce() -> Result<BuiltIn>) -> Result<(Scenario, String)> {
        let zones = &self.forbidden;
        let cwd = std::env::current_dir().context("cannot read the current folder")?;
        // A file's instance and plan are loaded by `Scenario::from_doc`; those given on the
        // command line or built in are loaded (and validated) here, once, as `parts`.
        let mut parts: Option<(instances::Instance, instances::Plan)> = None;
        let (mut doc, file, base, label) = if let Some(path) = &self.scenario {
            let text = hola_core::input::read_regular_text(path)
                .with_context(|| format!("{}: cannot read", path.display()))?;
            let file = path.display().to_string();
            let doc = Scenario::parse_doc(&text, &file)?;
            let base = path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| cwd.clone());
            (doc, file.clone(), base, file)
        } else if let Some(ip) = &self.instance {
            let inst = formats::lmrp::load_instance(ip)?;
            let (plan, planned) = match &self.plan {
                // Validated here: an invalid plan is bad input (exit 2).
                Some(pp) => (super::load_plan(pp, &inst)?, String::new()),
                None => {
                    let cfg = planner::prioritized::PlannerConfig::default();
                    let p = planner::prioritized::plan(&inst, &cfg).map_err(|e| {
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
                    (p, " + built-in planner".to_string())
                }
            };
            let doc = entries(None, ScheduleSpec::PK { p: 1, k: 5 }, Vec::new());
            parts = Some((inst, plan));
            let label = match &self.plan {
                Some(pp) => format!("{} + {}", ip.display(), pp.display()),
                None => format!("{}{planned}", ip.display()),
            };
            (doc, "<command line>".to_string(), cwd.clone(), label)
        } else {
            let b = builtin()?;
            let label = b.description.clone();
            let doc = entries(Some(b.description), b.schedule, vec![b.forbidden]);
            parts = Some((b.instance, b.plan));
            (doc, b.source.to_string(), cwd.clone(), label)
        };
        if let Some(s) = &self.schedule {
            doc.schedule = ScheduleDoc::Spec(s.clone());
        }
        if !zones.is_empty() {
            doc.forbidden = zones.clone();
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
        let sc = match parts {
            Some((instance, plan)) => Scenario::assemble(instance, plan, &doc, &file, &base)?,
            None => Scenario::from_doc(&doc, &file, &base)?,
        };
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

/// Which `(a, s)` a command decides: attackers and decision times (`verify`, `exact`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Selection {
    /// Attackers by robot name or index, comma separated [default: the scenario's, or all].
    #[arg(long, value_delimiter = ',')]
    pub attackers: Vec<String>,
    /// Decision times: `S` or `S..E` (E exclusive) [default: all, 0..min(T, H)].
    #[arg(long)]
    pub times: Option<String>,
}

impl Selection {
    /// The attackers selected in `sc` ([`resolve_attackers`]).
    pub fn attackers(&self, sc: &Scenario) -> Result<Vec<usize>> {
        resolve_attackers(sc, &self.attackers)
    }

    /// The decision times selected among `all` ([`parse_times`]).
    pub fn times(&self, all: std::ops::Range<usize>) -> Result<Vec<usize>> {
        parse_times(self.times.as_deref(), all)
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
            (a, a.saturating_add(1))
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

/// `--threads`, the worker threads of an analysis command.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct Threads {
    /// Worker threads [default: all cores].
    #[arg(long, value_parser = super::count_arg::<{ super::MAX_THREADS }, usize>)]
    pub threads: Option<usize>,
}

impl Threads {
    /// A thread pool of these workers ([`pool`]).
    pub(crate) fn pool(&self) -> Result<rayon::ThreadPool> {
        pool(self.threads)
    }

    /// How many workers: `--threads` (at least 1), else every core.
    pub(crate) fn count(&self) -> usize {
        match self.threads {
            Some(n) => n.max(1),
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_parse_single_and_ranges() {
        assert_eq!(parse_times(Some("2"), 0..5).unwrap(), vec![2]);
        assert_eq!(parse_times(Some("1..3"), 0..5).unwrap(), vec![1, 2]);
        assert_eq!(parse_times(None, 0..3).unwrap(), vec![0, 1, 2]);
        assert!(parse_times(Some("4..9"), 0..5).is_err());
        assert!(parse_times(Some("3..3"), 0..5).is_err());
    }
}
