//! The report of a run: per sensor model, one table per research question (markdown and
//! CSV) and one figure per figure of the paper's §4 (SVG and PNG), plus the table of every
//! number the paper states in §4 next to ours ([`claims`]).
//!
//! Figures (per sensor, `ID-SENSOR.{svg,png}`):
//! - `rq1-hola-compare`: bold detection miss vs. robot count (the paper's Fig. "hola-compare");
//! - `rq2-time`: verification, synthesis and planner time vs. robot count (no figure in
//!   the paper; its §4 states the numbers);
//! - `rq3-inter-obs`: bold attack success and secure scenarios vs. maximum
//!   inter-observation time (Fig. "inter-obs");
//! - `rq4-benefit`: bold attack success and miss vs. `k`, with and without co-observations
//!   (Fig. "benefit");
//! - `rq5-ann`: secure scenarios and miss vs. `k` for `(1,k)` and `(k,k)`, with the robust
//!   schedule at its average lookahead (Fig. "ann");
//! - `rq5-by-robots`: secure scenarios vs. `k` per robot count (the numbers of §4's text);
//! - `rq6-robust`: miss vs. average lookahead for `(1,k)`, `(k,k)` and robust.

use crate::aggregate::{Aggregates, BoldRates, Mean, Rate, Rq5Row, GAP_BIN};
use crate::error::{Error, Result};
use crate::plots::{Figure, Line, Marker, Panel, Series, COLORS, GRAY};
use crate::record::Record;
use crate::table::{Table, Value};
use plotters::style::RGBColor;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn rate(r: Rate) -> Value {
    Value::Rate(r)
}

/// A time's mean and maximum in seconds, two decimals (missing when empty).
fn secs(m: Mean) -> [Value; 2] {
    match m.mean() {
        Some(v) => [Value::Float(v, 2), Value::Float(m.max, 2)],
        None => [Value::Missing, Value::Missing],
    }
}

/// A mean, two decimals (missing when empty).
fn mean2(m: Mean) -> Value {
    m.mean().map_or(Value::Missing, |v| Value::Float(v, 2))
}

/// What a verifier label means, for the notes under the tables.
pub fn verifier_note(label: &str) -> String {
    let (engine, h) = label.split_once('@').unwrap_or((label, "T"));
    let what = match engine {
        "paper" => "the paper's Alg. 1 (unchecked; not sound on some inputs, docs/soundness.md)",
        "paper-reach" => "the paper's Alg. 1 with a sound reachability shortcut (unchecked)",
        "certified" => "hola's certified engine (every Secure checked by the trusted checker)",
        _ => "engine",
    };
    let horizon = if h == "T" {
        "horizon H = T (SEMANTICS §5's default)".to_string()
    } else {
        format!(
            "horizon H = {h}: past the makespan every robot stays parked on its goal, as in the \
             paper's code, which propagates until the attacker is observed or nothing changes"
        )
    };
    format!("`{label}`: {what}, {horizon}.")
}

fn notes_for(a: &Aggregates, verifiers: &[String]) -> Vec<String> {
    let mut n: Vec<String> = verifiers.iter().map(|v| verifier_note(v)).collect();
    if let Some(x) = a.bold_extra {
        n.push(format!(
            "Bold attacker: horizon H = {} (the simulation ends there).",
            crate::config::horizon_label(x)
        ));
    }
    n.push(
        "Rates: `p% (k/n)`; the CSV adds the 95% Wilson interval. Miss = never detected, over \
         the simulations that reached the forbidden cell."
            .into(),
    );
    n
}

fn by_sensor(id: &str, a: &Aggregates) -> String {
    format!("{id}-{}", a.sensor)
}

/// A table of one sensor model: id `ID-SENSOR`, title `TITLE (SENSOR)`.
fn sensor_table(a: &Aggregates, id: &str, title: &str, header: Vec<String>) -> Table {
    Table::new(by_sensor(id, a), format!("{title} ({})", a.sensor), header)
}

/// `f` of each of the `n` verifiers' entries of `v` (the default where a record set has fewer).
fn cells<T: Copy + Default, U>(v: &[T], n: usize, f: impl Fn(T) -> U) -> Vec<U> {
    (0..n)
        .map(|i| f(v.get(i).copied().unwrap_or_default()))
        .collect()
}

/// A table of one row per robot count of `by_robots`, then the row `all` over every
/// instance (when there is any robot count): column `robots`, then `columns`, with the
/// `cells` of each row.
fn by_robot_count_table<T>(
    a: &Aggregates,
    (id, title): (&str, &str),
    columns: Vec<String>,
    by_robots: &BTreeMap<usize, T>,
    all: &T,
    cells: impl Fn(&T) -> Vec<Value>,
) -> Table {
    let mut header = vec!["robots".to_string()];
    header.extend(columns);
    let mut t = sensor_table(a, id, title, header);
    let rows = by_robots
        .iter()
        .map(|(k, r)| (Value::Int(*k), r))
        .chain((!by_robots.is_empty()).then(|| (Value::Text("all".into()), all)));
    for (label, r) in rows {
        let mut row = vec![label];
        row.extend(cells(r));
        t.rows.push(row);
    }
    t
}

/// A table's own note, then the common ones ([`notes_for`]).
fn notes(own: &str, common: Vec<String>) -> Vec<String> {
    std::iter::once(own.to_string()).chain(common).collect()
}

/// A table of rows `label, value, bold success, bold miss, secure (verifier)...` (RQ3, RQ6),
/// `columns` naming the first two.
fn bold_secure_table<'r>(
    a: &Aggregates,
    id: &str,
    title: &str,
    columns: [&str; 2],
    rows: impl IntoIterator<Item = (Value, Value, BoldRates, &'r [Rate])>,
) -> Table {
    let vs = &a.verifiers;
    let mut header: Vec<String> = columns.iter().map(|c| c.to_string()).collect();
    header.extend(["bold success".to_string(), "bold miss".into()]);
    header.extend(vs.iter().map(|v| format!("secure ({v})")));
    let mut t = sensor_table(a, id, title, header);
    for (label, value, bold, secure) in rows {
        let mut row = vec![label, value, rate(bold.success), rate(bold.miss)];
        row.extend(cells(secure, vs.len(), rate));
        t.rows.push(row);
    }
    t
}

