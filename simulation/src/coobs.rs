//! Co-observation schedules of a plan and inter-observation times (SEMANTICS §4, §7).
//!
//! At time `t` robot `j` observes robot `i` iff `x_t^i ∈ obs(x_t^j)` (SEMANTICS §1), with the
//! plan padded with waits (SEMANTICS §2). Every sensor model is symmetric, so "`j` observes
//! `i`" ⇔ "`i` observes `j`"; [`CoObservation`] stores, per time step and robot, the sorted
//! list of the *other* robots it is co-observed with.
//!
//! The **maximum inter-observation time** of robot `i` (the paper's metric, SEMANTICS §7)
//! is defined here as [`CoObservation::max_gap`]: the number of time steps in the longest
//! run of consecutive steps `t ∈ 0..=H` at which no other robot observes `i`. It is `0` for
//! a robot observed at every step and `H + 1` for a robot never observed.

use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use serde::Serialize;
use std::ops::Range;

/// The co-observation schedule of a plan over `t = 0..=horizon`.
///
/// Invariants: `observers.len() == horizon + 1`; `observers[t].len()` is the number of
/// robots; `observers[t][i]` is sorted, free of duplicates, never contains `i`, and
/// `j ∈ observers[t][i] ⇔ i ∈ observers[t][j]` (sensor symmetry).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CoObservation {
    /// `observers[t][i]`: the robots `j ≠ i` with `x_t^i ∈ obs(x_t^j)`, sorted.
    pub observers: Vec<Vec<Vec<usize>>>,
    /// The sensor model used.
    pub sensor: SensorModel,
}

/// The cell offsets `(dx, dy)` of `obs(v)` around `v` (ignoring the grid's borders).
fn offsets(sensor: SensorModel) -> Vec<(i64, i64)> {
    let (r, chebyshev) = match sensor {
        SensorModel::VonNeumann => (1, false),
        SensorModel::Moore => (1, true),
        SensorModel::Manhattan(r) => (r as i64, false),
        SensorModel::Chebyshev(r) => (r as i64, true),
    };
    let mut out = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            let d = if chebyshev {
                dx.abs().max(dy.abs())
            } else {
                dx.abs() + dy.abs()
            };
            if d <= r {
                out.push((dx, dy));
            }
        }
    }
    out
}

/// Computes the co-observation schedule of `plan` on `grid` for `t = 0..=horizon`.
///
/// Per time step it builds a cell → robots index and scans each robot's sensor footprint,
/// or compares all pairs when the footprint has more cells than there are robots; robots
/// sharing a cell (only in invalid plans) observe each other.
///
/// # Panics
/// If a path is empty or leaves the grid (validate the plan first, [`hola_core::validate`]).
pub fn co_observations(
    grid: &Grid,
    plan: &Plan,
    sensor: SensorModel,
    horizon: usize,
) -> CoObservation {
    let n = plan.num_robots();
    let offs = offsets(sensor);
    let pairwise = offs.len() > n;
    const NONE: usize = usize::MAX;
    let mut head = vec![NONE; if pairwise { 0 } else { grid.num_cells() }];
    let mut next = vec![NONE; n];
    let mut observers = Vec::with_capacity(horizon + 1);
    let mut pos: Vec<Cell> = Vec::with_capacity(n);
    for t in 0..=horizon {
        pos.clear();
        pos.extend((0..n).map(|i| plan.at(i, t)));
        let mut obs_t: Vec<Vec<usize>> = vec![Vec::new(); n];
        if pairwise {
            for i in 0..n {
                for j in i + 1..n {
                    if sensor.observes(grid, pos[j], pos[i]) {
                        obs_t[i].push(j);
                        obs_t[j].push(i);
                    }
                }
            }
            // pushes happen in increasing order of the other robot for i < j, and for the
            // pushes into obs_t[j] from i < j before any from k > j: already sorted.
        } else {
            // robots by cell, as linked lists head[cell] -> next[robot]
            for i in (0..n).rev() {
                let c = pos[i].index();
                next[i] = head[c];
                head[c] = i;
            }
            for (j, &p) in pos.iter().enumerate() {
                let (x, y) = grid.xy(p);
                for &(dx, dy) in &offs {
                    let Some(c) = grid.cell(x as i64 + dx, y as i64 + dy) else {
                        continue;
                    };
                    let mut i = head[c.index()];
                    while i != NONE {
                        if i != j {
                            obs_t[i].push(j);
                        }
                        i = next[i];
                    }
                }
            }
            // j ascends in the outer loop, so each list is ascending; each j reaches i at
            // most once because the offsets are distinct cells.
            for p in &pos {
                head[p.index()] = NONE;
            }
        }
        observers.push(obs_t);
    }
    CoObservation { observers, sensor }
}

impl CoObservation {
    /// The horizon `H` (the last time step covered).
    pub fn horizon(&self) -> usize {
        self.observers.len().saturating_sub(1)
    }

    /// Number of robots.
    pub fn num_robots(&self) -> usize {
        self.observers.first().map_or(0, Vec::len)
    }

