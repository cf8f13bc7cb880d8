//! libMultiRobotPlanning YAML instances and plans (SEMANTICS §1–§2).
//!
//! An instance file holds `map: {dimensions: [W, H], obstacles: [[x, y], ...]}` and
//! `agents: [{name, start: [x, y], goal: [x, y]}, ...]`; a plan file holds optional
//! `statistics: {cost, makespan, runtime, highLevelExpanded, lowLevelExpanded}` and
//! `schedule: {NAME: [{x, y, t}, ...], ...}`. Coordinates are `[x, y]` with `0 <= x < W`,
//! `0 <= y < H`; a pair may also be written as a tagged sequence (`!!python/tuple [x, y]`).
//! Unknown keys are ignored. See the [module docs](super) for examples.
//!
//! A plan is read *unchecked* into a [`NamedPlan`] (a robot waits on its last listed cell
//! after its list ends, SEMANTICS §2); [`hola_core::validate`] aligns it with an instance.
//!
//! The `*Doc` structs are the serde form, meant to be embedded in other files (scenarios);
//! their field names are the file's keys and stay stable.

use super::{read_text, yaml_error, yaml_name};
use hola_core::cell::Cell;
use hola_core::error::Error;
use hola_core::error::Result;
use hola_core::grid::Grid;
use hola_core::grid::MAX_SIDE;
use hola_core::model::Agent;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::model::{NamedPath, NamedPlan, Step};
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt::Write as _;
use std::path::Path;

/// A coordinate pair `[x, y]` as written in an instance file.
pub type Xy = [u32; 2];

/// The `map` section of an instance file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapDoc {
    /// `[W, H]`; each side must be in `1..=MAX_SIDE` (checked by [`instance_from_doc`]).
    pub dimensions: [u32; 2],
    /// Obstacle cells `[x, y]`, inside the grid (checked by [`instance_from_doc`]).
    #[serde(default)]
    pub obstacles: Vec<Xy>,
}

/// One entry of the `agents` list of an instance file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentDoc {
    /// The robot's name (unique within the instance).
    pub name: String,
    /// Start cell `[x, y]`.
    pub start: Xy,
    /// Goal cell `[x, y]`.
    pub goal: Xy,
}

/// A whole libMultiRobotPlanning instance file (serde form, unchecked).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceDoc {
    /// The map.
    pub map: MapDoc,
    /// The robots, in file order (robot `i` of a plan is `agents[i]`). The key is
    /// required (a file without it is a parse error, not an instance without robots);
    /// `agents: []` is an instance without robots.
    pub agents: Vec<AgentDoc>,
}

/// The `statistics` section of a plan file; every field is optional on reading, and keys
/// other than these are ignored: the section is informative (no check reads it), and
/// libMultiRobotPlanning's planners differ in what they report. Every other section of an
/// instance or plan file rejects unknown keys (a misspelled `obstacle:` is an error, not a
/// map without obstacles).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StatisticsDoc {
    /// Sum of costs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<u64>,
    /// Makespan `T`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub makespan: Option<u64>,
    /// Planner runtime in seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runtime: Option<f64>,
    /// High-level nodes expanded by the planner.
    #[serde(
        default,
        rename = "highLevelExpanded",
        skip_serializing_if = "Option::is_none"
    )]
    pub high_level_expanded: Option<u64>,
    /// Low-level nodes expanded by the planner.
    #[serde(
        default,
        rename = "lowLevelExpanded",
        skip_serializing_if = "Option::is_none"
    )]
    pub low_level_expanded: Option<u64>,
}

/// One listed step `{x, y, t}` of a plan file, as written (unchecked).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepDoc {
    /// Column.
    pub x: i64,
    /// Row.
    pub y: i64,
    /// Time step.
    pub t: i64,
}

/// One robot's entry of the `schedule` mapping: its name and listed steps.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PathDoc {
    /// The robot's name (the mapping key).
    pub name: String,
    /// The listed steps, in file order.
    pub steps: Vec<StepDoc>,
}

