//! `hola bench`: the verifier engines' figures, printed (SEMANTICS §6 engines side by side).
//! Timings are figures of this machine, never assertions: nothing here fails on speed.
//!
//! 1. The 100-robot benchmark plan `agents100_ex0` (all attackers × all decision times,
//!    `(1,5)`, its first obstacle forbidden): `paper`, `paper-reach` and `certified`, one
//!    thread, with the trusted checker's share of the certified time.
//! 2. `announce` on the same plan (forbidden `(0,0)`), with the paper engine and the
//!    certified one: time, verified decision times, average lookahead.
//! 3. With `--scale`: generated warehouses (`hola generate --warehouse`) of growing robot
//!    count, map size and `k`: time and µs per decision of `paper-reach` and `certified`,
//!    and the process's peak memory.
//!
//! 0. Issue 16's table ([`super::bench_table`]): each job as a whole process with
//!    `paper-reach` and `certified` in turn, CPU, wall, peak memory and the CPU ratio.
//!
//! Parts 0–2 need `../shared/benchmark` (or `--bench DIR`) and are skipped with a reason
//! when it is absent.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use engines::registry::EngineConfig;
use instances::scenario::Scenario;
use instances::Forbidden;
use instances::Plan;
use instances::ProblemView;
use instances::Schedule;
use instances::SensorModel;
use verifier::announce::Mode;
use verifier::EngineKind;

/// Arguments of `hola bench`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  hola bench\n  \
                        hola bench --no-table\n  \
                        hola bench --table-runs 3 --experiments\n  \
                        hola bench --bench ../shared/benchmark --scale --no-announce")]
pub struct Args {
    /// The benchmark folder (maps/ and plans/).
    #[arg(long, default_value = "../shared/benchmark")]
    pub bench: PathBuf,
    /// Also run the scale table on generated warehouses (up to 128x128 with 1 000 robots;
    /// several minutes).
    #[arg(long)]
    pub scale: bool,
    /// Skip the announcement synthesis part.
    #[arg(long)]
    pub no_announce: bool,
    /// Skip part 0, issue 16's table of whole-process runs (about a minute).
    #[arg(long)]
    pub no_table: bool,
    /// Runs per job and engine in part 0 (medians are printed).
    #[arg(long, default_value_t = 1)]
    pub table_runs: usize,
    /// Also run the whole `hola experiments` set of docs/reproduction.md once (both sensors;
    /// about 10 minutes on 2 cores) as the last row of part 0: its wall and CPU time and the
    /// certified engine's share.
    #[arg(long)]
    pub experiments: bool,
}

struct Row {
    engine: EngineKind,
    pairs: usize,
    secure: usize,
    certified: usize,
    seconds: f64,
    check_ms: f64,
}

fn run_engines(view: ProblemView<'_>, engines: &[EngineKind]) -> Result<Vec<Row>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .context("cannot start a worker thread")?;
    let attackers: Vec<usize> = (0..view.robots()).collect();
    let mut rows = Vec::new();
    for &kind in engines {
        let e = EngineConfig::new(kind).build(view.robots(), view.grid.num_cells());
        let start = Instant::now();
        let ds = pool.install(|| -> Result<_> {
            let session = e.prepare(view)?;
            Ok(session.decide_all(&attackers, view.decision_times())?)
        })?;
        let seconds = start.elapsed().as_secs_f64();
        rows.push(Row {
            engine: kind,
            pairs: ds.len(),
            secure: ds.iter().filter(|d| d.is_secure()).count(),
            certified: instances::decision::certified_attackers(view.robots(), &ds)
                .iter()
                .filter(|&&b| b)
                .count(),
            seconds,
            check_ms: ds.iter().map(|d| d.effort.check_ns as f64 / 1e6).sum(),
        });
    }
    Ok(rows)
}

fn print_rows(rows: &[Row]) {
    println!(
        "  {:<12} {:>8} {:>8} {:>9} {:>10} {:>10} {:>12}",
        "engine", "(a, s)", "secure", "certified", "time ms", "µs/(a,s)", "checker ms"
    );
    for r in rows {
        println!(
            "  {:<12} {:>8} {:>8} {:>9} {:>10.1} {:>10.2} {:>12}",
            r.engine.to_string(),
            r.pairs,
            r.secure,
            r.certified,
            r.seconds * 1e3,
            r.seconds * 1e6 / r.pairs.max(1) as f64,
            if r.engine == EngineKind::Certified {
                format!("{:.1}", r.check_ms)
            } else {
                "-".into()
            }
        );
    }
}

fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn load_bench(dir: &std::path::Path, name: &str) -> Result<(instances::Instance, Plan)> {
    let inst = formats::lmrp::load_instance(dir.join("maps").join(name))?;
    let named = formats::lmrp::load_plan(dir.join("plans").join(name))?;
    let plan = hola_core::validate::validate(&inst, &named, name)
        .map_err(|v| anyhow::anyhow!("{name}: invalid plan ({} violations)", v.len()))?;
    Ok((inst, plan))
}

