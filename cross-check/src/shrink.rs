//! Delta-debugging shrinking of a case to the smallest one that still shows a finding, and
//! a local search around a finding (neighbours that show the same class).
//!
//! [`shrink`] applies one-step reductions greedily (the first one that keeps the predicate
//! wins, then it starts over) until none does: drop robots, shorten `H`, cut the plan's
//! last or first step, drop forbidden cells, unbound or narrow windows, remove obstacles,
//! cut border rows and columns, use the von Neumann sensor, simplify the schedule (uniform
//! `(p,k)` or full, or one robot's row to the minimum `s + 2`), and make a robot wait where
//! it moved. Every candidate is a valid scenario (SEMANTICS §1–§3) or is skipped.

use families::{extend_rows, Case, Sched, Zone, UNBOUNDED};
use instances::Cell;
use instances::Grid;
use instances::SensorModel;
use planner::rng::Rng;

/// A predicate on a case and an attacker index.
pub trait Shows: Fn(&Case, usize) -> bool {}
impl<F: Fn(&Case, usize) -> bool> Shows for F {}

/// The size of a case, compared lexicographically by the shrinker's report: robots,
/// makespan, horizon, cells, obstacles, zones.
pub fn size(c: &Case) -> (usize, usize, usize, usize, usize, usize) {
    (
        c.robots(),
        c.makespan(),
        c.horizon,
        c.grid.num_cells(),
        c.grid.obstacles().len(),
        c.zones.len(),
    )
}

/// The named schedules a shrink tries, simplest first: `(1,1)`, `(1,2)`, `(2,2)`, `(1,3)`
/// and the whole plan announced (SEMANTICS §3).
fn named_schedules() -> [Sched; 5] {
    [
        Sched::Pk { p: 1, k: 1 },
        Sched::Pk { p: 1, k: 2 },
        Sched::Pk { p: 2, k: 2 },
        Sched::Pk { p: 1, k: 3 },
        Sched::Full,
    ]
}

fn rows(c: &Case) -> Vec<Vec<usize>> {
    c.schedule().horizons
}

fn with_rows(c: &Case, rows: Vec<Vec<usize>>) -> Case {
    let mut d = c.clone();
    let uniform = rows.windows(2).all(|w| w[0] == w[1]);
    d.sched = Sched::Custom {
        label: if uniform {
            c.sched.label()
        } else {
            "per-robot".into()
        },
        horizons: rows,
    };
    d
}

/// Removes column (`col`) or row `at` of the grid when no path uses it; forbidden cells on
/// it are dropped.
fn cut_line(c: &Case, col: bool, at: u32) -> Option<Case> {
    let g = &c.grid;
    let (w, h) = (g.width(), g.height());
    if (col && w <= 2) || (!col && h <= 2) {
        return None;
    }
    let on_line = |cell: Cell| {
        let (x, y) = g.xy(cell);
        if col {
            x == at
        } else {
            y == at
        }
    };
    if c.paths.iter().flatten().any(|&p| on_line(p)) {
        return None;
    }
    let (nw, nh) = if col { (w - 1, h) } else { (w, h - 1) };
    let map = |cell: Cell| -> (u32, u32) {
        let (x, y) = g.xy(cell);
        if col {
            (if x > at { x - 1 } else { x }, y)
        } else {
            (x, if y > at { y - 1 } else { y })
        }
    };
    let obstacles: Vec<(u32, u32)> = g
        .blocked()
        .iter()
        .filter(|&o| !on_line(o))
        .map(map)
        .collect();
    let ng = Grid::with_obstacles(nw, nh, &obstacles);
    let to = |cell: Cell| {
        let (x, y) = map(cell);
        ng.cell(x as i64, y as i64).expect("inside")
    };
    let mut d = c.clone();
    d.paths = c
        .paths
        .iter()
        .map(|p| p.iter().map(|&q| to(q)).collect())
        .collect();
    d.zones = c
        .zones
        .iter()
        .filter(|z| !on_line(z.cell))
        .map(|z| Zone {
            cell: to(z.cell),
            ..*z
        })
        .collect();
    if d.zones.is_empty() {
        return None;
    }
    d.grid = ng;
    Some(d)
}

