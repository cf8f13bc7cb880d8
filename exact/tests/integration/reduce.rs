//! The reductions of `exact::reduce` (issue 9): they never change a verdict — the
//! cross-check's families give the same answers with every reduction, with none, and with
//! each one switched off, as the full SAT engine — and each of them drops something that
//! could not matter (a robot, time steps, domain cells) on a hand-built instance.

use exact::reduce::{reduction_of, QueryCache, Reductions};
use exact::{Budget, Problem};
use families::{generate, Family};
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::Outcome;
use instances::Plan;
use instances::ProblemView;
use instances::Schedule;
use instances::SensorModel;
use instances::Verdict;
use std::time::Duration;

fn budget() -> Budget {
    Budget {
        query_time: Some(Duration::from_secs(20)),
        total_time: Some(Duration::from_secs(60)),
        ..Budget::default()
    }
}

/// Every configuration compared: all on, all off, each one off.
fn configs() -> Vec<(&'static str, Reductions)> {
    let all = Reductions::ALL;
    vec![
        ("all", all),
        ("none", Reductions::NONE),
        (
            "no-truncation",
            Reductions {
                truncation: false,
                ..all
            },
        ),
        (
            "no-relevance",
            Reductions {
                relevance: false,
                ..all
            },
        ),
        (
            "no-tight-domains",
            Reductions {
                tight_domains: false,
                ..all
            },
        ),
    ]
}

/// Compares every configuration on the cases of `family`; returns (decisions, attacks).
fn verdicts_equal_on(family: Family, seeds: std::ops::Range<u64>) -> (usize, usize) {
    let mut decided = 0;
    let mut attacks = 0;
    for seed in seeds {
        let Ok(case) = generate(family, seed) else {
            continue;
        };
        let sc = case.scenario().expect("families give valid cases");
        let problem = Problem::from_scenario(&sc).expect("valid problem");
        for a in 0..problem.robots() {
            for s in problem.decision_times() {
                let full = exact::decide(&problem, a, s, &budget()).expect("decides");
                if full.verdict() == Verdict::Unknown {
                    continue;
                }
                for (name, red) in configs() {
                    let (d, _) = exact::decide_reduced(&problem, a, s, &budget(), red)
                        .unwrap_or_else(|e| panic!("{family} seed {seed} {name}: {e}"));
                    assert_eq!(
                        d.verdict(),
                        full.verdict(),
                        "{family} seed {seed} (a = {a}, s = {s}) reductions `{name}`: {:?} vs full {:?}\n{}",
                        d.outcome,
                        full.outcome,
                        case.summary()
                    );
                    if let Outcome::Attack { walk } = &d.outcome {
                        // An attack walk of the reduced engine is unrefutable for the full one.
                        let mut q = exact::encode::ContinuationQuery::new(&problem, a, s, None);
                        assert_eq!(
                            q.query(Some(walk)),
                            exact::encode::QueryAnswer::Unrefuted,
                            "{family} seed {seed} (a = {a}, s = {s}) `{name}`"
                        );
                    }
                }
                decided += 1;
                attacks += usize::from(full.verdict() == Verdict::Attack);
            }
        }
    }
    (decided, attacks)
}

#[test]
fn families_give_the_same_verdicts_with_and_without_each_reduction() {
    let (mut total, mut attacks) = (0, 0);
    for (family, seeds) in [
        (Family::Scope, 0..12),
        (Family::Forced, 0..10),
        (Family::Random, 0..10),
        (Family::PerRobot, 0..8),
        (Family::Parked, 0..8),
        (Family::Corridor, 0..8),
        (Family::Localization, 0..6),
        (Family::Gap6x6, 0..6),
        (Family::Bench8x8, 0..4),
        (Family::GapBench, 0..4),
    ] {
        let (d, k) = verdicts_equal_on(family, seeds);
        total += d;
        attacks += k;
    }
    eprintln!("{total} decisions compared, {attacks} attacks");
    assert!(total >= 200, "only {total} decisions compared");
    assert!(
        attacks >= 20,
        "only {attacks} attacks: the UNSAT path is barely exercised"
    );
}

/// A 9x5 grid cut in two by a wall at x = 4 (no passage), the forbidden cell an obstacle
/// on the left. Robot 0 (the attacker) and robot 1 on the left; robot 2 on the right can
/// never meet either of them, nor observe the left side with a von Neumann sensor.
/// Robot 3 on the left far corner waits; with a short walk it cannot reach the attacker's
/// area before the truncated end `E`.
fn split_world() -> (Grid, Plan, Forbidden) {
    let mut obstacles: Vec<(u32, u32)> = (0..5).map(|y| (4, y)).collect();
    obstacles.push((1, 0)); // the forbidden cell, opened to the attacker
    let g = Grid::with_obstacles(9, 5, &obstacles);
    let c = |x: i64, y: i64| g.cell(x, y).unwrap();
    let t = 8;
    let wait = |cell: Cell| vec![cell; t + 1];
    let bounce = [0, 1, 2, 3, 2, 1, 0, 1, 2];
    let walk_right: Vec<Cell> = (0..=t).map(|k| c(5 + bounce[k], 2)).collect();
    let plan = Plan {
        paths: vec![
            wait(c(1, 1)),                                      // 0: attacker, beside (1,0)
            (0..=t).map(|k| c(0, (k as i64).min(4))).collect(), // 1: walks down x = 0
            walk_right,                                         // 2: on the other side
            wait(c(3, 4)),                                      // 3: far corner of the left side
        ],
    };
    let f = Forbidden::single(&g, c(1, 0));
    (g, plan, f)
}

