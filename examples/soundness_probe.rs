//! Differential soundness probe of the fast verifier against the exact engine
//! (SEMANTICS §6).
//!
//! For many small generated scenarios it runs both verifier engines ([`Engine::Paper`],
//! [`Engine::PaperReach`]) and `exact::decide` at every attacker `a` and decision time
//! `s < min(T, H)`, and counts, per engine:
//! - **soundness violations** (SEMANTICS §6): attackers `a` for which the verifier answers
//!   `Secure` at *every* `s < min(T, H)` while exact finds an `Attack` at some `(a, s)`;
//! - **per-`(a, s)` disagreements**: verifier `Secure`, exact `Attack` at that `s` (data,
//!   not violations: a single `Secure` promises less, see the verifier's crate docs);
//! - the **incompleteness gap**: verifier `Unknown` where exact says `Secure`, per `(a, s)`,
//!   and per attacker (exact proves every `s` secure, the verifier does not).
//!
//! Scenarios (all drawn from `instances::rng::Rng`, seeds printed): grids `W x H` with
//! `W, H ∈ 4..=7` and `1..=WH/8` obstacles, 2..=5 robots
//! (`instances::generate::random_instance_with_plan(W, H, obstacles, robots, seed)`),
//! schedules `(1,1)`, `(1,2)`, `(1,3)`, `(2,2)`, `(1,5)` and full announcement, horizons
//! `H ∈ {T, T+2, T+3, T+4}`, sensors von Neumann and Moore, co-observation detection, and
//! one always-forbidden cell: an obstacle next to a free cell opened to the attacker
//! (SEMANTICS §7) or a free cell that the plan never stands on.
//!
//! `--wide` draws other scenarios (seeded separately) that add, mixed by seed: 1..=3
//! forbidden cells (opened obstacles or free cells), each with probability 1/2 forbidden
//! only in a window `[from, until]` (SEMANTICS §1; a windowed free cell may lie on the plan
//! outside its window), sensors `manhattan:2` and `chebyshev:2` besides von Neumann and
//! Moore, schedules `(p,k)` with `p < k` (`(2,3)`, `(3,4)`, `(3,5)`, `(2,5)`) and robust
//! (`Schedule::from_spec(&ScheduleSpec::Robust, ..)`) besides `(1,2)`, `(1,5)` and full,
//! and horizons `H ∈ {T-3, …, T+3}` (so often `H < T`). It prints the figures per dimension.
//! In every mode the probe also checks that the verifier and exact use the same decision
//! times `0..min(T, H)` and both refuse the next one.
//!
//! Every scenario with a violation is written (inline, replayable with `hola verify` /
//! `hola exact`) to `docs/counterexamples/seed-<seed>.yaml` with the violating attackers;
//! the first `--minimize N` of them are shrunk greedily (drop robots, shorten the horizon
//! and the plan, remove obstacles, drop forbidden cells, unbound windows, use the von
//! Neumann sensor, cut border rows and columns, while the violation stays)
//! and written as `seed-<seed>-min.yaml`, with the verifier's decisions and the exact
//! engine's attack walk printed.
//!
//! ```text
//! cargo run --release --example soundness_probe -- [--cases N] [--first-seed S]
//!     [--dense | --wide] [--brute] [--minimize N] [--out DIR] [--no-dump] [--seed S]
//!     [--self-test]
//! ```
//!
//! `--cases` (default 2000) scenarios with seeds `S..S+N` (`--first-seed`, default 1);
//! `--dense` draws up to `WH/3` obstacles and 2..=6 robots instead; `--wide` see above (with
//! up to `WH/6` obstacles and 2..=5 robots); `--seed S` runs that one seed (of the mode
//! given) and prints every decision; `--brute` also decides every `(a, s)` that fits
//! `exact::brute` (at most 25 cells, 4 robots, `H ≤ 8`, 20 000 continuations, 200 000 walk
//! prefixes) and counts where it contradicts exact's final verdicts (a check of the exact
//! side; minimized cases always get it); `--out` defaults to `docs/counterexamples` of the
//! workspace; `--no-dump` writes no file. `--self-test` checks that the probe can fail: exact
//! then uses localization-only detection (SEMANTICS §4), which the verifier does not model,
//! so violations must be reported (and the first one minimized); nothing is written. Exact
//! budgets: 5 s per SAT call, 20 s per `(a, s)` (a budget-out is counted as exact `Unknown`
//! and never as an attack). Results: `docs/counterexamples/README.md`.

use exact::{Budget, Detection};
use instances::rng::Rng;
use instances::scenario::Scenario;
use instances::{
    Agent, Cell, Forbidden, ForbiddenZone, Grid, Instance, Plan, Schedule, ScheduleSpec,
    SensorModel,
};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use verifier::{Engine, Verifier};

const ENGINES: [Engine; 2] = [Engine::Paper, Engine::PaperReach];

/// An announcement schedule kind (SEMANTICS §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sched {
    Pk(usize, usize),
    Full,
    /// `instances::robust_horizons` of the plan.
    Robust,
}

impl Sched {
    fn label(self) -> String {
        match self {
            Sched::Pk(p, k) => format!("({p},{k})"),
            Sched::Full => "full".into(),
            Sched::Robust => "robust".into(),
        }
    }
}

