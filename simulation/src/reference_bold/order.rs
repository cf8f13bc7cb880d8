//! The order in which the public code removes obstacle nodes, and how a replay finds one
//! order that explains a whole output file.
//!
//! **Why the order matters, and only through pairs.** Removing the node of obstacle `o` at
//! step `t` removes one entry from the link list of each of its successors (the cells next
//! to `o` and `o` itself, at `t + 1`) by moving the list's last entry into its place
//! ([`super::graph`]). A present cell `c` at `t + 1` thus loses one entry per obstacle
//! 4-neighbour of `c`, and the final order of its out-links (the fallback move and A*'s ties
//! read it) depends on the order in which *those* obstacles were removed, and on nothing
//! else of the order. So only the relative order of two obstacles with a common
//! 4-neighbour cell — an [`interacting pair`](interacting_pairs) — can change an attempt;
//! any total order is described, as far as the replay can tell, by which of the interacting
//! pairs it puts in reverse cell order. The same order is used at every step; that it is
//! also the same for every attempt of one output file (one process of the public code) is
//! an assumption, borne out by the fits: one order per file explains all of its attempts
//! (`docs/bold-attacker.md`). It differs between files.
//!
//! **Fitting.** [`fit_order`] searches for one order that makes the replay agree with a
//! whole file: it starts from the cell order and, for each attempt that disagrees, tries
//! reversing one interacting pair near the attempt's walk; it keeps a reversal when the
//! number of agreeing attempts over the *whole file* rises. The search is deterministic
//! (fixed visiting order, no seed). What it shows is that a single removal order — the kind
//! of object the public code's run had — reproduces the file; it is fitted on that file, so
//! its agreement is not a prediction, and the replay reports it as fitted, with the
//! reversals it made and the cell-order agreement beside it.

use std::collections::{BTreeMap, BTreeSet, BinaryHeap};

use rayon::prelude::*;

use hola_core::cell::Cell;
use hola_core::grid::Grid;

use super::output::PublicAttempt;
use super::{compare, ObstacleOrder, ReferenceError, ReferenceSimulator, ReplayedAttempt};

/// Two obstacles `(a, b)`, `a < b` by cell index, with a common 4-neighbour cell.
pub type Pair = (Cell, Cell);

/// Every interacting pair of the grid's obstacles, with its common 4-neighbour cells (one or
/// two), in increasing pair order.
pub fn interacting_pairs(grid: &Grid) -> BTreeMap<Pair, Vec<Cell>> {
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    let mut pairs: BTreeMap<Pair, Vec<Cell>> = BTreeMap::new();
    for y in 0..h {
        for x in 0..w {
            let c = grid.cell(x, y).expect("inside");
            let mut around: Vec<Cell> = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                .into_iter()
                .filter_map(|(a, b)| {
                    let n = grid.cell(a, b)?;
                    (!grid.is_free(n)).then_some(n)
                })
                .collect();
            around.sort_unstable();
            for i in 0..around.len() {
                for j in (i + 1)..around.len() {
                    pairs.entry((around[i], around[j])).or_default().push(c);
                }
            }
        }
    }
    pairs
}

/// A removal order given by the interacting pairs it reverses (removes `b` before `a` for
/// `(a, b)`); every other pair is in cell order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PairOrder {
    /// The reversed pairs.
    pub reversed: BTreeSet<Pair>,
}

impl PairOrder {
    /// The cell order.
    pub fn cells() -> PairOrder {
        PairOrder::default()
    }

    /// A total order of `obstacles` that puts every interacting pair of `pairs` the way this
    /// order says (cell order where nothing is said), or `None` when the reversals
    /// contradict each other (a cycle). Among the orders that do, the least in cell order.
    pub fn sequence(
        &self,
        obstacles: &[Cell],
        pairs: &BTreeMap<Pair, Vec<Cell>>,
    ) -> Option<Vec<Cell>> {
        let index: BTreeMap<Cell, usize> =
            obstacles.iter().enumerate().map(|(i, &c)| (c, i)).collect();
        let n = obstacles.len();
        let mut after: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut indegree = vec![0usize; n];
        for &(a, b) in pairs.keys() {
            let (Some(&ia), Some(&ib)) = (index.get(&a), index.get(&b)) else {
                continue;
            };
            let (first, second) = if self.reversed.contains(&(a, b)) {
                (ib, ia)
            } else {
                (ia, ib)
            };
            after[first].push(second);
            indegree[second] += 1;
        }
        let mut ready: BinaryHeap<std::cmp::Reverse<(Cell, usize)>> = (0..n)
            .filter(|&i| indegree[i] == 0)
            .map(|i| std::cmp::Reverse((obstacles[i], i)))
            .collect();
        let mut out = Vec::with_capacity(n);
        while let Some(std::cmp::Reverse((c, i))) = ready.pop() {
            out.push(c);
            for &j in &after[i] {
                indegree[j] -= 1;
                if indegree[j] == 0 {
                    ready.push(std::cmp::Reverse((obstacles[j], j)));
                }
            }
        }
        (out.len() == n).then_some(out)
    }
}

