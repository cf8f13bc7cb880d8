//! Certificates of exact verdicts and their checker: the small trusted base (SEMANTICS §6).
//!
//! Every engine that claims `Secure` or `Attack` at `(a, s)` can back the claim with a
//! [`Certificate`]. This module checks certificates with plain code written straight from
//! SEMANTICS §3–§5 and shares no search code with any engine.
//!
//! - **Secure** at `(a, s)`: a finite list of continuations `y¹…yᵐ`. The checker validates
//!   each as a plan over `t = 0..=H` ([`hola_core::validate::validate_plan`], the forbidden-cell
//!   rule [`hola_core::validate::check_forbidden`], and agreement with every announced prefix,
//!   §3), then searches the time-expanded graph of `G_a` for a walk that satisfies §5 (1) and
//!   (3) and is undetected (§4) under every `yᵏ`. None may exist. This needs no SAT solver:
//!   a walk's fate after step `t` depends only on `(t, p_t, hit)`, where `hit` records
//!   whether a forbidden cell was visited, so a search over these states is exact.
//! - **Attack** at `(a, s)`: a walk `p_s..p_e` and its end `e`. The checker checks the walk
//!   (starts on `x_s^a`, moves along `G_a`, visits `F(t)` for some `s < t ≤ e`, `e ≤ H`)
//!   and, as a necessary condition, that the announced plan `x` itself (a member of `Y(s)`)
//!   neither detects it nor disagrees at the end. That *every* continuation misses it is an
//!   UNSAT claim: when a proof is attached, the checker builds the CNF of the claim itself
//!   from the statement and the walk with [`query::continuation_query`], requires the
//!   attached CNF to be exactly that formula, and has the DRAT proof checked by the
//!   independent checker `rate` (`s VERIFIED`). Without a proof the UNSAT part is reported
//!   as unchecked.
//!
//! [`query`] is the trusted encoding: a relaxation of the continuation query that keeps
//! only the robots that can detect the walk (and those they can meet), over domains
//! over-approximated from the announced prefixes; its module docs state the rule and prove
//! that unsatisfiability of the relaxation implies that of the full query. Engines use it
//! only to write proofs, never to search.
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// Index loops over times, robots and cells mirror the formulas of SEMANTICS §3–§5 one to
// one; that readability is the point of this module.
#![allow(clippy::needless_range_loop)]

pub mod bitset;
pub mod budget;
pub mod query;

use hola_core::cell::Cell;
use hola_core::grid::Grid;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::validate::{check_forbidden, validate_plan};
use hola_core::zones::Forbidden;
use hola_core::zones::ForbiddenZone;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The format tag written into every certificate file.
pub const FORMAT: &str = "hola-certificate/1";

/// Cell coordinates `[x, y]` as written in certificate files.
pub type Xy = [u32; 2];

/// Which deviations the central entity detects (SEMANTICS §4): the scenario's mode.
use hola_core::model::Detection;

/// The question a certificate answers: everything that fixes `Y(s)` and §5 at `(a, s)`.
///
/// Invariants checked by [`Statement::resolve`]: coordinates inside the grid, one
/// announced horizon per robot, `s < H`, `a` a robot, the plan valid (§2) and off the
/// forbidden cells at forbidden times (§1) through `t = H`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Statement {
    /// Grid width.
    pub width: u32,
    /// Grid height.
    pub height: u32,
    /// Obstacle cells.
    pub obstacles: Vec<Xy>,
    /// The announced plan `x`, one path per robot (waits after its end, §2).
    pub plan: Vec<Vec<Xy>>,
    /// Sensor model (§1).
    pub sensor: SensorModel,
    /// Forbidden cells with their windows (§1).
    pub forbidden: Vec<ForbiddenZone>,
    /// Detection mode (§4).
    pub detection: Detection,
    /// The horizon `H` (§5).
    pub horizon: usize,
    /// The attacker `a` (robot index).
    pub attacker: usize,
    /// The decision time `s`.
    pub decision_time: usize,
    /// `h_i(s)` per robot: robot `i`'s positions `x_u^i`, `u < h_i(s)`, are announced (§3).
    pub announced: Vec<usize>,
}

/// A certificate file: the statement and the certified verdict.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    /// Always [`FORMAT`].
    pub format: String,
    /// Which engine produced it (informative).
    pub engine: String,
    /// The question.
    pub statement: Statement,
    /// The answer with its evidence.
    pub verdict: CertifiedVerdict,
}

/// A verdict with its evidence (SEMANTICS §6).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "verdict", deny_unknown_fields)]
pub enum CertifiedVerdict {
    /// A stealthy attack exists.
    Attack {
        /// The walk `p_s, …, p_e` of the attacker.
        walk: Vec<Xy>,
        /// The end `e` (equals `s + walk.len() - 1`).
        end: usize,
        /// The UNSAT proof that no continuation detects the walk, if written.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        proof: Option<ProofFiles>,
    },
    /// No stealthy attack exists.
    Secure {
        /// Continuations `yᵏ`, each one path per robot over `t = 0..=H`.
        continuations: Vec<Vec<Vec<Xy>>>,
    },
}

/// A DIMACS CNF and its DRAT proof of unsatisfiability; relative paths are taken relative
/// to the certificate file's folder.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProofFiles {
    /// The CNF ([`continuation_cnf`] of the certificate's statement and walk, in DIMACS).
    pub cnf: String,
    /// The DRAT proof.
    pub drat: String,
}

/// A statement resolved against its grid: the inputs of the checks, in core types.
#[derive(Clone, Debug)]
pub struct World {
    /// The map.
    pub grid: Grid,
    /// The plan `x`.
    pub plan: Plan,
    /// Sensor model.
    pub sensor: SensorModel,
    /// `F(t)`.
    pub forbidden: Forbidden,
    /// Detection mode.
    pub detection: Detection,
    /// `H`.
    pub horizon: usize,
    /// `a`.
    pub attacker: usize,
    /// `s`.
    pub s: usize,
    /// `L_i = min(h_i(s), H + 1)`: `y_u^i = x_u^i` for `u < L_i` (§3).
    pub fixed: Vec<usize>,
}

impl World {
    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.plan.num_robots()
    }

    /// Whether the attacker may stand on `c`: `G_a` is `G` plus the forbidden cells (§1).
    pub fn attacker_may_use(&self, c: Cell) -> bool {
        self.grid.is_free(c) || self.forbidden.ever().contains(c)
    }

    /// An instance whose robot `i` starts on `x_0^i` (goals are irrelevant, §3), for the
    /// plan validator.
    fn instance(&self) -> Instance {
        Instance::of_plan(&self.grid, &self.plan)
    }

    /// Whether the deviation is detected at `t` (SEMANTICS §4) when the attacker moved
    /// `prev → cur` (positions at `t - 1` and `t`) while the robots follow `y`
    /// (`y[i][t]`).
    pub fn detected(&self, y: &[Vec<Cell>], t: usize, prev: Cell, cur: Cell) -> bool {
        let a = self.attacker;
        for (j, yj) in y.iter().enumerate() {
            if j == a {
                continue;
            }
            if yj[t] == cur || (yj[t] == prev && yj[t - 1] == cur) {
                return true;
            }
        }
        if self.detection == Detection::CoObservation && cur != y[a][t] {
            for (j, yj) in y.iter().enumerate() {
                if j == a {
                    continue;
                }
                let g = &self.grid;
                if self.sensor.observes(g, yj[t], y[a][t]) || self.sensor.observes(g, yj[t], cur) {
                    return true;
                }
            }
        }
        false
    }
}

