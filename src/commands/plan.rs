//! `hola plan`: plans an instance file with the built-in planner and writes the plan.
//!
//! The planner is [`planner::prioritized::plan`]: prioritized space-time A* first, then many
//! more priority orders, then the complete LaCAM search. Every plan written is validated
//! (SEMANTICS §2) before it is written.

use crate::output::outp;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use formats::{lmrp, plaintext};
use planner::prioritized::{plan, PlannerConfig};

/// Arguments of `hola plan`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  hola plan map_8by8_obst12_agents20_ex0.yaml -o plan.yaml\n  \
                        hola validate map_8by8_obst12_agents20_ex0.yaml plan.yaml"
)]
pub struct Args {
    /// Instance file: libMultiRobotPlanning `.yaml`, or a MovingAI `.map` (then `--scen`).
    instance: PathBuf,
    /// Output plan file: `.txt` writes the plain-text format, anything else
    /// libMultiRobotPlanning YAML. Without it the plan is printed (YAML).
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// MovingAI `.scen` file with the robots (with a `.map` instance).
    #[arg(long)]
    scen: Option<PathBuf>,
    /// Number of robots to take from the `.scen` file (the first N).
    #[arg(long)]
    agents: Option<usize>,
    /// Seed of the planner's random choices (priority orders, tie-breaking).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Priority orders of the first round (a second, larger round and LaCAM follow).
    #[arg(long, default_value_t = 100, value_parser = super::count_arg::<{ super::MAX_RESTARTS }, usize>)]
    restarts: usize,
    /// Memory limit of the planner (e.g. 512M, 2G); an instance that would need more
    /// (estimated from its size and robot count) is refused up front.
    #[arg(long, value_name = "SIZE")]
    max_memory: Option<hola_core::limits::MemoryLimit>,
}

/// Plans, validates and writes. Exit 0 with a plan; 1 when no plan was found (the instance
/// was understood); 2 when the instance cannot be read.
pub fn run(args: Args) -> Result<ExitCode> {
    let inst = super::load_instance(&args.instance, args.scen.as_deref(), args.agents)?;
    super::check_planner_budget(
        &args.instance.display().to_string(),
        inst.grid.width(),
        inst.grid.height(),
        inst.agents.len(),
        args.max_memory,
    )?;
    let cfg = PlannerConfig {
        seed: args.seed,
        max_restarts: args.restarts,
        ..PlannerConfig::default()
    };
    let started = Instant::now();
    let p = plan(&inst, &cfg)
        .map_err(|e| super::Finding::new(format!("{}: {e}", args.instance.display())))?;
    let secs = started.elapsed().as_secs_f64();
    let v = hola_core::validate::validate_plan(&inst, &p);
    anyhow::ensure!(
        v.is_empty(),
        "internal error: the planner's plan is invalid: {v:?}"
    );
    let text = match &args.out {
        Some(o) if o.extension().is_some_and(|e| e == "txt") => plaintext::write_plan(&inst, &p),
        _ => lmrp::write_plan(&inst, &p),
    };
    match &args.out {
        Some(o) => {
            super::write_file(o, &text).with_context(|| "writing the plan")?;
            eprintln!(
                "planned {}: {} robots, makespan {}, sum of costs {}, {:.3} s -> {}",
                args.instance.display(),
                inst.agents.len(),
                p.makespan(),
                p.sum_of_costs(),
                secs,
                o.display()
            );
        }
        None => outp!("{text}")?,
    }
    Ok(ExitCode::SUCCESS)
}
