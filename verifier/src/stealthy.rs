//! The paper's "secure stealthy scenario" experiment (SEMANTICS §7) for one instance and one
//! schedule: every attacker × every forbidden cell is a scenario, and a scenario is
//! **secure** iff the verifier answers `Secure` at every decision time `s < min(T, H)` of
//! that attacker with that single forbidden cell (SEMANTICS §6: only then does the
//! guarantee hold; for the certified engine every one of those answers passed the trusted
//! checker). The first answer that is not `Secure` ends a scenario (its remaining decision
//! times cannot make it secure).
//!
//! Either verifier decides ([`Verification`]): the paper's Alg. 1, whose per-decision-time
//! `Slab` (internal) depends only on the plan, the schedule and `H`, so one slab per `s`
//! serves every forbidden cell and every attacker; or any engine of the workspace
//! ([`instances::Engine`], e.g. [`crate::CertifiedEngine`]), one session per forbidden cell.

use crate::engine::{Error, PaperVariant, Problem, Verifier};
use instances::Cell;
use instances::EngineError;
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;

/// Which verifier decides.
#[derive(Clone, Copy)]
pub enum Verification<'e> {
    /// The paper's Alg. 1 ([`PaperVariant::Paper`] or [`PaperVariant::PaperReach`]): unchecked, not
    /// sound on some inputs (`docs/soundness.md`).
    Paper(PaperVariant),
    /// Any engine of the workspace (the certified engine by default).
    Engine(&'e dyn instances::Engine),
}

impl From<PaperVariant> for Verification<'_> {
    fn from(engine: PaperVariant) -> Self {
        Verification::Paper(engine)
    }
}

/// Why a verification could not run (the problem breaks SEMANTICS §1–§5, or an engine broke
/// its contract). Never a verdict.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// From the paper engine.
    #[error(transparent)]
    Paper(#[from] Error),
    /// From an engine of the workspace.
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// The verdict of one scenario (attacker, forbidden cell).
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioVerdict {
    /// The attacker (robot index).
    pub attacker: usize,
    /// The forbidden cell (opened to the attacker).
    pub forbidden: Cell,
    /// `Secure` at every decision time; with an engine of guarantee
    /// [`instances::Guarantee::Certified`] every one of them passed the trusted checker.
    pub secure: bool,
    /// Decisions computed (every decision time when secure; up to the first that is not
    /// `Secure` otherwise).
    pub decisions: usize,
    /// The first decision time that is not `Secure`.
    pub first_not_secure: Option<usize>,
    /// Why it is not (kebab-case: the paper engine's branch, e.g. `attack-not-excluded`, or
    /// the engine's `Unknown` reason, e.g. `candidate-survives`; `attack` for an attack).
    pub reason: Option<String>,
    /// The paper engine's first possible observation `u*` at that decision time.
    pub u_star: Option<usize>,
    /// Engine plus checker time of the decisions, in nanoseconds (diagnostic only).
    pub elapsed_ns: u64,
}

impl ScenarioVerdict {
    /// A scenario before its first decision.
    fn new(attacker: usize, forbidden: Cell) -> ScenarioVerdict {
        ScenarioVerdict {
            attacker,
            forbidden,
            secure: true,
            decisions: 0,
            first_not_secure: None,
            reason: None,
            u_star: None,
            elapsed_ns: 0,
        }
    }

    /// Counts one decision at time `s` taking `ns` nanoseconds; `not_secure` is its reason
    /// and `u*` when it is not `Secure` (which ends the scenario).
    fn record(&mut self, s: usize, ns: u64, not_secure: Option<(String, Option<usize>)>) {
        self.decisions += 1;
        self.elapsed_ns += ns;
        if let Some((reason, u_star)) = not_secure {
            self.secure = false;
            self.first_not_secure = Some(s);
            self.reason = Some(reason);
            self.u_star = u_star;
        }
    }
}

/// The scenarios of one plan and schedule (SEMANTICS §7): every `forbidden_cells ×
/// attackers` pair, forbidden-major, with horizon `H = horizon`.
#[derive(Clone, Copy, Debug)]
pub struct Scenarios<'a> {
    /// The map.
    pub grid: &'a Grid,
    /// The plan.
    pub plan: &'a Plan,
    /// The announcement schedule.
    pub schedule: &'a Schedule,
    /// The obstacles opened as forbidden cells, one scenario each.
    pub forbidden_cells: &'a [Cell],
    /// The attackers (robot indices).
    pub attackers: &'a [usize],
    /// The sensor model.
    pub sensor: SensorModel,
    /// The horizon `H`.
    pub horizon: usize,
}

/// Verifies every scenario `forbidden_cells × attackers` (forbidden-major order) of one
/// plan and schedule with horizon `H = horizon`, co-observation detection (SEMANTICS §4),
/// each forbidden cell always forbidden and opened to the attacker (`G_a`, §1), with the
/// verifier `how` (an [`Engine`] stands for [`Verification::Paper`]). Sequential;
/// parallelize over instances and schedules outside.
pub fn run_scenarios<'e>(
    sc: &Scenarios<'_>,
    how: impl Into<Verification<'e>>,
) -> Result<Vec<ScenarioVerdict>, VerifyError> {
    Ok(match how.into() {
        Verification::Paper(engine) => sc.paper(engine)?,
        Verification::Engine(engine) => sc.with_engine(engine)?,
    })
}

