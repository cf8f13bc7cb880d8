//! The paper's "secure stealthy scenario" experiment (SEMANTICS §7) for one instance and one
//! schedule: every attacker × every forbidden cell is a scenario, and a scenario is
//! **secure** iff the verifier answers `Secure` at every decision time `s < min(T, H)` of
//! that attacker with that single forbidden cell (SEMANTICS §6: only then does the
//! guarantee hold). The first `Unknown` ends a scenario (its remaining decision times
//! cannot make it secure).
//!
//! The per-decision-time `Slab` (internal) depends only on the plan, the schedule and
//! `H`, so one slab per `s` serves every forbidden cell and every attacker.

use crate::engine::{Decision, Engine, Error, Problem, Verifier};
use instances::{Cell, Forbidden, Grid, Plan, Schedule, SensorModel};
use serde::{Deserialize, Serialize};

/// The outcome of one scenario (attacker, forbidden cell).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioOutcome {
    /// The attacker (robot index).
    pub attacker: usize,
    /// The forbidden cell (opened to the attacker).
    pub forbidden: Cell,
    /// Whether every decision time was verified `Secure`.
    pub secure: bool,
    /// Decisions computed (all of them when secure; up to the first `Unknown` otherwise).
    pub decisions: usize,
    /// The first `Unknown` decision, if any.
    pub first_unknown: Option<Decision>,
    /// Sum of the decisions' wall-clock times in nanoseconds (diagnostic only).
    pub elapsed_ns: u64,
}

/// Runs every scenario `attackers × forbidden_cells` (sequentially; parallelize over
/// instances and schedules outside). Each forbidden cell is always forbidden and opened to
/// the attacker (`G_a`, SEMANTICS §1).
#[allow(clippy::too_many_arguments)]
pub fn run_scenarios(
    grid: &Grid,
    plan: &Plan,
    schedule: &Schedule,
    forbidden_cells: &[Cell],
    attackers: &[usize],
    sensor: SensorModel,
    horizon: usize,
    engine: Engine,
) -> Result<Vec<ScenarioOutcome>, Error> {
    let zones: Vec<Forbidden> = forbidden_cells
        .iter()
        .map(|&c| Forbidden::single(grid, c))
        .collect();
    let mut verifiers = Vec::with_capacity(zones.len());
    for f in &zones {
        let p = Problem {
            grid,
            plan,
            schedule,
            forbidden: f,
            sensor,
            horizon,
        };
        verifiers.push(Verifier::new(p, engine)?);
    }
    let mut out: Vec<ScenarioOutcome> = Vec::with_capacity(zones.len() * attackers.len());
    for &c in forbidden_cells {
        for &a in attackers {
            if a >= plan.num_robots() {
                return Err(Error::OutOfRange {
                    attacker: a,
                    s: 0,
                    what: "no such robot",
                });
            }
            out.push(ScenarioOutcome {
                attacker: a,
                forbidden: c,
                secure: true,
                decisions: 0,
                first_unknown: None,
                elapsed_ns: 0,
            });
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
                o.decisions += 1;
                o.elapsed_ns += d.elapsed_ns;
                if !d.is_secure() {
                    o.secure = false;
                    o.first_unknown = Some(d);
                }
            }
        }
        if !any {
            break;
        }
    }
    Ok(out)
}

/// The outcome of one scenario (attacker, forbidden cell) under any engine of the
/// workspace ([`instances::Engine`]).
#[derive(Clone, Debug, PartialEq)]
pub struct EngineOutcome {
    /// The attacker (robot index).
    pub attacker: usize,
    /// The forbidden cell (opened to the attacker).
    pub forbidden: Cell,
    /// Whether every decision time was answered `Secure`; with an engine of guarantee
    /// [`instances::Guarantee::Certified`] every one of them passed the trusted checker.
    pub secure: bool,
    /// Decisions computed (all of them when secure; up to the first non-`Secure` otherwise).
    pub decisions: usize,
    /// The first decision that is not `Secure`, if any.
    pub first_not_secure: Option<instances::Decision>,
    /// Continuations in the largest certificate (0 for engines without certificates).
    pub max_continuations: usize,
    /// Sum of the decisions' engine times in nanoseconds (diagnostic only).
    pub engine_ns: u64,
    /// Sum of the trusted checker's times in nanoseconds (diagnostic only).
    pub check_ns: u64,
}

/// [`run_scenarios`] with any engine (e.g. [`crate::CertifiedEngine`]): every scenario
/// `attackers × forbidden_cells`, each cell always forbidden and opened to the attacker
/// (`G_a`, SEMANTICS §1), co-observation detection, decided time by time until the first
/// answer that is not `Secure`. Sequential; parallelize over instances outside.
#[allow(clippy::too_many_arguments)]
pub fn run_scenarios_with(
    engine: &dyn instances::Engine,
    grid: &Grid,
    plan: &Plan,
    schedule: &Schedule,
    forbidden_cells: &[Cell],
    attackers: &[usize],
    sensor: SensorModel,
    horizon: usize,
) -> Result<Vec<EngineOutcome>, instances::EngineError> {
    let mut out = Vec::with_capacity(forbidden_cells.len() * attackers.len());
    for &c in forbidden_cells {
        let f = Forbidden::single(grid, c);
        let view = instances::ProblemView {
            grid,
            plan,
            schedule,
            forbidden: &f,
            sensor,
            horizon,
            detection: instances::Detection::CoObservation,
        };
        let session = engine.prepare(view)?;
        for &a in attackers {
            let mut o = EngineOutcome {
                attacker: a,
                forbidden: c,
                secure: true,
                decisions: 0,
                first_not_secure: None,
                max_continuations: 0,
                engine_ns: 0,
                check_ns: 0,
            };
            for s in view.decision_times() {
                let d = session.decide(a, s)?;
                o.decisions += 1;
                o.engine_ns += d.effort.engine_ns;
                o.check_ns += d.effort.check_ns;
                if let instances::Outcome::Secure {
                    certificate: Some(cert),
                } = &d.outcome
                {
                    o.max_continuations = o.max_continuations.max(cert.len());
                }
                if !d.is_secure() {
                    o.secure = false;
                    o.first_not_secure = Some(d);
                    break;
                }
            }
            out.push(o);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_is_secure_only_if_every_decision_is() {
        // Two robots side by side in a corridor, always watching each other, and one that
        // walks alone next to an opened obstacle.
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
        let sched = Schedule::pk(1, 5, 3, 3);
        let out = run_scenarios(
            &grid,
            &plan,
            &sched,
            &[f],
            &[0, 1, 2],
            SensorModel::VonNeumann,
            3,
            Engine::Paper,
        )
        .unwrap();
        assert_eq!(out.len(), 3);
        for o in &out {
            let p = Problem {
                grid: &grid,
                plan: &plan,
                schedule: &sched,
                forbidden: &Forbidden::single(&grid, f),
                sensor: SensorModel::VonNeumann,
                horizon: 3,
            };
            let v = Verifier::new(p, Engine::Paper).unwrap();
            let all = (0..3).all(|s| v.decide(o.attacker, s).unwrap().is_secure());
            assert_eq!(o.secure, all, "{o:?}");
        }
        assert!(out[0].secure && out[1].secure, "{out:?}");
        assert!(!out[2].secure, "{:?}", out[2]);
    }
}
