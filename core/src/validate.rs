//! Plan validation (SEMANTICS §2).
//!
//! A plan is **valid** for an instance iff every robot of the instance has exactly one
//! non-empty path, listed with time steps `t = 0, 1, 2, ...`, starting on its start cell,
//! staying on free cells of the grid, moving at most one 4-neighbour step per time step, and
//! no two robots are on the same cell at the same time (vertex conflict) or exchange cells
//! along one edge between `t` and `t + 1` (edge conflict). Following is allowed.
//!
//! Conflicts are checked on the plan **padded with waits up to its makespan `T`**: a robot
//! past the end of its path waits on its last cell (SEMANTICS §2), so a robot parked on its
//! goal conflicts with anyone passing there later.
//!
//! Reaching the goal is *not* a validity rule (continuations ignore goals, SEMANTICS §3);
//! [`goal_mismatches`] reports it as warnings. The forbidden-cell rule (SEMANTICS §1: planned
//! motion never enters `F(t)` at a forbidden time) depends on the scenario and is checked
//! separately by [`check_forbidden`].
//!
//! Every check reports **all** violations, one [`Violation`] each, with one bound that keeps
//! reports linear in the input: more than [`CROWD`] robots on one cell at one time are
//! reported as one vertex conflict per robot (with the first robot there), not per pair.

use crate::cell::Cell;
use crate::error::Error;
use crate::grid::Grid;
use crate::model::Instance;
use crate::model::NamedPlan;
use crate::model::Plan;
use crate::zones::Forbidden;
use std::collections::HashMap;
use std::fmt;

/// Cell coordinates `(x, y)` as written in a file (may lie outside the grid).
pub type Xy = (i64, i64);

/// One broken rule of SEMANTICS §2 (or §1 for [`Violation::ForbiddenCell`]).
///
/// Every variant names the file (`file`: the label of the plan file, with `:line` appended
/// when the violation concerns one robot's path and the line is known), the robot(s), and
/// where applicable the time step and the cell. [`fmt::Display`] writes all of them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Violation {
    /// Two robots on the same cell at the same time step (plan padded with waits).
    VertexConflict {
        /// File label.
        file: String,
        /// The two robots, in instance order.
        robots: [String; 2],
        /// Time step.
        t: usize,
        /// The shared cell.
        cell: Xy,
    },
    /// Two robots exchange cells between `t` and `t + 1`: `robots[0]` moves `from → to`
    /// while `robots[1]` moves `to → from`.
    EdgeConflict {
        /// File label.
        file: String,
        /// The two robots, in instance order.
        robots: [String; 2],
        /// The step goes from `t` to `t + 1`.
        t: usize,
        /// Cell of `robots[0]` at `t` (and of `robots[1]` at `t + 1`).
        from: Xy,
        /// Cell of `robots[0]` at `t + 1` (and of `robots[1]` at `t`).
        to: Xy,
    },
    /// Consecutive steps `t` and `t + 1` are more than one 4-neighbour move apart.
    Jump {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// The move goes from step `t` to step `t + 1`.
        t: usize,
        /// Cell at `t`.
        from: Xy,
        /// Cell at `t + 1`.
        to: Xy,
    },
    /// A step on an obstacle.
    ObstacleCell {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// Time step (index of the listed step).
        t: usize,
        /// The obstacle.
        cell: Xy,
    },
    /// A step outside the grid.
    OutOfBounds {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// Time step (index of the listed step).
        t: usize,
        /// The cell as written.
        cell: Xy,
        /// Grid width.
        width: u32,
        /// Grid height.
        height: u32,
    },
    /// A path for a robot that the instance does not have.
    UnknownRobot {
        /// File label.
        file: String,
        /// The name in the plan (`#i` for an extra path of an aligned [`Plan`]).
        robot: String,
    },
    /// A robot of the instance without a path.
    MissingPath {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
    },
    /// The path's first cell is not the robot's start.
    StartMismatch {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// The start in the instance.
        expected: Xy,
        /// The first cell of the path.
        found: Xy,
    },
    /// A path without steps.
    EmptyPath {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
    },
    /// The listed time steps are not `0, 1, 2, ...` in order (missing, repeated, negative
    /// or unordered `t`). Only the first offending step of a path is reported, since all
    /// later ones would follow from it.
    BadTimeStep {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// 0-based index of the step in the path.
        index: usize,
        /// The `t` expected there (= `index`).
        expected: usize,
        /// The `t` written.
        found: i64,
    },
    /// A robot with more than one path in the plan.
    DuplicateRobot {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
    },
    /// Planned motion on a forbidden cell at a time it is forbidden (SEMANTICS §1). One
    /// violation per maximal run of consecutive time steps on the same cell.
    ForbiddenCell {
        /// File label.
        file: String,
        /// The robot.
        robot: String,
        /// First time step of the run.
        t: usize,
        /// Last time step of the run (inclusive; equals `t` for a single step).
        until: usize,
        /// The forbidden cell.
        cell: Xy,
    },
}

impl Violation {
    /// The file label.
    pub fn file(&self) -> &str {
        match self {
            Violation::VertexConflict { file, .. }
            | Violation::EdgeConflict { file, .. }
            | Violation::Jump { file, .. }
            | Violation::ObstacleCell { file, .. }
            | Violation::OutOfBounds { file, .. }
            | Violation::UnknownRobot { file, .. }
            | Violation::MissingPath { file, .. }
            | Violation::StartMismatch { file, .. }
            | Violation::EmptyPath { file, .. }
            | Violation::BadTimeStep { file, .. }
            | Violation::DuplicateRobot { file, .. }
            | Violation::ForbiddenCell { file, .. } => file,
        }
    }

