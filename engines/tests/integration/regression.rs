//! Bugs found on the benchmark, pinned (each test skips with a printed reason when
//! `../shared/benchmark` is absent).

use engines::registry::EngineConfig;
use instances::{Detection, Forbidden, ProblemView, Schedule, SensorModel};
use std::path::PathBuf;
use verifier::EngineKind;

/// `hola announce --mode per-robot` on `agents100_ex0`, forbidden `0,0`, left decision time
/// 44 unverified (issue 16): the row decider's SAT refuter read the horizons of the
/// problem's placeholder schedule (everything announced, `Y(s) = {x}`) instead of the row
/// being decided, and proved `agent64`'s candidate walk "unrefutable" for a row under which
/// a continuation refutes it. With the row, `(agent64, 44)` is Secure one step ahead, as
/// `hola verify --schedule kahead:1` says.
#[test]
fn the_row_decider_asks_the_refuter_about_the_row_it_decides() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmark");
    let name = "map_32by32_obst204_agents100_ex0.yaml";
    if !dir.join("maps").join(name).is_file() {
        println!(
            "skipped: no benchmark instance {name} under {} (it is not part of the repository)",
            dir.display()
        );
        return;
    }
    let inst = formats::lmrp::load_instance(dir.join("maps").join(name)).expect("loads");
    let named = formats::lmrp::load_plan(dir.join("plans").join(name)).expect("loads");
    let plan = hola_core::validate::validate(&inst, &named, name).expect("a valid plan");
    let g = &inst.grid;
    let forbidden = Forbidden::single(g, g.cell(0, 0).expect("on the grid"));
    let robots = plan.num_robots();
    let h = plan.makespan();
    let a = inst
        .agents
        .iter()
        .position(|r| r.name == "agent64")
        .expect("agent64 is a robot");
    let s = 44;
    let row = vec![s + 2; robots];
    let engine = EngineConfig::new(EngineKind::Certified).certified(robots, g.num_cells());
    assert!(engine.refuter.is_some(), "auto asks SAT at 100 robots");
    let placeholder = Schedule::full(robots, h + 1, h);
    let one_ahead = Schedule::pk(1, 1, robots, h + 1);
    let view = |schedule| ProblemView {
        grid: g,
        plan: &plan,
        schedule,
        forbidden: &forbidden,
        sensor: SensorModel::VonNeumann,
        horizon: h,
        detection: Detection::CoObservation,
    };
    let rows = engine.prepare_rows(view(&placeholder)).expect("prepares");
    let by_row = rows.decide(a, s, &row).expect("decides");
    assert!(by_row.is_secure(), "{:?}", by_row.outcome);
    // the same row as a schedule's own row: the same verdict
    let session = instances::Engine::prepare(&engine, view(&one_ahead)).expect("prepares");
    let by_schedule = session.decide(a, s).expect("decides");
    assert_eq!(by_row.verdict(), by_schedule.verdict());
}
