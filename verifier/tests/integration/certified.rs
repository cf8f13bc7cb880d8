//! The certified engine's contract (SEMANTICS §6): no `Secure` leaves it unless the trusted
//! checker accepted its certificate.
//!
//! - `corrupted_witness_is_never_secure` and `dropped_witnesses_are_never_secure`: a
//!   test-only fault (`verifier::Fault`) corrupts (or
//!   drops) the witness continuations between the engine and the checker; every decision
//!   that needed a witness must then come out as an internal error (never `Secure`).
//! - `secure_certificates_pass_the_file_checker`: every `Secure` of the engine, written as a
//!   certificate file's statement and continuations, is accepted by
//!   `checker::check` (the checker of `hola check-certificate`).

use checker::bitset::BitsetChecker;
use checker::check;
use families::{generate, Family};
use instances::Engine;
use instances::EngineError;
use instances::Outcome;
use instances::ProblemView;
use std::path::Path;
use verifier::{CertifiedEngine, Fault};

/// Generated scenarios (seeded) of the families where witnesses are needed most.
fn scenarios(count: u64) -> Vec<instances::scenario::Scenario> {
    let mut out = Vec::new();
    for seed in 0..count {
        for fam in [
            Family::Forced,
            Family::PerRobot,
            Family::Random,
            Family::Scope,
        ] {
            if let Ok(case) = generate(fam, seed) {
                if let Ok(sc) = case.scenario() {
                    out.push(sc);
                }
            }
        }
    }
    out
}

/// Runs `fault` on every (a, s) of `count` seeds per family; returns (decisions that
/// needed a witness, of those rejected as internal errors).
fn run_fault(fault: Fault, count: u64) -> (usize, usize) {
    let good = CertifiedEngine::default();
    let bad = CertifiedEngine {
        fault: Some(fault),
        ..CertifiedEngine::default()
    };
    let (mut needed, mut rejected) = (0, 0);
    for sc in scenarios(count) {
        let view = ProblemView::from_scenario(&sc);
        let (Ok(g), Ok(b)) = (good.prepare(view), bad.prepare(view)) else {
            continue;
        };
        let plan_alone = BitsetChecker::new(&view.statement(0, 0)).expect("a valid problem");
        for a in 0..view.robots() {
            for s in view.decision_times() {
                let d = g.decide(a, s).expect("the unfaulted engine never errs");
                // A certificate carried from an earlier decision time may hold witnesses
                // that this one does not need: it needs them only if the plan alone fails.
                let witnesses = match &d.outcome {
                    Outcome::Secure {
                        certificate: Some(c),
                    } if plan_alone
                        .check(a, s, &view.horizons(s), true, &[])
                        .is_err() =>
                    {
                        c.num_witnesses()
                    }
                    _ => 0,
                };
                match b.decide(a, s) {
                    Ok(fd) => {
                        assert!(
                            !(fd.is_secure() && witnesses > 0),
                            "{fault:?}: Secure at (a = {a}, s = {s}) although its witnesses were tampered with"
                        );
                    }
                    Err(EngineError::CertificateRejected { .. }) => rejected += 1,
                    Err(e) => panic!("unexpected error {e}"),
                }
                if witnesses > 0 {
                    needed += 1;
                }
            }
        }
    }
    (needed, rejected)
}

/// Runs `fault` on 40 seeds per family and asserts that every decision that needed a
/// witness was rejected (and that enough of them did for the test to mean something).
fn assert_tampering_never_secure(fault: Fault) {
    let (needed, rejected) = run_fault(fault, 40);
    println!("{fault:?}: {needed} decisions needed a witness, {rejected} rejected");
    assert!(
        needed >= 20,
        "{fault:?}: too few decisions needed a witness ({needed})"
    );
    assert_eq!(needed, rejected, "{fault:?}");
}

#[test]
fn corrupted_witness_is_never_secure() {
    assert_tampering_never_secure(Fault::CorruptWitness);
}

#[test]
fn dropped_witnesses_are_never_secure() {
    assert_tampering_never_secure(Fault::DropWitnesses);
}

#[test]
fn secure_certificates_pass_the_file_checker() {
    let engine = CertifiedEngine::default();
    let mut checked = 0;
    for sc in scenarios(15) {
        let view = ProblemView::from_scenario(&sc);
        let Ok(session) = engine.prepare(view) else {
            continue;
        };
        let attackers: Vec<usize> = (0..view.robots()).collect();
        for d in session
            .decide_all(&attackers, view.decision_times())
            .unwrap()
        {
            if !d.is_secure() {
                continue;
            }
            let cert = view
                .certificate("certified", &d, None)
                .expect("a certified Secure carries its continuations");
            if let Err(e) = check(&cert, Path::new("."), None) {
                panic!("(a = {}, s = {}): {e}", d.attacker, d.s);
            }
            checked += 1;
        }
    }
    println!("{checked} certified Secure certificates accepted by the file checker");
    assert!(checked > 100);
}

