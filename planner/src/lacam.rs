//! A complete fallback planner: LaCAM (Okumura, AAAI 2023), lazy constraints addition search
//! over configurations with PIBT as the successor generator.
//!
//! [`crate::prioritized::plan`] tries prioritized planning first and calls [`plan_lacam`] when
//! every priority order fails. The search is over *configurations* (one cell per robot):
//! - the high level is a depth-first search over configurations, starting at the starts;
//!   a configuration already seen is revisited, not duplicated;
//! - each configuration carries a breadth-first tree of *constraints* ("robot `i` moves to
//!   `v` next"), grown one robot at a time in the configuration's priority order; each visit
//!   of a configuration takes the next constraint set and asks PIBT (priority inheritance
//!   with backtracking) for a successor that respects it.
//!
//! Every successor is one joint step with no vertex and no swap conflict (following is
//! allowed), so every plan returned is valid under SEMANTICS §2; the last configuration puts
//! every robot on its goal, where it parks.
//!
//! **Completeness.** The constraint tree of a configuration eventually lists every
//! combination of moves, so every successor configuration is generated; the configurations
//! are finitely many. Hence the search returns a plan whenever one exists, and proves that
//! none exists when the search space is exhausted — within the budget
//! ([`LacamConfig::max_nodes`]); running out of it is an [`Error::Planning`] that says so.
//! The plans are not optimal (PIBT may make detours); the prioritized planner, tried first,
//! gives shorter ones where it succeeds.

use crate::rng::Rng;
use hola_core::cell::Cell;
use hola_core::error::Error;
use hola_core::error::Result;
use hola_core::model::Instance;
use hola_core::model::Plan;
use std::collections::{HashMap, VecDeque};

/// Settings of [`plan_lacam`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LacamConfig {
    /// Budget: constraint nodes (low-level) created, summed over all configurations.
    pub max_nodes: usize,
    /// Seed of PIBT's tie-breaking.
    pub seed: u64,
}

impl Default for LacamConfig {
    /// 5 million constraint nodes, seed 0.
    fn default() -> Self {
        LacamConfig {
            max_nodes: 5_000_000,
            seed: 0,
        }
    }
}

const NONE: u32 = u32::MAX;

/// A constraint node: robot `who` moves to `to`; `parent` holds the earlier ones.
struct Low {
    parent: u32,
    who: u32,
    to: Cell,
    depth: u32,
}

/// A configuration of the high-level search.
struct High {
    config: Vec<Cell>,
    parent: u32,
    priorities: Vec<f64>,
    order: Vec<usize>,
    tree: VecDeque<u32>,
}

/// PIBT's working state.
struct Pibt<'a> {
    instance: &'a Instance,
    dist: &'a [Vec<u32>],
    now: Vec<Cell>,
    next: Vec<Option<Cell>>,
    occ_now: Vec<u32>,
    occ_next: Vec<u32>,
    rng: Rng,
}

impl Pibt<'_> {
    /// PIBT for robot `i`: reserves a next cell, pushing (by priority inheritance) the robot
    /// standing there. Returns whether `i` could move as it wished (else it stays).
    fn step(&mut self, i: usize) -> bool {
        let here = self.now[i];
        let mut cands: Vec<(u32, u64, Cell)> = self
            .instance
            .grid
            .moves(here)
            .map(|v| (self.dist[i][v.index()], self.rng.next_u64(), v))
            .collect();
        cands.sort_unstable();
        for (_, _, u) in cands {
            if self.occ_next[u.index()] != NONE {
                continue;
            }
            let k = self.occ_now[u.index()];
            if k != NONE && self.next[k as usize] == Some(here) {
                continue; // a swap with `k`
            }
            self.occ_next[u.index()] = i as u32;
            self.next[i] = Some(u);
            if k == NONE || u == here {
                return true;
            }
            if self.next[k as usize].is_none() && !self.step(k as usize) {
                continue;
            }
            return true;
        }
        self.occ_next[here.index()] = i as u32;
        self.next[i] = Some(here);
        false
    }

    /// A successor of `config` respecting the constraints `moves` (robot, next cell), or
    /// `None`.
    fn successor(
        &mut self,
        config: &[Cell],
        order: &[usize],
        moves: &[(usize, Cell)],
    ) -> Option<Vec<Cell>> {
        for (i, &c) in self.now.iter().enumerate() {
            self.occ_now[c.index()] = NONE;
            if let Some(v) = self.next[i].take() {
                self.occ_next[v.index()] = NONE;
            }
        }
        self.now.copy_from_slice(config);
        for (i, &c) in config.iter().enumerate() {
            self.occ_now[c.index()] = i as u32;
        }
        let mut ok = true;
        for &(i, l) in moves {
            if self.occ_next[l.index()] != NONE {
                ok = false;
                break;
            }
            let pre = config[i];
            let (a, b) = (self.occ_next[pre.index()], self.occ_now[l.index()]);
            if a != NONE && b != NONE && a == b {
                ok = false;
                break;
            }
            self.next[i] = Some(l);
            self.occ_next[l.index()] = i as u32;
        }
        if ok {
            for &i in order {
                if self.next[i].is_none() && !self.step(i) {
                    ok = false;
                    break;
                }
            }
        }
        if !ok {
            return None;
        }
        Some(self.next.iter().map(|v| v.expect("assigned")).collect())
    }
}

