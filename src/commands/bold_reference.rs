//! `hola bold --policy reference`: the paper's public code's bold attacker, replayed by
//! [`simulation::reference_bold`] with the switches that `--off` leaves on
//! (`docs/bold-attacker.md`).
//!
//! Without `--replay`: the same scenarios as `hola bold` (first robots × first obstacles in
//! file order) and a summary with the public code's counts. With `--replay OUT.yaml` (an
//! output file of the public code on the same instance, schedule and detection mode): each
//! of its attempts replayed, one JSON line per attempt with both outcomes, then one line of
//! totals; exit 1 when fewer than 98% of the attempts agree on `dangerous` and `detected`.
//! The public code removes obstacles from its graph in a `HashSet`'s order, different in
//! every process, and that order can change an attempt's outcome. `--order fit` (the
//! default) searches one removal order for the whole file
//! ([`simulation::reference_bold::order::fit_order`], deterministic) and reports the
//! agreement under it as *fitted*, with the order's reversed pairs and the agreement in cell
//! order beside it; `--order cells` replays in cell order only.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use instances::Cell;
use instances::ScheduleSpec;
use rayon::prelude::*;
use serde::Serialize;
use simulation::reference_bold::output::PublicRun;
use simulation::reference_bold::{
    attempts_of, order::fit_order, replay_attempt, Announcements, ObstacleOrder, ReferenceOutcome,
    ReferenceSetup, ReferenceSimulator, ReplayTotals, ReplayedAttempt, RunCounts, Switches,
};

use super::bold::{Args, ReplayOrder};

/// The agreement below which `--replay` exits with 1.
pub const AGREEMENT_REQUIRED: f64 = 0.98;

/// The last line of `--replay`.
#[derive(Serialize)]
struct TotalsLine<'a> {
    totals: ReplayTotals,
    /// `cells`, or `fitted`: one order searched for this file (see the module docs).
    order: &'static str,
    /// With a fitted order: the interacting obstacle pairs `[[x, y], [x, y]]` it removes in
    /// reverse cell order (second first); every other pair is in cell order.
    reversed_pairs: Vec<[[u32; 2]; 2]>,
    /// With a fitted order: attempts replayed by the search.
    search_evaluations: usize,
    /// Agreement with obstacles removed in cell order.
    cell_order_agreement: f64,
    /// Agreement under the order used (fitted or cells): what the exit code is based on.
    agreement: f64,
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
        return replay(&sim, &inst, file, switches, args.order);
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
    order: ReplayOrder,
) -> Result<ExitCode> {
    let origin = file.display().to_string();
    let text = std::fs::read_to_string(file).with_context(|| format!("{origin}: cannot read"))?;
    let public = PublicRun::parse(&text, &origin)?;
    let jobs = attempts_of(&public, inst).with_context(|| origin.clone())?;
    let g = &inst.grid;
    let (rows, order_name, reversed_pairs, search_evaluations) = match order {
        ReplayOrder::Cells => {
            let rows: Vec<ReplayedAttempt> = jobs
                .par_iter()
                .enumerate()
                .map(|(k, &job)| replay_attempt(sim, k, &public.attempts[k], job))
                .collect::<Result<_, _>>()?;
            (rows, "cells", Vec::new(), 0)
        }
        ReplayOrder::Fit => {
            let fit = fit_order(sim, &jobs, &public.attempts, 4)?;
            let pairs = fit
                .order
                .reversed
                .iter()
                .map(|&(a, b)| {
                    [
                        super::scenario_args::xy(g, a),
                        super::scenario_args::xy(g, b),
                    ]
                })
                .collect();
            (fit.rows, "fitted", pairs, fit.evaluations)
        }
    };
    for row in &rows {
        println!("{}", serde_json::to_string(row)?);
    }
    let totals = ReplayTotals::of(&rows);
    let agreement = totals.agreement();
    println!(
        "{}",
        serde_json::to_string(&TotalsLine {
            totals,
            order: order_name,
            reversed_pairs,
            search_evaluations,
            cell_order_agreement: totals.agreement_cell_order(),
            agreement,
            required: AGREEMENT_REQUIRED,
            policy: &switches.label(),
            replayed: origin.clone(),
        })?
    );
    eprintln!(
        "{origin}: {}/{} attempts agree on dangerous and detected under the {order_name} obstacle order ({:.1}%; dangerous {}/{}, detected {}/{}), {}/{} in cell order; dangerous and undetected: public {}, replay {}",
        totals.agreeing,
        totals.attempts,
        100.0 * agreement,
        totals.agreeing_dangerous,
        totals.attempts,
        totals.agreeing_detected,
        totals.attempts,
        totals.agreeing_cell_order,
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
