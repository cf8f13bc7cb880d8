//! Proptest strategies for small grids, instances, plans, schedules and forbidden cells,
//! shared by the tests of every crate (feature `proptest-strategies`).
//!
//! Every strategy builds its value from plain numbers (sizes, counts, seeds) through the
//! seeded [`generate`](planner::generate) functions and the [`planner`](planner::prioritized), so
//! failures shrink towards smaller sizes and a failing case is replayable from its numbers.
//! Each strategy documents what it guarantees; tests may rely on exactly that.

use hola_core::grid::Grid;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::zones::Forbidden;
use hola_core::zones::ForbiddenZone;
use instances::schedule::Schedule;
use instances::schedule::ScheduleSpec;
use planner::generate::{random_agents, random_grid};
use planner::prioritized::{plan, PlannerConfig};
use planner::rng::Rng;
use proptest::prelude::*;

/// Largest side of [`small_grid`].
pub const MAX_SMALL_SIDE: u32 = 6;
/// Most robots of [`small_instance`].
pub const MAX_SMALL_ROBOTS: usize = 4;

/// A grid with `2 ≤ W, H ≤ 6` and up to a quarter of its cells blocked, built by
/// [`random_grid`].
///
/// Guarantees: the free cells are 4-connected (SEMANTICS §1) and at least `3/4` of the cells
/// (so at least 3) are free.
pub fn small_grid() -> impl Strategy<Value = Grid> {
    (
        2..=MAX_SMALL_SIDE,
        2..=MAX_SMALL_SIDE,
        0usize..=100,
        any::<u64>(),
    )
        .prop_map(|(w, h, pct, seed)| {
            let n = (w * h) as usize;
            let obstacles = n / 4 * pct / 100;
            random_grid(w, h, obstacles, &mut Rng::new(seed))
                .expect("fewer obstacles than cells always succeed")
        })
}

/// An instance on a [`small_grid`] with 1 to 4 robots (`agent0..`), from [`random_agents`].
///
/// Guarantees: [`Instance::check`] is empty (distinct free starts, distinct free goals,
/// unique names); the grid is connected, so every goal is reachable.
pub fn small_instance() -> impl Strategy<Value = Instance> {
    (small_grid(), 1..=MAX_SMALL_ROBOTS, any::<u64>()).prop_map(|(grid, robots, seed)| {
        let robots = robots.min(grid.free().count());
        let agents = random_agents(&grid, robots, &mut Rng::new(seed))
            .expect("a small grid has at least 3 free cells");
        Instance { grid, agents }
    })
}

/// Plans `instance` (seeded with `seed`, 10 restarts, no time limit); if prioritized
/// planning fails, drops the last robot and retries (a single robot on a connected grid
/// always has a plan).
///
/// # Panics
/// If a single robot cannot be planned (its grid is not connected).
pub fn plan_dropping_robots(mut instance: Instance, seed: u64) -> (Instance, Plan) {
    loop {
        let cfg = PlannerConfig {
            seed,
            max_restarts: 10,
            max_time: None,
        };
        match plan(&instance, &cfg) {
            Ok(p) => return (instance, p),
            Err(e) => {
                assert!(instance.agents.len() > 1, "single robot unplannable: {e}");
                instance.agents.pop();
            }
        }
    }
}

/// A [`small_instance`] with a plan from the [`planner`](planner::prioritized) (seeded from the
/// strategy's value). When the planner fails for all robots, robots are dropped from the end
/// until it succeeds.
///
/// Guarantees: 1 to 4 robots; [`hola_core::validate::validate_plan`] reports nothing (SEMANTICS
/// §2, with robots waiting on their goals after their paths end); every path starts on its
/// robot's start and ends on its goal, without trailing waits.
pub fn instance_with_plan() -> impl Strategy<Value = (Instance, Plan)> {
    (small_instance(), any::<u64>()).prop_map(|(inst, seed)| plan_dropping_robots(inst, seed))
}

/// A `(p,k)` schedule spec with `1 ≤ p ≤ k ≤ max_k` (SEMANTICS §3).
///
/// # Panics
/// If `max_k == 0`.
pub fn pk_spec(max_k: usize) -> impl Strategy<Value = ScheduleSpec> {
    assert!(max_k >= 1, "pk_spec needs max_k >= 1");
    (1..=max_k)
        .prop_flat_map(|k| (1..=k, Just(k)))
        .prop_map(|(p, k)| ScheduleSpec::PK { p, k })
}

