//! Integration tests of the `hola` binary: the crate's one test binary (ripgrep-style),
//! with its modules under `tests/cli/`; [`regression`] holds one test per fixed bug, named
//! after it, and [`exact_at_scale`] runs `hola exact` on the public benchmark (issue 9).
//!
//! Tests that need the public benchmark (`../shared/benchmark`) skip with a printed reason
//! when it is absent; the others use instances that hola generates.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

use formats::lmrp;
use instances::Plan;

#[path = "cli/regression.rs"]
mod regression;

#[path = "cli/bold.rs"]
mod bold;

#[path = "cli/bold_reference.rs"]
mod bold_reference;

#[path = "cli/experiments.rs"]
mod experiments;

#[path = "cli/exact_at_scale.rs"]
mod exact_at_scale;

#[path = "cli/cross_check.rs"]
mod cross_check;

#[path = "cli/hostile.rs"]
mod hostile;

pub(crate) fn hola() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hola"))
}

pub(crate) fn run(args: &[&str]) -> Output {
    hola().args(args).output().expect("hola runs")
}

pub(crate) fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Waits until `path` has content (the child's first records), for at most `timeout`,
/// then sends `signal` (`"-INT"`, `"-KILL"`, ...) to `child`: a mid-run interruption.
pub(crate) fn signal_once_written(child: &Child, path: &Path, timeout: Duration, signal: &str) {
    let t = Instant::now();
    while std::fs::metadata(path).map_or(true, |m| m.len() == 0) && t.elapsed() < timeout {
        std::thread::sleep(Duration::from_millis(5));
    }
    let st = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
}

/// `hola generate` of a `side`×`side` random map with `obstacles` obstacles and `agents`
/// robots (seed `seed`), planned by hola: returns `PREFIX.yaml` and `PREFIX.plan.yaml`.
pub(crate) fn generate(
    prefix: &Path,
    side: u32,
    obstacles: u32,
    agents: usize,
    seed: u64,
) -> (PathBuf, PathBuf) {
    let (side, obstacles) = (side.to_string(), obstacles.to_string());
    let (agents, seed) = (agents.to_string(), seed.to_string());
    let o = run(&[
        "generate",
        "--width",
        &side,
        "--height",
        &side,
        "--obstacles",
        &obstacles,
        "--agents",
        &agents,
        "--seed",
        &seed,
        "--out",
        s(prefix),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let file = |ext: &str| PathBuf::from(format!("{}{ext}", prefix.display()));
    (file(".yaml"), file(".plan.yaml"))
}

/// A benchmark folder `DIR/bench` (`maps/`, `plans/`) of generated instances: per
/// `(name, side, obstacles, agents, seed)`, [`generate`]d and moved to `maps/NAME.yaml` and
/// `plans/NAME.yaml`.
pub(crate) fn generated_benchmark(
    dir: &Path,
    instances: &[(String, u32, u32, usize, u64)],
) -> PathBuf {
    let root = dir.join("bench");
    std::fs::create_dir_all(root.join("maps")).unwrap();
    std::fs::create_dir_all(root.join("plans")).unwrap();
    for (name, side, obstacles, agents, seed) in instances {
        let (inst, plan) = generate(&dir.join(name), *side, *obstacles, *agents, *seed);
        std::fs::rename(inst, root.join("maps").join(format!("{name}.yaml"))).unwrap();
        std::fs::rename(plan, root.join("plans").join(format!("{name}.yaml"))).unwrap();
    }
    root
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

pub(crate) fn benchmark_dir() -> Option<PathBuf> {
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
fn validate_accepts_every_benchmark_pair() {
    let Some(dir) = benchmark_dir() else { return };
    let o = run(&["validate", "--benchmark", s(&dir), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("100 valid, 0 invalid"), "{}", text(&o));
}

/// Acceptance (issue 2, item 3): a benchmark plan with one injected vertex conflict and one
/// injected swap is rejected with both violations named (robots, time, cell).
#[test]
fn validate_names_injected_vertex_conflict_and_swap() {
    let Some(dir) = benchmark_dir() else { return };
    let name = "map_32by32_obst204_agents20_ex13";
    let map = dir.join("maps").join(format!("{name}.yaml"));
    let inst = lmrp::load_instance(&map).unwrap();
    let named = lmrp::load_plan(dir.join("plans").join(format!("{name}.yaml"))).unwrap();
    let plan = hola_core::validate::validate(&inst, &named, "plan").unwrap();
    let len = plan.makespan() + 1;
    let mut bad: Plan = plan.padded(len);
    let g = &inst.grid;
    let xy = |c: instances::Cell| g.xy(c);
    // Vertex conflict: at t = 3, agent1 stands where agent0 stands.
    let tv = 3;
    let vcell = bad.paths[0][tv];
    bad.paths[1][tv] = vcell;
    // Swap: agent3 takes agent2's move u -> v backwards (v -> u) at the first t where agent2
    // moves after t = 5.
    let ts = (5..len - 1)
        .find(|&t| bad.paths[2][t] != bad.paths[2][t + 1])
        .expect("agent2 moves");
    let (u, v) = (bad.paths[2][ts], bad.paths[2][ts + 1]);
    bad.paths[3][ts] = v;
    bad.paths[3][ts + 1] = u;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("injected.yaml");
    std::fs::write(&path, lmrp::write_plan(&inst, &bad)).unwrap();
    let o = run(&["validate", s(&map), s(&path)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    let vline = out
        .lines()
        .find(|l| l.contains("vertex conflict") && l.contains("agent0") && l.contains("agent1"))
        .unwrap_or_else(|| panic!("no vertex conflict agent0/agent1 in:\n{out}"));
    let (vx, vy) = xy(vcell);
    assert!(
        vline.contains(&format!("t={tv}"))
            || vline.contains(&format!("t = {tv}"))
            || vline.contains(&format!("time {tv}")),
        "{vline}"
    );
    assert!(vline.contains(&format!("({vx},{vy})")), "{vline}");
    let sline = out
        .lines()
        .find(|l| l.contains("swap") && l.contains("agent2") && l.contains("agent3"))
        .unwrap_or_else(|| panic!("no swap agent2/agent3 in:\n{out}"));
    let ((ux, uy), (wx, wy)) = (xy(u), xy(v));
    assert!(
        sline.contains(&format!("({ux},{uy})")) && sline.contains(&format!("({wx},{wy})")),
        "{sline}"
    );
    assert!(sline.contains(&ts.to_string()), "{sline}");
}

/// Acceptance (issue 2, item 4): the 32x32/204/100 instance of seed 7 validates, and the
/// same seed gives byte-identical files.
#[test]
fn generate_is_deterministic_and_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for run_no in 0..2 {
        let prefix = tmp.path().join(format!("run{run_no}/g"));
        let o = run(&[
            "generate",
            "--width",
            "32",
            "--height",
            "32",
            "--obstacles",
            "204",
            "--agents",
            "100",
            "--seed",
            "7",
            "--out",
            s(&prefix),
            "--format",
            "lmrp,movingai,text",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        outs.push(prefix);
    }
    for suffix in [".yaml", ".plan.yaml", ".map", ".scen", ".plan.txt"] {
        let read = |p: &Path| std::fs::read(format!("{}{suffix}", p.display())).unwrap();
        assert_eq!(
            read(&outs[0]),
            read(&outs[1]),
            "{suffix} differs between runs"
        );
    }
    let p = outs[0].display().to_string();
    let o = run(&["validate", &format!("{p}.yaml"), &format!("{p}.plan.yaml")]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&[
        "validate",
        &format!("{p}.map"),
        &format!("{p}.plan.txt"),
        "--scen",
        &format!("{p}.scen"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read_to_string(format!("{p}.yaml"))
        .unwrap()
        .contains("seed 7"));
}

#[test]
fn info_without_arguments_describes_the_default_instance() {
    let o = run(&["info"]);
    assert!(o.status.success(), "{}", text(&o));
    let out = text(&o);
    assert!(out.contains("built-in default"), "{out}");
    assert!(out.contains("20 robots"), "{out}");
    assert!(out.contains("inter-observation"), "{out}");
    let o = run(&["info", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["robots"], 20);
    assert_eq!(v["per_robot"].as_array().unwrap().len(), 20);
}

#[test]
fn render_writes_an_svg_with_every_path() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m.svg");
    let o = run(&["render", "-o", s(&out), "--forbidden", "0,0"]);
    assert!(o.status.success(), "{}", text(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg"));
    assert_eq!(svg.matches("<polyline").count(), 20);
    assert!(svg.contains("forbidden (0,0)"));
}

/// Issue 10, item 12 and acceptance 4: `render --attack` draws a committed counterexample
/// frame by frame with the exact engine's walk, refuses an attacker without an attack, and
/// `-o FILE.png` writes a PNG (skipped without `rsvg-convert`).
#[test]
fn render_attack_draws_a_counterexample_frame_by_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cross-check/tests/regressions/paper-rule5-forced-move-per-robot.yaml");
    let out = tmp.path().join("m1.svg");
    let attack = |who: &str, out: &Path| {
        let mut cmd = hola();
        cmd.args(["render", "--scenario", s(&sc), "--attack", who]);
        cmd.args(["-o", s(out)]).output().expect("hola runs")
    };
    let o = attack("r2", &out);
    assert!(o.status.success(), "{}", text(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert_eq!(svg.matches(r#"class="frame""#).count(), 3, "t = 0, 1, 2");
    assert!(svg.contains("stealthy attack of r2 from s = 0"), "{svg}");
    assert!(svg.contains("forbidden cell: (1,2) always"), "{svg}");
    assert!(svg.contains("r1: h(0) = 3;"), "{svg}");
    // r0 has no attack in this scenario (the exact engine proves both decision times).
    let o = attack("r0", &out);
    let why = text(&o);
    assert_eq!(o.status.code(), Some(2), "{why}");
    assert!(why.contains("no stealthy attack of r0"), "{why}");
    let have_rsvg = Command::new("rsvg-convert")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_rsvg {
        eprintln!("skipped the PNG part: rsvg-convert is not installed");
        return;
    }
    let png = tmp.path().join("m1.png");
    let o = attack("r2@0", &png);
    assert!(o.status.success(), "{}", text(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"), "not a PNG");
}

pub(crate) fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

pub(crate) const TINY: &str = "map:\n  dimensions: [3, 2]\n  obstacles: [[1, 1]]\nagents:\n- name: a\n  start: [0, 0]\n  goal: [2, 0]\n";

/// Every kind of input that cannot be read or understood gives exit code 2 and an error
/// that names the file (a plan that names unknown robots is a finding, exit 1: see
/// `regression::exit_codes_differed_between_commands`).
#[test]
fn bad_input_exits_2_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cases: Vec<(PathBuf, Option<PathBuf>)> = vec![
        (write(d, "malformed.yaml", "map: [dimensions: {"), None),
        (
            write(
                d,
                "types.yaml",
                "map:\n  dimensions: [three, 2]\nagents: []\n",
            ),
            None,
        ),
        (write(d, "truncated.yaml", &TINY[..TINY.len() - 12]), None),
        (
            write(d, "negative.yaml", &TINY.replace("[2, 0]", "[-2, 0]")),
            None,
        ),
        (
            write(d, "outside.yaml", &TINY.replace("[2, 0]", "[7, 0]")),
            None,
        ),
        (
            write(d, "empty.yaml", &TINY.replace("[3, 2]", "[0, 2]")),
            None,
        ),
        (
            write(
                d,
                "dupstart.yaml",
                &format!("{TINY}- name: b\n  start: [0, 0]\n  goal: [0, 1]\n"),
            ),
            None,
        ),
        (
            write(
                d,
                "short.map",
                "type octile\nheight 2\nwidth 3\nmap\n...\n..\n",
            ),
            None,
        ),
        (
            write(d, "noagents.yaml", "map:\n  dimensions: [3, 2]\n"),
            None,
        ),
    ];
    let scen = write(
        d,
        "s.scen",
        "version 1\n0\tshort.map\t3\t2\t0\t0\t2\t0\t2\n",
    );
    for (instance, plan) in cases {
        let plan =
            plan.unwrap_or_else(|| write(d, "p.yaml", "schedule:\n  a:\n  - {x: 0, y: 0, t: 0}\n"));
        let mut args = vec!["validate", s(&instance), s(&plan)];
        if instance.extension().unwrap() == "map" {
            args.extend(["--scen", s(&scen)]);
        }
        let o = run(&args);
        let out = text(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {out}", instance.display());
        let fname = instance.file_name().unwrap().to_str().unwrap();
        assert!(out.contains(fname), "error does not name {fname}: {out}");
        assert!(!out.contains("panicked"), "{out}");
    }
}

/// `hola exact` and `hola check-certificate` end to end (issue 4, acceptance 1).
#[test]
fn exact_on_the_default_5x5_writes_certificates_that_check_and_tampering_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let have_rate = checker::find_rate().is_some();
    if !have_rate {
        eprintln!("partly skipped: `rate` is not installed, attack proofs are not checked");
    }
    let args = ["exact", "--format", "jsonl", "--certificate", d, "--proof"];
    let out = hola().args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recs: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(!recs.is_empty());
    let mut secure = None;
    for r in &recs {
        // The staged engine's trivial stage (forbidden cells out of reach) needs no round.
        assert!(r["rounds"].as_u64().unwrap() >= 1 || r["stage"] == "trivial");
        let v = r["verdict"].as_str().unwrap();
        assert!(["secure", "attack", "unknown"].contains(&v));
        let Some(cert) = r["certificate"].as_str() else {
            continue;
        };
        let chk = hola().args(["check-certificate", cert]).output().unwrap();
        // An attack's UNSAT claim that cannot be checked (no `rate`): not fully checked, 3.
        let want = if v == "attack" && !have_rate { 3 } else { 0 };
        assert_eq!(
            chk.status.code(),
            Some(want),
            "{}",
            String::from_utf8_lossy(&chk.stdout)
        );
        if v == "secure" && secure.is_none() {
            secure = Some(cert.to_string());
        }
        if v == "attack" {
            // A proof that cannot be run is neither accepted nor rejected: not fully
            // checked (exit 3), or 0 with --allow-unchecked (issue 20).
            let chk = hola()
                .args(["check-certificate", cert, "--rate", "/nonexistent/rate"])
                .output()
                .unwrap();
            assert_eq!(chk.status.code(), Some(3));
            let chk = hola()
                .args(["check-certificate", cert, "--rate", "/nonexistent/rate"])
                .arg("--allow-unchecked")
                .output()
                .unwrap();
            assert_eq!(chk.status.code(), Some(0));
        }
    }
    // Tamper with a secure certificate: move robot 0 of the first continuation far away.
    let cert = secure.expect("the default scenario has a secure (a, s)");
    let mut c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cert).unwrap()).unwrap();
    let conts = c["verdict"]["continuations"].as_array_mut().unwrap();
    if conts.is_empty() {
        conts.push(serde_json::json!([[[9, 9]]]));
    } else {
        let last = conts[0][0].as_array().unwrap().len() - 1;
        conts[0][0][last] = serde_json::json!([0, 0]);
        conts[0][0][last - 1] = serde_json::json!([4, 4]);
    }
    let bad = dir.path().join("tampered.json");
    std::fs::write(&bad, serde_json::to_string(&c).unwrap()).unwrap();
    let chk = hola()
        .args(["check-certificate", bad.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&chk.stdout);
    assert_eq!(chk.status.code(), Some(1), "{text}");
    assert!(text.contains("rejected"), "{text}");
}

/// Issue 3, acceptance 1: a scenario saved by `verify --save-scenario` replays the same
/// verdicts (attackers included), and `render --trace` draws the reachable sets of one
/// decision from it.
#[test]
fn verify_saved_scenario_replays_and_renders_a_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = tmp.path().join("sc.yaml");
    let verdicts = |o: &Output| -> Vec<(String, u64, String)> {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                (
                    v["attacker"].as_str().unwrap().to_string(),
                    v["s"].as_u64().unwrap(),
                    v["verdict"].as_str().unwrap().to_string(),
                )
            })
            .collect()
    };
    let first = run(&[
        "verify",
        "--attackers",
        "agent1,agent2",
        "--format",
        "jsonl",
        "--save-scenario",
        s(&sc),
    ]);
    // Exit code 1: some attacker is not certified (agent1 is not, in this scenario).
    assert!(
        matches!(first.status.code(), Some(0 | 1)),
        "{}",
        text(&first)
    );
    let replay = run(&["verify", "--scenario", s(&sc), "--format", "jsonl"]);
    assert_eq!(
        replay.status.code(),
        first.status.code(),
        "{}",
        text(&replay)
    );
    let (a, b) = (verdicts(&first), verdicts(&replay));
    assert!(!a.is_empty());
    assert_eq!(a, b);
    let svg = tmp.path().join("trace.svg");
    let trace = |spec: &str| {
        let mut cmd = hola();
        cmd.args(["render", "--scenario", s(&sc), "--trace", spec]);
        cmd.args(["-o", s(&svg)]).output().expect("hola runs")
    };
    let o = trace("agent1@0");
    assert!(o.status.success(), "{}", text(&o));
    let body = std::fs::read_to_string(&svg).unwrap();
    assert!(
        body.contains("attacker's possible cells"),
        "no attacker set in the legend"
    );
    assert!(
        body.contains("attacker agent1 at s = 0"),
        "no decision in the title"
    );
    let o = trace("nobody@0");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// `hola verify --attackers agent2 --times TIMES --certificate DIR` on the built-in
/// default: its output, and the certificate files it wrote (sorted, at least one).
pub(crate) fn agent2_certificates(dir: &Path, times: &str) -> (String, Vec<PathBuf>) {
    let o = run(&[
        "verify",
        "--attackers",
        "agent2",
        "--times",
        times,
        "--certificate",
        s(dir),
    ]);
    let out = text(&o);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{out}");
    // The certificates only (Attack certificates have their .cnf and .drat beside them).
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|f| f.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no certificate written: {out}");
    (out, files)
}

/// Issue 8, acceptance 1–2: `verify` uses the certified engine by default and says so; its
/// `--certificate` output is accepted by `check-certificate`, a tampered file is rejected;
/// the paper engine's output says that its verdicts are unchecked.
#[test]
fn verify_defaults_to_the_certified_engine_and_writes_checkable_certificates() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, files) = agent2_certificates(&tmp.path().join("certs"), "0..6");
    assert!(out.contains("engine certified (certified)"), "{out}");
    for f in &files {
        // `verify` writes Attack certificates with the DRAT proof of the checker's trusted
        // reduced query: checked completely (exit 0, issues 19 and 20).
        let attack = std::fs::read_to_string(f).unwrap().contains("\"attack\"");
        let c = run(&["check-certificate", s(f)]);
        if attack {
            assert_eq!(c.status.code(), Some(0), "{}", text(&c));
            assert!(text(&c).contains("DRAT proof verified"), "{}", text(&c));
            assert!(!out.contains("without a proof"), "{out}");
        } else {
            assert_eq!(c.status.code(), Some(0), "{}", text(&c));
            assert!(text(&c).contains("accepted"), "{}", text(&c));
        }
    }
    // Tamper: drop every continuation of a certificate that has some; it must be rejected.
    let mut tampered = false;
    for f in &files {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let Some(ys) = v["verdict"]["continuations"].as_array_mut() else {
            continue;
        };
        if ys.is_empty() {
            continue;
        }
        ys.clear();
        let bad = tmp.path().join("tampered.json");
        std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
        let c = run(&["check-certificate", s(&bad)]);
        if c.status.code() == Some(1) {
            assert!(text(&c).contains("rejected"), "{}", text(&c));
            tampered = true;
            break;
        }
    }
    assert!(tampered, "no certificate whose continuations matter");
    let o = run(&["verify", "--engine", "paper", "--attackers", "agent2"]);
    assert!(text(&o).contains("NOT checked"), "{}", text(&o));
    let o = run(&["verify", "--attackers", "agent2", "--format", "jsonl"]);
    let first: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().next().unwrap()).unwrap();
    for key in ["checked", "continuations", "rounds", "engine"] {
        assert!(first.get(key).is_some(), "no `{key}` in {first}");
    }
    assert_eq!(first["engine"], "certified");
}
