//! Seeded, reproducible generators of maps and instances (SEMANTICS §1, §2).
//!
//! Every generator takes an explicit [`Rng`] (or a seed) and consumes it in a fixed, documented
//! order, so the same arguments and seed give the same map, robots and — through the
//! [`planner`] — the same plan on every platform, forever.
//!
//! Every generated map has its free cells 4-connected, and every generated robot has a free
//! start and a free goal in the same component, with starts pairwise distinct and goals
//! pairwise distinct (the [`Instance`] invariants).

use crate::prioritized::{self, PlannerConfig};
use crate::rng::Rng;
use hola_core::cell::Cell;
use hola_core::error::Error;
use hola_core::error::Result;
use hola_core::grid::Grid;
use hola_core::grid::MAX_SIDE;
use hola_core::model::Agent;
use hola_core::model::Instance;
use hola_core::model::Plan;

/// Generator errors: an [`Error::Invalid`] labelled `<generate>`.
fn gen_err(message: String) -> Error {
    Error::invalid("<generate>", vec![message])
}

fn check_sides(width: u32, height: u32) -> Result<()> {
    if !(1..=MAX_SIDE).contains(&width) || !(1..=MAX_SIDE).contains(&height) {
        return Err(gen_err(format!(
            "grid sides must be in 1..={MAX_SIDE}, got {width}x{height}"
        )));
    }
    Ok(())
}

/// Whether blocking the free cell `c` keeps the other free cells connected, assuming they
/// are connected now. A cheap local test first: if the free 4-neighbours of `c` are
/// connected to each other inside the 3x3 block around `c`, blocking `c` cannot disconnect
/// anything. Otherwise a breadth-first search over the whole grid decides.
fn can_block(grid: &Grid, c: Cell, free_count: usize, queue: &mut Vec<Cell>) -> bool {
    let (cx, cy) = grid.xy(c);
    let (cx, cy) = (cx as i64, cy as i64);
    // Local 3x3 test. Ring cells indexed by (dx+1) + 3*(dy+1), centre excluded.
    let free_at =
        |dx: i64, dy: i64| -> bool { grid.cell(cx + dx, cy + dy).is_some_and(|d| grid.is_free(d)) };
    let nbrs: Vec<(i64, i64)> = [(-1, 0), (1, 0), (0, -1), (0, 1)]
        .into_iter()
        .filter(|&(dx, dy)| free_at(dx, dy))
        .collect();
    if nbrs.len() <= 1 {
        // A leaf (or isolated cell): blocking it leaves the rest connected, unless it is
        // the last free cell.
        return free_count > 1;
    }
    let mut seen = [false; 9];
    let mut stack = vec![nbrs[0]];
    seen[((nbrs[0].0 + 1) + 3 * (nbrs[0].1 + 1)) as usize] = true;
    while let Some((x, y)) = stack.pop() {
        for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let (nx, ny) = (x + dx, y + dy);
            if !(-1..=1).contains(&nx) || !(-1..=1).contains(&ny) || (nx == 0 && ny == 0) {
                continue;
            }
            let k = ((nx + 1) + 3 * (ny + 1)) as usize;
            if !seen[k] && free_at(nx, ny) {
                seen[k] = true;
                stack.push((nx, ny));
            }
        }
    }
    if nbrs
        .iter()
        .all(|&(x, y)| seen[((x + 1) + 3 * (y + 1)) as usize])
    {
        return true;
    }
    // Global test: BFS from one neighbour, not through `c`.
    let start = grid.cell(cx + nbrs[0].0, cy + nbrs[0].1).expect("inside");
    let mut visited = grid.empty_set();
    visited.insert(c);
    visited.insert(start);
    queue.clear();
    queue.push(start);
    let mut reached = 1usize;
    let mut head = 0;
    while head < queue.len() {
        let u = queue[head];
        head += 1;
        for v in grid.neighbours4(u) {
            if grid.is_free(v) && visited.insert(v) {
                reached += 1;
                queue.push(v);
            }
        }
    }
    reached == free_count - 1
}