/// Candidate one-step reductions of `(c, a)`: `(what, case, attacker)`.
pub fn reductions(c: &Case, a: usize) -> Vec<(String, Case, usize)> {
    let mut out = Vec::new();
    let n = c.robots();
    for j in (0..n).filter(|&j| j != a) {
        let mut d = c.clone();
        d.paths.remove(j);
        let mut r = rows(c);
        r.remove(j);
        d = with_rows(&d, r);
        out.push((format!("drop robot r{j}"), d, a - usize::from(j < a)));
    }
    if c.horizon > 1 {
        let mut d = c.clone();
        d.horizon -= 1;
        out.push(("H - 1".into(), d, a));
    }
    let t = c.makespan();
    if t >= 2 {
        let mut d = c.clone();
        d.paths = c.plan().padded(t).paths;
        for p in &mut d.paths {
            p.truncate(t);
            while p.len() > 1 && p[p.len() - 1] == p[p.len() - 2] {
                p.pop();
            }
        }
        out.push(("cut the plan's last step".into(), d.clone(), a));
        d.horizon = c.horizon.saturating_sub(1).max(1);
        out.push(("cut the plan's last step and H - 1".into(), d, a));
        // Drop the first step: time shifts by one.
        let mut d = c.clone();
        d.paths = c
            .paths
            .iter()
            .map(|p| {
                if p.len() > 1 {
                    p[1..].to_vec()
                } else {
                    p.clone()
                }
            })
            .collect();
        d.horizon = c.horizon.saturating_sub(1).max(1);
        d.zones = c
            .zones
            .iter()
            .filter(|z| z.until >= 1)
            .map(|z| Zone {
                from: z.from.saturating_sub(1),
                until: if z.until == UNBOUNDED {
                    UNBOUNDED
                } else {
                    z.until - 1
                },
                ..*z
            })
            .collect();
        let r: Vec<Vec<usize>> = rows(c)
            .iter()
            .map(|row| row.iter().skip(1).map(|h| h - 1).collect())
            .collect();
        let d = with_rows(&d, r);
        if !d.zones.is_empty() {
            out.push(("drop the plan's first step".into(), d, a));
        }
    }
    if c.zones.len() > 1 {
        for k in 0..c.zones.len() {
            let mut d = c.clone();
            let z = d.zones.remove(k);
            out.push((format!("drop forbidden cell {:?}", c.grid.xy(z.cell)), d, a));
        }
    }
    for k in 0..c.zones.len() {
        let z = c.zones[k];
        if z.windowed() {
            let mut d = c.clone();
            d.zones[k] = Zone::always(z.cell);
            out.push((
                format!("unbound the window of {:?}", c.grid.xy(z.cell)),
                d,
                a,
            ));
        }
        if z.until != UNBOUNDED && z.until > z.from {
            let mut d = c.clone();
            d.zones[k].until -= 1;
            out.push(("narrow a window (end)".into(), d, a));
        }
        if z.until != UNBOUNDED && z.from < z.until {
            let mut d = c.clone();
            d.zones[k].from += 1;
            out.push(("narrow a window (start)".into(), d, a));
        }
    }
    for o in c.grid.blocked().iter().filter(|&o| !c.is_forbidden_cell(o)) {
        let mut d = c.clone();
        d.grid.set_blocked(o, false);
        out.push((format!("remove obstacle {:?}", c.grid.xy(o)), d, a));
    }
    let (w, h) = (c.grid.width(), c.grid.height());
    for (col, at) in [(true, 0), (true, w - 1), (false, 0), (false, h - 1)] {
        if let Some(d) = cut_line(c, col, at) {
            let what = if col { "column" } else { "row" };
            out.push((format!("cut {what} {at}"), d, a));
        }
    }
    if c.sensor != SensorModel::VonNeumann {
        let mut d = c.clone();
        d.sensor = SensorModel::VonNeumann;
        out.push(("sensor von-neumann".into(), d, a));
    }
    for sched in named_schedules() {
        if c.sched != sched
            && rows(c)
                != (Case {
                    sched: sched.clone(),
                    ..c.clone()
                })
                .schedule()
                .horizons
        {
            let mut d = c.clone();
            d.sched = sched.clone();
            out.push((format!("schedule {}", sched.label()), d, a));
        }
    }
    let r = rows(c);
    for i in 0..n {
        let min: Vec<usize> = (0..r[i].len()).map(|s| s + 2).collect();
        if r[i] != min {
            let mut r2 = r.clone();
            r2[i] = min;
            out.push((
                format!("r{i} announced one step ahead"),
                with_rows(c, r2),
                a,
            ));
        }
        // Lower one robot's horizon by one wherever that keeps §3.
        let mut r2 = r.clone();
        let mut changed = false;
        for s in (0..r2[i].len()).rev() {
            let next = r2[i].get(s + 1).copied().unwrap_or(usize::MAX);
            if r2[i][s] > s + 2 && r2[i][s] - 1 <= next {
                r2[i][s] -= 1;
                changed = true;
            }
        }
        if changed {
            out.push((format!("r{i} announced one step less"), with_rows(c, r2), a));
        }
    }
    for i in 0..n {
        if c.paths[i].len() > 1 {
            let mut d = c.clone();
            let p = &mut d.paths[i];
            p.pop();
            out.push((format!("r{i} stops one step earlier"), d, a));
            let mut d = c.clone();
            d.paths[i] = vec![c.paths[i][0]];
            out.push((format!("r{i} waits at its start"), d, a));
        }
    }
    let m = measure(c);
    out.retain(|(_, d, da)| *da < d.robots() && measure(d) < m && d.valid());
    out
}

