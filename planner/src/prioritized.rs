//! Prioritized planning with space-time A*, so that generated instances come with plans.
//!
//! Robots are planned one at a time in a priority order. Each robot searches the
//! time-expanded grid (states `(cell, t)`, moves = the edges of `G`, SEMANTICS §1) with A*,
//! avoiding the robots planned before it:
//! - **vertex reservations:** `(cell, t)` occupied by a planned robot;
//! - **edge reservations:** a planned robot moving `b → a` during `t → t+1` forbids `a → b`
//!   (the swap conflict of SEMANTICS §2; following is allowed);
//! - **parking:** a planned robot stays on its goal forever after its path ends (the reading
//!   of SEMANTICS §2), so its goal is blocked from its arrival time on. Symmetrically, a robot
//!   may only *finish* (end its path on its goal) at a time `t` after the last time any
//!   planned robot visits that goal, so that it can park there.
//!
//! Hence every plan returned is valid (SEMANTICS §2): no vertex or swap conflicts, also when
//! robots wait on their goals past the end of their paths. The heuristic is the grid
//! distance to the goal ([`Grid::distances_from`]), admissible and consistent; all moves
//! (waits included) cost 1, so the cost of a state is its time and each `(cell, t)` is
//! expanded at most once. Time is bounded by `max_time`, so every search terminates.
//!
//! If a robot finds no path, planning restarts with another priority order: a seeded random
//! permutation with the robot that failed moved to the front. The first order is the
//! instance's order. Prioritized planning is incomplete (dense instances defeat every
//! order); when all orders fail, [`plan`] tries [`EXTRA_RESTARTS`] more and then falls back
//! to the complete [`crate::lacam`] search.

use crate::heuristic::goal_distances;
use crate::lacam::{plan_lacam, LacamConfig};
use crate::rng::Rng;
use hola_core::bitset::CellSet;
use hola_core::cell::Cell;
use hola_core::error::Error;
use hola_core::error::Result;
use hola_core::grid::Grid;
use hola_core::model::Instance;
use hola_core::model::Plan;
use std::collections::BinaryHeap;

/// Settings of [`plan`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlannerConfig {
    /// Number of further priority orders tried after the first one fails.
    pub max_restarts: usize,
    /// Seed of the random priority orders of the restarts.
    pub seed: u64,
    /// Latest time step a robot may reach its goal at. `None`: [`default_max_time`].
    pub max_time: Option<usize>,
}

impl Default for PlannerConfig {
    /// 100 restarts, seed 0, default time bound.
    fn default() -> Self {
        PlannerConfig {
            max_restarts: 100,
            seed: 0,
            max_time: None,
        }
    }
}

/// The default time bound for `instance`: the longest start–goal distance plus
/// `2 * (W + H)` plus twice the number of robots.
pub fn default_max_time(instance: &Instance) -> usize {
    let g = &instance.grid;
    let longest = instance
        .agents
        .iter()
        .map(|a| {
            let d = g.distances_from(a.goal)[a.start.index()];
            if d == u32::MAX {
                0
            } else {
                d as usize
            }
        })
        .max()
        .unwrap_or(0);
    longest + 2 * (g.width() + g.height()) as usize + 2 * instance.agents.len()
}

/// The estimated peak memory, in bytes, of [`plan`] on a `width`×`height` grid with
/// `robots` robots, computed before anything is allocated: one reservation layer
/// (`4 · cells` bytes) and one visited set (`cells / 8`) per time step up to the expected
/// time bound `3 (W + H) + 2 robots` (the bound of [`default_max_time`] with the longest
/// distance taken as `W + H`), and one goal-distance table (`4 · cells`) per robot.
/// Saturates instead of overflowing. Callers refuse a run whose estimate exceeds their
/// memory limit (`hola generate`, `hola plan`: issue 20).
pub fn estimated_bytes(width: u32, height: u32, robots: usize) -> u64 {
    let cells = u64::from(width) * u64::from(height);
    let steps = 3 * (u64::from(width) + u64::from(height)) + 2 * robots as u64;
    let per_step = cells.saturating_mul(4).saturating_add(cells.div_ceil(8));
    per_step
        .saturating_mul(steps)
        .saturating_add(cells.saturating_mul(4).saturating_mul(robots as u64))
}

/// Reservations of the robots planned so far.
struct Reservations {
    /// `occ[t][c] = robot + 1` if a planned robot is on `c` at `t` (within its listed path).
    occ: Vec<Vec<u32>>,
    /// Number of layers of `occ` in use.
    layers: usize,
    /// Per cell: 1 + the last time a planned robot is on it within its listed path (0: never).
    last_visit: Vec<u32>,
    /// Per cell: the time from which a parked robot occupies it forever (`u32::MAX`: never).
    parked_from: Vec<u32>,
}

