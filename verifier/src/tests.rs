//! Hand-built scenarios whose answers are known by construction, and one test per rule and
//! per reading: each runs the faithful engine and the variant without the rule (or with the
//! other reading) and expects different answers, so that removing the rule fails the test.

use crate::engine::{Branch, Decision, Engine, Problem, Rules, Verdict, Verifier};
use instances::{Cell, Forbidden, ForbiddenZone, Grid, Plan, Schedule, SensorModel};

/// A small world from ASCII art: `.` free, `#` obstacle, `F` obstacle that is forbidden
/// (opened to the attacker only), `f` free forbidden cell.
pub(crate) struct World {
    pub grid: Grid,
    pub forbidden: Forbidden,
}

pub(crate) fn world(rows: &[&str]) -> World {
    let h = rows.len() as u32;
    let w = rows[0].len() as u32;
    let mut grid = Grid::new(w, h);
    let mut zones = Vec::new();
    for (y, row) in rows.iter().enumerate() {
        assert_eq!(row.len() as u32, w, "ragged map");
        for (x, ch) in row.chars().enumerate() {
            let c = grid.cell(x as i64, y as i64).unwrap();
            match ch {
                '.' => {}
                '#' => grid.set_blocked(c, true),
                'F' => {
                    grid.set_blocked(c, true);
                    zones.push(ForbiddenZone { x: x as i64, y: y as i64, from: None, until: None });
                }
                'f' => zones.push(ForbiddenZone { x: x as i64, y: y as i64, from: None, until: None }),
                other => panic!("unknown map char {other:?}"),
            }
        }
    }
    let forbidden = Forbidden::new(&grid, &zones).unwrap();
    World { grid, forbidden }
}

pub(crate) fn path(g: &Grid, xy: &[(i64, i64)]) -> Vec<Cell> {
    xy.iter().map(|&(x, y)| g.cell(x, y).unwrap()).collect()
}

/// Per robot: `None` = whole plan announced (`h = H + 1`), `Some(k)` = `h(s) = s + 1 + k`.
pub(crate) fn schedule(looks: &[Option<usize>], horizon: usize, times: usize) -> Schedule {
    Schedule {
        label: "test".into(),
        horizons: looks
            .iter()
            .map(|l| {
                (0..times)
                    .map(|s| match l {
                        None => (horizon + 1).max(s + 2),
                        Some(k) => s + 1 + k,
                    })
                    .collect()
            })
            .collect(),
    }
}

pub(crate) fn decide_with(
    w: &World,
    plan: &Plan,
    sched: &Schedule,
    sensor: SensorModel,
    horizon: usize,
    rules: Rules,
    a: usize,
    s: usize,
) -> Decision {
    let p = Problem {
        grid: &w.grid,
        plan,
        schedule: sched,
        forbidden: &w.forbidden,
        sensor,
        horizon,
    };
    let v = Verifier::with_rules(p, Engine::Paper, rules).unwrap();
    let mut slab = v.slab(s);
    let mut ws = v.workspace();
    v.decide_in(a, &mut slab, &mut ws)
}

fn faithful() -> Rules {
    Rules::FAITHFUL
}

/// The attacker waits next to an opened forbidden cell; the only other robot walks up and
/// becomes adjacent at t = 4. Under the whole plan announced the attacker can step into the
/// forbidden cell and be back before the observation, so s = 0..2 are not secure; at s = 3
/// one step is too short for the round trip.
fn approach_case() -> (World, Plan) {
    let w = world(&[".......", "F......", "......."]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(1, 1)]),
            path(g, &[(6, 1), (5, 1), (4, 1), (3, 1), (2, 1)]),
        ],
    };
    (w, plan)
}

#[test]
fn isolated_attacker_next_to_forbidden_cell_is_not_secure() {
    // Nobody ever comes near: no possible observation by H, so Unknown at every s.
    let w = world(&[".......", "F......", ".......", "......."]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(1, 1)]),
            path(g, &[(6, 3), (5, 3), (6, 3), (5, 3)]),
        ],
    };
    let sched = schedule(&[None, None], 3, 3);
    for s in 0..3 {
        let d = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, faithful(), 0, s);
        assert_eq!(d.verdict, Verdict::Unknown, "s = {s}: {d:?}");
        assert_eq!(d.branch, Branch::NoObservationByHorizon);
    }
    // With a later observation: the round trip through the forbidden cell fits before it.
    let (w, plan) = approach_case();
    let sched = schedule(&[None, None], 4, 4);
    let verdicts: Vec<_> = (0..4)
        .map(|s| decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 4, faithful(), 0, s))
        .collect();
    for d in &verdicts[..3] {
        assert_eq!(d.verdict, Verdict::Unknown, "{d:?}");
        assert_eq!(d.branch, Branch::AttackNotExcluded);
        assert_eq!(d.u_star, Some(4));
        assert_eq!(d.q_set, vec![w.grid.cell(1, 1).unwrap()]);
    }
    assert_eq!(verdicts[3].verdict, Verdict::Secure, "{:?}", verdicts[3]);
}

