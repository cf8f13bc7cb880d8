//! Tests of the file formats: round trips, one test per bad-input class, and fuzzing of
//! every parser with random bytes and with mutations of valid files.

use super::{lmrp, movingai, plaintext};
use hola_core::cell::Cell;
use hola_core::error::Error;
use hola_core::grid::Grid;
use hola_core::model::Agent;
use hola_core::model::Instance;
use hola_core::model::NamedPlan;
use hola_core::model::Plan;
use proptest::prelude::*;

// ---------------------------------------------------------------- strategies

/// Small grids: sides 1..=6, about one cell in five blocked.
fn grid() -> impl Strategy<Value = Grid> {
    (1u32..=6, 1u32..=6).prop_flat_map(|(w, h)| {
        prop::collection::vec(prop::bool::weighted(0.2), (w * h) as usize).prop_map(move |bits| {
            let mut g = Grid::new(w, h);
            for (i, b) in bits.into_iter().enumerate() {
                if b {
                    g.set_blocked(Cell(i as u32), true);
                }
            }
            g
        })
    })
}

/// Names: mostly plain, sometimes arbitrary characters (quotes, controls, non-ASCII).
fn name() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z][a-z0-9_]{0,5}",
        prop::sample::select(vec![
            "yes", "No", "null", "true", "~", "1", "0x10", ".inf", "a: b", "#c", "-", "''", ""
        ])
        .prop_map(String::from),
        prop::collection::vec(any::<char>(), 0..5).prop_map(|v| v.into_iter().collect()),
    ]
}

/// Small valid instances: distinct free starts, distinct free goals, unique names.
fn instance() -> impl Strategy<Value = Instance> {
    grid().prop_flat_map(|g| {
        let free: Vec<Cell> = g.free().iter().collect();
        let max = free.len().min(4);
        (0..=max).prop_flat_map(move |n| {
            let g = g.clone();
            (
                prop::sample::subsequence(free.clone(), n).prop_shuffle(),
                prop::sample::subsequence(free.clone(), n).prop_shuffle(),
                prop::collection::vec(name(), n),
            )
                .prop_map(move |(starts, goals, names)| {
                    let mut seen = std::collections::HashSet::new();
                    let agents = starts
                        .into_iter()
                        .zip(goals)
                        .zip(names)
                        .enumerate()
                        .map(|(i, ((start, goal), name))| {
                            let name = if seen.insert(name.clone()) {
                                name
                            } else {
                                format!("r{i}")
                            };
                            seen.insert(name.clone());
                            Agent { name, start, goal }
                        })
                        .collect();
                    Instance {
                        grid: g.clone(),
                        agents,
                    }
                })
        })
    })
}

/// An instance with an (unchecked) plan: every path 1..=6 cells anywhere in the grid.
fn instance_and_plan() -> impl Strategy<Value = (Instance, Plan)> {
    instance().prop_flat_map(|inst| {
        let cells = inst.grid.num_cells() as u32;
        let n = inst.agents.len();
        (
            Just(inst),
            prop::collection::vec(prop::collection::vec((0..cells).prop_map(Cell), 1..=6), n)
                .prop_map(|paths| Plan { paths }),
        )
    })
}

