//! `hola experiments`, `hola merge` of its shards and `hola report` on two benchmark
//! instances with a reduced grid of `k` and few scenarios (issue 11, acceptance 2 and 3):
//! the run completes, resumes after SIGKILL with every job's record exactly once, two
//! shards merged equal the unsharded run, and the report writes every table and figure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use super::{benchmark_dir, hola, run, s, text};

/// A benchmark folder that lists two instances of the public benchmark (links to its maps
/// and plans): one with 100 robots, one with 50 (cheap for every verifier).
fn two_instances(tmp: &Path, bench: &Path) -> PathBuf {
    let root = tmp.join("bench");
    std::fs::create_dir_all(&root).unwrap();
    for sub in ["maps", "plans"] {
        std::os::unix::fs::symlink(bench.join(sub), root.join(sub)).unwrap();
    }
    std::fs::write(
        root.join("instances.txt"),
        "map_32by32_obst204_agents100_ex0\nmap_32by32_obst204_agents50_ex25\n",
    )
    .unwrap();
    root
}

fn args<'a>(bench: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "experiments",
        "--bench",
        s(bench),
        "--out",
        s(out),
        "--k",
        "1,5",
        "--attackers",
        "3",
        "--forbidden",
        "2",
        "--verifiers",
        "paper@T+5,certified@T",
        "--threads",
        "2",
    ];
    v.extend_from_slice(extra);
    v
}

/// The records of `dir/experiments.jsonl` by job key, with every timing removed (timings
/// are the only part of a record that may differ between two runs of one job).
fn records(dir: &Path) -> (Vec<String>, BTreeMap<String, serde_json::Value>) {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("elapsed_ms");
                m.remove("cpu_ms");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = std::fs::read_to_string(dir.join("experiments.jsonl")).unwrap();
    let mut keys = Vec::new();
    let mut map = BTreeMap::new();
    for line in text.lines() {
        let mut v: serde_json::Value = serde_json::from_str(line).expect("whole JSON lines");
        let key = format!("{} {} {}", v["instance"], v["sensor"], v["task"]);
        strip(&mut v);
        keys.push(key.clone());
        map.insert(key, v);
    }
    (keys, map)
}