impl Reservations {
    fn new(cells: usize) -> Self {
        Reservations {
            occ: Vec::new(),
            layers: 0,
            last_visit: vec![0; cells],
            parked_from: vec![u32::MAX; cells],
        }
    }

    fn clear(&mut self) {
        for layer in &mut self.occ[..self.layers] {
            layer.fill(0);
        }
        self.layers = 0;
        self.last_visit.fill(0);
        self.parked_from.fill(u32::MAX);
    }

    #[inline]
    fn occupant(&self, c: Cell, t: usize) -> u32 {
        if t < self.layers {
            self.occ[t][c.index()]
        } else {
            0
        }
    }

    #[inline]
    fn vertex_blocked(&self, c: Cell, t: usize) -> bool {
        self.occupant(c, t) != 0 || t as u64 >= self.parked_from[c.index()] as u64
    }

    /// Whether moving `from → to` during `t → t+1` swaps with a planned robot.
    #[inline]
    fn swap_blocked(&self, from: Cell, to: Cell, t: usize) -> bool {
        let r = self.occupant(to, t);
        r != 0 && self.occupant(from, t + 1) == r
    }

    fn reserve(&mut self, robot: usize, path: &[Cell], cells: usize) {
        while self.layers < path.len() {
            if self.layers == self.occ.len() {
                self.occ.push(vec![0; cells]);
            }
            self.layers += 1;
        }
        for (t, &c) in path.iter().enumerate() {
            self.occ[t][c.index()] = robot as u32 + 1;
            let lv = &mut self.last_visit[c.index()];
            *lv = (*lv).max(t as u32 + 1);
        }
        let last = *path.last().expect("non-empty path");
        self.parked_from[last.index()] = (path.len() - 1) as u32;
    }
}

#[derive(Clone, Copy)]
struct Node {
    cell: Cell,
    t: u32,
    parent: u32,
}

/// Reusable buffers of the space-time A*.
struct Search {
    visited: Vec<CellSet>,
    touched: usize,
    nodes: Vec<Node>,
    heap: BinaryHeap<(u64, u32)>,
}

#[inline]
fn heap_key(f: u32, g: u32) -> u64 {
    // Max-heap: smallest f first, then largest g.
    (((u32::MAX - f) as u64) << 32) | g as u64
}

impl Search {
    fn new() -> Self {
        Search {
            visited: Vec::new(),
            touched: 0,
            nodes: Vec::new(),
            heap: BinaryHeap::new(),
        }
    }

    /// Marks `(c, t)` visited; returns whether it was new.
    #[inline]
    fn visit(&mut self, cells: usize, c: Cell, t: usize) -> bool {
        while self.visited.len() <= t {
            self.visited.push(CellSet::new(cells));
        }
        self.touched = self.touched.max(t + 1);
        self.visited[t].insert(c)
    }

    fn reset(&mut self) {
        for v in &mut self.visited[..self.touched] {
            v.clear();
        }
        self.touched = 0;
        self.nodes.clear();
        self.heap.clear();
    }

    /// A conflict-free path `start → goal` reaching the goal at some `t ≤ max_t` after which
    /// no planned robot visits the goal; `None` if there is none.
    fn run(
        &mut self,
        grid: &Grid,
        res: &Reservations,
        start: Cell,
        goal: Cell,
        h: &[u32],
        max_t: usize,
    ) -> Option<Vec<Cell>> {
        self.reset();
        let cells = grid.num_cells();
        if res.vertex_blocked(start, 0) || res.parked_from[goal.index()] != u32::MAX {
            return None;
        }
        let finish_from = res.last_visit[goal.index()] as usize;
        if finish_from > max_t {
            return None;
        }
        let f_of = |t: usize, c: Cell| -> usize { (t + h[c.index()] as usize).max(finish_from) };
        self.visit(cells, start, 0);
        self.nodes.push(Node {
            cell: start,
            t: 0,
            parent: u32::MAX,
        });
        self.heap.push((heap_key(f_of(0, start) as u32, 0), 0));
        while let Some((_, idx)) = self.heap.pop() {
            let Node { cell: c, t, .. } = self.nodes[idx as usize];
            let t = t as usize;
            if c == goal && t >= finish_from {
                return Some(self.path_to(idx));
            }
            if t >= max_t {
                continue;
            }
            let nt = t + 1;
            for v in grid.moves(c) {
                let hv = h[v.index()];
                if hv == u32::MAX || nt + hv as usize > max_t {
                    continue;
                }
                if res.vertex_blocked(v, nt) || (v != c && res.swap_blocked(c, v, t)) {
                    continue;
                }
                if !self.visit(cells, v, nt) {
                    continue;
                }
                let id = self.nodes.len() as u32;
                self.nodes.push(Node {
                    cell: v,
                    t: nt as u32,
                    parent: idx,
                });
                self.heap
                    .push((heap_key(f_of(nt, v) as u32, nt as u32), id));
            }
        }
        None
    }