/// A `width x height` grid with exactly `obstacles` blocked cells, chosen at random such
/// that the free cells stay 4-connected (SEMANTICS §1).
///
/// Draws: one [`Rng::shuffle`] of all cells `0..W*H`; then the cells are tried in that
/// order, each blocked unless that would disconnect the free cells; passes over the rejected
/// cells repeat (in the same order) while they make progress.
///
/// # Errors
/// [`Error::Invalid`] (labelled `<generate>`) if a side is outside `1..=MAX_SIDE`, if `obstacles >= W*H` (at least
/// one free cell is needed), or if no connected layout was reached (cannot happen for
/// `obstacles < W*H`: a spanning tree always has a removable leaf, but the check stays).
pub fn random_grid(width: u32, height: u32, obstacles: usize, rng: &mut Rng) -> Result<Grid> {
    check_sides(width, height)?;
    let mut grid = Grid::new(width, height);
    let n = grid.num_cells();
    if obstacles >= n {
        return Err(gen_err(format!(
            "cannot place {obstacles} obstacles on a {width}x{height} grid ({n} cells): \
             at least one cell must stay free"
        )));
    }
    let mut order: Vec<Cell> = (0..n as u32).map(Cell).collect();
    rng.shuffle(&mut order);
    let mut placed = 0usize;
    let mut free_count = n;
    let mut queue = Vec::new();
    let mut pending = order;
    while placed < obstacles {
        let mut rejected = Vec::new();
        let before = placed;
        for &c in &pending {
            if placed == obstacles {
                break;
            }
            if can_block(&grid, c, free_count, &mut queue) {
                grid.set_blocked(c, true);
                placed += 1;
                free_count -= 1;
            } else {
                rejected.push(c);
            }
        }
        if placed == before {
            break;
        }
        pending = rejected;
    }
    if placed < obstacles {
        return Err(gen_err(format!(
            "could not place {obstacles} obstacles on a {width}x{height} grid keeping the \
             free cells connected (placed {placed})"
        )));
    }
    debug_assert!(free_connected(&grid));
    Ok(grid)
}

/// The shape of a [`warehouse`] map: rectangular shelf blocks (obstacles) in a regular
/// pattern, separated by aisles, with a free border.
///
/// Along x the map holds as many blocks as fit: `bx` blocks need
/// `bx * shelf_width + (bx - 1) * aisle_width` columns inside the two borders; the columns
/// left over are split between the left and right margins (left gets the smaller half).
/// The same along y with `shelf_height`. So the free cells are the borders and the aisles, a
/// connected network whenever `border >= 1`, or `aisle_width >= 1` and there are at least
/// two blocks in some direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WarehouseLayout {
    /// Width (x extent) of one shelf block, ≥ 1.
    pub shelf_width: u32,
    /// Height (y extent) of one shelf block, ≥ 1.
    pub shelf_height: u32,
    /// Free cells between neighbouring blocks, in both directions, ≥ 1.
    pub aisle_width: u32,
    /// Minimum free margin along each edge of the map.
    pub border: u32,
}

impl Default for WarehouseLayout {
    /// Shelves of 6x2 cells, aisles of 2 cells, border of 1 cell.
    fn default() -> Self {
        WarehouseLayout {
            shelf_width: 6,
            shelf_height: 2,
            aisle_width: 2,
            border: 1,
        }
    }
}

/// Start offset and block count along one axis.
fn fit_axis(side: u32, shelf: u32, aisle: u32, border: u32) -> (u32, u32) {
    let inner = side.saturating_sub(2 * border);
    if inner < shelf {
        return (0, 0);
    }
    let count = (inner + aisle) / (shelf + aisle);
    let used = count * shelf + (count - 1) * aisle;
    (border + (inner - used) / 2, count)
}

/// A `width x height` warehouse map with the given [`WarehouseLayout`] (deterministic: no
/// randomness). The free cells are 4-connected.
///
/// # Errors
/// [`Error::Invalid`] (labelled `<generate>`) if a side is outside `1..=MAX_SIDE`, a shelf dimension or the aisle
/// width is 0, no shelf block fits, or the free cells are not connected (e.g. border 0 with
/// a single block filling the map).
pub fn warehouse(width: u32, height: u32, layout: &WarehouseLayout) -> Result<Grid> {
    check_sides(width, height)?;
    let WarehouseLayout {
        shelf_width,
        shelf_height,
        aisle_width,
        border,
    } = *layout;
    if shelf_width == 0 || shelf_height == 0 || aisle_width == 0 {
        return Err(gen_err(format!(
            "warehouse layout {layout:?}: shelf sides and aisle width must be ≥ 1"
        )));
    }
    let (x0, nx) = fit_axis(width, shelf_width, aisle_width, border);
    let (y0, ny) = fit_axis(height, shelf_height, aisle_width, border);
    if nx == 0 || ny == 0 {
        return Err(gen_err(format!(
            "warehouse layout {layout:?}: no shelf block fits in {width}x{height}"
        )));
    }
    let mut grid = Grid::new(width, height);
    for by in 0..ny {
        for bx in 0..nx {
            let sx = x0 + bx * (shelf_width + aisle_width);
            let sy = y0 + by * (shelf_height + aisle_width);
            for y in sy..sy + shelf_height {
                for x in sx..sx + shelf_width {
                    let c = grid.cell(x as i64, y as i64).expect("block inside the map");
                    grid.set_blocked(c, true);
                }
            }
        }
    }
    if !free_connected(&grid) {
        return Err(gen_err(format!(
            "warehouse layout {layout:?} on {width}x{height}: free cells are not connected"
        )));
    }
    Ok(grid)
}

