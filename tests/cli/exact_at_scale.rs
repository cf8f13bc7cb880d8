//! Issue 9 end to end on the public benchmark (`../shared/benchmark`, or `$HOLA_BENCHMARK`;
//! skipped with a printed reason when absent):
//! - acceptance 1: `hola exact` on `agents10_ex17`, `(1,1)`, forbidden `(3,17)`, attacker
//!   `agent0` decides all 51 `(a, s)` (all `Secure`, as the SAT-only engine answers) quickly;
//! - the sweep writes JSON Lines, resumes without redoing work, samples certificates that
//!   `hola check-certificate` accepts, and writes the report.

use std::path::PathBuf;
use std::process::Output;
use std::time::Instant;

use super::{benchmark_dir, run, s, text};

/// Asserts that `o` exited with `code`, showing its output otherwise.
fn assert_exit(o: &Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "{}", text(o));
}

/// The JSON Lines of a command's standard output.
fn records(o: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn staged_exact_decides_agents10_ex17_agent0_quickly() {
    let Some(b) = benchmark_dir() else { return };
    let n = "map_32by32_obst204_agents10_ex17";
    let inst = b.join(format!("maps/{n}.yaml"));
    let plan = b.join(format!("plans/{n}.yaml"));
    let start = Instant::now();
    let out = run(&[
        "exact",
        "--instance",
        s(&inst),
        "--plan",
        s(&plan),
        "--schedule",
        "(1,1)",
        "--forbidden",
        "3,17",
        "--attackers",
        "agent0",
        "--format",
        "jsonl",
        "--threads",
        "1",
    ]);
    let elapsed = start.elapsed();
    assert_exit(&out, 0);
    let recs = records(&out);
    assert_eq!(recs.len(), 51);
    assert!(recs.iter().all(|r| r["verdict"] == "secure"));
    assert!(recs.iter().all(|r| r["engine"] == "exact-staged"));
    // About 25 ms in release; generous for debug builds and loaded machines.
    assert!(elapsed.as_secs_f64() < 20.0, "{elapsed:?}");
}

#[test]
fn sweep_resumes_samples_checkable_certificates_and_reports() {
    let Some(b) = benchmark_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r.jsonl");
    let certs = tmp.path().join("certs");
    let report = tmp.path().join("r.md");
    let sweep = || {
        let o = run(&[
            "exact",
            "--benchmark",
            s(&b),
            "--robots",
            "10",
            "--per-count",
            "1",
            "--sweep-schedule",
            "(5,5)",
            "--sweep-forbidden",
            "2",
            "--sample-certificates",
            "7",
            "-o",
            s(&out),
            "--certificate",
            s(&certs),
            "--report",
            s(&report),
        ]);
        assert_exit(&o, 0);
    };
    sweep();
    let lines = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        lines.lines().count(),
        20,
        "10 attackers x 2 forbidden cells"
    );
    sweep();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        lines,
        "a rerun adds nothing"
    );
    let runs: Vec<serde_json::Value> =
        std::fs::read_to_string(format!("{}.runs.jsonl", out.display()))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["new_records"], 20);
    assert_eq!(runs[1]["new_records"], 0);
    let files: Vec<PathBuf> = std::fs::read_dir(&certs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(
        files.len() >= 20,
        "only {} certificates sampled",
        files.len()
    );
    for f in &files {
        assert_exit(&run(&["check-certificate", s(f)]), 0);
    }
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(text.contains("| certified | 0 | 0 |"), "{text}");
    assert!(
        text.contains("None: every `(a, s)` of these records is decided."),
        "{text}"
    );
}