/// A weighted size that every accepted reduction strictly decreases (so shrinking ends):
/// robots, cells, `H`, `T`, zones, obstacles, path lengths, bounded windows and their
/// lengths, a sensor other than von Neumann, and the sum of the horizons.
pub fn measure(c: &Case) -> usize {
    let windows: usize = c
        .zones
        .iter()
        .filter(|z| z.windowed())
        .map(|z| {
            5 + if z.until == UNBOUNDED {
                0
            } else {
                z.until - z.from
            }
        })
        .sum();
    let hs: usize = c.schedule().horizons.iter().flatten().sum();
    10_000 * c.robots()
        + 500 * c.grid.num_cells()
        + 300 * (c.horizon + c.makespan())
        + 40 * c.zones.len()
        + 20 * c.grid.obstacles().len()
        + 10 * c.paths.iter().map(Vec::len).sum::<usize>()
        + windows
        + 2 * usize::from(c.sensor != SensorModel::VonNeumann)
        + hs
}

/// Greedy minimization (see the module docs); returns the smallest case, its attacker and
/// the steps taken. `max_evals` bounds the predicate calls.
pub fn shrink(
    c: &Case,
    a: usize,
    shows: &dyn Fn(&Case, usize) -> bool,
    max_evals: usize,
) -> (Case, usize, Vec<String>) {
    let (mut cur, mut ca) = (c.clone(), a);
    let mut steps = Vec::new();
    let mut evals = 0;
    'outer: loop {
        for (what, d, da) in reductions(&cur, ca) {
            if evals >= max_evals {
                break 'outer;
            }
            evals += 1;
            if shows(&d, da) {
                steps.push(what);
                cur = d;
                ca = da;
                continue 'outer;
            }
        }
        break;
    }
    // Give the schedule a plain label when it equals a named one.
    let r = cur.schedule().horizons;
    for sched in named_schedules() {
        let d = Case {
            sched: sched.clone(),
            ..cur.clone()
        };
        if d.schedule().horizons == r {
            cur = d;
            break;
        }
    }
    (cur, ca, steps)
}

