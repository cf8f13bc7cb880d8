//! The time-expanded graph of the public code's bold attacker, with the semantics of the
//! data structure it used (a directed graph map keyed by `(x, y, t)`, petgraph 0.5), and an
//! A* with that library's order of expansion.
//!
//! The graph is ours; what it reproduces is *behaviour*, because the replay depends on it:
//!
//! - every node keeps one list of links, incoming and outgoing mixed, in the order they were
//!   added; removing a link swaps the list's last entry into its place, so the order of the
//!   out-neighbours (which the fallback move and A*'s ties depend on) changes with removals;
//! - with [`Removal::Leaky`] (petgraph 0.5), removing a node drops it and its outgoing links
//!   but leaves the links *into* it in its predecessors' lists: the node can still be
//!   entered, has no way out and reads as absent; with [`Removal::Clean`] (petgraph ≥ 0.6)
//!   both directions go.
//!
//! Invariants: a node index is `(t·H + y)·W + x` with `x < W`, `y < H`, `t < layers`;
//! every link joins a node of layer `t` to one of layer `t + 1` (or back, as an incoming
//! entry), so every walk in the graph advances one time step per edge.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A node index (see the module invariants).
pub(crate) type Node = u32;

/// The most links a node can have: 5 incoming and 5 outgoing (wait and 4 moves).
const MAX_LINKS: usize = 10;
/// The direction bit of a link entry: set for outgoing.
const OUT: u32 = 1 << 31;

/// How a node removal treats the links into the node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Removal {
    /// petgraph 0.5: the predecessors keep their links into the removed node.
    Leaky,
    /// petgraph ≥ 0.6: every link of the node goes.
    Clean,
}

/// One node's links, in list order (see the module docs). Entries are a node index, with
/// [`OUT`] set for an outgoing link.
#[derive(Clone, Copy, Debug)]
struct Links {
    len: u8,
    items: [u32; MAX_LINKS],
}

impl Links {
    const EMPTY: Links = Links {
        len: 0,
        items: [0; MAX_LINKS],
    };

    fn push(&mut self, entry: u32) {
        self.items[self.len as usize] = entry;
        self.len += 1;
    }

    fn as_slice(&self) -> &[u32] {
        &self.items[..self.len as usize]
    }

    /// Removes the first entry equal to `entry` by moving the last entry into its place.
    fn swap_remove(&mut self, entry: u32) {
        if let Some(i) = self.as_slice().iter().position(|&e| e == entry) {
            let last = self.len as usize - 1;
            self.items[i] = self.items[last];
            self.len -= 1;
        }
    }
}

/// The time-expanded grid graph: nodes `(x, y, t)` for `t < layers`.
#[derive(Clone, Debug)]
pub(crate) struct TimeGraph {
    width: u32,
    height: u32,
    layers: usize,
    removal: Removal,
    present: Vec<bool>,
    links: Vec<Links>,
}

impl TimeGraph {
    /// Every node of `width × height × layers`, and an edge from `(x', y', t−1)` to
    /// `(x, y, t)` whenever the two cells are equal or 4-neighbours — except, when `wrap`,
    /// none into a cell with `x = 0` or `y = 0` (the public code's unsigned `x − 1` wraps
    /// and its loop over the sources is empty there). Edges are added destination by
    /// destination (`t`, then `x`, then `y`), sources in `x`-then-`y` order.
    pub(crate) fn build(
        width: u32,
        height: u32,
        layers: usize,
        wrap: bool,
        removal: Removal,
    ) -> TimeGraph {
        let n = width as usize * height as usize * layers;
        let mut g = TimeGraph {
            width,
            height,
            layers,
            removal,
            present: vec![true; n],
            links: vec![Links::EMPTY; n],
        };
        let range = |v: u32, side: u32| -> std::ops::Range<u32> {
            if v == 0 && wrap {
                0..0
            } else {
                v.saturating_sub(1)..(v + 2).min(side)
            }
        };
        for t in 1..layers {
            for x in 0..width {
                for y in 0..height {
                    let dest = g.index(x, y, t);
                    for sx in range(x, width) {
                        for sy in range(y, height) {
                            if sx.abs_diff(x) + sy.abs_diff(y) <= 1 {
                                let src = g.index(sx, sy, t - 1);
                                g.links[src as usize].push(dest | OUT);
                                g.links[dest as usize].push(src);
                            }
                        }
                    }
                }
            }
        }
        g
    }

    fn index(&self, x: u32, y: u32, t: usize) -> Node {
        ((t * self.height as usize + y as usize) * self.width as usize + x as usize) as Node
    }

    /// The node `(x, y, t)`, or `None` outside the graph (then every operation on it is a
    /// no-op, as for a missing key of a map).
    pub(crate) fn node(&self, x: i64, y: i64, t: usize) -> Option<Node> {
        (x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 && t < self.layers)
            .then(|| self.index(x as u32, y as u32, t))
    }