fn cell_of(grid: &Grid, xy: Xy, what: &str) -> Result<Cell, Flaw> {
    grid.cell(xy[0] as i64, xy[1] as i64).ok_or_else(|| {
        Flaw::Cell(format!(
            "{what}: cell ({},{}) is outside the {}x{} grid",
            xy[0],
            xy[1],
            grid.width(),
            grid.height()
        ))
    })
}

fn path_of(grid: &Grid, p: &[Xy], what: &str) -> Result<Vec<Cell>, Flaw> {
    p.iter().map(|&xy| cell_of(grid, xy, what)).collect()
}

fn xy_of(grid: &Grid, c: Cell) -> Xy {
    let (x, y) = grid.xy(c);
    [x, y]
}

/// A world of SEMANTICS §1–§4 given in core types, borrowed: what every statement of one
/// problem shares.
#[derive(Clone, Copy, Debug)]
pub struct Setting<'a> {
    /// The map `G`.
    pub grid: &'a Grid,
    /// The announced plan `x`.
    pub plan: &'a Plan,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The forbidden cells `F(t)`.
    pub forbidden: &'a Forbidden,
    /// The detection mode.
    pub detection: Detection,
    /// The horizon `H`.
    pub horizon: usize,
}

impl Statement {
    /// The statement of `(attacker, decision_time)` in `world`, with the announced horizons
    /// `announced[i] = h_i(s)`.
    pub fn new(
        world: &Setting<'_>,
        attacker: usize,
        decision_time: usize,
        announced: Vec<usize>,
    ) -> Statement {
        let Setting {
            grid,
            plan,
            sensor,
            forbidden,
            detection,
            horizon,
        } = *world;
        Statement {
            width: grid.width(),
            height: grid.height(),
            obstacles: grid.blocked().iter().map(|c| xy_of(grid, c)).collect(),
            plan: plan
                .paths
                .iter()
                .map(|p| p.iter().map(|&c| xy_of(grid, c)).collect())
                .collect(),
            sensor,
            forbidden: forbidden.to_zones(grid),
            detection,
            horizon,
            attacker,
            decision_time,
            announced,
        }
    }

    /// Resolves the statement and checks its invariants (see [`Statement`]); the error
    /// names the broken rule.
    pub fn resolve(&self) -> Result<World, Flaw> {
        let side = 1..=hola_core::grid::MAX_SIDE;
        if !side.contains(&self.width) || !side.contains(&self.height) {
            return Err(Flaw::Statement(format!(
                "grid {}x{}: sides must be in 1..={}",
                self.width,
                self.height,
                hola_core::grid::MAX_SIDE
            )));
        }
        let mut grid = Grid::new(self.width, self.height);
        for &o in &self.obstacles {
            let c = cell_of(&grid, o, "obstacle")?;
            grid.set_blocked(c, true);
        }
        let n = self.plan.len();
        if n == 0 {
            return Err(Flaw::Statement("the plan has no robot".into()));
        }
        let mut paths = Vec::with_capacity(n);
        for (i, p) in self.plan.iter().enumerate() {
            if p.is_empty() {
                return Err(Flaw::Statement(format!(
                    "plan: robot #{i} has an empty path"
                )));
            }
            paths.push(path_of(&grid, p, &format!("plan, robot #{i}"))?);
        }
        let plan = Plan { paths };
        let forbidden = Forbidden::new(&grid, &self.forbidden).map_err(|e| {
            Flaw::Statement(
                e.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; "),
            )
        })?;
        let h = self.horizon;
        let s = self.decision_time;
        if s >= h {
            return Err(Flaw::Statement(format!(
                "decision time s = {s} is not below the horizon H = {h}"
            )));
        }
        if self.attacker >= n {
            return Err(Flaw::Statement(format!(
                "attacker #{} is not a robot (the plan has {n})",
                self.attacker
            )));
        }
        if self.announced.len() != n {
            return Err(Flaw::Statement(format!(
                "{} announced horizons for {n} robots",
                self.announced.len()
            )));
        }
        for (i, &hi) in self.announced.iter().enumerate() {
            if hi < s + 2 {
                return Err(Flaw::Statement(format!(
                    "robot #{i}: announced horizon h(s) = {hi} < s + 2 = {} (SEMANTICS §3)",
                    s + 2
                )));
            }
        }
        let world = World {
            fixed: self.announced.iter().map(|&hi| hi.min(h + 1)).collect(),
            grid,
            plan,
            sensor: self.sensor,
            forbidden,
            detection: self.detection,
            horizon: h,
            attacker: self.attacker,
            s,
        };
        let inst = world.instance();
        let mut bad: Vec<String> = validate_plan(&inst, &world.plan)
            .iter()
            .map(|v| v.to_string())
            .collect();
        bad.extend(
            check_forbidden(&inst, &world.plan, &world.forbidden, h)
                .iter()
                .map(|v| v.to_string()),
        );
        if !bad.is_empty() {
            return Err(Flaw::Statement(format!(
                "the announced plan is not valid: {}",
                bad.join("; ")
            )));
        }
        Ok(world)
    }
}

/// Why a continuation is not in `Y(s)` (SEMANTICS §3); `None` if it is.
pub fn continuation_problem(world: &World, y: &[Vec<Cell>]) -> Option<Flaw> {
    let n = world.robots();
    let h = world.horizon;
    if y.len() != n {
        return Some(Flaw::Continuation(format!(
            "{} paths for {n} robots",
            y.len()
        )));
    }
    for (i, p) in y.iter().enumerate() {
        if p.len() != h + 1 {
            return Some(Flaw::Continuation(format!(
                "robot #{i}: {} positions, expected H + 1 = {}",
                p.len(),
                h + 1
            )));
        }
        for u in 0..world.fixed[i] {
            if p[u] != world.plan.at(i, u) {
                let (x, yy) = world.grid.xy(p[u]);
                let (px, py) = world.grid.xy(world.plan.at(i, u));
                return Some(Flaw::Continuation(format!(
                    "robot #{i}, t = {u}: at ({x},{yy}) but the announced prefix (u < {}) has ({px},{py})",
                    world.fixed[i]
                )));
            }
        }
    }
    let plan = Plan { paths: y.to_vec() };
    let inst = world.instance_for(&plan);
    let mut bad: Vec<String> = validate_plan(&inst, &plan)
        .iter()
        .map(|v| v.to_string())
        .collect();
    bad.extend(
        check_forbidden(&inst, &plan, &world.forbidden, h)
            .iter()
            .map(|v| v.to_string()),
    );
    (!bad.is_empty()).then(|| Flaw::Continuation(bad.join("; ")))
}

