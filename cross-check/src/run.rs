//! Running every engine on one case and classifying the answers (SEMANTICS §6).
//!
//! The **reference** verdict at `(a, s)` is the exact engine's when final, else the
//! brute-force oracle's when final, else `Unknown` (a budget). Every other engine's answer
//! is classified against it ([`Class`]); per attacker, an engine that answers `Secure` at
//! every decision time *certifies* the attacker (SEMANTICS §6), and a certified attacker
//! with a reference `Attack` at some `s` is a **soundness violation**. For engines whose
//! guarantee is per `(a, s)` ([`Guarantee::Certified`], [`Guarantee::Exact`]) a single
//! `Secure` against a reference `Attack` is already a violation. Exact and brute are
//! compared where both are final, and every certificate that an exact or certified engine
//! attaches is checked with [`checker`] (code that shares nothing with the
//! engines' search).

use crate::error::{Error, Result};
use families::Case;
use instances::decision::{Decision, Guarantee, Outcome, Verdict};
use instances::engine::EngineError;
use instances::problem::ProblemView;
use instances::scenario::Scenario;
use instances::Cell;
use instances::Detection;
use instances::Engine;
use serde::Serialize;

/// The class of one engine's answer at one `(a, s)` (SEMANTICS §6).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Class {
    /// Same verdict as the reference, or an `Unknown` where the reference is `Attack`.
    Agree,
    /// `Secure` against a reference `Attack`, for an attacker the engine certifies (or any
    /// such `Secure` of a per-`(a, s)` engine): a soundness violation.
    Violation,
    /// `Secure` against a reference `Attack` inside a schedule the engine does not certify
    /// for this attacker (data, not a violation).
    Disagreement,
    /// `Unknown` where the reference is `Secure`: the incompleteness gap.
    Gap,
    /// `Attack` where the reference is `Secure` (an engine exhibiting a false attack).
    FalseAttack,
    /// The reference did not decide (a budget).
    BudgetUnknown,
    /// The engine did not run on this case (refused or out of its model).
    Skipped,
}

/// One engine's run on a case.
#[derive(Clone, Debug)]
pub struct EngineRun {
    /// Engine name.
    pub name: String,
    /// Its guarantee.
    pub guarantee: Guarantee,
    /// Why it did not run (refused, out of model), if so.
    pub skipped: Option<NotRun>,
    /// Its decisions, attacker-major (`a * times + s`), empty if skipped; `None` where
    /// the engine returned an error (listed in `errors`).
    pub decisions: Vec<Option<Decision>>,
    /// Errors per `(a, s)`: `(a, s, error)`.
    pub errors: Vec<(usize, usize, EngineError)>,
}

/// Why an engine did not run on a case.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotRun {
    /// The case has localization-only detection, which the unchecked engines (the paper's
    /// Alg. 1) do not model.
    #[error("Alg. 1 models co-observation detection only (SEMANTICS §4)")]
    CoObservationOnly,
    /// The engine refused the problem ([`Engine::prepare`] failed).
    #[error(transparent)]
    Refused(#[from] EngineError),
}

impl EngineRun {
    /// The verdict at `(a, s)`, `None` if skipped.
    pub fn verdict(&self, times: usize, a: usize, s: usize) -> Option<Verdict> {
        self.decisions
            .get(a * times + s)
            .and_then(Option::as_ref)
            .map(Decision::verdict)
    }

    /// Whether the engine certifies attacker `a` (Secure at every decision time).
    pub fn certifies(&self, times: usize, a: usize) -> bool {
        self.skipped.is_none()
            && times > 0
            && (0..times).all(|s| self.verdict(times, a, s) == Some(Verdict::Secure))
    }
}

/// What a finding is about.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FindingKind {
    /// A soundness violation of an engine for an attacker.
    Violation,
    /// Exact and brute disagree at some `(a, s)`.
    ExactBrute,
    /// The trusted checker rejected a certificate.
    CertificateRejected,
    /// An engine exhibited an attack the reference says is none.
    FalseAttack,
}

/// A finding worth shrinking.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    /// What.
    pub kind: FindingKind,
    /// The engine it is about (`exact` for exact/brute).
    pub engine: String,
    /// The attacker.
    pub attacker: usize,
    /// The decision time, where it is about one.
    pub s: Option<usize>,
    /// Details.
    pub note: String,
}

