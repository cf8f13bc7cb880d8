//! The one place where the experiments call the bold attacker of the paper's §4.1
//! ([`simulation::bold`]; its policy is written down in `docs/bold-attacker.md`): everything
//! else goes through [`simulate_scenarios`].

use crate::error::{Error, Result};
use crate::record::BoldResult;
use instances::Cell;
use instances::Forbidden;
use instances::ProblemView;
use simulation::bold::BoldSimulator;

/// Simulates the bold attacker on every scenario `(forbidden cell, attacker)` of `pairs`
/// in `problem` (its plan, schedule, sensor model, horizon `H` and detection mode, which the
/// attacker knows; its forbidden cells are not used: each pair names its own): whether and
/// when it reached the forbidden cell, whether and when the central entity detected it.
/// Deterministic (the policy takes no seed). The per-step tables that do not depend on the
/// scenario are computed once for all of them.
///
/// # Errors
/// [`Error::Bold`] when the simulator refuses the problem, [`Error::BoldScenario`] when it
/// refuses a pair (an attacker that is not a robot of the plan).
pub fn simulate_scenarios(
    problem: &ProblemView<'_>,
    pairs: &[(Cell, usize)],
) -> Result<Vec<BoldResult>> {
    let (grid, detection) = (problem.grid, problem.detection);
    let sim = BoldSimulator::new(problem).map_err(|source| Error::Bold { detection, source })?;
    let mut out = Vec::with_capacity(pairs.len());
    let mut zone: Option<(Cell, Forbidden)> = None;
    for &(f, a) in pairs {
        if zone.as_ref().is_none_or(|(c, _)| *c != f) {
            zone = Some((f, Forbidden::single(grid, f)));
        }
        let forbidden = &zone.as_ref().expect("set above").1;
        let o = sim
            .run(a, forbidden)
            .map_err(|source| Error::BoldScenario {
                detection,
                attacker: a,
                cell: grid.xy(f),
                source,
            })?;
        out.push(BoldResult {
            reached_at: if o.reached { o.reached_at } else { None },
            detected_at: o.detected_at,
        });
    }
    Ok(out)
}
