//! Synthesis of maximum-length horizon-limiting announcements (the paper's §3.3 goal, left
//! unimplemented by its public code), as far as the verifier can prove them.
//!
//! The schedule is built forward over the decision times `s = 0, 1, …, min(T, H) - 1`,
//! keeping SEMANTICS §3's requirements (`h_i(s) ≥ s + 2`, non-decreasing in `s`): at each
//! `s` the lower bound of robot `i` is `max(h_i(s-1), s + 2)`.
//! - **Uniform** ([`Mode::Uniform`]): the largest `k ∈ 1..=H-s` such that the row
//!   `h_i(s) = max(lower_i, s + 1 + k)` is `Secure` at `s` for every attacker and every
//!   forbidden zone given (each zone is its own scenario). No monotonicity in `k` is assumed
//!   (the paper gives none): candidates are tried from the largest down.
//! - **Per robot** ([`Mode::PerRobot`]): the uniform row, then each robot's horizon in turn
//!   grown by one while every check stays `Secure` (greedy; the result depends on the
//!   robot order, which is the instance's).
//! - Where no candidate is proven, the row is the lower bound (one step ahead unless
//!   monotonicity forces more) and `s` is marked **unverified**.
//!
//! Work saved exactly: a decision at `(a, s)` depends on the horizons only through the
//! comparisons `u < h_i(s)` for `u ≤ u*` (and `h_i(s) = u + 1` for `u < u*`), so a `Secure`
//! decision with first observation `u*` stays the same for any row whose changed entries
//! stay above `u*`; only the other decisions are recomputed.
//!
//! Greedy per decision time, the result is maximal for the choices made at earlier times,
//! not globally maximal: a long announcement at `s` raises the lower bounds at `s + 1`.

use crate::engine::{Decision, Engine, Error, Problem, Slab, Verifier, Workspace};
use instances::{Forbidden, Grid, Plan, Schedule, SensorModel};
use serde::{Deserialize, Serialize};

/// How horizons are chosen per decision time.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The largest uniform lookahead `k` per decision time.
    Uniform,
    /// The uniform row, then per-robot horizons grown greedily.
    PerRobot,
}

/// The synthesized schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Announcement {
    /// The schedule, over decision times `0..min(T, H)`, then extended by one entry per
    /// remaining time up to `H` (copies of the last row, at least `s + 2`) so that it covers
    /// every time a scenario may ask for.
    pub schedule: Schedule,
    /// Per decision time: whether every attacker and zone was proven `Secure` there.
    pub verified: Vec<bool>,
    /// Per decision time: the uniform lookahead `k` chosen (0 where unverified).
    pub uniform_k: Vec<usize>,
    /// Number of single decisions computed.
    pub decisions_computed: usize,
}

impl Announcement {
    /// Whether every decision time is verified (then the schedule is horizon-limiting for
    /// every attacker and zone, as far as the verifier's guarantee goes, SEMANTICS §6).
    pub fn all_verified(&self) -> bool {
        self.verified.iter().all(|&v| v)
    }
}

struct Checker<'v, 'a> {
    verifiers: &'v [Verifier<'a>],
    attackers: &'v [usize],
    ws: Workspace,
    /// Per (zone, attacker): the last decision at the current `s`, with the row it was
    /// computed for.
    cache: Vec<Option<Decision>>,
    computed: usize,
}

impl Checker<'_, '_> {
    /// Whether `row` is Secure at `s` for every zone and attacker. On success the cache
    /// holds the decisions for `row`; `base` is the row the cache was computed for.
    fn check(&mut self, s: usize, row: &[usize], base: Option<&[usize]>) -> bool {
        let v0 = &self.verifiers[0];
        let mut slab: Option<Slab> = None;
        let na = self.attackers.len();
        // Smallest changed horizon relative to the cached row.
        let min_changed = match base {
            None => 0,
            Some(b) => b
                .iter()
                .zip(row)
                .filter(|(x, y)| x != y)
                .map(|(x, y)| (*x).min(*y))
                .min()
                .unwrap_or(usize::MAX),
        };
        for (zi, v) in self.verifiers.iter().enumerate() {
            for (ai, &a) in self.attackers.iter().enumerate() {
                let k = zi * na + ai;
                if let Some(d) = &self.cache[k] {
                    if d.is_secure() && d.u_star.is_some_and(|u| u < min_changed) {
                        continue;
                    }
                }
                let slab = slab.get_or_insert_with(|| v0.slab_with(s, row));
                let d = v.decide_in(a, slab, &mut self.ws);
                self.computed += 1;
                let ok = d.is_secure();
                self.cache[k] = Some(d);
                if !ok {
                    return false;
                }
            }
        }
        true
    }
}

