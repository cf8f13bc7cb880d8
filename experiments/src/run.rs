//! Running jobs: one [`Record`] per job, jobs in parallel on worker threads
//! ([`run_jobs`]), each instance loaded once.
//!
//! What a job computes is fixed by its task and the [`Config`]'s semantic settings only
//! (not by which research questions asked for it), and it is deterministic up to its
//! timings: the bold attacker is deterministic, and so are the verifiers and the synthesis.

use crate::benchmark::{Benchmark, LoadedInstance};
use crate::clock::Stopwatch;
use crate::config::{BoldChoice, Config, VerifierConfig};
use crate::error::{Error, Result};
use crate::jobs::{Job, JobKey, Task};
use crate::record::{
    AnnounceResult, BoldRun, Outcome, Record, Scenario, ScheduleResult, Synthesis, VerifierRun,
    ZoneAnnouncement,
};
use crate::stealthy::{run_scenarios, Verification};
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::ProblemView;
use instances::Schedule;
use instances::ScheduleSpec;
use instances::SensorModel;
use std::collections::HashSet;
use verifier::announce::Mode;
use verifier::{CertifiedEngine, EngineKind};

/// Builds the certified engine for a problem of `robots` robots on a grid of `cells`
/// cells (the caller decides on the exact engine's SAT refuter, which this crate does not
/// depend on).
pub type CertifiedFactory<'a> = &'a (dyn Fn(usize, usize) -> CertifiedEngine + Sync);

/// Receives each job's result as soon as it is there (see [`run_jobs`]); an error stops the
/// run.
pub type Sink<'a, E> = &'a (dyn Fn(&Job, Result<Record>) -> std::result::Result<(), E> + Sync);

/// Average lookahead of `schedule` for a plan of makespan `t`: the mean over robots and
/// decision times `s < T` of `h_i(s) − s − 1`, each capped at `T − s` (SEMANTICS §3: steps
/// past the plan's end carry no information; at least 1, the next step is always
/// announced). 0 for `T = 0`.
pub fn average_lookahead(schedule: &Schedule, t: usize) -> f64 {
    let mut sum = 0usize;
    let mut n = 0usize;
    for row in &schedule.horizons {
        for (s, &h) in row.iter().enumerate().take(t) {
            sum += (h.saturating_sub(s + 1)).min(t - s).max(1);
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        sum as f64 / n as f64
    }
}

/// `schedule` with at least `n` decision times: missing entries repeat the row's last
/// horizon, raised to `s + 2` (SEMANTICS §3's requirements hold).
pub fn extend_schedule(schedule: &Schedule, n: usize) -> Schedule {
    let mut out = schedule.clone();
    for row in &mut out.horizons {
        while row.len() < n {
            let s = row.len();
            let last = row.last().copied().unwrap_or(0);
            row.push(last.max(s + 2));
        }
    }
    out
}

/// A one-thread pool, so that a part that is parallel inside runs on the calling
/// thread's CPU account (see [`crate::clock`]).
fn one_thread(job: &Job) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| job_error(job, Error::Thread(e)))
}

/// `source` as the error of `job` ([`Error::Job`]).
fn job_error(job: &Job, source: Error) -> Error {
    Error::Job {
        instance: job.instance.clone(),
        task: job.task.to_string(),
        source: Box::new(source),
    }
}

/// The scenarios of an instance (forbidden-major) with their inter-observation times and
/// reachability.
fn scenarios(
    inst: &LoadedInstance,
    config: &Config,
    sensor: SensorModel,
    bold_horizon: usize,
) -> (Vec<Cell>, Vec<usize>, Vec<Scenario>) {
    let g = &inst.instance.grid;
    let plan = &inst.plan;
    let cells = inst.forbidden_cells(config.forbidden).to_vec();
    let attackers = inst.attackers(config.attackers);
    let co = simulation::coobs::co_observations(g, plan, sensor, plan.makespan());
    let mut out = Vec::with_capacity(cells.len() * attackers.len());
    for &f in &cells {
        let mut allowed = g.free().clone();
        allowed.insert(f);
        for &a in &attackers {
            let d = g.distances_within(plan.at(a, 0), &allowed)[f.index()];
            out.push(Scenario {
                attacker: a,
                forbidden: inst.xy(f),
                max_gap: co.max_gap(a),
                reachable: (d as usize) <= bold_horizon,
            });
        }
    }
    (cells, attackers, out)
}

