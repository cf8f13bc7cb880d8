//! Differential tests of [`Verifier::decide_memo`] (the paper engine's decisions reused or
//! resumed across rows, issue 16 item 3) against [`Verifier::decide_in`] from scratch: on
//! generated problems (several families and seeds, and planner instances) with horizons
//! `H = T + X` beyond the makespan, every decision of a sequence of rows at each `(a, s)`
//! (the uniform rows largest first as the synthesis asks them, random rows, one robot grown
//! at a time) must be the very same decision (every field but the timing). A memo with a
//! divergence time one step late (a test-only mutant) must be caught.

use crate::engine::{PaperDecision, PaperVariant, RowMemo, Verifier, Workspace};
use families::{generate, Family};
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use planner::rng::Rng;

/// One generated problem (without horizon).
pub(crate) struct Generated {
    pub label: String,
    pub grid: Grid,
    pub plan: Plan,
    pub forbidden: Forbidden,
    pub sensor: SensorModel,
    /// A schedule whose rows are asked too (first, then again after the uniform ones).
    pub schedule: Option<Schedule>,
}

/// The problems of the tests: small cases of several families (corridors and parked robots
/// give restarts and plan conflicts) and planner instances with longer plans.
pub(crate) fn corpus() -> Vec<Generated> {
    let mut out = Vec::new();
    for seed in 0..6u64 {
        for fam in [
            Family::Random,
            Family::PerRobot,
            Family::Parked,
            Family::Corridor,
            Family::Forced,
            Family::Scope,
        ] {
            let Ok(case) = generate(fam, seed) else {
                continue;
            };
            if case.scenario().is_err() || case.makespan() == 0 {
                continue;
            }
            out.push(Generated {
                label: format!("{} seed {seed}", fam.name()),
                grid: case.grid.clone(),
                plan: case.plan(),
                forbidden: case.forbidden(),
                sensor: case.sensor,
                schedule: None,
            });
        }
    }
    for seed in 0..4u64 {
        let Ok((inst, plan)) = planner::generate::random_instance_with_plan(9, 7, 8, 5, seed)
        else {
            continue;
        };
        if plan.makespan() == 0 {
            continue;
        }
        let obstacle = inst.grid.blocked().iter().next();
        let forbidden = match obstacle {
            Some(c) => Forbidden::single(&inst.grid, c),
            None => Forbidden::none(&inst.grid),
        };
        out.push(Generated {
            label: format!("planner seed {seed}"),
            grid: inst.grid.clone(),
            plan,
            forbidden,
            sensor: if seed % 2 == 0 {
                SensorModel::VonNeumann
            } else {
                SensorModel::Moore
            },
            schedule: None,
        });
    }
    // A hand-built decision with a conflict restart (rule 3's set `C`).
    let c = crate::tests::restart_case();
    out.push(Generated {
        label: "restart case".into(),
        grid: c.world.grid.clone(),
        plan: c.plan.clone(),
        forbidden: c.world.forbidden.clone(),
        sensor: SensorModel::VonNeumann,
        schedule: Some(c.sched.clone()),
    });
    out
}

/// The decision without its timing.
fn untimed(d: &PaperDecision) -> PaperDecision {
    PaperDecision {
        elapsed_ns: 0,
        ..d.clone()
    }
}

/// What [`compare_all`] saw.
#[derive(Default, Debug)]
struct Tally {
    decisions: usize,
    reused: usize,
    resumed: usize,
    with_restarts: usize,
    mismatches: usize,
}

