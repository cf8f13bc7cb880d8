//! The scaling table of `exact` (issue 4): time, refinement rounds and SAT calls per
//! `(a, s)` over grids, robot counts and horizons. Prints a Markdown table.
//!
//! ```text
//! cargo run --release -p exact --example scaling            # the full table
//! cargo run --release -p exact --example scaling -- quick   # a smaller table
//! ```
//!
//! Three tables: co-observation with `(1,2)` and `(1,5)` announcements, and
//! localization-only with `(1,2)`. Every row: von Neumann sensing, the first obstacle
//! (cell order) next to a free cell opened as the only forbidden cell, every robot an attacker, every decision time `s < min(T, H)`. 4x4 and
//! 6x6 instances are generated (`planner::generate::random_instance_with_plan`, seeds
//! 1..=3); 8x8 instances are libMultiRobotPlanning's `8x8_obst12` (`ex0..ex2` for each
//! robot count) from `../shared/benchmark-8x8` (or `$HOLA_BENCHMARK_8X8`), planned with the
//! built-in planner. Budgets: 30 s per SAT call, 60 s per `(a, s)`.

use exact::{decide_with_stats, Budget, Problem};
use instances::Detection;
use instances::Instance;
use instances::Plan;
use instances::Verdict;
use std::time::Duration;

fn problem(
    inst: &Instance,
    plan: &Plan,
    horizon: usize,
    mode: Detection,
    k: usize,
) -> Option<Problem> {
    let cell = exact::problem::obstacle_next_to_free(&inst.grid)?;
    Problem::one_forbidden_cell(&inst.grid, plan, cell, k, horizon, mode).ok()
}

fn generated(side: u32, obstacles: usize, robots: usize, seeds: u64) -> Vec<(Instance, Plan)> {
    (1..=seeds)
        .filter_map(|seed| {
            planner::generate::random_instance_with_plan(side, side, obstacles, robots, seed).ok()
        })
        .collect()
}

fn benchmark_8x8(robots: usize, count: usize) -> Option<Vec<(Instance, Plan)>> {
    let dir = std::env::var("HOLA_BENCHMARK_8X8").unwrap_or_else(|_| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/benchmark-8x8").to_string()
    });
    let dir = std::path::Path::new(&dir);
    if !dir.is_dir() {
        return None;
    }
    let mut out = Vec::new();
    for ex in 0..count {
        let path = dir.join(format!("map_8by8_obst12_agents{robots}_ex{ex}.yaml"));
        let inst = formats::lmrp::load_instance(&path).ok()?;
        let plan =
            planner::prioritized::plan(&inst, &planner::prioritized::PlannerConfig::default())
                .ok()?;
        out.push((inst, plan));
    }
    Some(out)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if v.is_empty() {
        0.0
    } else {
        v[v.len() / 2]
    }
}

fn row(
    label: &str,
    robots: usize,
    horizon: usize,
    set: &[(Instance, Plan)],
    mode: Detection,
    k: usize,
) {
    let budget = Budget {
        query_time: Some(Duration::from_secs(30)),
        total_time: Some(Duration::from_secs(60)),
        ..Budget::default()
    };
    let (mut ms, mut rounds, mut sats, mut vars, mut clauses) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut attack, mut secure, mut unknown, mut insts) = (0, 0, 0, 0);
    let mut makespans = Vec::new();
    for (inst, plan) in set {
        let Some(p) = problem(inst, plan, horizon, mode, k) else {
            continue;
        };
        insts += 1;
        makespans.push(plan.makespan() as f64);
        for s in 0..plan.makespan().min(horizon) {
            for a in 0..robots {
                let (out, sat) = decide_with_stats(&p, a, s, &budget).expect("valid query");
                match out.verdict() {
                    Verdict::Attack => attack += 1,
                    Verdict::Secure => secure += 1,
                    Verdict::Unknown => unknown += 1,
                }
                ms.push(out.effort.engine_ns as f64 / 1e6);
                rounds.push(out.effort.rounds as f64);
                sats.push(out.effort.sat_calls as f64);
                vars.push(sat.vars as f64);
                clauses.push(sat.clauses as f64);
            }
        }
    }
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    let n = ms.len();
    println!(
        "| {label} | {robots} | {horizon} | {insts} | {:.0} | {n} | {attack}/{secure}/{unknown} | {:.1} | {:.1} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
        median(&mut makespans),
        median(&mut ms.clone()),
        max(&ms),
        median(&mut rounds.clone()),
        max(&rounds),
        median(&mut sats.clone()),
        max(&sats),
        median(&mut vars),
        median(&mut clauses),
    );
}

fn table(quick: bool, mode: Detection, k: usize) {
    println!();
    println!("Detection {mode}, schedule (1,{k}):");
    println!();
    println!("| grid | robots | H | instances | median T | (a, s) | attack/secure/unknown | median ms | max ms | median rounds | max rounds | median SAT calls | max SAT calls | median vars | median clauses |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let seeds = if quick { 1 } else { 3 };
    for &(robots, horizons) in &[
        (2usize, &[6usize, 10][..]),
        (3, &[6, 10][..]),
        (4, &[6, 10][..]),
    ] {
        let set = generated(4, 2, robots, seeds);
        for &h in horizons {
            row("4x4 (generated)", robots, h, &set, mode, k);
        }
    }
    for &(robots, horizons) in &[
        (2usize, &[8usize, 12][..]),
        (4, &[8, 12][..]),
        (6, &[12][..]),
    ] {
        let set = generated(6, 4, robots, seeds);
        for &h in horizons {
            row("6x6 (generated)", robots, h, &set, mode, k);
        }
    }
    let robots_8: &[usize] = if quick { &[2, 6] } else { &[2, 4, 6, 8] };
    for &robots in robots_8 {
        let Some(set) = benchmark_8x8(robots, seeds as usize) else {
            eprintln!("skipped 8x8: ../shared/benchmark-8x8 not found (set HOLA_BENCHMARK_8X8)");
            break;
        };
        let hs: &[usize] = if quick { &[16] } else { &[12, 16, 20] };
        for &h in hs {
            row("8x8 obst12 (benchmark)", robots, h, &set, mode, k);
        }
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    table(quick, Detection::CoObservation, 2);
    table(quick, Detection::CoObservation, 5);
    table(quick, Detection::LocalizationOnly, 2);
}