fn high(
    config: Vec<Cell>,
    parent: u32,
    prev: Option<&[f64]>,
    dist: &[Vec<u32>],
    root_low: u32,
) -> High {
    let n = config.len();
    let priorities: Vec<f64> = (0..n)
        .map(|i| {
            let d = dist[i][config[i].index()];
            match prev {
                None => d as f64 / n.max(1) as f64,
                Some(p) if d != 0 => p[i] + 1.0,
                Some(p) => p[i] - p[i].floor(),
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| priorities[b].total_cmp(&priorities[a]));
    High {
        config,
        parent,
        priorities,
        order,
        tree: VecDeque::from([root_low]),
    }
}

/// Plans every robot of `instance` with LaCAM (see the module docs). Every plan returned is
/// valid under SEMANTICS §2 with robots waiting on their goals, and every path starts on its
/// robot's start and ends on its goal with no trailing waits.
///
/// # Errors
/// [`Error::Planning`] if a goal is unreachable, if the search space is exhausted (no plan
/// exists), or if the budget ran out (the message says which, with the figures).
pub fn plan_lacam(instance: &Instance, cfg: &LacamConfig) -> Result<Plan> {
    let grid = &instance.grid;
    let n = instance.agents.len();
    let cells = grid.num_cells();
    let dist = crate::heuristic::goal_distances(instance).map_err(|a| {
        Error::Planning(format!(
            "robot `{}`: the goal is unreachable from the start",
            a.name
        ))
    })?;
    let starts: Vec<Cell> = instance.agents.iter().map(|a| a.start).collect();
    let goals: Vec<Cell> = instance.agents.iter().map(|a| a.goal).collect();
    let mut lows: Vec<Low> = vec![Low {
        parent: NONE,
        who: NONE,
        to: Cell(0),
        depth: 0,
    }];
    let mut highs: Vec<High> = vec![high(starts.clone(), NONE, None, &dist, 0)];
    let mut seen: HashMap<Vec<Cell>, u32> = HashMap::new();
    seen.insert(starts, 0);
    let mut open: Vec<u32> = vec![0];
    let mut pibt = Pibt {
        instance,
        dist: &dist,
        now: instance.agents.iter().map(|a| a.start).collect(),
        next: vec![None; n],
        occ_now: vec![NONE; cells],
        occ_next: vec![NONE; cells],
        rng: Rng::new(cfg.seed),
    };
    let mut moves: Vec<(usize, Cell)> = Vec::with_capacity(n);
    let goal_node = loop {
        let Some(&h) = open.last() else {
            return Err(Error::Planning(format!(
                "LaCAM: the search space is exhausted ({} configuration(s)): no plan exists",
                highs.len()
            )));
        };
        let hn = &mut highs[h as usize];
        if hn.config == goals {
            break h;
        }
        let Some(l) = hn.tree.pop_front() else {
            open.pop();
            continue;
        };
        let depth = lows[l as usize].depth as usize;
        if depth < n {
            let i = hn.order[depth];
            let here = hn.config[i];
            let mut next: Vec<Cell> = grid.moves(here).collect();
            pibt.rng.shuffle(&mut next);
            for v in next {
                if lows.len() >= cfg.max_nodes {
                    return Err(Error::Planning(format!(
                        "LaCAM ran out of its budget ({} constraint nodes, {} configurations) \
                         before finding a plan",
                        cfg.max_nodes,
                        highs.len()
                    )));
                }
                let id = lows.len() as u32;
                hn.tree.push_back(id);
                lows.push(Low {
                    parent: l,
                    who: i as u32,
                    to: v,
                    depth: depth as u32 + 1,
                });
            }
        }
        moves.clear();
        let mut k = l;
        while lows[k as usize].who != NONE {
            let lo = &lows[k as usize];
            moves.push((lo.who as usize, lo.to));
            k = lo.parent;
        }
        moves.reverse();
        let (config, order) = (hn.config.clone(), hn.order.clone());
        let Some(succ) = pibt.successor(&config, &order, &moves) else {
            continue;
        };
        if let Some(&old) = seen.get(&succ) {
            open.push(old);
            continue;
        }
        let id = highs.len() as u32;
        let root = lows.len() as u32;
        lows.push(Low {
            parent: NONE,
            who: NONE,
            to: Cell(0),
            depth: 0,
        });
        let node = high(
            succ.clone(),
            h,
            Some(&highs[h as usize].priorities),
            &dist,
            root,
        );
        highs.push(node);
        seen.insert(succ, id);
        open.push(id);
    };
    let mut configs: Vec<&[Cell]> = Vec::new();
    let mut k = goal_node;
    while k != NONE {
        configs.push(&highs[k as usize].config);
        k = highs[k as usize].parent;
    }
    configs.reverse();
    let paths = (0..n)
        .map(|i| {
            let mut p: Vec<Cell> = configs.iter().map(|c| c[i]).collect();
            while p.len() >= 2 && p[p.len() - 1] == p[p.len() - 2] {
                p.pop();
            }
            p
        })
        .collect();
    Ok(Plan { paths })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hola_core::grid::Grid;
    use hola_core::model::Agent;
    use hola_core::validate::validate_plan;

    fn check(inst: &Instance, p: &Plan) {
        assert!(
            validate_plan(inst, p).is_empty(),
            "{:?}",
            validate_plan(inst, p)
        );
        for (a, path) in inst.agents.iter().zip(&p.paths) {
            assert_eq!(path.first(), Some(&a.start));
            assert_eq!(path.last(), Some(&a.goal));
        }
    }

    #[test]
    fn corridor_swap_needs_the_bay() {
        let g = Grid::with_obstacles(7, 2, &[(0, 1), (1, 1), (2, 1), (3, 1), (4, 1), (6, 1)]);
        let inst = Instance::pair(&g, [(0, 0), (6, 0)], [(6, 0), (0, 0)]);
        check(&inst, &plan_lacam(&inst, &LacamConfig::default()).unwrap());
    }

    #[test]
    fn parked_robot_must_dodge() {
        let g = Grid::with_obstacles(4, 2, &[(0, 1), (1, 1), (3, 1)]);
        let inst = Instance::pair(&g, [(2, 0), (2, 0)], [(0, 0), (3, 0)]);
        check(&inst, &plan_lacam(&inst, &LacamConfig::default()).unwrap());
    }

    #[test]
    fn impossible_instance_is_proved_impossible() {
        let g = Grid::new(4, 1);
        let inst = Instance::pair(&g, [(1, 0), (1, 0)], [(0, 0), (3, 0)]);
        let e = plan_lacam(&inst, &LacamConfig::default()).unwrap_err();
        assert!(e.to_string().contains("exhausted"), "{e}");
    }

    #[test]
    fn full_rotation_on_a_ring() {
        // 3x3 ring around an obstacle, 8 robots, everyone one step clockwise: only a joint
        // rotation works (no free cell).
        let g = Grid::with_obstacles(3, 3, &[(1, 1)]);
        let ring = [
            (0, 0),
            (1, 0),
            (2, 0),
            (2, 1),
            (2, 2),
            (1, 2),
            (0, 2),
            (0, 1),
        ];
        let agents = (0..8)
            .map(|k| Agent::at(&format!("r{k}"), &g, ring[k], ring[(k + 1) % 8]))
            .collect();
        let inst = Instance { agents, grid: g };
        check(&inst, &plan_lacam(&inst, &LacamConfig::default()).unwrap());
    }
}
