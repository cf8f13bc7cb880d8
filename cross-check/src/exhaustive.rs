//! The exhaustive small-scope mode: every scenario within a stated bound, up to symmetry,
//! decided with a checked ground truth.
//!
//! # SEMANTICS
//!
//! A bound ([`Bound`]) fixes a `W x H` grid (and, for `orientations = 2`, its transpose
//! `H x W`), at most `max_obstacles` obstacles, a robot count, the makespan bound, the
//! per-robot lookaheads, the window starts of the single forbidden cell and the sensors.
//! Enumerated: every obstacle set with a connected free part, every valid plan (§2; each
//! robot's path without trailing waits, makespan `1..=max_t`), every forbidden cell (free,
//! or an obstacle next to a free cell, opened to the attacker as in §7) with every window
//! `[from, ∞)`, `from` in the bound's list, that the plan respects (§1), every per-robot
//! schedule `h_i(s) = s + 1 + k_i` with `k_i` from the lookaheads, every sensor;
//! co-observation detection (§4), `H = T` (§5).
//!
//! **Canonical forms** (each a bijection or an equivalence of the §5 question, so that the
//! reduced set decides the same `(a, s)` questions as the full one):
//!
//! - *Grid symmetry and robot renumbering* (lemma **S**): an isometry `g` of the grid (the
//!   dihedral group of the rectangle, including the transposition onto the other
//!   orientation) maps cells, 4-neighbourhoods, von Neumann and Moore neighbourhoods onto
//!   themselves, so `(a, s)` is secure in a scenario iff `(π(a), s)` is secure in its image
//!   under `g` and a robot renumbering `π` (§1–§5 use only adjacency, `obs` and robot
//!   identity). Plans are generated with their start cells in increasing order (one
//!   numbering per labelled plan) and kept iff they are the smallest image under the grid's
//!   symmetries; the scenarios of a kept plan are reduced further by its stabilizer (the
//!   symmetries that map the plan onto itself, with the renumbering they induce).
//! - *Horizons past the end* (lemma **H**): §3 fixes `y_u^i = x_u^i` only for
//!   `u < min(h_i(s), H + 1)`, so two schedules with the same `min(h_i(s), H + 1)` for every
//!   `(i, s < T)` have the same continuations and the same answers. Each robot's row is
//!   replaced by its clamped row `min(s + 1 + k_i, T + 1)` and equal rows are run once
//!   (with `T = 1` every lookahead gives the row `[2]`). The engines are run on the clamped
//!   row, which is itself a valid schedule (`≥ s + 2`, non-decreasing).
//! - *Window after the horizon* (lemma **W**): a window `[from, ∞)` with `from > H` makes
//!   `F(t)` empty for every `t ≤ H`; §5 (1) then fails for every walk, so every `(a, s)` is
//!   secure and no engine can be violated (a violation needs a reference `Attack`). Such
//!   scenarios are counted, not run.
//!
//! **Ground truth** ([`Truth`], per `(a, s)`, from a checked source only):
//!
//! - `Secure` iff the certified engine or the exact engine answered `Secure` with a
//!   certificate (continuations) that the trusted checker ([`checker`]) accepted: the
//!   certificate is the proof (§6, no SAT solver needed).
//! - `Attack` iff the exact engine answered `Attack`, the checker accepted its walk, and the
//!   brute-force oracle (explicit enumeration, no code shared with exact's SAT encoding) also
//!   answers `Attack`.
//! - otherwise `Unsettled` (a budget, or a disagreement, which is a failure).
//!
//! A pair is **settled** when its truth is `Secure` or `Attack`. The certified engine runs
//! first; exact runs only where certified did not give a checked `Secure`, brute only where
//! exact did not give a checked `Secure`. On a seeded sample of the scenarios (one in
//! [`SAMPLE_EVERY`], chosen by a hash of the scenario and the seed) exact and brute run on
//! every pair, and exact is compared with brute and with the certified truth. A `paper`
//! violation is therefore: paper answers `Secure` at every `s < T` for an attacker whose
//! checked truth is `Attack` at some `s`.