/// How the forbidden cell was chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FKind {
    OpenedObstacle,
    FreeOffPlan,
    /// A free cell (`--wide`), possibly on the plan outside its window.
    Free,
}

/// One forbidden cell with its inclusive window `[from, until]` (`until = usize::MAX`:
/// unbounded), SEMANTICS §1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Zone {
    cell: Cell,
    from: usize,
    until: usize,
    kind: FKind,
}

impl Zone {
    fn always(cell: Cell, kind: FKind) -> Zone {
        Zone {
            cell,
            from: 0,
            until: usize::MAX,
            kind,
        }
    }

    fn windowed(&self) -> bool {
        self.from != 0 || self.until != usize::MAX
    }
}

/// One scenario in a form that the minimizer can edit.
#[derive(Clone, Debug)]
struct Case {
    seed: u64,
    grid: Grid,
    names: Vec<String>,
    paths: Vec<Vec<Cell>>,
    /// The forbidden zones (one always-forbidden cell except in `--wide`).
    forbidden: Vec<Zone>,
    sched: Sched,
    horizon: usize,
    sensor: SensorModel,
    /// Detection mode of the exact engine: co-observation (SEMANTICS §4) except in
    /// `--self-test`.
    detection: Detection,
}

impl Case {
    fn plan(&self) -> Plan {
        Plan {
            paths: self.paths.clone(),
        }
    }

    fn makespan(&self) -> usize {
        self.plan().makespan()
    }

    fn times(&self) -> usize {
        self.makespan().min(self.horizon)
    }

    fn schedule(&self) -> Schedule {
        let n = self.paths.len();
        match self.sched {
            Sched::Pk(p, k) => Schedule::pk(p, k, n, self.horizon),
            Sched::Full => Schedule::full(n, self.horizon, self.horizon),
            Sched::Robust => Schedule::from_spec(&ScheduleSpec::Robust, &self.plan(), self.horizon)
                .expect("robust is not a custom schedule"),
        }
    }

    fn forbidden(&self) -> Forbidden {
        match self.forbidden.as_slice() {
            [z] if !z.windowed() => Forbidden::single(&self.grid, z.cell),
            zones => {
                let zones: Vec<ForbiddenZone> = zones
                    .iter()
                    .map(|z| {
                        let (x, y) = self.grid.xy(z.cell);
                        ForbiddenZone {
                            x: x as i64,
                            y: y as i64,
                            from: (z.from != 0).then_some(z.from),
                            until: (z.until != usize::MAX).then_some(z.until),
                        }
                    })
                    .collect();
                Forbidden::new(&self.grid, &zones).expect("zones lie inside the grid")
            }
        }
    }

    fn is_forbidden_cell(&self, cell: Cell) -> bool {
        self.forbidden.iter().any(|z| z.cell == cell)
    }

    /// Category tags of the case for the `--wide` breakdown.
    fn tags(&self) -> Vec<String> {
        let t = self.makespan();
        let mut v = vec![
            format!("schedule {}", self.sched.label()),
            format!("sensor {}", self.sensor),
            format!("{} forbidden cell(s)", self.forbidden.len()),
            if self.forbidden.iter().any(Zone::windowed) {
                "some window bounded".into()
            } else {
                "no window bounded".into()
            },
        ];
        v.push(
            match self.horizon.cmp(&t) {
                std::cmp::Ordering::Less => "H < T",
                std::cmp::Ordering::Equal => "H = T",
                std::cmp::Ordering::Greater => "H > T",
            }
            .into(),
        );
        v
    }

    fn instance(&self) -> Instance {
        Instance {
            grid: self.grid.clone(),
            agents: self
                .paths
                .iter()
                .zip(&self.names)
                .map(|(p, name)| Agent {
                    name: name.clone(),
                    start: p[0],
                    goal: p[p.len() - 1],
                })
                .collect(),
        }
    }

    /// The scenario file form (checks every invariant of SEMANTICS §1–§3).
    fn scenario(&self, attackers: &[usize], note: &str) -> Result<Scenario, String> {
        let mut sc = Scenario::new(
            self.instance(),
            self.plan(),
            self.schedule(),
            self.forbidden(),
            self.sensor,
            self.horizon,
        )
        .map_err(|e| e.to_string())?;
        sc.attackers = attackers.to_vec();
        sc.seed = Some(self.seed);
        sc.detection = self.detection;
        sc.description = Some(format!("{}; {note}", self.summary()));
        Ok(sc)
    }

    fn valid(&self) -> bool {
        self.makespan() >= 1 && self.horizon >= 1 && self.scenario(&[], "").is_ok()
    }

    fn summary(&self) -> String {
        let zones: Vec<String> = self
            .forbidden
            .iter()
            .map(|z| {
                let (fx, fy) = self.grid.xy(z.cell);
                let window = match (z.from, z.until) {
                    (0, usize::MAX) => String::new(),
                    (f, usize::MAX) => format!(" from {f}"),
                    (f, u) => format!(" in [{f}, {u}]"),
                };
                let kind = match z.kind {
                    FKind::OpenedObstacle => "(opened obstacle)",
                    FKind::FreeOffPlan => "(free cell off the plan)",
                    FKind::Free => "(free cell)",
                };
                format!("({fx},{fy}){window} {kind}")
            })
            .collect();
        format!(
            "{}x{} grid, {} obstacles, {} robots, T = {}, H = {}, schedule {}, sensor {}, \
             forbidden {}",
            self.grid.width(),
            self.grid.height(),
            self.grid.obstacles().len(),
            self.paths.len(),
            self.makespan(),
            self.horizon,
            self.sched.label(),
            self.sensor,
            zones.join(", ")
        )
    }
}

