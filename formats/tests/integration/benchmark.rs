//! Every file of the shared benchmarks loads with `formats::lmrp`, and writing
//! then reading gives the same instance. Skips (with a printed reason) when the data is absent.

use formats::lmrp;
use std::path::{Path, PathBuf};

/// The benchmark folder: `$HOLA_BENCHMARK`, else `../shared/benchmark` beside the workspace.
fn benchmark() -> PathBuf {
    std::env::var_os("HOLA_BENCHMARK")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../shared/benchmark"
            ))
        })
}

fn yaml_files(dir: &Path) -> Option<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    v.sort();
    Some(v)
}

/// Loads the instance file `path` and checks it: a `side` x `side` map, the robot count
/// that its name says (`..._agentsN_...`), and the same instance after writing and reading.
fn load_and_round_trip(path: &Path, side: u32) -> hola_core::model::Instance {
    let inst = lmrp::load_instance(path).unwrap_or_else(|e| panic!("{e}"));
    let at = path.display();
    assert_eq!(
        (inst.grid.width(), inst.grid.height()),
        (side, side),
        "{at}"
    );
    if let Some(n) = agents_in_name(path) {
        assert_eq!(inst.agents.len(), n, "{at}");
    }
    let back = lmrp::read_instance(&lmrp::write_instance(&inst), "rewritten").unwrap();
    assert_eq!(back, inst, "{at}");
    inst
}

/// The robot count in a benchmark file name (`..._agentsN_...`).
fn agents_in_name(p: &Path) -> Option<usize> {
    let s = p.file_name()?.to_str()?;
    let rest = &s[s.find("agents")? + "agents".len()..];
    rest.split('_').next()?.parse().ok()
}

#[test]
fn benchmark_32x32_instances_and_plans_load() {
    let root = benchmark();
    let (Some(maps), Some(_)) = (
        yaml_files(&root.join("maps")),
        yaml_files(&root.join("plans")),
    ) else {
        eprintln!("skipped: no benchmark at {}", root.display());
        return;
    };
    assert!(!maps.is_empty(), "no instances in {}", root.display());
    for m in &maps {
        let inst = load_and_round_trip(m, 32);
        assert_eq!(inst.grid.obstacles().len(), 204, "{}", m.display());

        let p = root.join("plans").join(m.file_name().unwrap());
        if !p.exists() {
            eprintln!("no plan for {}", m.display());
            continue;
        }
        let plan = lmrp::load_plan(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.paths.len(), inst.agents.len(), "{}", p.display());
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for path in &plan.paths {
            let i = inst.agent_index(&path.name).unwrap_or_else(|| {
                panic!("{}: robot {} not in the instance", p.display(), path.name)
            });
            let first = path.steps.first().expect("non-empty path");
            assert_eq!(
                inst.grid.cell(first.x, first.y),
                Some(inst.agents[i].start),
                "{}: {} does not start on its start",
                p.display(),
                path.name
            );
            let l = path.line.expect("block-style plan has lines");
            assert_eq!(
                lines[l - 1].trim(),
                format!("{}:", path.name),
                "{}",
                p.display()
            );
        }
        let doc: lmrp::PlanDoc = serde_yaml_ng::from_str(&text).unwrap();
        let max_t = plan
            .paths
            .iter()
            .flat_map(|p| p.steps.iter().map(|s| s.t))
            .max();
        assert_eq!(
            doc.statistics.makespan.map(|m| m as i64),
            max_t,
            "{}",
            p.display()
        );
    }
}

#[test]
fn benchmark_8x8_instances_load() {
    let dir = benchmark().join("../benchmark-8x8");
    let Some(files) = yaml_files(&dir) else {
        eprintln!("skipped: no 8x8 benchmark at {}", dir.display());
        return;
    };
    assert!(!files.is_empty(), "no instances in {}", dir.display());
    for f in &files {
        load_and_round_trip(f, 8);
    }
}
