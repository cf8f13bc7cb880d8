//! The trusted continuation query of an `Attack` claim, reduced by a rule that the checker
//! derives from the statement and the walk alone (SEMANTICS §3–§5; issue 19, item 4).
//!
//! # The claim
//!
//! A certificate `Attack` at `(a, s)` with the walk `p = p_s..p_e` claims §5 (2)–(3): *no*
//! `y ∈ Y(s)` detects `p` at some `t ∈ (s, e]` (§4) or, when `e < H`, has `y_e^a ≠ p_e`.
//! Call a `y` that does either a *refutation*. The checker builds a CNF `Φ` such that
//!
//! > **(Soundness)** every refutation `y ∈ Y(s)` gives a model `α(y)` of `Φ`.
//!
//! So a DRAT proof that `Φ` is unsatisfiable proves that no refutation exists. `Φ` is a
//! *relaxation* of the full query: it keeps only constraints that every `y ∈ Y(s)` meets,
//! and only as many as needed. Dropping a constraint of `Y(s)` can only add models, so it
//! never turns a satisfiable query into an unsatisfiable one; what must never be dropped is
//! a way of refuting `p` (a detection event), and the rule below drops only events that no
//! `y ∈ Y(s)` can produce. Nothing here comes from the certificate except the walk; the
//! engine's reduction (`exact::reduce`) is not trusted and shares no code with this.
//!
//! # The rule
//!
//! With `L_i = min(h_i(s), H + 1)` (every `y ∈ Y(s)` has `y_u^i = x_u^i` for `u < L_i`, §3),
//! `E = min(H, max(e, max_i (L_i - 1)))`, and `C(t) = {x_t^k : t < L_k}` (the cells that
//! announced prefixes occupy at `t`):
//!
//! 1. **Domains.** `D_i(t) = {x_t^i}` for `t < L_i` (a *constant*), and for `L_i ≤ t ≤ E`
//!    the free cells, not in `F(t)` and not held at `t` by another robot's prefix (a cell of
//!    `C(t)` other than `i`'s own), that are `d` or a 4-neighbour of `d` for some
//!    `d ∈ D_i(t - 1)`.
//!    **Lemma 1.** `y_t^i ∈ D_i(t)` for every `y ∈ Y(s)`, `i`, `t ≤ E`. *Proof*, by
//!    induction on `t`: for `t < L_i` by the prefix; for `t ≥ L_i`, `y` is a walk on `G`
//!    (§2), so `y_t^i` is a free cell equal or next to `y_{t-1}^i ∈ D_i(t - 1)`; planned
//!    motion avoids `F(t)` (§1); and a cell of `C(t)` held by robot `k ≠ i` holds `k` in every
//!    `y`, so `i` is not there (no vertex conflict, §2).
//! 2. **Robots.** `Q` (the *detectors*) holds every `j ≠ a` such that for some
//!    `t ∈ (s, e]`: `p_t ∈ D_j(t)` (collision), or `p_{t-1} ∈ D_j(t)` and `p_t ∈ D_j(t-1)`
//!    (swap), or — co-observation only, and only if `D_a(t) ≠ {p_t}` — some `d ∈ D_j(t)`
//!    observes `p_t` or a cell of `D_a(t)` (mismatch); and it holds `a` if `a`'s own
//!    positions can matter: `e < H` (the end condition), or co-observation with
//!    `D_a(t) ≠ {p_t}` for some `t ∈ (s, e]` (a mismatch). **Lemma 2.** A robot `j ∉ Q`,
//!    `j ≠ a`, takes part in no detection event of `p` under any `y ∈ Y(s)`: each event of
//!    §4 puts `y_t^j` or `y_{t-1}^j` on a cell that Lemma 1 rules out, and a mismatch at `t`
//!    needs `y_t^a ≠ p_t`, impossible when `D_a(t) = {p_t}`. If `a ∉ Q`, no event looks at
//!    `y^a` at all (collisions and swaps look at `p` and the other robots only).
//!    The encoded robots `S` are the robots connected to `Q` by *meeting*: `k` and `j` meet
//!    if `D_k(t) ∩ D_j(t) ≠ ∅` for some `t ≤ E`, or `D_k(t) ∩ D_j(t+1)` and
//!    `D_j(t) ∩ D_k(t+1)` both hold a pair of cells `c → d`, `d → c` along one edge. Only
//!    `Q ⊆ S` matters for soundness; the closure makes the relaxation as strong as the full
//!    query in the usual case (below), which is what lets the engine's proofs exist.
//! 3. **Formula.** For `i ∈ S` and `L_i ≤ t ≤ E` one variable `v(i, t, c)` per
//!    `c ∈ D_i(t)`; the atom "`i` on `c` at `t`" is that variable, or the constant
//!    *true*/*false* when `t < L_i` (`c = x_t^i` or not) or `c ∉ D_i(t)` (false). The
//!    clauses, each simplified by its constants (a true literal drops the clause, a false one
//!    drops the literal): at least one cell per `(i, t)`; at most one (the sequential
//!    counter: auxiliaries `r_k`, clauses `¬v_k ∨ r_k`, `¬r_{k-1} ∨ r_k`, `¬v_k ∨ ¬r_{k-1}`);
//!    a move of `G` from `t - 1` to `t` (`v(i, t, c) → ⋁ atoms of c and its 4-neighbours at
//!    t - 1`); no two robots of `S` on one cell; no swap of two robots of `S` along one edge;
//!    and one clause, the disjunction of the detection events of robots in `S` (collision
//!    atoms; a swap auxiliary implying both of its atoms; per `t` a mismatch auxiliary `m_t`
//!    implying `¬(a on p_t)` and "some robot of `S \ {a}` on a cell that observes `p_t`, or
//!    some `q_{t,c}`", each `q_{t,c}` implying `a on c` and "some robot of `S \ {a}` on a
//!    cell that observes `c`"), plus `¬(a on p_e)` when `e < H`.
//!
//! **Theorem (soundness).** Let `y ∈ Y(s)` be a refutation. Set every position variable to
//! `[y_t^i = c]`, every at-most-one counter `r_k` to "one of `v_1..v_k` is true", every
//! event auxiliary to the truth of the event it implies (each is a conjunction of atoms,
//! or for `m_t`/`q_{t,c}` the mismatch at `t` / `y_t^a = c` with an observer). Constants
//! agree with `y` (prefixes, Lemma 1), so the simplification keeps satisfaction. The
//! exactly-one, move, vertex and swap clauses hold because `y` is a valid plan (§2) whose
//! cells lie in the domains (Lemma 1) — restricting `y` to `S` and to `t ≤ E` keeps every one
//! of them true, which is all a relaxation needs: constraints *between* a robot of `S` and a
//! robot outside `S`, constraints at `t > E`, and forbidden cells after `E` are omitted, and
//! an omitted constraint can only add models. Finally `y` refutes `p`: by Lemma 2 the event
//! involves robots of `Q ⊆ S` only (a collision or swap: `p` and a robot `j ∈ Q`; a
//! mismatch: `a ∈ Q` and an observer `j ∈ Q`; the end condition: `a ∈ Q`), and its
//! auxiliary is true, so the events clause holds. Hence `α(y) ⊨ Φ`; contrapositive:
//! `Φ` unsatisfiable ⇒ no refutation ⇒ §5 (2)–(3). ∎
//!
//! **Exactness (not needed for trust).** Conversely a model of `Φ` gives a refutation when
//! no free cell is forbidden in `(E, H]`: the robots of `S` follow the model, every other
//! robot follows `x` (it meets no robot of `S`, and `x^k` lies in `D_k`), everyone waits
//! after `E` (all prefixes end by `E`). So an attack that the exact engine proves has a
//! proof for `Φ` in that case; otherwise the engine may find `Φ` satisfiable and then
//! writes no proof (saying so).
//!
//! **Size.** Before anything is allocated, [`domain_cells_bound`] bounds the domains
//! (`min(free, 2k² + 2k + 1)` cells `k` steps past a prefix); after the domains, a counting
//! pass gives the formula's exact size ([`QuerySize`]); both are compared with the memory
//! limit before the clauses are built.

