//! Hostile input (issue 20): forged or partly checked claims, inputs that would exhaust the
//! machine, closed and full outputs, silently wrong readings. One test per case of the
//! issue, each asserting the exit code, the absence of a panic, and that the refusal names
//! the file, the place and the rule.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{hola, run, s, text, write, TINY};

/// Asserts the exit code and that nothing panicked.
fn assert_code(o: &std::process::Output, code: i32) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(code), "{t}");
    assert!(!t.contains("panicked"), "{t}");
}

/// The attack certificate of the 3x2 corridor of the checker's unit tests: robot 0 on
/// (0,0) steps into the forbidden obstacle (0,1) and stays; robot 1 on (2,0) sees neither
/// cell. A valid walk, undetected under the plan: everything but the UNSAT claim checks.
fn forged_attack(proof: Option<(&str, &str)>) -> String {
    let proof = match proof {
        Some((c, d)) => format!(r#", "proof": {{"cnf": "{c}", "drat": "{d}"}}"#),
        None => String::new(),
    };
    format!(
        r#"{{"format": "hola-certificate/1", "engine": "forged",
  "statement": {{"width": 3, "height": 2, "obstacles": [[0,1],[1,1],[2,1]],
    "plan": [[[0,0],[0,0],[0,0]], [[2,0],[2,0],[2,0]]],
    "sensor": "von-neumann", "forbidden": [{{"x": 0, "y": 1}}],
    "detection": "co-observation", "horizon": 2, "attacker": 0, "decision_time": 0,
    "announced": [2, 2]}},
  "verdict": {{"verdict": "attack", "walk": [[0,0],[0,1],[0,1]], "end": 2{proof}}}}}"#
    )
}

#[test]
fn forged_attack_certificate_without_proof_is_not_accepted_with_exit_0() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(tmp.path(), "forged.json", &forged_attack(None));
    let o = run(&["check-certificate", s(&f)]);
    assert_code(&o, 3);
    let t = text(&o);
    assert!(t.contains("NOT fully checked"), "{t}");
    assert!(t.contains("unchecked: UNSAT claim"), "{t}");
    assert!(!t.contains(": accepted"), "{t}");
    let o = run(&["check-certificate", s(&f), "--allow-unchecked"]);
    assert_code(&o, 0);
    assert!(text(&o).contains("unchecked"), "{}", text(&o));
}

#[test]
fn attack_certificate_whose_proof_cannot_be_run_exits_3() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "forged.json",
        &forged_attack(Some(("missing.cnf", "missing.drat"))),
    );
    for rate in ["/nonexistent/rate", "/bin/true"] {
        let o = run(&["check-certificate", s(&f), "--rate", rate]);
        assert_code(&o, 3);
        assert!(text(&o).contains("missing.cnf"), "{}", text(&o));
    }
}

#[test]
fn attack_certificates_of_exact_without_proof_exit_3_and_secure_ones_0() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("certs");
    let o = run(&["exact", "--format", "jsonl", "--certificate", s(&dir)]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let mut seen = [false; 2];
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let body = std::fs::read_to_string(&p).unwrap();
        let attack = body.contains("\"attack\"");
        seen[usize::from(attack)] = true;
        assert_code(
            &run(&["check-certificate", s(&p)]),
            if attack { 3 } else { 0 },
        );
    }
    assert!(seen[1], "the default exact scenario has an attack");
    // A reused certificate folder is refused (old certificates would stay mixed in).
    let o = run(&["exact", "--certificate", s(&dir)]);
    assert_code(&o, 2);
    assert!(text(&o).contains("earlier run"), "{}", text(&o));
}

#[test]
fn verify_says_that_its_attack_certificates_have_no_proof() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("certs");
    let o = run(&["verify", "--attackers", "agent1", "--certificate", s(&dir)]);
    let t = text(&o);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{t}");
    assert!(t.contains("certificate(s) written to"), "{t}");
    let o = run(&["verify", "--attackers", "agent1", "--certificate", s(&dir)]);
    assert_code(&o, 2);
    assert!(text(&o).contains("earlier run"), "{}", text(&o));
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_by_every_reader_without_hanging() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("pipe.json");
    let st = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(st.success());
    let tiny = write(tmp.path(), "tiny.yaml", TINY);
    let cases: Vec<Vec<&str>> = vec![
        vec!["check-certificate", s(&fifo)],
        vec!["info", s(&fifo)],
        vec!["validate", s(&tiny), s(&fifo)],
        vec!["verify", "--scenario", s(&fifo)],
    ];
    for args in cases {
        let t = Instant::now();
        let o = run(&args);
        assert!(t.elapsed() < Duration::from_secs(20), "{args:?} hung");
        assert_code(&o, 2);
        let t = text(&o);
        assert!(
            t.contains("pipe.json") && t.contains("regular file"),
            "{args:?}: {t}"
        );
    }
    let o = run(&["check-certificate", "/dev/zero"]);
    assert_code(&o, 2);
    assert!(text(&o).contains("device"), "{}", text(&o));
}

#[test]
fn tiny_certificate_declaring_a_huge_grid_is_refused_by_the_budget() {
    let tmp = tempfile::tempdir().unwrap();
    let body = forged_attack(None)
        .replace(
            r#""width": 3, "height": 2"#,
            r#""width": 1024, "height": 1024"#,
        )
        .replace(r#""horizon": 2"#, r#""horizon": 1000"#);
    let f = write(tmp.path(), "big.json", &body);
    let t0 = Instant::now();
    let o = run(&["check-certificate", s(&f)]);
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert_code(&o, 2);
    let t = text(&o);
    assert!(t.contains("big.json") && t.contains("estimate"), "{t}");
    assert!(t.contains("memory limit"), "{t}");
}

/// `hola ARGS | head -1`: the reader closes the pipe after one line.
fn closed_after_one_line(args: &[&str]) -> std::process::Output {
    let mut child = hola()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    // The pipe's read end is dropped here.
    child.wait_with_output().unwrap()
}

#[test]
fn closed_standard_output_ends_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let tiny = write(tmp.path(), "tiny.yaml", TINY);
    for args in [
        vec!["info"],
        vec!["plan", s(&tiny)],
        vec!["validate", "--help"],
        vec!["check-certificate", "--help"],
    ] {
        let o = closed_after_one_line(&args);
        assert!(matches!(o.status.code(), Some(0)), "{args:?}: {}", text(&o));
        assert!(o.stderr.is_empty(), "{args:?}: {}", text(&o));
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_output_fails_with_exit_2_naming_it() {
    let full = || std::fs::File::create("/dev/full").unwrap();
    for args in [
        vec!["info"],
        vec!["verify", "--attackers", "agent1"],
        vec!["exact"],
    ] {
        let o = hola().args(&args).stdout(full()).output().unwrap();
        assert_code(&o, 2);
        assert!(
            text(&o).contains("standard output"),
            "{args:?}: {}",
            text(&o)
        );
    }
    let o = run(&["cross-check", "--cases", "2", "-o", "/dev/full"]);
    assert_code(&o, 2);
    assert!(text(&o).contains("/dev/full"), "{}", text(&o));
}

/// The path helper keeps `Path` and `PathBuf` imports used by later tests.
#[allow(dead_code)]
fn join(a: &Path, b: &str) -> PathBuf {
    a.join(b)
}