impl World {
    fn instance_for(&self, plan: &Plan) -> Instance {
        let mut inst = self.instance();
        for (a, p) in inst.agents.iter_mut().zip(&plan.paths) {
            a.start = p[0];
        }
        inst
    }
}

/// Why `walk` (`p_s..p_e`) is not an attack walk of §5 (1) on `G_a`, ignoring detection;
/// `None` if it is one.
pub fn walk_problem(world: &World, walk: &[Cell]) -> Option<Flaw> {
    let s = world.s;
    if walk.len() < 2 {
        return Some(Flaw::Walk(
            "the walk has fewer than two positions (it must end after s)".into(),
        ));
    }
    let e = s + walk.len() - 1;
    if e > world.horizon {
        return Some(Flaw::Walk(format!(
            "the walk ends at e = {e} > H = {}",
            world.horizon
        )));
    }
    let start = world.plan.at(world.attacker, s);
    if walk[0] != start {
        let (x, y) = world.grid.xy(start);
        return Some(Flaw::Walk(format!(
            "the walk does not start on x_s^a = ({x},{y})"
        )));
    }
    for (k, &c) in walk.iter().enumerate() {
        let (x, y) = world.grid.xy(c);
        if !world.attacker_may_use(c) {
            return Some(Flaw::Walk(format!(
                "t = {}: ({x},{y}) is an obstacle that is never forbidden (not in G_a)",
                s + k
            )));
        }
        if k > 0 && !world.grid.adjacent_or_same(walk[k - 1], c) {
            let (px, py) = world.grid.xy(walk[k - 1]);
            return Some(Flaw::Walk(format!(
                "t = {}: jump from ({px},{py}) to ({x},{y}) is not a move of G_a",
                s + k
            )));
        }
    }
    let hits = (1..walk.len()).any(|k| world.forbidden.contains(walk[k], s + k));
    if !hits {
        return Some(Flaw::Walk(
            "the walk never stands on a forbidden cell at a forbidden time".into(),
        ));
    }
    None
}

/// A CNF formula over variables `1..=num_vars` (DIMACS literals).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Cnf {
    /// Number of variables.
    pub num_vars: u32,
    /// The clauses.
    pub clauses: Vec<Vec<i32>>,
}

impl Cnf {
    /// A fresh variable.
    pub fn new_var(&mut self) -> i32 {
        self.num_vars += 1;
        self.num_vars as i32
    }

    /// The formula in DIMACS text.
    pub fn to_dimacs(&self) -> String {
        let mut out = format!("p cnf {} {}\n", self.num_vars, self.clauses.len());
        for c in &self.clauses {
            for l in c {
                out.push_str(&l.to_string());
                out.push(' ');
            }
            out.push_str("0\n");
        }
        out
    }
}

/// The trusted continuation query of `walk` as CNF ([`query::continuation_query`] without a
/// memory limit): unsatisfiable only if no `y ∈ Y(s)` detects the walk `p_s..p_e` at some
/// `t ∈ (s, e]` (§4) or, when `e < H`, has `y_e^a ≠ p_e` (§5 (3)). See [`query`] for the
/// reduction rule and its soundness proof.
///
/// Precondition: `walk` passed [`walk_problem`] (its cells are in the grid).
pub fn continuation_cnf(world: &World, walk: &[Cell]) -> Cnf {
    match query::continuation_query(world, walk, u64::MAX) {
        Ok(q) => q.cnf,
        Err(e) => unreachable!("no limit, yet {e}"),
    }
}

/// What an accepted certificate established.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Accepted {
    /// One line per check that passed, and any part left unchecked.
    pub notes: Vec<String>,
    /// Whether every claim of the certificate was checked (false for an `Attack` without
    /// a proof).
    pub complete: bool,
}

/// Errors of [`check`].
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// The certificate is wrong; the message names the rule broken.
    #[error("certificate rejected: {0}")]
    Rejected(String),
    /// The check could not be carried out (a proof file unreadable, `rate` missing).
    #[error("certificate not checked: {0}")]
    Unavailable(String),
    /// The trusted query of the attached proof would exceed the memory limit; refused
    /// before it was built.
    #[error("certificate not checked: {0}")]
    TooBig(#[from] query::TooBig),
}

/// Why `(a, s)` with the announced horizons `announced` is not a query of a world of `n`
/// robots and horizon `h` (SEMANTICS §3, §5); `None` when it is one. Both checkers ask it
/// first.
pub(crate) fn query_flaw(
    n: usize,
    h: usize,
    a: usize,
    s: usize,
    announced: &[usize],
) -> Option<Flaw> {
    if a >= n {
        return Some(Flaw::Statement(format!(
            "attacker #{a} is not a robot ({n} robots)"
        )));
    }
    if s >= h {
        return Some(Flaw::Statement(format!("s = {s} is not below H = {h}")));
    }
    if announced.len() != n {
        return Some(Flaw::Statement(format!(
            "{} announced horizons for {n} robots",
            announced.len()
        )));
    }
    announced.iter().position(|&hi| hi < s + 2).map(|i| {
        Flaw::Statement(format!(
            "robot #{i}: announced horizon {} < s + 2 (SEMANTICS §3)",
            announced[i]
        ))
    })
}

/// Why a statement, a continuation, a walk or a claim breaks a rule of SEMANTICS §1–§5: what
/// kind of thing is wrong, with a message that names the robot, the time and the cell.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Flaw {
    /// A coordinate or path of the statement or a continuation is not on the grid.
    #[error("{0}")]
    Cell(String),
    /// The statement is not a problem of §5 (grid, plan, zones, horizon, attacker, the
    /// announced horizons of §3).
    #[error("{0}")]
    Statement(String),
    /// A continuation is not in `Y(s)` (§3: valid, agrees with every announced prefix).
    #[error("{0}")]
    Continuation(String),
    /// A walk is not a walk of `G_a` from `x_s^a` through `F` (§5).
    #[error("{0}")]
    Walk(String),
    /// A claimed `Secure` does not hold: a walk survives every continuation (§5, §6).
    #[error("{0}")]
    Survives(String),
    /// The DRAT checker could not be run or gave no verdict.
    #[error("{0}")]
    Rate(String),
}

fn reject<T>(msg: impl Into<String>) -> Result<T, CheckError> {
    Err(CheckError::Rejected(msg.into()))
}

/// Where the `rate` DRAT checker is: `$HOLA_RATE`, then `rate` on `PATH`, then
/// `~/.cargo/bin/rate`.
pub fn find_rate() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HOLA_RATE") {
        return Some(PathBuf::from(p));
    }
    if let Some(path) = std::env::var_os("PATH") {
        for dir in std::env::split_paths(&path) {
            let cand = dir.join("rate");
            if cand.is_file() {
                return Some(cand);
            }
        }
    }
    let home = std::env::var_os("HOME")?;
    let cand = Path::new(&home).join(".cargo/bin/rate");
    cand.is_file().then_some(cand)
}