use crate::{Cnf, World};
use hola_core::cell::Cell;
use hola_core::model::Detection;
use hola_core::sensor::SensorModel;

/// Where robot `i` can stand at `t` (rule 1 of the module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Domain {
    /// `t < L_i`: the announced position.
    Fixed(Cell),
    /// `t ≥ L_i`: the over-approximated reachable cells, sorted by index, never empty
    /// (Lemma 1: it holds `x_t^i`).
    Free(Vec<Cell>),
}

impl Domain {
    /// The cells of the domain.
    pub fn cells(&self) -> &[Cell] {
        match self {
            Domain::Fixed(c) => std::slice::from_ref(c),
            Domain::Free(v) => v,
        }
    }

    /// Whether `c` is in the domain.
    pub fn contains(&self, c: Cell) -> bool {
        match self {
            Domain::Fixed(d) => *d == c,
            Domain::Free(v) => v.binary_search(&c).is_ok(),
        }
    }
}

/// The size of a query, counted exactly before its clauses are built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QuerySize {
    /// Variables.
    pub vars: u64,
    /// Clauses.
    pub clauses: u64,
    /// Literals over all clauses.
    pub literals: u64,
}

impl QuerySize {
    /// Memory of the clauses in memory and as DIMACS text (a vector per clause, up to 8
    /// bytes of text per literal), in bytes.
    pub fn bytes(&self) -> u64 {
        self.clauses
            .saturating_mul(40)
            .saturating_add(self.literals.saturating_mul(12))
    }
}