    fn path_to(&self, mut idx: u32) -> Vec<Cell> {
        let mut path = Vec::new();
        while idx != u32::MAX {
            let n = self.nodes[idx as usize];
            path.push(n.cell);
            idx = n.parent;
        }
        path.reverse();
        // Trailing waits at the goal carry no information (the robot waits there anyway).
        while path.len() >= 2 && path[path.len() - 1] == path[path.len() - 2] {
            path.pop();
        }
        path
    }
}

/// Plans every robot of `instance`: prioritized space-time A* first ([`plan_prioritized`],
/// see the module docs), and when no priority order works, the complete ECBS search
/// ([`plan_ecbs`] with its default budget and this time bound).
///
/// Guarantees on success: one path per robot, aligned with `instance.agents`; path `i` starts
/// at robot `i`'s start, ends at its goal (with no trailing waits) and has at most
/// `max_time + 1` cells; the plan is valid under SEMANTICS §2 with robots waiting on their
/// goals after their paths end. Deterministic for a given instance and config.
///
/// # Errors
/// - [`Error::Invalid`] if the instance breaks its invariants ([`Instance::check`]);
/// - [`Error::Planning`] naming the robot if a goal is unreachable from its start, or if
///   neither a priority order among the `1 + max_restarts` tried (naming the robot that
///   failed in the last order) nor LaCAM within its budget gave a plan (or LaCAM proved that none exists).
pub fn plan(instance: &Instance, cfg: &PlannerConfig) -> Result<Plan> {
    let prioritized = match plan_prioritized(instance, cfg) {
        Err(Error::Planning(m)) => m,
        done => return done,
    };
    // Many more random orders are cheap and solve most dense instances (with good plans).
    let more = PlannerConfig {
        max_restarts: cfg.max_restarts.max(EXTRA_RESTARTS),
        seed: cfg.seed.wrapping_add(1),
        ..cfg.clone()
    };
    if let Ok(p) = plan_prioritized(instance, &more) {
        return Ok(p);
    }
    let lacam = LacamConfig {
        seed: cfg.seed,
        ..LacamConfig::default()
    };
    plan_lacam(instance, &lacam)
        .map_err(|e| Error::Planning(format!("{prioritized}; then {}", strip_planning(&e))))
}

/// How many priority orders [`plan`] tries in its second round, before LaCAM.
pub const EXTRA_RESTARTS: usize = 10_000;

/// Prioritized planning alone (see the module docs): fast, and incomplete. [`plan`] falls
/// back to [`plan_lacam`] when this fails.
///
/// # Errors
/// As [`plan`], without the fallback.
pub fn plan_prioritized(instance: &Instance, cfg: &PlannerConfig) -> Result<Plan> {
    let problems = instance.check();
    if !problems.is_empty() {
        return Err(Error::invalid("<instance>", problems));
    }
    let grid = &instance.grid;
    let n = instance.agents.len();
    let cells = grid.num_cells();
    let heuristics = goal_distances(instance).map_err(|a| {
        let (sx, sy) = grid.xy(a.start);
        let (gx, gy) = grid.xy(a.goal);
        Error::Planning(format!(
            "robot `{}`: goal ({gx},{gy}) is unreachable from start ({sx},{sy})",
            a.name
        ))
    })?;
    let max_t = cfg.max_time.unwrap_or_else(|| default_max_time(instance));
    let mut rng = Rng::new(cfg.seed);
    let mut order: Vec<usize> = (0..n).collect();
    let mut res = Reservations::new(cells);
    let mut search = Search::new();
    let mut paths: Vec<Vec<Cell>> = vec![Vec::new(); n];
    let mut last_failure = (0usize, 0usize);
    for attempt in 0..=cfg.max_restarts {
        if attempt > 0 {
            let failed = last_failure.0;
            rng.shuffle(&mut order);
            let pos = order.iter().position(|&r| r == failed).expect("in order");
            order[..=pos].rotate_right(1);
        }
        res.clear();
        let mut failed = None;
        for (rank, &r) in order.iter().enumerate() {
            let a = &instance.agents[r];
            match search.run(grid, &res, a.start, a.goal, &heuristics[r], max_t) {
                Some(p) => {
                    res.reserve(r, &p, cells);
                    paths[r] = p;
                }
                None => {
                    failed = Some((r, rank));
                    break;
                }
            }
        }
        match failed {
            None => return Ok(Plan { paths }),
            Some(f) => last_failure = f,
        }
    }
    let (r, rank) = last_failure;
    let prioritized = format!(
        "no plan found with {} priority order(s) (max time {max_t}): in the last one, robot `{}` \
         (priority {} of {n}) found no conflict-free path to its goal",
        cfg.max_restarts + 1,
        instance.agents[r].name,
        rank + 1
    );
    Err(Error::Planning(prioritized))
}

