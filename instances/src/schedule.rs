//! Announcement schedules (SEMANTICS §3).
//!
//! A schedule gives, per robot `i` and decision time `s`, the horizon `h_i(s)`: at time `s`
//! every robot knows `x_u^i` for all `u < h_i(s)`. Requirements, checked by
//! [`Schedule::check`]: `h_i(s) ≥ s + 2` and `h_i(s)` non-decreasing in `s`.
//!
//! A [`Schedule`] is materialized as a table over the decision times `s = 0..n` it was built
//! for (`n` is normally the horizon `H`); engines only query those times.

use hola_core::error::ValueError;
use hola_core::model::Plan;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How a schedule is defined, parsed from `1,5` / `(1,5)`, `k-ahead:K` (or `kahead:K`),
/// `k-grouped:K` (or `kgrouped:K`), `robust` or `custom:FILE`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ScheduleSpec {
    /// `(p,k)`: `h_i(s) = p·⌊s/p⌋ + k + 1` (requires `1 ≤ p ≤ k`). `(1,k)` is k-ahead,
    /// `(k,k)` is k-grouped.
    PK {
        /// Announcement period.
        p: usize,
        /// Lookahead.
        k: usize,
    },
    /// The robust schedule (after Hönig et al. 2019), see [`robust_horizons`].
    Robust,
    /// Read from a custom schedule file (see [`CustomSchedule`]).
    Custom(String),
}

impl fmt::Display for ScheduleSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScheduleSpec::PK { p, k } => write!(f, "({p},{k})"),
            ScheduleSpec::Robust => write!(f, "robust"),
            ScheduleSpec::Custom(path) => write!(f, "custom:{path}"),
        }
    }
}

impl FromStr for ScheduleSpec {
    type Err = ValueError;
    fn from_str(s: &str) -> Result<Self, ValueError> {
        let t = s.trim();
        let num = |v: &str, what: &str| -> Result<usize, ValueError> {
            v.trim().parse::<usize>().map_err(|_| {
                ValueError::new(
                    "schedule",
                    format!("schedule `{s}`: {what} `{v}` is not a non-negative integer"),
                )
            })
        };
        let pk = |p: usize, k: usize| -> Result<ScheduleSpec, ValueError> {
            if p == 0 || k == 0 || p > k {
                Err(ValueError::new(
                    "schedule",
                    format!("schedule `{s}`: (p,k) needs 1 ≤ p ≤ k"),
                ))
            } else if k > hola_core::limits::MAX_HORIZON {
                // h_i(s) = p·⌊s/p⌋ + k + 1 must not wrap; a lookahead beyond every horizon
                // hola accepts announces no more than `full` does.
                Err(ValueError::new(
                    "schedule",
                    format!(
                        "schedule `{s}`: k = {k} is above the largest supported horizon {} \
                         (a larger lookahead announces nothing more)",
                        hola_core::limits::MAX_HORIZON
                    ),
                ))
            } else {
                Ok(ScheduleSpec::PK { p, k })
            }
        };
        if t == "robust" {
            Ok(ScheduleSpec::Robust)
        } else if let Some(path) = t.strip_prefix("custom:") {
            Ok(ScheduleSpec::Custom(path.to_string()))
        } else if let Some(k) = t
            .strip_prefix("k-ahead:")
            .or_else(|| t.strip_prefix("kahead:"))
        {
            pk(1, num(k, "k")?)
        } else if let Some(k) = t
            .strip_prefix("k-grouped:")
            .or_else(|| t.strip_prefix("kgrouped:"))
        {
            let k = num(k, "k")?;
            pk(k, k)
        } else {
            let inner = match (t.strip_prefix('('), t.ends_with(')')) {
                (Some(rest), true) => &rest[..rest.len() - 1],
                (None, false) => t,
                _ => {
                    return Err(ValueError::new(
                        "schedule",
                        format!("schedule `{s}`: unbalanced parentheses (expected (p,k) or p,k)"),
                    ))
                }
            };
            if inner.contains(['(', ')']) {
                return Err(ValueError::new(
                    "schedule",
                    format!("schedule `{s}`: unbalanced parentheses (expected (p,k) or p,k)"),
                ));
            }
            match inner.split_once(',') {
                Some((p, k)) => pk(num(p, "p")?, num(k, "k")?),
                None => Err(ValueError::new("schedule", format!(
                    "unknown schedule `{s}` (expected (p,k), k-ahead:K, k-grouped:K, robust or custom:FILE)"
                ))),
            }
        }
    }
}

