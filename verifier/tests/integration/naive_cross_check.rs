//! Cross-check of the fast engine against a naive, literal implementation of Alg. 1 with the
//! same readings (crate docs R1–R13) but none of the engine's shortcuts: one reachable set
//! per robot (no union of the others' sets), cell-by-cell `MoveRobot` with the printed
//! conflict `raise` and a restart **from `s`** (not from the step before the dead end),
//! hash sets, no bitsets, no slabs. Equal answers on generated scenarios show that the
//! shortcuts documented as exact (union of the others' sets, resuming restarts, shared
//! per-`s` data) are exact.

use families::lookahead::lookahead_case;
use families::strategies::scenario_parts;
use instances::Cell;
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use proptest::prelude::*;
use std::collections::{BTreeSet, HashSet};
use verifier::{PaperVariant, PaperVerdict, Problem, Verifier};

type Set = BTreeSet<Cell>;

struct Naive<'a> {
    g: &'a Grid,
    x: &'a Plan,
    f: &'a Forbidden,
    sensor: SensorModel,
    h: usize,
    hs: Vec<usize>,
}

impl Naive<'_> {
    fn det(&self, r: usize, u: usize) -> bool {
        u < self.hs[r]
    }

    /// MoveRobot(v, u): `None` is the printed `raise CONFLICT`.
    fn move_robot(&self, v: Cell, u: usize, c: &HashSet<(Cell, usize)>) -> Option<Set> {
        let n = self.x.num_robots();
        let mut ret = Set::new();
        for w in self.g.moves(v) {
            if self.f.contains(w, u + 1) || c.contains(&(w, u + 1)) {
                continue;
            }
            let occupied = (0..n).any(|r| self.det(r, u + 1) && self.x.at(r, u + 1) == w);
            let swap = (0..n).any(|r| {
                self.det(r, u + 1) && self.x.at(r, u + 1) == v && self.x.at(r, u) == w && w != v
            });
            if !occupied && !swap {
                ret.insert(w);
            }
        }
        (!ret.is_empty()).then_some(ret)
    }

    fn observed(&self, cells: &Set) -> Set {
        let mut out = Set::new();
        for c in 0..self.g.num_cells() as u32 {
            if cells
                .iter()
                .any(|&v| self.sensor.observes(self.g, v, Cell(c)))
            {
                out.insert(Cell(c));
            }
        }
        out
    }

    /// (verdict, u*, Q).
    fn decide(&self, a: usize, s: usize) -> (PaperVerdict, Option<usize>, Vec<Cell>) {
        let n = self.x.num_robots();
        let mut conflicts: HashSet<(Cell, usize)> = HashSet::new();
        'restart: loop {
            let mut sets: Vec<Set> = (0..n).map(|i| Set::from([self.x.at(i, s)])).collect();
            let mut masks: Vec<Set> = vec![Set::new()];
            for u in s..self.h {
                let mut next: Vec<Set> = Vec::with_capacity(n);
                for (i, set) in sets.iter().enumerate() {
                    if self.det(i, u + 1) {
                        next.push(Set::from([self.x.at(i, u + 1)]));
                        continue;
                    }
                    let mut acc = Set::new();
                    for &v in set {
                        match self.move_robot(v, u, &conflicts) {
                            Some(r) => acc.extend(r),
                            None => {
                                if !conflicts.insert((v, u)) {
                                    // A dead end on an announced cell cannot be removed.
                                    return (PaperVerdict::Unknown, None, Vec::new());
                                }
                                continue 'restart;
                            }
                        }
                    }
                    next.push(acc);
                }
                let nd_next = |i: usize| !self.det(i, u + 1);
                if nd_next(a) {
                    let prev: Set = (0..n)
                        .filter(|&i| i != a && nd_next(i))
                        .flat_map(|i| sets[i].iter().copied())
                        .collect();
                    next[a].retain(|c| !prev.contains(c));
                }
                let xa = next[a].clone();
                for (i, set) in next.iter_mut().enumerate() {
                    if i != a && nd_next(i) {
                        set.retain(|c| !xa.contains(c));
                    }
                }
                let others: Set = (0..n)
                    .filter(|&i| i != a)
                    .flat_map(|i| next[i].iter().copied())
                    .collect();
                next[a].retain(|c| !others.contains(c));
                sets = next;
                let obs = self.observed(&others);
                let q: Vec<Cell> = sets[a]
                    .iter()
                    .copied()
                    .filter(|c| obs.contains(c))
                    .collect();
                masks.push(obs);
                if !q.is_empty() {
                    let u_star = u + 1;
                    let b = self.forbidden_reach(a, s, u_star, &masks);
                    let secure = q.iter().any(|c| !b.contains(c));
                    let v = if secure {
                        PaperVerdict::Secure
                    } else {
                        PaperVerdict::Unknown
                    };
                    return (v, Some(u_star), q);
                }
            }
            return (PaperVerdict::Unknown, None, Vec::new());
        }
    }

    fn forbidden_reach(&self, a: usize, s: usize, u_star: usize, masks: &[Set]) -> Set {
        let on_ga = |c: Cell| self.g.is_free(c) || self.f.ever().contains(c);
        let step = |from: &Set, u: usize| -> Set {
            let mut out = Set::new();
            for &c in from {
                for d in self.g.neighbours4(c).chain(std::iter::once(c)) {
                    if on_ga(d) && (u == u_star || !masks[u - s].contains(&d)) {
                        out.insert(d);
                    }
                }
            }
            out
        };
        let mut reach = Set::from([self.x.at(a, s)]);
        let mut after = Set::new();
        for u in s + 1..=u_star {
            reach = step(&reach, u);
            after = step(&after, u);
            after.extend(reach.iter().copied().filter(|&c| self.f.contains(c, u)));
        }
        after
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]
    #[test]
    fn engine_matches_a_literal_implementation(
        (inst, plan, sched, forbidden) in scenario_parts(),
        moore in any::<bool>(),
        extra in 0usize..3,
    ) {
        let g = &inst.grid;
        let sensor = if moore { SensorModel::Moore } else { SensorModel::VonNeumann };
        let h = plan.makespan().max(1) + extra;
        // The generated table covers s = 0..=T; extend it for the longer horizon.
        let mut sched: Schedule = sched;
        for row in sched.horizons.iter_mut() {
            while row.len() < h + 1 {
                let s = row.len();
                let last = *row.last().unwrap();
                row.push(last.max(s + 2));
            }
        }
        let p = Problem { grid: g, plan: &plan, schedule: &sched, forbidden: &forbidden, sensor, horizon: h, detection: instances::Detection::CoObservation };
        let v = Verifier::new(p, PaperVariant::Paper).unwrap();
        for s in v.decision_times() {
            let naive = Naive {
                g,
                x: &plan,
                f: &forbidden,
                sensor,
                h,
                hs: (0..plan.num_robots()).map(|i| sched.horizon(i, s).min(h + 1)).collect(),
            };
            for a in 0..plan.num_robots() {
                let d = v.decide(a, s).unwrap();
                let (verdict, u_star, q) = naive.decide(a, s);
                prop_assert_eq!(d.u_star, u_star, "u* at a {} s {}", a, s);
                prop_assert_eq!(&d.q_set, &q, "Q at a {} s {}", a, s);
                prop_assert_eq!(d.verdict, verdict, "verdict at a {} s {}: {:?}", a, s, d);
            }
        }
    }
}