/// `n` robots named `agent0..agent{n-1}` with pairwise distinct random starts and pairwise
/// distinct random goals, all in the largest free component of `grid` (the first one in
/// cell order on ties), so every goal is reachable from its start. A robot's goal may equal
/// its own start or another robot's start.
///
/// Draws: one [`Rng::shuffle`] of the component's cells (in increasing cell order) for the
/// starts (robot `i` gets element `i`), then another shuffle of the same list for the goals.
///
/// # Errors
/// [`Error::Invalid`] (labelled `<generate>`) if the largest component has fewer than `n` cells.
pub fn random_agents(grid: &Grid, n: usize, rng: &mut Rng) -> Result<Vec<Agent>> {
    let (labels, k) = free_components(grid);
    let mut sizes = vec![0usize; k];
    for l in labels.iter().flatten() {
        sizes[*l] += 1;
    }
    let best = (0..k).max_by_key(|&l| (sizes[l], std::cmp::Reverse(l)));
    let cells: Vec<Cell> = match best {
        Some(b) => (0..grid.num_cells() as u32)
            .map(Cell)
            .filter(|c| labels[c.index()] == Some(b))
            .collect(),
        None => Vec::new(),
    };
    if cells.len() < n {
        return Err(gen_err(format!(
            "cannot place {n} robots: the largest free component of the {}x{} grid has only {} cells",
            grid.width(),
            grid.height(),
            cells.len()
        )));
    }
    let mut starts = cells.clone();
    rng.shuffle(&mut starts);
    let mut goals = cells;
    rng.shuffle(&mut goals);
    Ok((0..n)
        .map(|i| Agent {
            name: format!("agent{i}"),
            start: starts[i],
            goal: goals[i],
        })
        .collect())
}

/// A random instance: [`random_grid`] then [`random_agents`], both drawing from
/// `Rng::new(seed)` in that order.
///
/// # Errors
/// As [`random_grid`] and [`random_agents`].
pub fn random_instance(
    width: u32,
    height: u32,
    obstacles: usize,
    agents: usize,
    seed: u64,
) -> Result<Instance> {
    let mut rng = Rng::new(seed);
    let grid = random_grid(width, height, obstacles, &mut rng)?;
    let agents = random_agents(&grid, agents, &mut rng)?;
    Ok(Instance { grid, agents })
}

/// [`random_instance`] with a plan from [`prioritized::plan`] (planner seed = `seed`, other
/// settings default).
///
/// # Errors
/// As [`random_instance`], and [`Error::Planning`] if no plan was found.
pub fn random_instance_with_plan(
    width: u32,
    height: u32,
    obstacles: usize,
    agents: usize,
    seed: u64,
) -> Result<(Instance, Plan)> {
    let instance = random_instance(width, height, obstacles, agents, seed)?;
    let cfg = PlannerConfig {
        seed,
        ..PlannerConfig::default()
    };
    let plan = prioritized::plan(&instance, &cfg)?;
    Ok((instance, plan))
}

/// Side length of the [`default_instance`] map.
pub const DEFAULT_SIDE: u32 = 32;
/// Number of robots of the [`default_instance`].
pub const DEFAULT_AGENTS: usize = 20;
/// Seed of the [`default_instance`] (robots and planner).
pub const DEFAULT_SEED: u64 = 7;

