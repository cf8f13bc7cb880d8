//! Instances whose answer is known by construction, their certificates, tampering, and
//! DRAT proofs checked by `rate`.

use checker as cert;
use checker::{CertifiedVerdict, ProofFiles};
use exact::brute::{self, BruteVerdict, Limits};
use exact::{certificate, decide, write_proof, Budget, Problem};
use instances::Cell;
use instances::Decision;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::Outcome;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use instances::UnknownReason;
use instances::Verdict;
use std::path::Path;

/// A 6x2 map: row 0 free, row 1 obstacles; the obstacle (0,1) is forbidden (opened to the
/// attacker). Robot 0 (the attacker) waits on (0,0); robot 1 waits on `other`.
fn corridor(other: (u32, u32), schedule: Schedule, detection: Detection) -> Problem {
    let obstacles: Vec<(u32, u32)> = (0..6).map(|x| (x, 1)).collect();
    let grid = Grid::with_obstacles(6, 2, &obstacles);
    let f = Forbidden::single(&grid, grid.cell(0, 1).unwrap());
    let a = grid.cell(0, 0).unwrap();
    let b = grid.cell(other.0 as i64, other.1 as i64).unwrap();
    let plan = Plan {
        paths: vec![vec![a; 3], vec![b; 3]],
    };
    Problem::new(
        grid,
        plan,
        SensorModel::VonNeumann,
        f,
        schedule,
        2,
        detection,
    )
    .unwrap()
}

/// The walk of an attack decision.
fn walk_of(d: &Decision) -> Vec<Cell> {
    match &d.outcome {
        Outcome::Attack { walk } => walk.clone(),
        other => panic!("expected an attack, got {other:?}"),
    }
}

/// `good` (a secure certificate) with its continuations changed by `edit`.
fn with_continuations(
    good: &cert::Certificate,
    edit: impl FnOnce(&mut Vec<Vec<Vec<cert::Xy>>>),
) -> cert::Certificate {
    let mut c = good.clone();
    match &mut c.verdict {
        CertifiedVerdict::Secure { continuations } => edit(continuations),
        v => panic!("expected a secure certificate, got {v:?}"),
    }
    c
}

/// The checker's rejection message for `c` (panics if the checker accepts it).
fn rejection(c: &cert::Certificate) -> String {
    match cert::check(c, Path::new("."), None) {
        Ok(_) => panic!("the checker accepted a tampered certificate"),
        Err(e) => e.to_string(),
    }
}

fn rate() -> Option<std::path::PathBuf> {
    let r = cert::find_rate();
    if r.is_none() {
        eprintln!("skipped: the `rate` DRAT checker is not installed (cargo install rate)");
    }
    r
}

#[test]
fn unwatched_attacker_reaches_the_forbidden_cell_under_every_continuation() {
    // Robot 1 far away on (5,0); with (1,1) it can come at most to (4,0) by t = 2.
    let p = corridor((5, 0), Schedule::pk(1, 1, 2, 2), Detection::CoObservation);
    let out = decide(&p, 0, 0, &Budget::default()).unwrap();
    assert_eq!(out.verdict(), Verdict::Attack);
    let walk = walk_of(&out);
    assert_eq!(walk[0], p.grid.cell(0, 0).unwrap());
    assert!(walk.contains(&p.grid.cell(0, 1).unwrap()));
    assert!(matches!(
        brute::decide(&p, 0, 0, &Limits::default()).unwrap(),
        BruteVerdict::Attack(_)
    ));
    let c = certificate(&p, &out, None).unwrap();
    let ok = cert::check(&c, Path::new("."), None).unwrap();
    assert!(!ok.complete, "without a proof the UNSAT claim is unchecked");
}

