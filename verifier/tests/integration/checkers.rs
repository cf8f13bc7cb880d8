//! Differential tests of the two trusted checkers (issue 16, item 1): the bitset checker
//! (`checker::bitset`) against the reference (`checker::SecureChecker`).
//! They must agree (accept or reject) on every question asked:
//! - the plan alone and the empty certificate at every `(a, s)`;
//! - every certificate the certified engine produces, with and without each witness;
//! - random single-robot deviations after the announced prefix (valid or not), alone and
//!   with the plan; and corrupted ones.
//!
//! A third judge, a bitset checker built for another forbidden zone and moved to this one
//! ([`BitsetChecker::with_forbidden`]), must give the same answers too; moved to a zone
//! the plan stands on, it must refuse with the same error as one built for that zone.
//!
//! On generated problems (several families and seeds) and, when `../shared/benchmark`
//! exists, on benchmark plans (skipped with a printed reason otherwise).

use checker::bitset::{BitsetChecker, DeltaContinuation, Deviation};
use checker::SecureChecker;
use families::{generate, Family};
use instances::Cell;
use instances::Engine;
use instances::Forbidden;
use instances::Outcome;
use instances::ProblemView;
use instances::Schedule;
use planner::rng::Rng;
use std::path::PathBuf;
use verifier::CertifiedEngine;

/// Counts of the questions both checkers answered.
#[derive(Default, Debug)]
struct Tally {
    questions: usize,
    accepted: usize,
    certificates: usize,
    /// Questions the moved checker answered too.
    moved: usize,
}

/// The two checkers of one problem, and its padded plan.
struct Judges {
    bits: BitsetChecker,
    reference: SecureChecker,
    /// Built for another zone, then moved to this one (when the grid has another).
    moved: Option<BitsetChecker>,
    x: Vec<Vec<Cell>>,
}

/// One question: is `{x} (if plan) ∪ ws` a certificate of `(a, s)` with horizons `row`?
struct Question<'q> {
    a: usize,
    s: usize,
    row: &'q [usize],
    plan: bool,
    ws: &'q [DeltaContinuation],
    what: &'static str,
}

impl Judges {
    /// Asks both checkers and asserts that they agree.
    fn ask(&self, q: &Question<'_>, tally: &mut Tally) {
        let fast = self.bits.check(q.a, q.s, q.row, q.plan, q.ws);
        let full: Vec<Vec<Vec<Cell>>> = q.ws.iter().map(|w| w.to_full(&self.x)).collect();
        let slow = self
            .reference
            .check_with_plan(q.a, q.s, q.row, q.plan, &full);
        assert_eq!(
            fast.is_ok(),
            slow.is_ok(),
            "{} at (a = {}, s = {}), plan = {}, {} witnesses: bitset {fast:?}, reference {slow:?}",
            q.what,
            q.a,
            q.s,
            q.plan,
            q.ws.len()
        );
        if let Some(moved) = &self.moved {
            let again = moved.check(q.a, q.s, q.row, q.plan, q.ws);
            assert_eq!(
                fast.is_ok(),
                again.is_ok(),
                "{} at (a = {}, s = {}): built {fast:?}, moved {again:?}",
                q.what,
                q.a,
                q.s
            );
            tally.moved += 1;
        }
        tally.questions += 1;
        tally.accepted += usize::from(fast.is_ok());
    }
}

/// A random deviation of robot `r` from `from` on: a random walk over free cells (waits
/// included), or with probability 1/4 a jump somewhere (invalid).
fn random_deviation(view: &ProblemView<'_>, rng: &mut Rng, r: usize, from: usize) -> Deviation {
    let g = view.grid;
    let h = view.horizon;
    let mut c = view.plan.at(r, from - 1);
    let free: Vec<Cell> = g.free().iter().collect();
    let jump = rng.chance(1, 4);
    let mut path = Vec::with_capacity(h + 1 - from);
    for t in from..=h {
        if jump && t == from {
            c = *rng.choose(&free).expect("a free cell");
        } else {
            let moves: Vec<Cell> = g.moves(c).filter(|&d| g.is_free(d)).collect();
            if let Some(&d) = rng.choose(&moves) {
                c = d;
            }
        }
        path.push(c);
    }
    Deviation {
        robot: r,
        from,
        path,
    }
}