hola_core::serde_via_string!(ScheduleSpec);

/// The custom schedule file format (YAML or JSON):
///
/// ```yaml
/// # per robot (by name), the horizon h_i(s) at each decision time s = 0, 1, 2, ...
/// horizons:
///   agent0: [2, 3, 4, 5]
///   agent1: [6, 6, 6, 6]
/// ```
///
/// Every robot of the instance must be listed with one entry per decision time that is
/// used; entries must satisfy `h ≥ s + 2` and be non-decreasing.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomSchedule {
    /// Optional free-form description (e.g. how the schedule was synthesized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Per robot name, `h_i(s)` for `s = 0, 1, ...`. A robot named twice is an error
    /// (never "the last row wins").
    #[serde(deserialize_with = "unique_rows")]
    pub horizons: std::collections::BTreeMap<String, Vec<usize>>,
}

/// Reads the `horizons` mapping, refusing a robot name that appears twice.
fn unique_rows<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<std::collections::BTreeMap<String, Vec<usize>>, D::Error> {
    struct Rows;
    impl<'de> serde::de::Visitor<'de> for Rows {
        type Value = std::collections::BTreeMap<String, Vec<usize>>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a mapping from robot name to a list of horizons")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut m: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = std::collections::BTreeMap::new();
            while let Some(name) = m.next_key::<String>()? {
                let row: Vec<usize> = m.next_value()?;
                if out.insert(name.clone(), row).is_some() {
                    return Err(serde::de::Error::custom(format!(
                        "robot `{name}` appears twice in `horizons`"
                    )));
                }
            }
            Ok(out)
        }
    }
    d.deserialize_map(Rows)
}

/// One broken requirement of SEMANTICS §3 in a [`Schedule`] table, for robot `robot` (an
/// index into the table's rows) at decision time `s`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScheduleViolation {
    /// `h_i(s) < s + 2`: the next step is not announced.
    NextStepUnannounced {
        /// The robot (row).
        robot: usize,
        /// The decision time.
        s: usize,
        /// `h_i(s)`.
        h: usize,
    },
    /// `h_i(s) < h_i(s - 1)`: horizons must be non-decreasing.
    Decreasing {
        /// The robot (row).
        robot: usize,
        /// The decision time (`≥ 1`).
        s: usize,
        /// `h_i(s)`.
        h: usize,
        /// `h_i(s - 1)`.
        before: usize,
    },
}

impl ScheduleViolation {
    /// The robot (row index).
    pub fn robot(&self) -> usize {
        match *self {
            ScheduleViolation::NextStepUnannounced { robot, .. }
            | ScheduleViolation::Decreasing { robot, .. } => robot,
        }
    }

    /// The rule broken, without the robot: `h(1) = 2 < s + 2 = 3 (…)`.
    pub fn rule(&self) -> String {
        match *self {
            ScheduleViolation::NextStepUnannounced { s, h, .. } => format!(
                "h({s}) = {h} < s + 2 = {} (the next step must always be announced)",
                s + 2
            ),
            ScheduleViolation::Decreasing { s, h, before, .. } => format!(
                "h({s}) = {h} < h({}) = {before} (horizons must be non-decreasing)",
                s - 1
            ),
        }
    }

    /// The message with the robot's name: `robot `NAME`: …`.
    pub fn named(&self, name: &str) -> String {
        format!("robot `{name}`: {}", self.rule())
    }
}

impl fmt::Display for ScheduleViolation {
    /// `robot #i: …` (the table has no names; [`ScheduleViolation::named`] has them).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "robot #{}: {}", self.robot(), self.rule())
    }
}