/// A random custom schedule table for `robots` robots and decision times `0..num_times`:
/// per robot, `h(0) = 2 + d_0` and `h(s) = max(h(s-1), s + 2) + d_s` with independent
/// `d_s ∈ 0..=2`, labelled `custom`.
///
/// Guarantees: [`Schedule::check`] is empty (`h_i(s) ≥ s + 2`, non-decreasing in `s`,
/// SEMANTICS §3); `horizons.len() == robots`, each row has `num_times` entries.
pub fn custom_schedule(robots: usize, num_times: usize) -> impl Strategy<Value = Schedule> {
    proptest::collection::vec(proptest::collection::vec(0usize..=2, num_times), robots)
        .prop_map(custom_table)
}

/// The custom schedule table (labelled `custom`) of per-robot increments `deltas[i][s]`:
/// `h_i(s) = max(h_i(s-1), s + 2) + deltas[i][s]`, with `h_i(-1) = 0`.
///
/// Guarantees: [`Schedule::check`] is empty whatever the increments (`h_i(s) ≥ s + 2`,
/// non-decreasing in `s`, SEMANTICS §3); one row per item of `deltas`, as long as it.
pub fn custom_table<R: IntoIterator<Item = usize>>(
    deltas: impl IntoIterator<Item = R>,
) -> Schedule {
    let horizons = deltas
        .into_iter()
        .map(|row| {
            let mut h = 0usize;
            row.into_iter()
                .enumerate()
                .map(|(s, d)| {
                    h = h.max(s + 2) + d;
                    h
                })
                .collect()
        })
        .collect();
    Schedule {
        label: "custom".into(),
        horizons,
    }
}

/// A schedule for `robots` robots over decision times `0..num_times`: either a `(p,k)`
/// schedule with `1 ≤ p ≤ k ≤ 5` ([`Schedule::pk`]) or a [`custom_schedule`].
///
/// Guarantees: as [`custom_schedule`] (every row valid under SEMANTICS §3).
pub fn schedule(robots: usize, num_times: usize) -> impl Strategy<Value = Schedule> {
    prop_oneof![
        pk_spec(5).prop_map(move |s| match s {
            ScheduleSpec::PK { p, k } => Schedule::pk(p, k, robots, num_times),
            _ => unreachable!("pk_spec yields PK"),
        }),
        custom_schedule(robots, num_times),
    ]
}

/// One to three forbidden zones on `grid` (SEMANTICS §1): cells anywhere in the grid,
/// obstacles included, each always forbidden or with a window `from ≤ until ≤ from + 6`,
/// `from ≤ 6`.
///
/// Guarantees: [`Forbidden::new`] accepts them. Cells may repeat. They may lie on a plan's
/// path: use [`forbidden_off_plan`] for a scenario that a plan must respect.
pub fn forbidden_zones(grid: &Grid) -> impl Strategy<Value = Vec<ForbiddenZone>> {
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    let zone =
        (0..w, 0..h, proptest::option::of((0usize..=6, 0usize..=6))).prop_map(|(x, y, window)| {
            ForbiddenZone {
                x,
                y,
                from: window.map(|(f, _)| f),
                until: window.map(|(f, l)| f + l),
            }
        });
    proptest::collection::vec(zone, 1..=3)
}

/// Whether no robot of `plan` (waiting on its last cell forever after its path) stands on
/// `zone`'s cell at a time the zone forbids it.
fn zone_respected(grid: &Grid, plan: &Plan, zone: &ForbiddenZone) -> bool {
    let Some(c) = grid.cell(zone.x, zone.y) else {
        return false;
    };
    let from = zone.from.unwrap_or(0);
    let until = zone.until.unwrap_or(usize::MAX);
    let t_end = plan.makespan();
    plan.paths.iter().all(|p| {
        let during = (from..=until.min(t_end)).all(|t| p[t.min(p.len() - 1)] != c);
        let parked = until > t_end && p.last() == Some(&c);
        during && !parked
    })
}

/// Forbidden zones on `instance`'s grid that `plan` respects (SEMANTICS §1: planned motion
/// never enters `F(t)` while it is forbidden; robots wait on their goals forever after their
/// paths). Drawn like [`forbidden_zones`]; a zone whose cell the plan uses at a forbidden
/// time moves to the next cell (in cell order, cyclically) where it is respected, and is
/// dropped when there is none.
///
/// Guarantees: [`Forbidden::new`] accepts the zones, and no robot of `plan` stands on a
/// zone's cell while it is forbidden. The list may be empty only if every cell of the grid
/// is used by the plan during the zone's window.
pub fn forbidden_off_plan(
    instance: &Instance,
    plan: &Plan,
) -> impl Strategy<Value = Vec<ForbiddenZone>> {
    let grid = instance.grid.clone();
    let plan = plan.clone();
    forbidden_zones(&grid).prop_map(move |zones| {
        let n = grid.num_cells() as u32;
        zones
            .into_iter()
            .filter_map(|z| {
                let start = grid.cell(z.x, z.y).expect("inside").0;
                (0..n).find_map(|k| {
                    let (x, y) = grid.xy(hola_core::cell::Cell((start + k) % n));
                    let cand = ForbiddenZone {
                        x: x as i64,
                        y: y as i64,
                        ..z.clone()
                    };
                    zone_respected(&grid, &plan, &cand).then_some(cand)
                })
            })
            .collect()
    })
}

