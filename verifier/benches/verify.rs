//! Benchmarks of the verifier (the three performance targets).
//!
//! Criterion groups on a generated instance (32x32, 204 obstacles, 100 robots, planner seed
//! 7), so the figures are reproducible without the shared data:
//! - `verify_all`: every attacker × every decision time, `(1,5)`, one forbidden cell, one
//!   thread;
//! - `stealthy`: the 100 scenarios (10 attackers × 10 opened obstacles) of one instance and
//!   one schedule;
//! - `announce`: uniform synthesis against 100 attackers and one forbidden cell.
//!
//! Before the criterion groups, when `../shared/benchmark` (or `HOLA_BENCHMARK`) exists, the
//! three targets are measured once on it and printed:
//! 1. all 100 attackers × all decision times of each 100-robot plan, `(1,5)`, one forbidden
//!    cell, single-threaded (target < 1 s);
//! 2. the full stealthy sweep, 100 instances × 100 scenarios × `(1,5)`, all cores
//!    (target < 60 s);
//! 3. per-robot announcement synthesis on a 100-robot plan (target < 10 s);
//!
//! plus how (1) grows with the robot count (10..100) and with `k`.
//!
//! Run: `cargo bench -p verifier --bench verify -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, Criterion};
use formats::lmrp;
use instances::Cell;
use instances::Forbidden;
use instances::Grid;
use instances::Instance;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use planner::generate::random_instance_with_plan;
use rayon::prelude::*;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;
use verifier::announce::{Mode, Prover, Synthesis};
use verifier::{PaperVariant, Problem, Verifier};

fn generated() -> (Instance, Plan) {
    random_instance_with_plan(32, 32, 204, 100, 7).expect("the generated instance plans")
}

fn first_obstacles(grid: &Grid, n: usize) -> Vec<Cell> {
    grid.blocked()
        .iter()
        .filter(|&c| grid.neighbours4(c).any(|d| grid.is_free(d)))
        .take(n)
        .collect()
}

fn verify_all(grid: &Grid, plan: &Plan, k: usize, f: &Forbidden) -> usize {
    let h = plan.makespan();
    let sched = Schedule::pk(1, k, plan.num_robots(), h);
    let p = Problem::paper_setting(grid, plan, &sched, f, h);
    let v = Verifier::new(p, PaperVariant::Paper).expect("verifier");
    let all: Vec<usize> = (0..plan.num_robots()).collect();
    v.decide_all_sequential(&all).len()
}

fn bench_generated(c: &mut Criterion) {
    let (inst, plan) = generated();
    let g = &inst.grid;
    let obst = first_obstacles(g, 10);
    let f = Forbidden::single(g, obst[0]);
    let mut group = c.benchmark_group("verifier");
    group.sample_size(10);
    group.bench_function("verify_all/(1,5)/100robots/1thread", |b| {
        b.iter(|| verify_all(black_box(g), &plan, 5, &f))
    });
    let h = plan.makespan();
    let sched = Schedule::pk(1, 5, plan.num_robots(), h);
    let attackers: Vec<usize> = (0..10).collect();
    group.bench_function("stealthy/100scenarios/(1,5)", |b| {
        b.iter(|| {
            verifier::stealthy::run_scenarios(
                &verifier::stealthy::Scenarios {
                    grid: g,
                    plan: &plan,
                    schedule: &sched,
                    forbidden_cells: &obst,
                    attackers: &attackers,
                    sensor: SensorModel::VonNeumann,
                    horizon: h,
                },
                PaperVariant::Paper,
            )
            .expect("runs")
        })
    });
    let all: Vec<usize> = (0..plan.num_robots()).collect();
    group.bench_function("announce/uniform/100robots", |b| {
        b.iter(|| {
            Synthesis {
                grid: g,
                plan: &plan,
                zones: std::slice::from_ref(&f),
                attackers: &all,
                sensor: SensorModel::VonNeumann,
                horizon: h,
                mode: Mode::Uniform,
            }
            .run(Prover::Paper(PaperVariant::Paper))
            .expect("runs")
        })
    });
    group.finish();
}

fn benchmark_dir() -> Option<PathBuf> {
    let d = std::env::var_os("HOLA_BENCHMARK")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmark"));
    d.join("instances.txt").exists().then_some(d)
}

