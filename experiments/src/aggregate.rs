//! From records to the numbers of the paper's figures, per sensor model (SEMANTICS §7's
//! metrics):
//! - **secure stealthy scenario rate**: scenarios verified `Secure` at every decision
//!   time, over all scenarios;
//! - **bold attack success**: simulations where the bold attacker reached the forbidden
//!   cell, over all simulations;
//! - **bold detection miss**: of those that reached it, the ones never detected;
//! - **maximum inter-observation time** per scenario (`Scenario::max_gap`);
//! - **average lookahead** of a schedule.
//!
//! Every rate keeps its counts ([`Rate`]) so that tables can give `k/n` and a 95% Wilson
//! interval ([`instances::stats::wilson`]).

use crate::record::{BoldResult, BoldRun, Record};
use instances::Detection;
use instances::ScheduleSpec;
use std::collections::BTreeMap;

/// `k` of `n`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Rate {
    /// Successes.
    pub k: usize,
    /// Trials.
    pub n: usize,
}

impl Rate {
    /// Counts one trial.
    pub fn add(&mut self, hit: bool) {
        self.k += hit as usize;
        self.n += 1;
    }

    /// Adds another rate's counts.
    pub fn merge(&mut self, o: Rate) {
        self.k += o.k;
        self.n += o.n;
    }

    /// `k / n` (`None` for `n = 0`).
    pub fn value(&self) -> Option<f64> {
        (self.n > 0).then(|| self.k as f64 / self.n as f64)
    }

    /// `k / n` in percent.
    pub fn percent(&self) -> Option<f64> {
        self.value().map(|v| 100.0 * v)
    }

    /// The 95% Wilson interval in percent.
    pub fn wilson_percent(&self) -> (f64, f64) {
        let (lo, hi) = instances::stats::wilson(self.k, self.n);
        (100.0 * lo, 100.0 * hi)
    }

    /// `45.0%` (`-` for `n = 0`).
    pub fn short(&self) -> String {
        self.percent().map_or("-".into(), |p| format!("{p:.1}%"))
    }
}

/// A running mean with its maximum.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Mean {
    /// Sum of the values.
    pub sum: f64,
    /// Number of values.
    pub n: usize,
    /// Largest value (0 when empty).
    pub max: f64,
}

impl Mean {
    /// Adds a value.
    pub fn add(&mut self, v: f64) {
        self.sum += v;
        self.max = if self.n == 0 { v } else { self.max.max(v) };
        self.n += 1;
    }

    /// The mean (`None` when empty).
    pub fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

/// Bold attack success and detection miss of a set of simulations.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct BoldRates {
    /// Reached the forbidden cell, over all simulations.
    pub success: Rate,
    /// Never detected, over those that reached it.
    pub miss: Rate,
}

impl BoldRates {
    /// Counts one simulation: success if it reached the forbidden cell, and then miss if
    /// it was never detected.
    pub fn add(&mut self, o: &BoldResult) {
        self.success.add(o.reached());
        if o.reached() {
            self.miss.add(o.missed());
        }
    }

    /// Counts every outcome of `run`.
    pub fn add_run(&mut self, run: &BoldRun) {
        for o in &run.outcomes {
            self.add(o);
        }
    }

    /// Adds another set's counts.
    pub fn merge(&mut self, o: BoldRates) {
        self.success.merge(o.success);
        self.miss.merge(o.miss);
    }
}

/// RQ1 for one robot count (or all): no mitigation vs. HoLA.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq1Row {
    /// Instances.
    pub instances: usize,
    /// Whole plan announced, localization-only detection (the paper's "no mitigation").
    pub no_mitigation: BoldRates,
    /// Whole plan announced, co-observation detection.
    pub full_coobs: BoldRates,
    /// Per synthesis verifier: the bold attacker under the synthesized announcements with
    /// co-observation detection (HoLA).
    pub hola: Vec<BoldRates>,
    /// Per synthesis verifier: verified decision times over all decision times.
    pub verified_times: Vec<Rate>,
    /// Per synthesis verifier: synthesized schedules (one per instance and forbidden cell)
    /// verified at every decision time, i.e. horizon-limiting as far as the verifier's
    /// guarantee goes (SEMANTICS §6).
    pub fully_verified: Vec<Rate>,
    /// Per synthesis verifier: average lookahead of the synthesized schedules.
    pub lookahead: Vec<Mean>,
}