/// The message of a planning error without its "planning failed: " prefix.
fn strip_planning(e: &Error) -> String {
    match e {
        Error::Planning(m) => m.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{random_agents, random_grid, random_instance};
    use hola_core::model::Agent;
    use hola_core::validate::{validate_plan, Violation};
    use proptest::prelude::*;

    /// How a plan breaks what [`plan`] promises.
    #[derive(Debug)]
    enum Broken {
        /// The plan breaks SEMANTICS §2 (the validator's violations).
        Invalid(Vec<Violation>),
        /// Not one path per robot.
        PathCount,
        /// The robot's path does not go from its start to its goal.
        StartGoal(String, Vec<Cell>),
        /// The robot's path ends with a wait.
        TrailingWait(String),
        /// The robot's path is longer than the time bound.
        TooLong(String),
    }

    impl std::fmt::Display for Broken {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                Broken::Invalid(v) => write!(f, "invalid plan: {v:?}"),
                Broken::PathCount => write!(f, "wrong number of paths"),
                Broken::StartGoal(a, p) => write!(f, "{a}: path {p:?} does not go start→goal"),
                Broken::TrailingWait(a) => write!(f, "{a}: trailing wait"),
                Broken::TooLong(a) => write!(f, "{a}: path longer than max time"),
            }
        }
    }

    /// Checks what [`plan`] promises: validity (SEMANTICS §2), start/goal, no trailing waits.
    fn check_plan(inst: &Instance, plan: &Plan, max_t: usize) -> std::result::Result<(), Broken> {
        let v = validate_plan(inst, plan);
        if !v.is_empty() {
            return Err(Broken::Invalid(v));
        }
        if plan.paths.len() != inst.agents.len() {
            return Err(Broken::PathCount);
        }
        for (a, p) in inst.agents.iter().zip(&plan.paths) {
            if p.first() != Some(&a.start) || p.last() != Some(&a.goal) {
                return Err(Broken::StartGoal(a.name.clone(), p.clone()));
            }
            if p.len() >= 2 && p[p.len() - 1] == p[p.len() - 2] {
                return Err(Broken::TrailingWait(a.name.clone()));
            }
            if p.len() > max_t + 1 {
                return Err(Broken::TooLong(a.name.clone()));
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
        #[test]
        fn planned_paths_always_validate(
            w in 6u32..=10, h in 6u32..=10, density in 0usize..=25,
            robots in 1usize..=8, seed in any::<u64>(),
        ) {
            let obstacles = (w * h) as usize * density / 100;
            let inst = random_instance(w, h, obstacles, robots, seed).unwrap();
            let cfg = PlannerConfig { seed, max_restarts: 20, max_time: None };
            match plan(&inst, &cfg) {
                Ok(p) => {
                    if let Err(e) = check_plan(&inst, &p, default_max_time(&inst)) {
                        return Err(TestCaseError::fail(e.to_string()));
                    }
                }
                // Prioritized planning is incomplete; failing is allowed but must say who.
                Err(Error::Planning(m)) => prop_assert!(m.contains("robot `agent"), "{}", m),
                Err(e) => return Err(TestCaseError::fail(format!("unexpected error {e}"))),
            }
        }
    }

    #[test]
    fn most_small_random_instances_are_planned() {
        // Guards against a planner that "passes" the property above by always failing.
        let mut ok = 0;
        for seed in 0..40 {
            let inst = random_instance(8, 8, 10, 6, seed).unwrap();
            if plan(&inst, &PlannerConfig::default()).is_ok() {
                ok += 1;
            }
        }
        assert!(ok >= 36, "only {ok}/40 planned");
    }

    #[test]
    fn benchmark_sized_instance_seed_7_plans() {
        let mut rng = crate::rng::Rng::new(7);
        let grid = random_grid(32, 32, 204, &mut rng).unwrap();
        let agents = random_agents(&grid, 100, &mut rng).unwrap();
        let inst = Instance { grid, agents };
        let cfg = PlannerConfig {
            seed: 7,
            ..PlannerConfig::default()
        };
        let p = plan(&inst, &cfg).unwrap();
        check_plan(&inst, &p, default_max_time(&inst)).unwrap();
        // Deterministic.
        assert_eq!(plan(&inst, &cfg).unwrap(), p);
    }

    #[test]
    fn corridor_swap_uses_the_bay() {
        // 7x2: a corridor on y=0 and one bay cell (5,1). The robots exchange ends; `b` must
        // step into the bay and wait there while `a` passes (following `a` out is allowed).
        let g = Grid::with_obstacles(7, 2, &[(0, 1), (1, 1), (2, 1), (3, 1), (4, 1), (6, 1)]);
        let c = |x: i64, y: i64| g.cell(x, y).unwrap();
        let inst = Instance::pair(&g, [(0, 0), (6, 0)], [(6, 0), (0, 0)]);
        let p = plan(&inst, &PlannerConfig::default()).unwrap();
        check_plan(&inst, &p, default_max_time(&inst)).unwrap();
        assert!(p.paths[1].contains(&c(5, 1)));
    }

    #[test]
    fn robot_on_its_goal_dodges_after_a_restart() {
        // 4x1 corridor: `a` sits on its goal (1,0), `b` must pass through it: impossible, and
        // the error names the robot that failed.
        let inst = Instance::pair(&Grid::new(4, 1), [(1, 0), (1, 0)], [(0, 0), (3, 0)]);
        match plan(&inst, &PlannerConfig::default()) {
            Err(Error::Planning(m)) => assert!(m.contains("robot `"), "{m}"),
            other => panic!("expected a planning error, got {other:?}"),
        }
        // With a side cell (2,1): in the first order `a` parks at once and `b` fails; after
        // the restart `b` goes first and `a` dodges, returning only after `b` has passed.
        let g = Grid::with_obstacles(4, 2, &[(0, 1), (1, 1), (3, 1)]);
        let c = |x: i64, y: i64| g.cell(x, y).unwrap();
        let inst = Instance::pair(&g, [(2, 0), (2, 0)], [(0, 0), (3, 0)]);
        let no_restart = PlannerConfig {
            max_restarts: 0,
            ..PlannerConfig::default()
        };
        assert!(plan_prioritized(&inst, &no_restart).is_err());
        let p = plan(&inst, &PlannerConfig::default()).unwrap();
        check_plan(&inst, &p, default_max_time(&inst)).unwrap();
        assert!(p.paths[0].contains(&c(2, 1)));
    }

    #[test]
    fn unreachable_goal_and_bad_instance_are_errors() {
        let g = Grid::with_obstacles(3, 1, &[(1, 0)]);
        let inst = Instance {
            agents: vec![Agent::new(
                "r",
                g.cell(0, 0).unwrap(),
                g.cell(2, 0).unwrap(),
            )],
            grid: g.clone(),
        };
        let e = plan(&inst, &PlannerConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("robot `r`") && e.contains("unreachable"), "{e}");
        let inst = Instance {
            agents: vec![
                Agent::new("r", Cell(0), Cell(0)),
                Agent::new("s", Cell(0), Cell(2)),
            ],
            grid: Grid::new(3, 1),
        };
        assert!(matches!(
            plan(&inst, &PlannerConfig::default()),
            Err(Error::Invalid { .. })
        ));
        let empty = Instance {
            agents: vec![],
            grid: Grid::new(2, 2),
        };
        assert_eq!(
            plan(&empty, &PlannerConfig::default()).unwrap().paths.len(),
            0
        );
    }

    #[test]
    fn max_time_bounds_the_search() {
        let g = Grid::new(6, 1);
        let inst = Instance {
            agents: vec![Agent::new("r", Cell(0), Cell(5))],
            grid: g,
        };
        let tight = PlannerConfig {
            max_time: Some(4),
            ..PlannerConfig::default()
        };
        assert!(matches!(
            plan_prioritized(&inst, &tight),
            Err(Error::Planning(_))
        ));
        let enough = PlannerConfig {
            max_time: Some(5),
            ..PlannerConfig::default()
        };
        assert_eq!(plan(&inst, &enough).unwrap().paths[0].len(), 6);
    }
}