pub use crate::bound::{bound, bounds, Bound, SAMPLE_EVERY};
use crate::error::{Error, Result};
use crate::proof::{fnv, item_digest_hex, Counts, EngineCounts, ProofRecord, ViolationRecord};
use crate::run::check_certificate;
use families::{Case, Sched, Zone};
use instances::decision::{Decision, Guarantee, Verdict};
use instances::problem::ProblemView;
use instances::Cell;
use instances::Detection;
use instances::Engine;
use instances::Grid;
use planner::generate::free_connected;
use rayon::prelude::*;

use std::collections::BTreeMap;
use std::fmt::Write as _;

/// A symmetry of the grid as a map of coordinates (onto the same `w x h` shape).
type Sym = Box<dyn Fn(u32, u32) -> (u32, u32) + Sync>;

/// The symmetries of a `w x h` grid that keep its shape: 8 for a square, 4 otherwise.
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

/// A (obstacles, plan) key: sorted obstacle cells, sorted paths.
type Key = (Vec<u32>, Vec<Vec<u32>>);

fn image(g: &Grid, paths: &[Vec<Cell>], f: &Sym) -> (Vec<u32>, Vec<Vec<u32>>) {
    let w = g.width();
    let map = |c: Cell| {
        let (x, y) = g.xy(c);
        let (a, b) = f(x, y);
        b * w + a
    };
    let mut obs: Vec<u32> = g.blocked().iter().map(map).collect();
    obs.sort_unstable();
    let ps: Vec<Vec<u32>> = paths
        .iter()
        .map(|p| p.iter().map(|&c| map(c)).collect())
        .collect();
    (obs, ps)
}

/// A canonical (obstacles, plan): the representative of its orbit under lemma S.
#[derive(Clone, Debug)]
pub struct Item {
    /// The grid with its obstacles.
    pub grid: Grid,
    /// The paths (start cells increasing).
    pub paths: Vec<Vec<Cell>>,
    /// Labelled (obstacles, plan) pairs in its orbit, over every orientation.
    pub orbit: u64,
    /// The stabilizer: per symmetry that maps the plan onto itself, the cell map (as a
    /// table over cells) and the robot renumbering `perm[i] = j` it induces.
    pub stabilizer: Vec<(Vec<u32>, Vec<usize>)>,
}

/// Every valid plan of `n` robots with makespan `1..=max_t` on `g` whose start cells
/// increase with the robot index (paths without trailing waits), by joint extension.
fn plans(g: &Grid, n: usize, max_t: usize, mut keep: impl FnMut(Vec<Vec<Cell>>)) {
    let free: Vec<Cell> = g.free().iter().collect();
    let mut starts: Vec<Vec<Cell>> = vec![vec![]];
    for _ in 0..n {
        let mut next = Vec::new();
        for s in &starts {
            for &c in &free {
                if s.last().is_none_or(|&l| c.0 > l.0) {
                    let mut t = s.clone();
                    t.push(c);
                    next.push(t);
                }
            }
        }
        starts = next;
    }
    fn extend(
        g: &Grid,
        cur: &mut Vec<Vec<Cell>>,
        left: usize,
        keep: &mut dyn FnMut(Vec<Vec<Cell>>),
    ) {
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
                // One representative per plan: trailing waits dropped, and the last step
                // must move some robot (else it is a shorter plan, enumerated there).
                let mut trimmed = cur.clone();
                for p in &mut trimmed {
                    while p.len() > 1 && p[p.len() - 1] == p[p.len() - 2] {
                        p.pop();
                    }
                }
                if trimmed.iter().map(|p| p.len()).max() == Some(cur[0].len()) {
                    keep(trimmed);
                }
                extend(g, cur, left - 1, keep);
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
        extend(g, &mut cur, max_t, &mut keep);
    }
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

fn factorial(n: usize) -> u64 {
    (1..=n as u64).product()
}

/// The canonical (obstacles, plan) items of a bound, in a fixed order, and the number of
/// labelled (obstacles, plan) pairs enumerated (every orientation).
pub fn items(b: &Bound) -> (u64, Vec<Item>) {
    let syms = symmetries(b.w, b.h);
    let group = syms.len() as u64 * u64::from(b.orientations) * factorial(b.robots);
    let mut raw = 0u64;
    let mut out = Vec::new();
    for g in obstacle_sets(b.w, b.h, b.max_obstacles) {
        // A set of obstacles that is not the smallest image of itself is covered by the
        // smallest one's plans (lemma S).
        plans(&g, b.robots, b.max_t, |p| {
            raw += factorial(b.robots) * u64::from(b.orientations);
            let own = {
                let (o, mut ps) = image(&g, &p, &syms[0]);
                ps.sort();
                (o, ps)
            };
            let mut stab = Vec::new();
            for f in &syms {
                let (o, ps) = image(&g, &p, f);
                let mut sorted = ps.clone();
                sorted.sort();
                let k: Key = (o, sorted);
                match k.cmp(&own) {
                    std::cmp::Ordering::Less => return,
                    std::cmp::Ordering::Equal => {
                        let perm: Vec<usize> = ps
                            .iter()
                            .map(|q| own.1.iter().position(|r| r == q).expect("same set"))
                            .collect();
                        let table: Vec<u32> = (0..g.num_cells() as u32)
                            .map(|c| {
                                let (x, y) = g.xy(Cell(c));
                                let (a, bb) = f(x, y);
                                bb * g.width() + a
                            })
                            .collect();
                        stab.push((table, perm));
                    }
                    std::cmp::Ordering::Greater => {}
                }
            }
            let orbit = group / stab.len() as u64;
            out.push(Item {
                grid: g.clone(),
                paths: p,
                orbit,
                stabilizer: stab,
            });
        });
    }
    (raw, out)
}

/// The checked ground truth of one `(a, s)` (see the module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Truth {
    /// A checked `Secure` certificate (certified's or exact's).
    Secure,
    /// Exact's checked walk, confirmed by brute force.
    Attack,
    /// Neither (a budget, or a disagreement reported as a failure).
    Unsettled,
}