/// Draws the scenario of `seed`; `None` (with the reason) when it cannot be built.
fn generate(seed: u64, dense: bool) -> Result<Case, String> {
    let mut rng = Rng::new(seed ^ 0x5eed_50f7_0b5e_55ed);
    let w = 4 + rng.below(4) as u32;
    let h = 4 + rng.below(4) as u32;
    let per = if dense { 3 } else { 8 };
    let obstacles = 1 + rng.index(((w * h) as usize / per).max(1));
    let robots = 2 + rng.index(if dense { 5 } else { 4 });
    let scheds = [
        Sched::Pk(1, 1),
        Sched::Pk(1, 2),
        Sched::Pk(1, 3),
        Sched::Pk(2, 2),
        Sched::Pk(1, 5),
        Sched::Full,
    ];
    let sched = scheds[rng.index(scheds.len())];
    let extra = [0usize, 2, 3, 4][rng.index(4)];
    let sensor = if rng.chance(1, 2) {
        SensorModel::VonNeumann
    } else {
        SensorModel::Moore
    };
    let want_obstacle = rng.chance(1, 2);
    let (inst, plan) =
        instances::generate::random_instance_with_plan(w, h, obstacles, robots, seed)
            .map_err(|e| format!("generation: {e}"))?;
    let t = plan.makespan();
    if t == 0 {
        return Err("makespan 0".into());
    }
    let g = &inst.grid;
    let opened: Vec<Cell> = g
        .blocked()
        .iter()
        .filter(|&c| g.neighbours4(c).any(|d| g.is_free(d)))
        .collect();
    let off_plan: Vec<Cell> = g
        .free()
        .iter()
        .filter(|&c| (0..plan.num_robots()).all(|i| (0..=t).all(|u| plan.at(i, u) != c)))
        .collect();
    let (kind, cell) = match (want_obstacle, opened.is_empty(), off_plan.is_empty()) {
        (_, true, true) => return Err("no candidate forbidden cell".into()),
        (true, false, _) | (false, false, true) => {
            (FKind::OpenedObstacle, opened[rng.index(opened.len())])
        }
        _ => (FKind::FreeOffPlan, off_plan[rng.index(off_plan.len())]),
    };
    let case = Case {
        seed,
        grid: inst.grid.clone(),
        names: inst.agents.iter().map(|a| a.name.clone()).collect(),
        paths: plan.paths.clone(),
        forbidden: vec![Zone::always(cell, kind)],
        sched,
        horizon: t + extra,
        sensor,
        detection: Detection::CoObservation,
    };
    if !case.valid() {
        return Err(format!(
            "invalid scenario: {}",
            case.scenario(&[], "").err().unwrap_or_default()
        ));
    }
    Ok(case)
}

/// The schedules of `--wide`: general `(p,k)` with `p < k`, robust, and a few of the
/// default ones (to mix them with the other new dimensions).
const WIDE_SCHEDS: [Sched; 9] = [
    Sched::Pk(2, 3),
    Sched::Pk(3, 5),
    Sched::Pk(2, 5),
    Sched::Pk(3, 4),
    Sched::Robust,
    Sched::Robust,
    Sched::Pk(1, 2),
    Sched::Pk(1, 5),
    Sched::Full,
];

