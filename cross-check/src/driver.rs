//! The cross-check run: generate cases, run every engine on every `(a, s)` (rayon over
//! cases), stream JSON Lines, summarize, shrink and draw what was found.

use crate::error::{Error, Result};
use crate::run::{run_case, shows_exact_brute, shows_violation, CaseResult, Class, FindingKind};
use crate::shrink::{mechanism, neighbours, shrink, size, window_needed};
use crate::stats::rate;
use engines::registry::default_engines;
use families::{generate, mix_family, Case, Family};
use instances::decision::{Guarantee, Verdict};
use instances::Engine;
use planner::rng::Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Settings of a run.
#[derive(Clone, Debug)]
pub struct Config {
    /// Number of cases (before sharding).
    pub cases: u64,
    /// The run's seed: case `i` has seed `case_seed(seed, i)`.
    pub seed: u64,
    /// The families, in turn.
    pub families: Vec<Family>,
    /// `(i, n)`: run only the cases with `index % n == i`.
    pub shard: (u64, u64),
    /// JSON Lines output, one line per `(a, s)`.
    pub jsonl: Option<PathBuf>,
    /// Folder for shrunk cases (YAML + SVG) and plots.
    pub out: Option<PathBuf>,
    /// Shrink at most this many findings per (engine, kind).
    pub shrink_per_engine: usize,
    /// Predicate calls per shrink.
    pub shrink_evals: usize,
    /// Neighbours tried by the local search around each shrunk finding.
    pub neighbours: usize,
    /// Show progress on stderr.
    pub progress: bool,
    /// Run only this generated case (family and case seed, as printed in records and
    /// shrunk files), instead of `cases` cases.
    pub only: Option<(Family, u64)>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            cases: 6000,
            seed: 1,
            families: Family::default_mix(),
            shard: (0, 1),
            jsonl: None,
            out: None,
            shrink_per_engine: 3,
            shrink_evals: 600,
            neighbours: 12,
            progress: false,
            only: None,
        }
    }
}

/// The seed of case `i` of a run with seed `seed` (splitmix of both).
pub fn case_seed(seed: u64, i: u64) -> u64 {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(i.wrapping_mul(0xD1B5_4A32_D192_ED03));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) % 1_000_000_000
}

/// One JSON Lines record: one `(a, s)` of one case.
#[derive(Serialize)]
struct PairRecord<'a> {
    /// The run's seed (case `case` of a run has seed `case_seed(run_seed, case)`).
    run_seed: u64,
    /// The engines compared, comma-separated.
    engines: &'a str,
    /// The hola version.
    hola: &'a str,
    case: u64,
    family: &'a str,
    seed: u64,
    grid: String,
    robots: usize,
    schedule: String,
    sensor: String,
    detection: String,
    horizon: usize,
    makespan: usize,
    attacker: usize,
    s: usize,
    verdicts: BTreeMap<&'a str, Option<Verdict>>,
    reference: Verdict,
    classes: BTreeMap<&'a str, Class>,
    exact_brute_disagree: Option<bool>,
}

fn records(r: &CaseResult, run_seed: u64, engines: &str) -> Vec<String> {
    let c = &r.case;
    let mut out = Vec::new();
    for a in 0..r.robots() {
        for s in 0..r.times {
            let i = a * r.times + s;
            let rec = PairRecord {
                run_seed,
                engines,
                hola: env!("CARGO_PKG_VERSION"),
                case: r.index,
                family: &c.family,
                seed: c.seed,
                grid: format!("{}x{}", c.grid.width(), c.grid.height()),
                robots: c.robots(),
                schedule: c.sched.label(),
                sensor: c.sensor.to_string(),
                detection: c.detection.to_string(),
                horizon: c.horizon,
                makespan: c.makespan(),
                attacker: a,
                s,
                verdicts: r
                    .runs
                    .iter()
                    .map(|e| (e.name.as_str(), e.verdict(r.times, a, s)))
                    .collect(),
                reference: r.reference[i],
                classes: r
                    .runs
                    .iter()
                    .zip(&r.classes)
                    .map(|(e, cl)| {
                        (
                            e.name.as_str(),
                            cl.get(i).copied().unwrap_or(Class::Skipped),
                        )
                    })
                    .collect(),
                exact_brute_disagree: r.exact_brute[i],
            };
            out.push(serde_json::to_string(&rec).expect("serializable"));
        }
    }
    out
}

