//! The replay of the public code's bold attacker (`simulation::reference_bold`) against the
//! public code's own output files in `../shared/reference-bold/`, attempt by attempt: at
//! least 98% of the attempts of every file agree on `dangerous` and `detected` under one
//! obstacle removal order fitted to that file (`order::fit_order`: the public code's order is
//! a `HashSet`'s, one per run), and the cell-order agreement is printed beside it. A control
//! replays one file with a switch off and must fall below. Skips (with a printed reason) when
//! the data is absent.

use std::path::{Path, PathBuf};

use formats::lmrp;
use hola_core::model::Detection;
use hola_core::sensor::SensorModel;
use instances::schedule::ScheduleSpec;
use simulation::reference_bold::output::PublicRun;
use simulation::reference_bold::{
    attempts_of, order::fit_order, replay_attempt, Announcements, ObstacleOrder, ReferenceSetup,
    ReferenceSimulator, ReplayTotals, Switch, Switches,
};

/// `$HOLA_SHARED`, else `../shared` beside the workspace.
fn shared() -> PathBuf {
    std::env::var_os("HOLA_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared")))
}

/// Instance, detection and schedule of an output file named
/// `INSTANCE_MODE_SCHEDULE.yaml` (see the folder's README).
fn settings(file: &Path) -> (String, Detection, ScheduleSpec) {
    let stem = file.file_stem().unwrap().to_str().unwrap();
    let (instance, rest) = match stem.find("_bold_") {
        Some(i) => (&stem[..i], &stem[i + "_bold_".len()..]),
        None => {
            let i = stem.find("_no-mitigation_").expect("a mode in the name");
            (&stem[..i], &stem[i + "_no-mitigation_".len()..])
        }
    };
    let detection = if stem.contains("_no-mitigation_") {
        Detection::LocalizationOnly
    } else {
        Detection::CoObservation
    };
    let schedule = if rest == "robust" {
        ScheduleSpec::Robust
    } else {
        let (kind, k) = rest.split_once('_').expect("kahead_K or kgrouped_K");
        let k: usize = k.parse().unwrap();
        match kind {
            "kahead" => ScheduleSpec::PK { p: 1, k },
            "kgrouped" => ScheduleSpec::PK { p: k, k },
            other => panic!("{stem}: unknown schedule kind {other}"),
        }
    };
    (instance.to_string(), detection, schedule)
}

/// Replays one output file with `switches`, fitting the obstacle order when `fit` (else in
/// cell order); returns the totals and the number of reversed pairs of the order.
fn replay(file: &Path, switches: Switches, fit: bool) -> (ReplayTotals, usize) {
    let (name, detection, spec) = settings(file);
    let bench = shared().join("benchmark");
    let inst = lmrp::load_instance(bench.join("maps").join(format!("{name}.yaml"))).unwrap();
    let named = lmrp::load_plan(bench.join("plans").join(format!("{name}.yaml"))).unwrap();
    let plan = hola_core::validate::validate(&inst, &named, &name).unwrap();
    let horizon = plan.makespan();
    let ann = Announcements::of_spec(&spec, &plan, horizon, switches).unwrap();
    let sim = ReferenceSimulator::new(ReferenceSetup {
        grid: &inst.grid,
        plan: &plan,
        announcements: &ann,
        sensor: SensorModel::VonNeumann,
        detection,
        horizon,
        switches,
        obstacle_order: ObstacleOrder::Cells,
    })
    .unwrap();
    let text = std::fs::read_to_string(file).unwrap();
    let public = PublicRun::parse(&text, &file.display().to_string()).unwrap();
    let jobs = attempts_of(&public, &inst).unwrap();
    let (rows, reversed) = if fit {
        let f = fit_order(&sim, &jobs, &public.attempts, 4).unwrap();
        (f.rows, f.order.reversed.len())
    } else {
        let rows = jobs
            .iter()
            .enumerate()
            .map(|(k, &job)| replay_attempt(&sim, k, &public.attempts[k], job).unwrap())
            .collect();
        (rows, 0)
    };
    assert_eq!(rows.len(), public.attempts.len());
    (ReplayTotals::of(&rows), reversed)
}

fn output_files() -> Option<Vec<PathBuf>> {
    let dir = shared().join("reference-bold");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    v.sort();
    (!v.is_empty() && shared().join("benchmark").is_dir()).then_some(v)
}

#[test]
fn the_replay_agrees_with_every_public_output_file_attempt_by_attempt() {
    let Some(files) = output_files() else {
        eprintln!(
            "skipped: no output files of the public code in {} (or no benchmark beside them)",
            shared().join("reference-bold").display()
        );
        return;
    };
    let mut failures = Vec::new();
    for f in &files {
        let (t, reversed) = replay(f, Switches::reference(), true);
        eprintln!(
            "{}: {}/{} agree under a fitted order ({reversed} reversed pairs), {}/{} in cell order; dangerous and undetected: public {}, replay {}",
            f.file_name().unwrap().to_string_lossy(),
            t.agreeing,
            t.attempts,
            t.agreeing_cell_order,
            t.attempts,
            t.public_dangerous_undetected,
            t.replay_dangerous_undetected
        );
        assert_eq!(t.attempts, 100, "{}", f.display());
        // the fit starts from the cell order and keeps only improvements
        assert!(t.agreeing >= t.agreeing_cell_order, "{t:?}");
        if t.agreement() < 0.98 {
            failures.push(f.display().to_string());
        }
    }
    assert!(failures.is_empty(), "below 98% agreement: {failures:?}");
}

#[test]
fn with_the_removal_bug_switched_off_the_replay_no_longer_agrees() {
    // the control: the same comparison can fail
    let Some(files) = output_files() else {
        eprintln!("skipped: no output files of the public code");
        return;
    };
    let Some(f) = files.iter().find(|f| {
        f.file_name().is_some_and(|n| {
            n.to_string_lossy()
                .contains("agents10_ex17_bold_kahead_001")
        })
    }) else {
        eprintln!("skipped: agents10_ex17_bold_kahead_001 is not among the output files");
        return;
    };
    // in cell order: fitting an order to 47 disagreeing attempts costs minutes
    let (t, _) = replay(
        f,
        Switches::reference().without(&[Switch::RemovalBug]),
        false,
    );
    eprintln!("removal-bug off: {}/{} agree", t.agreeing, t.attempts);
    assert!(t.agreement() < 0.98, "{t:?}");
}
