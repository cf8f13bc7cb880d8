//! Regression tests, one per bug, each named after it: replays of the shrunk soundness
//! violations committed under `tests/regressions/` (found and shrunk by the cross-check):
//! of `paper` (the engine is faithful, the paper's algorithm is not sound: issue 8) and of
//! the test-only mutants (bugs planted on purpose, which the cross-check must keep
//! catching). The unsound engine still shows each one; no engine that claims soundness does.

use cross_check::run::shows_violation;
use families::Case;
use instances::scenario::Scenario;
use instances::Engine;
use instances::Guarantee;
use std::path::PathBuf;
use verifier::mutants::{Mutant, MutantEngine};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/regressions")
}

fn load(name: &str) -> (Case, usize) {
    let sc = Scenario::load(dir().join(name)).expect("regression scenario loads");
    let a = sc.attackers[0];
    (Case::from_scenario(&sc, "regression"), a)
}

/// Asserts that `engine` (unsound) still shows the violation on the file, that the
/// drawing is there, and that no engine that claims soundness shows it.
fn replay(name: &str, engine: &dyn Engine) {
    let (case, a) = load(name);
    let exact = exact::SatEngine {
        budget: engines::registry::exact_budget(),
    };
    assert!(
        shows_violation(&case, engine, &exact, a),
        "{name}: {} no longer shows the violation",
        engine.name()
    );
    let svg = dir().join(name).with_extension("svg");
    assert!(svg.is_file(), "{}: drawing missing", svg.display());
    for e in engines::registry::default_engines() {
        if e.guarantee() != Guarantee::Unchecked && e.name() != "exact" {
            assert!(
                !shows_violation(&case, e.as_ref(), &exact, a),
                "{name}: engine {} claims soundness and certifies the attacker",
                e.name()
            );
        }
    }
}

/// [`replay`] with both engines of the paper's Alg. 1 (`paper`, `paper-reach`).
fn replay_paper(name: &str) {
    for e in [
        verifier::PaperVariant::Paper,
        verifier::PaperVariant::PaperReach,
    ] {
        replay(name, &verifier::PaperEngine::new(e));
    }
}

/// Rule 5 (`X^{R∖a}_{u+1} ∖= X^a_{u+1}`) takes the only cell that r0 can be forced into
/// (r1, announced further, enters r0's cell) away from r0 and leaves it to the
/// attacker's planned set, so `Q` holds a cell where r2 is never expected: `paper`
/// certifies r2, exact finds the attack `(0,2) (1,2) (0,2)` (docs/soundness.md, M1).
#[test]
fn paper_rule5_gives_a_forced_robots_only_cell_to_the_attacker() {
    replay_paper("paper-rule5-forced-move-per-robot.yaml");
}

/// A window that begins on (0,2) at t = 2 closes the last escape of r0, which r2's
/// announced move pushes off (0,1); rule 5 again hands r0's only cell (1,1) to the
/// attacker r1 (docs/soundness.md, M2).
#[test]
fn paper_window_forces_a_parked_robot_into_the_attackers_cell() {
    replay_paper("paper-window-forces-parked-robot.yaml");
}

/// M1 as the default run (`hola cross-check`, seed 1, family `pushed`) finds it by itself:
/// r2, announced through t = 2, enters r0's cell (1,2); r0's only cell is (1,1) (the other
/// is a swap), rule 5 gives it to the attacker r1 parked at (1,0), and `paper` certifies r1,
/// whose walk (1,0) (0,0) (1,0) is never observed (docs/soundness.md).
#[test]
fn paper_default_run_finds_a_robot_pushed_by_an_announced_move() {
    replay_paper("paper-default-run-pushed-robot.yaml");
}

/// M2 as the default run finds it by itself: r3's announced move pushes r0 off (2,1), the
/// window on (2,0) at t = 2 closes r0's last escape but (1,1), and rule 5 gives (1,1) to the
/// attacker r1 (docs/soundness.md).
#[test]
fn paper_default_run_finds_a_window_closing_a_pushed_robots_escape() {
    replay_paper("paper-default-run-window-closes-escapes.yaml");
}

fn mutant(m: Mutant) -> MutantEngine {
    MutantEngine { mutant: m }
}

/// `Secure` whenever `Q ≠ ∅`: the attacker r1 walks onto the windowed cell and back.
#[test]
fn mutant_skip_attack_exists_certifies_a_walk_through_a_window() {
    replay(
        "mutant-skip-attack-exists.yaml",
        &mutant(Mutant::SkipAttackExists),
    );
}

/// Obstacle forbidden cells ignored: the opened obstacle is the attack's target.
#[test]
fn mutant_ignore_obstacle_forbidden_misses_the_opened_obstacle() {
    replay(
        "mutant-ignore-obstacle-forbidden.yaml",
        &mutant(Mutant::IgnoreObstacleForbidden),
    );
}

/// `Q` without `∩ X^a`: an observation of a cell where `a` is never expected.
#[test]
fn mutant_q_without_planned_set_trusts_an_observation_of_an_empty_cell() {
    replay(
        "mutant-q-without-planned-set.yaml",
        &mutant(Mutant::QWithoutPlannedSet),
    );
}

/// The smallest violation of `paper` in the exhaustive bound `three-line` (fewest robots,
/// then cells, then `T`, then the simplest): 3 robots on 2x3, no obstacle, von Neumann,
/// `T = 2`; r2's announced move into r1's cell forces r1 onto `(0,1)`, rule 5 gives `(0,1)`
/// to the attacker r0's planned set, `Q = {(0,1)}` is no real observation point, and r0's
/// walk `(0,0) (1,0) (0,0)` is unseen (docs/soundness.md, "The smallest counterexample").
#[test]
fn exhaustive_three_line_smallest_violation_is_m1() {
    replay_paper("exhaustive-three-line-smallest.yaml");
}

/// Every committed regression has a test below.
#[test]
fn every_committed_regression_is_replayed() {
    let mut files: Vec<String> = std::fs::read_dir(dir())
        .expect("regressions folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    files.sort();
    let known: Vec<&str> = REPLAYED.to_vec();
    for f in &files {
        assert!(known.contains(&f.as_str()), "{f} has no replay test");
    }
}

/// The files replayed by the tests above.
const REPLAYED: &[&str] = &[
    "exhaustive-three-line-smallest.yaml",
    "paper-default-run-pushed-robot.yaml",
    "paper-default-run-window-closes-escapes.yaml",
    "paper-rule5-forced-move-per-robot.yaml",
    "paper-window-forces-parked-robot.yaml",
    "mutant-skip-attack-exists.yaml",
    "mutant-ignore-obstacle-forbidden.yaml",
    "mutant-q-without-planned-set.yaml",
];
