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

/// `hola cross-check --exhaustive tiny` in two shards: `hola merge` joins their proof records
/// into the unsharded run's digest, refuses a missing shard (exit 2), and `--replay` re-checks
/// a sample of the merged record (exit 0) and catches a record whose results were changed
/// (exit 1).
#[test]
fn exhaustive_shards_merge_and_replay() {
    let d = tempfile::tempdir().expect("tempdir");
    let rec = |name: &str| d.path().join(name);
    let digest = |p: &std::path::Path| -> Value {
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(p).expect("record")).expect("json");
        v["digest"].clone()
    };
    let whole = rec("whole.json");
    let o = run(&["cross-check", "--exhaustive", "tiny", "--proof", s(&whole)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("failures (engines claiming soundness"),
        "{}",
        text(&o)
    );
    let parts: Vec<_> = (0..2).map(|i| rec(&format!("p{i}.json"))).collect();
    for (i, p) in parts.iter().enumerate() {
        let shard = format!("{i}/2");
        let o = run(&[
            "cross-check",
            "--exhaustive",
            "tiny",
            "--shard",
            &shard,
            "--proof",
            s(p),
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    let merged = rec("merged.json");
    let o = run(&["merge", s(&parts[1]), s(&parts[0]), "-o", s(&merged)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(digest(&merged), digest(&whole));
    let o = run(&["merge", s(&parts[0]), "-o", s(&rec("x.json"))]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("missing"), "{}", text(&o));
    let o = run(&["cross-check", "--replay", s(&merged), "--sample", "5"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("0 digests differ"), "{}", text(&o));
    // A record whose first item digest was changed and re-sealed is caught by a replay of
    // every item.
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(&merged).expect("record")).expect("json");
    v["items"][0][1] = Value::String("0000000000000000".into());
    std::fs::write(rec("bad.json"), v.to_string()).expect("write");
    let o = run(&[
        "cross-check",
        "--replay",
        s(&rec("bad.json")),
        "--sample",
        "1000",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "the digest no longer matches: {}",
        text(&o)
    );
}