/// Writes records in case order as results complete (a result waits only for the earlier
/// cases of its shard).
///
/// Invariant: `failed` holds the first write error; once set, nothing more is written and
/// [`run`] returns it (a run never ends "successfully" after a failed write).
struct Emitter {
    file: Option<std::io::BufWriter<std::fs::File>>,
    next: usize,
    pending: BTreeMap<usize, Vec<String>>,
    failed: Option<std::io::Error>,
}

impl Emitter {
    fn push(&mut self, pos: usize, lines: Vec<String>) {
        self.pending.insert(pos, lines);
        while let Some(lines) = self.pending.remove(&self.next) {
            if let (Some(f), None) = (&mut self.file, &self.failed) {
                let r = lines
                    .iter()
                    .try_for_each(|l| writeln!(f, "{l}"))
                    .and_then(|()| f.flush());
                self.failed = r.err();
            }
            self.next += 1;
        }
    }
}

/// A shrunk finding.
#[derive(Clone, Debug)]
pub struct Shrunk {
    /// What.
    pub kind: FindingKind,
    /// The engine.
    pub engine: String,
    /// The case it came from.
    pub from: Case,
    /// The shrunk case.
    pub case: Case,
    /// The attacker in the shrunk case.
    pub attacker: usize,
    /// The reductions applied.
    pub steps: Vec<String>,
    /// The mechanism signature ([`crate::shrink::mechanism`]).
    pub mechanism: Vec<String>,
    /// Neighbours (local search) that show the same class.
    pub neighbours_showing: usize,
    /// Neighbours tried.
    pub neighbours_tried: usize,
}

/// Everything a run produced.
pub struct Report {
    /// Per case, in index order.
    pub results: Vec<CaseResult>,
    /// Seeds that gave no case ([`Error::Skip`]), or cases that could not be run, with the
    /// reason.
    pub skipped: Vec<Error>,
    /// Shrunk findings.
    pub shrunk: Vec<Shrunk>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Runs the cross-check with `engines` (see the module docs).
///
/// # Errors
/// [`Error::NoFamily`], [`Error::BadShard`] for bad settings, [`Error::Write`] when an
/// output cannot be written.
pub fn run(cfg: &Config, engines: &[Box<dyn Engine>]) -> Result<Report> {
    let start = Instant::now();
    if cfg.families.is_empty() {
        return Err(Error::NoFamily);
    }
    let (si, sn) = cfg.shard;
    if sn == 0 || si >= sn {
        return Err(Error::BadShard {
            index: si,
            count: sn,
        });
    }
    let indices: Vec<u64> = if cfg.only.is_some() {
        vec![0]
    } else {
        (0..cfg.cases).filter(|i| i % sn == si).collect()
    };
    let file = match &cfg.jsonl {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(Error::io(p))?,
        )),
        None => None,
    };
    let emitter = Mutex::new(Emitter {
        file,
        next: 0,
        pending: BTreeMap::new(),
        failed: None,
    });
    let progress = crate::progress::Progress::new(indices.len() as u64, cfg.progress);
    let engine_list = engines
        .iter()
        .map(|e| e.name())
        .collect::<Vec<_>>()
        .join(",");
    let outcomes: Vec<Result<CaseResult>> = indices
        .par_iter()
        .enumerate()
        .map(|(pos, &i)| {
            let (family, seed) = cfg
                .only
                .unwrap_or_else(|| (mix_family(&cfg.families, i), case_seed(cfg.seed, i)));
            let r = generate(family, seed)
                .map_err(Error::from)
                .and_then(|case| announced(case, seed))
                .and_then(|case| run_case(i, &case, engines));
            let lines = r
                .as_ref()
                .map(|r| records(r, cfg.seed, &engine_list))
                .unwrap_or_default();
            emitter.lock().expect("emitter").push(pos, lines);
            progress.tick(r.as_ref().map(|r| r.findings.len()).unwrap_or(0));
            r
        })
        .collect();
    progress.finish();
    if let (Some(p), Some(e)) = (&cfg.jsonl, emitter.lock().expect("emitter").failed.take()) {
        return Err(Error::Write(hola_core::error::Error::Io {
            path: p.to_path_buf(),
            source: e,
        }));
    }
    let mut results = Vec::new();
    let mut skipped = Vec::new();
    for o in outcomes {
        match o {
            Ok(r) => results.push(r),
            Err(e) => skipped.push(e),
        }
    }
    let shrunk = shrink_findings(cfg, engines, &results);
    if let Some(dir) = &cfg.out {
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        for (k, sh) in shrunk.iter().enumerate() {
            write_shrunk(dir, k, sh, engines)?;
        }
    }
    Ok(Report {
        results,
        skipped,
        shrunk,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// For [`Family::Announce`] cases: the per-robot schedule that `hola announce` synthesizes
/// from the paper's verifier (`paper` for even seeds, `paper-reach` for odd ones), over the
/// case's forbidden cells and every attacker. Other cases pass unchanged.
///
/// # Errors
/// [`Error::Announce`] when the synthesis fails.
pub fn announced(mut case: Case, seed: u64) -> Result<Case> {
    if case.family != Family::Announce.name() {
        return Ok(case);
    }
    let engine = if seed % 2 == 0 {
        verifier::PaperVariant::Paper
    } else {
        verifier::PaperVariant::PaperReach
    };
    let plan = case.plan();
    let attackers: Vec<usize> = (0..case.robots()).collect();
    let a = verifier::announce::Synthesis {
        grid: &case.grid,
        plan: &plan,
        zones: &[case.forbidden()],
        attackers: &attackers,
        sensor: case.sensor,
        horizon: case.horizon,
        mode: verifier::announce::Mode::PerRobot,
    }
    .run(verifier::announce::Prover::Paper(engine))
    .map_err(Error::Announce)?;
    case.sched = families::Sched::Custom {
        label: format!("announce-{engine}"),
        horizons: a.schedule.horizons,
    };
    Ok(case)
}

/// A shrinking predicate.
type Pred<'e> = dyn Fn(&Case, usize) -> bool + Sync + 'e;

fn find<'e>(engines: &'e [Box<dyn Engine>], name: &str) -> Option<&'e dyn Engine> {
    engines
        .iter()
        .find(|e| e.name() == name)
        .map(|e| e.as_ref())
}