impl Truth {
    fn code(self) -> char {
        match self {
            Truth::Secure => 'S',
            Truth::Attack => 'A',
            Truth::Unsettled => '?',
        }
    }
}

fn vcode(v: Option<Verdict>) -> char {
    match v {
        Some(Verdict::Secure) => 'S',
        Some(Verdict::Attack) => 'A',
        Some(Verdict::Unknown) => 'U',
        None => '-',
    }
}

/// The engines of a run: the compared (fast) ones and the two that make the truth.
pub struct Engines<'e> {
    /// Compared against the truth (all given engines but `exact` and `brute`); the one named
    /// `certified`, if any, also settles `Secure` pairs.
    pub fast: Vec<&'e dyn Engine>,
    /// The exact SAT engine.
    pub exact: &'e dyn Engine,
    /// The brute-force oracle.
    pub brute: &'e dyn Engine,
}

/// What one scenario gave.
#[derive(Default)]
struct ScenarioOut {
    line: String,
    pairs: usize,
    counts: Counts,
    violations: Vec<ViolationRecord>,
    failures: Vec<String>,
}

/// Decides one scenario (see the module docs); `full`: exact and brute on every pair.
fn scenario(case: &Case, id: &str, eng: &Engines<'_>, full: bool) -> Option<ScenarioOut> {
    let sc = case.scenario().ok()?;
    let view = ProblemView::from_scenario(&sc);
    let times = view.decision_times().len();
    let n = case.robots();
    let mut o = ScenarioOut::default();
    let fails = |o: &mut ScenarioOut, what: String| {
        if o.failures.len() < 5 {
            o.failures.push(format!("{what}; {}", case.summary()));
        }
    };
    // Fast engines on every pair.
    let mut fast: Vec<(String, Guarantee, Vec<Option<Decision>>)> = Vec::new();
    for e in &eng.fast {
        let mut ds = Vec::with_capacity(n * times);
        match e.prepare(view) {
            Ok(sess) => {
                for a in 0..n {
                    for s in 0..times {
                        ds.push(sess.decide(a, s).ok());
                    }
                }
            }
            Err(_) => ds.resize(n * times, None),
        }
        fast.push((e.name(), e.guarantee(), ds));
    }
    let exact = eng.exact.prepare(view).ok();
    let brute = eng.brute.prepare(view).ok();
    let mut truth = Vec::with_capacity(n * times);
    for a in 0..n {
        for s in 0..times {
            let i = a * times + s;
            let mut t = Truth::Unsettled;
            // Certified's Secure, if its certificate is accepted.
            for (name, g, ds) in &fast {
                if *g == Guarantee::Unchecked {
                    continue;
                }
                let Some(d) = &ds[i] else { continue };
                match check_certificate(&view, d) {
                    Ok(true) => {
                        o.counts.certificates_checked += 1;
                        if d.verdict() == Verdict::Secure && name == "certified" {
                            t = Truth::Secure;
                            o.counts.settled_by_certified += 1;
                        }
                    }
                    Ok(false) => {}
                    Err(why) => {
                        o.counts.certificates_rejected += 1;
                        fails(
                            &mut o,
                            format!("certificate of {name} at r{a}, s = {s}: {why}"),
                        );
                    }
                }
            }
            if t == Truth::Secure && !full {
                truth.push(t);
                continue;
            }
            let secure_by_certificate = t == Truth::Secure;
            let ex = exact.as_ref().and_then(|x| x.decide(a, s).ok());
            o.counts.exact_calls += 1;
            let mut exact_final = None;
            if let Some(d) = &ex {
                match check_certificate(&view, d) {
                    Ok(true) => {
                        o.counts.certificates_checked += 1;
                        exact_final = Some(d.verdict());
                    }
                    Ok(false) => {}
                    Err(why) => {
                        o.counts.certificates_rejected += 1;
                        fails(
                            &mut o,
                            format!("certificate of exact at r{a}, s = {s}: {why}"),
                        );
                    }
                }
            }
            if exact_final == Some(Verdict::Secure) && !full {
                o.counts.settled_by_exact += 1;
                truth.push(Truth::Secure);
                continue;
            }
            let br = brute
                .as_ref()
                .and_then(|x| x.decide(a, s).ok())
                .map(|d| d.verdict())
                .filter(|v| *v != Verdict::Unknown);
            o.counts.brute_calls += 1;
            if let (Some(e), Some(b)) = (exact_final, br) {
                o.counts.exact_brute_compared += 1;
                if e != b {
                    o.counts.exact_brute_disagree += 1;
                    fails(&mut o, format!("exact {e:?}, brute {b:?} at r{a}, s = {s}"));
                }
            }
            t = match (exact_final, br) {
                (Some(Verdict::Attack), Some(Verdict::Attack)) => Truth::Attack,
                (Some(Verdict::Secure), Some(Verdict::Secure)) => Truth::Secure,
                (Some(Verdict::Secure), None) => Truth::Secure,
                _ if secure_by_certificate && exact_final != Some(Verdict::Attack) => Truth::Secure,
                _ => Truth::Unsettled,
            };
            if secure_by_certificate && t != Truth::Secure {
                fails(
                    &mut o,
                    format!("certified's accepted Secure certificate at r{a}, s = {s} against exact {exact_final:?} / brute {br:?}"),
                );
                t = Truth::Unsettled;
            }
            if t == Truth::Attack {
                o.counts.settled_attack += 1;
            }
            if t == Truth::Unsettled {
                o.counts.unsettled += 1;
            }
            truth.push(t);
        }
    }
    o.pairs = n * times;
    // Classify every fast engine.
    let mut line = String::with_capacity(64);
    let _ = write!(line, "{id} T=");
    line.extend(truth.iter().map(|t| t.code()));
    for (name, g, ds) in &fast {
        let _ = write!(line, " {name}=");
        line.extend(ds.iter().map(|d| vcode(d.as_ref().map(Decision::verdict))));
        let mut c = EngineCounts::default();
        for a in 0..n {
            let v = |s: usize| ds[a * times + s].as_ref().map(Decision::verdict);
            let certifies = times > 0 && (0..times).all(|s| v(s) == Some(Verdict::Secure));
            let mut violated = None;
            for s in 0..times {
                let tr = truth[a * times + s];
                match (v(s), tr) {
                    (None, _) => c.skipped += 1,
                    (_, Truth::Unsettled) => c.unsettled += 1,
                    (Some(Verdict::Secure), Truth::Attack) => {
                        if certifies || *g != Guarantee::Unchecked {
                            c.violation += 1;
                            violated.get_or_insert(s);
                        } else {
                            c.disagreement += 1;
                        }
                    }
                    (Some(Verdict::Unknown), Truth::Secure) => c.gap += 1,
                    (Some(Verdict::Attack), Truth::Secure) => c.false_attack += 1,
                    _ => c.agree += 1,
                }
            }
            c.attackers += 1;
            c.certified += u64::from(certifies);
            if let Some(s) = violated {
                c.attackers_violated += 1;
                if *g != Guarantee::Unchecked {
                    fails(
                        &mut o,
                        format!("soundness violation of {name} at r{a}, s = {s}"),
                    );
                }
                o.violations.push(ViolationRecord {
                    engine: name.clone(),
                    id: id.to_string(),
                    attacker: a,
                    s,
                    robots: n,
                    cells: case.grid.num_cells(),
                    obstacles: case.grid.blocked().iter().count(),
                    makespan: case.makespan(),
                    summary: case.summary(),
                    mechanism: Vec::new(),
                });
            }
        }
        o.counts.engines.entry(name.clone()).or_default().add(&c);
    }
    o.line = line;
    Some(o)
}