fn load(dir: &Path, name: &str) -> (Instance, Plan, Vec<Cell>) {
    let map = dir.join("maps").join(format!("{name}.yaml"));
    let inst = lmrp::load_instance(&map).expect("instance");
    let named = lmrp::load_plan(dir.join("plans").join(format!("{name}.yaml"))).expect("plan");
    let plan = hola_core::validate::validate(&inst, &named, name).expect("valid plan");
    // The first obstacles in file order (SEMANTICS §7).
    let text = std::fs::read_to_string(&map).expect("map");
    let doc: lmrp::InstanceDoc = serde_yaml_ng::from_str(&text).expect("yaml");
    let obst = doc
        .map
        .obstacles
        .iter()
        .take(10)
        .map(|&[x, y]| inst.grid.cell(x as i64, y as i64).expect("inside"))
        .collect();
    (inst, plan, obst)
}

/// The three figures of the issue on the shared benchmark, measured once.
fn shared_figures() {
    let Some(dir) = benchmark_dir() else {
        eprintln!("skipped: shared benchmark not found (set HOLA_BENCHMARK)");
        return;
    };
    let names: Vec<String> = std::fs::read_to_string(dir.join("instances.txt"))
        .expect("list")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.trim().to_string())
        .collect();
    let loaded: Vec<(String, Instance, Plan, Vec<Cell>)> = names
        .iter()
        .map(|n| {
            let (i, p, o) = load(&dir, n);
            (n.clone(), i, p, o)
        })
        .collect();
    // (1) per robot count, (1,5), single-threaded: mean over the 10 instances.
    println!("[1] all attackers x all decision times, (1,5), one forbidden cell, 1 thread:");
    for robots in (10..=100).step_by(10) {
        let mut secs = Vec::new();
        let mut decisions = 0;
        for (_, inst, plan, obst) in loaded.iter().filter(|x| x.2.num_robots() == robots) {
            let f = Forbidden::single(&inst.grid, obst[0]);
            let t = Instant::now();
            decisions += verify_all(&inst.grid, plan, 5, &f);
            secs.push(t.elapsed().as_secs_f64());
        }
        if secs.is_empty() {
            continue;
        }
        let mean = secs.iter().sum::<f64>() / secs.len() as f64;
        let max = secs.iter().cloned().fold(0.0, f64::max);
        println!(
            "    {robots:>3} robots: mean {:.1} ms, max {:.1} ms per plan ({} decisions over {} plans)",
            mean * 1e3,
            max * 1e3,
            decisions,
            secs.len()
        );
    }
    if let Some((name, inst, plan, obst)) = loaded.iter().find(|x| x.2.num_robots() == 100) {
        let f = Forbidden::single(&inst.grid, obst[0]);
        print!("    growth with k on {name}:");
        for k in [1, 5, 9, 17, 25, 41] {
            let t = Instant::now();
            verify_all(&inst.grid, plan, k, &f);
            print!(" k={k}: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
        }
        println!();
    }
    // (2) the sweep, all cores.
    let t = Instant::now();
    let secure: usize = loaded
        .par_iter()
        .map(|(_, inst, plan, obst)| {
            let h = plan.makespan().max(1);
            let sched = Schedule::pk(1, 5, plan.num_robots(), h);
            let attackers: Vec<usize> = (0..10.min(plan.num_robots())).collect();
            verifier::stealthy::run_scenarios(
                &verifier::stealthy::Scenarios {
                    grid: &inst.grid,
                    plan,
                    schedule: &sched,
                    forbidden_cells: obst,
                    attackers: &attackers,
                    sensor: SensorModel::VonNeumann,
                    horizon: h,
                },
                PaperVariant::Paper,
            )
            .expect("runs")
            .iter()
            .filter(|o| o.secure)
            .count()
        })
        .sum();
    println!(
        "[2] stealthy sweep, {} instances x 100 scenarios x (1,5), {} threads: {:.2} s ({secure} secure)",
        loaded.len(),
        rayon::current_num_threads(),
        t.elapsed().as_secs_f64()
    );
    // (3) per-robot synthesis on the first 100-robot plan.
    if let Some((name, inst, plan, obst)) = loaded.iter().find(|x| x.2.num_robots() == 100) {
        let f = Forbidden::single(&inst.grid, obst[0]);
        let all: Vec<usize> = (0..plan.num_robots()).collect();
        let t = Instant::now();
        let ann = Synthesis {
            grid: &inst.grid,
            plan,
            zones: std::slice::from_ref(&f),
            attackers: &all,
            sensor: SensorModel::VonNeumann,
            horizon: plan.makespan(),
            mode: Mode::PerRobot,
        }
        .run(Prover::Paper(PaperVariant::Paper))
        .expect("runs");
        println!(
            "[3] announce (per-robot) on {name}: {:.2} s, {} decisions, {}/{} decision times verified",
            t.elapsed().as_secs_f64(),
            ann.decisions_computed,
            ann.verified.iter().filter(|&&v| v).count(),
            ann.verified.len()
        );
    }
}

criterion_group!(benches, bench_generated);

fn main() {
    shared_figures();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