/// A materialized announcement schedule: `h_i(s)` for every robot and `s < num_times`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Schedule {
    /// Human-readable label, e.g. `(1,5)` or `robust`.
    pub label: String,
    /// `horizons[i][s] = h_i(s)`.
    pub horizons: Vec<Vec<usize>>,
}

/// Why a custom schedule table is not a schedule of its instance (SEMANTICS §3).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TableViolation {
    /// A row names a robot that the instance does not have.
    #[error("robot `{name}`: not a robot of the instance")]
    UnknownRobot {
        /// The row's robot name.
        name: String,
    },
    /// A robot of the instance has no row.
    #[error("robot `{name}`: no horizons given")]
    MissingRobot {
        /// The robot.
        name: String,
    },
    /// A row is shorter than the decision times it must cover.
    #[error("robot `{name}`: {given} horizons given, {needed} decision times needed")]
    TooShort {
        /// The robot.
        name: String,
        /// Entries in its row.
        given: usize,
        /// Decision times to cover.
        needed: usize,
    },
    /// A row holds a horizon above the largest supported one (`MAX_HORIZON + 1`).
    #[error("robot `{name}`: h({s}) = {h} is above the largest supported horizon + 1 = {limit}")]
    AboveLimit {
        /// The robot.
        name: String,
        /// The decision time of the entry.
        s: usize,
        /// The entry.
        h: usize,
        /// The largest entry accepted.
        limit: usize,
    },
    /// A row breaks a rule of §3 (`h ≥ s + 2`, non-decreasing); the message names the robot
    /// by name, the decision time and the rule.
    #[error("{0}")]
    Rule(String),
}

impl Schedule {
    /// The `(p,k)` schedule for `robots` robots over decision times `0..num_times`.
    pub fn pk(p: usize, k: usize, robots: usize, num_times: usize) -> Schedule {
        let row: Vec<usize> = (0..num_times).map(|s| p * (s / p) + k + 1).collect();
        Schedule {
            label: format!("({p},{k})"),
            horizons: vec![row; robots],
        }
    }

    /// Everything announced from the start (`h_i(s) = H + 1` for all `s`): then `Y(s) = {x}`.
    pub fn full(robots: usize, num_times: usize, horizon: usize) -> Schedule {
        let row: Vec<usize> = (0..num_times).map(|s| (horizon + 1).max(s + 2)).collect();
        Schedule {
            label: "full".into(),
            horizons: vec![row; robots],
        }
    }

    /// Builds a schedule from its spec. `Custom` specs must be loaded with
    /// [`Schedule::from_custom`] (this returns an error for them).
    pub fn from_spec(
        spec: &ScheduleSpec,
        plan: &Plan,
        num_times: usize,
    ) -> Result<Schedule, ValueError> {
        match spec {
            ScheduleSpec::PK { p, k } => Ok(Schedule::pk(*p, *k, plan.num_robots(), num_times)),
            ScheduleSpec::Robust => Ok(Schedule {
                label: "robust".into(),
                horizons: robust_horizons(plan, num_times),
            }),
            ScheduleSpec::Custom(path) => Err(ValueError::new(
                "schedule",
                format!("custom schedule `{path}` must be loaded from its file"),
            )),
        }
    }

    /// A schedule from a custom table; `names` are the instance's robot names in order.
    /// The errors are every [`TableViolation`] of the table.
    /// Every robot must be present with at least `num_times` entries; extra entries are
    /// kept. Unknown names are errors.
    pub fn from_custom(
        custom: &CustomSchedule,
        names: &[&str],
        num_times: usize,
        label: &str,
    ) -> Result<Schedule, Vec<TableViolation>> {
        let mut errs = Vec::new();
        for n in custom.horizons.keys() {
            if !names.contains(&n.as_str()) {
                errs.push(TableViolation::UnknownRobot { name: n.clone() });
            }
        }
        let mut horizons = Vec::with_capacity(names.len());
        for n in names {
            match custom.horizons.get(*n) {
                None => errs.push(TableViolation::MissingRobot {
                    name: n.to_string(),
                }),
                Some(h) if h.len() < num_times => errs.push(TableViolation::TooShort {
                    name: n.to_string(),
                    given: h.len(),
                    needed: num_times,
                }),
                Some(h) => match h
                    .iter()
                    .position(|&v| v > hola_core::limits::MAX_HORIZON + 1)
                {
                    Some(s) => errs.push(TableViolation::AboveLimit {
                        name: n.to_string(),
                        s,
                        h: h[s],
                        limit: hola_core::limits::MAX_HORIZON + 1,
                    }),
                    None => horizons.push(h.clone()),
                },
            }
        }
        if !errs.is_empty() {
            return Err(errs);
        }
        let s = Schedule {
            label: label.to_string(),
            horizons,
        };
        let bad = s.violations();
        if !bad.is_empty() {
            return Err(bad
                .iter()
                .map(|v| TableViolation::Rule(v.named(names[v.robot()])))
                .collect());
        }
        Ok(s)
    }

