//! Forbidden zones (SEMANTICS §1): cells with optional time windows `[from, until]`.
//!
//! A forbidden cell may be an obstacle; then only a deviating robot can enter it (the
//! attacker moves on `G_a`, `G` plus the forbidden cells).

use crate::bitset::CellSet;
use crate::cell::Cell;
use crate::error::ValueError;
use crate::grid::Grid;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A cell as written on command lines and in messages: `x,y` (column, row), parsed from
/// `3,4`, `3, 4` or `(3,4)`, written `(3,4)`. The one parser of cell coordinates; the
/// coordinates may lie outside any grid (they are checked when resolved, e.g. by
/// [`Forbidden::new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CellXy {
    /// Column.
    pub x: i64,
    /// Row.
    pub y: i64,
}

impl FromStr for CellXy {
    type Err = ValueError;

    fn from_str(s: &str) -> Result<Self, ValueError> {
        let t = s.trim();
        let inner = t
            .strip_prefix('(')
            .and_then(|r| r.strip_suffix(')'))
            .unwrap_or(t);
        let Some((x, y)) = inner.split_once(',') else {
            return Err(ValueError::new(
                "cell",
                format!("`{s}`: expected a cell X,Y (two integers)"),
            ));
        };
        let num = |v: &str, what: &str| -> Result<i64, ValueError> {
            v.trim().parse::<i64>().map_err(|_| {
                ValueError::new(
                    "cell",
                    format!("`{s}`: {what} `{}` is not an integer", v.trim()),
                )
            })
        };
        Ok(CellXy {
            x: num(x, "X")?,
            y: num(y, "Y")?,
        })
    }
}

impl fmt::Display for CellXy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.x, self.y)
    }
}

/// One forbidden cell as written in files: `{x, y}` with an optional window
/// `from`/`until` (inclusive time steps; missing means unbounded).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForbiddenZone {
    /// Column.
    pub x: i64,
    /// Row.
    pub y: i64,
    /// First time step at which the cell is forbidden (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<usize>,
    /// Last time step at which the cell is forbidden (default: forever).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<usize>,
}

impl ForbiddenZone {
    /// The zone's cell.
    pub fn xy(&self) -> CellXy {
        CellXy {
            x: self.x,
            y: self.y,
        }
    }
}

impl FromStr for ForbiddenZone {
    type Err = ValueError;

    /// `X,Y` (forbidden at every time) or `X,Y@FROM-UNTIL` (inclusive; either bound may be
    /// empty: `3,4@5-` is forbidden from `t = 5` on), the cell as [`CellXy`] parses it.
    fn from_str(s: &str) -> Result<Self, ValueError> {
        let (xy, window) = match s.split_once('@') {
            Some((a, b)) => (a, Some(b)),
            None => (s, None),
        };
        let cell: CellXy = xy.parse().map_err(|e| {
            ValueError::new(
                "forbidden zone",
                format!("{e}; a forbidden zone is X,Y or X,Y@FROM-UNTIL"),
            )
        })?;
        let (mut from, mut until) = (None, None);
        if let Some(w) = window {
            let Some((f, u)) = w.split_once('-') else {
                return Err(ValueError::new(
                    "forbidden zone",
                    format!("`{s}`: the window must be FROM-UNTIL (either bound may be empty)"),
                ));
            };
            let bound = |v: &str, what: &str| -> Result<Option<usize>, ValueError> {
                let v = v.trim();
                if v.is_empty() {
                    return Ok(None);
                }
                v.parse::<usize>().map(Some).map_err(|_| {
                    ValueError::new(
                        "forbidden zone",
                        format!("`{s}`: {what} `{v}` is not a non-negative integer"),
                    )
                })
            };
            from = bound(f, "FROM")?;
            until = bound(u, "UNTIL")?;
        }
        Ok(ForbiddenZone {
            x: cell.x,
            y: cell.y,
            from,
            until,
        })
    }
}