/// The trusted reduced continuation query of one walk.
#[derive(Clone, Debug)]
pub struct Query {
    /// The encoded robots `S` (ascending).
    pub robots: Vec<usize>,
    /// The detectors `Q ⊆ S` (ascending).
    pub detectors: Vec<usize>,
    /// The last encoded time `E`.
    pub end: usize,
    /// The formula `Φ`.
    pub cnf: Cnf,
}

/// Building the query would take more memory than allowed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the trusted continuation query ({what}) needs about {estimate} bytes, above the limit of {limit} bytes")]
pub struct TooBig {
    /// What was estimated.
    pub what: &'static str,
    /// The estimate in bytes.
    pub estimate: u64,
    /// The limit in bytes.
    pub limit: u64,
}

/// The last encoded time `E = min(H, max(e, max_i (L_i - 1)))` for a walk ending at `e`;
/// `fixed[i] = L_i ≥ 1`.
pub fn last_time(fixed: &[usize], horizon: usize, e: usize) -> usize {
    let prefixes = fixed
        .iter()
        .map(|&l| l.saturating_sub(1))
        .max()
        .unwrap_or(0);
    e.max(prefixes).min(horizon)
}

/// An upper bound of the total number of domain cells over every robot and `t ≤ end`
/// (rule 1), from the prefixes alone: one cell per constant `(i, t)`, and at most
/// `min(free, 2k² + 2k + 1)` cells (a Manhattan ball of radius `k`) `k = t - L_i + 1` steps
/// past the prefix. Saturates; never allocates.
pub fn domain_cells_bound(fixed: &[usize], end: usize, free: u64) -> u64 {
    let mut total = 0u64;
    for &l in fixed {
        for t in 0..=end as u64 {
            let cells = if t < l as u64 {
                1
            } else {
                let k = t - l as u64 + 1;
                k.saturating_mul(k)
                    .saturating_mul(2)
                    .saturating_add(2 * k + 1)
                    .min(free)
            };
            total = total.saturating_add(cells);
        }
    }
    total
}