/// Runs `rate CNF DRAT`: `Ok(true)` iff it prints `s VERIFIED` and exits 0.
pub fn run_rate(rate: &Path, cnf: &Path, drat: &Path) -> Result<bool, Flaw> {
    let out = std::process::Command::new(rate)
        .arg(cnf)
        .arg(drat)
        .output()
        .map_err(|e| Flaw::Rate(format!("cannot run {}: {e}", rate.display())))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let verified = text.lines().any(|l| l.trim() == "s VERIFIED");
    Ok(out.status.success() && verified)
}

/// Checks a certificate (see the module docs). `base` is the folder that relative proof
/// paths are taken from; `rate` the DRAT checker (needed only for attached proofs). The
/// trusted query of an attached proof is built without a memory limit: use
/// [`check_within`] for input that someone else wrote.
pub fn check(cert: &Certificate, base: &Path, rate: Option<&Path>) -> Result<Accepted, CheckError> {
    check_within(cert, base, rate, u64::MAX)
}

/// [`check`], refusing ([`CheckError::TooBig`]) before building it a trusted continuation
/// query whose domains or clauses would take more than `max_bytes`
/// ([`query::continuation_query`]).
pub fn check_within(
    cert: &Certificate,
    base: &Path,
    rate: Option<&Path>,
    max_bytes: u64,
) -> Result<Accepted, CheckError> {
    if cert.format != FORMAT {
        return reject(format!("format `{}` is not `{FORMAT}`", cert.format));
    }
    let world = cert
        .statement
        .resolve()
        .map_err(|e| CheckError::Rejected(format!("statement: {e}")))?;
    let g = &world.grid;
    let mut notes = vec!["statement: plan valid, announced horizons well-formed".to_string()];
    match &cert.verdict {
        CertifiedVerdict::Secure { continuations } => {
            let mut ys = Vec::with_capacity(continuations.len());
            for (k, y) in continuations.iter().enumerate() {
                let mut paths = Vec::with_capacity(y.len());
                for (i, p) in y.iter().enumerate() {
                    paths.push(
                        path_of(g, p, &format!("continuation #{k}, robot #{i}"))
                            .map_err(|e| CheckError::Rejected(e.to_string()))?,
                    );
                }
                if let Some(why) = continuation_problem(&world, &paths) {
                    return reject(format!("continuation #{k} is not in Y(s): {why}"));
                }
                ys.push(paths);
            }
            notes.push(format!("{} continuations in Y(s)", ys.len()));
            if let Some(w) = surviving_walk(&world, &ys) {
                let shown = g.walk_text(&w);
                return reject(format!(
                    "a walk survives every continuation: {} (t = {}..{})",
                    shown,
                    world.s,
                    world.s + w.len() - 1
                ));
            }
            notes.push("no walk survives them all".into());
            Ok(Accepted {
                notes,
                complete: true,
            })
        }
        CertifiedVerdict::Attack { walk, end, proof } => {
            let walk = path_of(g, walk, "walk").map_err(|e| CheckError::Rejected(e.to_string()))?;
            if let Some(why) = walk_problem(&world, &walk) {
                return reject(format!("walk: {why}"));
            }
            let e = world.s + walk.len() - 1;
            if *end != e {
                return reject(format!(
                    "end {end} does not match the walk, which ends at {e}"
                ));
            }
            notes.push("walk: a walk on G_a from x_s^a through a forbidden cell".into());
            let x: Vec<Vec<Cell>> = (0..world.robots())
                .map(|i| (0..=world.horizon).map(|t| world.plan.at(i, t)).collect())
                .collect();
            for t in world.s + 1..=e {
                if world.detected(&x, t, walk[t - world.s - 1], walk[t - world.s]) {
                    return reject(format!(
                        "the announced plan itself detects the walk at t = {t}"
                    ));
                }
            }
            if e < world.horizon && x[world.attacker][e] != walk[e - world.s] {
                return reject(format!(
                    "e = {e} < H but the walk is not back on the announced plan at e"
                ));
            }
            notes.push("walk: undetected under the announced plan".into());
            let Some(files) = proof else {
                notes.push("UNSAT claim unchecked: no proof attached".into());
                return Ok(Accepted {
                    notes,
                    complete: false,
                });
            };
            let rate = rate.ok_or_else(|| {
                CheckError::Unavailable("a proof is attached but `rate` was not found".into())
            })?;
            let cnf_path = base.join(&files.cnf);
            let drat_path = base.join(&files.drat);
            let given = hola_core::input::read_regular_text(&cnf_path)
                .map_err(|e| CheckError::Unavailable(format!("{}: {e}", cnf_path.display())))?;
            // `rate` reads the proof itself: it must be a regular file too.
            hola_core::input::check_regular(&drat_path)
                .map_err(|e| CheckError::Unavailable(format!("{}: {e}", drat_path.display())))?;
            let q = query::continuation_query(&world, &walk, max_bytes)?;
            let expected = q.cnf.to_dimacs();
            if given != expected {
                return reject(format!(
                    "{}: the CNF is not the trusted continuation query of this statement and walk",
                    cnf_path.display()
                ));
            }
            notes.push(format!(
                "UNSAT claim: trusted query over {} of {} robot(s) ({} detector(s)), t ≤ {}: {} variables, {} clauses",
                q.robots.len(),
                world.robots(),
                q.detectors.len(),
                q.end,
                q.cnf.num_vars,
                q.cnf.clauses.len()
            ));
            match run_rate(rate, &cnf_path, &drat_path) {
                Ok(true) => {
                    notes.push("UNSAT claim: DRAT proof verified by rate".into());
                    Ok(Accepted {
                        notes,
                        complete: true,
                    })
                }
                Ok(false) => reject(format!(
                    "{}: rate did not verify the proof against {}",
                    drat_path.display(),
                    cnf_path.display()
                )),
                Err(e) => Err(CheckError::Unavailable(e.to_string())),
            }
        }
    }
}

/// A walk `p_s..p_e` satisfying §5 (1) and (3) (for the continuations given) that no
/// continuation in `ys` detects, if one exists. The continuations are assumed to be in
/// `Y(s)` (checked separately); see [`SecureChecker`] for the search.
pub fn surviving_walk(world: &World, ys: &[Vec<Vec<Cell>>]) -> Option<Vec<Cell>> {
    let checker = SecureChecker::from_world(world);
    let tables: Vec<Tables> = ys
        .iter()
        .map(|y| Tables::sparse(world, y, world.s))
        .collect();
    let refs: Vec<&Tables> = tables.iter().collect();
    let yrefs: Vec<&Vec<Vec<Cell>>> = ys.iter().collect();
    checker.search(world.attacker, world.s, &yrefs, &refs)
}