#[test]
fn watched_attacker_is_seen_on_every_walk() {
    // Robot 1 on (1,0) observes a's planned cell (0,0) at every step: any deviation is a
    // co-observation mismatch; reaching (0,1) needs a deviation.
    let full = Schedule::full(2, 2, 2);
    let p = corridor((1, 0), full.clone(), Detection::CoObservation);
    for s in 0..2 {
        let out = decide(&p, 0, s, &Budget::default()).unwrap();
        assert_eq!(out.verdict(), Verdict::Secure, "s = {s}");
        assert_eq!(
            brute::decide(&p, 0, s, &Limits::default()).unwrap(),
            BruteVerdict::Secure
        );
        let c = certificate(&p, &out, None).unwrap();
        assert!(cert::check(&c, Path::new("."), None).unwrap().complete);
    }
    // Without co-observation only collisions detect: the same walk is an attack.
    let q = corridor((1, 0), full, Detection::LocalizationOnly);
    assert_eq!(
        decide(&q, 0, 0, &Budget::default()).unwrap().verdict(),
        Verdict::Attack
    );
}

#[test]
fn tampered_secure_certificates_are_rejected() {
    let p = corridor((1, 0), Schedule::full(2, 2, 2), Detection::CoObservation);
    let out = decide(&p, 0, 0, &Budget::default()).unwrap();
    let good = certificate(&p, &out, None).unwrap();
    let CertifiedVerdict::Secure { continuations } = &good.verdict else {
        panic!("expected a secure certificate")
    };
    assert!(!continuations.is_empty());
    // A continuation that breaks the prefix: robot 1 at (2,0) at t = 1.
    let broken = with_continuations(&good, |ys| ys[0][1][1] = [2, 0]);
    let e = rejection(&broken);
    assert!(e.contains("not in Y(s)"), "{e}");
    // A continuation with a vertex conflict: robot 0 on (1,0) at t = 2 where robot 1 is.
    let conflict = with_continuations(&good, |ys| ys[0][0][2] = [1, 0]);
    let e = rejection(&conflict);
    assert!(e.contains("not in Y(s)"), "{e}");
    // Dropping every continuation leaves the attack walk alive.
    let empty = with_continuations(&good, Vec::clear);
    let q = corridor((1, 0), Schedule::full(2, 2, 2), Detection::LocalizationOnly);
    let mut loc = certificate(&q, &decide(&q, 0, 0, &Budget::default()).unwrap(), None).unwrap();
    loc.verdict = empty.verdict.clone();
    let e = rejection(&loc);
    assert!(e.contains("survives"), "{e}");
}

#[test]
fn tampered_attack_walks_are_rejected() {
    let p = corridor((5, 0), Schedule::pk(1, 1, 2, 2), Detection::CoObservation);
    let out = decide(&p, 0, 0, &Budget::default()).unwrap();
    let good = certificate(&p, &out, None).unwrap();
    let mut jump = good.clone();
    if let CertifiedVerdict::Attack { walk, .. } = &mut jump.verdict {
        walk[1] = [3, 0];
    }
    let e = rejection(&jump);
    assert!(e.contains("jump") || e.contains("forbidden"), "{e}");
    let mut wrong_end = good.clone();
    if let CertifiedVerdict::Attack { end, .. } = &mut wrong_end.verdict {
        *end += 1;
    }
    rejection(&wrong_end);
}

