//! Random per-robot lookahead problems for the verifier's differential tests (SEMANTICS §3).

use hola_core::cell::Cell;
use hola_core::model::{Instance, Plan};
use hola_core::zones::Forbidden;
use instances::schedule::Schedule;
use planner::generate::random_instance_with_plan;
use planner::rng::Rng;

/// A small random problem for differential tests of the verifier, from its seed alone
/// (see [`lookahead_case`]).
#[derive(Clone, Debug)]
pub struct LookaheadCase {
    /// The instance (3..=6 x 2..=5 cells, up to a quarter of them obstacles, 2..=5 robots).
    pub instance: Instance,
    /// Its plan from the built-in planner (makespan `T ≥ 2`).
    pub plan: Plan,
    /// Per-robot lookaheads: robot `i` is announced `k_i ∈ 1..=3` steps ahead at every
    /// decision time, `h_i(s) = s + 1 + k_i` for `s < H` (SEMANTICS §3).
    pub schedule: Schedule,
    /// One obstacle opened as the always-forbidden cell (SEMANTICS §1).
    pub forbidden: Forbidden,
    /// `H = T + 2`.
    pub horizon: usize,
}

/// The [`LookaheadCase`] of `seed` (deterministic: every choice comes from `seed`); `None`
/// when the seed gives no plan, a makespan below 2 or a map without obstacles.
pub fn lookahead_case(seed: u64) -> Option<LookaheadCase> {
    let mut rng = Rng::new(seed);
    let w = 3 + rng.index(4) as u32;
    let h = 2 + rng.index(4) as u32;
    let robots = 2 + rng.index(4);
    let obst = rng.index((w * h / 4) as usize + 1);
    let (instance, plan) = random_instance_with_plan(w, h, obst, robots, seed).ok()?;
    let t = plan.makespan();
    if t < 2 {
        return None;
    }
    let horizon = t + 2;
    let schedule = Schedule {
        label: "r".into(),
        horizons: (0..instance.agents.len())
            .map(|_| {
                let k = 1 + rng.index(3);
                (0..horizon).map(|s| s + 1 + k).collect()
            })
            .collect(),
    };
    let blocked: Vec<Cell> = instance.grid.blocked().iter().collect();
    let &cell = rng.choose(&blocked)?;
    let forbidden = Forbidden::single(&instance.grid, cell);
    Some(LookaheadCase {
        instance,
        plan,
        schedule,
        forbidden,
        horizon,
    })
}