#[test]
fn experiments_complete_resume_after_a_kill_and_shards_merge_to_the_same_records() {
    let Some(bench) = benchmark_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let bench = two_instances(tmp.path(), &bench);
    // 2 instances x (announce, (1,1), (1,5), (5,5), robust).
    let jobs = 2 * 5;
    // Kill mid-run (SIGKILL: no chance to clean up), then resume.
    let full = tmp.path().join("full");
    let mut child = hola()
        .args(args(&bench, &full, &[]))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let out_file = full.join("experiments.jsonl");
    super::signal_once_written(&child, &out_file, Duration::from_secs(120), "-KILL");
    let _ = child.wait();
    let before = records(&full).0.len();
    assert!(before >= 1, "the first record was written before the kill");
    let o = run(&args(&bench, &full, &[]));
    assert!(o.status.success(), "{}", text(&o));
    let (keys, resumed) = records(&full);
    assert_eq!(keys.len(), jobs, "{before} record(s) before the resume");
    assert_eq!(
        resumed.len(),
        jobs,
        "every job's record exactly once: {keys:?}"
    );
    if before < jobs {
        assert!(
            text(&o).contains(&format!("{before} already in")),
            "{}",
            text(&o)
        );
    }
    // Shards 1/2 and 2/2, merged.
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for (dir, shard) in [(&a, "1/2"), (&b, "2/2")] {
        let o = run(&args(&bench, dir, &["--shard", shard]));
        assert!(o.status.success(), "{}", text(&o));
    }
    let (ka, _) = records(&a);
    let (kb, _) = records(&b);
    assert!(!ka.is_empty() && !kb.is_empty(), "both shards have jobs");
    let merged = tmp.path().join("merged");
    let o = run(&[
        "merge",
        s(&a.join("experiments.jsonl")),
        s(&b.join("experiments.jsonl")),
        "-o",
        s(&merged.join("experiments.jsonl")),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (km, merged_records) = records(&merged);
    assert_eq!(km.len(), jobs);
    assert_eq!(
        merged_records, resumed,
        "shards 1/2 + 2/2 merged equal the unsharded run (up to timings)"
    );
    // A resume with other settings is refused.
    let o = run(&args(&bench, &full, &["--bold-extra-horizon", "3"]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("other settings"), "{}", text(&o));
    // The report: every table and every figure, as SVG and PNG.
    let o = run(&["report", s(&full)]);
    assert!(o.status.success(), "{}", text(&o));
    let report = std::fs::read_to_string(full.join("report.md")).unwrap();
    for rq in ["RQ1", "RQ2", "RQ3", "RQ4", "RQ5", "RQ6"] {
        assert!(report.contains(&format!("### {rq}")), "{rq} table missing");
    }
    assert!(
        report.contains("the paper's statement"),
        "the paper-vs-ours table"
    );
    for fig in [
        "rq1-hola-compare",
        "rq2-time",
        "rq3-inter-obs",
        "rq4-benefit",
        "rq5-ann",
        "rq6-robust",
    ] {
        for ext in ["svg", "png"] {
            let p = full.join(format!("figures/{fig}-von-neumann.{ext}"));
            let len = std::fs::metadata(&p).map_or(0, |m| m.len());
            assert!(len > 1000, "{} missing or empty", p.display());
        }
    }
    let csv = std::fs::read_to_string(full.join("tables/rq4-von-neumann.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2, "header and k = 1, 5:\n{csv}");
    // A record repeated (as a second copy of a shard would leave it) counts once, as
    // `hola merge` would drop it; the report says so and counts the jobs without it.
    let file = full.join("experiments.jsonl");
    let text_before = std::fs::read_to_string(&file).unwrap();
    let first = text_before.lines().next().unwrap().to_string();
    std::fs::write(&file, format!("{text_before}{first}\n")).unwrap();
    let o = run(&["report", s(&full)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("1 repeated record(s) counted once"),
        "{}",
        text(&o)
    );
    let report = std::fs::read_to_string(full.join("report.md")).unwrap();
    assert!(report.contains(&format!("({jobs} jobs)")), "{report}");
    // A record with a key its type does not define is refused, naming the line and key.
    let renamed = first.replacen("\"settings\"", "\"settngs\":1,\"settings\"", 1);
    std::fs::write(&file, format!("{text_before}{renamed}\n")).unwrap();
    let o = run(&["report", s(&full)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let line = text_before.lines().count() + 1;
    assert!(
        text(&o).contains(&format!("experiments.jsonl:{line}"))
            && text(&o).contains("unknown key `settngs`"),
        "{}",
        text(&o)
    );
}

#[test]
fn the_bold_policy_is_a_setting_and_bad_policies_or_switches_exit_2() {
    let Some(bench) = benchmark_dir() else {
        eprintln!("skipped: no public benchmark");
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let bench = two_instances(d.path(), &bench);
    let out = d.path().join("ref");
    let small = [
        "--rq",
        "4",
        "--k",
        "1",
        "--instances",
        "1",
        "--verifiers",
        "paper@T",
    ];
    // bad input: unknown policy, unknown switch, a switch without the reference policy
    let mut bad = args(&bench, &out, &small);
    bad.extend(["--bold-policy", "bolder"]);
    let o = run(&bad);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("hola, reference"), "{}", text(&o));
    let mut bad = args(&bench, &out, &small);
    bad.extend(["--bold-policy", "reference", "--bold-off", "wrap"]);
    let o = run(&bad);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("edge-wrap") && text(&o).contains("aggregation"),
        "{}",
        text(&o)
    );
    let mut bad = args(&bench, &out, &small);
    bad.extend(["--bold-off", "edge-wrap"]);
    let o = run(&bad);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--bold-policy reference"), "{}", text(&o));
    // the reference policy runs and is recorded in every record's settings
    let mut good = args(&bench, &out, &small);
    good.extend(["--bold-policy", "reference", "--bold-off", "edge-wrap"]);
    let o = run(&good);
    assert!(o.status.success(), "{}", text(&o));
    let lines = std::fs::read_to_string(out.join("experiments.jsonl")).unwrap();
    let mut n = 0;
    for l in lines.lines().filter(|l| !l.trim().is_empty()) {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        assert!(
            v["settings"]
                .to_string()
                .contains("reference-off:edge-wrap"),
            "{v}"
        );
        n += 1;
    }
    assert!(n > 0);
    // the report includes an ablation folder's table; a broken folder is an error
    let abl = d.path().join("abl");
    std::fs::create_dir_all(abl.join("reference")).unwrap();
    std::fs::write(
        abl.join("reference/i_(1,1)_co-observation.json"),
        r#"{"sensor":"von-neumann","makespan":40,"scenarios":[{"dangerous":true,"detected":false,"max_inter_observation_time":9}]}"#,
    )
    .unwrap();
    let o = run(&["report", s(&out), "--bold-ablation", s(&abl)]);
    assert!(o.status.success(), "{}", text(&o));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Bold-attacker ablation, sensor `von-neumann`"));
    assert!(out.join("tables/bold-ablation-von-neumann.csv").is_file());
    std::fs::write(abl.join("reference/j_(1,1)_co-observation.json"), "{").unwrap();
    let o = run(&["report", s(&out), "--bold-ablation", s(&abl)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("j_(1,1)_co-observation.json"),
        "{}",
        text(&o)
    );
}
