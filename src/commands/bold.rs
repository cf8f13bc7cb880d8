//! `hola bold`: the paper's bold-attacker scenarios (§4.1; SEMANTICS §7) on one benchmark
//! instance: the first `--attackers` robots × the first `--forbidden` obstacles in file order
//! (the single forbidden cell, opened to the attacker), simulated by
//! [`simulation::bold`] through the CE's [`simulation::monitor::Monitor`]. The policy is
//! written down in `docs/bold-attacker.md`.
//!
//! Prints a summary (bold attack success, detection miss, mean detection time), per-scenario
//! lines with `--scenarios`, or everything as one JSON document with `--json`.

use crate::output::out;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::ProblemView;
use instances::Schedule;
use instances::ScheduleSpec;
use instances::SensorModel;
use serde::Serialize;
use simulation::bold::{summarize, BoldOutcome, BoldSimulator, BoldSummary};
use simulation::reference_bold::{BoldPolicy, Switch};

/// Arguments of `hola bold`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  \
    hola bold ../shared/benchmark --instance agents10_ex17 --schedule '(1,1)'\n  \
    hola bold ../shared/benchmark --instance agents10_ex17 --schedule '(1,1)' --detection localization --scenarios\n  \
    hola bold ../shared/benchmark --instance map_32by32_obst204_agents50_ex25 --schedule kgrouped:5 --sensor moore --json")]
pub struct Args {
    /// Benchmark folder with `maps/` and `plans/` (and optionally `instances.txt`).
    pub folder: PathBuf,
    /// The instance: its full name (`maps/NAME.yaml`) or a unique suffix after `_`, e.g.
    /// `agents10_ex17`.
    #[arg(long)]
    pub instance: String,
    /// Announcement schedule: (p,k), kahead:K, kgrouped:K or robust.
    #[arg(long, default_value = "(1,1)")]
    pub schedule: ScheduleSpec,
    /// Sensor model: von-neumann, moore, manhattan:R, chebyshev:R.
    #[arg(long, default_value = "von-neumann")]
    pub sensor: SensorModel,
    /// The CE's detection: co-observation (coobs) or localization-only (localization). The
    /// attacker knows it.
    #[arg(long, default_value = "co-observation")]
    pub detection: Detection,
    /// Attackers: the first N robots.
    #[arg(long, default_value_t = 10)]
    pub attackers: usize,
    /// Forbidden cells: the first N obstacles in file order, one per scenario.
    #[arg(long, default_value_t = 10)]
    pub forbidden: usize,
    /// Horizon H beyond the makespan: H = T + this (SEMANTICS §5 default: 0).
    #[arg(long, default_value_t = 0, value_parser = super::horizon_arg)]
    pub extra_horizon: usize,
    /// Print one line per scenario before the summary.
    #[arg(long)]
    pub scenarios: bool,
    /// Print one JSON document (settings, summary, every scenario) instead of text.
    #[arg(long)]
    pub json: bool,
    /// The attacker: `hola` (hola's own, rational) or `reference` (the paper's public code's
    /// attacker, replayed; docs/bold-attacker.md).
    #[arg(long, default_value = "hola")]
    pub policy: BoldPolicy,
    /// With `--policy reference`: switches to turn off, comma-separated (edge-wrap,
    /// removal-bug, first-neighbour, enter-observed-forbidden, dodge-switched-off,
    /// collision-checks, round-trip-shortcut, robust-rule, aggregation).
    #[arg(long, value_delimiter = ',')]
    pub off: Vec<Switch>,
    /// With `--policy reference`: replay this output file of the public code (same instance,
    /// schedule and detection) attempt by attempt; JSON Lines; exit 1 below 98% agreement.
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// With `--replay`: the order in which the replay removes obstacles from its graph (the
    /// public code's is a `HashSet`'s, different in every run): `fit` searches one order for
    /// the whole file and reports it as fitted, with the cell-order agreement beside it;
    /// `cells` uses the grid's cell order.
    #[arg(long, value_enum, default_value = "fit")]
    pub order: ReplayOrder,
}

