//! Sensor models (SEMANTICS §1): which cells a robot standing on `v` observes.
//!
//! Sensing ignores obstacles (no line of sight). Every model is symmetric
//! (`w ∈ obs(v) ⇔ v ∈ obs(w)`) and reflexive, which the engines may rely on.

use crate::bitset::CellSet;
use crate::cell::Cell;
use crate::error::ValueError;
use crate::grid::Grid;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A sensor model, parsed from `von-neumann`, `moore`, `manhattan:R` or `chebyshev:R`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum SensorModel {
    /// Manhattan distance ≤ 1 (the paper's "S is the same as G"). The default.
    #[default]
    VonNeumann,
    /// Chebyshev distance ≤ 1 (what the paper's public code computes).
    Moore,
    /// Manhattan distance ≤ R.
    Manhattan(u32),
    /// Chebyshev distance ≤ R.
    Chebyshev(u32),
}

/// Largest radius accepted by the parser.
pub const MAX_RADIUS: u32 = 64;

impl SensorModel {
    /// Whether a robot on `from` observes a robot on `to`.
    #[inline]
    pub fn observes(self, grid: &Grid, from: Cell, to: Cell) -> bool {
        match self {
            SensorModel::VonNeumann => grid.manhattan(from, to) <= 1,
            SensorModel::Moore => grid.chebyshev(from, to) <= 1,
            SensorModel::Manhattan(r) => grid.manhattan(from, to) <= r,
            SensorModel::Chebyshev(r) => grid.chebyshev(from, to) <= r,
        }
    }

    /// `obs(v)` as a set.
    pub fn observed_set(self, grid: &Grid, v: Cell) -> CellSet {
        let src = CellSet::from_cells(grid.num_cells(), [v]);
        let mut dst = grid.empty_set();
        let mut scratch = (grid.empty_set(), grid.empty_set());
        self.dilate(grid, &src, &mut dst, &mut scratch);
        dst
    }

    /// Calls `f` on every cell of `obs(v)` (the same set as [`SensorModel::observed_set`]),
    /// without a grid-sized set: only the `(2R+1)²` cells around `v` are looked at, so it
    /// is the cheap way to take `obs` of one cell.
    pub fn for_each_observed(self, grid: &Grid, v: Cell, mut f: impl FnMut(Cell)) {
        let r = match self {
            SensorModel::VonNeumann | SensorModel::Moore => 1,
            SensorModel::Manhattan(r) | SensorModel::Chebyshev(r) => r,
        } as i64;
        let (x, y) = grid.xy(v);
        let (x, y) = (i64::from(x), i64::from(y));
        for dy in -r..=r {
            for dx in -r..=r {
                if let Some(w) = grid.cell(x + dx, y + dy) {
                    if self.observes(grid, v, w) {
                        f(w);
                    }
                }
            }
        }
    }

    /// `dst = ⋃_{v ∈ src} obs(v)`, with word operations only. `scratch` holds two sets of the
    /// grid's capacity (any content). No allocation.
    pub fn dilate(
        self,
        grid: &Grid,
        src: &CellSet,
        dst: &mut CellSet,
        scratch: &mut (CellSet, CellSet),
    ) {
        let (moore, r) = match self {
            SensorModel::VonNeumann => (false, 1),
            SensorModel::Moore => (true, 1),
            SensorModel::Manhattan(r) => (false, r),
            SensorModel::Chebyshev(r) => (true, r),
        };
        dst.copy_from(src);
        for _ in 0..r {
            scratch.0.copy_from(dst);
            if moore {
                grid.dilate_moore(&scratch.0, dst, &mut scratch.1);
            } else {
                grid.dilate_von_neumann(&scratch.0, dst);
            }
        }
    }
}

impl fmt::Display for SensorModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SensorModel::VonNeumann => write!(f, "von-neumann"),
            SensorModel::Moore => write!(f, "moore"),
            SensorModel::Manhattan(r) => write!(f, "manhattan:{r}"),
            SensorModel::Chebyshev(r) => write!(f, "chebyshev:{r}"),
        }
    }
}

impl FromStr for SensorModel {
    type Err = ValueError;
    fn from_str(s: &str) -> Result<Self, ValueError> {
        let s = s.trim();
        let radius = |r: &str| -> Result<u32, ValueError> {
            let r: u32 = r.parse().map_err(|_| {
                ValueError::new(
                    "sensor model",
                    format!("sensor radius `{r}` is not a non-negative integer"),
                )
            })?;
            if r > MAX_RADIUS {
                return Err(ValueError::new(
                    "sensor model",
                    format!("sensor radius {r} exceeds the maximum {MAX_RADIUS}"),
                ));
            }
            Ok(r)
        };
        match s {
            "von-neumann" | "vonneumann" | "von_neumann" => Ok(SensorModel::VonNeumann),
            "moore" => Ok(SensorModel::Moore),
            _ => {
                if let Some(r) = s.strip_prefix("manhattan:") {
                    Ok(SensorModel::Manhattan(radius(r)?))
                } else if let Some(r) = s.strip_prefix("chebyshev:") {
                    Ok(SensorModel::Chebyshev(radius(r)?))
                } else {
                    Err(ValueError::new("sensor model", format!(
                        "unknown sensor model `{s}` (expected von-neumann, moore, manhattan:R or chebyshev:R)"
                    )))
                }
            }
        }
    }
}

serde_via_string!(SensorModel);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_display_round_trip() {
        for s in ["von-neumann", "moore", "manhattan:3", "chebyshev:0"] {
            let m: SensorModel = s.parse().unwrap();
            assert_eq!(m.to_string(), s);
        }
        assert!("manhattan:x".parse::<SensorModel>().is_err());
        assert!("lidar".parse::<SensorModel>().is_err());
    }

    #[test]
    fn dilation_agrees_with_observes() {
        let g = Grid::new(9, 7);
        for m in [
            SensorModel::VonNeumann,
            SensorModel::Moore,
            SensorModel::Manhattan(2),
            SensorModel::Chebyshev(2),
            SensorModel::Manhattan(0),
        ] {
            for v in [Cell(0), Cell(31), Cell(62)] {
                let set = m.observed_set(&g, v);
                let mut listed = Vec::new();
                m.for_each_observed(&g, v, |w| listed.push(w));
                assert_eq!(listed, set.iter().collect::<Vec<_>>(), "{m} {v:?}");
                for w in 0..g.num_cells() as u32 {
                    assert_eq!(
                        set.contains(Cell(w)),
                        m.observes(&g, v, Cell(w)),
                        "{m} {v:?} {w}"
                    );
                }
            }
        }
    }
}
