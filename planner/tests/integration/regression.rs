//! Regression tests, one per fixed bug, each named after the bug it pins (issue numbers in
//! the docs).

use formats::lmrp;
use hola_core::validate::validate_plan;
use planner::prioritized::{plan, PlannerConfig};

/// Issue 10, item 11: prioritized planning failed on 11 of the 400 8x8 benchmark instances
/// (18–20 robots), e.g. `map_8by8_obst12_agents20_ex0`; the complete LaCAM fallback plans them.
#[test]
fn planner_failed_on_dense_8x8_instances() {
    let Some(dir) = super::benchmark::bench8x8() else {
        eprintln!("skipped: ../shared/benchmark-8x8 is absent");
        return;
    };
    let inst = lmrp::load_instance(dir.join("map_8by8_obst12_agents20_ex0.yaml")).unwrap();
    let p = plan(&inst, &PlannerConfig::default()).unwrap();
    assert!(validate_plan(&inst, &p).is_empty());
}
