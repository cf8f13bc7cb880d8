//! The planners' admissible heuristic: per robot, the free-cell distances to its goal
//! (SEMANTICS §1: moves on `G`, obstacles excluded), shared by the prioritized planner and
//! LaCAM.

use hola_core::model::{Agent, Instance};

/// Per robot `i`, the free-cell distances to its goal (`dist[i][c]`, `u32::MAX` where
/// unreachable), or the first robot whose goal is unreachable from its start.
pub(crate) fn goal_distances(instance: &Instance) -> Result<Vec<Vec<u32>>, &Agent> {
    let mut dist = Vec::with_capacity(instance.agents.len());
    for a in &instance.agents {
        let d = instance.grid.distances_from(a.goal);
        if d[a.start.index()] == u32::MAX {
            return Err(a);
        }
        dist.push(d);
    }
    Ok(dist)
}
