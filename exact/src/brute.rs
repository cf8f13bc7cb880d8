//! The brute-force oracle: explicit enumeration of every continuation and every walk.
//!
//! For tiny inputs only (see [`Limits`]); it refuses larger ones with
//! [`ExactError::TooLarge`]. It shares no code with the SAT path: it reads the
//! [`Problem`]'s fields (core `instances` types) and implements SEMANTICS §3–§5 directly.
//!
//! 1. `Y(s)`: a depth-first search over time that extends all robots jointly by one step,
//!    keeping the announced prefixes, moving on `G`, avoiding `F(t)`, vertex conflicts and
//!    swaps.
//! 2. Walks: a depth-first search over `p_s, p_{s+1}, …` on `G_a`; a prefix is cut as soon
//!    as some continuation detects it (detection at `t` stays a detection for every longer
//!    end `e ≥ t`); every prefix `p_s..p_t` that visited `F` is tested as an attack with end
//!    `e = t`: `t = H`, or `y_t^a = p_t` for every `y`.
//!
//! The continuations that cut walks make a `Secure` certificate ([`decide_certified`]);
//! [`crate::engines::BruteEngine`] puts the oracle behind the engine trait.

use crate::problem::{ExactError, Problem};
use instances::Cell;
use instances::Detection;

/// Size bounds of the oracle.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest number of grid cells.
    pub cells: usize,
    /// Largest number of robots.
    pub robots: usize,
    /// Largest horizon `H`.
    pub horizon: usize,
    /// Largest `|Y(s)|`.
    pub continuations: usize,
    /// Largest number of walk prefixes visited.
    pub walk_nodes: usize,
}

impl Default for Limits {
    /// 25 cells, 4 robots, `H ≤ 8`, 200 000 continuations, 2 000 000 walk prefixes.
    fn default() -> Self {
        Limits {
            cells: 25,
            robots: 4,
            horizon: 8,
            continuations: 200_000,
            walk_nodes: 2_000_000,
        }
    }
}

/// The oracle's answer at `(a, s)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BruteVerdict {
    /// No stealthy attack.
    Secure,
    /// A stealthy attack `p_s..p_e`.
    Attack(Vec<Cell>),
}

fn too_large(what: &'static str, value: usize, limit: usize) -> ExactError {
    ExactError::TooLarge { what, value, limit }
}

/// Checks the bounds of `limits` that concern the problem as a whole (cells, robots,
/// horizon); [`ExactError::TooLarge`] names the first one broken. The other bounds
/// (`|Y(s)|`, walk prefixes) concern one `s` or one `(a, s)` and are checked while
/// enumerating.
pub fn check_size(problem: &Problem, limits: &Limits) -> Result<(), ExactError> {
    let cells = problem.grid.num_cells();
    if cells > limits.cells {
        return Err(too_large("the number of cells", cells, limits.cells));
    }
    let n = problem.plan.num_robots();
    if n > limits.robots {
        return Err(too_large("the number of robots", n, limits.robots));
    }
    if problem.horizon > limits.horizon {
        return Err(too_large("the horizon H", problem.horizon, limits.horizon));
    }
    Ok(())
}

/// Every `y ∈ Y(s)` as `y[i][t]`, `t = 0..=H`, in a deterministic order.
pub fn continuations(
    problem: &Problem,
    s: usize,
    limits: &Limits,
) -> Result<Vec<Vec<Vec<Cell>>>, ExactError> {
    check_size(problem, limits)?;
    let g = &problem.grid;
    let n = problem.plan.num_robots();
    let h = problem.horizon;
    let known: Vec<usize> = (0..n)
        .map(|i| problem.schedule.horizons[i][s].min(h + 1))
        .collect();
    let ok_cell = |c: Cell, t: usize| g.is_free(c) && !problem.forbidden.contains(c, t);
    let mut out = Vec::new();
    // Time 0: every robot has announced x_0 (h ≥ s + 2 ≥ 2).
    let first: Vec<Cell> = (0..n).map(|i| problem.plan.at(i, 0)).collect();
    let distinct = (0..n).all(|i| (i + 1..n).all(|j| first[i] != first[j]));
    if !distinct || first.iter().any(|&c| !ok_cell(c, 0)) {
        return Ok(out);
    }
    let mut rows: Vec<Vec<Cell>> = vec![first];
    fn extend(
        problem: &Problem,
        known: &[usize],
        rows: &mut Vec<Vec<Cell>>,
        out: &mut Vec<Vec<Vec<Cell>>>,
        limit: usize,
    ) -> Result<(), ExactError> {
        let h = problem.horizon;
        let n = known.len();
        let t = rows.len();
        if t == h + 1 {
            if out.len() == limit {
                return Err(too_large("|Y(s)|", limit + 1, limit));
            }
            out.push(
                (0..n)
                    .map(|i| rows.iter().map(|r| r[i]).collect())
                    .collect(),
            );
            return Ok(());
        }
        // Choose robot by robot.
        let prev = rows[t - 1].clone();
        let mut cur: Vec<Cell> = Vec::with_capacity(n);
        fn choose(
            problem: &Problem,
            known: &[usize],
            prev: &[Cell],
            cur: &mut Vec<Cell>,
            rows: &mut Vec<Vec<Cell>>,
            out: &mut Vec<Vec<Vec<Cell>>>,
            limit: usize,
        ) -> Result<(), ExactError> {
            let g = &problem.grid;
            let t = rows.len();
            let i = cur.len();
            if i == known.len() {
                rows.push(cur.clone());
                let r = extend(problem, known, rows, out, limit);
                rows.pop();
                return r;
            }
            let options: Vec<Cell> = if t < known[i] {
                vec![problem.plan.at(i, t)]
            } else {
                (0..g.num_cells() as u32).map(Cell).collect()
            };
            for c in options {
                let step = c == prev[i] || g.manhattan(c, prev[i]) == 1;
                if !step || !g.is_free(c) || problem.forbidden.contains(c, t) {
                    continue;
                }
                let clash = (0..i).any(|j| cur[j] == c || (cur[j] == prev[i] && prev[j] == c));
                if clash {
                    continue;
                }
                cur.push(c);
                let r = choose(problem, known, prev, cur, rows, out, limit);
                cur.pop();
                r?;
            }
            Ok(())
        }
        choose(problem, known, &prev, &mut cur, rows, out, limit)
    }
    extend(problem, &known, &mut rows, &mut out, limits.continuations)?;
    Ok(out)
}

