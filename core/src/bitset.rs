//! Fixed-capacity cell bitsets, the inner-loop data structure of every engine.
//!
//! A [`CellSet`] holds one bit per cell of a grid (row-major: bit `y * W + x`), packed in
//! `u64` words. Its capacity is fixed at construction; every binary operation requires both
//! operands to have the same capacity (checked with `debug_assert!`). Bits at positions
//! `>= capacity` in the last word are always zero (the *tail invariant*), so that
//! [`CellSet::count`], equality and hashing need no masking.
//!
//! Shifts ([`CellSet::or_shifted_up`], [`CellSet::or_shifted_down`]) move the whole bit vector
//! by `k` positions; the grid uses them with column masks to dilate a set by a neighbourhood
//! with word operations only (see [`crate::grid::Grid::dilate_von_neumann`]).

use crate::cell::Cell;

/// A set of cells with a fixed capacity, stored as `u64` words.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct CellSet {
    words: Vec<u64>,
    capacity: usize,
}

impl std::fmt::Debug for CellSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_set().entries(self.iter().map(|c| c.0)).finish()
    }
}

#[inline]
fn words_for(capacity: usize) -> usize {
    capacity.div_ceil(64)
}

impl CellSet {
    /// The empty set able to hold cells `0..capacity`.
    pub fn new(capacity: usize) -> Self {
        CellSet {
            words: vec![0; words_for(capacity)],
            capacity,
        }
    }

    /// The full set `{0, .., capacity-1}`.
    pub fn full(capacity: usize) -> Self {
        let mut s = CellSet {
            words: vec![u64::MAX; words_for(capacity)],
            capacity,
        };
        s.clear_tail();
        s
    }

    /// The set built from the given cells.
    ///
    /// # Panics
    /// If a cell is outside `0..capacity`.
    pub fn from_cells(capacity: usize, cells: impl IntoIterator<Item = Cell>) -> Self {
        let mut s = CellSet::new(capacity);
        for c in cells {
            s.insert(c);
        }
        s
    }

    #[inline]
    fn clear_tail(&mut self) {
        let r = self.capacity % 64;
        if r != 0 {
            if let Some(last) = self.words.last_mut() {
                *last &= (1u64 << r) - 1;
            }
        }
    }

    /// Number of cells the set can hold.
    #[inline]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The underlying words (bit `i % 64` of word `i / 64` is cell `i`).
    #[inline]
    pub fn words(&self) -> &[u64] {
        &self.words
    }

    /// Whether `cell` is in the set. Cells outside the capacity are never in it.
    #[inline]
    pub fn contains(&self, cell: Cell) -> bool {
        let i = cell.index();
        i < self.capacity && (self.words[i / 64] >> (i % 64)) & 1 == 1
    }

    /// Adds `cell`; returns whether it was absent.
    ///
    /// # Panics
    /// If `cell` is outside the capacity.
    #[inline]
    pub fn insert(&mut self, cell: Cell) -> bool {
        let i = cell.index();
        assert!(
            i < self.capacity,
            "cell {i} outside capacity {}",
            self.capacity
        );
        let w = &mut self.words[i / 64];
        let bit = 1u64 << (i % 64);
        let was = *w & bit == 0;
        *w |= bit;
        was
    }

    /// Removes `cell`; returns whether it was present.
    #[inline]
    pub fn remove(&mut self, cell: Cell) -> bool {
        let i = cell.index();
        if i >= self.capacity {
            return false;
        }
        let w = &mut self.words[i / 64];
        let bit = 1u64 << (i % 64);
        let was = *w & bit != 0;
        *w &= !bit;
        was
    }

    /// Removes every cell.
    #[inline]
    pub fn clear(&mut self) {
        self.words.fill(0);
    }

    /// Makes `self` a copy of `other` without allocating.
    #[inline]
    pub fn copy_from(&mut self, other: &CellSet) {
        debug_assert_eq!(self.capacity, other.capacity);
        self.words.copy_from_slice(&other.words);
    }

