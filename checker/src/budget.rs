//! What checking a certificate costs, estimated from its statement before anything is
//! resolved or allocated, so that a small file declaring a huge grid or horizon is refused
//! up front instead of exhausting the machine (issue 20).
//!
//! The estimate is an upper bound of the checker's largest allocations (see [`check_bytes`]);
//! it is deliberately pessimistic: a certificate that `hola exact` or `hola verify` writes
//! for the benchmark instances stays far below the default limit.

use crate::{Certificate, CertifiedVerdict};

/// Bytes per search state of the breadth-first search over `(t, p_t, hit)` (a cell, a flag
/// and the parent index).
const STATE_BYTES: u64 = 16;
/// Bytes per robot and time step of a plan or continuation with its look-up tables (the
/// padded path, the occupant and sighting maps, the validator's sets).
const ROBOT_STEP_BYTES: u64 = 128;
/// Bytes per domain cell of the trusted query: its variable, the clauses it takes part in
/// (at most one, moves, conflicts) in memory and as DIMACS text, before the exact count.
const CLAUSE_BYTES: u64 = 64;

/// The estimated peak memory, in bytes, of [`crate::check`] on `cert`: the grid and the
/// `G_a` distance tables of the forbidden zones, the plan and every continuation with their
/// tables over `t = 0..=H`, the search layers (at most `min(2·cells, 2·(2k+1)²)` states at
/// `k` steps after `s`), and for an attached proof the domains of the trusted query
/// ([`crate::query::domain_cells_bound`]). Saturates instead of overflowing; never
/// allocates.
pub fn check_bytes(cert: &Certificate) -> u64 {
    let st = &cert.statement;
    let cells = u64::from(st.width).saturating_mul(u64::from(st.height));
    let times = (st.horizon as u64).saturating_add(1);
    let robots = st.plan.len() as u64;
    let zones = st.forbidden.len() as u64;
    let mut total = cells
        .saturating_mul(8)
        .saturating_add(zones.saturating_mul(cells).saturating_mul(4));
    let continuations = match &cert.verdict {
        CertifiedVerdict::Secure { continuations } => continuations.len() as u64,
        CertifiedVerdict::Attack { .. } => 0,
    };
    total = total.saturating_add(
        robots
            .saturating_mul(times)
            .saturating_mul(ROBOT_STEP_BYTES)
            .saturating_mul(continuations.saturating_add(2)),
    );
    let steps = times.saturating_sub(st.decision_time as u64);
    let mut layers = 0u64;
    let mut k = 0u64;
    while k < steps {
        let side = 2 * k + 1;
        let states = side.saturating_mul(side).saturating_mul(2);
        if states >= cells.saturating_mul(2) {
            // Every later layer is capped by the grid: count them at once.
            layers = layers.saturating_add(cells.saturating_mul(2).saturating_mul(steps - k));
            break;
        }
        layers = layers.saturating_add(states);
        k += 1;
    }
    total = total.saturating_add(layers.saturating_mul(STATE_BYTES));
    if let CertifiedVerdict::Attack {
        proof: Some(_),
        walk,
        ..
    } = &cert.verdict
    {
        // The trusted reduced query (crate::query): its domains, bounded from the announced
        // prefixes; its clauses are counted exactly once the domains exist, and refused
        // then (crate::check_within) if above the limit.
        let free = cells.saturating_sub(st.obstacles.len() as u64).max(1);
        let h = st.horizon;
        let fixed: Vec<usize> = st
            .announced
            .iter()
            .map(|&a| a.min(h.saturating_add(1)))
            .collect();
        let e = st
            .decision_time
            .saturating_add(walk.len().saturating_sub(1));
        let end = crate::query::last_time(&fixed, h, e);
        let domain = crate::query::domain_cells_bound(&fixed, end, free);
        total = total.saturating_add(domain.saturating_mul(CLAUSE_BYTES));
    }
    total
}
