//! Regression tests of the `hola` binary, one per fixed bug, each named after the bug it
//! pins (issue 10 unless said otherwise).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{hola, run, s, text, write, TINY};

/// A benchmark folder (`maps/`, `plans/`) of `n` generated instances, planned by hola.
fn bench_folder(d: &Path, n: usize, side: u32, robots: usize) -> PathBuf {
    let root = d.join("bench");
    std::fs::create_dir_all(root.join("maps")).unwrap();
    std::fs::create_dir_all(root.join("plans")).unwrap();
    for k in 0..n {
        let prefix = d.join(format!("gen{k}"));
        let (side, obst, rob) = (side.to_string(), (side * side / 8).to_string(), robots);
        let o = run(&[
            "generate",
            "--width",
            &side,
            "--height",
            &side,
            "--obstacles",
            &obst,
            "--agents",
            &rob.to_string(),
            "--seed",
            &k.to_string(),
            "--out",
            s(&prefix),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let name = format!("inst{k:02}");
        std::fs::rename(
            d.join(format!("gen{k}.yaml")),
            root.join("maps").join(format!("{name}.yaml")),
        )
        .unwrap();
        std::fs::rename(
            d.join(format!("gen{k}.plan.yaml")),
            root.join("plans").join(format!("{name}.yaml")),
        )
        .unwrap();
    }
    root
}

fn keys(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("whole JSON lines");
            format!(
                "{} {} {} {}",
                v["instance"], v["schedule"], v["attacker"], v["forbidden"]
            )
        })
        .collect()
}

/// Item 1: SIGINT left a half-written last line, and every later run failed on it. Now
/// SIGINT exits 130 with whole lines, and the rerun completes with every record once.
#[test]
fn ctrl_c_corrupted_the_stealthy_output() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = bench_folder(tmp.path(), 10, 24, 12);
    let out = tmp.path().join("s.jsonl");
    let args = [
        "stealthy",
        s(&bench),
        "-o",
        s(&out),
        "--threads",
        "1",
        "--schedule",
        "kahead:1",
        "--schedule",
        "kgrouped:3",
    ];
    let child = hola()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    // Interrupt once the first records are there (mid-run).
    while std::fs::metadata(&out).map_or(true, |m| m.len() == 0)
        && t.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(130) => assert!(err.contains("interrupted"), "{err}"),
        Some(0) => eprintln!("note: the run finished before SIGINT arrived"),
        c => panic!("exit {c:?}: {err}"),
    }
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.is_empty() || bytes.ends_with(b"\n"), "a partial line");
    let before = keys(&out).len();
    // Resume: every record exactly once, and the table.
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("secure stealthy scenario rate"),
        "{}",
        text(&o)
    );
    let k = keys(&out);
    let mut uniq = k.clone();
    uniq.sort();
    uniq.dedup();
    assert_eq!(k.len(), uniq.len(), "duplicates after resume");
    assert_eq!(k.len(), 10 * 2 * 10 * 10, "{before} before the resume");
    // A partial last line (SIGKILL mid-write) is truncated, not appended after.
    let mut b = std::fs::read(&out).unwrap();
    b.truncate(b.len() - 7);
    std::fs::write(&out, &b).unwrap();
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(keys(&out).len(), 10 * 2 * 10 * 10);
}