    /// The robots `j ≠ i` that observe robot `i` at time `t` (sorted).
    ///
    /// # Panics
    /// If `t > horizon` or `i` is not a robot.
    pub fn observers_of(&self, t: usize, i: usize) -> &[usize] {
        &self.observers[t][i]
    }

    /// Whether robot `j` observes robot `i` at time `t` (symmetric; `false` for `i == j`).
    pub fn observes(&self, t: usize, j: usize, i: usize) -> bool {
        self.observers[t][i].binary_search(&j).is_ok()
    }

    /// Whether some other robot observes `i` at `t`.
    pub fn is_observed(&self, t: usize, i: usize) -> bool {
        !self.observers[t][i].is_empty()
    }

    /// The whole range `0..H+1` of time steps.
    pub fn steps(&self) -> Range<usize> {
        0..self.observers.len()
    }

    /// The maximum inter-observation time of robot `i` over `0..=H`: the length (number of
    /// steps) of the longest run of consecutive steps at which no other robot observes `i`.
    pub fn max_gap(&self, i: usize) -> usize {
        self.max_gap_in(i, self.steps())
    }

    /// [`CoObservation::max_gap`] restricted to the steps of `range` (clipped to `0..=H`).
    pub fn max_gap_in(&self, i: usize, range: Range<usize>) -> usize {
        let end = range.end.min(self.observers.len());
        let mut best = 0;
        let mut run = 0;
        for t in range.start..end {
            if self.is_observed(t, i) {
                run = 0;
            } else {
                run += 1;
                best = best.max(run);
            }
        }
        best
    }

    /// Number of steps `t ∈ 0..=H` at which some other robot observes `i`.
    pub fn observed_steps(&self, i: usize) -> usize {
        self.steps().filter(|&t| self.is_observed(t, i)).count()
    }

    /// [`CoObservation::observed_steps`] divided by the number of steps `H + 1`.
    pub fn observed_fraction(&self, i: usize) -> f64 {
        self.observed_steps(i) as f64 / self.observers.len().max(1) as f64
    }

    /// The first step `t ≥ from` (up to `H`) at which some other robot observes `i`.
    pub fn next_observed(&self, i: usize, from: usize) -> Option<usize> {
        (from..self.observers.len()).find(|&t| self.is_observed(t, i))
    }

    /// Summary over all robots.
    pub fn stats(&self) -> CoObsStats {
        let all: Vec<usize> = (0..self.num_robots()).collect();
        self.stats_for(&all)
    }

    /// Summary over the given robots (e.g. the attackers of SEMANTICS §7).
    ///
    /// # Panics
    /// If a robot index is out of range.
    pub fn stats_for(&self, robots: &[usize]) -> CoObsStats {
        let gaps: Vec<usize> = robots.iter().map(|&i| self.max_gap(i)).collect();
        let fracs: Vec<f64> = robots.iter().map(|&i| self.observed_fraction(i)).collect();
        let k = robots.len().max(1) as f64;
        let pair_sum: usize = robots
            .iter()
            .map(|&i| {
                self.steps()
                    .map(|t| self.observers[t][i].len())
                    .sum::<usize>()
            })
            .sum();
        CoObsStats {
            sensor: self.sensor.to_string(),
            horizon: self.horizon(),
            robots: robots.len(),
            max_gap_mean: gaps.iter().sum::<usize>() as f64 / k,
            max_gap_max: gaps.iter().copied().max().unwrap_or(0),
            observed_fraction_mean: fracs.iter().sum::<f64>() / k,
            observed_fraction_min: fracs.iter().copied().fold(f64::INFINITY, f64::min).min(1.0),
            observers_mean: pair_sum as f64 / (k * self.observers.len().max(1) as f64),
        }
    }
}