fn view<'a>(g: &'a Grid, plan: &'a Plan, f: &'a Forbidden, sched: &'a Schedule) -> ProblemView<'a> {
    ProblemView {
        grid: g,
        plan,
        schedule: sched,
        forbidden: f,
        sensor: SensorModel::VonNeumann,
        horizon: plan.makespan(),
        detection: Detection::CoObservation,
    }
}

#[test]
fn relevance_drops_a_robot_that_cannot_meet_the_attacker_or_its_robots() {
    let (g, plan, f) = split_world();
    // Valid plan: robot 2 oscillates 5..8 on y = 2 — make it a walk of unit steps.
    let sched = Schedule::pk(1, 1, plan.num_robots(), plan.makespan());
    let v = view(&g, &plan, &f, &sched);
    v.check().expect("valid world");
    let c = |x: i64, y: i64| g.cell(x, y).unwrap();
    // The attacker steps into the forbidden cell and back, then waits.
    let walk: Vec<Cell> = vec![c(1, 1), c(1, 0), c(1, 1)];
    let no_trunc = Reductions {
        truncation: false,
        ..Reductions::ALL
    };
    let (rel, end) = reduction_of(&v, 0, 0, &walk, no_trunc);
    assert_eq!(end, plan.makespan());
    assert!(rel[0] && rel[1], "{rel:?}");
    assert!(
        !rel[2],
        "robot 2 is behind the wall and must be dropped: {rel:?}"
    );
    let (rel_off, _) = reduction_of(&v, 0, 0, &walk, Reductions::NONE);
    assert!(rel_off.iter().all(|&r| r));
    // The verdict is the same with and without, and equals the full engine's.
    let problem = Problem::from_view(&v).unwrap();
    for s in problem.decision_times() {
        for a in 0..problem.robots() {
            let full = exact::decide(&problem, a, s, &budget()).unwrap().verdict();
            for (name, red) in configs() {
                let (d, _) = exact::decide_reduced(&problem, a, s, &budget(), red).unwrap();
                assert_eq!(d.verdict(), full, "(a = {a}, s = {s}) `{name}`");
            }
        }
    }
    // The formula has variables for fewer robots.
    let mut cache = QueryCache::default();
    let _ = cache.ask(&v, 0, 0, &walk, no_trunc, None);
    let st = cache.take_stats();
    assert!(st.robots < plan.num_robots(), "{st:?}");
}

#[test]
fn truncation_drops_time_steps_and_a_robot_that_could_only_come_later() {
    let (g, plan, f) = split_world();
    let sched = Schedule::pk(1, 1, plan.num_robots(), plan.makespan());
    let v = view(&g, &plan, &f, &sched);
    let c = |x: i64, y: i64| g.cell(x, y).unwrap();
    let walk: Vec<Cell> = vec![c(1, 1), c(1, 0), c(1, 1)];
    let (rel, end) = reduction_of(&v, 0, 0, &walk, Reductions::ALL);
    // e = 2, every prefix ends by L_i - 1 = 1: E = 2 < H = 8.
    assert_eq!(end, 2);
    // Robot 3 waits at (3,4): within E = 2 it reaches cells at distance ≤ 1 from (3,4),
    // too far to meet robots 0 and 1 or to see the walk; without truncation it can.
    assert!(!rel[3], "{rel:?}");
    let (rel_full, end_full) = reduction_of(
        &v,
        0,
        0,
        &walk,
        Reductions {
            truncation: false,
            ..Reductions::ALL
        },
    );
    assert_eq!(end_full, plan.makespan());
    assert!(rel_full[3], "{rel_full:?}");
    // A late free forbidden cell disables the truncation (the waiting completion would
    // stand on it).
    let z = |x, y, from, until| instances::ForbiddenZone { x, y, from, until };
    let zones = Forbidden::new(&g, &[z(1, 0, None, None), z(2, 2, Some(6), Some(7))]).unwrap();
    let _ = f;
    let v2 = ProblemView {
        forbidden: &zones,
        ..v
    };
    v2.check().expect("no robot stands on (2,2) at t = 6..7");
    let (_, end2) = reduction_of(&v2, 0, 0, &walk, Reductions::ALL);
    assert_eq!(end2, plan.makespan());
}

#[test]
fn tight_domains_drop_cells_of_robots_that_stay_on_their_plan() {
    let (g, plan, f) = split_world();
    // Robot 1 announces its whole path: its cells are constants at every t, and the other
    // robots' domains lose them.
    let mut sched = Schedule::pk(1, 1, plan.num_robots(), plan.makespan());
    sched.horizons[1] = vec![plan.makespan() + 1; plan.makespan()];
    sched.label = "(1,1), robot 1 full".into();
    let v = view(&g, &plan, &f, &sched);
    let c = |x: i64, y: i64| g.cell(x, y).unwrap();
    let walk: Vec<Cell> = vec![c(1, 1), c(1, 0), c(1, 1)];
    let stats = |red: Reductions| {
        let mut cache = QueryCache::default();
        let ans = cache.ask(&v, 0, 0, &walk, red, None);
        (ans, cache.take_stats())
    };
    let no_trunc = Reductions {
        truncation: false,
        ..Reductions::ALL
    };
    let (a1, tight) = stats(no_trunc);
    let (a2, loose) = stats(Reductions {
        tight_domains: false,
        ..no_trunc
    });
    assert_eq!(
        std::mem::discriminant(&a1),
        std::mem::discriminant(&a2),
        "{a1:?} vs {a2:?}"
    );
    assert!(tight.vars < loose.vars, "tight {tight:?} loose {loose:?}");
}
