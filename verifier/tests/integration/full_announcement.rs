//! Property test of the verifier's contract (SEMANTICS §6) where the exact problem is easy:
//! with the whole plan announced to everyone, `Y(s) = {x}`, and a stealthy attack at
//! `(a, s)` (SEMANTICS §5) is a path in the time-expanded graph of `G_a` that avoids every
//! detection against `x` itself. The search below is written from §4–§5 directly and shares
//! no code with the engine (only the core types: grid moves, sensor `observes`, `F(t)`).
//!
//! Invariant tested: wherever the search finds an attack at some `(a, s)`, the verifier does
//! not answer `Secure` at every decision time of `a`. Nothing else is promised (a single
//! `Secure` at `(a, s)` may coexist with an attack there that passes the first observation
//! on plan; the paper gives no monotonicity in the announcement length).

use families::strategies::{forbidden_off_plan, instance_with_plan};
use instances::Cell;
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use proptest::prelude::*;
use verifier::{PaperVariant, Problem, Verifier};

/// Whether the CE detects the attacker moving `from -> to` at time `t` while everyone else
/// follows `x` (SEMANTICS §4, co-observation detection).
fn detected(
    grid: &Grid,
    x: &Plan,
    sensor: SensorModel,
    a: usize,
    t: usize,
    from: Cell,
    to: Cell,
) -> bool {
    let expected = x.at(a, t);
    (0..x.num_robots()).filter(|&j| j != a).any(|j| {
        let yj = x.at(j, t);
        let collision = to == yj || (from == yj && to == x.at(j, t - 1));
        let mismatch = to != expected
            && (sensor.observes(grid, yj, expected) || sensor.observes(grid, yj, to));
        collision || mismatch
    })
}

/// SEMANTICS §5 with `Y(s) = {x}`: breadth-first over `(cell, visited a forbidden cell)`
/// layer by layer for `t = s+1..=H`.
fn attack_exists(
    grid: &Grid,
    x: &Plan,
    f: &Forbidden,
    sensor: SensorModel,
    h: usize,
    a: usize,
    s: usize,
) -> bool {
    let n = grid.num_cells();
    let on_ga = |c: Cell| grid.is_free(c) || f.ever().contains(c);
    let mut layer = vec![[false; 2]; n];
    layer[x.at(a, s).index()][0] = true;
    for t in s + 1..=h {
        let mut next = vec![[false; 2]; n];
        for (c, states) in layer.iter().enumerate() {
            for (visited, &reached) in states.iter().enumerate() {
                if !reached {
                    continue;
                }
                let from = Cell(c as u32);
                let nbrs = grid.neighbours4(from).chain(std::iter::once(from));
                for to in nbrs.collect::<Vec<_>>() {
                    if !on_ga(to) || detected(grid, x, sensor, a, t, from, to) {
                        continue;
                    }
                    let v = visited == 1 || f.contains(to, t);
                    if v && (t == h || to == x.at(a, t)) {
                        return true;
                    }
                    next[to.index()][v as usize] = true;
                }
            }
        }
        layer = next;
    }
    false
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    #[test]
    fn direct_attack_under_full_announcement_is_never_certified(
        (inst, plan, zones) in instance_with_plan().prop_flat_map(|(i, p)| {
            let z = forbidden_off_plan(&i, &p);
            (Just(i), Just(p), z)
        }),
        moore in any::<bool>(),
        extra in 0usize..3,
    ) {
        let grid = &inst.grid;
        let forbidden = Forbidden::new(grid, &zones).unwrap();
        let sensor = if moore { SensorModel::Moore } else { SensorModel::VonNeumann };
        let t = plan.makespan();
        let h = t.max(1) + extra;
        let sched = Schedule::full(plan.num_robots(), h + 1, h);
        let p = Problem { grid, plan: &plan, schedule: &sched, forbidden: &forbidden, sensor, horizon: h, detection: instances::Detection::CoObservation };
        for engine in [PaperVariant::Paper, PaperVariant::PaperReach] {
            let v = Verifier::new(p, engine).unwrap();
            for a in 0..plan.num_robots() {
                let times: Vec<usize> = v.decision_times().collect();
                let attacked: Vec<usize> = times.iter().copied()
                    .filter(|&s| attack_exists(grid, &plan, &forbidden, sensor, h, a, s)).collect();
                if attacked.is_empty() {
                    continue;
                }
                let all_secure = times.iter().all(|&s| v.decide(a, s).unwrap().is_secure());
                prop_assert!(!all_secure,
                    "soundness violation ({engine}): attacker {a} certified at every s in {times:?}, but attacks exist at s in {attacked:?}");
                // The reachability shortcut is sound per (a, s), not only per attacker.
                if engine == PaperVariant::PaperReach {
                    for &s in &attacked {
                        let d = v.decide(a, s).unwrap();
                        prop_assert!(d.branch != verifier::Branch::ForbiddenUnreachable,
                            "shortcut claimed unreachable at (a={a}, s={s}) where an attack exists");
                    }
                }
            }
        }
    }
}

/// The search itself can fail both ways: it finds the obvious attack of a lone robot next to
/// an opened forbidden cell, and none when the robot is watched at every step.
#[test]
fn direct_search_finds_obvious_attack_and_no_attack_when_watched() {
    let mut grid = Grid::new(5, 3);
    let fcell = grid.cell(0, 1).unwrap();
    grid.set_blocked(fcell, true);
    let forbidden = Forbidden::single(&grid, fcell);
    let c = |x, y| grid.cell(x, y).unwrap();
    let lone = Plan {
        paths: vec![vec![c(1, 1)], vec![c(4, 2), c(4, 1), c(4, 2), c(4, 1)]],
    };
    assert!(attack_exists(
        &grid,
        &lone,
        &forbidden,
        SensorModel::VonNeumann,
        3,
        0,
        0
    ));
    let watched = Plan {
        paths: vec![vec![c(1, 1)], vec![c(2, 1), c(2, 1), c(2, 1), c(2, 1)]],
    };
    assert!(!attack_exists(
        &grid,
        &watched,
        &forbidden,
        SensorModel::VonNeumann,
        3,
        0,
        0
    ));
}