/// Mutations of a valid file's bytes.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(prop::sample::Index, u8),
    Truncate(prop::sample::Index),
    DeleteLine(prop::sample::Index),
    DuplicateLine(prop::sample::Index),
    /// Replace a run of digits with a nasty number.
    Digits(prop::sample::Index, &'static str),
    Insert(prop::sample::Index, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let nasty = prop::sample::select(vec![
        "-1",
        "0",
        "4096",
        "4097",
        "99999999999999999999",
        "9223372036854775807",
        "-9223372036854775808",
        "1.5",
        "x",
        "",
    ]);
    let insert = prop::sample::select(vec![
        "\n",
        "\t",
        " ",
        ":",
        "- ",
        "[",
        "]",
        "{",
        "}",
        "(",
        ")",
        ",",
        "#",
        "\"",
        "'",
        "&a ",
        "*a",
        "!!python/tuple ",
        "@",
        "\u{0}",
        "é",
    ]);
    prop_oneof![
        (any::<prop::sample::Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        any::<prop::sample::Index>().prop_map(Mutation::Truncate),
        any::<prop::sample::Index>().prop_map(Mutation::DeleteLine),
        any::<prop::sample::Index>().prop_map(Mutation::DuplicateLine),
        (any::<prop::sample::Index>(), nasty).prop_map(|(i, s)| Mutation::Digits(i, s)),
        (any::<prop::sample::Index>(), insert).prop_map(|(i, s)| Mutation::Insert(i, s)),
    ]
}

fn mutate(text: &str, muts: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in muts {
        if b.is_empty() {
            break;
        }
        match m {
            Mutation::Flip(i, v) => {
                let i = i.index(b.len());
                b[i] = *v;
            }
            Mutation::Truncate(i) => b.truncate(i.index(b.len())),
            Mutation::DeleteLine(i) | Mutation::DuplicateLine(i) => {
                let s = String::from_utf8_lossy(&b).into_owned();
                let mut lines: Vec<&str> = s.split_inclusive('\n').collect();
                let k = i.index(lines.len());
                if matches!(m, Mutation::DeleteLine(_)) {
                    lines.remove(k);
                } else {
                    lines.insert(k, lines[k]);
                }
                b = lines.concat().into_bytes();
            }
            Mutation::Digits(i, s) => {
                let digits: Vec<usize> = (0..b.len()).filter(|&k| b[k].is_ascii_digit()).collect();
                if digits.is_empty() {
                    continue;
                }
                let start = digits[i.index(digits.len())];
                let end = (start..b.len())
                    .find(|&k| !b[k].is_ascii_digit())
                    .unwrap_or(b.len());
                b.splice(start..end, s.bytes());
            }
            Mutation::Insert(i, s) => {
                let k = i.index(b.len() + 1);
                b.splice(k..k, s.bytes());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// An error must name the file label (and never be an I/O error for in-memory text).
fn names_file(e: &Error, label: &str) -> bool {
    !matches!(e, Error::Io { .. }) && e.to_string().contains(label)
}

/// The text of an error, asserting it names `label` and a line.
fn err_text<T: std::fmt::Debug>(r: hola_core::error::Result<T>, label: &str) -> String {
    let e = r.expect_err("expected an error");
    let s = e.to_string();
    assert!(
        s.contains(label),
        "error does not name the file {label}: {s}"
    );
    let has_line = match &e {
        Error::Parse { place, .. } => place.line.is_some(),
        Error::Invalid { messages, .. } => messages.iter().all(|m| m.starts_with("line ")),
        _ => false,
    };
    assert!(has_line, "error does not name a line: {s}");
    s
}

/// Asserts that `r` is an error whose text contains every one of `parts`.
fn assert_err_contains<T: std::fmt::Debug>(r: hola_core::error::Result<T>, parts: &[&str]) {
    let s = r.expect_err("expected an error").to_string();
    for p in parts {
        assert!(s.contains(p), "error does not contain `{p}`: {s}");
    }
}

/// The error of reading [`SMALL`] with `from` replaced by `to`, as file `label`.
fn small_error(from: &str, to: &str, label: &str) -> Error {
    lmrp::read_instance(&SMALL.replace(from, to), label).unwrap_err()
}

/// [`err_text`] of reading [`SMALL`] with `from` replaced by `to`, as file `label`.
fn small_err_text(from: &str, to: &str, label: &str) -> String {
    err_text(lmrp::read_instance(&SMALL.replace(from, to), label), label)
}

fn line_of(e: &Error) -> Option<usize> {
    match e {
        Error::Parse { place, .. } => place.line,
        _ => None,
    }
}

fn strip_lines(mut p: NamedPlan) -> NamedPlan {
    for path in &mut p.paths {
        path.line = None;
    }
    p
}

const SMALL: &str = "\
map:
  dimensions: [4, 3]
  obstacles:
  - [1, 1]
  - [2, 1]
agents:
- name: agent0
  start: [0, 0]
  goal: [3, 2]
- name: agent1
  start: [3, 0]
  goal: [0, 2]
";

const SMALL_PLAN: &str = "\
statistics:
  cost: 4
  makespan: 2
  runtime: 0.25
  highLevelExpanded: 1
  lowLevelExpanded: 7
schedule:
  agent0:
    - x: 0
      y: 0
      t: 0
    - x: 1
      y: 0
      t: 1
  agent1:
    - x: 3
      y: 0
      t: 0
";

const SMALL_MAP: &str = "type octile\nheight 2\nwidth 3\nmap\n..@\nGTS\n";

const SMALL_SCEN: &str =
    "version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t3\n1\ttiny.map\t3\t2\t1\t0\t0\t1\t2.5\n";

fn cases(n: u32) -> ProptestConfig {
    ProptestConfig {
        // PROPTEST_CASES overrides the moderate default for a longer soak.
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(n),
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------- lmrp: examples

#[test]
fn lmrp_reads_small_instance() {
    let i = lmrp::read_instance(SMALL, "small.yaml").unwrap();
    assert_eq!((i.grid.width(), i.grid.height()), (4, 3));
    assert_eq!(i.grid.obstacles(), vec![(1, 1), (2, 1)]);
    assert_eq!(i.agents.len(), 2);
    assert_eq!(i.agents[1].name, "agent1");
    assert_eq!(i.grid.xy(i.agents[1].start), (3, 0));
    assert_eq!(i.grid.xy(i.agents[1].goal), (0, 2));
}

#[test]
fn lmrp_accepts_python_tuples_and_flow_style() {
    let text =
        "map: {dimensions: !!python/tuple [4, 3], obstacles: [!!python/tuple [1, 1], [2, 1]]}\n\
                agents: [{name: a, start: [0, 0], goal: !!python/tuple [3, 2]}]\n";
    let i = lmrp::read_instance(text, "t.yaml").unwrap();
    assert_eq!(i.grid.obstacles(), vec![(1, 1), (2, 1)]);
    assert_eq!(i.grid.xy(i.agents[0].goal), (3, 2));
}

#[test]
fn lmrp_reads_plan_with_lines_and_statistics() {
    let p = lmrp::read_plan(SMALL_PLAN, "plan.yaml").unwrap();
    assert_eq!(p.paths.len(), 2);
    assert_eq!(p.paths[0].name, "agent0");
    assert_eq!(p.paths[0].line, Some(8));
    assert_eq!(p.paths[1].line, Some(15));
    assert_eq!(p.paths[0].steps.len(), 2);
    assert_eq!((p.paths[0].steps[1].x, p.paths[0].steps[1].t), (1, 1));
    let doc: lmrp::PlanDoc = serde_yaml_ng::from_str(SMALL_PLAN).unwrap();
    assert_eq!(doc.statistics.cost, Some(4));
    assert_eq!(doc.statistics.runtime, Some(0.25));
    assert_eq!(doc.statistics.high_level_expanded, Some(1));
    assert_eq!(doc.statistics.low_level_expanded, Some(7));
}

#[test]
fn lmrp_plan_statistics_optional_and_negative_t_kept() {
    let p = lmrp::read_plan("schedule:\n  a:\n    - {x: -3, y: 2, t: -1}\n", "p.yaml").unwrap();
    assert_eq!(p.paths[0].steps[0].t, -1);
    assert_eq!(p.paths[0].steps[0].x, -3);
    assert_eq!(p.paths[0].line, Some(2));
    let empty = lmrp::read_plan("schedule: {}\n", "p.yaml").unwrap();
    assert!(empty.paths.is_empty());
}

// ---------------------------------------------------------------- lmrp: bad inputs

#[test]
fn lmrp_malformed_yaml_names_line() {
    let r = lmrp::read_instance("map:\n  dimensions: [4, 3\nagents: []\n", "bad.yaml");
    let s = err_text(r, "bad.yaml");
    assert!(s.contains("bad.yaml:"), "{s}");
}

#[test]
fn lmrp_wrong_type_names_line_and_column() {
    let e = small_error("dimensions: [4, 3]", "dimensions: [four, 3]", "wt.yaml");
    assert_eq!(line_of(&e), Some(2), "{e}");
    assert!(e.to_string().contains("wt.yaml:2:"), "{e}");
}

#[test]
fn lmrp_truncated_file_is_an_error_with_line() {
    // Cut inside the agents list: `goal` of agent1 missing.
    let cut = &SMALL[..SMALL.find("  goal: [0, 2]").unwrap()];
    err_text(lmrp::read_instance(cut, "trunc.yaml"), "trunc.yaml");
    // Cut after `map:` only: `agents` defaults to empty but dimensions are missing.
    err_text(lmrp::read_instance("map:\n", "trunc.yaml"), "trunc.yaml");
    err_text(lmrp::read_instance("", "empty.yaml"), "empty.yaml");
    let plan_cut = &SMALL_PLAN[..SMALL_PLAN.len() - 8];
    err_text(
        lmrp::read_plan(plan_cut, "trunc_plan.yaml"),
        "trunc_plan.yaml",
    );
}

#[test]
fn lmrp_negative_coordinate_names_line() {
    let e = small_error("start: [3, 0]", "start: [-1, 0]", "neg.yaml");
    assert_eq!(line_of(&e), Some(11), "{e}");
    let e = small_error("- [2, 1]", "- [2, -1]", "neg.yaml");
    assert_eq!(line_of(&e), Some(5), "{e}");
}

#[test]
fn lmrp_out_of_range_coordinates_name_line_and_robot() {
    let s = small_err_text("goal: [0, 2]", "goal: [0, 3]", "oor.yaml");
    assert!(
        s.contains("line 10: robot `agent1`: goal (0,3) is outside the 4x3 grid"),
        "{s}"
    );
    let s = small_err_text("- [2, 1]", "- [4, 1]", "oor.yaml");
    assert!(s.contains("line 5: obstacle #1 (4,1)"), "{s}");
    let e = small_error(
        "start: [3, 0]",
        "start: [99999999999999999999, 0]",
        "big.yaml",
    );
    assert_eq!(line_of(&e), Some(11), "{e}");
}

#[test]
fn lmrp_empty_map_rejected() {
    let s = small_err_text("dimensions: [4, 3]", "dimensions: [0, 3]", "empty.yaml");
    assert!(s.contains("line 2:") && s.contains("empty"), "{s}");
    let s = small_err_text("dimensions: [4, 3]", "dimensions: [4097, 3]", "huge.yaml");
    assert!(s.contains("4096"), "{s}");
    small_err_text("dimensions: [4, 3]", "dimensions: [4]", "short.yaml");
}

#[test]
fn lmrp_duplicate_starts_goals_names_rejected() {
    let s = small_err_text("start: [3, 0]", "start: [0, 0]", "dup.yaml");
    assert!(
        s.contains("line 10: robot `agent1`") && s.contains("agent0"),
        "{s}"
    );
    let s = small_err_text("goal: [0, 2]", "goal: [3, 2]", "dup.yaml");
    assert!(s.contains("goal (3,2)"), "{s}");
    let s = small_err_text("name: agent1", "name: agent0", "dupname.yaml");
    assert!(
        s.contains("line 10:") && s.contains("duplicate robot name"),
        "{s}"
    );
}

#[test]
fn lmrp_start_on_obstacle_rejected() {
    let s = small_err_text("start: [3, 0]", "start: [1, 1]", "obst.yaml");
    assert!(s.contains("obstacle") && s.contains("agent1"), "{s}");
}

#[test]
fn lmrp_instance_from_doc_without_text_has_no_lines_but_names_robot() {
    let mut doc = lmrp::instance_to_doc(&lmrp::read_instance(SMALL, "s").unwrap());
    doc.agents[0].goal = [9, 9];
    assert_err_contains(
        lmrp::instance_from_doc(&doc, "scenario.yaml"),
        &["scenario.yaml", "robot `agent0`: goal (9,9)"],
    );
}

#[test]
fn lmrp_plan_bad_inputs() {
    let s = err_text(lmrp::read_plan("schedule: 5\n", "p.yaml"), "p.yaml");
    assert!(s.contains("p.yaml:1"), "{s}");
    let text = SMALL_PLAN.replace("agent1:", "agent0:");
    let e = lmrp::read_plan(&text, "dup.yaml").unwrap_err();
    assert!(e.to_string().contains("appears twice"), "{e}");
    assert!(line_of(&e).is_some_and(|l| l >= 15), "{e}");
    let text = SMALL_PLAN.replace("x: 1\n", "x: 1e400\n");
    err_text(lmrp::read_plan(&text, "f.yaml"), "f.yaml");
    let text = SMALL_PLAN.replace("t: 1\n", "t: 99999999999999999999\n");
    let e = lmrp::read_plan(&text, "big.yaml").unwrap_err();
    assert_eq!(line_of(&e), Some(14), "{e}");
    err_text(
        lmrp::read_plan("statistics: {cost: 1}\n", "nosched.yaml"),
        "nosched.yaml",
    );
}

#[test]
fn lmrp_load_missing_file_is_io_error() {
    let e = lmrp::load_instance("/nonexistent/hola/x.yaml").unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert!(e.to_string().contains("/nonexistent/hola/x.yaml"));
    assert!(matches!(
        lmrp::load_plan("/nonexistent/hola/p.yaml"),
        Err(Error::Io { .. })
    ));
}

// ---------------------------------------------------------------- movingai: examples and bad inputs

#[test]
fn movingai_reads_small_map_and_scen() {
    let g = movingai::read_map(SMALL_MAP, "tiny.map").unwrap();
    assert_eq!((g.width(), g.height()), (3, 2));
    assert_eq!(g.obstacles(), vec![(2, 0), (1, 1)]);
    let e = movingai::read_scen(SMALL_SCEN, "tiny.scen").unwrap();
    assert_eq!(e.len(), 2);
    assert_eq!(
        (e[1].line, e[1].start, e[1].goal, e[1].optimal),
        (3, (1, 0), (0, 1), 2.5)
    );
    let i = movingai::instance_from_scen(&g, &e, 2, "tiny.scen").unwrap();
    assert_eq!(i.agents[1].name, "agent1");
    assert_eq!(g.xy(i.agents[0].goal), (2, 1));
    let one = movingai::instance_from_scen(&g, &e, 1, "tiny.scen").unwrap();
    assert_eq!(one.agents.len(), 1);
}

#[test]
fn movingai_header_in_any_order_and_crlf() {
    let text = "type octile\r\nwidth 3\r\nheight 2\r\nmap\r\n..@\r\nGTS\r\n\r\n";
    let g = movingai::read_map(text, "crlf.map").unwrap();
    assert_eq!(g, movingai::read_map(SMALL_MAP, "tiny.map").unwrap());
}

#[test]
fn movingai_short_and_long_rows_name_line() {
    let e = movingai::read_map(&SMALL_MAP.replace("GTS", "GT"), "short.map").unwrap_err();
    assert_eq!(line_of(&e), Some(6), "{e}");
    assert!(e.to_string().contains("short.map:6"), "{e}");
    let e = movingai::read_map(&SMALL_MAP.replace("..@", "..@."), "long.map").unwrap_err();
    assert_eq!(line_of(&e), Some(5), "{e}");
}

#[test]
fn movingai_missing_and_extra_rows_name_line() {
    let e = movingai::read_map(
        "type octile\nheight 3\nwidth 3\nmap\n..@\nGTS\n",
        "miss.map",
    )
    .unwrap_err();
    assert_eq!(line_of(&e), Some(7), "{e}");
    let e = movingai::read_map(&format!("{SMALL_MAP}...\n"), "extra.map").unwrap_err();
    assert_eq!(line_of(&e), Some(7), "{e}");
}

#[test]
fn movingai_unknown_char_names_line_and_column() {
    let e = movingai::read_map(&SMALL_MAP.replace("GTS", "GxS"), "char.map").unwrap_err();
    match &e {
        Error::Parse { place, .. } => assert_eq!((place.line, place.column), (Some(6), Some(2))),
        _ => panic!("{e}"),
    }
    assert!(e.to_string().contains("char.map:6:2"), "{e}");
}

#[test]
fn movingai_bad_headers() {
    for (text, line) in [
        ("", 1),
        ("type octile\n", 1),
        ("type octile\nheight 0\nwidth 3\nmap\n", 2),
        ("type octile\nheight 2\nwidth 5000\nmap\n", 3),
        ("type octile\nheight -2\nwidth 3\nmap\n", 2),
        ("type octile\nheight 2\nheight 2\nwidth 3\nmap\n", 3),
        ("height 2\nwidth 3\nmap\n..@\nGTS\n", 3),
        ("type octile\nheight 2\ndepth 3\nmap\n", 3),
    ] {
        let e = movingai::read_map(text, "h.map").unwrap_err();
        assert_eq!(line_of(&e), Some(line), "{text:?}: {e}");
        assert!(names_file(&e, "h.map"));
    }
}

#[test]
fn movingai_scen_mismatch_rejected() {
    let g = movingai::read_map(SMALL_MAP, "tiny.map").unwrap();
    let bad = SMALL_SCEN.replace("tiny.map\t3\t2\t1", "tiny.map\t4\t2\t1");
    let e = movingai::read_scen(&bad, "m.scen").unwrap();
    let s = err_text(movingai::instance_from_scen(&g, &e, 2, "m.scen"), "m.scen");
    assert!(s.contains("line 3: agent1") && s.contains("4x2"), "{s}");
    // Start on an obstacle.
    let bad = SMALL_SCEN.replace("\t2\t1\t0\t0\t1", "\t2\t2\t0\t0\t1");
    let e = movingai::read_scen(&bad, "o.scen").unwrap();
    let s = err_text(movingai::instance_from_scen(&g, &e, 2, "o.scen"), "o.scen");
    assert!(s.contains("line 3:") && s.contains("obstacle"), "{s}");
    // Outside.
    let bad = SMALL_SCEN.replace("\t2\t1\t3\n", "\t7\t1\t3\n");
    let e = movingai::read_scen(&bad, "x.scen").unwrap();
    let s = err_text(movingai::instance_from_scen(&g, &e, 1, "x.scen"), "x.scen");
    assert!(s.contains("line 2: agent0: goal (7,1) is outside"), "{s}");
    // Duplicate goals.
    let bad = SMALL_SCEN.replace("\t0\t1\t2.5", "\t2\t1\t2.5");
    let e = movingai::read_scen(&bad, "d.scen").unwrap();
    let s = err_text(movingai::instance_from_scen(&g, &e, 2, "d.scen"), "d.scen");
    assert!(s.contains("line 3:") && s.contains("agent0"), "{s}");
    // Too few agents.
    let e = movingai::read_scen(SMALL_SCEN, "few.scen").unwrap();
    assert_err_contains(
        movingai::instance_from_scen(&g, &e, 3, "few.scen"),
        &["few.scen", "2 agents, 3 requested"],
    );
}

#[test]
fn movingai_scen_syntax_errors_name_line_and_column() {
    let e = movingai::read_scen("versio 1\n", "v.scen").unwrap_err();
    assert_eq!(line_of(&e), Some(1), "{e}");
    let e = movingai::read_scen(&SMALL_SCEN.replace("\t2.5", ""), "f.scen").unwrap_err();
    assert_eq!(line_of(&e), Some(3), "{e}");
    let e = movingai::read_scen(
        &SMALL_SCEN.replace("\t1\t0\t0\t1", "\t-1\t0\t0\t1"),
        "n.scen",
    )
    .unwrap_err();
    match &e {
        Error::Parse { place, .. } => assert_eq!((place.line, place.column), (Some(3), Some(16))),
        _ => panic!("{e}"),
    }
    let e = movingai::read_scen(&SMALL_SCEN.replace("2.5", "inf"), "i.scen").unwrap_err();
    assert_eq!(line_of(&e), Some(3), "{e}");
    // Space-separated lines are accepted.
    let spaced = SMALL_SCEN.replace('\t', " ");
    let a = movingai::read_scen(&spaced, "s.scen").unwrap();
    assert_eq!(a, movingai::read_scen(SMALL_SCEN, "s.scen").unwrap());
}

// ---------------------------------------------------------------- plaintext

#[test]
fn plaintext_example_and_errors() {
    let i = lmrp::read_instance(SMALL, "small.yaml").unwrap();
    let text = "# c\n(0,0) (3,0)\n\n( 1 , 0 )  (3,0)\n";
    let p = plaintext::read_plan(text, "p.txt", &i).unwrap();
    assert_eq!(
        p.paths[0],
        vec![i.grid.cell(0, 0).unwrap(), i.grid.cell(1, 0).unwrap()]
    );
    assert_eq!(p.paths[1].len(), 2);
    let e = plaintext::read_plan("(0,0)\n", "c.txt", &i).unwrap_err();
    assert!(e.to_string().contains("c.txt:1"), "{e}");
    let e = plaintext::read_plan("(0,0) (3,x)\n", "g.txt", &i).unwrap_err();
    match &e {
        Error::Parse { place, .. } => assert_eq!((place.line, place.column), (Some(1), Some(10))),
        _ => panic!("{e}"),
    }
    let s = err_text(
        plaintext::read_plan("(0,0) (3,0)\n(0,0) (4,-1)\n", "o.txt", &i),
        "o.txt",
    );
    assert!(
        s.contains("line 2, column 7: time step 1: robot `agent1` at (4,-1)"),
        "{s}"
    );
    err_text(
        plaintext::read_plan("# only a comment\n", "e.txt", &i),
        "e.txt",
    );
    let e = plaintext::read_plan("(0,99999999999999999999) (3,0)\n", "b.txt", &i).unwrap_err();
    assert_eq!(line_of(&e), Some(1), "{e}");
}

// ---------------------------------------------------------------- round trips

proptest! {
    #![proptest_config(cases(256))]

    #[test]
    fn lmrp_instance_round_trips(inst in instance()) {
        let text = lmrp::write_instance(&inst);
        let back = lmrp::read_instance(&text, "rt.yaml");
        prop_assert_eq!(back.as_ref().ok(), Some(&inst), "{}\n{:?}", text, back);
        // The serde form too (as embedded in scenario files).
        let doc = lmrp::instance_to_doc(&inst);
        let yaml = serde_yaml_ng::to_string(&doc).unwrap();
        let doc2: lmrp::InstanceDoc = serde_yaml_ng::from_str(&yaml).unwrap();
        prop_assert_eq!(&doc2, &doc);
        prop_assert_eq!(lmrp::instance_from_doc(&doc2, "rt").ok(), Some(inst));
    }

    #[test]
    fn lmrp_plan_round_trips((inst, plan) in instance_and_plan()) {
        let text = lmrp::write_plan(&inst, &plan);
        let back = lmrp::read_plan(&text, "rt.yaml").unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for p in &back.paths {
            // Each path's line is the line of its key.
            let l = p.line.expect("block-style file has lines");
            let key = lines[l - 1].trim();
            let key = key.strip_suffix(": []").or(key.strip_suffix(':')).unwrap();
            prop_assert_eq!(serde_yaml_ng::from_str::<String>(key).unwrap(), p.name.clone());
        }
        prop_assert_eq!(strip_lines(back), NamedPlan::from_plan(&inst, &plan));
        let doc = lmrp::plan_to_doc(&inst, &plan);
        prop_assert_eq!(doc.statistics.makespan, Some(plan.makespan() as u64));
        let yaml = serde_yaml_ng::to_string(&doc).unwrap();
        let doc2: lmrp::PlanDoc = serde_yaml_ng::from_str(&yaml).unwrap();
        prop_assert_eq!(&doc2, &doc);
        prop_assert_eq!(lmrp::plan_doc_to_named(&doc2), NamedPlan::from_plan(&inst, &plan));
    }

    #[test]
    fn movingai_map_round_trips(g in grid()) {
        let text = movingai::write_map(&g);
        prop_assert_eq!(movingai::read_map(&text, "rt.map").ok(), Some(g));
    }

    #[test]
    fn movingai_scen_round_trips(inst in instance(), map in "[a-z]([a-z/. ]{0,8}[a-z])?") {
        let entries = movingai::scen_from_instance(&inst, &map);
        let text = movingai::write_scen(&entries);
        let back = movingai::read_scen(&text, "rt.scen").unwrap();
        prop_assert_eq!(&back, &entries);
        let n = inst.agents.len();
        let rebuilt = movingai::instance_from_scen(&inst.grid, &back, n, "rt.scen").unwrap();
        prop_assert_eq!(&rebuilt.grid, &inst.grid);
        for (k, (a, b)) in rebuilt.agents.iter().zip(&inst.agents).enumerate() {
            prop_assert_eq!(&a.name, &format!("agent{k}"));
            prop_assert_eq!((a.start, a.goal), (b.start, b.goal));
        }
        prop_assert_eq!(rebuilt.agents.len(), n);
    }

    #[test]
    fn plaintext_round_trips((inst, plan) in instance_and_plan()) {
        let text = plaintext::write_plan(&inst, &plan);
        let back = plaintext::read_plan(&text, "rt.txt", &inst).unwrap();
        prop_assert_eq!(back, plan.padded(plan.makespan() + 1));
    }
}

// ---------------------------------------------------------------- fuzzing

/// Random bytes, or a mutated valid file of each format, as text.
fn fuzz_text(valid: impl Strategy<Value = String>) -> impl Strategy<Value = String> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..200)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        (valid, prop::collection::vec(mutation(), 1..5)).prop_map(|(t, m)| mutate(&t, &m)),
    ]
}

proptest! {
    #![proptest_config(cases(256))]

    #[test]
    fn fuzz_lmrp_instance_never_panics(text in fuzz_text(instance().prop_map(|i| lmrp::write_instance(&i)))) {
        if let Err(e) = lmrp::read_instance(&text, "fuzz.yaml") {
            prop_assert!(names_file(&e, "fuzz.yaml"), "{}", e);
        }
    }

    #[test]
    fn fuzz_lmrp_plan_never_panics(text in fuzz_text(instance_and_plan().prop_map(|(i, p)| lmrp::write_plan(&i, &p)))) {
        if let Err(e) = lmrp::read_plan(&text, "fuzz.yaml") {
            prop_assert!(names_file(&e, "fuzz.yaml"), "{}", e);
        }
    }

    #[test]
    fn fuzz_movingai_map_never_panics(text in fuzz_text(grid().prop_map(|g| movingai::write_map(&g)))) {
        if let Err(e) = movingai::read_map(&text, "fuzz.map") {
            prop_assert!(names_file(&e, "fuzz.map"), "{}", e);
        }
    }

    #[test]
    fn fuzz_movingai_scen_never_panics(
        (inst, text) in instance().prop_flat_map(|i| {
            let t = movingai::write_scen(&movingai::scen_from_instance(&i, "m.map"));
            (Just(i), fuzz_text(Just(t)))
        }),
        n in 0usize..5,
    ) {
        match movingai::read_scen(&text, "fuzz.scen") {
            Ok(entries) => {
                if let Err(e) = movingai::instance_from_scen(&inst.grid, &entries, n, "fuzz.scen") {
                    prop_assert!(names_file(&e, "fuzz.scen"), "{}", e);
                }
            }
            Err(e) => prop_assert!(names_file(&e, "fuzz.scen"), "{}", e),
        }
    }

    #[test]
    fn fuzz_plaintext_never_panics(
        (inst, text) in instance_and_plan().prop_flat_map(|(i, p)| {
            let t = plaintext::write_plan(&i, &p);
            (Just(i), fuzz_text(Just(t)))
        }),
    ) {
        if let Err(e) = plaintext::read_plan(&text, "fuzz.txt", &inst) {
            prop_assert!(names_file(&e, "fuzz.txt"), "{}", e);
        }
    }
}

#[test]
fn lmrp_flow_style_agents_get_lines() {
    let t = "map:\n  dimensions: [4, 3]\n  obstacles: [[1, 1], [9, 9]]\nagents:\n  - {name: a, start: [0, 0], goal: [5, 0]}\n";
    let s = err_text(lmrp::read_instance(t, "flow.yaml"), "flow.yaml");
    assert!(s.contains("line 3: obstacle #1 (9,9)"), "{s}");
    assert!(s.contains("line 5: robot `a`: goal (5,0)"), "{s}");
}