/// The bold attacker's runs of one job: on the job's instance, with the job's sensor model
/// and the bold horizon `H`; each run names its schedule, detection mode and scenarios.
struct BoldRuns<'a> {
    job: &'a Job,
    inst: &'a LoadedInstance,
    /// No forbidden cell: each scenario names its own.
    none: Forbidden,
    horizon: usize,
    choice: BoldChoice,
}

impl<'a> BoldRuns<'a> {
    fn new(
        job: &'a Job,
        inst: &'a LoadedInstance,
        horizon: usize,
        choice: BoldChoice,
    ) -> BoldRuns<'a> {
        BoldRuns {
            job,
            inst,
            none: Forbidden::none(&inst.instance.grid),
            horizon,
            choice,
        }
    }

    /// The bold attacker on `pairs` (forbidden cell, attacker) under `schedule` and
    /// `detection`.
    fn run(
        &self,
        schedule: &Schedule,
        spec: Option<&ScheduleSpec>,
        detection: Detection,
        pairs: &[(Cell, usize)],
    ) -> Result<BoldRun> {
        let watch = Stopwatch::start();
        let problem = ProblemView {
            grid: &self.inst.instance.grid,
            plan: &self.inst.plan,
            schedule,
            forbidden: &self.none,
            sensor: self.job.sensor,
            horizon: self.horizon,
            detection,
        };
        let outcomes = crate::bold::simulate_scenarios(&problem, pairs, self.choice, spec)
            .map_err(|e| job_error(self.job, e))?;
        Ok(BoldRun {
            detection,
            horizon: self.horizon,
            outcomes,
            elapsed_ms: watch.wall_ms(),
            cpu_ms: watch.cpu_ms(),
        })
    }
}

