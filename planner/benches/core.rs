//! Benchmarks of the core crate:
//! (a) the planner on a benchmark-sized random instance (32x32, 204 obstacles, 100 robots,
//!     seed 7);
//! (b) bitset dilation throughput ([`Grid::dilate_von_neumann`], [`SensorModel::dilate`]) on
//!     32x32 and 256x256 grids;
//! (c) loading (parsing + validating) the largest 100-robot plan of the shared benchmark,
//!     skipped with a message when the folder is absent.
//!
//! Run: `cargo bench -p planner --bench core -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use formats::lmrp;
use hola_core::bitset::CellSet;
use hola_core::grid::Grid;
use hola_core::model::Instance;
use hola_core::sensor::SensorModel;
use hola_core::validate;
use planner::generate::{random_agents, random_grid};
use planner::prioritized::{plan, PlannerConfig};
use planner::rng::Rng;
use std::hint::black_box;
use std::path::PathBuf;

fn bench_planner(c: &mut Criterion) {
    let mut rng = Rng::new(7);
    let grid = random_grid(32, 32, 204, &mut rng).expect("grid");
    let agents = random_agents(&grid, 100, &mut rng).expect("agents");
    let inst = Instance { grid, agents };
    let cfg = PlannerConfig {
        seed: 7,
        ..PlannerConfig::default()
    };
    let mut group = c.benchmark_group("planner");
    group.sample_size(20);
    group.bench_function("random_32x32_204obst_100agents_seed7", |b| {
        b.iter(|| plan(black_box(&inst), &cfg).expect("plannable"))
    });
    group.finish();
}

/// A random set with about a quarter of the cells.
fn random_set(grid: &Grid, seed: u64) -> CellSet {
    let mut rng = Rng::new(seed);
    let mut s = grid.empty_set();
    for i in 0..grid.num_cells() as u32 {
        if rng.chance(1, 4) {
            s.insert(hola_core::cell::Cell(i));
        }
    }
    s
}

fn bench_dilation(c: &mut Criterion) {
    let mut group = c.benchmark_group("dilation");
    for side in [32u32, 256] {
        let grid = Grid::new(side, side);
        let src = random_set(&grid, side as u64);
        let mut dst = grid.empty_set();
        let mut scratch = (grid.empty_set(), grid.empty_set());
        group.throughput(Throughput::Elements(grid.num_cells() as u64));
        group.bench_with_input(
            BenchmarkId::new("grid_von_neumann", format!("{side}x{side}")),
            &src,
            |b, src| b.iter(|| grid.dilate_von_neumann(black_box(src), &mut dst)),
        );
        for model in [
            SensorModel::VonNeumann,
            SensorModel::Moore,
            SensorModel::Manhattan(3),
        ] {
            group.bench_with_input(
                BenchmarkId::new(format!("sensor_{model}"), format!("{side}x{side}")),
                &src,
                |b, src| b.iter(|| model.dilate(&grid, black_box(src), &mut dst, &mut scratch)),
            );
        }
    }
    group.finish();
}

fn benchmark_dir() -> PathBuf {
    match std::env::var_os("HOLA_BENCHMARK") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/benchmark"
        )),
    }
}

fn bench_load(c: &mut Criterion) {
    let dir = benchmark_dir();
    let plans = dir.join("plans");
    let Ok(entries) = std::fs::read_dir(&plans) else {
        eprintln!("skipped load benchmark: {} is absent", plans.display());
        return;
    };
    // The largest 100-robot plan file.
    let largest = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("agents100"))
        .filter_map(|e| Some((e.metadata().ok()?.len(), e.path())))
        .max();
    let Some((bytes, path)) = largest else {
        eprintln!(
            "skipped load benchmark: no 100-robot plan in {}",
            plans.display()
        );
        return;
    };
    let map = dir.join("maps").join(path.file_name().expect("file name"));
    let text = std::fs::read_to_string(&path).expect("readable plan");
    let map_text = std::fs::read_to_string(&map).expect("readable map");
    let file = path.display().to_string();
    let inst = lmrp::read_instance(&map_text, &map.display().to_string()).expect("instance");
    eprintln!("load benchmark: {} ({bytes} bytes)", path.display());
    let mut group = c.benchmark_group("load");
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function("read_plan_largest_100_robots", |b| {
        b.iter(|| lmrp::read_plan(black_box(&text), &file).expect("parses"))
    });
    group.bench_function("read_and_validate_plan_largest_100_robots", |b| {
        b.iter(|| {
            let named = lmrp::read_plan(black_box(&text), &file).expect("parses");
            validate::validate(&inst, &named, &file).expect("valid")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_planner, bench_dilation, bench_load);
criterion_main!(benches);