    /// The robot(s) named by the violation.
    pub fn robots(&self) -> Vec<&str> {
        match self {
            Violation::VertexConflict { robots, .. } | Violation::EdgeConflict { robots, .. } => {
                vec![&robots[0], &robots[1]]
            }
            Violation::Jump { robot, .. }
            | Violation::ObstacleCell { robot, .. }
            | Violation::OutOfBounds { robot, .. }
            | Violation::UnknownRobot { robot, .. }
            | Violation::MissingPath { robot, .. }
            | Violation::StartMismatch { robot, .. }
            | Violation::EmptyPath { robot, .. }
            | Violation::BadTimeStep { robot, .. }
            | Violation::DuplicateRobot { robot, .. }
            | Violation::ForbiddenCell { robot, .. } => vec![robot],
        }
    }

    /// The time step, where the rule concerns one (for moves and swaps: the step's start).
    pub fn time(&self) -> Option<usize> {
        match self {
            Violation::VertexConflict { t, .. }
            | Violation::EdgeConflict { t, .. }
            | Violation::Jump { t, .. }
            | Violation::ObstacleCell { t, .. }
            | Violation::OutOfBounds { t, .. }
            | Violation::ForbiddenCell { t, .. } => Some(*t),
            Violation::BadTimeStep { index, .. } => Some(*index),
            _ => None,
        }
    }

    /// A short name of the rule, e.g. `vertex conflict`.
    pub fn rule(&self) -> &'static str {
        match self {
            Violation::VertexConflict { .. } => "vertex conflict",
            Violation::EdgeConflict { .. } => "edge conflict",
            Violation::Jump { .. } => "jump",
            Violation::ObstacleCell { .. } => "obstacle cell",
            Violation::OutOfBounds { .. } => "out of bounds",
            Violation::UnknownRobot { .. } => "unknown robot",
            Violation::MissingPath { .. } => "missing path",
            Violation::StartMismatch { .. } => "start mismatch",
            Violation::EmptyPath { .. } => "empty path",
            Violation::BadTimeStep { .. } => "bad time step",
            Violation::DuplicateRobot { .. } => "duplicate robot",
            Violation::ForbiddenCell { .. } => "forbidden cell",
        }
    }
}

struct P(Xy);

impl fmt::Display for P {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.0 .0, self.0 .1)
    }
}

impl Violation {
    /// The message without the file label (for callers that name the file themselves, e.g.
    /// a scenario whose plan is inline): the robot(s), the rule, the time and the cell.
    pub fn message(&self) -> String {
        Message(self).to_string()
    }
}

impl fmt::Display for Violation {
    /// `FILE: ` and [`Violation::message`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file(), Message(self))
    }
}

/// A violation's message without its file label.
struct Message<'a>(&'a Violation);

impl fmt::Display for Message<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Violation::VertexConflict { robots, t, cell, .. } => write!(
                f,
                "vertex conflict: robots `{}` and `{}` both on cell {} at t = {t}",
                robots[0],
                robots[1],
                P(*cell)
            ),
            Violation::EdgeConflict {
                robots, t, from, to, ..
            } => write!(
                f,
                "edge conflict: robots `{}` ({} -> {}) and `{}` ({} -> {}) swap cells between t = {t} and t = {}",
                robots[0],
                P(*from),
                P(*to),
                robots[1],
                P(*to),
                P(*from),
                t + 1
            ),
            Violation::Jump {
                robot, t, from, to, ..
            } => write!(
                f,
                "robot `{robot}`: jump from {} at t = {t} to {} at t = {} (more than one 4-neighbour move)",
                P(*from),
                P(*to),
                t + 1
            ),
            Violation::ObstacleCell { robot, t, cell, .. } => write!(
                f,
                "robot `{robot}`: cell {} at t = {t} is an obstacle",
                P(*cell)
            ),
            Violation::OutOfBounds {
                robot,
                t,
                cell,
                width,
                height,
                ..
            } => write!(
                f,
                "robot `{robot}`: cell {} at t = {t} is outside the {width}x{height} grid",
                P(*cell)
            ),
            Violation::UnknownRobot { robot, .. } => {
                write!(f, "robot `{robot}`: not a robot of the instance")
            }
            Violation::MissingPath { robot, .. } => {
                write!(f, "robot `{robot}`: the plan has no path for this robot")
            }
            Violation::StartMismatch {
                robot,
                expected,
                found,
                ..
            } => write!(
                f,
                "robot `{robot}`: path starts at {} at t = 0, but the robot's start is {}",
                P(*found),
                P(*expected)
            ),
            Violation::EmptyPath { robot, .. } => write!(f, "robot `{robot}`: empty path"),
            Violation::BadTimeStep {
                robot,
                index,
                expected,
                found,
                ..
            } => write!(
                f,
                "robot `{robot}`: step #{index} has t = {found}, expected t = {expected} (time steps must be 0, 1, 2, ... in order)"
            ),
            Violation::DuplicateRobot { robot, .. } => {
                write!(f, "robot `{robot}`: more than one path for this robot")
            }
            Violation::ForbiddenCell {
                robot,
                t,
                until,
                cell,
                ..
            } => {
                if t == until {
                    write!(
                        f,
                        "robot `{robot}`: planned motion on forbidden cell {} at t = {t}",
                        P(*cell)
                    )
                } else {
                    write!(
                        f,
                        "robot `{robot}`: planned motion on forbidden cell {} at t = {t}..={until}",
                        P(*cell)
                    )
                }
            }
        }
    }
}