/// Runs one job on its loaded instance.
pub fn run_job(
    inst: &LoadedInstance,
    job: &Job,
    config: &Config,
    certified: CertifiedFactory<'_>,
) -> Result<Record> {
    let g = &inst.instance.grid;
    let plan = &inst.plan;
    let t = plan.makespan();
    let robots = plan.num_robots();
    let bold_h = t.max(1) + config.bold_extra_horizon;
    // Every schedule covers every decision time any part of the job asks for.
    let n_times = t.max(1) + config.max_extra_horizon() + 1;
    let (cells, attackers, scen) = scenarios(inst, config, job.sensor, bold_h);
    let bold_runs = BoldRuns::new(job, inst, bold_h, config.bold);
    let pairs: Vec<(Cell, usize)> = cells
        .iter()
        .flat_map(|&f| attackers.iter().map(move |&a| (f, a)))
        .collect();
    let outcome = match &job.task {
        Task::Schedule(spec) => {
            let sched = Schedule::from_spec(spec, plan, n_times)
                .map_err(|e| job_error(job, Error::Schedule(e)))?;
            let mut verifiers = Vec::with_capacity(config.verifiers.len());
            for vc in &config.verifiers {
                verifiers.push(verifier_run(
                    job, inst, &sched, &cells, &attackers, vc, certified,
                )?);
            }
            let mut bold = Vec::with_capacity(2);
            for det in [Detection::CoObservation, Detection::LocalizationOnly] {
                bold.push(bold_runs.run(&sched, Some(spec), det, &pairs)?);
            }
            Outcome::Schedule(ScheduleResult {
                average_lookahead: average_lookahead(&sched, t),
                verifiers,
                bold,
            })
        }
        Task::Announce => {
            let mut syntheses = Vec::with_capacity(config.verifiers.len());
            for vc in &config.verifiers {
                let h = vc.horizon(t);
                let mut zones = Vec::with_capacity(cells.len());
                for &f in &cells {
                    let zone = [Forbidden::single(g, f)];
                    let watch = Stopwatch::start();
                    let synthesis = verifier::announce::Synthesis {
                        grid: g,
                        plan,
                        zones: &zone,
                        attackers: &attackers,
                        sensor: job.sensor,
                        horizon: h,
                        mode: Mode::Uniform,
                    };
                    let failed = |source| {
                        job_error(
                            job,
                            Error::Synthesis {
                                verifier: vc.to_string(),
                                source,
                            },
                        )
                    };
                    let (ann, cpu_ms) = match vc.engine.paper_variant() {
                        Some(variant) => {
                            let ann = synthesis
                                .run(verifier::announce::Prover::Paper(variant))
                                .map_err(failed)?;
                            (ann, watch.cpu_ms())
                        }
                        // Its row checks run in parallel: in a one-thread pool the whole
                        // synthesis is on one thread's CPU account (the run's parallelism
                        // comes from the jobs).
                        None => {
                            let engine = certified(robots, g.num_cells());
                            let (ann, cpu) = one_thread(job)?.install(|| {
                                let w = Stopwatch::start();
                                let ann =
                                    synthesis.run(verifier::announce::Prover::Certified(&engine));
                                (ann, w.cpu_ms())
                            });
                            (ann.map_err(failed)?, cpu)
                        }
                    };
                    let elapsed_ms = watch.wall_ms();
                    let sched = extend_schedule(&ann.schedule, n_times);
                    let zone_pairs: Vec<(Cell, usize)> =
                        attackers.iter().map(|&a| (f, a)).collect();
                    let bold =
                        bold_runs.run(&sched, None, Detection::CoObservation, &zone_pairs)?;
                    zones.push(ZoneAnnouncement {
                        forbidden: inst.xy(f),
                        decision_times: ann.verified.len(),
                        verified_times: ann.verified.iter().filter(|&&v| v).count(),
                        uniform_k: ann.uniform_k.clone(),
                        average_lookahead: average_lookahead(&sched, t),
                        decisions: ann.decisions_computed,
                        elapsed_ms,
                        cpu_ms,
                        bold,
                    });
                }
                syntheses.push(Synthesis {
                    verifier: vc.to_string(),
                    horizon: h,
                    zones,
                });
            }
            let full = Schedule::full(robots, n_times, n_times);
            let mut full_plan = Vec::with_capacity(2);
            for det in [Detection::LocalizationOnly, Detection::CoObservation] {
                full_plan.push(bold_runs.run(&full, None, det, &pairs)?);
            }
            Outcome::Announce(AnnounceResult {
                planner_runtime_s: inst.planner_runtime_s,
                syntheses,
                full_plan,
            })
        }
    };
    Ok(Record {
        instance: inst.name.clone(),
        sensor: job.sensor.to_string(),
        task: job.task.to_string(),
        robots,
        makespan: t,
        scenarios: scen,
        outcome,
    })
}