/// Draws the `--wide` scenario of `seed`: like [`generate`], plus 1..=3 forbidden cells
/// (each bounded by a window `[from, until]` with probability 1/2; a windowed free cell may
/// lie on the plan outside its window), radius-2 sensors, the schedules [`WIDE_SCHEDS`] and
/// horizons `H ∈ {T-3, T-2, T-1, T, T, T+2, T+3}` (at least 1).
fn generate_wide(seed: u64) -> Result<Case, String> {
    let mut rng = Rng::new(seed ^ 0x0a1d_e5ee_d0f1_d1de);
    let w = 4 + rng.below(4) as u32;
    let h = 4 + rng.below(4) as u32;
    let obstacles = 1 + rng.index(((w * h) as usize / 6).max(1));
    let robots = 2 + rng.index(4);
    let sched = WIDE_SCHEDS[rng.index(WIDE_SCHEDS.len())];
    let extra = [-3i64, -2, -1, 0, 0, 2, 3][rng.index(7)];
    let sensor = [
        SensorModel::VonNeumann,
        SensorModel::Moore,
        SensorModel::Manhattan(2),
        SensorModel::Chebyshev(2),
    ][rng.index(4)];
    let nzones = 1 + rng.index(3);
    let (inst, plan) =
        instances::generate::random_instance_with_plan(w, h, obstacles, robots, seed)
            .map_err(|e| format!("generation: {e}"))?;
    let t = plan.makespan();
    if t == 0 {
        return Err("makespan 0".into());
    }
    let horizon = (t as i64 + extra).max(1) as usize;
    let g = &inst.grid;
    let opened: Vec<Cell> = g
        .blocked()
        .iter()
        .filter(|&c| g.neighbours4(c).any(|d| g.is_free(d)))
        .collect();
    let free: Vec<Cell> = g.free().iter().collect();
    let on_plan = |c: Cell, from: usize, until: usize| {
        (0..plan.num_robots()).any(|i| (from..=until.min(horizon)).any(|u| plan.at(i, u) == c))
    };
    let mut zones: Vec<Zone> = Vec::new();
    let mut tries = 0;
    while zones.len() < nzones && tries < 40 {
        tries += 1;
        let windowed = rng.chance(1, 2);
        let (from, until) = if windowed {
            let from = rng.index(t + 1);
            let until = if rng.chance(1, 4) {
                usize::MAX
            } else {
                from + rng.index(4)
            };
            (from, until)
        } else {
            (0, usize::MAX)
        };
        let (kind, cell) = if !opened.is_empty() && rng.chance(1, 2) {
            (FKind::OpenedObstacle, opened[rng.index(opened.len())])
        } else {
            (FKind::Free, free[rng.index(free.len())])
        };
        if zones.iter().any(|z| z.cell == cell)
            || (kind == FKind::Free && on_plan(cell, from, until))
        {
            continue;
        }
        zones.push(Zone {
            cell,
            from,
            until,
            kind,
        });
    }
    if zones.is_empty() {
        return Err("no candidate forbidden cell".into());
    }
    let case = Case {
        seed,
        grid: inst.grid.clone(),
        names: inst.agents.iter().map(|a| a.name.clone()).collect(),
        paths: plan.paths.clone(),
        forbidden: zones,
        sched,
        horizon,
        sensor,
        detection: Detection::CoObservation,
    };
    if !case.valid() {
        return Err(format!(
            "invalid scenario: {}",
            case.scenario(&[], "").err().unwrap_or_default()
        ));
    }
    Ok(case)
}

/// Whether the verifier and exact use the same decision times `0..min(T, H)` and both
/// refuse the first time past them (SEMANTICS §5; matters for `H < T`).
fn times_agree(c: &Case) -> bool {
    let (plan, sched, forb) = (c.plan(), c.schedule(), c.forbidden());
    let v = Verifier::new(
        verifier::Problem {
            grid: &c.grid,
            plan: &plan,
            schedule: &sched,
            forbidden: &forb,
            sensor: c.sensor,
            horizon: c.horizon,
        },
        Engine::Paper,
    )
    .expect("a checked case fits the verifier");
    let p = exact_problem(c);
    let times = c.times();
    let mut ok = v.decision_times() == (0..times)
        && exact::announce::decision_times(&p) == (0..times)
        && v.decide(0, times).is_err();
    if times == c.horizon {
        ok &= exact::decide(&p, 0, times, &budget()).is_err();
    }
    ok
}

/// Exact's answer at one `(a, s)`.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Ex {
    Secure,
    Attack(Vec<Cell>),
    Unknown,
}

fn budget() -> Budget {
    Budget {
        query_time: Some(Duration::from_secs(5)),
        total_time: Some(Duration::from_secs(20)),
        ..Budget::default()
    }
}

fn exact_problem(c: &Case) -> exact::Problem {
    exact::Problem::new(
        c.grid.clone(),
        c.plan(),
        c.sensor,
        c.forbidden(),
        c.schedule(),
        c.horizon,
        c.detection,
    )
    .expect("a checked case is a valid exact problem")
}

fn exact_one(p: &exact::Problem, a: usize, s: usize) -> Ex {
    match exact::decide(p, a, s, &budget()).expect("valid query").outcome {
        instances::Outcome::Secure { .. } => Ex::Secure,
        instances::Outcome::Attack { walk } => Ex::Attack(walk),
        instances::Outcome::Unknown { .. } => Ex::Unknown,
    }
}

/// The verifier's decisions of one engine, `[a][s]`.
fn verifier_all(c: &Case, engine: Engine, attackers: &[usize]) -> Vec<Vec<verifier::Decision>> {
    let (plan, sched, forb) = (c.plan(), c.schedule(), c.forbidden());
    let v = Verifier::new(
        verifier::Problem {
            grid: &c.grid,
            plan: &plan,
            schedule: &sched,
            forbidden: &forb,
            sensor: c.sensor,
            horizon: c.horizon,
        },
        engine,
    )
    .expect("a checked case fits the verifier");
    let mut out = vec![Vec::new(); c.paths.len()];
    for d in v.decide_all_sequential(attackers) {
        out[d.attacker].push(d);
    }
    for row in &mut out {
        row.sort_by_key(|d| d.s);
    }
    out
}

/// Counts of one engine over some cases.
#[derive(Clone, Debug, Default)]
struct Counts {
    secure: usize,
    unknown: usize,
    disagree: usize,
    gap: usize,
    attackers_certified: usize,
    violations: usize,
    gap_attackers: usize,
}

impl Counts {
    fn add(&mut self, o: &Counts) {
        self.secure += o.secure;
        self.unknown += o.unknown;
        self.disagree += o.disagree;
        self.gap += o.gap;
        self.attackers_certified += o.attackers_certified;
        self.violations += o.violations;
        self.gap_attackers += o.gap_attackers;
    }
}

