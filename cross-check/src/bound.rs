//! The scopes of the exhaustive mode ([`Bound`]): grid, obstacles, robots, makespan,
//! lookaheads, window starts and sensors, and the named bounds of `hola cross-check
//! --exhaustive` ([`bounds`]). A leaf of the exhaustive mode: [`crate::exhaustive`]
//! enumerates a bound, [`crate::proof`] records it.

use crate::error::{Error, Result};
use instances::SensorModel;
use serde::{Deserialize, Serialize};

/// One scenario in this many runs exact and brute on every pair (the seeded sample of the
/// module docs).
pub const SAMPLE_EVERY: u64 = 8;

/// A small scope.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bound {
    /// Name.
    pub name: String,
    /// Grid width (of the enumerated orientation).
    pub w: u32,
    /// Grid height (of the enumerated orientation).
    pub h: u32,
    /// 1: only `w x h`; 2: also its transpose `h x w` (covered by lemma S, counted in the
    /// enumerated totals).
    pub orientations: u32,
    /// Most obstacles (0 or 1).
    pub max_obstacles: usize,
    /// Robot count.
    pub robots: usize,
    /// Largest makespan.
    pub max_t: usize,
    /// Per-robot lookaheads `k_i`.
    pub lookaheads: Vec<usize>,
    /// Window starts of the forbidden cell.
    pub window_starts: Vec<usize>,
    /// Sensors (names, SEMANTICS §1).
    pub sensors: Vec<String>,
}

impl Bound {
    /// A bound with lookaheads `k_i ∈ {1, 2}` and every window start `0..=max_t` of the
    /// forbidden cell (what every named bound uses).
    pub(crate) fn new(
        name: &str,
        (w, h, orientations): (u32, u32, u32),
        max_obstacles: usize,
        robots: usize,
        max_t: usize,
        sensors: &[SensorModel],
    ) -> Bound {
        Bound {
            name: name.into(),
            w,
            h,
            orientations,
            max_obstacles,
            robots,
            max_t,
            lookaheads: vec![1, 2],
            window_starts: (0..=max_t).collect(),
            sensors: sensors.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// The sensors as models.
    pub(crate) fn sensor_models(&self) -> Vec<SensorModel> {
        self.sensors.iter().filter_map(|s| s.parse().ok()).collect()
    }

    /// The grids, as printed (`2x3+3x2`).
    pub fn grids_label(&self) -> String {
        if self.orientations == 2 && self.w != self.h {
            format!("{}x{}+{}x{}", self.w, self.h, self.h, self.w)
        } else {
            format!("{}x{}", self.w, self.h)
        }
    }

    /// One line naming the scope.
    pub fn describe(&self) -> String {
        format!(
            "{} grid, <= {} obstacle(s), {} robots, makespan <= {}, per-robot lookaheads {:?}, window starts {:?}, sensors {}, H = T",
            self.grids_label(),
            self.max_obstacles,
            self.robots,
            self.max_t,
            self.lookaheads,
            self.window_starts,
            self.sensors.join(",")
        )
    }
}

/// The named bounds, smallest first.
pub fn bounds() -> Vec<Bound> {
    use SensorModel::{Moore, VonNeumann};
    vec![
        Bound::new("tiny", (3, 2, 1), 0, 2, 2, &[VonNeumann]),
        Bound::new("small", (3, 3, 1), 1, 2, 2, &[VonNeumann, Moore]),
        Bound::new("two-line", (2, 3, 2), 1, 2, 2, &[VonNeumann, Moore]),
        Bound::new("three-line", (2, 3, 2), 1, 3, 2, &[VonNeumann, Moore]),
        Bound::new("four-line", (4, 2, 2), 0, 4, 2, &[VonNeumann, Moore]),
        Bound::new("three", (3, 3, 1), 0, 3, 2, &[VonNeumann]),
        Bound::new("medium", (3, 3, 1), 1, 2, 3, &[VonNeumann, Moore]),
    ]
}

/// The bound called `name`.
///
/// # Errors
/// [`Error::UnknownBound`] when no bound of [`bounds`] has this name.
pub fn bound(name: &str) -> Result<Bound> {
    bounds()
        .into_iter()
        .find(|b| b.name == name)
        .ok_or_else(|| Error::UnknownBound(name.to_string()))
}