/// The checker's reuse of `{x}`-alone proofs across decision times (the lemma in
/// `SecureChecker::check`) accepts exactly what a fresh checker accepts.
#[test]
fn plan_alone_reuse_agrees_with_fresh_checks() {
    use checker::SecureChecker;
    let mut compared = 0;
    let mut accepted = 0;
    for sc in scenarios(20) {
        let v = ProblemView::from_scenario(&sc);
        let new = || SecureChecker::new(&v.statement(0, 0)).unwrap();
        let shared = new();
        for a in 0..v.robots() {
            for s in v.decision_times() {
                let h = v.horizons(s);
                let fresh = new().check_with_plan(a, s, &h, true, &[]).is_ok();
                let reused = shared.check_with_plan(a, s, &h, true, &[]).is_ok();
                assert_eq!(fresh, reused, "(a = {a}, s = {s})");
                compared += 1;
                accepted += usize::from(fresh);
            }
        }
    }
    println!("plan-alone reuse: {compared} claims compared, {accepted} accepted");
    assert!(compared > 200 && accepted > 20 && accepted < compared);
}

/// [`Engine::for_each_zone`] of the certified engine (each session after the first moved
/// from the one before, `Prepared::for_zone`) answers every `(a, s)` as a session
/// prepared anew for that zone: the same outcome, the same certificate. Zones: the
/// scenario's own and every obstacle of the grid opened as the forbidden cell, then a
/// free cell the plan stands on (refused by both, with the same error).
#[test]
fn sessions_moved_to_another_zone_answer_as_fresh_ones() {
    let engine = CertifiedEngine::default();
    let (mut zones_compared, mut decisions) = (0, 0);
    for sc in scenarios(10) {
        let view = ProblemView::from_scenario(&sc);
        let g = view.grid;
        let mut zones = vec![view.forbidden.clone()];
        zones.extend(
            g.blocked()
                .iter()
                .take(4)
                .map(|c| instances::Forbidden::single(g, c)),
        );
        let mut fresh_answers = Vec::new();
        for f in &zones {
            let fresh = engine.prepare(ProblemView {
                forbidden: f,
                ..view
            });
            let mut answers = Vec::new();
            if let Ok(session) = fresh {
                for a in 0..view.robots() {
                    for s in view.decision_times() {
                        answers.push(session.decide(a, s).map(|d| d.outcome));
                    }
                }
            }
            fresh_answers.push(answers);
        }
        let mut seen = 0;
        let shared = engine.for_each_zone(view, &zones, &mut |k, session| {
            seen += 1;
            let mut i = 0;
            for a in 0..view.robots() {
                for s in view.decision_times() {
                    let moved = session.decide(a, s).map(|d| d.outcome);
                    assert_eq!(moved, fresh_answers[k][i], "zone #{k}, a = {a}, s = {s}");
                    i += 1;
                    decisions += 1;
                }
            }
            Ok(())
        });
        assert!(shared.is_ok(), "{shared:?}");
        assert_eq!(seen, zones.len());
        zones_compared += zones.len() - 1;
        // a zone under robot #0 at t = 0, after the scenario's own: refused by both
        let (x0, y0) = g.xy(view.plan.at(0, 0));
        let under = instances::Forbidden::new(
            g,
            &[instances::ForbiddenZone {
                x: i64::from(x0),
                y: i64::from(y0),
                from: None,
                until: None,
            }],
        )
        .expect("a cell of the grid");
        let pair = [view.forbidden.clone(), under];
        let fresh = engine
            .prepare(ProblemView {
                forbidden: &pair[1],
                ..view
            })
            .err()
            .map(|e| e.to_string());
        let mut moved = None;
        let r = engine.for_each_zone(view, &pair, &mut |_, _| Ok(()));
        if let Err(e) = r {
            moved = Some(e.to_string());
        }
        assert!(fresh.is_some(), "a zone under the plan must be refused");
        assert_eq!(moved, fresh);
    }
    assert!(
        zones_compared > 50 && decisions > 1000,
        "{zones_compared} zones, {decisions} decisions"
    );
}