/// The clamped row of a lookahead `k` for makespan `t` (lemma H).
fn row(k: usize, t: usize) -> Vec<usize> {
    (0..t).map(|s| (s + 1 + k).min(t + 1)).collect()
}

/// The scenarios of an item: `(case, id)` after lemmas H and W and the stabilizer, plus the
/// number of labelled scenarios they stand for and the number skipped by lemma W (both
/// over the item's whole orbit).
fn item_scenarios(b: &Bound, it: &Item) -> (Vec<(Case, String)>, u64, u64) {
    let g = &it.grid;
    let n = it.paths.len();
    let t = it.paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
    let sensors = b.sensor_models();
    // Per robot: clamped row -> how many lookaheads give it.
    let mut rows: Vec<(Vec<usize>, u64)> = Vec::new();
    for &k in &b.lookaheads {
        let r = row(k, t);
        match rows.iter_mut().find(|(x, _)| *x == r) {
            Some((_, m)) => *m += 1,
            None => rows.push((r, 1)),
        }
    }
    let mut choices: Vec<(Vec<usize>, u64)> = vec![(vec![], 1)];
    for _ in 0..n {
        choices = choices
            .into_iter()
            .flat_map(|(c, m)| {
                rows.iter().enumerate().map(move |(j, (_, mm))| {
                    let mut c = c.clone();
                    c.push(j);
                    (c, m * mm)
                })
            })
            .collect();
    }
    let padded = |i: usize, u: usize| it.paths[i][u.min(it.paths[i].len() - 1)];
    let mut out = Vec::new();
    let mut raw = 0u64;
    let mut lemma_w = 0u64;
    for cell in (0..g.num_cells() as u32).map(Cell) {
        if !g.is_free(cell) && !g.neighbours4(cell).any(|d| g.is_free(d)) {
            continue;
        }
        for &from in &b.window_starts {
            // The plan must respect the window (SEMANTICS §1), else no scenario.
            if (0..n).any(|i| (from..=t).any(|u| padded(i, u) == cell)) {
                continue;
            }
            for (ch, mult) in &choices {
                let labelled = it.orbit * mult * sensors.len() as u64;
                raw += labelled;
                if from > t {
                    lemma_w += labelled;
                    continue;
                }
                // Smallest image under the stabilizer, else covered by that image.
                let own = (cell.0, ch.clone());
                let dominated = it.stabilizer.iter().any(|(table, perm)| {
                    let mut im = vec![0usize; n];
                    for i in 0..n {
                        im[perm[i]] = ch[i];
                    }
                    (table[cell.0 as usize], im) < own
                });
                if dominated {
                    continue;
                }
                for &sensor in &sensors {
                    let horizons: Vec<Vec<usize>> = ch.iter().map(|&j| rows[j].0.clone()).collect();
                    let case = Case {
                        family: format!("exhaustive-{}", b.name),
                        seed: 0,
                        grid: g.clone(),
                        paths: it.paths.clone(),
                        zones: vec![Zone {
                            cell,
                            from,
                            until: families::UNBOUNDED,
                        }],
                        sched: Sched::Custom {
                            label: "per-robot".into(),
                            horizons: horizons.clone(),
                        },
                        horizon: t,
                        sensor,
                        detection: Detection::CoObservation,
                    };
                    let id = format!(
                        "o{:?} p{:?} z{}@{} h{:?} {sensor}",
                        g.blocked().iter().map(|c| c.0).collect::<Vec<_>>(),
                        it.paths
                            .iter()
                            .map(|p| p.iter().map(|c| c.0).collect::<Vec<_>>())
                            .collect::<Vec<_>>(),
                        cell.0,
                        from,
                        horizons
                    )
                    .replace(' ', "");
                    out.push((case, id));
                }
            }
        }
    }
    (out, raw, lemma_w)
}