/// The result of one case.
#[derive(Clone, Debug)]
struct CaseResult {
    case: Case,
    pairs: usize,
    attackers: usize,
    exact_attack: usize,
    exact_secure: usize,
    exact_unknown: usize,
    exact_limiting: usize,
    counts: [Counts; 2],
    /// Per engine, the violating attackers.
    violators: [Vec<usize>; 2],
    /// Whether both sides use the decision times `0..min(T, H)` ([`times_agree`]).
    times_ok: bool,
    /// `--brute`: `(a, s)` pairs that `exact::brute` decided, and those where it
    /// contradicts exact's final verdict.
    brute_checked: usize,
    brute_mismatch: usize,
}

/// `--brute`: decides every `(a, s)` of `c` with `exact::brute` (small limits; `None` per
/// `s` it cannot enumerate) and returns `(checked, mismatches)` against `ex`.
fn brute_check(c: &Case, p: &exact::Problem, ex: &[Vec<Ex>]) -> (usize, usize) {
    let limits = exact::brute::Limits {
        continuations: 20_000,
        walk_nodes: 200_000,
        ..exact::brute::Limits::default()
    };
    let (mut checked, mut bad) = (0, 0);
    for s in 0..c.times() {
        let Ok(ys) = exact::brute::continuations(p, s, &limits) else {
            continue;
        };
        for (a, row) in ex.iter().enumerate() {
            let Ok(v) = exact::brute::decide_given(p, a, s, &ys, &limits) else {
                continue;
            };
            let agree = match (&v, &row[s]) {
                (_, Ex::Unknown) => continue,
                (exact::brute::BruteVerdict::Secure, Ex::Secure) => true,
                (exact::brute::BruteVerdict::Attack(_), Ex::Attack(_)) => true,
                _ => false,
            };
            checked += 1;
            if !agree {
                bad += 1;
                println!(
                    "  brute/exact mismatch: seed {} a={a} s={s}: brute {v:?}, exact {}",
                    c.seed,
                    ex_str(&c.grid, &row[s])
                );
            }
        }
    }
    (checked, bad)
}

fn run_case(c: &Case, verbose: bool, brute: bool) -> CaseResult {
    let n = c.paths.len();
    let attackers: Vec<usize> = (0..n).collect();
    let p = exact_problem(c);
    let times = c.times();
    let ex: Vec<Vec<Ex>> = attackers
        .iter()
        .map(|&a| (0..times).map(|s| exact_one(&p, a, s)).collect())
        .collect();
    let (brute_checked, brute_mismatch) = if brute {
        brute_check(c, &p, &ex)
    } else {
        (0, 0)
    };
    let mut r = CaseResult {
        case: c.clone(),
        pairs: n * times,
        attackers: n,
        exact_attack: 0,
        exact_secure: 0,
        exact_unknown: 0,
        exact_limiting: 0,
        counts: Default::default(),
        violators: Default::default(),
        times_ok: times_agree(c),
        brute_checked,
        brute_mismatch,
    };
    for row in &ex {
        for e in row {
            match e {
                Ex::Secure => r.exact_secure += 1,
                Ex::Attack(_) => r.exact_attack += 1,
                Ex::Unknown => r.exact_unknown += 1,
            }
        }
        if row.iter().all(|e| *e == Ex::Secure) {
            r.exact_limiting += 1;
        }
    }
    for (k, &engine) in ENGINES.iter().enumerate() {
        let dec = verifier_all(c, engine, &attackers);
        let cnt = &mut r.counts[k];
        for a in 0..n {
            assert_eq!(
                dec[a].len(),
                times,
                "verifier decision times = 0..min(T, H)"
            );
            for s in 0..times {
                let sec = dec[a][s].is_secure();
                if sec {
                    cnt.secure += 1;
                } else {
                    cnt.unknown += 1;
                }
                if sec && matches!(ex[a][s], Ex::Attack(_)) {
                    cnt.disagree += 1;
                }
                if !sec && ex[a][s] == Ex::Secure {
                    cnt.gap += 1;
                }
                if verbose {
                    let d = &dec[a][s];
                    println!(
                        "  {engine} a={a} s={s}: verifier {:?} ({:?}, u* = {:?}, Q = {:?}, witness {:?}); exact {:?}",
                        d.verdict, d.branch, d.u_star, xy_list(&c.grid, &d.q_set),
                        d.witness.map(|q| c.grid.xy(q)), ex_str(&c.grid, &ex[a][s])
                    );
                }
            }
            let certified = dec[a].iter().all(|d| d.is_secure());
            let exact_all_secure = ex[a].iter().all(|e| *e == Ex::Secure);
            if certified {
                cnt.attackers_certified += 1;
                if ex[a].iter().any(|e| matches!(e, Ex::Attack(_))) {
                    cnt.violations += 1;
                    r.violators[k].push(a);
                }
            } else if exact_all_secure {
                cnt.gap_attackers += 1;
            }
        }
    }
    r
}

fn xy_list(g: &Grid, cells: &[Cell]) -> Vec<(u32, u32)> {
    cells.iter().map(|&c| g.xy(c)).collect()
}

fn ex_str(g: &Grid, e: &Ex) -> String {
    match e {
        Ex::Secure => "Secure".into(),
        Ex::Unknown => "Unknown".into(),
        Ex::Attack(w) => format!("Attack, walk {:?}", xy_list(g, w)),
    }
}