/// Summary of a co-observation schedule over a set of robots, for reports (`hola info`).
///
/// All figures are over time steps `0..=horizon` of the plan padded with waits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoObsStats {
    /// The sensor model (as in files, e.g. `von-neumann`).
    pub sensor: String,
    /// The horizon `H`.
    pub horizon: usize,
    /// Number of robots summarized.
    pub robots: usize,
    /// Mean over the robots of [`CoObservation::max_gap`].
    pub max_gap_mean: f64,
    /// Maximum over the robots of [`CoObservation::max_gap`].
    pub max_gap_max: usize,
    /// Mean over the robots of [`CoObservation::observed_fraction`].
    pub observed_fraction_mean: f64,
    /// Minimum over the robots of [`CoObservation::observed_fraction`] (1 for no robots).
    pub observed_fraction_min: f64,
    /// Mean number of other robots observing a robot, per robot and step.
    pub observers_mean: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn c(g: &Grid, x: i64, y: i64) -> Cell {
        g.cell(x, y).unwrap()
    }

    #[test]
    fn known_gaps_in_a_corridor() {
        // 6x1 corridor. r0 walks right from (0,0) to (5,0); r1 waits on (3,0); r2 waits on (5,0)
        // (the plan has conflicts, irrelevant here). Von Neumann: distance ≤ 1.
        let g = Grid::new(7, 1);
        let plan = Plan {
            paths: vec![
                (0..6).map(|x| c(&g, x, 0)).collect(),
                vec![c(&g, 3, 0)],
                vec![c(&g, 6, 0)],
            ],
        };
        let co = co_observations(&g, &plan, SensorModel::VonNeumann, 7);
        // r0 at t: x = min(t, 5). Observed by r1 when |x-3| ≤ 1: t = 2, 3, 4; by r2 when x ≥ 5: t ≥ 5.
        let observed: Vec<bool> = (0..=7).map(|t| co.is_observed(t, 0)).collect();
        assert_eq!(observed, [false, false, true, true, true, true, true, true]);
        assert_eq!(co.observers_of(3, 0), &[1]);
        assert_eq!(co.observers_of(5, 0), &[2]);
        assert_eq!(co.max_gap(0), 2);
        assert_eq!(co.observed_steps(0), 6);
        assert_eq!(co.next_observed(0, 0), Some(2));
        // r1 sees r0 only at t = 2..=4: gaps 0..=1 (2 steps) and 5..=7 (3 steps)
        assert_eq!(co.max_gap(1), 3);
        assert_eq!(co.max_gap_in(1, 0..5), 2);
        assert_eq!(co.next_observed(1, 5), None);
        // r2 sees r0 from t = 5 on: unobserved 0..=4
        assert_eq!(co.max_gap(2), 5);
        let st = co.stats();
        assert_eq!(st.max_gap_max, 5);
        assert!((st.max_gap_mean - 10.0 / 3.0).abs() < 1e-9);
        assert_eq!(st.horizon, 7);
        let st0 = co.stats_for(&[0]);
        assert!((st0.observed_fraction_mean - 6.0 / 8.0).abs() < 1e-9);
    }

    #[test]
    fn lone_robot_is_never_observed() {
        let g = Grid::new(3, 3);
        let plan = Plan {
            paths: vec![vec![Cell(4)]],
        };
        let co = co_observations(&g, &plan, SensorModel::Moore, 4);
        assert_eq!(co.max_gap(0), 5);
        assert_eq!(co.observed_steps(0), 0);
        assert_eq!(co.stats().observed_fraction_min, 0.0);
    }

    #[test]
    fn moore_sees_diagonals_von_neumann_does_not() {
        let g = Grid::new(2, 2);
        let plan = Plan {
            paths: vec![vec![c(&g, 0, 0)], vec![c(&g, 1, 1)]],
        };
        let vn = co_observations(&g, &plan, SensorModel::VonNeumann, 0);
        let mo = co_observations(&g, &plan, SensorModel::Moore, 0);
        assert!(!vn.observes(0, 1, 0));
        assert!(mo.observes(0, 1, 0) && mo.observes(0, 0, 1));
        // sensing ignores obstacles
        let g2 = Grid::with_obstacles(3, 1, &[(1, 0)]);
        let plan2 = Plan {
            paths: vec![vec![c(&g2, 0, 0)], vec![c(&g2, 2, 0)]],
        };
        assert!(co_observations(&g2, &plan2, SensorModel::Manhattan(2), 0).observes(0, 0, 1));
    }

    fn random_plan() -> impl Strategy<Value = (Grid, Plan, SensorModel)> {
        let sensors = prop_oneof![
            Just(SensorModel::VonNeumann),
            Just(SensorModel::Moore),
            (0u32..4).prop_map(SensorModel::Manhattan),
            (0u32..4).prop_map(SensorModel::Chebyshev),
        ];
        (2u32..7, 1u32..6, 1usize..7, sensors).prop_flat_map(|(w, h, n, s)| {
            let cells = w * h;
            (
                proptest::collection::vec(proptest::collection::vec(0..cells, 1..6), n),
                Just((w, h, s)),
            )
                .prop_map(|(paths, (w, h, s))| {
                    let plan = Plan {
                        paths: paths
                            .into_iter()
                            .map(|p| p.into_iter().map(Cell).collect())
                            .collect(),
                    };
                    (Grid::new(w, h), plan, s)
                })
        })
    }

    proptest! {
        #[test]
        fn matches_brute_force_and_is_symmetric((g, plan, s) in random_plan(), extra in 0usize..3) {
            let horizon = plan.makespan() + extra;
            let co = co_observations(&g, &plan, s, horizon);
            prop_assert_eq!(co.horizon(), horizon);
            let n = plan.num_robots();
            for t in 0..=horizon {
                for i in 0..n {
                    let expect: Vec<usize> = (0..n)
                        .filter(|&j| j != i && s.observed_set(&g, plan.at(j, t)).contains(plan.at(i, t)))
                        .collect();
                    prop_assert_eq!(co.observers_of(t, i), &expect[..]);
                    for j in 0..n {
                        prop_assert_eq!(co.observes(t, j, i), co.observes(t, i, j));
                    }
                }
            }
            // max gap by brute force: the longest window of unobserved steps
            for i in 0..n {
                let mut best = 0;
                for a in 0..=horizon {
                    for b in a..=horizon {
                        if (a..=b).all(|t| co.observers_of(t, i).is_empty()) {
                            best = best.max(b - a + 1);
                        }
                    }
                }
                prop_assert_eq!(co.max_gap(i), best);
            }
        }
    }
}
