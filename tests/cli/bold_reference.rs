//! `hola bold --policy reference` (issue 18): bad policies and switches are usage errors
//! (exit 2) that list the valid names; a run on a generated instance prints the public code's
//! counts; `--replay` of a public output file prints one JSON line per attempt and the totals.

use std::path::{Path, PathBuf};

use super::{benchmark_dir, run, s, text};
use serde_json::Value;

/// `hola bold BENCH --instance INSTANCE EXTRA…`.
fn bold(bench: &Path, instance: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["bold", s(bench), "--instance", instance];
    args.extend_from_slice(extra);
    run(&args)
}

fn generated_folder(d: &Path) -> PathBuf {
    super::generated_benchmark(d, &[("map_gen_ex1".into(), 12, 20, 8, 5)])
}

#[test]
fn unknown_policies_and_switches_exit_2_and_list_the_valid_ones() {
    let d = tempfile::tempdir().unwrap();
    let bench = generated_folder(d.path());
    let o = bold(&bench, "gen_ex1", &["--policy", "bolder"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bolder") && err.contains("hola, reference"),
        "{err}"
    );
    let o = bold(
        &bench,
        "gen_ex1",
        &["--policy", "reference", "--off", "edge-wrap,wrap"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    for name in [
        "`wrap`",
        "edge-wrap",
        "removal-bug",
        "first-neighbour",
        "aggregation",
    ] {
        assert!(err.contains(name), "{name}: {err}");
    }
    // switches belong to the reference policy
    let o = bold(&bench, "gen_ex1", &["--off", "edge-wrap"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--policy reference"));
}

#[test]
fn the_reference_policy_runs_the_scenarios_and_counts_like_the_public_code() {
    let d = tempfile::tempdir().unwrap();
    let bench = generated_folder(d.path());
    let args = [
        "bold",
        s(&bench),
        "--instance",
        "gen_ex1",
        "--policy",
        "reference",
        "--json",
        "--attackers",
        "3",
        "--forbidden",
        "4",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["policy"], "reference");
    let sc = v["scenarios"].as_array().unwrap();
    let dangerous = sc.iter().filter(|x| x["dangerous"] == true).count();
    let du = sc
        .iter()
        .filter(|x| x["dangerous"] == true && x["detected"] == false)
        .count();
    assert_eq!(
        v["summary"]["attempts"].as_u64().unwrap() as usize,
        sc.len()
    );
    assert_eq!(
        v["summary"]["dangerous"].as_u64().unwrap() as usize,
        dangerous
    );
    assert_eq!(
        v["summary"]["dangerous_undetected"].as_u64().unwrap() as usize,
        du
    );
    for x in sc {
        let walk = x["walk"].as_array().unwrap();
        assert_eq!(
            walk.len(),
            x["ended_at"].as_u64().unwrap() as usize + 1,
            "{x}"
        );
        assert_eq!(x["detected"] == true, !x["detected_at"].is_null(), "{x}");
    }
    // deterministic, and a switch changes the label
    let again = run(&args);
    assert_eq!(o.stdout, again.stdout);
    let mut off = args.to_vec();
    off.extend(["--off", "removal-bug,edge-wrap"]);
    let v: Value = serde_json::from_slice(&run(&off).stdout).unwrap();
    assert_eq!(v["policy"], "reference-off:edge-wrap,removal-bug");
}

#[test]
fn replay_of_a_public_output_file_prints_attempts_and_totals() {
    let Some(bench) = benchmark_dir() else {
        eprintln!("skipped: no public benchmark");
        return;
    };
    let file =
        bench.join("../reference-bold/map_32by32_obst204_agents10_ex17_bold_kahead_001.yaml");
    if !file.is_file() {
        eprintln!("skipped: {} is absent", file.display());
        return;
    }
    let o = bold(
        &bench,
        "agents10_ex17",
        &[
            "--schedule",
            "(1,1)",
            "--policy",
            "reference",
            "--replay",
            s(&file),
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let lines: Vec<Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 101);
    let agreeing = lines[..100].iter().filter(|l| l["agree"] == true).count();
    let totals = &lines[100]["totals"];
    assert_eq!(totals["attempts"], 100);
    assert_eq!(totals["agreeing"].as_u64().unwrap() as usize, agreeing);
    assert!(lines[100]["agreement"].as_f64().unwrap() >= 0.98);
    // the default order is fitted to the file and says so; this file needs no reversal
    assert_eq!(lines[100]["order"], "fitted");
    assert_eq!(lines[100]["reversed_pairs"].as_array().unwrap().len(), 0);
    assert_eq!(lines[100]["cell_order_agreement"], lines[100]["agreement"]);
    // the wrong schedule for that file does not agree: exit 1
    let o = bold(
        &bench,
        "agents10_ex17",
        &[
            "--schedule",
            "(1,30)",
            "--policy",
            "reference",
            "--replay",
            s(&file),
            "--order",
            "cells",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let last: Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap();
    assert_eq!(last["order"], "cells");
    // an unknown order is a usage error naming the valid ones
    let o = bold(
        &bench,
        "agents10_ex17",
        &[
            "--policy",
            "reference",
            "--replay",
            s(&file),
            "--order",
            "any",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("fit") && err.contains("cells"), "{err}");
}