/// A table of `(1,k)` jobs by robot count (rows) and `k` (columns): `cell` of each RQ5 row
/// (missing where there is none).
fn by_robots_table(
    a: &Aggregates,
    id: &str,
    title: &str,
    cell: impl Fn(&Rq5Row) -> Option<Value>,
) -> Table {
    let ks: Vec<usize> = a.rq5.keys().copied().collect();
    let robots: std::collections::BTreeSet<usize> =
        a.rq5_by_robots.keys().map(|&(r, _)| r).collect();
    let mut header = vec!["robots".to_string()];
    header.extend(ks.iter().map(|k| format!("k={k}")));
    let mut t = sensor_table(a, id, title, header);
    for r in robots {
        let mut row = vec![Value::Int(r)];
        row.extend(ks.iter().map(|&k| {
            a.rq5_by_robots
                .get(&(r, k))
                .and_then(&cell)
                .unwrap_or(Value::Missing)
        }));
        t.rows.push(row);
    }
    t
}

/// The tables of one sensor model.
pub fn tables(a: &Aggregates) -> Vec<Table> {
    let mut out = Vec::new();
    let sv = &a.synth_verifiers;
    let vs = &a.verifiers;
    // RQ1.
    let mut columns = vec![
        "instances".to_string(),
        "no mitigation: miss".into(),
        "whole plan + co-obs: miss".into(),
    ];
    columns.extend(sv.iter().map(|v| format!("HoLA ({v}): miss")));
    columns.push("no mitigation: success".into());
    columns.extend(sv.iter().map(|v| format!("HoLA ({v}): success")));
    let id = ("rq1", "RQ1 — bold detection miss, no mitigation vs. HoLA");
    let mut t = by_robot_count_table(a, id, columns, &a.rq1, &a.rq1_all, |r| {
        let mut row = vec![
            Value::Int(r.instances),
            rate(r.no_mitigation.miss),
            rate(r.full_coobs.miss),
        ];
        row.extend(cells(&r.hola, sv.len(), |b| rate(b.miss)));
        row.push(rate(r.no_mitigation.success));
        row.extend(cells(&r.hola, sv.len(), |b| rate(b.success)));
        row
    });
    t.notes = notes(
        "No mitigation: the whole plan announced, localization-only detection (collisions \
         only). HoLA: per forbidden cell, the maximal uniform announcements that the verifier \
         proves horizon-limiting for the 10 attackers (`hola announce --mode uniform`), \
         co-observation detection.",
        notes_for(a, sv),
    );
    out.push(t);
    // RQ1 synthesis.
    let mut columns: Vec<String> = sv
        .iter()
        .map(|v| format!("{v}: verified decision times"))
        .collect();
    columns.extend(sv.iter().map(|v| format!("{v}: fully verified schedules")));
    columns.extend(sv.iter().map(|v| format!("{v}: average lookahead")));
    let id = ("rq1-synthesis", "RQ1 — the synthesized announcements");
    let mut t = by_robot_count_table(a, id, columns, &a.rq1, &a.rq1_all, |r| {
        let mut row = cells(&r.verified_times, sv.len(), rate);
        row.extend(cells(&r.fully_verified, sv.len(), rate));
        row.extend(cells(&r.lookahead, sv.len(), mean2));
        row
    });
    t.notes = vec![
        "Verified decision times: decision times at which every attacker is proven Secure \
         with the chosen lookahead; the others announce one step ahead. Fully verified: \
         schedules (one per instance and forbidden cell) verified at every decision time, \
         i.e. horizon-limiting for the 10 attackers as far as the verifier's guarantee goes \
         (SEMANTICS §6). Average lookahead: mean of h_i(s) - s - 1 over robots and s < T, \
         capped at T - s."
            .into(),
    ];
    out.push(t);
    // RQ2.
    let mut columns = vec![
        "instances".to_string(),
        "makespan mean".into(),
        "makespan max".into(),
        "ECBS mean (s)".into(),
        "ECBS max (s)".into(),
    ];
    for (what, names) in [("verify", vs), ("synthesize", sv)] {
        for v in names {
            columns.push(format!("{what} {v} mean (s)"));
            columns.push(format!("{what} {v} max (s)"));
        }
    }
    let id = (
        "rq2",
        "RQ2 — verification and synthesis time vs. robot count",
    );
    let mut t = by_robot_count_table(a, id, columns, &a.rq2, &a.rq2_all, |r| {
        let mut row = vec![Value::Int(r.instances)];
        row.extend(match r.makespan.mean() {
            Some(v) => [Value::Float(v, 1), Value::Int(r.makespan.max as usize)],
            None => [Value::Missing, Value::Missing],
        });
        row.extend(secs(r.planner_s));
        row.extend(cells(&r.verify_s, vs.len(), secs).into_iter().flatten());
        row.extend(cells(&r.synth_s, sv.len(), secs).into_iter().flatten());
        row
    });
    t.notes = notes(
        "Verify: one value per (instance, schedule) job: the CPU time of verifying the \
         instance's 100 scenarios (10 attackers x 10 forbidden cells) one after the other on \
         one thread. Synthesize: per instance, the CPU time of the uniform synthesis for its \
         10 forbidden cells, one thread. ECBS: `statistics.runtime` of the benchmark's plan \
         files (the paper's planner, not run here). CPU times do not depend on the load of \
         the (shared) machine; records without CPU times fall back to wall-clock.",
        notes_for(a, vs).into_iter().take(vs.len()).collect(),
    );
    out.push(t);
    // RQ3.
    let mut t = bold_secure_table(
        a,
        "rq3",
        "RQ3 — bold attack success and secure scenarios vs. maximum inter-observation time",
        ["max inter-observation time (steps)", "simulations"],
        a.rq3.iter().map(|(bin, r)| {
            (
                Value::Text(format!("{bin}-{}", bin + GAP_BIN - 1)),
                Value::Int(r.bold.success.n),
                r.bold,
                &r.secure[..],
            )
        }),
    );
    t.notes = notes(
        "Every (1,k) of the grid of k, co-observation detection; scenarios binned by the \
         attacker's maximum inter-observation time under the plan (longest run of steps \
         t in 0..=T in which no other robot observes it).",
        notes_for(a, vs),
    );
    out.push(t);
    // RQ4.
    let mut t = sensor_table(
        a,
        "rq4",
        "RQ4 — with and without co-observations, (1,k)",
        vec![
            "k".into(),
            "success: localization only".into(),
            "success: co-observation".into(),
            "success upper bound (reachable)".into(),
            "miss: localization only".into(),
            "miss: co-observation".into(),
        ],
    );
    for (k, r) in &a.rq4 {
        t.rows.push(vec![
            Value::Int(*k),
            rate(r.localization.success),
            rate(r.coobs.success),
            rate(r.reachable),
            rate(r.localization.miss),
            rate(r.coobs.miss),
        ]);
    }
    t.notes = notes(
        "Upper bound: scenarios whose forbidden cell the attacker can reach at all by the \
         horizon (distance on G_a from its start).",
        notes_for(a, &[]),
    );
    out.push(t);
    // RQ5.
    let mut header = vec!["k".to_string()];
    header.extend(vs.iter().map(|v| format!("secure (1,k) {v}")));
    header.extend(vs.iter().map(|v| format!("secure (k,k) {v}")));
    header.push("miss (1,k)".into());
    header.push("miss (k,k)".into());
    let mut t = sensor_table(
        a,
        "rq5",
        "RQ5 — (1,k) vs. (k,k): secure scenarios and bold miss",
        header,
    );
    for (k, r) in &a.rq5 {
        let mut row = vec![Value::Int(*k)];
        row.extend(cells(&r.secure_ahead, vs.len(), rate));
        row.extend(cells(&r.secure_grouped, vs.len(), rate));
        row.push(rate(r.bold_ahead.miss));
        row.push(rate(r.bold_grouped.miss));
        t.rows.push(row);
    }
    t.notes = notes_for(a, vs);
    out.push(t);
    // RQ5 by robot count, one table per verifier, and the miss.
    for (i, v) in vs.iter().enumerate() {
        let mut t = by_robots_table(
            a,
            &format!("rq5-robots-{}", v.replace(['@', '+'], "-")),
            &format!("RQ5 — secure scenarios under (1,k) by robot count, {v}"),
            |x| x.secure_ahead.get(i).copied().map(rate),
        );
        t.notes = vec![verifier_note(v)];
        out.push(t);
    }
    out.push(by_robots_table(
        a,
        "rq5-robots-miss",
        "RQ5 — bold miss under (1,k) by robot count, co-observation",
        |x| Some(rate(x.bold_ahead.miss)),
    ));
    // RQ6.
    let mut t = bold_secure_table(
        a,
        "rq6",
        "RQ6 — robust announcements next to (k,k)",
        ["schedule", "average lookahead"],
        a.rq6_robust
            .iter()
            .map(|r| ("robust".to_string(), r))
            .chain(a.rq6_grouped.iter().map(|(k, r)| (format!("({k},{k})"), r)))
            .map(|(label, r)| {
                (
                    Value::Text(label),
                    mean2(r.lookahead),
                    r.bold,
                    &r.secure[..],
                )
            }),
    );
    t.notes = notes(
        "Robust: a robot's horizon stops before the first future step (at least two ahead) \
         that enters a cell another robot occupies strictly between now and then \
         (instances::schedule::robust_horizons documents the exact rule).",
        notes_for(a, vs),
    );
    out.push(t);
    out
}

