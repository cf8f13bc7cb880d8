//! The checker's trusted reduced continuation query (`checker::query`) against explicit
//! enumeration of `Y(s)`: for every candidate walk of generated tiny problems,
//! - **soundness** (what the trusted checker relies on): if some `y ∈ Y(s)` refutes the
//!   walk (detects it, or leaves it off `y_e^a` at `e < H`), the trusted CNF is
//!   satisfiable — so an UNSAT proof of it is a proof of the attack;
//! - **exactness** (what lets `hola exact --proof` write a proof for every attack it
//!   finds): when no free cell is forbidden after the query's last time `E`, the CNF is
//!   satisfiable only if some `y ∈ Y(s)` refutes the walk.

use crate::common;

use exact::brute::{self, Limits};
use exact::{ExactError, Problem};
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

/// Every walk `p_s..p_e` of the attacker that passes the checker's walk rule (§5 (1)), up
/// to `cap` of them, in a deterministic order.
fn candidate_walks(world: &checker::World, cap: usize) -> Vec<Vec<Cell>> {
    let g = &world.grid;
    let mut out = Vec::new();
    let mut stack = vec![vec![world.plan.at(world.attacker, world.s)]];
    while let Some(w) = stack.pop() {
        if out.len() >= cap {
            break;
        }
        if w.len() >= 2 && checker::walk_problem(world, &w).is_none() {
            out.push(w.clone());
        }
        if world.s + w.len() > world.horizon {
            continue;
        }
        let last = *w.last().unwrap();
        for c in std::iter::once(last).chain(g.neighbours4(last)) {
            if world.attacker_may_use(c) {
                let mut next = w.clone();
                next.push(c);
                stack.push(next);
            }
        }
    }
    out
}

fn satisfiable(cnf: &checker::Cnf) -> bool {
    let mut solver = varisat::Solver::new();
    solver
        .add_dimacs_cnf(cnf.to_dimacs().as_bytes())
        .expect("the trusted CNF parses");
    solver.solve().expect("varisat solves")
}

#[test]
fn trusted_query_is_satisfiable_exactly_when_a_continuation_refutes_the_walk() {
    let mut runner = common::deterministic_runner(300);
    let counts = std::cell::Cell::new((0usize, 0usize, 0usize));
    let res = runner.run(&common::choices(4, 3, 4, 3), |c| {
        let Some(p) = common::build(&c) else {
            return Ok(());
        };
        for s in 0..p.horizon {
            let ys = match brute::continuations(&p, s, &limits()) {
                Ok(ys) => ys,
                Err(ExactError::TooLarge { .. }) => continue,
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            for a in 0..p.robots() {
                let world = p.statement(a, s).resolve().expect("a valid statement");
                for walk in candidate_walks(&world, 60) {
                    let q = checker::query::continuation_query(&world, &walk, u64::MAX)
                        .expect("no limit");
                    let truth = ys.iter().any(|y| refutes(&p, a, s, y, &walk));
                    let sat = satisfiable(&q.cnf);
                    let (mut n, mut refuted, mut relaxed) = counts.get();
                    n += 1;
                    refuted += usize::from(truth);
                    if truth && !sat {
                        return Err(TestCaseError::fail(format!(
                            "unsound: (a = {a}, s = {s}), walk {walk:?}: a continuation refutes it, the trusted CNF is UNSAT"
                        )));
                    }
                    let late_forbidden = (q.end + 1..=p.horizon)
                        .any(|t| p.grid.free().iter().any(|c| p.forbidden.contains(c, t)));
                    if sat && !truth {
                        if !late_forbidden {
                            return Err(TestCaseError::fail(format!(
                                "not exact: (a = {a}, s = {s}), walk {walk:?}: no continuation refutes it, the trusted CNF is SAT"
                            )));
                        }
                        relaxed += 1;
                    }
                    counts.set((n, refuted, relaxed));
                }
            }
        }
        Ok(())
    });
    let (n, refuted, relaxed) = counts.get();
    eprintln!("trusted query: {n} walks, {refuted} refuted, {relaxed} SAT only by relaxation");
    res.unwrap();
    assert!(
        n > 500 && refuted > 0 && refuted < n,
        "{n} walks, {refuted} refuted"
    );
}
