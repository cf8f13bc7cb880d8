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

/// Runs `args --certificate DIR` in a fresh folder and checks that it finished (0 or 1):
/// the folder (kept alive), `DIR` and the output.
fn with_certificates(args: &[&str]) -> (tempfile::TempDir, PathBuf, std::process::Output) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("certs");
    let mut all = args.to_vec();
    all.extend(["--certificate", s(&dir)]);
    let o = run(&all);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    (tmp, dir, o)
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
    let (_tmp, dir, _) = with_certificates(&["exact", "--format", "jsonl", "--no-proof"]);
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
    // By default `--certificate` attaches proofs: every certificate checks completely.
    let (_tmp2, dir2, _) = with_certificates(&["exact", "--format", "jsonl"]);
    let mut attacks = 0;
    for e in std::fs::read_dir(&dir2).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|e| e != "json") {
            continue;
        }
        attacks += usize::from(std::fs::read_to_string(&p).unwrap().contains("\"attack\""));
        assert_code(&run(&["check-certificate", s(&p)]), 0);
    }
    assert!(attacks > 0, "the default exact scenario has an attack");
    // A reused certificate folder is refused (old certificates would stay mixed in).
    let o = run(&["exact", "--certificate", s(&dir)]);
    assert_code(&o, 2);
    assert!(text(&o).contains("earlier run"), "{}", text(&o));
}

#[test]
fn verify_writes_attack_certificates_with_proofs_that_check_completely() {
    let (_tmp, dir, o) = with_certificates(&["verify", "--attackers", "agent1"]);
    let t = text(&o);
    assert!(t.contains("certificate(s) written to"), "{t}");
    assert!(!t.contains("without a proof"), "{t}");
    let mut attacks = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|e| e != "json") {
            continue;
        }
        attacks += usize::from(std::fs::read_to_string(&p).unwrap().contains("\"attack\""));
        let c = run(&["check-certificate", s(&p)]);
        if checker::find_rate().is_some() {
            assert_code(&c, 0);
        }
    }
    assert!(attacks > 0, "the default scenario has an attack for agent1");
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

/// A corridor scenario (3x1, one robot `a` from (0,0) to (2,0)) with `extra` lines.
const CORRIDOR: &str = "instance:\n  map: {dimensions: [3, 2], obstacles: []}\n  agents:\n  - {name: a, start: [0, 0], goal: [2, 0]}\n  - {name: b, start: [0, 1], goal: [0, 1]}\nplan:\n  schedule:\n    a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]\n    b: [{x: 0, y: 1, t: 0}]\nschedule: (1,1)\nforbidden:\n- {x: 2, y: 1}\n";

fn scenario(dir: &Path, name: &str, extra: &str) -> PathBuf {
    write(dir, name, &format!("{CORRIDOR}{extra}"))
}

/// Asserts exit 2 within 20 s, and that the message holds every `needle`.
fn refused(args: &[&str], needles: &[&str]) {
    let t = Instant::now();
    let o = run(args);
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "{args:?} took {:?}",
        t.elapsed()
    );
    assert_code(&o, 2);
    let t = text(&o);
    for n in needles {
        assert!(t.contains(n), "{args:?}: no `{n}` in: {t}");
    }
}

#[test]
fn the_corridor_scenario_itself_is_accepted() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario(tmp.path(), "ok.yaml", "");
    let o = run(&["verify", "--scenario", s(&sc)]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
}

#[test]
fn misspelled_and_unknown_keys_are_refused_with_their_place() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let inst = write(
        d,
        "typo.yaml",
        "map:\n  dimensions: [3, 2]\n  obstacle: [[1, 1]]\nagents:\n- name: a\n  start: [0, 0]\n  goal: [2, 0]\n",
    );
    refused(&["info", s(&inst)], &["typo.yaml:3", "obstacle"]);
    let agent = write(
        d,
        "agent.yaml",
        &TINY.replace("  goal: [2, 0]", "  goal: [2, 0]\n  colour: red"),
    );
    refused(&["info", s(&agent)], &["agent.yaml:", "colour"]);
    let tiny = write(d, "tiny.yaml", TINY);
    let plan = write(
        d,
        "plan.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0, z: 1}\n",
    );
    refused(&["info", s(&tiny), s(&plan)], &["plan.yaml:", "z"]);
    let sc = scenario(d, "sc.yaml", "horizn: 3\n");
    refused(&["verify", "--scenario", s(&sc)], &["sc.yaml:", "horizn"]);
}