/// The label used by [`validate_plan`], which has no file.
pub const ALIGNED_PLAN_LABEL: &str = "<plan>";

/// [`Error::Invalid`] for `file` with one message per violation (their [`fmt::Display`]).
pub fn validation_error(file: &str, violations: &[Violation]) -> Error {
    Error::invalid(file, violations.iter().map(|v| v.to_string()).collect())
}

fn xy(grid: &Grid, c: Cell) -> Xy {
    let w = grid.width() as i64;
    (c.0 as i64 % w, c.0 as i64 / w)
}

/// The per-path rules on one robot's listed cells (as coordinates): bounds, obstacles,
/// jumps and the start. Returns whether every cell is inside the grid.
fn check_cells(
    grid: &Grid,
    file: &str,
    robot: &str,
    start: Cell,
    cells: &[Xy],
    out: &mut Vec<Violation>,
) -> bool {
    let mut in_bounds = true;
    for (t, &(x, y)) in cells.iter().enumerate() {
        match grid.cell(x, y) {
            None => {
                in_bounds = false;
                out.push(Violation::OutOfBounds {
                    file: file.to_string(),
                    robot: robot.to_string(),
                    t,
                    cell: (x, y),
                    width: grid.width(),
                    height: grid.height(),
                });
            }
            Some(c) if !grid.is_free(c) => out.push(Violation::ObstacleCell {
                file: file.to_string(),
                robot: robot.to_string(),
                t,
                cell: (x, y),
            }),
            Some(_) => {}
        }
    }
    for (t, w) in cells.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        // coordinates come from files: any i64, so no subtraction that can overflow
        let d = a.0.abs_diff(b.0).saturating_add(a.1.abs_diff(b.1));
        if d > 1 {
            out.push(Violation::Jump {
                file: file.to_string(),
                robot: robot.to_string(),
                t,
                from: a,
                to: b,
            });
        }
    }
    if let Some(&first) = cells.first() {
        let s = xy(grid, start);
        if first != s {
            out.push(Violation::StartMismatch {
                file: file.to_string(),
                robot: robot.to_string(),
                expected: s,
                found: first,
            });
        }
    }
    in_bounds
}

/// Above this many robots on one cell at one time, a vertex conflict is reported once per
/// robot (paired with the first robot there) instead of once per pair.
pub const CROWD: usize = 8;

/// Vertex and edge conflicts among the robots with a usable path (`paths[i] = Some`,
/// non-empty, inside the grid), on the paths padded with waits up to the longest one.
fn check_conflicts(
    grid: &Grid,
    file: &str,
    names: &[&str],
    paths: &[Option<&[Cell]>],
    out: &mut Vec<Violation>,
) {
    let robots: Vec<usize> = (0..paths.len()).filter(|&i| paths[i].is_some()).collect();
    let at = |i: usize, t: usize| -> Cell {
        let p = paths[i].expect("usable path");
        p[t.min(p.len() - 1)]
    };
    let makespan = robots
        .iter()
        .map(|&i| paths[i].map_or(0, |p| p.len() - 1))
        .max()
        .unwrap_or(0);
    let name = |i: usize| names[i].to_string();
    // occupancy at t: (cell, robot) sorted; robots of one cell are a contiguous run.
    let occupancy = |t: usize| -> Vec<(Cell, usize)> {
        let mut v: Vec<(Cell, usize)> = robots.iter().map(|&i| (at(i, t), i)).collect();
        v.sort_unstable();
        v
    };
    let mut now = occupancy(0);
    for t in 0..=makespan {
        // vertex conflicts at t: every pair within a run of equal cells
        let mut k = 0;
        while k < now.len() {
            let mut e = k + 1;
            while e < now.len() && now[e].0 == now[k].0 {
                e += 1;
            }
            // Pairs within the run: all of them for a few robots; for a crowd, each robot
            // once with the first of the run (so that the report stays linear in size).
            let all_pairs = e - k <= CROWD;
            for a in k..e {
                let partners = if all_pairs || a == k { a + 1..e } else { e..e };
                for b in partners {
                    out.push(Violation::VertexConflict {
                        file: file.to_string(),
                        robots: [name(now[a].1), name(now[b].1)],
                        t,
                        cell: xy(grid, now[k].0),
                    });
                }
            }
            k = e;
        }
        if t == makespan {
            break;
        }
        // edge conflicts between t and t + 1: i moves a -> b, some j on b at t moves to a
        for &i in &robots {
            let (a, b) = (at(i, t), at(i, t + 1));
            if a == b {
                continue;
            }
            let lo = now.partition_point(|&(c, _)| c < b);
            for &(c, j) in &now[lo..] {
                if c != b {
                    break;
                }
                if j > i && at(j, t + 1) == a {
                    out.push(Violation::EdgeConflict {
                        file: file.to_string(),
                        robots: [name(i), name(j)],
                        t,
                        from: xy(grid, a),
                        to: xy(grid, b),
                    });
                }
            }
        }
        now = occupancy(t + 1);
    }
}