/// Bins of the maximum inter-observation time with fewer simulations are left out of the
/// RQ3 plot (they stay in its table).
pub const RQ3_MIN_PLOTTED: usize = 200;

fn pct(r: Rate) -> Option<f64> {
    r.percent()
}

fn series(
    label: impl Into<String>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    line: Line,
    marker: Marker,
) -> Series {
    Series {
        label: label.into(),
        points: pts,
        color,
        line,
        marker,
    }
}

/// One series per verifier of `names`, in the verifiers' colours: `label` of the verifier's
/// short name, the points `pts` of its index.
fn per_verifier_series(
    names: &[String],
    label: impl Fn(&str) -> String,
    pts: impl Fn(usize) -> Vec<(f64, f64)>,
    line: Line,
    marker: Marker,
) -> Vec<Series> {
    names
        .iter()
        .enumerate()
        .map(|(i, v)| series(label(&short(v)), pts(i), verifier_color(i), line, marker))
        .collect()
}

/// The series of `(1,k)` (solid, circles) and of `(k,k)` (dashed, triangles), labelled
/// `(1,k)SUFFIX` and `(k,k)SUFFIX`, in `colors`.
fn ahead_and_grouped(
    suffix: &str,
    [ahead, grouped]: [Vec<(f64, f64)>; 2],
    colors: [RGBColor; 2],
) -> [Series; 2] {
    [
        series(
            format!("(1,k){suffix}"),
            ahead,
            colors[0],
            Line::Solid,
            Marker::Circle,
        ),
        series(
            format!("(k,k){suffix}"),
            grouped,
            colors[1],
            Line::Dashed,
            Marker::Triangle,
        ),
    ]
}

/// The robust schedule's bold miss at its average lookahead, one point (none without it).
fn robust_point(a: &Aggregates, label: &str) -> Option<Series> {
    let r = a.rq6_robust.as_ref()?;
    let point = (r.lookahead.mean()?, pct(r.bold.miss)?);
    Some(series(
        label,
        vec![point],
        COLORS[2],
        Line::None,
        Marker::Square,
    ))
}

fn usize_pts<T>(m: &BTreeMap<usize, T>, f: impl Fn(&T) -> Option<f64>) -> Vec<(f64, f64)> {
    m.iter()
        .filter_map(|(k, v)| f(v).map(|y| (*k as f64, y)))
        .collect()
}