/// Random neighbours of a case: one robot's horizons changed, one window shifted, or one
/// robot's path suffix replaced by a random walk; every neighbour is valid.
pub fn neighbours(c: &Case, rng: &mut Rng, count: usize) -> Vec<Case> {
    let mut out = Vec::new();
    let mut tries = 0;
    while out.len() < count && tries < count * 20 {
        tries += 1;
        let mut d = c.clone();
        match rng.index(3) {
            0 => {
                let mut r = rows(c);
                let i = rng.index(r.len());
                let s = rng.index(r[i].len().max(1));
                if rng.chance(1, 2) {
                    for h in r[i].iter_mut().skip(s) {
                        *h += 1;
                    }
                } else if r[i].get(s).is_some_and(|&h| h > s + 2) {
                    for h in r[i].iter_mut().take(s + 1) {
                        *h = (*h).saturating_sub(1);
                    }
                }
                let r = extend_rows(&r, c.horizon.max(1));
                d = with_rows(c, r);
            }
            1 => {
                if c.zones.is_empty() {
                    continue;
                }
                let k = rng.index(c.zones.len());
                let z = &mut d.zones[k];
                if rng.chance(1, 2) {
                    z.from = if rng.chance(1, 2) {
                        z.from + 1
                    } else {
                        z.from.saturating_sub(1)
                    };
                } else if z.until == UNBOUNDED {
                    z.until = z.from + rng.index(3);
                } else {
                    z.until = if rng.chance(1, 2) {
                        z.until + 1
                    } else {
                        z.until.saturating_sub(1)
                    };
                }
            }
            _ => {
                let i = rng.index(c.robots());
                let t = rng.index(c.paths[i].len());
                let p = &mut d.paths[i];
                p.truncate(t + 1);
                for _ in 0..rng.index(3) + 1 {
                    let last = *p.last().expect("non-empty");
                    let opts: Vec<Cell> = c.grid.moves(last).collect();
                    p.push(opts[rng.index(opts.len())]);
                }
            }
        }
        if d != *c && d.valid() {
            out.push(d);
        }
    }
    out
}

/// Whether the finding `shows` for `a` needs a window: some zone of `c` is windowed,
/// dropping the windowed zones removes the finding (they matter), and forbidding every
/// zone's cell at all times removes it too, or makes the case invalid because the plan
/// stands on a cell outside its window (their time bounds matter).
pub fn window_needed(c: &Case, a: usize, shows: &dyn Fn(&Case, usize) -> bool) -> bool {
    if !c.zones.iter().any(Zone::windowed) {
        return false;
    }
    let mut dropped = c.clone();
    dropped.zones.retain(|z| !z.windowed());
    if !dropped.zones.is_empty() && dropped.valid() && shows(&dropped, a) {
        return false;
    }
    let mut always = c.clone();
    for z in &mut always.zones {
        *z = Zone::always(z.cell);
    }
    !(always.valid() && shows(&always, a))
}

/// Which features a shrunk finding needs (its *mechanism* signature): `per-robot` (no
/// uniform `(1,k)`, `(k,k)` or full schedule shows it), `window` (unbounding every window
/// removes it), `obstacle-zone` (a forbidden cell is an obstacle), `parked` (a window begins
/// while a robot stands on or beside its cell), `moore`/`radius-2`/… (the sensor).
pub fn mechanism(c: &Case, a: usize, shows: &dyn Fn(&Case, usize) -> bool) -> Vec<String> {
    let mut f = Vec::new();
    let r = c.schedule().horizons;
    let uniform = r.windows(2).all(|w| w[0] == w[1]);
    if !uniform {
        let any_uniform = [
            Sched::Pk { p: 1, k: 1 },
            Sched::Pk { p: 1, k: 2 },
            Sched::Pk { p: 1, k: 3 },
            Sched::Pk { p: 2, k: 2 },
            Sched::Pk { p: 3, k: 3 },
            Sched::Full,
        ]
        .into_iter()
        .any(|s| {
            let d = Case {
                sched: s,
                ..c.clone()
            };
            d.valid() && shows(&d, a)
        });
        if !any_uniform {
            f.push("per-robot".to_string());
        }
    }
    if c.zones.iter().any(Zone::windowed) {
        if window_needed(c, a, shows) {
            f.push("window".into());
        }
        let parked = c.zones.iter().any(|z| {
            z.from >= 1
                && (0..c.robots()).any(|i| {
                    let here = c.at(i, z.from - 1);
                    here == z.cell || c.grid.manhattan(here, z.cell) == 1
                })
        });
        if parked {
            f.push("parked".into());
        }
    }
    if c.zones.iter().any(|z| !c.grid.is_free(z.cell)) {
        f.push("obstacle-zone".into());
    }
    if c.sensor != SensorModel::VonNeumann {
        f.push(format!("sensor-{}", c.sensor));
    }
    if f.is_empty() {
        f.push("uniform".into());
    }
    f
}
