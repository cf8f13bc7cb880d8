//! Named, seeded, deterministic families of tiny scenarios for differential testing of the
//! engines (the cross-check, proptest strategies, the exact crate's tests).
//!
//! A [`Case`] is a scenario in a form that can be edited (by a shrinker or a local search)
//! and turned into a checked [`Scenario`] ([`Case::scenario`]). [`generate`] draws the case
//! of a [`Family`] and seed; the same `(family, seed)` always gives the same case, and every
//! case names its family and seed.
//!
//! The families aim at the boundaries of SEMANTICS §1–§5:
//! - [`Family::Random`]: grids 3x3..8x8 with random obstacles, 2–5 robots planned by the
//!   [`planner`](planner::prioritized), every named schedule (`(1,k)`, `(k,k)`, `(p,k)`, robust,
//!   full, random per-robot), horizons `H` below, at and above `T`, every sensor model,
//!   forbidden cells free or on obstacles, static or windowed;
//! - [`Family::PerRobot`]: random monotone per-robot custom schedules (§3: `h ≥ s + 2`,
//!   non-decreasing), one robot announced far beyond its neighbours;
//! - [`Family::Parked`]: forbidden windows that begin while one or several robots stand on
//!   or beside the cells (parked robots are forced to move, alone and jointly), on dense
//!   random-walk plans with many waits;
//! - [`Family::Corridor`]: corridors and dead ends with robots following each other cell by
//!   cell;
//! - [`Family::Bench8x8`]: the 8x8 instances of `../shared/benchmark-8x8` (2–8 robots)
//!   planned by the planner (skipped with a reason when the folder is absent);
//! - [`Family::Localization`]: like `Random` with localization-only detection (§4);
//! - [`Family::Gap6x6`] and [`Family::GapBench`]: the gap-table families, 4 robots on a
//!   6x6 random grid / the 8x8 benchmark, schedules `(1,1)`, `(1,3)`, `(3,3)`, robust and
//!   per-robot in turn.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

#[cfg(any(test, feature = "proptest-strategies"))]
pub mod strategies;

pub mod lookahead;

use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Detection;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::zones::Forbidden;
use hola_core::zones::ForbiddenZone;
use instances::scenario::Scenario;
use instances::schedule::Schedule;
use planner::generate::{free_connected, random_grid};
use planner::prioritized::{plan as plan_instance, PlannerConfig};
use planner::rng::Rng;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::PathBuf;

/// `until` of a zone without an end.
pub const UNBOUNDED: usize = usize::MAX;

/// One forbidden cell with its inclusive window `[from, until]` (SEMANTICS §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Zone {
    /// The cell (free or an obstacle opened to the attacker).
    pub cell: Cell,
    /// First forbidden time.
    pub from: usize,
    /// Last forbidden time ([`UNBOUNDED`]: forever).
    pub until: usize,
}

impl Zone {
    /// Always forbidden.
    pub fn always(cell: Cell) -> Zone {
        Zone {
            cell,
            from: 0,
            until: UNBOUNDED,
        }
    }

    /// Whether the window is bounded on either side.
    pub fn windowed(&self) -> bool {
        self.from != 0 || self.until != UNBOUNDED
    }

    /// Whether the cell is forbidden at `t`.
    pub fn contains(&self, t: usize) -> bool {
        self.from <= t && t <= self.until
    }
}

/// An announcement schedule kind (SEMANTICS §3).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sched {
    /// `(p,k)`: `h(s) = p·⌊s/p⌋ + k + 1`.
    Pk {
        /// Period.
        p: usize,
        /// Lookahead.
        k: usize,
    },
    /// Everything announced.
    Full,
    /// The robust schedule of [`instances::schedule::robust_horizons`].
    Robust,
    /// Explicit per-robot horizons `h_i(s)`; rows shorter than `H` are extended by
    /// `h(s) = max(h(s-1), s + 2)` (and longer ones cut) when materialized.
    Custom {
        /// The label (`per-robot`, `announce`, …).
        label: String,
        /// `horizons[i][s]`.
        horizons: Vec<Vec<usize>>,
    },
}

impl Sched {
    /// The label used in tables: `(p,k)`, `full`, `robust` or the custom label.
    pub fn label(&self) -> String {
        match self {
            Sched::Pk { p, k } => format!("({p},{k})"),
            Sched::Full => "full".into(),
            Sched::Robust => "robust".into(),
            Sched::Custom { label, .. } => label.clone(),
        }
    }
}

/// Materializes per-robot rows over decision times `0..n` (see [`Sched::Custom`]).
pub fn extend_rows(rows: &[Vec<usize>], n: usize) -> Vec<Vec<usize>> {
    rows.iter()
        .map(|row| {
            let mut out: Vec<usize> = Vec::with_capacity(n);
            for s in 0..n {
                let prev = out.last().copied().unwrap_or(0);
                let h = row.get(s).copied().unwrap_or(0).max(prev).max(s + 2);
                out.push(h);
            }
            out
        })
        .collect()
}

/// A scenario in editable form (see the module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Case {
    /// The family that drew it.
    pub family: String,
    /// The seed it was drawn with.
    pub seed: u64,
    /// The map.
    pub grid: Grid,
    /// The plan, one path per robot.
    pub paths: Vec<Vec<Cell>>,
    /// The forbidden zones.
    pub zones: Vec<Zone>,
    /// The schedule.
    pub sched: Sched,
    /// The horizon `H`.
    pub horizon: usize,
    /// The sensor.
    pub sensor: SensorModel,
    /// The detection mode.
    pub detection: Detection,
}

impl Case {
    /// The plan.
    pub fn plan(&self) -> Plan {
        Plan {
            paths: self.paths.clone(),
        }
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.paths.len()
    }

    /// The makespan `T`.
    pub fn makespan(&self) -> usize {
        self.plan().makespan()
    }

    /// `x_t^i` (waiting on the last cell after the path).
    pub fn at(&self, i: usize, t: usize) -> Cell {
        let p = &self.paths[i];
        p[t.min(p.len() - 1)]
    }

    /// The schedule, materialized over `0..H`.
    pub fn schedule(&self) -> Schedule {
        let n = self.robots();
        let times = self.horizon.max(1);
        match &self.sched {
            Sched::Pk { p, k } => Schedule::pk(*p, *k, n, times),
            Sched::Full => Schedule::full(n, times, self.horizon),
            Sched::Robust => Schedule {
                label: "robust".into(),
                horizons: instances::schedule::robust_horizons(&self.plan(), times),
            },
            Sched::Custom { label, horizons } => Schedule {
                label: label.clone(),
                horizons: extend_rows(horizons, times),
            },
        }
    }

