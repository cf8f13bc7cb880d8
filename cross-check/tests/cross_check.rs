//! The cross-check's own tests: the mutants of the verifier are caught and shrunk (the
//! cross-check has teeth), the run is deterministic, and the committed regressions replay
//! (module `regression`).

use cross_check::driver::{run, summary, Config};
use cross_check::engines::{brute_limits, exact_budget};
use cross_check::run::FindingKind;
use instances::families::Family;
use instances::Engine;
use verifier::mutants::{Mutant, MutantEngine};

fn exact_engines() -> Vec<Box<dyn Engine>> {
    vec![
        Box::new(exact::SatEngine {
            budget: exact_budget(),
        }),
        Box::new(exact::BruteEngine {
            limits: brute_limits(),
        }),
    ]
}

/// Each mutant is caught within the default budget (the default case count and families)
/// and shrunk to at most 4 robots and 8 steps.
#[test]
fn every_mutant_is_caught_and_shrunk() {
    let mut engines: Vec<Box<dyn Engine>> = Mutant::ALL
        .iter()
        .map(|&m| Box::new(MutantEngine { mutant: m }) as Box<dyn Engine>)
        .collect();
    engines.extend(exact_engines());
    let cfg = Config {
        shrink_per_engine: 1,
        neighbours: 0,
        ..Config::default()
    };
    let rep = run(&cfg, &engines).expect("run");
    for m in Mutant::ALL {
        let sh = rep
            .shrunk
            .iter()
            .find(|s| s.engine == m.name() && s.kind == FindingKind::Violation)
            .unwrap_or_else(|| panic!("{} was not caught:\n{}", m.name(), summary(&rep)));
        let c = &sh.case;
        assert!(c.robots() <= 4, "{}: {}", m.name(), c.summary());
        assert!(
            c.makespan() <= 8 && c.horizon <= 8,
            "{}: {}",
            m.name(),
            c.summary()
        );
        // The shrunk case still shows the violation.
        let e = MutantEngine { mutant: m };
        let ex = exact::SatEngine {
            budget: exact_budget(),
        };
        assert!(cross_check::run::shows_violation(c, &e, &ex, sh.attacker));
        // `HOLA_WRITE_REGRESSIONS=1` writes the shrunk case where the regression module
        // replays it.
        if std::env::var_os("HOLA_WRITE_REGRESSIONS").is_some() {
            let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regressions");
            let path = cross_check::driver::write_shrunk(&dir, 0, sh, &engines).expect("write");
            let named = dir.join(format!("{}.yaml", m.name()));
            std::fs::rename(&path, &named).expect("rename");
            std::fs::rename(path.with_extension("svg"), named.with_extension("svg"))
                .expect("rename");
        }
    }
}

/// The same seed gives the same summary and the same JSON Lines.
#[test]
fn same_seed_same_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut outs = Vec::new();
    for k in 0..2 {
        let jsonl = dir.path().join(format!("run{k}.jsonl"));
        let cfg = Config {
            cases: 40,
            seed: 5,
            families: vec![Family::Scope, Family::Random, Family::Parked],
            jsonl: Some(jsonl.clone()),
            shrink_per_engine: 0,
            ..Config::default()
        };
        let rep = run(&cfg, &cross_check::engines::default_engines()).expect("run");
        outs.push((
            summary(&rep),
            std::fs::read_to_string(&jsonl).expect("jsonl"),
        ));
    }
    assert_eq!(outs[0], outs[1]);
    assert!(outs[0].1.lines().count() > 40, "too few records");
}

/// A shard split covers the same cases as the whole run.
#[test]
fn shards_partition_the_run() {
    let base = Config {
        cases: 24,
        seed: 9,
        families: vec![Family::Scope],
        shrink_per_engine: 0,
        ..Config::default()
    };
    let engines = exact_engines();
    let whole = run(&base, &engines).expect("run");
    let mut parts: Vec<u64> = Vec::new();
    for i in 0..3 {
        let r = run(
            &Config {
                shard: (i, 3),
                ..base.clone()
            },
            &engines,
        )
        .expect("run");
        parts.extend(r.results.iter().map(|r| r.index));
    }
    parts.sort_unstable();
    let all: Vec<u64> = whole.results.iter().map(|r| r.index).collect();
    assert_eq!(parts, all);
}

mod regression {
    //! Replays of the shrunk soundness violations committed under `tests/regressions/`
    //! (found and shrunk by the cross-check): of `paper` (the engine is faithful, the
    //! paper's algorithm is not sound) and of the test-only mutants. The unsound engine
    //! still shows each one; no engine that claims soundness does.

    use cross_check::run::shows_violation;
    use instances::families::Case;
    use instances::scenario::Scenario;
    use instances::{Engine, Guarantee};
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
    pub fn replay(name: &str, engine: &dyn Engine) {
        let (case, a) = load(name);
        let exact = exact::SatEngine {
            budget: cross_check::engines::exact_budget(),
        };
        assert!(
            shows_violation(&case, engine, &exact, a),
            "{name}: {} no longer shows the violation",
            engine.name()
        );
        let svg = dir().join(name).with_extension("svg");
        assert!(svg.is_file(), "{}: drawing missing", svg.display());
        for e in cross_check::engines::default_engines() {
            if e.guarantee() != Guarantee::Unchecked && e.name() != "exact" {
                assert!(
                    !shows_violation(&case, e.as_ref(), &exact, a),
                    "{name}: engine {} claims soundness and certifies the attacker",
                    e.name()
                );
            }
        }
    }

    /// Rule 5 (`X^{R∖a}_{u+1} ∖= X^a_{u+1}`) takes the only cell that r0 can be forced into
    /// (r1, announced further, enters r0's cell) away from r0 and leaves it to the
    /// attacker's planned set, so `Q` holds a cell where r2 is never expected: `paper`
    /// certifies r2, exact finds the attack `(0,2) (1,2) (0,2)` (docs/soundness.md, M1).
    #[test]
    fn paper_rule5_gives_a_forced_robots_only_cell_to_the_attacker() {
        let paper = verifier::PaperEngine::new(verifier::Engine::Paper);
        replay("paper-rule5-forced-move-per-robot.yaml", &paper);
        let reach = verifier::PaperEngine::new(verifier::Engine::PaperReach);
        replay("paper-rule5-forced-move-per-robot.yaml", &reach);
    }

    /// A window that begins on (0,2) at t = 2 closes the last escape of r0, which r2's
    /// announced move pushes off (0,1); rule 5 again hands r0's only cell (1,1) to the
    /// attacker r1 (docs/soundness.md, M2).
    #[test]
    fn paper_window_forces_a_parked_robot_into_the_attackers_cell() {
        let paper = verifier::PaperEngine::new(verifier::Engine::Paper);
        replay("paper-window-forces-parked-robot.yaml", &paper);
        let reach = verifier::PaperEngine::new(verifier::Engine::PaperReach);
        replay("paper-window-forces-parked-robot.yaml", &reach);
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
        "paper-rule5-forced-move-per-robot.yaml",
        "paper-window-forces-parked-robot.yaml",
        "mutant-skip-attack-exists.yaml",
        "mutant-ignore-obstacle-forbidden.yaml",
        "mutant-q-without-planned-set.yaml",
    ];
}
