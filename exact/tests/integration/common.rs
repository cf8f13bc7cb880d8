//! Tiny generated problems for the property tests (deterministic from proptest values),
//! and the other problems and settings that several modules share.

use exact::Problem;
use instances::Cell;
use instances::Detection;
use instances::Forbidden;
use instances::ForbiddenZone;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A proptest runner with a fixed seed (ChaCha) and no failure files: `cases` cases, the
/// same ones in every run.
pub fn deterministic_runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

/// The brute-force oracle's limits for the comparisons (more continuations and walk nodes
/// than its defaults, for 4x4 maps with 5 robots).
pub fn brute_limits() -> exact::brute::Limits {
    exact::brute::Limits {
        continuations: 20_000,
        walk_nodes: 500_000,
        ..exact::brute::Limits::default()
    }
}

/// A generated 8x8 map with 6 obstacles and 3 robots (seed 1), its first obstacle
/// forbidden, `(1,1)`, `H = T`, co-observation: 64 cells, above the brute-force bound.
pub fn beyond_brute() -> Problem {
    let (inst, plan) = planner::generate::random_instance_with_plan(8, 8, 6, 3, 1).unwrap();
    let cell = inst.grid.blocked().iter().next().unwrap();
    let h = plan.makespan().max(1);
    Problem::one_forbidden_cell(&inst.grid, &plan, cell, 1, h, Detection::CoObservation).unwrap()
}

/// The raw choices a tiny problem is built from.
#[derive(Clone, Debug)]
pub struct Choices {
    pub w: u32,
    pub h: u32,
    pub obstacles: u16,
    pub robots: usize,
    pub starts: Vec<u8>,
    pub moves: Vec<u8>,
    pub makespan: usize,
    pub extra_horizon: usize,
    pub forbidden: u8,
    pub window: u8,
    pub sensor: u8,
    pub localization_only: bool,
    pub schedule: u8,
    pub k: usize,
    pub bumps: Vec<u8>,
}

pub fn choices(
    max_w: u32,
    max_h: u32,
    max_robots: usize,
    max_t: usize,
) -> impl Strategy<Value = Choices> {
    (
        (2..=max_w, 2..=max_h, any::<u16>(), 2..=max_robots),
        (
            proptest::collection::vec(any::<u8>(), 8),
            proptest::collection::vec(any::<u8>(), 64),
            1..=max_t,
            0..=1usize,
        ),
        (any::<u8>(), any::<u8>(), 0..4u8, any::<bool>()),
        (
            0..3u8,
            1..=3usize,
            proptest::collection::vec(any::<u8>(), 32),
        ),
    )
        .prop_map(
            |(
                (w, h, obstacles, robots),
                (starts, moves, makespan, extra_horizon),
                (forbidden, window, sensor, localization_only),
                (schedule, k, bumps),
            )| Choices {
                w,
                h,
                obstacles,
                robots,
                starts,
                moves,
                makespan,
                extra_horizon,
                forbidden,
                window,
                sensor,
                localization_only,
                schedule,
                k,
                bumps,
            },
        )
}