/// Item 2: a resume with other settings said "0 new record(s)" and printed the old table.
#[test]
fn resume_ignored_changed_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = bench_folder(tmp.path(), 1, 12, 5);
    let out = tmp.path().join("s.jsonl");
    let base = ["stealthy", s(&bench), "-o", s(&out), "--forbidden", "3"];
    let o = run(&base);
    assert!(o.status.success(), "{}", text(&o));
    for extra in [
        &["--sensor", "moore"][..],
        &["--engine", "paper"],
        &["--extra-horizon", "5"],
    ] {
        let o = run(&[&base[..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o));
        assert!(text(&o).contains("other settings"), "{}", text(&o));
    }
    // Fewer attackers: the summary covers this run's scenarios only, and says so.
    let o = run(&[&base[..], &["--attackers", "3"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("18 of this run's 18 scenario(s)"), "{t}");
    assert!(t.contains("sensor = von-neumann"), "{t}");
}

/// Item 3: `merge` with a missing input exited 0; conflicting verdicts were only warned.
#[test]
fn merge_accepted_a_missing_input_and_conflicting_verdicts() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = bench_folder(tmp.path(), 1, 12, 5);
    let a = tmp.path().join("a.jsonl");
    let o = run(&["stealthy", s(&bench), "-o", s(&a), "--forbidden", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let m = tmp.path().join("m.jsonl");
    let typo = tmp.path().join("typo.jsonl");
    let o = run(&["merge", s(&a), s(&typo), "-o", s(&m)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("typo.jsonl"), "{}", text(&o));
    let flipped: String = std::fs::read_to_string(&a)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            let sec = v["secure"].as_bool().unwrap();
            v["secure"] = (!sec).into();
            format!("{v}\n")
        })
        .collect();
    let b = write(tmp.path(), "b.jsonl", &flipped);
    let o = run(&["merge", s(&a), s(&b), "-o", s(&m)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("different verdicts"), "{}", text(&o));
    let o = run(&["merge", s(&a), s(&a), "-o", s(&m)]);
    assert!(o.status.success(), "{}", text(&o));
}

/// Item 4: one map without a plan stopped `validate --benchmark` and `stealthy` (exit 2,
/// no summary). Now the pair is reported, the run goes on and exits 1 after the summary.
#[test]
fn one_bad_pair_stopped_the_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = bench_folder(tmp.path(), 3, 12, 4);
    std::fs::remove_file(bench.join("plans/inst01.yaml")).unwrap();
    let o = run(&["validate", "--benchmark", s(&bench), "--quiet"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("2 valid, 0 invalid, 1 unreadable"),
        "{}",
        text(&o)
    );
    let o = run(&["validate", "--benchmark", s(&bench), "--fail-fast"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("not checked (--fail-fast)"),
        "{}",
        text(&o)
    );
    let out = tmp.path().join("s.jsonl");
    let st = ["stealthy", s(&bench), "-o", s(&out), "--forbidden", "2"];
    let o = run(&st);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("inst01") && t.contains("2 job(s) failed"), "{t}");
    assert!(t.contains("secure stealthy scenario rate"), "{t}");
    let o = run(&[&st[..], &["--fail-fast"]].concat());
    assert_ne!(o.status.code(), Some(0), "{}", text(&o));
}

/// Item 5: `--horizon 100000000` used gigabytes, `--horizon 4294967296` ran silently. Both
/// are refused up front, naming the limit and the flag.
#[test]
fn unbounded_horizon_exhausted_memory() {
    for cmd in ["info", "verify", "announce"] {
        for h in ["100000000", "4294967296"] {
            let t = Instant::now();
            let o = run(&[cmd, "--horizon", h]);
            assert_eq!(o.status.code(), Some(2), "{cmd}: {}", text(&o));
            assert!(text(&o).contains("horizon"), "{}", text(&o));
            assert!(t.elapsed() < Duration::from_secs(5), "{cmd} {h}");
        }
    }
    let o = run(&["info", "--horizon", "1000000", "--max-memory", "10M"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--max-memory"), "{}", text(&o));
}

/// Item 7: loading was quadratic in the robot count (over 60 s for 200 000 robots) and the
/// error list was not capped. Now 200 000 robots load in seconds and errors are capped.
#[test]
fn loading_was_quadratic_in_the_robot_count() {
    let tmp = tempfile::tempdir().unwrap();
    let (n, w) = (200_000usize, 500usize);
    let mut inst = String::from("map:\n  dimensions: [500, 400]\n  obstacles: []\nagents:\n");
    let mut plan = String::from("schedule:\n");
    let mut bad = String::from("schedule:\n");
    for i in 0..n {
        let (x, y) = (i % w, i / w);
        inst.push_str(&format!(
            "- name: r{i}\n  start: [{x}, {y}]\n  goal: [{x}, {y}]\n"
        ));
        plan.push_str(&format!(
            "  r{i}:\n    - x: {x}\n      y: {y}\n      t: 0\n"
        ));
        bad.push_str(&format!("  r{i}:\n    - x: 0\n      y: 0\n      t: 0\n"));
    }
    let i = write(tmp.path(), "big.yaml", &inst);
    let p = write(tmp.path(), "plan.yaml", &plan);
    let b = write(tmp.path(), "bad.yaml", &bad);
    let t = Instant::now();
    let o = run(&["validate", s(&i), s(&p)]);
    assert!(o.status.success(), "{}", text(&o));
    let secs = t.elapsed().as_secs_f64();
    eprintln!("validate, 200 000 robots: {secs:.1} s");
    assert!(secs < 30.0, "{secs} s");
    let o = run(&["validate", s(&i), s(&b)]);
    assert_eq!(o.status.code(), Some(1));
    let out = text(&o);
    assert!(out.lines().count() < 30, "{} lines", out.lines().count());
    assert!(out.contains("more (the first 20 are listed)"), "{out}");
}

/// Item 8: an instance without `agents:` loaded as 0 robots ("observed -0.0% of steps").
#[test]
fn missing_agents_key_loaded_as_zero_robots() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "noagents.yaml",
        "map:\n  dimensions: [3, 2]\n  obstacles: []\n",
    );
    let o = run(&["info", s(&f)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("noagents.yaml"), "{}", text(&o));
    assert!(text(&o).contains("agents"), "{}", text(&o));
    assert!(!text(&o).contains("-0.0%"));
}

/// Item 9: `validate` printed "invalid: ..." but exited 2 for unknown robots or an empty
/// schedule, 1 for a swap. One rule for every command: 0 done, 1 a problem found in
/// well-formed input, 2 input that cannot be read or understood.
#[test]
fn exit_codes_differed_between_commands() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let inst = write(d, "inst.yaml", TINY);
    let good = write(
        d,
        "good.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n  - {x: 1, y: 0, t: 1}\n  - {x: 2, y: 0, t: 2}\n",
    );
    let unknown = write(
        d,
        "unknown.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n  zed:\n  - {x: 2, y: 0, t: 0}\n",
    );
    let empty = write(d, "empty.yaml", "schedule: {}\n");
    let jump = write(
        d,
        "jump.yaml",
        "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n  - {x: 2, y: 0, t: 1}\n",
    );
    let garbage = write(d, "garbage.yaml", "schedule: [\n");
    let missing = d.join("missing.yaml");
    let walled = write(
        d,
        "walled.yaml",
        "map:\n  dimensions: [3, 1]\n  obstacles: [[1, 0]]\nagents:\n- name: a\n  start: [0, 0]\n  goal: [2, 0]\n",
    );
    let table: Vec<(Vec<&str>, i32)> = vec![
        (vec!["validate", s(&inst), s(&good)], 0),
        (vec!["validate", s(&inst), s(&unknown)], 1),
        (vec!["validate", s(&inst), s(&empty)], 1),
        (vec!["validate", s(&inst), s(&jump)], 1),
        (vec!["validate", s(&inst), s(&garbage)], 2),
        (vec!["validate", s(&inst), s(&missing)], 2),
        (vec!["info", s(&inst), s(&good)], 0),
        (vec!["info", s(&inst), s(&jump)], 1),
        (vec!["info", s(&missing)], 2),
        (vec!["render", s(&inst), s(&jump), "-o", "/dev/null"], 1),
        (vec!["render", s(&missing), "-o", "/dev/null"], 2),
        (vec!["plan", s(&inst)], 0),
        (vec!["plan", s(&walled)], 1),
        (vec!["plan", s(&missing)], 2),
        (vec!["verify", "--scenario", s(&missing)], 2),
        (
            vec!["verify", "--instance", s(&inst), "--plan", s(&jump)],
            1,
        ),
        (vec!["exact", "--scenario", s(&missing)], 2),
        (vec!["exact", "--instance", s(&inst), "--plan", s(&jump)], 1),
        (vec!["announce", "--scenario", s(&missing)], 2),
        (
            vec!["announce", "--instance", s(&inst), "--plan", s(&jump)],
            1,
        ),
        (vec!["check-certificate", s(&missing)], 2),
        (vec!["stealthy", s(&missing)], 2),
        (vec!["merge", s(&missing), "-o", "/dev/null"], 2),
        (
            vec![
                "generate", "--agents", "9999", "--width", "4", "--height", "4",
            ],
            2,
        ),
        (vec!["no-such-command"], 2),
    ];
    for (args, code) in table {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(code), "hola {args:?}: {}", text(&o));
        assert!(!text(&o).contains("panicked"), "{}", text(&o));
    }
}

/// Item 10: there was no way to plan an instance file.
#[test]
fn no_command_planned_an_instance_file() {
    let tmp = tempfile::tempdir().unwrap();
    let inst = write(tmp.path(), "inst.yaml", TINY);
    for name in ["p.yaml", "p.txt"] {
        let p = tmp.path().join(name);
        let o = run(&["plan", s(&inst), "-o", s(&p)]);
        assert!(o.status.success(), "{}", text(&o));
        let o = run(&["validate", s(&inst), s(&p)]);
        assert!(o.status.success(), "{name}: {}", text(&o));
    }
}

/// Item 11: the planner failed on 11 of the 400 8x8 benchmark instances.
#[test]
fn planner_failed_on_dense_8x8_benchmark_instances() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmark-8x8");
    if !dir.is_dir() {
        eprintln!("skipped: {} is absent", dir.display());
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    for name in [
        "map_8by8_obst12_agents20_ex0",
        "map_8by8_obst12_agents18_ex0",
        "map_8by8_obst12_agents19_ex12",
    ] {
        let inst = dir.join(format!("{name}.yaml"));
        let p = tmp.path().join(format!("{name}.plan.yaml"));
        let o = run(&["plan", s(&inst), "-o", s(&p)]);
        assert!(o.status.success(), "{name}: {}", text(&o));
        let o = run(&["validate", s(&inst), s(&p)]);
        assert!(o.status.success(), "{name}: {}", text(&o));
    }
}

/// The GNU parallel form of `docs/cluster.md`: sharded parts merged give exactly the
/// verdicts of one unsharded run.
#[test]
fn sharded_gnu_parallel_run_equals_one_run() {
    let ok = Command::new("parallel")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("skipped: GNU parallel is not installed (`parallel` not on PATH)");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let bench = bench_folder(tmp.path(), 4, 12, 5);
    let hola_bin = env!("CARGO_BIN_EXE_hola");
    let parts = tmp.path().join("parts");
    std::fs::create_dir_all(&parts).unwrap();
    let o = Command::new("parallel")
        .args(["-j", "2", hola_bin, "stealthy", s(&bench), "--threads", "1"])
        .args(["--forbidden", "3", "--shard", "{}/3", "-o"])
        .arg(format!("{}/stealthy-{{}}.jsonl", parts.display()))
        .args([":::", "0", "1", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let merged = tmp.path().join("merged.jsonl");
    let inputs: Vec<String> = (0..3)
        .map(|i| format!("{}/stealthy-{i}.jsonl", parts.display()))
        .collect();
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(inputs.iter().map(String::as_str));
    args.extend(["-o", s(&merged)]);
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    let one = tmp.path().join("one.jsonl");
    let o = run(&["stealthy", s(&bench), "--forbidden", "3", "-o", s(&one)]);
    assert!(o.status.success(), "{}", text(&o));
    let verdicts = |p: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| {
                let r: serde_json::Value = serde_json::from_str(l).unwrap();
                format!(
                    "{} {} {} {} {} {}",
                    r["instance"],
                    r["schedule"],
                    r["attacker"],
                    r["forbidden"],
                    r["secure"],
                    r["first_unknown_s"]
                )
            })
            .collect();
        v.sort();
        v
    };
    let (a, b) = (verdicts(&merged), verdicts(&one));
    assert_eq!(a.len(), 4 * 2 * 5 * 3);
    assert_eq!(a, b);
}