fn verifier_run(
    job: &Job,
    inst: &LoadedInstance,
    sched: &Schedule,
    cells: &[Cell],
    attackers: &[usize],
    vc: &VerifierConfig,
    certified: CertifiedFactory<'_>,
) -> Result<VerifierRun> {
    let g = &inst.instance.grid;
    let plan = &inst.plan;
    let h = vc.horizon(plan.makespan());
    let engine;
    let how = match vc.engine {
        EngineKind::Certified => {
            engine = certified(plan.num_robots(), g.num_cells());
            Verification::Engine(&engine)
        }
        other => Verification::Paper(other.paper_variant().expect("a paper engine")),
    };
    let watch = Stopwatch::start();
    let out = run_scenarios(
        &verifier::stealthy::Scenarios {
            grid: g,
            plan,
            schedule: sched,
            forbidden_cells: cells,
            attackers,
            sensor: job.sensor,
            horizon: h,
        },
        how,
    )
    .map_err(|source| {
        job_error(
            job,
            Error::Verification {
                verifier: vc.to_string(),
                source,
            },
        )
    })?;
    let cpu_ms = watch.cpu_ms();
    Ok(VerifierRun {
        verifier: vc.to_string(),
        horizon: h,
        secure: out.iter().map(|o| o.secure).collect(),
        first_not_secure: out.iter().map(|o| o.first_not_secure).collect(),
        reasons: out.iter().map(|o| o.reason.clone()).collect(),
        decisions: out.iter().map(|o| o.decisions).sum(),
        elapsed_ms: out.iter().map(|o| o.elapsed_ns).sum::<u64>() as f64 / 1e6,
        cpu_ms,
    })
}

/// What the jobs of a run share: the benchmark they are about, the run's settings and the
/// maker of the certified engine.
#[derive(Clone, Copy)]
pub struct Experiment<'a> {
    /// The benchmark folder (instances are loaded from it).
    pub bench: &'a Benchmark,
    /// The run's settings.
    pub config: &'a Config,
    /// Builds the certified engine of each problem.
    pub certified: CertifiedFactory<'a>,
}