/// Runs the command.
pub fn run(args: Args) -> Result<ExitCode> {
    if !args.no_table {
        super::bench_table::print_table(&args.bench, args.table_runs)?;
    }
    if args.experiments {
        super::bench_table::print_experiments_row(&args.bench)?;
    }
    let name = "map_32by32_obst204_agents100_ex0.yaml";
    if args.bench.join("maps").join(name).is_file() {
        let (inst, plan) = load_bench(&args.bench, name)?;
        let g = &inst.grid;
        let h = Scenario::default_horizon(&plan);
        // the first obstacle of the map file ((29,1)), the first scenario of SEMANTICS §7
        let first = g
            .cell(29, 1)
            .filter(|&c| !g.is_free(c))
            .context("no obstacle (29,1)")?;
        let (fx, fy) = g.xy(first);
        let sched = Schedule::pk(1, 5, plan.num_robots(), h);
        let forbidden = Forbidden::single(g, first);
        let view = ProblemView::paper_setting(g, &plan, &sched, &forbidden, h);
        println!("1. {name}: 100 robots, (1,5), forbidden ({fx},{fy}), H = T = {h}, one thread");
        let rows = run_engines(
            view,
            &[
                EngineKind::Paper,
                EngineKind::PaperReach,
                EngineKind::Certified,
            ],
        )?;
        print_rows(&rows);
        if !args.no_announce {
            let zero = g.cell(0, 0).context("no cell (0,0)")?;
            let zones = [Forbidden::single(g, zero)];
            let attackers: Vec<usize> = (0..plan.num_robots()).collect();
            println!("2. announce on {name}, forbidden (0,0), all attackers");
            println!(
                "  {:<28} {:>9} {:>10} {:>14}",
                "engine, mode", "time s", "verified", "avg lookahead"
            );
            for mode in [Mode::Uniform, Mode::PerRobot] {
                for kind in [EngineKind::PaperReach, EngineKind::Certified] {
                    let start = Instant::now();
                    let ann = super::announce::synthesize(
                        &verifier::announce::Synthesis {
                            grid: g,
                            plan: &plan,
                            zones: &zones,
                            attackers: &attackers,
                            sensor: SensorModel::VonNeumann,
                            horizon: h,
                            mode,
                        },
                        &EngineConfig::new(kind),
                    )?;
                    let secs = start.elapsed().as_secs_f64();
                    let times = ann.verified.len();
                    println!(
                        "  {:<28} {:>9.2} {:>10} {:>14.2}",
                        format!("{kind}, {mode:?}"),
                        secs,
                        format!("{}/{}", ann.verified.iter().filter(|&&v| v).count(), times),
                        super::announce::average_lookahead(&ann.schedule, times, plan.makespan())
                    );
                }
            }
        }
    } else {
        println!(
            "1-2. skipped: {} has no maps/{name} (pass --bench DIR)",
            args.bench.display()
        );
    }
    if args.scale {
        println!("3. scale: generated warehouses (seed 7), (1,k), first free-adjacent obstacle forbidden, one thread");
        println!(
            "  {:>9} {:>6} {:>3} {:>5} {:>12} {:>12} {:>12} {:>12} {:>10}",
            "map",
            "robots",
            "k",
            "T",
            "paper-reach s",
            "µs/(a,s)",
            "certified s",
            "µs/(a,s)",
            "peak MB"
        );
        for (side, robots, ks) in [
            (32u32, 100usize, &[1usize, 5, 9][..]),
            (64, 400, &[1, 5, 9][..]),
            (128, 1000, &[5][..]),
        ] {
            let grid = planner::generate::warehouse(
                side,
                side,
                &planner::generate::WarehouseLayout::default(),
            )?;
            let mut rng = planner::rng::Rng::new(7);
            let agents = planner::generate::random_agents(&grid, robots, &mut rng)?;
            let inst = instances::Instance { grid, agents };
            let cfg = planner::prioritized::PlannerConfig {
                seed: 7,
                ..Default::default()
            };
            let plan = planner::prioritized::plan(&inst, &cfg)?;
            let g = &inst.grid;
            let h = Scenario::default_horizon(&plan);
            let cell = super::verify::default_forbidden_cell(g).context("no obstacle")?;
            let forbidden = Forbidden::single(g, cell);
            for &k in ks {
                let sched = Schedule::pk(1, k, plan.num_robots(), h);
                let view = ProblemView::paper_setting(g, &plan, &sched, &forbidden, h);
                let rows = run_engines(view, &[EngineKind::PaperReach, EngineKind::Certified])?;
                println!(
                    "  {:>9} {:>6} {:>3} {:>5} {:>12.2} {:>12.2} {:>12.2} {:>12.2} {:>10.0}",
                    format!("{side}x{side}"),
                    robots,
                    k,
                    h,
                    rows[0].seconds,
                    rows[0].seconds * 1e6 / rows[0].pairs.max(1) as f64,
                    rows[1].seconds,
                    rows[1].seconds * 1e6 / rows[1].pairs.max(1) as f64,
                    peak_rss_mb().unwrap_or(f64::NAN)
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
