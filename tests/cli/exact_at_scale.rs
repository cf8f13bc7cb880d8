//! Issue 9 end to end on the public benchmark (`../shared/benchmark`, or `$HOLA_BENCHMARK`;
//! skipped with a printed reason when absent):
//! - acceptance 1: `hola exact` on `agents10_ex17`, `(1,1)`, forbidden `(3,17)`, attacker
//!   `agent0` decides all 51 `(a, s)` (all `Secure`, as the SAT-only engine answers) quickly;
//! - the sweep writes JSON Lines, resumes without redoing work, samples certificates that
//!   `hola check-certificate` accepts, and writes the report;
//! - issue 19, item 4: every `Attack` of `hola exact --certificate DIR --proof` on
//!   `agents10_ex17` and `agents100_ex54` under `(1,1)` carries a DRAT proof of the trusted
//!   reduced query that `hola check-certificate` verifies (exit 0), and a tampered walk,
//!   statement, CNF or proof is rejected (exit 1).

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

/// `hola exact --format jsonl` on the benchmark instance `name` (its map and plan) under
/// `(1,1)` with one forbidden cell, the given attackers and `extra` arguments.
fn exact_on(
    b: &std::path::Path,
    name: &str,
    forbidden: &str,
    attackers: &str,
    extra: &[&str],
) -> Output {
    let inst = b.join(format!("maps/{name}.yaml"));
    let plan = b.join(format!("plans/{name}.yaml"));
    let mut args = vec![
        "exact",
        "--instance",
        s(&inst),
        "--plan",
        s(&plan),
        "--schedule",
        "(1,1)",
        "--forbidden",
        forbidden,
        "--attackers",
        attackers,
        "--format",
        "jsonl",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn staged_exact_decides_agents10_ex17_agent0_quickly() {
    let Some(b) = benchmark_dir() else { return };
    let start = Instant::now();
    let out = exact_on(
        &b,
        "map_32by32_obst204_agents10_ex17",
        "3,17",
        "agent0",
        &["--threads", "1"],
    );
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

/// `hola exact --certificate DIR --proof` on a benchmark instance under `(1,1)` with one
/// forbidden cell and the given attackers; the folder and the attack certificates.
fn attacks_with_proofs(
    b: &std::path::Path,
    name: &str,
    forbidden: &str,
    attackers: &str,
    dir: &std::path::Path,
) -> Vec<PathBuf> {
    let out = exact_on(
        b,
        name,
        forbidden,
        attackers,
        &["--certificate", s(dir), "--proof"],
    );
    assert_exit(&out, 1);
    assert!(!text(&out).contains("no DRAT proof"), "{}", text(&out));
    records(&out)
        .iter()
        .filter(|r| r["verdict"] == "attack")
        .map(|r| PathBuf::from(r["certificate"].as_str().unwrap()))
        .collect()
}

#[test]
fn every_attack_of_exact_proof_at_paper_scale_is_verified_and_tampering_is_rejected() {
    let Some(b) = benchmark_dir() else { return };
    if checker::find_rate().is_none() {
        eprintln!("skipped: the DRAT checker `rate` is not installed");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut attacks = attacks_with_proofs(
        &b,
        "map_32by32_obst204_agents10_ex17",
        "7,21",
        "agent4",
        &tmp.path().join("ex17"),
    );
    assert_eq!(attacks.len(), 2, "agent4 at s = 42, 43");
    attacks.extend(attacks_with_proofs(
        &b,
        "map_32by32_obst204_agents100_ex54",
        "18,31",
        "agent4",
        &tmp.path().join("ex54"),
    ));
    assert_eq!(attacks.len(), 3, "and agent4 of agents100_ex54 at s = 49");
    for c in &attacks {
        let o = run(&["check-certificate", s(c)]);
        assert_exit(&o, 0);
        assert!(
            text(&o).contains("DRAT proof verified by rate"),
            "{}",
            text(&o)
        );
    }
    // Tampering with the certificate of agents10_ex17, agent4, s = 42.
    let c = &attacks[0];
    let good = std::fs::read_to_string(c).unwrap();
    let cert: serde_json::Value = serde_json::from_str(&good).unwrap();
    let tampered = |f: &dyn Fn(&mut serde_json::Value)| -> Output {
        let mut v = cert.clone();
        f(&mut v);
        std::fs::write(c, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        let o = run(&["check-certificate", s(c)]);
        std::fs::write(c, &good).unwrap();
        o
    };
    // The walk: one step fewer at the end (it stops on the forbidden cell at e = H - 1,
    // not back on the plan), a jump back to the start, a different start.
    let tampers: [&dyn Fn(&mut serde_json::Value); 3] = [
        &|v| {
            v["verdict"]["walk"].as_array_mut().unwrap().pop();
            let e = v["verdict"]["end"].as_u64().unwrap();
            v["verdict"]["end"] = (e - 1).into();
        },
        &|v| {
            let w = v["verdict"]["walk"].as_array_mut().unwrap();
            let n = w.len();
            w[n - 1] = w[0].clone();
        },
        &|v| {
            v["verdict"]["walk"][0] = serde_json::json!([8, 29]);
        },
    ];
    for f in tampers {
        assert_exit(&tampered(f), 1);
    }
    // Waiting on the forbidden cell at the end instead of leaving it is another genuine
    // attack (nobody can come near either walk), with the same trusted query: accepted.
    let o = tampered(&|v| {
        let w = v["verdict"]["walk"].as_array_mut().unwrap();
        let n = w.len();
        w[n - 1] = w[n - 2].clone();
    });
    assert_exit(&o, 0);
    // The statement: the attacker announces one more step (another Y(s), another query).
    let o = tampered(&|v| {
        let h = v["statement"]["announced"][4].as_u64().unwrap();
        v["statement"]["announced"][4] = (h + 1).into();
    });
    assert_exit(&o, 1);
    assert!(
        text(&o).contains("not the trusted continuation query"),
        "{}",
        text(&o)
    );
    // The CNF and the proof files.
    let dir = c.parent().unwrap();
    let stem = c.file_stem().unwrap().to_str().unwrap();
    let (cnf, drat) = (
        dir.join(format!("{stem}.cnf")),
        dir.join(format!("{stem}.drat")),
    );
    let cnf_text = std::fs::read_to_string(&cnf).unwrap();
    std::fs::write(&cnf, cnf_text.replacen(" 0\n", " 0\n1 -1 0\n", 1)).unwrap();
    let o = run(&["check-certificate", s(c)]);
    assert_exit(&o, 1);
    assert!(
        text(&o).contains("not the trusted continuation query"),
        "{}",
        text(&o)
    );
    std::fs::write(&cnf, &cnf_text).unwrap();
    std::fs::write(&drat, "not a proof\n").unwrap();
    let o = run(&["check-certificate", s(c)]);
    assert_exit(&o, 1);
    assert!(text(&o).contains("rate did not verify"), "{}", text(&o));
}