    /// `(x, y, t)` of a node.
    pub(crate) fn coords(&self, n: Node) -> (u32, u32, usize) {
        let n = n as usize;
        let (w, h) = (self.width as usize, self.height as usize);
        ((n % w) as u32, ((n / w) % h) as u32, n / (w * h))
    }

    /// Whether the node is in the graph (not removed).
    pub(crate) fn contains(&self, n: Node) -> bool {
        self.present[n as usize]
    }

    /// The out-neighbours of `n` in list order; none for a removed node.
    pub(crate) fn successors(&self, n: Node) -> impl Iterator<Item = Node> + '_ {
        let links: &[u32] = if self.present[n as usize] {
            self.links[n as usize].as_slice()
        } else {
            &[]
        };
        links.iter().filter(|&&e| e & OUT != 0).map(|&e| e & !OUT)
    }

    /// Removes a node (see [`Removal`]); removing a removed node does nothing.
    pub(crate) fn remove_node(&mut self, n: Node) {
        if !self.present[n as usize] {
            return;
        }
        self.present[n as usize] = false;
        let links = std::mem::replace(&mut self.links[n as usize], Links::EMPTY);
        for &e in links.as_slice() {
            let other = e & !OUT;
            if !self.present[other as usize] {
                continue;
            }
            // the other node's entry for this link: incoming if ours is outgoing
            let theirs = if e & OUT != 0 { n } else { n | OUT };
            match self.removal {
                // 0.5 removes the entry (n, incoming) from every neighbour: right for the
                // successors, a miss for the predecessors (their entry is outgoing)
                Removal::Leaky => self.links[other as usize].swap_remove(n),
                Removal::Clean => self.links[other as usize].swap_remove(theirs),
            }
        }
    }

    /// Removes the edge `a → b` from both lists (each only if its node is present).
    pub(crate) fn remove_edge(&mut self, a: Node, b: Node) {
        if self.present[a as usize] {
            self.links[a as usize].swap_remove(b | OUT);
        }
        if a != b && self.present[b as usize] {
            self.links[b as usize].swap_remove(a);
        }
    }
}

/// A heap entry ordered by its estimate only, smallest first (a max-heap of reversed
/// scores): ties are left to the heap, as in the library the public code used.
#[derive(Clone, Copy, Debug)]
struct Scored(u32, Node);

impl PartialEq for Scored {
    fn eq(&self, other: &Scored) -> bool {
        self.0 == other.0
    }
}
impl Eq for Scored {}
impl PartialOrd for Scored {
    fn partial_cmp(&self, other: &Scored) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Scored {
    fn cmp(&self, other: &Scored) -> Ordering {
        other.0.cmp(&self.0)
    }
}

/// Reusable buffers of the A* search over one [`TimeGraph`]'s node space. Per-search state
/// is told apart by a stamp, so a search costs what it explores, not the graph's size.
#[derive(Clone, Debug)]
pub(crate) struct Search {
    stamp: u32,
    scored_at: Vec<u32>,
    visited_at: Vec<u32>,
    score: Vec<u32>,
    pred: Vec<Node>,
    heap: BinaryHeap<Scored>,
    reached: Vec<Node>,
}

impl Search {
    /// Buffers for a graph of `nodes` nodes.
    pub(crate) fn new(nodes: usize) -> Search {
        Search {
            stamp: 0,
            scored_at: vec![0; nodes],
            visited_at: vec![0; nodes],
            score: vec![0; nodes],
            pred: vec![Node::MAX; nodes],
            heap: BinaryHeap::new(),
            reached: Vec::new(),
        }
    }

    /// Every node reachable from `start` along out-links at time stamps `≤ max_t`, `start`
    /// first: the nodes an exhaustive A* from `start` would pop (a removed node still linked
    /// to is reached but, having no out-links, not expanded). Order unspecified.
    pub(crate) fn reachable(&mut self, g: &TimeGraph, start: Node, max_t: usize) -> &[Node] {
        self.stamp += 1;
        let s = self.stamp;
        self.reached.clear();
        if g.coords(start).2 > max_t {
            return &self.reached;
        }
        self.visited_at[start as usize] = s;
        self.reached.push(start);
        let mut k = 0;
        while k < self.reached.len() {
            let n = self.reached[k];
            k += 1;
            for next in g.successors(n) {
                if self.visited_at[next as usize] != s && g.coords(next).2 <= max_t {
                    self.visited_at[next as usize] = s;
                    self.reached.push(next);
                }
            }
        }
        &self.reached
    }

