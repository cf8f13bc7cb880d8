//! MAPF instances and plans (SEMANTICS §2).

use crate::cell::Cell;
use crate::grid::Grid;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;

/// A robot of an instance: its name (as in the instance file), start and goal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Agent {
    /// The robot's name, unique within an instance.
    pub name: String,
    /// Start cell (free).
    pub start: Cell,
    /// Goal cell (free).
    pub goal: Cell,
}

impl Agent {
    /// The robot `name` from `start` to `goal`.
    pub fn new(name: impl Into<String>, start: Cell, goal: Cell) -> Agent {
        Agent {
            name: name.into(),
            start,
            goal,
        }
    }
}

/// A MAPF instance: a grid and robots with distinct starts and distinct goals.
///
/// Invariants (checked by the parsers and [`Instance::check`]): names are unique; starts and
/// goals are free cells of the grid; no two robots share a start or a goal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Instance {
    /// The map.
    pub grid: Grid,
    /// The robots, in file order; robot `i` of a [`Plan`] is `agents[i]`.
    pub agents: Vec<Agent>,
}

impl Instance {
    /// The instance of a bare plan: robot `i` is named `robot{i}`, starts on the plan's
    /// first cell `x_0^i` and has its last cell as goal (SEMANTICS §3 assumes no goals; this
    /// is what the plan validator needs). An empty path starts and ends on cell 0.
    pub fn of_plan(grid: &Grid, plan: &Plan) -> Instance {
        Instance::of_paths(grid, &plan.paths, "robot")
    }

    /// The instance of bare paths: robot `i` is named `{prefix}{i}`, starts on the first
    /// cell of `paths[i]` and has its last cell as goal (cell 0 for an empty path).
    pub fn of_paths(grid: &Grid, paths: &[Vec<Cell>], prefix: &str) -> Instance {
        Instance {
            grid: grid.clone(),
            agents: paths
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    Agent::new(
                        format!("{prefix}{i}"),
                        p.first().copied().unwrap_or(Cell(0)),
                        p.last().copied().unwrap_or(Cell(0)),
                    )
                })
                .collect(),
        }
    }

    /// Index of the robot called `name`.
    pub fn agent_index(&self, name: &str) -> Option<usize> {
        self.agents.iter().position(|a| a.name == name)
    }

    /// Checks the invariants; returns one message per broken rule, naming the robot (the
    /// [`fmt::Display`] of each of [`Instance::problems`]).
    pub fn check(&self) -> Vec<String> {
        self.problems()
            .iter()
            .map(|p| p.display(self).to_string())
            .collect()
    }

    /// Checks the invariants in linear time; returns every broken rule, typed, with the
    /// robot's index.
    pub fn problems(&self) -> Vec<InstanceProblem> {
        let mut errs = Vec::new();
        let g = &self.grid;
        let mut names: HashMap<&str, usize> = HashMap::with_capacity(self.agents.len());
        let mut starts: HashMap<Cell, usize> = HashMap::with_capacity(self.agents.len());
        let mut goals: HashMap<Cell, usize> = HashMap::with_capacity(self.agents.len());
        for (robot, a) in self.agents.iter().enumerate() {
            if let Some(&first) = names.get(a.name.as_str()) {
                errs.push(InstanceProblem::DuplicateName { robot, first });
            } else {
                names.insert(a.name.as_str(), robot);
            }
            for (end, c, seen) in [
                (Endpoint::Start, a.start, &mut starts),
                (Endpoint::Goal, a.goal, &mut goals),
            ] {
                if !g.contains(c) {
                    errs.push(InstanceProblem::OutsideGrid { robot, end });
                    continue;
                }
                if !g.is_free(c) {
                    errs.push(InstanceProblem::OnObstacle {
                        robot,
                        end,
                        cell: g.xy(c),
                    });
                }
                if let Some(&other) = seen.get(&c) {
                    errs.push(InstanceProblem::Shared {
                        robot,
                        end,
                        cell: g.xy(c),
                        other,
                    });
                } else {
                    seen.insert(c, robot);
                }
            }
        }
        errs
    }
}

/// A robot's start or goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Endpoint {
    /// The start cell.
    Start,
    /// The goal cell.
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        })
    }
}