/// Bytes per domain cell: the cell in its domain, the `(cell, robot)` index entry, the
/// variable base, with slack.
const DOMAIN_CELL_BYTES: u64 = 32;

/// The domains `D_i(t)`, `t = 0..=end` (rule 1).
pub fn domains(world: &World, end: usize) -> Vec<Vec<Domain>> {
    let g = &world.grid;
    let n = world.robots();
    // constants[t]: (cell, robot) of every prefix position at t, sorted.
    let constants: Vec<Vec<(Cell, usize)>> = (0..=end)
        .map(|t| {
            let mut v: Vec<(Cell, usize)> = (0..n)
                .filter(|&k| t < world.fixed[k])
                .map(|k| (world.plan.at(k, t), k))
                .collect();
            v.sort_unstable();
            v
        })
        .collect();
    let held_by_other = |t: usize, c: Cell, i: usize| -> bool {
        let v = &constants[t];
        let from = v.partition_point(|&(d, _)| d < c);
        v[from..]
            .iter()
            .take_while(|&&(d, _)| d == c)
            .any(|&(_, k)| k != i)
    };
    let mut mark = vec![usize::MAX; g.num_cells()];
    let mut stamp = 0usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut doms: Vec<Domain> = Vec::with_capacity(end + 1);
        for t in 0..=end {
            if t < world.fixed[i] {
                doms.push(Domain::Fixed(world.plan.at(i, t)));
                continue;
            }
            stamp += 1;
            let mut next = Vec::new();
            for &d in doms[t - 1].cells() {
                for c in std::iter::once(d).chain(g.neighbours4(d)) {
                    if mark[c.index()] == stamp {
                        continue;
                    }
                    mark[c.index()] = stamp;
                    if g.is_free(c) && !world.forbidden.contains(c, t) && !held_by_other(t, c, i) {
                        next.push(c);
                    }
                }
            }
            next.sort_unstable();
            doms.push(Domain::Free(next));
        }
        out.push(doms);
    }
    out
}

/// The cells `d` whose robot observes `c` (`c ∈ obs(d)`, SEMANTICS §1), in index order.
fn observers(world: &World, c: Cell) -> Vec<Cell> {
    let g = &world.grid;
    let r = match world.sensor {
        SensorModel::VonNeumann | SensorModel::Moore => 1,
        SensorModel::Manhattan(r) | SensorModel::Chebyshev(r) => i64::from(r),
    };
    let (x, y) = g.xy(c);
    let (x, y) = (i64::from(x), i64::from(y));
    let mut out = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            if let Some(d) = g.cell(x + dx, y + dy) {
                if world.sensor.observes(g, d, c) {
                    out.push(d);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Per `t`, every `(cell, robot)` of the domains, sorted: who may stand where.
fn index_of(doms: &[Vec<Domain>], end: usize) -> Vec<Vec<(Cell, usize)>> {
    (0..=end)
        .map(|t| {
            let mut v: Vec<(Cell, usize)> = doms
                .iter()
                .enumerate()
                .flat_map(|(i, d)| d[t].cells().iter().map(move |&c| (c, i)))
                .collect();
            v.sort_unstable();
            v
        })
        .collect()
}

/// The robots whose domain holds `c` at the time of `index` (ascending).
fn robots_on(index: &[(Cell, usize)], c: Cell) -> impl Iterator<Item = usize> + '_ {
    let from = index.partition_point(|&(d, _)| d < c);
    index[from..]
        .iter()
        .take_while(move |&&(d, _)| d == c)
        .map(|&(_, i)| i)
}

/// Union-find over robots, for the meeting closure of rule 2.
fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], i: usize, j: usize) {
    let (ri, rj) = (find(parent, i), find(parent, j));
    if ri != rj {
        parent[ri.max(rj)] = ri.min(rj);
    }
}