/// RQ2 for one robot count (or all): times in seconds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq2Row {
    /// Instances.
    pub instances: usize,
    /// Makespan `T`.
    pub makespan: Mean,
    /// The planner's runtime (ECBS's, from the plan files).
    pub planner_s: Mean,
    /// Per verifier: CPU time (wall-clock where unknown) to verify an instance's scenarios
    /// under one schedule (one value per schedule job).
    pub verify_s: Vec<Mean>,
    /// Per verifier: CPU time (wall-clock where unknown) to synthesize an instance's
    /// announcements (all forbidden cells).
    pub synth_s: Vec<Mean>,
}

/// RQ3 for one bin of the maximum inter-observation time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq3Row {
    /// Bold attack success under co-observation detection (all `(1,k)` of the grid).
    pub bold: BoldRates,
    /// Per verifier: secure stealthy scenarios.
    pub secure: Vec<Rate>,
}

/// RQ4 for one `k` of `(1,k)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq4Row {
    /// Localization-only detection.
    pub localization: BoldRates,
    /// Co-observation detection.
    pub coobs: BoldRates,
    /// Scenarios whose forbidden cell the attacker can reach at all by the horizon: the
    /// upper bound of attack success.
    pub reachable: Rate,
}

/// RQ5 for one `k`: `(1,k)` vs. `(k,k)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq5Row {
    /// Per verifier: secure scenarios under `(1,k)`.
    pub secure_ahead: Vec<Rate>,
    /// Per verifier: secure scenarios under `(k,k)`.
    pub secure_grouped: Vec<Rate>,
    /// The bold attacker under `(1,k)`, co-observation detection.
    pub bold_ahead: BoldRates,
    /// The bold attacker under `(k,k)`, co-observation detection.
    pub bold_grouped: BoldRates,
}

/// RQ6 for one schedule.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rq6Row {
    /// Average lookahead (one value per instance).
    pub lookahead: Mean,
    /// The bold attacker, co-observation detection.
    pub bold: BoldRates,
    /// Per verifier: secure scenarios.
    pub secure: Vec<Rate>,
}

/// Width of the bins of the maximum inter-observation time (RQ3), in steps.
pub const GAP_BIN: usize = 5;

/// Everything the tables and plots of one sensor model show.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Aggregates {
    /// The sensor model.
    pub sensor: String,
    /// The verifier configurations of the schedule jobs, in record order.
    pub verifiers: Vec<String>,
    /// The horizons `H − T` of the verifier configurations (same order).
    pub verifier_extra: Vec<usize>,
    /// The verifier configurations of the announce jobs, in record order.
    pub synth_verifiers: Vec<String>,
    /// The bold attacker's horizon extension `H − T`.
    pub bold_extra: Option<usize>,
    /// Records aggregated (schedule jobs, announce jobs).
    pub jobs: (usize, usize),
    /// Distinct instances.
    pub instances: usize,
    /// RQ1 by robot count.
    pub rq1: BTreeMap<usize, Rq1Row>,
    /// RQ1 over every instance.
    pub rq1_all: Rq1Row,
    /// RQ2 by robot count.
    pub rq2: BTreeMap<usize, Rq2Row>,
    /// RQ2 over every instance.
    pub rq2_all: Rq2Row,
    /// RQ3 by bin start of the maximum inter-observation time.
    pub rq3: BTreeMap<usize, Rq3Row>,
    /// RQ4 by `k`.
    pub rq4: BTreeMap<usize, Rq4Row>,
    /// RQ5 by `k`.
    pub rq5: BTreeMap<usize, Rq5Row>,
    /// RQ5 by (robot count, `k`): `(1,k)` only.
    pub rq5_by_robots: BTreeMap<(usize, usize), Rq5Row>,
    /// RQ6: the robust schedule.
    pub rq6_robust: Option<Rq6Row>,
    /// RQ6: `(k,k)` by `k`.
    pub rq6_grouped: BTreeMap<usize, Rq6Row>,
    /// RQ6: `(1,k)` by `k` (for the plot of miss vs. lookahead).
    pub rq6_ahead: BTreeMap<usize, Rq6Row>,
}

