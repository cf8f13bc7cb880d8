//! `SatEngine` and `BruteEngine` through the workspace's engine trait (`prepare` +
//! `decide_all`, SEMANTICS §6) on generated tiny problems: they agree wherever both decide,
//! and every `Secure` certificate of either is accepted by the trusted checker.

mod common;

use exact::brute::Limits;
use exact::{BruteEngine, SatEngine};
use instances::certificate::{self as cert, Certificate, CertifiedVerdict, FORMAT};
use instances::decision::Continuation;
use instances::{Cell, Decision, Engine, EngineError, Grid, Guarantee, Outcome, ProblemView};
use instances::{UnknownReason, Verdict};
use std::path::Path;

fn xy(g: &Grid, c: Cell) -> [u32; 2] {
    let (x, y) = g.xy(c);
    [x, y]
}

/// The certificate of a `Secure` decision, built from the view's statement.
fn secure_certificate(view: &ProblemView<'_>, d: &Decision, ys: &[Continuation]) -> Certificate {
    let g = view.grid;
    Certificate {
        format: FORMAT.into(),
        engine: "test".into(),
        statement: view.statement(d.attacker, d.s),
        verdict: CertifiedVerdict::Secure {
            continuations: ys
                .iter()
                .map(|y| {
                    y.iter()
                        .map(|p| p.iter().map(|&c| xy(g, c)).collect())
                        .collect()
                })
                .collect(),
        },
    }
}

fn check_secure(view: &ProblemView<'_>, d: &Decision, engine: &str) {
    let Outcome::Secure { certificate } = &d.outcome else {
        return;
    };
    let ys = certificate
        .as_ref()
        .unwrap_or_else(|| panic!("{engine}: Secure without a certificate at {d:?}"));
    let ys = ys.continuations(view.plan, view.horizon);
    let c = secure_certificate(view, d, &ys);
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
        limits: Limits {
            continuations: 20_000,
            walk_nodes: 500_000,
            ..Limits::default()
        },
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
    let (inst, plan) = instances::generate::random_instance_with_plan(8, 8, 6, 3, 1).unwrap();
    let g = &inst.grid;
    let cell = g.blocked().iter().next().unwrap();
    let h = plan.makespan().max(1);
    let p = exact::Problem::new(
        g.clone(),
        plan.clone(),
        instances::SensorModel::VonNeumann,
        instances::Forbidden::single(g, cell),
        instances::Schedule::pk(1, 1, plan.num_robots(), h),
        h,
        exact::Detection::CoObservation,
    )
    .unwrap();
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