/// The result of one case.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// Position in the run (determines the order of the output).
    pub index: u64,
    /// The case.
    pub case: Case,
    /// Number of decision times `min(T, H)`.
    pub times: usize,
    /// Every engine's run.
    pub runs: Vec<EngineRun>,
    /// The reference verdict per `(a, s)` (attacker-major).
    pub reference: Vec<Verdict>,
    /// Per engine (same order as `runs`) and `(a, s)`: the class.
    pub classes: Vec<Vec<Class>>,
    /// Per `(a, s)`: whether exact and brute were both final and disagreed (`None`: not
    /// both final).
    pub exact_brute: Vec<Option<bool>>,
    /// Findings (violations, disagreements, rejected certificates).
    pub findings: Vec<Finding>,
    /// Certificates checked.
    pub certificates_checked: usize,
    /// Wall-clock time of the case.
    pub seconds: f64,
}

impl CaseResult {
    /// Robots.
    pub fn robots(&self) -> usize {
        self.case.robots()
    }

    /// Index of the engine called `name`.
    pub fn engine(&self, name: &str) -> Option<usize> {
        self.runs.iter().position(|r| r.name == name)
    }

    /// Attackers for which the reference proves every decision time secure.
    pub fn limiting_attackers(&self) -> Vec<bool> {
        (0..self.robots())
            .map(|a| (0..self.times).all(|s| self.reference[a * self.times + s] == Verdict::Secure))
            .collect()
    }
}

/// Checks a certificate-carrying decision with the trusted checker's one in-memory entry
/// point ([`checker::check`], the code of `hola check-certificate`): `Ok(true)` when the
/// certificate (a `Secure` certificate or an attack walk) is accepted, `Ok(false)` when
/// the decision carries none. An `Attack` has no DRAT proof here: its walk is checked, its
/// UNSAT claim is the exact engine's, compared with brute force by the cross-check itself.
///
/// # Errors
/// [`Error::Rejected`] with the checker's reason.
pub fn check_certificate(view: &ProblemView<'_>, d: &Decision) -> Result<bool> {
    let Some(cert) = view.certificate("cross-check", d, None) else {
        return Ok(false);
    };
    checker::check(&cert, std::path::Path::new("."), None)
        .map(|_| true)
        .map_err(Error::Rejected)
}

/// Runs one engine on every `(a, s)` of a scenario.
pub fn run_engine(engine: &dyn Engine, sc: &Scenario) -> EngineRun {
    let view = ProblemView::from_scenario(sc);
    let name = engine.name();
    let guarantee = engine.guarantee();
    let skip = |why: NotRun| EngineRun {
        name: name.clone(),
        guarantee,
        skipped: Some(why),
        decisions: Vec::new(),
        errors: Vec::new(),
    };
    if guarantee == Guarantee::Unchecked && sc.detection == Detection::LocalizationOnly {
        return skip(NotRun::CoObservationOnly);
    }
    let session = match engine.prepare(view) {
        Ok(s) => s,
        Err(e) => return skip(NotRun::Refused(e)),
    };
    let mut decisions = Vec::new();
    let mut errors = Vec::new();
    for a in 0..sc.plan.num_robots() {
        for s in view.decision_times() {
            match session.decide(a, s) {
                Ok(d) => decisions.push(Some(d)),
                Err(e) => {
                    decisions.push(None);
                    errors.push((a, s, e));
                }
            }
        }
    }
    EngineRun {
        name,
        guarantee,
        skipped: None,
        decisions,
        errors,
    }
}

/// Runs every engine on a case and classifies (see the module docs). Engines named
/// `exact` and `brute` are the reference.
///
/// # Errors
/// [`Error::Case`] when the case is not a valid scenario.
pub fn run_case(index: u64, case: &Case, engines: &[Box<dyn Engine>]) -> Result<CaseResult> {
    let start = std::time::Instant::now();
    let sc = case.scenario()?;
    let view = ProblemView::from_scenario(&sc);
    let times = view.decision_times().len();
    let n = case.robots();
    let runs: Vec<EngineRun> = engines
        .iter()
        .map(|e| run_engine(e.as_ref(), &sc))
        .collect();
    let mut r = classify(index, case.clone(), &view, times, n, runs, start);
    // The certificates were checked; keep only the verdicts (memory over long runs).
    for run in &mut r.runs {
        for d in run.decisions.iter_mut().flatten() {
            if let Outcome::Secure { certificate } = &mut d.outcome {
                *certificate = None;
            }
        }
    }
    Ok(r)
}

