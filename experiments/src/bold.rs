//! The one place where the experiments call the bold attacker of the paper's §4.1
//! ([`simulation::bold`], hola's policy, or [`simulation::reference_bold`], the paper's
//! public code's attacker replayed; both written down in `docs/bold-attacker.md`):
//! everything else goes through [`simulate_scenarios`].

use crate::config::BoldChoice;
use crate::error::{Error, Result};
use crate::record::BoldResult;
use instances::Cell;
use instances::Forbidden;
use instances::ProblemView;
use instances::ScheduleSpec;
use simulation::bold::BoldSimulator;
use simulation::reference_bold::{
    Announcements, BoldPolicy, ObstacleOrder, ReferenceSetup, ReferenceSimulator,
};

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
///
/// With `choice` the reference policy, the public code's attacker replays each pair with
/// the announcements of `spec` computed as the public code computes them (its robust rule
/// under that switch) when `spec` is given and not custom, else those of the problem's
/// schedule; `reached_at` is its first step on the forbidden cell, or, for an attempt that
/// ended on a found round trip (declared dangerous without walking it), the step it ended.
pub fn simulate_scenarios(
    problem: &ProblemView<'_>,
    pairs: &[(Cell, usize)],
    choice: BoldChoice,
    spec: Option<&ScheduleSpec>,
) -> Result<Vec<BoldResult>> {
    if choice.policy == BoldPolicy::Reference {
        return reference_scenarios(problem, pairs, choice, spec);
    }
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

/// [`simulate_scenarios`] under the reference policy.
fn reference_scenarios(
    problem: &ProblemView<'_>,
    pairs: &[(Cell, usize)],
    choice: BoldChoice,
    spec: Option<&ScheduleSpec>,
) -> Result<Vec<BoldResult>> {
    let detection = problem.detection;
    let failed = |source| Error::Reference { detection, source };
    let (plan, horizon) = (problem.plan, problem.horizon);
    let ann = spec
        .and_then(|s| Announcements::of_spec(s, plan, horizon, choice.switches))
        .unwrap_or_else(|| Announcements::from_schedule(problem.schedule, horizon));
    let sim = ReferenceSimulator::new(ReferenceSetup {
        grid: problem.grid,
        plan,
        announcements: &ann,
        sensor: problem.sensor,
        detection,
        horizon,
        switches: choice.switches,
        obstacle_order: ObstacleOrder::Cells,
    })
    .map_err(failed)?;
    pairs
        .iter()
        .map(|&(f, a)| {
            let o = sim.run(a, f).map_err(failed)?;
            let reached_at = o
                .dangerous
                .then(|| o.walk.iter().position(|&c| c == f).unwrap_or(o.ended_at));
            Ok(BoldResult {
                reached_at,
                detected_at: o.detected_at,
            })
        })
        .collect()
}