/// The built-in default instance (what `hola info` shows without arguments): a 32x32
/// [`warehouse`] with the default [`WarehouseLayout`] and 20 robots from [`random_agents`]
/// with seed [`DEFAULT_SEED`].
pub fn default_instance() -> Instance {
    let grid = warehouse(DEFAULT_SIDE, DEFAULT_SIDE, &WarehouseLayout::default())
        .expect("the default warehouse layout fits 32x32");
    let mut rng = Rng::new(DEFAULT_SEED);
    let agents = random_agents(&grid, DEFAULT_AGENTS, &mut rng)
        .expect("the default warehouse has room for 20 robots");
    Instance { grid, agents }
}

/// [`default_instance`] with its plan from [`prioritized::plan`] (seed [`DEFAULT_SEED`],
/// default settings). The test `default_instance_plans_and_validates` guarantees that this
/// succeeds and that the plan is valid (SEMANTICS §2).
pub fn default_instance_with_plan() -> (Instance, Plan) {
    let instance = default_instance();
    let cfg = PlannerConfig {
        seed: DEFAULT_SEED,
        ..PlannerConfig::default()
    };
    let plan = prioritized::plan(&instance, &cfg).expect("the default instance is plannable");
    (instance, plan)
}

/// Connected components of the free cells of `grid` under 4-neighbour moves (petgraph
/// union-find), as a label per cell (`None` for blocked cells) and the component count.
pub fn free_components(grid: &Grid) -> (Vec<Option<usize>>, usize) {
    let n = grid.num_cells();
    let mut uf = petgraph::unionfind::UnionFind::<usize>::new(n);
    for c in grid.free().iter() {
        for d in grid.neighbours4(c) {
            if grid.is_free(d) {
                uf.union(c.index(), d.index());
            }
        }
    }
    let mut label = vec![None; n];
    let mut roots = std::collections::HashMap::new();
    for c in grid.free().iter() {
        let r = uf.find(c.index());
        let next = roots.len();
        let id = *roots.entry(r).or_insert(next);
        label[c.index()] = Some(id);
    }
    let k = roots.len();
    (label, k)
}