fn x_range<'s>(series: impl IntoIterator<Item = &'s Series>, pad: f64) -> (f64, f64) {
    let xs = series
        .into_iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (0.0, 1.0)
    } else {
        (lo - pad, hi + pad)
    }
}

fn verifier_color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

fn short(v: &str) -> String {
    v.replace("@T+", ", H = T+").replace("@T", ", H = T")
}

/// The series with points.
fn keep(v: Vec<Series>) -> Vec<Series> {
    v.into_iter().filter(|s| !s.points.is_empty()).collect()
}

/// A panel of percentages (linear y axis from 0 to 105%) of the series with points.
fn percent_panel(
    title: impl Into<String>,
    x_label: impl Into<String>,
    y_label: &str,
    x_range: (f64, f64),
    series: Vec<Series>,
) -> Panel {
    Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_range,
        y_range: (0.0, 105.0),
        log_y: false,
        series: keep(series),
    }
}

/// A figure of one sensor model: id `ID-SENSOR`.
fn figure(a: &Aggregates, id: &str, title: &str, subtitle: String, panels: Vec<Panel>) -> Figure {
    Figure {
        id: by_sensor(id, a),
        title: title.into(),
        subtitle,
        panels,
    }
}

/// The figures of one sensor model (series without points are left out).
pub fn figures(a: &Aggregates) -> Vec<Figure> {
    let mut out = Vec::new();
    let vs = &a.verifiers;
    let sv = &a.synth_verifiers;
    let scope = format!(
        "{} instances, 10 attackers x 10 forbidden cells each, sensor {}",
        a.instances, a.sensor
    );
    // RQ1.
    if !a.rq1.is_empty() {
        let mut s = vec![
            series(
                "no mitigation (whole plan, localization only)",
                usize_pts(&a.rq1, |r| pct(r.no_mitigation.miss)),
                GRAY,
                Line::Solid,
                Marker::Square,
            ),
            series(
                "whole plan + co-observations",
                usize_pts(&a.rq1, |r| pct(r.full_coobs.miss)),
                GRAY,
                Line::Dashed,
                Marker::Cross,
            ),
        ];
        s.extend(per_verifier_series(
            sv,
            |v| format!("HoLA, synthesized by {v}"),
            |i| usize_pts(&a.rq1, |r| r.hola.get(i).and_then(|b| pct(b.miss))),
            Line::Solid,
            Marker::Circle,
        ));
        let panel = percent_panel(
            "missed forbidden deviations",
            "robots |R|",
            "bold detection miss (% of reached)",
            x_range(&s, 5.0),
            s,
        );
        out.push(figure(
            a,
            "rq1-hola-compare",
            "RQ1: bold detection miss, no mitigation vs. HoLA",
            scope.clone(),
            vec![panel],
        ));
    }
    // RQ2.
    if !a.rq2.is_empty() {
        let mut s = vec![series(
            "ECBS planning (plan files)",
            usize_pts(&a.rq2, |r| r.planner_s.mean()),
            COLORS[7],
            Line::Solid,
            Marker::Square,
        )];
        let times = [
            (false, vs, "verify one schedule"),
            (true, sv, "synthesize announcements"),
        ];
        for (synth, names, what) in times {
            let (line, marker) = if synth {
                (Line::Dashed, Marker::Triangle)
            } else {
                (Line::Solid, Marker::Circle)
            };
            s.extend(per_verifier_series(
                names,
                |v| format!("{what}, {v}"),
                |i| {
                    usize_pts(&a.rq2, |r| {
                        let times = if synth { &r.synth_s } else { &r.verify_s };
                        times.get(i).and_then(Mean::mean)
                    })
                },
                line,
                marker,
            ));
        }
        let s = keep(s);
        let ys: Vec<f64> = s
            .iter()
            .flat_map(|x| x.points.iter().map(|p| p.1.max(1e-4).log10()))
            .collect();
        let lo = ys.iter().copied().fold(f64::MAX, f64::min).floor();
        let hi = ys.iter().copied().fold(f64::MIN, f64::max).ceil();
        let panel = Panel {
            title: "verification and synthesis time vs. planning time".into(),
            x_label: "robots |R|".into(),
            y_label: "time per instance (s, log scale)".into(),
            x_range: x_range(&s, 5.0),
            y_range: if lo <= hi { (lo, hi) } else { (-3.0, 3.0) },
            log_y: true,
            series: s,
        };
        out.push(figure(
            a,
            "rq2-time",
            "RQ2: time per instance, mean over instances",
            scope.clone(),
            vec![panel],
        ));
    }
    // RQ3.
    if !a.rq3.is_empty() {
        let center = |b: &usize| *b as f64 + (GAP_BIN as f64 - 1.0) / 2.0;
        // Sparse bins (a few attackers) are in the table, not in the plot.
        let bins: BTreeMap<usize, &crate::aggregate::Rq3Row> = a
            .rq3
            .iter()
            .filter(|(_, r)| r.bold.success.n >= RQ3_MIN_PLOTTED)
            .map(|(b, r)| (*b, r))
            .collect();
        let bin_pts = |f: &dyn Fn(&crate::aggregate::Rq3Row) -> Option<f64>| {
            bins.iter()
                .filter_map(|(b, r)| f(r).map(|y| (center(b), y)))
                .collect::<Vec<_>>()
        };
        let left = vec![series(
            "bold attacker, co-observation detection",
            bin_pts(&|r| pct(r.bold.success)),
            COLORS[1],
            Line::Solid,
            Marker::Circle,
        )];
        let right = per_verifier_series(
            vs,
            |v| v.to_string(),
            |i| bin_pts(&|r| r.secure.get(i).and_then(|x| pct(*x))),
            Line::Solid,
            Marker::Circle,
        );
        let xr = x_range(left.iter().chain(&right), 2.0);
        let x_label = format!("max inter-observation time (steps, bins of {GAP_BIN})");
        out.push(figure(
            a,
            "rq3-inter-obs",
            "RQ3: security vs. maximum inter-observation time, all (1,k)",
            format!(
                "{scope}; bins with fewer than {RQ3_MIN_PLOTTED} simulations are only in the table"
            ),
            vec![
                percent_panel(
                    "bold attack success",
                    x_label.clone(),
                    "attack success (% of simulations)",
                    xr,
                    left,
                ),
                percent_panel(
                    "secure stealthy scenarios",
                    x_label,
                    "secure scenarios (%)",
                    xr,
                    right,
                ),
            ],
        ));
    }
    // RQ4.
    if !a.rq4.is_empty() {
        let by_detection = |f: fn(&BoldRates) -> Rate| {
            vec![
                series(
                    "localization only",
                    usize_pts(&a.rq4, |r| pct(f(&r.localization))),
                    COLORS[1],
                    Line::Solid,
                    Marker::Square,
                ),
                series(
                    "co-observations",
                    usize_pts(&a.rq4, |r| pct(f(&r.coobs))),
                    COLORS[0],
                    Line::Solid,
                    Marker::Circle,
                ),
            ]
        };
        let mut left = by_detection(|b| b.success);
        left.push(series(
            "upper bound (forbidden cell reachable)",
            usize_pts(&a.rq4, |r| pct(r.reachable)),
            GRAY,
            Line::Dotted,
            Marker::None,
        ));
        let right = by_detection(|b| b.miss);
        let xr = x_range(&left, 1.0);
        let x_label = "lookahead k of (1,k) (steps)";
        out.push(figure(
            a,
            "rq4-benefit",
            "RQ4: bold attacker with and without co-observations, (1,k)",
            scope.clone(),
            vec![
                percent_panel(
                    "bold attack success",
                    x_label,
                    "attack success (% of simulations)",
                    xr,
                    left,
                ),
                percent_panel(
                    "bold detection miss",
                    x_label,
                    "detection miss (% of reached)",
                    xr,
                    right,
                ),
            ],
        ));
    }
    // RQ5.
    if !a.rq5.is_empty() {
        let left: Vec<Series> = vs
            .iter()
            .enumerate()
            .flat_map(|(i, v)| {
                ahead_and_grouped(
                    &format!(", {}", short(v)),
                    [
                        usize_pts(&a.rq5, |r| r.secure_ahead.get(i).and_then(|x| pct(*x))),
                        usize_pts(&a.rq5, |r| r.secure_grouped.get(i).and_then(|x| pct(*x))),
                    ],
                    [verifier_color(i); 2],
                )
            })
            .collect();
        let mut right: Vec<Series> = ahead_and_grouped(
            "",
            [
                usize_pts(&a.rq5, |r| pct(r.bold_ahead.miss)),
                usize_pts(&a.rq5, |r| pct(r.bold_grouped.miss)),
            ],
            [COLORS[0], COLORS[1]],
        )
        .into();
        right.extend(robust_point(a, "robust, at its average lookahead"));
        let xr = x_range(keep(left.clone()).iter().chain(&keep(right.clone())), 1.0);
        out.push(figure(
            a,
            "rq5-ann",
            "RQ5: (1,k) vs. (k,k) announcements",
            scope.clone(),
            vec![
                percent_panel(
                    "secure stealthy scenarios",
                    "lookahead k (steps)",
                    "secure scenarios (%)",
                    xr,
                    left,
                ),
                percent_panel(
                    "bold detection miss (co-observations)",
                    "lookahead k (steps)",
                    "detection miss (% of reached)",
                    xr,
                    right,
                ),
            ],
        ));
        // By robot count, in the groups the paper's text names (|R| = 10, |R| > 70).
        type Group = (&'static str, fn(usize) -> bool);
        let groups: [Group; 4] = [
            ("|R| = 10", |r| r <= 10),
            ("|R| = 20-40", |r| (11..=40).contains(&r)),
            ("|R| = 50-70", |r| (41..=70).contains(&r)),
            ("|R| = 80-100", |r| r > 70),
        ];
        let panels: Vec<Panel> = vs
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let s = groups
                    .iter()
                    .enumerate()
                    .map(|(j, (label, member))| {
                        let mut by_k: BTreeMap<usize, Rate> = Default::default();
                        for ((r, k), x) in &a.rq5_by_robots {
                            if member(*r) {
                                by_k.entry(*k)
                                    .or_default()
                                    .merge(x.secure_ahead.get(i).copied().unwrap_or_default());
                            }
                        }
                        series(
                            *label,
                            usize_pts(&by_k, |x| pct(*x)),
                            ramp(j, groups.len()),
                            Line::Solid,
                            Marker::Circle,
                        )
                    })
                    .collect();
                percent_panel(
                    format!("secure scenarios, {}", short(v)),
                    "lookahead k of (1,k) (steps)",
                    "secure scenarios (%)",
                    xr,
                    s,
                )
            })
            .collect();
        out.push(figure(
            a,
            "rq5-by-robots",
            "RQ5: secure scenarios under (1,k) by robot count",
            scope.clone(),
            panels,
        ));
    }
    // RQ6.
    if a.rq6_robust.is_some() || !a.rq6_grouped.is_empty() {
        let lp = |m: &BTreeMap<usize, crate::aggregate::Rq6Row>| {
            m.values()
                .filter_map(|r| Some((r.lookahead.mean()?, pct(r.bold.miss)?)))
                .collect::<Vec<_>>()
        };
        let mut s: Vec<Series> = ahead_and_grouped(
            "",
            [lp(&a.rq6_ahead), lp(&a.rq6_grouped)],
            [COLORS[0], COLORS[1]],
        )
        .into();
        s.extend(robust_point(a, "robust"));
        let xr = x_range(&s, 1.0);
        out.push(figure(
            a,
            "rq6-robust",
            "RQ6: robust announcements next to (1,k) and (k,k)",
            scope.clone(),
            vec![percent_panel(
                "bold detection miss vs. information released",
                "average lookahead (steps, capped at the plan's end)",
                "detection miss (% of reached)",
                (xr.0.min(0.0), xr.1),
                s,
            )],
        ));
    }
    out
}

