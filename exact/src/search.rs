//! Candidate search: walks that survive a finite set of continuations.
//!
//! Given continuations `y¹…yᵐ ∈ Y(s)`, a walk `p_s..p_e` *survives* them iff it satisfies
//! SEMANTICS §5 (1), is undetected (§4) under every `yᵏ` at every `t ∈ (s, e]`, and, for
//! `e < H`, `p_e = yᵏ_e^a` for every `k`. Every continuation contributes, per step `t`:
//! the cells where the attacker would collide or be caught by a co-observation mismatch
//! (*unsafe cells*, a function of `p_t` alone), the moves `p_{t-1} → p_t` that swap with a
//! robot (*banned moves*), and for `t < H` the one cell where the walk may end.
//!
//! The search is a breadth-first search of the time-expanded graph of `G_a` over the
//! states `(t, p_t, hit)`, where `hit` records whether a forbidden cell was visited at a
//! forbidden time. It is exact: a surviving walk exists iff an accepting state is reached.

use crate::problem::Problem;
use instances::Cell;
use instances::Detection;
use instances::Grid;

/// The set of continuations found so far, compiled for the search.
pub struct Survivors {
    grid: Grid,
    s: usize,
    horizon: usize,
    attacker: usize,
    start: Cell,
    /// `fixed_a = L_a`: `y_t^a = x_t^a` for `t < L_a` in every continuation.
    fixed_a: usize,
    /// `g_a[c]`: whether the attacker may stand on `c`.
    g_a: Vec<bool>,
    /// `forbidden[t][c]`: `c ∈ F(t)`.
    forbidden: Vec<Vec<bool>>,
    /// `unsafe_cell[t][c]`.
    unsafe_cell: Vec<Vec<bool>>,
    /// `banned[t]`: moves `(p_{t-1}, p_t)` that swap with a robot.
    banned: Vec<Vec<(Cell, Cell)>>,
    /// `end_ok[t][c]` for `t < H`: `c = yᵏ_t^a` for every `k`.
    end_ok: Vec<Vec<bool>>,
    detection: Detection,
    sensor: instances::SensorModel,
    /// Number of continuations added.
    pub count: usize,
}

impl Survivors {
    /// No continuation yet: every walk of §5 (1) survives.
    pub fn new(problem: &Problem, a: usize, s: usize) -> Survivors {
        let g = &problem.grid;
        let nc = g.num_cells();
        let h = problem.horizon;
        let g_a = (0..nc)
            .map(|k| {
                let c = Cell(k as u32);
                g.is_free(c) || problem.forbidden.ever().contains(c)
            })
            .collect();
        let forbidden = (0..=h)
            .map(|t| {
                (0..nc)
                    .map(|k| problem.forbidden.contains(Cell(k as u32), t))
                    .collect()
            })
            .collect();
        Survivors {
            grid: g.clone(),
            s,
            horizon: h,
            attacker: a,
            start: problem.plan.at(a, s),
            fixed_a: problem.schedule.horizon(a, s).min(h + 1),
            g_a,
            forbidden,
            unsafe_cell: vec![vec![false; nc]; h + 1],
            banned: vec![Vec::new(); h + 1],
            end_ok: vec![vec![true; nc]; h + 1],
            detection: problem.detection,
            sensor: problem.sensor,
            count: 0,
        }
    }

    /// Adds a continuation `y[i][t]`, `t = 0..=H`.
    pub fn add(&mut self, y: &[Vec<Cell>]) {
        let a = self.attacker;
        let nc = self.grid.num_cells();
        for t in self.s + 1..=self.horizon {
            let ya = y[a][t];
            let mut expected_seen = false;
            for (j, yj) in y.iter().enumerate() {
                if j == a {
                    continue;
                }
                self.unsafe_cell[t][yj[t].index()] = true;
                if yj[t - 1] != yj[t] {
                    self.banned[t].push((yj[t], yj[t - 1]));
                }
                if self.sensor.observes(&self.grid, yj[t], ya) {
                    expected_seen = true;
                }
            }
            if self.detection == Detection::CoObservation {
                for k in 0..nc {
                    let c = Cell(k as u32);
                    if c == ya {
                        continue;
                    }
                    let seen = expected_seen
                        || y.iter()
                            .enumerate()
                            .any(|(j, yj)| j != a && self.sensor.observes(&self.grid, yj[t], c));
                    if seen {
                        self.unsafe_cell[t][k] = true;
                    }
                }
            }
            if t < self.horizon {
                for k in 0..nc {
                    if k != ya.index() {
                        self.end_ok[t][k] = false;
                    }
                }
            }
        }
        self.count += 1;
    }

    /// A surviving walk `p_s..p_e`, if any. Among accepting ends it prefers, in order: the
    /// earliest `e < L_a` (the end condition holds for every `y ∈ Y(s)`), then `e = H`,
    /// then the earliest other `e`.
    pub fn candidate(&self) -> Option<Vec<Cell>> {
        let nc = self.grid.num_cells();
        let s = self.s;
        let h = self.horizon;
        // parent[k][hit][c] for t = s + k.
        type Layer = [Vec<Option<(u32, u8)>>; 2];
        let mut parent: Vec<Layer> = Vec::with_capacity(h - s + 1);
        let mut root = [vec![None; nc], vec![None; nc]];
        root[0][self.start.index()] = Some((u32::MAX, 0));
        parent.push(root);
        for t in s + 1..=h {
            let mut next = [vec![None; nc], vec![None; nc]];
            for hit in 0..2u8 {
                for c in 0..nc {
                    if parent[t - s - 1][hit as usize][c].is_none() {
                        continue;
                    }
                    let prev = Cell(c as u32);
                    for cur in std::iter::once(prev).chain(self.grid.neighbours4(prev)) {
                        let k = cur.index();
                        if !self.g_a[k] || self.unsafe_cell[t][k] {
                            continue;
                        }
                        if self.banned[t].contains(&(prev, cur)) {
                            continue;
                        }
                        let h2 = hit | u8::from(self.forbidden[t][k]);
                        if next[h2 as usize][k].is_none() {
                            next[h2 as usize][k] = Some((c as u32, hit));
                        }
                    }
                }
            }
            parent.push(next);
        }
        let accepting = |t: usize, c: usize| -> bool {
            parent[t - s][1][c].is_some() && (t == h || self.end_ok[t][c])
        };
        let mut order: Vec<usize> = (s + 1..self.fixed_a.min(h)).collect();
        order.push(h);
        order.extend((self.fixed_a.max(s + 1)..h).filter(|&t| t < h));
        for t in order {
            for c in 0..nc {
                if accepting(t, c) {
                    let mut walk = vec![Cell(c as u32)];
                    let (mut cc, mut hit) = (c, 1u8);
                    for k in (1..=t - s).rev() {
                        let (pc, ph) = parent[k][hit as usize][cc].expect("reached");
                        walk.push(Cell(pc));
                        cc = pc as usize;
                        hit = ph;
                    }
                    walk.reverse();
                    return Some(walk);
                }
            }
        }
        None
    }
}