/// Validates a plan read from a file against `instance` (SEMANTICS §2) and aligns it with
/// the instance's robots; `file` labels the plan file in the messages.
///
/// Reports every violation: unknown and duplicate robots, missing and empty paths, time
/// steps that are not `0, 1, 2, ...` (first offending step per robot), cells outside the
/// grid or on obstacles, jumps, wrong starts, and vertex and edge conflicts on the plan
/// padded up to its makespan. Conflicts are checked among the robots whose paths are
/// otherwise well-formed (known, first of their name, non-empty, in order, inside the grid).
/// Goals are not checked (see [`goal_mismatches`]).
pub fn validate(instance: &Instance, plan: &NamedPlan, file: &str) -> Result<Plan, Vec<Violation>> {
    let grid = &instance.grid;
    let mut out = Vec::new();
    let n = instance.agents.len();
    let mut aligned: Vec<Option<Vec<Cell>>> = vec![None; n];
    let mut seen = vec![false; n];
    let mut broken = vec![false; n];
    let index: HashMap<&str, usize> = instance
        .agents
        .iter()
        .enumerate()
        .rev()
        .map(|(i, a)| (a.name.as_str(), i))
        .collect();
    for path in &plan.paths {
        let label = match path.line {
            Some(l) => format!("{file}:{l}"),
            None => file.to_string(),
        };
        let Some(&i) = index.get(path.name.as_str()) else {
            out.push(Violation::UnknownRobot {
                file: label,
                robot: path.name.clone(),
            });
            continue;
        };
        if seen[i] {
            out.push(Violation::DuplicateRobot {
                file: label,
                robot: path.name.clone(),
            });
            continue;
        }
        seen[i] = true;
        if path.steps.is_empty() {
            broken[i] = true;
            out.push(Violation::EmptyPath {
                file: label,
                robot: path.name.clone(),
            });
            continue;
        }
        if let Some((index, s)) = path
            .steps
            .iter()
            .enumerate()
            .find(|&(k, s)| s.t != k as i64)
        {
            broken[i] = true;
            out.push(Violation::BadTimeStep {
                file: label.clone(),
                robot: path.name.clone(),
                index,
                expected: index,
                found: s.t,
            });
        }
        let cells: Vec<Xy> = path.steps.iter().map(|s| (s.x, s.y)).collect();
        let agent = &instance.agents[i];
        if !check_cells(grid, &label, &agent.name, agent.start, &cells, &mut out) {
            broken[i] = true;
        }
        if !broken[i] {
            aligned[i] = Some(
                cells
                    .iter()
                    .map(|&(x, y)| grid.cell(x, y).expect("checked in bounds"))
                    .collect(),
            );
        }
    }
    for (i, a) in instance.agents.iter().enumerate() {
        if !seen[i] {
            out.push(Violation::MissingPath {
                file: file.to_string(),
                robot: a.name.clone(),
            });
        }
    }
    let names: Vec<&str> = instance.agents.iter().map(|a| a.name.as_str()).collect();
    let refs: Vec<Option<&[Cell]>> = aligned.iter().map(|p| p.as_deref()).collect();
    check_conflicts(grid, file, &names, &refs, &mut out);
    if out.is_empty() {
        Ok(Plan {
            paths: aligned.into_iter().map(|p| p.expect("valid")).collect(),
        })
    } else {
        Err(out)
    }
}

/// Validates a plan already aligned with `instance` (robot `i` = `instance.agents[i]`),
/// SEMANTICS §2; every violation is reported with the file label [`ALIGNED_PLAN_LABEL`].
/// Empty result = valid.
///
/// Rules: one non-empty path per robot (extra paths are [`Violation::UnknownRobot`]
/// `#i`), every cell inside the grid and free, at most one 4-neighbour move per step, the
/// first cell is the start, no vertex or edge conflict on the plan padded to its makespan.
pub fn validate_plan(instance: &Instance, plan: &Plan) -> Vec<Violation> {
    validate_plan_in(instance, plan, ALIGNED_PLAN_LABEL)
}

/// [`validate_plan`] with the violations labelled `file` (e.g. a plain-text plan file that
/// was read straight into an aligned [`Plan`]).
pub fn validate_plan_in(instance: &Instance, plan: &Plan, file: &str) -> Vec<Violation> {
    let grid = &instance.grid;
    let n = instance.agents.len();
    let mut out = Vec::new();
    let mut usable: Vec<Option<&[Cell]>> = vec![None; n];
    for (i, path) in plan.paths.iter().enumerate() {
        let Some(agent) = instance.agents.get(i) else {
            out.push(Violation::UnknownRobot {
                file: file.to_string(),
                robot: format!("#{i}"),
            });
            continue;
        };
        if path.is_empty() {
            out.push(Violation::EmptyPath {
                file: file.to_string(),
                robot: agent.name.clone(),
            });
            continue;
        }
        let cells: Vec<Xy> = path.iter().map(|&c| xy(grid, c)).collect();
        if check_cells(grid, file, &agent.name, agent.start, &cells, &mut out) {
            usable[i] = Some(path);
        }
    }
    for a in instance.agents.iter().skip(plan.paths.len()) {
        out.push(Violation::MissingPath {
            file: file.to_string(),
            robot: a.name.clone(),
        });
    }
    let names: Vec<&str> = instance.agents.iter().map(|a| a.name.as_str()).collect();
    check_conflicts(grid, file, &names, &usable, &mut out);
    out
}

