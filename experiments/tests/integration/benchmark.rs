//! The benchmark folder (SEMANTICS §7) read from `../shared/benchmark`; skips with a
//! printed reason when it is absent.

use experiments::benchmark::{instance_names, obstacles_in_file_order, Benchmark};
use std::path::PathBuf;

fn shared_benchmark() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmark");
    if p.join("maps").is_dir() {
        Some(p)
    } else {
        println!("skipped: {} is absent (the public benchmark)", p.display());
        None
    }
}

#[test]
fn the_paper_scenarios_are_the_first_robots_and_obstacles_in_file_order() {
    let Some(root) = shared_benchmark() else {
        return;
    };
    let names = instance_names(&root).unwrap();
    assert_eq!(names.len(), 100, "the benchmark lists 100 instances");
    let bench = Benchmark::open(&root).unwrap();
    let name = "map_32by32_obst204_agents10_ex17";
    let inst = bench.load(name).unwrap();
    let obstacles = obstacles_in_file_order(&bench.map_path(name)).unwrap();
    let cells: Vec<[u32; 2]> = inst
        .forbidden_cells(10)
        .iter()
        .map(|&c| inst.xy(c))
        .collect();
    assert_eq!(
        cells,
        obstacles[..10].to_vec(),
        "first 10 obstacles, in file order"
    );
    assert_eq!(inst.attackers(10), (0..10).collect::<Vec<_>>());
}
