//! Regression tests of the `hola` binary, one per fixed bug, each named after the bug it
//! pins (issue 10 unless said otherwise).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{hola, run, s, text, write, TINY};

/// A benchmark folder (`maps/`, `plans/`) of `n` generated instances, planned by hola.
fn bench_folder(d: &Path, n: usize, side: u32, robots: usize) -> PathBuf {
    let list: Vec<_> = (0..n)
        .map(|k| {
            (
                format!("inst{k:02}"),
                side,
                side * side / 8,
                robots,
                k as u64,
            )
        })
        .collect();
    super::generated_benchmark(d, &list)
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
    // Interrupt once the first records are there (mid-run).
    super::signal_once_written(&child, &out, Duration::from_secs(60), "-INT");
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
    for (flag, want) in [
        ("--quiet", "2 valid, 0 invalid, 1 unreadable"),
        ("--fail-fast", "not checked (--fail-fast)"),
    ] {
        let o = run(&["validate", "--benchmark", s(&bench), flag]);
        assert_eq!(o.status.code(), Some(1), "{flag}: {}", text(&o));
        assert!(text(&o).contains(want), "{flag}: {}", text(&o));
    }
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
        // Issue 20: an invalid plan is bad input (2) except under `validate`.
        (vec!["info", s(&inst), s(&jump)], 2),
        (vec!["info", s(&missing)], 2),
        (vec!["render", s(&inst), s(&jump), "-o", "/dev/null"], 2),
        (vec!["render", s(&missing), "-o", "/dev/null"], 2),
        (vec!["plan", s(&inst)], 0),
        (vec!["plan", s(&walled)], 1),
        (vec!["plan", s(&missing)], 2),
        (vec!["verify", "--scenario", s(&missing)], 2),
        (
            vec!["verify", "--instance", s(&inst), "--plan", s(&jump)],
            2,
        ),
        (vec!["exact", "--scenario", s(&missing)], 2),
        (vec!["exact", "--instance", s(&inst), "--plan", s(&jump)], 2),
        (vec!["announce", "--scenario", s(&missing)], 2),
        (
            vec!["announce", "--instance", s(&inst), "--plan", s(&jump)],
            2,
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
        plan_and_validate(&inst, &tmp.path().join(name), name);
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
        plan_and_validate(&inst, &tmp.path().join(format!("{name}.plan.yaml")), name);
    }
}