/// Whether scenario `id` is in the seeded exact-vs-brute sample.
fn sampled(id: &str, seed: u64) -> bool {
    let mut z = fnv(id.as_bytes()) ^ seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) % SAMPLE_EVERY == 0
}

/// The result of one item.
pub struct ItemOut {
    /// Digest of its per-scenario result lines.
    pub digest: u64,
    counts: Counts,
    violations: Vec<ViolationRecord>,
    failures: Vec<String>,
}

/// Runs one item; `full`: exact and brute on every pair of every scenario (the replay),
/// else on the seeded sample only.
pub fn run_item(b: &Bound, it: &Item, eng: &Engines<'_>, seed: u64, full: bool) -> ItemOut {
    let (cases, raw, lemma_w) = item_scenarios(b, it);
    let mut counts = Counts {
        scenarios_enumerated: raw,
        scenarios_lemma_w: lemma_w,
        ..Counts::default()
    };
    let mut lines = String::new();
    let mut violations = Vec::new();
    let mut failures = Vec::new();
    for (case, id) in &cases {
        let full_here = full || sampled(id, seed);
        let Some(o) = scenario(case, id, eng, full_here) else {
            failures.push(format!("not a scenario: {id}"));
            continue;
        };
        counts.scenarios += 1;
        counts.scenarios_sampled += u64::from(full_here);
        counts.pairs += o.pairs as u64;
        counts.add(&o.counts);
        lines.push_str(&o.line);
        lines.push('\n');
        violations.extend(o.violations);
        failures.extend(o.failures);
    }
    ItemOut {
        digest: fnv(lines.as_bytes()),
        counts,
        violations,
        failures,
    }
}