    /// The schedule as explicit rows (for editing).
    pub fn to_custom(&self) -> Case {
        let mut c = self.clone();
        c.sched = Sched::Custom {
            label: self.sched.label(),
            horizons: self.schedule().horizons,
        };
        c
    }

    /// `f` of each zone with its cell's `(x, y)`, in zone order.
    fn map_zones<T>(&self, f: impl Fn((u32, u32), &Zone) -> T) -> Vec<T> {
        self.zones
            .iter()
            .map(|z| f(self.grid.xy(z.cell), z))
            .collect()
    }

    /// The forbidden cells.
    pub fn forbidden(&self) -> Forbidden {
        let zones = self.map_zones(|(x, y), z| ForbiddenZone {
            x: x as i64,
            y: y as i64,
            from: (z.from != 0).then_some(z.from),
            until: (z.until != UNBOUNDED).then_some(z.until),
        });
        Forbidden::new(&self.grid, &zones).unwrap_or_else(|_| Forbidden::none(&self.grid))
    }

    /// Whether `cell` is a forbidden cell at some time.
    pub fn is_forbidden_cell(&self, cell: Cell) -> bool {
        self.zones.iter().any(|z| z.cell == cell)
    }

    /// The instance (robots `r0, r1, …` from the plan's first to last cells).
    pub fn instance(&self) -> Instance {
        Instance::of_paths(&self.grid, &self.paths, "r")
    }

    /// The checked scenario (SEMANTICS §1–§3), every robot an attacker, the seed and a
    /// description naming the family.
    ///
    /// # Errors
    /// [`FamilyError::NoRobots`] without a robot or with an empty path,
    /// [`FamilyError::EmptyWindow`] for a zone with `from > until`, and
    /// [`FamilyError::Core`] when the scenario breaks SEMANTICS §1–§3.
    pub fn scenario(&self) -> Result<Scenario, FamilyError> {
        if self.paths.is_empty() || self.paths.iter().any(Vec::is_empty) {
            return Err(FamilyError::NoRobots);
        }
        if self.zones.iter().any(|z| z.from > z.until) {
            return Err(FamilyError::EmptyWindow);
        }
        let mut sc = Scenario::new(
            self.instance(),
            self.plan(),
            self.schedule(),
            self.forbidden(),
            self.sensor,
            self.horizon,
        )?;
        sc.detection = self.detection;
        sc.seed = Some(self.seed);
        sc.description = Some(format!(
            "family {}, seed {}: {}",
            self.family,
            self.seed,
            self.summary()
        ));
        Ok(sc)
    }

    /// Whether the case is a valid problem with at least one decision time.
    pub fn valid(&self) -> bool {
        self.horizon >= 1 && self.makespan() >= 1 && self.scenario().is_ok()
    }

    /// Back from a scenario (the schedule becomes explicit rows labelled with its label).
    pub fn from_scenario(sc: &Scenario, family: &str) -> Case {
        let zones = sc
            .forbidden
            .zones()
            .iter()
            .map(|&(cell, from, until)| Zone { cell, from, until })
            .collect();
        Case {
            family: family.to_string(),
            seed: sc.seed.unwrap_or(0),
            grid: sc.instance.grid.clone(),
            paths: sc.plan.paths.clone(),
            zones,
            sched: Sched::Custom {
                label: sc.schedule.label.clone(),
                horizons: sc.schedule.horizons.clone(),
            },
            horizon: sc.horizon,
            sensor: sc.sensor,
            detection: sc.detection,
        }
    }

    /// `H < T`, `H = T` or `H > T`.
    pub fn horizon_class(&self) -> &'static str {
        match self.horizon.cmp(&self.makespan()) {
            std::cmp::Ordering::Less => "H<T",
            std::cmp::Ordering::Equal => "H=T",
            std::cmp::Ordering::Greater => "H>T",
        }
    }

    /// Robots per free cell.
    pub fn density(&self) -> f64 {
        self.robots() as f64 / self.grid.free().count().max(1) as f64
    }

    /// One line describing the case.
    pub fn summary(&self) -> String {
        let zones = self.map_zones(|(x, y), z| {
            let kind = if self.grid.is_free(z.cell) {
                ""
            } else {
                " (obstacle)"
            };
            match (z.from, z.until) {
                (0, UNBOUNDED) => format!("({x},{y}){kind}"),
                (f, UNBOUNDED) => format!("({x},{y}) from {f}{kind}"),
                (f, u) => format!("({x},{y}) in [{f},{u}]{kind}"),
            }
        });
        format!(
            "{}x{} grid, {} obstacles, {} robots, T = {}, H = {}, schedule {}, sensor {}, {}, forbidden {}",
            self.grid.width(),
            self.grid.height(),
            self.grid.obstacles().len(),
            self.robots(),
            self.makespan(),
            self.horizon,
            self.sched.label(),
            self.sensor,
            self.detection,
            zones.join(", ")
        )
    }
}