impl fmt::Display for ForbiddenZone {
    /// `(x,y)`, with the window as `@FROM-UNTIL` when one bound is set (the form
    /// [`ForbiddenZone::from_str`] reads back).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.xy())?;
        if self.from.is_some() || self.until.is_some() {
            let b = |v: Option<usize>| v.map(|v| v.to_string()).unwrap_or_default();
            write!(f, "@{}-{}", b(self.from), b(self.until))?;
        }
        Ok(())
    }
}

/// The forbidden cells `F(t)` of a scenario, resolved against a grid.
///
/// Invariant: every zone's cell is inside the grid and `from <= until`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Forbidden {
    zones: Vec<(Cell, usize, usize)>,
    ever: CellSet,
    always: bool,
}

/// Why a [`ForbiddenZone`] cannot be resolved against a grid (SEMANTICS §1).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ZoneViolation {
    /// The zone's cell is not a cell of the grid.
    #[error("forbidden zone #{zone}: cell ({x},{y}) is outside the {width}x{height} grid")]
    OutsideGrid {
        /// The zone's position in its list (0-based).
        zone: usize,
        /// Column.
        x: i64,
        /// Row.
        y: i64,
        /// The grid's width.
        width: u32,
        /// The grid's height.
        height: u32,
    },
    /// The zone's window `[from, until]` holds no time step.
    #[error("forbidden zone #{zone}: window [{from}, {until}] is empty")]
    EmptyWindow {
        /// The zone's position in its list (0-based).
        zone: usize,
        /// First step.
        from: usize,
        /// Last step.
        until: usize,
    },
}

impl Forbidden {
    /// Resolves zones against `grid`; one violation per zone outside the grid or with an
    /// empty window.
    pub fn new(grid: &Grid, zones: &[ForbiddenZone]) -> Result<Forbidden, Vec<ZoneViolation>> {
        let mut errs = Vec::new();
        let mut out = Vec::new();
        let mut ever = grid.empty_set();
        for (k, z) in zones.iter().enumerate() {
            let from = z.from.unwrap_or(0);
            let until = z.until.unwrap_or(usize::MAX);
            match grid.cell(z.x, z.y) {
                None => errs.push(ZoneViolation::OutsideGrid {
                    zone: k,
                    x: z.x,
                    y: z.y,
                    width: grid.width(),
                    height: grid.height(),
                }),
                Some(_) if from > until => errs.push(ZoneViolation::EmptyWindow {
                    zone: k,
                    from,
                    until,
                }),
                Some(c) => {
                    ever.insert(c);
                    out.push((c, from, until));
                }
            }
        }
        if !errs.is_empty() {
            return Err(errs);
        }
        let always = out.iter().all(|&(_, f, u)| f == 0 && u == usize::MAX);
        Ok(Forbidden {
            zones: out,
            ever,
            always,
        })
    }

    /// A single always-forbidden cell.
    pub fn single(grid: &Grid, cell: Cell) -> Forbidden {
        let mut ever = grid.empty_set();
        ever.insert(cell);
        Forbidden {
            zones: vec![(cell, 0, usize::MAX)],
            ever,
            always: true,
        }
    }

    /// No forbidden cell.
    pub fn none(grid: &Grid) -> Forbidden {
        Forbidden {
            zones: Vec::new(),
            ever: grid.empty_set(),
            always: true,
        }
    }

    /// Whether `cell ∈ F(t)`.
    #[inline]
    pub fn contains(&self, cell: Cell, t: usize) -> bool {
        self.ever.contains(cell)
            && (self.always
                || self
                    .zones
                    .iter()
                    .any(|&(c, f, u)| c == cell && f <= t && t <= u))
    }

    /// `F(t)` as a set (written into `dst`, no allocation).
    pub fn cells_at(&self, t: usize, dst: &mut CellSet) {
        if self.always {
            dst.copy_from(&self.ever);
            return;
        }
        dst.clear();
        for &(c, f, u) in &self.zones {
            if f <= t && t <= u {
                dst.insert(c);
            }
        }
    }

