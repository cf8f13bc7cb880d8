//! A benchmark folder (SEMANTICS §7): `maps/NAME.yaml` (libMultiRobotPlanning instance) and
//! `plans/NAME.yaml` (its ECBS plan) per instance, the instance names listed in
//! `instances.txt` (one per line, `#` comments) or, without that file, every map in name
//! order.
//!
//! The paper's scenarios of an instance are the first `attackers` robots (file order) × the
//! first `forbidden` obstacles **in file order** (not in cell order), each obstacle opened
//! to the attacker as the single forbidden cell (SEMANTICS §1, §7).

use crate::error::{Error, Result};
use formats::lmrp::{self, InstanceDoc, StatisticsDoc};
use instances::Cell;
use instances::Instance;
use instances::Plan;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A benchmark folder with `maps/` and `plans/`.
#[derive(Clone, Debug)]
pub struct Benchmark {
    root: PathBuf,
}

/// One instance of a benchmark, loaded and validated.
///
/// Invariants: `plan` is a valid plan of `instance` (SEMANTICS §2), robot `i` of the plan is
/// `instance.agents[i]`; `obstacles` are the map's obstacles in file order, each a cell of
/// the grid.
#[derive(Clone, Debug)]
pub struct LoadedInstance {
    /// The instance's name (the file stem).
    pub name: String,
    /// The map and robots.
    pub instance: Instance,
    /// The validated plan.
    pub plan: Plan,
    /// The obstacles in the order of the map file.
    pub obstacles: Vec<Cell>,
    /// The planner's runtime in seconds, from the plan file's `statistics.runtime` (ECBS's
    /// for the paper's benchmark), when given.
    pub planner_runtime_s: Option<f64>,
}

impl LoadedInstance {
    /// The attackers of the paper's scenarios: the first `n` robots (fewer when the
    /// instance has fewer).
    pub fn attackers(&self, n: usize) -> Vec<usize> {
        (0..n.min(self.plan.num_robots())).collect()
    }

    /// The forbidden cells of the paper's scenarios: the first `n` obstacles in file order.
    pub fn forbidden_cells(&self, n: usize) -> &[Cell] {
        &self.obstacles[..n.min(self.obstacles.len())]
    }

    /// A cell as `[x, y]`.
    pub fn xy(&self, c: Cell) -> [u32; 2] {
        let (x, y) = self.instance.grid.xy(c);
        [x, y]
    }
}

#[derive(Deserialize)]
struct StatisticsOnly {
    #[serde(default)]
    statistics: Option<StatisticsDoc>,
}

impl Benchmark {
    /// The folder `root`; an error unless it has `maps/` and `plans/`.
    pub fn open(root: &Path) -> Result<Benchmark> {
        if !root.join("maps").is_dir() || !root.join("plans").is_dir() {
            return Err(Error::NotABenchmark(root.to_path_buf()));
        }
        Ok(Benchmark {
            root: root.to_path_buf(),
        })
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The instance names ([`instance_names`] of the folder).
    pub fn names(&self) -> Result<Vec<String>> {
        instance_names(&self.root)
    }

    /// The map file of `name`.
    pub fn map_path(&self, name: &str) -> PathBuf {
        self.root.join("maps").join(format!("{name}.yaml"))
    }

    /// The plan file of `name`.
    pub fn plan_path(&self, name: &str) -> PathBuf {
        self.root.join("plans").join(format!("{name}.yaml"))
    }

    /// Loads and validates instance `name`: the map (with its obstacles in file order) and
    /// the plan, which must be valid for it (SEMANTICS §2; the error lists every violation
    /// with robot, time and cell).
    pub fn load(&self, name: &str) -> Result<LoadedInstance> {
        let map = self.map_path(name);
        let plan_path = self.plan_path(name);
        let map_label = map.display().to_string();
        let text = read(&map)?;
        // `read_instance` names the line of a broken rule; the serde form keeps the
        // obstacles' file order.
        let instance = lmrp::read_instance(&text, &map_label)?;
        let doc: InstanceDoc =
            serde_yaml_ng::from_str(&text).map_err(|source| Error::NotAnInstance {
                path: map.clone(),
                source,
            })?;
        let g = &instance.grid;
        let obstacles = doc
            .map
            .obstacles
            .iter()
            .map(|&[x, y]| {
                g.cell(x as i64, y as i64)
                    .ok_or_else(|| Error::ObstacleOutside {
                        path: map.clone(),
                        x,
                        y,
                    })
            })
            .collect::<Result<Vec<Cell>>>()?;
        let plan_label = plan_path.display().to_string();
        let plan_text = read(&plan_path)?;
        let named = lmrp::read_plan(&plan_text, &plan_label)?;
        let plan = hola_core::validate::validate(&instance, &named, &plan_label)
            .map_err(|v| hola_core::validate::validation_error(&plan_label, &v))?;
        let v = hola_core::validate::validate_plan(&instance, &plan);
        if !v.is_empty() {
            return Err(hola_core::validate::validation_error(&plan_label, &v).into());
        }
        let planner_runtime_s = serde_yaml_ng::from_str::<StatisticsOnly>(&plan_text)
            .ok()
            .and_then(|s| s.statistics)
            .and_then(|s| s.runtime);
        Ok(LoadedInstance {
            name: name.to_string(),
            instance,
            plan,
            obstacles,
            planner_runtime_s,
        })
    }
}

/// The instance names of a benchmark folder `root`: `instances.txt` (blank lines and `#`
/// comments skipped) if present, else [`map_names`].
pub fn instance_names(root: &Path) -> Result<Vec<String>> {
    let list = root.join("instances.txt");
    if list.exists() {
        let text = read(&list)?;
        return Ok(text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(String::from)
            .collect());
    }
    map_names(root)
}

/// The stems of `root/maps/*.yaml`, in name order.
pub fn map_names(root: &Path) -> Result<Vec<String>> {
    let maps = root.join("maps");
    let mut names: Vec<String> = std::fs::read_dir(&maps)
        .map_err(|source| Error::ListMaps {
            path: maps.clone(),
            source,
        })?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("yaml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    Ok(names)
}

/// The obstacles of a libMultiRobotPlanning map file, `[x, y]`, in file order (the paper's
/// forbidden cells are the first ten, SEMANTICS §7).
pub fn obstacles_in_file_order(map: &Path) -> Result<Vec<[u32; 2]>> {
    let text = read(map)?;
    let doc: InstanceDoc = formats::yaml::from_str(&text, &map.display().to_string())?;
    Ok(doc.map.obstacles)
}

fn read(path: &Path) -> Result<String> {
    hola_core::input::read_regular_text(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })
}