/// A named family of generated cases (see the module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Random grids and planner plans, every schedule, sensor and window kind.
    Random,
    /// Random monotone per-robot custom schedules.
    PerRobot,
    /// Windows that begin while robots stand on or beside the cells.
    Parked,
    /// Corridors and dead ends, robots following each other.
    Corridor,
    /// The 8x8 benchmark instances, 2–8 robots.
    Bench8x8,
    /// `Random` with localization-only detection.
    Localization,
    /// 6x6, 4 robots, the gap-table schedules.
    Gap6x6,
    /// 8x8 benchmark, 4 robots, the gap-table schedules.
    GapBench,
    /// Both boundary shapes at once: dense random-walk plans with parked robots, random
    /// per-robot schedules with a far-announced robot, windows beginning at parked robots.
    Forced,
    /// Tiny scopes: 3x3..4x4 grids, 3–4 robots on dense random walks, `T ≤ 4`,
    /// `H ∈ T..=T+2`, per-robot or uniform schedules, any window.
    Scope,
    /// Plans and zones of [`Family::Scope`] and [`Family::Forced`] whose schedule is the one
    /// `hola announce` synthesizes (per robot, from the paper's verifier). This crate cannot
    /// run the verifier: the case carries a placeholder per-robot schedule labelled
    /// `announce?`, which the cross-check replaces (`cross_check::driver`).
    Announce,
    /// Squeezes: 2x2..4x3 grids, 2–3 robots on random walks with many waits, `T ≤ 3`,
    /// `H = T`, `(1,1)`/`(1,2)` or per-robot schedules, windows that begin when a parked
    /// robot leaves its cell (so that it is forced into what little room there is).
    Squeeze,
    /// Pushes: 2x2..4x4 grids, 3–4 robots on random walks, `T ≤ 3`; a robot `q` announced
    /// further ahead than a robot `p` enters the cell `p` stands on when `p`'s announcement
    /// ends, next to an attacker, with a forbidden cell beside the attacker and sometimes a
    /// window beginning at the push on one of `p`'s other escapes (see [`pushed`]).
    Pushed,
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 13] = [
        Family::Pushed,
        Family::Squeeze,
        Family::Announce,
        Family::Scope,
        Family::Forced,
        Family::Random,
        Family::PerRobot,
        Family::Parked,
        Family::Corridor,
        Family::Bench8x8,
        Family::Localization,
        Family::Gap6x6,
        Family::GapBench,
    ];

    /// The default mix and each family's weight (its share of the cases; the gap-table
    /// families are run on request). [`Family::Pushed`] is cheap (3–4 robots, `T ≤ 3`) and
    /// reaches the shape in which the paper's engine is not sound about once in 55
    /// cases (`hola cross-check --families pushed --cases 4000 --seed 7`: 64 violating cases
    /// of 3 518), against about once in 7 000 for `announce`: it gets the largest share.
    pub const DEFAULT_WEIGHTS: [(Family, usize); 11] = [
        (Family::Pushed, 8),
        (Family::Squeeze, 2),
        (Family::Announce, 2),
        (Family::Scope, 2),
        (Family::Forced, 2),
        (Family::Random, 1),
        (Family::PerRobot, 1),
        (Family::Parked, 1),
        (Family::Corridor, 1),
        (Family::Bench8x8, 1),
        (Family::Localization, 1),
    ];

    /// The default mix as a rotation for [`mix_family`]: every family of
    /// [`Family::DEFAULT_WEIGHTS`] as often as its weight, interleaved.
    pub fn default_mix() -> Vec<Family> {
        let rounds = Family::DEFAULT_WEIGHTS
            .iter()
            .map(|&(_, w)| w)
            .max()
            .unwrap_or(0);
        (0..rounds)
            .flat_map(|r| {
                Family::DEFAULT_WEIGHTS
                    .iter()
                    .filter(move |&&(_, w)| r < w)
                    .map(|&(f, _)| f)
            })
            .collect()
    }

    /// The name used on the command line and in records.
    pub fn name(self) -> &'static str {
        match self {
            Family::Random => "random",
            Family::PerRobot => "per-robot",
            Family::Parked => "parked",
            Family::Corridor => "corridor",
            Family::Bench8x8 => "bench8x8",
            Family::Localization => "localization",
            Family::Gap6x6 => "gap-6x6",
            Family::GapBench => "gap-bench",
            Family::Forced => "forced",
            Family::Scope => "scope",
            Family::Announce => "announce",
            Family::Squeeze => "squeeze",
            Family::Pushed => "pushed",
        }
    }

    /// The family of a name.
    pub fn parse(name: &str) -> Option<Family> {
        Family::ALL.iter().copied().find(|f| f.name() == name)
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a case is not a scenario ([`Case::scenario`]), or why a family's draw gave no case
/// ([`Skip::reason`]). The messages are the reasons that the cross-check prints.
#[derive(Debug, thiserror::Error)]
pub enum FamilyError {
    /// The case has no robot, or a robot with an empty path.
    #[error("no robots")]
    NoRobots,
    /// A zone's window is empty (`from > until`).
    #[error("an empty window")]
    EmptyWindow,
    /// `hola-core` refused the case: the scenario breaks SEMANTICS §1–§3
    /// ([`Scenario::new`]'s checks), the random grid could not be drawn, or a benchmark
    /// instance could not be read.
    #[error(transparent)]
    Core(#[from] hola_core::error::Error),
    /// A drawn case is not a valid scenario (a generator broke its own contract).
    #[error("invalid: {0}")]
    Invalid(#[source] Box<FamilyError>),
    /// The random instance and its plan could not be generated.
    #[error("generation: {0}")]
    Generation(#[source] hola_core::error::Error),
    /// The 8x8 benchmark folder was not found ([`bench8x8_dir`]).
    #[error("../shared/benchmark-8x8 is absent")]
    BenchAbsent,
    /// The planner found no plan for a benchmark instance.
    #[error("planning: {0}")]
    Planning(#[source] hola_core::error::Error),
    /// The random walks of the robots blocked each other.
    #[error("random walks blocked")]
    WalksBlocked,
    /// No corridor map was drawn.
    #[error("corridor not drawn")]
    NoCorridor,
    /// The pushed family found no push next to an attacker.
    #[error("no push next to an attacker in 40 draws")]
    NoPush,
    /// Every path has length 0.
    #[error("makespan 0")]
    ZeroMakespan,
    /// No forbidden cell was found that the plan respects (SEMANTICS §1).
    #[error("no forbidden cell respects the plan")]
    NoForbiddenCell,
}

impl FamilyError {
    /// [`FamilyError::Invalid`] of `e`.
    fn invalid(e: FamilyError) -> FamilyError {
        FamilyError::Invalid(Box::new(e))
    }
}

/// Why a seed gave no case.
#[derive(Debug, thiserror::Error)]
#[error("{family} seed {seed}: skipped ({reason})")]
pub struct Skip {
    /// The family.
    pub family: Family,
    /// The seed.
    pub seed: u64,
    /// Why.
    #[source]
    pub reason: FamilyError,
}

/// Every sensor model named in SEMANTICS §1 with radius ≤ 2.
pub const SENSORS: [SensorModel; 5] = [
    SensorModel::VonNeumann,
    SensorModel::Moore,
    SensorModel::Manhattan(2),
    SensorModel::Chebyshev(2),
    SensorModel::Manhattan(0),
];

fn pick_sensor(rng: &mut Rng) -> SensorModel {
    // Radius 0 rarely: nothing is ever observed then.
    match rng.index(20) {
        0..=6 => SensorModel::VonNeumann,
        7..=12 => SensorModel::Moore,
        13..=15 => SensorModel::Manhattan(2),
        16..=18 => SensorModel::Chebyshev(2),
        _ => SensorModel::Manhattan(0),
    }
}

fn pick_sched(rng: &mut Rng, paths: &[Vec<Cell>], horizon: usize) -> Sched {
    match rng.index(12) {
        0 => Sched::Pk { p: 1, k: 1 },
        1 => Sched::Pk { p: 1, k: 2 },
        2 => Sched::Pk { p: 1, k: 3 },
        3 => Sched::Pk { p: 2, k: 2 },
        4 => Sched::Pk { p: 3, k: 3 },
        5 => Sched::Pk { p: 2, k: 3 },
        6 => Sched::Pk { p: 1, k: 5 },
        7 => Sched::Full,
        8 | 9 => Sched::Robust,
        _ => per_robot_sched(rng, paths.len(), horizon),
    }
}

/// A random monotone per-robot schedule (SEMANTICS §3): per robot a base lookahead
/// `k_i ∈ 1..=3` with random bumps, and with probability 3/4 one robot announced far
/// beyond its neighbours (lookahead `H`).
pub fn per_robot_sched(rng: &mut Rng, robots: usize, horizon: usize) -> Sched {
    let far = if rng.chance(3, 4) {
        Some(rng.index(robots.max(1)))
    } else {
        None
    };
    let mut rows = Vec::with_capacity(robots);
    for i in 0..robots {
        let k = 1 + rng.index(3);
        let mut row: Vec<usize> = Vec::with_capacity(horizon);
        for s in 0..horizon.max(1) {
            let prev = row.last().copied().unwrap_or(0);
            let la = if Some(i) == far {
                horizon + 1
            } else {
                k + usize::from(rng.chance(1, 3))
            };
            // Sometimes keep the horizon (grouped announcement), never go below s + 2.
            let h = if prev > s + 2 && rng.chance(1, 3) {
                prev
            } else {
                (s + 1 + la).max(prev).max(s + 2)
            };
            row.push(h);
        }
        rows.push(row);
    }
    Sched::Custom {
        label: "per-robot".into(),
        horizons: rows,
    }
}

fn pick_horizon(rng: &mut Rng, t: usize) -> usize {
    let d = [-2i64, -1, 0, 0, 0, 1, 2, 3][rng.index(8)];
    (t as i64 + d).max(1) as usize
}

/// Whether no robot of `paths` stands on `z.cell` at a forbidden time `t ≤ horizon`.
fn respects(paths: &[Vec<Cell>], z: &Zone, horizon: usize) -> bool {
    paths
        .iter()
        .all(|p| (0..=horizon).all(|t| !(z.contains(t) && p[t.min(p.len() - 1)] == z.cell)))
}

fn opened_obstacles(g: &Grid) -> Vec<Cell> {
    g.blocked()
        .iter()
        .filter(|&c| g.neighbours4(c).any(|d| g.is_free(d)))
        .collect()
}

/// 1..=`max` zones: opened obstacles or free cells, static or windowed, respecting the plan.
fn random_zones(
    rng: &mut Rng,
    g: &Grid,
    paths: &[Vec<Cell>],
    horizon: usize,
    max: usize,
) -> Vec<Zone> {
    let opened = opened_obstacles(g);
    let free: Vec<Cell> = g.free().iter().collect();
    let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
    let want = 1 + rng.index(max);
    let mut zones: Vec<Zone> = Vec::new();
    for _ in 0..60 {
        if zones.len() >= want {
            break;
        }
        let cell = if !opened.is_empty() && rng.chance(1, 2) {
            opened[rng.index(opened.len())]
        } else {
            free[rng.index(free.len())]
        };
        let z = if rng.chance(1, 2) {
            Zone::always(cell)
        } else {
            let from = rng.index(t + 2);
            let until = if rng.chance(1, 3) {
                UNBOUNDED
            } else {
                from + rng.index(4)
            };
            Zone { cell, from, until }
        };
        if zones.iter().any(|o| o.cell == cell) || !respects(paths, &z, horizon) {
            continue;
        }
        zones.push(z);
    }
    zones
}

/// Windows that begin at a time `w` while robots stand still on or beside the cell (the
/// plan leaves the cell exactly when the window begins, or a robot parked next to it may
/// not step on it): one zone, or several with the same `w` (jointly forced robots).
fn parked_zones(rng: &mut Rng, g: &Grid, paths: &[Vec<Cell>], horizon: usize) -> Vec<Zone> {
    let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
    let at = |i: usize, u: usize| paths[i][u.min(paths[i].len() - 1)];
    // Candidates (w, cell): a robot stands on `cell` or beside it at w - 1 and w - 2 (parked).
    let mut cands: Vec<(usize, Cell)> = Vec::new();
    for w in 1..=t.max(1) + 1 {
        for i in 0..paths.len() {
            let here = at(i, w - 1);
            let parked = w < 2 || at(i, w - 2) == here;
            if !parked {
                continue;
            }
            cands.push((w, here));
            for d in g.neighbours4(here) {
                cands.push((w, d));
            }
            // Obstacles beside it (opened to the attacker).
            let (x, y) = g.xy(here);
            for (dx, dy) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                if let Some(c) = g.cell(x as i64 + dx, y as i64 + dy) {
                    if !g.is_free(c) {
                        cands.push((w, c));
                    }
                }
            }
        }
    }
    // Preferred: the window begins exactly when a parked robot leaves its cell (it is
    // forced off by the window in every continuation).
    let mut leaving: Vec<(usize, Cell)> = Vec::new();
    for w in 2..=t {
        for i in 0..paths.len() {
            let v = at(i, w - 1);
            if at(i, w - 2) == v && at(i, w) != v {
                leaving.push((w, v));
            }
        }
    }
    if !leaving.is_empty() && rng.chance(2, 3) {
        let mut k = rng.index(leaving.len());
        for _ in 0..leaving.len() {
            let (w, cell) = leaving[k];
            let z = Zone {
                cell,
                from: w,
                until: if rng.chance(1, 2) {
                    UNBOUNDED
                } else {
                    w + rng.index(3)
                },
            };
            if respects(paths, &z, horizon) {
                cands.retain(|&(cw, _)| cw == w);
                cands.insert(0, (w, cell));
                break;
            }
            k = (k + 1) % leaving.len();
        }
    }
    if cands.is_empty() {
        return Vec::new();
    }
    let joint = rng.chance(1, 2);
    let mut zones: Vec<Zone> = Vec::new();
    for attempt in 0..40 {
        let (w, cell) = if attempt == 0 && rng.chance(2, 3) {
            cands[0]
        } else {
            cands[rng.index(cands.len())]
        };
        let until = match rng.index(3) {
            0 => UNBOUNDED,
            _ => w + rng.index(3),
        };
        let z = Zone {
            cell,
            from: w,
            until,
        };
        if respects(paths, &z, horizon) {
            zones.push(z);
            break;
        }
    }
    if joint {
        if let Some(first) = zones.first().copied() {
            let same: Vec<Cell> = cands
                .iter()
                .filter(|(w, c)| *w == first.from && *c != first.cell)
                .map(|&(_, c)| c)
                .collect();
            for _ in 0..1 + rng.index(2) {
                if same.is_empty() {
                    break;
                }
                let z = Zone {
                    cell: same[rng.index(same.len())],
                    ..first
                };
                if !zones.iter().any(|o| o.cell == z.cell) && respects(paths, &z, horizon) {
                    zones.push(z);
                }
            }
        }
    }
    zones
}

/// A valid plan of random walks with many waits and followers (vertex and swap conflicts
/// avoided, following allowed: SEMANTICS §2): `robots` robots, `t` steps, avoiding `avoid`.
pub fn random_walk_plan(
    rng: &mut Rng,
    g: &Grid,
    robots: usize,
    t: usize,
    wait_pct: u64,
) -> Option<Vec<Vec<Cell>>> {
    let mut free: Vec<Cell> = g.free().iter().collect();
    if free.len() < robots + 1 {
        return None;
    }
    rng.shuffle(&mut free);
    let mut paths: Vec<Vec<Cell>> = free[..robots].iter().map(|&c| vec![c]).collect();
    for _ in 0..t {
        let prev: Vec<Cell> = paths
            .iter()
            .map(|p| *p.last().expect("non-empty"))
            .collect();
        let mut cur: Vec<Cell> = Vec::with_capacity(robots);
        for i in 0..robots {
            let opts: Vec<Cell> = g
                .moves(prev[i])
                .filter(|&d| !cur.contains(&d))
                // Robots not yet moved keep their cell unless they follow: only enter a
                // cell of a later robot if it is going to move (unknown yet), so avoid it.
                .filter(|&d| d == prev[i] || !prev[i + 1..].contains(&d))
                .filter(|&d| !(0..i).any(|j| cur[j] == prev[i] && prev[j] == d))
                .collect();
            let wait_ok = !cur.contains(&prev[i]);
            let d = if (wait_ok && rng.below(100) < wait_pct) || opts.is_empty() {
                prev[i]
            } else {
                opts[rng.index(opts.len())]
            };
            if cur.contains(&d) {
                return None;
            }
            cur.push(d);
        }
        for (p, d) in paths.iter_mut().zip(cur) {
            p.push(d);
        }
    }
    // Trim trailing waits of each path (the plan waits on its last cell anyway).
    for p in &mut paths {
        while p.len() > 1 && p[p.len() - 1] == p[p.len() - 2] {
            p.pop();
        }
    }
    Some(paths)
}

fn planned(
    w: u32,
    h: u32,
    obstacles: usize,
    robots: usize,
    seed: u64,
) -> Result<(Grid, Vec<Vec<Cell>>), FamilyError> {
    let (inst, plan) = planner::generate::random_instance_with_plan(w, h, obstacles, robots, seed)
        .map_err(FamilyError::Generation)?;
    Ok((inst.grid, plan.paths))
}

/// Where the 8x8 benchmark lives: `$HOLA_BENCH_8X8`, else `../shared/benchmark-8x8` from the
/// current folder or from the workspace root.
pub fn bench8x8_dir() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HOLA_BENCH_8X8") {
        let p = PathBuf::from(p);
        return p.is_dir().then_some(p);
    }
    let here = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/benchmark-8x8");
    [
        "../shared/benchmark-8x8",
        "../../shared/benchmark-8x8",
        here,
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.is_dir())
}

/// The 8x8 benchmark instance `ex{k}` with `n` robots, planned by the planner.
fn bench(n: usize, k: usize, seed: u64) -> Result<(Grid, Vec<Vec<Cell>>), FamilyError> {
    let dir = bench8x8_dir().ok_or(FamilyError::BenchAbsent)?;
    let path = dir.join(format!("map_8by8_obst12_agents{n}_ex{k}.yaml"));
    let inst = formats::lmrp::load_instance(&path)?;
    let cfg = PlannerConfig {
        seed,
        max_restarts: 20,
        max_time: None,
    };
    let plan = plan_instance(&inst, &cfg).map_err(FamilyError::Planning)?;
    Ok((inst.grid, plan.paths))
}

/// A corridor map: a snake of free cells with dead-end stubs; robots queue in it and move
/// along it following each other cell by cell, some turning into dead ends.
fn corridor(rng: &mut Rng) -> Option<(Grid, Vec<Vec<Cell>>)> {
    let w = 4 + rng.index(4) as u32;
    let h = 3 + rng.index(3) as u32;
    let mut g = Grid::new(w, h);
    // Block every other row except one opening per row, alternating sides: a snake.
    for y in (1..h).step_by(2) {
        let gap = if (y / 2) % 2 == 0 { w - 1 } else { 0 };
        for x in 0..w {
            if x != gap {
                let c = g.cell(x as i64, y as i64).expect("inside");
                g.set_blocked(c, true);
            }
        }
    }
    // Dead-end stubs: reopen a few blocked cells next to a corridor row.
    for _ in 0..rng.index(3) {
        let x = rng.index(w as usize) as i64;
        let y = (1 + 2 * rng.index(((h - 1) / 2).max(1) as usize)) as i64;
        if let Some(c) = g.cell(x, y) {
            g.set_blocked(c, false);
        }
    }
    if !free_connected(&g) {
        return None;
    }
    // The snake order of the corridor cells.
    let mut order: Vec<Cell> = Vec::new();
    for y in (0..h).step_by(2) {
        let row: Vec<Cell> = (0..w)
            .map(|x| g.cell(x as i64, y as i64).expect("inside"))
            .collect();
        if (y / 2) % 2 == 0 {
            order.extend(row);
        } else {
            order.extend(row.into_iter().rev());
        }
        if y + 1 < h {
            let gap = if (y / 2) % 2 == 0 { w - 1 } else { 0 };
            order.push(g.cell(gap as i64, y as i64 + 1).expect("inside"));
        }
    }
    let robots = (2 + rng.index(4)).min(order.len() / 2);
    let steps = 2 + rng.index(4);
    if order.len() < robots + steps + 1 {
        return None;
    }
    // Robot i starts at order[robots - 1 - i] and moves forward `steps` cells: a queue in
    // which each robot enters the cell its predecessor leaves (following).
    let paths: Vec<Vec<Cell>> = (0..robots)
        .map(|i| {
            let start = robots - 1 - i;
            let moves = if rng.chance(1, 3) { steps - 1 } else { steps };
            (0..=moves).map(|k| order[start + k]).collect()
        })
        .collect();
    // Robots that stop early are followed by robots that stop no later (no collisions).
    let mut fixed = paths;
    for i in 1..fixed.len() {
        let lead_end = fixed[i - 1].len();
        if fixed[i].len() > lead_end {
            fixed[i].truncate(lead_end);
        }
    }
    Some((g, fixed))
}

/// A push: robot `q` enters at `u` the cell that robot `p` stands on at `u - 1`, so that `p`
/// must move at `u` (SEMANTICS §2: no vertex conflict), with `u ≥ 2`; `attacker` is another robot within
/// Manhattan distance 2 of `p` at `u - 1` or `u`.
#[derive(Clone, Copy, Debug)]
struct Push {
    q: usize,
    p: usize,
    u: usize,
    attacker: usize,
}

fn pushes(g: &Grid, paths: &[Vec<Cell>]) -> Vec<Push> {
    let at = |i: usize, u: usize| paths[i][u.min(paths[i].len() - 1)];
    let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
    let n = paths.len();
    let mut out = Vec::new();
    // `u ≥ 2`: some decision time `s ≤ u - 2` sees the push announced and `p`'s move not.
    for u in 2..=t {
        for q in 0..n {
            for p in 0..n {
                if p == q || at(q, u) != at(p, u - 1) || at(q, u - 1) == at(q, u) {
                    continue;
                }
                for attacker in (0..n).filter(|&a| a != p && a != q) {
                    let near = |v: usize| g.manhattan(at(attacker, v), at(p, v)) <= 2;
                    if near(u - 1) || near(u) {
                        out.push(Push { q, p, u, attacker });
                    }
                }
            }
        }
    }
    out
}

/// The [`Family::Pushed`] scenario: the shape in which an announced move forces a robot whose
/// own announcement has ended (SEMANTICS §3 with per-robot horizons), next to an attacker.
///
/// Random-walk plans are drawn until one has a [`Push`]; then
/// - the schedule announces `q` through the push (`h_q(s) ≥ u + 1`), `p` and the others
///   minimally (`h(s) = s + 2`, sometimes one more), so that at decision times `s ≤ u - 2`
///   the push is announced and `p`'s move is not;
/// - the forbidden cell is beside the attacker at `u - 1` or `u` (free or an obstacle,
///   always forbidden), as long as the plan respects it;
/// - with probability 1/2, on a 3x3..4x4 grid, windows beginning at `u` close `p`'s other
///   escapes (the free cells beside `p` other than its planned cell, the swap with `q` and
///   the target, where the plan allows), so that `p` is forced into one cell; otherwise the
///   grid is 2x2..4x4, mostly 2x2..3x3, and has no window.
///
/// Everything is drawn from `rng`; nothing is hand-placed beyond this shape.
fn pushed(seed: u64, rng: &mut Rng) -> Result<Case, FamilyError> {
    for _ in 0..40 {
        // Small rooms force most (measured: 2x3..3x3 show the most violations of the paper's
        // engine), 4 columns or rows now and then; a window is drawn on larger rooms, where
        // the pushed robot has escapes left for the window to close.
        let windowed = rng.chance(1, 2);
        let (w, h) = if windowed {
            (3 + rng.index(2) as u32, 3 + rng.index(2) as u32)
        } else {
            (
                2 + rng.index(2) as u32 + u32::from(rng.chance(1, 4)),
                2 + rng.index(2) as u32 + u32::from(rng.chance(1, 4)),
            )
        };
        let obstacles = rng.index(3).min((w * h) as usize / 4);
        let Ok(g) = random_grid(w, h, obstacles, rng) else {
            continue;
        };
        let free = g.free().count();
        if free < 4 {
            continue;
        }
        let robots = (3 + usize::from(rng.chance(1, 4))).min(free - 1);
        let steps = 2 + rng.index(2);
        let Some(paths) = random_walk_plan(rng, &g, robots, steps, 40) else {
            continue;
        };
        let found = pushes(&g, &paths);
        let Some(&push) = rng.choose(&found) else {
            continue;
        };
        let at = |i: usize, u: usize| paths[i][u.min(paths[i].len() - 1)];
        let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
        let horizon = if rng.chance(1, 4) { t + 1 } else { t };
        let rows: Vec<Vec<usize>> = (0..robots)
            .map(|i| {
                (0..horizon)
                    .map(|s| {
                        if i == push.q {
                            (s + 2).max(push.u + 1 + rng.index(2))
                        } else if i == push.p {
                            s + 2
                        } else {
                            s + 2 + usize::from(rng.chance(1, 4))
                        }
                    })
                    .collect()
            })
            .collect();
        let mut beside: Vec<Cell> = [push.u - 1, push.u]
            .into_iter()
            .flat_map(|v| g.neighbours4(at(push.attacker, v)).collect::<Vec<_>>())
            .collect();
        beside.sort_unstable();
        beside.dedup();
        rng.shuffle(&mut beside);
        let Some(target) = beside
            .into_iter()
            .map(Zone::always)
            .find(|z| respects(&paths, z, horizon))
        else {
            continue;
        };
        let mut zones = vec![target];
        if windowed {
            // Close every other escape of `p` at `u` (its free neighbours except the cell it
            // moves to, the cell `q` leaves, which would be a swap, and the target) with a
            // window that begins at the push, so that `p` has one cell left.
            let from = push.u;
            let until = if rng.chance(1, 2) {
                UNBOUNDED
            } else {
                from + rng.index(2)
            };
            let (here, to, swap) = (
                at(push.p, push.u - 1),
                at(push.p, push.u),
                at(push.q, push.u - 1),
            );
            for cell in g.neighbours4(here).filter(|&c| g.is_free(c)) {
                let z = Zone { cell, from, until };
                if cell != to
                    && cell != swap
                    && cell != target.cell
                    && respects(&paths, &z, horizon)
                {
                    zones.push(z);
                }
            }
        }
        let sensor = if rng.chance(7, 8) {
            SensorModel::VonNeumann
        } else {
            pick_sensor(rng)
        };
        let case = Case {
            family: Family::Pushed.name().to_string(),
            seed,
            grid: g,
            paths,
            zones,
            sched: Sched::Custom {
                label: "per-robot".into(),
                horizons: rows,
            },
            horizon,
            sensor,
            detection: Detection::CoObservation,
        };
        case.scenario().map_err(FamilyError::invalid)?;
        return Ok(case);
    }
    Err(FamilyError::NoPush)
}

/// How a random-walk family draws its case: sides `base + index(range)` (width, then
/// height), then the obstacle count from the number of cells, then robots
/// `(base + index(range)).min(free − spare)` for `robots = (base, range, spare)`, then
/// `t = 2 + index(t_range)`, then the wait percent. The draws come in this order (then the
/// grid's and the walks' own), which the families' seeds depend on.
struct WalkDraw {
    sides: [(u32, usize); 2],
    obstacles: fn(&mut Rng, usize) -> usize,
    robots: (usize, usize, usize),
    t_range: usize,
    wait: fn(&mut Rng) -> u64,
}

impl WalkDraw {
    /// A random grid and a random-walk plan on it, drawn as the type docs say.
    fn draw(&self, rng: &mut Rng) -> Result<(Grid, Vec<Vec<Cell>>), FamilyError> {
        let [(bw, rw), (bh, rh)] = self.sides;
        let w = bw + rng.index(rw) as u32;
        let h = bh + rng.index(rh) as u32;
        let obstacles = (self.obstacles)(rng, (w * h) as usize);
        let g = random_grid(w, h, obstacles, rng)?;
        let (base, range, spare) = self.robots;
        let robots = (base + rng.index(range)).min(g.free().count().saturating_sub(spare));
        let t = 2 + rng.index(self.t_range);
        let wait = (self.wait)(rng);
        let paths = random_walk_plan(rng, &g, robots, t, wait).ok_or(FamilyError::WalksBlocked)?;
        Ok((g, paths))
    }
}

/// Draws the case of `family` and `seed` (deterministic).
pub fn generate(family: Family, seed: u64) -> Result<Case, Skip> {
    let skip = |reason: FamilyError| Skip {
        family,
        seed,
        reason,
    };
    let mut rng = Rng::new(seed ^ 0xc0ff_ee00_0000_0000 ^ ((family as u64) << 48));
    let (grid, paths) = match family {
        Family::Pushed => return pushed(seed, &mut rng).map_err(skip),
        Family::Random | Family::Localization | Family::PerRobot => {
            let w = 3 + rng.index(6) as u32;
            let h = 3 + rng.index(6) as u32;
            let n = (w * h) as usize;
            let obstacles = rng.index(n / 6 + 1);
            let robots = (2 + rng.index(4)).min(n - obstacles - 1);
            planned(w, h, obstacles, robots, seed).map_err(skip)?
        }
        Family::Gap6x6 => {
            let obstacles = rng.index(7);
            planned(6, 6, obstacles, 4, seed).map_err(skip)?
        }
        Family::Parked | Family::Forced => WalkDraw {
            sides: [(3, 4), (3, 4)],
            obstacles: |rng, n| rng.index(n / 6 + 1),
            robots: (2, 3, 1),
            t_range: 4,
            wait: |_| 45,
        }
        .draw(&mut rng)
        .map_err(skip)?,
        Family::Scope | Family::Announce => WalkDraw {
            sides: [(3, 2), (3, 2)],
            obstacles: |rng, _| rng.index(3),
            robots: (3, 2, 2),
            t_range: 3,
            wait: |rng| [20, 40, 60][rng.index(3)],
        }
        .draw(&mut rng)
        .map_err(skip)?,
        Family::Squeeze => WalkDraw {
            sides: [(2, 3), (2, 2)],
            obstacles: |rng, _| rng.index(2),
            robots: (2, 2, 1),
            t_range: 2,
            wait: |_| 50,
        }
        .draw(&mut rng)
        .map_err(skip)?,
        Family::Corridor => corridor(&mut rng).ok_or_else(|| skip(FamilyError::NoCorridor))?,
        Family::Bench8x8 => {
            let n = 2 + rng.index(7);
            let k = rng.index(20);
            bench(n, k, seed).map_err(skip)?
        }
        Family::GapBench => {
            let k = rng.index(20);
            bench(4, k, seed).map_err(skip)?
        }
    };
    let t = paths.iter().map(|p| p.len() - 1).max().unwrap_or(0);
    if t == 0 {
        return Err(skip(FamilyError::ZeroMakespan));
    }
    let horizon = match family {
        Family::Gap6x6 | Family::GapBench | Family::Squeeze => t,
        Family::Scope | Family::Announce => t + rng.index(5),
        _ => pick_horizon(&mut rng, t),
    };
    let sched = match family {
        Family::PerRobot | Family::Forced => per_robot_sched(&mut rng, paths.len(), horizon),
        Family::Scope if rng.chance(2, 3) => per_robot_sched(&mut rng, paths.len(), horizon),
        Family::Squeeze => match rng.index(3) {
            0 => Sched::Pk { p: 1, k: 1 },
            1 => Sched::Pk { p: 1, k: 2 },
            _ => per_robot_sched(&mut rng, paths.len(), horizon),
        },
        Family::Announce => Sched::Custom {
            label: "announce?".into(),
            horizons: extend_rows(&vec![Vec::new(); paths.len()], horizon.max(1)),
        },
        Family::Gap6x6 | Family::GapBench => match seed % 5 {
            0 => Sched::Pk { p: 1, k: 1 },
            1 => Sched::Pk { p: 1, k: 3 },
            2 => Sched::Pk { p: 3, k: 3 },
            3 => Sched::Robust,
            _ => per_robot_sched(&mut rng, paths.len(), horizon),
        },
        _ => pick_sched(&mut rng, &paths, horizon),
    };
    let sensor = match family {
        Family::Gap6x6 | Family::GapBench | Family::Bench8x8 => SensorModel::VonNeumann,
        _ => pick_sensor(&mut rng),
    };
    let zones = match family {
        Family::Parked | Family::Forced => parked_zones(&mut rng, &grid, &paths, horizon),
        Family::Squeeze => {
            // A window that forces a parked robot, and a target elsewhere.
            let mut z = parked_zones(&mut rng, &grid, &paths, horizon);
            for t in random_zones(&mut rng, &grid, &paths, horizon, 1) {
                if !z.iter().any(|o| o.cell == t.cell) {
                    z.push(t);
                }
            }
            z
        }
        Family::Scope | Family::Announce if rng.chance(1, 2) => {
            let z = parked_zones(&mut rng, &grid, &paths, horizon);
            if z.is_empty() {
                random_zones(&mut rng, &grid, &paths, horizon, 2)
            } else {
                z
            }
        }
        Family::Corridor | Family::PerRobot if rng.chance(1, 2) => {
            let z = parked_zones(&mut rng, &grid, &paths, horizon);
            if z.is_empty() {
                random_zones(&mut rng, &grid, &paths, horizon, 2)
            } else {
                z
            }
        }
        Family::Gap6x6 | Family::GapBench => {
            // One always-forbidden opened obstacle, as in SEMANTICS §7.
            let opened = opened_obstacles(&grid);
            if opened.is_empty() {
                random_zones(&mut rng, &grid, &paths, horizon, 1)
            } else {
                vec![Zone::always(opened[rng.index(opened.len())])]
            }
        }
        _ => random_zones(&mut rng, &grid, &paths, horizon, 3),
    };
    if zones.is_empty() {
        return Err(skip(FamilyError::NoForbiddenCell));
    }
    let detection = if family == Family::Localization {
        Detection::LocalizationOnly
    } else {
        Detection::CoObservation
    };
    let case = Case {
        family: family.name().to_string(),
        seed,
        grid,
        paths,
        zones,
        sched,
        horizon,
        sensor,
        detection,
    };
    case.scenario().map_err(|e| skip(FamilyError::invalid(e)))?;
    Ok(case)
}

/// The family of the `i`-th case of a mix: its entries in turn (an entry repeated `w` times
/// gets `w` shares, see [`Family::default_mix`]).
pub fn mix_family(mix: &[Family], i: u64) -> Family {
    mix[(i % mix.len() as u64) as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_family_is_deterministic_and_valid() {
        for f in Family::ALL {
            let mut made = 0;
            for seed in 0..30 {
                let a = generate(f, seed);
                let b = generate(f, seed);
                let same = match (&a, &b) {
                    (Ok(x), Ok(y)) => x == y,
                    (Err(x), Err(y)) => x.to_string() == y.to_string(),
                    _ => false,
                };
                assert!(same, "{f} seed {seed} is not deterministic");
                if let Ok(c) = a {
                    assert!(c.valid(), "{f} seed {seed}: {}", c.summary());
                    assert_eq!(c.family, f.name());
                    made += 1;
                }
            }
            let bench = matches!(f, Family::Bench8x8 | Family::GapBench);
            if !bench || bench8x8_dir().is_some() {
                assert!(made >= 10, "{f}: only {made} of 30 seeds gave a case");
            }
        }
    }

    #[test]
    fn per_robot_schedules_are_monotone_and_uneven() {
        let mut rng = Rng::new(3);
        let mut uneven = 0;
        for _ in 0..50 {
            let Sched::Custom { horizons, .. } = per_robot_sched(&mut rng, 3, 6) else {
                panic!("per-robot is custom");
            };
            let s = Schedule {
                label: "x".into(),
                horizons: horizons.clone(),
            };
            assert!(s.check().is_empty(), "{:?}", s.check());
            let max = horizons.iter().map(|r| r[0]).max().unwrap();
            let min = horizons.iter().map(|r| r[0]).min().unwrap();
            uneven += usize::from(max >= min + 3);
        }
        assert!(
            uneven >= 20,
            "only {uneven} schedules with a far-announced robot"
        );
    }

    /// The cases that `family` generates for `seeds` (skipped seeds left out), with their
    /// seeds.
    fn generated(family: Family, seeds: std::ops::Range<u64>) -> impl Iterator<Item = (u64, Case)> {
        seeds.filter_map(move |seed| generate(family, seed).ok().map(|c| (seed, c)))
    }

    #[test]
    fn parked_windows_begin_next_to_a_parked_robot() {
        let mut hits = 0;
        for (seed, c) in generated(Family::Parked, 0..40) {
            let z = c.zones[0];
            let w = z.from;
            assert!(w >= 1);
            let near = (0..c.robots()).any(|i| {
                let here = c.at(i, w - 1);
                here == z.cell || c.grid.manhattan(here, z.cell) == 1
            });
            assert!(near, "seed {seed}: {}", c.summary());
            hits += 1;
        }
        assert!(hits >= 10);
    }

    #[test]
    fn pushed_cases_announce_a_push_that_the_pushed_robot_does_not_know() {
        let mut made = 0;
        for (seed, c) in generated(Family::Pushed, 0..60) {
            made += 1;
            let rows = c.schedule().horizons;
            // Some push (q enters p's cell at u) is announced at s = u - 2 for q (h > u)
            // and not for p (h ≤ u), next to another robot.
            let found = pushes(&c.grid, &c.paths).iter().any(|p| {
                let s = p.u - 2;
                s < rows[0].len() && rows[p.q][s] > p.u && rows[p.p][s] <= p.u
            });
            assert!(found, "seed {seed}: {}", c.summary());
            assert!(c.robots() <= 4 && c.grid.width() <= 4 && c.grid.height() <= 4);
            assert!(c.zones.iter().all(|z| respects(&c.paths, z, c.horizon)));
        }
        assert!(made >= 30, "only {made} of 60 seeds gave a pushed case");
    }

    #[test]
    fn default_mix_gives_every_family_its_weight() {
        let mix = Family::default_mix();
        for (f, w) in Family::DEFAULT_WEIGHTS {
            assert_eq!(mix.iter().filter(|&&g| g == f).count(), w, "{f}");
        }
        assert_eq!(
            mix.len(),
            Family::DEFAULT_WEIGHTS.iter().map(|p| p.1).sum::<usize>()
        );
    }

    #[test]
    fn extend_rows_keeps_semantics_rules() {
        let rows = extend_rows(&[vec![5, 3], vec![]], 6);
        assert_eq!(rows[0], vec![5, 5, 5, 5, 6, 7]);
        assert_eq!(rows[1], vec![2, 3, 4, 5, 6, 7]);
    }
}