/// Per time `t ∈ from..=H`, where the robots of one continuation `y` stand and how many of
/// them observe each cell: the facts of SEMANTICS §4, tabulated so that a detection test
/// costs a few look-ups. Dense arrays for the plan `x` (built once per checker, shared by
/// every `(a, s)`); maps for other continuations, so that their size follows the robots.
enum Tables {
    Dense {
        from: usize,
        cells: usize,
        /// `occupant[(t - from) * cells + c]` = robot on `c` at `t`, plus one (0: none).
        occupant: Vec<u32>,
        /// `seen[(t - from) * cells + c]` = robots (the attacker included) observing `c`.
        seen: Vec<u32>,
    },
    Sparse {
        from: usize,
        occupant: Vec<HashMap<Cell, usize>>,
        seen: Vec<HashMap<Cell, u32>>,
    },
    /// A continuation that differs from `x` only in the paths of `changed` (from `from`
    /// on): the dense tables of `x`, corrected for those robots at every look-up.
    Delta {
        /// `(robot, its path in y)` for every robot whose path differs from `x`.
        changed: Vec<(usize, Vec<Cell>)>,
    },
}

impl Tables {
    /// `obs(c)` straight from the sensor's definition ([`SensorModel::observes`]) over the
    /// cells within its radius; empty under localization-only detection (§4).
    fn observed(world: &World, c: Cell) -> Vec<Cell> {
        if world.detection != Detection::CoObservation {
            return Vec::new();
        }
        let g = &world.grid;
        let r = match world.sensor {
            SensorModel::VonNeumann | SensorModel::Moore => 1,
            SensorModel::Manhattan(r) | SensorModel::Chebyshev(r) => r as i64,
        };
        let (x, y) = g.xy(c);
        let (x, y) = (x as i64, y as i64);
        let mut out = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                if let Some(d) = g.cell(x + dx, y + dy) {
                    if world.sensor.observes(g, c, d) {
                        out.push(d);
                    }
                }
            }
        }
        out
    }

    fn dense(world: &World, y: &[Vec<Cell>]) -> Tables {
        let cells = world.grid.num_cells();
        let times = world.horizon + 1;
        let mut occupant = vec![0u32; times * cells];
        let mut seen = vec![0u32; times * cells];
        for t in 0..times {
            for (j, p) in y.iter().enumerate() {
                occupant[t * cells + p[t].index()] = j as u32 + 1;
                for c in Tables::observed(world, p[t]) {
                    seen[t * cells + c.index()] += 1;
                }
            }
        }
        Tables::Dense {
            from: 0,
            cells,
            occupant,
            seen,
        }
    }

    fn sparse(world: &World, y: &[Vec<Cell>], from: usize) -> Tables {
        let mut occupant = Vec::with_capacity(world.horizon + 1 - from);
        let mut seen = Vec::with_capacity(world.horizon + 1 - from);
        for t in from..=world.horizon {
            let mut occ = HashMap::with_capacity(y.len());
            let mut sn: HashMap<Cell, u32> = HashMap::new();
            for (j, p) in y.iter().enumerate() {
                occ.insert(p[t], j);
                for c in Tables::observed(world, p[t]) {
                    *sn.entry(c).or_insert(0) += 1;
                }
            }
            occupant.push(occ);
            seen.push(sn);
        }
        Tables::Sparse {
            from,
            occupant,
            seen,
        }
    }

    /// The robot standing on `c` at `t` (`base`: the dense tables of `x`, `xs`: the padded
    /// plan, both used by [`Tables::Delta`] only).
    fn occupant_in(&self, base: &Tables, t: usize, c: Cell) -> Option<usize> {
        match self {
            Tables::Delta { changed, .. } => {
                if let Some((j, _)) = changed.iter().find(|(_, p)| p[t] == c) {
                    return Some(*j);
                }
                base.occupant(t, c)
                    .filter(|&j| !changed.iter().any(|(k, _)| *k == j))
            }
            _ => self.occupant(t, c),
        }
    }

    /// How many robots observe `c` at `t` (see [`Tables::occupant_in`]).
    fn seen_in(&self, world: &World, base: &Tables, xs: &[Vec<Cell>], t: usize, c: Cell) -> u32 {
        match self {
            Tables::Delta { changed, .. } => {
                let mut n = base.seen(t, c) as i64;
                if world.detection == Detection::CoObservation {
                    for (j, p) in changed {
                        n -= i64::from(world.sensor.observes(&world.grid, xs[*j][t], c));
                        n += i64::from(world.sensor.observes(&world.grid, p[t], c));
                    }
                }
                n.max(0) as u32
            }
            _ => self.seen(t, c),
        }
    }

    /// The robot standing on `c` at `t` (dense and sparse tables).
    fn occupant(&self, t: usize, c: Cell) -> Option<usize> {
        match self {
            Tables::Delta { .. } => unreachable!("delta tables are read through occupant_in"),
            Tables::Dense {
                from,
                cells,
                occupant,
                ..
            } => {
                let v = occupant[(t - from) * cells + c.index()];
                (v > 0).then(|| v as usize - 1)
            }
            Tables::Sparse { from, occupant, .. } => occupant[t - from].get(&c).copied(),
        }
    }

    /// How many robots observe `c` at `t` (dense and sparse tables).
    fn seen(&self, t: usize, c: Cell) -> u32 {
        match self {
            Tables::Delta { .. } => unreachable!("delta tables are read through seen_in"),
            Tables::Dense {
                from, cells, seen, ..
            } => seen[(t - from) * cells + c.index()],
            Tables::Sparse { from, seen, .. } => seen[t - from].get(&c).copied().unwrap_or(0),
        }
    }
}

/// The trusted checker of `Secure` claims (SEMANTICS §6), for many `(a, s)` of one world:
/// the plan is resolved and validated once, then [`SecureChecker::check`] takes the
/// announced horizons and the continuations of one `(a, s)`.
///
/// What it checks, straight from SEMANTICS §3–§5 and with no code shared with any engine:
/// 1. every continuation is in `Y(s)`: one path per robot over `t = 0..=H`, equal to the
///    announced prefixes (`u < min(h_i(s), H + 1)`), valid (§2, [`validate_plan`]) and off
///    `F(t)` ([`check_forbidden`]); a continuation equal to the plan `x` padded with waits
///    was validated when the checker was built;
/// 2. no walk of the attacker on `G_a` from `x_s^a` visits `F(t)` for some `s < t ≤ e`,
///    stays undetected (§4) under every continuation at every `t ∈ (s, e]`, and ends at
///    `e = H` or back on `y_e^a` of every continuation (§5 (1)–(3)). A walk's future
///    depends only on `(t, p_t, hit)` (`hit`: a forbidden cell was visited), so a
///    breadth-first search over these states decides it exactly. It is skipped when no
///    forbidden cell is reachable on `G_a` at a forbidden time at all (plain distances,
///    ignoring detection): then §5 (1) fails for every walk.
pub struct SecureChecker {
    world: World,
    /// The plan padded to `t = 0..=H`.
    x: Vec<Vec<Cell>>,
    /// Per forbidden zone `(cell, from, until)`: `G_a` distances from the cell.
    zone_dist: Vec<(usize, usize, Vec<u32>)>,
    /// The tables of `x`, built on first use.
    x_tables: std::sync::OnceLock<Tables>,
    /// Per attacker: the smallest `s` at which this checker proved that no walk survives
    /// the plan `x` alone (`usize::MAX`: none yet). See [`SecureChecker::check`] for the
    /// lemma that makes this reusable for every later decision time.
    plan_alone: Vec<std::sync::atomic::AtomicUsize>,
}