/// The obstacle order of `--replay` (`docs/bold-attacker.md`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayOrder {
    /// One order fitted to the whole file (`simulation::reference_bold::order::fit_order`).
    Fit,
    /// The grid's cell order.
    Cells,
}

/// One scenario as written by `--json`.
#[derive(Serialize)]
struct ScenarioRecord<'a> {
    attacker_name: &'a str,
    forbidden_xy: [u32; 2],
    first_reason: Option<String>,
    #[serde(flatten)]
    outcome: &'a BoldOutcome,
}

/// The whole run as written by `--json`.
#[derive(Serialize)]
struct Doc<'a> {
    instance: &'a str,
    robots: usize,
    makespan: usize,
    horizon: usize,
    schedule: String,
    sensor: String,
    detection: String,
    attackers: usize,
    forbidden_cells: usize,
    elapsed_ms: f64,
    summary: &'a BoldSummary,
    scenarios: Vec<ScenarioRecord<'a>>,
}

/// The instance called `query`: a name of the folder's list (or a `maps/` file), or the
/// unique listed name ending in `_query`.
pub(crate) fn resolve_instance(folder: &Path, query: &str) -> Result<String> {
    let names = super::stealthy::instance_names(folder)?;
    if names.iter().any(|n| n == query)
        || folder.join("maps").join(format!("{query}.yaml")).is_file()
    {
        return Ok(query.to_string());
    }
    let suffix = format!("_{query}");
    let hits: Vec<&String> = names.iter().filter(|n| n.ends_with(&suffix)).collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => bail!(
            "{}: no instance `{query}` (neither a name in the folder nor a suffix of one)",
            folder.display()
        ),
        many => bail!(
            "{}: instance `{query}` is ambiguous: {}",
            folder.display(),
            many.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn xy(grid: &instances::Grid, c: Cell) -> String {
    let (x, y) = grid.xy(c);
    format!("({x},{y})")
}

fn pct(a: usize, b: usize) -> String {
    if b == 0 {
        "-".into()
    } else {
        format!("{:.1}%", 100.0 * a as f64 / b as f64)
    }
}

/// Runs the scenarios with hola's own policy (`--policy reference` is
/// `bold_reference::run`; `main` dispatches on the policy).
pub fn run(args: Args) -> Result<ExitCode> {
    if !args.off.is_empty() || args.replay.is_some() {
        bail!("--off and --replay need --policy reference");
    }
    let folder = &args.folder;
    if !folder.join("maps").is_dir() || !folder.join("plans").is_dir() {
        bail!(
            "{}: not a benchmark folder (needs maps/ and plans/)",
            folder.display()
        );
    }
    let name = resolve_instance(folder, &args.instance)?;
    let map = folder.join("maps").join(format!("{name}.yaml"));
    let plan_path = folder.join("plans").join(format!("{name}.yaml"));
    let inst = formats::lmrp::load_instance(&map)?;
    let plan = super::load_plan(&plan_path, &inst)?;
    let g = &inst.grid;
    let cells = forbidden_cells(&map, g, args.forbidden)?;
    if cells.is_empty() {
        bail!(
            "{}: no obstacle to open as the forbidden cell",
            map.display()
        );
    }
    let attackers: Vec<usize> = (0..args.attackers.min(plan.num_robots())).collect();
    let t = plan.makespan();
    let horizon = t.max(1) + args.extra_horizon;
    let schedule =
        Schedule::from_spec(&args.schedule, &plan, horizon).map_err(|e| anyhow::anyhow!(e))?;
    let first = Forbidden::single(g, cells[0]);
    let view = ProblemView {
        grid: g,
        plan: &plan,
        schedule: &schedule,
        forbidden: &first,
        sensor: args.sensor,
        horizon,
        detection: args.detection,
    };
    let start = Instant::now();
    let sim = BoldSimulator::new(&view).with_context(|| format!("{name}: cannot simulate"))?;
    let mut outcomes = Vec::with_capacity(cells.len() * attackers.len());
    for &c in &cells {
        let f = Forbidden::single(g, c);
        for &a in &attackers {
            outcomes.push(
                sim.run(a, &f)
                    .with_context(|| format!("{name}: attacker {}", inst.agents[a].name))?,
            );
        }
    }
    let elapsed = start.elapsed().as_secs_f64() * 1e3;
    let summary = summarize(&outcomes);
    let agent = |o: &BoldOutcome| inst.agents[o.attacker].name.as_str();
    if args.json {
        let doc = Doc {
            instance: &name,
            robots: plan.num_robots(),
            makespan: t,
            horizon,
            schedule: schedule.label.clone(),
            sensor: args.sensor.to_string(),
            detection: args.detection.to_string(),
            attackers: attackers.len(),
            forbidden_cells: cells.len(),
            elapsed_ms: elapsed,
            summary: &summary,
            scenarios: outcomes
                .iter()
                .map(|o| {
                    let (x, y) = g.xy(o.forbidden);
                    ScenarioRecord {
                        attacker_name: agent(o),
                        forbidden_xy: [x, y],
                        first_reason: o.first_anomalies.first().map(|a| a.describe(g)),
                        outcome: o,
                    }
                })
                .collect(),
        };
        out!("{}", serde_json::to_string_pretty(&doc)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    if args.scenarios {
        for o in &outcomes {
            let reached = o
                .reached_at
                .map_or("not reached".to_string(), |r| format!("reached t={r}"));
            let detected = match (o.detected_at, o.first_anomalies.first()) {
                (Some(d), Some(an)) => format!(
                    "detected t={d} ({}, reported by {})",
                    an.rule(),
                    inst.agents[an.reporter].name
                ),
                _ => "undetected".to_string(),
            };
            out!(
                "{:<10} forbidden {:<8} {:<16} {:<56} max-gap {:>3}{}",
                agent(o),
                xy(g, o.forbidden),
                reached,
                detected,
                o.max_inter_observation,
                if o.missed() { "  MISS" } else { "" }
            )?;
        }
    }
    let s = &summary;
    out!(
        "{name}: {} robots, T = {t}, H = {horizon}; schedule {}, sensor {}, detection {}",
        plan.num_robots(),
        schedule.label,
        args.sensor,
        args.detection
    )?;
    out!(
        "{} scenarios ({} attackers x {} forbidden cells) in {elapsed:.1} ms ({:.3} ms each)",
        s.scenarios,
        attackers.len(),
        cells.len(),
        elapsed / s.scenarios.max(1) as f64
    )?;
    out!(
        "bold attack success: {}/{} ({})",
        s.reached,
        s.scenarios,
        pct(s.reached, s.scenarios)
    )?;
    out!(
        "detected: {}/{} scenarios; {} of the {} reached ones by the step they reached the cell",
        s.detected,
        s.scenarios,
        s.detected_by_reach,
        s.reached
    )?;
    out!(
        "bold detection miss: {}/{} reached ({}); dangerous and undetected: {}/{}",
        s.missed,
        s.reached,
        pct(s.missed, s.reached),
        s.missed,
        s.scenarios
    )?;
    match (s.mean_detection_step, s.mean_detection_delay) {
        (Some(step), Some(delay)) => {
            out!("mean detection time: step {step:.1} ({delay:.1} steps after the deviation began)")
        }
        _ => out!("mean detection time: - (no detection)"),
    }?;
    out!(
        "mean max inter-observation time of the attackers: {:.1}",
        s.mean_max_inter_observation
    )?;
    Ok(ExitCode::SUCCESS)
}

/// The first `n` obstacles of the map file `map`, in file order (SEMANTICS §7: the paper's
/// forbidden cells), as cells of `g`.
pub(crate) fn forbidden_cells(map: &Path, g: &Grid, n: usize) -> Result<Vec<Cell>> {
    super::stealthy::obstacles_in_file_order(map, n)?
        .iter()
        .map(|&[x, y]| {
            g.cell(x as i64, y as i64)
                .with_context(|| format!("{}: obstacle ({x},{y}) outside the grid", map.display()))
        })
        .collect()
}