impl<'a> Scenarios<'a> {
    /// The problem of one forbidden zone (SEMANTICS §1–§5), co-observation detection (§4).
    fn view<'v>(&self, forbidden: &'v Forbidden) -> Problem<'v>
    where
        'a: 'v,
    {
        Problem {
            grid: self.grid,
            plan: self.plan,
            schedule: self.schedule,
            forbidden,
            sensor: self.sensor,
            horizon: self.horizon,
            detection: instances::Detection::CoObservation,
        }
    }

    /// The paper's Alg. 1, one slab per decision time shared by every scenario.
    fn paper(&self, engine: PaperVariant) -> Result<Vec<ScenarioVerdict>, Error> {
        let zones: Vec<Forbidden> = self
            .forbidden_cells
            .iter()
            .map(|&c| Forbidden::single(self.grid, c))
            .collect();
        let mut verifiers = Vec::with_capacity(zones.len());
        for f in &zones {
            verifiers.push(Verifier::new(self.view(f), engine)?);
        }
        let attackers = self.attackers;
        let mut out = Vec::with_capacity(verifiers.len() * attackers.len());
        for &c in self.forbidden_cells {
            for &a in attackers {
                if a >= self.plan.num_robots() {
                    return Err(Error::OutOfRange {
                        attacker: a,
                        s: 0,
                        what: "no such robot",
                    });
                }
                out.push(ScenarioVerdict::new(a, c));
            }
        }
        let Some(first) = verifiers.first() else {
            return Ok(out);
        };
        let mut ws = first.workspace();
        for s in first.decision_times() {
            let mut slab = first.slab(s);
            let mut any = false;
            for (fi, v) in verifiers.iter().enumerate() {
                for (ai, &a) in attackers.iter().enumerate() {
                    let o = &mut out[fi * attackers.len() + ai];
                    if !o.secure {
                        continue;
                    }
                    any = true;
                    let d = v.decide_in(a, &mut slab, &mut ws);
                    let not_secure =
                        (!d.is_secure()).then(|| (d.branch.name().to_string(), d.u_star));
                    o.record(d.s, d.elapsed_ns, not_secure);
                }
            }
            if !any {
                break;
            }
        }
        Ok(out)
    }

    /// Any engine: one session per forbidden cell ([`instances::Engine::for_each_zone`]:
    /// the engine may share what does not depend on the cell), decided time by time.
    fn with_engine(
        &self,
        engine: &dyn instances::Engine,
    ) -> Result<Vec<ScenarioVerdict>, EngineError> {
        let mut out = Vec::with_capacity(self.forbidden_cells.len() * self.attackers.len());
        let zones: Vec<Forbidden> = self
            .forbidden_cells
            .iter()
            .map(|&c| Forbidden::single(self.grid, c))
            .collect();
        let Some(first) = zones.first() else {
            return Ok(out);
        };
        let view = self.view(first);
        engine.for_each_zone(view, &zones, &mut |k, session| {
            let c = self.forbidden_cells[k];
            for &a in self.attackers {
                let mut o = ScenarioVerdict::new(a, c);
                for s in view.decision_times() {
                    let d = session.decide(a, s)?;
                    let not_secure = (!d.is_secure()).then(|| {
                        let reason = match &d.outcome {
                            instances::Outcome::Unknown { reason } => reason.kind().to_string(),
                            _ => "attack".to_string(),
                        };
                        (reason, None)
                    });
                    o.record(d.s, d.effort.engine_ns + d.effort.check_ns, not_secure);
                    if !o.secure {
                        break;
                    }
                }
                out.push(o);
            }
            Ok(())
        })?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Robots 0 and 1 walk side by side in a corridor (always watching each other); robot 2
    /// walks alone next to an opened obstacle `f` and can slip into it unobserved.
    fn watched_pair_and_lonely_robot() -> (Grid, Plan, Schedule, Cell) {
        let mut grid = Grid::new(6, 3);
        let f = grid.cell(5, 0).unwrap();
        grid.set_blocked(f, true);
        let c = |x, y| grid.cell(x, y).unwrap();
        let plan = Plan {
            paths: vec![
                vec![c(0, 2), c(1, 2), c(2, 2), c(3, 2)],
                vec![c(0, 1), c(1, 1), c(2, 1), c(3, 1)],
                vec![c(4, 0), c(4, 0), c(3, 0), c(4, 0)],
            ],
        };
        (grid, plan, Schedule::pk(1, 5, 3, 3), f)
    }

    #[test]
    fn scenario_is_secure_only_if_every_decision_is_with_either_verifier() {
        let (grid, plan, sched, f) = watched_pair_and_lonely_robot();
        let certified = crate::CertifiedEngine::default();
        let zone = Forbidden::single(&grid, f);
        let sc = Scenarios {
            grid: &grid,
            plan: &plan,
            schedule: &sched,
            forbidden_cells: &[f],
            attackers: &[0, 1, 2],
            sensor: SensorModel::VonNeumann,
            horizon: 3,
        };
        let alg1 = Verifier::new(sc.view(&zone), PaperVariant::Paper).unwrap();
        for how in [
            Verification::Paper(PaperVariant::Paper),
            Verification::Engine(&certified),
        ] {
            let out = run_scenarios(&sc, how).unwrap();
            assert_eq!(out.len(), 3);
            for o in &out {
                let all = (0..3).all(|s| alg1.decide(o.attacker, s).unwrap().is_secure());
                assert_eq!(o.secure, all, "{o:?}");
            }
            assert!(out[0].secure && out[1].secure, "{out:?}");
            assert!(!out[2].secure, "{:?}", out[2]);
            assert!(out[2].reason.is_some() && out[2].first_not_secure.is_some());
            assert_eq!(
                out[0].decisions, 3,
                "every decision time of a secure scenario"
            );
        }
    }
}
