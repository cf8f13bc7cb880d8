//! The planner (prioritized first, LaCAM as the complete fallback) plans all 400 instances of
//! `../shared/benchmark-8x8`, and every plan validates. Skips (with a printed reason) when
//! the data is absent.

use formats::lmrp;
use hola_core::validate::validate_plan;
use planner::prioritized::{plan, plan_prioritized, PlannerConfig};
use std::path::PathBuf;
use std::time::Instant;

/// `$HOLA_BENCH_8X8`, else `../shared/benchmark-8x8` beside the workspace (`None` when
/// neither is a folder).
pub fn bench8x8() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HOLA_BENCH_8X8") {
        let p = PathBuf::from(p);
        return p.is_dir().then_some(p);
    }
    let here = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/benchmark-8x8");
    ["../shared/benchmark-8x8", here]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_dir())
}

#[test]
fn all_400_benchmark_8x8_instances_are_planned_and_valid() {
    let Some(dir) = bench8x8() else {
        eprintln!("skipped: ../shared/benchmark-8x8 is absent (set HOLA_BENCH_8X8)");
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 400, "{}", dir.display());
    let cfg = PlannerConfig::default();
    let (mut fallback, mut slowest) = (0, (0.0f64, String::new()));
    let all = Instant::now();
    for f in &files {
        let inst = lmrp::load_instance(f).unwrap();
        let t = Instant::now();
        if plan_prioritized(&inst, &cfg).is_err() {
            fallback += 1;
        }
        let p = plan(&inst, &cfg).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let secs = t.elapsed().as_secs_f64();
        if secs > slowest.0 {
            slowest = (secs, f.display().to_string());
        }
        let v = validate_plan(&inst, &p);
        assert!(v.is_empty(), "{}: {v:?}", f.display());
        for (a, path) in inst.agents.iter().zip(&p.paths) {
            assert_eq!(path.last(), Some(&a.goal), "{}", f.display());
        }
    }
    eprintln!(
        "planned {} of {} ({fallback} beyond the first round of priority orders) in {:.2} s; slowest {:.3} s ({})",
        files.len(),
        files.len(),
        all.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
}
