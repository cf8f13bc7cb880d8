//! The one place where the experiments call the bold attacker of the paper's §4.1
//! ([`simulation::bold`]; its policy is written down in `docs/bold-attacker.md`): everything
//! else goes through [`simulate_scenarios`].

use crate::record::BoldResult;
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::ProblemView;
use instances::Schedule;
use instances::SensorModel;
use simulation::bold::BoldSimulator;

/// Simulates the bold attacker on every scenario `(forbidden cell, attacker)` of `pairs`
/// under one plan, schedule, sensor model, horizon `H` and detection mode (which the
/// attacker knows): whether and when it reached the forbidden cell, whether and when the
/// central entity detected it. Deterministic (the policy takes no seed). The per-step
/// tables that do not depend on the scenario are computed once for all of them.
#[allow(clippy::too_many_arguments)]
pub fn simulate_scenarios(
    grid: &Grid,
    plan: &Plan,
    schedule: &Schedule,
    sensor: SensorModel,
    horizon: usize,
    detection: Detection,
    pairs: &[(Cell, usize)],
) -> Result<Vec<BoldResult>, String> {
    // The simulator's tables do not use the view's forbidden cells (`run` takes them).
    let none = Forbidden::none(grid);
    let view = ProblemView {
        grid,
        plan,
        schedule,
        forbidden: &none,
        sensor,
        horizon,
        detection,
    };
    let sim = BoldSimulator::new(&view).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(pairs.len());
    let mut zone: Option<(Cell, Forbidden)> = None;
    for &(f, a) in pairs {
        if zone.as_ref().is_none_or(|(c, _)| *c != f) {
            zone = Some((f, Forbidden::single(grid, f)));
        }
        let forbidden = &zone.as_ref().expect("set above").1;
        let o = sim.run(a, forbidden).map_err(|e| {
            let (x, y) = grid.xy(f);
            format!("attacker #{a}, forbidden cell ({x},{y}): {e}")
        })?;
        out.push(BoldResult {
            reached_at: if o.reached { o.reached_at } else { None },
            detected_at: o.detected_at,
        });
    }
    Ok(out)
}
