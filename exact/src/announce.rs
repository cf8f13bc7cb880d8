//! Exact maximum announcement (SEMANTICS §6, "announcement loss").
//!
//! A schedule is horizon-limiting for `x` iff every `(a, s)` with `s < T` (and `s < H`) is
//! secure (§5). The verdict at `(a, s)` depends on the schedule only through the column
//! `h_·(s)`, so per-decision-time horizons can be searched column by column.
//!
//! Security is not monotone in the horizon in general (more announced steps shrink `Y(s)`,
//! which helps the attacker's "for every continuation"), so every value is tried and the
//! results are reported as found, never interpolated.

use crate::cegar::{decide, Budget};
use crate::problem::{ExactError, Problem};
use instances::Schedule;
use instances::Verdict;
use serde::Serialize;

/// Outcome of one schedule or column: all secure, some attack, or undecided.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Every `(a, s)` considered is secure.
    Secure,
    /// Some `(a, s)` has an attack (the first found).
    Attack {
        /// Attacker.
        attacker: usize,
        /// Decision time.
        s: usize,
    },
    /// No attack found but some `(a, s)` is `Unknown`.
    Unknown,
}

impl std::fmt::Display for Status {
    /// `secure`, `unknown`, or `attack (a = A, s = S)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Secure => f.write_str("secure"),
            Status::Unknown => f.write_str("unknown"),
            Status::Attack { attacker, s } => write!(f, "attack (a = {attacker}, s = {s})"),
        }
    }
}

/// The decision times that horizon-limiting quantifies over: `s < min(T, H)`, the
/// workspace's definition ([`instances::ProblemView::decision_times`], SEMANTICS §5).
pub fn decision_times(problem: &Problem) -> std::ops::Range<usize> {
    problem.decision_times()
}

fn status_at(problem: &Problem, s: usize, budget: &Budget) -> Result<Status, ExactError> {
    let mut unknown = false;
    for a in 0..problem.robots() {
        match decide(problem, a, s, budget)?.verdict() {
            Verdict::Attack => return Ok(Status::Attack { attacker: a, s }),
            Verdict::Unknown => unknown = true,
            Verdict::Secure => {}
        }
    }
    Ok(if unknown {
        Status::Unknown
    } else {
        Status::Secure
    })
}

/// Whether the problem's own schedule is horizon-limiting.
pub fn horizon_limiting(problem: &Problem, budget: &Budget) -> Result<Status, ExactError> {
    let mut unknown = false;
    for s in decision_times(problem) {
        match status_at(problem, s, budget)? {
            Status::Secure => {}
            Status::Unknown => unknown = true,
            attack => return Ok(attack),
        }
    }
    Ok(if unknown {
        Status::Unknown
    } else {
        Status::Secure
    })
}

/// `(k, status of (1, k))` for every tried `k`, and the largest secure `k`.
pub type UniformTable = (Vec<(usize, Status)>, Option<usize>);

/// The status of `(1, k)` for `k = 1..=k_max`, and the largest `k` proved horizon-limiting.
pub fn uniform_k(
    problem: &Problem,
    k_max: usize,
    budget: &Budget,
) -> Result<UniformTable, ExactError> {
    let n = problem.robots();
    let mut table = Vec::new();
    let mut best = None;
    for k in 1..=k_max {
        let p = problem.with_schedule(Schedule::pk(1, k, n, problem.horizon))?;
        let st = horizon_limiting(&p, budget)?;
        if st == Status::Secure {
            best = Some(k);
        }
        table.push((k, st));
    }
    Ok((table, best))
}

/// Per decision time `s`, the status of every uniform column `h_i(s) = h`,
/// `h = s + 2 ..= H + 1`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Column {
    /// Decision time.
    pub s: usize,
    /// `(h, status)` for every tried `h`.
    pub tried: Vec<(usize, Status)>,
}

/// Per-decision-time horizons: every column's statuses, and the non-decreasing schedule
/// `h(s)` of secure columns with the largest total lookahead (ties: the lexicographically
/// largest), if one exists (§3 requires `h` non-decreasing).
pub fn per_decision_time(
    problem: &Problem,
    budget: &Budget,
) -> Result<(Vec<Column>, Option<Vec<usize>>), ExactError> {
    let n = problem.robots();
    let h_max = problem.horizon + 1;
    let mut cols = Vec::new();
    for s in decision_times(problem) {
        let mut tried = Vec::new();
        for h in s + 2..=h_max {
            let row: Vec<usize> = (0..problem.horizon).map(|t| h.max(t + 2)).collect();
            let sched = Schedule {
                label: format!("column s={s} h={h}"),
                horizons: vec![row; n],
            };
            let p = problem.with_schedule(sched)?;
            tried.push((h, status_at(&p, s, budget)?));
        }
        cols.push(Column { s, tried });
    }
    // DP: best[s][h] = the best total for columns s.. with h(s) = h.
    let secure: Vec<Vec<usize>> = cols
        .iter()
        .map(|c| {
            c.tried
                .iter()
                .filter(|(_, st)| *st == Status::Secure)
                .map(|&(h, _)| h)
                .collect()
        })
        .collect();
    let m = cols.len();
    if m == 0 {
        return Ok((cols, Some(Vec::new())));
    }
    // value[k][idx]: best sum from column k on when column k takes secure[k][idx].
    type Best = Option<(usize, Vec<usize>)>;
    let mut value: Vec<Vec<Best>> = vec![Vec::new(); m];
    for k in (0..m).rev() {
        value[k] = secure[k]
            .iter()
            .map(|&h| {
                let la = h - cols[k].s - 1;
                if k + 1 == m {
                    return Some((la, vec![h]));
                }
                let mut best: Option<(usize, Vec<usize>)> = None;
                for (idx, &h2) in secure[k + 1].iter().enumerate() {
                    if h2 < h {
                        continue;
                    }
                    if let Some((v, seq)) = &value[k + 1][idx] {
                        let better = match &best {
                            None => true,
                            Some((bv, bseq)) => v > bv || (v == bv && seq > bseq),
                        };
                        if better {
                            best = Some((*v, seq.clone()));
                        }
                    }
                }
                best.map(|(v, seq)| {
                    let mut full = vec![h];
                    full.extend(seq);
                    (v + la, full)
                })
            })
            .collect();
    }
    let best = value[0]
        .iter()
        .flatten()
        .max_by(|x, y| x.0.cmp(&y.0).then(x.1.cmp(&y.1)))
        .map(|(_, seq)| seq.clone());
    Ok((cols, best))
}