/// What makes two findings likely to be different mechanisms before they are shrunk: the
/// family, whether the finding needs its window ([`window_needed`]), whether a forbidden
/// cell is an obstacle, the sensor.
fn diversity_key(c: &Case, needs_window: bool) -> (String, bool, bool, String) {
    (
        c.family.clone(),
        needs_window,
        c.zones.iter().any(|z| !c.grid.is_free(z.cell)),
        c.sensor.to_string(),
    )
}

/// The predicate that a shrunk case of a finding of `kind` by `engine` must keep showing.
fn predicate<'e>(
    kind: FindingKind,
    engine: &str,
    engines: &'e [Box<dyn Engine>],
    exact: &'e dyn Engine,
    brute: Option<&'e dyn Engine>,
) -> Option<Box<Pred<'e>>> {
    Some(match kind {
        FindingKind::Violation => {
            let e = find(engines, engine)?;
            Box::new(move |c: &Case, a: usize| shows_violation(c, e, exact, a))
        }
        _ => {
            let b = brute?;
            Box::new(move |c: &Case, a: usize| shows_exact_brute(c, exact, b, a))
        }
    })
}

/// Shrinks up to `cfg.shrink_per_engine` findings per (engine, kind), preferring distinct
/// families and shapes ([`diversity_key`]: one finding per key first, in case order, then
/// the next ones); then searches their neighbourhoods. A finding that needs its window is
/// shrunk within that class (it keeps needing a window), so that delta debugging does not
/// trade the window for a wall and report the other mechanism twice.
pub fn shrink_findings(
    cfg: &Config,
    engines: &[Box<dyn Engine>],
    results: &[CaseResult],
) -> Vec<Shrunk> {
    let Some(exact) = find(engines, "exact") else {
        return Vec::new();
    };
    let brute = find(engines, "brute");
    // Every finding to shrink, per (kind, engine), in case order.
    let mut found: BTreeMap<(FindingKind, String), Vec<(&CaseResult, usize)>> = BTreeMap::new();
    for r in results {
        for f in &r.findings {
            if matches!(f.kind, FindingKind::Violation | FindingKind::ExactBrute) {
                found
                    .entry((f.kind, f.engine.clone()))
                    .or_default()
                    .push((r, f.attacker));
            }
        }
    }
    let mut jobs: Vec<(FindingKind, String, Case, usize, bool)> = Vec::new();
    for ((kind, engine), v) in found {
        let Some(shows) = predicate(kind, &engine, engines, exact, brute) else {
            continue;
        };
        let mut seen = Vec::new();
        let mut first = Vec::new();
        let mut rest = Vec::new();
        // At most 64 candidates are examined (each costs a few engine runs).
        for (r, a) in v.into_iter().take(64) {
            if first.len() >= cfg.shrink_per_engine {
                break;
            }
            let start = r.case.to_custom();
            if !shows(&start, a) {
                continue;
            }
            let needs_window = window_needed(&start, a, &*shows);
            let key = diversity_key(&start, needs_window);
            let job = (kind, engine.clone(), start, a, needs_window);
            if seen.contains(&key) {
                rest.push(job);
            } else {
                seen.push(key);
                first.push(job);
            }
        }
        let missing = cfg.shrink_per_engine.saturating_sub(first.len());
        first.extend(rest.into_iter().take(missing));
        jobs.extend(first);
    }
    jobs.into_par_iter()
        .filter_map(|(kind, engine, start, a, keep_window)| {
            let shows = predicate(kind, &engine, engines, exact, brute)?;
            let within =
                |c: &Case, a: usize| shows(c, a) && (!keep_window || window_needed(c, a, &*shows));
            let (case, attacker, steps) = shrink(&start, a, &within, cfg.shrink_evals);
            let mech = mechanism(&case, attacker, &*shows);
            let mut rng = Rng::new(case.seed ^ 0x5eed);
            let nb = neighbours(&case, &mut rng, cfg.neighbours);
            let showing = nb.iter().filter(|d| shows(d, attacker)).count();
            Some(Shrunk {
                kind,
                engine,
                from: start,
                case,
                attacker,
                steps,
                mechanism: mech,
                neighbours_showing: showing,
                neighbours_tried: nb.len(),
            })
        })
        .collect()
}