/// Whether attacker `a` is a soundness violation of `engine` in `c`.
fn violates(c: &Case, engine: Engine, a: usize) -> bool {
    if !c.valid() || a >= c.paths.len() {
        return false;
    }
    let dec = verifier_all(c, engine, &[a]);
    if !dec[a].iter().all(|d| d.is_secure()) {
        return false;
    }
    let p = exact_problem(c);
    (0..c.times()).any(|s| matches!(exact_one(&p, a, s), Ex::Attack(_)))
}

/// Cuts column `x` (or row `y`) out of the grid, if no plan cell and not the forbidden cell
/// lies on it.
fn cut_line(c: &Case, col: bool, at: u32) -> Option<Case> {
    let g = &c.grid;
    let (w, h) = (g.width(), g.height());
    if (col && w <= 2) || (!col && h <= 2) {
        return None;
    }
    let on_line = |cell: Cell| {
        let (x, y) = g.xy(cell);
        if col {
            x == at
        } else {
            y == at
        }
    };
    if c.forbidden.iter().any(|z| on_line(z.cell)) || c.paths.iter().flatten().any(|&p| on_line(p))
    {
        return None;
    }
    let (nw, nh) = if col { (w - 1, h) } else { (w, h - 1) };
    let map = |cell: Cell| -> Cell {
        let (x, y) = g.xy(cell);
        let (x, y) = if col && x > at {
            (x - 1, y)
        } else if !col && y > at {
            (x, y - 1)
        } else {
            (x, y)
        };
        Cell(y * nw + x)
    };
    let obstacles: Vec<(u32, u32)> = g
        .blocked()
        .iter()
        .filter(|&o| !on_line(o))
        .map(|o| {
            let m = map(o);
            (m.0 % nw, m.0 / nw)
        })
        .collect();
    let mut d = c.clone();
    d.grid = Grid::with_obstacles(nw, nh, &obstacles);
    d.paths = c
        .paths
        .iter()
        .map(|p| p.iter().map(|&q| map(q)).collect())
        .collect();
    for z in &mut d.forbidden {
        z.cell = map(z.cell);
    }
    Some(d)
}

/// Candidate one-step reductions of `(c, a)`.
fn reductions(c: &Case, a: usize) -> Vec<(String, Case, usize)> {
    let mut out = Vec::new();
    let n = c.paths.len();
    for j in (0..n).filter(|&j| j != a) {
        let mut d = c.clone();
        d.paths.remove(j);
        d.names.remove(j);
        out.push((
            format!("drop robot {}", c.names[j]),
            d,
            a - usize::from(j < a),
        ));
    }
    if c.horizon > 1 {
        let mut d = c.clone();
        d.horizon -= 1;
        out.push(("H - 1".into(), d, a));
    }
    let t = c.makespan();
    if t >= 2 {
        let mut d = c.clone();
        d.paths = c.plan().padded(t).paths;
        out.push(("cut the plan's last step".into(), d.clone(), a));
        d.horizon = c.horizon.saturating_sub(1).max(1);
        out.push(("cut the plan's last step and H - 1".into(), d, a));
        let mut d = c.clone();
        d.paths = c
            .paths
            .iter()
            .map(|p| {
                if p.len() > 1 {
                    p[1..].to_vec()
                } else {
                    p.clone()
                }
            })
            .collect();
        d.horizon = c.horizon.saturating_sub(1).max(1);
        out.push(("drop the plan's first step and H - 1".into(), d, a));
    }
    if c.forbidden.len() > 1 {
        for k in 0..c.forbidden.len() {
            let mut d = c.clone();
            let z = d.forbidden.remove(k);
            out.push((format!("drop forbidden cell {:?}", c.grid.xy(z.cell)), d, a));
        }
    }
    for k in 0..c.forbidden.len() {
        let z = c.forbidden[k];
        if z.windowed() {
            let mut d = c.clone();
            d.forbidden[k].from = 0;
            d.forbidden[k].until = usize::MAX;
            out.push((
                format!("unbound the window of {:?}", c.grid.xy(z.cell)),
                d,
                a,
            ));
        }
    }
    for o in c.grid.blocked().iter().filter(|&o| !c.is_forbidden_cell(o)) {
        let mut d = c.clone();
        d.grid.set_blocked(o, false);
        out.push((format!("remove obstacle {:?}", c.grid.xy(o)), d, a));
    }
    let (w, h) = (c.grid.width(), c.grid.height());
    for (col, at) in [(true, 0), (true, w - 1), (false, 0), (false, h - 1)] {
        if let Some(d) = cut_line(c, col, at) {
            let what = if col { "column" } else { "row" };
            out.push((format!("cut {what} {at}"), d, a));
        }
    }
    if c.sensor != SensorModel::VonNeumann {
        let mut d = c.clone();
        d.sensor = SensorModel::VonNeumann;
        out.push(("sensor von-neumann".into(), d, a));
    }
    out
}

/// Greedy minimization: apply the first reduction that keeps the violation, repeat.
fn minimize(c: &Case, engine: Engine, a: usize) -> (Case, usize) {
    let (mut cur, mut ca) = (c.clone(), a);
    loop {
        let next = reductions(&cur, ca)
            .into_iter()
            .find(|(_, d, da)| violates(d, engine, *da));
        match next {
            Some((what, d, da)) => {
                println!("    minimize: {what} -> {}", d.summary());
                cur = d;
                ca = da;
            }
            None => return (cur, ca),
        }
    }
}