/// Warnings, not violations (SEMANTICS §3: continuations ignore goals): one message per
/// robot whose path does not end on its goal, naming the robot and both cells.
pub fn goal_mismatches(instance: &Instance, plan: &Plan) -> Vec<String> {
    let g = &instance.grid;
    instance
        .agents
        .iter()
        .zip(&plan.paths)
        .filter_map(|(a, p)| {
            let last = *p.last()?;
            (last != a.goal).then(|| {
                format!(
                    "robot `{}`: path ends on {} at t = {}, but the goal is {}",
                    a.name,
                    P(xy(g, last)),
                    p.len() - 1,
                    P(xy(g, a.goal))
                )
            })
        })
        .collect()
}

/// The forbidden-cell rule of SEMANTICS §1: the plan (padded with waits) never stands on a
/// cell of `F(t)` at a time `t ∈ 0..=horizon` when it is forbidden. One
/// [`Violation::ForbiddenCell`] per robot and maximal run of consecutive forbidden steps on
/// one cell, labelled [`ALIGNED_PLAN_LABEL`]. Robots with empty paths are skipped (that is
/// [`validate_plan`]'s business).
pub fn check_forbidden(
    instance: &Instance,
    plan: &Plan,
    forbidden: &Forbidden,
    horizon: usize,
) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, path) in plan.paths.iter().enumerate() {
        if path.is_empty() {
            continue;
        }
        let robot = instance
            .agents
            .get(i)
            .map_or_else(|| format!("#{i}"), |a| a.name.clone());
        let mut run: Option<(usize, usize, Cell)> = None;
        for t in 0..=horizon {
            let c = plan.at(i, t);
            let hit = forbidden.contains(c, t);
            run = match run {
                Some((s, _, rc)) if hit && rc == c => Some((s, t, c)),
                prev => {
                    if let Some((s, e, rc)) = prev {
                        out.push(forbidden_violation(instance, &robot, s, e, rc));
                    }
                    hit.then_some((t, t, c))
                }
            };
        }
        if let Some((s, e, rc)) = run {
            out.push(forbidden_violation(instance, &robot, s, e, rc));
        }
    }
    out
}

fn forbidden_violation(
    instance: &Instance,
    robot: &str,
    t: usize,
    until: usize,
    c: Cell,
) -> Violation {
    Violation::ForbiddenCell {
        file: ALIGNED_PLAN_LABEL.to_string(),
        robot: robot.to_string(),
        t,
        until,
        cell: xy(&instance.grid, c),
    }
}

