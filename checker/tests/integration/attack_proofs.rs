//! `Attack` certificates with DRAT proofs of the trusted reduced query: genuine ones are
//! accepted completely; a tampered walk, statement, CNF or proof is rejected.

use crate::common::{attack, pushed_robot, rate, rejection, write_query_and_proof};
use checker::CertifiedVerdict;

#[test]
fn a_genuine_attack_proof_is_accepted_completely() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (st, walk) = pushed_robot();
    assert!(!write_query_and_proof(&st, &walk, dir.path(), "p"));
    let ok = checker::check(&attack(st, walk, "p"), dir.path(), Some(&rate)).unwrap();
    assert!(ok.complete, "{:?}", ok.notes);
    assert!(ok
        .notes
        .iter()
        .any(|n| n.contains("trusted query over 3 of 3")));
}

#[test]
fn a_tampered_walk_statement_or_cnf_is_rejected_before_rate_runs() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (st, walk) = pushed_robot();
    assert!(!write_query_and_proof(&st, &walk, dir.path(), "p"));
    let good = attack(st.clone(), walk.clone(), "p");
    // The walk: every other walk from (1,0) of this length is rejected (a tampered walk
    // that were a genuine attack would rightly be accepted: (1,0) (0,0) (0,0) is one, and
    // its trusted query happens to be the same formula).
    for other in [
        [[1, 0], [0, 0], [0, 1]],
        [[1, 0], [1, 1], [0, 1]],
        [[1, 0], [1, 0], [0, 0]],
        [[1, 1], [0, 1], [0, 0]],
    ] {
        let mut w = good.clone();
        if let CertifiedVerdict::Attack { walk, .. } = &mut w.verdict {
            *walk = other.to_vec();
        }
        let why = rejection(&w, dir.path(), &rate);
        assert!(
            [
                "detects",
                "not the trusted continuation query",
                "never stands",
                "does not start"
            ]
            .iter()
            .any(|r| why.contains(r)),
            "{other:?}: {why}"
        );
    }
    // The statement: r2 announces one step less, so it is free at t = 2.
    let mut s = good.clone();
    s.statement.announced[2] = 2;
    let why = rejection(&s, dir.path(), &rate);
    assert!(why.contains("not the trusted continuation query"), "{why}");
    // The statement: a longer sensor range, under which r2 on (0,2) sees (0,0) at t = 1.
    // (Not every change makes the claim false: under `moore` the same walk is an attack
    // with the same trusted query, and the checker rightly accepts it.)
    let mut s = good.clone();
    s.statement.sensor = hola_core::sensor::SensorModel::Manhattan(2);
    let why = rejection(&s, dir.path(), &rate);
    assert!(
        why.contains("not the trusted continuation query") || why.contains("detects"),
        "{why}"
    );
    // The CNF: one clause fewer (a weaker formula) is not the trusted query.
    let cnf = std::fs::read_to_string(dir.path().join("p.cnf")).unwrap();
    let mut lines: Vec<&str> = cnf.lines().collect();
    lines.pop();
    let (vars, clauses) = (
        lines[0].split_whitespace().nth(2).unwrap().to_string(),
        lines.len() - 1,
    );
    let head = format!("p cnf {vars} {clauses}");
    lines[0] = &head;
    std::fs::write(dir.path().join("p.cnf"), lines.join("\n") + "\n").unwrap();
    let why = rejection(&good, dir.path(), &rate);
    assert!(why.contains("not the trusted continuation query"), "{why}");
}

#[test]
fn a_proof_that_rate_does_not_verify_is_rejected() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (st, walk) = pushed_robot();
    assert!(!write_query_and_proof(&st, &walk, dir.path(), "p"));
    let good = attack(st, walk, "p");
    for bad in ["garbage\n", "1 2 x 0\n", "p cnf 1 1\n"] {
        std::fs::write(dir.path().join("p.drat"), bad).unwrap();
        let why = rejection(&good, dir.path(), &rate);
        assert!(why.contains("rate did not verify"), "{bad:?}: {why}");
    }
}

#[test]
fn a_forged_statement_with_its_own_trusted_cnf_and_a_borrowed_proof_is_rejected() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (st, walk) = pushed_robot();
    assert!(!write_query_and_proof(&st, &walk, dir.path(), "p"));
    // The forger changes the statement so that a continuation refutes the walk while the
    // plan itself does not: r2 stays on (0,2), so nothing pushes r0 onto (1,1) at t = 2,
    // and the continuation in which r0 waits on (1,2) while the attacker's own
    // continuation moves up to (1,1) sees the attacker missing there (a mismatch, §4)…
    let mut forged = st.clone();
    forged.plan[2] = vec![[0, 2], [0, 2], [0, 2]];
    // …and writes the trusted CNF of the forged statement (the checker rebuilds exactly
    // that), keeping the genuine proof of the other formula.
    let sat = write_query_and_proof(&forged, &walk, dir.path(), "q");
    std::fs::copy(dir.path().join("p.drat"), dir.path().join("q.drat")).unwrap();
    let cert = attack(forged, walk, "q");
    assert!(sat, "the forged statement's trusted query is satisfiable");
    let why = rejection(&cert, dir.path(), &rate);
    assert!(why.contains("rate did not verify"), "{why}");
}
