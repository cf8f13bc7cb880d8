//! The bold-attacker ablation of `docs/bold-attacker.md`: the paper's RQ3–RQ6 bold figures
//! under the public code's attacker replayed (`reference`), under it with one switch off at
//! a time, and under hola's own policy, next to the paper's numbers; one table per sensor.
//!
//! The input is the folder that `docs/ablation/run.sh` writes: one sub-folder per
//! configuration (`reference`, `off-SWITCH`, `hola`), each holding one `hola bold --json`
//! document per run, named `INSTANCE_SCHEDULE_DETECTION.json`. A configuration that did not
//! run a setting (a switch that cannot change it) takes the `reference` run there.
//!
//! Rates: success = dangerous / attempts, miss = dangerous and undetected / dangerous. Rows
//! with the `aggregation` switch on (`reference` and every `off-SWITCH` but
//! `off-aggregation`) average per-run rates as the public code's plots do (a run with no
//! dangerous attempt drops out of the miss rate, `k > T + 1` is skipped); `off-aggregation`
//! and `hola` pool all attempts. RQ3 pools the `(1,1)`, `(1,30)` and `(1,41)`
//! co-observation runs by the attacker's maximum inter-observation time.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::table::{Table, Value};

/// One attempt: dangerous (reached), undetected, maximum inter-observation time.
type Attempt = (bool, bool, usize);

/// One run: `(instance, schedule, detection)` → makespan and attempts.
type Runs = BTreeMap<(String, String, String), (usize, Vec<Attempt>)>;

/// The paper's figures, per column (RQ3 from its Fig. 6, RQ4/RQ5 from Figs. 7–8, RQ6 from
/// its robust scatter; `docs/bold-attacker.md`).
const COLUMNS: [(&str, &str); 8] = [
    ("RQ3 success, MIOT<15", "<10%"),
    ("RQ3 success, MIOT>25", "above avg."),
    ("RQ4 miss k=1", "16%"),
    ("RQ4 miss k=1, no coobs", "80%"),
    ("RQ4 miss k=30", "~64%"),
    ("RQ4 miss k=30, no coobs", "~94%"),
    ("RQ5 miss k=41", "~60%"),
    ("RQ6 miss robust", "37%"),
];

/// The run behind each miss column (schedule, detection as in the file names).
const MISS_RUNS: [(&str, &str); 6] = [
    ("(1,1)", "co-observation"),
    ("(1,1)", "localization"),
    ("(1,30)", "co-observation"),
    ("(1,30)", "localization"),
    ("(1,41)", "co-observation"),
    ("robust", "co-observation"),
];

/// The runs RQ3 pools.
const RQ3_RUNS: [(&str, &str); 3] = [
    ("(1,1)", "co-observation"),
    ("(1,30)", "co-observation"),
    ("(1,41)", "co-observation"),
];

