//! The continuation query's encoding against explicit enumeration of `Y(s)`.

use crate::common;

use exact::brute::{self, Limits};
use exact::encode::{ContinuationQuery, QueryAnswer};
use exact::{Detection, ExactError, Problem};
use instances::Cell;
use proptest::test_runner::TestCaseError;

fn limits() -> Limits {
    Limits {
        continuations: 3_000,
        ..Limits::default()
    }
}

fn refutes(p: &Problem, a: usize, s: usize, y: &[Vec<Cell>], walk: &[Cell]) -> bool {
    let e = s + walk.len() - 1;
    (e < p.horizon && y[a][e] != walk[e - s])
        || (s + 1..=e).any(|t| brute::detects(p, a, y, t, walk[t - s - 1], walk[t - s]))
}

#[test]
fn base_formula_models_are_exactly_the_continuations() {
    let mut runner = common::deterministic_runner(150);
    let checked = std::cell::Cell::new(0usize);
    let total = std::cell::Cell::new(0usize);
    let res = runner.run(&common::choices(3, 3, 3, 3), |c| {
        let Some(p) = common::build(&c) else {
            return Ok(());
        };
        for s in 0..p.horizon {
            let mut want = match brute::continuations(&p, s, &limits()) {
                Ok(ys) => ys,
                Err(ExactError::TooLarge { .. }) => continue,
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            let q = ContinuationQuery::new(&p, 0, s, None);
            let Some(mut got) = q.enumerate(limits().continuations) else {
                return Err(TestCaseError::fail(
                    "the encoding has more models than Y(s)",
                ));
            };
            want.sort();
            got.sort();
            if got != want {
                return Err(TestCaseError::fail(format!(
                    "s = {s}: {} models, {} continuations",
                    got.len(),
                    want.len()
                )));
            }
            checked.set(checked.get() + 1);
            total.set(total.get() + want.len());
        }
        Ok(())
    });
    eprintln!(
        "encoding vs enumeration: {} (problem, s) pairs, {} continuations in total",
        checked.get(),
        total.get()
    );
    if let Err(e) = res {
        panic!("{e}");
    }
    assert!(checked.get() >= 100);
}

#[test]
fn query_answers_agree_with_enumerated_continuations() {
    let mut runner = common::deterministic_runner(200);
    let (sat, unsat) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let res = runner.run(&common::choices(4, 3, 3, 4), |c| {
        let Some(p) = common::build(&c) else { return Ok(()) };
        let g = &p.grid;
        for s in 0..p.horizon {
            let ys = match brute::continuations(&p, s, &limits()) {
                Ok(ys) => ys,
                Err(_) => continue,
            };
            for a in 0..p.robots() {
                // A walk on G_a from x_s^a driven by the move bytes, ending at some e.
                let mut walk = vec![p.plan.at(a, s)];
                let len = 1 + (c.bumps[a] as usize % (p.horizon - s));
                for k in 0..len {
                    let here = *walk.last().unwrap();
                    let opts: Vec<Cell> = std::iter::once(here)
                        .chain(g.neighbours4(here))
                        .filter(|&d| g.is_free(d) || p.forbidden.ever().contains(d))
                        .collect();
                    walk.push(opts[c.moves[(a * 13 + k) % c.moves.len()] as usize % opts.len()]);
                }
                let mut q = ContinuationQuery::new(&p, a, s, None);
                let some_refutes = ys.iter().any(|y| refutes(&p, a, s, y, &walk));
                match q.query(Some(&walk)) {
                    QueryAnswer::Refuted(y) => {
                        if !ys.contains(&y) || !refutes(&p, a, s, &y, &walk) {
                            return Err(TestCaseError::fail("a returned y is not a refuting continuation"));
                        }
                        sat.set(sat.get() + 1);
                    }
                    QueryAnswer::Unrefuted => {
                        if some_refutes {
                            return Err(TestCaseError::fail(format!(
                                "UNSAT but an enumerated continuation refutes the walk (a = {a}, s = {s}, {:?})",
                                p.detection == Detection::CoObservation
                            )));
                        }
                        unsat.set(unsat.get() + 1);
                    }
                    QueryAnswer::OutOfBudget => unreachable!("no budget"),
                }
            }
        }
        Ok(())
    });
    eprintln!(
        "query vs enumeration: {} SAT, {} UNSAT answers checked",
        sat.get(),
        unsat.get()
    );
    if let Err(e) = res {
        panic!("{e}");
    }
    assert!(sat.get() > 0 && unsat.get() > 0);
}

/// Crowded 3x3 maps with 5–6 robots, so that vertex-conflict groups exceed the pairwise
/// bound and use the sequential counter.
#[test]
fn crowded_maps_with_sequential_counter_groups_match_enumeration() {
    let lim = Limits {
        robots: 6,
        continuations: 20_000,
        ..Limits::default()
    };
    let mut compared = 0;
    for seed in 0..60u64 {
        let robots = 5 + (seed % 2) as usize;
        let c = common::choices_from_seed(seed, 3, 3, robots, 2);
        let Some(p) = common::build(&c) else { continue };
        for s in 0..p.horizon {
            let Ok(mut want) = brute::continuations(&p, s, &lim) else {
                continue;
            };
            let mut got = ContinuationQuery::new(&p, 0, s, None)
                .enumerate(lim.continuations)
                .expect("no more models than continuations");
            want.sort();
            got.sort();
            assert_eq!(got, want, "seed {seed}, s = {s}");
            compared += 1;
        }
    }
    eprintln!("crowded maps: {compared} (problem, s) pairs compared");
    assert!(compared >= 20, "{compared}");
    const { assert!(exact::size::PAIRWISE_MAX < 5) };
}