    /// The custom-file form of this schedule.
    pub fn to_custom(&self, names: &[&str], description: Option<String>) -> CustomSchedule {
        CustomSchedule {
            description,
            horizons: names
                .iter()
                .zip(&self.horizons)
                .map(|(n, h)| (n.to_string(), h.clone()))
                .collect(),
        }
    }

    /// `h_i(s)`.
    ///
    /// # Panics
    /// If `i` or `s` is outside the table.
    #[inline]
    pub fn horizon(&self, i: usize, s: usize) -> usize {
        self.horizons[i][s]
    }

    /// Number of decision times in the table (the smallest over robots).
    pub fn num_times(&self) -> usize {
        self.horizons.iter().map(Vec::len).min().unwrap_or(0)
    }

    /// Checks SEMANTICS §3's requirements: every violation, in robot and time order.
    pub fn violations(&self) -> Vec<ScheduleViolation> {
        let mut errs = Vec::new();
        for (robot, row) in self.horizons.iter().enumerate() {
            for (s, &h) in row.iter().enumerate() {
                if h < s + 2 {
                    errs.push(ScheduleViolation::NextStepUnannounced { robot, s, h });
                }
                if s > 0 && h < row[s - 1] {
                    errs.push(ScheduleViolation::Decreasing {
                        robot,
                        s,
                        h,
                        before: row[s - 1],
                    });
                }
            }
        }
        errs
    }

    /// [`Schedule::violations`] as messages, naming the robot by index (`robot #i:`), the
    /// decision time and the rule.
    pub fn check(&self) -> Vec<String> {
        self.violations().iter().map(ToString::to_string).collect()
    }