/// Settings of an exhaustive run.
pub struct RunConfig {
    /// `(i, n)`: only the items with `index % n == i`.
    pub shard: (u64, u64),
    /// Seed of the exact-vs-brute sample.
    pub seed: u64,
    /// The command line, for the record.
    pub command: String,
    /// Show a progress bar (on a terminal only).
    pub progress: bool,
}

/// Runs a bound (see the module docs); the proof record holds the counts and digests.
///
/// # Errors
/// [`Error::BadShard`] for a bad shard.
pub fn run(b: &Bound, eng: &Engines<'_>, cfg: &RunConfig) -> Result<ProofRecord> {
    let start = std::time::Instant::now();
    let (si, sn) = cfg.shard;
    if sn == 0 || si >= sn {
        return Err(Error::BadShard {
            index: si,
            count: sn,
        });
    }
    let (raw, all) = items(b);
    let mine: Vec<(u64, &Item)> = all
        .iter()
        .enumerate()
        .map(|(k, it)| (k as u64, it))
        .filter(|(k, _)| k % sn == si)
        .collect();
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let progress = crate::progress::Progress::counting(
        mine.len() as u64,
        cfg.progress && tty,
        "plans",
        "violations",
    );
    let outs: Vec<(u64, ItemOut)> = mine
        .par_iter()
        .map(|&(k, it)| {
            let o = run_item(b, it, eng, cfg.seed, false);
            progress.tick(o.violations.len());
            (k, o)
        })
        .collect();
    progress.finish();
    let mut counts = Counts {
        plans_enumerated: if si == 0 { raw } else { 0 },
        plans_canonical: mine.len() as u64,
        ..Counts::default()
    };
    let mut violations = Vec::new();
    let mut failures = Vec::new();
    let mut digests = Vec::new();
    for (k, o) in outs {
        counts.add(&o.counts);
        violations.extend(o.violations);
        failures.extend(o.failures);
        digests.push((k, item_digest_hex(o.digest)));
    }
    classify(eng, &mut violations, b);
    let mut rec = ProofRecord::new(b.clone(), cfg.command.clone(), cfg.shard, cfg.seed);
    rec.counts = counts;
    rec.items_total = all.len() as u64;
    rec.violations = violations;
    rec.failures = failures;
    rec.items = digests;
    rec.seconds = start.elapsed().as_secs_f64();
    rec.seal();
    Ok(rec)
}