/// Runs `jobs` of `experiment` (skipping those whose key is in `skip`) on `threads` worker
/// threads and hands each result to `sink` as soon as it is there, in completion order (the
/// call returns when every job is done).
///
/// The workers are plain threads that take jobs in list order, one job at a time: a job
/// runs on one thread from start to end, so its CPU times are its own (the certified
/// synthesis, parallel inside, runs in a one-thread pool; no work-stealing wait
/// mixes jobs on a thread, and no more than `threads` jobs are ever in flight). The jobs of
/// one instance share one load of it, dropped when its last job is done; a load error is
/// the result of each of its jobs. Workers stop taking jobs once `stop()` is true or `sink`
/// returned an error (the first such error is returned).
pub fn run_jobs<E: Send>(
    experiment: Experiment<'_>,
    jobs: &[Job],
    skip: &HashSet<JobKey>,
    threads: usize,
    stop: &(dyn Fn() -> bool + Sync),
    sink: Sink<'_, E>,
) -> std::result::Result<(), E> {
    let Experiment {
        bench,
        config,
        certified,
    } = experiment;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::{Arc, Mutex};
    // Instance-major order, as in the job list.
    let mut names: Vec<&str> = Vec::new();
    let mut todo: Vec<(usize, &Job)> = Vec::new();
    for j in jobs.iter().filter(|j| !skip.contains(&j.key())) {
        let gi = match names.iter().position(|n| *n == j.instance) {
            Some(i) => i,
            None => {
                names.push(&j.instance);
                names.len() - 1
            }
        };
        todo.push((gi, j));
    }
    todo.sort_by_key(|&(gi, _)| gi);
    type Loaded = std::result::Result<Arc<LoadedInstance>, Arc<Error>>;
    let cache: Vec<Mutex<Option<Loaded>>> = names.iter().map(|_| Mutex::new(None)).collect();
    let left: Vec<AtomicUsize> = names
        .iter()
        .enumerate()
        .map(|(gi, _)| AtomicUsize::new(todo.iter().filter(|(g, _)| *g == gi).count()))
        .collect();
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let first_error: Mutex<Option<E>> = Mutex::new(None);
    let worker = || loop {
        if stop() || failed.load(Ordering::SeqCst) {
            return;
        }
        let i = next.fetch_add(1, Ordering::SeqCst);
        let Some(&(gi, job)) = todo.get(i) else {
            return;
        };
        let inst: Loaded = {
            let mut slot = cache[gi].lock().unwrap_or_else(|e| e.into_inner());
            slot.get_or_insert_with(|| bench.load(names[gi]).map(Arc::new).map_err(Arc::new))
                .clone()
        };
        let res = match &inst {
            Ok(inst) => run_job(inst, job, config, certified),
            Err(e) => Err(job_error(job, Error::Shared(Arc::clone(e)))),
        };
        drop(inst);
        if left[gi].fetch_sub(1, Ordering::SeqCst) == 1 {
            *cache[gi].lock().unwrap_or_else(|e| e.into_inner()) = None;
        }
        if let Err(e) = sink(job, res) {
            failed.store(true, Ordering::SeqCst);
            first_error
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(e);
            return;
        }
    };
    std::thread::scope(|sc| {
        for _ in 0..threads.max(1) {
            sc.spawn(worker);
        }
    });
    match first_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A benchmark folder of `n` generated instances (12x12, 18 obstacles, 5 robots).
    fn bench(dir: &std::path::Path, n: usize) -> (Benchmark, Vec<String>) {
        use formats::lmrp;
        std::fs::create_dir_all(dir.join("maps")).unwrap();
        std::fs::create_dir_all(dir.join("plans")).unwrap();
        let mut names = Vec::new();
        let mut seed = 0;
        while names.len() < n {
            seed += 1;
            let Ok((inst, plan)) =
                planner::generate::random_instance_with_plan(12, 12, 18, 5, seed)
            else {
                continue;
            };
            let name = format!("inst{seed}");
            std::fs::write(
                dir.join("maps").join(format!("{name}.yaml")),
                lmrp::write_instance(&inst),
            )
            .unwrap();
            std::fs::write(
                dir.join("plans").join(format!("{name}.yaml")),
                lmrp::write_plan(&inst, &plan),
            )
            .unwrap();
            names.push(name);
        }
        (Benchmark::open(dir).unwrap(), names)
    }

    fn collect(
        b: &Benchmark,
        jobs: &[Job],
        config: &Config,
        skip: &HashSet<JobKey>,
        threads: usize,
    ) -> Vec<Record> {
        let out = std::sync::Mutex::new(Vec::new());
        let certified = |_: usize, _: usize| CertifiedEngine::default();
        let experiment = Experiment {
            bench: b,
            config,
            certified: &certified,
        };
        run_jobs::<Error>(experiment, jobs, skip, threads, &|| false, &|_, r| {
            out.lock().unwrap().push(r?);
            Ok(())
        })
        .unwrap();
        let mut v = out.into_inner().unwrap();
        v.sort_by_key(Record::key);
        v
    }

    #[test]
    fn run_jobs_gives_every_job_one_record_whatever_the_threads_and_skips() {
        let tmp = tempfile::tempdir().unwrap();
        let (b, names) = bench(tmp.path(), 2);
        let config = Config {
            ks: vec![1, 3],
            attackers: 3,
            forbidden: 2,
            verifiers: vec![
                VerifierConfig::new(EngineKind::Paper, 0),
                VerifierConfig::new(EngineKind::Certified, 0),
            ],
            ..Config::default()
        };
        let jobs = crate::jobs::job_list(&names, &config, crate::config::Shard::ALL);
        assert_eq!(jobs.len(), 2 * 5);
        let one = collect(&b, &jobs, &config, &HashSet::new(), 1);
        let three = collect(&b, &jobs, &config, &HashSet::new(), 3);
        let keys: Vec<JobKey> = one.iter().map(Record::key).collect();
        let mut want: Vec<JobKey> = jobs.iter().map(Job::key).collect();
        want.sort();
        assert_eq!(keys, want, "every job once");
        let strip = |v: &[Record]| v.iter().map(Record::without_timings).collect::<Vec<_>>();
        assert_eq!(strip(&one), strip(&three), "deterministic up to timings");
        for r in &one {
            assert_eq!(r.scenarios.len(), 6, "{}", r.key());
            match &r.outcome {
                Outcome::Schedule(s) => {
                    assert_eq!(s.verifiers.len(), 2);
                    for v in &s.verifiers {
                        assert_eq!(v.secure.len(), 6);
                        assert_eq!(v.reasons.len(), 6);
                        for (sec, why) in v.secure.iter().zip(&v.reasons) {
                            assert_eq!(*sec, why.is_none(), "a reason iff not secure");
                        }
                    }
                    assert_eq!(s.bold.len(), 2);
                    for b in &s.bold {
                        assert_eq!(b.outcomes.len(), 6);
                    }
                }
                Outcome::Announce(a) => {
                    assert_eq!(a.syntheses.len(), 2);
                    for s in &a.syntheses {
                        assert_eq!(s.zones.len(), 2);
                        for z in &s.zones {
                            assert_eq!(z.bold.outcomes.len(), 3, "one per attacker");
                            assert!(z.verified_times <= z.decision_times);
                        }
                    }
                    assert_eq!(a.full_plan.len(), 2);
                }
            }
        }
        // Skipped jobs do not run.
        let skip: HashSet<JobKey> = want.iter().step_by(2).cloned().collect();
        let rest = collect(&b, &jobs, &config, &skip, 2);
        assert_eq!(rest.len(), jobs.len() - skip.len());
        assert!(rest.iter().all(|r| !skip.contains(&r.key())));
    }

    #[test]
    fn a_missing_plan_is_the_error_of_each_job_of_its_instance() {
        let tmp = tempfile::tempdir().unwrap();
        let (b, names) = bench(tmp.path(), 2);
        std::fs::remove_file(b.plan_path(&names[0])).unwrap();
        let config = Config {
            ks: vec![1],
            rqs: [crate::config::Rq::Rq4].into_iter().collect(),
            attackers: 2,
            forbidden: 1,
            verifiers: vec![VerifierConfig::new(EngineKind::Paper, 0)],
            ..Config::default()
        };
        let jobs = crate::jobs::job_list(&names, &config, crate::config::Shard::ALL);
        let errors = std::sync::Mutex::new(Vec::new());
        let certified = |_: usize, _: usize| CertifiedEngine::default();
        let experiment = Experiment {
            bench: &b,
            config: &config,
            certified: &certified,
        };
        run_jobs::<Error>(experiment, &jobs, &HashSet::new(), 2, &|| false, &|j, r| {
            if let Err(e) = r {
                errors
                    .lock()
                    .unwrap()
                    .push((j.instance.clone(), e.to_string()));
            }
            Ok(())
        })
        .unwrap();
        let errors = errors.into_inner().unwrap();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].0, names[0]);
        assert!(errors[0].1.contains("cannot read"), "{errors:?}");
    }

    #[test]
    fn average_lookahead_caps_at_the_plan_end() {
        // T = 4, (1,1): h(s) = s + 2, lookahead 1 everywhere.
        let s = Schedule::pk(1, 1, 2, 6);
        assert_eq!(average_lookahead(&s, 4), 1.0);
        // (1,10): lookahead min(10, T - s) = 4, 3, 2, 1 for s = 0..4.
        let s = Schedule::pk(1, 10, 1, 6);
        assert_eq!(average_lookahead(&s, 4), 2.5);
        assert_eq!(average_lookahead(&s, 0), 0.0);
    }

    #[test]
    fn extended_schedules_keep_semantics_3() {
        let s = Schedule::pk(3, 3, 2, 4);
        let e = extend_schedule(&s, 9);
        assert_eq!(e.num_times(), 9);
        assert_eq!(&e.horizons[0][..4], &s.horizons[0][..]);
        assert!(e.check().is_empty(), "{:?}", e.check());
        assert_eq!(extend_schedule(&s, 2), s, "never shortened");
    }
}