/// An ablation folder, loaded.
#[derive(Clone, Debug)]
pub struct Ablation {
    /// The folder.
    pub dir: PathBuf,
    /// The sensor of its runs (every document must agree).
    pub sensor: String,
    configs: BTreeMap<String, Runs>,
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Ablation {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn read_dir(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| Error::Read {
            path: dir.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    v.sort();
    Ok(v)
}

/// The attempts of one `hola bold --json` document, either policy.
fn attempts(path: &Path, doc: &serde_json::Value) -> Result<Vec<Attempt>> {
    let scenarios = doc["scenarios"]
        .as_array()
        .ok_or_else(|| bad(path, "no `scenarios` list"))?;
    scenarios
        .iter()
        .map(|s| {
            let flag = |k: &str| s[k].as_bool();
            let num = |k: &str| s[k].as_u64().map(|v| v as usize);
            let (reached, undetected, miot) = if s.get("dangerous").is_some() {
                (
                    flag("dangerous"),
                    flag("detected").map(|d| !d),
                    num("max_inter_observation_time"),
                )
            } else {
                (
                    flag("reached"),
                    Some(s["detected_at"].is_null()),
                    num("max_inter_observation"),
                )
            };
            match (reached, undetected, miot) {
                (Some(r), Some(u), Some(m)) => Ok((r, u, m)),
                _ => Err(bad(path, format!("a scenario without its outcome: {s}"))),
            }
        })
        .collect()
}

impl Ablation {
    /// Loads the folder (see the module docs).
    ///
    /// # Errors
    /// [`Error::Read`] for an unreadable folder or file, [`Error::Ablation`] for a file
    /// that is not a `hola bold --json` document, a name not of the form
    /// `INSTANCE_SCHEDULE_DETECTION.json`, documents of different sensors, or no
    /// `reference` configuration.
    pub fn load(dir: &Path) -> Result<Ablation> {
        let mut configs = BTreeMap::new();
        let mut sensor: Option<String> = None;
        for sub in read_dir(dir)?.into_iter().filter(|p| p.is_dir()) {
            let name = sub
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string();
            let mut runs = Runs::new();
            for f in read_dir(&sub)? {
                let Some(stem) = f
                    .file_name()
                    .and_then(|n| n.to_str())
                    .and_then(|n| n.strip_suffix(".json"))
                else {
                    continue;
                };
                let mut parts = stem.rsplitn(3, '_');
                let (Some(det), Some(sched), Some(inst)) =
                    (parts.next(), parts.next(), parts.next())
                else {
                    return Err(bad(&f, "not named INSTANCE_SCHEDULE_DETECTION.json"));
                };
                let text = std::fs::read_to_string(&f).map_err(|source| Error::Read {
                    path: f.clone(),
                    source,
                })?;
                let doc: serde_json::Value =
                    serde_json::from_str(&text).map_err(|e| bad(&f, e.to_string()))?;
                let s = doc["sensor"]
                    .as_str()
                    .ok_or_else(|| bad(&f, "no `sensor`"))?
                    .to_string();
                match &sensor {
                    None => sensor = Some(s),
                    Some(first) if *first != s => {
                        return Err(bad(&f, format!("sensor `{s}`, the folder's is `{first}`")))
                    }
                    Some(_) => {}
                }
                let makespan = doc["makespan"]
                    .as_u64()
                    .ok_or_else(|| bad(&f, "no `makespan`"))?
                    as usize;
                runs.insert(
                    (inst.to_string(), sched.to_string(), det.to_string()),
                    (makespan, attempts(&f, &doc)?),
                );
            }
            configs.insert(name, runs);
        }
        if !configs.contains_key("reference") {
            return Err(bad(dir, "no `reference` sub-folder"));
        }
        Ok(Ablation {
            dir: dir.to_path_buf(),
            sensor: sensor.unwrap_or_default(),
            configs,
        })
    }

    /// The instances of the `reference` runs.
    pub fn instances(&self) -> Vec<String> {
        let mut v: Vec<String> = self.configs["reference"]
            .keys()
            .map(|k| k.0.clone())
            .collect();
        v.dedup();
        v
    }

    /// The table: a `paper` row, then `reference`, each `off-SWITCH`, `off-aggregation`
    /// and `hola`, as far as the folder has them.
    pub fn table(&self) -> Table {
        let mut header = vec!["configuration".to_string()];
        header.extend(COLUMNS.iter().map(|c| c.0.to_string()));
        let mut t = Table::new(
            format!("bold-ablation-{}", self.sensor),
            format!(
                "Bold-attacker ablation, sensor `{}`: the public code's attacker (`reference`), one switch off at a time, and hola's policy",
                self.sensor
            ),
            header,
        );
        let mut paper = vec![Value::Text("paper".into())];
        paper.extend(COLUMNS.iter().map(|c| Value::Text(c.1.into())));
        t.rows.push(paper);
        let reference = &self.configs["reference"];
        t.rows.push(row("reference", reference, true));
        for (name, runs) in self.configs.iter().filter(|(n, _)| n.starts_with("off-")) {
            let mut merged = reference.clone();
            merged.extend(runs.iter().map(|(k, v)| (k.clone(), v.clone())));
            t.rows.push(row(name, &merged, true));
        }
        t.rows.push(row("off-aggregation", reference, false));
        if let Some(h) = self.configs.get("hola") {
            t.rows.push(row("hola (own policy)", h, false));
        }
        let n = reference.values().map(|(_, a)| a.len()).max().unwrap_or(0);
        t.notes.push(format!(
            "Made by `docs/ablation/run.sh` into `{}` (`hola bold ... --json`, {} attempts per run: first 10 robots x first 10 obstacles in file order; H = T); instances: {}.",
            self.dir.display(),
            n,
            self.instances().join(", ")
        ));
        t.notes.push(
            "Rows with the `aggregation` switch on average per-run rates like the public code's plots (a run with no dangerous attempt drops out of the miss rate; k > T + 1 skipped); `off-aggregation` and `hola` pool attempts. RQ3 pools the (1,1), (1,30), (1,41) co-observation runs by maximum inter-observation time (MIOT). The paper's bold figures are for its one sensor; RQ1 is not reproducible from the public code (no driver for its announcements)."
                .into(),
        );
        t
    }
}

fn pct(v: Option<f64>) -> Value {
    match v {
        None => Value::Missing,
        Some(v) => Value::Text(format!("{:.0}%", 100.0 * v)),
    }
}

fn k_of(schedule: &str) -> Option<usize> {
    let inner = schedule.strip_prefix('(')?.strip_suffix(')')?;
    inner.split(',').nth(1)?.trim().parse().ok()
}

/// The miss rate of the runs of `(schedule, detection)`, per-run mean or pooled; `None`
/// when no run has a dangerous attempt, or no run was made.
fn miss(runs: &Runs, schedule: &str, detection: &str, per_run_mean: bool) -> Option<f64> {
    let sel: Vec<&(usize, Vec<Attempt>)> = runs
        .iter()
        .filter(|(k, _)| k.1 == schedule && k.2 == detection)
        .map(|(_, v)| v)
        .collect();
    let counts = |a: &[Attempt]| {
        let dangerous = a.iter().filter(|x| x.0).count();
        let missed = a.iter().filter(|x| x.0 && x.1).count();
        (dangerous, missed)
    };
    if per_run_mean {
        let rates: Vec<f64> = sel
            .iter()
            .filter(|(t, _)| k_of(schedule).is_none_or(|k| k <= t + 1))
            .filter_map(|(_, a)| {
                let (d, m) = counts(a);
                (d > 0).then(|| m as f64 / d as f64)
            })
            .collect();
        (!rates.is_empty()).then(|| rates.iter().sum::<f64>() / rates.len() as f64)
    } else {
        let (d, m) = sel.iter().fold((0, 0), |(d, m), (_, a)| {
            let (x, y) = counts(a);
            (d + x, m + y)
        });
        (d > 0).then(|| m as f64 / d as f64)
    }
}

/// RQ3: success among the attempts of the pooled runs with `lo ≤ MIOT < hi`.
fn rq3(runs: &Runs, lo: usize, hi: usize) -> Option<f64> {
    let sel: Vec<&Attempt> = runs
        .iter()
        .filter(|(k, _)| RQ3_RUNS.iter().any(|r| r.0 == k.1 && r.1 == k.2))
        .flat_map(|(_, (_, a))| a)
        .filter(|x| lo <= x.2 && x.2 < hi)
        .collect();
    (!sel.is_empty()).then(|| sel.iter().filter(|x| x.0).count() as f64 / sel.len() as f64)
}

fn row(name: &str, runs: &Runs, per_run_mean: bool) -> Vec<Value> {
    let mut r = vec![
        Value::Text(name.into()),
        pct(rq3(runs, 0, 15)),
        pct(rq3(runs, 26, usize::MAX)),
    ];
    r.extend(
        MISS_RUNS
            .iter()
            .map(|&(s, d)| pct(miss(runs, s, d, per_run_mean))),
    );
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(sensor: &str, makespan: usize, scen: &[(bool, bool, usize)], reference: bool) -> String {
        let s: Vec<serde_json::Value> = scen
            .iter()
            .map(|&(d, u, m)| {
                if reference {
                    serde_json::json!({"dangerous": d, "detected": !u, "max_inter_observation_time": m})
                } else {
                    serde_json::json!({"reached": d, "detected_at": if u { serde_json::Value::Null } else { 3.into() }, "max_inter_observation": m})
                }
            })
            .collect();
        serde_json::json!({"sensor": sensor, "makespan": makespan, "scenarios": s}).to_string()
    }

    #[test]
    fn the_table_averages_runs_for_reference_and_pools_for_hola() {
        let d = tempfile::tempdir().unwrap();
        let put = |cfg: &str, name: &str, text: String| {
            std::fs::create_dir_all(d.path().join(cfg)).unwrap();
            std::fs::write(d.path().join(cfg).join(name), text).unwrap();
        };
        // two instances at (1,1): 1/1 missed and 0/3 missed -> mean 50%, pooled 25%
        put(
            "reference",
            "a_(1,1)_co-observation.json",
            doc("moore", 50, &[(true, true, 5)], true),
        );
        put(
            "reference",
            "b_(1,1)_co-observation.json",
            doc(
                "moore",
                50,
                &[
                    (true, false, 30),
                    (true, false, 30),
                    (true, false, 30),
                    (false, true, 30),
                ],
                true,
            ),
        );
        put(
            "hola",
            "a_(1,1)_co-observation.json",
            doc("moore", 50, &[(true, true, 5)], false),
        );
        let a = Ablation::load(d.path()).unwrap();
        assert_eq!(a.sensor, "moore");
        assert_eq!(a.instances(), vec!["a", "b"]);
        let t = a.table();
        let cell = |row: &str, col: &str| {
            let c = t.header.iter().position(|h| h == col).unwrap();
            let r = t
                .rows
                .iter()
                .find(|r| r[0] == Value::Text(row.into()))
                .unwrap();
            r[c].clone()
        };
        assert_eq!(cell("reference", "RQ4 miss k=1"), Value::Text("50%".into()));
        assert_eq!(
            cell("off-aggregation", "RQ4 miss k=1"),
            Value::Text("25%".into())
        );
        assert_eq!(
            cell("hola (own policy)", "RQ4 miss k=1"),
            Value::Text("100%".into())
        );
        // RQ3: MIOT 5 -> 1/1 success; MIOT 30 -> 3/4
        assert_eq!(
            cell("reference", "RQ3 success, MIOT<15"),
            Value::Text("100%".into())
        );
        assert_eq!(
            cell("reference", "RQ3 success, MIOT>25"),
            Value::Text("75%".into())
        );
        assert_eq!(cell("reference", "RQ6 miss robust"), Value::Missing);
        // a different sensor in the folder is an error naming the file
        put(
            "hola",
            "b_(1,1)_co-observation.json",
            doc("von-neumann", 50, &[], false),
        );
        let e = Ablation::load(d.path()).unwrap_err().to_string();
        assert!(
            e.contains("b_(1,1)_co-observation.json") && e.contains("von-neumann"),
            "{e}"
        );
    }
}