    /// Average lookahead over robots and decision times: mean of `h_i(s) - s - 1` (the number
    /// of future steps known beyond the current one), capped at `cap - s` when `cap` is
    /// given (steps past the plan's end carry no information).
    pub fn average_lookahead(&self, cap: Option<usize>) -> f64 {
        let mut sum = 0usize;
        let mut n = 0usize;
        for row in &self.horizons {
            for (s, &h) in row.iter().enumerate() {
                let mut la = h - s - 1;
                if let Some(c) = cap {
                    la = la.min(c.saturating_sub(s).max(1));
                }
                sum += la;
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            sum as f64 / n as f64
        }
    }
}

/// The robust schedule's horizons for `s = 0..num_times`.
///
/// The exact rule implemented (SEMANTICS §3 asks for it to be documented): robot `i`
/// *recomputes* at `s = 0` and at every `s` where its current horizon `h` no longer
/// reaches more than one step ahead (`h < s + 3`). Recomputing at `s` sets `h_i(s) = u`,
/// the first step `u ≥ s + 2` at which `x_u^i` is a cell that some other robot `j`
/// occupies at some time `w` with `s < w < u` (the step that would enter such a cell is not
/// announced); with no such `u ≤ T` the whole plan is announced (`h = max(T + 1, s + 2)`).
/// Between recomputations `h_i(s)` keeps its value. The result satisfies `h ≥ s + 2` and is
/// non-decreasing (a recomputation happens only when `h ≤ s + 2 ≤ u`).
pub fn robust_horizons(plan: &Plan, num_times: usize) -> Vec<Vec<usize>> {
    let t_max = plan.makespan();
    let n = plan.num_robots();
    (0..n)
        .map(|i| {
            let mut row = Vec::with_capacity(num_times);
            let mut h = 0usize;
            for s in 0..num_times {
                if s == 0 || h < s + 3 {
                    let mut found = None;
                    for u in (s + 2)..=t_max {
                        let c = plan.at(i, u);
                        let hit = (0..n)
                            .filter(|&j| j != i)
                            .any(|j| ((s + 1)..u).any(|w| plan.at(j, w) == c));
                        if hit {
                            found = Some(u);
                            break;
                        }
                    }
                    h = found.unwrap_or((t_max + 1).max(s + 2)).max(h);
                }
                row.push(h);
            }
            row
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hola_core::cell::Cell;

    #[test]
    fn spec_parsing() {
        assert_eq!("(1,5)".parse(), Ok(ScheduleSpec::PK { p: 1, k: 5 }));
        assert_eq!("2,5".parse(), Ok(ScheduleSpec::PK { p: 2, k: 5 }));
        assert_eq!("k-grouped:3".parse(), Ok(ScheduleSpec::PK { p: 3, k: 3 }));
        assert_eq!("k-ahead:4".parse(), Ok(ScheduleSpec::PK { p: 1, k: 4 }));
        assert_eq!("kahead:1".parse(), Ok(ScheduleSpec::PK { p: 1, k: 1 }));
        assert_eq!("kgrouped:5".parse(), Ok(ScheduleSpec::PK { p: 5, k: 5 }));
        assert_eq!("robust".parse(), Ok(ScheduleSpec::Robust));
        assert!("(5,2)".parse::<ScheduleSpec>().is_err());
        assert!("(0,0)".parse::<ScheduleSpec>().is_err());
        assert!("soon".parse::<ScheduleSpec>().is_err());
    }

    #[test]
    fn pk_formula_and_requirements() {
        let s = Schedule::pk(3, 3, 1, 7);
        assert_eq!(s.horizons[0], vec![4, 4, 4, 7, 7, 7, 10]);
        assert!(s.check().is_empty());
        let a = Schedule::pk(1, 1, 1, 4);
        assert_eq!(a.horizons[0], vec![2, 3, 4, 5]);
        let bad = Schedule {
            label: "bad".into(),
            horizons: vec![vec![3, 2]],
        };
        let errs = bad.check();
        assert_eq!(errs.len(), 2, "{errs:?}");
        assert_eq!(
            bad.violations(),
            vec![
                ScheduleViolation::NextStepUnannounced {
                    robot: 0,
                    s: 1,
                    h: 2
                },
                ScheduleViolation::Decreasing {
                    robot: 0,
                    s: 1,
                    h: 2,
                    before: 3
                },
            ]
        );
        assert!(
            errs[0].starts_with("robot #0: h(1) = 2 < s + 2 = 3"),
            "{errs:?}"
        );
        assert!(bad.violations()[1]
            .named("r")
            .starts_with("robot `r`: h(1) = 2 < h(0) = 3"));
    }

    #[test]
    fn robust_stops_before_entering_a_cell_used_by_another_robot() {
        // robot 0 walks 0 -> 1 -> 2 -> 3; robot 1 sits on cell 3 until t = 1 and leaves.
        let plan = Plan {
            paths: vec![
                vec![Cell(0), Cell(1), Cell(2), Cell(3)],
                vec![Cell(3), Cell(3), Cell(7), Cell(7)],
            ],
        };
        let h = robust_horizons(&plan, 3);
        // s = 0: first u ≥ 2 whose cell another robot occupies at 0 < w < u: u = 3 (cell 3 at w = 1).
        assert_eq!(h[0][0], 3);
        // s = 1: h = 3 < s + 3 → recompute: u ≥ 3, cell 3 occupied at w = 2? no (robot 1 is on 7) → whole plan.
        assert_eq!(h[0][1], 4);
        assert!(Schedule {
            label: "r".into(),
            horizons: h
        }
        .check()
        .is_empty());
    }
}
