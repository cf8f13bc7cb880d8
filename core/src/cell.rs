//! The cell type of every grid (SEMANTICS §1): a row-major index `y * W + x`.
//!
//! A `Cell` carries no grid: which grid it belongs to is the caller's invariant, and
//! [`crate::grid::Grid::contains`] checks it.

use serde::{Deserialize, Serialize};

/// A cell of a grid, as the row-major index `y * W + x`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Cell(pub u32);

impl Cell {
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
