//! `SatEngine` and `BruteEngine` through the workspace's engine trait (`prepare` +
//! `decide_all`, SEMANTICS §6) on generated tiny problems: they agree wherever both decide,
//! and every `Secure` certificate of either is accepted by the trusted checker.

use crate::common;

use checker as cert;
use exact::{BruteEngine, SatEngine};
use instances::Decision;
use instances::Engine;
use instances::EngineError;
use instances::Guarantee;
use instances::Outcome;
use instances::ProblemView;
use instances::UnknownReason;
use instances::Verdict;
use std::path::Path;

/// Checks the certificate of a `Secure` decision (if it is one) with the trusted checker.
fn check_secure(view: &ProblemView<'_>, d: &Decision, engine: &str) {
    if !d.is_secure() {
        return;
    }
    let c = view
        .certificate(engine, d, None)
        .unwrap_or_else(|| panic!("{engine}: Secure without a certificate at {d:?}"));
    if let Err(e) = cert::check(&c, Path::new("."), None) {
        panic!(
            "{engine}: certificate of (a = {}, s = {}) rejected: {e}",
            d.attacker, d.s
        );
    }
}

#[test]
fn sat_and_brute_engines_agree_through_the_trait() {
    let sat = SatEngine::default();
    let brute = BruteEngine {
        limits: common::brute_limits(),
    };
    assert_eq!(
        (sat.name().as_str(), sat.guarantee()),
        ("exact", Guarantee::Exact)
    );
    assert_eq!(
        (brute.name().as_str(), brute.guarantee()),
        ("brute", Guarantee::Exact)
    );
    let (mut problems, mut compared, mut attacks, mut secure, mut unknown) = (0, 0, 0, 0, 0);
    for seed in 0..120u64 {
        let mut c =
            common::choices_from_seed(seed, 3 + (seed % 2) as u32, 3, 2 + (seed % 2) as usize, 4);
        c.localization_only = seed % 5 == 0;
        c.extra_horizon = (seed % 3 == 0) as usize;
        c.schedule = (seed % 3) as u8;
        let Some(p) = common::build(&c) else {
            continue;
        };
        let view = p.view();
        let attackers: Vec<usize> = (0..p.robots()).collect();
        let times = view.decision_times();
        let sat_all = sat
            .prepare(view)
            .unwrap()
            .decide_all(&attackers, times.clone())
            .unwrap();
        let brute_all = match brute.prepare(view) {
            Ok(session) => session.decide_all(&attackers, times.clone()).unwrap(),
            Err(EngineError::Refused { .. }) => continue,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        problems += 1;
        assert_eq!(sat_all.len(), attackers.len() * times.len());
        assert_eq!(brute_all.len(), sat_all.len());
        for (x, y) in sat_all.iter().zip(&brute_all) {
            assert_eq!((x.attacker, x.s), (y.attacker, y.s), "attacker-major order");
            check_secure(&view, x, "exact");
            check_secure(&view, y, "brute");
            match (x.verdict(), y.verdict()) {
                (Verdict::Unknown, _) => panic!("seed {seed}: exact gave up: {x:?}"),
                (_, Verdict::Unknown) => {
                    assert!(
                        matches!(
                            &y.outcome,
                            Outcome::Unknown {
                                reason: UnknownReason::TooLarge { .. }
                            }
                        ),
                        "{y:?}"
                    );
                    unknown += 1;
                }
                (a, b) => {
                    assert_eq!(
                        a, b,
                        "seed {seed}, (a = {}, s = {}): exact {:?}, brute {:?}; problem {p:?}",
                        x.attacker, x.s, x.outcome, y.outcome
                    );
                    compared += 1;
                    if a == Verdict::Attack {
                        attacks += 1;
                    } else {
                        secure += 1;
                    }
                }
            }
        }
    }
    eprintln!(
        "engines: {problems} problems, {compared} (a, s) compared ({attacks} attacks, {secure} secure), {unknown} too large for brute"
    );
    assert!(problems >= 50, "only {problems} problems");
    assert!(attacks > 0 && secure > 0, "both verdicts must occur");
}

#[test]
fn brute_engine_refuses_large_problems_and_sat_engine_gives_up_on_budgets() {
    let p = common::beyond_brute();
    let h = p.horizon;
    let e = BruteEngine::default().prepare(p.view()).err().unwrap();
    assert!(
        matches!(&e, EngineError::Refused { engine, why } if engine == "brute" && why.contains("64")),
        "{e}"
    );
    let no_rounds = SatEngine {
        budget: exact::Budget {
            max_rounds: 0,
            ..exact::Budget::default()
        },
    };
    let d = no_rounds.prepare(p.view()).unwrap().decide(0, 0).unwrap();
    assert_eq!(
        d.outcome,
        Outcome::Unknown {
            reason: UnknownReason::RoundLimit { rounds: 0 }
        }
    );
    // Queries outside the problem are errors, not verdicts.
    let session = SatEngine::default().prepare(p.view()).unwrap();
    assert!(matches!(session.decide(0, h), Err(EngineError::Problem(_))));
    assert!(matches!(session.decide(9, 0), Err(EngineError::Problem(_))));
}