impl SecureChecker {
    /// Resolves the world of a statement (the plan must be valid and off `F(t)`; the error
    /// says which rule it breaks): its grid, plan, sensor, forbidden cells, detection mode
    /// and horizon. [`Statement::resolve`] checks its `(a, s)` and announced horizons too,
    /// but the checker uses none of them: every [`SecureChecker::check`] gives its own.
    pub fn new(world: &Statement) -> Result<SecureChecker, Flaw> {
        if world.plan.is_empty() || world.horizon == 0 {
            return Err(Flaw::Statement("the plan has no robot or H = 0".into()));
        }
        Ok(SecureChecker::from_world(&world.resolve()?))
    }

    fn from_world(world: &World) -> SecureChecker {
        let g = &world.grid;
        let x = (0..world.robots())
            .map(|i| (0..=world.horizon).map(|t| world.plan.at(i, t)).collect())
            .collect();
        let zone_dist = world
            .forbidden
            .zones()
            .iter()
            .map(|&(c, from, until)| (from, until, ga_distances(world, g, c)))
            .collect();
        SecureChecker {
            plan_alone: (0..world.robots())
                .map(|_| std::sync::atomic::AtomicUsize::new(usize::MAX))
                .collect(),
            world: world.clone(),
            x,
            zone_dist,
            x_tables: std::sync::OnceLock::new(),
        }
    }

    /// Checks the claim "no stealthy attack at `(a, s)`" with the continuations `ys`, where
    /// `announced[i] = h_i(s)`. `Ok` means the claim is proven; the error names the rule
    /// broken or the walk that survives.
    ///
    /// **Lemma (reuse for the plan alone).** If no walk from `(s, x_s^a)` survives `{x}`,
    /// then none from `(s', x_{s'}^a)` survives `{x}` for any `s < s' < H`: following the
    /// plan from `s` to `s'` is never detected under `x` (`p_t = x_t^a`, and `x` is valid),
    /// so a surviving walk from `s'` prefixed with the plan would survive from `s` (its
    /// forbidden visit lies in `(s', e] ⊆ (s, e]`, and §5 (3) is the same condition).
    /// `{x}` does not depend on the schedule, so the checker records per attacker the
    /// smallest `s` it proved for `{x}` alone and accepts later ones without a search.
    pub fn check(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        ys: &[Vec<Vec<Cell>>],
    ) -> Result<(), Flaw> {
        self.check_with_plan(a, s, announced, false, ys)
    }

    /// [`SecureChecker::check`] with the plan `x` (padded with waits, validated when the
    /// checker was built) added to the continuations when `plan` is set.
    pub fn check_with_plan(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        plan: bool,
        witnesses: &[Vec<Vec<Cell>>],
    ) -> Result<(), Flaw> {
        let mut refs: Vec<&Vec<Vec<Cell>>> = Vec::with_capacity(witnesses.len() + 1);
        if plan {
            refs.push(&self.x);
        }
        refs.extend(witnesses.iter());
        self.check_refs(a, s, announced, &refs)
    }

    fn check_refs(
        &self,
        a: usize,
        s: usize,
        announced: &[usize],
        ys: &[&Vec<Vec<Cell>>],
    ) -> Result<(), Flaw> {
        let w = &self.world;
        let n = w.robots();
        let h = w.horizon;
        query_flaw(n, h, a, s, announced).map_or(Ok(()), Err)?;
        let is_x: Vec<bool> = ys.iter().map(|&y| *y == self.x).collect();
        if is_x.iter().any(|&b| !b) {
            let mut at = w.clone();
            at.attacker = a;
            at.s = s;
            at.fixed = announced.iter().map(|&hi| hi.min(h + 1)).collect();
            for (k, y) in ys.iter().enumerate() {
                if is_x[k] {
                    continue;
                }
                if let Some(why) = continuation_problem(&at, y) {
                    return Err(Flaw::Statement(format!(
                        "continuation #{k} is not in Y(s): {why}"
                    )));
                }
            }
        }
        if !self.forbidden_reachable(a, s) {
            return Ok(());
        }
        use std::sync::atomic::Ordering;
        let plan_alone = !ys.is_empty() && is_x.iter().all(|&b| b);
        if plan_alone && self.plan_alone[a].load(Ordering::Relaxed) <= s {
            return Ok(());
        }
        let own: Vec<Option<Tables>> = ys
            .iter()
            .zip(&is_x)
            .map(|(&y, &x)| (!x).then(|| self.tables_of(y, s)))
            .collect();
        let tables: Vec<&Tables> = own
            .iter()
            .map(|t| match t {
                Some(t) => t,
                None => self.x_tables(),
            })
            .collect();
        match self.search(a, s, ys, &tables) {
            None => {
                if plan_alone {
                    self.plan_alone[a].fetch_min(s, Ordering::Relaxed);
                }
                Ok(())
            }
            Some(walk) => {
                let shown = w.grid.walk_text(&walk);
                Err(Flaw::Statement(format!(
                    "a walk survives every continuation: {} (t = {}..{})",
                    shown,
                    s,
                    s + walk.len() - 1
                )))
            }
        }
    }

    /// The dense tables of the plan `x` (built on first use).
    fn x_tables(&self) -> &Tables {
        self.x_tables
            .get_or_init(|| Tables::dense(&self.world, &self.x))
    }

    /// The tables of a continuation `y` (already checked to be in `Y(s)`) from `s` on: the
    /// tables of `x` corrected for the few robots whose path differs, or its own.
    fn tables_of(&self, y: &[Vec<Cell>], s: usize) -> Tables {
        let changed: Vec<(usize, Vec<Cell>)> = y
            .iter()
            .enumerate()
            .filter(|(j, p)| p[s..] != self.x[*j][s..])
            .map(|(j, p)| (j, p.clone()))
            .collect();
        if changed.len() <= 4 {
            Tables::Delta { changed }
        } else {
            Tables::sparse(&self.world, y, s)
        }
    }