#[test]
fn reading_attack_exists_masks_open_interval_only() {
    // Printed loop masks u* too: then q ∈ Q is never in B and every answer is Secure.
    let (w, plan) = approach_case();
    let sched = schedule(&[None, None], 4, 4);
    let printed = Rules { mask_open_interval: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 4, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 4, printed, 0, 0);
    assert_eq!(f.verdict, Verdict::Unknown);
    assert_eq!(p.verdict, Verdict::Secure);
}

/// The attacker stands between two announced robots that see it at every step.
fn boxed_case() -> (World, Plan) {
    let w = world(&[".....", "..F..", ".....", "....."]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(2, 2)]),
            path(g, &[(1, 2)]),
            path(g, &[(3, 2)]),
            path(g, &[(4, 0), (3, 0), (4, 0), (3, 0)]),
        ],
    };
    (w, plan)
}

#[test]
fn boxed_in_attacker_observed_everywhere_is_secure() {
    let (w, plan) = boxed_case();
    for sched in [
        schedule(&[None; 4], 3, 3),
        schedule(&[Some(1); 4], 3, 3),
        schedule(&[Some(5); 4], 3, 3),
    ] {
        for s in 0..3 {
            let d = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, faithful(), 0, s);
            assert_eq!(d.verdict, Verdict::Secure, "{d:?}");
            assert_eq!(d.u_star, Some(s + 1));
            assert!(d.forbidden_reachable, "the forbidden cell is one step away");
        }
    }
}

#[test]
fn reading_loop_stops_at_first_possible_observation() {
    // Printed do-while steps *while* an observation is possible: it never stops here.
    let (w, plan) = boxed_case();
    let sched = schedule(&[None; 4], 3, 3);
    let printed = Rules { stop_at_first_observation: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, printed, 0, 0);
    assert_eq!(f.verdict, Verdict::Secure);
    assert_eq!(p.verdict, Verdict::Unknown);
}

#[test]
fn reading_q_uses_sensor_neighbourhood() {
    // Moore sensor, the only observer is diagonal: N_S sees it, N_G does not.
    let w = world(&["......", "......", "......", "......"]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(1, 1)]),
            path(g, &[(2, 2)]),
            path(g, &[(5, 3), (5, 2), (5, 3)]),
        ],
    };
    let sched = schedule(&[None; 3], 2, 2);
    let printed = Rules { q_uses_sensor: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::Moore, 2, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::Moore, 2, printed, 0, 0);
    assert_eq!(f.verdict, Verdict::Secure, "{f:?}");
    assert_eq!(p.verdict, Verdict::Unknown, "{p:?}");
    assert!(p.q_set.is_empty());
}

#[test]
fn reading_rule4_only_between_nondeterministic_movers() {
    // The attacker follows an announced robot along a corridor (following is allowed).
    // The printed line 6 removes X^{R∖a}_u of every robot from X^a_{u+1}, emptying the
    // attacker's announced position, so nothing is ever observed.
    let w = world(&["........", "########"]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(1, 0), (2, 0), (3, 0), (4, 0)]),
            path(g, &[(2, 0), (3, 0), (4, 0), (5, 0)]),
        ],
    };
    let sched = schedule(&[None; 2], 3, 3);
    let printed = Rules { rule4_nondet_only: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 3, printed, 0, 0);
    assert_eq!(f.verdict, Verdict::Secure, "{f:?}");
    assert_eq!(p.verdict, Verdict::Unknown, "{p:?}");
}

#[test]
fn reading_continuations_avoid_forbidden_cells() {
    // The only way for the defender's unknown future to come near the attacker is through
    // a free forbidden cell, which continuations never enter (SEMANTICS §1).
    let w = world(&["...#.", "##.f.", "#####", "....."]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(0, 0)]),
            path(g, &[(4, 1)]),
            path(g, &[(0, 3), (1, 3), (2, 3), (3, 3), (4, 3)]),
        ],
    };
    let sched = schedule(&[None, Some(1), None], 8, 4);
    let other = Rules { continuations_avoid_forbidden: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 8, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 8, other, 0, 0);
    assert_eq!(f.verdict, Verdict::Unknown, "{f:?}");
    assert_eq!(f.branch, Branch::NoObservationByHorizon);
    assert_eq!(p.verdict, Verdict::Secure, "{p:?}");
    assert_eq!(p.u_star, Some(5));
}