/// Compares every `(a, s)` of one scenario; returns the number of restarts seen.
fn compare_all(g: &Grid, plan: &Plan, sched: &Schedule, f: &Forbidden, h: usize) -> u32 {
    let p = Problem::paper_setting(g, plan, sched, f, h);
    let v = Verifier::new(p, PaperVariant::Paper).unwrap();
    let mut restarts = 0;
    for s in v.decision_times() {
        let naive = Naive {
            g,
            x: plan,
            f,
            sensor: SensorModel::VonNeumann,
            h,
            hs: (0..plan.num_robots())
                .map(|i| sched.horizon(i, s).min(h + 1))
                .collect(),
        };
        for a in 0..plan.num_robots() {
            let d = v.decide(a, s).unwrap();
            restarts += d.restarts;
            let (verdict, u_star, q) = naive.decide(a, s);
            assert_eq!(
                (d.verdict, d.u_star, &d.q_set),
                (verdict, u_star, &q),
                "a {a} s {s}: {d:?}"
            );
        }
    }
    restarts
}

/// Small random instances with per-robot lookaheads (the generator of the crate's
/// `search_distinguishing_cases` helper), over a seed range that includes cases with dead
/// ends, so that the conflict set and its restarts are compared too.
#[test]
fn engine_matches_a_literal_implementation_with_restarts() {
    let mut restarts = 0;
    for seed in (0..120u64).chain(180..200).chain(940..950) {
        let Some(c) = lookahead_case(seed) else {
            continue;
        };
        restarts += compare_all(
            &c.instance.grid,
            &c.plan,
            &c.schedule,
            &c.forbidden,
            c.horizon,
        );
    }
    assert!(restarts > 0, "the cases exercise the conflict restarts");
}
