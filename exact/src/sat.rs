//! The SAT plumbing both continuation-query encodings share ([`crate::encode`], the full
//! time-expanded MAPF, and [`crate::reduce`], the reduced one): one incremental varisat
//! solver with its budget, the clause builders of both encodings, and one query under an
//! activation literal (SEMANTICS §5 (2)–(3)).
//!
//! Both encodings call these builders in the order they always added their clauses, so a
//! formula is the same clause for clause (and the solver's run the same) whichever encoding
//! builds it; what differs between the encodings (which literals stand for which robot,
//! time and cell) stays with them.
//!
//! **Budget.** varisat 0.2.2 has no conflict limit; when a time limit or a deadline is set
//! the solver writes its native (incremental) proof into a sink that fails once the
//! per-call deadline has passed, which makes `solve` return with an error: the query gives
//! up ([`Solved::OutOfBudget`]) and the formula is unusable from then on
//! ([`Formula::broken`]). The [`Guard`] keeps the tally of what is added and the build
//! limits ([`crate::size`]).

use crate::size::PAIRWISE_MAX;
use crate::size::{BuildLimits, Guard};
use std::cell::Cell as StdCell;
use std::rc::Rc;
use std::time::{Duration, Instant};
use varisat::{ExtendFormula, Lit, ProofFormat, Solver};

/// The proof sink that fails once the deadline it shares with its [`Formula`] has passed.
struct DeadlineSink {
    deadline: Rc<StdCell<Option<Instant>>>,
}

impl std::io::Write for DeadlineSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.deadline.get() {
            Some(d) if Instant::now() > d => Err(std::io::Error::other("time limit")),
            _ => Ok(buf.len()),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// An incremental formula in one varisat solver, with its budget (module docs).
pub(crate) struct Formula {
    solver: Solver<'static>,
    /// The deadline of the running SAT call, read by the proof sink.
    deadline: Rc<StdCell<Option<Instant>>>,
    /// Time limit of one SAT call.
    time_limit: Option<Duration>,
    /// A limit stopped the formula: it answers `OutOfBudget` from now on.
    pub(crate) broken: bool,
    /// The formula's size and limits.
    pub(crate) guard: Guard,
    /// Calls of the SAT solver so far.
    pub(crate) sat_calls: usize,
}

/// A satisfying assignment: the value of every variable.
pub(crate) struct Model(Vec<bool>);

impl Model {
    /// Whether `l` is true in the model.
    pub(crate) fn holds(&self, l: Lit) -> bool {
        self.0[l.var().index()] == l.is_positive()
    }
}

/// The answer of [`Formula::solve_events`].
pub(crate) enum Solved {
    /// Some model satisfies the base formula and one of the events.
    Sat(Model),
    /// No model does.
    Unsat,
    /// A limit was hit (the guard says which build limit, if any).
    OutOfBudget,
}

impl Formula {
    /// An empty formula whose SAT calls stop after `time_limit` each and at the deadline of
    /// `limits`; its builder holds `tables` bytes of tables ([`Guard::new`]).
    pub(crate) fn new(time_limit: Option<Duration>, limits: BuildLimits, tables: u64) -> Self {
        let deadline = Rc::new(StdCell::new(None));
        let mut solver = Solver::new();
        if time_limit.is_some() || limits.deadline.is_some() {
            solver.write_proof(
                DeadlineSink {
                    deadline: deadline.clone(),
                },
                ProofFormat::Varisat,
            );
        }
        Formula {
            solver,
            deadline,
            time_limit,
            broken: false,
            guard: Guard::new(limits, tables),
            sat_calls: 0,
        }
    }

    /// Stops the formula (it answers `OutOfBudget` from now on) if a build limit is
    /// reached.
    pub(crate) fn over_limits(&mut self) -> bool {
        let over = self.guard.over();
        self.broken |= over;
        over
    }

    /// A fresh variable, as its positive literal.
    pub(crate) fn new_lit(&mut self) -> Lit {
        self.guard.size.vars += 1;
        self.solver.new_lit()
    }

    /// Adds `clause`.
    pub(crate) fn add(&mut self, clause: &[Lit]) {
        self.guard.size.clause(clause.len() as u64);
        self.solver.add_clause(clause);
    }

    /// Adds `¬x ∨ ⋁ ls`: `x` implies one of `ls`.
    pub(crate) fn implies_any(&mut self, x: Lit, ls: Vec<Lit>) {
        let mut cl = vec![!x];
        cl.extend(ls);
        self.add(&cl);
    }