/// The case of a violation record, rebuilt from its scenario id by re-enumerating the
/// bound's item (ids are unique within a bound).
pub fn case_of(b: &Bound, id: &str) -> Option<Case> {
    let (_, all) = items(b);
    all.iter()
        .flat_map(|it| item_scenarios(b, it).0)
        .find(|(_, i)| i == id)
        .map(|(c, _)| c)
}

/// Labels every violation with its mechanism ([`crate::shrink::mechanism`]: `per-robot`,
/// `window`, `parked`, `obstacle-zone`, the sensor), computed on the scenario itself.
fn classify(eng: &Engines<'_>, violations: &mut [ViolationRecord], b: &Bound) {
    if violations.is_empty() {
        return;
    }
    let (_, all) = items(b);
    let mut cases: BTreeMap<String, Case> = BTreeMap::new();
    let wanted: std::collections::BTreeSet<&str> =
        violations.iter().map(|v| v.id.as_str()).collect();
    for it in &all {
        for (c, id) in item_scenarios(b, it).0 {
            if wanted.contains(id.as_str()) {
                cases.insert(id, c);
            }
        }
    }
    violations.par_iter_mut().for_each(|v| {
        let Some(case) = cases.get(&v.id) else { return };
        let Some(e) = eng.fast.iter().find(|e| e.name() == v.engine) else {
            return;
        };
        let shows = |c: &Case, a: usize| crate::run::shows_violation(c, *e, eng.exact, a);
        v.mechanism = crate::shrink::mechanism(case, v.attacker, &shows);
    });
}