/// The detectors `Q` and the encoded robots `S` of rule 2, as flags per robot.
fn robot_sets(
    world: &World,
    walk: &[Cell],
    doms: &[Vec<Domain>],
    index: &[Vec<(Cell, usize)>],
    end: usize,
) -> (Vec<bool>, Vec<bool>) {
    let g = &world.grid;
    let n = world.robots();
    let (a, s) = (world.attacker, world.s);
    let e = s + walk.len() - 1;
    let mut q = vec![false; n];
    // The attacker's own positions enter only the mismatch and end events.
    q[a] = e < world.horizon
        || (world.detection == Detection::CoObservation
            && (s + 1..=e).any(|t| doms[a][t].cells() != [walk[t - s]]));
    for t in s + 1..=e {
        let (prev, cur) = (walk[t - s - 1], walk[t - s]);
        for j in robots_on(&index[t], cur) {
            q[j] = true;
        }
        for j in robots_on(&index[t], prev) {
            if doms[j][t - 1].contains(cur) {
                q[j] = true;
            }
        }
        if world.detection == Detection::CoObservation && doms[a][t].cells() != [cur] {
            let watched = std::iter::once(cur).chain(doms[a][t].cells().iter().copied());
            for c in watched {
                for d in observers(world, c) {
                    for j in robots_on(&index[t], d) {
                        q[j] = true;
                    }
                }
            }
        }
    }
    let mut parent: Vec<usize> = (0..n).collect();
    for t in 0..=end {
        let v = &index[t];
        for w in v.windows(2) {
            if w[0].0 == w[1].0 {
                union(&mut parent, w[0].1, w[1].1);
            }
        }
        if t < end {
            for k in 0..n {
                for &c in doms[k][t].cells() {
                    for d in g.neighbours4(c) {
                        if !doms[k][t + 1].contains(d) {
                            continue;
                        }
                        let meets: Vec<usize> = robots_on(&v[..], d)
                            .filter(|&j| j != k && doms[j][t + 1].contains(c))
                            .collect();
                        for j in meets {
                            union(&mut parent, k, j);
                        }
                    }
                }
            }
        }
    }
    let mut seed_roots = vec![false; n];
    for i in (0..n).filter(|&i| q[i]) {
        let r = find(&mut parent, i);
        seed_roots[r] = true;
    }
    let in_s = (0..n)
        .map(|i| {
            let r = find(&mut parent, i);
            seed_roots[r]
        })
        .collect();
    (q, in_s)
}

/// A literal after constants: always true, always false, or a DIMACS literal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Lit {
    True,
    False,
    Var(i64),
}

impl std::ops::Not for Lit {
    type Output = Lit;
    fn not(self) -> Lit {
        match self {
            Lit::True => Lit::False,
            Lit::False => Lit::True,
            Lit::Var(v) => Lit::Var(-v),
        }
    }
}

/// Where clauses go: counted only, or counted and stored.
struct Emit {
    store: bool,
    num_vars: u64,
    clauses: Vec<Vec<i32>>,
    size: QuerySize,
}

impl Emit {
    fn new_var(&mut self) -> Lit {
        self.num_vars += 1;
        Lit::Var(self.num_vars as i64)
    }

    /// Adds the clause `lits`, simplified: dropped when a literal is true, without its
    /// false literals otherwise.
    fn clause(&mut self, lits: &[Lit]) {
        if lits.contains(&Lit::True) {
            return;
        }
        self.size.clauses += 1;
        let vs = lits.iter().filter_map(|l| match l {
            // continuation_query checks num_vars ≤ i32::MAX before the storing pass.
            Lit::Var(v) => Some(*v as i32),
            _ => None,
        });
        if self.store {
            let c: Vec<i32> = vs.collect();
            self.size.literals += c.len() as u64;
            self.clauses.push(c);
        } else {
            self.size.literals += vs.count() as u64;
        }
    }
}