/// Synthesizes the schedule for `plan` (see the module docs). `zones` are the forbidden
/// scenarios (each checked separately); `attackers` the robots to guard against.
#[allow(clippy::too_many_arguments)]
pub fn synthesize(
    grid: &Grid,
    plan: &Plan,
    zones: &[Forbidden],
    attackers: &[usize],
    sensor: SensorModel,
    horizon: usize,
    mode: Mode,
    engine: Engine,
) -> Result<Announcement, Error> {
    let robots = plan.num_robots();
    // The verifiers need a schedule only for validation and the default slab; the rows are
    // always given explicitly here.
    let dummy = Schedule::full(robots, horizon + 1, horizon);
    let none;
    let zones: &[Forbidden] = if zones.is_empty() {
        none = [Forbidden::none(grid)];
        &none
    } else {
        zones
    };
    let mut verifiers = Vec::with_capacity(zones.len());
    for f in zones {
        let p = Problem {
            grid,
            plan,
            schedule: &dummy,
            forbidden: f,
            sensor,
            horizon,
        };
        verifiers.push(Verifier::new(p, engine)?);
    }
    for &a in attackers {
        if a >= robots {
            return Err(Error::OutOfRange {
                attacker: a,
                s: 0,
                what: "no such robot",
            });
        }
    }
    let times = verifiers[0].decision_times();
    let mut checker = Checker {
        verifiers: &verifiers,
        attackers,
        ws: verifiers[0].workspace(),
        cache: vec![None; zones.len() * attackers.len()],
        computed: 0,
    };
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut verified = Vec::new();
    let mut uniform_k = Vec::new();
    let mut prev: Vec<usize> = vec![0; robots];
    for s in times.clone() {
        let lower: Vec<usize> = prev.iter().map(|&h| h.max(s + 2)).collect();
        let k_max = horizon.saturating_sub(s).max(1);
        let mut chosen: Option<(usize, Vec<usize>)> = None;
        checker.cache.iter_mut().for_each(|c| *c = None);
        let mut base: Option<Vec<usize>> = None;
        for k in (1..=k_max).rev() {
            let row: Vec<usize> = lower.iter().map(|&l| l.max(s + 1 + k)).collect();
            if base.as_deref() == Some(row.as_slice()) {
                continue;
            }
            let ok = checker.check(s, &row, base.as_deref());
            base = Some(row.clone());
            if ok {
                chosen = Some((k, row));
                break;
            }
        }
        let (row, ok, k) = match chosen {
            Some((k, row)) => (row, true, k),
            None => (lower.clone(), false, 0),
        };
        let mut row = row;
        if ok && mode == Mode::PerRobot {
            let cap = horizon + 1;
            for i in 0..robots {
                while row[i] < cap {
                    let mut cand = row.clone();
                    cand[i] += 1;
                    let saved = checker.cache.clone();
                    if checker.check(s, &cand, Some(&row)) {
                        row = cand;
                    } else {
                        checker.cache = saved;
                        break;
                    }
                }
            }
        }
        verified.push(ok);
        uniform_k.push(k);
        prev = row.clone();
        rows.push(row);
    }
    // Extend to cover decision times up to H (scenarios ask for H entries).
    let mut horizons: Vec<Vec<usize>> = (0..robots)
        .map(|i| rows.iter().map(|r| r[i]).collect())
        .collect();
    for (i, h) in horizons.iter_mut().enumerate() {
        let mut last = rows.last().map(|r| r[i]).unwrap_or(0);
        for s in h.len()..horizon.max(1) {
            last = last.max(s + 2);
            h.push(last);
        }
    }
    let label = match mode {
        Mode::Uniform => "synthesized-uniform",
        Mode::PerRobot => "synthesized-per-robot",
    };
    Ok(Announcement {
        schedule: Schedule {
            label: label.into(),
            horizons,
        },
        verified,
        uniform_k,
        decisions_computed: checker.computed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::secure_per_attacker;
    use instances::generate::random_instance_with_plan;

    fn check_result(grid: &Grid, plan: &Plan, zones: &[Forbidden], ann: &Announcement) {
        assert!(ann.schedule.check().is_empty(), "{:?}", ann.schedule.check());
        let robots = plan.num_robots();
        let h = plan.makespan();
        for f in zones {
            let p = Problem { grid, plan, schedule: &ann.schedule, forbidden: f, sensor: SensorModel::VonNeumann, horizon: h };
            let v = Verifier::new(p, Engine::Paper).unwrap();
            for s in v.decision_times() {
                if ann.verified[s] {
                    for a in 0..robots {
                        assert!(v.decide(a, s).unwrap().is_secure(), "a {a} s {s}");
                    }
                }
            }
        }
    }

    #[test]
    fn synthesized_schedules_are_monotone_and_verified_where_marked() {
        for seed in 0..6u64 {
            let (inst, plan) = random_instance_with_plan(7, 6, 6, 4, seed).unwrap();
            let grid = &inst.grid;
            let t = plan.makespan();
            if t < 2 {
                continue;
            }
            let obst: Vec<_> = grid.blocked().iter().take(2).collect();
            let zones: Vec<Forbidden> = obst.iter().map(|&c| Forbidden::single(grid, c)).collect();
            let all: Vec<usize> = (0..plan.num_robots()).collect();
            for mode in [Mode::Uniform, Mode::PerRobot] {
                let ann = synthesize(grid, &plan, &zones, &all, SensorModel::VonNeumann, t, mode, Engine::Paper).unwrap();
                check_result(grid, &plan, &zones, &ann);
                if mode == Mode::PerRobot {
                    let uni = synthesize(grid, &plan, &zones, &all, SensorModel::VonNeumann, t, Mode::Uniform, Engine::Paper).unwrap();
                    // Per-robot growth starts from the uniform row at s = 0.
                    for i in 0..plan.num_robots() {
                        assert!(ann.schedule.horizons[i][0] >= uni.schedule.horizons[i][0]);
                    }
                }
                if ann.all_verified() {
                    for f in &zones {
                        let p = Problem { grid, plan: &plan, schedule: &ann.schedule, forbidden: f, sensor: SensorModel::VonNeumann, horizon: t };
                        let v = Verifier::new(p, Engine::Paper).unwrap();
                        let d = v.decide_all(&all).unwrap();
                        assert!(secure_per_attacker(plan.num_robots(), &d).iter().all(|&x| x));
                    }
                }
            }
        }
    }
}