    /// A* with unit edge costs from `start`: pops the entry of least `g + h` (ties as the
    /// heap leaves them), tests the goal *on pop, before* skipping visited nodes, expands
    /// out-neighbours in list order, skips visited ones, keeps the first predecessor unless
    /// a strictly better score comes. Returns the path `start ..= goal`. A node that is
    /// absent but still linked to (see [`Removal::Leaky`]) can be a goal.
    pub(crate) fn astar(
        &mut self,
        g: &TimeGraph,
        start: Node,
        mut is_goal: impl FnMut(Node) -> bool,
        mut estimate: impl FnMut(Node) -> u32,
    ) -> Option<Vec<Node>> {
        self.stamp += 1;
        let s = self.stamp;
        self.heap.clear();
        self.scored_at[start as usize] = s;
        self.score[start as usize] = 0;
        self.pred[start as usize] = Node::MAX;
        self.heap.push(Scored(estimate(start), start));
        while let Some(Scored(_, node)) = self.heap.pop() {
            if is_goal(node) {
                let mut path = vec![node];
                let mut at = node;
                while self.pred[at as usize] != Node::MAX {
                    at = self.pred[at as usize];
                    path.push(at);
                }
                path.reverse();
                return Some(path);
            }
            if self.visited_at[node as usize] == s {
                continue;
            }
            self.visited_at[node as usize] = s;
            let base = self.score[node as usize];
            for next in g.successors(node) {
                let ni = next as usize;
                if self.visited_at[ni] == s {
                    continue;
                }
                let mut score = base + 1;
                if self.scored_at[ni] == s {
                    if score < self.score[ni] {
                        self.score[ni] = score;
                        self.pred[ni] = node;
                    } else {
                        score = self.score[ni];
                    }
                } else {
                    self.scored_at[ni] = s;
                    self.score[ni] = score;
                    self.pred[ni] = node;
                }
                self.heap.push(Scored(score + estimate(next), next));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_leaves_the_first_row_and_column_without_incoming_edges() {
        let g = TimeGraph::build(3, 3, 2, true, Removal::Leaky);
        let into = |x: i64, y: i64| -> usize {
            let dest = g.node(x, y, 1).unwrap();
            (0..9)
                .filter(|&k| {
                    let src = g.node(k % 3, k / 3, 0).unwrap();
                    g.successors(src).any(|n| n == dest)
                })
                .count()
        };
        assert_eq!((into(0, 1), into(1, 0), into(0, 0)), (0, 0, 0));
        assert_eq!(into(1, 1), 5);
        assert_eq!(into(2, 2), 3);
        let h = TimeGraph::build(3, 3, 2, false, Removal::Leaky);
        let src = h.node(1, 1, 0).unwrap();
        assert_eq!(h.successors(src).count(), 5);
        // out-neighbours in the order their destinations were built: x, then y
        let order: Vec<_> = h.successors(src).map(|n| h.coords(n)).collect();
        assert_eq!(
            order,
            vec![(0, 1, 1), (1, 0, 1), (1, 1, 1), (1, 2, 1), (2, 1, 1)]
        );
    }

    #[test]
    fn a_leaky_removal_keeps_the_way_in_and_drops_the_way_out() {
        for (removal, enterable) in [(Removal::Leaky, true), (Removal::Clean, false)] {
            let mut g = TimeGraph::build(3, 3, 3, false, removal);
            let a = g.node(1, 1, 0).unwrap();
            let b = g.node(1, 1, 1).unwrap();
            g.remove_node(b);
            assert!(!g.contains(b));
            assert_eq!(g.successors(b).count(), 0);
            assert_eq!(g.successors(a).any(|n| n == b), enterable, "{removal:?}");
            // its successors lost their incoming entry either way: (1,1,2) has 4 sources
            let c = g.node(1, 1, 2).unwrap();
            let sources = (0..9)
                .filter(|&k| {
                    let s = g.node(k % 3, k / 3, 1).unwrap();
                    g.successors(s).any(|n| n == c)
                })
                .count();
            assert_eq!(sources, 4);
            // A* can end on the removed node only when it is still linked to
            let mut search = Search::new(27);
            let path = search.astar(&g, a, |n| n == b, |_| 0);
            assert_eq!(path.is_some(), enterable);
        }
    }

    #[test]
    fn astar_finds_the_earliest_goal_and_a_path_along_edges() {
        let mut g = TimeGraph::build(4, 1, 6, false, Removal::Clean);
        // block (2,0) at t = 2
        g.remove_node(g.node(2, 0, 2).unwrap());
        let start = g.node(0, 0, 0).unwrap();
        let mut search = Search::new(24);
        let path = search
            .astar(
                &g,
                start,
                |n| g.coords(n).0 == 3,
                |n| 3 - g.coords(n).0.min(3),
            )
            .unwrap();
        let cells: Vec<_> = path.iter().map(|&n| g.coords(n)).collect();
        assert_eq!(cells.len(), 5, "{cells:?}");
        assert_eq!(cells[0], (0, 0, 0));
        assert_eq!(cells.last().unwrap().0, 3);
        for w in cells.windows(2) {
            assert_eq!(w[1].2, w[0].2 + 1);
            assert!(w[0].0.abs_diff(w[1].0) <= 1);
            assert_ne!((w[1].0, w[1].2), (2, 2));
        }
        // and a second search with the same buffers is independent of the first
        assert!(search.astar(&g, start, |_| false, |_| 0).is_none());
    }
}
