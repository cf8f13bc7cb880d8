//! Issue 9 end to end on the public benchmark (`../shared/benchmark`, or `$HOLA_BENCHMARK`;
//! skipped with a printed reason when absent):
//! - acceptance 1: `hola exact` on `agents10_ex17`, `(1,1)`, forbidden `(3,17)`, attacker
//!   `agent0` decides all 51 `(a, s)` (all `Secure`, as the SAT-only engine answers) quickly;
//! - the sweep writes JSON Lines, resumes without redoing work, samples certificates that
//!   `hola check-certificate` accepts, and writes the report.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn hola() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hola"))
}

fn benchmark_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("HOLA_BENCHMARK")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmark"));
    if dir.join("maps").is_dir() && dir.join("plans").is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: benchmark folder {} is absent", dir.display());
        None
    }
}

#[test]
fn staged_exact_decides_agents10_ex17_agent0_quickly() {
    let Some(b) = benchmark_dir() else { return };
    let n = "map_32by32_obst204_agents10_ex17";
    let inst = b.join(format!("maps/{n}.yaml"));
    let plan = b.join(format!("plans/{n}.yaml"));
    let start = Instant::now();
    let out = hola()
        .args(["exact", "--instance", inst.to_str().unwrap()])
        .args(["--plan", plan.to_str().unwrap()])
        .args([
            "--schedule",
            "(1,1)",
            "--forbidden",
            "3,17",
            "--attackers",
            "agent0",
        ])
        .args(["--format", "jsonl", "--threads", "1"])
        .output()
        .unwrap();
    let elapsed = start.elapsed();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recs: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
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
    let run = || {
        let o = hola()
            .args(["exact", "--benchmark", b.to_str().unwrap()])
            .args([
                "--robots",
                "10",
                "--per-count",
                "1",
                "--sweep-schedule",
                "(5,5)",
            ])
            .args(["--sweep-forbidden", "2", "--sample-certificates", "7"])
            .args([
                "-o",
                out.to_str().unwrap(),
                "--certificate",
                certs.to_str().unwrap(),
            ])
            .args(["--report", report.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    run();
    let lines = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        lines.lines().count(),
        20,
        "10 attackers x 2 forbidden cells"
    );
    run();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        lines,
        "a rerun adds nothing"
    );
    let runs = std::fs::read_to_string(format!("{}.runs.jsonl", out.display())).unwrap();
    let runs: Vec<serde_json::Value> = runs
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
        let o = hola()
            .args(["check-certificate", f.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(text.contains("| certified | 0 | 0 |"), "{text}");
    assert!(
        text.contains("None: every `(a, s)` of these records is decided."),
        "{text}"
    );
}
