//! Exact (SAT refinement) against the brute-force oracle on generated tiny scenarios, and
//! every exact verdict's certificate through the trusted checker.

use crate::common;

use checker as cert;
use exact::brute::{self, BruteVerdict, Limits};
use exact::{certificate, decide, Budget, ExactError};
use instances::Outcome;
use instances::Verdict;
use proptest::test_runner::TestCaseError;
use std::path::Path;

fn limits() -> Limits {
    common::brute_limits()
}

#[test]
fn exact_agrees_with_brute_on_generated_tiny_scenarios() {
    let mut runner = common::deterministic_runner(300);
    let cases = std::cell::Cell::new(0usize);
    let pairs = std::cell::Cell::new(0usize);
    let attacks = std::cell::Cell::new(0usize);
    let refused = std::cell::Cell::new(0usize);
    let result = runner.run(&common::choices(4, 4, 3, 5), |c| {
        let Some(p) = common::build(&c) else {
            return Ok(());
        };
        let mut compared = false;
        for s in 0..p.horizon {
            let ys = match brute::continuations(&p, s, &limits()) {
                Ok(ys) => ys,
                Err(ExactError::TooLarge { .. }) => {
                    refused.set(refused.get() + 1);
                    continue;
                }
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            for a in 0..p.robots() {
                let b = match brute::decide_given(&p, a, s, &ys, &limits()) {
                    Ok(b) => b,
                    Err(ExactError::TooLarge { .. }) => {
                        refused.set(refused.get() + 1);
                        continue;
                    }
                    Err(e) => return Err(TestCaseError::fail(e.to_string())),
                };
                let out = decide(&p, a, s, &Budget::default())
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                let want = match b {
                    BruteVerdict::Secure => Verdict::Secure,
                    BruteVerdict::Attack(_) => Verdict::Attack,
                };
                if out.verdict() != want {
                    return Err(TestCaseError::fail(format!(
                        "(a = {a}, s = {s}): exact {:?}, brute {b:?}; problem {p:?}",
                        out.outcome
                    )));
                }
                if want == Verdict::Attack {
                    attacks.set(attacks.get() + 1);
                }
                let certf = certificate(&p, &out, None).expect("final verdict");
                if let Err(e) = cert::check(&certf, Path::new("."), None) {
                    return Err(TestCaseError::fail(format!("(a = {a}, s = {s}): {e}")));
                }
                pairs.set(pairs.get() + 1);
                compared = true;
            }
        }
        if compared {
            cases.set(cases.get() + 1);
        }
        Ok(())
    });
    eprintln!(
        "exact vs brute: {} cases, {} (a, s) pairs compared ({} attacks), {} refused by brute's bound",
        cases.get(),
        pairs.get(),
        attacks.get(),
        refused.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(cases.get() >= 200, "only {} cases compared", cases.get());
    assert!(
        attacks.get() > 0 && attacks.get() < pairs.get(),
        "both verdicts must occur"
    );
}

/// Beyond brute's reach: every verdict on generated 6x6 scenarios is backed by a
/// certificate that the trusted checker accepts; attacks also get a DRAT proof checked by
/// `rate` when it is installed (their trusted CNF must be UNSAT in any case).
#[test]
fn certificates_of_generated_6x6_scenarios_are_accepted() {
    use exact::{write_proof, Problem};
    use instances::Detection;
    let rate = cert::find_rate();
    if rate.is_none() {
        eprintln!("skipped the DRAT part: `rate` is not installed");
    }
    let dir = tempfile::tempdir().unwrap();
    let (mut secure, mut attack) = (0, 0);
    for seed in 1..=2u64 {
        let (inst, plan) = planner::generate::random_instance_with_plan(6, 6, 4, 4, seed).unwrap();
        let cell = exact::problem::obstacle_next_to_free(&inst.grid).unwrap();
        for mode in [Detection::CoObservation, Detection::LocalizationOnly] {
            let h = plan.makespan().max(1) + 2;
            let p = Problem::one_forbidden_cell(&inst.grid, &plan, cell, 2, h, mode).unwrap();
            for s in 0..plan.makespan().min(h) {
                for a in 0..p.robots() {
                    let out = decide(&p, a, s, &Budget::default()).unwrap();
                    let mut proof = None;
                    if let Outcome::Attack { walk } = &out.outcome {
                        attack += 1;
                        let (c, d) = (
                            format!("{seed}-{a}-{s}.cnf"),
                            format!("{seed}-{a}-{s}.drat"),
                        );
                        write_proof(&p, a, s, walk, &dir.path().join(&c), &dir.path().join(&d))
                            .unwrap();
                        if rate.is_some() {
                            proof = Some(cert::ProofFiles { cnf: c, drat: d });
                        }
                    } else {
                        secure += 1;
                    }
                    let c = certificate(&p, &out, proof).expect("final verdict");
                    let ok = cert::check(&c, dir.path(), rate.as_deref())
                        .unwrap_or_else(|e| panic!("seed {seed}, {mode}, (a = {a}, s = {s}): {e}"));
                    assert!(ok.complete || rate.is_none());
                }
            }
        }
    }
    eprintln!("6x6 certificates: {secure} secure, {attack} attacks accepted");
    assert!(secure > 0 && attack > 0);
}