/// The result of [`fit_order`].
#[derive(Clone, Debug)]
pub struct OrderFit {
    /// The order found.
    pub order: PairOrder,
    /// Every attempt replayed under it (with `agree_cell_order` from the cell order).
    pub rows: Vec<ReplayedAttempt>,
    /// Attempts replayed during the search (the search's cost).
    pub evaluations: usize,
}

/// Replays every attempt `jobs[k]` (against `publics[k]`) under `sequence`, in parallel.
fn replay_all(
    sim: &ReferenceSimulator<'_>,
    jobs: &[(usize, Cell)],
    publics: &[PublicAttempt],
    sequence: &[Cell],
) -> Result<Vec<ReplayedAttempt>, ReferenceError> {
    jobs.par_iter()
        .enumerate()
        .map(|(k, &(a, f))| Ok(compare(k, &publics[k], &sim.run_sequence(a, f, sequence)?)))
        .collect()
}

/// How far (Manhattan) from a cell of an attempt's walk a pair's common cell may be for the
/// pair to be tried for that attempt: the walk's own cells (fallback moves) and the cells
/// A* expands around them.
const NEAR: u32 = 2;

/// Seeds of [`ObstacleOrder::Shuffled`] tried as guides for an attempt that no single
/// reversal fixes.
const GUIDE_SEEDS: u64 = 16;

/// The most attempts a move may break and still be mended ([`Fit::try_accept`]).
const REPAIR: usize = 2;

/// `order` with the pairs of `toggle` reversed if they were not, and back if they were.
fn toggled(order: &PairOrder, toggle: &[Pair]) -> PairOrder {
    let mut o = order.clone();
    for p in toggle {
        if !o.reversed.remove(p) {
            o.reversed.insert(*p);
        }
    }
    o
}

/// The search state of [`fit_order`].
struct Fit<'s, 'a> {
    sim: &'s ReferenceSimulator<'a>,
    jobs: &'s [(usize, Cell)],
    publics: &'s [PublicAttempt],
    pairs: BTreeMap<Pair, Vec<Cell>>,
    obstacles: Vec<Cell>,
    order: PairOrder,
    rows: Vec<ReplayedAttempt>,
    walks: Vec<Vec<Cell>>,
    evaluations: usize,
}

impl Fit<'_, '_> {
    fn agreeing(rows: &[ReplayedAttempt]) -> usize {
        rows.iter().filter(|r| r.agree).count()
    }

    /// The pairs with a common cell within [`NEAR`] of `walk`.
    fn near(&self, walk: &[Cell]) -> Vec<Pair> {
        let grid = self.sim.setup().grid;
        let close = |c: Cell| {
            let (x, y) = grid.xy(c);
            walk.iter().any(|&w| {
                let (wx, wy) = grid.xy(w);
                wx.abs_diff(x) + wy.abs_diff(y) <= NEAR
            })
        };
        self.pairs
            .iter()
            .filter(|(_, common)| common.iter().any(|&c| close(c)))
            .map(|(&p, _)| p)
            .collect()
    }

    /// Whether attempt `k` agrees under `order` (`None`: the order has a cycle).
    fn agrees(&mut self, k: usize, order: &PairOrder) -> Result<Option<bool>, ReferenceError> {
        let Some(seq) = order.sequence(&self.obstacles, &self.pairs) else {
            return Ok(None);
        };
        let (a, f) = self.jobs[k];
        self.evaluations += 1;
        let o = self.sim.run_sequence(a, f, &seq)?;
        Ok(Some(compare(k, &self.publics[k], &o).agree))
    }