/// The printed table of a record.
pub fn text(rec: &ProofRecord) -> String {
    let c = &rec.counts;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "exhaustive bound `{}`: {}{}",
        rec.bound.name,
        rec.bound.describe(),
        if rec.shard.1 > 1 {
            format!(", shard {}/{}", rec.shard.0, rec.shard.1)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        t,
        "(obstacles, plan) pairs: {} enumerated, {} up to symmetry (this run: {} of {}); scenarios: {} enumerated, {} implied secure by lemma W, {} run up to symmetry and lemma H; (a, s) pairs {}",
        c.plans_enumerated,
        rec.items_total,
        c.plans_canonical,
        rec.items_total,
        c.scenarios_enumerated,
        c.scenarios_lemma_w,
        c.scenarios,
        c.pairs
    );
    let _ = writeln!(
        t,
        "truth: {} pairs settled by certified's checked certificate, {} by exact's, {} attacks (exact's checked walk + brute), {} unsettled",
        c.settled_by_certified, c.settled_by_exact, c.settled_attack, c.unsettled
    );
    let _ = writeln!(
        t,
        "exact vs brute: {} pairs compared ({} scenarios of the seeded 1/{} sample with every pair, seed {}; elsewhere every pair without a checked Secure), {} disagree; {} exact calls, {} brute calls; {} certificates checked, {} rejected",
        c.exact_brute_compared,
        c.scenarios_sampled,
        SAMPLE_EVERY,
        rec.seed,
        c.exact_brute_disagree,
        c.exact_calls,
        c.brute_calls,
        c.certificates_checked,
        c.certificates_rejected
    );
    for (name, e) in &c.engines {
        let EngineCounts {
            agree,
            violation,
            disagreement,
            gap,
            false_attack,
            unsettled,
            skipped,
            attackers,
            certified,
            attackers_violated,
        } = e;
        let _ = writeln!(
            t,
            "  {name}: agree {agree}, violation {violation}, disagreement {disagreement}, gap {gap}, false attack {false_attack}, unsettled {unsettled}, skipped {skipped}; attackers {attackers}, certified {certified}, violated {attackers_violated}"
        );
    }
    let mut mech: BTreeMap<(String, String), usize> = BTreeMap::new();
    for v in &rec.violations {
        *mech
            .entry((v.engine.clone(), v.mechanism.join("+")))
            .or_default() += 1;
    }
    for ((e, m), x) in &mech {
        let _ = writeln!(t, "  violations of {e} by mechanism {m}: {x}");
    }
    let mut family: BTreeMap<(String, &str), usize> = BTreeMap::new();
    for v in &rec.violations {
        *family
            .entry((v.engine.clone(), mechanism_family(&v.mechanism)))
            .or_default() += 1;
    }
    for ((e, f), x) in &family {
        let _ = writeln!(t, "  violations of {e}, {f}: {x}");
    }
    for (e, v) in rec.minimal() {
        let _ = writeln!(
            t,
            "  smallest violation of {e} ({} robots, {} cells, T = {}, mechanism {}): r{} at s = {}; {}",
            v.robots,
            v.cells,
            v.makespan,
            v.mechanism.join("+"),
            v.attacker,
            v.s,
            v.summary
        );
    }
    let _ = writeln!(
        t,
        "  failures (engines claiming soundness, exact/brute, certificates): {}",
        rec.failures.len()
    );
    for f in rec.failures.iter().take(20) {
        let _ = writeln!(t, "    {f}");
    }
    let _ = writeln!(t, "  digest {}; {:.1} s", rec.digest, rec.seconds);
    t
}

/// Writes each engine's smallest violation of a record ([`ProofRecord::minimal`]) into
/// `dir` as `exhaustive-<bound>-<engine>-smallest.yaml` (replayable with
/// `hola verify --scenario`, `hola exact --scenario`) and an SVG of the exact engine's attack.
///
/// # Errors
/// [`Error::ShrunkInvalid`] when a case is not a scenario, [`Error::Write`] when a file
/// cannot be written.
pub fn write_minimal(
    dir: &std::path::Path,
    rec: &ProofRecord,
    exact: &dyn Engine,
) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
    let mut out = Vec::new();
    for (engine, v) in rec.minimal() {
        let Some(case) = case_of(&rec.bound, &v.id) else {
            continue;
        };
        let base = dir.join(format!("exhaustive-{}-{engine}-smallest", rec.bound.name));
        let mut sc = case.scenario().map_err(Error::ShrunkInvalid)?;
        sc.attackers = vec![v.attacker];
        sc.description = Some(format!(
            "hola cross-check --exhaustive {}: the smallest violation of `{engine}` (fewest robots, then cells, then T; mechanism {}): r{} certified, true attack at s = {}. {}",
            rec.bound.name,
            v.mechanism.join("+"),
            v.attacker,
            v.s,
            case.summary()
        ));
        let yaml = base.with_extension("yaml");
        sc.save(&yaml).map_err(Error::Write)?;
        let svg = base.with_extension("svg");
        let drawing = crate::draw::draw_case(&case, v.attacker, Some(exact), &engine);
        std::fs::write(&svg, drawing).map_err(Error::io(&svg))?;
        out.push(yaml);
        out.push(svg);
    }
    Ok(out)
}

/// The mechanism family of a signature (docs/soundness.md): `M2` (the violation needs its
/// window, which closes a cell of the planned continuations: the signature has `window`),
/// `M1` (an announced move forces a robot whose announcement ended: `per-robot` without
/// `window`), or `other`.
pub fn mechanism_family(signature: &[String]) -> &'static str {
    if signature.iter().any(|m| m == "window") {
        "M2 (a window closes a planned escape)"
    } else if signature.iter().any(|m| m == "per-robot") {
        "M1 (announced move forces a robot)"
    } else {
        "other"
    }
}
