//! `hola cross-check` from the command line: sharded runs merged by `hola merge` equal one
//! unsharded run, and records of another run are refused.

use super::{run, s, text};
use serde_json::Value;

fn records(path: &std::path::Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .expect("jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("record"))
        .collect()
}

#[test]
fn cross_check_shards_merged_equal_one_unsharded_run() {
    let d = tempfile::tempdir().expect("tempdir");
    let base = [
        "cross-check",
        "--cases",
        "24",
        "--seed",
        "3",
        "--families",
        "pushed,scope",
        "--shrink",
        "0",
    ];
    let whole = d.path().join("whole.jsonl");
    let mut args = base.to_vec();
    args.extend(["-o", s(&whole)]);
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    let mut parts = Vec::new();
    for i in 0..2 {
        let part = d.path().join(format!("part{i}.jsonl"));
        let shard = format!("{i}/2");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard, "-o", s(&part)]);
        let o = run(&args);
        assert!(o.status.success(), "{}", text(&o));
        parts.push(part);
    }
    let merged = d.path().join("merged.jsonl");
    let o = run(&["merge", s(&parts[1]), s(&parts[0]), "-o", s(&merged)]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (records(&whole), records(&merged));
    assert!(!a.is_empty());
    assert_eq!(a, b, "merged shards differ from the unsharded run");

    // A shard of another run (another seed) is refused, and nothing is written.
    let other = d.path().join("other.jsonl");
    let o = run(&[
        "cross-check",
        "--cases",
        "24",
        "--seed",
        "4",
        "--families",
        "pushed,scope",
        "--shrink",
        "0",
        "--shard",
        "1/2",
        "-o",
        s(&other),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let bad = d.path().join("bad.jsonl");
    let o = run(&["merge", s(&parts[0]), s(&other), "-o", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("another run"), "{}", text(&o));
    assert!(!bad.exists());
}