/// The file stem of a shrunk finding.
pub fn stem(k: usize, sh: &Shrunk) -> String {
    let kind = match sh.kind {
        FindingKind::Violation => "violation",
        FindingKind::ExactBrute => "exact-brute",
        FindingKind::CertificateRejected => "certificate",
        FindingKind::FalseAttack => "false-attack",
    };
    format!("{kind}-{}-{}-{k}", sh.engine, sh.mechanism.join("+"))
}

/// Writes a shrunk finding as a scenario YAML (replayable with `hola verify --scenario` /
/// `hola exact --scenario`) and an SVG drawing of the attack.
///
/// # Errors
/// [`Error::ShrunkInvalid`] when the shrunk case is not a scenario, [`Error::Write`] when a
/// file cannot be written.
pub fn write_shrunk(
    dir: &Path,
    k: usize,
    sh: &Shrunk,
    engines: &[Box<dyn Engine>],
) -> Result<PathBuf> {
    let base = dir.join(stem(k, sh));
    let mut sc = sh.case.scenario().map_err(Error::ShrunkInvalid)?;
    sc.attackers = vec![sh.attacker];
    sc.description = Some(format!(
        "cross-check: {:?} of engine `{}` for robot r{} (mechanism {}), shrunk from {} seed {} by: {}. {}",
        sh.kind,
        sh.engine,
        sh.attacker,
        sh.mechanism.join("+"),
        sh.from.family,
        sh.from.seed,
        if sh.steps.is_empty() { "nothing".into() } else { sh.steps.join(", ") },
        sh.case.summary()
    ));
    let yaml = base.with_extension("yaml");
    sc.save(&yaml).map_err(Error::Write)?;
    let svg = base.with_extension("svg");
    let drawing = crate::draw::draw_case(&sh.case, sh.attacker, find(engines, "exact"), &sh.engine);
    std::fs::write(&svg, drawing).map_err(Error::io(&svg))?;
    Ok(yaml)
}