    /// Replays every attempt under `candidate` and keeps it if more attempts agree; if not,
    /// and the candidate broke at most [`REPAIR`] attempts that agreed, tries to mend each of
    /// them with one more reversal near its walk (keeping the candidate's reversals).
    fn try_accept(&mut self, candidate: PairOrder) -> Result<bool, ReferenceError> {
        let trial = match self.try_accept_as_is(&candidate)? {
            None => return Ok(true),
            Some(trial) => trial,
        };
        let broken: Vec<usize> = (0..self.rows.len())
            .filter(|&j| self.rows[j].agree && trial.get(j).is_some_and(|r| !r.agree))
            .collect();
        if broken.is_empty() || broken.len() > REPAIR {
            return Ok(false);
        }
        let mut mended = candidate.clone();
        for j in broken {
            let Some(seq) = mended.sequence(&self.obstacles, &self.pairs) else {
                return Ok(false);
            };
            let (a, f) = self.jobs[j];
            self.evaluations += 1;
            let walk = self.sim.run_sequence(a, f, &seq)?.walk;
            let mut fixed = false;
            for p in self.near(&walk) {
                if candidate.reversed.contains(&p) != self.order.reversed.contains(&p) {
                    continue;
                }
                let next = toggled(&mended, &[p]);
                if self.agrees(j, &next)? == Some(true) {
                    mended = next;
                    fixed = true;
                    break;
                }
            }
            if !fixed {
                return Ok(false);
            }
        }
        Ok(self.try_accept_as_is(&mended)?.is_none())
    }

    /// Replays every attempt under `candidate` and keeps it if more attempts agree: `None`
    /// when kept, else the rows it gave (empty for a cyclic candidate).
    fn try_accept_as_is(
        &mut self,
        candidate: &PairOrder,
    ) -> Result<Option<Vec<ReplayedAttempt>>, ReferenceError> {
        let Some(seq) = candidate.sequence(&self.obstacles, &self.pairs) else {
            return Ok(Some(Vec::new()));
        };
        let trial = replay_all(self.sim, self.jobs, self.publics, &seq)?;
        self.evaluations += trial.len();
        if Self::agreeing(&trial) <= Self::agreeing(&self.rows) {
            return Ok(Some(trial));
        }
        self.walks = self
            .jobs
            .par_iter()
            .map(|&(a, f)| self.sim.run_sequence(a, f, &seq).map(|o| o.walk))
            .collect::<Result<_, _>>()?;
        self.evaluations += self.walks.len();
        self.order = candidate.clone();
        self.rows = trial;
        Ok(None)
    }