    /// At most one of `ls`: pairwise for at most [`PAIRWISE_MAX`] literals, else the
    /// sequential counter (Sinz 2005: `n - 1` auxiliaries, `3n - 4` clauses), as counted by
    /// [`crate::size::FormulaSize::at_most_one`].
    pub(crate) fn at_most_one(&mut self, ls: &[Lit]) {
        let n = ls.len();
        if n <= 1 {
            return;
        }
        if n <= PAIRWISE_MAX {
            for p in 0..n {
                for q in p + 1..n {
                    self.add(&[!ls[p], !ls[q]]);
                }
            }
            return;
        }
        // Sequential counter: r_k ⇔ "some of ls[0..=k] is true" (one direction suffices).
        let r: Vec<Lit> = (0..n - 1).map(|_| self.new_lit()).collect();
        self.add(&[!ls[0], r[0]]);
        for k in 1..n - 1 {
            self.add(&[!ls[k], r[k]]);
            self.add(&[!r[k - 1], r[k]]);
            self.add(&[!ls[k], !r[k - 1]]);
        }
        self.add(&[!ls[n - 1], !r[n - 2]]);
    }

    /// A fresh auxiliary `z → a ∧ b` (implied only, which preserves satisfiability): the
    /// swap event of a robot on `a = X(j, t, p_{t-1})`, `b = X(j, t-1, p_t)` (SEMANTICS §4).
    pub(crate) fn and_aux(&mut self, a: Lit, b: Lit) -> Lit {
        let z = self.new_lit();
        self.add(&[!z, a]);
        self.add(&[!z, b]);
        z
    }

    /// The co-observation mismatch event of one `t` (SEMANTICS §4, the module docs of
    /// [`crate::encode`]): a fresh `m → ¬own ∧ (⋁ why ∨ ⋁ r_c)` with, per cell `c ≠ p_t`
    /// of the attacker's domain given as `(X(a, t, c), seers of c)` in `expected`, a fresh
    /// `r_c → X(a, t, c) ∧ ⋁ seers` (skipped when nobody can see `c`). `own` is
    /// `X(a, t, p_t)` when `p_t` is in the attacker's domain; `why` the literals of the
    /// robots that can see `p_t`. `None` when no mismatch is possible (nothing added).
    pub(crate) fn mismatch(
        &mut self,
        own: Option<Lit>,
        mut why: Vec<Lit>,
        expected: impl IntoIterator<Item = (Lit, Vec<Lit>)>,
    ) -> Option<Lit> {
        for (ya, seers) in expected {
            if seers.is_empty() {
                continue;
            }
            let r = self.new_lit();
            self.add(&[!r, ya]);
            self.implies_any(r, seers);
            why.push(r);
        }
        if why.is_empty() {
            return None;
        }
        let m = self.new_lit();
        if let Some(v) = own {
            self.add(&[!m, !v]);
        }
        self.implies_any(m, why);
        Some(m)
    }

    /// One incremental query: is the base formula satisfiable together with one of
    /// `events` (with `any`, whatever the events: the base formula alone)? Without `any`
    /// and events the answer is `Unsat` without a SAT call. The events are added under a
    /// fresh activation literal, solved under its assumption within the time limit and the
    /// guard's deadline, then retired by its negated unit, so the solver stays incremental.
    /// A solve interrupted by the deadline breaks the formula.
    pub(crate) fn solve_events(&mut self, events: Vec<Lit>, any: bool) -> Solved {
        if !any && events.is_empty() {
            return Solved::Unsat;
        }
        let act = self.new_lit();
        if !any {
            self.implies_any(act, events);
        }
        if self.over_limits() {
            return Solved::OutOfBudget;
        }
        self.solver.assume(&[act]);
        let call = self.time_limit.map(|d| Instant::now() + d);
        self.deadline.set(self.guard.solve_by(call));
        self.sat_calls += 1;
        let res = self.solver.solve();
        self.deadline.set(None);
        let answer = match res {
            Ok(true) => {
                let model = self.solver.model().expect("model after SAT");
                let mut value = vec![false; model.len() + 1];
                for l in model {
                    if l.is_positive() && l.var().index() < value.len() {
                        value[l.var().index()] = true;
                    }
                }
                Solved::Sat(Model(value))
            }
            Ok(false) => Solved::Unsat,
            Err(_) => {
                self.broken = true;
                self.guard.interrupted();
                return Solved::OutOfBudget;
            }
        };
        self.solver.assume(&[]);
        self.add(&[!act]);
        answer
    }
}