/// Everything a small verification case needs: an [`instance_with_plan`], a [`schedule`]
/// over the decision times `0..=T` (`T` the makespan, so `num_times = T + 1`), and
/// [`forbidden_off_plan`] zones resolved to a [`Forbidden`].
///
/// Guarantees: those of the parts; the schedule has one row per robot.
pub fn scenario_parts() -> impl Strategy<Value = (Instance, Plan, Schedule, Forbidden)> {
    instance_with_plan().prop_flat_map(|(inst, plan)| {
        let robots = inst.agents.len();
        let times = plan.makespan() + 1;
        let zones = forbidden_off_plan(&inst, &plan);
        (Just(inst), Just(plan), schedule(robots, times), zones).prop_map(
            |(inst, plan, sched, zones)| {
                let f = Forbidden::new(&inst.grid, &zones).expect("zones inside the grid");
                (inst, plan, sched, f)
            },
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hola_core::validate::{check_forbidden, validate_plan};

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        #[test]
        fn small_grids_are_small_and_connected(g in small_grid()) {
            prop_assert!((2..=MAX_SMALL_SIDE).contains(&g.width()));
            prop_assert!((2..=MAX_SMALL_SIDE).contains(&g.height()));
            prop_assert!(planner::generate::free_connected(&g));
            prop_assert!(g.free().count() * 4 >= g.num_cells() * 3);
        }

        #[test]
        fn instances_with_plans_keep_their_promises((inst, plan) in instance_with_plan()) {
            prop_assert!((1..=MAX_SMALL_ROBOTS).contains(&inst.agents.len()));
            prop_assert!(inst.check().is_empty());
            prop_assert_eq!(validate_plan(&inst, &plan), vec![]);
            for (a, p) in inst.agents.iter().zip(&plan.paths) {
                prop_assert_eq!(p[0], a.start);
                prop_assert_eq!(*p.last().unwrap(), a.goal);
            }
        }

        #[test]
        fn schedules_are_valid(
            (robots, times, s) in (1usize..4, 0usize..12)
                .prop_flat_map(|(r, t)| (Just(r), Just(t), schedule(r, t)))
        ) {
            prop_assert_eq!(s.horizons.len(), robots);
            prop_assert!(s.horizons.iter().all(|r| r.len() == times));
            prop_assert_eq!(s.check(), Vec::<String>::new());
        }

        #[test]
        fn scenario_parts_respect_forbidden_cells((inst, plan, sched, f) in scenario_parts()) {
            prop_assert_eq!(sched.horizons.len(), inst.agents.len());
            prop_assert_eq!(sched.check(), Vec::<String>::new());
            let horizon = plan.makespan() + 8;
            prop_assert_eq!(check_forbidden(&inst, &plan, &f, horizon), vec![]);
        }

        #[test]
        fn forbidden_zones_resolve(
            (g, zones) in small_grid().prop_flat_map(|g| (Just(g.clone()), forbidden_zones(&g)))
        ) {
            prop_assert!((1..=3).contains(&zones.len()));
            prop_assert!(Forbidden::new(&g, &zones).is_ok());
        }
    }
}

/// A case of one of the named [`families`](crate) (SEMANTICS §1–§5), drawn from a
/// family index and a seed, so that failures shrink towards the first family and small
/// seeds. Seeds that give no case (see [`crate::Skip`]) are filtered out.
///
/// Guarantees: [`crate::Case::valid`] holds (the scenario passes every check).
pub fn family_case() -> impl Strategy<Value = crate::Case> {
    use crate::{generate, Family};
    (0..Family::ALL.len(), 0u64..1_000_000).prop_filter_map("the seed gave no case", |(f, seed)| {
        generate(Family::ALL[f], seed).ok()
    })
}

#[cfg(test)]
mod family_tests {
    use super::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Every drawn case is a checked scenario whose plan never stands on a forbidden
        /// cell while forbidden, and whose schedule satisfies SEMANTICS §3.
        #[test]
        fn family_cases_are_valid_problems(c in family_case()) {
            let sc = c.scenario().expect("valid");
            prop_assert!(sc.schedule.check().is_empty());
            for (i, _) in c.paths.iter().enumerate() {
                for t in 0..=c.horizon {
                    prop_assert!(!sc.forbidden.contains(c.at(i, t), t));
                }
            }
            prop_assert!(c.robots() >= 2);
        }
    }
}