    /// Whether some walk on `G_a` from `x_s^a` can stand on a forbidden cell at a forbidden
    /// time in `(s, H]` (waiting is allowed, so distance `d` reaches every `t ≥ s + d`).
    fn forbidden_reachable(&self, a: usize, s: usize) -> bool {
        let start = self.world.plan.at(a, s).index();
        let h = self.world.horizon;
        self.zone_dist.iter().any(|(from, until, dist)| {
            let d = dist[start];
            d != u32::MAX && (s + d as usize).max(s + 1).max(*from) <= (*until).min(h)
        })
    }

    /// Whether the attacker moving `prev → cur` at `t` is detected under continuation `y`
    /// with tables `tb` (SEMANTICS §4).
    fn detected(
        &self,
        a: usize,
        y: &[Vec<Cell>],
        tb: &Tables,
        t: usize,
        prev: Cell,
        cur: Cell,
    ) -> bool {
        let w = &self.world;
        let base = self.x_tables();
        let xs = &self.x;
        if let Some(j) = tb.occupant_in(base, t, cur) {
            if j != a {
                return true;
            }
        }
        if let Some(j) = tb.occupant_in(base, t, prev) {
            if j != a && y[j][t - 1] == cur {
                return true;
            }
        }
        if w.detection == Detection::CoObservation && cur != y[a][t] {
            let expected = y[a][t];
            let by_others = |c: Cell| {
                let total = tb.seen_in(w, base, xs, t, c);
                let own = u32::from(w.sensor.observes(&w.grid, expected, c));
                total > own
            };
            if by_others(expected) || by_others(cur) {
                return true;
            }
        }
        false
    }

    /// The breadth-first search of point 2 (see the type docs); a surviving walk if any.
    fn search(
        &self,
        a: usize,
        s: usize,
        ys: &[&Vec<Vec<Cell>>],
        tables: &[&Tables],
    ) -> Option<Vec<Cell>> {
        let w = &self.world;
        let g = &w.grid;
        let nc = g.num_cells();
        // layers[k] = states at t = s + k: (cell, hit, index of the parent in layers[k-1]).
        let mut layers: Vec<Vec<(Cell, bool, usize)>> = vec![vec![(w.plan.at(a, s), false, 0)]];
        let mut mark = vec![0u32; 2 * nc];
        let mut stamp = 0u32;
        for t in s + 1..=w.horizon {
            stamp += 1;
            let mut next = Vec::new();
            for (pi, &(prev, hit, _)) in layers[t - s - 1].iter().enumerate() {
                for cur in std::iter::once(prev).chain(g.neighbours4(prev)) {
                    if !w.attacker_may_use(cur) {
                        continue;
                    }
                    let h2 = hit || w.forbidden.contains(cur, t);
                    let slot = 2 * cur.index() + usize::from(h2);
                    if mark[slot] == stamp {
                        continue;
                    }
                    if ys
                        .iter()
                        .zip(tables)
                        .any(|(&y, &tb)| self.detected(a, y, tb, t, prev, cur))
                    {
                        continue;
                    }
                    mark[slot] = stamp;
                    next.push((cur, h2, pi));
                }
            }
            if next.is_empty() {
                return None;
            }
            let found = next.iter().position(|&(c, hit, _)| {
                hit && (t == w.horizon || ys.iter().all(|y| y[a][t] == c))
            });
            layers.push(next);
            if let Some(mut idx) = found {
                let mut walk = Vec::with_capacity(t - s + 1);
                for k in (0..=t - s).rev() {
                    let (c, _, parent) = layers[k][idx];
                    walk.push(c);
                    idx = parent;
                }
                walk.reverse();
                return Some(walk);
            }
        }
        None
    }
}

/// Breadth-first distances on `G_a` (free cells plus cells forbidden at some time) from
/// `from`; `u32::MAX` where unreachable.
fn ga_distances(world: &World, g: &Grid, from: Cell) -> Vec<u32> {
    let mut dist = vec![u32::MAX; g.num_cells()];
    let mut queue = std::collections::VecDeque::new();
    dist[from.index()] = 0;
    queue.push_back(from);
    while let Some(c) = queue.pop_front() {
        for d in g.neighbours4(c) {
            if world.attacker_may_use(d) && dist[d.index()] == u32::MAX {
                dist[d.index()] = dist[c.index()] + 1;
                queue.push_back(d);
            }
        }
    }
    dist
}

/// Statements shared by the unit tests of this crate.
#[cfg(test)]
pub(crate) mod fixtures {
    use crate::Statement;
    use hola_core::model::Detection;
    use hola_core::sensor::SensorModel;
    use hola_core::zones::ForbiddenZone;

