//! The secure-stealthy-scenario experiment of one instance and one schedule (SEMANTICS §7),
//! with either verifier: the paper's Alg. 1 on slabs shared by every scenario
//! ([`verifier::stealthy::run_scenarios`]), or any engine of the workspace
//! ([`verifier::stealthy::run_scenarios_with`], e.g. the certified engine with or without the
//! exact engine's SAT refuter, which the caller builds).
//!
//! A scenario (attacker `a`, forbidden cell `f`) is **secure** iff the engine answers
//! `Secure` at every decision time `s < min(T, H)` (SEMANTICS §6: only then does the paper
//! engines' per-attacker guarantee hold; for the certified engine every one of those answers
//! passed the trusted checker). The first answer that is not `Secure` ends the scenario.

use instances::{Cell, EngineError, Grid, Plan, Schedule, SensorModel};

/// Which verifier decides.
#[derive(Clone, Copy)]
pub enum Verification<'e> {
    /// The paper's Alg. 1 ([`verifier::Engine::Paper`] or [`verifier::Engine::PaperReach`]):
    /// unchecked, not sound on some inputs (`docs/soundness.md`).
    Paper(verifier::Engine),
    /// Any engine of the workspace (the certified engine by default).
    Engine(&'e dyn instances::Engine),
}

/// Why a verification could not run (the problem breaks SEMANTICS §1–§5, or an engine broke
/// its contract). Never a verdict.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// From the paper engine.
    #[error(transparent)]
    Paper(#[from] verifier::Error),
    /// From an engine of the workspace.
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// The verdict of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioVerdict {
    /// The attacker (robot index).
    pub attacker: usize,
    /// The forbidden cell.
    pub forbidden: Cell,
    /// `Secure` at every decision time.
    pub secure: bool,
    /// Decisions computed (every decision time when secure).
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

/// Verifies every scenario `forbidden_cells × attackers` (forbidden-major order) of one
/// plan and schedule with horizon `H = horizon`, co-observation detection (SEMANTICS §4),
/// each forbidden cell always forbidden and opened to the attacker (`G_a`, §1).
/// Sequential; parallelize over instances and schedules outside.
#[allow(clippy::too_many_arguments)]
pub fn verify_scenarios(
    how: Verification<'_>,
    grid: &Grid,
    plan: &Plan,
    schedule: &Schedule,
    forbidden_cells: &[Cell],
    attackers: &[usize],
    sensor: SensorModel,
    horizon: usize,
) -> Result<Vec<ScenarioVerdict>, VerifyError> {
    Ok(match how {
        Verification::Paper(engine) => verifier::stealthy::run_scenarios(
            grid,
            plan,
            schedule,
            forbidden_cells,
            attackers,
            sensor,
            horizon,
            engine,
        )?
        .into_iter()
        .map(|o| {
            let d = o.first_unknown.as_ref();
            ScenarioVerdict {
                attacker: o.attacker,
                forbidden: o.forbidden,
                secure: o.secure,
                decisions: o.decisions,
                first_not_secure: d.map(|d| d.s),
                reason: d.map(|d| d.branch.name().to_string()),
                u_star: d.and_then(|d| d.u_star),
                elapsed_ns: o.elapsed_ns,
            }
        })
        .collect(),
        Verification::Engine(engine) => verifier::stealthy::run_scenarios_with(
            engine,
            grid,
            plan,
            schedule,
            forbidden_cells,
            attackers,
            sensor,
            horizon,
        )?
        .into_iter()
        .map(|o| {
            let d = o.first_not_secure.as_ref();
            ScenarioVerdict {
                attacker: o.attacker,
                forbidden: o.forbidden,
                secure: o.secure,
                decisions: o.decisions,
                first_not_secure: d.map(|d| d.s),
                reason: d.map(|d| match &d.outcome {
                    instances::Outcome::Unknown { reason } => reason.kind().to_string(),
                    _ => "attack".to_string(),
                }),
                u_star: None,
                elapsed_ns: o.engine_ns + o.check_ns,
            }
        })
        .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_verifications_agree_on_a_watched_pair_and_a_lonely_robot() {
        // Robots 0 and 1 walk side by side (always observed); robot 2 walks alone next to an
        // opened obstacle and can slip into it unobserved.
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
        let certified = verifier::CertifiedEngine::default();
        for how in [
            Verification::Paper(verifier::Engine::Paper),
            Verification::Engine(&certified),
        ] {
            let out = verify_scenarios(
                how,
                &grid,
                &plan,
                &sched,
                &[f],
                &[0, 1, 2],
                SensorModel::VonNeumann,
                3,
            )
            .unwrap();
            assert_eq!(out.len(), 3);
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
