//! Regression tests, one per fixed bug, each named after the bug it pins.
//!
//! Issue 8: the paper's Alg. 1 (the default engine of `hola verify` then) certified
//! attackers that have a stealthy attack: rule 5 hands the only cell of a robot that is
//! forced to move to the attacker's planned set (`docs/soundness.md`, M1 and M2). The
//! exact engine is what proves those attacks; these tests pin its side of the bug on the
//! scenarios the cross-check shrank and committed (`cross-check/tests/regressions/`): an
//! `Attack` at `s = 0` whose certificate the trusted checker accepts, the brute-force
//! oracle agreeing, and the walk that `docs/soundness.md` checks by hand unrefuted by every
//! continuation.

use checker as cert;
use exact::brute::{self, BruteVerdict};
use exact::encode::{ContinuationQuery, QueryAnswer};
use exact::{certificate, decide, Budget, Problem};
use instances::scenario::Scenario;
use instances::Cell;
use instances::Verdict;
use std::path::{Path, PathBuf};

/// Decides the committed counterexample `name` at `(its attacker, s = 0)` and checks
/// everything the docs claim about it; `walk` is the hand-checked attack, as `(x, y)`.
fn attack_is_proved(name: &str, walk: &[(i64, i64)]) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../cross-check/tests/regressions")
        .join(name);
    let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let p = Problem::from_scenario(&sc).expect("a valid problem");
    let a = sc.attackers[0];
    let out = decide(&p, a, 0, &Budget::default()).expect("decides");
    assert_eq!(out.verdict(), Verdict::Attack, "{name}: {:?}", out.outcome);
    let c = certificate(&p, &out, None).expect("an attack has a certificate");
    cert::check(&c, Path::new("."), None).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        matches!(
            brute::decide(&p, a, 0, &crate::common::brute_limits()),
            Ok(BruteVerdict::Attack(_))
        ),
        "{name}: the brute-force oracle finds no attack"
    );
    let cells: Vec<Cell> = walk
        .iter()
        .map(|&(x, y)| p.grid.cell(x, y).expect("inside the grid"))
        .collect();
    assert_eq!(
        ContinuationQuery::new(&p, a, 0, None).query(Some(&cells)),
        QueryAnswer::Unrefuted,
        "{name}: some continuation detects the walk of docs/soundness.md"
    );
}

/// M1: r1's announced move forces r0 onto (0,1); r2's walk (0,2) (1,2) (0,2) is unseen.
#[test]
fn paper_rule5_missed_the_attack_past_a_robot_pushed_by_an_announced_move() {
    attack_is_proved(
        "paper-rule5-forced-move-per-robot.yaml",
        &[(0, 2), (1, 2), (0, 2)],
    );
}

/// M2: a window forces r0 onto (1,1); r1's walk (1,2) (2,2) (1,2) is unseen.
#[test]
fn paper_rule5_missed_the_attack_past_a_robot_forced_by_a_window() {
    attack_is_proved(
        "paper-window-forces-parked-robot.yaml",
        &[(1, 2), (2, 2), (1, 2)],
    );
}
