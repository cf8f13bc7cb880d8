//! Hand-built scenarios whose answers are known by construction, and one test per rule and
//! per reading: each runs the faithful engine and the variant without the rule (or with the
//! other reading) and expects different answers, so that removing the rule fails the test.

use crate::engine::{Branch, PaperDecision, PaperVariant, PaperVerdict, Problem, Rules, Verifier};
use instances::Cell;
use instances::Forbidden;
use instances::ForbiddenZone;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;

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
                    zones.push(ForbiddenZone {
                        x: x as i64,
                        y: y as i64,
                        from: None,
                        until: None,
                    });
                }
                'f' => zones.push(ForbiddenZone {
                    x: x as i64,
                    y: y as i64,
                    from: None,
                    until: None,
                }),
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

/// One path per robot, from `(x, y)` lists (SEMANTICS §1: a plan is a path per robot).
pub(crate) fn plan_of(g: &Grid, paths: &[&[(i64, i64)]]) -> Plan {
    Plan {
        paths: paths.iter().map(|xy| path(g, xy)).collect(),
    }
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

/// The problem of a test world with that plan, schedule, sensor and horizon.
fn problem<'a>(
    w: &'a World,
    plan: &'a Plan,
    schedule: &'a Schedule,
    sensor: SensorModel,
    horizon: usize,
) -> Problem<'a> {
    Problem {
        grid: &w.grid,
        plan,
        schedule,
        forbidden: &w.forbidden,
        sensor,
        horizon,
        detection: instances::Detection::CoObservation,
    }
}

/// Decides `(a, s)` of `p` under `rules` (the paper engine).
pub(crate) fn decide_with(p: Problem<'_>, rules: Rules, a: usize, s: usize) -> PaperDecision {
    let v = Verifier::with_rules(p, PaperVariant::Paper, rules).unwrap();
    let mut slab = v.slab(s);
    let mut ws = v.workspace();
    v.decide_in(a, &mut slab, &mut ws)
}

fn faithful() -> Rules {
    Rules::FAITHFUL
}

/// The faithful rules with the one switch that `off` turns off (the variant a test compares
/// the faithful engine with).
fn switched(off: impl FnOnce(&mut Rules)) -> Rules {
    let mut rules = faithful();
    off(&mut rules);
    rules
}

/// The decision at `(a = 0, s)` under the faithful rules and a von Neumann sensor.
fn faithful_vn(
    w: &World,
    plan: &Plan,
    sched: &Schedule,
    horizon: usize,
    s: usize,
) -> PaperDecision {
    decide_with(
        problem(w, plan, sched, SensorModel::VonNeumann, horizon),
        faithful(),
        0,
        s,
    )
}

/// The decision at `(a = 0, s = 0)` under the faithful rules and under `other` (one
/// reading or rule switched), for the tests that show what a reading changes.
fn faithful_vs(
    w: &World,
    plan: &Plan,
    sched: &Schedule,
    sensor: SensorModel,
    horizon: usize,
    other: Rules,
) -> (PaperDecision, PaperDecision) {
    let f = decide_with(problem(w, plan, sched, sensor, horizon), faithful(), 0, 0);
    let p = decide_with(problem(w, plan, sched, sensor, horizon), other, 0, 0);
    (f, p)
}

/// The attacker waits next to an opened forbidden cell; the only other robot walks up and
/// becomes adjacent at t = 4. Under the whole plan announced the attacker can step into the
/// forbidden cell and be back before the observation, so s = 0..2 are not secure; at s = 3
/// one step is too short for the round trip.
fn approach_case() -> (World, Plan) {
    let w = world(&[".......", "F......", "......."]);
    let plan = plan_of(
        &w.grid,
        &[&[(1, 1)], &[(6, 1), (5, 1), (4, 1), (3, 1), (2, 1)]],
    );
    (w, plan)
}

