//! Exact (SAT refinement) against the brute-force oracle on generated tiny scenarios, and
//! every exact verdict's certificate through the trusted checker.

mod common;

use exact::brute::{self, BruteVerdict, Limits};
use exact::{certificate, decide, Budget, ExactError, Verdict};
use instances::certificate as cert;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::path::Path;

fn limits() -> Limits {
    Limits {
        continuations: 20_000,
        walk_nodes: 500_000,
        ..Limits::default()
    }
}

#[test]
fn exact_agrees_with_brute_on_generated_tiny_scenarios() {
    let mut runner = TestRunner::new(Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    });
    let cases = std::cell::Cell::new(0usize);
    let pairs = std::cell::Cell::new(0usize);
    let attacks = std::cell::Cell::new(0usize);
    let refused = std::cell::Cell::new(0usize);
    let result = runner.run(&common::choices(4, 3, 3, 4), |c| {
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
                let out = decide(&p, a, s, &Budget::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
                let want = match b {
                    BruteVerdict::Secure => Verdict::Secure,
                    BruteVerdict::Attack(_) => Verdict::Attack,
                };
                if out.verdict != want {
                    return Err(TestCaseError::fail(format!(
                        "(a = {a}, s = {s}): exact {:?}, brute {b:?}; problem {p:?}",
                        out.verdict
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
    assert!(attacks.get() > 0 && attacks.get() < pairs.get(), "both verdicts must occur");
}