fn bold_of(runs: &[BoldRun], d: Detection) -> BoldRates {
    let mut b = BoldRates::default();
    for r in runs.iter().filter(|r| r.detection == d) {
        b.add_run(r);
    }
    b
}

fn grow<T: Default + Clone>(v: &mut Vec<T>, n: usize) {
    if v.len() < n {
        v.resize(n, T::default());
    }
}

/// The sensor models of `records`, in first-seen order.
pub fn sensors(records: &[Record]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in records {
        if !out.contains(&r.sensor) {
            out.push(r.sensor.clone());
        }
    }
    out
}

/// Aggregates the records of sensor `sensor`.
pub fn aggregate(records: &[Record], sensor: &str) -> Aggregates {
    let mut a = Aggregates {
        sensor: sensor.to_string(),
        ..Aggregates::default()
    };
    let mut names = std::collections::BTreeSet::new();
    let mut planner_seen = std::collections::BTreeSet::new();
    for r in records.iter().filter(|r| r.sensor == sensor) {
        names.insert(r.instance.clone());
        if let Some(ann) = r.announce() {
            a.jobs.1 += 1;
            if a.synth_verifiers.is_empty() {
                a.synth_verifiers = ann.syntheses.iter().map(|s| s.verifier.clone()).collect();
            }
            if a.bold_extra.is_none() {
                a.bold_extra = ann.full_plan.first().map(|b| b.horizon - r.makespan.max(1));
            }
            let nv = a.synth_verifiers.len();
            for row in [a.rq1.entry(r.robots).or_default(), &mut a.rq1_all] {
                row.instances += 1;
                row.no_mitigation
                    .merge(bold_of(&ann.full_plan, Detection::LocalizationOnly));
                row.full_coobs
                    .merge(bold_of(&ann.full_plan, Detection::CoObservation));
                grow(&mut row.hola, nv);
                grow(&mut row.verified_times, nv);
                grow(&mut row.fully_verified, nv);
                grow(&mut row.lookahead, nv);
                for s in &ann.syntheses {
                    let Some(i) = a.synth_verifiers.iter().position(|v| *v == s.verifier) else {
                        continue;
                    };
                    for z in &s.zones {
                        row.hola[i].add_run(&z.bold);
                        row.verified_times[i].merge(Rate {
                            k: z.verified_times,
                            n: z.decision_times,
                        });
                        row.fully_verified[i].add(z.verified_times == z.decision_times);
                        row.lookahead[i].add(z.average_lookahead);
                    }
                }
            }
            for row in [a.rq2.entry(r.robots).or_default(), &mut a.rq2_all] {
                grow(&mut row.synth_s, nv);
                for s in &ann.syntheses {
                    if let Some(i) = a.synth_verifiers.iter().position(|v| *v == s.verifier) {
                        let ms: f64 = s
                            .zones
                            .iter()
                            .map(|z| z.cpu_ms.unwrap_or(z.elapsed_ms))
                            .sum();
                        row.synth_s[i].add(ms / 1e3);
                    }
                }
            }
            // Per instance facts (once per instance and sensor).
            if planner_seen.insert(r.instance.clone()) {
                for row in [a.rq2.entry(r.robots).or_default(), &mut a.rq2_all] {
                    row.instances += 1;
                    row.makespan.add(r.makespan as f64);
                    if let Some(p) = ann.planner_runtime_s {
                        row.planner_s.add(p);
                    }
                }
            }
        }
        let Some(sr) = r.schedule() else { continue };
        a.jobs.0 += 1;
        if a.verifiers.is_empty() {
            a.verifiers = sr.verifiers.iter().map(|v| v.verifier.clone()).collect();
            a.verifier_extra = sr
                .verifiers
                .iter()
                .map(|v| v.horizon - r.makespan.max(1))
                .collect();
        }
        if a.bold_extra.is_none() {
            a.bold_extra = sr.bold.first().map(|b| b.horizon - r.makespan.max(1));
        }
        let nv = a.verifiers.len();
        let vi = |name: &str| a.verifiers.iter().position(|v| v == name);
        let secure_rates: Vec<(usize, Rate)> = sr
            .verifiers
            .iter()
            .filter_map(|v| {
                vi(&v.verifier).map(|i| {
                    (
                        i,
                        Rate {
                            k: v.secure_count(),
                            n: v.secure.len(),
                        },
                    )
                })
            })
            .collect();
        let coobs = bold_of(&sr.bold, Detection::CoObservation);
        let loc = bold_of(&sr.bold, Detection::LocalizationOnly);
        for row in [a.rq2.entry(r.robots).or_default(), &mut a.rq2_all] {
            grow(&mut row.verify_s, nv);
            for v in &sr.verifiers {
                if let Some(i) = vi(&v.verifier) {
                    row.verify_s[i].add(v.cpu_ms.unwrap_or(v.elapsed_ms) / 1e3);
                }
            }
        }
        let job = ScheduleJob {
            lookahead: sr.average_lookahead,
            bold: coobs,
            secure: &secure_rates,
            nv,
        };
        let spec: Option<ScheduleSpec> = r.task.parse().ok();
        match spec {
            Some(ScheduleSpec::PK { p: 1, k }) => {
                // RQ3: every (1,k), binned by the attacker's inter-observation time.
                for (si, sc) in r.scenarios.iter().enumerate() {
                    let row = a.rq3.entry(sc.max_gap / GAP_BIN * GAP_BIN).or_default();
                    grow(&mut row.secure, nv);
                    for b in sr
                        .bold
                        .iter()
                        .filter(|b| b.detection == Detection::CoObservation)
                    {
                        if let Some(o) = b.outcomes.get(si) {
                            row.bold.add(o);
                        }
                    }
                    for v in &sr.verifiers {
                        if let (Some(i), Some(&s)) = (vi(&v.verifier), v.secure.get(si)) {
                            row.secure[i].add(s);
                        }
                    }
                }
                let row = a.rq4.entry(k).or_default();
                row.localization.merge(loc);
                row.coobs.merge(coobs);
                for sc in &r.scenarios {
                    row.reachable.add(sc.reachable);
                }
                for row in [
                    a.rq5.entry(k).or_default(),
                    a.rq5_by_robots.entry((r.robots, k)).or_default(),
                ] {
                    job.add_to_rq5(row, false);
                }
                job.add_to(a.rq6_ahead.entry(k).or_default());
                if k == 1 {
                    // (1,1) is also (k,k) for k = 1.
                    job.add_grouped(&mut a, 1);
                }
            }
            Some(ScheduleSpec::PK { p, k }) if p == k => {
                job.add_grouped(&mut a, k);
            }
            Some(ScheduleSpec::Robust) => {
                job.add_to(a.rq6_robust.get_or_insert_with(Rq6Row::default));
            }
            _ => {}
        }
    }
    a.instances = names.len();
    a
}