/// Every question of the module docs on one problem (`seed`: the random deviations).
fn compare(view: ProblemView<'_>, seed: u64, tally: &mut Tally) {
    let st = view.statement(0, 0);
    let (Ok(bits), Ok(reference)) = (BitsetChecker::new(&st), SecureChecker::new(&st)) else {
        return;
    };
    let g = view.grid;
    let zones = view.forbidden.to_zones(g);
    // another zone: the first obstacle not forbidden here, opened as the forbidden cell
    let moved = g
        .blocked()
        .iter()
        .find(|&c| !view.forbidden.ever().contains(c))
        .map(|c| {
            let other = Forbidden::single(g, c);
            let built = BitsetChecker::new(
                &ProblemView {
                    forbidden: &other,
                    ..view
                }
                .statement(0, 0),
            )
            .expect("the plan avoids obstacles");
            built
                .with_forbidden(&zones)
                .expect("the zone the checker was built for")
        });
    // a zone the plan stands on: refused the same way by both
    let first = view.plan.at(0, 0);
    let (x0, y0) = g.xy(first);
    let on_plan = [hola_core::zones::ForbiddenZone {
        x: i64::from(x0),
        y: i64::from(y0),
        from: None,
        until: None,
    }];
    let refused = BitsetChecker::new(&checker::Statement {
        forbidden: on_plan.to_vec(),
        ..st.clone()
    });
    let moved_there = bits.with_forbidden(&on_plan);
    match (refused, moved_there) {
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        (a, b) => panic!(
            "a zone under robot #0 at t = 0: built {:?}, moved {:?}",
            a.err(),
            b.err()
        ),
    }
    let judges = Judges {
        bits,
        reference,
        moved,
        x: view.padded_plan(),
    };
    let engine = CertifiedEngine::default();
    let Ok(session) = engine.prepare(view) else {
        return;
    };
    let mut rng = Rng::new(seed);
    let n = view.robots();
    for a in 0..n {
        for s in view.decision_times() {
            let row = view.horizons(s);
            let fixed = view.fixed(s);
            judges.ask(
                &Question {
                    a,
                    s,
                    row: &row,
                    plan: true,
                    ws: &[],
                    what: "plan alone",
                },
                tally,
            );
            judges.ask(
                &Question {
                    a,
                    s,
                    row: &row,
                    plan: false,
                    ws: &[],
                    what: "no continuation",
                },
                tally,
            );
            let d = session.decide(a, s).expect("the engine decides");
            if let Outcome::Secure {
                certificate: Some(c),
            } = &d.outcome
            {
                tally.certificates += 1;
                judges.ask(
                    &Question {
                        a,
                        s,
                        row: &row,
                        plan: c.plan,
                        ws: &c.deltas,
                        what: "certificate",
                    },
                    tally,
                );
                for k in 0..c.deltas.len() {
                    let mut fewer = c.deltas.clone();
                    fewer.remove(k);
                    judges.ask(
                        &Question {
                            a,
                            s,
                            row: &row,
                            plan: c.plan,
                            ws: &fewer,
                            what: "dropped witness",
                        },
                        tally,
                    );
                }
            }
            for _ in 0..2 {
                let r = rng.index(n);
                if fixed[r] > view.horizon {
                    continue;
                }
                let from = fixed[r] + rng.index(3).min(view.horizon - fixed[r]);
                let dev = random_deviation(&view, &mut rng, r, from);
                let w = [DeltaContinuation {
                    deviations: vec![dev],
                }];
                judges.ask(
                    &Question {
                        a,
                        s,
                        row: &row,
                        plan: true,
                        ws: &w,
                        what: "random deviation",
                    },
                    tally,
                );
                judges.ask(
                    &Question {
                        a,
                        s,
                        row: &row,
                        plan: false,
                        ws: &w,
                        what: "random deviation alone",
                    },
                    tally,
                );
            }
        }
    }
}

#[test]
fn checkers_agree_on_generated_problems() {
    let mut tally = Tally::default();
    for seed in 0..12 {
        for fam in [
            Family::Forced,
            Family::PerRobot,
            Family::Random,
            Family::Scope,
        ] {
            let Ok(case) = generate(fam, seed) else {
                continue;
            };
            let Ok(sc) = case.scenario() else {
                continue;
            };
            compare(ProblemView::from_scenario(&sc), seed, &mut tally);
        }
    }
    println!("generated problems: {tally:?}");
    assert!(tally.certificates > 100, "{tally:?}");
    assert!(tally.moved > tally.questions / 2, "{tally:?}");
    assert!(
        tally.accepted > 0 && tally.accepted < tally.questions,
        "{tally:?}"
    );
}

#[test]
fn checkers_agree_on_the_benchmark() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmark");
    if !dir.join("maps").is_dir() {
        println!(
            "skipped: no benchmark at {} (it is not part of the repository)",
            dir.display()
        );
        return;
    }
    let mut tally = Tally::default();
    for name in [
        "map_32by32_obst204_agents10_ex17.yaml",
        "map_32by32_obst204_agents20_ex48.yaml",
    ] {
        let Ok(inst) = formats::lmrp::load_instance(dir.join("maps").join(name)) else {
            println!("skipped {name}: not in the benchmark");
            continue;
        };
        let named = formats::lmrp::load_plan(dir.join("plans").join(name))
            .expect("the benchmark plan loads");
        let plan = hola_core::validate::validate(&inst, &named, name).expect("a valid plan");
        let g = &inst.grid;
        let h = plan.makespan();
        let first = g.blocked().iter().next().expect("an obstacle");
        let forbidden = Forbidden::single(g, first);
        for sched in [
            Schedule::pk(1, 1, plan.num_robots(), h),
            Schedule::pk(5, 5, plan.num_robots(), h),
        ] {
            let view = ProblemView::paper_setting(g, &plan, &sched, &forbidden, h);
            compare(view, 7, &mut tally);
        }
    }
    println!("benchmark: {tally:?}");
}