/// One broken invariant of an [`Instance`], with the robot's index (`robot`) in
/// [`Instance::agents`]. [`InstanceProblem::display`] names the robots.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InstanceProblem {
    /// A second robot with the name of robot `first`.
    DuplicateName {
        /// The later robot.
        robot: usize,
        /// The first robot of that name.
        first: usize,
    },
    /// A start or goal outside the grid.
    OutsideGrid {
        /// The robot.
        robot: usize,
        /// Which end.
        end: Endpoint,
    },
    /// A start or goal on an obstacle.
    OnObstacle {
        /// The robot.
        robot: usize,
        /// Which end.
        end: Endpoint,
        /// The cell `(x, y)`.
        cell: (u32, u32),
    },
    /// A start (or goal) that is also the start (goal) of the earlier robot `other`.
    Shared {
        /// The later robot.
        robot: usize,
        /// Which end.
        end: Endpoint,
        /// The cell `(x, y)`.
        cell: (u32, u32),
        /// The earlier robot.
        other: usize,
    },
}

impl InstanceProblem {
    /// The robot the problem is about (the later one of a pair).
    pub fn robot(&self) -> usize {
        match *self {
            InstanceProblem::DuplicateName { robot, .. }
            | InstanceProblem::OutsideGrid { robot, .. }
            | InstanceProblem::OnObstacle { robot, .. }
            | InstanceProblem::Shared { robot, .. } => robot,
        }
    }

    /// The message, naming the robots of `instance`: `robot `NAME`: ...`.
    pub fn display<'a>(&'a self, instance: &'a Instance) -> impl fmt::Display + 'a {
        struct D<'a>(&'a InstanceProblem, &'a Instance);
        impl fmt::Display for D<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let name = |i: usize| self.1.agents[i].name.as_str();
                write!(f, "robot `{}`: ", name(self.0.robot()))?;
                match *self.0 {
                    InstanceProblem::DuplicateName { .. } => f.write_str("duplicate robot name"),
                    InstanceProblem::OutsideGrid { end, .. } => {
                        write!(f, "{end} outside the grid")
                    }
                    InstanceProblem::OnObstacle {
                        end, cell: (x, y), ..
                    } => write!(f, "{end} ({x},{y}) is an obstacle"),
                    InstanceProblem::Shared {
                        end,
                        cell: (x, y),
                        other,
                        ..
                    } => write!(
                        f,
                        "{end} ({x},{y}) is also the {end} of robot `{}`",
                        name(other)
                    ),
                }
            }
        }
        D(self, instance)
    }
}

/// A plan: one path per robot, aligned with [`Instance::agents`].
///
/// `paths[i][t]` is `x_t^i`; past the end of its path a robot waits on its last cell
/// (SEMANTICS §2). Every path has at least one cell. Validity is checked by
/// [`crate::validate`], not by construction.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Plan {
    /// The paths.
    pub paths: Vec<Vec<Cell>>,
}

impl Plan {
    /// Number of robots.
    #[inline]
    pub fn num_robots(&self) -> usize {
        self.paths.len()
    }

    /// `x_t^i`, waiting on the last cell after the path ends.
    ///
    /// # Panics
    /// If robot `i` does not exist or has an empty path.
    #[inline]
    pub fn at(&self, i: usize, t: usize) -> Cell {
        let p = &self.paths[i];
        p[t.min(p.len() - 1)]
    }

    /// Makespan `T`: the last time step at which some robot's listed path still has a cell
    /// (`max_i len_i - 1`), 0 for an empty plan.
    pub fn makespan(&self) -> usize {
        self.paths
            .iter()
            .map(|p| p.len().saturating_sub(1))
            .max()
            .unwrap_or(0)
    }

    /// Sum of costs: per robot the time of its last move (trailing waits at the end are free),
    /// summed.
    pub fn sum_of_costs(&self) -> usize {
        self.paths.iter().map(|p| Self::arrival(p)).sum()
    }

    /// The time of the last move of a path (0 for a robot that never moves).
    pub fn arrival(path: &[Cell]) -> usize {
        let mut t = path.len().saturating_sub(1);
        while t > 0 && path[t - 1] == path[t] {
            t -= 1;
        }
        t
    }

