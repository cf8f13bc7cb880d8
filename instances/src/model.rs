//! MAPF instances and plans (SEMANTICS §2).

use crate::{Cell, Grid};
use serde::{Deserialize, Serialize};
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
    /// Index of the robot called `name`.
    pub fn agent_index(&self, name: &str) -> Option<usize> {
        self.agents.iter().position(|a| a.name == name)
    }

    /// Checks the invariants; returns one message per broken rule, naming the robot.
    pub fn check(&self) -> Vec<String> {
        let mut errs = Vec::new();
        let g = &self.grid;
        let mut names = std::collections::HashMap::new();
        let mut starts = std::collections::HashMap::new();
        let mut goals = std::collections::HashMap::new();
        for a in &self.agents {
            if names.insert(a.name.as_str(), ()).is_some() {
                errs.push(format!("robot `{}`: duplicate robot name", a.name));
            }
            for (what, c, seen) in [
                ("start", a.start, &mut starts),
                ("goal", a.goal, &mut goals),
            ] {
                if !g.contains(c) {
                    errs.push(format!("robot `{}`: {what} outside the grid", a.name));
                    continue;
                }
                let (x, y) = g.xy(c);
                if !g.is_free(c) {
                    errs.push(format!(
                        "robot `{}`: {what} ({x},{y}) is an obstacle",
                        a.name
                    ));
                }
                if let Some(other) = seen.insert(c, a.name.clone()) {
                    errs.push(format!(
                        "robot `{}`: {what} ({x},{y}) is also the {what} of robot `{other}`",
                        a.name
                    ));
                }
            }
        }
        errs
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

impl fmt::Display for Detection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Detection::CoObservation => "co-observation",
            Detection::LocalizationOnly => "localization-only",
        })
    }
}