/// The numbering of position variables: `base[i][t]` is the variable of the first cell of
/// `D_i(t)` for `i ∈ S`, `t ≥ L_i` (0 elsewhere).
struct Atoms<'a> {
    doms: &'a [Vec<Domain>],
    base: Vec<Vec<u64>>,
}

impl Atoms<'_> {
    /// The atom "`i` on `c` at `t`" (`i ∈ S`).
    fn on(&self, i: usize, t: usize, c: Cell) -> Lit {
        match &self.doms[i][t] {
            Domain::Fixed(d) => {
                if *d == c {
                    Lit::True
                } else {
                    Lit::False
                }
            }
            Domain::Free(v) => match v.binary_search(&c) {
                Ok(k) => Lit::Var((self.base[i][t] + k as u64) as i64),
                Err(_) => Lit::False,
            },
        }
    }
}

/// Every clause of rule 3, in a fixed order, into `out`.
fn encode(
    world: &World,
    walk: &[Cell],
    doms: &[Vec<Domain>],
    index: &[Vec<(Cell, usize)>],
    in_s: &[bool],
    end: usize,
    out: &mut Emit,
) {
    let g = &world.grid;
    let n = world.robots();
    let (a, s) = (world.attacker, world.s);
    let e = s + walk.len() - 1;
    let robots: Vec<usize> = (0..n).filter(|&i| in_s[i]).collect();
    // Position variables first: robots of S ascending, then t, then cells.
    let mut base = vec![Vec::new(); n];
    for &i in &robots {
        base[i] = vec![0u64; end + 1];
        for t in world.fixed[i]..=end {
            base[i][t] = out.num_vars + 1;
            out.num_vars += doms[i][t].cells().len() as u64;
        }
    }
    let at = Atoms { doms, base };
    // Exactly one cell per (i, t), and moves of G.
    for &i in &robots {
        for t in world.fixed[i]..=end {
            let vs: Vec<Lit> = doms[i][t].cells().iter().map(|&c| at.on(i, t, c)).collect();
            out.clause(&vs);
            let mut prev_r: Option<Lit> = None;
            for (k, &v) in vs.iter().enumerate() {
                let last = k + 1 == vs.len();
                if let Some(r) = prev_r {
                    out.clause(&[!v, !r]);
                }
                if !last {
                    let r = out.new_var();
                    out.clause(&[!v, r]);
                    if let Some(p) = prev_r {
                        out.clause(&[!p, r]);
                    }
                    prev_r = Some(r);
                }
            }
            for &c in doms[i][t].cells() {
                let mut cl = vec![!at.on(i, t, c)];
                for d in std::iter::once(c).chain(g.neighbours4(c)) {
                    cl.push(at.on(i, t - 1, d));
                }
                out.clause(&cl);
            }
        }
    }
    // No two robots of S on one cell; no swap along one edge.
    for t in 0..=end {
        let v: Vec<(Cell, usize)> = index[t].iter().copied().filter(|&(_, i)| in_s[i]).collect();
        let mut k = 0;
        while k < v.len() {
            let c = v[k].0;
            let mut m = k;
            while m < v.len() && v[m].0 == c {
                m += 1;
            }
            for p in k..m {
                for r in p + 1..m {
                    let (i, j) = (v[p].1, v[r].1);
                    // Two constants never share a cell (x is valid): omitted.
                    if world.fixed[i] <= t || world.fixed[j] <= t {
                        out.clause(&[!at.on(i, t, c), !at.on(j, t, c)]);
                    }
                }
            }
            k = m;
        }
        if t == end {
            continue;
        }
        for &i in &robots {
            for &c in doms[i][t].cells() {
                for d in g.neighbours4(c) {
                    if !doms[i][t + 1].contains(d) {
                        continue;
                    }
                    let partners: Vec<usize> = robots_on(&v, d)
                        .filter(|&j| j > i && doms[j][t + 1].contains(c))
                        .collect();
                    for j in partners {
                        out.clause(&[
                            !at.on(i, t, c),
                            !at.on(i, t + 1, d),
                            !at.on(j, t, d),
                            !at.on(j, t + 1, c),
                        ]);
                    }
                }
            }
        }
    }
    // The detection events of p (§4) and the end condition (§5 (3)).
    let mut events: Vec<Lit> = Vec::new();
    let others: Vec<usize> = robots.iter().copied().filter(|&j| j != a).collect();
    for t in s + 1..=e {
        let (prev, cur) = (walk[t - s - 1], walk[t - s]);
        for &j in &others {
            events.push(at.on(j, t, cur));
            let (x, y) = (at.on(j, t, prev), at.on(j, t - 1, cur));
            if x != Lit::False && y != Lit::False {
                let z = out.new_var();
                out.clause(&[!z, x]);
                out.clause(&[!z, y]);
                events.push(z);
            }
        }
        if world.detection == Detection::CoObservation && doms[a][t].cells() != [cur] {
            let seen_by = |c: Cell| -> Vec<Lit> {
                let mut v = Vec::new();
                for d in observers(world, c) {
                    for j in robots_on(&index[t], d) {
                        if j != a && in_s[j] {
                            v.push(at.on(j, t, d));
                        }
                    }
                }
                v
            };
            let m = out.new_var();
            out.clause(&[!m, !at.on(a, t, cur)]);
            let mut why = vec![!m];
            why.extend(seen_by(cur));
            for &c in doms[a][t].cells() {
                let watchers = seen_by(c);
                if watchers.is_empty() {
                    continue;
                }
                let q = out.new_var();
                out.clause(&[!q, at.on(a, t, c)]);
                let mut cl = vec![!q];
                cl.extend(watchers);
                out.clause(&cl);
                why.push(q);
            }
            out.clause(&why);
            events.push(m);
        }
    }
    if e < world.horizon {
        events.push(!at.on(a, e, walk[e - s]));
    }
    out.clause(&events);
}