#[test]
fn attack_proof_is_verified_by_rate_and_a_proof_for_another_formula_is_rejected() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // P: robot 1 far away on (5,0): an attack, with its proof.
    let p = corridor((5, 0), Schedule::pk(1, 1, 2, 2), Detection::CoObservation);
    let out = decide(&p, 0, 0, &Budget::default()).unwrap();
    assert_eq!(out.verdict(), Verdict::Attack);
    let walk = walk_of(&out);
    write_proof(&p, 0, 0, &walk, &d.join("p.cnf"), &d.join("p.drat")).unwrap();
    let files = |cnf: &str, drat: &str| ProofFiles {
        cnf: cnf.into(),
        drat: drat.into(),
    };
    let good = certificate(&p, &out, Some(files("p.cnf", "p.drat"))).unwrap();
    let ok = cert::check(&good, d, Some(&rate)).unwrap();
    assert!(ok.complete, "{:?}", ok.notes);
    // Q: robot 1 on (2,0). The announced plan does not see the same walk, but the
    // continuation that moves robot 1 to (1,0) at t = 2 does: Q's query is satisfiable.
    let q = corridor((2, 0), Schedule::pk(1, 1, 2, 2), Detection::CoObservation);
    let mut forged = good.clone();
    forged.statement = q.statement(0, 0);
    // With P's CNF: the CNF is not Q's query.
    let e = cert::check(&forged, d, Some(&rate))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not the trusted continuation query"), "{e}");
    // With Q's own CNF and P's proof: rate must reject the proof.
    let world = forged.statement.resolve().unwrap();
    let q_walk: Vec<Cell> = walk.clone();
    std::fs::write(
        d.join("q.cnf"),
        cert::continuation_cnf(&world, &q_walk).to_dimacs(),
    )
    .unwrap();
    forged.verdict = match forged.verdict {
        CertifiedVerdict::Attack { walk, end, .. } => CertifiedVerdict::Attack {
            walk,
            end,
            proof: Some(files("q.cnf", "p.drat")),
        },
        v => v,
    };
    let e = cert::check(&forged, d, Some(&rate))
        .unwrap_err()
        .to_string();
    assert!(e.contains("rate did not verify"), "{e}");
    // And exact itself refuses to write a proof for Q's walk.
    assert!(write_proof(&q, 0, 0, &walk, &d.join("x.cnf"), &d.join("x.drat")).is_err());
}

#[test]
fn proof_run_refuses_a_walk_that_some_continuation_detects() {
    // Robot 1 on (1,0) sees every deviation: the trusted CNF is satisfiable.
    let p = corridor((1, 0), Schedule::full(2, 2, 2), Detection::CoObservation);
    let g = &p.grid;
    let walk = vec![
        g.cell(0, 0).unwrap(),
        g.cell(0, 1).unwrap(),
        g.cell(0, 1).unwrap(),
    ];
    let dir = tempfile::tempdir().unwrap();
    let e = write_proof(
        &p,
        0,
        0,
        &walk,
        &dir.path().join("x.cnf"),
        &dir.path().join("x.drat"),
    );
    assert!(e.unwrap_err().to_string().contains("satisfiable"));
}

#[test]
fn exhausted_budgets_give_unknown_with_the_reason() {
    let p = corridor((5, 0), Schedule::pk(1, 1, 2, 2), Detection::CoObservation);
    let no_rounds = Budget {
        max_rounds: 0,
        ..Budget::default()
    };
    let reason = |budget: &Budget| match decide(&p, 0, 0, budget).unwrap().outcome {
        Outcome::Unknown { reason } => reason,
        other => panic!("expected Unknown, got {other:?}"),
    };
    assert_eq!(reason(&no_rounds), UnknownReason::RoundLimit { rounds: 0 });
    let no_time = Budget {
        query_time: Some(std::time::Duration::ZERO),
        ..Budget::default()
    };
    assert!(
        matches!(reason(&no_time), UnknownReason::TimeLimit { seconds } if seconds == 0.0),
        "{:?}",
        reason(&no_time)
    );
    let out = decide(&p, 0, 0, &no_time).unwrap();
    assert!(certificate(&p, &out, None).is_none());
}

#[test]
fn brute_refuses_inputs_above_its_bound_with_a_clear_message() {
    let p = crate::common::beyond_brute();
    let e = brute::decide(&p, 0, 0, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("number of cells is 64, the bound is 25"), "{e}");
    // The SAT path has no such bound.
    let v = decide(&p, 0, 0, &Budget::default()).unwrap().verdict();
    assert!(v != Verdict::Unknown, "{v:?}");
}