/// `hola plan INST -o PLAN` succeeds and `hola validate INST PLAN` accepts what it wrote
/// (`what` names the case in the failure message).
fn plan_and_validate(inst: &Path, plan: &Path, what: &str) {
    let o = run(&["plan", s(inst), "-o", s(plan)]);
    assert!(o.status.success(), "{what}: {}", text(&o));
    let o = run(&["validate", s(inst), s(plan)]);
    assert!(o.status.success(), "{what}: {}", text(&o));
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

/// Runs hola with `args` under a hard wall-clock limit (killed after `limit`), measuring its
/// peak resident memory with `/usr/bin/time` when that is present. Returns the output, the
/// elapsed time and the peak RSS in KiB (`None` without `/usr/bin/time`).
fn run_bounded(args: &[&str], limit: Duration) -> (std::process::Output, Duration, Option<u64>) {
    let timer = Path::new("/usr/bin/time");
    let mut cmd = if timer.is_file() {
        let mut c = Command::new(timer);
        c.arg("-f")
            .arg("HOLA_MAX_RSS_KB=%M")
            .arg(env!("CARGO_BIN_EXE_hola"));
        c
    } else {
        eprintln!("note: /usr/bin/time is absent: peak memory is not measured");
        hola()
    };
    let start = Instant::now();
    let mut child = cmd
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("hola runs");
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > limit {
            child.kill().ok();
            panic!("hola {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("output");
    let elapsed = start.elapsed();
    let rss = String::from_utf8_lossy(&out.stderr)
        .lines()
        .find_map(|l| l.strip_prefix("HOLA_MAX_RSS_KB=")?.trim().parse().ok());
    (out, elapsed, rss)
}

/// Item 6: `exact --time-limit 20` on the 100-robot benchmark plan (`agents100_ex0`,
/// forbidden `29,1`, attacker 0, `--times 0`) was still running after 198 s at 5.1 GB: the
/// budgets did not cover building the full encoding (about 22 GiB). Every exact engine now
/// finishes in seconds and far below 1 GB; an encoding above the memory limit is refused up
/// front as `Unknown` with the reason, naming `--max-memory`.
#[test]
fn exact_built_a_22_gib_encoding_beyond_its_time_limit() {
    let Some(dir) = super::benchmark_dir() else {
        return;
    };
    let name = "map_32by32_obst204_agents100_ex0.yaml";
    let (inst, plan) = (dir.join("maps").join(name), dir.join("plans").join(name));
    if !inst.is_file() || !plan.is_file() {
        eprintln!("skipped: {} is absent", inst.display());
        return;
    }
    let base = [
        "exact",
        "--instance",
        s(&inst),
        "--plan",
        s(&plan),
        "--forbidden",
        "29,1",
        "--attackers",
        "0",
        "--times",
        "0",
        "--time-limit",
        "20",
        "--format",
        "jsonl",
    ];
    let no_reductions = ["--no-truncation", "--no-relevance", "--no-tight-domains"];
    let runs: Vec<(&str, Vec<&str>, bool)> = vec![
        // (engine, extra flags, whether the (full) encoding must be refused up front)
        ("staged", vec![], false),
        ("staged", no_reductions.to_vec(), false),
        ("sat", vec![], true),
        ("sat", vec!["--max-memory", "1G"], true),
        ("sat-reduced", vec![], false),
        ("sat-reduced", no_reductions.to_vec(), true),
    ];
    for (engine, extra, refused) in runs {
        let mut args = base.to_vec();
        args.extend(["--engine", engine]);
        args.extend(extra.iter().copied());
        let (o, elapsed, rss) = run_bounded(&args, Duration::from_secs(60));
        eprintln!(
            "exact --engine {engine} {extra:?}: {:.2} s, max RSS {rss:?} KiB",
            elapsed.as_secs_f64()
        );
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{engine} {extra:?}: {}",
            text(&o)
        );
        if let Some(kb) = rss {
            assert!(kb < 1 << 20, "{engine} {extra:?}: {kb} KiB");
        }
        let stdout = String::from_utf8_lossy(&o.stdout);
        let recs: Vec<serde_json::Value> = stdout
            .lines()
            .map(|l| serde_json::from_str(l).expect("JSON lines"))
            .collect();
        assert_eq!(recs.len(), 1, "{engine}: {stdout}");
        let r = &recs[0];
        if refused {
            assert_eq!(r["verdict"], "unknown", "{engine} {extra:?}: {r}");
            let why = r["reason"].as_str().unwrap_or_default();
            assert!(
                why.contains("memory limit") && why.contains("--max-memory"),
                "{engine} {extra:?}: {why}"
            );
            // Refused before building: no SAT call, no formula.
            assert_eq!(r["sat_calls"], 0, "{r}");
            assert_eq!(r["vars"], 0, "{r}");
        } else {
            assert!(r["verdict"] != "unknown", "{engine} {extra:?}: {r}");
        }
    }
}

/// Item 6: a `--max-memory` too small for an encoding refused it up front, as `Unknown`
/// naming the limit and the flag, on every engine that builds one (no benchmark needed: the
/// built-in 5x5 scenario of `hola exact`).
#[test]
fn exact_ignored_the_memory_limit_while_building() {
    for engine in ["sat", "sat-reduced"] {
        let o = run(&[
            "exact",
            "--engine",
            engine,
            "--max-memory",
            "20K",
            "--threads",
            "1",
            "--format",
            "jsonl",
        ]);
        assert_eq!(o.status.code(), Some(1), "{engine}: {}", text(&o));
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        let mut refused = 0;
        for l in stdout.lines() {
            let r: serde_json::Value = serde_json::from_str(l).unwrap();
            if r["verdict"] == "unknown" {
                let why = r["reason"].as_str().unwrap();
                assert!(
                    why.contains("20.0 KiB") && why.contains("--max-memory"),
                    "{why}"
                );
                assert_eq!(r["sat_calls"], 0, "{r}");
                refused += 1;
            } else if engine == "sat" {
                // Decided: its encoding fitted and was built.
                assert!(r["vars"].as_u64().unwrap() > 0, "{r}");
            }
        }
        // The encoding of s = 0 (the longest window, the least announced) is the largest.
        assert!(refused > 0, "{engine}: {stdout}");
    }
    // A time limit of zero stops the decision, the encoding's building included.
    let o = run(&[
        "exact",
        "--engine",
        "sat",
        "--time-limit",
        "0",
        "--times",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("time limit"), "{}", text(&o));
}

/// Item 14: `--detection` was a hand-parsed string, cells were parsed twice, and Debug
/// names of library types leaked into output (`synthesized (PerRobot)`).
#[test]
fn detection_was_a_string_and_debug_names_leaked() {
    let o = run(&["exact", "--detection", "psychic"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("co-observation") && text(&o).contains("localization-only"),
        "{}",
        text(&o)
    );
    let o = run(&[
        "exact",
        "--detection",
        "localization",
        "--times",
        "0",
        "--format",
        "jsonl",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    for l in String::from_utf8_lossy(&o.stdout).lines() {
        let r: serde_json::Value = serde_json::from_str(l).unwrap();
        assert_eq!(r["detection"], "localization-only", "{r}");
        assert!(matches!(
            r["verdict"].as_str(),
            Some("secure" | "attack" | "unknown")
        ));
    }
    // One cell parser: the same message for every command that takes --forbidden.
    for cmd in ["verify", "exact", "render"] {
        let o = run(&[cmd, "--forbidden", "3"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", text(&o));
        assert!(text(&o).contains("X,Y"), "{cmd}: {}", text(&o));
    }
    // announce prints its mode by name.
    let tmp = tempfile::tempdir().unwrap();
    let (inst, plan) = super::generate(&tmp.path().join("g"), 5, 3, 3, 7);
    let grid = formats::lmrp::load_instance(&inst).unwrap().grid;
    let (x, y) = grid.obstacles()[0];
    let cell = format!("{x},{y}");
    let out = tmp.path().join("a.yaml");
    let o = run(&[
        "announce",
        "--instance",
        s(&inst),
        "--plan",
        s(&plan),
        "--forbidden",
        &cell,
        "-o",
        s(&out),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let all = text(&o) + &std::fs::read_to_string(&out).unwrap_or_default();
    assert!(all.contains("synthesized (per-robot)"), "{all}");
    assert!(!all.contains("PerRobot"), "{all}");
}

/// Item 15: scenario errors were strings rewritten after the fact (`robot #i:` replaced by
/// names, a `<plan>:` label stripped, a `<scenario>` sentinel relabelled). The typed rules
/// give the same messages: the scenario's file, the robot by name, the rule.
#[test]
fn scenario_errors_were_rewritten_strings() {
    let tmp = tempfile::tempdir().unwrap();
    // A corridor of 3 cells; robot `a` walks it while (1,0) is forbidden at t = 1, and its
    // horizons decrease.
    let scenario = "\
instance: {map: {dimensions: [3, 1], obstacles: []}, agents: [{name: a, start: [0, 0], goal: [2, 0]}]}
plan: {schedule: {a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]}}
schedule: {horizons: {a: [4, 2]}}
forbidden: [{x: 1, y: 0, from: 1, until: 1}]
horizon: 2
";
    let f = write(tmp.path(), "bad-scenario.yaml", scenario);
    let o = run(&["verify", "--scenario", s(&f)]);
    assert!(matches!(o.status.code(), Some(1 | 2)), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("bad-scenario.yaml"), "{t}");
    assert!(
        t.contains("schedule `custom`: robot `a`: h(1) = 2"),
        "the schedule rule with the robot's name: {t}"
    );
    assert!(
        t.contains("forbidden: robot `a`: planned motion on forbidden cell (1,0) at t = 1"),
        "{t}"
    );
    for leaked in ["<scenario>", "<plan>", "robot #0"] {
        assert!(!t.contains(leaked), "{leaked} in {t}");
    }
}

/// Item 5: `exact --horizon 100000000` took 4 GB and `check-certificate` ran for minutes
/// on a statement with horizon 10⁹. Both are refused up front, naming the limit.
#[test]
fn exact_and_check_certificate_ran_with_unbounded_horizons() {
    for h in ["100000000", "4294967296"] {
        let o = run(&["exact", "--horizon", h]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains("horizon"), "{}", text(&o));
    }
    let tmp = tempfile::tempdir().unwrap();
    let (_, files) = super::agent2_certificates(&tmp.path().join("certs"), "0");
    let f = &files[0];
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
    v["statement"]["horizon"] = serde_json::json!(1_000_000_000u64);
    let big = tmp.path().join("big.json");
    std::fs::write(&big, serde_json::to_string(&v).unwrap()).unwrap();
    let o = run(&["check-certificate", s(&big)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("exceeds"), "{}", text(&o));
}

/// Issue 17: the verify table's "unknown" column also counted the decisions that are
/// attacks. On the built-in default, `agent1` has 7 `Attack` decisions and no `Unknown`
/// (its JSON Lines say so); the table now shows them under "attack", and "unknown" counts
/// only `Unknown`, so that the columns add up to the decisions.
#[test]
fn verify_table_counted_attacks_as_unknown() {
    let jsonl = run(&["verify", "--attackers", "agent1", "--format", "jsonl"]);
    let verdicts: Vec<String> = String::from_utf8_lossy(&jsonl.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("JSON line");
            v["verdict"].as_str().expect("verdict").to_string()
        })
        .collect();
    let count = |w: &str| verdicts.iter().filter(|v| *v == w).count();
    let (secure, attack, unknown) = (count("secure"), count("attack"), count("unknown"));
    assert!(attack > 0, "the default scenario has attacks by agent1");
    let table = run(&["verify", "--attackers", "agent1"]);
    let out = String::from_utf8_lossy(&table.stdout).to_string();
    let header = out
        .lines()
        .find(|l| l.starts_with("robot"))
        .expect("header");
    assert!(
        header.contains("attack") && header.contains("unknown"),
        "{out}"
    );
    let row: Vec<&str> = out
        .lines()
        .find(|l| l.starts_with("agent1"))
        .expect("agent1's row")
        .split_whitespace()
        .collect();
    assert_eq!(
        row[1..5],
        [
            verdicts.len().to_string(),
            secure.to_string(),
            attack.to_string(),
            unknown.to_string()
        ],
        "{out}"
    );
}