#[test]
fn real_benchmark_files_still_load() {
    for dir in ["benchmark", "benchmark-8x8"] {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared")
            .join(dir);
        let Ok(entries) =
            std::fs::read_dir(root.join("maps")).or_else(|_| std::fs::read_dir(&root))
        else {
            eprintln!("skipped: {} is absent", root.display());
            continue;
        };
        let mut n = 0;
        for e in entries {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "yaml") && n < 5 {
                let text = std::fs::read_to_string(&p).unwrap();
                formats::lmrp::read_instance(&text, s(&p)).unwrap();
                n += 1;
                let plan = root.join("plans").join(p.file_name().unwrap());
                if plan.is_file() {
                    let text = std::fs::read_to_string(&plan).unwrap();
                    formats::lmrp::read_plan(&text, s(&plan)).unwrap();
                }
            }
        }
    }
}

#[test]
fn duplicate_robot_keys_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let custom = write(
        d,
        "custom.yaml",
        "horizons:\n  a: [2, 3, 4]\n  b: [2, 3, 4]\n  a: [9, 9, 9]\n",
    );
    let sc = scenario(d, "sc.yaml", "");
    let spec = format!("custom:{}", s(&custom));
    refused(
        &["verify", "--scenario", s(&sc), "--schedule", &spec],
        &["custom.yaml", "appears twice"],
    );
    let tiny = write(d, "tiny.yaml", TINY);
    let plan = write(
        d,
        "plan.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n  a:\n  - {x: 0, y: 0, t: 0}\n",
    );
    let o = run(&["validate", s(&tiny), s(&plan)]);
    assert!(matches!(o.status.code(), Some(1 | 2)), "{}", text(&o));
    assert!(text(&o).contains("twice"), "{}", text(&o));
}

#[test]
fn deeply_nested_yaml_fails_fast() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let deep = format!("map:\n  dimensions: {}\n", "[".repeat(200_000));
    let f = write(d, "deep.yaml", &deep);
    refused(&["info", s(&f)], &["deep.yaml:2:", "nested deeper"]);
    let sc = write(
        d,
        "deepsc.yaml",
        &format!("attackers: {}\n", "[".repeat(200_000)),
    );
    refused(
        &["verify", "--scenario", s(&sc)],
        &["deepsc.yaml:1:", "nested deeper"],
    );
    let dashes = write(
        d,
        "dashes.yaml",
        &format!("agents:\n{}\n", "- ".repeat(100_000)),
    );
    refused(&["info", s(&dashes)], &["dashes.yaml:2:", "nested deeper"]);
}

#[test]
fn empty_attacker_lists_and_huge_horizons_in_scenarios_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let sc = scenario(d, "empty.yaml", "attackers: []\n");
    refused(
        &["verify", "--scenario", s(&sc)],
        &["empty.yaml", "attackers", "empty"],
    );
    let sc = scenario(d, "huge.yaml", "horizon: 1000000000000\n");
    refused(
        &["verify", "--scenario", s(&sc)],
        &["huge.yaml", "horizon", "largest supported"],
    );
    refused(&["exact", "--scenario", s(&sc)], &["huge.yaml", "horizon"]);
}

#[test]
fn half_parsed_schedules_and_huge_numbers_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario(tmp.path(), "sc.yaml", "");
    for (spec, needle) in [
        ("(1,5", "unbalanced"),
        ("1,5)", "unbalanced"),
        ("((1,5))", "unbalanced"),
        ("(1,18446744073709551615)", "largest supported horizon"),
        ("k-ahead:99999999999", "largest supported horizon"),
    ] {
        refused(
            &["verify", "--scenario", s(&sc), "--schedule", spec],
            &[needle],
        );
    }
    refused(
        &[
            "verify",
            "--scenario",
            s(&sc),
            "--horizon",
            "18446744073709551615",
        ],
        &["--horizon", "largest supported horizon"],
    );
    for cmd in ["stealthy", "bold"] {
        refused(
            &[
                cmd,
                s(tmp.path()),
                "--extra-horizon",
                "18446744073709551615",
            ],
            &["--extra-horizon", "largest supported horizon"],
        );
    }
    refused(
        &[
            "experiments",
            "--bold-extra-horizon",
            "18446744073709551615",
        ],
        &["--bold-extra-horizon"],
    );
    refused(
        &["announce", "--max-k", "18446744073709551615"],
        &["--max-k", "largest supported horizon"],
    );
}

#[test]
fn huge_generated_maps_are_refused_by_the_budget() {
    refused(
        &[
            "generate",
            "--width",
            "4096",
            "--height",
            "4096",
            "--agents",
            "2",
            "-o",
            "/dev/null/x",
        ],
        &["4096x4096", "estimate", "memory limit"],
    );
}

