//! Regression tests, one per fixed bug, each named after the bug it pins.
//!
//! Issue 8: `hola verify` certified attackers that have a stealthy attack, because the
//! paper's Alg. 1 (rule 5) hands the only cell of a robot that is forced to move to the
//! attacker's planned set (`docs/soundness.md`, M1 and M2). The fix is the certified engine,
//! the default of `verify`, `stealthy` and `announce`. The scenarios are the ones the
//! cross-check shrank and committed (`cross-check/tests/regressions/`); the cross-check's own
//! replays also prove the attacks with the exact engine.

use instances::scenario::Scenario;
use instances::Engine;
use instances::ProblemView;
use std::path::PathBuf;
use verifier::{CertifiedEngine, PaperEngine};

/// A counterexample committed by the cross-check.
fn counterexample(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../cross-check/tests/regressions")
        .join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Whether `engine` answers `Secure` at every decision time of `a`, i.e. certifies it.
fn certifies(engine: &dyn Engine, view: ProblemView<'_>, a: usize) -> bool {
    let session = engine
        .prepare(view)
        .expect("the scenario is a valid problem");
    view.decision_times()
        .all(|s| session.decide(a, s).expect("decides").is_secure())
}

/// The faithful paper engines still certify the file's attacker (so the file still shows
/// the bug), and the certified engine does not.
fn fixed_on(name: &str) {
    let sc = counterexample(name);
    let view = ProblemView::from_scenario(&sc);
    let a = sc.attackers[0];
    for e in [
        verifier::PaperVariant::Paper,
        verifier::PaperVariant::PaperReach,
    ] {
        assert!(
            certifies(&PaperEngine::new(e), view, a),
            "{name}: {e} no longer certifies attacker #{a}; the file no longer pins the bug"
        );
    }
    assert!(
        !certifies(&CertifiedEngine::default(), view, a),
        "{name}: the certified engine certifies attacker #{a}, which has a stealthy attack"
    );
}

/// M1: r1's announced move forces r0 onto (0,1), rule 5 gives (0,1) to the attacker r2,
/// and the walk (0,2) (1,2) (0,2) goes unseen.
#[test]
fn certified_an_attacker_whose_neighbour_an_announced_move_forces() {
    fixed_on("paper-rule5-forced-move-per-robot.yaml");
}

/// M2: a forbidden window closes r0's last escape, rule 5 gives r0's only cell (1,1) to
/// the attacker r1, and the walk (1,2) (2,2) (1,2) goes unseen.
#[test]
fn certified_an_attacker_whose_neighbour_a_window_forces() {
    fixed_on("paper-window-forces-parked-robot.yaml");
}