/// The map as text: `#` obstacle, `F` forbidden (opened obstacle `X`), digits = starts.
fn draw(c: &Case) -> String {
    let g = &c.grid;
    let mut s = String::new();
    for y in 0..g.height() {
        for x in 0..g.width() {
            let cell = g.cell(x as i64, y as i64).expect("inside");
            let robot = c.paths.iter().position(|p| p[0] == cell);
            let ch = if c.is_forbidden_cell(cell) {
                if g.is_free(cell) {
                    'F'
                } else {
                    'X'
                }
            } else if let Some(i) = robot {
                char::from_digit(i as u32 % 10, 10).expect("digit")
            } else if g.is_free(cell) {
                '.'
            } else {
                '#'
            };
            s.push(ch);
        }
        s.push('\n');
    }
    s
}

fn describe(c: &Case, a: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}", c.summary());
    let _ = write!(s, "{}", draw(c));
    for (i, p) in c.paths.iter().enumerate() {
        let tag = if i == a { " (attacker)" } else { "" };
        let _ = writeln!(
            s,
            "robot {i} `{}`{tag}: {:?}",
            c.names[i],
            xy_list(&c.grid, p)
        );
    }
    s
}

struct Args {
    cases: u64,
    first_seed: u64,
    minimize: usize,
    out: PathBuf,
    dump: bool,
    single: Option<u64>,
    dense: bool,
    wide: bool,
    brute: bool,
    self_test: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        cases: 2000,
        first_seed: 1,
        minimize: 1,
        out: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/counterexamples")),
        dump: true,
        single: None,
        dense: false,
        wide: false,
        brute: false,
        self_test: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut val = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        let num = |v: String| {
            v.parse::<u64>()
                .map_err(|_| format!("{flag}: `{v}` is not a number"))
        };
        match flag.as_str() {
            "--cases" => a.cases = num(val()?)?,
            "--first-seed" => a.first_seed = num(val()?)?,
            "--minimize" => a.minimize = num(val()?)? as usize,
            "--out" => a.out = PathBuf::from(val()?),
            "--no-dump" => a.dump = false,
            "--dense" => a.dense = true,
            "--wide" => a.wide = true,
            "--brute" => a.brute = true,
            "--self-test" => {
                a.self_test = true;
                a.dump = false;
            }
            "--seed" => a.single = Some(num(val()?)?),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if a.wide && a.dense {
        return Err("--wide and --dense exclude each other".into());
    }
    Ok(a)
}

fn generate_for(seed: u64, args: &Args) -> Result<Case, String> {
    if args.wide {
        generate_wide(seed)
    } else {
        generate(seed, args.dense)
    }
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    if let Some(seed) = args.single {
        match generate_for(seed, &args) {
            Ok(c) => {
                print!("{}", describe(&c, usize::MAX));
                let r = run_case(&c, true, args.brute);
                println!(
                    "violators: Paper {:?}, PaperReach {:?}",
                    r.violators[0], r.violators[1]
                );
            }
            Err(e) => println!("seed {seed}: skipped ({e})"),
        }
        return;
    }
    let start = Instant::now();
    let seeds: Vec<u64> = (args.first_seed..args.first_seed + args.cases).collect();
    println!(
        "soundness probe: seeds {}..{} ({} cases requested)",
        args.first_seed,
        args.first_seed + args.cases,
        args.cases
    );
    let results: Vec<Result<CaseResult, (u64, String)>> = seeds
        .par_iter()
        .map(|&seed| {
            generate_for(seed, &args)
                .map(|mut c| {
                    if args.self_test {
                        c.detection = Detection::LocalizationOnly;
                    }
                    run_case(&c, false, args.brute)
                })
                .map_err(|e| (seed, e))
        })
        .collect();
    let mut skipped = 0usize;
    let mut ok = Vec::new();
    for r in results {
        match r {
            Ok(r) => ok.push(r),
            Err(_) => skipped += 1,
        }
    }
    let pairs: usize = ok.iter().map(|r| r.pairs).sum();
    let attackers: usize = ok.iter().map(|r| r.attackers).sum();
    let (ea, es, eu, el) = ok.iter().fold((0, 0, 0, 0), |t, r| {
        (
            t.0 + r.exact_attack,
            t.1 + r.exact_secure,
            t.2 + r.exact_unknown,
            t.3 + r.exact_limiting,
        )
    });
    println!(
        "{} cases run, {skipped} skipped (generation failed or no forbidden cell), {:.1} s",
        ok.len(),
        start.elapsed().as_secs_f64()
    );
    println!(
        "exact: {pairs} (a, s) pairs: {ea} attack / {es} secure / {eu} unknown; \
         {attackers} attackers, {el} with every s secure"
    );
    println!();
    println!("| engine | cases | (a, s) | verifier secure/unknown | attackers certified | violations (attackers) | cases with a violation | per-(a, s) disagreements | gap (a, s) | gap (attackers) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (k, engine) in ENGINES.iter().enumerate() {
        let mut tot = Counts::default();
        for r in &ok {
            tot.add(&r.counts[k]);
        }
        let vcases = ok.iter().filter(|r| !r.violators[k].is_empty()).count();
        println!(
            "| {engine} | {} | {pairs} | {}/{} | {} | {} | {vcases} | {} | {} | {} |",
            ok.len(),
            tot.secure,
            tot.unknown,
            tot.attackers_certified,
            tot.violations,
            tot.disagree,
            tot.gap,
            tot.gap_attackers
        );
    }
    println!();
    println!("Per schedule (Paper engine): cases, (a, s), violations, disagreements, gap");
    let labels: Vec<String> = if args.wide {
        let mut l: Vec<String> = WIDE_SCHEDS.iter().map(|s| s.label()).collect();
        l.dedup();
        l
    } else {
        ["(1,1)", "(1,2)", "(1,3)", "(2,2)", "(1,5)", "full"]
            .map(String::from)
            .to_vec()
    };
    for label in &labels {
        let sel: Vec<&CaseResult> = ok
            .iter()
            .filter(|r| r.case.sched.label() == *label)
            .collect();
        let mut tot = Counts::default();
        for r in &sel {
            tot.add(&r.counts[0]);
        }
        let p: usize = sel.iter().map(|r| r.pairs).sum();
        println!(
            "  {label:6} {:5} cases {:6} pairs  violations {:4}  disagreements {:4}  gap {:5}",
            sel.len(),
            p,
            tot.violations,
            tot.disagree,
            tot.gap
        );
    }
    let bad_times = ok.iter().filter(|r| !r.times_ok).count();
    println!();
    println!("decision times 0..min(T, H): verifier and exact disagree in {bad_times} cases");
    if args.brute {
        let checked: usize = ok.iter().map(|r| r.brute_checked).sum();
        let bad: usize = ok.iter().map(|r| r.brute_mismatch).sum();
        let cases = ok.iter().filter(|r| r.brute_checked > 0).count();
        println!(
            "exact::brute: {checked} (a, s) pairs decided in {cases} cases, {bad} contradict exact"
        );
    }
    if args.wide {
        println!();
        println!("Per dimension: cases, (a, s), violations Paper/PaperReach, disagreements Paper, gap Paper/PaperReach");
        let mut tags: Vec<String> = ok.iter().flat_map(|r| r.case.tags()).collect();
        tags.sort();
        tags.dedup();
        for tag in &tags {
            let sel: Vec<&CaseResult> = ok.iter().filter(|r| r.case.tags().contains(tag)).collect();
            let (mut t0, mut t1) = (Counts::default(), Counts::default());
            for r in &sel {
                t0.add(&r.counts[0]);
                t1.add(&r.counts[1]);
            }
            let p: usize = sel.iter().map(|r| r.pairs).sum();
            println!(
                "  {tag:24} {:5} cases {:6} pairs  violations {}/{}  disagreements {:5}  gap {}/{}",
                sel.len(),
                p,
                t0.violations,
                t1.violations,
                t0.disagree,
                t0.gap,
                t1.gap
            );
        }
    }
    let violating: Vec<&CaseResult> = ok
        .iter()
        .filter(|r| r.violators.iter().any(|v| !v.is_empty()))
        .collect();
    println!();
    println!("{} cases with a soundness violation", violating.len());
    if violating.is_empty() {
        return;
    }
    if args.dump {
        if let Err(e) = std::fs::create_dir_all(&args.out) {
            eprintln!("error: {}: {e}", args.out.display());
            std::process::exit(1);
        }
    }
    for (idx, r) in violating.iter().enumerate() {
        let c = &r.case;
        let mut all: Vec<usize> = r.violators.iter().flatten().copied().collect();
        all.sort_unstable();
        all.dedup();
        let note = format!(
            "soundness violation (SEMANTICS §6): verifier Paper certifies attackers {:?}, \
             PaperReach certifies {:?}, exact finds an attack",
            r.violators[0], r.violators[1]
        );
        if idx < 20 {
            println!(
                "seed {}: {} — Paper violators {:?}, PaperReach violators {:?}",
                c.seed,
                c.summary(),
                r.violators[0],
                r.violators[1]
            );
        } else if idx == 20 {
            println!("(further violating seeds not listed)");
        }
        if args.dump {
            let path = args.out.join(format!("seed-{}.yaml", c.seed));
            let sc = c.scenario(&all, &note).expect("checked case");
            if let Err(e) = sc.save(&path) {
                eprintln!("error: {e}");
            }
        }
        if idx < args.minimize {
            let (engine, a) = if let Some(&a) = r.violators[0].first() {
                (Engine::Paper, a)
            } else {
                (Engine::PaperReach, r.violators[1][0])
            };
            println!("  minimizing seed {} attacker {a} under {engine}", c.seed);
            let (m, ma) = minimize(c, engine, a);
            print!("{}", describe(&m, ma));
            let rm = run_case(&m, true, true);
            println!(
                "  minimized violators: Paper {:?}, PaperReach {:?}",
                rm.violators[0], rm.violators[1]
            );
            if args.dump {
                let note = format!(
                    "minimized from seed {}: verifier {engine} answers Secure at every s for \
                     robot `{}`, exact finds an attack",
                    c.seed, m.names[ma]
                );
                let path = args.out.join(format!("seed-{}-min.yaml", c.seed));
                let sc = m.scenario(&[ma], &note).expect("checked case");
                if let Err(e) = sc.save(&path) {
                    eprintln!("error: {e}");
                }
            }
        }
    }
}