/// Whether the free cells of `grid` form one connected component (an empty free set is not
/// connected).
pub fn free_connected(grid: &Grid) -> bool {
    free_components(grid).1 == 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use hola_core::validate::validate_plan;
    use proptest::prelude::*;

    /// FNV-1a over obstacle cells, starts and goals: a fingerprint of a generated instance.
    fn fingerprint(inst: &Instance) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |v: u32| {
            for b in v.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3);
            }
        };
        eat(inst.grid.width());
        eat(inst.grid.height());
        for c in inst.grid.blocked().iter() {
            eat(c.0);
        }
        for a in &inst.agents {
            eat(a.start.0);
            eat(a.goal.0);
        }
        h
    }

    /// FNV-1a over every path (length, then cells).
    fn plan_fingerprint(plan: &Plan) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |v: u32| {
            for b in v.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3);
            }
        };
        for p in &plan.paths {
            eat(p.len() as u32);
            for c in p {
                eat(c.0);
            }
        }
        h
    }

    proptest! {
        #[test]
        fn random_grid_has_exact_obstacles_and_connected_free_cells(
            w in 1u32..=12, h in 1u32..=12, frac in 0usize..=100, seed in any::<u64>(),
        ) {
            let n = (w * h) as usize;
            let obstacles = (n - 1) * frac / 100;
            let g = random_grid(w, h, obstacles, &mut Rng::new(seed)).unwrap();
            prop_assert_eq!(g.blocked().count(), obstacles);
            prop_assert!(free_connected(&g));
            let again = random_grid(w, h, obstacles, &mut Rng::new(seed)).unwrap();
            prop_assert_eq!(g, again);
        }

        #[test]
        fn random_agents_are_distinct_free_and_reachable(
            w in 2u32..=10, h in 2u32..=10, seed in any::<u64>(), robots in 0usize..=12,
        ) {
            let g = random_grid(w, h, (w * h / 5) as usize, &mut Rng::new(seed)).unwrap();
            let free = g.free().count();
            let res = random_agents(&g, robots, &mut Rng::new(seed ^ 1));
            if robots > free {
                prop_assert!(res.is_err());
            } else {
                let agents = res.unwrap();
                prop_assert_eq!(agents.len(), robots);
                let inst = Instance { grid: g.clone(), agents };
                prop_assert!(inst.check().is_empty(), "{:?}", inst.check());
                for (i, a) in inst.agents.iter().enumerate() {
                    prop_assert_eq!(&a.name, &format!("agent{i}"));
                    prop_assert!(g.distances_from(a.goal)[a.start.index()] != u32::MAX);
                }
            }
        }
    }

    #[test]
    fn random_grid_rejects_impossible_requests() {
        let mut r = Rng::new(0);
        assert!(random_grid(3, 3, 9, &mut r).is_err());
        assert!(random_grid(3, 3, 100, &mut r).is_err());
        assert!(random_grid(0, 3, 0, &mut r).is_err());
        assert!(random_grid(MAX_SIDE + 1, 1, 0, &mut r).is_err());
        // The extreme case: one free cell left.
        let g = random_grid(3, 3, 8, &mut r).unwrap();
        assert_eq!(g.free().count(), 1);
    }

    #[test]
    fn random_agents_use_the_largest_component() {
        // Two components: {(0,0)} and {(2,0),(3,0),(4,0)}.
        let g = Grid::with_obstacles(5, 1, &[(1, 0)]);
        let agents = random_agents(&g, 3, &mut Rng::new(5)).unwrap();
        for a in &agents {
            assert!(g.xy(a.start).0 >= 2 && g.xy(a.goal).0 >= 2);
        }
        let e = random_agents(&g, 4, &mut Rng::new(5))
            .unwrap_err()
            .to_string();
        assert!(e.contains("only 3 cells"), "{e}");
    }

    #[test]
    fn warehouse_blocks_follow_the_layout() {
        let l = WarehouseLayout {
            shelf_width: 3,
            shelf_height: 2,
            aisle_width: 1,
            border: 1,
        };
        // x: inner 9 holds 2 blocks (3+1+3 = 7), margin 1 + (9-7)/2 = 2. y: inner 5 holds
        // 2 blocks (2+1+2 = 5), margin 1.
        let g = warehouse(11, 7, &l).unwrap();
        assert_eq!(g.blocked().count(), 4 * 6);
        let blocked = |x, y| !g.is_free(g.cell(x, y).unwrap());
        assert!(blocked(2, 1) && blocked(4, 2) && blocked(6, 1) && blocked(8, 5));
        assert!(!blocked(5, 1) && !blocked(1, 1) && !blocked(9, 1) && !blocked(2, 3));
        assert!(free_connected(&g));
        let d = warehouse(32, 32, &WarehouseLayout::default()).unwrap();
        assert!(free_connected(&d) && d.blocked().count() > 100);
        assert!(warehouse(4, 4, &WarehouseLayout::default()).is_err());
        let zero = WarehouseLayout {
            aisle_width: 0,
            ..l
        };
        assert!(warehouse(11, 7, &zero).is_err());
        // Border 0 and one block filling the whole map: no free cell.
        let full = WarehouseLayout {
            shelf_width: 4,
            shelf_height: 4,
            aisle_width: 1,
            border: 0,
        };
        assert!(warehouse(4, 4, &full).is_err());
    }

    #[test]
    fn default_instance_plans_and_validates() {
        let (inst, plan) = default_instance_with_plan();
        assert_eq!(inst.agents.len(), DEFAULT_AGENTS);
        assert_eq!((inst.grid.width(), inst.grid.height()), (32, 32));
        assert!(inst.check().is_empty());
        assert_eq!(validate_plan(&inst, &plan), vec![]);
        for (a, p) in inst.agents.iter().zip(&plan.paths) {
            assert_eq!((p[0], *p.last().unwrap()), (a.start, a.goal));
        }
        assert_eq!(default_instance(), inst);
    }

    /// `hola generate --width 32 --height 32 --obstacles 204 --agents 100 --seed 7` must give
    /// the same valid plan every time; the fingerprint pins the generated instance forever.
    #[test]
    fn generate_32x32_204_100_seed_7_is_pinned_and_plannable() {
        let (inst, plan) = random_instance_with_plan(32, 32, 204, 100, 7).unwrap();
        assert_eq!(fingerprint(&inst), PINNED_FINGERPRINT);
        assert_eq!(validate_plan(&inst, &plan), vec![]);
        assert_eq!(plan_fingerprint(&plan), PINNED_PLAN);
        let (inst2, plan2) = random_instance_with_plan(32, 32, 204, 100, 7).unwrap();
        assert_eq!((inst, plan), (inst2, plan2));
    }

    const PINNED_FINGERPRINT: u64 = 14525507663647594051;
    const PINNED_PLAN: u64 = 13421532369856530133;
}
