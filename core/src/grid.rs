//! Grid maps (SEMANTICS §1): a `W x H` 4-connected grid with obstacles.
//!
//! Cells are compact indices `y * W + x` ([`Cell`]); `G = (V, E)` has the free cells as
//! vertices and the 4-neighbour moves plus waiting as edges. Dilations by a neighbourhood are
//! computed on [`CellSet`]s with word shifts and column masks, never per cell.

use crate::bitset::CellSet;
use crate::cell::Cell;

/// Largest supported side length of a grid.
pub const MAX_SIDE: u32 = 4096;

/// A 4-connected grid map with obstacles.
///
/// Invariants: `1 <= width, height <= MAX_SIDE`; `free` is the complement of `blocked`
/// within the grid; the column masks exclude exactly the first / last column.
#[derive(Clone, PartialEq, Eq)]
pub struct Grid {
    width: u32,
    height: u32,
    blocked: CellSet,
    free: CellSet,
    not_first_col: CellSet,
    not_last_col: CellSet,
}

impl std::fmt::Debug for Grid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Grid")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("blocked", &self.blocked)
            .finish()
    }
}

impl Grid {
    /// A grid without obstacles.
    ///
    /// # Panics
    /// If a side is 0 or larger than [`MAX_SIDE`]; parsers check this first and report an
    /// error instead.
    pub fn new(width: u32, height: u32) -> Self {
        assert!(
            (1..=MAX_SIDE).contains(&width) && (1..=MAX_SIDE).contains(&height),
            "grid sides must be in 1..={MAX_SIDE}, got {width}x{height}"
        );
        let n = (width * height) as usize;
        let mut not_first_col = CellSet::full(n);
        let mut not_last_col = CellSet::full(n);
        for y in 0..height {
            not_first_col.remove(Cell(y * width));
            not_last_col.remove(Cell(y * width + width - 1));
        }
        Grid {
            width,
            height,
            blocked: CellSet::new(n),
            free: CellSet::full(n),
            not_first_col,
            not_last_col,
        }
    }

    /// A grid with the given obstacles (coordinates must be inside the grid).
    ///
    /// # Panics
    /// If an obstacle is outside the grid.
    pub fn with_obstacles(width: u32, height: u32, obstacles: &[(u32, u32)]) -> Self {
        let mut g = Grid::new(width, height);
        for &(x, y) in obstacles {
            let c = g
                .cell(x as i64, y as i64)
                .unwrap_or_else(|| panic!("obstacle ({x},{y}) outside {width}x{height}"));
            g.set_blocked(c, true);
        }
        g
    }

    /// Blocks or frees a cell.
    pub fn set_blocked(&mut self, cell: Cell, blocked: bool) {
        if blocked {
            self.blocked.insert(cell);
            self.free.remove(cell);
        } else {
            self.blocked.remove(cell);
            self.free.insert(cell);
        }
    }

    /// Width `W`.
    #[inline]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height `H`.
    #[inline]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of cells `W * H` (the capacity of this grid's cell sets).
    #[inline]
    pub fn num_cells(&self) -> usize {
        (self.width * self.height) as usize
    }

    /// An empty cell set sized for this grid.
    #[inline]
    pub fn empty_set(&self) -> CellSet {
        CellSet::new(self.num_cells())
    }