#[test]
fn isolated_attacker_next_to_forbidden_cell_is_not_secure() {
    // Nobody ever comes near: no possible observation by H, so Unknown at every s.
    let w = world(&[".......", "F......", ".......", "......."]);
    let plan = plan_of(&w.grid, &[&[(1, 1)], &[(6, 3), (5, 3), (6, 3), (5, 3)]]);
    let sched = schedule(&[None, None], 3, 3);
    for s in 0..3 {
        let d = faithful_vn(&w, &plan, &sched, 3, s);
        assert_eq!(d.verdict, PaperVerdict::Unknown, "s = {s}: {d:?}");
        assert_eq!(d.branch, Branch::NoObservationByHorizon);
    }
    // With a later observation: the round trip through the forbidden cell fits before it.
    let (w, plan) = approach_case();
    let sched = schedule(&[None, None], 4, 4);
    let verdicts: Vec<_> = (0..4)
        .map(|s| faithful_vn(&w, &plan, &sched, 4, s))
        .collect();
    for d in &verdicts[..3] {
        assert_eq!(d.verdict, PaperVerdict::Unknown, "{d:?}");
        assert_eq!(d.branch, Branch::AttackNotExcluded);
        assert_eq!(d.u_star, Some(4));
        assert_eq!(d.q_set, vec![w.grid.cell(1, 1).unwrap()]);
    }
    assert_eq!(
        verdicts[3].verdict,
        PaperVerdict::Secure,
        "{:?}",
        verdicts[3]
    );
}

#[test]
fn time_windows_of_forbidden_cells_are_honoured() {
    // The forbidden cell of the approach case is forbidden only at t = 1: from s = 0 the
    // attacker can be there at t = 1 and back before the observation at t = 4; from s = 1
    // it reaches the cell at t = 2 at the earliest, when it is not forbidden.
    let (mut w, plan) = approach_case();
    let windowed = |from, until| {
        Forbidden::new(
            &w.grid,
            &[ForbiddenZone {
                x: 0,
                y: 1,
                from: Some(from),
                until: Some(until),
            }],
        )
        .unwrap()
    };
    let sched = schedule(&[None, None], 4, 4);
    let always = faithful_vn(&w, &plan, &sched, 4, 1);
    assert_eq!(always.verdict, PaperVerdict::Unknown);
    w.forbidden = windowed(1, 1);
    let d0 = faithful_vn(&w, &plan, &sched, 4, 0);
    let d1 = faithful_vn(&w, &plan, &sched, 4, 1);
    assert_eq!(d0.verdict, PaperVerdict::Unknown, "{d0:?}");
    assert_eq!(d1.verdict, PaperVerdict::Secure, "{d1:?}");
    assert!(!d1.forbidden_reachable);
}

#[test]
fn reading_attack_exists_masks_open_interval_only() {
    // Printed loop masks u* too: then q ∈ Q is never in B and every answer is Secure.
    let (w, plan) = approach_case();
    let sched = schedule(&[None, None], 4, 4);
    let printed = switched(|r| r.mask_open_interval = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 4, printed);
    assert_eq!(f.verdict, PaperVerdict::Unknown);
    assert_eq!(p.verdict, PaperVerdict::Secure);
}

/// The attacker stands between two announced robots that see it at every step.
fn boxed_case() -> (World, Plan) {
    let w = world(&[".....", "..F..", ".....", "....."]);
    let plan = plan_of(
        &w.grid,
        &[
            &[(2, 2)],
            &[(1, 2)],
            &[(3, 2)],
            &[(4, 0), (3, 0), (4, 0), (3, 0)],
        ],
    );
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
            let d = faithful_vn(&w, &plan, &sched, 3, s);
            assert_eq!(d.verdict, PaperVerdict::Secure, "{d:?}");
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
    let printed = switched(|r| r.stop_at_first_observation = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 3, printed);
    assert_eq!(f.verdict, PaperVerdict::Secure);
    assert_eq!(p.verdict, PaperVerdict::Unknown);
}