/// Whether the attacker `a` on `prev → cur` (times `t - 1`, `t`) is detected at `t` under
/// `y` (SEMANTICS §4).
pub fn detects(
    problem: &Problem,
    a: usize,
    y: &[Vec<Cell>],
    t: usize,
    prev: Cell,
    cur: Cell,
) -> bool {
    let g = &problem.grid;
    let n = y.len();
    let others = (0..n).filter(|&j| j != a);
    for j in others.clone() {
        if y[j][t] == cur {
            return true;
        }
        if y[j][t] == prev && y[j][t - 1] == cur {
            return true;
        }
    }
    if problem.detection == Detection::CoObservation && cur != y[a][t] {
        for j in others {
            let seen_expected = problem.sensor.observes(g, y[j][t], y[a][t]);
            let seen_actual = problem.sensor.observes(g, y[j][t], cur);
            if seen_expected || seen_actual {
                return true;
            }
        }
    }
    false
}

/// Decides `(a, s)` by enumeration.
pub fn decide(
    problem: &Problem,
    a: usize,
    s: usize,
    limits: &Limits,
) -> Result<BruteVerdict, ExactError> {
    problem.check_query(a, s)?;
    let ys = continuations(problem, s, limits)?;
    decide_given(problem, a, s, &ys, limits)
}

/// Decides `(a, s)` by enumeration of walks against the given `Y(s)` (as returned by
/// [`continuations`] for this `s`; lets callers share it between attackers).
pub fn decide_given(
    problem: &Problem,
    a: usize,
    s: usize,
    ys: &[Vec<Vec<Cell>>],
    limits: &Limits,
) -> Result<BruteVerdict, ExactError> {
    decide_certified(problem, a, s, ys, limits).map(|(v, _)| v)
}

/// [`decide_given`], and for `Secure` the indices (into `ys`, ascending) of the
/// continuations that refuted some walk: the first continuation that detects a walk
/// prefix where the enumeration cuts it, and the first one that disagrees with the end of
/// a walk through `F` that ends before `H`. They are a certificate of SEMANTICS §6: every
/// walk of §5 (1) is enumerated until it is cut, so each is detected by, or disagrees at its
/// end with, one of them. For `Attack` the list is empty.
pub fn decide_certified(
    problem: &Problem,
    a: usize,
    s: usize,
    ys: &[Vec<Vec<Cell>>],
    limits: &Limits,
) -> Result<(BruteVerdict, Vec<usize>), ExactError> {
    problem.check_query(a, s)?;
    let mut w = Walks {
        problem,
        a,
        s,
        ys,
        limits,
        nodes: 0,
        walk: vec![problem.plan.at(a, s)],
        used: vec![false; ys.len()],
    };
    if w.dfs(false)? {
        Ok((BruteVerdict::Attack(w.walk), Vec::new()))
    } else {
        let used = (0..ys.len()).filter(|&k| w.used[k]).collect();
        Ok((BruteVerdict::Secure, used))
    }
}

/// The walk enumeration of [`decide_given`].
struct Walks<'p> {
    problem: &'p Problem,
    a: usize,
    s: usize,
    ys: &'p [Vec<Vec<Cell>>],
    limits: &'p Limits,
    nodes: usize,
    /// The current prefix `p_s..p_t`.
    walk: Vec<Cell>,
    /// `used[k]`: `ys[k]` refuted some walk (see [`decide_certified`]).
    used: Vec<bool>,
}

impl Walks<'_> {
    /// Extends the current prefix in every way; true (with the attack left in `walk`) as
    /// soon as an attack is found. `hit`: the prefix visited a forbidden cell.
    fn dfs(&mut self, hit: bool) -> Result<bool, ExactError> {
        let p = self.problem;
        let g = &p.grid;
        let t = self.s + self.walk.len(); // the time of the next position
        if t > p.horizon {
            return Ok(false);
        }
        let prev = *self.walk.last().expect("non-empty");
        for k in 0..g.num_cells() as u32 {
            let cur = Cell(k);
            let in_g_a = g.is_free(cur) || p.forbidden.ever().contains(cur);
            if !(cur == prev || g.manhattan(cur, prev) == 1) || !in_g_a {
                continue;
            }
            self.nodes += 1;
            if self.nodes > self.limits.walk_nodes {
                return Err(too_large(
                    "the number of walk prefixes",
                    self.nodes,
                    self.limits.walk_nodes,
                ));
            }
            if let Some(k) = self
                .ys
                .iter()
                .position(|y| detects(p, self.a, y, t, prev, cur))
            {
                self.used[k] = true;
                continue;
            }
            let hit2 = hit || p.forbidden.contains(cur, t);
            self.walk.push(cur);
            if hit2 {
                if t == p.horizon {
                    return Ok(true);
                }
                match self.ys.iter().position(|y| y[self.a][t] != cur) {
                    None => return Ok(true),
                    Some(k) => self.used[k] = true,
                }
            }
            if self.dfs(hit2)? {
                return Ok(true);
            }
            self.walk.pop();
        }
        Ok(false)
    }
}
