//! The exhaustive mode: the symmetry reduction counts every labelled plan exactly once, the
//! lemmas it relies on hold for the exact engine, shards merge into the whole run, and a
//! proof record's replay reproduces its digests and catches a changed one.

use cross_check::exhaustive::{items, run, Bound, Engines, RunConfig};
use cross_check::proof::{merge, ProofRecord};
use cross_check::replay::replay_bound;
use families::{Case, Sched, Zone};
use instances::decision::Verdict;
use instances::problem::ProblemView;
use instances::{Cell, Engine};
use std::collections::BTreeSet;

fn mini(name: &str, (w, h, orientations): (u32, u32, u32), robots: usize) -> Bound {
    Bound {
        name: name.into(),
        w,
        h,
        orientations,
        max_obstacles: 0,
        robots,
        max_t: 2,
        lookaheads: vec![1, 2],
        window_starts: vec![0, 1, 2],
        sensors: vec!["von-neumann".into()],
    }
}

fn with_engines<T>(f: impl FnOnce(&Engines<'_>) -> T) -> T {
    let all = engines::registry::default_engines();
    let by = |n: &str| {
        all.iter()
            .find(|e| e.name() == n)
            .map(|e| e.as_ref())
            .expect("registry engine")
    };
    let eng = Engines {
        fast: all
            .iter()
            .filter(|e| e.name() != "exact" && e.name() != "brute")
            .map(|e| e.as_ref())
            .collect(),
        exact: by("exact"),
        brute: by("brute"),
    };
    f(&eng)
}

fn cfg(shard: (u64, u64)) -> RunConfig {
    RunConfig {
        shard,
        seed: 3,
        command: "test".into(),
        progress: false,
    }
}

/// Every image of a plan under the four symmetries of a rectangle, robots sorted.
fn images(w: u32, h: u32, paths: &[Vec<Cell>]) -> Vec<Vec<Vec<u32>>> {
    let maps: [&dyn Fn(u32, u32) -> (u32, u32); 4] = [
        &|x, y| (x, y),
        &|x, y| (w - 1 - x, y),
        &|x, y| (x, h - 1 - y),
        &|x, y| (w - 1 - x, h - 1 - y),
    ];
    maps.iter()
        .map(|f| {
            let mut ps: Vec<Vec<u32>> = paths
                .iter()
                .map(|p| {
                    p.iter()
                        .map(|c| {
                            let (a, b) = f(c.0 % w, c.0 / w);
                            b * w + a
                        })
                        .collect()
                })
                .collect();
            ps.sort();
            ps
        })
        .collect()
}

/// The orbits of the canonical plans add up to the labelled plans enumerated, and no two
/// canonical plans are images of each other (each orbit is run exactly once).
#[test]
fn canonical_plans_cover_every_labelled_plan_once() {
    for b in [mini("m23", (2, 3, 2), 2), mini("m32", (3, 2, 1), 2)] {
        let (raw, all) = items(&b);
        let sum: u64 = all.iter().map(|it| it.orbit).sum();
        assert_eq!(sum, raw, "{}: orbits {sum}, labelled plans {raw}", b.name);
        let mut seen: BTreeSet<Vec<Vec<u32>>> = BTreeSet::new();
        for it in &all {
            let ims: BTreeSet<_> = images(b.w, b.h, &it.paths).into_iter().collect();
            for im in &ims {
                assert!(
                    seen.insert(im.clone()),
                    "{}: two items in one orbit",
                    b.name
                );
            }
            // The orbit size is the group order over the stabilizer.
            let group = 4 * u64::from(b.orientations) * 2;
            assert_eq!(it.orbit, group / (4 / ims.len() as u64));
        }
    }
    // With an obstacle, the orbits still add up to every labelled (obstacles, plan) pair.
    let b = Bound {
        max_obstacles: 1,
        ..mini("m33", (3, 3, 1), 2)
    };
    let (raw, all) = items(&b);
    assert_eq!(all.iter().map(|it| it.orbit).sum::<u64>(), raw);
    assert!(all.iter().any(|it| it.grid.blocked().iter().count() == 1));
}

fn verdicts(case: &Case, exact: &dyn Engine) -> Vec<Verdict> {
    let sc = case.scenario().expect("valid");
    let view = ProblemView::from_scenario(&sc);
    let s = exact.prepare(view).expect("prepares");
    (0..case.robots())
        .flat_map(|a| view.decision_times().map(move |t| (a, t)))
        .map(|(a, t)| s.decide(a, t).expect("decides").verdict())
        .collect()
}

/// Lemma H (a horizon past `H + 1` is the same announcement) and lemma S (a mirror image
/// has the same answers) hold for the exact engine on every plan of a 2x3 grid with two
/// robots, one forbidden cell per plan and lookaheads 2 and 3.
#[test]
fn lemmas_h_and_s_hold_for_the_exact_engine() {
    let b = mini("m23", (2, 3, 1), 2);
    let exact = exact::SatEngine {
        budget: engines::registry::exact_budget(),
    };
    let (_, all) = items(&b);
    let mut checked = 0;
    let mut attacks = 0;
    for (n, it) in all.iter().enumerate() {
        let t = it.paths.iter().map(|p| p.len() - 1).max().unwrap();
        let off_plan = (0..6)
            .map(|k| Cell(((n + k) % 6) as u32))
            .find(|c| !it.paths.iter().any(|p| p.contains(c)));
        let Some(cell) = off_plan else { continue };
        let zone = Zone {
            cell,
            from: 1,
            until: families::UNBOUNDED,
        };
        let case = |rows: Vec<Vec<usize>>, paths: Vec<Vec<Cell>>, cell: Cell| Case {
            family: "test".into(),
            seed: 0,
            grid: it.grid.clone(),
            paths,
            zones: vec![Zone { cell, ..zone }],
            sched: Sched::Custom {
                label: "per-robot".into(),
                horizons: rows,
            },
            horizon: t,
            sensor: instances::SensorModel::VonNeumann,
            detection: instances::Detection::CoObservation,
        };
        let raw: Vec<Vec<usize>> = (0..2)
            .map(|i| (0..t).map(|s| s + 2 + i + 1).collect())
            .collect();
        let clamped: Vec<Vec<usize>> = raw
            .iter()
            .map(|r| r.iter().map(|&h| h.min(t + 1)).collect())
            .collect();
        let a = case(raw.clone(), it.paths.clone(), cell);
        if !a.valid() {
            continue;
        }
        let v = verdicts(&a, &exact);
        attacks += v.iter().filter(|&&x| x == Verdict::Attack).count();
        assert_eq!(v, verdicts(&case(clamped, it.paths.clone(), cell), &exact));
        let flip = |c: Cell| Cell((c.0 / 2) * 2 + (1 - c.0 % 2));
        let mirrored: Vec<Vec<Cell>> = it
            .paths
            .iter()
            .map(|p| p.iter().map(|&c| flip(c)).collect())
            .collect();
        assert_eq!(v, verdicts(&case(raw, mirrored, flip(cell)), &exact));
        checked += 1;
    }
    assert!(checked > 20, "only {checked} plans checked");
    assert!(
        attacks > 0,
        "no attack among the {checked} plans: the test would be vacuous"
    );
}

/// The shards of a run merge into the whole run (same items, digest and counts); a missing
/// or repeated shard is refused.
#[test]
fn shards_merge_into_the_whole_run() {
    let b = mini("m32", (3, 2, 1), 2);
    with_engines(|eng| {
        let whole = run(&b, eng, &cfg((0, 1))).expect("runs");
        let parts: Vec<(std::path::PathBuf, ProofRecord)> = (0..3)
            .map(|i| {
                (
                    format!("part{i}").into(),
                    run(&b, eng, &cfg((i, 3))).expect("runs"),
                )
            })
            .collect();
        let merged = merge(&parts).expect("merges");
        assert_eq!(merged.items, whole.items);
        assert_eq!(merged.digest, whole.digest);
        assert_eq!(merged.counts, whole.counts);
        assert_eq!(merged.violations, whole.violations);
        assert!(merge(&parts[..2]).is_err(), "a missing shard is refused");
        let twice = vec![parts[0].clone(), parts[0].clone(), parts[1].clone()];
        assert!(merge(&twice).is_err(), "a shard given twice is refused");
    });
}

/// A replay of a record reproduces every digest with exact and brute on every pair; a record
/// whose item digest was changed is refused on load, or, re-sealed, caught by the replay.
#[test]
fn replay_reproduces_the_record_and_catches_a_changed_result() {
    let b = mini("m32", (3, 2, 1), 2);
    with_engines(|eng| {
        let rec = run(&b, eng, &cfg((0, 1))).expect("runs");
        assert!(!rec.failed(), "{:?}", rec.failures);
        assert!(rec.counts.settled_attack > 0 && rec.counts.settled_by_certified > 0);
        let r = replay_bound(&b, &rec, 8, 5, eng);
        assert_eq!(r.checked.len(), 8);
        assert!(r.mismatches.is_empty(), "{:?}", r.mismatches);
        let dir = tempfile::tempdir().expect("tempdir");
        let f = dir.path().join("r.json");
        let mut bad = rec.clone();
        bad.items[0].1 = "0000000000000000".into();
        bad.save(&f).expect("saves");
        assert!(ProofRecord::load(&f).is_err(), "digest mismatch accepted");
        bad.seal();
        bad.save(&f).expect("saves");
        let back = ProofRecord::load(&f).expect("loads");
        let r = replay_bound(&b, &back, back.items.len(), 5, eng);
        assert_eq!(r.mismatches.len(), 1);
        assert_eq!(r.mismatches[0].0, back.items[0].0);
    });
}