/// What one schedule job adds to RQ5 and RQ6.
struct ScheduleJob<'r> {
    /// The schedule's average lookahead.
    lookahead: f64,
    /// The bold attacker, co-observation detection.
    bold: BoldRates,
    /// Secure scenarios per verifier index.
    secure: &'r [(usize, Rate)],
    /// Number of verifiers.
    nv: usize,
}

impl ScheduleJob<'_> {
    /// Adds the job to one RQ6 row.
    fn add_to(&self, row: &mut Rq6Row) {
        grow(&mut row.secure, self.nv);
        row.lookahead.add(self.lookahead);
        row.bold.merge(self.bold);
        for &(i, rate) in self.secure {
            row.secure[i].merge(rate);
        }
    }

    /// Adds the job to the `(1,k)` columns of one RQ5 row, or to its `(k,k)` columns.
    fn add_to_rq5(&self, row: &mut Rq5Row, grouped: bool) {
        grow(&mut row.secure_ahead, self.nv);
        grow(&mut row.secure_grouped, self.nv);
        let (bold, secure) = if grouped {
            (&mut row.bold_grouped, &mut row.secure_grouped)
        } else {
            (&mut row.bold_ahead, &mut row.secure_ahead)
        };
        bold.merge(self.bold);
        for &(i, rate) in self.secure {
            secure[i].merge(rate);
        }
    }

    /// Adds a `(k,k)` job to RQ5's `(k,k)` columns and RQ6's `(k,k)` rows.
    fn add_grouped(&self, a: &mut Aggregates, k: usize) {
        self.add_to_rq5(a.rq5.entry(k).or_default(), true);
        self.add_to(a.rq6_grouped.entry(k).or_default());
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::record::*;

    pub(crate) fn bold(
        reached: &[Option<usize>],
        detected: &[Option<usize>],
        d: Detection,
    ) -> BoldRun {
        BoldRun {
            detection: d,
            horizon: 10,
            outcomes: reached
                .iter()
                .zip(detected)
                .map(|(&r, &d)| BoldResult {
                    reached_at: r,
                    detected_at: d,
                })
                .collect(),
            elapsed_ms: 1.0,
            cpu_ms: None,
        }
    }

    fn scenario(a: usize, gap: usize) -> Scenario {
        Scenario {
            attacker: a,
            forbidden: [0, 0],
            max_gap: gap,
            reachable: a != 3,
        }
    }

    /// A schedule job of 4 scenarios: under co-observation 3 reach the forbidden cell and
    /// 2 of them are never detected; under localization-only all 4 reach it, none detected.
    pub(crate) fn schedule_record(task: &str, robots: usize, secure: [bool; 4]) -> Record {
        Record {
            instance: format!("i{robots}"),
            sensor: "von-neumann".into(),
            task: task.into(),
            robots,
            makespan: 9,
            scenarios: vec![
                scenario(0, 2),
                scenario(1, 7),
                scenario(2, 12),
                scenario(3, 6),
            ],
            outcome: Outcome::Schedule(ScheduleResult {
                average_lookahead: 3.0,
                verifiers: vec![VerifierRun {
                    verifier: "paper@T".into(),
                    horizon: 9,
                    secure: secure.to_vec(),
                    first_not_secure: vec![None; 4],
                    reasons: vec![None; 4],
                    decisions: 36,
                    elapsed_ms: 2500.0,
                    cpu_ms: Some(2000.0),
                }],
                bold: vec![
                    // reached: 0 (undetected), 1 (detected), 2 (undetected); 3 not.
                    bold(
                        &[Some(3), Some(4), Some(5), None],
                        &[None, Some(2), None, None],
                        Detection::CoObservation,
                    ),
                    bold(
                        &[Some(3), Some(4), Some(5), Some(6)],
                        &[None, None, None, None],
                        Detection::LocalizationOnly,
                    ),
                ],
            }),
        }
    }

    /// An announce job of 4 scenarios (2 forbidden cells x 2 attackers): no mitigation
    /// misses both attacks that reach; HoLA (paper@T) lets 1 of 4 reach, undetected.
    pub(crate) fn announce_record(robots: usize) -> Record {
        let zone = |f: u32, reached: [Option<usize>; 2]| ZoneAnnouncement {
            forbidden: [f, 0],
            decision_times: 9,
            verified_times: 8,
            uniform_k: vec![2; 9],
            average_lookahead: 2.5,
            decisions: 50,
            elapsed_ms: 10.0,
            cpu_ms: Some(8.0),
            bold: bold(&reached, &[None, None], Detection::CoObservation),
        };
        Record {
            instance: format!("i{robots}"),
            sensor: "von-neumann".into(),
            task: "announce".into(),
            robots,
            makespan: 9,
            scenarios: vec![
                scenario(0, 2),
                scenario(1, 7),
                scenario(0, 2),
                scenario(1, 7),
            ],
            outcome: Outcome::Announce(AnnounceResult {
                planner_runtime_s: Some(0.5),
                syntheses: vec![Synthesis {
                    verifier: "paper@T".into(),
                    horizon: 9,
                    zones: vec![zone(1, [Some(4), None]), zone(2, [None, None])],
                }],
                full_plan: vec![
                    bold(
                        &[Some(3), None, Some(5), None],
                        &[None, None, None, None],
                        Detection::LocalizationOnly,
                    ),
                    bold(
                        &[Some(3), None, None, None],
                        &[Some(1), None, None, None],
                        Detection::CoObservation,
                    ),
                ],
            }),
        }
    }

    #[test]
    fn announce_records_give_rq1_and_rq2() {
        let a = aggregate(&[announce_record(10), announce_record(20)], "von-neumann");
        assert_eq!(a.jobs, (0, 2));
        let r = &a.rq1[&10];
        assert_eq!(r.no_mitigation.miss, Rate { k: 2, n: 2 });
        assert_eq!(r.no_mitigation.success, Rate { k: 2, n: 4 });
        assert_eq!(r.full_coobs.miss, Rate { k: 0, n: 1 });
        assert_eq!(r.hola[0].success, Rate { k: 1, n: 4 });
        assert_eq!(r.hola[0].miss, Rate { k: 1, n: 1 });
        assert_eq!(r.verified_times[0], Rate { k: 16, n: 18 });
        assert_eq!(r.fully_verified[0], Rate { k: 0, n: 2 });
        assert_eq!(a.rq1_all.hola[0].success, Rate { k: 2, n: 8 });
        // RQ2: one synthesis time per instance, the sum over its zones (CPU time).
        assert_eq!(a.rq2[&10].synth_s[0].mean(), Some(0.016));
        assert_eq!(a.rq2_all.planner_s.n, 2);
        assert_eq!(a.rq2_all.makespan.mean(), Some(9.0));
    }

    #[test]
    fn rates_count_success_over_all_and_miss_over_reached() {
        let rs = vec![
            schedule_record("(1,5)", 10, [true, true, false, true]),
            schedule_record("(5,5)", 10, [true, false, false, false]),
            schedule_record("(1,1)", 20, [true, true, true, true]),
            schedule_record("robust", 20, [false, false, false, true]),
            schedule_record("(1,5)", 10, [true, true, true, true]),
        ];
        let mut rs = rs;
        rs[4].sensor = "moore".into();
        let a = aggregate(&rs, "von-neumann");
        assert_eq!(a.jobs, (4, 0));
        assert_eq!(a.instances, 2);
        let r4 = &a.rq4[&5];
        assert_eq!(r4.coobs.success, Rate { k: 3, n: 4 });
        assert_eq!(
            r4.coobs.miss,
            Rate { k: 2, n: 3 },
            "miss is over reached cases"
        );
        assert_eq!(r4.localization.miss, Rate { k: 4, n: 4 });
        assert_eq!(r4.reachable, Rate { k: 3, n: 4 });
        let r5 = &a.rq5[&5];
        assert_eq!(r5.secure_ahead[0], Rate { k: 3, n: 4 });
        assert_eq!(r5.secure_grouped[0], Rate { k: 1, n: 4 });
        // (1,1) counts as (k,k) for k = 1 too.
        assert_eq!(a.rq5[&1].secure_grouped[0], Rate { k: 4, n: 4 });
        assert_eq!(
            a.rq5_by_robots[&(20, 1)].secure_ahead[0],
            Rate { k: 4, n: 4 }
        );
        // RQ3 bins over the (1,k) records: gaps 2 → 0, 6, 7 → 5, 12 → 10.
        assert_eq!(a.rq3[&0].secure[0], Rate { k: 2, n: 2 });
        assert_eq!(a.rq3[&5].secure[0], Rate { k: 4, n: 4 });
        assert_eq!(a.rq3[&10].secure[0], Rate { k: 1, n: 2 });
        assert_eq!(a.rq3[&5].bold.success, Rate { k: 2, n: 4 });
        let robust = a.rq6_robust.as_ref().unwrap();
        assert_eq!(robust.secure[0], Rate { k: 1, n: 4 });
        assert_eq!(robust.lookahead.mean(), Some(3.0));
        // RQ2: one verification time per schedule job.
        assert_eq!(a.rq2[&10].verify_s[0].n, 2);
        assert_eq!(a.rq2[&10].verify_s[0].mean(), Some(2.0));
        let m = aggregate(&rs, "moore");
        assert_eq!(m.rq4[&5].coobs.success, Rate { k: 3, n: 4 });
        assert_eq!(m.jobs, (1, 0));
    }

    #[test]
    fn rate_and_mean_edge_cases() {
        let mut r = Rate::default();
        assert_eq!(r.value(), None);
        assert_eq!(r.short(), "-");
        r.add(true);
        r.add(false);
        assert_eq!(r.percent(), Some(50.0));
        let (lo, hi) = r.wilson_percent();
        assert!(lo < 50.0 && hi > 50.0);
        let mut m = Mean::default();
        assert_eq!(m.mean(), None);
        m.add(3.0);
        m.add(1.0);
        assert_eq!((m.mean(), m.max), (Some(2.0), 3.0));
    }
}