#[test]
fn an_invalid_plan_is_bad_input_except_under_validate() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let tiny = write(d, "tiny.yaml", TINY);
    let jump = write(
        d,
        "jump.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n  - {x: 2, y: 0, t: 1}\n",
    );
    assert_code(&run(&["validate", s(&tiny), s(&jump)]), 1);
    for cmd in ["verify", "exact"] {
        let o = run(&[cmd, "--instance", s(&tiny), "--plan", s(&jump)]);
        assert_code(&o, 2);
        assert!(text(&o).contains("jump.yaml"), "{}", text(&o));
    }
}

#[test]
fn merge_resolves_the_output_path_before_comparing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let input = write(
        d,
        "in.jsonl",
        "{\"case\": 0, \"attacker\": 0, \"s\": 0, \"verdicts\": {}, \"classes\": {}}\n",
    );
    let before = std::fs::read_to_string(&input).unwrap();
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let sneaky = format!("{}/../in.jsonl", sub.display());
    refused(
        &["merge", s(&input), "-o", &sneaky],
        &["must not be one of the inputs"],
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), before);
}

#[test]
fn help_documents_the_exit_codes() {
    let o = run(&["--help"]);
    assert_code(&o, 0);
    let t = text(&o);
    assert!(
        t.contains("Exit codes") && t.contains("not fully checked"),
        "{t}"
    );
}

/// Commands that still print with `println!` (through the panic-hook safety net of
/// `src/output.rs`) end the same way as the checked writer's: quietly on a closed pipe,
/// exit 2 naming standard output on a full disk.
#[test]
fn println_commands_end_quietly_or_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario(tmp.path(), "sc.yaml", "");
    let out = tmp.path().join("a.yaml");
    let args = ["announce", "--scenario", s(&sc), "-o", s(&out)];
    let o = closed_after_one_line(&args);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    assert!(!text(&o).contains("panicked"), "{}", text(&o));
    #[cfg(target_os = "linux")]
    {
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = hola().args(args).stdout(full).output().unwrap();
        assert_code(&o, 2);
        assert!(text(&o).contains("standard output"), "{}", text(&o));
    }
}

#[test]
fn scenarios_whose_schedule_table_would_be_huge_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    // 2 robots x 1 048 576 decision times is within MAX_SCHEDULE_ENTRIES; 2^20 is the cap
    // of the horizon itself, so the refusal comes from one of the two limits.
    let sc = scenario(tmp.path(), "h.yaml", "horizon: 1048576\n");
    let t = Instant::now();
    let o = run(&["verify", "--scenario", s(&sc), "--max-memory", "64M"]);
    assert!(t.elapsed() < Duration::from_secs(60), "{:?}", t.elapsed());
    assert_code(&o, 2);
    assert!(
        text(&o).contains("h.yaml") || text(&o).contains("memory limit"),
        "{}",
        text(&o)
    );
}

#[test]
fn loop_bounds_set_by_flags_are_capped() {
    refused(
        &["cross-check", "--cases", "18446744073709551615"],
        &["--cases", "largest accepted value"],
    );
    refused(
        &["generate", "--restarts", "18446744073709551615"],
        &["--restarts", "largest accepted value"],
    );
    refused(&["verify", "--threads", "100000000"], &["--threads"]);
}

#[test]
fn announce_max_k_is_clamped_to_the_horizon() {
    let tmp = tempfile::tempdir().unwrap();
    let inst = write(tmp.path(), "tiny.yaml", TINY);
    // The largest accepted value: the comparison table still stops at k = H (= 2 here),
    // and the run is immediate instead of looping a million times.
    let start = Instant::now();
    let o = run(&[
        "announce",
        "--instance",
        s(&inst),
        "--forbidden",
        "1,1",
        "--max-k",
        "1048576",
    ]);
    assert_code(&o, 1);
    let t = text(&o);
    assert!(
        t.contains("(1,k), k in 1..=2") && t.contains("(k,k), k in 1..=2"),
        "{t}"
    );
    assert!(start.elapsed() < Duration::from_secs(60), "{t}");
}

#[test]
fn json_lines_records_with_unknown_keys_are_refused() {
    let Some(bench) = super::benchmark_dir() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s.jsonl");
    let args = ["stealthy", s(&bench), "--limit", "1", "-o", s(&out)];
    assert_code(&run(&args), 0);
    let body = std::fs::read_to_string(&out).unwrap();
    let mut lines: Vec<String> = body.lines().map(str::to_string).collect();
    lines[2] = lines[2].replacen("\"secure\"", "\"secur\":true,\"secure\"", 1);
    std::fs::write(&out, lines.join("\n") + "\n").unwrap();
    let o = run(&args);
    assert_code(&o, 2);
    let t = text(&o);
    assert!(
        t.contains("s.jsonl:3") && t.contains("unknown key `secur`"),
        "{t}"
    );
}