    /// Every cell that is forbidden at some time (the cells the attacker may use beyond
    /// `G`: its graph is `G_a = G ∪ ever`).
    #[inline]
    pub fn ever(&self) -> &CellSet {
        &self.ever
    }

    /// Whether no window is bounded (`F(t)` is the same at every `t`).
    #[inline]
    pub fn is_static(&self) -> bool {
        self.always
    }

    /// The zones as `(cell, from, until)` (`until = usize::MAX` for unbounded).
    pub fn zones(&self) -> &[(Cell, usize, usize)] {
        &self.zones
    }

    /// The zones in file form.
    pub fn to_zones(&self, grid: &Grid) -> Vec<ForbiddenZone> {
        self.zones
            .iter()
            .map(|&(c, f, u)| {
                let (x, y) = grid.xy(c);
                ForbiddenZone {
                    x: x as i64,
                    y: y as i64,
                    from: (f != 0).then_some(f),
                    until: (u != usize::MAX).then_some(u),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_zones_parse_print_and_read_back() {
        for t in ["3,4", " 3, 4 ", "(3,4)"] {
            assert_eq!(t.parse::<CellXy>(), Ok(CellXy { x: 3, y: 4 }), "{t}");
        }
        assert_eq!("-1,0".parse::<CellXy>().unwrap().x, -1);
        for bad in ["3", "3,x", "", "(3;4)", "3,4,5"] {
            assert!(bad.parse::<CellXy>().is_err(), "{bad}");
        }
        let z: ForbiddenZone = "3,4".parse().unwrap();
        assert_eq!((z.x, z.y, z.from, z.until), (3, 4, None, None));
        let z: ForbiddenZone = "3,4@2-9".parse().unwrap();
        assert_eq!((z.from, z.until), (Some(2), Some(9)));
        let z: ForbiddenZone = "3,4@5-".parse().unwrap();
        assert_eq!((z.from, z.until), (Some(5), None));
        let z: ForbiddenZone = "3,4@-7".parse().unwrap();
        assert_eq!((z.from, z.until), (None, Some(7)));
        for bad in ["3", "3,x", "3,4@5", "3,4@a-2", "3,4@1--2"] {
            let e = bad.parse::<ForbiddenZone>().unwrap_err();
            assert!(
                e.message.contains(bad.split('@').next().unwrap()),
                "{bad}: {e}"
            );
        }
        // Display is what the parser reads back.
        for t in ["3,4", "3,4@2-9", "3,4@5-", "0,0@-7"] {
            let z: ForbiddenZone = t.parse().unwrap();
            assert_eq!(z.to_string().parse::<ForbiddenZone>(), Ok(z.clone()), "{t}");
        }
        assert_eq!(
            "3,4@2-9".parse::<ForbiddenZone>().unwrap().to_string(),
            "(3,4)@2-9"
        );
        assert_eq!("3,4".parse::<ForbiddenZone>().unwrap().to_string(), "(3,4)");
    }

    #[test]
    fn windows_are_inclusive() {
        let g = Grid::new(4, 4);
        let f = Forbidden::new(
            &g,
            &[ForbiddenZone {
                x: 1,
                y: 1,
                from: Some(2),
                until: Some(3),
            }],
        )
        .unwrap();
        let c = g.cell(1, 1).unwrap();
        assert!(!f.contains(c, 1));
        assert!(f.contains(c, 2));
        assert!(f.contains(c, 3));
        assert!(!f.contains(c, 4));
        let mut s = g.empty_set();
        f.cells_at(2, &mut s);
        assert_eq!(s.count(), 1);
        f.cells_at(5, &mut s);
        assert!(s.is_empty());
        assert!(Forbidden::new(
            &g,
            &[ForbiddenZone {
                x: 4,
                y: 0,
                from: None,
                until: None
            }]
        )
        .is_err());
        assert!(Forbidden::new(
            &g,
            &[ForbiddenZone {
                x: 0,
                y: 0,
                from: Some(3),
                until: Some(2)
            }]
        )
        .is_err());
    }
}