/// A whole libMultiRobotPlanning plan file (serde form, unchecked).
///
/// `schedule` is a YAML mapping from robot name to steps; it is kept in file order and a
/// repeated robot name is a parse error.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanDoc {
    /// Planner statistics (optional).
    #[serde(default)]
    pub statistics: StatisticsDoc,
    /// The paths, in file order.
    #[serde(with = "schedule_map")]
    pub schedule: Vec<PathDoc>,
}

/// The message of a repeated robot name in a schedule.
const DUPLICATE: &str = "appears twice in the schedule";

/// Serde of the `schedule` mapping as an ordered list of [`PathDoc`]s.
mod schedule_map {
    use super::*;

    pub fn serialize<S: Serializer>(paths: &[PathDoc], s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(paths.len()))?;
        for p in paths {
            m.serialize_entry(&p.name, &p.steps)?;
        }
        m.end()
    }

    struct Paths;

    impl<'de> Visitor<'de> for Paths {
        type Value = Vec<PathDoc>;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a mapping from robot name to a list of {x, y, t} steps")
        }

        fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
            Ok(Vec::new())
        }

        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out: Vec<PathDoc> = Vec::new();
            let mut names = std::collections::HashSet::new();
            while let Some(name) = map.next_key::<String>()? {
                if !names.insert(name.clone()) {
                    return Err(serde::de::Error::custom(format!(
                        "robot `{name}` {DUPLICATE}"
                    )));
                }
                let steps = map
                    .next_value::<Option<Vec<StepDoc>>>()?
                    .unwrap_or_default();
                out.push(PathDoc { name, steps });
            }
            Ok(out)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<PathDoc>, D::Error> {
        d.deserialize_any(Paths)
    }
}

/// Lines (1-based) of the items of an instance file, found by scanning the text; `None`
/// where the layout is not the usual block style.
#[derive(Debug, Default)]
struct InstanceLines {
    dimensions: Option<usize>,
    obstacles: Vec<Option<usize>>,
    agents: Vec<Option<usize>>,
}

/// Indentation (in bytes) and content of a line, or `None` for blank and comment lines.
fn content(line: &str) -> Option<(usize, &str)> {
    let t = line.trim_start();
    let t = t.trim_end();
    if t.is_empty() || t.starts_with('#') {
        None
    } else {
        Some((line.len() - line.trim_start().len(), t))
    }
}

/// The lines of the section under key `key` (the key line, and the following lines until a
/// line that is not more indented, except `-` items at the key's indentation), as
/// `(line number, indentation, content)`.
fn section<'a>(lines: &[&'a str], key_line: usize) -> Vec<(usize, usize, &'a str)> {
    let mut out = Vec::new();
    let Some((ind, _)) = lines.get(key_line).and_then(|l| content(l)) else {
        return out;
    };
    for (i, l) in lines.iter().enumerate().skip(key_line + 1) {
        let Some((li, c)) = content(l) else { continue };
        if li < ind || (li == ind && !c.starts_with('-')) {
            break;
        }
        out.push((i + 1, li, c));
    }
    out
}

/// Index of the first line whose content starts with `key:` at indentation `indent` (any
/// indentation when `None`), searching from `from`.
fn key_line(lines: &[&str], key: &str, indent: Option<usize>, from: usize) -> Option<usize> {
    lines.iter().enumerate().skip(from).find_map(|(i, l)| {
        let (li, c) = content(l)?;
        let rest = c.strip_prefix(key)?.strip_prefix(':')?;
        let ok =
            (rest.is_empty() || rest.starts_with([' ', '\t'])) && indent.is_none_or(|n| n == li);
        ok.then_some(i)
    })
}

/// Content of an item line with its leading `-` markers removed.
fn strip_dashes(mut c: &str) -> &str {
    while let Some(r) = c.strip_prefix('-') {
        c = r.trim_start();
    }
    c
}