/// Vertex-conflict pairs only, as `(t, i, j)` with `i < j`, on the padded plan: a compact
/// helper for engines that build candidate plans (cheaper than the full validation).
pub fn vertex_conflicts(plan: &Plan) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    let mut seen: HashMap<Cell, Vec<usize>> = HashMap::new();
    for t in 0..=plan.makespan() {
        seen.clear();
        for i in 0..plan.num_robots() {
            if plan.paths[i].is_empty() {
                continue;
            }
            let others = seen.entry(plan.at(i, t)).or_default();
            for &j in others.iter() {
                out.push((t, j, i));
            }
            others.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Agent;
    use crate::model::{NamedPath, Step};
    use crate::zones::ForbiddenZone;
    use proptest::prelude::*;

    type U2 = (u32, u32);

    fn inst(w: u32, h: u32, obstacles: &[(u32, u32)], robots: &[(U2, U2)]) -> Instance {
        let grid = Grid::with_obstacles(w, h, obstacles);
        let agents = robots
            .iter()
            .enumerate()
            .map(|(k, &(s, g))| Agent {
                name: format!("r{k}"),
                start: grid.cell(s.0 as i64, s.1 as i64).unwrap(),
                goal: grid.cell(g.0 as i64, g.1 as i64).unwrap(),
            })
            .collect();
        Instance { grid, agents }
    }

    fn path(name: &str, cells: &[(i64, i64)]) -> NamedPath {
        NamedPath {
            name: name.into(),
            line: None,
            steps: cells
                .iter()
                .enumerate()
                .map(|(t, &(x, y))| Step { x, y, t: t as i64 })
                .collect(),
        }
    }

    fn named(paths: Vec<NamedPath>) -> NamedPlan {
        NamedPlan { paths }
    }

    fn only(v: Vec<Violation>) -> Violation {
        assert_eq!(v.len(), 1, "{v:#?}");
        v.into_iter().next().unwrap()
    }

    /// The violations of the plan `paths` for `i` (file label `p`); panics if it is valid.
    fn violations(i: &Instance, paths: Vec<NamedPath>) -> Vec<Violation> {
        validate(i, &named(paths), "p").unwrap_err()
    }

    /// Asserts that `violations` is exactly one violation and that it matches `pattern`.
    macro_rules! assert_only {
        ($violations:expr, $pattern:pat $(if $guard:expr)?) => {{
            let v = only($violations);
            assert!(matches!(v, $pattern $(if $guard)?), "{v}");
            v
        }};
    }

    #[test]
    fn valid_plan_is_aligned_in_instance_order() {
        let i = inst(3, 1, &[], &[((0, 0), (1, 0)), ((2, 0), (2, 0))]);
        // paths listed in reverse order; r0 follows nobody, arrives at 1 while r1 waits
        let p = named(vec![path("r1", &[(2, 0)]), path("r0", &[(0, 0), (1, 0)])]);
        let plan = validate(&i, &p, "p.yaml").unwrap();
        assert_eq!(plan.paths, vec![vec![Cell(0), Cell(1)], vec![Cell(2)]]);
        assert!(validate_plan(&i, &plan).is_empty());
    }

    #[test]
    fn following_is_allowed() {
        let i = inst(4, 1, &[], &[((0, 0), (2, 0)), ((1, 0), (3, 0))]);
        let p = named(vec![
            path("r0", &[(0, 0), (1, 0), (2, 0)]),
            path("r1", &[(1, 0), (2, 0), (3, 0)]),
        ]);
        assert!(validate(&i, &p, "p").is_ok());
    }

    #[test]
    fn vertex_conflict() {
        let i = inst(3, 1, &[], &[((0, 0), (1, 0)), ((2, 0), (1, 0))]);
        let p = named(vec![
            path("r0", &[(0, 0), (1, 0)]),
            path("r1", &[(2, 0), (1, 0)]),
        ]);
        let v = only(validate(&i, &p, "p.yaml").unwrap_err());
        assert_eq!(
            v,
            Violation::VertexConflict {
                file: "p.yaml".into(),
                robots: ["r0".into(), "r1".into()],
                t: 1,
                cell: (1, 0)
            }
        );
        let s = v.to_string();
        assert!(s.contains("p.yaml") && s.contains("r0") && s.contains("r1"));
        assert!(s.contains("t = 1") && s.contains("(1,0)"), "{s}");
    }

    #[test]
    fn parked_robot_conflicts_with_later_passer() {
        // r0 parks on (1,0) at t = 1 (path ends); r1 passes (1,0) at t = 3
        let i = inst(3, 2, &[], &[((0, 0), (1, 0)), ((1, 1), (1, 0))]);
        let p = vec![
            path("r0", &[(0, 0), (1, 0)]),
            path("r1", &[(1, 1), (2, 1), (2, 0), (1, 0), (0, 0)]),
        ];
        assert_only!(
            violations(&i, p),
            Violation::VertexConflict {
                t: 3,
                cell: (1, 0),
                ..
            }
        );
    }

    #[test]
    fn edge_conflict() {
        let i = inst(2, 1, &[], &[((0, 0), (1, 0)), ((1, 0), (0, 0))]);
        let p = named(vec![
            path("r0", &[(0, 0), (1, 0)]),
            path("r1", &[(1, 0), (0, 0)]),
        ]);
        let v = only(validate(&i, &p, "p").unwrap_err());
        assert_eq!(
            v,
            Violation::EdgeConflict {
                file: "p".into(),
                robots: ["r0".into(), "r1".into()],
                t: 0,
                from: (0, 0),
                to: (1, 0)
            }
        );
        assert!(v.to_string().contains("between t = 0 and t = 1"), "{v}");
    }

    #[test]
    fn jump() {
        let i = inst(3, 3, &[], &[((0, 0), (1, 1))]);
        assert_only!(
            violations(&i, vec![path("r0", &[(0, 0), (1, 1)])]),
            Violation::Jump {
                t: 0,
                from: (0, 0),
                to: (1, 1),
                ..
            }
        );
    }

    #[test]
    fn obstacle_cell() {
        let i = inst(3, 1, &[(1, 0)], &[((0, 0), (0, 0))]);
        assert_only!(
            violations(&i, vec![path("r0", &[(0, 0), (1, 0)])]),
            Violation::ObstacleCell {
                t: 1,
                cell: (1, 0),
                ..
            }
        );
    }

    #[test]
    fn out_of_bounds_cell() {
        let i = inst(2, 1, &[], &[((1, 0), (1, 0))]);
        let p = named(vec![path("r0", &[(1, 0), (2, 0), (2, -1)])]);
        let v = validate(&i, &p, "p").unwrap_err();
        assert_eq!(v.len(), 2, "{v:#?}");
        assert!(matches!(
            v[0],
            Violation::OutOfBounds {
                t: 1,
                cell: (2, 0),
                ..
            }
        ));
        assert!(matches!(
            v[1],
            Violation::OutOfBounds {
                t: 2,
                cell: (2, -1),
                ..
            }
        ));
        assert!(v[1].to_string().contains("outside the 2x1 grid"));
    }

    #[test]
    fn unknown_robot() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0))]);
        let p = vec![path("r0", &[(0, 0)]), path("ghost", &[(1, 0)])];
        let v = assert_only!(violations(&i, p), Violation::UnknownRobot { .. });
        assert_eq!(v.robots(), vec!["ghost"]);
    }

    #[test]
    fn missing_path() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0)), ((1, 0), (1, 0))]);
        assert_only!(
            violations(&i, vec![path("r0", &[(0, 0)])]),
            Violation::MissingPath { ref robot, .. } if robot == "r1"
        );
    }

    #[test]
    fn start_mismatch() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0))]);
        assert_only!(
            violations(&i, vec![path("r0", &[(1, 0)])]),
            Violation::StartMismatch {
                expected: (0, 0),
                found: (1, 0),
                ..
            }
        );
    }

    #[test]
    fn empty_path() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0))]);
        assert_only!(
            violations(&i, vec![path("r0", &[])]),
            Violation::EmptyPath { .. }
        );
        let aligned = Plan {
            paths: vec![vec![]],
        };
        assert_only!(validate_plan(&i, &aligned), Violation::EmptyPath { .. });
    }

    #[test]
    fn bad_time_steps() {
        let i = inst(3, 1, &[], &[((0, 0), (0, 0)), ((2, 0), (2, 0))]);
        let mut a = path("r0", &[(0, 0), (1, 0), (1, 0)]);
        a.steps[2].t = 3; // gap
        let mut b = path("r1", &[(2, 0)]);
        b.steps[0].t = -1; // negative
        let v = validate(&i, &named(vec![a, b]), "p").unwrap_err();
        assert_eq!(v.len(), 2, "{v:#?}");
        assert!(matches!(
            v[0],
            Violation::BadTimeStep {
                index: 2,
                expected: 2,
                found: 3,
                ..
            }
        ));
        assert!(matches!(
            v[1],
            Violation::BadTimeStep {
                index: 0,
                found: -1,
                ..
            }
        ));
        // unordered
        let mut c = path("r0", &[(0, 0), (0, 0)]);
        c.steps.swap(0, 1);
        assert_only!(
            violations(&i, vec![c, path("r1", &[(2, 0)])]),
            Violation::BadTimeStep {
                index: 0,
                found: 1,
                ..
            }
        );
    }

    #[test]
    fn duplicate_robot() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0))]);
        let p = vec![path("r0", &[(0, 0)]), path("r0", &[(0, 0)])];
        assert_only!(violations(&i, p), Violation::DuplicateRobot { .. });
    }

    #[test]
    fn line_numbers_join_the_file_label() {
        let i = inst(2, 1, &[], &[((0, 0), (0, 0))]);
        let mut a = path("r0", &[(1, 0)]);
        a.line = Some(7);
        let v = only(validate(&i, &named(vec![a]), "plan.yaml").unwrap_err());
        assert_eq!(v.file(), "plan.yaml:7");
        assert!(v.to_string().starts_with("plan.yaml:7: robot `r0`"), "{v}");
    }

    #[test]
    fn injected_vertex_and_swap_conflicts_are_both_reported() {
        // 5x1 corridor: r0 and r1 swap between t = 1 and 2; r2 and r3 meet at (4,... use 2 rows
        let i = inst(
            5,
            2,
            &[],
            &[
                ((0, 0), (2, 0)),
                ((3, 0), (1, 0)),
                ((0, 1), (2, 1)),
                ((4, 1), (2, 1)),
            ],
        );
        let p = named(vec![
            path("r0", &[(0, 0), (1, 0), (2, 0)]),
            path("r1", &[(3, 0), (2, 0), (1, 0)]),
            path("r2", &[(0, 1), (1, 1), (2, 1)]),
            path("r3", &[(4, 1), (3, 1), (2, 1)]),
        ]);
        let v = validate(&i, &p, "two.yaml").unwrap_err();
        assert_eq!(v.len(), 2, "{v:#?}");
        assert!(v.contains(&Violation::EdgeConflict {
            file: "two.yaml".into(),
            robots: ["r0".into(), "r1".into()],
            t: 1,
            from: (1, 0),
            to: (2, 0)
        }));
        assert!(v.contains(&Violation::VertexConflict {
            file: "two.yaml".into(),
            robots: ["r2".into(), "r3".into()],
            t: 2,
            cell: (2, 1)
        }));
        let e = validation_error("two.yaml", &v).to_string();
        assert!(
            e.contains("2 problem(s)")
                && e.contains("edge conflict")
                && e.contains("vertex conflict"),
            "{e}"
        );
    }

    #[test]
    fn many_violations_are_all_reported() {
        let i = inst(3, 3, &[(1, 1)], &[((0, 0), (0, 0)), ((2, 2), (2, 2))]);
        let p = named(vec![
            path("r0", &[(1, 0), (1, 1), (5, 5)]),
            path("x", &[(0, 0)]),
        ]);
        let v = validate(&i, &p, "p").unwrap_err();
        let rules: Vec<&str> = v.iter().map(|v| v.rule()).collect();
        for r in [
            "unknown robot",
            "obstacle cell",
            "out of bounds",
            "jump",
            "start mismatch",
            "missing path",
        ] {
            assert!(rules.contains(&r), "{r} missing from {rules:?}");
        }
    }

    #[test]
    fn aligned_plan_rules() {
        let i = inst(3, 1, &[(2, 0)], &[((0, 0), (0, 0))]);
        // obstacle, out of bounds, extra path
        let plan = Plan {
            paths: vec![vec![Cell(0), Cell(1), Cell(2), Cell(3)], vec![Cell(1)]],
        };
        let v = validate_plan(&i, &plan);
        let rules: Vec<&str> = v.iter().map(|v| v.rule()).collect();
        assert_eq!(
            rules,
            // Cell(3) of a 3x1 grid is (0,1): outside, and 3 moves away from (2,0)
            vec!["obstacle cell", "out of bounds", "jump", "unknown robot"],
            "{v:#?}"
        );
        let short = Plan { paths: vec![] };
        assert_only!(validate_plan(&i, &short), Violation::MissingPath { .. });
    }

    #[test]
    fn goal_mismatch_is_a_warning_only() {
        let i = inst(2, 1, &[], &[((0, 0), (1, 0))]);
        let plan = Plan {
            paths: vec![vec![Cell(0)]],
        };
        assert!(validate_plan(&i, &plan).is_empty());
        let w = goal_mismatches(&i, &plan);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("r0") && w[0].contains("(1,0)"), "{}", w[0]);
    }

    #[test]
    fn forbidden_cells_respect_windows_and_padding() {
        let i = inst(3, 1, &[], &[((0, 0), (2, 0))]);
        let plan = Plan {
            paths: vec![vec![Cell(0), Cell(1), Cell(2)]],
        };
        let zone = |x, from, until| ForbiddenZone {
            x,
            y: 0,
            from,
            until,
        };
        let f = Forbidden::new(&i.grid, &[zone(1, Some(2), None)]).unwrap();
        assert!(check_forbidden(&i, &plan, &f, 5).is_empty());
        let f = Forbidden::new(&i.grid, &[zone(1, Some(1), Some(1))]).unwrap();
        assert_only!(
            check_forbidden(&i, &plan, &f, 5),
            Violation::ForbiddenCell {
                t: 1,
                until: 1,
                cell: (1, 0),
                ..
            }
        );
        // parked on the goal from t = 2: one run 3..=5 within the window from 3
        let f = Forbidden::new(&i.grid, &[zone(2, Some(3), None)]).unwrap();
        let v = assert_only!(
            check_forbidden(&i, &plan, &f, 5),
            Violation::ForbiddenCell { t: 3, until: 5, .. }
        );
        assert!(v.to_string().contains("t = 3..=5"));
        assert!(check_forbidden(&i, &plan, &f, 2).is_empty());
    }

    /// Random walks of 1-3 robots on an open 4x4 grid (any start, waits and moves).
    fn walks() -> impl Strategy<Value = (Instance, Plan)> {
        (1usize..=3)
            .prop_flat_map(|n| {
                proptest::collection::vec((0u32..16, proptest::collection::vec(0u8..5, 0..6)), n)
            })
            .prop_map(|robots| {
                let grid = Grid::new(4, 4);
                let mut paths = Vec::new();
                let mut agents = Vec::new();
                for (k, (start, moves)) in robots.into_iter().enumerate() {
                    let mut c = Cell(start);
                    let mut p = vec![c];
                    for m in moves {
                        let (x, y) = grid.xy(c);
                        let (x, y) = (x as i64, y as i64);
                        let next = match m {
                            0 => grid.cell(x - 1, y),
                            1 => grid.cell(x + 1, y),
                            2 => grid.cell(x, y - 1),
                            3 => grid.cell(x, y + 1),
                            _ => Some(c),
                        };
                        c = next.unwrap_or(c);
                        p.push(c);
                    }
                    agents.push(Agent {
                        name: format!("r{k}"),
                        start: p[0],
                        goal: c,
                    });
                    paths.push(p);
                }
                (Instance { grid, agents }, Plan { paths })
            })
    }

    proptest! {
        #[test]
        fn vertex_conflict_iff_some_pair_shares_a_cell((instance, plan) in walks()) {
            let v = validate_plan(&instance, &plan);
            // brute force, independently: pad every path by hand to the longest length
            let len = plan.paths.iter().map(|p| p.len()).max().unwrap();
            let pos = |i: usize, t: usize| {
                let p = &plan.paths[i];
                if t < p.len() { p[t] } else { p[p.len() - 1] }
            };
            let mut expected = Vec::new();
            for t in 0..len {
                for a in 0..plan.paths.len() {
                    for b in a + 1..plan.paths.len() {
                        if pos(a, t) == pos(b, t) {
                            expected.push((t, a, b));
                        }
                    }
                }
            }
            let mut got: Vec<(usize, usize, usize)> = v
                .iter()
                .filter_map(|x| match x {
                    Violation::VertexConflict { robots, t, cell, .. } => {
                        let a = instance.agent_index(&robots[0]).unwrap();
                        let b = instance.agent_index(&robots[1]).unwrap();
                        let c = instance.grid.cell(cell.0, cell.1).unwrap();
                        assert_eq!(pos(a, *t), c);
                        Some((*t, a.min(b), a.max(b)))
                    }
                    _ => None,
                })
                .collect();
            got.sort();
            prop_assert_eq!(&got, &expected);
            prop_assert_eq!(!expected.is_empty(), v.iter().any(|x| x.rule() == "vertex conflict"));
            // the compact helper agrees
            let mut compact = vertex_conflicts(&plan);
            compact.sort();
            prop_assert_eq!(compact, expected);
            // walks never jump, leave the grid or mismatch their start
            let only_conflicts = v
                .iter()
                .all(|x| matches!(x, Violation::VertexConflict { .. } | Violation::EdgeConflict { .. }));
            prop_assert!(only_conflicts);
        }

        #[test]
        fn edge_conflict_iff_some_pair_swaps((instance, plan) in walks()) {
            let v = validate_plan(&instance, &plan);
            let len = plan.paths.iter().map(|p| p.len()).max().unwrap();
            let pos = |i: usize, t: usize| plan.paths[i][t.min(plan.paths[i].len() - 1)];
            let mut expected = 0;
            for t in 0..len.saturating_sub(1) {
                for a in 0..plan.paths.len() {
                    for b in a + 1..plan.paths.len() {
                        if pos(a, t) != pos(a, t + 1) && pos(a, t) == pos(b, t + 1) && pos(a, t + 1) == pos(b, t) {
                            expected += 1;
                        }
                    }
                }
            }
            prop_assert_eq!(v.iter().filter(|x| x.rule() == "edge conflict").count(), expected);
        }
    }
}
