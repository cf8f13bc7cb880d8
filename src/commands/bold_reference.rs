//! `hola bold --policy reference`: the paper's public code's bold attacker, replayed by
//! [`simulation::reference_bold`] with the switches that `--off` leaves on
//! (`docs/bold-attacker.md`).
//!
//! Without `--replay`: the same scenarios as `hola bold` (first robots × first obstacles in
//! file order) and a summary with the public code's counts. With `--replay OUT.yaml` (an
//! output file of the public code on the same instance, schedule and detection mode): each
//! of its attempts replayed, one JSON line per attempt with both outcomes, then one line of
//! totals; exit 1 when fewer than 98% of the attempts agree on `dangerous` and `detected` up
//! to obstacle order: the public code removes obstacles from its graph in a `HashSet`'s order,
//! different in every process, and that order can change an attempt's outcome; an attempt on
//! which the replay (cell order) differs is replayed under `--order-seeds` shuffled orders,
//! and it agrees up to order when one of them gives the public outcome. The strict agreement
//! (cell order only) is printed too.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use instances::Cell;
use instances::ScheduleSpec;
use rayon::prelude::*;
use serde::Serialize;
use simulation::reference_bold::output::PublicRun;
use simulation::reference_bold::{
    attempts_of, replay_attempt, Announcements, ObstacleOrder, ReferenceOutcome, ReferenceSetup,
    ReferenceSimulator, ReplayTotals, ReplayedAttempt, RunCounts, Switches,
};

use super::bold::Args;

/// The agreement below which `--replay` exits with 1.
pub const AGREEMENT_REQUIRED: f64 = 0.98;

/// The last line of `--replay`.
#[derive(Serialize)]
struct TotalsLine<'a> {
    totals: ReplayTotals,
    /// Agreement under the default (cell) obstacle order.
    strict_agreement: f64,
    /// Agreement up to obstacle order: what the exit code is based on.
    agreement: f64,
    order_seeds: u64,
    required: f64,
    policy: &'a str,
    replayed: String,
}

/// One scenario as written by `--json`.
#[derive(Serialize)]
struct ScenarioRecord<'a> {
    attacker_name: &'a str,
    forbidden_xy: [u32; 2],
    #[serde(flatten)]
    outcome: &'a ReferenceOutcome,
}

/// The whole run as written by `--json`.
#[derive(Serialize)]
struct Doc<'a> {
    instance: &'a str,
    policy: String,
    robots: usize,
    makespan: usize,
    horizon: usize,
    schedule: &'a str,
    sensor: String,
    detection: String,
    summary: Summary,
    scenarios: Vec<ScenarioRecord<'a>>,
}

/// The public code's counts and rates over one run.
#[derive(Serialize)]
struct Summary {
    #[serde(flatten)]
    counts: RunCounts,
    detected: usize,
    success_rate: f64,
    miss_rate: Option<f64>,
}