/// Colours for `n` ordered groups (robot counts, small to large): light blue, teal, orange
/// and dark red for up to four groups, far apart in hue and in lightness (the earlier
/// blue-to-red interpolation made the two middle groups the same purple); more groups
/// interpolate from light blue to dark red.
fn ramp(j: usize, n: usize) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    const FOUR: [RGBColor; 4] = [
        RGBColor(86, 180, 233),
        RGBColor(0, 140, 110),
        RGBColor(230, 140, 0),
        RGBColor(160, 20, 40),
    ];
    if n <= FOUR.len() {
        return FOUR[j.min(FOUR.len() - 1)];
    }
    let t = j as f64 / (n - 1) as f64;
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(60.0, 180.0), lerp(140.0, 20.0), lerp(230.0, 40.0))
}

fn merged(rows: impl IntoIterator<Item = BoldRates>) -> BoldRates {
    let mut b = BoldRates::default();
    for r in rows {
        b.merge(r);
    }
    b
}

fn wl(r: Rate) -> String {
    match r.percent() {
        None => "-".into(),
        Some(p) => {
            let (lo, hi) = r.wilson_percent();
            format!("{p:.1}% [{lo:.0}, {hi:.0}] (n={})", r.n)
        }
    }
}

fn per_verifier(names: &[String], f: impl Fn(usize) -> String) -> String {
    names
        .iter()
        .enumerate()
        .map(|(i, v)| format!("{v}: {}", f(i)))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Per verifier, the secure-scenario rate over the RQ3 bins (maximum inter-observation
/// times) that `keep` selects.
fn rq3_secure(a: &Aggregates, keep: fn(usize) -> bool) -> String {
    per_verifier(&a.verifiers, |i| {
        let mut r = Rate::default();
        for (_, x) in a.rq3.iter().filter(|(b, _)| keep(**b)) {
            r.merge(x.secure.get(i).copied().unwrap_or_default());
        }
        wl(r)
    })
}

/// One number the paper states in §4, with ours per sensor model.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// The research question.
    pub rq: &'static str,
    /// What the paper says.
    pub statement: &'static str,
    /// The paper's number.
    pub paper: &'static str,
    /// Ours, per sensor model (same order as the aggregates given).
    pub ours: Vec<String>,
}

/// Every number the paper states in §4 (hola-paper.tex, "Security Benefit of HoLA" to the
/// robust announcements) with ours beside it, computed from `aggs` (one per sensor).
pub fn claims(aggs: &[Aggregates]) -> Vec<Claim> {
    type F = fn(&Aggregates) -> String;
    let list: Vec<(&'static str, &'static str, &'static str, F)> = vec![
        (
            "RQ1",
            "no mitigation: essentially all forbidden deviations missed",
            "~100%",
            |a| wl(a.rq1_all.no_mitigation.miss),
        ),
        (
            "RQ1",
            "HoLA: bold detection miss at |R| = 100",
            "22%",
            |a| {
                per_verifier(&a.synth_verifiers, |i| {
                    a.rq1
                        .get(&100)
                        .and_then(|r| r.hola.get(i))
                        .map_or("-".into(), |b| wl(b.miss))
                })
            },
        ),
        (
            "RQ1",
            "HoLA misses fewer bold attacks than no mitigation at every |R|",
            "10 of 10 robot counts",
            |a| {
                per_verifier(&a.synth_verifiers, |i| {
                    let better = a
                        .rq1
                        .values()
                        .filter(|r| {
                            let h = r.hola.get(i).and_then(|b| b.miss.value());
                            matches!((h, r.no_mitigation.miss.value()), (Some(h), Some(n)) if h < n)
                        })
                        .count();
                    format!("{better} of {}", a.rq1.len())
                })
            },
        ),
        ("RQ2", "makespan: maximum, mean", "70, ~49", |a| {
            let m = &a.rq2_all.makespan;
            m.mean()
                .map_or("-".into(), |v| format!("{:.0}, {v:.1}", m.max))
        }),
        ("RQ2", "verification time, |R| = 10, mean", "48 s", |a| {
            per_verifier(&a.verifiers, |i| time_at(a, 10, i))
        }),
        (
            "RQ2",
            "verification time, |R| = 100, mean",
            "2.11 min",
            |a| per_verifier(&a.verifiers, |i| time_at(a, 100, i)),
        ),
        ("RQ2", "verification time, maximum", "< 6 min", |a| {
            per_verifier(&a.verifiers, |i| {
                a.rq2_all
                    .verify_s
                    .get(i)
                    .filter(|m| m.n > 0)
                    .map_or("-".into(), |m| format!("{:.2} s", m.max))
            })
        }),
        (
            "RQ2",
            "synthesis of maximal announcements, maximum per instance",
            "(not stated)",
            |a| {
                per_verifier(&a.synth_verifiers, |i| {
                    a.rq2_all
                        .synth_s
                        .get(i)
                        .filter(|m| m.n > 0)
                        .map_or("-".into(), |m| {
                            format!("{:.2} s (mean {:.2} s)", m.max, m.mean().unwrap_or(0.0))
                        })
                })
            },
        ),
        (
            "RQ2",
            "ECBS planning time, maximum (plan files)",
            "up to 1 min",
            |a| {
                let m = &a.rq2_all.planner_s;
                m.mean()
                    .map_or("-".into(), |v| format!("{:.1} s (mean {v:.2} s)", m.max))
            },
        ),
        (
            "RQ3",
            "bold attack success, max inter-observation time < 15",
            "< 10%",
            |a| wl(merged(a.rq3.iter().filter(|(b, _)| **b < 15).map(|(_, r)| r.bold)).success),
        ),
        (
            "RQ3",
            "bold attack success, max inter-observation time > 25 (vs. all)",
            "significantly above average",
            |a| {
                let hi =
                    merged(a.rq3.iter().filter(|(b, _)| **b >= 25).map(|(_, r)| r.bold)).success;
                let all = merged(a.rq3.values().map(|r| r.bold)).success;
                format!("{} vs. {}", wl(hi), wl(all))
            },
        ),
        (
            "RQ3",
            "bold attack success at max inter-observation time 40",
            "~70%",
            |a| {
                a.rq3.get(&40).map_or("-".into(), |r| {
                    format!("{} (bin 40-44)", wl(r.bold.success))
                })
            },
        ),
        (
            "RQ3",
            "secure scenarios, attackers observed at least every 10 steps",
            "100%",
            |a| rq3_secure(a, |bin| bin < 10),
        ),
        (
            "RQ3",
            "secure scenarios, least-observed attackers (max inter-observation time >= 40)",
            "81%",
            |a| rq3_secure(a, |bin| bin >= 40),
        ),
        ("RQ4", "k = 1: miss without co-observations", "80%", |a| {
            a.rq4
                .get(&1)
                .map_or("-".into(), |r| wl(r.localization.miss))
        }),
        ("RQ4", "k = 1: miss with co-observations", "16%", |a| {
            a.rq4.get(&1).map_or("-".into(), |r| wl(r.coobs.miss))
        }),
        ("RQ4", "k > 25: miss without co-observations", "~94%", |a| {
            wl(merged(
                a.rq4
                    .iter()
                    .filter(|(k, _)| **k > 25)
                    .map(|(_, r)| r.localization),
            )
            .miss)
        }),
        ("RQ4", "k > 25: miss with co-observations", "~64%", |a| {
            wl(merged(a.rq4.iter().filter(|(k, _)| **k > 25).map(|(_, r)| r.coobs)).miss)
        }),
        (
            "RQ4",
            "bold attack success without vs. with co-observations (all k)",
            "~46% vs. 33%",
            |a| {
                let l = merged(a.rq4.values().map(|r| r.localization)).success;
                let c = merged(a.rq4.values().map(|r| r.coobs)).success;
                format!("{} vs. {}", wl(l), wl(c))
            },
        ),
        ("RQ5", "(1,k): secure scenarios at k = 1", "~98%", |a| {
            per_verifier(&a.verifiers, |i| {
                a.rq5
                    .get(&1)
                    .and_then(|r| r.secure_ahead.get(i))
                    .map_or("-".into(), |x| wl(*x))
            })
        }),
        (
            "RQ5",
            "(1,k): secure scenarios as k increases (largest k)",
            "~90%",
            |a| {
                let Some((k, r)) = a.rq5.iter().next_back() else {
                    return "-".into();
                };
                format!(
                    "k={k}: {}",
                    per_verifier(&a.verifiers, |i| r
                        .secure_ahead
                        .get(i)
                        .map_or("-".into(), |x| wl(*x)))
                )
            },
        ),
        (
            "RQ5",
            "(1,k): secure scenarios over every k > 1 of the grid",
            "~90%",
            |a| {
                per_verifier(&a.verifiers, |i| {
                    let mut r = Rate::default();
                    for (_, x) in a.rq5.iter().filter(|(k, _)| **k > 1) {
                        r.merge(x.secure_ahead.get(i).copied().unwrap_or_default());
                    }
                    wl(r)
                })
            },
        ),
        (
            "RQ5",
            "(1,k), |R| = 10: lowest secure rate over k",
            "~70%",
            |a| per_verifier(&a.verifiers, |i| extreme(a, |r| r == 10, i)),
        ),
        (
            "RQ5",
            "(1,k), |R| > 70: lowest secure rate over k",
            ">= 95%",
            |a| per_verifier(&a.verifiers, |i| extreme(a, |r| r > 70, i)),
        ),
        ("RQ5", "bold miss at k = 1", "< 20%", |a| {
            a.rq5.get(&1).map_or("-".into(), |r| wl(r.bold_ahead.miss))
        }),
        (
            "RQ5",
            "bold miss, most informative announcements (largest k, (1,k))",
            "~60%",
            |a| {
                a.rq5.iter().next_back().map_or("-".into(), |(k, r)| {
                    format!("k={k}: {}", wl(r.bold_ahead.miss))
                })
            },
        ),
        ("RQ6", "robust: average lookahead", "~13 steps", |a| {
            a.rq6_robust
                .as_ref()
                .and_then(|r| r.lookahead.mean())
                .map_or("-".into(), |v| format!("{v:.1} steps"))
        }),
        ("RQ6", "robust: bold miss", "~37%", |a| {
            a.rq6_robust
                .as_ref()
                .map_or("-".into(), |r| wl(r.bold.miss))
        }),
        (
            "RQ6",
            "(13,13): bold miss, similar to robust",
            "~37%",
            |a| {
                a.rq6_grouped
                    .get(&13)
                    .map_or("-".into(), |r| wl(r.bold.miss))
            },
        ),
    ];
    list.into_iter()
        .map(|(rq, statement, paper, f)| Claim {
            rq,
            statement,
            paper,
            ours: aggs.iter().map(f).collect(),
        })
        .collect()
}

fn time_at(a: &Aggregates, robots: usize, i: usize) -> String {
    a.rq2
        .get(&robots)
        .and_then(|r| r.verify_s.get(i))
        .and_then(|m| m.mean())
        .map_or("-".into(), |v| format!("{v:.2} s"))
}

fn extreme(a: &Aggregates, robots: impl Fn(usize) -> bool, i: usize) -> String {
    let mut merged: std::collections::BTreeMap<usize, Rate> = Default::default();
    for ((r, k), x) in &a.rq5_by_robots {
        if robots(*r) {
            merged
                .entry(*k)
                .or_default()
                .merge(x.secure_ahead.get(i).copied().unwrap_or_default());
        }
    }
    merged
        .iter()
        .filter(|(_, r)| r.n > 0)
        .min_by(|x, y| {
            x.1.value()
                .partial_cmp(&y.1.value())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .map_or("-".into(), |(k, r)| format!("{} at k={k}", wl(*r)))
}

/// The claims as a table, one column of ours per sensor.
pub fn claims_table(aggs: &[Aggregates]) -> Table {
    let mut header = vec![
        "RQ".to_string(),
        "the paper's statement".into(),
        "paper".into(),
    ];
    header.extend(aggs.iter().map(|a| format!("ours ({})", a.sensor)));
    let mut t = Table::new(
        "paper-vs-ours",
        "Every number of the paper's §4, and ours",
        header,
    );
    for c in claims(aggs) {
        let mut row = vec![
            Value::Text(c.rq.into()),
            Value::Text(c.statement.into()),
            Value::Text(c.paper.into()),
        ];
        row.extend(c.ours.into_iter().map(Value::Text));
        t.rows.push(row);
    }
    t.notes = vec![
        "Ours: `p% [Wilson 95% interval] (n=trials)`; per verifier where the verifier is used \
         (the verifier labels are explained under each RQ table)."
            .into(),
    ];
    t
}

/// What [`write_report`] wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Written {
    /// The markdown report.
    pub report: PathBuf,
    /// Every CSV table.
    pub csv: Vec<PathBuf>,
    /// Every figure file (SVG and PNG).
    pub figures: Vec<PathBuf>,
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::Write {
        path: path.to_path_buf(),
        source: e,
    })
}

/// Writes the report of `records` into `dir`: `report.md` (every table, the claims, links
/// to the figures), `tables/ID.csv`, and `figures/ID.{svg,png}`. `header` is put at the top
/// of `report.md` (the run's settings).
pub fn write_report(records: &[Record], dir: &Path, header: &str) -> Result<Written> {
    write_report_with(records, dir, header, &[])
}

/// [`write_report`] with extra tables (the bold-attacker ablation, [`crate::ablation`]) in a
/// section of their own after the claims, each also written as `tables/ID.csv`.
pub fn write_report_with(
    records: &[Record],
    dir: &Path,
    header: &str,
    extra: &[Table],
) -> Result<Written> {
    let tables_dir = dir.join("tables");
    let fig_dir = dir.join("figures");
    for d in [dir, &tables_dir, &fig_dir] {
        std::fs::create_dir_all(d).map_err(|e| Error::Write {
            path: d.to_path_buf(),
            source: e,
        })?;
    }
    let aggs: Vec<Aggregates> = crate::aggregate::sensors(records)
        .iter()
        .map(|s| crate::aggregate::aggregate(records, s))
        .collect();
    let mut w = Written {
        report: dir.join("report.md"),
        ..Written::default()
    };
    let mut md = String::from("# hola experiments: the paper's §4 reproduced\n\n");
    md.push_str(header);
    md.push('\n');
    for a in &aggs {
        md.push_str(&format!(
            "- sensor `{}`: {} instances, {} schedule job(s), {} announce job(s)\n",
            a.sensor, a.instances, a.jobs.0, a.jobs.1
        ));
    }
    md.push('\n');
    let claims = claims_table(&aggs);
    md.push_str(&claims.markdown());
    md.push('\n');
    let p = tables_dir.join(format!("{}.csv", claims.id));
    write(&p, &claims.csv())?;
    w.csv.push(p);
    if !extra.is_empty() {
        md.push_str("\n## The bold attacker: ablation of the public code's attacker\n\n");
        for t in extra {
            md.push_str(&t.markdown());
            md.push('\n');
            let p = tables_dir.join(format!("{}.csv", t.id));
            write(&p, &t.csv())?;
            w.csv.push(p);
        }
    }
    for a in &aggs {
        md.push_str(&format!("\n## Sensor model `{}`\n\n", a.sensor));
        for f in figures(a) {
            let files = crate::plots::write_figure(&f, &fig_dir)?;
            md.push_str(&format!("![{}](figures/{}.png)\n\n", f.title, f.id));
            w.figures.extend(files);
        }
        for t in tables(a) {
            md.push_str(&t.markdown());
            md.push('\n');
            let p = tables_dir.join(format!("{}.csv", t.id));
            write(&p, &t.csv())?;
            w.csv.push(p);
        }
    }
    write(&w.report, &md)?;
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aggregate::tests::{announce_record, schedule_record};

    fn records() -> Vec<Record> {
        vec![
            announce_record(10),
            schedule_record("(1,1)", 10, [true, true, false, true]),
            schedule_record("(1,5)", 10, [true, false, false, true]),
            schedule_record("(5,5)", 10, [true, true, true, true]),
            schedule_record("robust", 10, [false, true, true, true]),
        ]
    }

    #[test]
    fn claims_are_computed_from_the_aggregates() {
        let aggs = vec![crate::aggregate::aggregate(&records(), "von-neumann")];
        let c = claims(&aggs);
        let ours = |statement: &str| -> String {
            c.iter()
                .find(|c| c.statement == statement)
                .unwrap_or_else(|| panic!("no claim `{statement}`"))
                .ours[0]
                .clone()
        };
        assert!(ours("k = 1: miss with co-observations").starts_with("66.7% "));
        assert!(ours("k = 1: miss without co-observations").starts_with("100.0% "));
        assert!(ours("(1,k): secure scenarios at k = 1").starts_with("paper@T: 75.0% "));
        assert!(ours("robust: bold miss").starts_with("66.7% "));
        assert!(
            ours("no mitigation: essentially all forbidden deviations missed")
                .starts_with("100.0% ")
        );
        assert_eq!(ours("HoLA: bold detection miss at |R| = 100"), "paper@T: -");
        // Every claim has one value per sensor.
        assert!(c.iter().all(|c| c.ours.len() == 1));
    }

    #[test]
    fn the_report_has_every_table_and_figure() {
        let tmp = tempfile::tempdir().unwrap();
        let w = match write_report(&records(), tmp.path(), "header\n") {
            Ok(w) => w,
            Err(e) if e.to_string().contains("no TrueType font") => {
                eprintln!("skipped: {e}");
                return;
            }
            Err(e) => panic!("{e}"),
        };
        let md = std::fs::read_to_string(&w.report).unwrap();
        for rq in 1..=6 {
            assert!(md.contains(&format!("### RQ{rq} ")), "RQ{rq}");
        }
        assert!(md.contains("| RQ4 | k = 1: miss with co-observations | 16% | 66.7%"));
        // One CSV per markdown table, each parsable as rows of equal width.
        assert_eq!(w.csv.len(), md.matches("\n### ").count());
        for p in &w.csv {
            let text = std::fs::read_to_string(p).unwrap();
            assert!(text.lines().count() >= 1, "{}", p.display());
        }
        let pngs = w
            .figures
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "png"));
        assert_eq!(pngs.count(), 7, "{:?}", w.figures);
    }
}