impl InstanceLines {
    fn scan(text: &str, num_obstacles: usize, num_agents: usize) -> InstanceLines {
        let lines: Vec<&str> = text.lines().collect();
        let mut out = InstanceLines {
            obstacles: vec![None; num_obstacles],
            agents: vec![None; num_agents],
            ..Default::default()
        };
        if let Some(m) = key_line(&lines, "map", Some(0), 0) {
            let map = section(&lines, m);
            let first = map.first().map(|x| x.0.saturating_sub(1)).unwrap_or(m);
            out.dimensions = key_line(&lines, "dimensions", None, first)
                .filter(|&i| map.iter().any(|x| x.0 == i + 1))
                .map(|i| i + 1);
            if let Some(o) = key_line(&lines, "obstacles", None, first)
                .filter(|&i| map.iter().any(|x| x.0 == i + 1))
            {
                let items: Vec<usize> = section(&lines, o)
                    .iter()
                    .filter(|x| x.2.starts_with('-'))
                    .map(|x| x.0)
                    .collect();
                if items.len() == num_obstacles {
                    out.obstacles = items.into_iter().map(Some).collect();
                } else if items.is_empty() {
                    // Flow style: everything on the key's line.
                    out.obstacles = vec![Some(o + 1); num_obstacles];
                }
            }
        }
        if let Some(a) = key_line(&lines, "agents", Some(0), 0) {
            let names: Vec<usize> = section(&lines, a)
                .iter()
                .filter(|x| {
                    strip_dashes(x.2)
                        .trim_start_matches(['{', ' '])
                        .strip_prefix("name")
                        .is_some_and(|r| r.trim_start().starts_with(':'))
                })
                .map(|x| x.0)
                .collect();
            if names.len() == num_agents {
                out.agents = names.into_iter().map(Some).collect();
            }
        }
        out
    }
}

/// `"line L: "` or nothing.
fn at(line: Option<usize>) -> String {
    line.map(|l| format!("line {l}: ")).unwrap_or_default()
}

/// Builds and checks an [`Instance`] from its serde form (SEMANTICS §1–§2).
///
/// Rules: both sides in `1..=MAX_SIDE`; obstacles inside the grid; starts and goals inside
/// the grid and free; names unique; no two robots share a start or a goal
/// ([`Instance::check`]). Every broken rule is one message of [`Error::Invalid`] for `file`,
/// naming the robot or obstacle.
pub fn instance_from_doc(doc: &InstanceDoc, file: &str) -> Result<Instance> {
    build_instance(doc, file, &InstanceLines::default())
}

fn build_instance(doc: &InstanceDoc, file: &str, lines: &InstanceLines) -> Result<Instance> {
    let [w, h] = doc.map.dimensions;
    let dl = at(lines.dimensions);
    if w == 0 || h == 0 {
        return Err(Error::invalid(
            file,
            vec![format!(
                "{dl}map: dimensions [{w}, {h}]: the map is empty (a side is 0)"
            )],
        ));
    }
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(Error::invalid(
            file,
            vec![format!(
                "{dl}map: dimensions [{w}, {h}]: a side exceeds the maximum {MAX_SIDE}"
            )],
        ));
    }
    let mut errs = Vec::new();
    let mut grid = Grid::new(w, h);
    for (k, &[x, y]) in doc.map.obstacles.iter().enumerate() {
        match grid.cell(x.into(), y.into()) {
            Some(c) => grid.set_blocked(c, true),
            None => errs.push(format!(
                "{}obstacle #{k} ({x},{y}) is outside the {w}x{h} grid",
                at(lines.obstacles.get(k).copied().flatten())
            )),
        }
    }
    let mut agents = Vec::with_capacity(doc.agents.len());
    for (i, a) in doc.agents.iter().enumerate() {
        let line = at(lines.agents.get(i).copied().flatten());
        let mut cell = |what: &str, [x, y]: Xy| match grid.cell(x.into(), y.into()) {
            Some(c) => Some(c),
            None => {
                errs.push(format!(
                    "{line}robot `{}`: {what} ({x},{y}) is outside the {w}x{h} grid",
                    a.name
                ));
                None
            }
        };
        let (s, g) = (cell("start", a.start), cell("goal", a.goal));
        if let (Some(start), Some(goal)) = (s, g) {
            agents.push(Agent {
                name: a.name.clone(),
                start,
                goal,
            });
        }
    }
    if !errs.is_empty() {
        return Err(Error::invalid(file, errs));
    }
    let instance = Instance { grid, agents };
    let problems = instance.problems();
    if problems.is_empty() {
        return Ok(instance);
    }
    let msgs = problems
        .iter()
        .map(|p| {
            let line = lines.agents.get(p.robot()).copied().flatten();
            format!("{}{}", at(line), p.display(&instance))
        })
        .collect();
    Err(Error::invalid(file, msgs))
}