/// Builds the problem, or `None` when the choices do not give one (too few free cells).
pub fn build(c: &Choices) -> Option<Problem> {
    let mut grid = Grid::new(c.w, c.h);
    let n = grid.num_cells();
    // At most two obstacles: the low bits pick them.
    for k in 0..2 {
        let bits = (c.obstacles >> (8 * k)) as usize;
        if bits & 1 == 1 {
            grid.set_blocked(Cell(((bits >> 1) % n) as u32), true);
        }
    }
    // The forbidden cell: any cell (an obstacle is opened to the attacker only).
    let fcell = Cell((c.forbidden as usize % n) as u32);
    let (from, until) = match c.window % 4 {
        0 | 1 => (None, None),
        2 => (Some(2), None),
        _ => (Some(1), Some(2)),
    };
    let (fx, fy) = grid.xy(fcell);
    let forbidden = Forbidden::new(
        &grid,
        &[ForbiddenZone {
            x: fx as i64,
            y: fy as i64,
            from,
            until,
        }],
    )
    .ok()?;
    // Planned motion never uses the forbidden cell at all.
    let usable: Vec<Cell> = grid.free().iter().filter(|&x| x != fcell).collect();
    if usable.len() < c.robots + 1 {
        return None;
    }
    let mut pos: Vec<Cell> = Vec::new();
    for i in 0..c.robots {
        let free: Vec<Cell> = usable
            .iter()
            .copied()
            .filter(|x| !pos.contains(x))
            .collect();
        pos.push(free[c.starts[i] as usize % free.len()]);
    }
    let mut paths: Vec<Vec<Cell>> = pos.iter().map(|&p| vec![p]).collect();
    let mut m = 0;
    for _t in 1..=c.makespan {
        let prev: Vec<Cell> = paths.iter().map(|p| *p.last().unwrap()).collect();
        let mut cur: Vec<Cell> = Vec::new();
        for i in 0..c.robots {
            let opts: Vec<Cell> = grid
                .moves(prev[i])
                .filter(|&d| d != fcell)
                .filter(|&d| !cur.contains(&d))
                .filter(|&d| d == prev[i] || !prev[i + 1..].contains(&d))
                .filter(|&d| !(0..i).any(|j| cur[j] == prev[i] && prev[j] == d))
                .collect();
            let d = opts[c.moves[m % c.moves.len()] as usize % opts.len()];
            m += 1;
            cur.push(d);
        }
        for (p, d) in paths.iter_mut().zip(cur) {
            p.push(d);
        }
    }
    let plan = Plan { paths };
    let horizon = plan.makespan().max(1) + c.extra_horizon;
    let sched = match c.schedule {
        0 => Schedule::pk(1, c.k, c.robots, horizon),
        1 => Schedule::pk(c.k, c.k, c.robots, horizon),
        _ => {
            let mut rows = Vec::new();
            for i in 0..c.robots {
                let mut row = Vec::new();
                let mut last = 0;
                for s in 0..horizon {
                    let b = c.bumps[(i * 7 + s) % c.bumps.len()] as usize % 3;
                    let v = (s + 2 + b).max(last);
                    row.push(v);
                    last = v;
                }
                rows.push(row);
            }
            Schedule {
                label: "random".into(),
                horizons: rows,
            }
        }
    };
    let sensor = match c.sensor {
        0 => SensorModel::VonNeumann,
        1 => SensorModel::Moore,
        2 => SensorModel::Manhattan(0),
        _ => SensorModel::Manhattan(2),
    };
    let detection = if c.localization_only {
        Detection::LocalizationOnly
    } else {
        Detection::CoObservation
    };
    Some(
        Problem::new(grid, plan, sensor, forbidden, sched, horizon, detection)
            .expect("generated problem is valid"),
    )
}

/// Deterministic choices from a seed (splitmix64), for tests that scan a fixed family.
pub fn choices_from_seed(seed: u64, w: u32, h: u32, robots: usize, t: usize) -> Choices {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let b =
        |k: usize, f: &mut dyn FnMut() -> u64| -> Vec<u8> { (0..k).map(|_| f() as u8).collect() };
    let starts = b(8, &mut next);
    let moves = b(64, &mut next);
    let bumps = b(32, &mut next);
    let r = next();
    Choices {
        w,
        h,
        obstacles: (r & 0xffff) as u16,
        robots,
        starts,
        moves,
        makespan: t,
        extra_horizon: 0,
        forbidden: (r >> 16) as u8,
        window: 0,
        sensor: ((r >> 24) % 2) as u8,
        localization_only: false,
        schedule: 0,
        k: 1 + ((r >> 32) % 2) as usize,
        bumps,
    }
}
