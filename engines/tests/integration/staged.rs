//! The staged exact pipeline (`engines::staged`, issue 9) against the SAT-only exact
//! engine on the cross-check's families: the same verdict at every `(a, s)` the SAT engine
//! decides, no `Unknown` of its own, and stages that add up (SAT only where a candidate
//! survived the certified engine's witnesses).

use engines::staged::{Stage, StagedEngine};
use exact::{Budget, Problem, Reductions};
use families::{generate, Family};
use instances::Outcome;
use instances::ProblemView;
use instances::Verdict;
use std::time::Duration;

#[test]
fn staged_pipeline_agrees_with_the_sat_engine_on_the_families() {
    let budget = Budget {
        query_time: Some(Duration::from_secs(20)),
        total_time: Some(Duration::from_secs(60)),
        ..Budget::default()
    };
    let (mut decided, mut attacks, mut sat_stage) = (0, 0, 0);
    for red in [Reductions::ALL, Reductions::NONE] {
        let engine = StagedEngine::with(Some(Duration::from_secs(20)), red);
        for family in Family::ALL {
            for seed in 0..6 {
                let Ok(case) = generate(family, seed) else {
                    continue;
                };
                let sc = case.scenario().unwrap();
                let view = ProblemView::from_scenario(&sc);
                let problem = Problem::from_view(&view).unwrap();
                let session = engine.session(view).unwrap();
                for a in 0..problem.robots() {
                    for s in problem.decision_times() {
                        let full = exact::decide(&problem, a, s, &budget).unwrap();
                        let (d, st) = session.decide_staged(a, s).unwrap();
                        assert_ne!(
                            d.verdict(),
                            Verdict::Unknown,
                            "{family} seed {seed} (a = {a}, s = {s}): {:?}",
                            d.outcome
                        );
                        if full.verdict() == Verdict::Unknown {
                            continue;
                        }
                        assert_eq!(
                            d.verdict(),
                            full.verdict(),
                            "{family} seed {seed} (a = {a}, s = {s}): staged {:?} vs sat {:?}\n{}",
                            d.outcome,
                            full.outcome,
                            case.summary()
                        );
                        if let Outcome::Attack { walk } = &d.outcome {
                            // proven by the SAT stage here, carried without a round from
                            // the attacker's earlier SAT-proven walk (docs/certified.md,
                            // Lemma 2), or by distance, which needs the walk to end before
                            // the attacker's own prefix does (Lemma 3); the exact engine
                            // confirmed the verdict above
                            let e = s + walk.len() - 1;
                            let by_distance = e < view.fixed(s)[a];
                            assert!(
                                st.stage == Stage::Sat || d.effort.rounds == 0 || by_distance,
                                "an attack needs the SAT stage (or a carried proof): {:?}",
                                st.stage
                            );
                            attacks += 1;
                        }
                        sat_stage += usize::from(st.stage == Stage::Sat);
                        decided += 1;
                    }
                }
            }
        }
    }
    eprintln!("{decided} decisions, {attacks} attacks, {sat_stage} reached the SAT stage");
    assert!(
        decided >= 200 && attacks >= 10,
        "{decided} decisions, {attacks} attacks"
    );
}