/// The serde form of an instance (obstacles in increasing cell order).
pub fn instance_to_doc(instance: &Instance) -> InstanceDoc {
    let g = &instance.grid;
    let xy = |c: Cell| -> Xy {
        let (x, y) = g.xy(c);
        [x, y]
    };
    InstanceDoc {
        map: MapDoc {
            dimensions: [g.width(), g.height()],
            obstacles: g.obstacles().into_iter().map(|(x, y)| [x, y]).collect(),
        },
        agents: instance
            .agents
            .iter()
            .map(|a| AgentDoc {
                name: a.name.clone(),
                start: xy(a.start),
                goal: xy(a.goal),
            })
            .collect(),
    }
}

/// The unchecked [`NamedPlan`] of a plan document (no line numbers).
pub fn plan_doc_to_named(doc: &PlanDoc) -> NamedPlan {
    NamedPlan {
        paths: doc
            .schedule
            .iter()
            .map(|p| NamedPath {
                name: p.name.clone(),
                line: None,
                steps: p
                    .steps
                    .iter()
                    .map(|s| Step {
                        x: s.x,
                        y: s.y,
                        t: s.t,
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// The serde form of a plan aligned with `instance`: statistics `cost` (sum of costs,
/// [`Plan::sum_of_costs`]) and `makespan`, and every listed step `t = 0..len` of every
/// robot (robots beyond `instance.agents` are not written).
pub fn plan_to_doc(instance: &Instance, plan: &Plan) -> PlanDoc {
    PlanDoc {
        statistics: StatisticsDoc {
            cost: Some(plan.sum_of_costs() as u64),
            makespan: Some(plan.makespan() as u64),
            ..Default::default()
        },
        schedule: NamedPlan::from_plan(instance, plan)
            .paths
            .into_iter()
            .map(|p| PathDoc {
                name: p.name,
                steps: p
                    .steps
                    .into_iter()
                    .map(|Step { x, y, t }| StepDoc { x, y, t })
                    .collect(),
            })
            .collect(),
    }
}

/// Reads an instance from YAML text; `file` labels errors.
///
/// Syntax and type errors (including negative or non-integer coordinates) are
/// [`Error::Parse`] at the YAML line and column; broken rules (see [`instance_from_doc`])
/// are [`Error::Invalid`], each message starting with `line L:` where the line is found.
pub fn read_instance(text: &str, file: &str) -> Result<Instance> {
    let doc: InstanceDoc = crate::yaml::from_str(text, file)?;
    let lines = InstanceLines::scan(text, doc.map.obstacles.len(), doc.agents.len());
    build_instance(&doc, file, &lines)
}

/// Writes an instance in the layout of libMultiRobotPlanning's files (flow-style pairs).
pub fn write_instance(instance: &Instance) -> String {
    let doc = instance_to_doc(instance);
    let mut s = String::new();
    let _ = writeln!(s, "map:");
    let [w, h] = doc.map.dimensions;
    let _ = writeln!(s, "  dimensions: [{w}, {h}]");
    write_list(&mut s, "  obstacles", &doc.map.obstacles, |s, [x, y]| {
        let _ = writeln!(s, "  - [{x}, {y}]");
    });
    write_list(&mut s, "agents", &doc.agents, |s, a| {
        let _ = writeln!(s, "- name: {}", yaml_name(&a.name));
        let _ = writeln!(s, "  start: [{}, {}]", a.start[0], a.start[1]);
        let _ = writeln!(s, "  goal: [{}, {}]", a.goal[0], a.goal[1]);
    });
    s
}

/// Writes the block list `key:` with one `item` per element, or the flow form `key: []`
/// when `items` is empty (`key` carries its own indentation).
fn write_list<T>(s: &mut String, key: &str, items: &[T], item: impl Fn(&mut String, &T)) {
    if items.is_empty() {
        let _ = writeln!(s, "{key}: []");
        return;
    }
    let _ = writeln!(s, "{key}:");
    for x in items {
        item(s, x);
    }
}

/// Lines (1-based) of the robot keys directly under the top-level `schedule:` key.
fn schedule_lines(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let Some(k) = key_line(&lines, "schedule", Some(0), 0) else {
        return Vec::new();
    };
    let sec = section(&lines, k);
    let Some(child) = sec.first().map(|x| x.1) else {
        return Vec::new();
    };
    sec.iter()
        .filter(|x| x.1 == child && !x.2.starts_with('-'))
        .filter_map(|&(line, _, c)| {
            let key = c
                .strip_suffix(':')
                .or_else(|| c.split_once(": ").map(|x| x.0))?;
            let key = key.trim_end();
            let unq = if key.starts_with(['"', '\'']) {
                serde_yaml_ng::from_str::<String>(key).ok()?
            } else {
                key.to_string()
            };
            Some((unq, line))
        })
        .collect()
}

/// Reads a plan from YAML text into an unchecked [`NamedPlan`]; `file` labels errors.
///
/// Each [`NamedPath::line`] is the line of the robot's key under `schedule:` when the file
/// is in block style. Syntax and type errors are [`Error::Parse`] at the YAML line and
/// column.
pub fn read_plan(text: &str, file: &str) -> Result<NamedPlan> {
    let lines = schedule_lines(text);
    crate::yaml::check_depth(text, file)?;
    let doc: PlanDoc = serde_yaml_ng::from_str(text).map_err(|e| {
        let mut err = yaml_error(file, text, &e);
        // The mapping's position is all serde gives for a repeated robot; name its line.
        if let Error::Parse { place, message } = &mut err {
            let mut names = std::collections::HashSet::new();
            let dup = lines.iter().find(|(n, _)| !names.insert(n.as_str()));
            if let (true, Some((_, l))) = (message.contains(DUPLICATE), dup) {
                place.line = Some(*l);
                place.column = None;
            }
        }
        err
    })?;
    let mut named = plan_doc_to_named(&doc);
    let mut line_of: std::collections::HashMap<&str, usize> = Default::default();
    for (n, l) in &lines {
        line_of.entry(n.as_str()).or_insert(*l);
    }
    for p in &mut named.paths {
        p.line = line_of.get(p.name.as_str()).copied();
    }
    Ok(named)
}

/// Writes a plan aligned with `instance` in libMultiRobotPlanning's layout (see
/// [`plan_to_doc`] for what is written).
pub fn write_plan(instance: &Instance, plan: &Plan) -> String {
    let doc = plan_to_doc(instance, plan);
    let mut s = String::new();
    let _ = writeln!(s, "statistics:");
    if let Some(c) = doc.statistics.cost {
        let _ = writeln!(s, "  cost: {c}");
    }
    if let Some(m) = doc.statistics.makespan {
        let _ = writeln!(s, "  makespan: {m}");
    }
    if doc.schedule.is_empty() {
        let _ = writeln!(s, "schedule: {{}}");
    } else {
        let _ = writeln!(s, "schedule:");
    }
    for p in &doc.schedule {
        if p.steps.is_empty() {
            let _ = writeln!(s, "  {}: []", yaml_name(&p.name));
            continue;
        }
        let _ = writeln!(s, "  {}:", yaml_name(&p.name));
        for st in &p.steps {
            let _ = writeln!(s, "    - x: {}\n      y: {}\n      t: {}", st.x, st.y, st.t);
        }
    }
    s
}

/// Reads an instance file ([`read_instance`]); I/O problems are [`Error::Io`].
pub fn load_instance(path: impl AsRef<Path>) -> Result<Instance> {
    let (file, text) = read_text(path.as_ref())?;
    read_instance(&text, &file)
}

/// Reads a plan file ([`read_plan`]); I/O problems are [`Error::Io`].
pub fn load_plan(path: impl AsRef<Path>) -> Result<NamedPlan> {
    let (file, text) = read_text(path.as_ref())?;
    read_plan(&text, &file)
}