/// Per-engine counts over some cases.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Cases.
    pub cases: usize,
    /// `(a, s)` pairs decided by the engine.
    pub pairs: usize,
    /// Per class.
    pub classes: BTreeMap<Class, usize>,
    /// Pairs where the reference is Secure (denominator of the gap).
    pub ref_secure: usize,
    /// Attackers.
    pub attackers: usize,
    /// Attackers the engine certifies.
    pub certified: usize,
    /// Attackers with a soundness violation.
    pub violations: usize,
    /// Cases with a soundness violation.
    pub violating_cases: usize,
    /// Attackers the reference proves limiting.
    pub limiting: usize,
    /// Of those, attackers the engine does not certify.
    pub gap_attackers: usize,
}

/// Counts of engine `k` over `results`.
pub fn counts(results: &[&CaseResult], name: &str) -> Counts {
    let mut c = Counts::default();
    for r in results {
        let Some(k) = r.engine(name) else { continue };
        let run = &r.runs[k];
        if run.skipped.is_some() {
            continue;
        }
        c.cases += 1;
        let lim = r.limiting_attackers();
        let mut violated_case = false;
        for (a, &limiting) in lim.iter().enumerate() {
            c.attackers += 1;
            let cert = run.certifies(r.times, a);
            c.certified += usize::from(cert);
            let mut v = false;
            for s in 0..r.times {
                let i = a * r.times + s;
                let cl = r.classes[k][i];
                if cl == Class::Skipped {
                    continue;
                }
                c.pairs += 1;
                *c.classes.entry(cl).or_default() += 1;
                c.ref_secure += usize::from(r.reference[i] == Verdict::Secure);
                v |= cl == Class::Violation;
            }
            c.violations += usize::from(v);
            violated_case |= v;
            if limiting {
                c.limiting += 1;
                c.gap_attackers += usize::from(!cert);
            }
        }
        c.violating_cases += usize::from(violated_case);
    }
    c
}

/// The engines of a report that are compared against the reference (all but exact and
/// brute), with their guarantees.
pub fn compared(results: &[CaseResult]) -> Vec<(String, Guarantee)> {
    let mut v: Vec<(String, Guarantee)> = Vec::new();
    for r in results {
        for run in &r.runs {
            if !v.iter().any(|(n, _)| *n == run.name) {
                v.push((run.name.clone(), run.guarantee));
            }
        }
    }
    v
}