#[test]
fn reading_q_uses_sensor_neighbourhood() {
    // Moore sensor, the only observer is diagonal: N_S sees it, N_G does not.
    let w = world(&["......", "......", "......", "......"]);
    let plan = plan_of(&w.grid, &[&[(1, 1)], &[(2, 2)], &[(5, 3), (5, 2), (5, 3)]]);
    let sched = schedule(&[None; 3], 2, 2);
    let printed = switched(|r| r.q_uses_sensor = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::Moore, 2, printed);
    assert_eq!(f.verdict, PaperVerdict::Secure, "{f:?}");
    assert_eq!(p.verdict, PaperVerdict::Unknown, "{p:?}");
    assert!(p.q_set.is_empty());
}

#[test]
fn reading_rule4_only_between_nondeterministic_movers() {
    // The attacker follows an announced robot along a corridor (following is allowed).
    // The printed line 6 removes X^{R∖a}_u of every robot from X^a_{u+1}, emptying the
    // attacker's announced position, so nothing is ever observed.
    let w = world(&["........", "########"]);
    let plan = plan_of(
        &w.grid,
        &[
            &[(1, 0), (2, 0), (3, 0), (4, 0)],
            &[(2, 0), (3, 0), (4, 0), (5, 0)],
        ],
    );
    let sched = schedule(&[None; 2], 3, 3);
    let printed = switched(|r| r.rule4_nondet_only = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 3, printed);
    assert_eq!(f.verdict, PaperVerdict::Secure, "{f:?}");
    assert_eq!(p.verdict, PaperVerdict::Unknown, "{p:?}");
}

#[test]
fn reading_continuations_avoid_forbidden_cells() {
    // The only way for the defender's unknown future to come near the attacker is through
    // a free forbidden cell, which continuations never enter (SEMANTICS §1).
    let w = world(&["...#.", "##.f.", "#####", "....."]);
    let plan = plan_of(
        &w.grid,
        &[
            &[(0, 0)],
            &[(4, 1)],
            &[(0, 3), (1, 3), (2, 3), (3, 3), (4, 3)],
        ],
    );
    let sched = schedule(&[None, Some(1), None], 8, 4);
    let other = switched(|r| r.continuations_avoid_forbidden = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 8, other);
    assert_eq!(f.verdict, PaperVerdict::Unknown, "{f:?}");
    assert_eq!(f.branch, Branch::NoObservationByHorizon);
    assert_eq!(p.verdict, PaperVerdict::Secure, "{p:?}");
    assert_eq!(p.u_star, Some(5));
}

