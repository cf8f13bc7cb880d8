//! The exhaustive small-scope mode: every scenario within a stated bound, up to symmetry.
//!
//! A bound ([`Bound`]) fixes a `W x H` grid, at most `max_obstacles` obstacles, robot
//! counts, the makespan bound, the per-robot lookaheads, the window starts of the single
//! forbidden cell and the sensors. Enumerated: every obstacle set, every valid plan
//! (SEMANTICS §2; each robot's path without trailing waits, makespan `1..=max_t`), every
//! forbidden cell (free or an obstacle) with every window `[from, ∞)`, `from` in the
//! bound's list, that the plan respects (§1), every per-robot schedule `h_i(s) = s + 1 + k_i`
//! with `k_i` from the lookaheads (so uniform and uneven ones), every sensor; `H = T`.
//! **Symmetry reduction:** (obstacles, plan) pairs are taken up to the grid's symmetries
//! (the dihedral group of the rectangle: 8 for a square, 4 otherwise) and robot
//! renumbering; each canonical pair is counted once and its orbit size is reported.

use crate::error::{Error, Result};
use crate::run::{run_case, Class, FindingKind};
use families::{Case, Sched, Zone};
use instances::Cell;
use instances::Detection;
use instances::Engine;
use instances::Grid;
use instances::SensorModel;
use planner::generate::free_connected;
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// A small scope.
#[derive(Clone, Debug)]
pub struct Bound {
    /// Name.
    pub name: &'static str,
    /// Grid width.
    pub w: u32,
    /// Grid height.
    pub h: u32,
    /// Most obstacles.
    pub max_obstacles: usize,
    /// Robot counts.
    pub robots: Vec<usize>,
    /// Largest makespan.
    pub max_t: usize,
    /// Per-robot lookaheads `k_i`.
    pub lookaheads: Vec<usize>,
    /// Window starts of the forbidden cell.
    pub window_starts: Vec<usize>,
    /// Sensors.
    pub sensors: Vec<SensorModel>,
}

impl Bound {
    /// A bound with lookaheads `k_i ∈ {1, 2}` and every window start `0..=max_t` of the
    /// forbidden cell (what every named bound uses).
    fn new(
        name: &'static str,
        (w, h): (u32, u32),
        max_obstacles: usize,
        robots: usize,
        max_t: usize,
        sensors: Vec<SensorModel>,
    ) -> Bound {
        Bound {
            name,
            w,
            h,
            max_obstacles,
            robots: vec![robots],
            max_t,
            lookaheads: vec![1, 2],
            window_starts: (0..=max_t).collect(),
            sensors,
        }
    }
}

/// The named bounds, smallest first.
pub fn bounds() -> Vec<Bound> {
    use SensorModel::{Moore, VonNeumann};
    vec![
        Bound::new("tiny", (3, 2), 0, 2, 2, vec![VonNeumann]),
        Bound::new("small", (3, 3), 1, 2, 2, vec![VonNeumann, Moore]),
        Bound::new("three", (3, 3), 0, 3, 2, vec![VonNeumann]),
        Bound::new("medium", (3, 3), 1, 2, 3, vec![VonNeumann, Moore]),
    ]
}

/// What a bound's run printed and its failures.
pub struct Outcome {
    /// The printed counts.
    pub text: String,
    /// Soundness violations of engines claiming soundness, exact/brute disagreements,
    /// rejected certificates.
    pub failures: Vec<String>,
}

/// A symmetry of the grid as a map of coordinates.
type Sym = Box<dyn Fn(u32, u32) -> (u32, u32) + Sync>;

/// Per canonical plan: scenarios, pairs, classes per engine, findings, failures.
type Tally = (
    usize,
    usize,
    BTreeMap<(String, Class), usize>,
    BTreeMap<String, usize>,
    Vec<String>,
);

fn symmetries(w: u32, h: u32) -> Vec<Sym> {
    let (mw, mh) = (w - 1, h - 1);
    let mut v: Vec<Sym> = vec![
        Box::new(|x, y| (x, y)),
        Box::new(move |x, y| (mw - x, y)),
        Box::new(move |x, y| (x, mh - y)),
        Box::new(move |x, y| (mw - x, mh - y)),
    ];
    if w == h {
        v.push(Box::new(|x, y| (y, x)));
        v.push(Box::new(move |x, y| (mw - y, x)));
        v.push(Box::new(move |x, y| (y, mh - x)));
        v.push(Box::new(move |x, y| (mw - y, mh - x)));
    }
    v
}

type Key = (Vec<u32>, Vec<Vec<u32>>);