/// The rows asked at `s`: the given schedule's row, the uniform ones largest first, the
/// given row again, alternating with itself with one robot shrunk, then grown one robot at
/// a time, random rows, then one robot grown at a time from the last random row.
fn rows(
    s: usize,
    h: usize,
    robots: usize,
    given: Option<&Schedule>,
    rng: &mut Rng,
) -> Vec<Vec<usize>> {
    let given: Vec<usize> = match given {
        Some(g) if s < g.num_times() => (0..robots).map(|i| g.horizon(i, s)).collect(),
        _ => Vec::new(),
    };
    let mut out: Vec<Vec<usize>> = vec![given.clone()];
    out.extend(
        (1..=h.saturating_sub(s).max(1))
            .rev()
            .map(|k| vec![s + 1 + k; robots]),
    );
    out.push(given.clone());
    // The given row with one robot shrunk, each after the given row itself (divergences
    // after its restarts), then grown one robot at a time.
    for i in 0..given.len() {
        if given[i] > s + 2 {
            let mut shrunk = given.clone();
            shrunk[i] -= 1;
            out.push(shrunk);
            out.push(given.clone());
        }
    }
    let mut grown = given;
    for i in 0..grown.len() {
        grown[i] = (grown[i] + 1).min(h + 1);
        out.push(grown.clone());
    }
    out.retain(|r| !r.is_empty());
    let hi = (h + 1).max(s + 2) as u64;
    let mut row = Vec::new();
    for _ in 0..6 {
        row = (0..robots)
            .map(|_| rng.range_inclusive((s + 2) as u64, hi) as usize)
            .collect();
        out.push(row.clone());
    }
    for _ in 0..8 {
        let i = rng.below(robots as u64) as usize;
        row[i] = (row[i] + 1).min(h + 1);
        out.push(row.clone());
    }
    out
}

/// The test-only mutants of [`RowMemo`].
#[derive(Copy, Clone, PartialEq, Eq)]
enum Mutant {
    None,
    LateDivergence,
    IgnoreConflicts,
}

/// Every decision of [`rows`] at every `(a, s)` of every problem and `H = T + X`, by memo
/// (with and without arrays) and from scratch.
fn compare_all(mutant: Mutant) -> Tally {
    let mut tally = Tally::default();
    let mut rng = Rng::new(16);
    for g in corpus() {
        let t = g.plan.makespan();
        let robots = g.plan.num_robots();
        for extra in [0, 2, 9] {
            let h = t + extra;
            let placeholder = Schedule::full(robots, h + 1, h);
            let view = instances::ProblemView {
                grid: &g.grid,
                plan: &g.plan,
                schedule: &placeholder,
                forbidden: &g.forbidden,
                sensor: g.sensor,
                horizon: h,
                detection: instances::Detection::CoObservation,
            };
            for engine in [PaperVariant::Paper, PaperVariant::PaperReach] {
                let v = Verifier::new(view, engine).unwrap();
                let mut ws = Workspace::new(&g.grid);
                let mut shared = Workspace::new(&g.grid);
                for s in v.decision_times() {
                    let asked = rows(s, h, robots, g.schedule.as_ref(), &mut rng);
                    for a in 0..robots {
                        let mut memos = [RowMemo::new(&g.grid, true), RowMemo::new(&g.grid, false)];
                        for m in &mut memos {
                            m.mutant_late_divergence = mutant == Mutant::LateDivergence;
                            m.mutant_ignore_conflicts = mutant == Mutant::IgnoreConflicts;
                        }
                        for row in &asked {
                            let mut slab = v.slab_with(s, row);
                            let reference = untimed(&v.decide_in(a, &mut slab, &mut ws));
                            tally.decisions += 1;
                            tally.with_restarts += usize::from(reference.restarts > 0);
                            for m in &mut memos {
                                let before = m.resumed;
                                let (d, computed) = v.decide_memo(a, &mut slab, m, &mut shared);
                                tally.reused += usize::from(!computed);
                                tally.resumed += m.resumed - before;
                                if untimed(&d) != reference {
                                    tally.mismatches += 1;
                                    assert!(
                                        mutant != Mutant::None,
                                        "{} H = {h} ({engine}), a = {a}, s = {s}, row {row:?}: memo {d:?}, from scratch {reference:?}",
                                        g.label
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    tally
}

#[test]
fn memo_decisions_equal_decisions_from_scratch() {
    let tally = compare_all(Mutant::None);
    println!("{tally:?}");
    // The comparison covers every path: whole reuse, resumed runs, and runs with restarts.
    assert!(tally.reused > 1000, "{tally:?}");
    assert!(tally.resumed > 1000, "{tally:?}");
    assert!(tally.with_restarts > 0, "{tally:?}");
}

#[test]
fn memo_with_a_late_divergence_time_is_caught() {
    let tally = compare_all(Mutant::LateDivergence);
    println!("{tally:?}");
    assert!(tally.mismatches > 0, "{tally:?}");
}

#[test]
fn memo_that_resumes_past_a_conflict_is_caught() {
    let tally = compare_all(Mutant::IgnoreConflicts);
    println!("{tally:?}");
    assert!(tally.mismatches > 0, "{tally:?}");
}