/// Runs `hola bold --policy reference`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let switches = Switches::reference().without(&args.off);
    let folder = &args.folder;
    if !folder.join("maps").is_dir() || !folder.join("plans").is_dir() {
        bail!(
            "{}: not a benchmark folder (needs maps/ and plans/)",
            folder.display()
        );
    }
    let name = super::bold::resolve_instance(folder, &args.instance)?;
    let map = folder.join("maps").join(format!("{name}.yaml"));
    let inst = formats::lmrp::load_instance(&map)?;
    let plan = super::load_plan(&folder.join("plans").join(format!("{name}.yaml")), &inst)?;
    let g = &inst.grid;
    let t = plan.makespan();
    let horizon = t + args.extra_horizon;
    if matches!(args.schedule, ScheduleSpec::Custom(_)) {
        bail!(
            "--policy reference takes (p,k), kahead:K, kgrouped:K or robust, not a custom schedule"
        );
    }
    let ann = Announcements::of_spec(&args.schedule, &plan, horizon, switches)
        .context("announcements")?;
    let setup = ReferenceSetup {
        grid: g,
        plan: &plan,
        announcements: &ann,
        sensor: args.sensor,
        detection: args.detection,
        horizon,
        switches,
        obstacle_order: ObstacleOrder::Cells,
    };
    let sim = ReferenceSimulator::new(setup).with_context(|| format!("{name}: cannot replay"))?;
    if let Some(file) = &args.replay {
        return replay(&sim, &inst, file, switches, args.order_seeds);
    }
    let cells = super::bold::forbidden_cells(&map, g, args.forbidden)?;
    let attackers = args.attackers.min(plan.num_robots());
    let jobs: Vec<(usize, Cell)> = cells
        .iter()
        .flat_map(|&c| (0..attackers).map(move |a| (a, c)))
        .collect();
    let outcomes: Vec<ReferenceOutcome> = jobs
        .par_iter()
        .map(|&(a, c)| sim.run(a, c))
        .collect::<Result<_, _>>()?;
    let counts = RunCounts::of(&outcomes);
    let summary = Summary {
        counts,
        detected: outcomes.iter().filter(|o| o.detected).count(),
        success_rate: counts.dangerous as f64 / counts.attempts.max(1) as f64,
        miss_rate: (counts.dangerous > 0)
            .then(|| counts.dangerous_undetected as f64 / counts.dangerous as f64),
    };
    let agent = |o: &ReferenceOutcome| inst.agents[o.attacker].name.as_str();
    if args.json {
        let doc = Doc {
            instance: &name,
            policy: switches.label(),
            robots: plan.num_robots(),
            makespan: t,
            horizon,
            schedule: &ann.label,
            sensor: args.sensor.to_string(),
            detection: args.detection.to_string(),
            summary,
            scenarios: outcomes
                .iter()
                .map(|o| ScenarioRecord {
                    attacker_name: agent(o),
                    forbidden_xy: super::scenario_args::xy(g, o.forbidden),
                    outcome: o,
                })
                .collect(),
        };
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(ExitCode::SUCCESS);
    }
    if args.scenarios {
        for o in &outcomes {
            let (x, y) = g.xy(o.forbidden);
            println!(
                "{:<10} forbidden ({x},{y}) dangerous {:<5} detected {:<5} ended {:?} at t={}",
                agent(o),
                o.dangerous,
                o.detected,
                o.ending,
                o.ended_at
            );
        }
    }
    println!(
        "{name}: {} robots, T = {t}, H = {horizon}; schedule {}, sensor {}, detection {}; policy {}",
        plan.num_robots(),
        ann.label,
        args.sensor,
        args.detection,
        switches.label()
    );
    println!(
        "{:>5} / {:>5} dangerous and undetected; dangerous {}, detected {}; miss rate {}",
        counts.dangerous_undetected,
        counts.attempts,
        counts.dangerous,
        summary.detected,
        summary
            .miss_rate
            .map_or("-".to_string(), |m| format!("{m:.2}"))
    );
    Ok(ExitCode::SUCCESS)
}

/// `--replay FILE`: every attempt of the public code's output file, replayed.
fn replay(
    sim: &ReferenceSimulator<'_>,
    inst: &instances::Instance,
    file: &Path,
    switches: Switches,
    order_seeds: u64,
) -> Result<ExitCode> {
    let origin = file.display().to_string();
    let text = std::fs::read_to_string(file).with_context(|| format!("{origin}: cannot read"))?;
    let public = PublicRun::parse(&text, &origin)?;
    let jobs = attempts_of(&public, inst).with_context(|| origin.clone())?;
    let rows: Vec<ReplayedAttempt> = jobs
        .par_iter()
        .enumerate()
        .map(|(k, &job)| replay_attempt(sim, k, &public.attempts[k], job, order_seeds))
        .collect::<Result<_, _>>()?;
    for row in &rows {
        println!("{}", serde_json::to_string(row)?);
    }
    let totals = ReplayTotals::of(&rows);
    let agreement = totals.agreement_up_to_order();
    println!(
        "{}",
        serde_json::to_string(&TotalsLine {
            totals,
            strict_agreement: totals.agreement(),
            agreement,
            order_seeds,
            required: AGREEMENT_REQUIRED,
            policy: &switches.label(),
            replayed: origin.clone(),
        })?
    );
    eprintln!(
        "{origin}: {}/{} attempts agree on dangerous and detected, {}/{} up to obstacle order ({:.1}%; dangerous {}/{}, detected {}/{}); dangerous and undetected: public {}, replay {}",
        totals.agreeing,
        totals.attempts,
        totals.agreeing_up_to_order,
        totals.attempts,
        100.0 * agreement,
        totals.agreeing_dangerous,
        totals.attempts,
        totals.agreeing_detected,
        totals.attempts,
        totals.public_dangerous_undetected,
        totals.replay_dangerous_undetected
    );
    if agreement < AGREEMENT_REQUIRED {
        eprintln!(
            "hola: agreement {:.1}% is below the required {:.0}%",
            100.0 * agreement,
            100.0 * AGREEMENT_REQUIRED
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