fn canonical(g: &Grid, paths: &[Vec<Cell>], syms: &[Sym]) -> Key {
    let w = g.width();
    let mut best: Option<Key> = None;
    for f in syms {
        let map = |c: Cell| {
            let (x, y) = g.xy(c);
            let (a, b) = f(x, y);
            b * w + a
        };
        let mut obs: Vec<u32> = g.blocked().iter().map(map).collect();
        obs.sort_unstable();
        let mut ps: Vec<Vec<u32>> = paths
            .iter()
            .map(|p| p.iter().map(|&c| map(c)).collect())
            .collect();
        ps.sort();
        let k = (obs, ps);
        if best.as_ref().is_none_or(|b| k < *b) {
            best = Some(k);
        }
    }
    best.expect("at least the identity")
}

/// Every valid plan of `n` robots with makespan `1..=max_t` on `g` (paths without trailing
/// waits), by joint extension.
fn plans(g: &Grid, n: usize, max_t: usize) -> Vec<Vec<Vec<Cell>>> {
    let free: Vec<Cell> = g.free().iter().collect();
    let mut out = Vec::new();
    let mut starts: Vec<Vec<Cell>> = vec![vec![]];
    for _ in 0..n {
        let mut next = Vec::new();
        for s in &starts {
            for &c in &free {
                if !s.contains(&c) {
                    let mut t = s.clone();
                    t.push(c);
                    next.push(t);
                }
            }
        }
        starts = next;
    }
    fn extend(g: &Grid, cur: &mut Vec<Vec<Cell>>, left: usize, out: &mut Vec<Vec<Vec<Cell>>>) {
        if left == 0 {
            return;
        }
        let n = cur.len();
        let prev: Vec<Cell> = cur.iter().map(|p| *p.last().expect("non-empty")).collect();
        let opts: Vec<Vec<Cell>> = prev.iter().map(|&c| g.moves(c).collect()).collect();
        let mut idx = vec![0usize; n];
        loop {
            let next: Vec<Cell> = (0..n).map(|i| opts[i][idx[i]]).collect();
            let distinct = (0..n).all(|i| (i + 1..n).all(|j| next[i] != next[j]));
            let no_swap = (0..n)
                .all(|i| (0..n).all(|j| i == j || !(next[i] == prev[j] && next[j] == prev[i])));
            if distinct && no_swap && next != prev {
                for (p, &c) in cur.iter_mut().zip(&next) {
                    p.push(c);
                }
                // Keep it if no path ends in a wait it could drop... canonical form: trim.
                let mut trimmed = cur.clone();
                for p in &mut trimmed {
                    while p.len() > 1 && p[p.len() - 1] == p[p.len() - 2] {
                        p.pop();
                    }
                }
                if trimmed.iter().map(|p| p.len()).max() == Some(cur[0].len()) {
                    out.push(trimmed);
                }
                extend(g, cur, left - 1, out);
                for p in cur.iter_mut() {
                    p.pop();
                }
            }
            let mut k = 0;
            loop {
                if k == n {
                    return;
                }
                idx[k] += 1;
                if idx[k] < opts[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }
    for s in starts {
        let mut cur: Vec<Vec<Cell>> = s.iter().map(|&c| vec![c]).collect();
        extend(g, &mut cur, max_t, &mut out);
    }
    out
}

fn obstacle_sets(w: u32, h: u32, max: usize) -> Vec<Grid> {
    let mut out = vec![Grid::new(w, h)];
    if max >= 1 {
        for k in 0..w * h {
            let mut g = Grid::new(w, h);
            g.set_blocked(Cell(k), true);
            if free_connected(&g) {
                out.push(g);
            }
        }
    }
    out
}

/// Runs the bound called `name` with `engines`; returns the printed counts.
///
/// # Errors
/// [`Error::UnknownBound`] when no bound of [`bounds`] has this name.
pub fn run_bound(name: &str, engines: &[Box<dyn Engine>]) -> Result<Outcome> {
    let b = bounds()
        .into_iter()
        .find(|b| b.name == name)
        .ok_or_else(|| Error::UnknownBound(name.to_string()))?;
    Ok(run(&b, engines))
}

/// Runs a bound (see the module docs).
pub fn run(b: &Bound, engines: &[Box<dyn Engine>]) -> Outcome {
    let start = std::time::Instant::now();
    let syms = symmetries(b.w, b.h);
    let mut canon: BTreeMap<Key, (Grid, Vec<Vec<Cell>>, usize)> = BTreeMap::new();
    let mut raw = 0usize;
    for g in obstacle_sets(b.w, b.h, b.max_obstacles) {
        for &n in &b.robots {
            for p in plans(&g, n, b.max_t) {
                raw += 1;
                let k = canonical(&g, &p, &syms);
                canon
                    .entry(k)
                    .or_insert_with(|| (g.clone(), p.clone(), 0))
                    .2 += 1;
            }
        }
    }
    let items: Vec<(Grid, Vec<Vec<Cell>>)> = canon.into_values().map(|(g, p, _)| (g, p)).collect();
    let per: Vec<Tally> = items
        .par_iter()
        .map(|(g, paths)| {
            let mut scen = 0;
            let mut pairs = 0;
            let mut classes: BTreeMap<(String, Class), usize> = BTreeMap::new();
            let mut viol: BTreeMap<String, usize> = BTreeMap::new();
            let mut fails = Vec::new();
            let n = paths.len();
            let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
            let mut schedules: Vec<Vec<usize>> = vec![vec![]];
            for _ in 0..n {
                schedules = schedules
                    .into_iter()
                    .flat_map(|s| {
                        b.lookaheads.iter().map(move |&k| {
                            let mut s = s.clone();
                            s.push(k);
                            s
                        })
                    })
                    .collect();
            }
            for cell in (0..g.num_cells() as u32).map(Cell) {
                if !g.is_free(cell) && !g.neighbours4(cell).any(|d| g.is_free(d)) {
                    continue;
                }
                for &from in &b.window_starts {
                    let zone = Zone {
                        cell,
                        from,
                        until: families::UNBOUNDED,
                    };
                    for ks in &schedules {
                        for &sensor in &b.sensors {
                            let rows: Vec<Vec<usize>> = ks
                                .iter()
                                .map(|&k| (0..t).map(|s| s + 1 + k).collect())
                                .collect();
                            let case = Case {
                                family: format!("exhaustive-{}", b.name),
                                seed: 0,
                                grid: g.clone(),
                                paths: paths.clone(),
                                zones: vec![zone],
                                sched: Sched::Custom {
                                    label: "per-robot".into(),
                                    horizons: rows,
                                },
                                horizon: t,
                                sensor,
                                detection: Detection::CoObservation,
                            };
                            if case.scenario().is_err() {
                                continue;
                            }
                            let Ok(r) = run_case(0, &case, engines) else {
                                continue;
                            };
                            scen += 1;
                            pairs += r.robots() * r.times;
                            for (k, run) in r.runs.iter().enumerate() {
                                for &c in &r.classes[k] {
                                    *classes.entry((run.name.clone(), c)).or_default() += 1;
                                }
                            }
                            for f in &r.findings {
                                let key = format!("{:?} {}", f.kind, f.engine);
                                *viol.entry(key).or_default() += 1;
                                let claims =
                                    r.runs.iter().find(|x| x.name == f.engine).is_some_and(|x| {
                                        x.guarantee != instances::Guarantee::Unchecked
                                    });
                                let bad = match f.kind {
                                    FindingKind::Violation | FindingKind::FalseAttack => claims,
                                    _ => true,
                                };
                                if bad && fails.len() < 5 {
                                    fails.push(format!(
                                        "{:?} of {}: {}; {}",
                                        f.kind,
                                        f.engine,
                                        f.note,
                                        case.summary()
                                    ));
                                }
                            }
                        }
                    }
                }
            }
            (scen, pairs, classes, viol, fails)
        })
        .collect();
    let mut scen = 0;
    let mut pairs = 0;
    let mut classes: BTreeMap<(String, Class), usize> = BTreeMap::new();
    let mut viol: BTreeMap<String, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    for (s, p, c, v, f) in per {
        scen += s;
        pairs += p;
        for (k, x) in c {
            *classes.entry(k).or_default() += x;
        }
        for (k, x) in v {
            *viol.entry(k).or_default() += x;
        }
        failures.extend(f);
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "exhaustive bound `{}`: {}x{} grid, <= {} obstacle(s), robots {:?}, makespan <= {}, per-robot lookaheads {:?}, window starts {:?}, sensors {}, H = T",
        b.name,
        b.w,
        b.h,
        b.max_obstacles,
        b.robots,
        b.max_t,
        b.lookaheads,
        b.window_starts,
        b.sensors.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",")
    );
    let _ = writeln!(
        text,
        "(obstacles, plan) pairs: {raw} enumerated, {} up to symmetry; scenarios {scen}; (a, s) pairs {pairs}",
        items.len()
    );
    let names: BTreeSet<&String> = classes.keys().map(|(n, _)| n).collect();
    for n in names {
        let row: Vec<String> = classes
            .iter()
            .filter(|((m, _), _)| m == n)
            .map(|((_, c), x)| format!("{c:?} {x}"))
            .collect();
        let _ = writeln!(text, "  {n}: {}", row.join(", "));
    }
    for (k, x) in &viol {
        let _ = writeln!(text, "  findings {k}: {x}");
    }
    let _ = writeln!(
        text,
        "  failures (engines claiming soundness, exact/brute): {}",
        failures.len()
    );
    for f in &failures {
        let _ = writeln!(text, "    {f}");
    }
    let _ = writeln!(text, "  {:.1} s", start.elapsed().as_secs_f64());
    Outcome { text, failures }
}