    /// Whether the set is empty.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// Number of cells in the set.
    #[inline]
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// `self ∪= other`.
    #[inline]
    pub fn union_with(&mut self, other: &CellSet) {
        debug_assert_eq!(self.capacity, other.capacity);
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a |= *b;
        }
    }

    /// `self ∩= other`.
    #[inline]
    pub fn intersect_with(&mut self, other: &CellSet) {
        debug_assert_eq!(self.capacity, other.capacity);
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= *b;
        }
    }

    /// `self ∖= other`.
    #[inline]
    pub fn difference_with(&mut self, other: &CellSet) {
        debug_assert_eq!(self.capacity, other.capacity);
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= !*b;
        }
    }

    /// Whether the two sets share a cell.
    #[inline]
    pub fn intersects(&self, other: &CellSet) -> bool {
        debug_assert_eq!(self.capacity, other.capacity);
        self.words.iter().zip(&other.words).any(|(a, b)| a & b != 0)
    }

    /// Whether every cell of `self` is in `other`.
    #[inline]
    pub fn is_subset(&self, other: &CellSet) -> bool {
        debug_assert_eq!(self.capacity, other.capacity);
        self.words
            .iter()
            .zip(&other.words)
            .all(|(a, b)| a & !b == 0)
    }

    /// The smallest cell in the set, if any.
    pub fn first(&self) -> Option<Cell> {
        self.words
            .iter()
            .enumerate()
            .find(|(_, &w)| w != 0)
            .map(|(i, w)| Cell((i * 64 + w.trailing_zeros() as usize) as u32))
    }

    /// The cells of the set in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = Cell> + '_ {
        self.words.iter().enumerate().flat_map(|(i, &w)| {
            let mut w = w;
            std::iter::from_fn(move || {
                if w == 0 {
                    None
                } else {
                    let b = w.trailing_zeros();
                    w &= w - 1;
                    Some(Cell((i * 64) as u32 + b))
                }
            })
        })
    }

    /// Word `i` of `self`, and of `mask` when given.
    #[inline]
    fn masked_word(&self, mask: Option<&CellSet>, i: usize) -> u64 {
        match mask {
            Some(m) => self.words[i] & m.words[i],
            None => self.words[i],
        }
    }

    /// `self |= (src & mask) << k`: every cell `c` of `src` (and of `mask`, when given) adds
    /// cell `c + k`; cells past the capacity are dropped. No allocation.
    pub fn or_shifted_up(&mut self, src: &CellSet, k: usize, mask: Option<&CellSet>) {
        debug_assert_eq!(self.capacity, src.capacity);
        let n = self.words.len();
        let (ws, bs) = (k / 64, (k % 64) as u32);
        let get = |i: usize| src.masked_word(mask, i);
        for i in (ws..n).rev() {
            let j = i - ws;
            let mut v = get(j) << bs;
            if bs != 0 && j > 0 {
                v |= get(j - 1) >> (64 - bs);
            }
            self.words[i] |= v;
        }
        self.clear_tail();
    }

    /// `self |= (src & mask) >> k`: every cell `c ≥ k` of `src` (and of `mask`, when given)
    /// adds cell `c - k`. No allocation.
    pub fn or_shifted_down(&mut self, src: &CellSet, k: usize, mask: Option<&CellSet>) {
        debug_assert_eq!(self.capacity, src.capacity);
        let n = self.words.len();
        let (ws, bs) = (k / 64, (k % 64) as u32);
        let get = |i: usize| src.masked_word(mask, i);
        for i in 0..n.saturating_sub(ws) {
            let j = i + ws;
            let mut v = get(j) >> bs;
            if bs != 0 && j + 1 < n {
                v |= get(j + 1) << (64 - bs);
            }
            self.words[i] |= v;
        }
    }
}

impl<'a> IntoIterator for &'a CellSet {
    type Item = Cell;
    type IntoIter = Box<dyn Iterator<Item = Cell> + 'a>;
    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn shifts_match_per_cell_definition(cap in 1usize..300, cells in proptest::collection::vec(0usize..300, 0..40), k in 0usize..200) {
            let cells: Vec<Cell> = cells.into_iter().filter(|&c| c < cap).map(|c| Cell(c as u32)).collect();
            let src = CellSet::from_cells(cap, cells.iter().copied());
            let mut up = CellSet::new(cap);
            up.or_shifted_up(&src, k, None);
            let want_up = CellSet::from_cells(cap, cells.iter().filter(|c| c.index() + k < cap).map(|c| Cell((c.index() + k) as u32)));
            prop_assert_eq!(&up, &want_up);
            let mut down = CellSet::new(cap);
            down.or_shifted_down(&src, k, None);
            let want_down = CellSet::from_cells(cap, cells.iter().filter(|c| c.index() >= k).map(|c| Cell((c.index() - k) as u32)));
            prop_assert_eq!(&down, &want_down);
            prop_assert_eq!(src.iter().collect::<Vec<_>>().len(), src.count());
        }
    }

    #[test]
    fn full_respects_tail_invariant() {
        let s = CellSet::full(70);
        assert_eq!(s.count(), 70);
        assert!(!s.contains(Cell(70)));
        assert_eq!(s.first(), Some(Cell(0)));
        let mut t = CellSet::new(70);
        t.or_shifted_up(&s, 3, None);
        assert_eq!(t.count(), 67);
    }
}