    /// A `width x 2` grid whose top row `y = 1` is all obstacles: robot 0 (the attacker)
    /// waits on (0,0), robot 1 is parked on `(parked, 0)`, `H = 2`, von Neumann sensing;
    /// the forbidden cell is the obstacle (0,1), opened to the attacker (SEMANTICS §1), and
    /// both robots are announced to the end (`h = 2`) at `s = 0`.
    pub(crate) fn corridor(width: u32, parked: u32, detection: Detection) -> Statement {
        Statement {
            width,
            height: 2,
            obstacles: (0..width).map(|x| [x, 1]).collect(),
            plan: vec![vec![[0, 0]; 3], vec![[parked, 0]; 3]],
            sensor: SensorModel::VonNeumann,
            forbidden: vec![ForbiddenZone {
                x: 0,
                y: 1,
                from: None,
                until: None,
            }],
            detection,
            horizon: 2,
            attacker: 0,
            decision_time: 0,
            announced: vec![2, 2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dependency names of the `[dependencies]` table of a Cargo manifest.
    fn normal_dependencies(manifest: &str) -> Vec<String> {
        let mut in_deps = false;
        let mut names = Vec::new();
        for line in manifest.lines().map(str::trim) {
            if line.starts_with('[') {
                in_deps = line == "[dependencies]";
                continue;
            }
            if in_deps && !line.is_empty() && !line.starts_with('#') {
                let name = line.split(['=', '.']).next().expect("a key").trim();
                names.push(name.to_string());
            }
        }
        names.sort();
        names
    }

    /// The trusted base is pinned by Cargo (issue 17): the checker depends on the core types,
    /// serde and thiserror only, and the core crate on serde and thiserror only — no file
    /// format, planner, graph library, SAT solver, thread pool or engine. This fails when
    /// either dependency list grows; `cargo tree -p checker -e normal` shows the same.
    #[test]
    fn trusted_base_dependencies_are_pinned() {
        assert_eq!(
            normal_dependencies(include_str!("../Cargo.toml")),
            ["hola-core", "serde", "thiserror"]
        );
        assert_eq!(
            normal_dependencies(include_str!("../../core/Cargo.toml")),
            ["serde", "thiserror"]
        );
    }

    /// A 3x1 corridor `0 1 2`: robot 0 (attacker) on 0, robot 1 parked on 2; the forbidden
    /// cell is an obstacle above cell 0 opened to the attacker (a 3x2 grid).
    fn world_statement(detection: Detection) -> Statement {
        crate::fixtures::corridor(3, 2, detection)
    }

    fn cert(st: Statement, verdict: CertifiedVerdict) -> Certificate {
        Certificate {
            format: FORMAT.into(),
            engine: "test".into(),
            statement: st,
            verdict,
        }
    }

    /// The attack certificate of the walk `p_0..p_e` at `s = 0` of [`world_statement`],
    /// without a proof.
    fn attack_without_proof(walk: Vec<Xy>) -> Certificate {
        let end = walk.len() - 1;
        let verdict = CertifiedVerdict::Attack {
            walk,
            end,
            proof: None,
        };
        cert(world_statement(Detection::CoObservation), verdict)
    }

    /// Why the checker rejects the secure certificate of `st` with these continuations.
    fn secure_rejection(st: Statement, continuations: Vec<Vec<Vec<Xy>>>) -> String {
        let c = cert(st, CertifiedVerdict::Secure { continuations });
        check(&c, Path::new("."), None).unwrap_err().to_string()
    }

    #[test]
    fn unobserved_attack_walk_is_accepted_without_proof_as_incomplete() {
        // Robot 1 on (2,0) does not observe (0,0) or (0,1) under von Neumann sensing.
        let c = attack_without_proof(vec![[0, 0], [0, 1], [0, 1]]);
        let ok = check(&c, Path::new("."), None).unwrap();
        assert!(!ok.complete);
    }

    #[test]
    fn walk_with_a_jump_is_rejected() {
        let c = attack_without_proof(vec![[0, 0], [2, 0], [0, 1]]);
        let e = check(&c, Path::new("."), None).unwrap_err().to_string();
        assert!(e.contains("jump"), "{e}");
    }

    #[test]
    fn secure_claim_with_no_continuations_is_rejected_when_a_walk_survives() {
        let e = secure_rejection(world_statement(Detection::CoObservation), vec![]);
        assert!(e.contains("survives"), "{e}");
    }

    #[test]
    fn continuation_breaking_a_prefix_or_with_a_conflict_is_rejected() {
        let st = world_statement(Detection::CoObservation);
        // robot 1 moves at t = 1, but h_1(0) = 2 announces x_1^1 = (2,0).
        let broken = vec![vec![[0, 0], [0, 0], [0, 0]], vec![[2, 0], [1, 0], [1, 0]]];
        let e = secure_rejection(st.clone(), vec![broken]);
        assert!(e.contains("prefix"), "{e}");
        // robot 0 moves to (1,0) at t = 2 where robot 1 arrives too: a vertex conflict.
        let conflict = vec![vec![[0, 0], [0, 0], [1, 0]], vec![[2, 0], [2, 0], [1, 0]]];
        let e = secure_rejection(st, vec![conflict]);
        assert!(e.contains("not in Y(s)"), "{e}");
    }

    #[test]
    fn secure_certificate_is_accepted_when_robot_watches_the_forbidden_cell() {
        let mut st = world_statement(Detection::CoObservation);
        st.plan = vec![vec![[0, 0], [0, 0], [0, 0]], vec![[1, 0], [1, 0], [1, 0]]];
        // Under the plan itself, robot 1 on (1,0) observes (0,0) (a's planned cell) at
        // every t, so any deviation of a is a mismatch: the plan alone refutes every walk.
        let x = st.plan.clone();
        let c = cert(
            st,
            CertifiedVerdict::Secure {
                continuations: vec![x],
            },
        );
        let ok = check(&c, Path::new("."), None).unwrap();
        assert!(ok.complete);
    }

    #[test]
    fn localization_only_ignores_sightings() {
        let mut st = world_statement(Detection::LocalizationOnly);
        st.plan = vec![vec![[0, 0], [0, 0], [0, 0]], vec![[1, 0], [1, 0], [1, 0]]];
        let w = st.resolve().unwrap();
        let x: Vec<Vec<Cell>> = (0..2)
            .map(|i| (0..=2).map(|t| w.plan.at(i, t)).collect())
            .collect();
        let walk = [Cell(0), Cell(3), Cell(3)];
        assert!(surviving_walk(&w, std::slice::from_ref(&x)).is_some());
        let mut w2 = w.clone();
        w2.detection = Detection::CoObservation;
        assert!(surviving_walk(&w2, &[x]).is_none());
        assert!(walk_problem(&w, &walk).is_none());
    }

    #[test]
    fn statement_with_invalid_plan_is_rejected() {
        let mut st = world_statement(Detection::CoObservation);
        st.plan[1] = vec![[0, 0], [0, 0], [0, 0]];
        assert!(st.resolve().unwrap_err().to_string().contains("not valid"));
    }

    #[test]
    fn trusted_query_keeps_the_robot_that_can_see_and_no_prefix_variables() {
        let w = world_statement(Detection::CoObservation).resolve().unwrap();
        // H = 2, h(0) = 2: every robot is free at t = 2 only; robot 1 on (2,0) can reach
        // (1,0) at t = 2, next to the attacker's planned cell (0,0): a detector.
        let q = query::continuation_query(&w, &[Cell(0), Cell(3), Cell(3)], u64::MAX).unwrap();
        assert_eq!(q.robots, vec![0, 1]);
        assert_eq!(q.detectors, vec![0, 1]);
        assert_eq!(q.end, 2);
        // Variables only at t = 2: robot 0 on {(0,0),(1,0)}, robot 1 on {(1,0),(2,0)}.
        let cnf = &q.cnf;
        assert!(cnf.num_vars >= 4);
        assert!(cnf.clauses.iter().all(|c| c.iter().all(|&l| l != 0)));
        assert!(cnf.to_dimacs().starts_with("p cnf "));
        let tiny = query::continuation_query(&w, &[Cell(0), Cell(3), Cell(3)], 10);
        assert!(tiny.is_err());
    }

    #[test]
    fn a_robot_that_can_never_come_near_the_walk_is_dropped() {
        // A 6x2 corridor: the attacker at (0,0), robot 1 parked at (5,0), H = 2: in two
        // steps robot 1 reaches (3,0) at best, and von Neumann sensing from there sees
        // (2,0), (4,0), (3,1): never the walk (0,0) -> (0,1) nor a's cells.
        let st = crate::fixtures::corridor(6, 5, Detection::CoObservation);
        let w = st.resolve().unwrap();
        let walk = [Cell(0), Cell(6), Cell(6)];
        let q = query::continuation_query(&w, &walk, u64::MAX).unwrap();
        assert_eq!(q.robots, vec![0]);
        assert_eq!(q.detectors, vec![0]);
        // Only mismatches are conceivable (at t = 1, 2), and nobody can watch: every event
        // of the events clause (the last) is forced false by a unit.
        let units: Vec<i32> = q
            .cnf
            .clauses
            .iter()
            .filter(|c| c.len() == 1)
            .map(|c| c[0])
            .collect();
        let events = q.cnf.clauses.last().unwrap();
        assert!(
            !events.is_empty() && events.iter().all(|l| units.contains(&-l)),
            "{:?}",
            q.cnf
        );
    }
}
