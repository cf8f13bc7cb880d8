//! The job list (SEMANTICS §7): every instance × sensor × task once, and shards that
//! partition it.

use experiments::config::{Config, Rq, Shard};
use experiments::jobs::{job_list, tasks_for};
use instances::SensorModel;
use std::collections::BTreeSet;

fn config() -> Config {
    Config {
        rqs: Rq::ALL.iter().copied().collect(),
        ks: vec![1, 5, 9],
        sensors: vec![SensorModel::VonNeumann, SensorModel::Moore],
        ..Config::default()
    }
}

fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("inst{i}")).collect()
}

#[test]
fn the_job_list_has_every_instance_sensor_and_task_once() {
    let c = config();
    let inst = names(3);
    let all = job_list(&inst, &c, Shard::ALL);
    let tasks = tasks_for(&c).len();
    assert!(tasks > 0);
    assert_eq!(all.len(), inst.len() * c.sensors.len() * tasks);
    let keys: BTreeSet<_> = all.iter().map(|j| j.key()).collect();
    assert_eq!(keys.len(), all.len(), "no job twice");
}

#[test]
fn shards_partition_the_job_list_for_every_count() {
    let c = config();
    let inst = names(4);
    let all: Vec<_> = job_list(&inst, &c, Shard::ALL)
        .iter()
        .map(|j| j.key())
        .collect();
    for n in 1..=7 {
        let mut seen = Vec::new();
        for i in 1..=n {
            let shard: Shard = format!("{i}/{n}").parse().unwrap();
            let part: Vec<_> = job_list(&inst, &c, shard).iter().map(|j| j.key()).collect();
            // Sizes differ by at most one between shards.
            assert!(part.len().abs_diff(all.len() / n) <= 1, "{i}/{n}");
            seen.extend(part);
        }
        seen.sort();
        let mut want = all.clone();
        want.sort();
        assert_eq!(seen, want, "shards 1/{n}..{n}/{n} are a partition");
    }
}

#[test]
fn malformed_shards_are_refused() {
    for bad in ["0/2", "3/2", "1/0", "1", "a/b", "-1/2"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
}
