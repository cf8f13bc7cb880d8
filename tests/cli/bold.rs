//! `hola bold` (issue 11, the bold attacker): the scenarios of SEMANTICS §7 on one instance,
//! their JSON and text summaries, and instance lookup.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::{benchmark_dir, run, s, text};
use serde_json::Value;

/// A benchmark folder with one generated instance `gen` (planned by hola).
fn generated_folder(d: &Path) -> PathBuf {
    super::generated_benchmark(d, &[("map_gen_ex1".into(), 12, 20, 8, 5)])
}

fn json(args: &[&str]) -> Value {
    let o = run(args);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).expect("hola bold --json prints JSON")
}

/// Checks what every `--json` document must satisfy, and returns its scenarios.
fn check_doc(v: &Value) -> Vec<Value> {
    let sc = v["scenarios"].as_array().expect("scenarios").clone();
    let h = v["horizon"].as_u64().unwrap() as usize;
    let sum = &v["summary"];
    assert_eq!(sum["scenarios"].as_u64().unwrap() as usize, sc.len());
    let reached = sc.iter().filter(|x| x["reached"] == true).count();
    let detected = sc.iter().filter(|x| !x["detected_at"].is_null()).count();
    let missed = sc
        .iter()
        .filter(|x| x["reached"] == true && x["detected_at"].is_null())
        .count();
    assert_eq!(sum["reached"].as_u64().unwrap() as usize, reached);
    assert_eq!(sum["detected"].as_u64().unwrap() as usize, detected);
    assert_eq!(sum["missed"].as_u64().unwrap() as usize, missed);
    for x in &sc {
        assert_eq!(x["walk"].as_array().unwrap().len(), h + 1, "{x}");
        assert_eq!(x["reached"] == true, !x["reached_at"].is_null(), "{x}");
        // a detection carries its reason, an undetected scenario none
        assert_eq!(
            x["detected_at"].is_null(),
            x["first_reason"].is_null(),
            "{x}"
        );
        assert_eq!(
            x["detected_at"].is_null(),
            x["first_anomalies"].as_array().unwrap().is_empty(),
            "{x}"
        );
    }
    sc
}

#[test]
fn bold_json_and_text_agree_on_a_generated_instance() {
    let d = tempfile::tempdir().unwrap();
    let bench = generated_folder(d.path());
    for detection in ["co-observation", "localization"] {
        let base = [
            "bold",
            s(&bench),
            "--instance",
            "gen_ex1",
            "--schedule",
            "(1,2)",
            "--detection",
            detection,
            "--attackers",
            "4",
            "--forbidden",
            "3",
        ];
        let mut with_json = base.to_vec();
        with_json.push("--json");
        let v = json(&with_json);
        assert_eq!(v["instance"], "map_gen_ex1");
        let sc = check_doc(&v);
        assert_eq!(sc.len(), 12);
        if detection == "localization" {
            // without co-observations only collisions and swaps detect
            for x in sc.iter().filter(|x| !x["detected_at"].is_null()) {
                let rule = x["first_anomalies"][0]["reason"]["rule"].as_str().unwrap();
                assert!(rule == "collision" || rule == "swap", "{x}");
            }
        }
        let mut with_lines = base.to_vec();
        with_lines.push("--scenarios");
        let o = run(&with_lines);
        assert!(o.status.success(), "{}", text(&o));
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        assert_eq!(
            out.lines().filter(|l| l.contains(" forbidden (")).count(),
            12,
            "{out}"
        );
        let reached = v["summary"]["reached"].as_u64().unwrap();
        assert!(
            out.contains(&format!("bold attack success: {reached}/12")),
            "{out}"
        );
        let missed = v["summary"]["missed"].as_u64().unwrap();
        assert_eq!(out.matches("  MISS").count() as u64, missed, "{out}");
    }
}

/// The 100 scenarios of SEMANTICS §7 on `agents10_ex17` under `(1,1)`: the first 10 robots
/// × the first 10 obstacles of the file, in both detection modes.
#[test]
fn bold_runs_the_hundred_scenarios_of_agents10_ex17() {
    let Some(dir) = benchmark_dir() else { return };
    let map = dir.join("maps/map_32by32_obst204_agents10_ex17.yaml");
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(&map).unwrap()).unwrap();
    let agents: Vec<String> = doc["agents"]
        .as_sequence()
        .unwrap()
        .iter()
        .take(10)
        .map(|a| a["name"].as_str().unwrap().to_string())
        .collect();
    let obstacles: Vec<[u64; 2]> = doc["map"]["obstacles"]
        .as_sequence()
        .unwrap()
        .iter()
        .take(10)
        .map(|o| [o[0].as_u64().unwrap(), o[1].as_u64().unwrap()])
        .collect();
    let want: BTreeSet<(String, [u64; 2])> = agents
        .iter()
        .flat_map(|a| obstacles.iter().map(move |o| (a.clone(), *o)))
        .collect();
    for detection in ["co-observation", "localization"] {
        let v = json(&[
            "bold",
            s(&dir),
            "--instance",
            "agents10_ex17",
            "--schedule",
            "(1,1)",
            "--detection",
            detection,
            "--json",
        ]);
        assert_eq!(v["instance"], "map_32by32_obst204_agents10_ex17");
        let sc = check_doc(&v);
        let got: BTreeSet<(String, [u64; 2])> = sc
            .iter()
            .map(|x| {
                let f = &x["forbidden_xy"];
                (
                    x["attacker_name"].as_str().unwrap().to_string(),
                    [f[0].as_u64().unwrap(), f[1].as_u64().unwrap()],
                )
            })
            .collect();
        assert_eq!(got, want, "{detection}");
        assert_eq!(sc.len(), 100);
    }
}

#[test]
fn bold_names_an_unknown_or_ambiguous_instance() {
    let d = tempfile::tempdir().unwrap();
    let bench = generated_folder(d.path());
    std::fs::copy(
        bench.join("maps/map_gen_ex1.yaml"),
        bench.join("maps/map_other_ex1.yaml"),
    )
    .unwrap();
    let o = run(&["bold", s(&bench), "--instance", "ex1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("ambiguous"), "{}", text(&o));
    let o = run(&["bold", s(&bench), "--instance", "nosuch"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no instance `nosuch`"), "{}", text(&o));
}
