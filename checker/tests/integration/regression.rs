//! Regression tests, one per fixed bug, each named after it.

use crate::common::{attack, pushed_robot, rate, write_query_and_proof};

/// Issue 19, item 4: an `Attack` certificate at paper scale could not carry a checkable
/// proof, because the only trusted CNF was the unreduced one (gigabytes on 32x32 maps).
/// The trusted query must stay small when robots far from the walk are added: here 40
/// robots parked in a row far from the walk, behind a wall, add no variable.
#[test]
fn far_robots_add_nothing_to_the_trusted_query_issue_19() {
    let Some(rate) = rate() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (mut st, walk) = pushed_robot();
    let base = {
        let w = st.resolve().unwrap();
        let cells: Vec<_> = walk
            .iter()
            .map(|&[x, y]| w.grid.cell(x as i64, y as i64).unwrap())
            .collect();
        checker::query::continuation_query(&w, &cells, u64::MAX).unwrap()
    };
    // A wall at x = 2 keeps the counterexample's 2x3 room as it was.
    st.width = 60;
    st.obstacles = vec![[2, 0], [2, 1], [2, 2]];
    for k in 0..40u32 {
        st.plan.push(vec![[20 + k, 0]]);
        st.announced.push(2);
    }
    let w = st.resolve().unwrap();
    let cells: Vec<_> = walk
        .iter()
        .map(|&[x, y]| w.grid.cell(x as i64, y as i64).unwrap())
        .collect();
    let big = checker::query::continuation_query(&w, &cells, u64::MAX).unwrap();
    assert_eq!(big.robots, vec![0, 1, 2]);
    // Wider map: the domains at t = 2 may grow by cells, not by robots.
    assert!(
        big.cnf.num_vars <= base.cnf.num_vars + 8,
        "{} vs {}",
        big.cnf.num_vars,
        base.cnf.num_vars
    );
    assert!(!write_query_and_proof(&st, &walk, dir.path(), "p"));
    let ok = checker::check(&attack(st, walk, "p"), dir.path(), Some(&rate)).unwrap();
    assert!(ok.complete, "{:?}", ok.notes);
}