/// The summary tables of a report (deterministic for a given seed and engine list, except
/// where an exact budget ran out).
pub fn summary(rep: &Report) -> String {
    let mut s = String::new();
    let res: Vec<&CaseResult> = rep.results.iter().collect();
    let pairs: usize = res.iter().map(|r| r.robots() * r.times).sum();
    let attackers: usize = res.iter().map(|r| r.robots()).sum();
    let count_ref = |v: Verdict| {
        res.iter()
            .flat_map(|r| r.reference.iter())
            .filter(|&&x| x == v)
            .count()
    };
    let eb_checked: usize = res
        .iter()
        .flat_map(|r| r.exact_brute.iter())
        .filter(|x| x.is_some())
        .count();
    let eb_bad: usize = res
        .iter()
        .flat_map(|r| r.exact_brute.iter())
        .filter(|x| **x == Some(true))
        .count();
    let certs: usize = res.iter().map(|r| r.certificates_checked).sum();
    let rejected: usize = res
        .iter()
        .flat_map(|r| &r.findings)
        .filter(|f| f.kind == FindingKind::CertificateRejected)
        .count();
    let _ = writeln!(
        s,
        "{} cases ({} seeds skipped), {pairs} (a, s) pairs, {attackers} attackers",
        res.len(),
        rep.skipped.len()
    );
    let _ = writeln!(
        s,
        "reference (exact, else brute): {} attack / {} secure / {} unknown (budget)",
        count_ref(Verdict::Attack),
        count_ref(Verdict::Secure),
        count_ref(Verdict::Unknown)
    );
    let _ = writeln!(
        s,
        "exact vs brute: {eb_checked} pairs both final, {eb_bad} disagree; {certs} certificates checked, {rejected} rejected or engine errors"
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| engine | guarantee | cases | (a, s) | agree | violation | disagreement | gap | false attack | budget | attackers certified | violations: attackers (cases) | gap per (a, s) [95% CI] | gap per attacker [95% CI] |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (name, g) in compared(&rep.results) {
        let c = counts(&res, &name);
        let cl = |k: Class| c.classes.get(&k).copied().unwrap_or(0);
        let _ = writeln!(
            s,
            "| {name} | {g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} ({}) | {} | {} |",
            c.cases,
            c.pairs,
            cl(Class::Agree),
            cl(Class::Violation),
            cl(Class::Disagreement),
            cl(Class::Gap),
            cl(Class::FalseAttack),
            cl(Class::BudgetUnknown),
            c.certified,
            c.violations,
            c.violating_cases,
            rate(cl(Class::Gap), c.ref_secure),
            rate(c.gap_attackers, c.limiting)
        );
    }
    type Key = fn(&CaseResult) -> String;
    let dims: [(&str, Key); 6] = [
        ("family", |r| r.case.family.clone()),
        ("grid", |r| {
            format!("{}x{}", r.case.grid.width(), r.case.grid.height())
        }),
        ("robots", |r| r.robots().to_string()),
        ("schedule", |r| r.case.sched.label()),
        ("sensor", |r| r.case.sensor.to_string()),
        ("horizon", |r| r.case.horizon_class().to_string()),
    ];
    for (dim, key) in dims {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| {dim} | engine | cases | (a, s) | violations: attackers (cases) | disagreements | gap per (a, s) [95% CI] | gap per attacker [95% CI] |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        let mut groups: BTreeMap<String, Vec<&CaseResult>> = BTreeMap::new();
        for r in &res {
            groups.entry(key(r)).or_default().push(r);
        }
        for (g, rs) in &groups {
            for (name, _) in compared(&rep.results) {
                if name == "exact" || name == "brute" {
                    continue;
                }
                let c = counts(rs, &name);
                if c.cases == 0 {
                    continue;
                }
                let cl = |k: Class| c.classes.get(&k).copied().unwrap_or(0);
                let _ = writeln!(
                    s,
                    "| {g} | {name} | {} | {} | {} ({}) | {} | {} | {} |",
                    c.cases,
                    c.pairs,
                    c.violations,
                    c.violating_cases,
                    cl(Class::Disagreement),
                    rate(cl(Class::Gap), c.ref_secure),
                    rate(c.gap_attackers, c.limiting)
                );
            }
        }
    }
    if !rep.shrunk.is_empty() {
        let _ = writeln!(s);
        let _ = writeln!(s, "shrunk findings:");
        for (k, sh) in rep.shrunk.iter().enumerate() {
            let (n, t, h, cells, _, _) = size(&sh.case);
            let _ = writeln!(
                s,
                "  {}: {n} robots, T = {t}, H = {h}, {}x{} ({cells} cells), from {} seed {}; neighbours showing it {}/{}; {}",
                stem(k, sh),
                sh.case.grid.width(),
                sh.case.grid.height(),
                sh.from.family,
                sh.from.seed,
                sh.neighbours_showing,
                sh.neighbours_tried,
                sh.case.summary()
            );
        }
    }
    s
}

/// Whether the report shows a soundness violation of an engine claiming soundness
/// (`Certified`/`Exact`), an exact/brute disagreement or a rejected certificate: the
/// CI's failure condition.
pub fn ci_failures(rep: &Report) -> Vec<String> {
    let mut out = Vec::new();
    for r in &rep.results {
        for f in &r.findings {
            let claims = r
                .runs
                .iter()
                .find(|x| x.name == f.engine)
                .is_some_and(|x| x.guarantee != Guarantee::Unchecked);
            let bad = match f.kind {
                FindingKind::Violation => claims,
                FindingKind::ExactBrute | FindingKind::CertificateRejected => true,
                FindingKind::FalseAttack => claims,
            };
            if bad {
                out.push(format!(
                    "case {} ({} seed {}): {:?} of {} at r{}: {}",
                    r.index, r.case.family, r.case.seed, f.kind, f.engine, f.attacker, f.note
                ));
            }
        }
    }
    out
}

/// The default engine list (re-exported for the command).
pub fn engines() -> Vec<Box<dyn Engine>> {
    default_engines()
}