fn classify(
    index: u64,
    case: Case,
    view: &ProblemView<'_>,
    times: usize,
    n: usize,
    runs: Vec<EngineRun>,
    start: std::time::Instant,
) -> CaseResult {
    let ex = runs.iter().position(|r| r.name == "exact");
    let br = runs.iter().position(|r| r.name == "brute");
    let final_at = |k: Option<usize>, i: usize| -> Option<Verdict> {
        let r = &runs[k?];
        let v = r.decisions.get(i)?.as_ref()?.verdict();
        (v != Verdict::Unknown).then_some(v)
    };
    let mut reference = Vec::with_capacity(n * times);
    let mut exact_brute = Vec::with_capacity(n * times);
    let mut findings = Vec::new();
    for i in 0..n * times {
        let (e, b) = (final_at(ex, i), final_at(br, i));
        reference.push(e.or(b).unwrap_or(Verdict::Unknown));
        let disagree = match (e, b) {
            (Some(e), Some(b)) => Some(e != b),
            _ => None,
        };
        if disagree == Some(true) {
            findings.push(Finding {
                kind: FindingKind::ExactBrute,
                engine: "exact".into(),
                attacker: i / times,
                s: Some(i % times),
                note: format!("exact {:?}, brute {:?}", e.unwrap(), b.unwrap()),
            });
        }
        exact_brute.push(disagree);
    }
    let mut certificates_checked = 0;
    for r in &runs {
        if r.guarantee == Guarantee::Unchecked {
            continue;
        }
        for (a, s, why) in &r.errors {
            findings.push(Finding {
                kind: FindingKind::CertificateRejected,
                engine: r.name.clone(),
                attacker: *a,
                s: Some(*s),
                note: format!("engine error: {why}"),
            });
        }
        for d in r.decisions.iter().flatten() {
            match check_certificate(view, d) {
                Ok(true) => certificates_checked += 1,
                Ok(false) => {}
                Err(why) => findings.push(Finding {
                    kind: FindingKind::CertificateRejected,
                    engine: r.name.clone(),
                    attacker: d.attacker,
                    s: Some(d.s),
                    note: why.to_string(),
                }),
            }
        }
    }
    let mut classes = Vec::with_capacity(runs.len());
    for (k, r) in runs.iter().enumerate() {
        let reference_engine = Some(k) == ex || Some(k) == br;
        let mut row = Vec::with_capacity(n * times);
        for a in 0..n {
            let certified = r.certifies(times, a);
            let mut violated = false;
            for s in 0..times {
                let i = a * times + s;
                let c = match (r.verdict(times, a, s), reference[i]) {
                    (None, _) => Class::Skipped,
                    (_, Verdict::Unknown) => Class::BudgetUnknown,
                    (Some(v), rv) if v == rv => Class::Agree,
                    (Some(Verdict::Secure), Verdict::Attack) => {
                        if certified || r.guarantee != Guarantee::Unchecked {
                            violated = true;
                            Class::Violation
                        } else {
                            Class::Disagreement
                        }
                    }
                    (Some(Verdict::Unknown), _) if reference_engine => Class::BudgetUnknown,
                    (Some(Verdict::Unknown), Verdict::Secure) => Class::Gap,
                    (Some(Verdict::Unknown), Verdict::Attack) => Class::Agree,
                    (Some(Verdict::Attack), Verdict::Secure) => {
                        if !reference_engine {
                            findings.push(Finding {
                                kind: FindingKind::FalseAttack,
                                engine: r.name.clone(),
                                attacker: a,
                                s: Some(s),
                                note: "attack where the reference proves none".into(),
                            });
                        }
                        Class::FalseAttack
                    }
                    _ => Class::Agree,
                };
                row.push(c);
            }
            if violated && !reference_engine {
                let first = (0..times).find(|&s| reference[a * times + s] == Verdict::Attack);
                findings.push(Finding {
                    kind: FindingKind::Violation,
                    engine: r.name.clone(),
                    attacker: a,
                    s: first,
                    note: format!(
                        "{} answers Secure at every s < {times} for robot r{a}; the reference finds an attack at s = {}",
                        r.name,
                        first.map_or("?".into(), |s| s.to_string())
                    ),
                });
            }
        }
        classes.push(row);
    }
    CaseResult {
        index,
        case,
        times,
        runs,
        reference,
        classes,
        exact_brute,
        findings,
        certificates_checked,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Whether engine `engine` still shows a soundness violation for attacker `a` on `case`
/// (the shrinker's predicate): it certifies `a` (or, for per-`(a, s)` engines, answers
/// `Secure` somewhere) and the exact engine finds a final attack at a decision time where
/// the engine answered `Secure` (for `Unchecked` engines: at any decision time).
pub fn shows_violation(case: &Case, engine: &dyn Engine, exact: &dyn Engine, a: usize) -> bool {
    with_attacker(case, a, |sc, view| violation_in(sc, view, engine, exact, a))
}

/// Runs `check` on the scenario of `case` and its view when the case builds and has a robot
/// `a`; `false` otherwise (the shrinker's predicates reject such candidates).
fn with_attacker(
    case: &Case,
    a: usize,
    check: impl FnOnce(&Scenario, ProblemView<'_>) -> bool,
) -> bool {
    let Ok(sc) = case.scenario() else {
        return false;
    };
    if a >= case.robots() {
        return false;
    }
    check(&sc, ProblemView::from_scenario(&sc))
}

/// [`shows_violation`] on a built scenario with a robot `a`.
fn violation_in(
    sc: &Scenario,
    view: ProblemView<'_>,
    engine: &dyn Engine,
    exact: &dyn Engine,
    a: usize,
) -> bool {
    if engine.guarantee() == Guarantee::Unchecked && sc.detection == Detection::LocalizationOnly {
        return false;
    }
    let Ok(session) = engine.prepare(view) else {
        return false;
    };
    let times = view.decision_times();
    let mut secure_at = Vec::new();
    for s in times.clone() {
        match session.decide(a, s) {
            Ok(d) if d.is_secure() => secure_at.push(s),
            _ => {
                if engine.guarantee() == Guarantee::Unchecked {
                    return false;
                }
            }
        }
    }
    if secure_at.is_empty() {
        return false;
    }
    let candidates: Vec<usize> = if engine.guarantee() == Guarantee::Unchecked {
        times.collect()
    } else {
        secure_at
    };
    let Ok(ex) = exact.prepare(view) else {
        return false;
    };
    candidates
        .into_iter()
        .any(|s| matches!(ex.decide(a, s), Ok(d) if d.verdict() == Verdict::Attack))
}

/// Whether exact and brute still disagree at some `(a, s)` of `case` for attacker `a`.
pub fn shows_exact_brute(case: &Case, exact: &dyn Engine, brute: &dyn Engine, a: usize) -> bool {
    with_attacker(case, a, |_, view| {
        let (Ok(e), Ok(b)) = (exact.prepare(view), brute.prepare(view)) else {
            return false;
        };
        view.decision_times()
            .any(|s| match (e.decide(a, s), b.decide(a, s)) {
                (Ok(x), Ok(y)) => {
                    x.verdict() != Verdict::Unknown
                        && y.verdict() != Verdict::Unknown
                        && x.verdict() != y.verdict()
                }
                _ => false,
            })
    })
}

/// The exact engine's attack walk at the first decision time where it finds one for `a`.
pub fn first_attack(case: &Case, exact: &dyn Engine, a: usize) -> Option<(usize, Vec<Cell>)> {
    let sc = case.scenario().ok()?;
    let view = ProblemView::from_scenario(&sc);
    let ex = exact.prepare(view).ok()?;
    view.decision_times().find_map(|s| match ex.decide(a, s) {
        Ok(Decision {
            outcome: Outcome::Attack { walk },
            ..
        }) => Some((s, walk)),
        _ => None,
    })
}