#[test]
fn rule1_announced_positions_are_deterministic() {
    // The announced defender walks away; only if its announced steps were ignored could it
    // stay close enough to observe the attacker.
    let w = world(&["........", "........", "........"]);
    let plan = plan_of(
        &w.grid,
        &[&[(0, 1)], &[(2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (7, 1)]],
    );
    let sched = schedule(&[None, None], 5, 5);
    let off = switched(|r| r.rule1 = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 5, off);
    assert_eq!(f.verdict, PaperVerdict::Unknown, "{f:?}");
    assert_eq!(p.verdict, PaperVerdict::Secure, "{p:?}");
}

#[test]
fn rule2_unannounced_robots_follow_every_edge() {
    // (1,1) announcements: after s + 1 both robots may move; their reachable sets meet.
    let w = world(&["........", "........", "........"]);
    let plan = plan_of(&w.grid, &[&[(0, 0)], &[(3, 0)], &[(7, 2), (6, 2), (7, 2)]]);
    let sched = schedule(&[Some(1), Some(1), None], 6, 2);
    let off = switched(|r| r.rule2 = false);
    let (f, p) = faithful_vs(&w, &plan, &sched, SensorModel::VonNeumann, 6, off);
    assert_eq!(f.verdict, PaperVerdict::Secure, "{f:?}");
    assert_eq!(f.u_star, Some(2));
    assert_eq!(p.verdict, PaperVerdict::Unknown, "{p:?}");
}

/// A case found by `search_distinguishing_cases` (seeded generator output, written out so
/// that it does not depend on the generator): `W x H` grid, obstacles, one forbidden cell,
/// paths, per-robot lookahead `k` (`h_i(s) = s + 1 + k`), horizon `H = T + 2`.
pub(crate) struct Case {
    pub(crate) world: World,
    pub(crate) plan: Plan,
    pub(crate) sched: Schedule,
    pub(crate) horizon: usize,
}

fn case(
    w: u32,
    h: u32,
    obstacles: &[(u32, u32)],
    forb: (i64, i64),
    paths: &[&[(i64, i64)]],
    ks: &[usize],
) -> Case {
    let grid = Grid::with_obstacles(w, h, obstacles);
    let forbidden = Forbidden::new(
        &grid,
        &[ForbiddenZone {
            x: forb.0,
            y: forb.1,
            from: None,
            until: None,
        }],
    )
    .unwrap();
    let plan = plan_of(&grid, paths);
    let horizon = plan.makespan() + 2;
    let looks: Vec<Option<usize>> = ks.iter().map(|&k| Some(k)).collect();
    let sched = schedule(&looks, horizon, horizon);
    Case {
        world: World { grid, forbidden },
        plan,
        sched,
        horizon,
    }
}

impl Case {
    /// The decisions at `(a, s)` under the faithful rules and under `other`.
    fn compare(&self, other: Rules, a: usize, s: usize) -> (PaperDecision, PaperDecision) {
        (self.decide(faithful(), a, s), self.decide(other, a, s))
    }

    /// Asserts the verdicts at `(a, s)`: `want[0]` under the faithful rules, `want[1]` with
    /// the one switch that `off` turns off ([`switched`]).
    fn expect_verdicts(
        &self,
        off: impl FnOnce(&mut Rules),
        a: usize,
        s: usize,
        want: [PaperVerdict; 2],
    ) {
        let other = switched(off);
        let (f, p) = self.compare(other, a, s);
        assert_eq!(f.verdict, want[0], "faithful: {f:?}");
        assert_eq!(p.verdict, want[1], "{other:?}: {p:?}");
    }

    fn decide(&self, rules: Rules, a: usize, s: usize) -> PaperDecision {
        decide_with(
            problem(
                &self.world,
                &self.plan,
                &self.sched,
                SensorModel::VonNeumann,
                self.horizon,
            ),
            rules,
            a,
            s,
        )
    }

    fn trace(&self, rules: Rules, a: usize, s: usize) -> crate::engine::Trace {
        let p = problem(
            &self.world,
            &self.plan,
            &self.sched,
            SensorModel::VonNeumann,
            self.horizon,
        );
        Verifier::with_rules(p, PaperVariant::Paper, rules)
            .unwrap()
            .trace(a, s)
            .unwrap()
    }
}

/// Robot 2 becomes unannounced while announced robots close in: one cell of its
/// reachable set has no successor, is put into `C`, and the step is redone.
pub(crate) fn restart_case() -> Case {
    case(
        6,
        3,
        &[(0, 0), (5, 0), (2, 1), (4, 2)],
        (5, 0),
        &[
            &[(2, 0), (3, 0), (4, 0)],
            &[
                (3, 1),
                (3, 1),
                (3, 0),
                (2, 0),
                (1, 0),
                (1, 1),
                (1, 2),
                (2, 2),
                (3, 2),
                (3, 1),
            ],
            &[
                (1, 1),
                (1, 2),
                (2, 2),
                (3, 2),
                (3, 1),
                (4, 1),
                (5, 1),
                (5, 2),
            ],
            &[
                (0, 2),
                (0, 1),
                (1, 1),
                (1, 0),
                (1, 1),
                (0, 1),
                (1, 1),
                (1, 0),
                (2, 0),
            ],
            &[(4, 0), (4, 1), (3, 1), (3, 0)],
        ],
        &[1, 3, 3, 3, 1],
    )
}

#[test]
fn conflict_restart_path_is_exercised() {
    let c = restart_case();
    let f = c.decide(faithful(), 2, 0);
    assert_eq!((f.restarts, f.conflicts), (1, 1), "{f:?}");
    assert_eq!(f.verdict, PaperVerdict::Secure, "{f:?}");
    let t = c.trace(faithful(), 2, 0);
    let (o, cell) = t
        .conflicts
        .iter()
        .enumerate()
        .find_map(|(o, cs)| cs.first().map(|x| (o, x)))
        .expect("one conflict");
    assert!(!t.attacker[o].contains(cell) && !t.defenders[o].contains(cell));
    // Without the conflict set the dead end stays in the reachable sets.
    let off = switched(|r| r.conflicts = false);
    let p = c.trace(off, 2, 0);
    assert_eq!(p.decision.restarts, 0);
    assert!(p.attacker[o].contains(cell) || p.defenders[o].contains(cell));
}

/// Tests that turning off one rule (`off`, see [`switched`]) changes the verdict at `(a, s)`
/// of a case: `want[0]` under the faithful rules, `want[1]` with the rule off. One row per
/// test: `name: case, off |r| switch, at (a, s), want;`.
macro_rules! rule_matters {
    ($($name:ident: $case:expr, off $off:expr, at ($a:expr, $s:expr), $want:expr;)*) => {
        $(
            #[test]
            fn $name() {
                $case.expect_verdicts($off, $a, $s, $want);
            }
        )*
    };
}

rule_matters! {
    rule3_vertex_conflicts_with_announced_robots: case(
        5,
        4,
        &[(1, 0), (3, 0), (3, 2), (0, 3), (4, 3)],
        (0, 3),
        &[
            &[(0, 1), (0, 2)],
            &[(2, 0), (2, 1), (1, 1), (1, 2), (2, 2)],
            &[(4, 1), (3, 1)],
            &[(1, 3), (1, 3), (2, 3)],
            &[(3, 3), (2, 3), (2, 2), (2, 1), (2, 0)],
        ],
        &[1, 3, 1, 3, 2],
    ), off |r| r.rule3_vertex = false, at (0, 1), [PaperVerdict::Unknown, PaperVerdict::Secure];

    rule3_edge_conflicts_with_announced_moves: case(
        4,
        4,
        &[(2, 0), (1, 1), (2, 3)],
        (2, 0),
        &[
            &[(1, 2), (1, 2), (1, 2), (1, 3), (1, 3), (1, 2), (2, 2), (2, 1), (3, 1), (3, 0)],
            &[(0, 2), (0, 3), (0, 2), (0, 3), (0, 3), (1, 3)],
            &[(3, 0), (3, 1), (3, 2), (2, 2), (1, 2), (0, 2)],
            &[(3, 3), (3, 2), (2, 2), (1, 2), (0, 2), (0, 1)],
            &[(3, 2), (2, 2), (2, 1), (3, 1), (3, 2)],
        ],
        &[3, 3, 3, 1, 3],
    ), off |r| r.rule3_edge = false, at (4, 2), [PaperVerdict::Unknown, PaperVerdict::Secure];

    rule5_others_avoid_the_attackers_cells:
        rule5_case(), off |r| r.rule5 = false, at (1, 2), [PaperVerdict::Secure, PaperVerdict::Unknown];
}

fn rule5_case() -> Case {
    case(
        6,
        3,
        &[(0, 1)],
        (0, 1),
        &[
            &[(2, 2), (2, 1), (2, 0), (3, 0), (4, 0), (5, 0)],
            &[(3, 1), (3, 1), (2, 1), (1, 1)],
        ],
        &[3, 2],
    )
}

#[test]
fn rules_4_and_6_are_no_ops_after_the_others() {
    // Documented in the crate docs (readings R8, R9): rule 4 can only remove a cell next to
    // an already possible observation, and rule 6 nothing after rule 5. Checked on every
    // (a, s) of two cases, and rule 6 does act once rule 5 is off.
    let off5 = switched(|r| r.rule5 = false);
    let mut differs_without_5 = false;
    for c in [restart_case(), rule5_case()] {
        for a in 0..c.plan.num_robots() {
            for s in 0..c.plan.makespan() {
                let f = c.trace(faithful(), a, s);
                for r in [switched(|r| r.rule4 = false), switched(|r| r.rule6 = false)] {
                    let t = c.trace(r, a, s);
                    assert_eq!(t.attacker, f.attacker, "a {a} s {s} {r:?}");
                    assert_eq!(t.defenders, f.defenders, "a {a} s {s} {r:?}");
                }
                let t5 = c.trace(off5, a, s);
                let t56 = c.trace(
                    Rules {
                        rule6: false,
                        ..off5
                    },
                    a,
                    s,
                );
                differs_without_5 |= t5.attacker != t56.attacker;
            }
        }
    }
    assert!(differs_without_5, "rule 6 acts when rule 5 is off");
}

/// Search helper (run by hand with `--ignored --nocapture`): random small scenarios where a
/// rule switch changes a verdict. Used to find the hand-coded cases above.
#[test]
#[ignore]
fn search_distinguishing_cases() {
    use families::lookahead::lookahead_case;
    let variants = [
        ("conflicts", switched(|r| r.conflicts = false)),
        ("rule5", switched(|r| r.rule5 = false)),
        ("rule3_vertex", switched(|r| r.rule3_vertex = false)),
        ("rule3_edge", switched(|r| r.rule3_edge = false)),
    ];
    let mut found = [0usize; 4];
    let mut restarts_seen = 0;
    for seed in 0..3000u64 {
        let Some(case) = lookahead_case(seed) else {
            continue;
        };
        let (inst, plan, sched, hz) = (&case.instance, &case.plan, &case.schedule, case.horizon);
        let (w, h) = (inst.grid.width(), inst.grid.height());
        let t = plan.makespan();
        let wd = World {
            grid: inst.grid.clone(),
            forbidden: case.forbidden.clone(),
        };
        for a in 0..inst.agents.len() {
            for s in 0..t {
                let base = decide_with(
                    problem(&wd, plan, sched, SensorModel::VonNeumann, hz),
                    faithful(),
                    a,
                    s,
                );
                if base.restarts > 0 && restarts_seen < 0 {
                    restarts_seen += 1;
                    println!("RESTART seed {seed} a {a} s {s}: {base:?}\n grid {w}x{h} {:?}\n plan {:?}\n sched {:?}\n forb {:?}", inst.grid.obstacles(), plan.paths.iter().map(|p| p.iter().map(|&c| inst.grid.xy(c)).collect::<Vec<_>>()).collect::<Vec<_>>(), sched.horizons.iter().map(|r| r[0]).collect::<Vec<_>>(), wd.forbidden.zones());
                }
                for (k, (name, r)) in variants.iter().enumerate() {
                    let d = decide_with(
                        problem(&wd, plan, sched, SensorModel::VonNeumann, hz),
                        *r,
                        a,
                        s,
                    );
                    if d.verdict != base.verdict && found[k] < 2 {
                        found[k] += 1;
                        println!("{name} seed {seed} a {a} s {s}: {base:?} vs {d:?}\n grid {w}x{h} {:?}\n plan {:?}\n sched {:?}\n forb {:?}", inst.grid.obstacles(), plan.paths.iter().map(|p| p.iter().map(|&c| inst.grid.xy(c)).collect::<Vec<_>>()).collect::<Vec<_>>(), sched.horizons.iter().map(|r| r[0]).collect::<Vec<_>>(), wd.forbidden.zones());
                    }
                }
            }
        }
    }
    println!("found {found:?}");
}

fn decide_engine(
    w: &World,
    plan: &Plan,
    sched: &Schedule,
    horizon: usize,
    engine: PaperVariant,
    a: usize,
    s: usize,
) -> PaperDecision {
    let p = problem(w, plan, sched, SensorModel::VonNeumann, horizon);
    Verifier::new(p, engine).unwrap().decide(a, s).unwrap()
}

/// `paper-reach` answers `Secure` exactly where the forbidden cell is out of the attacker's
/// reach by `H`, and agrees with `paper` everywhere else (here: the lone attacker that
/// nobody observes, once next to the forbidden cell and once too far from it).
#[test]
fn paper_reach_shortcut_only_where_forbidden_cell_is_out_of_reach() {
    // Forbidden obstacle at (0,1); the attacker at (6,1) is 6 steps away; H = 3.
    let w = world(&[".......", "F......", ".......", "......."]);
    let g = &w.grid;
    let far = Plan {
        paths: vec![
            path(g, &[(6, 1)]),
            path(g, &[(0, 3), (1, 3), (0, 3), (1, 3)]),
        ],
    };
    let sched = schedule(&[None, None], 3, 3);
    for s in 0..3 {
        let paper = decide_engine(&w, &far, &sched, 3, PaperVariant::Paper, 0, s);
        let reach = decide_engine(&w, &far, &sched, 3, PaperVariant::PaperReach, 0, s);
        assert_eq!(paper.verdict, PaperVerdict::Unknown, "s = {s}: {paper:?}");
        assert_eq!(paper.branch, Branch::NoObservationByHorizon);
        assert_eq!(reach.verdict, PaperVerdict::Secure, "s = {s}: {reach:?}");
        assert_eq!(reach.branch, Branch::ForbiddenUnreachable);
    }
    // Next to the forbidden cell (1 step): reachable, so both engines give the same Unknown.
    let near = Plan {
        paths: vec![
            path(g, &[(1, 1)]),
            path(g, &[(6, 3), (5, 3), (6, 3), (5, 3)]),
        ],
    };
    for s in 0..3 {
        let paper = decide_engine(&w, &near, &sched, 3, PaperVariant::Paper, 0, s);
        let mut reach = decide_engine(&w, &near, &sched, 3, PaperVariant::PaperReach, 0, s);
        reach.elapsed_ns = paper.elapsed_ns;
        assert_eq!(paper, reach, "s = {s}");
    }
    // A time window that closes before the attacker can arrive: unreachable at a forbidden time.
    let mut w2 = world(&[".......", ".......", ".......", "......."]);
    w2.forbidden = Forbidden::new(
        &w2.grid,
        &[ForbiddenZone {
            x: 0,
            y: 1,
            from: None,
            until: Some(2),
        }],
    )
    .unwrap();
    let g2 = &w2.grid;
    let plan = Plan {
        paths: vec![
            path(g2, &[(3, 1)]),
            path(g2, &[(6, 3), (5, 3), (6, 3), (5, 3), (6, 3)]),
        ],
    };
    let sched = schedule(&[None, None], 4, 4);
    // From (3,1) the cell (0,1) is 3 steps away: at s = 0 arrival t = 3 > until = 2.
    let d = decide_engine(&w2, &plan, &sched, 4, PaperVariant::PaperReach, 0, 0);
    assert_eq!(d.branch, Branch::ForbiddenUnreachable, "{d:?}");
    let zones_always = world(&[".......", "f......", ".......", "......."]);
    let d = decide_engine(
        &zones_always,
        &plan,
        &sched,
        4,
        PaperVariant::PaperReach,
        0,
        0,
    );
    assert_ne!(d.branch, Branch::ForbiddenUnreachable, "{d:?}");
}

/// Branch names in records are their serde form; their labels (tables, titles) are
/// readable words, not the variants' Debug names (issue 10, item 14).
#[test]
fn branch_and_mode_names_are_their_serde_forms_and_labels_are_readable() {
    for b in Branch::ALL {
        let text = serde_yaml_ng::to_string(&b).unwrap();
        assert_eq!(text.trim(), b.name(), "{b:?}");
        let label = b.to_string();
        assert!(!label.contains(&format!("{b:?}")), "{label}");
        assert!(!label.contains('-') && !label.is_empty(), "{label}");
    }
    for v in [PaperVerdict::Secure, PaperVerdict::Unknown] {
        assert_eq!(serde_yaml_ng::to_string(&v).unwrap().trim(), v.to_string());
    }
    use crate::announce::Mode;
    for m in [Mode::Uniform, Mode::PerRobot] {
        assert_eq!(serde_yaml_ng::to_string(&m).unwrap().trim(), m.to_string());
        assert_eq!(m.to_string().parse::<Mode>(), Ok(m));
    }
    assert!("PerRobot".parse::<Mode>().is_err());
}
