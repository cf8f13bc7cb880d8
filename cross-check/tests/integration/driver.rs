//! The cross-check's driver: the mutants of the verifier are caught and shrunk (the
//! cross-check has teeth), the run is deterministic, and shards partition it.

use cross_check::driver::{run, summary, Config};
use cross_check::run::FindingKind;
use engines::registry::{brute_limits, exact_budget};
use families::Family;
use instances::Engine;
use verifier::mutants::{Mutant, MutantEngine};

/// The prefix of the default run that the mutant test runs (see
/// [`every_mutant_is_caught_and_shrunk`]).
const MUTANT_PREFIX: u64 = 600;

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

/// Each mutant is caught within the default budget and shrunk to at most 4 robots and 8
/// steps. The run is the first [`MUTANT_PREFIX`] cases of the default run (same seed, same
/// weighted mix): case `i` depends only on the run's seed and `i`, so a finding in this
/// prefix is a finding of the default budget.
#[test]
fn every_mutant_is_caught_and_shrunk() {
    let mut engines: Vec<Box<dyn Engine>> = Mutant::ALL
        .iter()
        .map(|&m| Box::new(MutantEngine { mutant: m }) as Box<dyn Engine>)
        .collect();
    engines.extend(exact_engines());
    let cfg = Config {
        cases: MUTANT_PREFIX,
        shrink_per_engine: 1,
        neighbours: 0,
        ..Config::default()
    };
    assert!(cfg.cases <= Config::default().cases);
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
        let rep = run(&cfg, &engines::registry::default_engines()).expect("run");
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

/// The `pushed` family finds, by itself, violations of the paper's engine of both mechanisms
/// of docs/soundness.md (M1: a robot pushed by an announced move, per-robot horizons alone;
/// M2: a window closes its other escapes), each shrunk to at most 4 robots, a 5x5 grid and 4
/// steps. The default run (`hola cross-check`: 6000 cases of the weighted mix, 8 shares of
/// 21 for `pushed`) holds about as many `pushed` cases as this run.
#[test]
fn pushed_family_finds_both_mechanisms_of_the_paper_engine() {
    let mut engines: Vec<Box<dyn Engine>> = vec![Box::new(verifier::PaperEngine::new(
        verifier::PaperVariant::Paper,
    ))];
    engines.extend(exact_engines());
    let cfg = Config {
        cases: 2000,
        families: vec![Family::Pushed],
        shrink_per_engine: 3,
        neighbours: 0,
        ..Config::default()
    };
    let rep = run(&cfg, &engines).expect("run");
    let shrunk: Vec<_> = rep
        .shrunk
        .iter()
        .filter(|s| s.engine == "paper" && s.kind == FindingKind::Violation)
        .collect();
    for sh in &shrunk {
        let c = &sh.case;
        assert!(c.robots() <= 4, "{}", c.summary());
        assert!(
            c.grid.width() <= 5 && c.grid.height() <= 5,
            "{}",
            c.summary()
        );
        assert!(c.makespan() <= 4 && c.horizon <= 4, "{}", c.summary());
    }
    let has = |m: &dyn Fn(&[String]) -> bool| shrunk.iter().any(|s| m(&s.mechanism));
    assert!(
        has(&|m| m.iter().any(|f| f == "per-robot") && !m.iter().any(|f| f == "window")),
        "M1 not found:\n{}",
        summary(&rep)
    );
    assert!(
        has(&|m| m.iter().any(|f| f == "window")),
        "M2 not found:\n{}",
        summary(&rep)
    );
}