    /// The plan padded (with waits) or cut to exactly `len` steps `0..len` per robot.
    pub fn padded(&self, len: usize) -> Plan {
        Plan {
            paths: (0..self.num_robots())
                .map(|i| (0..len).map(|t| self.at(i, t)).collect())
                .collect(),
        }
    }
}

/// One listed step of a plan file: `{x, y, t}` as written (not yet checked).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    /// Column (may be out of range: validation reports it).
    pub x: i64,
    /// Row (may be out of range).
    pub y: i64,
    /// Time step as written (validation checks `t = 0, 1, 2, ...`).
    pub t: i64,
}

/// A robot's path as read from a plan file, before validation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedPath {
    /// The robot's name in the plan file.
    pub name: String,
    /// 1-based line of the file where the path starts, if known.
    pub line: Option<usize>,
    /// The listed steps in file order.
    pub steps: Vec<Step>,
}

/// A plan as read from a file: paths by robot name, unchecked. [`crate::validate`] turns
/// it into a [`Plan`] aligned with an [`Instance`], or reports every violation.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct NamedPlan {
    /// The paths in file order.
    pub paths: Vec<NamedPath>,
}

impl NamedPlan {
    /// The named form of a plan aligned with `instance` (steps `t = 0..len`).
    pub fn from_plan(instance: &Instance, plan: &Plan) -> NamedPlan {
        NamedPlan {
            paths: instance
                .agents
                .iter()
                .zip(&plan.paths)
                .map(|(a, p)| NamedPath {
                    name: a.name.clone(),
                    line: None,
                    steps: p
                        .iter()
                        .enumerate()
                        .map(|(t, &c)| {
                            let (x, y) = instance.grid.xy(c);
                            Step {
                                x: x as i64,
                                y: y as i64,
                                t: t as i64,
                            }
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

/// Which detections the central entity uses (SEMANTICS §4).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Detection {
    /// Collisions and co-observation mismatches (Def. 4 of the paper). The default.
    #[default]
    #[serde(alias = "coobs")]
    CoObservation,
    /// Collisions only (the paper's "no mitigation" baseline).
    #[serde(alias = "localization")]
    LocalizationOnly,
}

impl std::str::FromStr for Detection {
    type Err = String;

    /// `co-observation` (or `coobs`) and `localization-only` (or `localization`), as in
    /// scenario files.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "co-observation" | "coobs" => Ok(Detection::CoObservation),
            "localization-only" | "localization" => Ok(Detection::LocalizationOnly),
            other => Err(format!(
                "`{other}`: expected co-observation (coobs) or localization-only (localization)"
            )),
        }
    }
}

impl Detection {
    /// Every detection mode, for listings (`--help`, value parsers).
    pub const ALL: [Detection; 2] = [Detection::CoObservation, Detection::LocalizationOnly];
}

impl fmt::Display for Detection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Detection::CoObservation => "co-observation",
            Detection::LocalizationOnly => "localization-only",
        })
    }
}

impl Agent {
    /// The robot `name` from `start` to `goal`, given as coordinates on `g` (for tests).
    ///
    /// # Panics
    /// If a coordinate is outside `g`.
    pub fn at(name: &str, g: &Grid, start: (i64, i64), goal: (i64, i64)) -> Agent {
        Agent::new(
            name,
            g.cell(start.0, start.1).unwrap(),
            g.cell(goal.0, goal.1).unwrap(),
        )
    }
}

impl Instance {
    /// Robots `a` and `b` on `g`, each as `[start, goal]` coordinates (for tests).
    ///
    /// # Panics
    /// If a coordinate is outside `g`.
    pub fn pair(g: &Grid, a: [(i64, i64); 2], b: [(i64, i64); 2]) -> Instance {
        Instance {
            agents: vec![Agent::at("a", g, a[0], a[1]), Agent::at("b", g, b[0], b[1])],
            grid: g.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detection_parses_what_it_prints() {
        for d in Detection::ALL {
            assert_eq!(d.to_string().parse::<Detection>(), Ok(d));
        }
        assert_eq!("coobs".parse::<Detection>(), Ok(Detection::CoObservation));
        assert!("sonar".parse::<Detection>().is_err());
    }
}
