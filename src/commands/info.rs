//! `hola info`: statistics of an instance and plan (SEMANTICS §2, §4, §7).

use crate::output::out;
use std::process::ExitCode;

use anyhow::Result;
use instances::SensorModel;
use serde::Serialize;
use simulation::coobs::co_observations;

/// Output formats of `hola info`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Human-readable text.
    Text,
    /// One JSON object.
    Json,
}

/// Arguments of `hola info`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  hola info\n  hola info map.yaml plan.yaml --sensor moore --format json\n  \
                        hola info map.yaml   (plans it with the built-in planner)"
)]
pub struct Args {
    #[command(flatten)]
    input: super::InstanceArgs,
    /// Sensor model for co-observations.
    #[arg(long, default_value = "von-neumann")]
    sensor: SensorModel,
    /// Horizon `H` of the co-observation statistics (default: the makespan).
    #[arg(long)]
    horizon: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Memory limit of the statistics (e.g. 512M, 2G); a horizon that would need more is
    /// refused up front. Default: a quarter of the machine's memory, at most 4 GiB.
    #[arg(long, value_name = "SIZE")]
    max_memory: Option<hola_core::limits::MemoryLimit>,
}

#[derive(Serialize)]
struct RobotInfo {
    name: String,
    start: (u32, u32),
    goal: (u32, u32),
    cost: usize,
    max_inter_observation: usize,
    observed_fraction: f64,
}

#[derive(Serialize)]
struct Info {
    source: String,
    width: u32,
    height: u32,
    obstacles: usize,
    free_cells: usize,
    robots: usize,
    makespan: usize,
    sum_of_costs: usize,
    horizon: usize,
    co_observation: simulation::coobs::CoObsStats,
    per_robot: Vec<RobotInfo>,
}

/// Prints the statistics.
pub fn run(args: Args) -> Result<ExitCode> {
    let (inst, plan, source) = args.input.load_or_default()?;
    let g = &inst.grid;
    let horizon = args.horizon.unwrap_or_else(|| plan.makespan());
    hola_core::limits::check_horizon(
        "co-observation statistics",
        inst.agents.len(),
        g.num_cells(),
        horizon,
        args.max_memory.unwrap_or_default(),
    )?;
    let co = co_observations(g, &plan, args.sensor, horizon);
    let per_robot = inst
        .agents
        .iter()
        .enumerate()
        .map(|(i, a)| RobotInfo {
            name: a.name.clone(),
            start: g.xy(a.start),
            goal: g.xy(a.goal),
            cost: instances::Plan::arrival(&plan.paths[i]),
            max_inter_observation: co.max_gap(i),
            observed_fraction: co.observed_fraction(i),
        })
        .collect();
    let info = Info {
        source,
        width: g.width(),
        height: g.height(),
        obstacles: g.blocked().count(),
        free_cells: g.free().count(),
        robots: inst.agents.len(),
        makespan: plan.makespan(),
        sum_of_costs: plan.sum_of_costs(),
        horizon,
        co_observation: co.stats(),
        per_robot,
    };
    match args.format {
        Format::Json => out!("{}", serde_json::to_string_pretty(&info)?)?,
        Format::Text => print_text(&info)?,
    }
    Ok(ExitCode::SUCCESS)
}

fn print_text(i: &Info) -> Result<()> {
    out!("{}", i.source)?;
    out!(
        "map {}x{}: {} obstacles, {} free cells",
        i.width,
        i.height,
        i.obstacles,
        i.free_cells
    )?;
    out!(
        "{} robots, makespan {}, sum of costs {}",
        i.robots,
        i.makespan,
        i.sum_of_costs
    )?;
    let c = &i.co_observation;
    out!(
        "co-observation ({} sensor, t = 0..={}): observed {:.1}% of steps on average (min {:.1}%), {:.2} observers per robot and step",
        c.sensor,
        c.horizon,
        100.0 * c.observed_fraction_mean,
        100.0 * c.observed_fraction_min,
        c.observers_mean
    )?;
    out!(
        "maximum inter-observation time: mean {:.2}, max {} steps",
        c.max_gap_mean,
        c.max_gap_max
    )?;
    out!()?;
    out!(
        "{:<12} {:>9} {:>9} {:>5} {:>10} {:>9}",
        "robot",
        "start",
        "goal",
        "cost",
        "max-unobs",
        "observed"
    )?;
    for r in &i.per_robot {
        out!(
            "{:<12} {:>9} {:>9} {:>5} {:>10} {:>8.1}%",
            r.name,
            format!("({},{})", r.start.0, r.start.1),
            format!("({},{})", r.goal.0, r.goal.1),
            r.cost,
            r.max_inter_observation,
            100.0 * r.observed_fraction
        )?;
    }
    Ok(())
}
