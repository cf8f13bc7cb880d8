//! Exact maximum announcement on a small plan whose answer is known by construction.

use exact::announce::{per_decision_time, uniform_k, Status};
use exact::{Budget, Problem};
use instances::Detection;
use instances::Forbidden;
use instances::Grid;
use instances::Plan;
use instances::Schedule;
use instances::SensorModel;

/// A 6x2 map, row 1 obstacles; the obstacle (0,1) is forbidden (opened to the attacker).
/// Robot 0 waits on (0,0); robot 1 patrols (1,0) (2,0) (3,0) (2,0) (1,0), so it watches
/// (0,0) only at t = 0 and t = 4 (von Neumann sensing). `H = T = 4`.
///
/// The only way to (0,1) and back unseen is `(0,0) → (0,1) → (0,0)` over steps `s+1`,
/// `s+2` while robot 1 is away at `s + 1`, and it must be back on a step that every
/// continuation agrees on: `s + 2 < L_a = h(s)`, i.e. `h(s) ≥ s + 3`. At `s = 2` the return
/// at `t = 4 = H` also needs robot 0's and robot 1's positions at `t = 4` to be announced
/// (`h(2) = 5`), or a continuation moves robot 0 to (1,0) under robot 1's eyes. At `s = 3`
/// robot 1 is back on (1,0) at `t = 4`. So `h(s) = s + 2` (`(1,1)`) is horizon-limiting,
/// and every column `h(s) ≥ s + 3` has an attack: the largest uniform k is 1 and the
/// per-decision-time maximum is `h = (2, 3, 4, 5)`.
fn problem() -> Problem {
    let obstacles: Vec<(u32, u32)> = (0..6).map(|x| (x, 1)).collect();
    let grid = Grid::with_obstacles(6, 2, &obstacles);
    let c = |x: i64| grid.cell(x, 0).unwrap();
    let plan = Plan {
        paths: vec![vec![c(0); 5], vec![c(1), c(2), c(3), c(2), c(1)]],
    };
    let f = Forbidden::single(&grid, grid.cell(0, 1).unwrap());
    Problem::new(
        grid,
        plan,
        SensorModel::VonNeumann,
        f,
        Schedule::pk(1, 1, 2, 4),
        4,
        Detection::CoObservation,
    )
    .unwrap()
}

#[test]
fn largest_uniform_k_and_per_time_horizons_match_the_construction() {
    let p = problem();
    let budget = Budget::default();
    let (table, best) = uniform_k(&p, p.horizon, &budget).unwrap();
    assert_eq!(table.len(), 4);
    assert_eq!(table[0].1, Status::Secure, "{table:?}");
    for (k, st) in &table[1..] {
        assert!(
            matches!(st, Status::Attack { attacker: 0, .. }),
            "k = {k}: {st:?}"
        );
    }
    assert_eq!(best, Some(1));
    let (cols, sched) = per_decision_time(&p, &budget).unwrap();
    assert_eq!(cols.len(), 4);
    for col in &cols {
        for (h, st) in &col.tried {
            let secure = *h == col.s + 2;
            assert_eq!(
                *st == Status::Secure,
                secure,
                "s = {}, h = {h}: {st:?}",
                col.s
            );
        }
    }
    assert_eq!(sched, Some(vec![2, 3, 4, 5]));
}