/// The trusted reduced continuation query `Φ` of `walk` (`p_s..p_e`) in `world` (module
/// docs), refused with [`TooBig`] when its domains or its clauses would take more than
/// `max_bytes`. Precondition: `walk` passed [`crate::walk_problem`].
pub fn continuation_query(world: &World, walk: &[Cell], max_bytes: u64) -> Result<Query, TooBig> {
    let e = world.s + walk.len() - 1;
    let end = last_time(&world.fixed, world.horizon, e);
    let free = world.grid.free().count() as u64;
    let estimate = domain_cells_bound(&world.fixed, end, free).saturating_mul(DOMAIN_CELL_BYTES);
    if estimate > max_bytes {
        return Err(TooBig {
            what: "domains",
            estimate,
            limit: max_bytes,
        });
    }
    let doms = domains(world, end);
    let index = index_of(&doms, end);
    let (q, in_s) = robot_sets(world, walk, &doms, &index, end);
    let mut count = Emit {
        store: false,
        num_vars: 0,
        clauses: Vec::new(),
        size: QuerySize::default(),
    };
    encode(world, walk, &doms, &index, &in_s, end, &mut count);
    count.size.vars = count.num_vars;
    let estimate = count.size.bytes();
    if estimate > max_bytes || count.num_vars > i32::MAX as u64 {
        return Err(TooBig {
            what: "clauses",
            estimate,
            limit: max_bytes,
        });
    }
    let mut build = Emit {
        store: true,
        num_vars: 0,
        clauses: Vec::with_capacity(count.size.clauses as usize),
        size: QuerySize::default(),
    };
    encode(world, walk, &doms, &index, &in_s, end, &mut build);
    Ok(Query {
        robots: (0..world.robots()).filter(|&i| in_s[i]).collect(),
        detectors: (0..world.robots()).filter(|&i| q[i]).collect(),
        end,
        cnf: Cnf {
            num_vars: build.num_vars as u32,
            clauses: build.clauses,
        },
    })
}