    /// Move 1: one reversal near attempt `k`'s walk that makes `k` agree and raises the
    /// file's agreement (the first four such reversals are tried on the whole file).
    fn single(&mut self, k: usize) -> Result<bool, ReferenceError> {
        let candidates: Vec<(Pair, Vec<Cell>)> = self
            .near(&self.walks[k])
            .into_iter()
            .filter_map(|p| {
                let seq = toggled(&self.order, &[p]).sequence(&self.obstacles, &self.pairs)?;
                Some((p, seq))
            })
            .collect();
        self.evaluations += candidates.len();
        let (a, f) = self.jobs[k];
        let (sim, public) = (self.sim, &self.publics[k]);
        let fixes: Vec<Pair> = candidates
            .into_par_iter()
            .map(|(p, seq)| {
                let o = sim.run_sequence(a, f, &seq)?;
                Ok(compare(k, public, &o).agree.then_some(p))
            })
            .collect::<Result<Vec<_>, ReferenceError>>()?
            .into_iter()
            .flatten()
            .collect();
        for p in fixes.into_iter().take(4) {
            if self.try_accept(toggled(&self.order, &[p]))? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Move 2: guided by a shuffled order under which attempt `k` agrees, take over that
    /// order's orientation of every pair near the walk it gives, drop the reversals that `k`
    /// does not need (one at a time, in pair order), and keep the result if it raises the
    /// file's agreement.
    fn guided(&mut self, k: usize) -> Result<bool, ReferenceError> {
        let (a, f) = self.jobs[k];
        for seed in 1..=GUIDE_SEEDS {
            let seq = self.sim.sequence(ObstacleOrder::Shuffled(seed));
            self.evaluations += 1;
            let o = self.sim.run_sequence(a, f, &seq)?;
            if !compare(k, &self.publics[k], &o).agree {
                continue;
            }
            let rank: BTreeMap<Cell, usize> =
                seq.iter().enumerate().map(|(i, &c)| (c, i)).collect();
            let mut toggle: Vec<Pair> = self
                .near(&o.walk)
                .into_iter()
                .filter(|p| {
                    let seed_reversed = rank[&p.1] < rank[&p.0];
                    seed_reversed != self.order.reversed.contains(p)
                })
                .collect();
            if self.agrees(k, &toggled(&self.order, &toggle))? != Some(true) {
                continue;
            }
            let mut i = 0;
            while i < toggle.len() {
                let mut fewer = toggle.clone();
                fewer.remove(i);
                if self.agrees(k, &toggled(&self.order, &fewer))? == Some(true) {
                    toggle = fewer;
                } else {
                    i += 1;
                }
            }
            if self.try_accept(toggled(&self.order, &toggle))? {
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// Searches for one obstacle removal order under which the replay agrees with as many
/// attempts of a public file as it can (see the module docs): greedy and deterministic, at
/// most `passes` passes over the disagreeing attempts, each trying for one attempt first a
/// single reversal near its walk, then a reversal set guided by a shuffled order under which
/// it agrees; a move is kept only when more attempts of the whole file agree. `jobs[k]` is
/// attempt `k`'s `(attacker, forbidden cell)` and `publics[k]` its public outcome.
pub fn fit_order(
    sim: &ReferenceSimulator<'_>,
    jobs: &[(usize, Cell)],
    publics: &[PublicAttempt],
    passes: usize,
) -> Result<OrderFit, ReferenceError> {
    let grid = sim.setup().grid;
    let pairs = interacting_pairs(grid);
    let obstacles: Vec<Cell> = grid.blocked().iter().collect();
    let base = PairOrder::cells()
        .sequence(&obstacles, &pairs)
        .expect("no reversal, no cycle");
    let rows = replay_all(sim, jobs, publics, &base)?;
    let cell_agree: Vec<bool> = rows.iter().map(|r| r.agree).collect();
    let walks: Vec<Vec<Cell>> = jobs
        .par_iter()
        .map(|&(a, f)| sim.run_sequence(a, f, &base).map(|o| o.walk))
        .collect::<Result<_, _>>()?;
    let mut fit = Fit {
        sim,
        jobs,
        publics,
        pairs,
        obstacles,
        order: PairOrder::cells(),
        evaluations: rows.len() + walks.len(),
        rows,
        walks,
    };
    for _ in 0..passes {
        let mut improved = false;
        let disagreeing: Vec<usize> = (0..fit.rows.len())
            .filter(|&k| !fit.rows[k].agree)
            .collect();
        for k in disagreeing {
            if !fit.rows[k].agree && (fit.single(k)? || fit.guided(k)?) {
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    let mut rows = fit.rows;
    for (r, &c) in rows.iter_mut().zip(&cell_agree) {
        r.agree_cell_order = c;
    }
    Ok(OrderFit {
        order: fit.order,
        rows,
        evaluations: fit.evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_share_a_neighbour_and_reversals_reorder_exactly_them() {
        // obstacles (1,0), (0,1), (2,1), (1,2) around the free (1,1); (3,3) alone
        let g = Grid::with_obstacles(4, 4, &[(1, 0), (0, 1), (2, 1), (1, 2), (3, 3)]);
        let pairs = interacting_pairs(&g);
        let c = |x, y| g.cell(x, y).unwrap();
        // the four around (1,1): 6 pairs; (0,1)-(1,0) also share (0,0), (2,1)-(1,2) share (2,2)
        assert_eq!(pairs.len(), 6, "{pairs:?}");
        assert_eq!(pairs[&(c(1, 0), c(0, 1))].len(), 2);
        assert!(pairs.keys().all(|&(a, b)| a != c(3, 3) && b != c(3, 3)));
        let obstacles: Vec<Cell> = g.blocked().iter().collect();
        assert_eq!(
            PairOrder::cells().sequence(&obstacles, &pairs).unwrap(),
            obstacles
        );
        let mut o = PairOrder::cells();
        o.reversed.insert((c(1, 0), c(0, 1)));
        let seq = o.sequence(&obstacles, &pairs).unwrap();
        let pos = |x: Cell| seq.iter().position(|&s| s == x).unwrap();
        assert!(pos(c(0, 1)) < pos(c(1, 0)));
        assert!(pos(c(1, 0)) < pos(c(2, 1)) && pos(c(2, 1)) < pos(c(1, 2)));
        // (0,1) before (1,0) before (2,1) before (0,1): a cycle
        o.reversed.insert((c(0, 1), c(2, 1)));
        assert_eq!(o.sequence(&obstacles, &pairs), None);
    }
}