    /// The cell at `(x, y)`, or `None` outside the grid.
    #[inline]
    pub fn cell(&self, x: i64, y: i64) -> Option<Cell> {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            None
        } else {
            Some(Cell(y as u32 * self.width + x as u32))
        }
    }

    /// The coordinates `(x, y)` of a cell.
    #[inline]
    pub fn xy(&self, cell: Cell) -> (u32, u32) {
        (cell.0 % self.width, cell.0 / self.width)
    }

    /// A cell as text, `(x,y)` (the form of every message and drawing).
    pub fn cell_text(&self, cell: Cell) -> String {
        let (x, y) = self.xy(cell);
        format!("({x},{y})")
    }

    /// A walk as text: its cells' [`Grid::cell_text`], separated by spaces.
    pub fn walk_text(&self, walk: &[Cell]) -> String {
        let cells: Vec<String> = walk.iter().map(|&c| self.cell_text(c)).collect();
        cells.join(" ")
    }

    /// Whether `cell` is inside the grid.
    #[inline]
    pub fn contains(&self, cell: Cell) -> bool {
        cell.index() < self.num_cells()
    }

    /// Whether `cell` is inside the grid and not an obstacle.
    #[inline]
    pub fn is_free(&self, cell: Cell) -> bool {
        self.free.contains(cell)
    }

    /// The obstacles.
    #[inline]
    pub fn blocked(&self) -> &CellSet {
        &self.blocked
    }

    /// The free cells `V`.
    #[inline]
    pub fn free(&self) -> &CellSet {
        &self.free
    }

    /// Obstacle coordinates in increasing cell order.
    pub fn obstacles(&self) -> Vec<(u32, u32)> {
        self.blocked.iter().map(|c| self.xy(c)).collect()
    }

    /// The 4-neighbours of `cell` inside the grid (obstacles included), in the order
    /// left, right, down (y-1), up (y+1).
    pub fn neighbours4(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        let (x, y) = self.xy(cell);
        let (x, y) = (x as i64, y as i64);
        [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
            .into_iter()
            .filter_map(move |(a, b)| self.cell(a, b))
    }

    /// Cells reachable from `cell` in one step of `G`: `cell` itself (waiting) and its free
    /// 4-neighbours. Empty when `cell` is blocked.
    pub fn moves(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        let ok = self.is_free(cell);
        std::iter::once(cell)
            .chain(self.neighbours4(cell))
            .filter(move |&c| ok && self.is_free(c))
    }

    /// Whether `a -> b` is a move of the grid graph ignoring obstacles (wait or 4-neighbour).
    #[inline]
    pub fn adjacent_or_same(&self, a: Cell, b: Cell) -> bool {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        ax.abs_diff(bx) + ay.abs_diff(by) <= 1
    }

    /// Manhattan distance between two cells.
    #[inline]
    pub fn manhattan(&self, a: Cell, b: Cell) -> u32 {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        ax.abs_diff(bx) + ay.abs_diff(by)
    }

    /// Chebyshev distance between two cells.
    #[inline]
    pub fn chebyshev(&self, a: Cell, b: Cell) -> u32 {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        ax.abs_diff(bx).max(ay.abs_diff(by))
    }

    /// `dst = src ∪ {4-neighbours of src}` over the whole grid, ignoring obstacles.
    /// Word shifts and masks only; no allocation. `dst` must not alias `src`.
    pub fn dilate_von_neumann(&self, src: &CellSet, dst: &mut CellSet) {
        dst.copy_from(src);
        self.or_horizontal(src, dst);
        let w = self.width as usize;
        dst.or_shifted_up(src, w, None);
        dst.or_shifted_down(src, w, None);
    }

    /// `dst = src ∪ {8-neighbours of src}` (Chebyshev distance ≤ 1), ignoring obstacles.
    /// Uses `scratch` (any content, same capacity); no allocation.
    pub fn dilate_moore(&self, src: &CellSet, dst: &mut CellSet, scratch: &mut CellSet) {
        scratch.copy_from(src);
        self.or_horizontal(src, scratch);
        dst.copy_from(scratch);
        let w = self.width as usize;
        dst.or_shifted_up(scratch, w, None);
        dst.or_shifted_down(scratch, w, None);
    }

    /// `dst |= src shifted by ±1 in x` without wrapping between rows.
    #[inline]
    fn or_horizontal(&self, src: &CellSet, dst: &mut CellSet) {
        dst.or_shifted_up(src, 1, Some(&self.not_last_col));
        dst.or_shifted_down(src, 1, Some(&self.not_first_col));
    }

    /// One step of `G` for a set of positions: `dst = (src ∪ N4(src)) ∩ allowed`, where
    /// `allowed` is the set of cells a robot may stand on (usually [`Grid::free`], or the
    /// free cells plus the forbidden cells for the attacker's `G_a`).
    #[inline]
    pub fn step(&self, src: &CellSet, allowed: &CellSet, dst: &mut CellSet) {
        self.dilate_von_neumann(src, dst);
        dst.intersect_with(allowed);
    }

    /// Breadth-first distances on `G` from `from` over free cells (`u32::MAX` where
    /// unreachable). Used as the planner's admissible heuristic.
    pub fn distances_from(&self, from: Cell) -> Vec<u32> {
        self.distances_within(from, &self.free)
    }

    /// Breadth-first distances from `from` under 4-neighbour moves within the cells of
    /// `allowed` (`u32::MAX` where unreachable, and everywhere when `from` is not allowed).
    /// Moves are symmetric, so this is also the distance *to* `from`. With `allowed` = the
    /// free cells plus the forbidden cells it is the attacker's `G_a` (SEMANTICS §1).
    pub fn distances_within(&self, from: Cell, allowed: &CellSet) -> Vec<u32> {
        if !allowed.contains(from) {
            return vec![u32::MAX; self.num_cells()];
        }
        self.distances_from_cells([from], allowed)
    }

    /// Breadth-first distances to the nearest cell of `sources` under 4-neighbour moves
    /// within the cells of `allowed` (`u32::MAX` where unreachable). Every source is at
    /// distance 0, allowed or not; the walks from it only enter allowed cells.
    pub fn distances_from_cells(
        &self,
        sources: impl IntoIterator<Item = Cell>,
        allowed: &CellSet,
    ) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.num_cells()];
        let mut queue = std::collections::VecDeque::new();
        for s in sources {
            dist[s.index()] = 0;
            queue.push_back(s);
        }
        while let Some(c) = queue.pop_front() {
            let d = dist[c.index()];
            for nb in self.neighbours4(c) {
                if allowed.contains(nb) && dist[nb.index()] == u32::MAX {
                    dist[nb.index()] = d + 1;
                    queue.push_back(nb);
                }
            }
        }
        dist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn naive_dilate(g: &Grid, src: &CellSet, moore: bool) -> CellSet {
        let mut out = g.empty_set();
        for c in src.iter() {
            for d in 0..g.num_cells() as u32 {
                let d = Cell(d);
                let near = if moore {
                    g.chebyshev(c, d) <= 1
                } else {
                    g.manhattan(c, d) <= 1
                };
                if near {
                    out.insert(d);
                }
            }
        }
        out
    }

    proptest! {
        #[test]
        fn dilation_matches_distance_definition(w in 1u32..70, h in 1u32..9, cells in proptest::collection::vec(0u32..630, 0..20)) {
            let g = Grid::new(w, h);
            let src = CellSet::from_cells(g.num_cells(), cells.into_iter().filter(|&c| (c as usize) < g.num_cells()).map(Cell));
            let mut dst = g.empty_set();
            g.dilate_von_neumann(&src, &mut dst);
            prop_assert_eq!(&dst, &naive_dilate(&g, &src, false));
            let mut scratch = g.empty_set();
            g.dilate_moore(&src, &mut dst, &mut scratch);
            prop_assert_eq!(&dst, &naive_dilate(&g, &src, true));
        }
    }

    #[test]
    fn coordinates_round_trip_and_moves_skip_obstacles() {
        let g = Grid::with_obstacles(3, 2, &[(1, 0)]);
        let c = g.cell(0, 0).unwrap();
        assert_eq!(g.xy(c), (0, 0));
        assert_eq!(g.cell(3, 0), None);
        assert_eq!(g.cell(-1, 0), None);
        let m: Vec<_> = g.moves(c).map(|c| g.xy(c)).collect();
        assert_eq!(m, vec![(0, 0), (0, 1)]);
        assert_eq!(g.distances_from(c)[g.cell(2, 0).unwrap().index()], 4);
    }
}