#[test]
fn rule1_announced_positions_are_deterministic() {
    // The announced defender walks away; only if its announced steps were ignored could it
    // stay close enough to observe the attacker.
    let w = world(&["........", "........", "........"]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(0, 1)]),
            path(g, &[(2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (7, 1)]),
        ],
    };
    let sched = schedule(&[None, None], 5, 5);
    let off = Rules { rule1: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 5, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 5, off, 0, 0);
    assert_eq!(f.verdict, Verdict::Unknown, "{f:?}");
    assert_eq!(p.verdict, Verdict::Secure, "{p:?}");
}

#[test]
fn rule2_unannounced_robots_follow_every_edge() {
    // (1,1) announcements: after s + 1 both robots may move; their reachable sets meet.
    let w = world(&["........", "........", "........"]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(0, 0)]),
            path(g, &[(3, 0)]),
            path(g, &[(7, 2), (6, 2), (7, 2)]),
        ],
    };
    let sched = schedule(&[Some(1), Some(1), None], 6, 2);
    let off = Rules { rule2: false, ..faithful() };
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 6, faithful(), 0, 0);
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 6, off, 0, 0);
    assert_eq!(f.verdict, Verdict::Secure, "{f:?}");
    assert_eq!(f.u_star, Some(2));
    assert_eq!(p.verdict, Verdict::Unknown, "{p:?}");
}

/// A pocket `P = (0,0)` whose exits are the announced robot `c`'s path and the attacker `e`
/// (who waits at (0,1), observing P through nothing but adjacency). Robot `d` becomes
/// unannounced at t = 2 while `c` sweeps the corridor into P: every cell of d's reachable
/// set in the corridor turns into a dead end, found one by one with restarts, so d's set
/// never reaches P and `e` is first observed by `c` at t = 5 — late enough for `e` to visit
/// the forbidden cell (0,3) and come back. Without the dead ends, d "observes" e at t = 3,
/// too early for the round trip.
fn restart_case() -> (World, Plan, Schedule) {
    let w = world(&[".....", ".#...", ".####", "F####"]);
    let g = &w.grid;
    let plan = Plan {
        paths: vec![
            path(g, &[(0, 1)]),
            path(g, &[(4, 0), (3, 0), (3, 0), (2, 0), (1, 0), (0, 0)]),
            path(g, &[(1, 0), (2, 0), (2, 1)]),
        ],
    };
    let sched = schedule(&[None, None, Some(1)], 5, 5);
    (w, plan, sched)
}

#[test]
fn conflict_restart_path_is_exercised() {
    let (w, plan, sched) = restart_case();
    let f = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 5, faithful(), 0, 0);
    assert_eq!(f.verdict, Verdict::Unknown, "{f:?}");
    assert_eq!(f.branch, Branch::AttackNotExcluded);
    assert_eq!(f.u_star, Some(5));
    // (P,4), ((1,0),3), (P,3), ((1,0),2): four dead ends, each found by its own restart.
    assert_eq!(f.restarts, 4, "{f:?}");
    assert_eq!(f.conflicts, 4, "{f:?}");
    let off = Rules { conflicts: false, ..faithful() };
    let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 5, off, 0, 0);
    assert_eq!(p.verdict, Verdict::Secure, "{p:?}");
    assert_eq!(p.u_star, Some(3));
}

#[test]
fn rule3_vertex_and_edge_conflicts_with_announced_robots() {
    let (w, plan, sched) = restart_case();
    for off in [
        Rules { rule3_vertex: false, ..faithful() },
        Rules { rule3_edge: false, ..faithful() },
    ] {
        let p = decide_with(&w, &plan, &sched, SensorModel::VonNeumann, 5, off, 0, 0);
        assert_eq!(p.verdict, Verdict::Secure, "{off:?}: {p:?}");
    }
}

#[test]
fn trace_reports_the_sets_at_u_star() {
    let (w, plan, sched) = restart_case();
    let p = Problem {
        grid: &w.grid,
        plan: &plan,
        schedule: &sched,
        forbidden: &w.forbidden,
        sensor: SensorModel::VonNeumann,
        horizon: 5,
    };
    let v = Verifier::new(p, Engine::Paper).unwrap();
    let t = v.trace(0, 0).unwrap();
    assert_eq!(t.attacker.len(), 6);
    let pocket = w.grid.cell(0, 0).unwrap();
    assert!(t.conflicts[4].contains(pocket) && t.conflicts[3].contains(pocket));
    assert!(t.defenders[5].contains(pocket), "c arrives in the pocket at t = 5");
    assert!(!t.defenders[3].contains(pocket) && !t.defenders[4].contains(pocket));
    let b = t.reach_forbidden.unwrap();
    assert!(b.contains(w.grid.cell(0, 1).unwrap()));
    let mut again = v.decide(0, 0).unwrap();
    again.elapsed_ns = t.decision.elapsed_ns;
    assert_eq!(t.decision, again);
}
